"""Any scikit-learn regressor as a learner: decision-state features → offset (dx, dy).

The regressor comes from YAML by ``_target_`` (``conf/learner/gp.yaml``, ``knn.yaml``); inputs
are standardised, the two offset components are the regression targets. Before fitting, or
fitted on nothing, the offset is zero (pure LIPM).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import clone
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from pushrec.learners import features as feats
from pushrec.learners.base import OffsetSample, PickleState
from pushrec.step_location import DecisionState


class SklearnOffset(PickleState):
    """A scikit-learn regressor on named decision-state features.

    Args:
        regressor: an unfitted scikit-learn regressor (2 outputs).
        features: names from :data:`pushrec.learners.features.FEATURES`.
    """

    def __init__(self, *, regressor: Any, features: Sequence[str]) -> None:
        self.features = feats.check(features)
        self.template = regressor
        self.model: Any = None
        self.n_samples = 0

    def fit(self, samples: Sequence[OffsetSample]) -> None:
        """Fit on (decision state, centroid offset) pairs."""
        self.n_samples = len(samples)
        if not samples:
            self.model = None
            return
        x = feats.matrix([s.decision for s in samples], self.features)
        y = np.array([s.offset for s in samples], dtype=float)
        self.model = make_pipeline(StandardScaler(), clone(self.template))
        self.model.fit(x, y)

    def offset(self, decision: DecisionState) -> np.ndarray:
        """Predicted offset (2,), m."""
        if self.model is None:
            return np.zeros(2)
        x = feats.matrix([decision], self.features)
        return np.asarray(self.model.predict(x), dtype=float).reshape(-1)[:2]
