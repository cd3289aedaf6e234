"""Linear Inverted Pendulum numbers: natural frequency, capture point, stopping energy (Eq. 1).

Plain functions of positions and velocities; the monitors that read robot states (top of
stance, Stopped State, falls) live with the end rules in :mod:`pushrec.outcome`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def omega(height: float, gravity: float) -> float:
    """LIPM natural frequency sqrt(g / z), 1/s."""
    return math.sqrt(gravity / height)


def capture_point(
    com_xy: np.ndarray, com_vel_xy: np.ndarray, height: float, gravity: float
) -> np.ndarray:
    """LIPM (instantaneous) capture point ``x + ẋ·sqrt(l/g)``, same frame as the inputs, m."""
    return np.asarray(com_xy, dtype=float) + np.asarray(com_vel_xy, dtype=float) * math.sqrt(
        height / gravity
    )


def capture_point_after_flight(
    com_xy: np.ndarray,
    com_vel_xy: np.ndarray,
    cop_xy: np.ndarray,
    height: float,
    gravity: float,
    stance_time: float,
    flight_time: float,
) -> np.ndarray:
    """Capture point at the landing of a hop: LIPM on a fixed CoP, then a ballistic flight.

    For ``stance_time`` the CoM follows ``ẍ = ω²(x − p)`` on the CoP ``p``
    (``x − p = (x₀ − p) cosh ωt + ẋ₀/ω sinh ωt``); over ``flight_time`` no contact force acts
    on it horizontally, so ``ẋ`` is constant and the capture point at landing is
    ``ξ_takeoff + ẋ_takeoff · flight_time``. With no flight it is the LIPM prediction
    ``p + (ξ − p) e^{ωt}``.
    """
    w = omega(height, gravity)
    x, v, p = (np.asarray(a, dtype=float) for a in (com_xy, com_vel_xy, cop_xy))
    t = max(stance_time, 0.0)
    c, s = math.cosh(w * t), math.sinh(w * t)
    x1 = p + (x - p) * c + v / w * s
    v1 = (x - p) * w * s + v * c
    return x1 + v1 / w + v1 * max(flight_time, 0.0)


def stopping_energy(
    com_rel_xy: np.ndarray | Sequence[float],
    com_vel_xy: np.ndarray | Sequence[float],
    height: float,
    gravity: float,
) -> float:
    """Residual stopping "energy" of Eq. 1, J/kg: ``½|ẋ|² + ½ (g/l)|x|²``.

    Args:
        com_rel_xy: ground projection of the vector from the support ankle to the CoM, m.
        com_vel_xy: horizontal CoM velocity, m/s.
        height: l, the average CoM height, m.
        gravity: g, m/s².
    """
    x0, x1 = float(com_rel_xy[0]), float(com_rel_xy[1])
    v0, v1 = float(com_vel_xy[0]), float(com_vel_xy[1])
    return 0.5 * (v0 * v0 + v1 * v1) + 0.5 * (gravity / height) * (x0 * x0 + x1 * x1)
