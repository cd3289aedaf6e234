"""The LIPM's N-step capture bound for this robot and controller (Koolen et al. 2012).

A linear inverted pendulum of height z (ω = √(g/z)) starts over its support foot with a
horizontal velocity v₀ in the direction φ, its instantaneous capture point ξ = x + ẋ/ω at
v₀/ω. With the CoP held at the sole's reach r(φ) and a step of length ℓ(φ) along φ after
each swing of T s, it stops in N steps when

    v₀ ≤ ω · d_N,   d_N = r + Σ_{k=1..N} ℓ_k · e^{−kωT}

(one step: ω·(r + ℓ·e^{−ωT}); equal steps, N → ∞: ω·(r + ℓ/(e^{ωT} − 1))). For a push of
impulse J on the robot of mass m, v₀ = Δv = J/m. The feet alternate: the first step is the
left foot's from the right one, ℓ₁ = ℓ(φ); the second the right foot's from the left one,
which by the robot's mirror symmetry is ℓ₂ = ℓ(−φ); and so on. So one of the two steps of a
push to the side is a crossing step (in front of the support foot), which the swing rule allows.

Per direction, ℓ(φ) is the longest step the controller takes along φ: landing spots come from
the swing's own rule (:meth:`~pushrec.controllers.swing.SwingTrajectory.reachable`: at most
``swing.max_step`` from the support sole, not overlapping it, a crossing step beyond the
support foot's far side), and a spot counts if the sole's CoP reach covers the push line there.
r(φ) is the support function of the CoP rectangle (the sole less ``balance.cop_margin``).
"""

from __future__ import annotations

import numpy as np

from pushrec.config import ControllerConfig, RobotConfig
from pushrec.controllers.swing import SwingTrajectory

REACH_SAMPLES = 120  # targets per direction, from the support sole out to swing.max_step (5 mm)


def omega(height: float, gravity: float) -> float:
    """LIPM natural frequency √(g/z), 1/s."""
    return float(np.sqrt(gravity / height))


def cop_reach(angles_deg: np.ndarray, half: tuple[float, float]) -> np.ndarray:
    """How far the CoP can go from the sole centre along each direction, m.

    Args:
        angles_deg: directions, degrees from the forward axis.
        half: the CoP rectangle's half length and half width, m.
    """
    a = np.radians(np.asarray(angles_deg, dtype=float))
    return half[0] * np.abs(np.cos(a)) + half[1] * np.abs(np.sin(a))


def step_reach(angles_deg: np.ndarray, ctrl: ControllerConfig, robot: RobotConfig) -> np.ndarray:
    """The controller's longest step along each direction from the right (support) foot, m.

    The swing foot is the left one. A target d·u (u the direction, d up to ``swing.max_step``)
    lands where the swing rule puts it; the step counts along u if the landing spot is within
    the sole's CoP reach of the push line (perpendicular to u). 0 where no spot on the line is
    allowed (a crossing step to the right may land anywhere clear of the support sole).
    """
    sw = ctrl.swing
    half = np.array([robot.foot_length / 2, robot.foot_width / 2])
    keep = (np.zeros(2), 2 * half + sw.foot_clearance)
    start = np.array([0.0, 2 * half[1] + sw.foot_clearance, robot.foot_thickness])
    cop_half = (half[0] - ctrl.balance.cop_margin, half[1] - ctrl.balance.cop_margin)
    probes = {
        c: SwingTrajectory.from_config(
            sw, t0=0.0, start=start, target_xy=start[:2], keep_out=keep, side=1.0, crossing=c
        )
        for c in (False, True)
    }
    out = []
    for phi in np.atleast_1d(np.asarray(angles_deg, dtype=float)):
        a = np.radians(phi)
        u, n = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
        slack = float(cop_reach(np.array([phi + 90.0]), cop_half)[0])
        best = 0.0
        for d in np.linspace(0.0, sw.max_step, REACH_SAMPLES):
            # The swing the controller takes for a push whose LIPM point is here (zero offset):
            # ordinary, tandem, or crossing when beyond the support foot's far side (if the
            # controller takes crossing steps: ``stepping.crossing``).
            crossing = ctrl.stepping.crossing and probes[False].beyond(d * u)
            spot = probes[crossing].reachable(d * u)
            if abs(float(spot @ n)) <= slack + 1e-9:
                best = max(best, float(spot @ u))
        out.append(best)
    return np.array(out)


def capture_bound(
    steps: int,
    *,
    omega: float,
    swing_time: float,
    first: np.ndarray,
    second: np.ndarray,
    reach: np.ndarray,
) -> np.ndarray:
    """Largest Δv (m/s) the LIPM stops in ``steps`` steps (0: on its sole alone).

    Args:
        steps: N ≥ 0.
        omega: √(g/z), 1/s.
        swing_time: T, s per step.
        first: ℓ of the odd steps (the left foot's) per direction, m.
        second: ℓ of the even steps (the right foot's, ``step_reach`` of −φ) per direction, m.
        reach: r per direction, m.
    """
    if steps < 0:
        raise ValueError(f"steps={steps}; expected 0 or more")
    decay = np.exp(-omega * swing_time)
    d = np.asarray(reach, dtype=float).copy()
    for k in range(1, steps + 1):
        d = d + (np.asarray(first) if k % 2 else np.asarray(second)) * decay**k
    return omega * d


def bounds(
    angles_deg: np.ndarray,
    ctrl: ControllerConfig,
    robot: RobotConfig,
    *,
    lipm_height: float,
    swing_time: float,
    steps: tuple[int, ...],
) -> dict[int, np.ndarray]:
    """The N-step bounds (m/s) per direction for this robot and controller, N in ``steps``."""
    angles = np.asarray(angles_deg, dtype=float)
    first, second = step_reach(angles, ctrl, robot), step_reach(-angles, ctrl, robot)
    half = (
        robot.foot_length / 2 - ctrl.balance.cop_margin,
        robot.foot_width / 2 - ctrl.balance.cop_margin,
    )
    w = omega(lipm_height, ctrl.gravity)
    return {
        n: capture_bound(
            n,
            omega=w,
            swing_time=swing_time,
            first=first,
            second=second,
            reach=cop_reach(angles, half),
        )
        for n in steps
    }
