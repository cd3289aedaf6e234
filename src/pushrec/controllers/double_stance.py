"""A stopping stance on both feet: the trailing foot stays down (``trial.max_steps`` > 1).

The paper notes that "the Stopping Stance Phase could be a double support phase" (§II) and,
of its failed trials, that "had the robot simply put its trailing foot down next to the new
Support Foot, the robot likely would have recovered". After a follow-up capture step this stance
keeps both feet on the floor and brings the CoM to rest over their support polygon:

1. The CoP law of the single stance, ``p = c + β (ξ − c)``, about the midpoint c of the two
   sole centres, clamped to the convex hull of the two soles (each shrunk by the CoP margin).
2. The floor's wrench (the same balance law as one foot's, about p) is split between the
   feet in proportion to where p lies between them: ``p = c₁ + s (c₂ − c₁) + e`` gives foot 1
   the share ``1 − s`` and foot 2 the share ``s`` of the force, each with its CoP at
   ``c_i + e`` clamped to its sole (the resultant's CoP is p unless a clamp moved one: p
   near a corner of the polygon, between feet far apart in both directions). Both feet get
   their share whether or not they touch the floor: a foot that rose is pushed back down.
3. The whole-body solve holds both soles still
   (:func:`~pushrec.controllers.wholebody._double_support_torques`).

:meth:`DoubleSupportStance.needs_step` says when the polygon cannot hold the capture point;
the foot nearer to it then carries the robot while the other steps.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pushrec import lipm
from pushrec.backends.base import Dynamics, RobotState
from pushrec.config import ControllerConfig
from pushrec.controllers.balance import _ground_wrench, gain_vector
from pushrec.controllers.kinematics import Kinematics, _clamp_to_foot
from pushrec.controllers.stopping import BraceRule
from pushrec.controllers.wholebody import (
    _double_support_torques,
    _reachable_com_height,
    flight_torques,
    solved,
)
from pushrec.records import Phase


@njit(cache=True)
def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points, counter-clockwise, without repeated vertices (monotone chain)."""
    n = points.shape[0]
    order = np.argsort(points[:, 0] + 1e-9 * points[:, 1])  # x, ties broken by y
    p = points[order]
    out = np.empty((2 * n, 2))
    k = 0
    for i in range(n):  # lower chain
        while k >= 2 and _cross(out[k - 2], out[k - 1], p[i]) <= 0.0:
            k -= 1
        out[k] = p[i]
        k += 1
    low = k + 1
    for i in range(n - 2, -1, -1):  # upper chain
        while k >= low and _cross(out[k - 2], out[k - 1], p[i]) <= 0.0:
            k -= 1
        out[k] = p[i]
        k += 1
    return out[: k - 1]


@njit(cache=True)
def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


@njit(cache=True)
def _nearest_in_polygon(hull: np.ndarray, x: float, y: float) -> tuple[float, float, float]:
    """The nearest point to (x, y) in a counter-clockwise convex polygon, and its distance."""
    n = hull.shape[0]
    inside = True
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        if (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) < 0.0:
            inside = False
            break
    if inside:
        return x, y, 0.0
    best, bx, by = np.inf, x, y
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        dx, dy = b[0] - a[0], b[1] - a[1]
        ll = dx * dx + dy * dy
        t = 0.0 if ll <= 0.0 else min(1.0, max(0.0, ((x - a[0]) * dx + (y - a[1]) * dy) / ll))
        qx, qy = a[0] + t * dx, a[1] + t * dy
        d = math.hypot(x - qx, y - qy)
        if d < best:
            best, bx, by = d, qx, qy
    return bx, by, best


@njit(cache=True)
def support_polygon(
    pos: np.ndarray, rot: np.ndarray, hx: float, hy: float, use: np.ndarray
) -> np.ndarray:
    """Convex hull (counter-clockwise) of the soles ``k`` with ``use[k]``, each (2·hx × 2·hy).

    ``pos`` (k, 3) sole centres and ``rot`` (k, 3, 3) their orientations, world.
    """
    corners = np.empty((4 * pos.shape[0], 2))
    n = 0
    for k in range(pos.shape[0]):
        if not use[k]:
            continue
        c, s = rot[k, 0, 0], rot[k, 1, 0]
        norm = math.hypot(c, s)
        c, s = c / norm, s / norm
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                corners[n, 0] = pos[k, 0] + c * sx * hx - s * sy * hy
                corners[n, 1] = pos[k, 1] + s * sx * hx + c * sy * hy
                n += 1
    return _hull(corners[:n])


