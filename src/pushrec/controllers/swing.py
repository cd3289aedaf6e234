"""Free-foot trajectories: minimum-jerk (quintic) segments, re-planned when the target moves."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pushrec.backends.base import FootState
from pushrec.config import FootTaskConfig, SwingConfig
from pushrec.controllers.kinematics import _heading_error


def _sign(x: float) -> float:
    """−1, 0 or +1, as ``numpy.sign``."""
    return float((x > 0.0) - (x < 0.0))


def _floats(z: np.ndarray | list[float] | float) -> list[float]:
    """A scalar or a vector as a list of plain floats."""
    if isinstance(z, list):
        return [float(v) for v in z]
    if isinstance(z, float | int):
        return [float(z)]
    if isinstance(z, np.ndarray) and z.ndim == 1 and z.dtype == np.float64:
        return z.tolist()
    return np.atleast_1d(np.asarray(z, dtype=float)).tolist()


class Quintic:
    """Minimum-jerk polynomial from (x0, v0, a0) at t0 to (x1, 0, 0) at t1, per coordinate."""

    __slots__ = ("_coeffs", "_rows", "t0", "t1")

    def __init__(self, t0: float, t1: float, rows: list[tuple[float, ...]]) -> None:
        self.t0, self.t1 = float(t0), float(t1)
        # Per coordinate, the six coefficients as plain floats: evaluating a few coordinates
        # in Python is several times faster than NumPy on (6, d) arrays, and gives the same
        # numbers.
        self._rows = rows
        self._coeffs: np.ndarray | None = None

    @property
    def coeffs(self) -> np.ndarray:
        """The coefficients (6, d), lowest power first."""
        if self._coeffs is None:
            self._coeffs = np.array(self._rows, dtype=float).T
        return self._coeffs

    @classmethod
    def plan(
        cls, t0: float, t1: float, x0: np.ndarray, v0: np.ndarray, a0: np.ndarray, x1: np.ndarray
    ) -> Quintic:
        """Plan a segment; ``t1`` is at least one millisecond after ``t0``."""
        t = max(t1 - t0, 1e-3)
        t2, t3, t4, t5 = t**2, t**3, t**4, t**5
        rows = []
        for x0_, v0_, a0_, x1_ in zip(
            _floats(x0), _floats(v0), _floats(a0), _floats(x1), strict=True
        ):
            # Residuals the cubic-to-quintic terms must make up at t1: position, velocity, accel.
            d = x1_ - x0_ - v0_ * t - 0.5 * a0_ * t2
            vt = (-v0_ - a0_ * t) * t
            at2 = -a0_ * t2
            c3 = (10 * d - 4 * vt + 0.5 * at2) / t3
            c4 = (-15 * d + 7 * vt - at2) / t4
            c5 = (6 * d - 3 * vt + 0.5 * at2) / t5
            rows.append((x0_, v0_, 0.5 * a0_, c3, c4, c5))
        return cls(t0, t0 + t, rows)

    def values_into(self, t: float, out: np.ndarray) -> None:
        """Position, velocity and acceleration at time t into ``out`` (3, d), compiled.

        The same polynomial and operations as :meth:`values` (the same numbers), for a path
        of several coordinates evaluated every control tick.
        """
        _quintic_values(self.coeffs, self.t0, self.t1, t, out)

    def positions(self, ts: np.ndarray) -> np.ndarray:
        """Positions (len(ts), d) at many times at once."""
        s = np.clip(np.asarray(ts, dtype=float) - self.t0, 0.0, self.t1 - self.t0)[:, None]
        c = self.coeffs
        return c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))

    def values(self, t: float) -> tuple[list[float], list[float], list[float]]:
        """Position, velocity and acceleration at time t as lists (held after t1)."""
        s = min(max(t - self.t0, 0.0), self.t1 - self.t0)
        xs, vs, acs = [], [], []
        held = t >= self.t1
        for c0, c1, c2, c3, c4, c5 in self._rows:
            xs.append(c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5)))))
            if held:
                vs.append(0.0)
                acs.append(0.0)
            else:
                vs.append(c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5))))
                acs.append(2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5)))
        return xs, vs, acs

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at time t (held constant after t1)."""
        x, v, a = self.values(t)
        return np.array(x), np.array(v), np.array(a)


