"""A digest of exact trial results, to check that a refactoring changes no number at all.

    python -m tests.fingerprint [--backend mujoco] [overrides ...]

Runs a fixed set of trials (MuJoCo: 4 forces × 12 directions × 2 fixed offsets; PyBullet:
2 × 6 × 2) with their time series and prints the outcome counts and a SHA-256 digest of every
float of every result, to the last bit. Run it before and after a change on the same machine
and library versions: the same digest means the same numbers. (Floats may differ across
machines or library builds, so the digest is not pinned in a test; ``tests/test_reference.py``
holds results to a tolerance instead.)
"""

from __future__ import annotations

import argparse
import hashlib
import os
from collections import Counter
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from hydra import compose, initialize_config_dir

from pushrec.config import register
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"
OFFSETS = ((0.0, 0.0), (0.05, -0.05))
TRIALS = {
    "mujoco": ((150.0, 300.0, 450.0, 550.0), 30),  # forces, direction step (deg)
    "pybullet": ((200.0, 450.0), 60),
}


def _update(h: Any, r: TrialResult) -> None:
    """Feed one result's every float (and its outcome) to the hash ``h``."""
    step = None if r.actual_step is None else np.asarray(r.actual_step, dtype=float).tobytes()
    h.update(repr((r.outcome, r.stopping_error, r.end_time, r.touchdown_time, step)).encode())
    for key in sorted(r.timeseries):
        values = r.timeseries[key]
        if len(values) and isinstance(values[0], str):
            h.update("".join(values).encode())
        else:
            h.update(np.asarray(values, dtype=float).tobytes())


def main() -> None:
    """Run the trials and print the digest."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--backend", default="mujoco", choices=sorted(TRIALS))
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. trial.max_steps=3")
    args = ap.parse_args()
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"backend={args.backend}", *args.overrides])
    sim = Simulation(cfg)
    forces, every = TRIALS[args.backend]
    h, outcomes = hashlib.sha256(), Counter[str]()
    for force in forces:
        for angle in range(0, 360, every):
            for offset in OFFSETS:
                push = PushSpec(force, float(angle), 0.05, (0.0, 0.0, 0.0))
                r = sim.run(TrialSpec(push=push, offset=offset, record=True))
                outcomes[r.outcome] += 1
                _update(h, r)
    sim.close()
    n = sum(outcomes.values())
    print(f"{args.backend} {' '.join(args.overrides)}: {n} trials {dict(outcomes)}")
    print(f"digest {h.hexdigest()[:16]}")


if __name__ == "__main__":
    main()
