"""The backend-neutral interface between simulators and everything else.

A backend owns one simulator instance of the robot of :mod:`pushrec.robot`. Controllers,
the step-location calculator, learners and measures see only :class:`RobotState` and
:class:`Dynamics`; they never import a simulator.

Conventions: world frame x forward, y left, z up, the floor at z = 0; SI units. Generalized
velocities are ``v = [6 floating-base dofs, 12 joints in robot.joint_names() order]``; the base
dofs may use any convention as long as ``Dynamics`` is consistent within itself.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from pushrec import robot as rb

N_BASE = 6  # unactuated floating-base dofs at the front of v


@dataclass(frozen=True)
class FootState:
    """One foot: its sole-centre frame, its velocity and its contact with the floor."""

    pos: np.ndarray  # (3,) sole centre, world, m
    rot: np.ndarray  # (3, 3) foot orientation, columns = foot axes in world
    lin_vel: np.ndarray  # (3,) sole centre velocity, m/s
    ang_vel: np.ndarray  # (3,) world, rad/s
    normal_force: float  # N, total normal force from the floor (0 when airborne)
    cop: np.ndarray  # (3,) centre of pressure on the floor, world (sole centre when airborne)

    @property
    def in_contact(self) -> bool:
        """Whether the floor pushes on this foot at all."""
        return self.normal_force > 0.0

    @classmethod
    def of(
        cls,
        pos: np.ndarray,
        rot: np.ndarray,
        lin_vel: np.ndarray,
        ang_vel: np.ndarray,
        normal_force: float,
        cop: np.ndarray,
    ) -> FootState:
        """``FootState(...)`` by position, for the backends' state read at every tick.

        The same object, built without the frozen dataclass's ``object.__setattr__`` per field
        (a third of the time).
        """
        self = object.__new__(cls)
        d = self.__dict__
        d["pos"], d["rot"], d["lin_vel"], d["ang_vel"] = pos, rot, lin_vel, ang_vel
        d["normal_force"], d["cop"] = normal_force, cop
        return self


@dataclass(frozen=True)
class RobotState:
    """Everything a controller or a measure may know about the robot at one instant."""

    time: float  # s
    com: np.ndarray  # (3,) centre of mass, world, m
    com_vel: np.ndarray  # (3,) m/s
    com_acc: np.ndarray  # (3,) m/s², over the last control period
    angmom: np.ndarray  # (3,) angular momentum about the CoM, kg·m²/s
    angmom_rate: np.ndarray  # (3,) its rate over the last control period, N·m
    base_pos: np.ndarray  # (3,) torso frame origin (hip centre), world
    base_rot: np.ndarray  # (3, 3) torso orientation
    base_lin_vel: np.ndarray  # (3,) world
    base_ang_vel: np.ndarray  # (3,) world
    q: np.ndarray  # (12,) joint positions, rad, robot.joint_names() order
    qd: np.ndarray  # (12,) joint velocities, rad/s
    feet: dict[str, FootState]  # "left", "right"
    other_contact: bool  # a body other than the feet touches the floor

    @classmethod
    def of(
        cls,
        time: float,
        com: np.ndarray,
        com_vel: np.ndarray,
        com_acc: np.ndarray,
        angmom: np.ndarray,
        angmom_rate: np.ndarray,
        base_pos: np.ndarray,
        base_rot: np.ndarray,
        base_lin_vel: np.ndarray,
        base_ang_vel: np.ndarray,
        q: np.ndarray,
        qd: np.ndarray,
        feet: dict[str, FootState],
        other_contact: bool,
    ) -> RobotState:
        """``RobotState(...)`` by position, built as :meth:`FootState.of` builds a foot."""
        self = object.__new__(cls)
        d = self.__dict__
        d["time"], d["com"], d["com_vel"], d["com_acc"] = time, com, com_vel, com_acc
        d["angmom"], d["angmom_rate"] = angmom, angmom_rate
        d["base_pos"], d["base_rot"] = base_pos, base_rot
        d["base_lin_vel"], d["base_ang_vel"] = base_lin_vel, base_ang_vel
        d["q"], d["qd"], d["feet"], d["other_contact"] = q, qd, feet, other_contact
        return self


@dataclass(frozen=True)
class Dynamics:
    """Equations of motion ``M v̇ + h = Sᵀτ + Σ Jᵀ λ`` at the current state."""

    mass_matrix: np.ndarray  # (nv, nv)
    bias: np.ndarray  # (nv,) Coriolis, centrifugal, gravity and passive forces (h)
    foot_jac: dict[str, np.ndarray]  # (6, nv) at the sole centre: linear rows, then angular
    foot_jacdot_v: dict[str, np.ndarray]  # (6,) J̇ v at the sole centre
    total_mass: float  # kg


@dataclass(frozen=True)
class Push:
    """An external force on the torso over a time window (the only external force allowed)."""

    force: np.ndarray  # (3,) world, N
    point: np.ndarray  # (3,) application point in the torso frame, m
    start: float  # s
    duration: float  # s


@runtime_checkable
class Backend(Protocol):
    """What a simulator must offer."""

    @property
    def timestep(self) -> float:
        """Physics step, s."""
        ...

    @property
    def time(self) -> float:
        """Simulated time, s."""
        ...

    @property
    def torque_limits(self) -> np.ndarray:
        """(12,) actuator limits, N·m, in joint order."""
        ...

    def set_configuration(self, base_pos: np.ndarray, base_quat: np.ndarray, q: np.ndarray) -> None:
        """Place the robot at rest in a configuration (initialisation only); time = 0."""
        ...

    def snapshot(self) -> np.ndarray:
        """Full simulator state, for :meth:`restore`."""
        ...

    def restore(self, snap: np.ndarray) -> None:
        """Return to a snapshot; removes any scheduled push."""
        ...

    def checkpoint(self) -> object | None:
        """An exact copy of the simulator mid-trial, for :meth:`resume`; None if it has none.

        Unlike :meth:`snapshot`, resuming from it must give, step for step, the floats the
        simulator would have given had it gone on (every solver cache and derived quantity
        included), so that a trial may start from a copy of another's common beginning.
        """
        ...

    def resume(self, point: object) -> None:
        """Return to a :meth:`checkpoint`'s state exactly (the push it had scheduled too)."""
        ...

    def schedule_push(self, push: Push | None) -> None:
        """Apply ``push`` during its window only (``None`` clears it)."""
        ...

    def state(self) -> RobotState:
        """The robot's state now."""
        ...

    def dynamics(self) -> Dynamics:
        """The equations of motion now."""
        ...

    def step(self, torques: np.ndarray, n: int) -> None:
        """Hold joint torques (clipped to the actuator limits) for ``n`` physics steps."""
        ...

    def warnings(self) -> dict[str, int]:
        """Simulator warnings raised so far, by name (empty when none)."""
        ...

    def unstable(self) -> bool:
        """Whether the simulator flagged a numerical instability so far (cheap, per tick)."""
        ...

    def render(
        self,
        *,
        width: int,
        height: int,
        markers: list[dict[str, object]],
        camera: dict[str, Any],
    ) -> np.ndarray:
        """An RGB frame (height, width, 3) of the robot now, with marker shapes drawn.

        ``camera``: ``lookat`` (3,), ``distance`` (m), ``azimuth`` and ``elevation`` (deg).
        """
        ...

    def close(self) -> None:
        """Release the simulator."""
        ...


