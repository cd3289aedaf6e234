"""Run many independent trials on joblib workers.

Workers are pure: each gets the resolved config (plain containers) and a batch of
:class:`~pushrec.trial.TrialSpec`, builds (once per process, cached by the config's hash) a
settled :class:`~pushrec.trial.Simulation`, and returns :class:`~pushrec.trial.TrialResult`
objects. Nothing else is shared. Results come back in spec order whatever ``n_jobs`` is.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from typing import Any

from joblib import Parallel, delayed
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from pushrec.trial import Simulation, TrialResult, TrialSpec

_SIMS: dict[str, Simulation] = {}


def config_hash(cfg: dict[str, Any]) -> str:
    """A stable hash of a resolved config."""
    return hashlib.sha256(json.dumps(cfg, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _simulation(cfg: dict[str, Any]) -> Simulation:
    key = config_hash(cfg)
    if key not in _SIMS:
        from pushrec.config import register

        register()
        _SIMS[key] = Simulation(OmegaConf.create(cfg))
    return _SIMS[key]


def _run_batch(cfg: dict[str, Any], specs: Sequence[TrialSpec]) -> list[TrialResult]:
    os.environ.setdefault("MUJOCO_GL", "egl")
    sim = _simulation(cfg)
    return [sim.run(spec) for spec in specs]


def map_trials(
    cfg: DictConfig,
    specs: Sequence[TrialSpec],
    *,
    n_jobs: int,
    batch_size: int,
    desc: str = "trials",
) -> list[TrialResult]:
    """Run ``specs`` on ``n_jobs`` processes (-1: all cores); a progress bar counts them."""
    plain = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(plain, dict)
    plain.pop("hydra", None)
    batches = [specs[i : i + batch_size] for i in range(0, len(specs), batch_size)]
    results: list[TrialResult] = []
    bar = tqdm(total=len(specs), desc=desc, unit="trial", dynamic_ncols=True)
    stopped = 0
    runner = Parallel(n_jobs=n_jobs, return_as="generator")
    for out in runner(delayed(_run_batch)(plain, b) for b in batches):
        results.extend(out)
        stopped += sum(r.outcome == "stopped" for r in out)
        bar.update(len(out))
        bar.set_postfix(stopped=stopped)
    bar.close()
    return results
