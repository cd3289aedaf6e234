"""Failure paths: a blow-up does not leak into the next trial, a bug is not a data point, bad
input fails before any trial with the key, the value and what is allowed."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from pushrec.backends.base import Push
from pushrec.experiments.offline import test_config as offline_test_config
from pushrec.records import PushSpec, TrialSpec
from pushrec.trial import Simulation
from tests import reference
from tests.broken_learner import RaisingLearner
from tests.conftest import pushrec

ORDINARY = (250.0, 45.0)  # a push that stops, pinned in the reference (tests/reference.py)


def _fresh_process_result(backend: str) -> dict:
    """The ordinary trial as a fresh process ran it (``python -m tests.reference --write``)."""
    rows = json.loads(reference.reference_file().read_text())[f"trials.{backend}"]
    row = next(
        r for r in rows if (r["force"], r["angle_deg"]) == ORDINARY and not r["fixed_offset"]
    )
    return {k: v for k, v in row.items() if k not in ("force", "angle_deg", "fixed_offset")}


def test_mujoco_restore_brings_back_the_warning_counters(sim: Simulation) -> None:
    be = sim.backend
    snap = be.snapshot()
    q0 = be.state().q.copy()
    be.schedule_push(Push(np.array([1e7, 0.0, 0.0]), np.zeros(3), be.time, 0.05))
    be.step(np.zeros(12), 50)
    assert be.unstable() and be.warnings(), "a 1e7 N push must trip MuJoCo's warnings"
    be.restore(snap)
    assert be.warnings() == {} and not be.unstable()
    np.testing.assert_array_equal(be.state().q, q0)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("backend", "overrides", "force"),
    [
        # MuJoCo flags the blow-up itself (bad accelerations) once the speed guard is raised.
        ("mujoco", ("trial.max_com_speed=1e9",), 1e7),
        # PyBullet raises no warnings: its blow-ups are caught by the speed guard.
        ("pybullet", (), 1e5),
    ],
)
def test_a_blow_up_then_an_ordinary_trial_gives_the_fresh_process_result(
    compose_cfg: Callable, backend: str, overrides: tuple[str, ...], force: float
) -> None:
    s = Simulation(compose_cfg(f"backend={backend}", *overrides))
    try:
        bad = s.run(TrialSpec(push=PushSpec(force, 0.0, 0.05)))
        assert bad.outcome == "error", bad.outcome
        assert "NumericalFailure" in bad.message
        good = s.run(TrialSpec(push=PushSpec(*ORDINARY, 0.05), offset=(0.0, 0.0)))
    finally:
        s.close()
    want = _fresh_process_result(backend)
    assert reference.differences(want, json.loads(json.dumps(good.summary())), rel=0.0) == []


def test_a_bug_in_a_learner_is_raised_not_recorded(sim: Simulation) -> None:
    with pytest.raises(KeyError, match="coding error"):
        sim.run(TrialSpec(push=PushSpec(350.0, 0.0, 0.05)), learner=RaisingLearner())
    # A trial that needs no learner still runs on the same simulation afterwards.
    assert sim.run(TrialSpec(push=PushSpec(0.0, 0.0, 0.05))).outcome == "stopped"


@pytest.mark.slow
def test_a_bug_fails_the_run_loudly_and_its_mlflow_run_ends_failed(
    tmp_path: Path, mlflow_uri: tuple[str, Path]
) -> None:
    from mlflow.tracking import MlflowClient

    uri, artifacts = mlflow_uri
    proc = pushrec(
        "experiment=trial",
        "push.force=350",
        "learner._target_=tests.broken_learner.RaisingLearner",
        f"tracking.uri={uri}",
        f"tracking.artifact_root={artifacts}",
        "tracking.experiment=pushrec-faults",
        f"hydra.run.dir={tmp_path}/x",
        check=False,
    )
    assert proc.returncode != 0
    assert "KeyError" in proc.stderr and "coding error" in proc.stderr
    assert "Traceback" in proc.stderr  # with where it happened
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("pushrec-faults")
    runs = client.search_runs([exp.experiment_id])
    assert [r.info.status for r in runs] == ["FAILED"]
    assert "KeyError" in runs[0].data.tags["error"]


@pytest.mark.slow  # one CLI process each: seconds apiece
@pytest.mark.parametrize(
    ("overrides", "named", "allowed"),
    [
        (("push.force=-5",), "push.force=-5.0", "newtons >= 0"),
        (("push.force=nan",), "push.force=nan", "finite"),
        (("push.duration=0",), "push.duration=0.0", "seconds > 0"),
        (("push.angle_deg=north",), "push.angle_deg", "could not be converted to Float"),
        (("experiment=grid", "grid.n=0"), "grid.n=0", ">= 1"),
        (("experiment=offline_smoke", "push.test.directions=0"), "push.test.directions=0", ">= 1"),
        (("experiment=offline_smoke", "push.offsets.n=0"), "push.offsets.n=0", ">= 1"),
        (
            ("experiment=offline_smoke", "push.train.forces.min=600"),
            "push.train.forces: min=600.0 > max=350.0",
            "min <= max",
        ),
        (("experiment=offline_smoke", "parallel.n_jobs=0"), "parallel.n_jobs=0", "-1 for all"),
        (("experiment=offline_smoke", "test_backend.erpp=0.1"), "test_backend.erpp", "erp"),
        (("experiment=offline_smoke", "test_backend=bullet"), "test_backend/bullet", "pybullet"),
    ],
)
def test_bad_input_fails_before_any_trial(
    tmp_path: Path, overrides: tuple[str, ...], named: str, allowed: str
) -> None:
    proc = pushrec(
        *overrides,
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.run.dir={tmp_path}/run",
        check=False,
    )
    assert proc.returncode == 2, proc.stderr
    assert named in proc.stderr and allowed in proc.stderr, proc.stderr
    assert not (tmp_path / "cache").exists()  # no trial ran


def test_the_test_backend_is_composed_and_overridable(compose_cfg: Callable) -> None:
    cfg = compose_cfg("experiment=offline_smoke", "test_backend=pybullet", "test_backend.erp=0.1")
    tcfg = offline_test_config(cfg)
    assert tcfg.backend._target_.endswith("PybulletBackend")
    assert tcfg.backend.erp == 0.1
    assert cfg.backend._target_.endswith("MujocoBackend")  # training stays on MuJoCo
    same = compose_cfg("experiment=offline_smoke")
    assert offline_test_config(same) is same


@pytest.mark.slow
def test_a_trial_does_not_depend_on_the_trial_before(backend_sim: Simulation) -> None:
    spec = TrialSpec(push=PushSpec(*ORDINARY, 0.05), offset=(0.0, 0.0))
    first = backend_sim.run(spec).summary()
    for force, angle in ((350.0, 0.0), (150.0, 90.0), (450.0, 300.0)):  # end in other states
        backend_sim.run(TrialSpec(push=PushSpec(force, angle, 0.05), offset=(0.0, 0.0)))
        assert backend_sim.run(spec).summary() == first, (force, angle)
