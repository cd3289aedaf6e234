"""The paper's off-line fit (§IV-B, Fig. 3).

Offset magnitude and angle as curves of the CoM velocity angle at the decision event.

- Input: θ, the angle of the horizontal CoM velocity at the decision event, degrees in
  (−180°, 180°] (``atan2``).
- Magnitude ``|offset|``: one cubic in θ.
- Angle: fitted as ψ = angle(offset) − θ, the offset's direction relative to the velocity,
  wrapped to (−180°, 180°] about its circular mean, so a target that points backwards (ψ ≈ 180°)
  does not jump by 360° between neighbouring pushes and θ's own wrap at ±180° does not cut the
  data; a cubic for θ < 0 and a line for θ ≥ 0, as the paper. The predicted angle is θ + ψ(θ).
- Outliers (documented rule): fit, then repeatedly drop the point with the largest absolute
  residual while it exceeds ``outlier_threshold`` robust standard deviations (1.4826 × the median
  absolute residual) and at most ``max_outlier_fraction`` of the points are dropped; the dropped
  points are kept (``outliers``) and drawn in Fig. 3.
- A piece with fewer points than its degree + 1 gets the highest degree it supports.

Saved as JSON (``learner.json``): the fitted coefficients, the circular mean of ψ, the samples
and their outlier masks; every float round-trips exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pushrec.learners import files
from pushrec.learners.base import OfflineLearner
from pushrec.records import DecisionState, OffsetSample


def _wrap(deg: np.ndarray) -> np.ndarray:
    """Angles to (−180°, 180°]."""
    return 180.0 - np.mod(180.0 - np.asarray(deg, dtype=float), 360.0)


def robust_polyfit(
    x: np.ndarray, y: np.ndarray, degree: int, *, threshold: float, max_fraction: float
) -> tuple[np.ndarray, np.ndarray]:
    """Polynomial fit with residual-based outlier rejection.

    Returns:
        (coefficients for ``np.polyval``, boolean mask of the points kept).
    """
    keep = np.ones(len(x), dtype=bool)
    if len(x) == 0:
        return np.zeros(1), keep
    max_drop = int(np.floor(max_fraction * len(x)))
    while True:
        deg = min(degree, int(keep.sum()) - 1)
        coef = np.polyfit(x[keep], y[keep], deg) if deg >= 0 else np.zeros(1)
        res = np.abs(y - np.polyval(coef, x))
        sigma = 1.4826 * float(np.median(res[keep])) + 1e-12
        worst = int(np.argmax(np.where(keep, res, -np.inf)))
        if (~keep).sum() >= max_drop or res[worst] <= threshold * sigma or keep.sum() <= deg + 2:
            return coef, keep
        keep[worst] = False


class CubicOffset(OfflineLearner):
    """Offset = magnitude(θ) at angle θ + ψ(θ), θ the CoM velocity angle at the decision.

    Args:
        magnitude_degree: polynomial degree of the magnitude fit (the paper: 3).
        negative_degree: degree of ψ for θ < 0 (the paper: 3).
        positive_degree: degree of ψ for θ ≥ 0 (the paper: 1).
        outlier_threshold: residual, in robust standard deviations, above which a point is an
            outlier.
        max_outlier_fraction: at most this fraction of the points is dropped per fit.
    """

    file_suffix = "json"

    def __init__(
        self,
        *,
        magnitude_degree: int,
        negative_degree: int,
        positive_degree: int,
        outlier_threshold: float,
        max_outlier_fraction: float,
    ) -> None:
        self.degrees = (magnitude_degree, negative_degree, positive_degree)
        self.threshold = outlier_threshold
        self.max_fraction = max_outlier_fraction
        self.magnitude = np.zeros(1)
        self.negative = np.zeros(1)
        self.positive = np.zeros(1)
        self.psi_centre = 0.0
        self.samples: tuple[np.ndarray, np.ndarray, np.ndarray] = (np.zeros(0),) * 3
        self.outliers: dict[str, np.ndarray] = {}
        self.fitted = False

    @staticmethod
    def features(samples: Sequence[OffsetSample]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ (deg), offset magnitude (m) and offset angle (deg) of each sample."""
        theta = np.array([s.decision.com_velocity_angle for s in samples])
        off = np.array([s.offset for s in samples]).reshape(-1, 2)
        return theta, np.hypot(off[:, 0], off[:, 1]), np.degrees(np.arctan2(off[:, 1], off[:, 0]))

    def fit(self, samples: Sequence[OffsetSample]) -> None:
        """Fit the three curves (see the module docstring)."""
        theta, mag, ang = self.features(samples)
        psi = _wrap(ang - theta)
        self.psi_centre = (
            float(np.degrees(np.angle(np.mean(np.exp(1j * np.radians(psi)))))) if len(psi) else 0.0
        )
        psi_c = _wrap(psi - self.psi_centre)
        kw = {"threshold": self.threshold, "max_fraction": self.max_fraction}
        self.magnitude, keep_m = robust_polyfit(theta, mag, self.degrees[0], **kw)
        neg, pos = theta < 0, theta >= 0
        self.negative, keep_n = robust_polyfit(theta[neg], psi_c[neg], self.degrees[1], **kw)
        self.positive, keep_p = robust_polyfit(theta[pos], psi_c[pos], self.degrees[2], **kw)
        keep_a = np.ones(len(theta), dtype=bool)
        keep_a[np.flatnonzero(neg)] = keep_n
        keep_a[np.flatnonzero(pos)] = keep_p
        self.samples = (theta, mag, ang)
        self.outliers = {"magnitude": ~keep_m, "angle": ~keep_a}
        self.fitted = True

    def curves(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fitted magnitude (m) and offset angle (deg, wrapped) at velocity angles θ (deg)."""
        theta = np.asarray(theta, dtype=float)
        mag = np.maximum(np.polyval(self.magnitude, theta), 0.0)
        psi = np.where(
            theta < 0, np.polyval(self.negative, theta), np.polyval(self.positive, theta)
        )
        return mag, _wrap(theta + psi + self.psi_centre)

    def offset(self, decision: DecisionState) -> np.ndarray:
        """The learned offset (2,), m (zero before fitting)."""
        if not self.fitted:
            return np.zeros(2)
        mag, ang = self.curves(np.array([decision.com_velocity_angle]))
        a = np.radians(ang[0])
        return mag[0] * np.array([np.cos(a), np.sin(a)])

    def save(self, path: Path) -> None:
        """Write the fit (coefficients, ψ centre, samples, outlier masks) as JSON."""
        state = {
            "magnitude": self.magnitude,
            "negative": self.negative,
            "positive": self.positive,
            "psi_centre": self.psi_centre,
            "samples": self.samples,
            "outliers": self.outliers,
            "fitted": self.fitted,
        }
        files.write_json(path, type(self), state)

    def load(self, path: Path) -> None:
        """Read a fit written by :meth:`save` (the fit settings stay as configured)."""
        state = files.read_json(path, type(self))
        try:
            coef = {
                k: np.asarray(state[k], dtype=float) for k in ("magnitude", "negative", "positive")
            }
            if any(c.ndim != 1 or len(c) == 0 for c in coef.values()):
                raise ValueError("a coefficient vector is empty or not a vector")
            theta, mag, ang = (np.asarray(a, dtype=float) for a in state["samples"])
            outliers = {str(k): np.asarray(v, dtype=bool) for k, v in state["outliers"].items()}
            psi_centre, fitted = float(state["psi_centre"]), bool(state["fitted"])
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise files.error(path, type(self), f"its state is incomplete ({exc!r})") from None
        self.magnitude, self.negative, self.positive = (
            coef["magnitude"],
            coef["negative"],
            coef["positive"],
        )
        self.psi_centre, self.fitted = psi_centre, fitted
        self.samples = (theta, mag, ang)
        self.outliers = outliers
