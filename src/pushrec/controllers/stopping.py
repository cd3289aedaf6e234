"""Stopping Control System π_stop (paper §II, assumption A2).

After touchdown the new support foot modulates its Centre of Pressure with the LIPM
capture-point law to bring the CoM to rest over it, while the trailing leg moves to the pose
that raises its sole straight up by ``lift_height`` (solved once, by inverse kinematics at
touchdown, and tracked as a joint-space task: the trailing leg is often near straight at
touchdown, where a Cartesian task is ill-posed). The pose is relative to the torso, so the
lifted foot is carried along with it, and crossed legs stay crossed. It never steps again:
whether that suffices is what a trial measures.

If the new support foot leaves the floor for ``brace_after`` seconds (it bounced off, or the
robot tips over its edge), the stance is lost: the controller braces, holding the joint
posture it had when the foot left with a joint PD through the contact-free equations of
motion, rather than asking the floor for a wrench it cannot give (which drives the legs
bang-bang at their torque limits while the robot falls).

:meth:`StoppingControlSystem.needs_step` says when the stance cannot stop the robot: the LIPM
capture point is more than ``next_step.margin`` beyond the CoP's reach on the sole (the CoP law
can no longer bring it back). In a trial that allows more than one step (``trial.max_steps``)
the robot then steps again. (The trailing foot grazing the floor is no reason to: the stance
lifts it again, and the end rules judge the last stance allowed.)
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pushrec import lipm
from pushrec import robot as rb
from pushrec.backends.base import Dynamics, RobotState
from pushrec.config import ControllerConfig
from pushrec.controllers.balance import _dcm_cop, gain_vector
from pushrec.controllers.kinematics import Kinematics
from pushrec.controllers.swing import Quintic
from pushrec.controllers.wholebody import (
    _LEG0,
    _reachable_com_height,
    _single_support,
    eom_args,
    flight_torques,
    solved,
)
from pushrec.records import Phase


class StoppingControlSystem:
    """CoP modulation on the new support foot; trailing foot lifted.

    Args:
        cfg: controller config.
        kin: the robot's kinematics.
        support: side of the new support foot.
        state: the state at touchdown.
        yaw: heading the torso and feet keep, rad.
        final: whether this is the last stance the trial allows (``trial.max_steps``); one that
            may still hand over lifts the trailing sole by ``next_step.lift_height`` in
            ``next_step.lift_time`` instead (each where set).
    """

    def __init__(
        self,
        cfg: ControllerConfig,
        kin: Kinematics,
        *,
        support: str,
        state: RobotState,
        yaw: float = 0.0,
        final: bool = True,
    ) -> None:
        self.cfg = cfg
        self.kin = kin
        self.support = support
        self.trailing = "left" if support == "right" else "right"
        self.yaw = yaw
        self.t0 = state.time
        sp = cfg.stopping
        names = rb.joint_names()
        self._idx = [names.index(f"{self.trailing}_{j}") for j in rb.JOINT_TYPES]
        self._leg = slice(self._idx[0], self._idx[-1] + 1)  # the trailing leg's joints, in order
        assert list(range(12))[self._leg] == self._idx
        q0 = state.q[self._idx].copy()
        nxt = sp.next_step
        height = sp.lift_height if final or nxt.lift_height is None else nxt.lift_height
        lift_time = sp.lift_time if final or nxt.lift_time is None else nxt.lift_time
        goal = self._lifted_pose(state, height)
        lo, hi = kin.joint_ranges[self._idx].T
        goal = np.clip(goal, lo + sp.joint_limit_margin, hi - sp.joint_limit_margin)
        self._path = Quintic.plan(self.t0, self.t0 + lift_time, q0, np.zeros(6), np.zeros(6), goal)
        self.cop = np.zeros(2)
        self._brace = BraceRule(sp.brace_after, state.q)
        self._path_values = np.empty((3, 6))  # the lift path now (a buffer)
        # What the compiled stance law reads from the config, in its order.
        half = kin.foot_half - cfg.balance.cop_margin
        self._cop_args = np.array([sp.cop_gain, half[0], half[1]], dtype=float)
        self._height_args = np.array([sp.com_height, cfg.balance.reach * kin.leg_length])
        self._gains = gain_vector(cfg.balance, sp.cmp)
        self._solve_args = np.array(
            [cfg.balance.contact_damping, float(cfg.balance.regularization) ** 2]
        )

    @property
    def brace_time(self) -> float | None:
        """When the stance was given up (the support foot lost), if it was."""
        return self._brace.time

    @property
    def phase(self) -> Phase:
        """``stance``, or ``brace`` once the new support foot has been lost."""
        return Phase.STANCE if self.brace_time is None else Phase.BRACE

    def _lifted_pose(self, state: RobotState, lift: float) -> np.ndarray:
        """Trailing-leg joint angles with its sole ``lift`` m higher, level, same torso pose."""
        try:
            q = self.kin.raised_sole(state, self.trailing, lift, self.yaw)
        except ValueError:
            # Out of reach (a very long step): fold the knee instead.
            q = state.q.copy()
            q[self._idx[3]] += 2.0 * np.arcsin(min(1.0, lift / self.kin.leg_length))
        return q[self._idx]

    def _stance_lost(self, state: RobotState) -> bool:
        """Whether the support foot has been off the floor for ``brace_after`` s (latched)."""
        return self._brace.lost(state, state.feet[self.support].in_contact)

    def needs_step(self, state: RobotState) -> bool:
        """Whether this stance cannot stop the robot and another step should be taken.

        True ``next_step.after`` s after touchdown or later, while the stance holds, when the
        LIPM capture point ξ lies more than ``next_step.margin`` outside the CoP's range on the
        sole (in the sole's frame).
        """
        nxt = self.cfg.stopping.next_step
        if self.brace_time is not None or state.time - self.t0 < nxt.after - 1e-9:
            return False
        foot = state.feet[self.support]
        height = max(float(state.com[2] - foot.pos[2]), 0.1)
        xi = lipm.capture_point(state.com[:2], state.com_vel[:2], height, self.cfg.gravity)
        rel = foot.rot[:2, :2].T @ (xi - foot.pos[:2])
        reach = self.kin.foot_half - self.cfg.balance.cop_margin + nxt.margin
        return bool(abs(rel[0]) > reach[0] or abs(rel[1]) > reach[1])

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick.

        One compiled call (:func:`_stance_torques`): the CoP law about the sole centre, the
        CoM height the support leg reaches, the trailing leg's joint PD about its lift path,
        and the balance law with the whole-body solve.
        """
        cfg, sp = self.cfg, self.cfg.stopping
        if self._stance_lost(state):
            qdd = sp.brace_kp * (self._brace.posture - state.q) - sp.brace_kd * state.qd
            return flight_torques(dyn, qdd)
        support = state.feet[self.support]
        path = self._path_values
        self._path.values_into(state.time, path)
        tau, cop = np.empty(12), np.empty(2)
        ok = _stance_torques(
            state.com,
            state.com_vel,
            state.base_ang_vel,
            state.base_rot,
            state.base_pos,
            state.q,
            state.qd,
            support.pos,
            support.rot,
            support.lin_vel,
            support.ang_vel,
            self._cop_args,
            self.kin.hip_offset[self.support],
            self._height_args,
            path,
            self._leg.start,
            self.yaw,
            sp.joint_kp,
            sp.joint_kd,
            self._gains,
            *eom_args(dyn, self.support, self.trailing),
            _LEG0[self.support],
            _LEG0[self.trailing],
            self._solve_args,
            float(dyn.total_mass),
            cfg.gravity,
            tau,
            cop,
        )
        tau = solved(ok, tau)
        self.cop = cop
        return tau


class BraceRule:
    """When a stance is lost: its feet off the floor for ``after`` s (latched).

    Args:
        after: s off the floor that give the stance up (``stopping.brace_after``).
        q: the joint posture at touchdown (replaced by the one the feet last left the floor
            with, which the brace holds).
    """

    def __init__(self, after: float, q: np.ndarray) -> None:
        self.after = after
        self.time: float | None = None  # when the stance was given up, if it was
        self.posture = q.copy()
        self._off_since: float | None = None  # when the feet last left the floor

    def lost(self, state: RobotState, on_floor: bool) -> bool:
        """Add one sample (``on_floor``: the stance's feet touch it); True once lost."""
        if self.time is None:
            if on_floor:
                self._off_since = None
            elif self._off_since is None:
                self._off_since = state.time
                self.posture = state.q.copy()
            if self._off_since is not None and state.time - self._off_since >= self.after - 1e-9:
                self.time = state.time
        return self.time is not None


@njit(cache=True)
def _stance_torques(
    com: np.ndarray,
    com_vel: np.ndarray,
    base_ang_vel: np.ndarray,
    base_rot: np.ndarray,
    base_pos: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    foot_pos: np.ndarray,
    foot_rot: np.ndarray,
    foot_lin_vel: np.ndarray,
    foot_ang_vel: np.ndarray,
    cop_args: np.ndarray,
    hip_offset: np.ndarray,
    height_args: np.ndarray,
    path: np.ndarray,
    leg0: int,
    yaw: float,
    joint_kp: float,
    joint_kd: float,
    gains: np.ndarray,
    m: np.ndarray,
    bias: np.ndarray,
    jc: np.ndarray,
    jc_dv: np.ndarray,
    jf: np.ndarray,
    jf_dv: np.ndarray,
    sup0: int,
    fre0: int,
    solve_args: np.ndarray,
    mass: float,
    gravity: float,
    tau: np.ndarray,
    cop: np.ndarray,
) -> bool:
    """The stance's torques, compiled; writes ``tau`` and the CoP, False if singular.

    ``path``: the lift path's joint positions, velocities and accelerations now (3, 6);
    ``cop_args``: (β, half-length, half-width) of the CoP law; ``height_args``: (nominal CoM
    height, reach · leg length); ``solve_args``: (contact damping, regularization²).
    """
    cx, cy, _, _, ux, uy = _dcm_cop(
        com, com_vel, foot_pos, foot_rot, foot_pos[0], foot_pos[1], cop_args[0], cop_args[1],
        cop_args[2], gravity,
    )  # fmt: skip
    cop[0], cop[1] = cx, cy
    height = _reachable_com_height(
        base_rot, base_pos, hip_offset, com[2], foot_pos[0], foot_pos[1], 0.0, 0.0,
        height_args[0], height_args[1],
    )  # fmt: skip
    qdd = np.empty(6)  # the trailing leg's joint PD about its lift path
    for i in range(6):
        qdd[i] = (
            path[2, i]
            + joint_kp * (path[0, i] - q[leg0 + i])
            + joint_kd * (path[1, i] - qd[leg0 + i])
        )
    return _single_support(
        com, com_vel, base_ang_vel, base_rot, foot_pos, foot_lin_vel, foot_ang_vel, cx, cy, ux,
        uy, height, yaw, gains, m, bias, jc, jc_dv, jf, jf_dv, qdd,
        sup0, fre0, True, solve_args[0], solve_args[1], mass, gravity, tau,
    )  # fmt: skip
