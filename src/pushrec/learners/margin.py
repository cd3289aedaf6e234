"""Capturability margin: the probability, at the decision event, that one step stops the robot.

A scikit-learn classifier with probabilities (``margin=gp``: a Gaussian-process classifier) on
decision-state features (:mod:`pushrec.learners.features`), standardised. The off-line
experiment fits it on its training sweep (:func:`training_set`: each training push's decision
state, labelled by whether the grid trials about the fitted learner's step for that push
stopped) and scores it on the test pushes against what happened there (the learned trial
stopped after one step): ROC AUC, Brier score and a calibration curve.

The label looks at more than the one grid trial nearest to the learner's offset: the foot
lands about as far from the desired step as the grid is fine (the step error, 1.7–1.8 cm on
average, against 2.1 cm between the offsets of the 15 × 15 training grid), so the grid trials
within ``label_radius`` of the learner's offset vote, and the push counts as stopped by one
step when at least ``label_fraction`` of them stopped (``label_radius`` 0: the nearest trial
alone).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, clone
from sklearn.calibration import calibration_curve
from sklearn.metrics import roc_auc_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from pushrec.config import ConfigError
from pushrec.learners import features as feats
from pushrec.records import DecisionState, TrialResult


class CapturabilityMargin:
    """P(one step stops) from the decision state.

    Args:
        name: the margin's name in summaries.
        features: decision-state feature names (:data:`~pushrec.learners.features.FEATURES`).
        classifier: a scikit-learn classifier with ``predict_proba`` (from YAML).
        calibration_bins: bins of the calibration curve.
        label_radius: m; the training grid's trials this close to the learner's offset label a
            training push (0: the nearest one alone).
        label_fraction: the share of those trials that must have stopped for the label
            "one step stops".
    """

    def __init__(
        self,
        *,
        name: str,
        features: Sequence[str],
        classifier: BaseEstimator,
        calibration_bins: int,
        label_radius: float = 0.0,
        label_fraction: float = 0.5,
    ) -> None:
        if not hasattr(classifier, "predict_proba"):
            raise TypeError(
                f"margin.classifier {type(classifier).__name__} has no predict_proba: the "
                "margin needs a classifier with probabilities"
            )
        self.name = name
        self.features = feats.check(features)
        self.classifier = classifier
        self.calibration_bins = int(calibration_bins)
        if not (math.isfinite(label_radius) and label_radius >= 0.0):
            raise ConfigError(
                f"margin.label_radius={label_radius!r}: expected a finite number of metres >= 0"
            )
        if not (0.0 < label_fraction <= 1.0):
            raise ConfigError(
                f"margin.label_fraction={label_fraction!r}: expected a share in (0, 1]"
            )
        self.label_radius, self.label_fraction = float(label_radius), float(label_fraction)
        self.model: Any = None
        self.constant: float | None = None  # the probability when training saw one class only

    def fit(self, decisions: Sequence[DecisionState], stopped: Sequence[bool]) -> None:
        """Fit on decision states and whether one step stopped the robot from each."""
        y = np.asarray(stopped, dtype=bool)
        if len(decisions) != y.size or y.size == 0:
            raise ValueError(f"margin.fit needs one label per decision state, got {y.size}")
        if y.all() or not y.any():
            # One class only: the honest answer is that fraction, whatever the state.
            self.model, self.constant = None, float(y.mean())
            return
        self.model = make_pipeline(StandardScaler(), clone(self.classifier))
        self.model.fit(feats.matrix(decisions, self.features), y)
        self.constant = None

    def probability(self, decisions: Sequence[DecisionState | None]) -> np.ndarray:
        """P(one step stops) per decision state (NaN where a trial had none)."""
        out = np.full(len(decisions), np.nan)
        have = [i for i, d in enumerate(decisions) if d is not None]
        if not have:
            return out
        if self.model is None:
            if self.constant is None:
                raise RuntimeError("the capturability margin is not fitted")
            out[have] = self.constant
            return out
        x = feats.matrix([decisions[i] for i in have], self.features)
        classes = list(self.model.classes_)
        out[have] = self.model.predict_proba(x)[:, classes.index(True)]
        return out


def build(node: Any) -> CapturabilityMargin | None:
    """The configured margin (``margin=gp``), or None for ``margin=none``."""
    from hydra.utils import instantiate

    if node is None or str(node.get("name", "none")) == "none":
        return None
    margin = instantiate(node, _convert_="all")
    if not isinstance(margin, CapturabilityMargin):
        raise TypeError(f"margin._target_ built a {type(margin).__name__}, not a margin")
    return margin


def training_set(
    per_push: Sequence[tuple[Any, Sequence[TrialResult], Any, TrialResult]],
    offsets: np.ndarray,
    learner: Any,
    radius: float = 0.0,
    fraction: float = 0.5,
) -> tuple[list[DecisionState], list[bool]]:
    """Decision states and labels from the training sweep.

    Per training push (``(push, grid block, centroid, zero-offset trial)``): the zero-offset
    trial's decision state, and whether at least ``fraction`` of the grid trials within
    ``radius`` of the offset ``learner`` answers for it stopped (none that close, e.g.
    ``radius`` 0: the nearest trial alone).
    """
    decisions, labels = [], []
    grid = np.asarray(offsets, dtype=float)
    for _, block, _, nominal in per_push:
        d = nominal.decision
        if d is None:
            continue
        off = np.asarray(learner.offset(d), dtype=float)
        d2 = np.sum((grid - off) ** 2, axis=1)
        i = int(np.argmin(d2))
        near = np.flatnonzero(d2 <= radius * radius + 1e-12)
        votes = [block[j].outcome == "stopped" for j in (near if near.size else [i])]
        decisions.append(d)
        labels.append(bool(np.mean(votes) >= fraction))
    return decisions, labels


def one_step_stops(results: Sequence[TrialResult]) -> np.ndarray:
    """Whether each trial ended in a Stopped State after at most one capture step."""
    return np.array([r.outcome == "stopped" and r.steps <= 1 for r in results], dtype=bool)


def scores(stopped: np.ndarray, p: np.ndarray, bins: int) -> dict[str, Any]:
    """ROC AUC, Brier score and the calibration curve of probabilities ``p`` (NaN: left out).

    AUC is NaN when the labels hold one class only.
    """
    ok = np.isfinite(p)
    y, q = np.asarray(stopped, dtype=bool)[ok], np.asarray(p, dtype=float)[ok]
    both = y.any() and not y.all()
    out: dict[str, Any] = {
        "n": int(y.size),
        "positives": int(y.sum()),
        "auc": float(roc_auc_score(y, q)) if both else float("nan"),
        "brier": float(np.mean((q - y) ** 2)) if y.size else float("nan"),
    }
    if y.size:
        frac, mean = calibration_curve(y, q, n_bins=bins, strategy="uniform")
        out["calibration"] = {"predicted": mean.tolist(), "observed": frac.tolist()}
    return out
