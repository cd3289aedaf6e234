"""The capturability margin: P(one step stops) from the decision state (``margin=gp``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from omegaconf import DictConfig
from sklearn.linear_model import LinearRegression, LogisticRegression

from pushrec.config import ConfigError
from pushrec.learners import margin as mg
from pushrec.records import DecisionState
from tests.conftest import pushrec, summary_of


def _decision(speed: float, angle_deg: float) -> DecisionState:
    a = np.radians(angle_deg)
    vel = speed * np.array([np.cos(a), np.sin(a), 0.0])
    com = np.array([0.0, 0.0, 0.92])
    return DecisionState(
        time=0.12,
        com=com,
        com_vel=vel,
        support_pos=np.zeros(3),
        support_yaw=0.0,
        cop=np.zeros(2),
        time_to_touchdown=0.2,
        lipm_point=com[:2] + vel[:2] / 3.3,
    )


def _pushes(rng: np.random.Generator, n: int) -> tuple[list[DecisionState], np.ndarray]:
    """Decision states whose one-step outcome is known: stopped below 0.5 m/s, not above."""
    speed = rng.uniform(0.1, 0.9, n)
    angle = rng.uniform(0.0, 360.0, n)
    return [_decision(s, a) for s, a in zip(speed, angle, strict=True)], speed < 0.5


@pytest.mark.parametrize("name", ["gp", "logistic"])
def test_the_margin_ranks_held_out_pushes_by_whether_one_step_stops_them(
    compose_cfg: Callable[..., DictConfig], name: str
) -> None:
    margin = mg.build(compose_cfg(f"margin={name}").margin)
    assert isinstance(margin, mg.CapturabilityMargin) and margin.name == name
    rng = np.random.default_rng(3)
    train, y_train = _pushes(rng, 120)
    margin.fit(train, y_train)
    test, y_test = _pushes(rng, 80)
    p = margin.probability(test)
    assert np.all((p >= 0.0) & (p <= 1.0))
    sc = mg.scores(y_test, p, bins=5)
    assert sc["auc"] > 0.95  # a separable rule: the margin must find it
    assert sc["brier"] < 0.1
    assert sc["n"] == 80 and sc["positives"] == int(y_test.sum())
    # A trial without a decision state gets no probability.
    assert np.isnan(margin.probability([None, test[0]])[0])


def test_a_margin_trained_on_one_outcome_answers_its_frequency(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    margin = mg.build(compose_cfg("margin=gp").margin)
    assert margin is not None
    train, _ = _pushes(np.random.default_rng(0), 10)
    margin.fit(train, [False] * 10)
    np.testing.assert_array_equal(margin.probability(train[:3]), 0.0)
    assert np.isnan(mg.scores(np.array([False, False]), np.array([0.0, 0.0]), 5)["auc"])


def test_no_margin_by_default_and_a_classifier_must_give_probabilities(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    assert mg.build(compose_cfg().margin) is None
    with pytest.raises(TypeError, match="no predict_proba"):
        mg.CapturabilityMargin(
            name="x", features=["com_speed"], classifier=LinearRegression(), calibration_bins=5
        )


@pytest.mark.slow  # an off-line smoke run through the CLI
def test_the_offline_run_reports_the_margin_per_push_and_draws_its_calibration(
    tmp_path: Path,
) -> None:
    proc = pushrec(
        "experiment=offline_smoke",
        "margin=gp",
        "tracking=none",
        f"cache.dir={tmp_path}/cache",
        f"hydra.run.dir={tmp_path}/run",
    )
    s = summary_of(proc)
    assert s["test.margin.name"] == "gp"
    assert s["test.margin.n"] == s["test.trials"]
    assert 0.0 <= s["test.margin.brier"] <= 1.0
    assert s["test.margin.heldout.n"] == s["test.heldout.pushes"]
    assert (tmp_path / "run" / "fig_margin_calibration.png").stat().st_size > 10_000
    p = pd.read_csv(tmp_path / "run" / "test.csv")["margin_p"]
    assert p.between(0.0, 1.0).all()


def test_the_training_label_is_the_vote_of_the_grid_trials_about_the_learners_step() -> None:
    """A lone stopped trial among failures is a hole, not a capture region (``label_radius``)."""
    axis = np.array([-0.02, 0.0, 0.02])
    grid = np.array([(x, y) for y in axis for x in axis])  # 3 x 3, 2 cm apart
    d = _decision(0.3, 90.0)

    def block(stopped: set[int]) -> list[SimpleNamespace]:
        return [SimpleNamespace(outcome="stopped" if i in stopped else "fell") for i in range(9)]

    learner = SimpleNamespace(offset=lambda _: np.array([0.001, 0.0]))  # nearest: the centre, 4
    per_push = [
        (None, block({4}), None, SimpleNamespace(decision=d)),  # the centre alone stopped
        (None, block({1, 3, 5, 7}), None, SimpleNamespace(decision=d)),  # all but the centre
        (None, block({4}), None, SimpleNamespace(decision=None)),  # no decision: left out
    ]
    states, alone = mg.training_set(per_push, grid, learner)
    assert states == [d, d] and alone == [True, False]
    # Within 2.5 cm: the centre and its 4 neighbours vote.
    assert mg.training_set(per_push, grid, learner, 0.025, 0.5)[1] == [False, True]
    assert mg.training_set(per_push, grid, learner, 0.025, 0.9)[1] == [False, False]
    # A radius below the nearest trial's distance still asks that trial.
    assert mg.training_set(per_push, grid, learner, 0.0005, 0.5)[1] == [True, False]


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("label_radius", -0.01),
        ("label_radius", float("nan")),
        ("label_fraction", 0.0),
        ("label_fraction", 1.5),
    ],
)
def test_a_bad_label_rule_names_the_key(key: str, value: float) -> None:
    with pytest.raises(ConfigError, match=rf"margin\.{key}="):
        mg.CapturabilityMargin(
            name="x",
            features=["com_speed"],
            classifier=LogisticRegression(),
            calibration_bins=5,
            **{key: value},
        )
