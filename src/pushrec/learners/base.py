"""The ``Learner`` protocol: a learned offset from the LIPM capture point.

Learners see only the :class:`~pushrec.step_location.DecisionState` (the robot's state when the
Desired Step Location Calculator is queried), never the push that caused it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from pushrec.step_location import DecisionState


@runtime_checkable
class Learner(Protocol):
    """Maps a decision state to an offset (dx, dy), m, added to the LIPM capture point."""

    def offset(self, decision: DecisionState) -> np.ndarray:
        """The offset (2,), world frame, m."""
        ...

    def save(self, path: Path) -> None:
        """Write the learner's state to ``path``."""
        ...

    def load(self, path: Path) -> None:
        """Read the learner's state from ``path``."""
        ...


class NoOffset:
    """Pure LIPM: the offset is always zero (``learner=none``)."""

    def offset(self, decision: DecisionState) -> np.ndarray:
        """Zero offset."""
        return np.zeros(2)

    def save(self, path: Path) -> None:
        """Nothing to save but a marker file."""
        Path(path).write_text("none\n")

    def load(self, path: Path) -> None:
        """Nothing to load."""
