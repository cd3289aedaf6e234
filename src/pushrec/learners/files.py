"""Learner files: plain data, never code.

A saved learner is JSON (``none``, ``cubic``), NPZ (``rbf``) or a ``skops`` archive (the
scikit-learn learners, :mod:`pushrec.learners.sklearn`); each file names the learner class that
wrote it. Reading one never runs code from it: JSON is parsed, NPZ is read with
``allow_pickle=False``, and a ``skops`` archive is loaded only if every type it names is on an
explicit list. A file that does not hold a learner of the expected class (another learner's
file, a truncated file, unrelated JSON, a pickle) raises :class:`LearnerFileError` with the path
and what was expected.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from pushrec.config import ConfigError

FORMAT = 1  # version of the layout below
KIND = "pushrec_learner"  # the key that names the learner class in every file
_ZIP = b"PK\x03\x04"  # NPZ and skops files are zip archives


class LearnerFileError(ConfigError):
    """A file given as a learner that is not one of the expected kind."""


def kind(cls: type) -> str:
    """The name a file records for a learner class (``module.Class``)."""
    return f"{cls.__module__}.{cls.__qualname__}"


def error(path: Path, cls: Any, problem: str) -> LearnerFileError:
    """The error for ``path``: what it is, and what a ``cls`` file would be."""
    return LearnerFileError(
        f"learner.load={path}: {problem}; expected a saved {cls.__name__} "
        f"({kind(cls)}, a learner.{cls.file_suffix} file written by its save())"
    )


def describe(path: Path) -> str:
    """What a file looks like, for an error message (never parsed beyond its first bytes)."""
    head = Path(path).read_bytes()[:4]
    if not head:
        return "the file is empty"
    if head[:1] == b"\x80":
        return (
            "it holds a Python pickle (an old learner.pkl?), which pushrec no longer loads: "
            "loading a pickle runs code from the file; fit the learner again to save it"
        )
    if head == _ZIP:
        found = _zip_kind(Path(path))
        if found:
            return f"it holds a {found}"
        return "it is a zip archive (NPZ or skops) that holds no pushrec learner"
    if head[:1] in (b"{", b"["):
        return "it is JSON, but not the expected one"
    return "it is neither JSON nor a zip archive (NPZ, skops)"


def _zip_kind(path: Path) -> str | None:
    """The learner class an NPZ or skops learner file names, read as data (or None)."""
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            if f"{KIND}.npy" in names:  # NPZ: a 0-d string array
                with z.open(f"{KIND}.npy") as f:
                    return str(np.lib.format.read_array(f, allow_pickle=False))
            if "schema.json" in names:  # skops: its schema is JSON
                node = json.loads(z.read("schema.json"))["content"][KIND]
                return str(json.loads(node["content"]))
    except (zipfile.BadZipFile, OSError, EOFError, KeyError, TypeError, ValueError):
        return None
    return None


def check_kind(path: Path, cls: type, found: Any) -> None:
    """Raise unless a file's recorded class ``found`` is ``cls``."""
    if found != kind(cls):
        what = f"it holds a {found}" if isinstance(found, str) and found else describe(path)
        raise error(path, cls, what)


def _array_to_json(a: np.ndarray) -> dict[str, Any]:
    a = np.asarray(a)
    return {"dtype": a.dtype.str, "shape": list(a.shape), "data": a.ravel().tolist()}


def _array_from_json(d: dict[str, Any]) -> np.ndarray:
    return np.array(d["data"], dtype=np.dtype(d["dtype"])).reshape(d["shape"])


def encode(value: Any) -> Any:
    """JSON-ready: arrays become ``{"__array__": {dtype, shape, data}}`` (floats round-trip)."""
    if isinstance(value, np.ndarray):
        return {"__array__": _array_to_json(value)}
    if isinstance(value, dict):
        return {str(k): encode(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [encode(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def decode(value: Any) -> Any:
    """The inverse of :func:`encode` (lists stay lists)."""
    if isinstance(value, dict):
        if set(value) == {"__array__"}:
            return _array_from_json(value["__array__"])
        return {k: decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode(v) for v in value]
    return value


def write_json(path: Path, cls: type, state: dict[str, Any]) -> None:
    """Write ``state`` (plain values and arrays) as a ``cls`` learner file."""
    doc = {KIND: kind(cls), "format": FORMAT, "state": encode(state)}
    Path(path).write_text(json.dumps(doc, indent=1, allow_nan=True) + "\n")


def read_json(path: Path, cls: type) -> dict[str, Any]:
    """The state of a ``cls`` learner file written by :func:`write_json`."""
    try:
        doc = json.loads(Path(path).read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise error(path, cls, f"{describe(path)} ({type(exc).__name__}: {exc})") from None
    if not isinstance(doc, dict):
        raise error(path, cls, describe(path))
    check_kind(path, cls, doc.get(KIND))
    if doc.get("format") != FORMAT or not isinstance(doc.get("state"), dict):
        raise error(path, cls, f"format {doc.get('format')!r} without a state; this is {FORMAT}")
    return decode(doc["state"])


def write_npz(path: Path, cls: type, arrays: dict[str, np.ndarray]) -> None:
    """Write named arrays as a ``cls`` learner file (uncompressed NPZ)."""
    with Path(path).open("wb") as f:
        np.savez(f, **{KIND: np.array(kind(cls)), "format": np.array(FORMAT)}, **arrays)


def read_npz(path: Path, cls: type, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The arrays ``names`` of a ``cls`` learner file written by :func:`write_npz`."""
    if Path(path).read_bytes()[:4] != _ZIP:
        raise error(path, cls, describe(path))
    try:
        with np.load(path, allow_pickle=False) as data:
            found = str(data[KIND]) if KIND in data.files else None
            check_kind(path, cls, found)
            missing = [n for n in (*names, "format") if n not in data.files]
            if missing:
                raise error(path, cls, f"it lacks {missing}")
            out = {n: data[n] for n in names}
            fmt = int(data["format"])
    except (zipfile.BadZipFile, OSError, EOFError, ValueError, KeyError) as exc:
        if isinstance(exc, LearnerFileError):
            raise
        raise error(path, cls, f"it is not a readable NPZ ({type(exc).__name__}: {exc})") from None
    if fmt != FORMAT:
        raise error(path, cls, f"format {fmt}; this is {FORMAT}")
    return out
