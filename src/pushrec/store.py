"""The results store: finished trials on disk, shared by all runs, resumable.

One SQLite database (WAL mode, so several processes may read while one writes) maps a trial
key to its pickled :class:`~pushrec.trial.TrialResult`. The key hashes the trial spec, the
config that shapes the physics (backend, robot, controller, trial, stopped, measures, step) and
:data:`CODE_VERSION`, a hash of the source files that shape a trial, so editing a controller
never silently re-uses stale trials. Results are written as they arrive: an interrupted sweep
keeps every finished trial.
"""

from __future__ import annotations

import hashlib
import json
import pickle
import sqlite3
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pushrec.records import TrialResult, TrialSpec

PACKAGE = Path(__file__).resolve().parent
PHYSICS_KEYS = ("backend", "robot", "controller", "trial", "stopped", "measures", "step")
# The modules a trial's outcome depends on (learners shape learned trials through their key).
PHYSICS_SOURCES = (
    "robot.py",
    "lipm.py",
    "step_location.py",
    "trial.py",
    "backends",
    "controllers",
)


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


def physics_fingerprint(cfg: DictConfig) -> str:
    """Hash of the physics-shaping config blocks and the code version."""
    blocks = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in PHYSICS_KEYS}
    blob = json.dumps({"cfg": blocks, "code": CODE_VERSION}, sort_keys=True, default=str)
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


class TrialStore:
    """Finished trials keyed by :func:`trial_key`.

    Args:
        path: the SQLite file (its folder is created).
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._db = sqlite3.connect(self.path, timeout=60.0)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute(
            "CREATE TABLE IF NOT EXISTS trials ("
            "key TEXT PRIMARY KEY, outcome TEXT, result BLOB, created REAL)"
        )
        self._db.commit()

    def get_many(self, keys: Sequence[str]) -> dict[str, TrialResult]:
        """The stored results among ``keys``."""
        out: dict[str, TrialResult] = {}
        for i in range(0, len(keys), 500):
            chunk = list(keys[i : i + 500])
            marks = ",".join("?" * len(chunk))
            rows = self._db.execute(f"SELECT key, result FROM trials WHERE key IN ({marks})", chunk)
            out.update({k: pickle.loads(blob) for k, blob in rows})
        return out

    def put_many(self, items: Iterable[tuple[str, TrialResult]]) -> None:
        """Store results (a re-run of the same key replaces it)."""
        now = time.time()
        rows: list[tuple[Any, ...]] = [
            (k, r.outcome, pickle.dumps(r, protocol=pickle.HIGHEST_PROTOCOL), now) for k, r in items
        ]
        self._db.executemany("INSERT OR REPLACE INTO trials VALUES (?, ?, ?, ?)", rows)
        self._db.commit()

    def __len__(self) -> int:
        return int(self._db.execute("SELECT COUNT(*) FROM trials").fetchone()[0])

    def close(self) -> None:
        """Close the database."""
        self._db.close()
