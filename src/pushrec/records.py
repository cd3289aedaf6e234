"""Plain data that crosses modules: pushes, trial specs and results, decision states, phases.

Nothing here behaves: these are the records that protocols produce, workers return, learners
read, the store keeps and the experiments tabulate. The module imports no other part of
``pushrec`` (the layering test holds it to that), so every layer may use it.

Conventions: world frame x forward, y left, z up; SI units (m, s, N, J/kg).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

OUTCOMES = ("stopped", "fell", "stepped", "timeout", "error")
# Outcomes that count as a failed recovery (Eq. 3's update after a failure).
FAILURES = ("fell", "stepped", "timeout")


class Phase(enum.StrEnum):
    """Where a trial is, as the control systems report it."""

    BALANCE = "balance"  # on the support foot, before the decision event
    SWING = "swing"  # the capture step: decision event to touchdown
    HOP = "hop"  # a capture step that is a hop on the support foot: push-off and flight
    STANCE = "stance"  # the stopping stance on the new support foot
    DOUBLE = "double"  # a stopping stance on both feet (after a follow-up step)
    BRACE = "brace"  # the stance was lost (the new support foot left the floor)


@dataclass(frozen=True)
class PushSpec:
    """A push on the torso.

    ``force`` N for ``duration`` s, horizontal, ``angle_deg`` from the forward axis
    counter-clockwise seen from above (90° pushes the robot to its left), applied at ``point``
    (torso frame, relative to the torso CoM, m).
    """

    force: float
    angle_deg: float
    duration: float
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @classmethod
    def from_config(cls, node: Any) -> PushSpec:
        """The push of a config block with ``force``, ``angle_deg``, ``duration``, ``point``."""
        p = node.point
        return cls(
            force=float(node.force),
            angle_deg=float(node.angle_deg),
            duration=float(node.duration),
            point=(float(p[0]), float(p[1]), float(p[2])),
        )

    @property
    def vector(self) -> np.ndarray:
        """The force as a world vector, N."""
        a = np.radians(self.angle_deg)
        return self.force * np.array([np.cos(a), np.sin(a), 0.0])

    @property
    def impulse(self) -> float:
        """Impulse, N·s."""
        return self.force * self.duration


@dataclass(frozen=True)
class TrialSpec:
    """Everything that distinguishes one trial from another under one config."""

    push: PushSpec
    offset: tuple[float, float] | None = None  # fixed step offset (m); None: the learner's
    learner_key: str = ""  # fingerprint of the learner when offset is None (store key)
    record: bool = False  # keep the time series


@dataclass(frozen=True)
class DecisionState:
    """What the step-location calculator (and a learner) knows when it is queried."""

    time: float  # s
    com: np.ndarray  # (3,)
    com_vel: np.ndarray  # (3,)
    support_pos: np.ndarray  # (3,) support sole centre
    support_yaw: float  # rad
    cop: np.ndarray  # (2,) support CoP the prediction assumes
    time_to_touchdown: float  # s, planned
    lipm_point: np.ndarray  # (2,) LIPM capture point (predicted to touchdown if configured)
    support_side: str = "right"  # the support foot (a follow-up step of max_steps > 1: either)
    step_index: int = 1  # which capture step of the trial this query places (1: the first)

    def reflect(self, v: np.ndarray) -> np.ndarray:
        """A horizontal vector (2,) mirrored across the support sole's heading axis."""
        c, s = np.cos(2.0 * self.support_yaw), np.sin(2.0 * self.support_yaw)
        x, y = float(v[0]), float(v[1])
        return np.array([c * x + s * y, s * x - c * y])

    def as_right_support(self) -> DecisionState:
        """This state as it looks with the right foot as support (its mirror image if left).

        Learners are fitted on right-foot decisions (every first step is the left foot's);
        a follow-up step from the left foot asks them about the mirrored state and mirrors
        the answer back (:meth:`reflect`). Mirrored across the vertical plane through the
        support sole centre along its heading.
        """
        if self.support_side == "right":
            return self
        base = self.support_pos[:2]

        def point(p: np.ndarray) -> np.ndarray:
            return base + self.reflect(np.asarray(p[:2]) - base)

        com, vel = self.com.copy(), self.com_vel.copy()
        com[:2], vel[:2] = point(self.com), self.reflect(self.com_vel)
        return replace(
            self,
            com=com,
            com_vel=vel,
            cop=point(self.cop),
            lipm_point=point(self.lipm_point),
            support_side="right",
        )

    @property
    def com_velocity_angle(self) -> float:
        """Angle of the horizontal CoM velocity from the forward axis, degrees in (−180, 180]."""
        return float(np.degrees(np.arctan2(self.com_vel[1], self.com_vel[0])))

    @property
    def com_distance(self) -> float:
        """Horizontal distance of the CoM from the support sole centre, m."""
        return float(np.linalg.norm(self.com[:2] - self.support_pos[:2]))

    @property
    def lipm_point_rel(self) -> np.ndarray:
        """LIPM capture point relative to the support sole centre, m."""
        return self.lipm_point - self.support_pos[:2]


