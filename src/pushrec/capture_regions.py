"""Capture regions: pushes stepped to every offset of a grid around their LIPM point.

Shared by ``experiment=grid`` (one push, paper Fig. 2) and ``experiment=grid_sheet`` (several
directions on one sheet). Capture points are counted twice: at the desired step locations (the
offsets that stopped, the paper's count) and at the actual step locations (grid cells that hold
the touchdown of a stopped trial, :func:`pushrec.evaluation.capture_cells`), with the
desired-to-actual step error beside them: a controller that lands where it likes does not
earn capture points.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from omegaconf import DictConfig

from pushrec import evaluation as ev
from pushrec.parallel import map_configured, map_trials
from pushrec.protocols import offset_grid
from pushrec.records import OUTCOMES, PushSpec, TrialResult, TrialSpec
from pushrec.store import TrialStore


@dataclass
class CaptureRegion:
    """One push's grid sweep.

    Attributes:
        push: the push.
        n: grid points per axis.
        span: m, the grid spans ±span around the LIPM point.
        offsets: (n², 2) m, the offsets in the order of ``results``.
        nominal: the push's zero-offset (pure LIPM) trial; its LIPM point is the grid centre.
        results: one trial per offset.
    """

    push: PushSpec
    n: int
    span: float
    offsets: np.ndarray
    nominal: TrialResult
    results: list[TrialResult]

    @property
    def lipm_point(self) -> np.ndarray:
        """The LIPM capture point of the zero-offset trial, world m."""
        return self.nominal.lipm_capture_point

    @property
    def decision_com(self) -> np.ndarray:
        """The zero-offset trial's CoM at its last query (zeros without one), world m."""
        d = self.nominal.decision
        return d.com if d is not None else np.zeros(3)


@dataclass
class RegionSweep:
    """The regions of a set of pushes and what their sweeps cost.

    ``simulated``, ``reused``, ``retried`` count the offset trials; ``nominal_simulated`` the
    zero-offset trials simulated.
    """

    regions: list[CaptureRegion]
    simulated: int
    reused: int
    retried: int
    nominal_simulated: int


def sweep_regions(
    cfg: DictConfig, pushes: list[PushSpec], n: int, span: float, store: TrialStore | None
) -> RegionSweep:
    """Every push at zero offset, then every push at every offset of an ``n × n`` grid.

    All pushes' offset trials go through one sweep on ``parallel.n_jobs`` workers.
    """
    offsets = offset_grid(n, span)
    par = cfg.parallel
    nominal = map_trials(
        cfg,
        [TrialSpec(push=p, offset=(0.0, 0.0)) for p in pushes],
        n_jobs=int(par.n_jobs) if len(pushes) > 1 else 1,
        batch_size=1,
        store=store,
    )
    specs = [TrialSpec(push=p, offset=(float(dx), float(dy))) for p in pushes for dx, dy in offsets]
    sweep = map_configured(cfg, specs, store=store)
    k = len(offsets)
    regions = [
        CaptureRegion(
            push=p,
            n=n,
            span=span,
            offsets=offsets,
            nominal=nominal.results[i],
            results=sweep.results[i * k : (i + 1) * k],
        )
        for i, p in enumerate(pushes)
    ]
    return RegionSweep(
        regions=regions,
        simulated=sweep.simulated,
        reused=sweep.reused,
        retried=sweep.retried,
        nominal_simulated=nominal.simulated,
    )


def region_summary(region: CaptureRegion) -> dict[str, Any]:
    """Capture points at the desired and at the actual steps, centroids, step errors.

    Keys: ``capture_points`` (offsets that stopped), ``capture_points_actual`` (grid cells that
    hold a stopped trial's touchdown), ``stopped_off_grid`` (stopped trials that landed outside
    every cell), ``centroid`` / ``centroid_actual`` (mean desired / actual step of the stopped
    trials, world m), ``centroid_offset`` and ``lipm_to_centroid`` (from the LIPM point, m),
    ``step_error_mean`` / ``step_error_max`` (desired-to-actual over all trials with a
    touchdown, m) and the ``outcomes.*`` counts.
    """
    results, lipm_point = region.results, region.lipm_point
    stopped = [r for r in results if r.outcome == "stopped"]
    cells = ev.capture_cells(results, lipm_point, region.n, region.span)
    off_grid = sum(
        ev.grid_cell(r.actual_step, lipm_point, region.n, region.span) is None for r in stopped
    )
    out: dict[str, Any] = {
        "capture_points": len(stopped),
        "capture_points_actual": len(cells),
        "stopped_off_grid": int(off_grid),
        "trials": len(results),
        "step_error_mean": ev.step_error_mean(results),
        "step_error_max": ev.step_error_max(results),
    }
    for o in OUTCOMES:
        out[f"outcomes.{o}"] = sum(r.outcome == o for r in results)
    if stopped:
        centroid = np.mean([r.desired_step for r in stopped], axis=0)
        out["centroid"] = centroid.tolist()
        out["centroid_offset"] = (centroid - lipm_point).tolist()
        out["lipm_to_centroid"] = float(np.linalg.norm(centroid - lipm_point))
        landed = np.array([r.actual_step for r in stopped if np.all(np.isfinite(r.actual_step))])
        if len(landed):
            actual = landed.mean(axis=0)
            out["centroid_actual"] = actual.tolist()
            out["lipm_to_centroid_actual"] = float(np.linalg.norm(actual - lipm_point))
    return out


def region_rows(region: CaptureRegion, **lead: float) -> list[dict[str, Any]]:
    """One table row per offset trial, in the order of ``region.results``.

    ``lead`` (e.g. the push's direction) first, then the offset, outcome, stopping error (J/kg),
    desired and actual step (world m).
    """
    return [
        {
            **lead,
            "dx": dx,
            "dy": dy,
            "outcome": r.outcome,
            "stopping_error": r.stopping_error,
            "desired_x": r.desired_step[0],
            "desired_y": r.desired_step[1],
            "actual_x": r.actual_step[0],
            "actual_y": r.actual_step[1],
        }
        for (dx, dy), r in zip(region.offsets, region.results, strict=True)
    ]


def counts_line(summary: dict[str, Any]) -> str:
    """``17 capture pts (12 at actual steps), step error 0.021 m`` from :func:`region_summary`."""
    err = summary["step_error_mean"]
    return (
        f"{summary['capture_points']} capture pts ({summary['capture_points_actual']} at actual "
        f"steps), step error " + (f"{err:.3f} m" if np.isfinite(err) else "n/a")
    )
