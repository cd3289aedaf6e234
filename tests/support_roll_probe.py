"""Diagnostic: does the support foot stay flat during a crossing swing?

    python -m tests.support_roll_probe [overrides ...]

Runs the off-line test pushes of the ``right`` sector (``evaluate.sectors``: the swing leg must
cross) with pure LIPM, twice: with the actuators clipping the torques the whole-body solve asks
for (``controller.stepping.task_scaling=false``, the default) and with the swing foot's task
scaled down to the torque limits (``true``). For each it prints, over the swing (decision event
to touchdown), the support sole's largest tilt from the floor's plane and its largest turn about
the vertical (median over the pushes, and how many pushes tilt it by more than 10 degrees), the
outcomes, and the mean distance from the desired step to the touchdown. It reads the
backend-neutral state the controllers see, once per control tick. Trials run on two processes.
"""

from __future__ import annotations

import argparse
import math
import os
from collections import Counter
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from hydra import compose, initialize_config_dir
from joblib import Parallel, delayed
from omegaconf import DictConfig

from pushrec.backends.base import RobotState
from pushrec.config import register
from pushrec.crossing_geometry import sector_test_pushes
from pushrec.recording import tilt_deg
from pushrec.records import PushSpec, TrialSpec
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"


def _cfg(overrides: list[str]) -> DictConfig:
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=["push=offline", *overrides])


def _tilt_and_turn(rot: np.ndarray, rot0: np.ndarray) -> tuple[float, float]:
    """The sole's tilt from the floor's plane and its turn about the vertical since ``rot0``,
    degrees."""
    tilt = tilt_deg(rot)
    turn = math.atan2(float(rot[1, 0]), float(rot[0, 0])) - math.atan2(
        float(rot0[1, 0]), float(rot0[0, 0])
    )
    return tilt, abs(math.degrees(math.atan2(math.sin(turn), math.cos(turn))))


def swings(overrides: list[str], pushes: list[PushSpec]) -> list[tuple[str, float, float, float]]:
    """Per push: outcome, the support sole's largest tilt and turn over the swing (degrees), and
    the desired-to-actual step distance (m, NaN without a touchdown)."""
    sim = Simulation(_cfg(overrides))
    out = []
    for p in pushes:
        ticks: list[tuple[float, np.ndarray]] = []

        def watch(state: RobotState, _desired: object) -> None:
            ticks.append((state.time, state.feet["right"].rot.copy()))  # noqa: B023

        r = sim.run(TrialSpec(push=p, offset=(0.0, 0.0)), observer=watch)
        t0 = sim.t0 + r.decision_time
        t1 = sim.t0 + (r.touchdown_time if math.isfinite(r.touchdown_time) else r.end_time)
        rot0 = ticks[0][1]
        during = [_tilt_and_turn(rot, rot0) for t, rot in ticks if t0 <= t <= t1]
        tilt = max((a for a, _ in during), default=float("nan"))
        turn = max((b for _, b in during), default=float("nan"))
        miss = float(np.linalg.norm(r.actual_step - r.desired_step))
        out.append((r.outcome, tilt, turn, miss))
    sim.close()
    return out


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. controller.swing.X=...")
    args = ap.parse_args()
    pushes = sector_test_pushes(_cfg(args.overrides), "right")
    for scaled in (False, True):
        ov = [*args.overrides, f"controller.stepping.task_scaling={str(scaled).lower()}"]
        halves = Parallel(n_jobs=2)(delayed(swings)(ov, pushes[i::2]) for i in (0, 1))
        res: list = [None] * len(pushes)
        res[0::2], res[1::2] = halves
        tilt = np.array([r[1] for r in res])
        turn = np.array([r[2] for r in res])
        miss = np.array([r[3] for r in res])
        label = "task scaled to the torque limits" if scaled else "torques clipped (default)     "
        print(
            f"{label}: support sole tilt median {np.nanmedian(tilt):.1f} deg, over 10 deg in "
            f"{int(np.sum(tilt > 10))} of {len(res)}; turn median {np.nanmedian(turn):.1f} deg; "
            f"outcomes {dict(Counter(r[0] for r in res))}; step error mean "
            f"{100 * np.nanmean(miss):.1f} cm"
        )


if __name__ == "__main__":
    main()
