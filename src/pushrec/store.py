"""The results store: finished trials on disk, shared by all runs, resumable.

One SQLite database (WAL mode, so several processes may read while one writes) maps a trial
key to its pickled :class:`~pushrec.trial.TrialResult`. The key hashes the trial spec, the
config that shapes the physics (backend, robot, controller, trial, stopped, measures, step),
:data:`CODE_VERSION`, a hash of the source files that shape a trial, and
:data:`LIBRARY_VERSIONS`, the installed versions of the libraries that shape a trial, so editing
a controller or upgrading MuJoCo never silently re-uses stale trials. Results are written as
they arrive: an interrupted sweep keeps every finished trial. ``error`` outcomes are stored (a
record of what happened) but never served: :meth:`TrialStore.get_many` leaves them out, so the
next run simulates them again.

Several processes may write one store at once (the jobs of a multirun): every write is one short
``BEGIN IMMEDIATE`` transaction, SQLite's busy timeout makes a writer wait for the lock, and a
write that still finds the database locked is retried with a growing pause. Keep the store on a
local disk: SQLite's locks are unreliable on network file systems.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import pickle
import sqlite3
import time
import uuid
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any, TypeVar

from omegaconf import DictConfig, OmegaConf

from pushrec.records import TrialResult, TrialSpec

PACKAGE = Path(__file__).resolve().parent
PHYSICS_KEYS = ("backend", "robot", "controller", "trial", "stopped", "measures", "step")
# The modules a trial's outcome depends on: every module the trial loop, the backends and the
# controllers import, however indirectly (tests/test_store.py walks the imports). Three are
# left out: config.py (schemas; the values that shape a trial are in PHYSICS_KEYS' blocks), the
# learners (they shape learned trials through their key, the learner's fingerprint) and
# kernel_cache.py (where compiled kernels are kept, not what they compute).
PHYSICS_SOURCES = (
    "records.py",
    "fmath.py",
    "robot.py",
    "mjcf.py",
    "urdf.py",
    "lipm.py",
    "step_location.py",
    "outcome.py",
    "recording.py",
    "trial.py",
    "backends",
    "controllers",
)
PHYSICS_SOURCES_EXEMPT = ("config.py", "learners", "kernel_cache.py", "__init__.py")
# Config keys (block, dotted key) that only follow-up steps read: left out of the key of a
# one-step trial (trial.max_steps = 1).
ONE_STEP_UNUSED = (
    ("step", "follow_up"),
    ("controller", "stopping.next_step"),
    ("controller", "swing.follow_up_duration"),
)
# The distributions whose code runs inside a trial (their versions are part of the key).
TRIAL_LIBRARIES = ("mujoco", "pybullet", "numpy")
BUSY_TIMEOUT_S = 60.0  # s a connection waits for another process's write lock
WRITE_RETRIES = 8  # attempts of one write that finds the database locked
RETRY_PAUSE_S = 0.05  # s before the first retry, doubled after each

T = TypeVar("T")


def library_versions(names: Sequence[str] = TRIAL_LIBRARIES) -> dict[str, str]:
    """The installed version of each distribution in ``names`` (``"absent"`` if not installed)."""
    out: dict[str, str] = {}
    for name in names:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def _code_version() -> str:
    h = hashlib.sha256()
    for name in PHYSICS_SOURCES:
        path = PACKAGE / name
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            h.update(f.relative_to(PACKAGE).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


CODE_VERSION = _code_version()
LIBRARY_VERSIONS = library_versions()


def _without(block: Any, dotted: str) -> Any:
    """A copy of a plain config block without the (dotted) key."""
    out = json.loads(json.dumps(block))
    node = out
    *parents, last = dotted.split(".")
    for p in parents:
        node = node.get(p, {})
    node.pop(last, None)
    return out


def physics_fingerprint(cfg: DictConfig, libraries: dict[str, str] | None = None) -> str:
    """Hash of the physics-shaping config blocks, the code version and the library versions.

    Args:
        cfg: the composed config.
        libraries: distribution → version; None for those installed (:data:`LIBRARY_VERSIONS`).
    """
    blocks: dict[str, Any] = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in PHYSICS_KEYS}
    if int(blocks["trial"].get("max_steps", 1)) == 1:
        # What only a follow-up step reads (trial.max_steps > 1) does not shape a one-step
        # trial: a one-step trial is the same trial whatever these say.
        for block, key in ONE_STEP_UNUSED:
            blocks[block] = _without(blocks[block], key)
    libs = LIBRARY_VERSIONS if libraries is None else libraries
    blob = json.dumps(
        {"cfg": blocks, "code": CODE_VERSION, "libraries": libs}, sort_keys=True, default=str
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def trial_key(spec: TrialSpec, fingerprint: str) -> str:
    """The store key of one trial."""
    blob = json.dumps({"spec": asdict(spec), "physics": fingerprint}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def open_store(cfg: DictConfig) -> TrialStore | None:
    """The shared results store of a run, or None with ``cache.enabled=false``."""
    if not cfg.cache.enabled:
        return None
    return TrialStore(Path(str(cfg.cache.dir)) / "trials.sqlite")


def _create(path: Path) -> None:
    """Create an empty store at ``path`` atomically: nobody sees a file without its table.

    The database is built under a temporary name and hard-linked into place, which fails if
    another process got there first (its store is then used).
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex}")
    db = sqlite3.connect(tmp)
    try:
        db.execute("PRAGMA journal_mode=WAL")  # kept in the file: every connection uses WAL
        db.execute(
            "CREATE TABLE trials (key TEXT PRIMARY KEY, outcome TEXT, result BLOB, created REAL)"
        )
        db.commit()
    finally:
        db.close()
    try:
        os.link(tmp, path)
    except FileExistsError:
        pass
    except OSError:  # no hard links on this file system: a plain rename, if still absent
        if not path.exists():
            tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def _locked(exc: sqlite3.OperationalError) -> bool:
    msg = str(exc).lower()
    return "locked" in msg or "busy" in msg


