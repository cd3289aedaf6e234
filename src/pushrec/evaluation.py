"""Measures over sets of trials.

Stop counts, mean and median squared stopping error, desired-to-actual step errors, capture
regions (at the desired and at the actual step locations), paired tests (exact McNemar).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.stats import binomtest

from pushrec.records import TrialResult


def stopped(results: Sequence[TrialResult]) -> int:
    """How many trials ended in a Stopped State."""
    return sum(r.outcome == "stopped" for r in results)


def mse_stopping_error(results: Sequence[TrialResult]) -> float:
    """Mean over trials of E² (J²/kg²), E the stopping error of Eq. 1, as the paper's §V-A.

    Trials that never reached a stopping stance (a fall before touchdown) have no stopping
    error and are left out; :func:`no_stance` counts them.
    """
    e = np.array([r.stopping_error for r in results], dtype=float)
    e = e[np.isfinite(e)]
    return float(np.mean(e**2)) if len(e) else float("nan")


def no_stance(results: Sequence[TrialResult]) -> int:
    """Trials without a stopping stance (no touchdown)."""
    return sum(not np.isfinite(r.stopping_error) for r in results)


def median_sq_stopping_error(results: Sequence[TrialResult]) -> float:
    """Median over trials of E² (J²/kg²), trials without a stopping stance left out."""
    e = np.array([r.stopping_error for r in results], dtype=float)
    e = e[np.isfinite(e)]
    return float(np.median(e**2)) if len(e) else float("nan")


def step_errors(results: Sequence[TrialResult]) -> np.ndarray:
    """Per trial, the distance from the final desired step location to the touchdown, m.

    The desired location is the calculator's last answer (``TrialResult.desired_step``, the
    query that fixed the step); the actual one the swing sole's centre at touchdown
    (``actual_step``). NaN for a trial without either (a fall before touchdown).
    """
    out = np.full(len(results), np.nan)
    for i, r in enumerate(results):
        if np.all(np.isfinite(r.actual_step)) and np.all(np.isfinite(r.desired_step)):
            out[i] = float(np.linalg.norm(r.actual_step - r.desired_step))
    return out


def step_error_mean(results: Sequence[TrialResult]) -> float:
    """Mean distance between desired and actual step location, m (paper §VI-A)."""
    d = step_errors(results)
    d = d[np.isfinite(d)]
    return float(np.mean(d)) if len(d) else float("nan")


def step_error_max(results: Sequence[TrialResult]) -> float:
    """Largest distance between desired and actual step location, m."""
    d = step_errors(results)
    d = d[np.isfinite(d)]
    return float(np.max(d)) if len(d) else float("nan")


def grid_cell(point: np.ndarray, centre: np.ndarray, n: int, span: float) -> tuple[int, int] | None:
    """The cell of an ``n × n`` offset grid (±``span`` m around ``centre``) that holds ``point``.

    Each grid point owns the square of one grid spacing centred on it (edges go to the higher
    index); a point outside every square, or a non-finite one, has no cell (None). A 1 × 1
    grid is one cell that holds every finite point.
    """
    if not np.all(np.isfinite(point)):
        return None
    if n == 1:
        return (0, 0)
    h = 2.0 * span / (n - 1)
    rel = np.asarray(point, dtype=float)[:2] - np.asarray(centre, dtype=float)[:2]
    idx = np.floor((rel + span) / h + 0.5).astype(int)
    if np.any(idx < 0) or np.any(idx > n - 1):
        return None
    return (int(idx[0]), int(idx[1]))


def capture_cells(
    results: Sequence[TrialResult], centre: np.ndarray, n: int, span: float
) -> set[tuple[int, int]]:
    """Capture points counted at the actual step locations: cells that hold a stopped touchdown.

    A controller that lands where it likes does not earn capture points: trials that ask for
    different offsets but land in one cell count once, and a landing off the grid not at all.
    ``centre`` is the grid's centre (the LIPM capture point of the push's zero-offset trial),
    ``n`` and ``span`` the offset grid's points per axis and half-width (m).
    """
    cells = set()
    for r in results:
        if r.outcome == "stopped" and (c := grid_cell(r.actual_step, centre, n, span)) is not None:
            cells.add(c)
    return cells


def capture_centroid(offsets: np.ndarray, results: Sequence[TrialResult]) -> np.ndarray | None:
    """Centroid of the offsets whose trials stopped (the capture region), or None."""
    mask = np.array([r.outcome == "stopped" for r in results], dtype=bool)
    return offsets[mask].mean(axis=0) if mask.any() else None


TARGET_RULES = ("centroid", "reachable", "deepest")
TARGET_FALLBACKS = ("none", "least_error")


def least_error_step(
    offsets: np.ndarray, results: Sequence[TrialResult], tolerance: float
) -> np.ndarray | None:
    """The offset of the reached step that stayed up with the least stopping error, or None.

    For a push with no capture region: of the trials that ended ``stepped`` (the robot stood
    but did not reach a Stopped State) with the foot within ``tolerance`` m of the desired
    step, the one whose stopping stance came nearest to stopping (least Eq. 1 error).
    """
    errors = step_errors(results)
    best, best_e = None, np.inf
    for i, (r, e) in enumerate(zip(results, errors, strict=True)):
        if r.outcome != "stepped" or not bool(e <= tolerance):
            continue
        err = abs(float(r.stopping_error))
        if np.isfinite(err) and err < best_e:
            best, best_e = i, err
    return None if best is None else offsets[best].copy()


def nearest_to_stopping(results: Sequence[TrialResult]) -> int | None:
    """Index of the trial with the least stopping error (Eq. 1), whatever its outcome, or None.

    Trials without a stopping stance (a non-finite error) do not count; None if no trial has
    one. Where no step stops a push, this is where a step came nearest to stopping it.
    """
    errors = np.array([abs(float(r.stopping_error)) for r in results], dtype=float)
    finite = np.isfinite(errors)
    return int(np.argmin(np.where(finite, errors, np.inf))) if finite.any() else None


def capture_target(
    offsets: np.ndarray,
    results: Sequence[TrialResult],
    rule: str,
    tolerance: float,
    fallback: str = "none",
) -> np.ndarray | None:
    """The learning target of one push's capture region (an offset, m), or None if it has none.

    ``centroid``: the centroid of the offsets that stopped (paper §IV-B). ``reachable``: the
    centroid of those whose foot landed within ``tolerance`` m of the desired step (a desired
    step out of the leg's reach lands short, so the paper's centroid is pulled out of reach).
    ``deepest``: of those, the offset farthest from every other offset of the grid (a trial
    that did not stop, or landed more than ``tolerance`` away), the nearest to their centroid
    among equals: the target a small error of the learner keeps inside the region.

    ``fallback`` for a push whose rule finds nothing: ``none`` (no target: the push teaches
    nothing) or ``least_error`` (:func:`least_error_step`: the best step short of stopping).
    """
    if rule not in TARGET_RULES:
        raise ValueError(f"capture target rule {rule!r}: expected one of {', '.join(TARGET_RULES)}")
    if fallback not in TARGET_FALLBACKS:
        raise ValueError(
            f"capture target fallback {fallback!r}: expected one of {', '.join(TARGET_FALLBACKS)}"
        )
    target = _region_target(offsets, results, rule, tolerance)
    if target is None and fallback == "least_error":
        return least_error_step(offsets, results, tolerance)
    return target


def _region_target(
    offsets: np.ndarray, results: Sequence[TrialResult], rule: str, tolerance: float
) -> np.ndarray | None:
    if rule == "centroid":
        return capture_centroid(offsets, results)
    errors = step_errors(results)
    mask = np.array(
        [
            r.outcome == "stopped" and bool(e <= tolerance)
            for r, e in zip(results, errors, strict=True)
        ],
        dtype=bool,
    )
    if not mask.any():
        return None
    centroid = offsets[mask].mean(axis=0)
    if rule == "reachable" or mask.all():
        return centroid
    inside, outside = offsets[mask], offsets[~mask]
    depth = np.min(np.linalg.norm(inside[:, None, :] - outside[None, :, :], axis=2), axis=1)
    best = depth >= depth.max() - 1e-9
    near = np.linalg.norm(inside - centroid, axis=1)
    near[~best] = np.inf
    return inside[int(np.argmin(near))].copy()


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> tuple[float, int, int]:
    """Exact two-sided McNemar test of paired successes ``a`` vs ``b``.

    Returns:
        (p-value, pairs only ``a`` succeeded, pairs only ``b`` succeeded).
    """
    only_a = sum(x and not y for x, y in zip(a, b, strict=True))
    only_b = sum(y and not x for x, y in zip(a, b, strict=True))
    n = only_a + only_b
    if n == 0:
        return 1.0, 0, 0
    # Under H0 the discordant pairs split as Binomial(n, 1/2): the exact two-sided test.
    return float(binomtest(only_a, n, 0.5).pvalue), only_a, only_b
