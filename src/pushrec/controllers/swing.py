"""Free-foot trajectories: minimum-jerk (quintic) segments, re-planned when the target moves."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec.backends.base import FootState
from pushrec.config import FootTaskConfig, SwingConfig
from pushrec.controllers.kinematics import rot_z, rotvec


@dataclass(frozen=True)
class Quintic:
    """Minimum-jerk polynomial from (x0, v0, a0) at t0 to (x1, 0, 0) at t1, per coordinate."""

    t0: float
    t1: float
    coeffs: np.ndarray  # (6, d)

    @classmethod
    def plan(
        cls, t0: float, t1: float, x0: np.ndarray, v0: np.ndarray, a0: np.ndarray, x1: np.ndarray
    ) -> Quintic:
        """Plan a segment; ``t1`` is at least one millisecond after ``t0``."""
        t = max(t1 - t0, 1e-3)
        x0, v0, a0, x1 = (np.atleast_1d(np.asarray(z, dtype=float)) for z in (x0, v0, a0, x1))
        # Residuals the cubic-to-quintic terms must make up at t1: position, velocity, accel.
        d = x1 - x0 - v0 * t - 0.5 * a0 * t**2
        vt = (-v0 - a0 * t) * t
        at2 = -a0 * t**2
        c3 = (10 * d - 4 * vt + 0.5 * at2) / t**3
        c4 = (-15 * d + 7 * vt - at2) / t**4
        c5 = (6 * d - 3 * vt + 0.5 * at2) / t**5
        coeffs = np.vstack([x0, v0, 0.5 * a0, c3, c4, c5])
        return cls(t0, t0 + t, coeffs)

    def positions(self, ts: np.ndarray) -> np.ndarray:
        """Positions (len(ts), d) at many times at once."""
        s = np.clip(np.asarray(ts, dtype=float) - self.t0, 0.0, self.t1 - self.t0)[:, None]
        c = self.coeffs
        return c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at time t (held constant after t1)."""
        s = min(max(t - self.t0, 0.0), self.t1 - self.t0)
        c = self.coeffs
        x = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        v = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        a = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))
        if t >= self.t1:
            v, a = np.zeros_like(v), np.zeros_like(a)
        return x, v, a


