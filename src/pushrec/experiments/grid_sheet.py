"""``experiment=grid_sheet``: the capture regions of one push force from several directions.

Each direction (``grid_sheet.directions``) is one push of ``push.force`` N, stepped to every
offset of a ``grid.n × grid.n`` grid (±``grid.span`` m) around its LIPM point; all of them run
as one sweep, and the sheet draws one panel per direction, on common axes, titled with its
capture points at the desired and at the actual steps and its desired-to-actual step error
(issue 11's figure: 8 directions at 350 N).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import DictConfig

from pushrec.capture_regions import counts_line, region_rows, region_summary, sweep_regions
from pushrec.plots import capture_sheet_figure
from pushrec.records import PushSpec
from pushrec.store import open_store
from pushrec.summary import push_summary, write_summary


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Sweep every direction's grid; write summary.json, grid_sheet.csv and the sheet."""
    base = PushSpec.from_config(cfg.push)
    directions = [float(a) for a in cfg.grid_sheet.directions]
    if not directions:
        raise ValueError("grid_sheet.directions=[]: expected at least one direction (degrees)")
    pushes = [replace(base, angle_deg=a) for a in directions]
    n, span = int(cfg.grid.n), float(cfg.grid.span)
    store = open_store(cfg)
    try:
        swept = sweep_regions(cfg, pushes, n, span, store)
    finally:
        if store is not None:
            store.close()
    mass = float(cfg.robot.total_mass)
    summary: dict[str, Any] = {
        "experiment": "grid_sheet",
        "push": push_summary(base, mass),
        "grid": {"n": n, "span": span},
        "directions": directions,
        "simulated": swept.simulated,
        "reused": swept.reused,
        "retried": swept.retried,
    }
    rows, panels = [], []
    for region in swept.regions:
        a = region.push.angle_deg
        rs = region_summary(region)
        summary[f"direction.{a:g}"] = {
            "lipm_capture_point": region.lipm_point.tolist(),
            "lipm_outcome": region.nominal.outcome,
            **rs,
        }
        panels.append(
            {
                "results": region.results,
                "lipm_point": region.lipm_point,
                "decision_com": region.decision_com,
                "title": f"{a:g}°: {counts_line(rs)}",
            }
        )
        rows += region_rows(region, angle_deg=a)
        print(f"{base.force:g} N at {a:>5g}°: {counts_line(rs)}")
    write_summary(out_dir, summary)
    pd.DataFrame(rows).to_csv(out_dir / "grid_sheet.csv", index=False)
    capture_sheet_figure(
        panels,
        foot_size=(float(cfg.robot.foot_length), float(cfg.robot.foot_width)),
        columns=int(cfg.grid_sheet.columns),
        title=(
            f"capture regions at {base.force:g} N ({base.duration:g} s), {n} × {n} grid "
            f"±{span:g} m around the LIPM point; pink: capture points at the desired steps, "
            "black dots: their actual steps, red: the actual steps of failures"
        ),
        path=out_dir / "fig_grid_sheet.png",
        # A panel is about half Fig. 2's size: markers fit a 7 × 7 grid at full size.
        marker_scale=min(1.0, 7.0 / n),
    )
    total = sum(summary[f"direction.{a:g}"]["capture_points_actual"] for a in directions)
    print(f"capture_points_actual={total} over {len(directions)} directions")
    return summary