class TrialStore:
    """Finished trials keyed by :func:`trial_key`.

    Args:
        path: the SQLite file (its folder is created).
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists():
            _create(self.path)
        # Autocommit mode: this class opens every write transaction itself (BEGIN IMMEDIATE).
        self._db = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        self._db.execute(f"PRAGMA busy_timeout={int(BUSY_TIMEOUT_S * 1000)}")

    def _retry(self, op: Callable[[], T]) -> T:
        pause = RETRY_PAUSE_S
        for attempt in range(WRITE_RETRIES):
            try:
                return op()
            except sqlite3.OperationalError as exc:
                if not _locked(exc):
                    raise
                if attempt == WRITE_RETRIES - 1:
                    raise sqlite3.OperationalError(
                        f"{exc} (results store {self.path}, after {attempt + 1} attempts; "
                        "is it on a network file system? keep cache.dir on a local disk)"
                    ) from exc
                time.sleep(pause)
                pause *= 2
        raise AssertionError("unreachable")

    def _write(self, op: Callable[[sqlite3.Connection], Any]) -> None:
        """Run ``op`` in one short write transaction, retried while the database is locked."""

        def once() -> None:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                op(self._db)
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")

        self._retry(once)

    def _select(self, column: str, keys: Sequence[str]) -> list[tuple[Any, ...]]:
        rows: list[tuple[Any, ...]] = []
        for i in range(0, len(keys), 500):
            chunk = list(keys[i : i + 500])
            marks = ",".join("?" * len(chunk))
            sql = f"SELECT key, {column} FROM trials WHERE key IN ({marks})"
            rows.extend(
                self._retry(lambda sql=sql, chunk=chunk: self._db.execute(sql, chunk).fetchall())
            )
        return rows

    def get_many(self, keys: Sequence[str]) -> dict[str, TrialResult]:
        """The stored results among ``keys``, except ``error`` outcomes (those are re-run)."""
        out: dict[str, TrialResult] = {}
        for k, outcome, blob in self._select("outcome, result", keys):
            if outcome != "error":
                out[k] = pickle.loads(blob)
        return out

    def errors(self, keys: Sequence[str]) -> set[str]:
        """The keys among ``keys`` whose stored outcome is ``error`` (re-simulated when asked)."""
        return {k for k, outcome in self._select("outcome", keys) if outcome == "error"}

    def put_many(self, items: Iterable[tuple[str, TrialResult]]) -> None:
        """Store results in one transaction (a re-run of the same key replaces it)."""
        now = time.time()
        rows: list[tuple[Any, ...]] = [
            (k, r.outcome, pickle.dumps(r, protocol=pickle.HIGHEST_PROTOCOL), now) for k, r in items
        ]
        if rows:
            self._write(
                lambda db: db.executemany("INSERT OR REPLACE INTO trials VALUES (?, ?, ?, ?)", rows)
            )

    def __len__(self) -> int:
        return int(self._db.execute("SELECT COUNT(*) FROM trials").fetchone()[0])

    def close(self) -> None:
        """Close the database."""
        self._db.close()
