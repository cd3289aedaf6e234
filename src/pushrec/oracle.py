"""The oracle of the off-line test: what any offset of a grid could do for each test push.

Every test push is stepped to every offset of a grid around its LIPM point. Per push: its
capture points at the desired steps (the offsets that stopped; ``oracle_stopped`` when there
is any), its capture points at the actual steps (grid cells around the LIPM point of the
push's zero-offset test trial that hold a stopped touchdown,
:func:`pushrec.evaluation.capture_cells`) and the smallest E² of any offset (J²/kg²).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from omegaconf import DictConfig

from pushrec import evaluation as ev
from pushrec.parallel import map_configured
from pushrec.protocols import offset_grid
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.sectors import Outcomes, counts
from pushrec.store import TrialStore


@dataclass
class Oracle:
    """The oracle of one test set, per push.

    Attributes:
        grid: ``"13x13 ±0.15 m"``.
        capture_points: (n,) offsets that stopped the push.
        capture_points_actual: (n,) grid cells that hold a stopped touchdown.
        best_sq_error: (n,) the smallest E² of any offset, J²/kg² (NaN: no stance at all).
        simulated: trials the sweep simulated (the rest came from the store).
    """

    grid: str
    capture_points: np.ndarray
    capture_points_actual: np.ndarray
    best_sq_error: np.ndarray
    simulated: int

    @property
    def stopped(self) -> np.ndarray:
        """(n,) whether any offset stopped the push (``oracle_stopped``)."""
        return self.capture_points > 0

    def outcomes(self) -> Outcomes:
        """As a calculator's outcomes for the sector report (with ``stopped_actual``)."""
        return Outcomes(
            stopped=self.stopped,
            sq_error=self.best_sq_error,
            flags={"stopped_actual": self.capture_points_actual > 0},
        )


def sweep_oracle(
    cfg: DictConfig,
    pushes: Sequence[PushSpec],
    lipm: Sequence[TrialResult],
    store: TrialStore | None,
    *,
    n: int,
    span: float,
    desc: str,
) -> Oracle:
    """Step every push to every offset of an ``n × n`` grid (±``span`` m).

    Args:
        cfg: the config the test runs under.
        pushes: the test set.
        lipm: each push's zero-offset (pure LIPM) trial: its LIPM point centres the cells.
        store: the results store, or None.
        n: offsets per axis.
        span: m.
        desc: the progress bar's label.
    """
    offsets = offset_grid(n, span)
    specs = [TrialSpec(push=p, offset=(float(dx), float(dy))) for p in pushes for dx, dy in offsets]
    sweep = map_configured(cfg, specs, store=store, desc=desc)
    k = len(offsets)
    blocks = [sweep.results[i * k : (i + 1) * k] for i in range(len(pushes))]
    best = np.full(len(pushes), np.nan)
    for i, b in enumerate(blocks):
        e = np.array([r.stopping_error for r in b], dtype=float)
        if np.isfinite(e).any():
            best[i] = float(np.nanmin(e**2))
    cells = [
        len(ev.capture_cells(b, r.lipm_capture_point, n, span))
        for b, r in zip(blocks, lipm, strict=True)
    ]
    return Oracle(
        grid=f"{n}x{n} ±{span:g} m",
        capture_points=np.array([ev.stopped(b) for b in blocks], dtype=int),
        capture_points_actual=np.array(cells, dtype=int),
        best_sq_error=best,
        simulated=sweep.simulated,
    )


def oracle_summary(prefix: str, oracle: Oracle, learned: Sequence[TrialResult]) -> dict[str, Any]:
    """``<prefix>.oracle.*``: pushes with a capture point, and the best E² per push.

    Pushes with a capture point at the desired (``stopped``) and at the actual steps
    (``stopped_actual``), the capture points summed over the pushes, the mean and median of
    the best E² per push (J²/kg²), and the learned stops of pushes the grid has no capture
    point for (``<prefix>.learned_beyond_oracle``).
    """
    o = oracle.outcomes()
    every = counts(o, np.ones(len(learned), dtype=bool))
    beyond = sum(r.outcome == "stopped" and not a for r, a in zip(learned, o.stopped, strict=True))
    return {
        f"{prefix}.oracle.stopped": every["stopped"],
        f"{prefix}.oracle.stopped_actual": every["stopped_actual"],
        f"{prefix}.oracle.capture_points": int(oracle.capture_points.sum()),
        f"{prefix}.oracle.capture_points_actual": int(oracle.capture_points_actual.sum()),
        f"{prefix}.oracle.mse_stopping_error": every["mse_stopping_error"],
        f"{prefix}.oracle.median_sq_stopping_error": every["median_sq_stopping_error"],
        f"{prefix}.oracle.grid": oracle.grid,
        f"{prefix}.learned_beyond_oracle": int(beyond),
        f"{prefix}.oracle.simulated": oracle.simulated,
    }
