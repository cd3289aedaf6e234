"""What a learner is and what it can do: an offset from the LIPM capture point.

Learners see only the :class:`~pushrec.step_location.DecisionState` (the robot's state when the
Desired Step Location Calculator is queried), never the push that caused it. Three explicit base
classes say what a learner can do; experiments check them with ``isinstance`` (:func:`require`),
never by looking for a method:

- :class:`Learner`: ``offset(decision)``, ``save(path)``, ``load(path)`` and the suffix of its
  file (``file_suffix``); every learner is one.
- :class:`OfflineLearner`: adds ``fit(samples)`` (learns from capture-region centroids, §IV-B).
- :class:`OnlineLearner`: adds ``update(result) -> ΔV | None`` (learns after each trial, §IV-C).

A learner that can do both derives from both (:class:`~pushrec.learners.sklearn.SklearnOffset`).
Saved learners are data files (:mod:`pushrec.learners.files`); :func:`fingerprint` keys learned
trials in the results store by the learner's state and its code.
"""

from __future__ import annotations

import hashlib
import inspect
import struct
import sys
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

import numpy as np

from pushrec.config import ConfigError
from pushrec.learners import files

if TYPE_CHECKING:
    from pushrec.records import DecisionState, OffsetSample, TrialResult


class Learner(ABC):
    """Maps a decision state to an offset (dx, dy), m, added to the LIPM capture point."""

    file_suffix: ClassVar[str]  # the saved file's suffix: "json", "npz" or "skops"

    @abstractmethod
    def offset(self, decision: DecisionState) -> np.ndarray:
        """The offset (2,), world frame, m."""

    @abstractmethod
    def save(self, path: Path) -> None:
        """Write the learner's learned state to ``path`` (a data file, see ``files``)."""

    @abstractmethod
    def load(self, path: Path) -> None:
        """Replace the learned state by the one saved in ``path``.

        Settings stay as configured. Raises :class:`~pushrec.learners.files.LearnerFileError`
        (with the path and what was expected) if ``path`` holds no learner of this class, or one
        whose structure does not fit the configured learner.
        """


class OfflineLearner(Learner):
    """A learner that fits the offset to (decision state, capture-region centroid) samples."""

    @abstractmethod
    def fit(self, samples: Sequence[OffsetSample]) -> None:
        """Fit on the samples (replacing what was learned before)."""


class OnlineLearner(Learner):
    """A learner that learns from each trial's result as it comes (Eqs. 3–6)."""

    @abstractmethod
    def update(self, result: TrialResult) -> np.ndarray | None:
        """Learn from one trial; the desired offset change ΔV (2,), m, or None for no update."""


ABILITIES: dict[type[Learner], str] = {
    Learner: "give an offset",
    OfflineLearner: "learn off-line (fit(samples))",
    OnlineLearner: "learn on-line (update(result))",
}
L = TypeVar("L", bound=Learner)


def require(learner: Learner | None, ability: type[L], *, name: str, needed_by: str) -> L:
    """``learner`` as an ``ability`` learner, or an error naming the learner and the ability.

    Args:
        learner: the built learner (``None``: the config builds none).
        ability: :class:`Learner`, :class:`OfflineLearner` or :class:`OnlineLearner`.
        name: the learner's config name (``learner=NAME``).
        needed_by: who needs it, e.g. ``"experiment=online"``.
    """
    if isinstance(learner, ability):
        return learner
    what = type(learner).__name__ if learner is not None else "no learner"
    can = [n for n, cls in configured().items() if issubclass(cls, ability)]
    raise ConfigError(
        f"{needed_by} needs a learner that can {ABILITIES[ability]}; learner={name} ({what}) "
        f"cannot. Learners that can: {', '.join(f'learner={n}' for n in can) or 'none'}"
    )


