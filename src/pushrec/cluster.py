"""Where a run's trials execute: joblib's local processes or a Dask cluster (``parallel=…``).

``conf/parallel/*.yaml`` names an engine by ``_target_``:

- :class:`LocalEngine` (``parallel=local``): joblib's own worker processes on this machine.
- :class:`DaskEngine` (``parallel=dask``): joblib's Dask backend on a ``dask.distributed``
  cluster. ``parallel.address`` names a running scheduler (``tcp://host:8786``); null starts a
  ``LocalCluster`` of ``parallel.n_workers`` processes on loopback for the run and shuts it down
  after it.

An engine is a context manager that makes joblib send every ``Parallel`` call inside it to its
workers. ``pushrec`` opens the configured engine once for the whole run (``cli.py``), so a Dask
cluster starts once and its workers keep their settled simulations between sweeps;
:func:`open_engine` inside :func:`pushrec.parallel.map_trials` re-uses an engine already open
and opens one only for a caller that did not (a test calling an experiment's ``run`` directly).

What travels to a worker is a task: the resolved config (plain containers), a batch of trial
specs and, for learned trials, the learner; the results come back to the parent, which alone
writes the results store and MLflow. Workers need the ``pushrec`` package installed (the same
version), nothing else: no shared file system, no ``conf/``.

Each worker runs one trial at a time: a :class:`~pushrec.trial.Simulation` is not thread-safe,
so every Dask worker must have one thread (the LocalCluster is started so; the workers of a
running scheduler are checked).
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from typing import Any, Protocol

from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)

# Dask settings for the LocalCluster's workers (a running cluster's workers have their own:
# DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False before `dask worker` does the same).
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


class Engine(Protocol):
    """A place to run joblib tasks, open for the duration of a ``with`` block."""

    def active(self) -> bool:
        """Whether joblib already sends its tasks to this kind of engine."""
        ...

    def __enter__(self) -> Engine: ...

    def __exit__(self, *exc: object) -> None: ...


class LocalEngine:
    """joblib's worker processes (loky) on this machine: nothing to start or stop.

    Args:
        n_jobs: processes (-1: all cores); read by the experiments.
        batch_size: trials per task; read by the experiments.
    """

    def __init__(self, *, n_jobs: int, batch_size: int) -> None:
        self.n_jobs = n_jobs
        self.batch_size = batch_size

    def active(self) -> bool:
        """Always: loky is joblib's default backend."""
        return True

    def __enter__(self) -> LocalEngine:
        return self

    def __exit__(self, *exc: object) -> None:
        return None


def check_single_threaded(nthreads: dict[str, int], where: str) -> None:
    """Refuse workers with more than one thread (a Simulation is not thread-safe).

    Args:
        nthreads: worker address → its number of threads (``Client.nthreads()``).
        where: the scheduler, for the message.

    Raises:
        ValueError: naming each such worker and how to start it with one thread.
    """
    bad = {w: n for w, n in nthreads.items() if n != 1}
    if bad:
        listed = ", ".join(f"{w} ({n} threads)" for w, n in sorted(bad.items()))
        raise ValueError(
            f"parallel=dask: the workers of {where} must run one thread each (a Simulation is "
            f"not thread-safe), but {listed}; start them with `dask worker {where} --nthreads 1` "
            "(as many workers per machine as it has cores)"
        )


def installed_versions() -> dict[str, Any]:
    """This process's trial code version and library versions (what the store key holds)."""
    from pushrec.store import CODE_VERSION, LIBRARY_VERSIONS

    return {"pushrec code": CODE_VERSION, **LIBRARY_VERSIONS}


def check_same_code(per_worker: dict[str, dict[str, Any]], where: str) -> None:
    """Refuse workers whose trial code or libraries differ from this process's.

    The store keys a trial by the parent's versions, so a worker running other code would
    store its results under the wrong key.

    Args:
        per_worker: worker address → its :func:`installed_versions`.
        where: the scheduler, for the message.

    Raises:
        ValueError: naming each such worker and what differs.
    """
    mine = installed_versions()
    bad = []
    for w, theirs in sorted(per_worker.items()):
        diff = [f"{k} {theirs.get(k)} (here {v})" for k, v in mine.items() if theirs.get(k) != v]
        if diff:
            bad.append(f"{w}: " + ", ".join(diff))
    if bad:
        raise ValueError(
            f"parallel=dask: workers of {where} run other code than this process: "
            + "; ".join(bad)
            + ". Install the same pushrec and libraries on every worker machine."
        )


