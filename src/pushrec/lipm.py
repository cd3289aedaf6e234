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
