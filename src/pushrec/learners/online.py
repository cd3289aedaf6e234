"""The paper's on-line update signal (§IV-C, Eqs. 3–4), shared by every on-line learner.

After a trial that stopped there is no update. After a failure — a fall, or ``stepped`` (the
trailing foot came down: one-step capture failed, so it is a failure too) — the desired change
of the offset is ``ΔV = K · δ`` with ``δ = E_stopping · ẋ_final`` (Eq. 3–4): the top-of-stance
stopping error times the final horizontal CoM velocity, the direction in which the robot fell
away from its support foot. A failure without a stopping stance (a fall before touchdown) has no
stopping error and gives no update.
"""

from __future__ import annotations

import numpy as np

from pushrec.trial import TrialResult

FAILURES = ("fell", "stepped", "timeout")


def correction(result: TrialResult, gain: float) -> np.ndarray | None:
    """ΔV (2,), m, for one trial, or None when the rule gives no update."""
    if result.outcome not in FAILURES or result.decision is None:
        return None
    e = float(result.stopping_error)
    v = np.asarray(result.final_com_vel[:2], dtype=float)
    if not (np.isfinite(e) and np.all(np.isfinite(v))):
        return None
    return gain * e * v
