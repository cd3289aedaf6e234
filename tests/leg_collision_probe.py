"""Diagnostic: how much the legs' collisions with each other cost the right sector.

    python -m tests.leg_collision_probe [overrides ...]

Runs the off-line test pushes of the ``right`` sector (``evaluate.sectors``: the swing leg must
cross) on a 5 × 5 grid of step offsets, ±0.1 m around the LIPM capture point, twice: on the
robot as it is, and with the two legs' collisions against each other switched off in the
compiled MuJoCo model (each leg geom's ``conaffinity`` set to the floor's group only; the floor
still touches the feet). Prints, for each, the pushes with any capture point on the grid, the
pushes pure LIPM (zero offset) stops, and the smallest signed distance between the two thigh
capsules over the pure-LIPM trials (``mj_geomDistance``; negative: they overlap by that much).
This is a measurement of the controller's crossing steps, not an experiment setting: legs
that pass through each other are not honest physics, and nothing in the package can switch
them off. Trials run on two processes.
"""

from __future__ import annotations

import argparse
import itertools
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
from hydra import compose, initialize_config_dir
from joblib import Parallel, delayed
from omegaconf import DictConfig

from pushrec import robot as rb
from pushrec.config import register
from pushrec.crossing_geometry import sector_test_pushes
from pushrec.records import PushSpec, TrialSpec
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"
GRID = (-0.1, -0.05, 0.0, 0.05, 0.1)


def _cfg(overrides: list[str]) -> DictConfig:
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=["push=offline", *overrides])


def outcomes(
    overrides: list[str], pushes: list[PushSpec], ghost: bool
) -> tuple[list[dict[tuple[float, float], str]], float]:
    """Per push, the outcome of every grid offset; and the thighs' smallest signed distance
    over the zero-offset trials (m). ``ghost``: leg-leg collisions off."""
    sim = Simulation(_cfg(overrides))
    m, d = sim.backend.model, sim.backend.data
    if ghost:
        legs = {rb.COLLISION[s][0] for s in rb.SIDES}
        floor = rb.COLLISION[rb.FLOOR][0]
        for g in range(m.ngeom):
            if int(m.geom_contype[g]) in legs:
                m.geom_conaffinity[g] = floor
    thighs = [
        next(g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body(f"{s}_thigh").id)
        for s in rb.SIDES
    ]
    closest = [float("inf")]
    fromto = np.zeros(6)

    def watch(_state: object, _desired: object) -> None:
        gap = mujoco.mj_geomDistance(m, d, thighs[0], thighs[1], 0.3, fromto)
        closest[0] = min(closest[0], gap)

    out = []
    for p in pushes:
        res = {}
        for dx, dy in itertools.product(GRID, GRID):
            observer = watch if (dx, dy) == (0.0, 0.0) else None
            res[(dx, dy)] = sim.run(TrialSpec(push=p, offset=(dx, dy)), observer=observer).outcome
        out.append(res)
    return out, closest[0]


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. controller.swing.X=...")
    args = ap.parse_args()
    cfg = _cfg(args.overrides)
    pushes = sector_test_pushes(cfg, "right")
    for ghost in (False, True):
        halves = Parallel(n_jobs=2)(
            delayed(outcomes)(args.overrides, pushes[i::2], ghost) for i in (0, 1)
        )
        res: list = [None] * len(pushes)
        res[0::2], res[1::2] = (h[0] for h in halves)
        closest = min(h[1] for h in halves)
        captured = [p for p, r in zip(pushes, res, strict=True) if "stopped" in r.values()]
        lipm = sum(r[(0.0, 0.0)] == "stopped" for r in res)
        errors = sum(o == "error" for r in res for o in r.values())
        label = "leg-leg collisions off" if ghost else "the robot as it is    "
        print(
            f"{label}: {len(captured)} of {len(pushes)} right-sector pushes with a capture point "
            f"on the 5 x 5 grid, pure LIPM stops {lipm}, errors {errors}; thighs' closest "
            f"signed distance {100 * closest:+.1f} cm"
        )
        print("    " + ", ".join(f"{p.force:g} N at {p.angle_deg:g} deg" for p in captured))


if __name__ == "__main__":
    main()
