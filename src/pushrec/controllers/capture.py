"""The control systems of one trial, in sequence: π_step until touchdown, then π_stop.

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
    """

    def __init__(
        self,
        cfg: ControllerConfig,
        kin: Kinematics,
        calculator: StepLocationCalculator,
        *,
        support: str,
        hold: np.ndarray,
    ) -> None:
        self.cfg, self.kin = cfg, kin
        self.stepping = get_class(cfg.stepping._target_)(
            cfg, kin, calculator, support=support, hold=hold
        )
        self.stopping: Any = None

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
        """The last answer of the step-location calculator (None before the decision event)."""
        return self.stepping.query

    @property
    def decision_time(self) -> float | None:
        """Simulation time of the decision event, s (None before it)."""
        return self.stepping.decision_time

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        if self.stopping is None:
            tau = self.stepping(state, dyn)
            if not self.stepping.touched_down:
                return tau
            self.stopping = get_class(self.cfg.stopping._target_)(
                self.cfg,
                self.kin,
                support=self.stepping.free,
                state=state,
                yaw=self.stepping.heading,
            )
        return self.stopping(state, dyn)
