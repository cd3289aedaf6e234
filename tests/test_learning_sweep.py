"""The on-line learning phase on two workers gives the sequential phase's results, exactly."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from pushrec.config import OnlineProtocolConfig, to_schema
from pushrec.learners.base import build, fingerprint
from pushrec.parallel import LearningSweep
from pushrec.protocols import streams
from pushrec.store import TrialStore

pytestmark = pytest.mark.slow


def _learn(cfg, pushes, store: TrialStore | None) -> tuple[LearningSweep, list, object]:
    learner = build(cfg.learner)
    sweep = LearningSweep(cfg, store, fingerprint)
    results = []
    try:
        for spec, r in sweep.results(pushes, learner):
            assert spec.learner_key == fingerprint(learner)  # as the last trial left it
            learner.update(r)
            results.append(r)
    finally:
        sweep.close()
    return sweep, results, learner


def test_two_workers_learn_what_one_learns(compose_cfg: Callable, tmp_path: Path) -> None:
    one = compose_cfg("experiment=online_smoke", "parallel.n_jobs=1")
    two = compose_cfg("experiment=online_smoke", "parallel.n_jobs=2")
    proto = to_schema(one.push, OnlineProtocolConfig)
    pushes = streams(proto, one.online.phases)["learn"][:24]
    seq, seq_results, seq_learner = _learn(one, pushes, None)
    store = TrialStore(tmp_path / "trials.sqlite")
    try:
        par, par_results, par_learner = _learn(two, pushes, store)
        assert par.width == 2 and seq.width == 1
        assert [r.summary() for r in par_results] == [r.summary() for r in seq_results]
        assert fingerprint(par_learner) == fingerprint(seq_learner)
        updates = sum(r.outcome != "stopped" for r in seq_results)
        assert 0 < updates < len(pushes)  # the learner changed in some rounds, not in all
        # Every trial that ran was either handed over or discarded after an update.
        assert par.simulated == len(pushes) and par.reused == 0
        assert 0 < par.discarded <= updates
        # A second pass over the same store runs nothing: every result handed over is stored.
        again, again_results, _ = _learn(two, pushes, store)
        assert again.simulated == 0 and again.reused == len(pushes)
        assert [r.summary() for r in again_results] == [r.summary() for r in seq_results]
    finally:
        store.close()
    assert not [r for r in seq_results if r.outcome == "error"]


def test_a_dask_cluster_learns_what_one_worker_learns(compose_cfg: Callable) -> None:
    one = compose_cfg("experiment=online_smoke", "parallel.n_jobs=1")
    dask = compose_cfg("experiment=online_smoke", "parallel=dask", "parallel.n_workers=2")
    proto = to_schema(one.push, OnlineProtocolConfig)
    pushes = streams(proto, one.online.phases)["learn"][:12]
    _, seq_results, seq_learner = _learn(one, pushes, None)
    par, par_results, par_learner = _learn(dask, pushes, None)
    assert par.width == 2
    assert [r.summary() for r in par_results] == [r.summary() for r in seq_results]
    assert fingerprint(par_learner) == fingerprint(seq_learner)
