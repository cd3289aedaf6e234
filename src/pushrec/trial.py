"""One push-recovery trial: the loop, check → control → record → step.

A :class:`Simulation` holds one backend with the robot settled in its initial Stopped State
(balancing on the right foot, the left foot raised); every trial restores that saved state, so
trials are independent and deterministic. :meth:`Simulation.run` is a pure function of a
:class:`~pushrec.records.TrialSpec`, the learner and the config. Each control tick the end
rules (:mod:`pushrec.outcome`) look at the state and the phase the control systems report
(:mod:`pushrec.controllers.capture`), the controller chooses torques, the recorder
(:mod:`pushrec.recording`) keeps what the result needs, and the backend steps.
"""

from __future__ import annotations

import copy
import math
import traceback
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig

from pushrec import robot as rb
from pushrec.backends.base import Backend, Push, RobotState
from pushrec.config import (
    ConfigError,
    ControllerConfig,
    RobotConfig,
    StoppedConfig,
    TrialConfig,
    to_schema,
)
from pushrec.controllers.capture import CaptureStep
from pushrec.controllers.kinematics import Kinematics
from pushrec.controllers.posture import single_leg_posture
from pushrec.learners.base import Learner, NoOffset
from pushrec.outcome import EndRules, NumericalFailure, StoppedStateMonitor
from pushrec.recording import TrialRecorder
from pushrec.records import TrialResult, TrialSpec
from pushrec.step_location import StepLocationCalculator

Observer = Callable[[RobotState, "np.ndarray | None"], None]
SUPPORT, FREE = "right", "left"


