"""Run many independent trials on joblib workers, re-using finished ones from the store.

Workers are pure: each gets the resolved config (plain containers), a batch of
:class:`~pushrec.trial.TrialSpec` and, for learned trials, the learner; it builds (once per
process and thread, cached by the physics fingerprint) a settled
:class:`~pushrec.trial.Simulation` and returns :class:`~pushrec.trial.TrialResult` objects. A
trial that ends ``error`` (a numerical blow-up) leaves nothing behind: every trial restores
the settled state exactly (see :meth:`pushrec.trial.Simulation.run`). The workers are
joblib's local processes or a Dask cluster (:mod:`pushrec.cluster`, ``parallel=local|dask``);
the parent alone writes the store, each batch as it arrives, in whatever order batches finish.
Results come back in spec order whatever the engine and ``n_jobs`` are.

A worker process that dies (SIGKILL, out of memory) stops the sweep with
:class:`SweepInterrupted`, which names the trials that were lost; every finished batch is
already stored, so a re-run of the same command simulates only the missing trials.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from joblib import Parallel, delayed
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from pushrec.cluster import open_engine
from pushrec.learners.base import Learner
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.store import TrialStore, physics_fingerprint, trial_key
from pushrec.trial import Simulation

# Each thread its own simulations (a Simulation is not thread-safe): joblib runs a sweep nested
# in a multirun job of hydra/launcher=joblib on threads of that job's process.
_LOCAL = threading.local()
LOST_SHOWN = 5  # lost trials named in the message of an interrupted sweep


@dataclass
class Sweep:
    """The results of :func:`map_trials` and where they came from.

    ``simulated + reused`` is the number of trials; ``retried`` counts those of the simulated
    whose stored outcome was ``error`` (the store never re-serves an error).
    """

    results: list[TrialResult]
    simulated: int
    reused: int
    retried: int = 0


class SweepInterrupted(RuntimeError):
    """A worker process died mid-sweep; the finished trials are stored, the rest were lost."""


def _sims() -> dict[str, Simulation]:
    """This thread's settled simulations, by physics fingerprint."""
    if not hasattr(_LOCAL, "sims"):
        _LOCAL.sims = {}
    sims: dict[str, Simulation] = _LOCAL.sims
    return sims


def _simulation(cfg: dict[str, Any], fingerprint: str) -> Simulation:
    sims = _sims()
    if fingerprint not in sims:
        from pushrec.config import register

        register()
        sims[fingerprint] = Simulation(OmegaConf.create(cfg))
    return sims[fingerprint]


def run_batch(
    cfg: dict[str, Any], fingerprint: str, specs: Sequence[TrialSpec], learner: Learner | None
) -> list[TrialResult]:
    """Worker: run ``specs`` on this process's settled simulation with ``learner``.

    A trial that ends ``error`` leaves no trace: the next one restores the settled state.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    sim = _simulation(cfg, fingerprint)
    return [sim.run(spec, learner=learner) for spec in specs]


def _indexed_batch(
    idx: list[int],
    cfg: dict[str, Any],
    fingerprint: str,
    specs: Sequence[TrialSpec],
    learner: Learner | None,
) -> tuple[list[int], list[TrialResult]]:
    """Worker: :func:`run_batch`, returned with the batch's indices (batches finish unordered)."""
    return idx, run_batch(cfg, fingerprint, specs, learner)


def worker_lost(exc: BaseException) -> bool:
    """Whether ``exc`` says a worker process died (loky or Dask), not that a trial raised."""
    from joblib.externals.loky.process_executor import BrokenProcessPool

    if isinstance(exc, BrokenProcessPool):  # loky's TerminatedWorkerError is one
        return True
    if "distributed" in sys.modules:
        from distributed.scheduler import KilledWorker

        return isinstance(exc, KilledWorker)
    return False


def _describe(spec: TrialSpec) -> str:
    p = spec.push
    how = "learned offset" if spec.offset is None else f"offset ({spec.offset[0]:+.3f}, "
    how += "" if spec.offset is None else f"{spec.offset[1]:+.3f}) m"
    return f"{p.force:g} N at {p.angle_deg:g}°, {how}"


def lost_message(
    desc: str,
    exc: BaseException,
    specs: Sequence[TrialSpec],
    lost: Sequence[int],
    todo: int,
    store_path: Path | None,
) -> str:
    """What a user reads when a worker died: what was lost, what is kept, how to resume."""
    shown = "; ".join(_describe(specs[i]) for i in lost[:LOST_SHOWN])
    more = f"; and {len(lost) - LOST_SHOWN} more" if len(lost) > LOST_SHOWN else ""
    done = todo - len(lost)
    if store_path is not None:
        kept = (
            f"The {done} trials finished in this sweep are stored in {store_path}: run the same "
            f"command again to resume; it simulates only the {len(lost)} missing trials."
        )
    else:
        kept = "Nothing was stored (cache.enabled=false): a re-run simulates every trial again."
    first_line = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return (
        f"sweep '{desc}' stopped: a worker process died ({type(exc).__name__}: {first_line}; "
        f"killed by a signal, or out of memory?). {len(lost)} of the {todo} trials to simulate "
        f"were lost: {shown}{more}. {kept}"
    )


