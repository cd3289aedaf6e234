"""Recovery in up to N steps (``trial.max_steps``): the trial, its rules and its physics."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec.config import ConfigError, validate
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.trial import Simulation
from tests.conftest import pushrec, summary_of
from tests.physics_audit import PhysicsAudit


def test_max_steps_defaults_to_the_papers_one_step_and_must_be_a_whole_number_of_steps(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    cfg = compose_cfg()
    assert cfg.trial.max_steps == 1
    bad = OmegaConf.to_container(cfg)
    bad["trial"]["max_steps"] = 0
    with pytest.raises(ConfigError, match=r"trial.max_steps=0: expected a whole number of steps"):
        validate(OmegaConf.create(bad))


@pytest.fixture(scope="module")
def three_steps(compose_cfg: Callable[..., DictConfig]) -> Iterator[Simulation]:
    """A MuJoCo simulation whose trials may take up to three capture steps."""
    sim = Simulation(compose_cfg("trial.max_steps=3"))
    yield sim
    sim.close()


# 300 N backward: the pure-LIPM step lands where one stance cannot stop the robot.
BACKWARD_300 = PushSpec(force=300.0, angle_deg=180.0, duration=0.05)


@pytest.mark.slow
def test_a_push_one_step_cannot_stop_is_stopped_by_a_second_step_with_the_other_foot(
    sim: Simulation, three_steps: Simulation
) -> None:
    one = sim.run(TrialSpec(push=BACKWARD_300, offset=(0.0, 0.0)))
    assert (one.outcome, one.steps) == ("stepped", 1)

    t_push = three_steps.t0 + float(three_steps.cfg.trial.push_start)
    audit = PhysicsAudit(three_steps, (t_push, t_push + 0.05))
    try:
        many = three_steps.run(TrialSpec(push=BACKWARD_300, offset=(0.0, 0.0), record=True))
    finally:
        audit.close()
    assert many.outcome == "stopped"
    assert many.steps == 2
    # The first step is the same step as in the one-step trial (same decision, same landing;
    # the two simulations are built and settled apart, which leaves round-off of ~1e-14 m).
    assert many.decision_time == one.decision_time
    np.testing.assert_allclose(many.actual_step, one.actual_step, rtol=0, atol=1e-9)
    # The supports alternate: right (initial), left (first step), right (second step), and the
    # robot ends on the right foot with the left one lifted.
    ts = many.timeseries
    assert ts is not None
    supports = [s for i, s in enumerate(ts["support"]) if i == 0 or s != ts["support"][i - 1]]
    assert supports == ["right", "left", "right"]
    assert ts["right_force"][-1] > 0.0 and ts["left_force"][-1] == 0.0
    # The hand-over's CoM velocity is the first tick of the second swing's (the on-line rule
    # learn_from=first_step reads it); a one-step trial has none.
    second = list(ts["phase"]).index("swing", int(np.argmax(ts["phase"] == "stance")))
    want = [ts["com_vel_x"][second], ts["com_vel_y"][second]]
    np.testing.assert_array_equal(many.handover_com_vel[:2], want)
    assert np.all(np.isnan(one.handover_com_vel))
    # Honest physics over all three phases: the push is the only external force and every
    # torque stays within its limit.
    assert audit.outside == 0
    assert audit.over == 0


@pytest.mark.slow
def test_an_undisturbed_trial_takes_no_step_under_any_step_budget(three_steps: Simulation) -> None:
    r = three_steps.run(TrialSpec(push=PushSpec(force=0.0, angle_deg=0.0, duration=0.05)))
    assert (r.outcome, r.steps) == ("stopped", 0)


@pytest.mark.slow  # two off-line smoke runs through the CLI
def test_the_offline_test_takes_up_to_n_steps_while_training_stays_one_step(
    tmp_path: Path,
) -> None:
    common = ("experiment=offline_smoke", f"cache.dir={tmp_path}/cache", "tracking=none")
    one = summary_of(pushrec(*common, f"hydra.run.dir={tmp_path}/one"))
    assert "test.max_steps" not in one  # the one-step report is as it was
    many = summary_of(pushrec(*common, "trial.max_steps=3", f"hydra.run.dir={tmp_path}/three"))
    # The training sweep is one-step whatever the budget: all of it comes from the store.
    assert many["train.simulated"] == 0
    assert many["train.reused"] == one["train.trials"]
    assert many["test.simulated"] == 2 * many["test.trials"]  # the test trials are new ones
    assert many["test.max_steps"] == 3
    for who in ("lipm", "learned"):
        within = [many[f"test.{who}.stopped_within.{k}"] for k in (1, 2, 3)]
        assert within == sorted(within)
        assert within[-1] == many[f"test.{who}.stopped"]
    table = pd.read_csv(Path(f"{tmp_path}/three") / "test.csv")
    assert table["lipm_steps"].between(0, 3).all()
    assert table["learned_steps"].between(0, 3).all()
    # How each push ended and in how many steps, drawn only when more than one is allowed.
    assert (Path(f"{tmp_path}/three") / "fig_steps.png").stat().st_size > 0
    assert not (Path(f"{tmp_path}/one") / "fig_steps.png").exists()


class _Recorder:
    """A learner that answers a fixed offset and keeps what it was asked."""

    def __init__(self) -> None:
        self.seen: list = []

    def offset(self, d: object) -> np.ndarray:
        self.seen.append(d)
        return np.array([0.02, 0.05])


def test_a_follow_up_step_from_the_left_foot_asks_the_learner_about_its_mirror_image() -> None:
    from pushrec.records import DecisionState
    from pushrec.step_location import StepLocationCalculator

    left = DecisionState(
        time=1.0,
        com=np.array([0.3, 0.45, 0.9]),
        com_vel=np.array([0.2, 0.5, 0.0]),
        support_pos=np.array([0.3, 0.4, 0.0]),
        support_yaw=0.0,
        cop=np.array([0.31, 0.43]),
        time_to_touchdown=0.2,
        lipm_point=np.array([0.36, 0.6]),
        support_side="left",
    )
    learner = _Recorder()
    calc = StepLocationCalculator(
        learner=learner, fixed_offset=None, query="once", predict="none", freeze=0.1, gravity=9.81
    )
    q = calc(left)
    seen = learner.seen[0]
    # The learner sees the robot pushed to its right over a right support foot...
    assert seen.support_side == "right"
    np.testing.assert_allclose(seen.com[:2], [0.3, 0.35])
    np.testing.assert_allclose(seen.com_vel[:2], [0.2, -0.5])
    np.testing.assert_allclose(seen.lipm_point, [0.36, 0.2])
    np.testing.assert_allclose(seen.cop, [0.31, 0.37])
    # ...and its answer is mirrored back for the step from the left foot.
    np.testing.assert_allclose(q.offset, [0.02, -0.05])
    np.testing.assert_allclose(q.desired, [0.38, 0.55])
    # A right-foot query is asked as it is.
    right = calc(seen)
    assert learner.seen[1] is seen
    np.testing.assert_allclose(right.offset, [0.02, 0.05])
    # The mirror is an involution for any heading.
    d = DecisionState(**{**left.__dict__, "support_yaw": 0.4})
    v = np.array([0.3, -0.1])
    np.testing.assert_allclose(d.reflect(d.reflect(v)), v)


@pytest.mark.slow
def test_without_crossing_steps_a_push_to_the_stance_side_is_stopped_by_the_next_steps(
    compose_cfg: Callable[..., DictConfig], three_steps: Simulation
) -> None:
    # 300 N to the right (the support side), without the hop (which stops this push in one):
    # the first step crosses in front of the support foot and the robot does not stop in three
    # steps; without crossing steps the left foot lands ahead of the support shin, and the
    # next steps (the right foot's to the right first) stop the robot. At the follow-up
    # steps' swing time of stops 38-42 (0.23 s, the first step's): with stop 43's 0.37 s this
    # push falls after the tandem step too (`fell` after 2 steps).
    push = PushSpec(force=300.0, angle_deg=288.0, duration=0.05)
    no_hop = (
        "trial.max_steps=3",
        "controller.stepping.hop.enabled=false",
        "controller.swing.follow_up_duration=0.23",
    )
    crossing_sim = Simulation(compose_cfg(*no_hop))
    tandem_sim = Simulation(compose_cfg(*no_hop, "controller.stepping.crossing=false"))
    try:
        crossing = crossing_sim.run(TrialSpec(push=push, offset=(0.0, 0.0)))
        tandem = tandem_sim.run(TrialSpec(push=push, offset=(0.0, 0.0)))
    finally:
        crossing_sim.close()
        tandem_sim.close()
    assert crossing.outcome != "stopped"
    assert tandem.outcome == "stopped" and tandem.steps >= 2
    # Not a crossing step: the left sole lands clear ahead of the right one's toe (the swing
    # rule's shin clearance), where the right foot's step to the right does not meet it.
    right = three_steps.initial_state().feet["right"].pos
    ahead = float(tandem.actual_step[0] - right[0])
    assert ahead >= float(three_steps.cfg.controller.swing.crossing_distance) - 0.02
    # ... and less far across than the crossing step (about 0.04 against 0.35 m here).
    assert right[1] - tandem.actual_step[1] < right[1] - crossing.actual_step[1] - 0.1


@pytest.mark.slow
def test_a_follow_up_step_may_be_a_hop(
    compose_cfg: Callable[..., DictConfig], three_steps: Simulation
) -> None:
    # 550 N to the left: the left foot steps out to the left, the stance on it cannot stop the
    # robot, and the next step's capture point lies beyond the left sole's far (left) side:
    # the left foot hops there and the robot stops on it, 2 steps. With first-step hops only,
    # the right foot must cross in front of the left one, and the robot does not stop.
    push = PushSpec(force=550.0, angle_deg=90.0, duration=0.05)
    assert three_steps.cfg.controller.stepping.hop.follow_up
    r = three_steps.run(TrialSpec(push=push, offset=(0.0, 0.0), record=True))
    assert (r.outcome, r.steps) == ("stopped", 2)
    ts = r.timeseries
    assert ts is not None
    phases = [p for i, p in enumerate(ts["phase"]) if i == 0 or p != ts["phase"][i - 1]]
    assert phases[:4] == ["balance", "swing", "stance", "hop"], phases
    assert ts["support"][-1] == "left" and max(ts["right_force"][-20:]) == 0.0
    first_only = Simulation(
        compose_cfg("trial.max_steps=3", "controller.stepping.hop.follow_up=false")
    )
    try:
        assert first_only.run(TrialSpec(push=push, offset=(0.0, 0.0))).outcome != "stopped"
    finally:
        first_only.close()


def _trailing_sole_on_left(r: TrialResult) -> tuple[np.ndarray, np.ndarray]:
    """Times and heights of the trailing (right) sole during the stance on the left foot."""
    ts = r.timeseries
    assert ts is not None
    on_left = [
        i
        for i, (p, s) in enumerate(zip(ts["phase"], ts["support"], strict=True))
        if p == "stance" and s == "left"
    ]
    return np.asarray(ts["time"])[on_left], np.asarray(ts["right_sole_z"])[on_left]


def _stance_rise(r: TrialResult) -> float:
    """How far the trailing (right) sole rises during the stance on the left foot, m."""
    _, z = _trailing_sole_on_left(r)
    return float(z.max() - z[0])


def _stance_rise_at(r: TrialResult, after: float) -> float:
    """How far the trailing (right) sole has risen ``after`` s into the stance on the left foot."""
    t, z = _trailing_sole_on_left(r)
    return float(np.interp(t[0] + after, t, z) - z[0])


def _a_stance_option_on_200n_forward(
    compose_cfg: Callable[..., DictConfig],
    sim: Simulation,
    three_steps: Simulation,
    key: str,
    value: float,
) -> dict[str, TrialResult]:
    """200 N forward, which stops on the first step's stance, with a ``next_step`` option.

    With one step allowed that stance is the last; with three it may still hand over. Keys:
    ``final`` (one step), ``unset`` (three steps), ``set`` (three steps, ``key=value``) and
    ``set_last`` (one step, ``key=value``).
    """
    assert OmegaConf.select(three_steps.cfg, key) is None
    trial = TrialSpec(push=PushSpec(force=200.0, angle_deg=0.0, duration=0.05), record=True)
    with_option = Simulation(compose_cfg("trial.max_steps=3", f"{key}={value}"))
    with_option_last = Simulation(compose_cfg(f"{key}={value}"))
    try:
        results = {
            "final": sim.run(trial),
            "unset": three_steps.run(trial),
            "set": with_option.run(trial),
            "set_last": with_option_last.run(trial),
        }
    finally:
        with_option.close()
        with_option_last.close()
    assert {(r.outcome, r.steps) for r in results.values()} == {("stopped", 1)}
    return results


@pytest.mark.slow
def test_a_stance_that_may_still_hand_over_lifts_the_trailing_sole_by_its_own_height(
    compose_cfg: Callable[..., DictConfig], sim: Simulation, three_steps: Simulation
) -> None:
    # The last stance lifts by lift_height (0.1 m); one that may hand over by next_step's.
    key = "controller.stopping.next_step.lift_height"
    results = _a_stance_option_on_200n_forward(compose_cfg, sim, three_steps, key, 0.05)
    rise = {k: _stance_rise(r) for k, r in results.items()}
    # Unset, a stance that may hand over lifts as the last one does; on the last stance the
    # option changes nothing; set, the sole rises 0.05 m less (the heights' difference).
    assert rise["unset"] == rise["final"] == rise["set_last"]
    last = float(sim.cfg.controller.stopping.lift_height)
    assert rise["final"] - rise["set"] == pytest.approx(last - 0.05, abs=0.01)


@pytest.mark.slow
def test_a_stance_that_may_still_hand_over_lifts_the_trailing_leg_in_its_own_time(
    compose_cfg: Callable[..., DictConfig], sim: Simulation, three_steps: Simulation
) -> None:
    # As above, with next_step.lift_time: the last stance keeps lift_time (0.25 s).
    key = "controller.stopping.next_step.lift_time"
    results = _a_stance_option_on_200n_forward(compose_cfg, sim, three_steps, key, 0.5)
    lift_time = float(sim.cfg.controller.stopping.lift_time)
    at_end = {k: _stance_rise_at(r, lift_time) for k, r in results.items()}
    assert at_end["unset"] == at_end["final"] == at_end["set_last"]
    # At the last stance's lift time its sole is up; the slow lift is about half way (a quintic
    # at half its time), and up at its own 0.5 s.
    assert at_end["set"] < 0.6 * at_end["final"]
    assert _stance_rise_at(results["set"], 0.5) > 0.9 * at_end["final"]


def test_a_follow_up_swing_time_is_null_or_a_positive_number_of_seconds(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    bad = OmegaConf.to_container(compose_cfg("trial.max_steps=3"))
    bad["controller"]["swing"]["follow_up_duration"] = -0.1
    with pytest.raises(ConfigError, match=r"swing.follow_up_duration=-0.1: expected null"):
        validate(OmegaConf.create(bad))


def _swings(ts: dict) -> list[tuple[float, float]]:
    """(start, end) of each swing phase of a recorded trial, s."""
    out, start = [], None
    for t, p in zip(ts["time"], ts["phase"], strict=True):
        if p == "swing" and start is None:
            start = float(t)
        elif p != "swing" and start is not None:
            out.append((start, float(t)))
            start = None
    return out


@pytest.mark.slow
def test_the_follow_up_swing_takes_its_own_time_and_leaves_the_first_step_alone(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    # 300 N from the front, pure LIPM: the left foot steps back, the stance hands over, and the
    # right foot steps back beside it (the README's two-step film strip). Its swing time is
    # controller.swing.follow_up_duration; the first step's stays the first step's.
    push = PushSpec(force=300.0, angle_deg=180.0, duration=0.05)
    runs = {}
    for value in (0.23, 0.37):
        sim = Simulation(
            compose_cfg("trial.max_steps=3", f"controller.swing.follow_up_duration={value}")
        )
        try:
            runs[value] = sim.run(TrialSpec(push=push, offset=(0.0, 0.0), record=True))
        finally:
            sim.close()
    short, long = runs[0.23], runs[0.37]
    assert (short.outcome, short.steps) == (long.outcome, long.steps) == ("stopped", 2)
    assert short.timeseries is not None and long.timeseries is not None
    (first_s, follow_s), (first_l, follow_l) = (
        _swings(short.timeseries),
        _swings(long.timeseries),
    )
    assert first_s == first_l  # the same first step, to the tick
    np.testing.assert_array_equal(short.actual_step, long.actual_step)
    assert follow_l[1] - follow_l[0] > follow_s[1] - follow_s[0] + 0.08
