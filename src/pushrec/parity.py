"""Backend parity: the same pushes and offsets on MuJoCo and PyBullet, compared.

``python -m pushrec.parity [overrides...]`` prints, per case, each backend's outcome and
stopping error and the difference of the CoM state at touchdown (the last control tick before
the swing foot's contact), as a Markdown table.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from omegaconf import DictConfig

from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.trial import Simulation

# (force N, direction deg, offset m): on MuJoCo 6 stop and 4 fall.
CASES: tuple[tuple[float, float, tuple[float, float]], ...] = (
    (150.0, 90.0, (0.0, 0.0)),
    (350.0, 0.0, (-0.08, 0.0)),
    (350.0, 90.0, (0.0, 0.0)),
    (250.0, 45.0, (0.0, 0.0)),
    (250.0, 135.0, (0.0, 0.0)),
    (450.0, 0.0, (-0.1, 0.0)),
    (350.0, 90.0, (0.0, -0.3)),
    (450.0, 90.0, (0.0, -0.3)),
    (250.0, 180.0, (0.25, 0.0)),
    (150.0, 135.0, (0.15, -0.15)),
    (250.0, 45.0, (-0.2, -0.2)),
    (350.0, 0.0, (-0.3, 0.0)),
)
BACKENDS = ("mujoco", "pybullet")


@dataclass(frozen=True)
class ParityCase:
    """One case on both backends."""

    force: float
    angle_deg: float
    offset: tuple[float, float]
    mujoco: TrialResult
    pybullet: TrialResult

    @property
    def com_gap(self) -> float:
        """Distance between the touchdown CoM positions, m."""
        return float(np.linalg.norm(self.mujoco.touchdown_com - self.pybullet.touchdown_com))

    @property
    def velocity_gap(self) -> float:
        """Touchdown CoM velocity difference relative to MuJoCo's."""
        m, p = self.mujoco.touchdown_com_vel, self.pybullet.touchdown_com_vel
        return float(np.linalg.norm(m - p) / np.linalg.norm(m))


def compare(simulation: Callable[[str], Simulation], cases: Sequence = CASES) -> list[ParityCase]:
    """Run every case on both backends; ``simulation(backend)`` gives a settled simulation."""
    runs = {
        b: [simulation(b).run(TrialSpec(push=PushSpec(f, a, 0.05), offset=o)) for f, a, o in cases]
        for b in BACKENDS
    }
    return [
        ParityCase(f, a, o, m, p)
        for (f, a, o), m, p in zip(cases, runs["mujoco"], runs["pybullet"], strict=True)
    ]


def table(rows: Sequence[ParityCase]) -> str:
    """The comparison as a Markdown table, with the count of agreeing outcomes."""
    lines = [
        "| push | offset (m) | MuJoCo | PyBullet | Δ CoM (cm) | Δ velocity (%) |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.force:g} N at {r.angle_deg:g}° | ({r.offset[0]:+.2f}, {r.offset[1]:+.2f}) "
            f"| {r.mujoco.outcome}, {r.mujoco.stopping_error:.4f} "
            f"| {r.pybullet.outcome}, {r.pybullet.stopping_error:.4f} "
            f"| {100 * r.com_gap:.1f} | {100 * r.velocity_gap:.1f} |"
        )
    agree = sum(r.mujoco.outcome == r.pybullet.outcome for r in rows)
    stops = sum((r.mujoco.outcome == "stopped") == (r.pybullet.outcome == "stopped") for r in rows)
    lines.append(
        f"\n{stops} of {len(rows)} agree on whether the step stopped the robot; "
        f"{agree} of {len(rows)} outcomes agree exactly."
    )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Print the parity table for the default config plus ``argv`` overrides."""
    from hydra import compose, initialize_config_dir

    from pushrec.config import CONF_DIR, register

    register()
    overrides = list(sys.argv[1:] if argv is None else argv)

    def cfg(backend: str) -> DictConfig:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return compose(config_name="config", overrides=[f"backend={backend}", *overrides])

    print(table(compare(lambda b: Simulation(cfg(b)))))


if __name__ == "__main__":
    main()
