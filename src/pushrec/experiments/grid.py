"""``experiment=grid``: one push, stepped to every offset of a grid around the LIPM point.

Finds the capture region of a push (paper Fig. 2): which offsets stop the robot, their
centroid, and its distance from the LIPM capture point.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from pushrec.parallel import map_trials
from pushrec.plots import capture_grid_figure
from pushrec.protocols import offset_grid
from pushrec.records import OUTCOMES, PushSpec, TrialResult, TrialSpec
from pushrec.store import open_store
from pushrec.summary import push_summary, write_summary


def region_summary(lipm_point: np.ndarray, results: list[TrialResult]) -> dict[str, Any]:
    """Capture points, their centroid and its offset from the LIPM point."""
    caps = np.array([r.desired_step for r in results if r.outcome == "stopped"])
    out: dict[str, Any] = {"capture_points": len(caps), "trials": len(results)}
    for o in OUTCOMES:
        out[f"outcomes.{o}"] = sum(r.outcome == o for r in results)
    if len(caps):
        centroid = caps.mean(axis=0)
        out["centroid"] = centroid.tolist()
        out["centroid_offset"] = (centroid - lipm_point).tolist()
        out["lipm_to_centroid"] = float(np.linalg.norm(centroid - lipm_point))
    return out


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Sweep the grid for the configured push; write summary, table and Fig. 2."""
    push = PushSpec.from_config(cfg.push)
    offsets = offset_grid(int(cfg.grid.n), float(cfg.grid.span))
    specs = [TrialSpec(push=push, offset=(float(dx), float(dy))) for dx, dy in offsets]
    store = open_store(cfg)
    try:
        nominal = map_trials(
            cfg, [TrialSpec(push=push, offset=(0.0, 0.0))], n_jobs=1, batch_size=1, store=store
        ).results[0]
        par = cfg.parallel
        sweep = map_trials(
            cfg, specs, n_jobs=int(par.n_jobs), batch_size=int(par.batch_size), store=store
        )
    finally:
        if store is not None:
            store.close()
    results = sweep.results
    lipm_point = nominal.lipm_capture_point
    summary: dict[str, Any] = {
        "experiment": "grid",
        "push": push_summary(push, float(cfg.robot.total_mass)),  # with impulse and Δv
        "grid": {"n": int(cfg.grid.n), "span": float(cfg.grid.span)},
        "lipm_capture_point": lipm_point.tolist(),
        "lipm_outcome": nominal.outcome,
        "simulated": sweep.simulated,
        "reused": sweep.reused,
        "retried": sweep.retried,
        **region_summary(lipm_point, results),
    }
    write_summary(out_dir, summary)
    pd.DataFrame(
        {
            "dx": offsets[:, 0],
            "dy": offsets[:, 1],
            "outcome": [r.outcome for r in results],
            "stopping_error": [r.stopping_error for r in results],
            "desired_x": [r.desired_step[0] for r in results],
            "desired_y": [r.desired_step[1] for r in results],
            "actual_x": [r.actual_step[0] for r in results],
            "actual_y": [r.actual_step[1] for r in results],
        }
    ).to_csv(out_dir / "grid.csv", index=False)
    decision = nominal.decision
    capture_grid_figure(
        results,
        lipm_point=lipm_point,
        decision_com=decision.com if decision is not None else np.zeros(3),
        stance_foot=np.zeros(2),
        foot_size=(float(cfg.robot.foot_length), float(cfg.robot.foot_width)),
        title=f"{push.force:g} N at {push.angle_deg:g}°: {summary['capture_points']} capture pts",
        path=out_dir / "fig2_capture_grid.png",
    )
    dist = summary.get("lipm_to_centroid")
    print(
        f"capture_points={summary['capture_points']}/{len(results)} lipm_to_centroid="
        f"{'n/a' if dist is None else f'{dist:.3f} m'}"
    )
    return summary
