"""Any scikit-learn regressor as a learner: decision-state features → offset (dx, dy).

The regressor comes from YAML by ``_target_`` (``conf/learner/gp.yaml``, ``knn.yaml``); inputs
are standardised, the two offset components are the regression targets. Before fitting, or
fitted on nothing, the offset is zero (pure LIPM).

Off-line, :meth:`SklearnOffset.fit` learns from capture-region centroids. On-line,
:meth:`SklearnOffset.update` keeps the pairs seen so far — input ``online_features`` (the RBF
memory's input plus the CoM distance), target the offset used plus ΔV of Eqs. 3–4 (ΔV = 0 after
a success; a failure without a stopping stance adds nothing) — and refits every
``refit_every`` pairs on the last ``max_pairs``, so that the cost stays bounded.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import clone
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from pushrec.learners import features as feats
from pushrec.learners.base import PickleState
from pushrec.learners.online import correction
from pushrec.records import DecisionState, OffsetSample, TrialResult


class SklearnOffset(PickleState):
    """A scikit-learn regressor on named decision-state features.

    Args:
        regressor: an unfitted scikit-learn regressor (2 outputs).
        features: names from :data:`pushrec.learners.features.FEATURES`.
    """

    def __init__(
        self,
        *,
        regressor: Any,
        features: Sequence[str],
        online_features: Sequence[str],
        learning_gain: float,
        refit_every: int,
        max_pairs: int,
        max_correction: float | None = None,
    ) -> None:
        self.features = feats.check(features)
        self.online_features = feats.check(online_features)
        self.template = regressor
        self.gain, self.max_correction = learning_gain, max_correction
        self.refit_every, self.max_pairs = refit_every, max_pairs
        self.model: Any = None
        self.n_samples = 0
        self.pairs: list[tuple[np.ndarray, np.ndarray]] = []
        self._since_fit = 0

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

    def update(self, result: TrialResult) -> np.ndarray | None:
        """Add the trial's pair; refit every ``refit_every`` pairs. Returns ΔV (or None)."""
        d = result.decision
        if d is None or not np.all(np.isfinite(result.offset)):
            return None
        dv = correction(result, self.gain, self.max_correction)
        if dv is None and result.outcome != "stopped":
            return None
        target = result.offset + (dv if dv is not None else 0.0)
        self.features = self.online_features
        self.pairs.append((feats.matrix([d], self.features)[0], target))
        self._since_fit += 1
        if self._since_fit >= self.refit_every or self.model is None:
            recent = self.pairs[-self.max_pairs :]
            x = np.array([p[0] for p in recent])
            y = np.array([p[1] for p in recent])
            try:
                model = make_pipeline(StandardScaler(), clone(self.template)).fit(x, y)
                model.predict(x[:1])  # e.g. k neighbours need k pairs first
            except ValueError:
                return dv  # not enough pairs yet: keep the previous model (or none)
            self.model, self._since_fit = model, 0
        return dv

    def offset(self, decision: DecisionState) -> np.ndarray:
        """Predicted offset (2,), m."""
        if self.model is None:
            return np.zeros(2)
        x = feats.matrix([decision], self.features)
        return np.asarray(self.model.predict(x), dtype=float).reshape(-1)[:2]
