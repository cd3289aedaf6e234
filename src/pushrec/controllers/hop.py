"""A hop on the support foot: the capture step for a push toward the support side.

Such a push sends the capture point beyond the support sole's far edge, where the free foot
can land only by crossing in front of the support leg; on this robot the crossing sweep rolls
the support sole off the floor before the step lands (README, *A hop toward the stance side*).
A hop lands the *support* foot there instead, the free foot staying raised:

1. push-off, ``push_time`` s: the support foot's floor wrench of the balance law with the CoM
   accelerating upward at ``push_acc`` (a normal force of about m(g + a)), the CoP on the DCM
   law clamped to the sole, the free foot held; the calculator is queried (in ``continuous``
   mode) with the time left to the planned landing, so the learner's offset applies as to any
   step (with ``predict_flight``: the time to the planned floor contact, the flight's part of
   it predicted ballistic, :func:`~pushrec.lipm.capture_point_after_flight`);
2. flight, ``flight_time`` s planned: no contact is assumed. The support sole follows a path
   to the calculator's last answer (a minimum-jerk move over the whole flight sideways, up to
   ``clearance`` above the floor by ``rise_fraction`` of it and from ``down_fraction`` down to
   ``depth`` below the floor), the free leg's joints held by a PD at the pose that raises its
   sole ``free_lift`` (so that it stays clear of the floor in the landing); the joint
   accelerations that give the sole's acceleration follow from the floating-base equations of
   motion (the base is ballistic), and :func:`~pushrec.controllers.wholebody.flight_torques`
   turns them into torques, which the actuators clip to their limits as always;
3. landing: once the sole carries ``swing.touchdown_force`` while its path descends (from
   ``down_fraction`` of the flight on: a sole that scuffs the floor on the way up, as on
   PyBullet's contact model, has not landed), the hop has touched down and the stopping stance
   takes over on the same foot (the raised free foot is its trailing foot).

Only joint torques and the floor's contact move the robot: the flight is a real flight.
"""

from __future__ import annotations

import numpy as np

from pushrec.backends.base import Dynamics, FootState, RobotState
from pushrec.config import ControllerConfig, HopConfig
from pushrec.controllers.balance import dcm_cop
from pushrec.controllers.kinematics import Kinematics
from pushrec.controllers.swing import Quintic, foot_task_acc
from pushrec.controllers.wholebody import _LEG0, N_BASE, flight_torques, single_support
from pushrec.records import StepQuery
from pushrec.step_location import StepLocationCalculator

_CONTACT_SAMPLES = 201  # samples of the descent searched for the planned floor contact


