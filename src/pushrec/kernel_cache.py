"""Where numba keeps the compiled kernels: a folder named after the kernels' sources.

numba's on-disk cache (``@njit(cache=True)``) is invalidated by a change to the file of the
function it caches, not by a change to the files of the kernels that function calls: a kernel
in ``wholebody.py`` that calls one in ``balance.py`` keeps running the old ``balance.py`` code
after an edit, silently. So the cache lives in a folder named after a digest of every source
file that defines a kernel: any edit to any kernel starts a fresh cache, and the kernels are
compiled again once (about 15 s). The folder is in the package's ``__pycache__``, or for a
package installed where it cannot write, in ``$XDG_CACHE_HOME/pushrec`` (``~/.cache``).

:func:`use_kernel_cache` runs when the package is imported (``pushrec/__init__.py``), before
any kernel is defined. A ``NUMBA_CACHE_DIR`` of the user's is kept as the parent folder.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
# How a source file that is part of a compiled kernel is recognised: it defines one, or it
# declares the external C functions kernels call (their signatures are compiled in).
KERNEL_MARKS = (b"@njit", b"types.ExternalFunction(")
PREFIX = "numba-"  # cache folders are PREFIX + digest
# Another digest's folder is removed once untouched this long: a run started before an edit may
# still be compiling into its own folder (numba does not survive its folder vanishing).
STALE_AFTER_S = 3600.0


def kernel_sources(root: Path = PACKAGE) -> list[Path]:
    """The source files under ``root`` that are part of a compiled kernel, in a fixed order."""
    this = Path(__file__).resolve()
    return [
        f
        for f in sorted(root.rglob("*.py"))
        if f != this and any(mark in f.read_bytes() for mark in KERNEL_MARKS)
    ]


def kernel_digest(root: Path = PACKAGE) -> str:
    """A digest of the names and contents of the kernel sources under ``root``."""
    h = hashlib.sha256()
    for f in kernel_sources(root):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _writable(folder: Path) -> bool:
    return os.access(folder, os.W_OK)


def _own_base(root: Path) -> Path:
    """The package's ``__pycache__``, or a per-user folder for a package installed read-only."""
    if _writable(root):
        return root / "__pycache__"
    home = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(home) / "pushrec"


def kernel_cache_dir(root: Path = PACKAGE) -> Path:
    """The cache folder for the kernels under ``root`` as they are now."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    base = Path(user) if user else _own_base(root)
    return base / f"{PREFIX}{kernel_digest(root)}"


def use_kernel_cache(root: Path = PACKAGE) -> Path:
    """Point numba's cache at :func:`kernel_cache_dir`; drop this package's stale cache folders.

    Only other digests' folders in this package's own cache folder are removed, never anything
    in a user's ``NUMBA_CACHE_DIR``, and only those untouched for ``STALE_AFTER_S``.
    """
    import numba.core.config

    path = kernel_cache_dir(root)
    numba.core.config.CACHE_DIR = str(path)
    if not os.environ.get("NUMBA_CACHE_DIR") and path.parent.is_dir():
        now = time.time()
        for old in path.parent.glob(f"{PREFIX}*"):
            if old != path and now - _last_touched(old) > STALE_AFTER_S:
                shutil.rmtree(old, ignore_errors=True)
    return path


def _last_touched(folder: Path) -> float:
    """The newest modification time of a cache folder and of what it holds directly, s."""
    try:
        return max(p.stat().st_mtime for p in [folder, *folder.iterdir()])
    except OSError:  # removed meanwhile, by another process
        return time.time()
