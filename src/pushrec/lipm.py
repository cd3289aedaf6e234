"""Linear Inverted Pendulum measures.

Capture point, stopping energy (Eq. 1), top of stance, Stopped State and falls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec.backends.base import RobotState


def omega(height: float, gravity: float) -> float:
    """LIPM natural frequency sqrt(g / z), 1/s."""
    return float(np.sqrt(gravity / height))


def capture_point(
    com_xy: np.ndarray, com_vel_xy: np.ndarray, height: float, gravity: float
) -> np.ndarray:
    """LIPM (instantaneous) capture point ``x + ẋ·sqrt(l/g)``, same frame as the inputs, m."""
    return np.asarray(com_xy, dtype=float) + np.asarray(com_vel_xy, dtype=float) * np.sqrt(
        height / gravity
    )


def stopping_energy(
    com_rel_xy: np.ndarray, com_vel_xy: np.ndarray, height: float, gravity: float
) -> float:
    """Residual stopping "energy" of Eq. 1, J/kg: ``½|ẋ|² + ½ (g/l)|x|²``.

    Args:
        com_rel_xy: ground projection of the vector from the support ankle to the CoM, m.
        com_vel_xy: horizontal CoM velocity, m/s.
        height: l, the average CoM height, m.
        gravity: g, m/s².
    """
    x = np.asarray(com_rel_xy, dtype=float)
    v = np.asarray(com_vel_xy, dtype=float)
    return float(0.5 * v @ v + 0.5 * (gravity / height) * (x @ x))


@dataclass
class TopOfStance:
    """Tracks the minimum of Eq. 1 over a stopping stance: the stopping error and its state."""

    height: float  # l, m
    gravity: float  # m/s²
    error: float = float("inf")  # J/kg, the stopping error so far
    state: RobotState | None = None  # the top-of-stance state

    def update(self, state: RobotState, support: str) -> float:
        """Add one sample; returns its energy."""
        ankle = state.feet[support].pos
        e = stopping_energy(state.com[:2] - ankle[:2], state.com_vel[:2], self.height, self.gravity)
        if e < self.error:
            self.error, self.state = e, state
        return e


@dataclass(frozen=True)
class StoppedThresholds:
    """Stopped State thresholds (values in ``conf/config.yaml``, block ``stopped``)."""

    com_speed: float  # m/s
    angular_momentum: float  # kg·m²/s about the CoM
    com_acceleration: float  # m/s²
    angular_momentum_rate: float  # N·m
    dwell: float  # s the conditions must hold


class StoppedStateMonitor:
    """Stopped State detector (paper §II).

    All four quantities under their thresholds, only the support foot on the floor, held for
    ``dwell`` seconds (a transient pass at top of stance is not a stop).
    """

    def __init__(self, thresholds: StoppedThresholds) -> None:
        self.th = thresholds
        self.since: float | None = None

    def reset(self) -> None:
        """Forget the current dwell."""
        self.since = None

    @staticmethod
    def instantaneous(state: RobotState, support: str, th: StoppedThresholds) -> bool:
        """Whether the state is under every threshold right now."""
        other = "left" if support == "right" else "right"
        return (
            float(np.linalg.norm(state.com_vel)) < th.com_speed
            and float(np.linalg.norm(state.angmom)) < th.angular_momentum
            and float(np.linalg.norm(state.com_acc)) < th.com_acceleration
            and float(np.linalg.norm(state.angmom_rate)) < th.angular_momentum_rate
            and state.feet[support].in_contact
            and not state.feet[other].in_contact
            and not state.other_contact
        )

    def update(self, state: RobotState, support: str) -> bool:
        """Add one sample; True once the conditions have held for the dwell."""
        if self.instantaneous(state, support, self.th):
            if self.since is None:
                self.since = state.time
            return state.time - self.since >= self.th.dwell - 1e-9
        self.since = None
        return False


def has_fallen(state: RobotState, min_com_height: float) -> bool:
    """A fall: the CoM below ``min_com_height`` (m), or a body other than a foot on the floor."""
    return bool(state.com[2] < min_com_height or state.other_contact)
