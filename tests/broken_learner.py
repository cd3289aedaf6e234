"""A learner with a bug, for the tests that a bug fails a run instead of becoming a data point."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pushrec.learners.base import Learner


class RaisingLearner(Learner):
    """``offset`` raises ``KeyError`` (a coding error, not a numerical failure)."""

    file_suffix = "json"

    def offset(self, decision: Any) -> np.ndarray:
        """Fail the way a bug does."""
        raise KeyError("a coding error in a learner")

    def save(self, path: Path) -> None:
        """Nothing to save."""

    def load(self, path: Path) -> None:
        """Nothing to load."""