@njit(cache=True)
def _double_stance_wrenches(
    com: np.ndarray,
    com_vel: np.ndarray,
    base_ang_vel: np.ndarray,
    base_rot: np.ndarray,
    base_pos: np.ndarray,
    pos: np.ndarray,
    rot: np.ndarray,
    hip_offsets: np.ndarray,
    args: np.ndarray,
    yaw: float,
    gains: np.ndarray,
    mass: float,
    gravity: float,
    wrenches: np.ndarray,
    cop: np.ndarray,
) -> None:
    """The CoP law, the balance wrench and its split (module docstring), into ``wrenches``.

    ``args``: (β, CoP half-length, half-width, nominal CoM height, reach · leg length).
    """
    beta, hx, hy, nominal, max_len = args[0], args[1], args[2], args[3], args[4]
    z = 0.5 * (pos[0, 2] + pos[1, 2])
    height = max(com[2] - z, 0.1)
    k = math.sqrt(height / gravity)
    xi_x, xi_y = com[0] + com_vel[0] * k, com[1] + com_vel[1] * k
    cx, cy = 0.5 * (pos[0, 0] + pos[1, 0]), 0.5 * (pos[0, 1] + pos[1, 1])
    hull = support_polygon(pos, rot, hx, hy, np.ones(2, dtype=np.bool_))
    px, py, _ = _nearest_in_polygon(hull, cx + beta * (xi_x - cx), cy + beta * (xi_y - cy))
    cop[0], cop[1] = px, py
    # The CoM height both legs reach.
    target = nominal
    for i in range(2):
        target = min(
            target,
            _reachable_com_height(
                base_rot, base_pos, hip_offsets[i], com[2], pos[i, 0], pos[i, 1], 0.0, 0.0,
                nominal, max_len,
            )
            + pos[i, 2] - z,
        )  # fmt: skip
    total = np.empty(6)
    mid = np.array([px, py, z])
    _ground_wrench(
        com,
        com_vel,
        base_ang_vel,
        base_rot,
        mid,
        px,
        py,
        px,
        py,
        target,
        yaw,
        gains,
        mass,
        gravity,
        total,
    )  # the force, and (about p itself) only the yaw moment
    # The split: where p lies along c₁ → c₂, and its offset from that line.
    dx, dy = pos[1, 0] - pos[0, 0], pos[1, 1] - pos[0, 1]
    ll = dx * dx + dy * dy
    s = 0.5 if ll < 1e-12 else ((px - pos[0, 0]) * dx + (py - pos[0, 1]) * dy) / ll
    s = min(1.0, max(0.0, s))
    ex, ey = px - (pos[0, 0] + s * dx), py - (pos[0, 1] + s * dy)
    for i in range(2):
        share = 1.0 - s if i == 0 else s
        qx, qy = _clamp_to_foot(pos[i, 0] + ex, pos[i, 1] + ey, pos[i], rot[i], hx, hy)
        ax, ay = qx - pos[i, 0], qy - pos[i, 1]
        fx, fy, fz = share * total[0], share * total[1], share * total[2]
        wrenches[i, 0], wrenches[i, 1], wrenches[i, 2] = fx, fy, fz
        wrenches[i, 3], wrenches[i, 4] = ay * fz, -ax * fz
        wrenches[i, 5] = ax * fy - ay * fx + share * total[5]


def holds_capture_point(
    cfg: ControllerConfig, kin: Kinematics, state: RobotState, support: str, margin: float
) -> bool:
    """Whether the two soles' support polygon holds the LIPM capture point beyond one sole's.

    ``next_step.stance=auto`` asks this at a follow-up step's touchdown: True when the other
    foot is on the floor and ξ lies within ``margin`` of the convex hull of both soles' CoP
    ranges (each sole shrunk by the CoP margin) but outside the CoP range of ``support``, the
    sole that has just landed — the case of the paper's §VI, where putting the trailing foot
    down next to the new support foot recovers. After a hop the other foot is in the air: False.
    """
    half = kin.foot_half - cfg.balance.cop_margin
    feet = [state.feet[support], state.feet["left" if support == "right" else "right"]]
    if not feet[1].in_contact:
        return False
    pos, rot = np.array([f.pos for f in feet]), np.array([f.rot for f in feet])
    height = max(float(state.com[2] - pos[:, 2].mean()), 0.1)
    xi = lipm.capture_point(state.com[:2], state.com_vel[:2], height, cfg.gravity)
    both = support_polygon(pos, rot, half[0], half[1], np.ones(2, dtype=np.bool_))
    one = support_polygon(pos, rot, half[0], half[1], np.array([True, False]))
    _, _, out_both = _nearest_in_polygon(both, float(xi[0]), float(xi[1]))
    _, _, out_one = _nearest_in_polygon(one, float(xi[0]), float(xi[1]))
    return out_both <= margin and out_one > 0.0


