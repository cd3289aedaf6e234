"""Sweeps: a blow-up inside a batch, dead workers, Dask, and multiruns on submitit."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import psutil
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec import parallel
from pushrec.cluster import DaskEngine, check_same_code, check_single_threaded, installed_versions
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.store import physics_fingerprint
from pushrec.trial import Simulation
from tests.conftest import pushrec, run_dir, summary_of

pytestmark = pytest.mark.slow  # worker processes, Dask clusters, simulated trials

SMOKE = ("experiment=offline_smoke", "tracking=none")
TRAIN_TRIALS = 100  # offline_smoke: 4 training pushes × a 5 × 5 grid


def _push(force: float) -> TrialSpec:
    return TrialSpec(
        push=PushSpec(force=force, angle_deg=0.0, duration=0.05, point=(0.0, 0.0, 0.0)),
        offset=(0.0, 0.0),
    )


def _same(a: TrialResult, b: TrialResult) -> bool:
    return (
        a.outcome == b.outcome
        and a.stopping_error == b.stopping_error
        and bool((a.actual_step == b.actual_step).all())
        and bool((a.final_com_vel == b.final_com_vel).all())
    )


@pytest.mark.parametrize(
    "overrides",
    [
        # MuJoCo flags a 1e7 N push as unstable (mjWARN_BADQACC) once the speed check is lifted.
        ("backend=mujoco", "trial.max_com_speed=1e9"),
        # PyBullet raises no warning: the CoM speed check is what calls it a blow-up.
        ("backend=pybullet",),
    ],
)
def test_a_blow_up_in_a_batch_leaves_the_next_trial_exact(
    compose_cfg: Callable[..., DictConfig],
    overrides: tuple[str, ...],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT into the working directory
    cfg = compose_cfg(*overrides)
    plain = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(plain, dict)
    fp = physics_fingerprint(cfg)
    blown, after = parallel.run_batch(plain, fp, [_push(1e7), _push(250.0)], None)
    assert blown.outcome == "error", blown
    fresh = Simulation(cfg)
    try:
        assert _same(after, fresh.run(_push(250.0)))  # exactly the fresh-process result
    finally:
        fresh.close()
        parallel._sims().pop(fp).close()


def test_workers_of_a_running_scheduler_must_have_one_thread() -> None:
    from distributed import LocalCluster

    with pytest.raises(ValueError, match="--nthreads 1"):
        check_single_threaded({"tcp://10.0.0.2:4000": 1, "tcp://10.0.0.3:4000": 4}, "tcp://s:8786")
    with LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        engine = DaskEngine(
            n_jobs=-1,
            batch_size=1,
            address=cluster.scheduler_address,
            n_workers=1,
            wait_for_workers=30.0,
        )
        with pytest.raises(ValueError, match="2 threads"), engine:
            pass


def test_workers_with_other_code_are_refused() -> None:
    mine = installed_versions()
    check_same_code({"tcp://a:1": mine}, "tcp://s:8786")
    with pytest.raises(ValueError, match=r"tcp://b:1: mujoco 0\.1 \(here "):
        check_same_code({"tcp://a:1": mine, "tcp://b:1": {**mine, "mujoco": "0.1"}}, "tcp://s:8786")


def test_the_local_cluster_runs_one_thread_per_worker() -> None:
    engine = DaskEngine(n_jobs=-1, batch_size=1, address=None, n_workers=2, wait_for_workers=60.0)
    with engine:
        assert engine.active()
        assert sorted(engine.client.nthreads().values()) == [1, 1]
    assert not engine.active()  # shut down with the run


def test_no_scheduler_at_the_address_fails_with_the_address() -> None:
    engine = DaskEngine(
        n_jobs=-1, batch_size=1, address="tcp://127.0.0.1:9", n_workers=1, wait_for_workers=2.0
    )
    with pytest.raises(ConnectionError, match=r"parallel.address=tcp://127.0.0.1:9"), engine:
        pass


@pytest.mark.slow
def test_dask_gives_the_same_tables_as_local(tmp_path: Path) -> None:
    tables = []
    for name, extra in (("local", ()), ("dask", ("parallel=dask", "parallel.n_workers=2"))):
        d = run_dir(
            pushrec(*SMOKE, "cache.enabled=false", *extra, f"hydra.run.dir={tmp_path}/{name}")
        )
        tables.append(((d / "train.csv").read_bytes(), (d / "test.csv").read_bytes()))
    assert tables[0] == tables[1]


def _rows(db: Path) -> int:
    if not db.exists():
        return 0
    with sqlite3.connect(db) as con:
        return int(con.execute("SELECT COUNT(*) FROM trials").fetchone()[0])


def _workers(pid: int) -> list[psutil.Process]:
    """The worker processes of a run (loky's or Dask's), not helpers such as resource trackers."""
    out = []
    for p in psutil.Process(pid).children(recursive=True):
        cmd = " ".join(p.cmdline())
        if "resource_tracker" not in cmd and ("loky" in cmd or "spawn_main" in cmd):
            out.append(p)
    return out


def _kill_a_worker_mid_sweep(args: list[str], db: Path) -> tuple[subprocess.Popen[str], int]:
    """Start a run, SIGKILL one worker once 20 training trials are stored; the rows then."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pushrec.cli", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline, rows = time.time() + 180, 0
    try:
        while time.time() < deadline and proc.poll() is None and rows < 20:
            rows = _rows(db)
            time.sleep(0.1)  # polling the store while the sweep runs (bounded by the deadline)
        workers = _workers(proc.pid)
        assert workers and proc.poll() is None, f"no worker to kill ({rows} rows stored)"
        os.kill(workers[0].pid, signal.SIGKILL)
    except BaseException:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    return proc, rows