class SimulatorClock:
    """What every backend shares: the physics step counter, torque limits, the push window.

    A backend calls ``super().__init__`` with its robot and timestep, counts its physics steps
    in ``steps`` and asks :meth:`push_active` at each one. ``physics_step_hook`` (None by
    default) is called after every physics step with the step's start time, s: an observer of
    the simulator's own data (the test suite's physics audit). Setting it changes nothing of
    the trial: the backend steps one physics step at a time then, which is the same
    computation (``mj_step(m, d, n)`` is ``n`` calls of one step), and holds the torques and
    the push's wrench exactly as it does without it.

    Args:
        robot: the robot description (its actuator limits).
        timestep: physics step, s.
    """

    def __init__(self, robot: rb.RobotDescription, timestep: float) -> None:
        self._limits = robot.torque_limits()
        self._dt = float(timestep)
        self.steps = 0
        self._push: Push | None = None
        self._push_steps = (0, 0)
        self.physics_step_hook: Callable[[float], None] | None = None

    @property
    def timestep(self) -> float:
        """Physics step, s."""
        return self._dt

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self.steps * self._dt

    @property
    def torque_limits(self) -> np.ndarray:
        """(12,) actuator torque limits, N·m, in joint order."""
        return self._limits.copy()

    def clip(self, torques: np.ndarray) -> np.ndarray:
        """Torques clipped to the actuator limits."""
        return np.clip(torques, -self._limits, self._limits)

    def schedule_push(self, push: Push | None) -> None:
        """Apply ``push`` during [start, start + duration), aligned to physics steps."""
        self._push = push
        if push is not None:
            start = round(push.start / self._dt)
            self._push_steps = (start, start + round(push.duration / self._dt))

    def push_active(self, step: int) -> bool:
        """Whether the push acts during physics step number ``step``."""
        return self._push is not None and self._push_steps[0] <= step < self._push_steps[1]
