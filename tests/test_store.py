"""The results store: its key, errors never re-served, concurrent writers."""

from __future__ import annotations

import importlib.metadata
import multiprocessing as mp
import sqlite3
from collections.abc import Callable
from pathlib import Path

import pytest
from omegaconf import DictConfig

from pushrec import store as st
from pushrec.parallel import map_trials
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.store import TrialStore, physics_fingerprint, trial_key
from tests.conftest import pushrec, summary_of

pytestmark = pytest.mark.slow  # concurrent writer processes

SPEC = TrialSpec(
    push=PushSpec(force=250.0, angle_deg=90.0, duration=0.05, point=(0.0, 0.0, 0.0)),
    offset=(0.0, 0.0),
)


def test_the_key_holds_the_versions_of_the_libraries_that_shape_a_trial(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    assert set(st.TRIAL_LIBRARIES) == {"mujoco", "pybullet", "numpy"}
    for name in st.TRIAL_LIBRARIES:
        assert st.LIBRARY_VERSIONS[name] == importlib.metadata.version(name)
    cfg = compose_cfg()
    installed = physics_fingerprint(cfg)
    assert physics_fingerprint(cfg, dict(st.LIBRARY_VERSIONS)) == installed
    for name in st.TRIAL_LIBRARIES:
        other = {**st.LIBRARY_VERSIONS, name: st.LIBRARY_VERSIONS[name] + ".post1"}
        assert physics_fingerprint(cfg, other) != installed, name


def test_what_only_follow_up_steps_read_keys_multi_step_trials_only(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    default = compose_cfg()
    one = physics_fingerprint(default)
    other_follow_up = "learner" if default.step.follow_up == "lipm" else "lipm"
    margin = float(default.controller.stopping.next_step.margin) + 0.01
    changes = (
        f"step.follow_up={other_follow_up}",
        f"controller.stopping.next_step.margin={margin}",
        "controller.swing.follow_up_duration=0.3",
    )
    for change in changes:
        assert physics_fingerprint(compose_cfg(change)) == one, change
        three = physics_fingerprint(compose_cfg("trial.max_steps=3"))
        assert physics_fingerprint(compose_cfg("trial.max_steps=3", change)) != three, change
    assert three != one
    # Everything else a one-step trial reads stays in its key.
    assert physics_fingerprint(compose_cfg("controller.stopping.cop_gain=2.5")) != one
    assert physics_fingerprint(compose_cfg("step.freeze=0.05")) != one


def test_error_outcomes_are_kept_but_never_served(tmp_path: Path) -> None:
    store = TrialStore(tmp_path / "trials.sqlite")
    store.put_many([("a", TrialResult(outcome="stopped")), ("b", TrialResult(outcome="error"))])
    assert set(store.get_many(["a", "b", "c"])) == {"a"}
    assert store.errors(["a", "b", "c"]) == {"b"}
    assert len(store) == 2
    store.put_many([("b", TrialResult(outcome="fell"))])  # the re-run replaces the error
    assert set(store.get_many(["a", "b"])) == {"a", "b"} and store.errors(["b"]) == set()
    store.close()


def test_a_stored_error_is_simulated_again_and_counted_retried(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path
) -> None:
    cfg = compose_cfg()
    store = TrialStore(tmp_path / "trials.sqlite")
    key = trial_key(SPEC, physics_fingerprint(cfg))
    store.put_many([(key, TrialResult(outcome="error", message="a transient fault"))])
    sweep = map_trials(cfg, [SPEC], n_jobs=1, batch_size=1, store=store)
    assert (sweep.simulated, sweep.reused, sweep.retried) == (1, 0, 1)
    assert sweep.results[0].outcome != "error"
    again = map_trials(cfg, [SPEC], n_jobs=1, batch_size=1, store=store)
    assert (again.simulated, again.reused, again.retried) == (0, 1, 0)  # the new result is served
    assert again.results[0].outcome == sweep.results[0].outcome
    store.close()


def _write(path: str, worker: int, batches: int, per_batch: int) -> None:
    store = TrialStore(Path(path))
    for b in range(batches):
        # Half of the keys are shared by all writers (the same trial, simulated by two jobs).
        items = [(f"w{worker}-{b}-{i}", TrialResult(outcome="stopped")) for i in range(per_batch)]
        items += [(f"shared-{b}-{i}", TrialResult(outcome="fell")) for i in range(per_batch)]
        store.put_many(items)
        store.get_many([k for k, _ in items])
    store.close()


def test_concurrent_writers_lose_no_row(tmp_path: Path) -> None:
    path, writers, batches, per_batch = str(tmp_path / "trials.sqlite"), 4, 150, 4
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=_write, args=(path, w, batches, per_batch)) for w in range(writers)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(timeout=120)
    assert [p.exitcode for p in procs] == [0] * writers  # no "database is locked" crash
    with sqlite3.connect(path) as con:
        n = con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    assert n == (writers + 1) * batches * per_batch


@pytest.mark.slow
def test_two_joblib_multirun_jobs_write_one_store(tmp_path: Path) -> None:
    pushrec(
        "-m",
        "experiment=offline_smoke",
        "learner=cubic,knn",
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
        "tracking=none",
        f"cache.dir={tmp_path}/cache",
        f"hydra.sweep.dir={tmp_path}/multi",
    )
    summaries = [summary_of_dir(tmp_path / "multi" / j) for j in ("0", "1")]
    assert sorted(s["learner"] for s in summaries) == ["cubic", "knn"]
    for s in summaries:
        assert s["train.simulated"] + s["train.reused"] == s["train.trials"] == 100
    with sqlite3.connect(tmp_path / "cache" / "trials.sqlite") as con:
        n, distinct = con.execute("SELECT COUNT(*), COUNT(DISTINCT key) FROM trials").fetchone()
    # 100 training, 4 LIPM test trials that are not training trials, 8 learned per learner.
    assert n == distinct == 100 + 4 + 2 * 8
    again = summary_of(
        pushrec(
            "experiment=offline_smoke",
            "learner=knn",
            "tracking=none",
            f"cache.dir={tmp_path}/cache",
            f"hydra.run.dir={tmp_path}/again",
        )
    )
    assert again["train.simulated"] == again["test.simulated"] == 0


def summary_of_dir(d: Path) -> dict:
    import json

    return json.loads((d / "summary.json").read_text())


def test_the_code_version_covers_every_module_a_trial_runs() -> None:
    """The store key's code version hashes each module the trial loop imports, however
    indirectly (the backends and controllers, built by name, are roots too), but the exempt."""
    import ast

    pkg = st.PACKAGE

    def module_path(name: str) -> Path | None:
        p = pkg.joinpath(*name.split(".")[1:])
        for c in (p.with_suffix(".py"), p / "__init__.py"):
            if c.exists():
                return c
        return None

    def imports(path: Path) -> set[str]:
        out = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if (
                isinstance(node, ast.ImportFrom)
                and node.module
                and node.module.startswith("pushrec")
            ):
                out |= {node.module, *(f"{node.module}.{a.name}" for a in node.names)}
            elif isinstance(node, ast.Import):
                out |= {a.name for a in node.names if a.name.startswith("pushrec")}
        return out

    roots = [
        pkg / "trial.py",
        *(pkg / "backends").glob("*.py"),
        *(pkg / "controllers").glob("*.py"),
    ]
    seen: set[Path] = set()
    todo = list(roots)
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo += [p for m in imports(path) if (p := module_path(m)) is not None]

    def covered(path: Path, names: tuple[str, ...]) -> bool:
        rel = path.relative_to(pkg)
        return any(rel.as_posix() == n or rel.parts[0] == n for n in names)

    missing = sorted(
        str(p.relative_to(pkg))
        for p in seen
        if not covered(p, st.PHYSICS_SOURCES) and not covered(p, st.PHYSICS_SOURCES_EXEMPT)
    )
    assert missing == [], f"add to store.PHYSICS_SOURCES: {missing}"