@dataclass(frozen=True)
class StepQuery:
    """One answer of the step-location calculator."""

    decision: DecisionState
    offset: np.ndarray  # (2,) m
    desired: np.ndarray  # (2,) desired step location, world, m


@dataclass(frozen=True)
class OffsetSample:
    """A decision state and its target offset (the capture-region centroid from the LIPM point)."""

    decision: DecisionState
    offset: np.ndarray  # (2,)


def _nan(n: int) -> np.ndarray:
    return np.full(n, np.nan)


@dataclass
class TrialResult:
    """What a trial produced. Plain data: it pickles and flattens to a table row."""

    outcome: str
    message: str = ""
    stopping_error: float = float("nan")  # J/kg, min of Eq. 1 over the stopping stance
    decision: DecisionState | None = None  # the state of the query that fixed the step
    decision_time: float = float("nan")  # s, decision event
    lipm_capture_point: np.ndarray = field(default_factory=lambda: _nan(2))
    offset: np.ndarray = field(default_factory=lambda: _nan(2))
    desired_step: np.ndarray = field(default_factory=lambda: _nan(2))
    actual_step: np.ndarray = field(default_factory=lambda: _nan(2))
    touchdown_time: float = float("nan")
    # CoM state at the last control tick before the swing foot's contact (pre-impact).
    touchdown_com: np.ndarray = field(default_factory=lambda: _nan(3))
    touchdown_com_vel: np.ndarray = field(default_factory=lambda: _nan(3))
    top_of_stance_time: float = float("nan")
    top_of_stance_com: np.ndarray = field(default_factory=lambda: _nan(3))
    top_of_stance_com_vel: np.ndarray = field(default_factory=lambda: _nan(3))
    final_com_vel: np.ndarray = field(default_factory=lambda: _nan(3))
    # CoM velocity at the tick the first stopping stance handed over to a follow-up step
    # (trial.max_steps > 1): the direction that stance lost the robot in. NaN: no hand-over.
    handover_com_vel: np.ndarray = field(default_factory=lambda: _nan(3))
    end_time: float = float("nan")
    steps: int = 0  # capture steps that touched down (at most trial.max_steps)
    # s, the longest time the support foot was off the floor during a swing (0: never; NaN: not
    # measured, a trial that ended in error): a support foot that leaves the floor before the
    # step lands (tipped over its edge, or lifted by the swing leg's reaction) leaves the robot
    # with no support at all.
    support_air_time: float = float("nan")
    timeseries: dict[str, np.ndarray] | None = None

    @property
    def capture_step_duration(self) -> float:
        """Decision event to touchdown, s."""
        return self.touchdown_time - self.decision_time

    @property
    def stopping_duration(self) -> float:
        """Touchdown to the end of the trial, s."""
        return self.end_time - self.touchdown_time

    def summary(self) -> dict[str, Any]:
        """Headline numbers as JSON-ready values (world frame, m, m/s, J/kg)."""

        def vec(v: np.ndarray) -> list[float] | None:
            return None if not np.all(np.isfinite(v)) else [float(x) for x in v]

        def num(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        return {
            "outcome": self.outcome,
            "message": self.message,
            "stopping_error": num(self.stopping_error),
            "lipm_capture_point": vec(self.lipm_capture_point),
            "offset": vec(self.offset),
            "desired_step": vec(self.desired_step),
            "actual_step": vec(self.actual_step),
            "decision_com_velocity": vec(self.decision.com_vel) if self.decision else None,
            "decision_time": num(self.decision_time),
            "touchdown_time": num(self.touchdown_time),
            "top_of_stance_time": num(self.top_of_stance_time),
            "capture_step_duration": num(self.capture_step_duration),
            "stopping_duration": num(self.stopping_duration),
            "final_com_velocity": vec(self.final_com_vel),
            "end_time": num(self.end_time),
            "steps": int(self.steps),
            "support_air_time": num(self.support_air_time),
        }
