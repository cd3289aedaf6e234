"""``experiment=grid``: one push, stepped to every offset of a grid around the LIPM point.

Finds the capture region of a push (paper Fig. 2): which offsets stop the robot, their
centroid, and its distance from the LIPM capture point; the capture points are also counted at
the actual step locations, beside the desired-to-actual step error
(:mod:`pushrec.capture_regions`). Beside Fig. 2, the stopping error (Eq. 1) of every offset as
a map (``fig_stopping_error_grid.png``), and the least of them in the summary: where a push no
step stops comes nearest to stopping. With a learner (``learner=gp learner.load=...``) the
summary and the map also give the offset that learner asks for and how its trial ends.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from pushrec.capture_regions import counts_line, region_summary, sweep_regions
from pushrec.evaluation import nearest_to_stopping
from pushrec.learners.base import Learner, NoOffset, build
from pushrec.plots import capture_grid_figure, stopping_error_map_figure
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.store import open_store
from pushrec.summary import push_summary, write_summary
from pushrec.trial import Simulation


def _least_error(offsets: np.ndarray, results: list[TrialResult]) -> dict[str, Any]:
    """The grid trial that came nearest to stopping: its Eq. 1 error, offset and outcome."""
    i = nearest_to_stopping(results)
    if i is None:
        return {}
    return {
        "least_error": abs(float(results[i].stopping_error)),
        "least_error_offset": offsets[i].tolist(),
        "least_error_outcome": results[i].outcome,
    }


def _learned_trial(
    cfg: DictConfig, push: PushSpec, learner: Learner | None
) -> dict[str, Any] | None:
    """A learner's own trial of the push (``learner.load``), or None for pure LIPM.

    The offset it asked for (from its trial's LIPM point, which can differ from the grid
    centre's by millimetres), how that trial ended and its stopping error (None where the trial
    has none): where the learner steps on the map of the push's capture region.
    """
    if learner is None or isinstance(learner, NoOffset):
        return None
    sim = Simulation(cfg)
    try:
        r = sim.run(TrialSpec(push=push), learner=learner)
    finally:
        sim.close()
    error = abs(float(r.stopping_error))
    return {
        "name": str(cfg.learner.name),
        "offset": r.offset.tolist() if np.all(np.isfinite(r.offset)) else None,
        "outcome": r.outcome,
        "stopping_error": error if np.isfinite(error) else None,
    }


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Sweep the grid for the configured push; write summary, table and Fig. 2."""
    push = PushSpec.from_config(cfg.push)
    learner = build(cfg.learner)  # a bad learner.load fails before the sweep
    store = open_store(cfg)
    try:
        swept = sweep_regions(cfg, [push], int(cfg.grid.n), float(cfg.grid.span), store)
    finally:
        if store is not None:
            store.close()
    region = swept.regions[0]
    results = region.results
    summary: dict[str, Any] = {
        "experiment": "grid",
        "push": push_summary(push, float(cfg.robot.total_mass)),  # with impulse and Δv
        "grid": {"n": int(cfg.grid.n), "span": float(cfg.grid.span)},
        "lipm_capture_point": region.lipm_point.tolist(),
        "lipm_outcome": region.nominal.outcome,
        "simulated": swept.simulated,
        "reused": swept.reused,
        "retried": swept.retried,
        **region_summary(region),
        **_least_error(region.offsets, results),
    }
    if (learned := _learned_trial(cfg, push, learner)) is not None:
        summary["learned"] = learned
    write_summary(out_dir, summary)
    pd.DataFrame(
        {
            "dx": region.offsets[:, 0],
            "dy": region.offsets[:, 1],
            "outcome": [r.outcome for r in results],
            "stopping_error": [r.stopping_error for r in results],
            "desired_x": [r.desired_step[0] for r in results],
            "desired_y": [r.desired_step[1] for r in results],
            "actual_x": [r.actual_step[0] for r in results],
            "actual_y": [r.actual_step[1] for r in results],
        }
    ).to_csv(out_dir / "grid.csv", index=False)
    capture_grid_figure(
        results,
        lipm_point=region.lipm_point,
        decision_com=region.decision_com,
        stance_foot=np.zeros(2),
        foot_size=(float(cfg.robot.foot_length), float(cfg.robot.foot_width)),
        title=f"{push.force:g} N at {push.angle_deg:g}°: {counts_line(summary)}",
        path=out_dir / "fig2_capture_grid.png",
    )
    stopping_error_map_figure(
        region.offsets,
        results,
        title=f"{push.force:g} N at {push.angle_deg:g}°: stopping error per offset "
        f"(zero offset: {region.nominal.outcome}, E = {abs(region.nominal.stopping_error):.3g})",
        path=out_dir / "fig_stopping_error_grid.png",
        learned=learned,
    )
    dist = summary.get("lipm_to_centroid")
    print(
        f"capture_points={summary['capture_points']}/{len(results)} "
        f"capture_points_actual={summary['capture_points_actual']} lipm_to_centroid="
        f"{'n/a' if dist is None else f'{dist:.3f} m'} step_error_mean="
        f"{summary['step_error_mean']:.3f} m"
    )
    return summary