class DaskEngine:
    """joblib's Dask backend on a ``dask.distributed`` cluster, for one run.

    Args:
        n_jobs: ignored by joblib's Dask backend, which uses every worker thread of the cluster.
        batch_size: trials per task; read by the experiments.
        address: a running scheduler (``tcp://host:8786``); None starts a LocalCluster.
        n_workers: worker processes of the LocalCluster (one thread each).
        wait_for_workers: s to wait for the first worker before giving up.
    """

    def __init__(
        self,
        *,
        n_jobs: int,
        batch_size: int,
        address: str | None,
        n_workers: int,
        wait_for_workers: float,
    ) -> None:
        if address is None and n_workers < 1:
            raise ValueError(
                f"parallel.n_workers={n_workers}: a LocalCluster needs at least 1 worker"
            )
        self.n_jobs = n_jobs
        self.batch_size = batch_size
        self.address = address
        self.n_workers = n_workers
        self.wait_for_workers = wait_for_workers
        self.client: Any = None
        self._stack = ExitStack()

    def active(self) -> bool:
        """Whether joblib's active backend is already Dask (an engine opened by the run)."""
        from joblib.parallel import get_active_backend

        backend, _ = get_active_backend()
        return type(backend).__name__ == "DaskDistributedBackend"

    def __enter__(self) -> DaskEngine:
        import dask
        import joblib
        from distributed import Client, LocalCluster

        try:
            if self.address is None:
                # The LocalCluster's scheduler runs in this process: keep its INFO lines out.
                quiet = logging.getLogger("distributed")
                self._stack.callback(quiet.setLevel, quiet.level)
                quiet.setLevel(logging.WARNING)
                # Dask's statistical profiler samples each worker's stack every 10 ms: CPU
                # taken from the trials (the workers inherit this config from their nannies).
                self._stack.enter_context(dask.config.set(LOCAL_WORKER_CONFIG))
                cluster = LocalCluster(
                    n_workers=self.n_workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.WARNING,
                )
                self._stack.callback(cluster.close)
                where = cluster.scheduler_address
            else:
                where = self.address
            try:
                self.client = Client(where, set_as_default=False, timeout=self.wait_for_workers)
            except OSError as exc:
                raise ConnectionError(
                    f"parallel.address={where}: no Dask scheduler answered ({exc}); start one "
                    "with `dask scheduler` and workers with `dask worker ADDRESS --nthreads 1`, "
                    "or use parallel.address=null for a local cluster"
                ) from exc
            self._stack.callback(self.client.close)
            try:
                self.client.wait_for_workers(1, timeout=self.wait_for_workers)
            except TimeoutError as exc:
                raise TimeoutError(
                    f"parallel.address={where}: no worker joined within "
                    f"parallel.wait_for_workers={self.wait_for_workers} s; start one with "
                    f"`dask worker {where} --nthreads 1`"
                ) from exc
            check_single_threaded(self.client.nthreads(), where)
            check_same_code(self.client.run(installed_versions), where)
            log.info("Dask cluster %s: %d workers", where, len(self.client.nthreads()))
            self._stack.enter_context(joblib.parallel_config(backend="dask", client=self.client))
        except BaseException:
            self._stack.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self._stack.close()
        self.client = None


def build_engine(par: DictConfig | dict[str, Any]) -> Engine:
    """Instantiate the engine that ``par`` (the ``parallel`` block) names by ``_target_``."""
    from hydra.utils import instantiate

    node = par if isinstance(par, DictConfig) else OmegaConf.create(par)
    engine = instantiate(node)
    return engine  # type: ignore[no-any-return]


@contextmanager
def open_engine(par: DictConfig | dict[str, Any]) -> Iterator[Engine]:
    """The configured engine, open for the ``with`` block (re-used if the run opened it)."""
    engine = build_engine(par)
    if engine.active():
        yield engine
        return
    with engine:
        yield engine
