"""MLflow tracking and run reports: names, tags, histories, report.html, gain studies, the UI.

The fast tests check the pieces on composed configs and a throw-away store; the slow ones run
the smoke experiments through the ``pushrec`` command, as a user does, and read the results
back through ``MlflowClient``, from ``report.html`` and from the MLflow UI in headless Chromium.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pandas as pd
import pytest
import yaml
from omegaconf import DictConfig, OmegaConf

from pushrec.report import PAPER, write_report
from pushrec.tracking import (
    EXPERIMENT_KIND,
    EXPERIMENT_KIND_TAG,
    History,
    Tracker,
    config_fingerprint,
    git_state,
    run_name,
    run_tags,
)
from tests.conftest import pushrec, run_dir

pytestmark = pytest.mark.slow  # composes configs and opens MLflow stores

FIGURES = (
    "fig2_capture_grid.png",
    "fig3_offset_fit.png",
    "fig4_stopping_error.png",
    "fig_step_error.png",
)
INSTALL_CHROMIUM = "sudo apt-get install -y chromium  (or: bash scripts/install-system-deps.sh)"
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _resolved(cfg: DictConfig) -> dict:
    out = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(out, dict)
    return out


# --- names, tags, fingerprints ------------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "name"),
    [
        (["experiment=offline", "learner=gp"], "offline/gp"),
        (["experiment=offline", "learner=knn", "backend=pybullet"], "offline/knn@pybullet"),
        (["experiment=offline", "learner=gp", "test_backend=pybullet"], "offline/gp test@pybullet"),
        (["experiment=online", "push.seed=1"], "online/rbf seed=1"),
        (
            ["experiment=offline", "evaluate.oracle=true", "push.test.random.enabled=true"],
            "offline/cubic oracle=True random=True",
        ),
        # Overrides that change no result stay out; paths by their file name; long decimals short.
        (
            [
                "experiment=offline_smoke",
                "tracking.uri=sqlite:///x.db",
                "cache.dir=/tmp/c",
                "parallel.n_jobs=1",
                "learner.load=outputs/runs/a/learner.pkl",
                "controller.stopping.cop_gain=2.6464405117819743",
            ],
            "offline_smoke/cubic load=learner.pkl cop_gain=2.646",
        ),
    ],
)
def test_run_names_say_what_differs(
    compose_cfg: Callable[..., DictConfig], overrides: list[str], name: str
) -> None:
    assert run_name(compose_cfg(*overrides), overrides) == name


def test_two_learners_get_two_names_and_fingerprints(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    gp, knn = (compose_cfg("experiment=offline_smoke", f"learner={x}") for x in ("gp", "knn"))
    assert run_name(gp, ["learner=gp"]) != run_name(knn, ["learner=knn"])
    assert config_fingerprint(_resolved(gp)) != config_fingerprint(_resolved(knn))
    # The store, the cache and the number of jobs change no result, so not the fingerprint.
    moved = compose_cfg(
        "experiment=offline_smoke", "learner=gp", "cache.dir=elsewhere", "parallel.n_jobs=1"
    )
    assert config_fingerprint(_resolved(moved)) == config_fingerprint(_resolved(gp))
    assert re.fullmatch(r"[0-9a-f]{12}", config_fingerprint(_resolved(gp)))


def test_tags_name_the_run_and_its_code(compose_cfg: Callable[..., DictConfig]) -> None:
    overrides = [
        "experiment=online",
        "learner=knn",
        "push.seed=2",
        "test_backend=pybullet",
    ]
    cfg = compose_cfg(*overrides)
    tags = run_tags(
        cfg,
        _resolved(cfg),
        overrides=overrides,
        sweep=["learner=rbf,knn"],
        command="pushrec " + " ".join(overrides),
        launched_by="pushrec -m learner=rbf,knn",
        choices={"backend": "mujoco", "test_backend": "pybullet"},
    )
    assert tags["experiment"] == "online" and tags["learner"] == "knn"
    assert tags["backend"] == "mujoco" and tags["test_backend"] == "pybullet"
    assert tags["push.seed"] == "2"
    assert tags["sweep"] == "learner=rbf,knn" and tags["multirun"] == "pushrec -m learner=rbf,knn"
    assert tags["overrides"] == " ".join(overrides)
    assert tags["config_hash"] == config_fingerprint(_resolved(cfg))
    assert tags["mlflow.source.name"] == "pushrec"
    git = git_state()
    if git is None:  # an installed package: the version stands for the code
        assert tags["git_dirty"].startswith("unknown") and tags["pushrec.version"]
    else:
        assert re.fullmatch(r"[0-9a-f]{40}", tags["mlflow.source.git.commit"])
        assert tags["git_dirty"] in ("true", "false")


def test_git_state_is_none_outside_a_checkout(tmp_path: Path) -> None:
    lone = tmp_path / "module.py"
    lone.write_text("")
    assert git_state(lone) is None


# --- the tracker on a real (embedded) store ------------------------------------------------


@pytest.mark.slow  # a fresh MLflow store takes seconds to create
def test_tracker_sets_the_experiment_kind_and_logs_a_metric_history(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    client = MlflowClient(tracking_uri=uri)
    old = client.create_experiment(  # an experiment that exists already, untagged
        "made-before-kind-tags", artifact_location=(artifacts / "old").resolve().as_uri()
    )
    assert EXPERIMENT_KIND_TAG not in client.get_experiment(old).tags
    tracker = Tracker(
        uri=uri, artifact_root=str(artifacts), experiment="made-before-kind-tags", run_name="r"
    )
    assert client.get_experiment(old).tags[EXPERIMENT_KIND_TAG] == EXPERIMENT_KIND
    fresh = Tracker(uri=uri, artifact_root=str(artifacts), experiment="brand-new", run_name="s")
    assert client.get_experiment(fresh.experiment_id).tags[EXPERIMENT_KIND_TAG] == EXPERIMENT_KIND

    history = History()
    values = [float(i % 3 == 0) for i in range(2345)]  # more than one log_batch call holds
    history.add("online.success", values)
    tracker.log_history(history)
    points = client.get_metric_history(tracker.run_id, "online.success")
    assert sorted(p.step for p in points) == list(range(2345))
    assert [p.value for p in sorted(points, key=lambda p: p.step)] == values

    (tmp_path / "fig.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (tmp_path / "summary.json").write_text("{}")
    tracker.log_artifacts(tmp_path)
    assert {a.path for a in client.list_artifacts(tracker.run_id)} == {"figures", "summary.json"}
    assert [a.path for a in client.list_artifacts(tracker.run_id, "figures")] == ["figures/fig.png"]
    tracker.end("FINISHED")
    fresh.end("FINISHED")


@pytest.mark.slow  # a CLI process waiting on a closed port
def test_an_unreachable_server_fails_before_any_trial(tmp_path: Path) -> None:
    port = _free_port()  # nothing listens there
    env = {
        **os.environ,
        "MLFLOW_HTTP_REQUEST_MAX_RETRIES": "0",  # MLflow's own retry budget, cut for the test
        "MLFLOW_HTTP_REQUEST_TIMEOUT": "2",
    }
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pushrec.cli",
            "experiment=offline_smoke",
            f"tracking.uri=http://127.0.0.1:{port}",
            f"cache.dir={tmp_path}/cache",
            f"hydra.run.dir={tmp_path}/run",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 2
    ours = [line for line in proc.stderr.splitlines() if line.startswith("pushrec:")]
    assert len(ours) == 1, proc.stderr
    assert f"http://127.0.0.1:{port}" in ours[0] and "tracking=none" in ours[0]
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "cache").exists()  # no trial ran
    assert not (tmp_path / "run" / "summary.json").exists()


# --- report.html ---------------------------------------------------------------------------


def _png(path: Path, colour: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1], color=colour)
    fig.savefig(path)
    plt.close(fig)
    return path


def embedded_images(page: str) -> list[bytes]:
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([^"]+)"', page)]


def assert_self_contained(page: str, run: Path) -> None:
    """Every PNG of the run directory is in the page, and the page loads nothing from outside."""
    images = embedded_images(page)
    pngs = sorted(run.glob("*.png"))
    assert pngs, "the run made no figure"
    assert [p.read_bytes() for p in pngs] == images
    assert not re.search(r'(src|href)="(https?:|//|/)', page)  # nothing from a server
    assert "<script" not in page


def test_report_embeds_every_figure_next_to_the_papers_numbers(tmp_path: Path) -> None:
    _png(tmp_path / "fig2_capture_grid.png", "red")
    _png(tmp_path / "filmstrip.png", "blue")
    (tmp_path / "train.csv").write_text("a\n1\n")
    summary = {
        "experiment": "offline",
        "learner": "gp",
        "test.trials": 8,
        "test.lipm.stopped": 2,
        "test.learned.stopped": 5,
        "test.learned.mse_stopping_error": 0.05828,
        "test.mcnemar_p": 0.25,
    }
    path = write_report(
        tmp_path,
        title="offline_smoke/gp",
        command="pushrec experiment=offline_smoke learner=gp",
        launched_by="pushrec -m experiment=offline_smoke learner=gp,knn",
        summary=summary,
        config_yaml="learner:\n  name: gp\n",
    )
    page = path.read_text()
    assert_self_contained(page, tmp_path)
    assert "pushrec experiment=offline_smoke learner=gp" in page
    assert "learner=gp,knn" in page
    assert "<details>" in page and "name: gp" in page  # the config, collapsed
    assert ">2/8<" in page and ">5/8<" in page and ">0.05828<" in page and ">0.25<" in page
    paper = PAPER["offline"]
    assert f">{paper['test.learned.stopped'].value:g}/180<" in page
    assert f">{paper['test.learned.mse_stopping_error'].value:g}<" in page
    assert 'href="train.csv"' in page


# --- end to end through the command (slow) -------------------------------------------------


@pytest.fixture(scope="module")
def offline_multirun(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict]:
    """A smoke multirun of two learners, tracked into its own store."""
    d = tmp_path_factory.mktemp("multirun")
    uri = f"sqlite:///{d / 'mlflow.db'}"
    pushrec(
        "-m",
        "experiment=offline_smoke",
        "learner=gp,knn",
        f"tracking.uri={uri}",
        f"tracking.artifact_root={d / 'artifacts'}",
        f"cache.dir={d / 'cache'}",
        f"hydra.sweep.dir={d / 'multi'}",
    )
    yield {"uri": uri, "db": d / "mlflow.db", "runs": [d / "multi" / "0", d / "multi" / "1"]}


@pytest.mark.slow
def test_two_learners_of_a_multirun_are_two_named_tagged_runs(offline_multirun: dict) -> None:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking_uri=offline_multirun["uri"])
    exp = client.get_experiment_by_name("pushrec-offline_smoke")
    assert exp is not None and exp.tags[EXPERIMENT_KIND_TAG] == EXPERIMENT_KIND
    runs = client.search_runs([exp.experiment_id])
    assert sorted(r.info.run_name for r in runs) == ["offline_smoke/gp", "offline_smoke/knn"]
    hashes = set()
    for r in runs:
        tags = r.data.tags
        learner = r.info.run_name.split("/")[1]
        assert tags["learner"] == learner and tags["experiment"] == "offline_smoke"
        assert tags["backend"] == tags["test_backend"] == "mujoco"
        assert tags["sweep"] == "learner=gp,knn"
        assert f"learner={learner}" in tags["overrides"]
        assert "mlflow.source.git.commit" in tags or tags["git_dirty"].startswith("unknown")
        hashes.add(tags["config_hash"])
        figures = {a.path for a in client.list_artifacts(r.info.run_id, "figures")}
        assert {f"figures/{f}" for f in FIGURES} <= figures
        assert "report.html" in {a.path for a in client.list_artifacts(r.info.run_id)}
    assert len(hashes) == 2


@pytest.mark.slow
def test_offline_report_has_every_figure_and_the_summary(offline_multirun: dict) -> None:
    for run in offline_multirun["runs"]:
        page = (run / "report.html").read_text()
        assert_self_contained(page, run)
        assert {p.name for p in run.glob("*.png")} >= set(FIGURES)
        s = json.loads((run / "summary.json").read_text())
        assert f">{s['test.learned.stopped']}/{s['test.trials']}<" in page
        assert f">{s['test.lipm.stopped']}/{s['test.trials']}<" in page
        assert f">{s['test.learned.mse_stopping_error']:.4g}<" in page
        assert ">45/180<" in page and ">1/180<" in page  # the paper's numbers beside them
        assert f"pushrec experiment=offline_smoke learner={s['learner']}" in page


@pytest.mark.slow
def test_online_run_logs_its_learning_curve_and_report(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    d = run_dir(
        pushrec(
            "experiment=online_smoke",
            "push.seed=1",
            f"tracking.uri={uri}",
            f"tracking.artifact_root={artifacts}",
            f"cache.dir={tmp_path}/cache",
            f"hydra.run.dir={tmp_path}/run",
        )
    )
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("pushrec-online_smoke")
    (run,) = [
        r
        for r in client.search_runs([exp.experiment_id])
        if r.info.run_name == "online_smoke/rbf seed=1"
    ]
    trials = pd.read_csv(d / "trials.csv")
    stopped = (trials.outcome == "stopped").astype(float).tolist()
    points = sorted(
        client.get_metric_history(run.info.run_id, "online.success"), key=lambda p: p.step
    )
    assert [p.step for p in points] == list(range(len(trials))) == list(range(80))
    assert [p.value for p in points] == stopped
    running = client.get_metric_history(run.info.run_id, "online.success_running")
    assert len(running) == 80 and all(0.0 <= p.value <= 1.0 for p in running)
    assert run.data.tags["push.seed"] == "1"

    page = (d / "report.html").read_text()
    assert_self_contained(page, d)
    assert {"fig5_learning_curve.png", "fig6_memory.png"} <= {p.name for p in d.glob("*.png")}
    s = json.loads((d / "summary.json").read_text())
    assert f">{100 * s['post.success_rate']:.1f} %<" in page and ">≈ 90.0 %<" in page
    assert f">{s['learning.trials']}<" in page


@pytest.mark.slow
def test_a_gain_study_is_one_command_and_every_trial_an_mlflow_run(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    pushrec(
        "-m",
        "hydra/sweeper=gain_study",
        "experiment=offline_smoke",
        "objective=test.learned.stopped",
        "hydra.sweeper.n_trials=2",
        "hydra.sweeper.study_name=test-gains",
        "push.offsets.n=3",  # 36 training trials a study trial: it only has to run
        f"tracking.uri={uri}",
        f"tracking.artifact_root={artifacts}",
        f"cache.dir={tmp_path}/cache",
        f"hydra.sweep.dir={tmp_path}/study",
    )
    best = yaml.safe_load((tmp_path / "study" / "optimization_results.yaml").read_text())
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("pushrec-offline_smoke")
    runs = [
        r
        for r in client.search_runs([exp.experiment_id])
        if r.data.tags.get("objective") == "test.learned.stopped"
        and str(tmp_path) in r.data.params["cache.dir"]
    ]
    assert len(runs) == 2
    gains = {float(r.data.params["controller.stopping.cop_gain"]) for r in runs}
    assert len(gains) == 2 and all(1.0 <= g <= 4.0 for g in gains)
    assert best["best_value"] == max(r.data.metrics["test.learned.stopped"] for r in runs)
    assert best["best_params"]["controller.stopping.cop_gain"] in gains


def _start_server(db: Path, port: int, log: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mlflow",
            "server",
            "--backend-store-uri",
            f"sqlite:///{db}",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--workers",
            "1",
        ],
        stdout=log.open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _wait_healthy(url: str, proc: subprocess.Popen, timeout: float) -> None:
    import urllib.request

    deadline = time.time() + timeout
    while time.time() < deadline:
        assert proc.poll() is None, "mlflow server exited"
        try:
            with urllib.request.urlopen(url + "/health", timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.5)  # polling until the server answers (bounded by the deadline)
    raise AssertionError(f"mlflow server at {url} did not answer in {timeout} s")


@pytest.mark.slow
def test_the_runs_table_in_a_browser_shows_both_run_names(
    offline_multirun: dict, tmp_path: Path
) -> None:
    from mlflow.tracking import MlflowClient

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    assert chromium, f"headless Chromium is needed for this test: {INSTALL_CHROMIUM}"
    exp = MlflowClient(tracking_uri=offline_multirun["uri"]).get_experiment_by_name(
        "pushrec-offline_smoke"
    )
    port = _free_port()
    url = f"http://127.0.0.1:{port}"
    server = _start_server(offline_multirun["db"], port, tmp_path / "server.log")
    try:
        _wait_healthy(url, server, timeout=120)  # a fresh server starts in 10-30 s on 2 cores
        from pushrec.tracking import runs_page

        page = runs_page(exp.experiment_id, url)
        dom = subprocess.run(
            [
                chromium,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={tmp_path / 'profile'}",
                "--virtual-time-budget=30000",  # ms of page time for the UI's API calls to land
                "--dump-dom",
                page,
            ],
            capture_output=True,
            text=True,
            timeout=180,
        ).stdout
    finally:
        _stop(server)
    assert server.poll() is not None
    assert "offline_smoke/gp" in dom and "offline_smoke/knn" in dom, dom[-2000:]
