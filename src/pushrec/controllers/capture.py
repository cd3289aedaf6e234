"""The control systems of one trial, in sequence: π_step until touchdown, then π_stop.

π_stop stands on the foot the step landed on (``lands_on``): the free foot, or after a hop
(:mod:`~pushrec.controllers.hop`) the support foot itself, the free foot still raised.

With ``max_steps`` > 1 the sequence may go on: when the stopping stance reports that it cannot
stop the robot (:meth:`~pushrec.controllers.stopping.StoppingControlSystem.needs_step`), a new
π_step swings the trailing foot from where it is (its decision event at once, the calculator
queried again from the new support foot), then a new π_stop, up to ``max_steps`` capture steps.
The stance after a follow-up step is π_stop again (``controller.stopping.next_step.stance=single``,
the trailing foot lifted) or the stance on both feet of
:mod:`~pushrec.controllers.double_stance` (``double``: the trailing foot stays down), or, with
``auto``, the one the capture point at touchdown asks for: both feet where the two soles hold it
and the new one alone does not (:func:`~pushrec.controllers.double_stance.holds_capture_point`).

Both classes come from config (``controller.stepping._target_``, ``controller.stopping._target_``),
so a new stepping or stopping controller is one module plus one YAML file. What the trial
needs to know of them — the phase, the support side, the CoP, the step query and the decision
time — they report here; nothing else of their insides is read from outside.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from hydra.utils import get_class

from pushrec.backends.base import Dynamics, RobotState
from pushrec.config import ControllerConfig
from pushrec.controllers.double_stance import holds_capture_point
from pushrec.controllers.kinematics import Kinematics
from pushrec.records import Phase, StepQuery
from pushrec.step_location import StepLocationCalculator


class CaptureStep:
    """A Stepping Control System handing over to a Stopping Control System at touchdown.

    Args:
        cfg: controller config (``stepping._target_`` and ``stopping._target_`` name the
            classes: ``(cfg, kin, calculator, *, support, hold)`` and
            ``(cfg, kin, *, support, state, yaw)``: the stopping stance keeps the torso
            heading the stepping controller had at touchdown).
        kin: the robot's kinematics.
        calculator: the Desired Step Location Calculator.
        support: side of the support foot at the start.
        hold: (3,) where the free sole is held before the decision event, world, m.
        max_steps: capture steps the robot may take (1: the paper's one-step trial). A
            follow-up stepping controller is built with ``yaw`` (the stance's heading),
            ``decide_at_once=True`` and ``step_index``; a stopping controller needs
            ``needs_step(state)``.
    """

    def __init__(
        self,
        cfg: ControllerConfig,
        kin: Kinematics,
        calculator: StepLocationCalculator,
        *,
        support: str,
        hold: np.ndarray,
        max_steps: int = 1,
    ) -> None:
        self.cfg, self.kin = cfg, kin
        self.calculator = calculator
        self.max_steps = max_steps
        self.stepping = get_class(cfg.stepping._target_)(
            cfg, kin, calculator, support=support, hold=hold
        )
        self.first = self.stepping  # the first capture step (its query is the trial's)
        self.stopping: Any = None
        self.steps = 0  # capture steps that have touched down

    @property
    def _active(self) -> Any:
        """Whichever control system runs now."""
        return self.stepping if self.stopping is None else self.stopping

    @property
    def phase(self) -> Phase:
        """The phase of the control system that runs now."""
        return self._active.phase

    @property
    def support(self) -> str:
        """The side of the support foot now."""
        return self._active.support

    @property
    def cop(self) -> np.ndarray:
        """The CoP commanded at the last tick, world, m."""
        return self._active.cop

    @property
    def query(self) -> StepQuery | None:
        """The first capture step's last answer of the calculator (None before its decision)."""
        return self.first.query

    @property
    def current_query(self) -> StepQuery | None:
        """The last answer for the step under way or last taken (a follow-up step's too)."""
        return self.stepping.query

    @property
    def decision_time(self) -> float | None:
        """Simulation time of the first decision event, s (None before it)."""
        return self.first.decision_time

    @property
    def final_stance(self) -> bool:
        """Whether no further capture step may follow the current one."""
        return self.steps >= self.max_steps

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        if self.stopping is not None and not self.final_stance and self.stopping.needs_step(state):
            self.stepping = get_class(self.cfg.stepping._target_)(
                self.cfg,
                self.kin,
                self.calculator,
                support=self.stopping.support,
                hold=state.feet[self.stopping.trailing].pos.copy(),
                yaw=self.stopping.yaw,
                decide_at_once=True,
                step_index=self.steps + 1,
            )
            self.stopping = None
        if self.stopping is None:
            tau = self.stepping(state, dyn)
            if not self.stepping.touched_down:
                return tau
            self.steps += 1
            nxt = self.cfg.stopping.next_step
            double = self.steps > 1 and (
                nxt.stance == "double"
                or (
                    nxt.stance == "auto"
                    and holds_capture_point(
                        self.cfg, self.kin, state, self.stepping.lands_on, nxt.auto_margin
                    )
                )
            )
            self.stopping = get_class(
                nxt.double._target_ if double else self.cfg.stopping._target_
            )(
                self.cfg,
                self.kin,
                support=self.stepping.lands_on,
                state=state,
                yaw=self.stepping.heading,
                final=self.final_stance,
            )
        return self.stopping(state, dyn)
