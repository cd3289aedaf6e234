"""Diagnostic: does the new support sole stay flat in the stopping stance?

    python -m tests.stance_tilt_probe [--window 0.3] [overrides ...]

Runs the off-line test pushes (``push.test``, 180 by default) with pure LIPM, or with a learner
(``learner=gp learner.load=...``), and reads each trial's time series: the new support sole's
largest tilt from level (``<side>_sole_tilt``) within ``--window`` s of touchdown, and the
torso's (``torso_tilt``), and how far the LIPM capture point lay beyond the new sole at the tick
before touchdown (0 inside it; the sole's full size, no CoP margin). It prints, per outcome, how
many pushes rolled the sole more than 10 and 30 degrees there and the median of that distance,
and then every push that did not stop. A sole that rolls onto its toe or
edge right after touchdown has lost its support polygon before the stance could use it (stop
44: 550 N at 306 deg). Trials run on two processes.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from hydra import compose, initialize_config_dir
from joblib import Parallel, delayed
from omegaconf import DictConfig

from pushrec import lipm
from pushrec.backends.base import RobotState
from pushrec.config import OfflineProtocolConfig, register, to_schema
from pushrec.controllers.double_stance import _nearest_in_polygon, support_polygon
from pushrec.learners.base import build
from pushrec.protocols import offline_pushes
from pushrec.records import OUTCOMES, PushSpec, TrialSpec
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"
STANCES = ("stance", "double", "brace")


def _cfg(overrides: Sequence[str]) -> DictConfig:
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=["push=offline", *overrides])


def beyond_sole(state: RobotState, side: str, half: np.ndarray, gravity: float) -> float:
    """How far the LIPM capture point lies outside the sole ``side`` (its full size), m."""
    foot = state.feet[side]
    height = max(float(state.com[2] - foot.pos[2]), 0.1)
    xi = lipm.capture_point(state.com[:2], state.com_vel[:2], height, gravity)
    sole = support_polygon(
        foot.pos[None], foot.rot[None], float(half[0]), float(half[1]), np.ones(1, np.bool_)
    )
    return float(_nearest_in_polygon(sole, float(xi[0]), float(xi[1]))[2])


def stance_tilts(
    overrides: Sequence[str], pushes: Sequence[PushSpec], window: float
) -> list[tuple[str, float, float, float]]:
    """Per push: the outcome, the largest tilt of the new support sole and of the torso within
    ``window`` s of touchdown (degrees), and how far the capture point lay beyond that sole at
    the tick before touchdown (m); NaN without a stance."""
    cfg = _cfg(overrides)
    sim, learner = Simulation(cfg), build(cfg.learner)
    half = np.array([float(cfg.robot.foot_length), float(cfg.robot.foot_width)]) / 2.0
    out = []
    for p in pushes:
        states: list[RobotState] = []
        r = sim.run(
            TrialSpec(push=p, record=True),
            learner=learner,
            observer=lambda s, _d: states.append(s),  # noqa: B023
        )
        ts = r.timeseries
        assert ts is not None
        t, phase = np.asarray(ts["time"]), np.asarray(ts["phase"])
        stance = np.flatnonzero(np.isin(phase, STANCES))
        if not len(stance):
            out.append((r.outcome, float("nan"), float("nan"), float("nan")))
            continue
        first = int(stance[0])
        side = str(ts["support"][first])
        near = (t >= t[first]) & (t <= t[first] + window)
        sole = float(np.max(np.asarray(ts[f"{side}_sole_tilt"])[near]))
        torso = float(np.max(np.asarray(ts["torso_tilt"])[near]))
        out.append(
            (r.outcome, sole, torso, beyond_sole(states[first - 1], side, half, cfg.gravity))
        )
    sim.close()
    return out


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--window", type=float, default=0.3, help="s after touchdown (0.3)")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. learner=gp ...")
    args = ap.parse_args()
    pushes = offline_pushes(to_schema(_cfg(args.overrides).push, OfflineProtocolConfig), "test")
    halves = Parallel(n_jobs=2)(
        delayed(stance_tilts)(args.overrides, pushes[i::2], args.window) for i in (0, 1)
    )
    res: list = [None] * len(pushes)
    res[0::2], res[1::2] = halves
    for outcome in OUTCOMES:
        sole = np.array([r[1] for r in res if r[0] == outcome])
        torso = np.array([r[2] for r in res if r[0] == outcome])
        beyond = np.array([r[3] for r in res if r[0] == outcome])
        if not len(sole):
            continue
        print(
            f"{outcome:8s} {len(sole):3d}: new sole tilted > 10 deg within {args.window:g} s of "
            f"touchdown {int(np.sum(sole > 10))}, > 30 deg {int(np.sum(sole > 30))}; median "
            f"{np.nanmedian(sole):.1f} deg; torso median {np.nanmedian(torso):.1f} deg; capture "
            f"point beyond the sole at touchdown: median {100 * np.nanmedian(beyond):.1f} cm, "
            f"outside it {int(np.sum(beyond > 0))}"
        )
    print("not stopped (force N, direction deg, outcome, sole tilt, torso tilt, xi beyond cm):")
    for p, (outcome, sole, torso, beyond) in zip(pushes, res, strict=True):
        if outcome != "stopped":
            print(
                f"  {p.force:5.0f} {p.angle_deg:5.0f}  {outcome:8s} {sole:5.1f} {torso:5.1f} "
                f"{100 * beyond:5.1f}"
            )


if __name__ == "__main__":
    main()