def configured() -> dict[str, type]:
    """The learner classes of ``conf/learner/*.yaml`` by option name (for error messages)."""
    from hydra.utils import get_class
    from omegaconf import OmegaConf

    from pushrec.config import CONF_DIR

    out: dict[str, type] = {}
    for path in sorted((CONF_DIR / "learner").glob("*.yaml")):
        target = OmegaConf.load(path).get("_target_")
        if target:
            out[path.stem] = get_class(str(target))
    return out


class NoOffset(Learner):
    """Pure LIPM: the offset is always zero (``learner=none``)."""

    file_suffix = "json"

    def offset(self, decision: DecisionState) -> np.ndarray:
        """Zero offset."""
        return np.zeros(2)

    def save(self, path: Path) -> None:
        """A file that says "no offset" (nothing was learned)."""
        files.write_json(path, type(self), {})

    def load(self, path: Path) -> None:
        """Check that ``path`` is a saved ``NoOffset``; there is nothing to load."""
        files.read_json(path, type(self))


def save_learner(learner: Learner, run_dir: Path) -> Path:
    """Save ``learner`` into a run directory as ``learner.<suffix>``; returns the file's path."""
    path = Path(run_dir) / f"learner.{learner.file_suffix}"
    learner.save(path)
    return path


def build(cfg: Any) -> Learner | None:
    """Instantiate ``cfg.learner`` (``_target_``), loading its state from ``load`` if set.

    Raises:
        TypeError: ``_target_`` builds something that is not a :class:`Learner`.
        FileNotFoundError: ``load`` names no file.
        LearnerFileError: ``load`` names a file that is not a learner of the configured class.
        ConfigError: the learner refuses a value (the message names the key).
    """
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    node = OmegaConf.to_container(cfg, resolve=True) if not isinstance(cfg, dict) else dict(cfg)
    assert isinstance(node, dict)
    path = node.pop("load", None)
    node.pop("name", None)
    if not node.get("_target_"):
        return None
    try:
        learner = instantiate(node, _convert_="all")
    except InstantiationException as e:
        if isinstance(e.__cause__, ConfigError):  # the learner's own check: its message
            raise e.__cause__ from None
        raise
    if not isinstance(learner, Learner):
        raise TypeError(
            f"learner._target_={node['_target_']} built a {type(learner).__name__}; a learner "
            f"must derive from {files.kind(Learner)} (or OfflineLearner / OnlineLearner)"
        )
    if path:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"learner.load={path}: no such file")
        learner.load(p)
    return learner


# --- fingerprint: the learner's code and state --------------------------------------------------

# Modules whose code shapes every learner's offsets and updates, besides the learner's own.
SHARED_CODE = ("pushrec.learners.base", "pushrec.learners.features", "pushrec.learners.online")


@cache
def _source(module: str) -> bytes:
    """The source of a module (its file's bytes)."""
    mod = sys.modules.get(module)
    if mod is None:
        import importlib

        mod = importlib.import_module(module)
    file = mod.__file__
    if not file or not Path(file).is_file():
        raise TypeError(
            f"module {module} has no source file: learned trials cannot be keyed by its code"
        )
    return Path(file).read_bytes()


def code_modules(cls: type) -> list[str]:
    """The modules whose code a learner of class ``cls`` runs, sorted.

    Its own module, those of its pushrec base classes and :data:`SHARED_CODE`.
    """
    bases = {c.__module__ for c in cls.__mro__ if c.__module__.startswith("pushrec.")}
    return sorted({cls.__module__} | bases | set(SHARED_CODE))


def code_version(cls: type) -> str:
    """Hash of the source of :func:`code_modules` (module names and file bytes)."""
    h = hashlib.sha256()
    for module in code_modules(cls):
        h.update(module.encode() + b"\0")
        h.update(hashlib.sha256(_source(module)).digest())
    return h.hexdigest()


def fingerprint(learner: Learner) -> str:
    """What a cached learned trial is keyed by: the learner's code and its whole state.

    Deterministic across processes: the state is walked (:func:`_digest`) in a fixed order,
    never pickled, and no ``id()`` enters the hash.
    """
    h = hashlib.sha256(code_version(type(learner)).encode())
    _digest(h, learner, set())
    return h.hexdigest()[:16]


