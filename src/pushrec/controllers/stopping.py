"""Stopping Control System π_stop (paper §II, assumption A2).

After touchdown the new support foot modulates its Centre of Pressure with the LIPM
capture-point law to bring the CoM to rest over it, while the trailing foot is lifted and
carried under its hip. It never steps again: whether that suffices is what a trial measures.
"""

from __future__ import annotations

import numpy as np

from pushrec.backends.base import Dynamics, RobotState
from pushrec.config import ControllerConfig
from pushrec.controllers.balance import dcm_cop
from pushrec.controllers.kinematics import Kinematics
from pushrec.controllers.swing import Quintic, foot_task_acc
from pushrec.controllers.wholebody import reachable_com_height, single_support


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
        self, cfg: ControllerConfig, kin: Kinematics, *, support: str, state: RobotState, yaw: float = 0.0
    ) -> None:
        self.cfg = cfg
        self.kin = kin
        self.support = support
        self.trailing = "left" if support == "right" else "right"
        self.yaw = yaw
        self.t0 = state.time
        start = state.feet[self.trailing].pos
        sp = cfg.stopping
        # Blend 0 → 1 over the lift time: from where the trailing foot was to under its hip.
        self._blend = Quintic.plan(
            self.t0, self.t0 + sp.lift_time, np.zeros(1), np.zeros(1), np.zeros(1), np.ones(1)
        )
        self._start = start.copy()
        self.liftoff_time: float | None = None
        self.cop = np.zeros(2)

    def _trailing_target(self, state: RobotState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd = (float(x[0]) for x in self._blend(state.time))
        hip = state.base_pos + state.base_rot @ self.kin.hip_offset[self.trailing]
        w = self.cfg.stopping.tuck
        goal = np.array([
            (1 - w) * self._start[0] + w * hip[0],
            (1 - w) * self._start[1] + w * hip[1],
            self.cfg.stopping.lift_height,
        ])
        delta = goal - self._start
        return self._start + s * delta, sd * delta, sdd * delta

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        cfg, sp = self.cfg, self.cfg.stopping
        support = state.feet[self.support]
        trailing = state.feet[self.trailing]
        if (
            self.liftoff_time is None
            and not trailing.in_contact
            and trailing.pos[2] - support.pos[2] > sp.liftoff_height
        ):
            self.liftoff_time = state.time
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
        pos, vel, acc = self._trailing_target(state)
        free_acc = foot_task_acc(trailing, pos=pos, vel=vel, acc=acc, yaw=self.yaw, gains=sp.foot)
        return single_support(
            state,
            dyn,
            support=self.support,
            cop_xy=cop,
            com_height=height,
            yaw=self.yaw,
            free_acc=free_acc,
            gains=cfg.balance,
            gravity=cfg.gravity,
        )
