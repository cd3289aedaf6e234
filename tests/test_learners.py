"""Learners: what they can do, their files (data, never code) and their fingerprints."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec.config import ConfigError, validate
from pushrec.learners import base
from pushrec.learners.base import (
    Learner,
    NoOffset,
    OfflineLearner,
    OnlineLearner,
    build,
    fingerprint,
    require,
    save_learner,
)
from pushrec.learners.files import LearnerFileError
from pushrec.records import DecisionState, OffsetSample, TrialResult

pytestmark = pytest.mark.slow  # builds, fits and saves the configured learners

ROOT = Path(__file__).resolve().parents[1]
LEARNERS = sorted(p.stem for p in (ROOT / "conf" / "learner").glob("*.yaml"))
ABILITIES = {  # what each configured learner can do, stated here so a change shows up
    "none": (),
    "cubic": (OfflineLearner,),
    "gp": (OfflineLearner, OnlineLearner),
    "knn": (OfflineLearner, OnlineLearner),
    "rbf": (OnlineLearner,),
}
SUFFIX = {"none": "json", "cubic": "json", "gp": "skops", "knn": "skops", "rbf": "npz"}


@pytest.fixture(scope="module")
def compose_cfg(compose_cfg: Callable[..., DictConfig]) -> Callable[..., DictConfig]:
    """The shared ``compose_cfg``, each set of overrides composed once (Hydra is slow)."""
    done: dict[tuple[str, ...], DictConfig] = {}

    def cached(*overrides: str) -> DictConfig:
        if overrides not in done:
            done[overrides] = compose_cfg(*overrides)
        return done[overrides]

    return cached


# --- synthetic decision states, samples and trial results (no simulation) -----------------------


def decisions(n: int, seed: int) -> list[DecisionState]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        angle = rng.uniform(-np.pi, np.pi)
        speed = rng.uniform(0.2, 1.2)
        com = np.array([*rng.uniform(-0.1, 0.1, 2), 0.9])
        out.append(
            DecisionState(
                time=0.1,
                com=com,
                com_vel=np.array([speed * np.cos(angle), speed * np.sin(angle), 0.0]),
                support_pos=np.zeros(3),
                support_yaw=0.0,
                cop=np.zeros(2),
                time_to_touchdown=rng.uniform(0.1, 0.3),
                lipm_point=com[:2] + rng.uniform(-0.3, 0.3, 2),
            )
        )
    return out


def samples(n: int = 40, seed: int = 1) -> list[OffsetSample]:
    out = []
    for d in decisions(n, seed):
        a = np.radians(d.com_velocity_angle)
        off = 0.05 * (1 + np.cos(a)) * np.array([np.cos(a + 0.3), np.sin(a + 0.3)])
        out.append(OffsetSample(decision=d, offset=off))
    return out


def results(learner: Learner, n: int, seed: int) -> list[TrialResult]:
    rng = np.random.default_rng(seed)
    out = []
    for d in decisions(n, seed):
        outcome = str(rng.choice(["stopped", "fell", "stepped"]))
        out.append(
            TrialResult(
                outcome=outcome,
                decision=d,
                stopping_error=float(rng.uniform(0.01, 0.5)),
                offset=np.asarray(learner.offset(d), dtype=float),
                final_com_vel=np.array([*rng.uniform(-1, 1, 2), -0.5]),
            )
        )
    return out


def learn_online(learner: Learner, n: int, seed: int) -> None:
    assert isinstance(learner, OnlineLearner)
    for r in results(learner, n, seed):
        learner.update(r)


def node(cfg: DictConfig, **changes: Any) -> dict[str, Any]:
    out = OmegaConf.to_container(cfg.learner, resolve=True)
    assert isinstance(out, dict)
    return {**out, **changes}


def trained(compose_cfg: Callable[..., DictConfig], name: str, how: str, *extra: str) -> Any:
    """A learner from ``conf/learner/<name>.yaml``, fitted off-line and/or updated on-line."""
    fast = ("learner.regressor.n_restarts_optimizer=0",) if name == "gp" else ()
    cfg = compose_cfg(f"learner={name}", *fast, *extra)
    learner = build(cfg.learner)
    if how in ("offline", "both"):
        learner.fit(samples())
    if how in ("online", "both"):
        learn_online(learner, 30, seed=2)
    return cfg, learner


def saved(learner: Learner, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return save_learner(learner, folder)


def offsets(learner: Learner, seed: int = 9) -> np.ndarray:
    return np.array([learner.offset(d) for d in decisions(50, seed)])


# --- abilities -----------------------------------------------------------------------------------


@pytest.mark.slow  # builds and fits every configured learner
def test_every_configured_learner_has_its_stated_abilities(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    assert sorted(ABILITIES) == LEARNERS  # a new learner states its abilities here
    for name in LEARNERS:
        learner = build(compose_cfg(f"learner={name}").learner)
        assert isinstance(learner, Learner)
        for ability in (OfflineLearner, OnlineLearner):
            assert isinstance(learner, ability) == (ability in ABILITIES[name]), (name, ability)
        assert learner.file_suffix == SUFFIX[name]


@pytest.mark.parametrize("name", ["rbf", "knn", "gp"])
def test_a_bad_anti_windup_names_the_key(compose_cfg: Callable[..., DictConfig], name: str) -> None:
    cfg = compose_cfg(f"learner={name}", "learner.anti_windup=-0.1")
    with pytest.raises(ConfigError, match=r"learner\.anti_windup=-0\.1: expected null .* >= 0"):
        validate(cfg)  # the run's check, before any trial
    with pytest.raises(ConfigError, match=r"learner\.anti_windup=-0\.1: expected null"):
        build(cfg.learner)  # and the learner's own, built directly


@pytest.mark.slow  # builds the configured learners
def test_require_names_the_learner_and_the_missing_ability(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    cubic = build(compose_cfg("learner=cubic").learner)
    with pytest.raises(ValueError, match=r"learn on-line.*learner=cubic \(CubicOffset\)") as err:
        require(cubic, OnlineLearner, name="cubic", needed_by="experiment=online")
    assert "experiment=online" in str(err.value)
    assert "learner=gp, learner=knn, learner=rbf" in str(err.value)  # the ones that can
    rbf = build(compose_cfg("learner=rbf").learner)
    assert require(rbf, OnlineLearner, name="rbf", needed_by="x") is rbf
    with pytest.raises(ValueError, match=r"learn off-line.*learner=rbf"):
        require(rbf, OfflineLearner, name="rbf", needed_by="experiment=offline")


def test_online_experiment_with_an_offline_learner_fails_before_any_trial(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pushrec.experiments import online

    def no_trials(*args: Any, **kw: Any) -> None:
        raise AssertionError("a trial was started before the learner was checked")

    monkeypatch.setattr(online, "LearningSweep", no_trials)
    monkeypatch.setattr(online, "map_configured", no_trials)
    cfg = compose_cfg("experiment=online_smoke", "learner=cubic", "cache.enabled=false")
    with pytest.raises(ValueError, match=r"experiment=online needs .*on-line.*learner=cubic"):
        online.run(cfg, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_offline_experiment_with_an_online_only_learner_fails_before_training(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pushrec.experiments import offline

    def no_training(*args: Any, **kw: Any) -> None:
        raise AssertionError("the training sweep started before the learner was checked")

    monkeypatch.setattr(offline, "train", no_training)
    cfg = compose_cfg("experiment=offline_smoke", "learner=rbf", "cache.enabled=false")
    with pytest.raises(ValueError, match=r"experiment=offline .*off-line.*learner=rbf"):
        offline.run(cfg, tmp_path / "out")


def test_a_target_that_is_no_learner_is_refused() -> None:
    with pytest.raises(TypeError, match=r"KNeighborsRegressor.*must derive from"):
        build({"_target_": "sklearn.neighbors.KNeighborsRegressor", "load": None})


# --- files: saved and loaded, exactly -------------------------------------------------------

ROUND_TRIPS = [
    ("none", "fresh"),
    ("cubic", "fresh"),
    ("cubic", "offline"),
    ("gp", "offline"),
    ("gp", "both"),
    ("knn", "offline"),
    ("knn", "online"),
    ("knn", "both"),
    ("rbf", "fresh"),
    ("rbf", "online"),
]


@pytest.mark.slow  # fits a GP and kNN per case
@pytest.mark.parametrize(("name", "how"), ROUND_TRIPS)
def test_a_saved_and_loaded_learner_gives_exactly_the_same_offsets(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path, name: str, how: str
) -> None:
    cfg, learner = trained(compose_cfg, name, how)
    before = offsets(learner)
    if how != "fresh" and name != "none":
        assert np.any(before != 0.0), "the learner learned nothing: the test would prove little"
    path = save_learner(learner, tmp_path)
    assert path == tmp_path / f"learner.{SUFFIX[name]}" and path.is_file()
    loaded = build(node(cfg, load=str(path)))
    np.testing.assert_array_equal(offsets(loaded), before)  # exactly: no tolerance
    assert fingerprint(loaded) == fingerprint(learner)  # cached learned trials are re-used
    if isinstance(learner, OnlineLearner):  # and it goes on learning exactly as the original
        learn_online(learner, 15, seed=5)
        learn_online(loaded, 15, seed=5)
        np.testing.assert_array_equal(offsets(loaded), offsets(learner))
        assert fingerprint(loaded) == fingerprint(learner)


def test_a_saved_file_is_plain_data(compose_cfg: Callable[..., DictConfig], tmp_path: Path) -> None:
    _, cubic = trained(compose_cfg, "cubic", "offline")
    doc = json.loads(save_learner(cubic, tmp_path).read_text())
    assert doc["pushrec_learner"] == "pushrec.learners.cubic.CubicOffset"
    assert doc["state"]["fitted"] is True
    _, rbf = trained(compose_cfg, "rbf", "online")
    with np.load(save_learner(rbf, tmp_path), allow_pickle=False) as data:  # no pickle inside
        np.testing.assert_array_equal(data["weights"], rbf.weights)


class Boom:
    """Loading this from a pickle would create the file ``SENTINEL`` (code in a file)."""

    def __init__(self, sentinel: Path) -> None:
        self.sentinel = sentinel

    def __reduce__(self) -> tuple[Any, ...]:
        return (Path.touch, (self.sentinel,))


def bad_files(tmp_path: Path, name: str, own: Path, other: Path) -> dict[str, Path]:
    """Files that are not a ``name`` learner: each must fail at load."""
    out = {"other learner's file": other}
    data = own.read_bytes()
    (tmp_path / "truncated").write_bytes(data[: len(data) // 2])
    (tmp_path / "unrelated.json").write_text(json.dumps({"a": 1, "weights": [1, 2]}))
    (tmp_path / "learner.pkl").write_bytes(pickle.dumps(Boom(tmp_path / "SENTINEL")))
    (tmp_path / "empty").write_bytes(b"")
    for label in ("truncated", "unrelated.json", "learner.pkl", "empty"):
        out[label] = tmp_path / label
    return out


OTHER = {"none": "cubic", "cubic": "none", "gp": "knn", "knn": "gp", "rbf": "cubic"}


@pytest.mark.slow  # builds every learner and writes every kind of bad file
@pytest.mark.parametrize("name", LEARNERS)
def test_a_file_that_is_not_a_learner_of_the_configured_kind_fails_at_load(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path, name: str
) -> None:
    cfg, learner = trained(compose_cfg, name, "fresh")
    own = saved(learner, tmp_path / "own")
    _, other_learner = trained(compose_cfg, OTHER[name], "fresh")
    other = saved(other_learner, tmp_path / "other")
    for label, path in bad_files(tmp_path, name, own, other).items():
        with pytest.raises(LearnerFileError) as err:
            build(node(cfg, load=str(path)))
        msg = str(err.value)
        assert str(path) in msg, (label, msg)
        assert f"expected a saved {type(learner).__name__}" in msg, (label, msg)
        if label == "learner.pkl":
            assert "pickle" in msg
    assert not (tmp_path / "SENTINEL").exists()  # no code from any file ran


@pytest.mark.parametrize(
    ("configured", "saved", "holds"),
    [
        ("knn", "rbf", "pushrec.learners.rbf.RbfMemory"),
        ("rbf", "knn", "pushrec.learners.sklearn.SklearnOffset"),
        ("cubic", "none", "pushrec.learners.base.NoOffset"),
    ],
)
def test_another_learners_file_is_named_in_the_error(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path, configured: str, saved: str, holds: str
) -> None:
    _, other = trained(compose_cfg, saved, "fresh")
    path = save_learner(other, tmp_path)
    with pytest.raises(LearnerFileError, match=rf"it holds a {holds}"):
        build(node(compose_cfg(f"learner={configured}"), load=str(path)))


def test_a_file_of_another_regressor_or_other_features_is_refused(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path
) -> None:
    _, gp = trained(compose_cfg, "gp", "offline")
    gp_file = save_learner(gp, tmp_path)
    knn_cfg = compose_cfg("learner=knn")
    with pytest.raises(LearnerFileError, match=r"GaussianProcessRegressor.*KNeighborsRegressor"):
        build(node(knn_cfg, load=str(gp_file)))
    _, knn = trained(compose_cfg, "knn", "offline")
    knn_file = saved(knn, tmp_path / "k")
    other = compose_cfg("learner=knn", "learner.features=[com_x,com_y]")
    with pytest.raises(LearnerFileError) as err:
        build(node(other, load=str(knn_file)))
    msg = str(err.value)
    assert "['velocity_angle_cos', 'velocity_angle_sin', 'com_speed']" in msg  # the file's
    assert "['com_x', 'com_y']" in msg and "['lipm_x', 'lipm_y', 'com_distance']" in msg


def test_an_rbf_file_loads_only_into_a_memory_of_its_structure(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path
) -> None:
    _, rbf = trained(compose_cfg, "rbf", "online")
    path = save_learner(rbf, tmp_path)
    with pytest.raises(LearnerFileError, match=r"4356 Gaussians.*11 networks of 100"):
        build(node(compose_cfg("learner=rbf", "learner.count=10"), load=str(path)))
    loaded = build(node(compose_cfg("learner=rbf", "learner.learning_gain=0.3"), load=str(path)))
    np.testing.assert_array_equal(loaded.weights, rbf.weights)  # the gain is a setting


class Evil:
    """A type no learner file may name (skops would build it)."""

    def __setstate__(self, state: Any) -> None:
        Path(os.environ["PUSHREC_TEST_SENTINEL"]).touch()


def test_a_skops_file_with_an_untrusted_type_is_refused_unbuilt(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import skops.io as sio

    sentinel = tmp_path / "SENTINEL"
    monkeypatch.setenv("PUSHREC_TEST_SENTINEL", str(sentinel))
    _, knn = trained(compose_cfg, "knn", "offline")
    path = save_learner(knn, tmp_path)
    state = sio.load(path, trusted=sio.get_untrusted_types(file=path))
    state["model"] = Evil()
    sio.dump(state, path)
    with pytest.raises(LearnerFileError, match=r"not trusted.*tests\.test_learners\.Evil"):
        build(node(compose_cfg("learner=knn"), load=str(path)))
    assert not sentinel.exists()


def test_a_loaded_offline_model_keeps_its_features_on_line_until_it_is_refitted(
    compose_cfg: Callable[..., DictConfig], tmp_path: Path
) -> None:
    from sklearn.neighbors import KNeighborsRegressor
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    cfg, knn = trained(compose_cfg, "knn", "offline", "learner.refit_every=3")
    assert knn.features != knn.online_features and len(knn.features) == 3 == len(
        knn.online_features
    )
    loaded = build(node(cfg, load=str(save_learner(knn, tmp_path))))
    before = offsets(loaded)
    later = results(loaded, 3, seed=4)
    loaded.update(later[0])
    # One on-line pair, no refit yet: the off-line model answers on its own features.
    assert loaded.model_features == knn.features
    np.testing.assert_array_equal(offsets(loaded), before)
    for r in later[1:]:
        loaded.update(r)
    # The refit replaced the model and its features together.
    assert loaded.model_features == knn.online_features
    px = np.array([p[0] for p in loaded.pairs])
    py = np.array([p[1] for p in loaded.pairs])
    assert len(px) == 3
    direct = make_pipeline(
        StandardScaler(), KNeighborsRegressor(n_neighbors=3, weights="distance")
    ).fit(px, py)
    from pushrec.learners import features as feats

    x = feats.matrix(decisions(50, 9), knn.online_features)
    np.testing.assert_array_equal(offsets(loaded), direct.predict(x))


# --- fingerprints ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "module",
    [
        "pushrec.learners.cubic",
        "pushrec.learners.base",
        "pushrec.learners.features",
        "pushrec.learners.online",
    ],
)
def test_editing_a_learners_code_changes_its_fingerprint(
    compose_cfg: Callable[..., DictConfig], monkeypatch: pytest.MonkeyPatch, module: str
) -> None:
    _, cubic = trained(compose_cfg, "cubic", "offline")
    before = fingerprint(cubic)
    real = base._source

    def edited(name: str) -> bytes:
        return real(name) + (b"\n# an edit\n" if name == module else b"")

    monkeypatch.setattr(base, "_source", edited)
    assert fingerprint(cubic) != before
    monkeypatch.setattr(base, "_source", real)
    assert fingerprint(cubic) == before


PROBE = """
import numpy as np
from pushrec.learners.base import Learner

