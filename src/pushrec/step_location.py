"""Desired Step Location Calculator: the LIPM capture point plus a learned or fixed offset.

The Stepping Control System queries it at the decision event and, in ``continuous`` mode, at
every control tick of the swing until ``freeze`` seconds before the planned touchdown. With
``predict: touchdown`` the LIPM point is propagated to the planned touchdown time under the
current support CoP (``ξ(t_td) = p + (ξ − p)·e^{ω (t_td − t)}``): a model prediction, not a look
into the simulator's future. A hop's query (``flight_time`` > 0) ends its prediction with a
ballistic flight instead (:func:`~pushrec.lipm.capture_point_after_flight`): in the air no CoP
acts, and the CoM keeps its takeoff velocity.

Offsets (fixed or learned) are those of a step from the right foot, the support of every
first step; a follow-up step from the left foot (``trial.max_steps`` > 1) queries the mirror
image of its decision state and mirrors the offset back
(:meth:`~pushrec.records.DecisionState.as_right_support`).
"""

from __future__ import annotations

import math

import numpy as np

from pushrec import lipm
from pushrec.backends.base import RobotState
from pushrec.config import ConfigError
from pushrec.learners.base import Learner
from pushrec.records import DecisionState, StepQuery


class StepLocationCalculator:
    """LIPM capture point + offset.

    Args:
        learner: source of the offset (``None`` with ``fixed_offset`` set).
        fixed_offset: a constant offset (dx, dy), m, for grid sweeps; overrides the learner.
        query: ``once`` (at the decision event) or ``continuous`` (every tick until frozen).
        predict: ``none`` (instantaneous capture point) or ``touchdown`` (propagated).
        freeze: s before the planned touchdown after which the answer no longer changes.
        gravity: m/s².
        follow_up: the offset of the steps after the first (``trial.max_steps`` > 1):
            ``learner`` (the same source as the first step's) or ``lipm`` (zero).
    """

    QUERY_MODES = ("once", "continuous")
    PREDICT_MODES = ("none", "touchdown")
    FOLLOW_UP_MODES = ("learner", "lipm")

    def __init__(
        self,
        *,
        learner: Learner | None,
        fixed_offset: np.ndarray | None,
        query: str,
        predict: str,
        freeze: float,
        gravity: float,
        follow_up: str = "learner",
    ) -> None:
        if query not in self.QUERY_MODES:
            raise ConfigError(f"step.query={query!r}; expected one of {self.QUERY_MODES}")
        if predict not in self.PREDICT_MODES:
            raise ConfigError(f"step.predict={predict!r}; expected one of {self.PREDICT_MODES}")
        if follow_up not in self.FOLLOW_UP_MODES:
            raise ConfigError(
                f"step.follow_up={follow_up!r}; expected one of {self.FOLLOW_UP_MODES}"
            )
        self.follow_up = follow_up
        if learner is None and fixed_offset is None:
            raise ValueError("give a learner or a fixed offset")
        self.learner = learner
        self.fixed_offset = None if fixed_offset is None else np.asarray(fixed_offset, dtype=float)
        self.query_mode = query
        self.predict = predict
        self.freeze = freeze
        self.gravity = gravity

    def accepts_query(self, *, first: bool, time_to_touchdown: float) -> bool:
        """Whether the Stepping Control System should (re)query now."""
        if first:
            return True
        return self.query_mode == "continuous" and time_to_touchdown > self.freeze

    def decision_state(
        self,
        state: RobotState,
        *,
        support: str,
        cop: np.ndarray,
        time_to_touchdown: float,
        step_index: int = 1,
        flight_time: float = 0.0,
    ) -> DecisionState:
        """The state a query sees, with its LIPM capture point.

        ``flight_time``: the last part of ``time_to_touchdown`` that is a flight (a hop's), in
        which the prediction is ballistic.
        """
        foot = state.feet[support]
        height = max(float(state.com[2] - foot.pos[2]), 0.1)
        xi = lipm.capture_point(state.com[:2], state.com_vel[:2], height, self.gravity)
        if self.predict == "touchdown" and flight_time > 0.0:
            flight = min(flight_time, max(time_to_touchdown, 0.0))
            xi = lipm.capture_point_after_flight(
                state.com[:2],
                state.com_vel[:2],
                cop,
                height,
                self.gravity,
                stance_time=time_to_touchdown - flight,
                flight_time=flight,
            )
        elif self.predict == "touchdown":
            w = lipm.omega(height, self.gravity)
            xi = cop + (xi - cop) * math.exp(w * max(time_to_touchdown, 0.0))
        rot = foot.rot
        return DecisionState(
            time=state.time,
            com=state.com.copy(),
            com_vel=state.com_vel.copy(),
            support_pos=foot.pos.copy(),
            support_yaw=math.atan2(rot[1, 0], rot[0, 0]),
            cop=np.asarray(cop, dtype=float).copy(),
            time_to_touchdown=time_to_touchdown,
            lipm_point=xi,
            support_side=support,
            step_index=step_index,
        )

    def __call__(self, decision: DecisionState) -> StepQuery:
        """The desired step location for a decision state."""
        if decision.step_index > 1 and self.follow_up == "lipm":
            off = np.zeros(2)
        else:
            # Offsets are those of a step from the right foot (every first step is); a
            # follow-up step from the left foot asks about its mirror image and mirrors back.
            seen = decision.as_right_support()
            if self.fixed_offset is not None:
                off = self.fixed_offset.copy()
            else:
                assert self.learner is not None
                off = np.asarray(self.learner.offset(seen), dtype=float)
            if seen is not decision:
                off = decision.reflect(off)
        return StepQuery(decision=decision, offset=off, desired=decision.lipm_point + off)
