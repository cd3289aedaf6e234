"""The ``Learner`` protocol: a learned offset from the LIPM capture point.

Learners see only the :class:`~pushrec.step_location.DecisionState` (the robot's state when the
Desired Step Location Calculator is queried), never the push that caused it.
"""

from __future__ import annotations

import hashlib
import pickle
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from pushrec.records import DecisionState


@runtime_checkable
class Learner(Protocol):
    """Maps a decision state to an offset (dx, dy), m, added to the LIPM capture point.

    Off-line learners also have ``fit(samples: Sequence[OffsetSample])``; on-line learners
    ``update(result)``.
    """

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


def fingerprint(learner: Any) -> str:
    """A hash of a learner's whole state (what a cached learned trial is keyed by)."""
    return hashlib.sha256(pickle.dumps(learner, protocol=4)).hexdigest()[:16]


class PickleState:
    """``save``/``load`` by pickling the instance's attributes (mix-in for learners)."""

    def save(self, path: Path) -> None:
        """Write the learner's state to ``path``."""
        Path(path).write_bytes(pickle.dumps(self.__dict__, protocol=4))

    def load(self, path: Path) -> None:
        """Read the learner's state from ``path`` (written by :meth:`save`)."""
        state = pickle.loads(Path(path).read_bytes())
        if not isinstance(state, dict):
            raise ValueError(f"{path} does not hold a saved {type(self).__name__}")
        self.__dict__.update(state)


def build(cfg: Any) -> Learner | None:
    """Instantiate ``cfg.learner`` (``_target_``), loading its state from ``load`` if set."""
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    node = OmegaConf.to_container(cfg, resolve=True) if not isinstance(cfg, dict) else dict(cfg)
    assert isinstance(node, dict)
    path = node.pop("load", None)
    node.pop("name", None)
    if not node.get("_target_"):
        return None
    learner = instantiate(node, _convert_="all")
    if path:
        p = Path(path)
        if not p.is_file():
            raise FileNotFoundError(f"learner.load={path}: no such file")
        learner.load(p)
    return learner