class DoubleSupportStance:
    """The stopping stance after a follow-up step: both feet on the floor.

    Args:
        cfg: controller config (``stopping.next_step.double`` holds this stance's CoP gain;
            the CoM height, brace rule and balance gains are the single stance's).
        kin: the robot's kinematics.
        support: side of the foot that has just landed.
        state: the state at touchdown.
        yaw: heading the torso keeps, rad.
        final: whether this is the last stance the trial allows (the same signature as the
            single stance's; both feet stay down either way).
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
        del final  # no trailing foot to lift
        self.cfg, self.kin = cfg, kin
        self.support = support
        self.trailing = "left" if support == "right" else "right"
        self.yaw = yaw
        self.t0 = state.time
        sp, bal = cfg.stopping, cfg.balance
        half = kin.foot_half - bal.cop_margin
        self._args = np.array(
            [
                sp.next_step.double.cop_gain,
                half[0],
                half[1],
                sp.com_height,
                bal.reach * kin.leg_length,
            ]
        )
        self._gains = gain_vector(bal)
        self.cop = np.zeros(2)
        self._brace = BraceRule(sp.brace_after, state.q)

    @property
    def sides(self) -> tuple[str, str]:
        """(the foot that landed last, the other): the order of the arrays below."""
        return self.support, self.trailing

    @property
    def brace_time(self) -> float | None:
        """When the stance was given up (both feet off the floor), if it was."""
        return self._brace.time

    @property
    def phase(self) -> Phase:
        """``double``, or ``brace`` once both feet have been off the floor."""
        return Phase.DOUBLE if self.brace_time is None else Phase.BRACE

    def _feet(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        """The soles' positions (2, 3) and orientations (2, 3, 3), in :attr:`sides` order."""
        feet = [state.feet[s] for s in self.sides]
        return np.array([f.pos for f in feet]), np.array([f.rot for f in feet])

    def _stance_lost(self, state: RobotState) -> bool:
        """Whether neither foot has touched the floor for ``stopping.brace_after`` s (latched)."""
        return self._brace.lost(state, any(state.feet[s].in_contact for s in self.sides))

    def needs_step(self, state: RobotState) -> bool:
        """Whether the support polygon cannot hold the capture point: step again.

        True ``next_step.after`` s after touchdown or later when the LIPM capture point is more
        than ``next_step.margin`` outside the CoP's range on both soles. ``support`` then
        names the foot nearer to it, which carries the robot while the other steps.
        """
        nxt = self.cfg.stopping.next_step
        if self.brace_time is not None or state.time - self.t0 < nxt.after - 1e-9:
            return False
        pos, rot = self._feet(state)
        height = max(float(state.com[2] - pos[:, 2].mean()), 0.1)
        xi = lipm.capture_point(state.com[:2], state.com_vel[:2], height, self.cfg.gravity)
        hull = support_polygon(pos, rot, self._args[1], self._args[2], np.ones(2, dtype=np.bool_))
        _, _, outside = _nearest_in_polygon(hull, float(xi[0]), float(xi[1]))
        if outside <= nxt.margin:
            return False
        d = np.linalg.norm(pos[:, :2] - xi, axis=1)
        if d[1] < d[0]:
            self.support, self.trailing = self.trailing, self.support
        return True

    def __call__(self, state: RobotState, dyn: Dynamics) -> np.ndarray:
        """Joint torques for this control tick."""
        sp = self.cfg.stopping
        if self._stance_lost(state):
            qdd = sp.brace_kp * (self._brace.posture - state.q) - sp.brace_kd * state.qd
            return flight_torques(dyn, qdd)
        pos, rot = self._feet(state)
        wrenches, cop = np.empty((2, 6)), np.empty(2)
        _double_stance_wrenches(
            state.com,
            state.com_vel,
            state.base_ang_vel,
            state.base_rot,
            state.base_pos,
            pos,
            rot,
            np.array([self.kin.hip_offset[s] for s in self.sides]),
            self._args,
            self.yaw,
            self._gains,
            float(dyn.total_mass),
            self.cfg.gravity,
            wrenches,
            cop,
        )
        self.cop = cop
        s1, s2 = self.sides
        vel = np.array(
            [np.concatenate([state.feet[s].lin_vel, state.feet[s].ang_vel]) for s in self.sides]
        )
        bal = self.cfg.balance
        tau = np.empty(dyn.mass_matrix.shape[0] - 6)
        ok = _double_support_torques(
            dyn.mass_matrix,
            dyn.bias,
            dyn.foot_jac[s1],
            dyn.foot_jacdot_v[s1],
            dyn.foot_jac[s2],
            dyn.foot_jacdot_v[s2],
            wrenches,
            vel,
            float(bal.contact_damping),
            float(bal.regularization) ** 2,
            1.0 / dyn.total_mass,
            tau,
        )
        return solved(ok, tau)