class Probe(Learner):
    file_suffix = "json"
    def offset(self, decision):
        return np.array([{dx}, 0.0])
    def save(self, path):
        pass
    def load(self, path):
        pass
"""


def test_two_classes_with_the_same_state_and_different_code_differ(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import importlib

    monkeypatch.syspath_prepend(str(tmp_path))
    prints = []
    for dx in ("0.1", "0.2", "0.1"):
        (tmp_path / "pushrec_probe.py").write_text(PROBE.format(dx=dx))
        sys.modules.pop("pushrec_probe", None)
        base._source.cache_clear()
        probe = importlib.import_module("pushrec_probe").Probe()
        prints.append(fingerprint(probe))
    sys.modules.pop("pushrec_probe", None)
    base._source.cache_clear()
    assert prints[0] != prints[1]  # offset() changed: learned trials are not re-used
    assert prints[0] == prints[2]  # the same code and state: the same key


def test_the_fingerprint_follows_the_state(compose_cfg: Callable[..., DictConfig]) -> None:
    _, a = trained(compose_cfg, "rbf", "online")
    _, b = trained(compose_cfg, "rbf", "online")
    assert a is not b and fingerprint(a) == fingerprint(b)
    learn_online(b, 5, seed=7)
    assert fingerprint(a) != fingerprint(b)
    assert fingerprint(NoOffset()) == fingerprint(NoOffset())


FINGERPRINTS = """
import sys
from hydra import compose, initialize_config_dir
from pushrec.config import register
from pushrec.learners.base import build, fingerprint
from tests.test_learners import learn_online, samples
register()
out = []
with initialize_config_dir(config_dir=sys.argv[1], version_base="1.3"):
    for name, how in (("cubic", "offline"), ("gp", "both"), ("knn", "both"), ("rbf", "online")):
        fast = ["learner.regressor.n_restarts_optimizer=0"] if name == "gp" else []
        over = [f"learner={name}", *fast]
        learner = build(compose(config_name="config", overrides=over).learner)
        if how in ("offline", "both"):
            learner.fit(samples())
        if how in ("online", "both"):
            learn_online(learner, 30, seed=2)
        out.append(fingerprint(learner))
print(" ".join(out))
"""


@pytest.mark.slow  # a second Python process that imports scikit-learn and Hydra
def test_fingerprints_are_the_same_in_another_process(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    here = []
    for name, how in (("cubic", "offline"), ("gp", "both"), ("knn", "both"), ("rbf", "online")):
        here.append(fingerprint(trained(compose_cfg, name, how)[1]))
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    proc = subprocess.run(
        [sys.executable, "-c", FINGERPRINTS, str(ROOT / "conf")],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert proc.stdout.split() == here
