"""numba's kernel cache follows every kernel source (pushrec.kernel_cache)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numba.core.config
import pytest

from pushrec import kernel_cache
from pushrec.kernel_cache import PREFIX, kernel_cache_dir, kernel_digest, use_kernel_cache

KERNEL = "from numba import njit\n\n@njit(cache=True)\ndef f():\n    return {}\n"
CALLER = (
    "from numba import njit\nfrom pkg.a import f\n\n@njit(cache=True)\ndef g():\n    return f()\n"
)


def _package(root: Path, value: int) -> Path:
    pkg = root / "pkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text(KERNEL.format(value))
    (pkg / "b.py").write_text(CALLER)
    (pkg / "plain.py").write_text("X = 1\n")
    return pkg


def test_the_digest_follows_the_kernel_sources_only(tmp_path: Path) -> None:
    pkg = _package(tmp_path, 1)
    first = kernel_digest(pkg)
    assert [p.name for p in kernel_cache.kernel_sources(pkg)] == ["a.py", "b.py"]
    (pkg / "plain.py").write_text("X = 2\n")
    assert kernel_digest(pkg) == first  # not a kernel source
    (pkg / "a.py").write_text(KERNEL.format(2))
    assert kernel_digest(pkg) != first
    (pkg / "a.py").write_text(KERNEL.format(1))
    assert kernel_digest(pkg) == first
    (pkg / "c.py").write_text(KERNEL.format(3))
    assert kernel_digest(pkg) != first


def test_a_file_of_external_functions_is_a_kernel_source(tmp_path: Path) -> None:
    """A C signature that kernels call is compiled into them (pushrec.backends.mjcall)."""
    pkg = _package(tmp_path, 1)
    first = kernel_digest(pkg)
    decl = 'from numba import types\nf = types.ExternalFunction("f", types.void({}))\n'
    (pkg / "plain.py").write_text(decl.format("types.intc"))
    assert "plain.py" in [p.name for p in kernel_cache.kernel_sources(pkg)]
    second = kernel_digest(pkg)
    assert second != first
    (pkg / "plain.py").write_text(decl.format("types.int64"))
    assert kernel_digest(pkg) != second
    assert "mjcall.py" in [p.name for p in kernel_cache.kernel_sources()]


def test_the_package_kernels_cache_in_the_digest_folder() -> None:
    from pushrec.controllers import wholebody

    assert str(kernel_cache_dir()) == numba.core.config.CACHE_DIR
    assert kernel_cache_dir().name == PREFIX + kernel_digest()
    assert "wholebody.py" in [p.name for p in kernel_cache.kernel_sources()]
    cache_path = Path(wholebody._single_support._cache._cache_path)
    assert kernel_cache_dir() in cache_path.parents


def test_stale_folders_go_and_a_users_folder_is_kept(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(numba.core.config, "CACHE_DIR", numba.core.config.CACHE_DIR)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    pkg = _package(tmp_path, 1)
    stale = pkg / "__pycache__" / f"{PREFIX}0123456789abcdef"
    (stale / "controllers_0").mkdir(parents=True)
    then = time.time() - kernel_cache.STALE_AFTER_S - 60.0
    for p in (stale / "controllers_0", stale):
        os.utime(p, (then, then))
    recent = pkg / "__pycache__" / f"{PREFIX}fedcba9876543210"  # a run begun before an edit
    recent.mkdir()
    path = use_kernel_cache(pkg)
    assert path == pkg / "__pycache__" / f"{PREFIX}{kernel_digest(pkg)}"
    assert str(path) == numba.core.config.CACHE_DIR
    assert not stale.exists()
    assert recent.exists()
    user = tmp_path / "mine"
    kept = user / f"{PREFIX}0123456789abcdef"
    kept.mkdir(parents=True)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(user))
    assert use_kernel_cache(pkg) == user / f"{PREFIX}{kernel_digest(pkg)}"
    assert kept.exists()


def test_a_read_only_package_caches_in_the_users_cache_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    pkg = _package(tmp_path, 1)
    monkeypatch.setattr(kernel_cache, "_writable", lambda folder: folder != pkg)
    assert kernel_cache_dir(pkg) == tmp_path / "cache" / "pushrec" / f"{PREFIX}{kernel_digest(pkg)}"


def test_an_edited_kernel_reaches_its_callers_in_other_files(tmp_path: Path) -> None:
    """The failure this module exists for: g (b.py) calls f (a.py); f is edited, b.py is not.

    With numba's cache alone the second run would load g compiled with the old f.
    """
    _package(tmp_path, 1)
    script = textwrap.dedent(
        f"""
        import sys
        from pathlib import Path
        sys.path.insert(0, {str(tmp_path)!r})
        from pushrec.kernel_cache import use_kernel_cache
        use_kernel_cache(Path({str(tmp_path / "pkg")!r}))
        from pkg.b import g
        print(g())
        """
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}

    def run() -> str:
        out = subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
        )
        return out.stdout.strip()

    assert run() == "1"
    assert run() == "1"  # from the cache
    (tmp_path / "pkg" / "a.py").write_text(KERNEL.format(2))
    assert run() == "2"