def _lookup(
    store: TrialStore | None, keys: Sequence[str]
) -> tuple[dict[str, TrialResult], set[str]]:
    """The stored results among ``keys``, and those of the rest whose stored outcome was error."""
    if store is None:
        return {}, set()
    found = store.get_many(keys)
    missing = [k for k in keys if k not in found]
    return found, store.errors(missing) if missing else set()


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
    """Run ``specs`` on ``n_jobs`` workers (-1: all), skipping those already stored.

    The workers are those of ``cfg.parallel`` (:func:`pushrec.cluster.open_engine`): a Dask
    cluster the run has opened is used as it is; otherwise one is opened for this call.
    Learned trials (``offset=None``) must carry the learner's fingerprint in
    ``spec.learner_key`` so that a different learner never gets a cached result.

    Raises:
        SweepInterrupted: a worker process died; the finished trials are stored.
    """
    if learner is None and any(s.offset is None for s in specs):
        raise ValueError("trials without a fixed offset need the learner that chooses it")
    plain = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(plain, dict)
    fingerprint = physics_fingerprint(cfg)
    keys = [trial_key(s, fingerprint) for s in specs]
    found, errors = _lookup(store, keys)
    todo = [i for i, k in enumerate(keys) if k not in found]
    results: list[TrialResult | None] = [found.get(k) for k in keys]
    bar = tqdm(total=len(specs), desc=desc, unit="trial", dynamic_ncols=True, initial=len(found))
    stopped = sum(r.outcome == "stopped" for r in found.values())
    try:
        if todo:
            batches = [todo[i : i + batch_size] for i in range(0, len(todo), batch_size)]
            jobs = (
                delayed(_indexed_batch)(b, plain, fingerprint, [specs[i] for i in b], learner)
                for b in batches
            )
            with open_engine(cfg.parallel):
                runner = Parallel(n_jobs=n_jobs, return_as="generator_unordered")
                try:
                    for idx, out in runner(jobs):
                        for i, r in zip(idx, out, strict=True):
                            results[i] = r
                        if store is not None:
                            store.put_many((keys[i], r) for i, r in zip(idx, out, strict=True))
                        stopped += sum(r.outcome == "stopped" for r in out)
                        bar.update(len(out))
                        bar.set_postfix(stopped=stopped, reused=len(found))
                except Exception as exc:
                    if not worker_lost(exc):
                        raise
                    lost = [i for i in todo if results[i] is None]
                    where = store.path if store is not None else None
                    msg = lost_message(desc, exc, specs, lost, len(todo), where)
                    raise SweepInterrupted(msg) from exc
    finally:
        bar.close()
    assert all(r is not None for r in results)
    return Sweep(
        results=results,  # type: ignore[arg-type]
        simulated=len(todo),
        reused=len(found),
        retried=len(errors),
    )


def map_configured(
    cfg: DictConfig,
    specs: Sequence[TrialSpec],
    *,
    store: TrialStore | None = None,
    learner: Learner | None = None,
    desc: str = "trials",
) -> Sweep:
    """:func:`map_trials` on the workers and batch size that ``cfg.parallel`` sets."""
    par = cfg.parallel
    return map_trials(
        cfg,
        specs,
        n_jobs=int(par.n_jobs),
        batch_size=int(par.batch_size),
        store=store,
        learner=learner,
        desc=desc,
    )


