"""The off-line experiment on its smoke config, through the ``pushrec`` command."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from tests.conftest import pushrec, run_dir, summary_of

pytestmark = pytest.mark.slow

SUMMARY_KEYS = (
    "train.trials",
    "train.pushes",
    "train.pushes_with_capture_point",
    "test.lipm.stopped",
    "test.lipm.mse_stopping_error",
    "test.learned.stopped",
    "test.learned.mse_stopping_error",
    "test.heldout.lipm.stopped",
    "test.heldout.learned.stopped",
    "test.mcnemar_p",
    "test.step_error_mean",
    "test.trials",
    "learner",
)
FIGURES = (
    "fig2_capture_grid.png",
    "fig3_offset_fit.png",
    "fig4_stopping_error.png",
    "fig_step_error.png",
)


def test_second_learner_reuses_the_training_sweep(tmp_path: Path) -> None:
    common = (
        "experiment=offline_smoke",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.run.dir={tmp_path}/a",
    )
    first = summary_of(pushrec(*common))
    for key in SUMMARY_KEYS:
        assert key in first, key
    assert first["train.trials"] == 100
    # The grid centre is each push's LIPM trial, run first: all else is simulated afresh.
    assert first["train.simulated"] == 100 - first["train.pushes"]
    assert first["train.simulated"] + first["train.reused"] == 100
    assert first["test.trials"] == 8
    common_b = (*common[:-1], f"hydra.run.dir={tmp_path}/b")
    second = summary_of(pushrec(*common_b, "learner=knn"))
    assert second["train.simulated"] == 0
    assert second["train.reused"] == second["train.trials"]
    assert second["test.reused"] >= 8  # the LIPM test trials are shared too
    # The fitted learner loads back into any experiment (the paper's Fig. 1, after learning).
    trial = pushrec(
        "experiment=trial",
        "learner=cubic",
        f"learner.load={tmp_path}/a/learner.json",
        "push.force=350",
        "tracking=none",
        f"hydra.run.dir={tmp_path}/c",
    )
    s = json.loads((run_dir(trial) / "summary.json").read_text())
    assert s["offset"] is not None and any(abs(x) > 1e-6 for x in s["offset"])
    # On a capture grid of the same push the learner's mark is that trial: its offset, its end.
    grid = pushrec(
        "experiment=grid",
        "learner=cubic",
        f"learner.load={tmp_path}/a/learner.json",
        "push.force=350",
        "grid.n=3",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.run.dir={tmp_path}/d",
    )
    learned = json.loads((run_dir(grid) / "summary.json").read_text())["learned"]
    assert learned["name"] == "cubic" and learned["outcome"] == s["outcome"]
    assert learned["offset"] == pytest.approx(s["offset"], abs=1e-12)
    assert learned["stopping_error"] == pytest.approx(abs(s["stopping_error"]), abs=1e-12)


def test_an_interrupted_sweep_loses_no_finished_trial(tmp_path: Path) -> None:
    db = tmp_path / "cache" / "trials.sqlite"
    overrides = [
        "experiment=offline_smoke",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        "parallel.n_jobs=1",
        "parallel.batch_size=5",
    ]
    args = [sys.executable, "-m", "pushrec.cli", *overrides, f"hydra.run.dir={tmp_path}/a"]
    proc = subprocess.Popen(
        args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    rows, deadline = 0, time.time() + 120
    try:
        while time.time() < deadline and proc.poll() is None:
            if db.exists():
                with sqlite3.connect(db) as con:
                    rows = con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
                if rows >= 30:
                    break
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert 30 <= rows < 108, f"the sweep was not interrupted mid-way ({rows} rows)"
    with sqlite3.connect(db) as con:
        kept = con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    assert kept >= rows
    again = summary_of(pushrec(*overrides, f"hydra.run.dir={tmp_path}/b"))
    assert again["train.reused"] >= rows - 8  # every finished grid trial came back
    assert again["train.reused"] + again["train.simulated"] == again["train.trials"]


def test_results_do_not_depend_on_the_number_of_jobs(tmp_path: Path) -> None:
    tables = []
    for jobs in (1, 2):
        proc = pushrec(
            "experiment=offline_smoke",
            "cache.enabled=false",
            "tracking=none",
            f"parallel.n_jobs={jobs}",
            f"hydra.run.dir={tmp_path}/j{jobs}",
        )
        d = run_dir(proc)
        tables.append(((d / "train.csv").read_bytes(), (d / "test.csv").read_bytes()))
    assert tables[0] == tables[1]
    outcomes = set(pd.read_csv(tmp_path / "j1" / "train.csv")["outcome"])
    assert "stopped" in outcomes and "fell" in outcomes


def test_multirun_over_learners_tracks_one_run_each(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    pushrec(
        "-m",
        "experiment=offline_smoke",
        "learner=cubic,gp,knn",
        f"tracking.uri={uri}",
        f"tracking.artifact_root={artifacts}",
        f"cache.dir={tmp_path}/cache",
        f"hydra.sweep.dir={tmp_path}/multi",
    )
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("pushrec-offline_smoke")
    assert exp is not None
    runs = client.search_runs([exp.experiment_id])
    assert sorted(r.data.params["learner.name"] for r in runs) == ["cubic", "gp", "knn"]
    for r in runs:
        assert r.info.status == "FINISHED"
        for key in ("test.learned.stopped", "test.lipm.stopped", "test.mcnemar_p", "train.trials"):
            assert key in r.data.metrics, key
        names = {a.path for a in client.list_artifacts(r.info.run_id)}
        figures = {a.path for a in client.list_artifacts(r.info.run_id, "figures")}
        assert {f"figures/{f}" for f in FIGURES} <= figures
        saved = {"cubic": "learner.json", "gp": "learner.skops", "knn": "learner.skops"}
        learner_file = saved[r.data.params["learner.name"]]
        assert {"summary.json", learner_file, "train.csv", "test.csv"} <= names


def test_a_failed_experiment_ends_failed_in_mlflow(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    proc = pushrec(
        "experiment=trial",
        f"learner.load={tmp_path}/missing.pkl",
        "learner=cubic",
        f"tracking.uri={uri}",
        f"tracking.artifact_root={artifacts}",
        f"hydra.run.dir={tmp_path}/x",
        check=False,
    )
    assert proc.returncode != 0
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("pushrec-trial")
    assert exp is not None
    failed = [r for r in client.search_runs([exp.experiment_id]) if r.info.status == "FAILED"]
    assert failed and "missing.pkl" in failed[0].data.tags["error"]


@pytest.mark.parametrize(
    ("override", "named", "allowed"),
    [
        ("learner=cubik", "learner/cubik", "cubic"),  # a group option: the options are listed
        ("push.train.forcez=3", "push.train.forcez", "Did you mean 'push.train.forces'"),
        ("push.forse=3", "push.forse", "Allowed keys in 'push'"),
    ],
)
def test_bad_keys_fail_before_any_trial(
    tmp_path: Path, override: str, named: str, allowed: str
) -> None:
    proc = pushrec("experiment=offline_smoke", override, f"cache.dir={tmp_path}/cache", check=False)
    assert proc.returncode == 2
    assert named in proc.stderr
    assert allowed in proc.stderr
    assert not (tmp_path / "cache").exists()  # nothing ran


def test_learned_on_mujoco_tested_on_pybullet(tmp_path: Path) -> None:
    s = summary_of(
        pushrec(
            "experiment=offline_smoke",
            "test_backend=pybullet",
            f"cache.dir={tmp_path}/cache",
            "tracking=none",
            f"hydra.run.dir={tmp_path}/x",
        )
    )
    assert s["test.backend"] == "PybulletBackend"
    assert s["test.backend_config"]["erp"] == 0.05  # the resolved test backend is recorded
    assert s["test.simulated"] == 2 * s["test.trials"]  # nothing from MuJoCo was re-used
    assert s["test.lipm.errors"] == s["test.learned.errors"] == 0
