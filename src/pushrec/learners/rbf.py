"""The paper's on-line memory (§IV-C): a bank of radial-basis-function networks (Eqs. 2, 5, 6).

- ``networks`` networks; a query uses the one chosen by the CoM's horizontal distance from the
  support foot, ``bin_width`` metres of distance per network (the last takes everything beyond).
- Each network: a ``count × count`` grid of Gaussians ``spacing`` apart, centred on the support
  foot, ``G_i(x) = A_i exp(−|x − x_i|² / r²)`` (Eq. 2) with a 2-vector weight ``A_i``; the input
  ``x`` is the LIPM capture point relative to the support foot; the output ``Σ_i G_i(x)`` is the
  offset added to the LIPM point. Evaluation is vectorised over all basis functions.
- Update (Eqs. 5–6), at the input of the last query before the step froze: with the unweighted
  response ``V = Σ_i G_i|_{A=1}``, every weight changes by ``ΔA_i = ΔV · G_i|_{A=1} / V``, so the
  prediction there moves by exactly ``ΔV · Σ G_i² / Σ G_i``. ΔV comes from
  :func:`pushrec.learners.online.correction` (no update after a success).
- Inputs far outside the grid see Gaussians that are all ~0: the offset stays bounded and finite.

Saved as NPZ (``learner.npz``): the weights, the centres, the bin width, the radius and the
update count. A file loads only into a memory of the same structure (networks, centres, bin
width, radius); the learning gain and the cap stay as configured.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pushrec.config import ConfigError
from pushrec.learners import files
from pushrec.learners.base import OnlineLearner
from pushrec.learners.online import check_anti_windup, check_learn_from, correction
from pushrec.records import DecisionState, TrialResult


class RbfMemory(OnlineLearner):
    """Bank of RBF networks mapping the relative LIPM capture point to an offset.

    Args:
        networks: number of networks (CoM-distance bins).
        bin_width: m of CoM distance per network.
        count: Gaussians per grid axis.
        spacing: m between neighbouring centres.
        radius: r of Eq. 2, m.
        learning_gain: K of Eq. 4.
        max_correction: cap on |ΔV| per update, m (None: the paper's unbounded rule).
        anti_windup: m; a foot that landed farther than this from the desired step: the update
            starts from the step taken (:func:`~pushrec.learners.online.correction`; None: off).
        learn_from: what a trial of several steps teaches: ``single_step`` (the YAML's),
            ``outcome`` or ``first_step`` (:mod:`pushrec.learners.online`).
    """

    file_suffix = "npz"

    def __init__(
        self,
        *,
        networks: int,
        bin_width: float,
        count: int,
        spacing: float,
        radius: float,
        learning_gain: float,
        max_correction: float | None = None,
        anti_windup: float | None = None,
        learn_from: str = "outcome",
    ) -> None:
        if networks < 1 or count < 1 or bin_width <= 0 or spacing <= 0 or radius <= 0:
            raise ConfigError("RBF memory needs networks, count >= 1 and positive widths")
        check_anti_windup(anti_windup)
        check_learn_from(learn_from)
        self.learn_from = learn_from
        self.networks, self.bin_width = networks, bin_width
        self.radius, self.gain = radius, learning_gain
        self.max_correction, self.anti_windup = max_correction, anti_windup
        axis = (np.arange(count) - (count - 1) / 2.0) * spacing
        gx, gy = np.meshgrid(axis, axis, indexing="xy")
        self.centres = np.column_stack([gx.ravel(), gy.ravel()])  # (count², 2)
        self.weights = np.zeros((networks, len(self.centres), 2))
        self.updates = 0

    def network(self, com_distance: float) -> int:
        """Index of the network for a CoM distance, m."""
        return int(np.clip(np.floor(com_distance / self.bin_width), 0, self.networks - 1))

    def basis(self, x: np.ndarray) -> np.ndarray:
        """Unweighted responses ``G_i(x)|_{A=1}`` of every basis function, (count²,)."""
        d2 = np.sum((self.centres - np.asarray(x, dtype=float)) ** 2, axis=1)
        return np.exp(-d2 / self.radius**2)

    def predict(self, x: np.ndarray, com_distance: float) -> np.ndarray:
        """Offset (2,), m, at relative capture point ``x`` in the network for ``com_distance``."""
        return self.basis(x) @ self.weights[self.network(com_distance)]

    def offset(self, decision: DecisionState) -> np.ndarray:
        """The memory's offset for a query."""
        return self.predict(decision.lipm_point_rel, decision.com_distance)

    def apply(self, x: np.ndarray, com_distance: float, delta: np.ndarray) -> None:
        """Eqs. 5–6: spread ``delta`` over the weights of one network at input ``x``."""
        g = self.basis(x)
        total = float(g.sum())
        if total <= 0.0:  # far outside the grid: nothing to move
            return
        self.weights[self.network(com_distance)] += np.outer(
            g / total, np.asarray(delta, dtype=float)
        )
        self.updates += 1

    def update(self, result: TrialResult) -> np.ndarray | None:
        """Learn from one trial (no change after a success); returns the ΔV applied."""
        dv = correction(result, self.gain, self.max_correction, self.anti_windup, self.learn_from)
        if dv is None or result.decision is None:
            return None
        self.apply(result.decision.lipm_point_rel, result.decision.com_distance, dv)
        return dv

    def save(self, path: Path) -> None:
        """Write the memory as NPZ (weights, centres, bin width, radius, update count)."""
        files.write_npz(
            path,
            type(self),
            {
                "weights": self.weights,
                "centres": self.centres,
                "bin_width": np.array(self.bin_width),
                "radius": np.array(self.radius),
                "updates": np.array(self.updates),
            },
        )

    def load(self, path: Path) -> None:
        """Read a memory written by :meth:`save`; its structure must be the configured one."""
        names = ("weights", "centres", "bin_width", "radius", "updates")
        data = files.read_npz(path, type(self), names)
        w, c = data["weights"], data["centres"]
        same = (
            w.shape == self.weights.shape
            and w.dtype == self.weights.dtype
            and c.shape == self.centres.shape
            and bool(np.array_equal(c, self.centres))
            and float(data["bin_width"]) == self.bin_width
            and float(data["radius"]) == self.radius
        )
        if not same:
            raise files.error(
                path,
                type(self),
                f"it holds {w.shape[0] if w.ndim == 3 else '?'} networks of {len(c)} Gaussians "
                f"(bin width {float(data['bin_width']):g} m, r = {float(data['radius']):g} m), "
                f"the configured memory {self.networks} networks of {len(self.centres)} "
                f"(bin width {self.bin_width:g} m, r = {self.radius:g} m)",
            )
        self.weights = np.array(w, dtype=float)
        self.updates = int(data["updates"])