class SwingTrajectory:
    """Sole-centre path of a swing: lift to a clearance, travel, come down below the floor.

    The vertical part rises to ``peak`` over the first ``rise_fraction`` of the swing, then
    descends to ``-depth`` at the end (the path ends below the floor so that the foot lands
    firmly) and stays there; :attr:`contact_time` is when the path crosses the floor.
    The horizontal part is a quintic per axis ending at ``t0 + travel_fraction·duration``,
    re-planned from the current desired state whenever the target moves. To keep the swing foot
    clear of the support foot, a target on the far side of the support foot (a crossing step)
    first moves along the foot's axis until it is ``crossing_distance`` ahead of (or behind)
    the support sole, clear of the support shin, then sideways; a target inside the keep-out
    box (where the soles would overlap) is moved to its nearest edge.
    """

    def __init__(
        self,
        *,
        t0: float,
        start: np.ndarray,
        target_xy: np.ndarray,
        duration: float,
        clearance: float,
        depth: float,
        rise_fraction: float,
        travel_fraction: float,
        keep_out: tuple[np.ndarray, np.ndarray],
        crossing_distance: float,
        crossing_x_fraction: float,
        retarget_tolerance: float,
        max_step: float,
    ) -> None:
        self.t0 = t0
        self.duration = duration
        self.t_travel = t0 + travel_fraction * duration
        self.keep_centre, self.keep_half = (np.asarray(k, dtype=float) for k in keep_out)
        self.crossing_distance = crossing_distance
        self.crossing_x_fraction = crossing_x_fraction
        self.retarget_tolerance = retarget_tolerance
        self.max_step = max_step
        z0 = np.array([start[2]])
        zero = np.zeros(1)
        peak = np.array([max(start[2], 0.0) + clearance])
        t_peak = t0 + rise_fraction * duration
        self._rise = Quintic.plan(t0, t_peak, z0, zero, zero, peak)
        self._fall = Quintic.plan(t_peak, t0 + duration, peak, zero, zero, np.array([-depth]))
        ts = np.linspace(t_peak, t0 + duration, 200)
        z = self._fall.positions(ts)[:, 0]
        self.contact_time = float(ts[np.argmax(z <= 0.0)]) if np.any(z <= 0.0) else t0 + duration
        self.target_xy = np.full(2, np.nan)
        self._side = float(np.sign(start[1] - self.keep_centre[1])) or 1.0
        zero2 = np.zeros(2)
        self._x = Quintic.plan(t0, self.t_travel, start[:1], zero2[:1], zero2[:1], start[:1])
        self._y = Quintic.plan(t0, self.t_travel, start[1:2], zero2[:1], zero2[:1], start[1:2])
        self._y_hold = self._y
        self._t_side = t0
        self.retarget(t0, target_xy)

    @classmethod
    def from_config(
        cls,
        sw: SwingConfig,
        *,
        t0: float,
        start: np.ndarray,
        target_xy: np.ndarray,
        keep_out: tuple[np.ndarray, np.ndarray],
    ) -> SwingTrajectory:
        """A swing with the timing, heights and crossing rule of ``controller.swing``."""
        return cls(
            t0=t0,
            start=start,
            target_xy=target_xy,
            duration=sw.duration,
            clearance=sw.clearance,
            depth=sw.depth,
            rise_fraction=sw.rise_fraction,
            travel_fraction=sw.travel_fraction,
            keep_out=keep_out,
            crossing_distance=sw.crossing_distance,
            crossing_x_fraction=sw.crossing_x_fraction,
            retarget_tolerance=sw.retarget_tolerance,
            max_step=sw.max_step,
        )

    def _forbidden(self, rel: np.ndarray) -> bool:
        """Whether the swing foot cannot land here (``rel``: relative to the support sole).

        Forbidden: overlapping soles, or a crossing step that would pass through the support
        shin.
        """
        overlap = bool(np.all(np.abs(rel) < self.keep_half))
        crossing = self._side * rel[1] < 0.0 and abs(rel[0]) < self.crossing_distance
        return overlap or crossing

    def reachable(self, target_xy: np.ndarray) -> np.ndarray:
        """The nearest landing spot to ``target_xy`` that is not forbidden (world, no yaw).

        Targets farther than ``max_step`` from the support sole are pulled in to that distance
        (beyond it the swing leg would be straight: out of reach and singular).
        """
        target = np.asarray(target_xy, dtype=float)
        rel = target - self.keep_centre
        dist = float(np.hypot(rel[0], rel[1]))
        if dist > self.max_step:
            rel = rel * (self.max_step / dist)
            target = self.keep_centre + rel
        if not self._forbidden(rel):
            return target.copy()
        sx = float(np.sign(rel[0])) or 1.0
        candidates = [
            np.array([rel[0], self._side * self.keep_half[1]]),  # beside, own side
            np.array([sx * self.keep_half[0], rel[1]]),  # ahead of / behind the support sole
            np.array([sx * self.crossing_distance, rel[1]]),  # a crossing step, shin cleared
        ]
        allowed = [c for c in candidates if not self._forbidden(c + np.sign(c - rel) * 1e-9)]
        best = min(allowed, key=lambda c: float(np.sum((c - rel) ** 2)))
        return self.keep_centre + best

    def retarget(self, t: float, target_xy: np.ndarray) -> None:
        """Move the landing point; the path stays smooth from the current desired state."""
        target = self.reachable(target_xy)
        moved = (
            float(np.max(np.abs(target - self.target_xy)))
            if self.target_xy[0] == self.target_xy[0]
            else 1.0
        )
        if moved < self.retarget_tolerance or t >= self.t_travel:
            return
        self.target_xy = target
        x, vx, ax = self._x(t)
        y, vy, ay = self._y_at(t)
        crossing = self._side * (target[1] - self.keep_centre[1]) < self.keep_half[1]
        t_side = t
        if crossing:
            # Travel along x first (over a fraction of the remaining time), and start the
            # sideways motion once the x path is clear of the support shin.
            t_x = t + self.crossing_x_fraction * (self.t_travel - t)
            self._x = Quintic.plan(t, t_x, x, vx, ax, target[:1])
            ts = np.linspace(t, t_x, 50)
            xs = self._x.positions(ts)[:, 0]
            clear = np.abs(xs - self.keep_centre[0]) >= self.crossing_distance
            t_side = float(ts[np.argmax(clear)]) if clear.any() else t_x
        else:
            self._x = Quintic.plan(t, self.t_travel, x, vx, ax, target[:1])
        if t_side > t:
            # Hold y (decelerating smoothly) until t_side, then move.
            self._y_hold = Quintic.plan(t, t_side, y, vy, ay, y + vy * (t_side - t) / 2)
            y1 = self._y_hold(t_side - 1e-9)[0]
            self._y = Quintic.plan(t_side, self.t_travel, y1, np.zeros(1), np.zeros(1), target[1:2])
            self._t_side = t_side
        else:
            self._y = Quintic.plan(t, self.t_travel, y, vy, ay, target[1:2])
            self._t_side = t

    def _y_at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if t < self._t_side:
            return self._y_hold(t)
        return self._y(t)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired sole position, velocity, acceleration (3,) at time t."""
        x, vx, ax = self._x(t)
        y, vy, ay = self._y_at(t)
        seg = self._rise if t < self._rise.t1 else self._fall
        z, vz, az = seg(t)
        return np.concatenate([x, y, z]), np.concatenate([vx, vy, vz]), np.concatenate([ax, ay, az])


def foot_task_acc(
    foot: FootState,
    *,
    pos: np.ndarray,
    vel: np.ndarray,
    acc: np.ndarray,
    yaw: float,
    gains: FootTaskConfig,
) -> np.ndarray:
    """Desired sole acceleration (linear, angular; world) from a PD about a path, foot flat."""
    lin = acc + gains.kp * (pos - foot.pos) + gains.kd * (vel - foot.lin_vel)
    ang = gains.rot_kp * rotvec(rot_z(yaw) @ foot.rot.T) - gains.rot_kd * foot.ang_vel
    return np.concatenate([lin, ang])
