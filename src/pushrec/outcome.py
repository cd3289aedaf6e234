"""The end of a trial: the monitors that read states and the rules that decide the outcome.

:class:`EndRules` is called once per control tick, before the controller, with the state and
the phase the control systems report; it returns the outcome when the trial is over (or
raises :class:`NumericalFailure`). The rules, in order:

1. blow-up: a non-finite state, a simulator instability flag, or a CoM faster than
   ``trial.max_com_speed`` → :class:`NumericalFailure` (outcome ``error``);
2. fall: the CoM below ``trial.fall_com_height``, a body other than a foot on the floor, or
   the torso's CoM below ``trial.fall_torso_height`` → ``fell``;
3. in the stopping stance: the top of stance (minimum of Eq. 1) is tracked; the trailing foot
   back on the floor after it lifted off (or ``trial.second_step.liftoff_timeout`` after
   touchdown) → ``stepped``; a Stopped State held for ``stopped.dwell`` → ``stopped``.
   With ``trial.max_steps`` > 1 only the last stance allowed can end as ``stepped``: before
   it, the trailing foot coming down ends nothing (the stance lifts it again, or the control
   systems step again when the stance cannot stop the robot); the measures (top of stance,
   stopping error) are those of the first stance;
4. the time limit ``trial.duration``: ``stopped`` if the robot never needed a step and is in
   a Stopped State, else ``timeout``.

The rules read their own config blocks only (``trial``, ``stopped``, ``measures``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pushrec import lipm
from pushrec.backends.base import RobotState
from pushrec.config import StoppedConfig, TrialConfig
from pushrec.records import Phase


class NumericalFailure(ArithmeticError):
    """The simulation failed numerically (instability flag, non-finite state, blow-up)."""


def other_side(side: str) -> str:
    """The other foot."""
    return "left" if side == "right" else "right"


@dataclass
class TopOfStance:
    """Tracks the minimum of Eq. 1 over a stopping stance: the stopping error and its state."""

    height: float  # l, m
    gravity: float  # m/s²
    error: float = float("inf")  # J/kg, the stopping error so far
    state: RobotState | None = None  # the top-of-stance state

    def update(self, state: RobotState, support: str) -> float:
        """Add one sample; returns its energy."""
        (cx, cy, _), (ax, ay, _) = state.com.tolist(), state.feet[support].pos.tolist()
        e = lipm.stopping_energy(
            (cx - ax, cy - ay), state.com_vel.tolist(), self.height, self.gravity
        )
        if e < self.error:
            self.error, self.state = e, state
        return e


class StoppedStateMonitor:
    """Stopped State detector (paper §II).

    All four quantities under their thresholds, only the support foot on the floor (or, in a
    stance on both feet, the support foot and no other body), held for ``dwell`` seconds (a
    transient pass at top of stance is not a stop).
    """

    def __init__(self, thresholds: StoppedConfig) -> None:
        self.th = thresholds
        self.since: float | None = None

    @staticmethod
    def instantaneous(
        state: RobotState, support: str, th: StoppedConfig, double: bool = False
    ) -> bool:
        """Whether the state is under every threshold right now (``double``: on both feet)."""
        return (
            _norm(state.com_vel) < th.com_speed
            and _norm(state.angmom) < th.angular_momentum
            and _norm(state.com_acc) < th.com_acceleration
            and _norm(state.angmom_rate) < th.angular_momentum_rate
            and state.feet[support].in_contact
            and (double or not state.feet[other_side(support)].in_contact)
            and not state.other_contact
        )

    def update(self, state: RobotState, support: str, double: bool = False) -> bool:
        """Add one sample; True once the conditions have held for the dwell."""
        if self.instantaneous(state, support, self.th, double):
            if self.since is None:
                self.since = state.time
            return state.time - self.since >= self.th.dwell - 1e-9
        self.since = None
        return False


def _norm(v: np.ndarray) -> float:
    """Euclidean length of a short vector (plain floats: this runs every control tick)."""
    return math.hypot(*v.tolist())


def has_fallen(state: RobotState, min_com_height: float) -> bool:
    """A fall: the CoM below ``min_com_height`` (m), or a body other than a foot on the floor."""
    return bool(state.com[2] < min_com_height or state.other_contact)


class EndRules:
    """The outcome rules of one trial (see the module docstring).

    Args:
        trial: the ``trial`` block (time limit, falls, second step, blow-up guard).
        stopped: the Stopped State thresholds.
        lipm_height: l of Eq. 1, m (``measures.lipm_height``).
        gravity: m/s².
        torso_com: (3,) the torso's CoM in the torso frame, m (for the torso-height fall).
        t_end: simulation time of the time limit, s.
    """

    def __init__(
        self,
        trial: TrialConfig,
        stopped: StoppedConfig,
        *,
        lipm_height: float,
        gravity: float,
        torso_com: np.ndarray,
        t_end: float,
    ) -> None:
        self.trial, self.stopped = trial, stopped
        self.torso_com = np.asarray(torso_com, dtype=float)
        self._torso_com = self.torso_com.tolist()
        self.t_end = t_end
        self.top = TopOfStance(height=lipm_height, gravity=gravity)
        self.monitor = StoppedStateMonitor(stopped)
        self._prev: RobotState | None = None
        self._stance_start: float | None = None
        self._lifted = False
        self._stances = 0  # stopping stances begun
        self._double = False  # the current stance is on both feet (Phase.DOUBLE seen)

    def _blown_up(self, s: RobotState, warnings: dict[str, int] | None) -> None:
        vel = s.com_vel.tolist()
        if not all(map(math.isfinite, s.com.tolist() + vel)):
            raise NumericalFailure(f"non-finite state at t = {s.time:.3f} s")
        if warnings is not None:
            raise NumericalFailure(f"simulator instability: {warnings}")
        speed = math.hypot(*vel)
        if speed > self.trial.max_com_speed:
            raise NumericalFailure(
                f"numerically unstable: CoM speed {speed:.2f} m/s exceeds "
                f"trial.max_com_speed={self.trial.max_com_speed} m/s"
            )

    def _fallen(self, s: RobotState) -> bool:
        low = self.trial.fall_torso_height
        if has_fallen(s, self.trial.fall_com_height):
            return True
        if low is None:
            return False
        r, c = s.base_rot[2].tolist(), self._torso_com
        return float(s.base_pos[2]) + (r[0] * c[0] + r[1] * c[1] + r[2] * c[2]) < low

    def _lifts_off(self, s: RobotState, support: str) -> bool:
        """Whether the trailing foot is off the floor and clear of it."""
        trailing = s.feet[other_side(support)]
        height = trailing.pos[2] - s.feet[support].pos[2]
        return not trailing.in_contact and height > self.trial.second_step.liftoff_height

    def _stance(self, s: RobotState, phase: Phase, support: str, final: bool) -> str | None:
        """Rules of the stopping stance: top of stance, a second step, the Stopped State."""
        prev = self._prev
        if self._stance_start is None:
            # Touchdown happened at the previous tick: its state opens the stance.
            assert prev is not None
            self._stance_start = prev.time
            self._stances += 1
            if self._stances == 1:
                self.top.update(prev, support)
            self._lifted = self._lifts_off(prev, support)
        elif phase is Phase.STANCE and prev is not None:
            self._lifted = self._lifted or self._lifts_off(prev, support)
        if self._stances == 1:
            self.top.update(s, support)
        # A stance on both feet keeps the trailing foot down by design: no second step.
        self._double = self._double or phase is Phase.DOUBLE
        second = self.trial.second_step
        trailing = s.feet[other_side(support)]
        late = s.time - self._stance_start > second.liftoff_timeout
        if (
            final
            and not self._double
            and trailing.normal_force > second.force
            and (self._lifted or late)
        ):
            return "stepped"
        if self.monitor.update(s, support, self._double):
            return "stopped"
        return None

    def check(
        self,
        s: RobotState,
        *,
        phase: Phase,
        support: str,
        warnings: dict[str, int] | None,
        final: bool = True,
    ) -> str | None:
        """The outcome if the trial ends at this state, else None.

        Args:
            s: the state now.
            phase: the phase the control systems report (after the previous tick).
            support: the side of the support foot.
            warnings: the simulator's instability warnings, or None when it has none.
            final: whether the current (or next) stance is the last one allowed
                (``trial.max_steps``): only then does the trailing foot coming down end it.

        Raises:
            NumericalFailure: at a blow-up.
        """
        self._blown_up(s, warnings)
        try:
            if self._fallen(s):
                return "fell"
            if phase in (Phase.STANCE, Phase.DOUBLE, Phase.BRACE):
                if out := self._stance(s, phase, support, final):
                    return out
            elif self._stance_start is not None:
                # A follow-up step: the stance is over; the next touchdown opens a new one.
                self._stance_start, self._lifted, self.monitor.since = None, False, None
                self._double = False
            if s.time >= self.t_end - 1e-9:
                never_stepped = phase is Phase.BALANCE and self._stances == 0
                still = StoppedStateMonitor.instantaneous(s, support, self.stopped)
                return "stopped" if never_stepped and still else "timeout"
            return None
        finally:
            self._prev = s
