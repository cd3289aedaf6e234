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

from pushrec import lipm
from pushrec import robot as rb
from pushrec.backends.base import Dynamics, RobotState
from pushrec.config import ControllerConfig
from pushrec.controllers.balance import dcm_cop
from pushrec.controllers.kinematics import Kinematics, rot_z
from pushrec.controllers.swing import Quintic
from pushrec.controllers.wholebody import flight_torques, reachable_com_height, single_support
from pushrec.records import Phase


class StoppingControlSystem:
    """CoP modulation on the new support foot; trailing foot lifted.

    Args:
        cfg: controller config.
        kin: the robot's kinematics.
        support: side of the new support foot.
        state: the state at touchdown.
        yaw: heading the torso and feet keep, rad.
    """

    def __init__(
        self,
        cfg: ControllerConfig,
        kin: Kinematics,
        *,
        support: str,
        state: RobotState,
        yaw: float = 0.0,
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
        goal = self._lifted_pose(state, sp.lift_height)
        lo, hi = kin.joint_ranges[self._idx].T
        goal = np.clip(goal, lo + sp.joint_limit_margin, hi - sp.joint_limit_margin)
        self._path = Quintic.plan(
            self.t0, self.t0 + sp.lift_time, q0, np.zeros(6), np.zeros(6), goal
        )
        self.cop = np.zeros(2)
        self._off_since: float | None = None  # when the support foot last left the floor
        self._off_q = state.q.copy()  # the joint posture it had then
        self.brace_time: float | None = None  # when the stance was given up, if it was

    @property
    def phase(self) -> Phase:
        """``stance``, or ``brace`` once the new support foot has been lost."""
        return Phase.STANCE if self.brace_time is None else Phase.BRACE

    def _lifted_pose(self, state: RobotState, lift: float) -> np.ndarray:
        """Trailing-leg joint angles with its sole ``lift`` m higher, level, same torso pose."""
        rot, base = state.base_rot, state.base_pos
        sole = state.feet[self.trailing].pos + np.array([0.0, 0.0, lift])
        target_rot = rot.T @ rot_z(self.yaw)
        try:
            q = self.kin.leg_ik(self.trailing, rot.T @ (sole - base), target_rot, state.q)
        except ValueError:
            # Out of reach (a very long step): fold the knee instead.
            q = state.q.copy()
            q[self._idx[3]] += 2.0 * np.arcsin(min(1.0, lift / self.kin.leg_length))
        return q[self._idx]

    def _stance_lost(self, state: RobotState) -> bool:
        """Whether the support foot has been off the floor for ``brace_after`` s (latched)."""
        if self.brace_time is None:
            if state.feet[self.support].in_contact:
                self._off_since = None
            elif self._off_since is None:
                self._off_since = state.time
                self._off_q = state.q.copy()
            if (
                self._off_since is not None
                and state.time - self._off_since >= self.cfg.stopping.brace_after - 1e-9
            ):
                self.brace_time = state.time
        return self.brace_time is not None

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

    def _trailing_qdd(self, state: RobotState) -> np.ndarray:
        sp = self.cfg.stopping
        qd, vd, ad = self._path.values(state.time)
        q, v = state.q[self._leg].tolist(), state.qd[self._leg].tolist()
        kp, kd = sp.joint_kp, sp.joint_kd
        return np.array([ad[i] + kp * (qd[i] - q[i]) + kd * (vd[i] - v[i]) for i in range(6)])

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        cfg, sp = self.cfg, self.cfg.stopping
        support = state.feet[self.support]
        if self._stance_lost(state):
            qdd = sp.brace_kp * (self._off_q - state.q) - sp.brace_kd * state.qd
            return flight_torques(dyn, qdd)
        cop, _ = dcm_cop(
            state,
            support=self.support,
            target_xy=support.pos[:2],
            gain=sp.cop_gain,
            foot_half=self.kin.foot_half,
            margin=cfg.balance.cop_margin,
            gravity=cfg.gravity,
        )
        self.cop = cop
        height = reachable_com_height(
            state,
            side=self.support,
            foot_xy=support.pos[:2],
            nominal=sp.com_height,
            kin=self.kin,
            reach=cfg.balance.reach,
        )
        return single_support(
            state,
            dyn,
            support=self.support,
            cop_xy=cop,
            com_height=height,
            yaw=self.yaw,
            free_qdd=self._trailing_qdd(state),
            gains=cfg.balance,
            gravity=cfg.gravity,
        )
