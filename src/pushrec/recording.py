"""What a trial keeps of its ticks: the time series (on request) and the states its result needs.

:class:`TrialRecorder` sees every control tick after the controller ran; it notes the
touchdown (the first tick of the stopping stance; the pre-impact CoM state is the tick before),
the support foot's time off the floor during swings (:class:`SupportAirTime`) and, with
``record=true``, one row per tick. :meth:`TrialRecorder.result` assembles the
:class:`~pushrec.records.TrialResult` from the outcome, the control systems' reports and the
end rules' top of stance.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from pushrec import robot as rb
from pushrec.backends.base import RobotState
from pushrec.outcome import TopOfStance
from pushrec.records import Phase, StepQuery, TrialResult

STANCE_PHASES = (Phase.STANCE, Phase.DOUBLE, Phase.BRACE)


def tilt_deg(rot: np.ndarray) -> float:
    """How far a body's z axis is from vertical, degrees (0: a sole flat, a torso upright).

    One number whatever the heading: a sole that rolls onto its toe or its edge shows here.
    """
    return float(np.degrees(np.arccos(np.clip(rot[2, 2], -1.0, 1.0))))


class ControlReport(Protocol):
    """What the control systems report about themselves (read-only)."""

    @property
    def phase(self) -> Phase: ...  # noqa: D102

    @property
    def support(self) -> str: ...  # noqa: D102

    @property
    def cop(self) -> np.ndarray: ...  # noqa: D102

    @property
    def query(self) -> StepQuery | None: ...  # noqa: D102

    @property
    def decision_time(self) -> float | None: ...  # noqa: D102

    @property
    def steps(self) -> int: ...  # noqa: D102


class SupportAirTime:
    """The longest time the support foot is off the floor while the swing foot is in the air.

    Fed one control tick at a time: an interval off the floor runs from the first tick the
    support foot is out of contact to the first tick it is back, or the swing ends (touchdown:
    the phase leaves ``swing``), or the trial ends (:meth:`close`). One tick off counts as one
    control period (the time to the next tick).
    """

    def __init__(self) -> None:
        self.longest = 0.0  # s
        self._since: float | None = None  # when the current interval began

    def update(self, time: float, swing: bool, support_in_contact: bool) -> None:
        """One tick: whether the robot is in a swing and the support foot in contact."""
        if swing and not support_in_contact:
            if self._since is None:
                self._since = time
        else:
            self.close(time)

    def close(self, time: float) -> None:
        """End the current interval (if any) at ``time``."""
        if self._since is not None:
            self.longest = max(self.longest, time - self._since)
            self._since = None


class TrialRecorder:
    """Per-tick record of one trial.

    Args:
        t0: simulation time at which the trial starts, s (times are recorded from it).
        timeseries: keep one row per control tick.
        torque_limits: (12,) N·m, to record the torques as the actuators apply them.
    """

    def __init__(self, t0: float, *, timeseries: bool, torque_limits: np.ndarray) -> None:
        self.t0 = t0
        self.rows: dict[str, list[Any]] | None = {} if timeseries else None
        self.limits = torque_limits
        self.touchdown: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None
        self.handover: np.ndarray | None = None  # CoM velocity, first stance's hand-over
        self.support_air = SupportAirTime()
        self._prev: RobotState | None = None

    def tick(self, s: RobotState, control: ControlReport, tau: np.ndarray) -> None:
        """Note one control tick (after the controller chose ``tau``)."""
        if self.touchdown is None and control.phase in STANCE_PHASES:
            before = self._prev if self._prev is not None else s
            step = s.feet[control.support].pos[:2].copy()
            self.touchdown = (s.time, step, before.com.copy(), before.com_vel.copy())
        elif (
            self.handover is None
            and self.touchdown is not None
            and control.phase in (Phase.SWING, Phase.HOP)
        ):
            self.handover = s.com_vel.copy()
        swing = control.phase is Phase.SWING
        self.support_air.update(s.time, swing, s.feet[control.support].in_contact)
        if self.rows is not None:
            self._row(s, control, np.clip(tau, -self.limits, self.limits))
        self._prev = s

    def _row(self, s: RobotState, control: ControlReport, tau: np.ndarray) -> None:
        support = control.support
        row: dict[str, Any] = {
            "time": s.time - self.t0,
            "phase": str(control.phase),
            "support": support,
            **{f"com_{a}": s.com[i] for i, a in enumerate("xyz")},
            **{f"com_vel_{a}": s.com_vel[i] for i, a in enumerate("xyz")},
            **{f"ankle_{a}": s.feet[support].pos[i] for i, a in enumerate("xyz")},
            "cop_x": control.cop[0],
            "cop_y": control.cop[1],
            **{f"{side}_force": s.feet[side].normal_force for side in rb.SIDES},
            **{
                f"{side}_sole_{a}": s.feet[side].pos[i]
                for side in rb.SIDES
                for i, a in enumerate("xyz")
            },
            **{f"{side}_sole_tilt": tilt_deg(s.feet[side].rot) for side in rb.SIDES},
            "torso_tilt": tilt_deg(s.base_rot),
            **{f"tau_{n}": float(x) for n, x in zip(rb.joint_names(), tau, strict=True)},
        }
        assert self.rows is not None
        for k, v in row.items():
            self.rows.setdefault(k, []).append(v)

    def result(
        self, outcome: str, end: RobotState, control: ControlReport, top: TopOfStance
    ) -> TrialResult:
        """The trial's result, ending at state ``end`` with ``outcome``."""
        t0 = self.t0
        res = TrialResult(outcome=outcome)
        res.end_time = end.time - t0
        res.final_com_vel = end.com_vel.copy()
        res.steps = control.steps
        self.support_air.close(end.time)
        res.support_air_time = self.support_air.longest
        if control.decision_time is not None:
            res.decision_time = control.decision_time - t0
        if (q := control.query) is not None:
            res.decision = q.decision
            res.lipm_capture_point = q.decision.lipm_point.copy()
            res.offset, res.desired_step = q.offset.copy(), q.desired.copy()
        if self.touchdown is not None:
            t, step, com, com_vel = self.touchdown
            res.touchdown_time, res.actual_step = t - t0, step
            res.touchdown_com, res.touchdown_com_vel = com, com_vel
        if self.handover is not None:
            res.handover_com_vel = self.handover
        if top.state is not None:
            res.stopping_error = top.error
            res.top_of_stance_time = top.state.time - t0
            res.top_of_stance_com = top.state.com.copy()
            res.top_of_stance_com_vel = top.state.com_vel.copy()
        if self.rows is not None:
            res.timeseries = {k: np.asarray(v) for k, v in self.rows.items()}
        return res
