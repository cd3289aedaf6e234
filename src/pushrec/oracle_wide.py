"""What one step can do where the oracle finds nothing: a sector's pushes on a wider grid.

``evaluate.oracle_wide.sector`` (with ``evaluate.oracle``) takes the test pushes of that sector
for which no offset of the oracle grid stopped the robot, steps each to every offset of an
``n × n`` grid of ±``span`` m (25 × 25 of ±0.3 m: 2.5 cm apart) and draws their capture regions
on one sheet, ``fig_oracle_wide_<sector>.png`` (issue 11's evidence for the right sector). The
summary says how many of them have a capture point anywhere on the wider grid, at the desired
and at the actual steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import DictConfig

from pushrec.capture_regions import region_rows, region_summary, sweep_regions
from pushrec.config import ConfigError
from pushrec.oracle import Oracle
from pushrec.plots import capture_sheet_figure
from pushrec.records import PushSpec
from pushrec.sectors import Sector, sector_of
from pushrec.store import TrialStore


def check(cfg: DictConfig, sectors: Sequence[Sector]) -> str | None:
    """The sector ``evaluate.oracle_wide.sector`` names (None: off), checked before any trial.

    Raises:
        ConfigError: for a name that is not one of ``evaluate.sectors``, or without the oracle.
    """
    name = cfg.evaluate.oracle_wide.sector
    if name is None:
        return None
    names = [s.name for s in sectors]
    if str(name) not in names:
        raise ConfigError(
            f"evaluate.oracle_wide.sector={name}: expected null or one of evaluate.sectors' "
            f"names: {', '.join(names)}"
        )
    if not cfg.evaluate.oracle:
        raise ConfigError(
            f"evaluate.oracle_wide.sector={name} needs evaluate.oracle=true (it widens the "
            "grid of the pushes the oracle finds no capture point for)"
        )
    return str(name)


def report(
    cfg: DictConfig,
    prefix: str,
    pushes: Sequence[PushSpec],
    oracle: Oracle,
    sectors: Sequence[Sector],
    sector: str,
    store: TrialStore | None,
    out_dir: Path,
) -> dict[str, Any]:
    """Sweep the wider grid for ``sector``'s pushes without a capture point; figure and table.

    Returns ``<prefix>.oracle_wide.<sector>.*``: ``grid``, ``pushes`` (those swept),
    ``with_capture_point`` and ``with_capture_point_actual`` (pushes with any capture point
    on the wider grid, at the desired and at the actual steps), ``capture_points`` and
    ``capture_points_actual`` (summed over them) and ``per_push`` ([force N, direction deg,
    capture points, at the actual steps] each).
    """
    wide = cfg.evaluate.oracle_wide
    n, span = int(wide.n), float(wide.span)
    chosen = [
        p
        for p, found in zip(pushes, oracle.stopped, strict=True)
        if not found and sector_of(p.angle_deg, sectors) == sector
    ]
    key = f"{prefix}.oracle_wide.{sector}"
    out: dict[str, Any] = {f"{key}.grid": f"{n}x{n} ±{span:g} m", f"{key}.pushes": len(chosen)}
    regions = sweep_regions(cfg, chosen, n, span, store).regions if chosen else []
    per_push, panels, rows = [], [], []
    for region in regions:
        p, rs = region.push, region_summary(region)
        per_push.append([p.force, p.angle_deg, rs["capture_points"], rs["capture_points_actual"]])
        panels.append(
            {
                "results": region.results,
                "lipm_point": region.lipm_point,
                "decision_com": region.decision_com,
                "title": (
                    f"{p.force:g} N, {p.angle_deg:g}°: {rs['capture_points']} capture pts "
                    f"({rs['capture_points_actual']} actual), step err "
                    f"{rs['step_error_mean']:.2f} m"
                ),
            }
        )
        rows += region_rows(region, force=p.force, angle_deg=p.angle_deg)
    out[f"{key}.with_capture_point"] = sum(k[2] > 0 for k in per_push)
    out[f"{key}.with_capture_point_actual"] = sum(k[3] > 0 for k in per_push)
    out[f"{key}.capture_points"] = sum(k[2] for k in per_push)
    out[f"{key}.capture_points_actual"] = sum(k[3] for k in per_push)
    out[f"{key}.per_push"] = per_push
    suffix = "" if prefix == "test" else f"_{prefix}"
    if panels:
        pd.DataFrame(rows).to_csv(out_dir / f"oracle_wide_{sector}{suffix}.csv", index=False)
        capture_sheet_figure(
            panels,
            foot_size=(float(cfg.robot.foot_length), float(cfg.robot.foot_width)),
            columns=min(int(wide.columns), len(panels)),
            title=(
                f"{prefix}: the {sector} sector's pushes with no capture point on the oracle "
                f"grid ({oracle.grid}),\non a {n} × {n} grid ±{span:g} m around the LIPM "
                "point; pink: capture points at the desired steps, black dots: their actual "
                "steps, red: the actual steps of failures"
            ),
            path=out_dir / f"fig_oracle_wide_{sector}{suffix}.png",
            marker_scale=min(1.0, 7.0 / n),
        )
    print(
        f"{prefix}: {len(chosen)} {sector}-sector pushes without a capture point on the oracle "
        f"grid; on the {n} × {n} grid ±{span:g} m, {out[f'{key}.with_capture_point']} have one "
        f"({out[f'{key}.with_capture_point_actual']} at the actual steps)"
    )
    return out
