"""Run many independent trials on joblib workers, re-using finished ones from the store.

Workers are pure: each gets the resolved config (plain containers), a batch of
:class:`~pushrec.trial.TrialSpec` and, for learned trials, the learner; it builds (once per
process, cached by the physics fingerprint) a settled :class:`~pushrec.trial.Simulation` and
returns :class:`~pushrec.trial.TrialResult` objects. The parent writes each batch to the store
as it arrives. Results come back in spec order whatever ``n_jobs`` is.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from joblib import Parallel, delayed
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from pushrec.learners.base import Learner
from pushrec.records import TrialResult, TrialSpec
from pushrec.store import TrialStore, physics_fingerprint, trial_key
from pushrec.trial import Simulation

_SIMS: dict[str, Simulation] = {}


@dataclass
class Sweep:
    """The results of :func:`map_trials` and where they came from."""

    results: list[TrialResult]
    simulated: int
    reused: int


def _simulation(cfg: dict[str, Any], fingerprint: str) -> Simulation:
    if fingerprint not in _SIMS:
        from pushrec.config import register

        register()
        _SIMS[fingerprint] = Simulation(OmegaConf.create(cfg))
    return _SIMS[fingerprint]


def run_batch(
    cfg: dict[str, Any], fingerprint: str, specs: Sequence[TrialSpec], learner: Learner | None
) -> list[TrialResult]:
    """Worker: run ``specs`` on this process's settled simulation with ``learner``."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    sim = _simulation(cfg, fingerprint)
    return [sim.run(spec, learner=learner) for spec in specs]


def map_trials(
    cfg: DictConfig,
    specs: Sequence[TrialSpec],
    *,
    n_jobs: int,
    batch_size: int,
    store: TrialStore | None = None,
    learner: Learner | None = None,
    desc: str = "trials",
) -> Sweep:
    """Run ``specs`` on ``n_jobs`` processes (-1: all cores), skipping those already stored.

    Learned trials (``offset=None``) must carry the learner's fingerprint in
    ``spec.learner_key`` so that a different learner never gets a cached result.
    """
    if learner is None and any(s.offset is None for s in specs):
        raise ValueError("trials without a fixed offset need the learner that chooses it")
    plain = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(plain, dict)
    fingerprint = physics_fingerprint(cfg)
    keys = [trial_key(s, fingerprint) for s in specs]
    found = store.get_many(keys) if store is not None else {}
    todo = [i for i, k in enumerate(keys) if k not in found]
    results: list[TrialResult | None] = [found.get(k) for k in keys]
    bar = tqdm(total=len(specs), desc=desc, unit="trial", dynamic_ncols=True, initial=len(found))
    stopped = sum(r.outcome == "stopped" for r in found.values())
    if todo:
        batches = [todo[i : i + batch_size] for i in range(0, len(todo), batch_size)]
        runner = Parallel(n_jobs=n_jobs, return_as="generator")
        jobs = (
            delayed(run_batch)(plain, fingerprint, [specs[i] for i in b], learner) for b in batches
        )
        for idx, out in zip(batches, runner(jobs), strict=True):
            for i, r in zip(idx, out, strict=True):
                results[i] = r
            if store is not None:
                store.put_many((keys[i], r) for i, r in zip(idx, out, strict=True))
            stopped += sum(r.outcome == "stopped" for r in out)
            bar.update(len(out))
            bar.set_postfix(stopped=stopped, reused=len(found))
    bar.close()
    assert all(r is not None for r in results)
    return Sweep(results=results, simulated=len(todo), reused=len(found))  # type: ignore[arg-type]
