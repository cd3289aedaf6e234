"""Any scikit-learn regressor as a learner: decision-state features → offset (dx, dy).

The regressor comes from YAML by ``_target_`` (``conf/learner/gp.yaml``, ``knn.yaml``); inputs
are standardised, the two offset components are the regression targets. Before fitting, or
fitted on nothing, the offset is zero (pure LIPM).

Off-line, :meth:`SklearnOffset.fit` learns from capture-region centroids on ``features``.
On-line, :meth:`SklearnOffset.update` keeps the pairs seen so far — input ``online_features``
(the RBF memory's input plus the CoM distance), target the offset used plus ΔV of Eqs. 3–4
(ΔV = 0 after a success; a failure without a stopping stance adds nothing) — and refits every
``refit_every`` pairs on the last ``max_pairs``, so that the cost stays bounded.

**The features travel with the fitted model.** The model answers queries on the features it
was fitted on (``model_features``): an off-line model keeps working on ``features`` when it is
loaded into an on-line run, until the first on-line refit replaces it, together with its
features, by a model fitted on ``online_features``. A model never sees features it was not
fitted on.

Saved with ``skops`` (``learner.skops``), never pickled: loading checks every type the archive
names against an explicit list (:data:`TRUSTED_TYPES` plus the types the configured regressor
is built from) before anything is constructed, and refuses a file fitted with another
regressor class or on features that are neither ``features`` nor ``online_features``.
"""

from __future__ import annotations

import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, clone
from sklearn.neighbors import BallTree, KDTree
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from pushrec.learners import features as feats
from pushrec.learners import files
from pushrec.learners.base import STATE_OF, OfflineLearner, OnlineLearner
from pushrec.learners.online import check_anti_windup, check_learn_from, correction
from pushrec.records import DecisionState, OffsetSample, TrialResult

# Types of fitted scikit-learn state that skops does not trust by default (k-d and ball trees,
# their distance metrics, Gaussian-process kernels). The configured regressor's own types are
# trusted too (see :func:`configured_types`); anything else in a file is refused.
TRUSTED_TYPES = frozenset(
    {
        "sklearn.metrics._dist_metrics.EuclideanDistance64",
        "sklearn.metrics._dist_metrics.ManhattanDistance64",
        "sklearn.metrics._dist_metrics.MinkowskiDistance64",
        "sklearn.metrics._dist_metrics.ChebyshevDistance64",
        "sklearn.neighbors._kd_tree.KDTree",
        "sklearn.neighbors._ball_tree.BallTree",
        *(
            f"sklearn.gaussian_process.kernels.{k}"
            for k in (
                "ConstantKernel",
                "DotProduct",
                "ExpSineSquared",
                "Exponentiation",
                "Matern",
                "PairwiseKernel",
                "Product",
                "RBF",
                "RationalQuadratic",
                "Sum",
                "WhiteKernel",
            )
        ),
    }
)


# A fitted neighbours tree counts its queries: hash its arrays, not its counters, so that
# answering a query does not change a learner's fingerprint.
for _tree in (BallTree, KDTree):
    STATE_OF[_tree] = lambda tree: tree.get_arrays()


def configured_types(template: Any) -> set[str]:
    """``module.Class`` of the regressor and of every object among its (nested) parameters."""
    out = {files.kind(type(template))}
    params = template.get_params(deep=True) if isinstance(template, BaseEstimator) else {}
    for value in params.values():
        if isinstance(value, BaseEstimator) or type(value).__module__.startswith("sklearn."):
            out.add(files.kind(type(value)))
    return out


