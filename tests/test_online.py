"""The on-line experiment on its smoke stream, through the ``pushrec`` command."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from tests.conftest import pushrec, run_dir

pytestmark = pytest.mark.slow

KEYS = (
    "pre.success_rate",
    "pre.trials",
    "post.success_rate",
    "post.trials",
    "learning.trials",
    "learning.falls",
    "learner",
)


def test_online_stream_is_tracked_and_its_memory_reproduces_the_post_phase(
    tmp_path, mlflow_uri
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    first = run_dir(
        pushrec(
            "experiment=online_smoke",
            f"cache.dir={tmp_path}/cache",
            f"tracking.uri={uri}",
            f"tracking.artifact_root={artifacts}",
            f"hydra.run.dir={tmp_path}/a",
        )
    )
    s = json.loads((first / "summary.json").read_text())
    for key in KEYS:
        assert key in s, key
    assert s["pre.trials"] == s["post.trials"] == 20 and s["learning.trials"] == 40
    assert s["pre.errors"] == s["learning.errors"] == s["post.errors"] == 0
    # One-step trials: every failure with a stopping stance updates the memory.
    assert 0 < s["learning.updates"] <= s["learning.falls"]
    trials = pd.read_csv(first / "trials.csv")
    pre, post = trials[trials.phase == "pre"], trials[trials.phase == "post"]
    assert s["pre.success_rate"] == (pre.outcome == "stopped").mean()
    # The pre phase asks the untouched memory: every offset is exactly zero (pure LIPM) ...
    assert (pre.offset_x == 0.0).all() and (pre.offset_y == 0.0).all()
    # ... and learning moved it: the post phase, on the same pushes, asks for other offsets.
    assert ((post.offset_x != 0.0) | (post.offset_y != 0.0)).any()
    assert list(pre.force) == list(post.force) and list(pre.angle_deg) == list(post.angle_deg)
    assert not set(trials[trials.phase == "learn"].force) & set(pre.force)  # its own pushes
    assert trials.angle_deg.between(-45, 225).all() and trials.force.between(200, 450).all()
    # Per direction sector: the frozen phases' pushes, each in one sector, and what learning
    # gained and lost there adds up to the change in stopped pushes.
    arcs = ("right", "forward", "left", "backward")
    assert sum(s[f"online.sector.{a}.post.n"] for a in arcs) == s["post.trials"]
    for phase, rows in (("pre", pre), ("post", post)):
        stopped = sum(s[f"online.sector.{a}.{phase}.stopped"] for a in arcs)
        assert stopped == (rows.outcome == "stopped").sum()
        lost = sum(s[f"online.sector.{a}.{phase}.support_lost"] for a in arcs)
        assert lost == (rows.support_air_time >= 0.03 - 1e-9).sum()
    for a in arcs:
        change = s[f"online.sector.{a}.post.stopped"] - s[f"online.sector.{a}.pre.stopped"]
        assert s[f"online.sector.{a}.post.gained"] - s[f"online.sector.{a}.post.lost"] == change
    assert s["online.sector.right.post.n"] == 0  # the paper's stream leaves the right sector out
    assert (first / "fig_online_outcomes.png").stat().st_size > 0

    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("pushrec-online_smoke")
    run = client.search_runs([exp.experiment_id])[0]
    names = {a.path for a in client.list_artifacts(run.info.run_id)}
    names |= {a.path for a in client.list_artifacts(run.info.run_id, "figures")}
    assert {
        "figures/fig5_learning_curve.png",
        "figures/fig6_memory.png",
        "figures/fig_online_outcomes.png",
        "learner.npz",
    } <= names
    assert run.data.metrics["post.trials"] == 20

    again = run_dir(
        pushrec(
            "experiment=online_smoke",
            f"learner.load={first}/learner.npz",
            "online.phases.learn=0",
            "cache.enabled=false",
            "tracking=none",
            f"hydra.run.dir={tmp_path}/b",
        )
    )
    r = json.loads((again / "summary.json").read_text())
    assert r["post.success_rate"] == s["post.success_rate"]
    assert r["post.simulated"] == r["post.trials"] == 20
    assert r["learning.trials"] == 0


def test_online_learning_helps_on_five_smoke_streams(tmp_path) -> None:
    """kNN on the smoke stream, push seeds 0–4: post > pre on identical pushes on at least
    three, and in total.

    kNN, because the smoke stream's 40 learning trials are too few for the RBF memory, whose
    3 cm bumps rarely meet the pre/post pushes (its post equals its pre on two of three).
    Five streams, because on 20 pushes one stream can go either way: with the controller that
    tracks the step (this stop's), seed 0 goes from 0.8 to 0.7 while the others gain.
    """
    rates = []
    pushrec(  # one multirun: one process for the five streams
        "-m",
        "experiment=online_smoke",
        "learner=knn",
        "push.seed=0,1,2,3,4",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.sweep.dir={tmp_path}/k",
    )
    for seed in range(5):
        d = tmp_path / "k" / str(seed)  # the basic launcher numbers the jobs in sweep order
        assert f"push.seed={seed}" in (d / ".hydra" / "overrides.yaml").read_text()
        s = json.loads((d / "summary.json").read_text())
        assert s["learner"] == "knn" and s["learning.trials"] == 40 and s["post.trials"] == 20
        assert s["learning.errors"] == s["post.errors"] == 0
        rates.append((s["pre.success_rate"], s["post.success_rate"]))
    assert sum(post > pre for pre, post in rates) >= 3, rates
    assert sum(post for _, post in rates) > sum(pre for pre, _ in rates), rates


@pytest.mark.parametrize("post", [0, 10])
def test_a_post_phase_shorter_than_the_pre_phase_is_reported_over_its_own_pushes(
    tmp_path, post: int
) -> None:
    """``post`` repeats the first ``online.phases.post`` pushes of ``pre``: any length, even 0."""
    out = run_dir(
        pushrec(
            "experiment=online_smoke",
            f"online.phases.post={post}",
            "online.phases.learn=10",
            "cache.enabled=false",
            "tracking=none",
            f"hydra.run.dir={tmp_path}",
        )
    )
    s = json.loads((out / "summary.json").read_text())
    assert s["pre.trials"] == 20 and s["post.trials"] == post
    names = ("forward", "left", "backward", "right")
    assert sum(s[f"online.sector.{n}.pre.n"] for n in names) == 20
    assert sum(s[f"online.sector.{n}.post.n"] for n in names) == post
    changed = sum(s[f"online.sector.{n}.post.{k}"] for n in names for k in ("gained", "lost"))
    assert 0 <= changed <= post
