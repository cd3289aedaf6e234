"""Push strength as physics in the off-line experiment: impulse, Δv and the LIPM capture bound.

Every test push gets its impulse J = F·T (N·s) and velocity change Δv = J/m (m/s, m the
robot's total mass); the figure ``fig_capture_bound.png`` puts each test push's outcome on axes
of direction and Δv under the LIPM's 1-, 2- and 3-step capture bounds of
:mod:`pushrec.capture_bound` (swing time T: the run's measured mean, decision event to
touchdown), and the summary counts the pushes and the stops on either side of the one-step
bound.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from pushrec import capture_bound as cb
from pushrec import plots
from pushrec.config import ControllerConfig, RobotConfig, to_schema
from pushrec.records import PushSpec, TrialResult
from pushrec.summary import push_strength

BOUND_STEPS = (1, 2, 3)
BOUND_RESOLUTION_DEG = 3.0  # between the directions the bound curves are evaluated at


def strength_columns(push: PushSpec, total_mass: float) -> dict[str, float]:
    """Table columns of one push: duration (s), impulse (N·s), Δv (m/s)."""
    return {"duration": push.duration, **push_strength(push.force, push.duration, total_mass)}


def mean_swing_time(results: list[TrialResult]) -> float:
    """Mean decision-event-to-touchdown time of the trials that touched down, s."""
    t = np.array([r.capture_step_duration for r in results], dtype=float)
    t = t[np.isfinite(t)]
    if t.size == 0:
        raise ValueError("no test trial touched down: the swing time T is unknown")
    return float(t.mean())


def report(
    cfg: DictConfig,
    out_dir: Path,
    train_pushes: list[PushSpec],
    test_pushes: list[PushSpec],
    lipm: list[TrialResult],
    learned: list[TrialResult],
) -> dict[str, Any]:
    """Summary keys of push strength and the bound; draws ``fig_capture_bound.png``."""
    mass = float(cfg.robot.total_mass)
    ctrl = to_schema(cfg.controller, ControllerConfig)
    robot = to_schema(cfg.robot, RobotConfig)
    swing = mean_swing_time(lipm + learned)
    height = float(cfg.measures.lipm_height)

    def strengths(pushes: list[PushSpec], key: str) -> np.ndarray:
        return np.array([push_strength(p.force, p.duration, mass)[key] for p in pushes])

    angles = np.array([p.angle_deg % 360.0 for p in test_pushes])
    dv = strengths(test_pushes, "delta_v")
    one = cb.bounds(angles, ctrl, robot, lipm_height=height, swing_time=swing, steps=(1,))[1]
    grid = np.arange(0.0, 360.0 + 1e-9, BOUND_RESOLUTION_DEG)
    curves = cb.bounds(grid, ctrl, robot, lipm_height=height, swing_time=swing, steps=BOUND_STEPS)
    stops = {
        "pure LIPM": np.array([r.outcome == "stopped" for r in lipm]),
        "learned": np.array([r.outcome == "stopped" for r in learned]),
    }
    w = cb.omega(height, ctrl.gravity)
    plots.capture_bound_figure(
        angles,
        dv,
        stops,
        bound_angles=grid,
        bounds=curves,
        title=(
            f"test pushes against the LIPM capture bound (Koolen et al. 2012): z = {height:g} m, "
            f"ω = {w:.2f} 1/s, T = {swing:.3f} s (mean swing), m = {mass:g} kg"
        ),
        path=out_dir / "fig_capture_bound.png",
    )
    beyond = dv > one
    out: dict[str, Any] = {"robot.total_mass": mass, "bound.omega": w, "bound.swing_time": swing}
    for name, pushes in (("train", train_pushes), ("test", test_pushes)):
        for key in ("impulse", "delta_v"):
            values = strengths(pushes, key)
            out[f"{name}.{key}_min"] = float(values.min())
            out[f"{name}.{key}_max"] = float(values.max())
    out["test.beyond_one_step_bound"] = int(beyond.sum())
    if (n := int(cfg.trial.max_steps)) > 1:
        # With N steps allowed: how many test pushes are beyond even the N-step bound.
        bound_n = cb.bounds(angles, ctrl, robot, lipm_height=height, swing_time=swing, steps=(n,))
        out[f"test.beyond_{n}_step_bound"] = int((dv > bound_n[n]).sum())
    for label, key in (("pure LIPM", "lipm"), ("learned", "learned")):
        out[f"test.{key}.stopped_within_one_step_bound"] = int((stops[label] & ~beyond).sum())
        out[f"test.{key}.stopped_beyond_one_step_bound"] = int((stops[label] & beyond).sum())
    return out