class SklearnOffset(OfflineLearner, OnlineLearner):
    """A scikit-learn regressor on named decision-state features.

    Args:
        regressor: an unfitted scikit-learn regressor (2 outputs).
        features: names from :data:`pushrec.learners.features.FEATURES` (off-line fit).
        online_features: the same, for the on-line pairs.
        learning_gain: K of Eq. 4 (on-line).
        refit_every: on-line refit after this many new pairs.
        max_pairs: the last pairs an on-line refit uses.
        max_correction: cap on |ΔV| per update, m (None: Eq. 4 unbounded).
        anti_windup: m; a foot that landed farther than this from the desired step: the update
            starts from the step taken (:func:`~pushrec.learners.online.correction`; None: off).
        learn_from: what a trial of several steps teaches: ``single_step`` (the YAML's),
            ``outcome`` or ``first_step`` (:mod:`pushrec.learners.online`).
    """

    file_suffix = "skops"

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
        anti_windup: float | None = None,
        learn_from: str = "outcome",
    ) -> None:
        check_anti_windup(anti_windup)
        check_learn_from(learn_from)
        self.learn_from = learn_from
        self.features = feats.check(features)
        self.online_features = feats.check(online_features)
        self.template = regressor
        self.gain, self.max_correction = learning_gain, max_correction
        self.anti_windup = anti_windup
        self.refit_every, self.max_pairs = refit_every, max_pairs
        self.model: Any = None
        self.model_features: list[str] | None = None  # what ``model`` was fitted on
        self.n_samples = 0
        self.pairs: list[tuple[np.ndarray, np.ndarray]] = []
        self._since_fit = 0

    def fit(self, samples: Sequence[OffsetSample]) -> None:
        """Fit on (decision state, centroid offset) pairs, on ``features``."""
        self.n_samples = len(samples)
        if not samples:
            self.model, self.model_features = None, None
            return
        x = feats.matrix([s.decision for s in samples], self.features)
        y = np.array([s.offset for s in samples], dtype=float)
        self.model = make_pipeline(StandardScaler(), clone(self.template))
        self.model.fit(x, y)
        self.model_features = list(self.features)

    def update(self, result: TrialResult) -> np.ndarray | None:
        """Add the trial's pair; refit every ``refit_every`` pairs. Returns ΔV (or None)."""
        d = result.decision
        if d is None or not np.all(np.isfinite(result.offset)):
            return None
        dv = correction(result, self.gain, self.max_correction, self.anti_windup, self.learn_from)
        if dv is None and result.outcome != "stopped":
            return None
        target = result.offset + (dv if dv is not None else 0.0)
        self.pairs.append((feats.matrix([d], self.online_features)[0], target))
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
            self.model, self.model_features, self._since_fit = model, self.online_features, 0
        return dv

    def offset(self, decision: DecisionState) -> np.ndarray:
        """Predicted offset (2,), m, on the features the model was fitted on."""
        if self.model is None or self.model_features is None:
            return np.zeros(2)
        x = feats.matrix([decision], self.model_features)
        return np.asarray(self.model.predict(x), dtype=float).reshape(-1)[:2]

    def save(self, path: Path) -> None:
        """Write the model, its features and the on-line pairs with ``skops``."""
        import skops.io as sio

        width = len(self.online_features)
        state = {
            files.KIND: files.kind(type(self)),
            "format": files.FORMAT,
            "regressor": files.kind(type(self.template)),
            "model": self.model,
            "model_features": self.model_features,
            "n_samples": self.n_samples,
            "pair_features": list(self.online_features),
            "pairs_x": np.array([p[0] for p in self.pairs], dtype=float).reshape(-1, width),
            "pairs_y": np.array([p[1] for p in self.pairs], dtype=float).reshape(-1, 2),
            "since_fit": self._since_fit,
        }
        sio.dump(state, Path(path))

    def load(self, path: Path) -> None:
        """Read a learner written by :meth:`save` (checked before anything is built)."""
        state = self._read(Path(path))
        cls = type(self)
        if state.get("format") != files.FORMAT:
            raise files.error(path, cls, f"format {state.get('format')!r}; this is {files.FORMAT}")
        want = files.kind(type(self.template))
        if state.get("regressor") != want:
            raise files.error(
                path,
                cls,
                f"it was fitted with {state.get('regressor')}; the configured regressor is {want}",
            )
        mf = state.get("model_features")
        if mf is not None and list(mf) not in (self.features, self.online_features):
            raise files.error(
                path,
                cls,
                f"its model was fitted on features {list(mf)}, neither the configured features "
                f"{self.features} nor online_features {self.online_features}",
            )
        px, py = np.asarray(state["pairs_x"]), np.asarray(state["pairs_y"])
        if len(px) and list(state["pair_features"]) != self.online_features:
            raise files.error(
                path,
                cls,
                f"its on-line pairs are on features {list(state['pair_features'])}, the "
                f"configured online_features {self.online_features}",
            )
        self.model = state["model"]
        self.model_features = None if mf is None else list(mf)
        self.n_samples = int(state["n_samples"])
        self.pairs = [(x, y) for x, y in zip(px, py, strict=True)]
        self._since_fit = int(state["since_fit"])

    def _read(self, path: Path) -> dict[str, Any]:
        """The archive's contents, loaded only if every type in it is trusted."""
        import skops.io as sio

        cls = type(self)
        try:
            untrusted = sio.get_untrusted_types(file=path)
        except (zipfile.BadZipFile, OSError, EOFError, KeyError, ValueError) as exc:
            raise files.error(path, cls, f"{files.describe(path)} ({exc})") from None
        allowed = TRUSTED_TYPES | configured_types(self.template)
        refused = sorted(set(untrusted) - allowed)
        if refused:
            raise files.error(
                path, cls, f"it names types that are not trusted, so it is not loaded: {refused}"
            )
        try:
            state = sio.load(path, trusted=list(untrusted))
        except Exception as exc:  # skops raises many kinds on a damaged archive
            raise files.error(path, cls, f"it is a damaged skops archive ({exc!r})") from None
        if not isinstance(state, dict):
            raise files.error(path, cls, f"it holds a {type(state).__name__}, not a learner")
        files.check_kind(path, cls, state.get(files.KIND))
        return state
