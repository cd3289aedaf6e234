"""The balance law of a support foot: which wrench the floor should apply.

1. Centre of pressure from the LIPM capture point ξ: ``p = c + β (ξ − c)`` about a target c
   (the sole centre), clamped to the foot *first* (the CoP can only lie under the sole).
   With ``ξ̇ = ω (ξ − p)``: β = 0 holds the CoP at c and lets ξ diverge; β = 1 holds ξ still;
   β > 1 drives ξ to c at the rate ``ω (β − 1)`` (the DCM law).
2. Normal force from a PD on the CoM height.
3. Horizontal force chosen so that the moment about the CoM equals a torso-orientation PD
   (zero moment gives the LIPM force ``m ω² (c − p)``), capped by friction. That moment puts
   the centroidal moment pivot (CMP, where the force's line meets the floor) at
   ``p + (L̇_y, −L̇_x)/f_z``. With ``stopping.cmp.enabled`` (the stopping stance), when step 1
   had to clamp the CoP goal u to the sole, the PD may not move the CMP back from the edge
   toward the sole (the capture point, which runs away from the CMP, comes first), and it is
   placed up to ``cmp.max_offset`` beyond the edge toward u (a hip strategy: the torso's
   angular momentum takes the rest), while the torso tilts less than ``cmp.max_tilt``.
4. Yaw moment from a heading PD, capped by a torsional-friction estimate.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pushrec.backends.base import RobotState
from pushrec.config import BalanceConfig, CmpConfig
from pushrec.controllers.kinematics import _clamp_to_foot, _heading_error, hypot


def dcm_cop(
    state: RobotState,
    *,
    support: str,
    target_xy: np.ndarray,
    gain: float,
    foot_half: np.ndarray,
    margin: float,
    gravity: float,
) -> tuple[np.ndarray, np.ndarray]:
    """CoP ``p = target + gain·(ξ − target)``, clamped to the support sole.

    Returns:
        (cop_xy, capture_point_xy), world frame, m.
    """
    foot = state.feet[support]
    px, py, xi_x, xi_y, _, _ = _dcm_cop(
        state.com,
        state.com_vel,
        foot.pos,
        foot.rot,
        float(target_xy[0]),
        float(target_xy[1]),
        float(gain),
        float(foot_half[0]) - margin,
        float(foot_half[1]) - margin,
        float(gravity),
    )
    return np.array([px, py]), np.array([xi_x, xi_y])


@njit(cache=True)
def _dcm_cop(
    com: np.ndarray,
    vel: np.ndarray,
    foot_pos: np.ndarray,
    foot_rot: np.ndarray,
    tx: float,
    ty: float,
    gain: float,
    hx: float,
    hy: float,
    gravity: float,
) -> tuple[float, float, float, float, float, float]:
    """:func:`dcm_cop`, compiled: (cop x, cop y, ξ x, ξ y, goal x, goal y), the goal unclamped."""
    height = max(com[2] - foot_pos[2], 0.1)
    k = math.sqrt(height / gravity)
    xi_x, xi_y = com[0] + vel[0] * k, com[1] + vel[1] * k  # the LIPM capture point
    ux, uy = tx + gain * (xi_x - tx), ty + gain * (xi_y - ty)
    px, py = _clamp_to_foot(ux, uy, foot_pos, foot_rot, hx, hy)
    return px, py, xi_x, xi_y, ux, uy


def ground_wrench(
    state: RobotState,
    *,
    support: str,
    cop_xy: np.ndarray,
    com_height: float,
    yaw: float,
    gains: BalanceConfig,
    mass: float,
    gravity: float,
    cop_goal: np.ndarray | None = None,
    cmp: CmpConfig | None = None,
) -> np.ndarray:
    """The wrench (force, moment about the support sole centre) the floor should apply.

    Args:
        state: robot state.
        support: side of the support foot.
        cop_xy: desired centre of pressure (already inside the sole), world, m.
        cop_goal: the CoP the law wanted before the clamp to the sole (None: ``cop_xy``).
        cmp: the stance's CMP rule (step 3 above; None: off).
        com_height: desired CoM height above the support sole, m.
        yaw: desired torso heading, rad.
        gains: balance gains.
        mass: total mass, kg.
        gravity: m/s².
    """
    out = np.empty(6)
    goal = cop_xy if cop_goal is None else cop_goal
    _ground_wrench(
        state.com,
        state.com_vel,
        state.base_ang_vel,
        state.base_rot,
        state.feet[support].pos,
        float(cop_xy[0]),
        float(cop_xy[1]),
        float(goal[0]),
        float(goal[1]),
        float(com_height),
        float(yaw),
        gain_vector(gains, cmp),
        float(mass),
        float(gravity),
        out,
    )
    return out


def gain_vector(gains: BalanceConfig, cmp: CmpConfig | None = None) -> np.ndarray:
    """The gains :func:`_ground_wrench` reads, in its order (``cmp``: None, off)."""
    on = cmp is not None and cmp.enabled
    return np.array(
        [
            gains.height_kp,
            gains.height_kd,
            gains.min_normal_force,
            gains.max_normal_force,
            gains.orient_kp,
            gains.orient_kd,
            gains.friction,
            gains.yaw_kp,
            gains.yaw_kd,
            gains.yaw_friction_radius,
            1.0 if on else 0.0,
            cmp.max_offset if on else 0.0,
            math.cos(math.radians(cmp.max_tilt)) if on else 1.0,
        ],
        dtype=float,
    )


@njit(cache=True)
def _ground_wrench(
    com: np.ndarray,
    vel: np.ndarray,
    w: np.ndarray,
    base_rot: np.ndarray,
    foot_pos: np.ndarray,
    cx: float,
    cy: float,
    ux: float,
    uy: float,
    com_height: float,
    yaw: float,
    g: np.ndarray,
    mass: float,
    gravity: float,
    out: np.ndarray,
) -> None:
    """:func:`ground_wrench`, compiled, into ``out``; ``g`` is :func:`gain_vector`'s."""
    weight = mass * gravity
    fpx, fpy, fpz = foot_pos[0], foot_pos[1], foot_pos[2]
    h = com[2] - fpz
    zdd = g[0] * (com_height - h) - g[1] * vel[2]
    fz = min(max(mass * (gravity + zdd), g[2] * weight), g[3] * weight)
    # Orientation PD as a desired rate of angular momentum about the CoM.
    ex, ey, ez = _heading_error(yaw, base_rot)
    ldx = g[4] * ex - g[5] * w[0]
    ldy = g[4] * ey - g[5] * w[1]
    nx, ny = ux - cx, uy - cy  # the clamp's direction: toward the CoP goal
    nn = hypot(nx, ny)
    if g[10] > 0.5 and nn > 1e-6 and base_rot[2, 2] > g[12]:
        nx, ny = nx / nn, ny / nn
        # The PD's CMP offset (L̇_y, −L̇_x)/f_z, along the goal's direction, raised to
        # min(|u − p|, max_offset) if it is less.
        along = (ldy * nx - ldx * ny) / fz
        want = min(nn, g[11])
        if along < want:
            ldy += (want - along) * nx * fz
            ldx -= (want - along) * ny * fz
    dx, dy = cx - com[0], cy - com[1]
    hc = max(h, 0.1)
    fx = -(ldy + dx * fz) / hc
    fy = (ldx - dy * fz) / hc
    cap = g[6] * fz
    norm = hypot(fx, fy)
    if norm > cap:
        fx, fy = fx * cap / norm, fy * cap / norm
    mz = g[7] * ez - g[8] * w[2]
    mz_cap = g[6] * fz * g[9]
    mz = min(max(mz, -mz_cap), mz_cap)
    ax, ay = cx - fpx, cy - fpy
    # force, then moment about the sole centre: (ax, ay, 0) × f + (0, 0, m_z)
    out[0], out[1], out[2] = fx, fy, fz
    out[3], out[4], out[5] = ay * fz, -ax * fz, ax * fy - ay * fx + mz
