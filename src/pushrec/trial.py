"""One push-recovery trial: start, push, decision, capture step, stopping stance, outcome.

A :class:`Simulation` holds one backend with the robot settled in its initial Stopped State
(balancing on the right foot, the left foot raised); every trial restores that saved state, so
trials are independent and deterministic. :func:`run_trial` is a pure function of a
:class:`TrialSpec` and the config: it returns a :class:`TrialResult` and never raises for a
numerical failure of the simulation (the outcome is then ``error`` with the message); any
other exception is a bug and propagates.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from pushrec import lipm
from pushrec import robot as rb
from pushrec.backends.base import Backend, Push, RobotState
from pushrec.config import ControllerConfig, RobotConfig, TrialConfig, to_schema
from pushrec.controllers.kinematics import Kinematics
from pushrec.controllers.posture import single_leg_posture
from pushrec.controllers.stepping import SteppingControlSystem
from pushrec.controllers.stopping import StoppingControlSystem
from pushrec.learners import base as learners
from pushrec.step_location import DecisionState, StepLocationCalculator

OUTCOMES = ("stopped", "fell", "stepped", "timeout", "error")
Observer = Callable[[RobotState, "np.ndarray | None"], None]
SUPPORT, FREE = "right", "left"


class NumericalFailure(ArithmeticError):
    """The simulation failed numerically (instability flag, non-finite state, blow-up)."""


@dataclass(frozen=True)
class PushSpec:
    """A push on the torso.

    ``force`` N for ``duration`` s, horizontal, ``angle_deg`` from the forward axis
    counter-clockwise seen from above (90° pushes the robot to its left), applied at ``point``
    (torso frame, relative to the torso CoM, m).
    """

    force: float
    angle_deg: float
    duration: float
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def vector(self) -> np.ndarray:
        """The force as a world vector, N."""
        a = np.radians(self.angle_deg)
        return self.force * np.array([np.cos(a), np.sin(a), 0.0])

    @property
    def impulse(self) -> float:
        """Impulse, N·s."""
        return self.force * self.duration


@dataclass(frozen=True)
class TrialSpec:
    """Everything that distinguishes one trial from another under one config."""

    push: PushSpec
    offset: tuple[float, float] | None = None  # fixed step offset (m); None: the learner's
    learner_key: str = ""  # fingerprint of the learner when offset is None (store key)
    record: bool = False  # keep the time series


@dataclass
class TrialResult:
    """What a trial produced. Plain data: it pickles and flattens to a table row."""

    outcome: str
    message: str = ""
    stopping_error: float = float("nan")  # J/kg, min of Eq. 1 over the stopping stance
    decision: DecisionState | None = None  # the state of the query that fixed the step
    decision_time: float = float("nan")  # s, decision event
    lipm_capture_point: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    offset: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    desired_step: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    actual_step: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    touchdown_time: float = float("nan")
    # CoM state at the last control tick before the swing foot's contact (pre-impact).
    touchdown_com: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    touchdown_com_vel: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    top_of_stance_time: float = float("nan")
    top_of_stance_com: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    top_of_stance_com_vel: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    final_com_vel: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    end_time: float = float("nan")
    timeseries: dict[str, np.ndarray] | None = None

    @property
    def capture_step_duration(self) -> float:
        """Decision event to touchdown, s."""
        return self.touchdown_time - self.decision_time

    @property
    def stopping_duration(self) -> float:
        """Touchdown to the end of the trial, s."""
        return self.end_time - self.touchdown_time

    def summary(self) -> dict[str, Any]:
        """Headline numbers as JSON-ready values (world frame, m, m/s, J/kg)."""

        def vec(v: np.ndarray) -> list[float] | None:
            return None if not np.all(np.isfinite(v)) else [float(x) for x in v]

        def num(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        return {
            "outcome": self.outcome,
            "message": self.message,
            "stopping_error": num(self.stopping_error),
            "lipm_capture_point": vec(self.lipm_capture_point),
            "offset": vec(self.offset),
            "desired_step": vec(self.desired_step),
            "actual_step": vec(self.actual_step),
            "decision_com_velocity": vec(self.decision.com_vel) if self.decision else None,
            "decision_time": num(self.decision_time),
            "touchdown_time": num(self.touchdown_time),
            "top_of_stance_time": num(self.top_of_stance_time),
            "capture_step_duration": num(self.capture_step_duration),
            "stopping_duration": num(self.stopping_duration),
            "final_com_velocity": vec(self.final_com_vel),
            "end_time": num(self.end_time),
        }


class Simulation:
    """A backend with the robot settled in its initial state, ready for trials.

    Args:
        cfg: the composed config (``robot``, ``backend``, ``controller``, ``trial``,
            ``stopped``, ``step``, ``learner``).
    """

    def __init__(self, cfg: DictConfig) -> None:
        self.cfg = cfg
        self.desc = rb.describe(to_schema(cfg.robot, RobotConfig))
        self.ctrl = ctrl = to_schema(cfg.controller, ControllerConfig)
        self.kin = Kinematics(self.desc)
        self.backend: Backend = instantiate(cfg.backend, _partial_=True)(robot=self.desc)
        dt = self.backend.timestep
        self.decimation = round(1.0 / (ctrl.control_hz * dt))
        if self.decimation < 1 or abs(self.decimation * dt * ctrl.control_hz - 1.0) > 1e-6:
            raise ValueError(
                f"controller.control_hz={ctrl.control_hz} does not divide the physics rate "
                f"1/backend.timestep={1.0 / dt:g} Hz into a whole number of steps"
            )
        self.trial_cfg = to_schema(cfg.trial, TrialConfig)
        self.lipm_height = float(cfg.measures.lipm_height)
        self._torso_com = np.asarray(self.desc.link(rb.TORSO).com, dtype=float)
        self.thresholds = lipm.StoppedThresholds(**OmegaConf.to_container(cfg.stopped))  # type: ignore[arg-type]
        self.learner = learners.build(cfg.learner)
        self.initial = self._settle()

    def _calculator(self, offset: tuple[float, float] | None) -> StepLocationCalculator:
        st = self.cfg.step
        fixed = offset if offset is not None else st.offset
        return StepLocationCalculator(
            learner=self.learner,
            fixed_offset=None if fixed is None else np.asarray(fixed, dtype=float),
            query=st.query,
            predict=st.predict,
            freeze=st.freeze,
            gravity=self.ctrl.gravity,
        )

    def stepping_system(self, offset: tuple[float, float] | None) -> SteppingControlSystem:
        """A fresh Stepping Control System for one trial (``offset``: a fixed step offset)."""
        hold = np.array([0.0, 0.0, self.cfg.trial.lift_height]) + self._hold_xy
        return SteppingControlSystem(
            self.ctrl, self.kin, self._calculator(offset), support=SUPPORT, hold=hold
        )

    def _settle(self) -> np.ndarray:
        tr = self.cfg.trial
        base, quat, q = single_leg_posture(
            self.kin, support=SUPPORT, com_height=tr.com_height, lift_height=tr.lift_height
        )
        self.backend.set_configuration(base, quat, q)
        self._hold_xy = np.zeros(3)
        self._hold_xy[:2] = self.backend.state().feet[FREE].pos[:2]
        ctrl = self.stepping_system((0.0, 0.0))
        for _ in range(round(tr.settle_time * self.ctrl.control_hz)):
            s = self.backend.state()
            self.backend.step(ctrl(s, self.backend.dynamics()), self.decimation)
        s = self.backend.state()
        if not lipm.StoppedStateMonitor.instantaneous(s, SUPPORT, self.thresholds):
            raise RuntimeError(
                "the robot did not settle into a Stopped State on one foot after "
                f"trial.settle_time={tr.settle_time} s "
                f"(CoM speed {np.linalg.norm(s.com_vel):.3g} m/s)"
            )
        self._t0 = self.backend.time
        return self.backend.snapshot()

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

    def run(self, spec: TrialSpec, observer: Observer | None = None) -> TrialResult:
        """Simulate one trial; ``observer(state, desired_step)`` sees every control tick.

        A numerical failure of the simulation (:class:`NumericalFailure`: a simulator
        instability flag, a non-finite state, a blow-up; or a singular solve) ends the trial as
        ``error`` with its message, and the simulator is then rebuilt and settled afresh, since
        a simulator is not trusted after a blow-up (a NaN can corrupt PyBullet's broadphase).
        Any other exception is a bug, not a data point: it propagates with its traceback.
        """
        try:
            return self._run(spec, observer)
        except (NumericalFailure, np.linalg.LinAlgError, FloatingPointError) as exc:
            msg = f"{type(exc).__name__}: {exc}"
            self._rebuild()
            return TrialResult(outcome="error", message=msg + "\n" + traceback.format_exc(limit=3))

    def _rebuild(self) -> None:
        """A fresh backend, settled again (deterministic: the same initial state)."""
        self.backend.close()
        self.backend = instantiate(self.cfg.backend, _partial_=True)(robot=self.desc)
        self.initial = self._settle()

    def _run(self, spec: TrialSpec, observer: Observer | None) -> TrialResult:
        tr = self.trial_cfg
        be = self.backend
        be.restore(self.initial)
        t0 = be.time
        push = spec.push
        if push.force > 0:
            point = np.asarray(self.desc.link(rb.TORSO).com) + np.asarray(push.point, dtype=float)
            be.schedule_push(Push(push.vector, point, t0 + tr.push_start, push.duration))
        stepping = self.stepping_system(spec.offset)
        stopping: StoppingControlSystem | None = None
        top = lipm.TopOfStance(height=self.lipm_height, gravity=self.ctrl.gravity)
        monitor = lipm.StoppedStateMonitor(self.thresholds)
        rec: dict[str, list[Any]] | None = {} if spec.record else None
        res = TrialResult(outcome="timeout")
        support = SUPPORT
        t_end = t0 + tr.duration
        prev: RobotState | None = None
        while True:
            s = be.state()
            if not (np.all(np.isfinite(s.com)) and np.all(np.isfinite(s.com_vel))):
                raise NumericalFailure(f"non-finite state at t = {s.time - t0:.3f} s")
            if be.unstable():
                raise NumericalFailure(f"simulator instability: {be.warnings()}")
            speed = float(np.linalg.norm(s.com_vel))
            if speed > tr.max_com_speed:
                raise NumericalFailure(
                    f"numerically unstable: CoM speed {speed:.2f} m/s exceeds "
                    f"trial.max_com_speed={tr.max_com_speed} m/s"
                )
            if lipm.has_fallen(s, tr.fall_com_height) or (
                tr.fall_torso_height is not None
                and s.base_pos[2] + float(s.base_rot[2] @ self._torso_com) < tr.fall_torso_height
            ):
                res.outcome = "fell"
                break
            if stopping is not None:
                top.update(s, support)
                trailing = s.feet[stopping.trailing]
                lifted = stopping.liftoff_time is not None
                late = s.time - stopping.t0 > self.ctrl.stopping.liftoff_timeout
                if trailing.normal_force > self.ctrl.swing.touchdown_force and (lifted or late):
                    res.outcome = "stepped"
                    break
                if monitor.update(s, support):
                    res.outcome = "stopped"
                    break
            if s.time >= t_end - 1e-9:
                if stepping.decision_time is None and monitor.instantaneous(
                    s, support, self.thresholds
                ):
                    res.outcome = "stopped"  # never needed a step
                break
            dyn = be.dynamics()
            if stopping is None:
                tau = stepping(s, dyn)
                if stepping.touched_down:
                    support = FREE
                    stopping = StoppingControlSystem(self.ctrl, self.kin, support=support, state=s)
                    res.touchdown_time = s.time - t0
                    res.actual_step = s.feet[FREE].pos[:2].copy()
                    before = prev if prev is not None else s
                    res.touchdown_com = before.com.copy()
                    res.touchdown_com_vel = before.com_vel.copy()
                    top.update(s, support)
                    tau = stopping(s, dyn)
                cop = stepping.cop
            else:
                tau = stopping(s, dyn)
                cop = stopping.cop
            if rec is not None:
                applied = np.clip(tau, -be.torque_limits, be.torque_limits)
                self._record(
                    rec,
                    s.time - t0,
                    s,
                    "stopping" if stopping else stepping.phase,
                    support,
                    cop,
                    applied,
                )
            if observer is not None:
                observer(s, stepping.query.desired if stepping.query else None)
            prev = s
            be.step(tau, self.decimation)
        s_end = be.state()
        res.end_time = s_end.time - t0
        res.final_com_vel = s_end.com_vel.copy()
        if stepping.decision_time is not None:
            res.decision_time = stepping.decision_time - t0
        if stepping.query is not None:
            q = stepping.query
            res.decision = q.decision
            res.lipm_capture_point = q.decision.lipm_point.copy()
            res.offset, res.desired_step = q.offset.copy(), q.desired.copy()
        if top.state is not None:
            res.stopping_error = top.error
            res.top_of_stance_time = top.state.time - t0
            res.top_of_stance_com = top.state.com.copy()
            res.top_of_stance_com_vel = top.state.com_vel.copy()
        if rec is not None:
            res.timeseries = {k: np.asarray(v) for k, v in rec.items()}
        return res

    @staticmethod
    def _record(
        rec: dict[str, list[Any]],
        t: float,
        s: RobotState,
        phase: str,
        support: str,
        cop: np.ndarray,
        tau: np.ndarray,
    ) -> None:
        row: dict[str, Any] = {
            "time": t,
            "phase": phase,
            "support": support,
            **{f"com_{a}": s.com[i] for i, a in enumerate("xyz")},
            **{f"com_vel_{a}": s.com_vel[i] for i, a in enumerate("xyz")},
            **{f"ankle_{a}": s.feet[support].pos[i] for i, a in enumerate("xyz")},
            "cop_x": cop[0],
            "cop_y": cop[1],
            **{f"{side}_force": s.feet[side].normal_force for side in rb.SIDES},
            **{
                f"{side}_sole_{a}": s.feet[side].pos[i]
                for side in rb.SIDES
                for i, a in enumerate("xyz")
            },
            **{f"tau_{n}": float(x) for n, x in zip(rb.joint_names(), tau, strict=True)},
        }
        for k, v in row.items():
            rec.setdefault(k, []).append(v)
