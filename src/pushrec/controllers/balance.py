"""The balance law of a support foot: which wrench the floor should apply.

1. Centre of pressure from the LIPM capture point ξ: ``p = c + β (ξ − c)`` about a target c
   (the sole centre), clamped to the foot *first* (the CoP can only lie under the sole).
   With ``ξ̇ = ω (ξ − p)``: β = 0 holds the CoP at c and lets ξ diverge; β = 1 holds ξ still;
   β > 1 drives ξ to c at the rate ``ω (β − 1)`` (the DCM law).
2. Normal force from a PD on the CoM height.
3. Horizontal force chosen so that the moment about the CoM equals a torso-orientation PD
   (zero moment gives the LIPM force ``m ω² (c − p)``), capped by friction.
4. Yaw moment from a heading PD, capped by a torsional-friction estimate.
"""

from __future__ import annotations

import math

import numpy as np

from pushrec.backends.base import RobotState
from pushrec.config import BalanceConfig
from pushrec.controllers.kinematics import clamp_to_foot, heading_error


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
    cx, cy, cz = state.com.tolist()
    vx, vy, _ = state.com_vel.tolist()
    height = max(cz - float(foot.pos[2]), 0.1)
    k = math.sqrt(height / gravity)
    xi_x, xi_y = cx + vx * k, cy + vy * k  # the LIPM capture point
    tx, ty = float(target_xy[0]), float(target_xy[1])
    cop = np.array([tx + gain * (xi_x - tx), ty + gain * (xi_y - ty)])
    half = (float(foot_half[0]) - margin, float(foot_half[1]) - margin)
    return clamp_to_foot(cop, foot.pos, foot.rot, half), np.array([xi_x, xi_y])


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
) -> np.ndarray:
    """The wrench (force, moment about the support sole centre) the floor should apply.

    Args:
        state: robot state.
        support: side of the support foot.
        cop_xy: desired centre of pressure (already inside the sole), world, m.
        com_height: desired CoM height above the support sole, m.
        yaw: desired torso heading, rad.
        gains: balance gains.
        mass: total mass, kg.
        gravity: m/s².
    """
    foot = state.feet[support]
    weight = mass * gravity
    com, vel, w = state.com.tolist(), state.com_vel.tolist(), state.base_ang_vel.tolist()
    fpx, fpy, fpz = foot.pos.tolist()
    cx, cy = float(cop_xy[0]), float(cop_xy[1])
    h = com[2] - fpz
    zdd = gains.height_kp * (com_height - h) - gains.height_kd * vel[2]
    fz = min(
        max(mass * (gravity + zdd), gains.min_normal_force * weight),
        gains.max_normal_force * weight,
    )
    # Orientation PD as a desired rate of angular momentum about the CoM.
    err = heading_error(yaw, state.base_rot)
    ldx = gains.orient_kp * err[0] - gains.orient_kd * w[0]
    ldy = gains.orient_kp * err[1] - gains.orient_kd * w[1]
    dx, dy = cx - com[0], cy - com[1]
    hc = max(h, 0.1)
    fx = -(ldy + dx * fz) / hc
    fy = (ldx - dy * fz) / hc
    cap = gains.friction * fz
    norm = math.hypot(fx, fy)
    if norm > cap:
        fx, fy = fx * cap / norm, fy * cap / norm
    mz = gains.yaw_kp * err[2] - gains.yaw_kd * w[2]
    mz_cap = gains.friction * fz * gains.yaw_friction_radius
    mz = min(max(mz, -mz_cap), mz_cap)
    ax, ay = cx - fpx, cy - fpy
    # force, then moment about the sole centre: (ax, ay, 0) × f + (0, 0, m_z)
    return np.array([fx, fy, fz, ay * fz, -ax * fz, ax * fy - ay * fx + mz])
