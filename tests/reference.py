"""Reference results: numbers that a refactoring must leave unchanged.

``test_reference.py`` compares a fresh run with a reference file: the ``summary.json`` numbers
of ``offline_smoke`` and ``online_smoke`` (all but what depends on the cache or the clock) and
a fixed set of single trials on both backends.

The numbers hold to the last bits on one kind of machine, not across kinds: NumPy's OpenBLAS
picks its kernels by CPU (``SkylakeX``, ``Haswell``, ...), numba compiles the kernels for the
host CPU, and a trial is chaotic enough that an ulp becomes another outcome. So a machine kind
has its own file, ``tests/data/reference-<machine>.json`` (:func:`machine`: LLVM's name for the
CPU and the BLAS kernel set), and a machine without one is held to ``tests/data/reference.json``,
the default: a copy of the file of the machine that last made a change meant to change results
(other kinds of machine may need their own file from that commit).

``python -m tests.reference --write`` writes this machine's file. Do it for a change that is
*meant* to change results (and say so in the commit), or on a new kind of machine from a
commit whose results are trusted (the fingerprints of ``tests.fingerprint`` unchanged across
the change under test).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
FILE = HERE / "data" / "reference.json"  # the default (see above)
CONF = HERE.parent / "conf"
# Keys that depend on the cache, the clock or the machine, not on the behaviour.
VOLATILE = (".simulated", ".reused", ".retried", "wall_time_s", "wall_s")
# (force N, direction deg, fixed offset m or None for pure LIPM)
TRIALS: tuple[tuple[float, float, tuple[float, float] | None], ...] = (
    (0.0, 0.0, None),
    (150.0, 90.0, None),
    (250.0, 45.0, None),
    (250.0, 270.0, None),
    (350.0, 0.0, (-0.08, 0.0)),
    (350.0, 90.0, None),
    (350.0, 180.0, None),
    (450.0, 135.0, None),
    (450.0, 300.0, None),
    (550.0, 0.0, (-0.1, 0.0)),
    (550.0, 225.0, None),
    (350.0, 90.0, (0.0, -0.3)),
)
EXPERIMENTS = ("offline_smoke", "online_smoke")


def _volatile(key: str) -> bool:
    return key.endswith(VOLATILE)


def _experiment(name: str, tmp: Path) -> dict[str, Any]:
    out = tmp / name
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pushrec.cli",
            f"experiment={name}",
            "tracking=none",
            "cache.enabled=false",
            f"hydra.run.dir={out}",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    summary = json.loads((out / "summary.json").read_text())
    return {k: v for k, v in summary.items() if not _volatile(k)}


def _trials(backend: str) -> list[dict[str, Any]]:
    from hydra import compose, initialize_config_dir

    from pushrec.config import register
    from pushrec.records import PushSpec, TrialSpec
    from pushrec.trial import Simulation

    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"backend={backend}"])
    sim = Simulation(cfg)
    try:
        rows = []
        for force, angle, offset in TRIALS:
            spec = TrialSpec(push=PushSpec(force, angle, 0.05), offset=offset or (0.0, 0.0))
            r = sim.run(spec)
            rows.append({"force": force, "angle_deg": angle, "fixed_offset": offset, **r.summary()})
        return rows
    finally:
        sim.close()


def collect() -> dict[str, Any]:
    """Run everything the reference pins."""
    with tempfile.TemporaryDirectory() as tmp:
        out: dict[str, Any] = {n: _experiment(n, Path(tmp)) for n in EXPERIMENTS}
    for backend in ("mujoco", "pybullet"):
        out[f"trials.{backend}"] = _trials(backend)
    return json.loads(json.dumps(out, default=float))  # plain JSON values, as stored


def machine() -> str:
    """This machine's kind, as its floating point sees it: ``<LLVM CPU name>-<BLAS kernels>``."""
    import llvmlite.binding as llvm
    import numpy  # noqa: F401  # loads NumPy's BLAS, which threadpoolctl then finds
    from threadpoolctl import threadpool_info

    blas = [i.get("architecture") for i in threadpool_info() if i.get("user_api") == "blas"]
    return f"{llvm.get_host_cpu_name()}-{blas[0] if blas and blas[0] else 'unknown'}"


def machine_file() -> Path:
    """Where this machine's own reference is kept (it may not exist)."""
    return HERE / "data" / f"reference-{machine()}.json"


def reference_file() -> Path:
    """The reference this machine is held to: its own, else the default."""
    own = machine_file()
    return own if own.exists() else FILE


def differences(
    want: Any, got: Any, path: str = "", *, rel: float = 1e-9, abs_: float = 1e-12
) -> list[str]:
    """Where two JSON values differ (floats within ``rel``/``abs_``), as readable lines."""
    if isinstance(want, dict) and isinstance(got, dict):
        out = []
        for k in sorted(set(want) | set(got)):
            if _volatile(k):
                continue
            if k not in want:
                continue  # a number added since the reference changes no old result
            if k not in got:
                out.append(f"{path}{k}: in the reference, missing now")
                continue
            out += differences(want[k], got[k], f"{path}{k}.", rel=rel, abs_=abs_)
        return out
    if isinstance(want, list) and isinstance(got, list):
        if len(want) != len(got):
            return [f"{path}: {len(want)} items in the reference, {len(got)} now"]
        return [
            d
            for i, (a, b) in enumerate(zip(want, got, strict=True))
            for d in differences(a, b, f"{path}{i}.", rel=rel, abs_=abs_)
        ]
    if isinstance(want, float) or isinstance(got, float):
        if want is None or got is None:
            return [] if want is got else [f"{path}: {want!r} → {got!r}"]
        if math.isclose(float(want), float(got), rel_tol=rel, abs_tol=abs_):
            return []
        return [f"{path}: {want!r} → {got!r}"]
    return [] if want == got else [f"{path}: {want!r} → {got!r}"]


def main() -> None:
    """Write (``--write``) or check the reference file."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--write", action="store_true", help="write this machine's tests/data/reference-*.json"
    )
    args = ap.parse_args()
    got = collect()
    if args.write:
        out = machine_file()
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        print(f"wrote {out.relative_to(HERE.parent)}")
        return
    ref = reference_file()
    diff = differences(json.loads(ref.read_text()), got)
    print(f"{ref.relative_to(HERE.parent)} (machine {machine()}):")
    print("\n".join(diff) if diff else "reference: unchanged")
    sys.exit(1 if diff else 0)


if __name__ == "__main__":
    main()
