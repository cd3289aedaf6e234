"""Measures over sets of trials.

Stop counts, mean squared stopping error, capture regions, paired tests (exact McNemar).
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


def step_error_mean(results: Sequence[TrialResult]) -> float:
    """Mean distance between desired and actual step location, m (paper §VI-A)."""
    d = [
        float(np.linalg.norm(r.actual_step - r.desired_step))
        for r in results
        if np.all(np.isfinite(r.actual_step)) and np.all(np.isfinite(r.desired_step))
    ]
    return float(np.mean(d)) if d else float("nan")


def capture_centroid(offsets: np.ndarray, results: Sequence[TrialResult]) -> np.ndarray | None:
    """Centroid of the offsets whose trials stopped (the capture region), or None."""
    mask = np.array([r.outcome == "stopped" for r in results], dtype=bool)
    return offsets[mask].mean(axis=0) if mask.any() else None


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
