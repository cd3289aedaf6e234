"""The paper's on-line update signal (§IV-C, Eqs. 3–4), shared by every on-line learner.

After a trial that stopped there is no update. After a failure — a fall, or ``stepped`` (the
trailing foot came down: one-step capture failed, so it is a failure too) — the desired change
of the offset is ``ΔV = K · δ`` with ``δ = E_stopping · ẋ_final`` (Eq. 3–4): the top-of-stance
stopping error times the final horizontal CoM velocity, the direction in which the robot fell
away from its support foot. A failure without a stopping stance (a fall before touchdown) has no
stopping error and gives no update.

``max_correction`` (m, optional) caps ``|ΔV|``. The paper's rule has no cap, but ``δ`` is a
stopping error (J/kg) times a speed (m/s), so a hard fall can ask for metres of offset in one
update (far beyond any step the robot can take), and the memory then diverges there.
"""

from __future__ import annotations

import numpy as np

from pushrec.records import FAILURES, TrialResult


def correction(
    result: TrialResult, gain: float, max_correction: float | None = None
) -> np.ndarray | None:
    """ΔV (2,), m, for one trial (at most ``max_correction`` long), or None for no update."""
    if result.outcome not in FAILURES or result.decision is None:
        return None
    e = float(result.stopping_error)
    v = np.asarray(result.final_com_vel[:2], dtype=float)
    if not (np.isfinite(e) and np.all(np.isfinite(v))):
        return None
    dv = gain * e * v
    size = float(np.hypot(dv[0], dv[1]))
    if max_correction is not None and size > max_correction:
        dv *= max_correction / size
    return dv