@njit(cache=True)
def _quintic_values(c: np.ndarray, t0: float, t1: float, t: float, out: np.ndarray) -> None:
    """:meth:`Quintic.values` of coefficients ``c`` (6, d) into ``out`` (3, d)."""
    s = min(max(t - t0, 0.0), t1 - t0)
    held = t >= t1
    for j in range(c.shape[1]):
        c0, c1, c2, c3, c4, c5 = c[0, j], c[1, j], c[2, j], c[3, j], c[4, j], c[5, j]
        out[0, j] = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        if held:
            out[1, j] = 0.0
            out[2, j] = 0.0
        else:
            out[1, j] = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
            out[2, j] = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))


@njit(cache=True)
def _linspace_at(start: float, stop: float, num: int, i: int) -> float:
    """Sample ``i`` of ``numpy.linspace(start, stop, num)``, rounded as NumPy does."""
    if num == 1:
        return start
    if i == num - 1:
        return stop
    delta = stop - start
    div = num - 1
    step = delta / div
    if step == 0.0:
        return float(i) / div * delta + start
    return float(i) * step + start


@njit(cache=True)
def _position(c: np.ndarray, t0: float, t1: float, t: float) -> float:
    """The position of one coordinate's quintic ``c`` (6,) at time t (:meth:`Quintic.positions`)."""
    s = min(max(t - t0, 0.0), t1 - t0)
    return c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))


@njit(cache=True)
def _first_on_floor(
    c: np.ndarray, t0: np.ndarray, t1: np.ndarray, start: float, stop: float, num: int
) -> float:
    """The first of ``numpy.linspace(start, stop, num)`` at which a path is at or below 0.

    The path's pieces: coefficients ``c`` (k, 6) over windows ``[t0, t1)``, each time on the
    first piece that ends after it (the last from its end on). The last sample if it never
    gets there.
    """
    k = c.shape[0]
    for i in range(num):
        t = _linspace_at(start, stop, num, i)
        j = 0
        while j < k - 1 and not t < t1[j]:
            j += 1
        if _position(c[j], t0[j], t1[j], t) <= 0.0:
            return t
    return _linspace_at(start, stop, num, num - 1)


@njit(cache=True)
def _first_clear(
    c: np.ndarray, t0: float, t1: float, start: float, stop: float, num: int, centre: float,
    distance: float,
) -> float:  # fmt: skip
    """The first of ``numpy.linspace(start, stop, num)`` at which ``|x − centre| ≥ distance``.

    ``x``: the quintic ``c`` (6,) over ``[t0, t1]``. The last sample if never.
    """
    for i in range(num):
        t = _linspace_at(start, stop, num, i)
        if abs(_position(c, t0, t1, t) - centre) >= distance:
            return t
    return _linspace_at(start, stop, num, num - 1)