class LearningSweep:
    """The on-line learning phase: in order, each trial with the learner as the last left it.

    On one worker (``parallel.n_jobs=1``) the trials run one after the other in this process.
    On ``n`` it runs the next ``n`` trials at once, every one with the learner as it is now
    (the first in this process, the others on ``n − 1`` worker processes), and hands their
    results over in order for as long as the learner stays as it was: the first result after
    which the caller's update changed the learner (its ``fingerprint``: an update after a
    failure) ends the round; the trials after it are dropped, unwaited for, and run again
    with the learner as it now is. A result handed over is the one a sequential sweep gives
    (the same trial, learner state and config), so the results do not depend on the number
    of workers. ``discarded`` counts the trials dropped; ``simulated``, ``reused`` and
    ``retried`` count the results handed over, as :class:`Sweep` does.

    The workers are loky's processes, or the Dask cluster of ``parallel=dask``; trials are
    sent to them one by one as futures (joblib's ``Parallel`` waits about 10 ms per call for
    its results, a third of a trial).

    Args:
        cfg: the composed config (``parallel`` sets the workers).
        store: the results store, or None.
        fingerprint: the learner's state as a string (:func:`pushrec.learners.base.fingerprint`).
    """

    def __init__(
        self, cfg: DictConfig, store: TrialStore | None, fingerprint: Callable[[Learner], str]
    ) -> None:
        from joblib import effective_n_jobs

        self.cfg, self.store, self.fingerprint = cfg, store, fingerprint
        self.width = max(1, int(effective_n_jobs(int(cfg.parallel.n_jobs))))
        self.simulated = self.reused = self.retried = self.discarded = 0
        self._sim = Simulation(cfg)  # the first trial of each round runs here

    def results(
        self, pushes: Sequence[PushSpec], learner: Learner
    ) -> Iterator[tuple[TrialSpec, TrialResult]]:
        """Each push's trial and result, in order; update ``learner`` before asking for the next."""
        physics = physics_fingerprint(self.cfg)
        plain = OmegaConf.to_container(self.cfg, resolve=True)
        i, key = 0, self.fingerprint(learner)
        with open_engine(self.cfg.parallel) as engine:
            submit = _submitter(engine, self.width - 1)
            while i < len(pushes):
                specs = [
                    TrialSpec(push=p, offset=None, learner_key=key)
                    for p in pushes[i : i + self.width]
                ]
                jobs = self._start(specs, physics, plain, learner, submit)
                for k, job in enumerate(jobs):
                    result = self._take(job)
                    i += 1
                    yield job.spec, result
                    now = self.fingerprint(learner)  # after the caller's update
                    if now != key:
                        for dropped in jobs[k + 1 :]:
                            if dropped.future is not None:
                                dropped.future.cancel()  # if it has not started yet
                            self.discarded += not dropped.stored
                        key = now
                        break

    def _start(
        self,
        specs: list[TrialSpec],
        physics: str,
        plain: Any,
        learner: Learner,
        submit: Callable[..., Any] | None,
    ) -> list[_Pending]:
        """A round, started: stored results looked up, the others sent out.

        All but the first go to the workers; the first then runs here.
        """
        keys = [trial_key(s, physics) for s in specs]
        found, errors = _lookup(self.store, keys)
        jobs = [
            _Pending(s, k, found.get(k), stored=k in found, retried=k in errors)
            for s, k in zip(specs, keys, strict=True)
        ]
        todo = [j for j in jobs if not j.stored]
        if todo:
            ahead = todo[1:] if submit is not None else []
            assert len(ahead) == len(todo) - 1, "more trials in a round than workers"
            for job in ahead:
                job.future = submit(run_batch, plain, physics, [job.spec], learner)  # type: ignore[misc]
            todo[0].result = self._sim.run(todo[0].spec, learner=learner)
        return jobs

    def _take(self, job: _Pending) -> TrialResult:
        """A started trial's result (waited for if a worker runs it; stored if simulated)."""
        if job.future is not None:
            try:
                job.result = job.future.result()[0]
            except Exception as exc:
                if not worker_lost(exc):
                    raise
                where = self.store.path if self.store is not None else None
                msg = lost_message("learn", exc, [job.spec], [0], 1, where)
                raise SweepInterrupted(msg) from exc
        assert job.result is not None
        if job.stored:
            self.reused += 1
        else:
            self.simulated += 1
            self.retried += job.retried
            if self.store is not None:
                self.store.put_many([(job.key, job.result)])
        return job.result

    def close(self) -> None:
        """Release this process's simulation."""
        self._sim.close()


@dataclass
class _Pending:
    """A trial of a :class:`LearningSweep` round: its result once known, or its future."""

    spec: TrialSpec
    key: str
    result: TrialResult | None
    future: Any = None  # a worker's, until its result is taken
    stored: bool = False  # the result came from the store
    retried: bool = False  # the store held an error for this trial


def _submitter(engine: Any, workers: int) -> Callable[..., Any] | None:
    """``submit(fn, *args) -> future`` on ``workers`` worker processes (None for none)."""
    if workers < 1:
        return None
    client = getattr(engine, "client", None)
    if client is None and engine.active():  # an engine the run opened: joblib's backend has it
        from joblib.parallel import get_active_backend

        client = getattr(get_active_backend()[0], "client", None)
    if client is not None:  # parallel=dask: the run's cluster
        return lambda fn, *args: client.submit(fn, *args, pure=False)
    from joblib.executor import get_memmapping_executor

    # joblib's own reusable pool (the sweeps' workers, resized), not a second one beside it
    return get_memmapping_executor(workers).submit
