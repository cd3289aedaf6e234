"""Stepping Control System π_step (paper §II, assumption A1).

Before the decision event it balances on the support foot (capture-point CoP law) with the
free foot held raised. The decision event is the first control tick at which the horizontal
CoM speed exceeds ``trigger_speed``: a state the robot senses, not knowledge of the push. From
then on it swings the free foot along a minimum-jerk path to the location the Desired Step
Location Calculator returns, re-querying it while the calculator accepts queries, and reports
touchdown once the swing sole carries ``touchdown_force``. A push toward the support side (its
LIPM point beyond the support foot at the decision event) gets a crossing step: the swing
passes in front of the support foot (:class:`~pushrec.controllers.swing.SwingTrajectory`), the
support CoP steers the capture point to ``crossing_landing`` and the torso turns by
``crossing_turn`` so that the swing hip leads. With ``hop.enabled`` such a push gets a hop on
the support foot instead (:mod:`~pushrec.controllers.hop`), when the calculator's LIPM point is
beyond the support sole at the decision event or within ``hop.window`` after it, and not
farther than ``hop.max_ahead`` ahead of it (or ``hop.max_behind`` behind), with the CoM
velocity's direction within ``hop.directions`` (forward of them the crossing step does
better): the support foot lands on the step and the free foot stays raised. A follow-up step
(``trial.max_steps`` > 1) may be a hop too (``hop.follow_up``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from pushrec import lipm
from pushrec.backends.base import Dynamics, RobotState
from pushrec.config import BalanceConfig, ControllerConfig
from pushrec.controllers.balance import dcm_cop
from pushrec.controllers.hop import Hop
from pushrec.controllers.kinematics import Kinematics, clamp_to_foot, rot_z
from pushrec.controllers.swing import Quintic, SwingTrajectory, foot_task_acc, swing_duration
from pushrec.controllers.wholebody import reachable_com_height, single_support
from pushrec.records import Phase, StepQuery
from pushrec.step_location import StepLocationCalculator


class SteppingControlSystem:
    """Balance, then one capture step with the free foot.

    Args:
        cfg: controller config.
        kin: the robot's kinematics (foot size, hip positions, leg length).
        calculator: the Desired Step Location Calculator.
        support: side of the support foot.
        hold: (3,) where the free sole is held before the decision event, world, m.
        yaw: heading the torso and feet keep, rad.
        decide_at_once: the decision event is the first tick (a follow-up step, taken because
            the stopping stance before it could not stop the robot), not the trigger speed.
        step_index: which capture step of the trial this controller takes (1: the first).
    """

    def __init__(
        self,
        cfg: ControllerConfig,
        kin: Kinematics,
        calculator: StepLocationCalculator,
        *,
        support: str,
        hold: np.ndarray,
        yaw: float = 0.0,
        decide_at_once: bool = False,
        step_index: int = 1,
    ) -> None:
        self.cfg = cfg
        self.kin = kin
        self.calculator = calculator
        self.support = support
        self.free = "left" if support == "right" else "right"
        self.hold = np.asarray(hold, dtype=float).copy()
        self.yaw = yaw
        self.phase = Phase.BALANCE
        self.swing: SwingTrajectory | None = None
        self.decision_time: float | None = None
        self.query: StepQuery | None = None
        self.touchdown_time: float | None = None
        self.cop = np.zeros(2)
        self._beta = 0.0
        self._turn: Quintic | None = None  # torso heading during a crossing step
        self._heading = yaw
        self._crossing_gains: BalanceConfig | None = None
        self._at_once = decide_at_once
        self.step_index = step_index
        self._airborne = False  # the swing foot has been off the floor since the decision
        self.hop: Hop | None = None  # the hop under way, if the step is one

    @property
    def lands_on(self) -> str:
        """The side of the foot that carries the robot after touchdown (a hop: the support)."""
        return self.support if self.hop is not None else self.free

    @property
    def heading(self) -> float:
        """The torso heading the controller asks for now, rad (see :meth:`_plan_turn`)."""
        return self._heading

    def _balance_gains(self) -> BalanceConfig:
        """The balance gains; a crossing step turns the torso with ``crossing_yaw``'s."""
        if self._turn is None:
            return self.cfg.balance
        if self._crossing_gains is None:
            yg = self.cfg.stepping.crossing_yaw
            self._crossing_gains = replace(
                self.cfg.balance,
                yaw_kp=yg.kp,
                yaw_kd=yg.kd,
                yaw_friction_radius=yg.friction_radius,
            )
        return self._crossing_gains

    def _plan_turn(self, t: float) -> None:
        """A crossing step turns the torso so that the swing hip leads the support hip.

        The swing thigh then passes in front of (behind) the support thigh where the legs
        cross, instead of through it: the heading turns by ``crossing_turn`` (degrees) away
        from the swing foot's side for a step in front, towards it for one behind, over the
        rise of the crossing path, and is held until touchdown.
        """
        assert self.swing is not None
        if not self.swing.crossing:
            self._turn = None
            return
        self._turn = self._turn_path(t, self.swing.t_lift)

    def _turn_path(self, t0: float, t1: float) -> Quintic:
        """The heading's path from ``yaw`` by ``crossing_turn`` (swing hip forward), t0 → t1."""
        assert self.swing is not None
        turn = -self.swing.side * self.swing.ahead * np.radians(self.cfg.stepping.crossing_turn)
        return Quintic.plan(
            t0, t1, np.array([self.yaw]), np.zeros(1), np.zeros(1), np.array([self.yaw + turn])
        )

    def _turn_far_side(self, t: float) -> None:
        """An ordinary step whose spot has moved beyond the support sole turns the torso too.

        With ``stepping.far_side_turn``: the first tick at which the (retargeted) landing spot
        of a swing that is not a crossing step lies beyond the support sole's far edge, the
        heading starts to turn by ``crossing_turn`` as in :meth:`_plan_turn`, over
        ``far_side_turn_time`` s, under the ``crossing_yaw`` law. (A push forward and toward
        the support side: its first query's spot was short of the far edge, the later ones
        cross it, and without the turn the torso yaws freely the wrong way, the swing hip
        falls back and the thighs collide while the foot comes down.)
        """
        st = self.cfg.stepping
        sw = self.swing
        assert sw is not None
        if not st.far_side_turn or self._turn is not None or sw.crossing:
            return
        if not sw.beyond(sw.target_xy):
            return
        self._turn = self._turn_path(t, t + st.far_side_turn_time)

    @property
    def touched_down(self) -> bool:
        """Whether the swing foot has landed."""
        return self.touchdown_time is not None

    def _ask(self, state: RobotState, first: bool, contact_time: float) -> None:
        """Query the calculator (the first query is the decision event)."""
        ttd = contact_time - state.time
        if not self.calculator.accepts_query(first=first, time_to_touchdown=ttd):
            return
        self._beta = self._steering_gain(state, ttd)
        decision = self.calculator.decision_state(
            state,
            support=self.support,
            cop=self._swing_cop(state, ttd),
            time_to_touchdown=ttd,
            step_index=self.step_index,
        )
        self.query = self.calculator(decision)

    def _swing_cop(self, state: RobotState, ttd: float) -> np.ndarray:
        """The support CoP the query predicts with: an ordinary or a crossing step's law."""
        if self.swing is not None and self.swing.crossing:
            return self._crossing_cop(state, ttd)
        return self._cop(state, self._beta)

    def _applied_cop(self, state: RobotState, ttd: float) -> np.ndarray:
        """The support CoP applied during the swing.

        The steering law of :meth:`_swing_cop`, or with ``stepping.track_step`` (an ordinary
        step) the CoP that sends ξ at touchdown onto the swing's target, the desired step:
        the solve of :meth:`_toward`. The query still predicts with the steering law (its
        LIPM point would otherwise follow the target it sets).
        """
        assert self.swing is not None
        if self.swing.crossing or not self.cfg.stepping.track_step:
            return self._swing_cop(state, ttd)
        return self._toward(state, self.swing.target_xy, ttd)

    def _toward(self, state: RobotState, goal: np.ndarray, ttd: float) -> np.ndarray:
        """Support CoP that sends ξ at touchdown to ``goal`` (a 2-D DCM solve).

        With ``ξ(t_td) = p + (ξ − p) e^{ωτ}`` the CoP ``p = (ξ e^{ωτ} − g)/(e^{ωτ} − 1)``
        sends ξ to the goal g, clamped to the sole (the nearest the sole allows).
        """
        foot = state.feet[self.support]
        height = max(float(state.com[2] - foot.pos[2]), 0.1)
        xi = lipm.capture_point(state.com[:2], state.com_vel[:2], height, self.cfg.gravity)
        growth = float(np.exp(lipm.omega(height, self.cfg.gravity) * max(ttd, 0.0)))
        cop = xi if growth - 1.0 < 1e-3 else (xi * growth - goal) / (growth - 1.0)
        half = self.kin.foot_half - self.cfg.balance.cop_margin
        return clamp_to_foot(cop, foot.pos, foot.rot, half)

    def _crossing_cop(self, state: RobotState, ttd: float) -> np.ndarray:
        """Support CoP that sends ξ at touchdown to ``crossing_landing`` (a 2-D DCM solve).

        A crossing step lands where the legs can cross: ahead of the support foot and just
        beyond it (:meth:`_toward` solves for the CoP).
        """
        assert self.swing is not None
        st = self.cfg.stepping
        foot = state.feet[self.support]
        ahead, across = st.crossing_landing
        rel = np.array([self.swing.ahead * ahead, -self.swing.side * across])
        return self._toward(state, foot.pos[:2] + rot_z(self.yaw)[:2, :2] @ rel, ttd)

    def _late_crossing(self, state: RobotState) -> None:
        """Re-plan an ordinary step as a crossing step when a later query calls for one.

        The decision event comes while the push still acts (at ``trigger_speed``): a weak push
        toward the support side can put its first LIPM point short of the support sole's far
        edge and the later ones beyond it. Until ``crossing_window`` s after the decision event
        the swing is re-planned from where the foot is, as a crossing step.
        """
        st = self.cfg.stepping
        assert self.swing is not None and self.query is not None
        if (
            not st.crossing
            or st.crossing_window <= 0.0
            or self.swing.crossing
            or self.decision_time is None
            or state.time - self.decision_time > st.crossing_window + 1e-9
            or not self.swing.beyond(self.query.decision.lipm_point)
        ):
            return
        free = state.feet[self.free].pos
        keep = self._keep_out(state)
        self.swing = self._trajectory(state.time, free, self.query.desired, keep, True)
        self._plan_turn(state.time)

    def _keep_out(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        """The swing's keep-out box: the support sole's centre and the box's size, m."""
        size = 2 * self.kin.foot_half + self.cfg.swing.foot_clearance
        return state.feet[self.support].pos[:2], size

    def _steering_gain(self, state: RobotState, ttd: float) -> float:
        """β that sends the LIPM capture point to ``step_distance`` from the support sole.

        With ``p = c + β(ξ − c)``: ``ξ(t_td) − c = (ξ − c)(β + (1 − β) e^{ωτ})`` at touchdown.
        (Plain floats: this runs at every query.)
        """
        st, g = self.cfg.stepping, self.cfg.gravity
        lo, hi = st.swing_cop_gain_range
        (cx, cy, cz), (vx, vy, _) = state.com.tolist(), state.com_vel.tolist()
        fx, fy, fz = state.feet[self.support].pos.tolist()
        height = max(cz - fz, 0.1)
        k = math.sqrt(height / g)  # ξ = c + ċ·k (lipm.capture_point)
        dx, dy = cx + vx * k - fx, cy + vy * k - fy
        r = math.sqrt(dx * dx + dy * dy)
        growth = math.exp(lipm.omega(height, g) * max(ttd, 0.0))
        if growth - 1.0 < 1e-3 or r < 1e-4:
            return hi
        return min(max((growth - st.step_distance / r) / (growth - 1.0), lo), hi)

    def _com_lead(self, state: RobotState, ttd: float) -> np.ndarray:
        """LIPM prediction of the horizontal CoM displacement until touchdown, m."""
        (cx, cy, cz), (vx, vy, _) = state.com.tolist(), state.com_vel.tolist()
        height = max(cz - float(state.feet[self.support].pos[2]), 0.1)
        w = lipm.omega(height, self.cfg.gravity)
        tau = max(ttd, 0.0)
        grow, swing = math.cosh(w * tau) - 1.0, math.sinh(w * tau)
        px, py = self.cop.tolist()
        return np.array([(cx - px) * grow + vx / w * swing, (cy - py) * grow + vy / w * swing])

    def _cop(self, state: RobotState, gain: float) -> np.ndarray:
        support = state.feet[self.support]
        cop, _ = dcm_cop(
            state,
            support=self.support,
            target_xy=support.pos[:2],
            gain=gain,
            foot_half=self.kin.foot_half,
            margin=self.cfg.balance.cop_margin,
            gravity=self.cfg.gravity,
        )
        return cop

    def _trajectory(
        self,
        t: float,
        start: np.ndarray,
        target: np.ndarray,
        keep: tuple[np.ndarray, np.ndarray],
        crossing: bool = False,
        duration: float | None = None,
    ) -> SwingTrajectory:
        return SwingTrajectory.from_config(
            self.cfg.swing,
            t0=t,
            start=start,
            target_xy=target,
            keep_out=keep,
            crossing=crossing,
            side=1.0 if self.free == "left" else -1.0,
            duration=duration,
        )

    def _hops_now(self, state: RobotState) -> bool:
        """Whether the step becomes a hop at this tick (module docstring)."""
        hop = self.cfg.stepping.hop
        return (
            hop.enabled
            and (self.step_index == 1 or hop.follow_up)
            and self.phase is Phase.SWING
            and self.swing is not None
            and self.query is not None
            and self.decision_time is not None
            and state.time - self.decision_time <= hop.window + 1e-9
            and self.swing.beyond(self.query.decision.lipm_point)
            and self._within_hop_reach(state)
            and state.feet[self.support].in_contact
        )

    def _within_hop_reach(self, state: RobotState) -> bool:
        """Whether the push is one for a hop rather than a crossing step.

        The LIPM point at most ``hop.max_ahead`` ahead of the support sole's centre and
        ``hop.max_behind`` behind it along the heading, and the CoM velocity's direction (from
        the heading toward the support side) within ``hop.directions`` (each None: any).
        """
        hop = self.cfg.stepping.hop
        assert self.query is not None
        decision = self.query.decision
        frame = rot_z(self.yaw)[:2, :2]
        along = float(frame[:, 0] @ (decision.lipm_point - state.feet[self.support].pos[:2]))
        ahead_ok = hop.max_ahead is None or along <= hop.max_ahead
        behind_ok = hop.max_behind is None or -along <= hop.max_behind
        if hop.directions is None:
            return ahead_ok and behind_ok
        vx, vy = (frame.T @ decision.com_vel[:2]).tolist()
        toward = -vy if self.support == "right" else vy  # toward the support side
        angle = math.degrees(math.atan2(toward, vx))
        lo, hi = hop.directions
        return ahead_ok and behind_ok and lo <= angle <= hi

    def _hop_tick(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """A tick of the hop under way; its answers and touchdown are this controller's."""
        assert self.hop is not None
        tau = self.hop(state, dyn)
        self.cop, self.query = self.hop.cop, self.hop.query
        self.touchdown_time = self.hop.touchdown_time
        return tau

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        if self.hop is not None:
            return self._hop_tick(state, dyn)
        tau = self._step(state, dyn)
        if self.touchdown_time is None and self._hops_now(state):
            assert self.query is not None
            self.phase = Phase.HOP
            self._turn, self._heading = None, self.yaw
            self.hop = Hop(
                self.cfg,
                self.kin,
                self.calculator,
                state=state,
                support=self.support,
                hold=self.hold,
                yaw=self.yaw,
                query=self.query,
                step_index=self.step_index,
            )
            return self._hop_tick(state, dyn)
        return tau

    def _step(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """A tick of the balance phase or the swing (a hop aside)."""
        cfg, st = self.cfg, self.cfg.stepping
        free = state.feet[self.free]
        t = state.time
        if self.phase is Phase.BALANCE and (
            self._at_once or float(np.linalg.norm(state.com_vel[:2])) > st.trigger_speed
        ):
            self.phase = Phase.SWING
            self.decision_time = t
            sw = cfg.swing
            keep = self._keep_out(state)
            self.swing = self._trajectory(t, free.pos, free.pos[:2], keep)
            self._ask(state, first=True, contact_time=self.swing.contact_time)
            assert self.query is not None
            # A push towards the support side (its LIPM point beyond the support foot) gets a
            # crossing step, whatever offset the learner adds; without crossing steps
            # (``stepping.crossing``) the swing rule lands it ahead of the support shin.
            crossing = st.crossing and self.swing.beyond(self.query.decision.lipm_point)
            # The swing time follows the step's length (the spot the path will land on).
            travel = float(np.hypot(*(self.swing.reachable(self.query.desired) - free.pos[:2])))
            duration = swing_duration(sw, travel)
            if self.step_index > 1 and sw.follow_up_duration is not None:
                duration = sw.follow_up_duration
            self.swing = self._trajectory(t, free.pos, self.query.desired, keep, crossing, duration)
            self._plan_turn(t)
        if self.phase is Phase.BALANCE:
            gain, height = st.balance_cop_gain, st.com_height
            pos, vel, acc = self.hold, np.zeros(3), np.zeros(3)
        else:
            assert self.swing is not None and self.query is not None
            self._ask(state, first=False, contact_time=self.swing.contact_time)
            self._late_crossing(state)
            self.swing.retarget(t, self.query.desired)
            self._turn_far_side(t)
            gain = self._beta
            height = reachable_com_height(
                state,
                side=self.free,
                foot_xy=self.swing.target_xy,
                nominal=st.com_height,
                kin=self.kin,
                reach=cfg.balance.reach,
                lead=self._com_lead(state, self.swing.contact_time - t),
            )
            pos, vel, acc = self.swing(t)
            sw = cfg.swing
            # A touchdown needs the swing foot to have been in the air (a follow-up step starts
            # from the floor) and a minimum share of the swing behind it.
            self._airborne = self._airborne or not free.in_contact
            if (
                self.touchdown_time is None
                and self._airborne
                and free.normal_force > sw.touchdown_force
                and t - (self.decision_time or t) >= sw.min_touchdown_fraction * self.swing.duration
            ):
                self.touchdown_time = t
        self._heading = self.yaw if self._turn is None else self._turn.values(t)[0][0]
        if self.phase is Phase.SWING:
            assert self.swing is not None
            cop = self._applied_cop(state, self.swing.contact_time - t)
        else:
            cop = self._cop(state, gain)
        self.cop = cop
        free_acc = foot_task_acc(free, pos=pos, vel=vel, acc=acc, yaw=self.yaw, gains=st.foot)
        return single_support(
            state,
            dyn,
            support=self.support,
            cop_xy=cop,
            com_height=height,
            yaw=self._heading,
            free_acc=free_acc,
            gains=self._balance_gains(),
            gravity=cfg.gravity,
            torque_limits=self.kin.torque_limits if st.task_scaling else None,
        )