class Path:
    """One coordinate's path: quintic moves to goals in fixed time windows, holding between.

    ``moves`` are ``(t_start, t_end, goal)``, in order. :meth:`plan` rebuilds the pieces from a
    time ``t`` and the desired state there: the move under way is re-planned from that state to
    its goal over what is left of its window; a gap before the next move is a smooth stop (the
    velocity decays to zero); the coordinate holds its last goal after the last window.
    """

    def __init__(self, t: float, x0: np.ndarray, moves: list[tuple[float, float, float]]) -> None:
        self.moves = list(moves)
        self.pieces: list[Quintic] = []
        zero = np.zeros(1)
        self.plan(t, np.atleast_1d(x0).astype(float), zero, zero)

    def plan(self, t: float, x: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        """Re-plan from time ``t`` and desired state ``(x, v, a)`` (each (1,))."""
        pieces: list[Quintic] = []
        tc = t
        for t_start, t_end, goal in self.moves:
            if t_end <= tc:
                continue
            if t_start > tc + 1e-9:
                # A smooth stop until the move starts (an exact hold when at rest).
                rest = x + v * (t_start - tc) / 2
                pieces.append(Quintic.plan(tc, t_start, x, v, a, rest))
                x, v, a, tc = rest, np.zeros(1), np.zeros(1), t_start
            pieces.append(Quintic.plan(tc, t_end, x, v, a, np.array([goal])))
            x, v, a, tc = np.array([goal]), np.zeros(1), np.zeros(1), t_end
        if not pieces:
            pieces.append(Quintic.plan(tc, tc, x, np.zeros(1), np.zeros(1), x))
        self.pieces = pieces

    def retarget(self, t: float, goals: list[float]) -> None:
        """New goals for the moves (same windows), re-planned from the desired state at ``t``."""
        x, v, a = self(t)
        self.moves = [(t0, t1, g) for (t0, t1, _), g in zip(self.moves, goals, strict=True)]
        self.plan(t, x, v, a)

    def _piece(self, t: float) -> Quintic:
        for q in self.pieces:
            if t < q.t1:
                return q
        return self.pieces[-1]

    def positions(self, ts: np.ndarray) -> np.ndarray:
        """Positions (len(ts),) at many times at once."""
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        out = np.empty(len(ts))
        # Each time on the first piece that ends after it (the last piece from its end on).
        which = np.searchsorted([q.t1 for q in self.pieces], ts, side="right")
        which = np.minimum(which, len(self.pieces) - 1)
        for k in np.unique(which):
            mask = which == k
            out[mask] = self.pieces[k].positions(ts[mask])[:, 0]
        return out

    def first_on_floor(self, start: float, stop: float, num: int) -> float:
        """The first of ``numpy.linspace(start, stop, num)`` at which the path is at or below 0.

        The last sample if it never gets there (the same answer as sampling :meth:`positions`).
        """
        rows = [q._rows[0] for q in self.pieces]
        return _first_on_floor(
            np.array(rows),
            np.array([q.t0 for q in self.pieces]),
            np.array([q.t1 for q in self.pieces]),
            float(start),
            float(stop),
            num,
        )

    def values(self, t: float) -> tuple[list[float], list[float], list[float]]:
        """Position, velocity and acceleration (each a one-element list) at time t."""
        return self._piece(t).values(t)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration (each (1,)) at time t."""
        return self._piece(t)(t)


def swing_duration(sw: SwingConfig, travel: float) -> float:
    """An ordinary step's swing time, chosen at the decision event by how far the foot goes.

    ``short_duration`` for a travel of ``short_travel`` or less, ``duration`` from
    ``long_travel`` on, linear in between: a short step lands sooner, before the capture point
    runs away, and a long one keeps the time its hip torque needs.
    """
    lo, hi = sw.short_travel, sw.long_travel
    if travel <= lo:
        return sw.short_duration
    if travel >= hi:
        return sw.duration
    return sw.short_duration + (sw.duration - sw.short_duration) * (travel - lo) / (hi - lo)


class SwingTrajectory:
    """Sole-centre path of a swing: lift to a clearance, travel, come down below the floor.

    An ordinary step rises to ``start + clearance`` over the first ``rise_fraction`` of
    ``duration``, then descends to ``-depth`` at the end (the path ends below the floor so that
    the foot lands firmly) and stays there; :attr:`contact_time` is when the path crosses the
    floor. Its horizontal part is a quintic per axis ending at ``t0 + travel_fraction·duration``,
    re-planned from the current desired state whenever the target moves. A target in the band
    ahead of or behind the support foot (a tandem step) first moves along the foot's axis until
    it is ``crossing_distance`` ahead of (or behind) the support sole, clear of the support
    shin, then sideways; a target inside the keep-out box (where the soles would overlap) is
    moved to its nearest edge.

    A crossing step (``crossing``: the caller's choice when the swing starts; the stepping
    controller makes it when the LIPM capture point is beyond the support foot's far side, so
    that the push's direction decides, not a learned offset) takes ``crossing_duration`` in
    three stages so that the swing foot passes in front of (or behind) the support foot and
    shin, high: until ``crossing_lift_fraction`` it rises to
    ``crossing_clearance`` above the floor and moves along x to ``crossing_distance`` ahead of
    (behind) the support sole; until ``crossing_over_fraction`` it moves sideways to the
    target's y at that height; then it moves along x to the target and comes down. It may land
    anywhere beyond the support sole's far edge; a target that moves back is held at that edge.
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
        tandem_x_fraction: float,
        crossing_duration: float,
        crossing_clearance: float,
        crossing_lift_fraction: float,
        crossing_over_fraction: float,
        retarget_tolerance: float,
        max_step: float,
        side: float,
        crossing: bool = False,
        tandem_x_fraction_behind: float | None = None,
        max_step_behind: float | None = None,
    ) -> None:
        self.t0 = t0
        self.keep_centre, self.keep_half = (np.asarray(k, dtype=float) for k in keep_out)
        self._centre = (float(self.keep_centre[0]), float(self.keep_centre[1]))
        self._half = (float(self.keep_half[0]), float(self.keep_half[1]))
        self.crossing_distance = crossing_distance
        self.tandem_x_fraction = tandem_x_fraction
        self.tandem_x_fraction_behind = (
            tandem_x_fraction if tandem_x_fraction_behind is None else tandem_x_fraction_behind
        )
        self.retarget_tolerance = retarget_tolerance
        self.max_step = max_step
        self.max_step_behind = max_step if max_step_behind is None else max_step_behind
        # Which side of the support foot the swing foot belongs on: the left foot's is the
        # left, +1, even when a follow-up step starts with the feet in line or crossed.
        self._side = side
        self.target_xy = np.full(2, np.nan)
        self.crossing = False
        first = self.reachable(target_xy)
        self.crossing = crossing
        self.ahead = -1.0 if first[0] - self.keep_centre[0] < -self.keep_half[0] else 1.0
        self.t_lift = t0 + crossing_lift_fraction * crossing_duration
        if self.crossing:
            self.duration = crossing_duration
            self.t_travel = t0 + crossing_duration
            t_over = t0 + crossing_over_fraction * crossing_duration
            z_moves = [(t0, self.t_lift, crossing_clearance), (t_over, self.t_travel, -depth)]
            clear_x = float(self.keep_centre[0] + self.ahead * crossing_distance)
            self._cx = Path(
                t0, start[:1], [(t0, self.t_lift, clear_x), (t_over, self.t_travel, 0.0)]
            )
            self._cy = Path(t0, start[1:2], [(self.t_lift, t_over, float(start[1]))])
        else:
            self.duration = duration
            self.t_travel = t0 + travel_fraction * duration
            t_peak = t0 + rise_fraction * duration
            peak = max(float(start[2]), 0.0) + clearance
            z_moves = [(t0, t_peak, peak), (t_peak, t0 + duration, -depth)]
        self._z = Path(t0, start[2:3], z_moves)
        # When the path crosses the floor, to 1/200 of its descent.
        self.contact_time = self._z.first_on_floor(z_moves[-1][0], z_moves[-1][1], 200)
        zero = np.zeros(1)
        self._x = Quintic.plan(t0, self.t_travel, start[:1], zero, zero, start[:1])
        self._y = Quintic.plan(t0, self.t_travel, start[1:2], zero, zero, start[1:2])
        self._y_hold = self._y
        self._t_side = t0
        self._asked: tuple[float, float] | None = None  # retarget's last target, and its spot
        self._reached = self.target_xy
        self.retarget(t0, target_xy)

    @property
    def side(self) -> float:
        """+1 if the swing foot belongs on the support foot's left, −1 on its right."""
        return self._side

    @classmethod
    def from_config(
        cls,
        sw: SwingConfig,
        *,
        t0: float,
        start: np.ndarray,
        target_xy: np.ndarray,
        keep_out: tuple[np.ndarray, np.ndarray],
        side: float,
        crossing: bool = False,
        duration: float | None = None,
    ) -> SwingTrajectory:
        """A swing with the timing, heights and crossing rules of ``controller.swing``.

        ``side``: +1 for a swing foot that belongs on the support foot's left (the left foot),
        −1 on its right. ``duration``: an ordinary step's (default ``sw.duration``; see
        :func:`swing_duration`).
        """
        return cls(
            t0=t0,
            start=start,
            target_xy=target_xy,
            duration=sw.duration if duration is None else duration,
            clearance=sw.clearance,
            depth=sw.depth,
            rise_fraction=sw.rise_fraction,
            travel_fraction=sw.travel_fraction,
            keep_out=keep_out,
            crossing_distance=sw.crossing_distance,
            tandem_x_fraction=sw.tandem_x_fraction,
            tandem_x_fraction_behind=sw.tandem_x_fraction_behind,
            crossing_duration=sw.crossing_duration,
            crossing_clearance=sw.crossing_clearance,
            crossing_lift_fraction=sw.crossing_lift_fraction,
            crossing_over_fraction=sw.crossing_over_fraction,
            retarget_tolerance=sw.retarget_tolerance,
            max_step=sw.max_step,
            max_step_behind=sw.max_step_behind,
            side=side,
            crossing=crossing,
        )

    def beyond(self, spot: np.ndarray) -> bool:
        """Whether a spot is beyond the support sole's far edge (where a crossing step lands)."""
        return self._side * (spot[1] - self.keep_centre[1]) <= -self.keep_half[1] + 1e-9

    def _forbidden(self, rx: float, ry: float) -> bool:
        """Whether the swing foot cannot land here (``rx, ry``: relative to the support sole).

        Forbidden: overlapping soles; for a swing that is not a crossing step, a spot on the
        far side that it would reach through the support shin.
        """
        hx, hy = self._half
        overlap = abs(rx) < hx and abs(ry) < hy
        through = not self.crossing and self._side * ry < 0.0 and abs(rx) < self.crossing_distance
        return overlap or through

    def reachable(self, target_xy: np.ndarray) -> np.ndarray:
        """The nearest landing spot to ``target_xy`` that is not forbidden (world, no yaw).

        Targets farther than ``max_step`` from the support sole are pulled in to that distance
        (beyond it the swing leg would be straight: out of reach and singular); behind the
        support sole the reach is the half-ellipse of semi-axes ``max_step_behind`` (along x)
        and ``max_step`` (across), since the hip extends less far than it flexes. A crossing
        step lands beyond the support sole's far edge. (Plain floats: this runs every swing
        tick.)
        """
        (kx, ky), (hx, hy) = self._centre, self._half
        tx, ty = float(target_xy[0]), float(target_xy[1])
        rx, ry = tx - kx, ty - ky
        dist = float(np.hypot(rx, ry))  # libm's hypot (math.hypot rounds differently)
        if dist > self.max_step:
            k = self.max_step / dist
            rx, ry = rx * k, ry * k
            tx, ty = kx + rx, ky + ry
        if rx < 0.0 and self.max_step_behind < self.max_step:
            scale = float(np.hypot(rx / self.max_step_behind, ry / self.max_step))
            if scale > 1.0:
                rx, ry = rx / scale, ry / scale
                tx, ty = kx + rx, ky + ry
        if self.crossing:
            far = -self._side * hy
            if self._side * ry > self._side * far:
                ry = far
            return np.array([kx + rx, ky + ry])
        if not self._forbidden(rx, ry):
            return np.array([tx, ty])
        sx = 1.0 if rx == 0.0 else math.copysign(1.0, rx)
        candidates = [
            (rx, self._side * hy),  # beside, own side
            (sx * hx, ry),  # ahead of / behind the support sole
            (sx * self.crossing_distance, ry),  # a tandem step, shin cleared
        ]
        allowed = [
            (cx, cy)
            for cx, cy in candidates
            if not self._forbidden(cx + _sign(cx - rx) * 1e-9, cy + _sign(cy - ry) * 1e-9)
        ]
        bx, by = min(allowed, key=lambda c: (c[0] - rx) ** 2 + (c[1] - ry) ** 2)
        return np.array([kx + bx, ky + by])

    def retarget(self, t: float, target_xy: np.ndarray) -> None:
        """Move the landing point; the path stays smooth from the current desired state."""
        asked = (float(target_xy[0]), float(target_xy[1]))
        if asked != self._asked:  # reachable() is a function of the target only, once built
            self._asked, self._reached = asked, self.reachable(target_xy)
        target = self._reached
        (nx, ny), (ox, oy) = target.tolist(), self.target_xy.tolist()
        moved = max(abs(nx - ox), abs(ny - oy)) if ox == ox else 1.0  # NaN: no target yet
        if moved < self.retarget_tolerance or t >= self.t_travel:
            return
        self.target_xy = target
        if self.crossing:
            self._cx.retarget(t, [self._cx.moves[0][2], float(target[0])])
            self._cy.retarget(t, [float(target[1])])
            return
        x, vx, ax = self._x.values(t)
        y, vy, ay = self._y_path(t).values(t)
        tx, ty = float(target[0]), float(target[1])
        tandem = self._side * (ty - self._centre[1]) < self._half[1]
        t_side = t
        if tandem:
            # Travel along x first (over a fraction of the remaining time), and start the
            # sideways motion once the x path is clear of the support shin.
            behind = tx < self._centre[0]
            fraction = self.tandem_x_fraction_behind if behind else self.tandem_x_fraction
            t_x = t + fraction * (self.t_travel - t)
            self._x = Quintic.plan(t, t_x, x, vx, ax, [tx])
            t_side = _first_clear(
                np.array(self._x._rows[0]), self._x.t0, self._x.t1, t, t_x, 50,
                self._centre[0], self.crossing_distance,
            )  # fmt: skip
        else:
            self._x = Quintic.plan(t, self.t_travel, x, vx, ax, [tx])
        if t_side > t:
            # Hold y (decelerating smoothly) until t_side, then move.
            rest = [y[0] + vy[0] * (t_side - t) / 2]
            self._y_hold = Quintic.plan(t, t_side, y, vy, ay, rest)
            y1 = self._y_hold.values(t_side - 1e-9)[0]
            self._y = Quintic.plan(t_side, self.t_travel, y1, [0.0], [0.0], [ty])
            self._t_side = t_side
        else:
            self._y = Quintic.plan(t, self.t_travel, y, vy, ay, [ty])
            self._t_side = t

    def _y_path(self, t: float) -> Quintic:
        """The sideways segment in force at time t (the hold before a tandem step's y move)."""
        return self._y_hold if t < self._t_side else self._y

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired sole position, velocity, acceleration (3,) at time t."""
        if self.crossing:
            (x, vx, ax), (y, vy, ay) = self._cx.values(t), self._cy.values(t)
        else:
            (x, vx, ax), (y, vy, ay) = self._x.values(t), self._y_path(t).values(t)
        z, vz, az = self._z.values(t)
        return np.array(x + y + z), np.array(vx + vy + vz), np.array(ax + ay + az)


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
    out = np.empty(6)
    _foot_task_acc(
        foot.pos,
        foot.rot,
        foot.lin_vel,
        foot.ang_vel,
        np.asarray(pos, dtype=float),
        np.asarray(vel, dtype=float),
        np.asarray(acc, dtype=float),
        float(yaw),
        float(gains.kp),
        float(gains.kd),
        float(gains.rot_kp),
        float(gains.rot_kd),
        out,
    )
    return out


@njit(cache=True)
def _foot_task_acc(
    foot_pos: np.ndarray,
    foot_rot: np.ndarray,
    foot_vel: np.ndarray,
    foot_ang_vel: np.ndarray,
    pos: np.ndarray,
    vel: np.ndarray,
    acc: np.ndarray,
    yaw: float,
    kp: float,
    kd: float,
    rot_kp: float,
    rot_kd: float,
    out: np.ndarray,
) -> None:
    """:func:`foot_task_acc`, compiled, into ``out``."""
    for i in range(3):
        out[i] = acc[i] + kp * (pos[i] - foot_pos[i]) + kd * (vel[i] - foot_vel[i])
    err = _heading_error(yaw, foot_rot)
    for i in range(3):
        out[3 + i] = rot_kp * err[i] - rot_kd * foot_ang_vel[i]