# What to hash instead of an object of a given type: the part that shapes offsets. Learner
# modules add their libraries' types (e.g. a k-d tree's arrays without its query counters).
STATE_OF: dict[type, Callable[[Any], Any]] = {}


def _items(obj: Any) -> Iterator[Any]:
    return iter(obj) if obj is not None else iter(())


_RNGS = (np.random.RandomState, np.random.Generator, np.random.BitGenerator)


def _digest(h: Any, obj: Any, path: set[int]) -> None:
    """Feed a canonical encoding of ``obj`` to the hash ``h`` (dicts by sorted key)."""
    kind = type(obj)
    if kind is np.ndarray and not obj.dtype.hasobject:  # the common cases first: speed only
        h.update(f"a{obj.dtype.str}{obj.shape}".encode())
        h.update(obj.data if obj.flags.c_contiguous else np.ascontiguousarray(obj).data)
    elif kind is float:
        h.update(b"f" + struct.pack("<d", obj))
    elif obj is None or isinstance(obj, bool):
        h.update(b"N" if obj is None else (b"T" if obj else b"F"))
    elif isinstance(obj, int):
        h.update(b"i" + str(obj).encode() + b";")
    elif isinstance(obj, float):
        h.update(b"f" + struct.pack("<d", obj))
    elif isinstance(obj, complex):
        h.update(b"c" + struct.pack("<dd", obj.real, obj.imag))
    elif isinstance(obj, str | bytes):
        data = obj.encode() if isinstance(obj, str) else obj
        h.update(b"s" + str(len(data)).encode() + b":" + data)
    elif isinstance(obj, type) or inspect.isfunction(obj) or inspect.isbuiltin(obj):
        h.update(b"t" + f"{obj.__module__}.{obj.__qualname__}".encode() + b";")
    elif isinstance(obj, np.ndarray | np.generic):
        a = np.asarray(obj)
        h.update(b"a" + a.dtype.str.encode() + str(a.shape).encode())
        if a.dtype.hasobject:
            for x in a.ravel():
                _digest(h, x, path)
        else:
            h.update(np.ascontiguousarray(a).tobytes())
    elif isinstance(obj, _RNGS):
        # Its state, not how it was made: a seed sequence may hold fresh OS entropy.
        if isinstance(obj, np.random.RandomState):
            state = obj.get_state(legacy=False)
        else:
            gen = obj if isinstance(obj, np.random.BitGenerator) else obj.bit_generator
            state = gen.state
        h.update(b"r" + files.kind(type(obj)).encode())
        _digest(h, state, path)
    elif type(obj) in STATE_OF:
        h.update(b"x" + files.kind(type(obj)).encode())
        _digest(h, STATE_OF[type(obj)](obj), path)
    elif id(obj) in path:
        h.update(b"@")  # a reference back up the walk: a cycle
    else:
        path.add(id(obj))
        if isinstance(obj, list | tuple):
            h.update(b"l" + str(len(obj)).encode() + b"[")
            for x in obj:
                _digest(h, x, path)
        elif isinstance(obj, dict):
            h.update(b"d" + str(len(obj)).encode() + b"{")
            for k in sorted(obj, key=repr):
                _digest(h, k, path)
                _digest(h, obj[k], path)
        elif isinstance(obj, set | frozenset):
            h.update(b"S" + str(len(obj)).encode() + b"{")
            for x in sorted(obj, key=repr):
                _digest(h, x, path)
        else:  # any other object: its class and what it pickles as (never pickled itself)
            h.update(b"o" + files.kind(type(obj)).encode() + b"(")
            reduced = obj.__reduce_ex__(4)
            if isinstance(reduced, str):  # a module-level singleton
                h.update(reduced.encode())
            else:
                for part in reduced[1:3]:
                    _digest(h, part, path)
                for part in reduced[3:5]:
                    _digest(h, list(_items(part)), path)
        h.update(b")")
        path.discard(id(obj))