class Simulation:
    """A backend with the robot settled in its initial state, ready for trials.

    Args:
        cfg: the composed config (``robot``, ``backend``, ``controller``, ``trial``,
            ``stopped``, ``measures``, ``step``).
        checkpoints: start each trial from an exact copy of the part every trial shares,
            up to the push (:meth:`_before_push`), where the backend can copy itself exactly;
            False: simulate every trial from the settled state. The results are the same.
    """

    def __init__(self, cfg: DictConfig, *, checkpoints: bool = True) -> None:
        self.cfg = cfg
        self.checkpoints = checkpoints
        self._prefixes: dict[bool, _BeforePush | None] = {}
        self.desc = rb.describe(to_schema(cfg.robot, RobotConfig))
        self.ctrl = ctrl = to_schema(cfg.controller, ControllerConfig)
        self.kin = Kinematics(self.desc)
        self.trial_cfg = to_schema(cfg.trial, TrialConfig)
        self.stopped = to_schema(cfg.stopped, StoppedConfig)
        self.backend: Backend = instantiate(cfg.backend, _partial_=True)(robot=self.desc)
        dt = self.backend.timestep
        self.decimation = round(1.0 / (ctrl.control_hz * dt))
        if self.decimation < 1 or abs(self.decimation * dt * ctrl.control_hz - 1.0) > 1e-6:
            raise ConfigError(
                f"controller.control_hz={ctrl.control_hz} does not divide the physics rate "
                f"1/backend.timestep={1.0 / dt:g} Hz into a whole number of steps"
            )
        self.initial = self._settle()

    def calculator(
        self, offset: tuple[float, float] | None, learner: Learner | None
    ) -> StepLocationCalculator:
        """The Desired Step Location Calculator of one trial.

        Its offset is the fixed ``offset``, or the ``learner``'s; without either (and without
        ``step.offset``) the step goes to the LIPM point itself.
        """
        st = self.cfg.step
        fixed = offset if offset is not None else st.offset
        return StepLocationCalculator(
            learner=learner if learner is not None else NoOffset(),
            fixed_offset=None if fixed is None else np.asarray(fixed, dtype=float),
            query=st.query,
            predict=st.predict,
            freeze=st.freeze,
            gravity=self.ctrl.gravity,
            follow_up=st.follow_up,
        )

    def control_systems(
        self, offset: tuple[float, float] | None, learner: Learner | None
    ) -> CaptureStep:
        """Fresh control systems for one trial, with :meth:`calculator`'s calculator."""
        return self._capture_step(self.calculator(offset, learner))

    def _capture_step(self, calculator: StepLocationCalculator) -> CaptureStep:
        hold = np.array([0.0, 0.0, self.trial_cfg.lift_height]) + self._hold_xy
        return CaptureStep(
            self.ctrl,
            self.kin,
            calculator,
            support=SUPPORT,
            hold=hold,
            max_steps=self.trial_cfg.max_steps,
        )

    def _settle(self) -> np.ndarray:
        tr = self.trial_cfg
        base, quat, q = single_leg_posture(
            self.kin, support=SUPPORT, com_height=tr.com_height, lift_height=tr.lift_height
        )
        self.backend.set_configuration(base, quat, q)
        self._hold_xy = np.zeros(3)
        self._hold_xy[:2] = self.backend.state().feet[FREE].pos[:2]
        control = self.control_systems((0.0, 0.0), None)
        for _ in range(round(tr.settle_time * self.ctrl.control_hz)):
            s = self.backend.state()
            self.backend.step(control(s, self.backend.dynamics()), self.decimation)
        s = self.backend.state()
        if not StoppedStateMonitor.instantaneous(s, SUPPORT, self.stopped):
            raise RuntimeError(
                "the robot did not settle into a Stopped State on one foot after "
                f"trial.settle_time={tr.settle_time} s "
                f"(CoM speed {np.linalg.norm(s.com_vel):.3g} m/s)"
            )
        self._t0 = self.backend.time
        return self.backend.snapshot()

    @property
    def control_period(self) -> float:
        """Seconds between control ticks."""
        return self.decimation * self.backend.timestep

    @property
    def t0(self) -> float:
        """Simulation time at which every trial starts, s."""
        return self._t0

    def close(self) -> None:
        """Release the backend."""
        self.backend.close()

    def initial_state(self) -> RobotState:
        """The settled state every trial starts from."""
        self.backend.restore(self.initial)
        return self.backend.state()

    def run(
        self,
        spec: TrialSpec,
        *,
        learner: Learner | None = None,
        observer: Observer | None = None,
    ) -> TrialResult:
        """Simulate one trial; ``observer(state, desired_step)`` sees every control tick.

        ``learner`` chooses the step offset when ``spec.offset`` (and ``step.offset``) is None;
        no learner is pure LIPM (a zero offset).
        A numerical failure of the simulation (:class:`~pushrec.outcome.NumericalFailure`: a
        simulator instability flag, a non-finite state, a blow-up; or a singular solve) ends
        the trial as ``error`` with its message; the next trial's ``restore`` returns the
        simulator to exactly the settled state (MuJoCo's warning counters included; PyBullet in
        a freshly built world), so nothing of the blow-up reaches it. Any other exception is a
        bug, not a data point: it propagates.
        """
        try:
            return self._run(spec, learner, observer)
        except (NumericalFailure, np.linalg.LinAlgError, FloatingPointError) as exc:
            msg = f"{type(exc).__name__}: {exc}"
            return TrialResult(outcome="error", message=msg + "\n" + traceback.format_exc(limit=3))

    def _begin(self, record: bool, control: CaptureStep) -> _Trial:
        """A trial at its start: the settled state restored, nothing recorded yet."""
        be = self.backend
        be.restore(self.initial)
        rules = EndRules(
            self.trial_cfg,
            self.stopped,
            lipm_height=float(self.cfg.measures.lipm_height),
            gravity=self.ctrl.gravity,
            torso_com=np.asarray(self.desc.link(rb.TORSO).com),
            t_end=be.time + self.trial_cfg.duration,
        )
        recorder = TrialRecorder(be.time, timeseries=record, torque_limits=be.torque_limits)
        return _Trial(control, rules, recorder, tick=0)

    def _before_push(self, record: bool) -> _BeforePush | None:
        """Every trial's common beginning, up to the control tick in which the push starts.

        Until then no trial differs from another: the push has not acted and the calculator
        (the only part that knows the offset or the learner) has not been asked. It is run
        once, with a placeholder calculator, and kept as the backend's exact
        :meth:`~pushrec.backends.base.Backend.checkpoint` and a copy of the trial's objects;
        each trial then starts from a copy of it, its own calculator put in the placeholder's
        place, and gives the floats it would have given from the settled state. None when the
        backend has no exact checkpoints.
        """
        if record not in self._prefixes:
            placeholder = self.calculator((0.0, 0.0), None)
            control = self._capture_step(placeholder)
            trial = self._begin(record, control)
            push_tick = math.floor(self.trial_cfg.push_start / self.control_period + 1e-9)
            ended = self._ticks(trial, None, stop_tick=push_tick)
            point = self.backend.checkpoint()
            usable = ended is None and control.decision_time is None and point is not None
            memo = self._shared()
            memo[id(placeholder)] = placeholder  # kept as it is: each trial puts its own there
            self._prefixes[record] = (
                _BeforePush(point, copy.deepcopy(trial, memo), placeholder) if usable else None
            )
        return self._prefixes[record]

    def _shared(self) -> dict[int, object]:
        """A deep-copy memo that shares what a trial never changes (its configs, kinematics)."""
        keep = (self.ctrl, self.kin, self.trial_cfg, self.stopped, self.desc)
        return {id(x): x for x in keep}

    def _run(
        self, spec: TrialSpec, learner: Learner | None, observer: Observer | None
    ) -> TrialResult:
        be, tr = self.backend, self.trial_cfg
        start = self._before_push(spec.record) if observer is None and self.checkpoints else None
        if start is None:
            trial = self._begin(spec.record, self.control_systems(spec.offset, learner))
        else:
            be.resume(start.point)
            memo = self._shared()
            memo[id(start.placeholder)] = self.calculator(spec.offset, learner)
            trial = copy.deepcopy(start.trial, memo)
        t0 = trial.recorder.t0
        if spec.push.force > 0:
            point = np.asarray(self.desc.link(rb.TORSO).com) + np.asarray(spec.push.point)
            be.schedule_push(Push(spec.push.vector, point, t0 + tr.push_start, spec.push.duration))
        result = self._ticks(trial, observer)
        assert result is not None
        return result

    def _ticks(
        self, trial: _Trial, observer: Observer | None, stop_tick: int | None = None
    ) -> TrialResult | None:
        """Control ticks until an end rule fires (its result) or ``stop_tick`` (None)."""
        be, control, rules, recorder = self.backend, trial.control, trial.rules, trial.recorder
        while trial.tick != stop_tick:
            s = be.state()
            warnings = be.warnings() if be.unstable() else None
            outcome = rules.check(
                s,
                phase=control.phase,
                support=control.support,
                warnings=warnings,
                final=control.final_stance,
            )
            if outcome is not None:
                return recorder.result(outcome, s, control, rules.top)
            tau = control(s, be.dynamics())
            recorder.tick(s, control, tau)
            if observer is not None:
                q = control.current_query
                observer(s, q.desired if q else None)
            be.step(tau, self.decimation)
            trial.tick += 1
        return None


@dataclass
class _Trial:
    """A trial under way: its control systems, end rules, recorder and control ticks done."""

    control: CaptureStep
    rules: EndRules
    recorder: TrialRecorder
    tick: int


@dataclass(frozen=True)
class _BeforePush:
    """:meth:`Simulation._before_push`: the backend's checkpoint and the trial's objects."""

    point: object
    trial: _Trial
    placeholder: StepLocationCalculator