def flight_leg_qdd(dyn: Dynamics, side: str, sole_acc: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Joint accelerations of leg ``side`` that give its sole ``sole_acc`` with no contact.

    Without contact ``v̇_b = −M_bb⁻¹ (h_b + M_ba q̈)``, so the sole's acceleration
    ``J v̇ + J̇v`` is ``(J_a − J_b M_bb⁻¹ M_ba) q̈ + J̇v − J_b M_bb⁻¹ h_b``: linear in q̈. The
    other joints keep their entries of ``qdd``; the leg's six are solved for (least squares).

    Args:
        dyn: the equations of motion now.
        side: the leg whose sole is steered.
        sole_acc: (6,) desired sole acceleration (linear, angular; world).
        qdd: (12,) joint accelerations; the other leg's entries are used as given.

    Returns:
        (12,) ``qdd`` with the leg's six entries solved.
    """
    m, h, nb = dyn.mass_matrix, dyn.bias, N_BASE
    jac = dyn.foot_jac[side]
    jb = jac[:, :nb]
    base_inv = np.linalg.solve(m[:nb, :nb], np.column_stack([m[:nb, nb:], h[:nb]]))
    eff = jac[:, nb:] - jb @ base_inv[:, :-1]
    drift = dyn.foot_jacdot_v[side] - jb @ base_inv[:, -1]
    leg = slice(_LEG0[side] - nb, _LEG0[side] - nb + 6)
    out = np.asarray(qdd, dtype=float).copy()
    out[leg] = 0.0
    rhs = sole_acc - drift - eff @ out
    out[leg] = np.linalg.lstsq(eff[:, leg], rhs, rcond=1e-6)[0]
    return out


class Hop:
    """The push-off, flight and landing of one hop (module docstring).

    Args:
        cfg: controller config (``stepping.hop`` and the gains it borrows).
        kin: the robot's kinematics.
        calculator: the Desired Step Location Calculator of the step.
        state: the state at the tick the hop starts.
        support: side of the foot that hops.
        hold: (3,) where the free sole is held during the push-off, world, m.
        yaw: the heading kept, rad.
        query: the calculator's last answer before the hop (kept if no new query is allowed).
        step_index: which capture step of the trial this is.
    """

    def __init__(
        self,
        cfg: ControllerConfig,
        kin: Kinematics,
        calculator: StepLocationCalculator,
        *,
        state: RobotState,
        support: str,
        hold: np.ndarray,
        yaw: float,
        query: StepQuery,
        step_index: int,
    ) -> None:
        self.cfg, self.kin, self.calculator = cfg, kin, calculator
        self.hop: HopConfig = cfg.stepping.hop
        self.support = support
        self.free = "left" if support == "right" else "right"
        self.hold, self.yaw = hold, yaw
        self.query = query
        self.step_index = step_index
        self.start = state.time
        self.takeoff: float | None = None  # when the flight began (the push-off's end)
        self.touchdown_time: float | None = None
        self.cop = np.zeros(2)
        self._q_hold = self._raised_free_leg(state, self.hop.free_lift)  # held in the flight
        self._xy: Quintic | None = None
        self._rise: Quintic | None = None
        self._down: Quintic | None = None
        self._contact_sample: int | None = None
        self.flight_time = self.hop.flight_time  # s, planned; fixed at takeoff

    def _raised_free_leg(self, state: RobotState, lift: float) -> np.ndarray:
        """The joint posture with the free sole ``lift`` m higher relative to the torso, level.

        The flight's joint PD holds the free leg there, so that the free foot stays clear of
        the floor when the body drops into the landing (0: the posture at the hop's start).
        """
        if lift <= 0.0:
            return state.q.copy()
        try:
            return self.kin.raised_sole(state, self.free, lift, self.yaw)
        except ValueError:
            return state.q.copy()

    @property
    def landing_time(self) -> float:
        """The planned end of the flight path, s."""
        return self.start + self.hop.push_time + self.flight_time

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        if self.takeoff is None and state.time - self.start >= self.hop.push_time - 1e-9:
            self._plan_flight(state)
        if self.takeoff is None:
            return self._push_off(state, dyn)
        sole = state.feet[self.support]
        if (
            self.touchdown_time is None
            and state.time - self.takeoff >= self.hop.down_fraction * self.flight_time - 1e-9
            and sole.normal_force > self.cfg.swing.touchdown_force
        ):
            self.touchdown_time = state.time
        return self._flight(state, dyn)

    def _push_off(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        cfg, hop = self.cfg, self.hop
        sole = state.feet[self.support]
        cop, _ = dcm_cop(
            state,
            support=self.support,
            target_xy=sole.pos[:2],
            gain=cfg.stepping.balance_cop_gain,
            foot_half=self.kin.foot_half,
            margin=cfg.balance.cop_margin,
            gravity=cfg.gravity,
        )
        self.cop = cop
        self._update_flight_time(sole)
        ttd = self.landing_time - state.time
        if self.calculator.accepts_query(first=False, time_to_touchdown=ttd):
            flight = 0.0
            if hop.predict_flight:
                # To the planned floor contact, the flight's part of it ballistic.
                flight = self._contact_after_takeoff
                ttd = self.start + hop.push_time + flight - state.time
            decision = self.calculator.decision_state(
                state,
                support=self.support,
                cop=cop,
                time_to_touchdown=ttd,
                step_index=self.step_index,
                flight_time=flight,
            )
            self.query = self.calculator(decision)
        # The balance law's height PD, ``z̈ = kp (h* − h) − kd ż``, set to give push_acc.
        b = cfg.balance
        height = float(state.com[2] - sole.pos[2])
        target = height + (hop.push_acc + b.height_kd * float(state.com_vel[2])) / b.height_kp
        free = state.feet[self.free]
        zero = np.zeros(3)
        free_acc = foot_task_acc(
            free, pos=self.hold, vel=zero, acc=zero, yaw=self.yaw, gains=cfg.stepping.foot
        )
        return single_support(
            state,
            dyn,
            support=self.support,
            cop_xy=cop,
            com_height=target,
            yaw=self.yaw,
            free_acc=free_acc,
            gains=b,
            gravity=cfg.gravity,
        )

    def _update_flight_time(self, sole: FootState) -> None:
        """The planned flight's length for the calculator's last answer (until takeoff).

        ``flight_time``, plus ``flight_time_forward`` s per metre the sole must travel forward
        (along the heading): the support hip's pitch drives that travel, and in a short flight
        it asks for several times its torque limit (the sole then scuffs along the floor).
        """
        hop = self.hop
        travel = np.asarray(self.query.desired, dtype=float) - sole.pos[:2]
        forward = float(travel[0] * np.cos(self.yaw) + travel[1] * np.sin(self.yaw))
        self.flight_time = hop.flight_time + hop.flight_time_forward * max(forward, 0.0)

    def _plan_flight(self, state: RobotState) -> None:
        t0 = state.time
        sole = state.feet[self.support]
        self._update_flight_time(sole)
        self.takeoff = t0
        self._xy = Quintic.plan(
            t0, t0 + self.flight_time, sole.pos[:2], sole.lin_vel[:2], np.zeros(2),
            self.target,
        )  # fmt: skip
        self._rise, self._down = _height_path(
            self.hop, t0, float(sole.pos[2]), sole.lin_vel[2:], self.flight_time
        )

    @property
    def _contact_after_takeoff(self) -> float:
        """When the planned height path (from rest) reaches the floor after takeoff, s.

        The path's shape scales with the flight's length, so the sample of its descent at
        which it meets the floor is found once and read off for the planned flight.
        """
        hop = self.hop
        if self._contact_sample is None:
            _, down = _height_path(hop, 0.0, 0.0, np.zeros(1), hop.flight_time)
            ts = np.linspace(down.t0, down.t1, _CONTACT_SAMPLES)
            heights = np.array([_values(down, t)[0][0] for t in ts])
            self._contact_sample = int(np.argmax(heights <= 0.0))
        descent = np.linspace(
            hop.down_fraction * self.flight_time, self.flight_time, _CONTACT_SAMPLES
        )
        return float(descent[self._contact_sample])

    @property
    def target(self) -> np.ndarray:
        """Where the sole lands: the calculator's last answer (world xy, m)."""
        return self.query.desired

    def path(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The sole's planned position, velocity and acceleration at ``t`` (world)."""
        assert self._xy is not None and self._rise is not None and self._down is not None
        x, v, a = _values(self._xy, t)
        z, vz, az = _values(self._rise if t < self._down.t0 else self._down, t)
        return np.array(x + z), np.array(v + vz), np.array(a + az)

    def _flight(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        cfg, hop = self.cfg, self.hop
        pos, vel, acc = self.path(state.time)
        sole_acc = foot_task_acc(
            state.feet[self.support], pos=pos, vel=vel, acc=acc, yaw=self.yaw,
            gains=cfg.stepping.foot,
        )  # fmt: skip
        qdd = hop.hold_kp * (self._q_hold - state.q) - hop.hold_kd * state.qd
        return flight_torques(dyn, flight_leg_qdd(dyn, self.support, sole_acc, qdd))


def _height_path(
    hop: HopConfig, t0: float, z0: float, vz0: np.ndarray, flight_time: float
) -> tuple[Quintic, Quintic]:
    """The sole's height in a flight from ``t0``: up to ``clearance``, then down below the floor."""
    t1 = t0 + flight_time
    rise = Quintic.plan(
        t0, t0 + hop.rise_fraction * flight_time, np.array([z0]), vz0, np.zeros(1),
        np.array([z0 + hop.clearance]),
    )  # fmt: skip
    down = t0 + hop.down_fraction * flight_time
    x, v, a = _values(rise, down)
    return rise, Quintic.plan(down, t1, np.array(x), np.array(v), np.array(a), [z0 - hop.depth])


def _values(path: Quintic, t: float) -> tuple[list[float], list[float], list[float]]:
    """A segment's values at ``t``, held at its end (zero velocity and acceleration) after it."""
    if t >= path.t1:
        x, _, _ = path.values(path.t1)
        zero = [0.0] * len(x)
        return x, zero, list(zero)
    return path.values(t)