@pytest.mark.slow
def test_a_killed_worker_stops_the_sweep_and_a_rerun_resumes(tmp_path: Path) -> None:
    db = tmp_path / "cache" / "trials.sqlite"
    common = [*SMOKE, f"cache.dir={tmp_path}/cache", "parallel.n_jobs=2", "parallel.batch_size=2"]
    proc, at_kill = _kill_a_worker_mid_sweep([*common, f"hydra.run.dir={tmp_path}/a"], db)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0
    assert "a worker process died" in err and "run the same command again to resume" in err, err
    assert "were lost: " in err and " N at " in err  # the lost trials, by push and offset
    stored = _rows(db)
    assert 20 <= at_kill <= stored < TRAIN_TRIALS  # killed in the training grid, kept its rows
    again = summary_of(pushrec(*common, f"hydra.run.dir={tmp_path}/b"))
    assert again["train.reused"] == stored
    assert again["train.simulated"] == TRAIN_TRIALS - stored


@pytest.mark.slow
def test_a_killed_dask_worker_is_survived_or_reported(tmp_path: Path) -> None:
    db = tmp_path / "cache" / "trials.sqlite"
    common = [
        *SMOKE,
        f"cache.dir={tmp_path}/cache",
        "parallel=dask",
        "parallel.n_workers=2",
        "parallel.batch_size=2",
    ]
    proc, _ = _kill_a_worker_mid_sweep([*common, f"hydra.run.dir={tmp_path}/a"], db)
    out, err = proc.communicate(timeout=300)
    stored_train = TRAIN_TRIALS
    if proc.returncode == 0:  # Dask re-ran the lost tasks on a restarted worker
        first = summary_of(subprocess.CompletedProcess([], 0, out, err))
        assert first["train.simulated"] + first["train.reused"] == TRAIN_TRIALS
    else:
        assert "a worker process died" in err, err
        stored_train = _rows(db)
    again = summary_of(pushrec(*common, f"hydra.run.dir={tmp_path}/b"))
    assert again["train.reused"] == stored_train
    assert again["train.simulated"] == TRAIN_TRIALS - stored_train


@pytest.mark.slow
def test_submitit_multirun_over_two_learners_shares_one_store(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    db = tmp_path / "cache" / "trials.sqlite"
    common = (
        "-m",
        "experiment=offline_smoke",
        "learner=cubic,knn",
        "hydra/launcher=submitit_local",
        "tracking.experiment=submitit-smoke",
        f"tracking.uri={uri}",
        f"tracking.artifact_root={artifacts}",
        f"cache.dir={tmp_path}/cache",
    )
    summaries = []
    for sweep in ("first", "second"):
        pushrec(*common, f"hydra.sweep.dir={tmp_path}/{sweep}")
        dirs = sorted(p.parent for p in (tmp_path / sweep).glob("*/summary.json"))
        assert [d.name for d in dirs] == ["0", "1"]  # two run directories
        summaries.append([summary_of_dir(d) for d in dirs])
    # 100 training trials, 4 LIPM test trials (the other 4 test pushes are training pushes,
    # their LIPM trials training trials) and 8 learned test trials per learner.
    with sqlite3.connect(db) as con:
        keys = con.execute("SELECT COUNT(*), COUNT(DISTINCT key) FROM trials").fetchone()
    assert keys == (TRAIN_TRIALS + 4 + 2 * 8,) * 2  # no lost and no duplicated row
    assert sorted(s["learner"] for s in summaries[0]) == ["cubic", "knn"]
    for s in summaries[1]:  # the store was full: no training trial simulated again
        assert s["train.simulated"] == 0 and s["train.reused"] == TRAIN_TRIALS
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("submitit-smoke")
    assert exp is not None
    runs = client.search_runs([exp.experiment_id])
    assert len(runs) == 4 and {r.info.status for r in runs} == {"FINISHED"}  # two per multirun
    assert sorted(r.data.params["learner.name"] for r in runs) == ["cubic", "cubic", "knn", "knn"]


def summary_of_dir(d: Path) -> dict:
    import json

    return json.loads((d / "summary.json").read_text())


def test_the_slurm_launcher_config_composes() -> None:
    from hydra import compose, initialize_config_dir

    from tests.conftest import CONF

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=["hydra/launcher=slurm", "hydra.launcher.partition=cpu"],
            return_hydra_config=True,
        )
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert (launcher.partition, launcher.timeout_min, launcher.cpus_per_task) == ("cpu", 120, 16)
