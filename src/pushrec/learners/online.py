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

``learn_from`` says what a trial of more than one step (``trial.max_steps`` > 1) teaches the
memory, which answers for the first step only. ``outcome`` (the paper's rule read literally):
the trial's outcome, so a first step that needed a follow-up but ended ``stopped`` teaches
nothing, and a fall after follow-ups pairs the first stance's stopping error with the last
step's final velocity. ``first_step``: the first step's own result: a first stance that handed
over to a follow-up step failed, and ``δ = E_stopping · ẋ_handover``, its stopping error times
the CoM velocity when it gave up (:attr:`~pushrec.records.TrialResult.handover_com_vel`).
``single_step``: a trial whose first stance handed over teaches nothing (whatever happened next
may be the follow-up steps' doing); one that ended in its first stance teaches as the paper's.
A one-step trial is the same under all three.

``anti_windup`` (m, optional) stops the learned offset from running away where the leg cannot
follow it. A desired step beyond the leg's reach lands short, the push still fails, and Eq. 4
asks for more of the same offset after every such failure: on the paper's stream the memory
grew offsets of 0.3–0.4 m sideways for 200–300 N pushes at 315°–330°, which stopped with none
(README, "On-line learning"). With ``anti_windup`` the update starts from the step the foot took
instead (back-calculation, as for an integrator whose actuator saturates): when the foot landed
more than ``anti_windup`` from the desired step, ΔV also takes back the part of the shortfall
beyond it, so that the offset the learner asks for next is the one realised plus Eq. 4's change.
"""

from __future__ import annotations

import math

import numpy as np

from pushrec.config import ConfigError
from pushrec.records import FAILURES, TrialResult

LEARN_FROM = ("outcome", "first_step", "single_step")


def check_learn_from(value: str) -> None:
    """A clear error for a bad ``learner.learn_from``."""
    if value not in LEARN_FROM:
        raise ConfigError(
            f"learner.learn_from={value!r}: expected one of {', '.join(LEARN_FROM)} ('outcome': "
            "the trial's outcome; 'first_step': a first stance that handed over failed; "
            "'single_step': a trial that handed over teaches nothing)"
        )


def check_anti_windup(value: float | None) -> None:
    """A clear error for a bad ``learner.anti_windup`` (a distance, m, or null for off)."""
    ok = isinstance(value, int | float) and math.isfinite(value) and value >= 0.0
    if value is not None and not ok:
        raise ConfigError(
            f"learner.anti_windup={value!r}: expected null (off: the paper's rule) or a finite "
            "number of metres >= 0"
        )


def correction(
    result: TrialResult,
    gain: float,
    max_correction: float | None = None,
    anti_windup: float | None = None,
    learn_from: str = "outcome",
) -> np.ndarray | None:
    """ΔV (2,), m, for one trial, or None for no update.

    Eq. 4's change is at most ``max_correction`` long; with ``anti_windup`` the shortfall of
    the actual step beyond that distance from the desired step is taken back as well.
    ``learn_from``: see the module docstring.
    """
    handed_over = bool(np.all(np.isfinite(result.handover_com_vel[:2])))
    if learn_from == "single_step" and handed_over:
        return None
    if learn_from == "first_step" and handed_over:
        v = np.asarray(result.handover_com_vel[:2], dtype=float)
    elif result.outcome in FAILURES:
        v = np.asarray(result.final_com_vel[:2], dtype=float)
    else:
        return None
    if result.decision is None:
        return None
    e = float(result.stopping_error)
    if not (np.isfinite(e) and np.all(np.isfinite(v))):
        return None
    dv = gain * e * v
    size = float(np.hypot(dv[0], dv[1]))
    if max_correction is not None and size > max_correction:
        dv *= max_correction / size
    if anti_windup is not None:
        short = np.asarray(result.desired_step, dtype=float) - np.asarray(
            result.actual_step, dtype=float
        )
        miss = float(np.hypot(short[0], short[1]))
        if np.isfinite(miss) and miss > anti_windup:
            dv = dv - short * (1.0 - anti_windup / miss)
    return dv
