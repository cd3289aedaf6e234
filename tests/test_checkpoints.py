"""Trials that start from the copy of their common beginning give the floats of trials run
from the settled state (:meth:`pushrec.trial.Simulation._before_push`), and run fewer steps."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from pushrec.learners.base import Learner
from pushrec.records import DecisionState, PushSpec, TrialResult, TrialSpec
from pushrec.trial import Simulation


class ConstantOffset(Learner):
    """A learner whose offset is always the same: its trials must not get the placeholder's."""

    file_suffix = "json"

    def offset(self, decision: DecisionState) -> np.ndarray:
        return np.array([0.04, 0.03])

    def save(self, path: Path) -> None:
        raise NotImplementedError

    def load(self, path: Path) -> None:
        raise NotImplementedError


SPECS = [
    TrialSpec(push=PushSpec(250.0, 45.0, 0.05), offset=(0.0, 0.0), record=True),
    TrialSpec(push=PushSpec(350.0, 0.0, 0.05), offset=(0.05, -0.05), record=True),
    TrialSpec(push=PushSpec(450.0, 200.0, 0.05), offset=(-0.1, 0.1)),
    TrialSpec(push=PushSpec(200.0, 270.0, 0.05), offset=None, record=True),
    TrialSpec(push=PushSpec(0.0, 0.0, 0.05), offset=(0.0, 0.0)),
    TrialSpec(push=PushSpec(250.0, 45.0, 0.05), offset=(0.0, 0.0), record=True),
    # Falls with up to 3 steps too (since stop 39 the others all stop there).
    TrialSpec(push=PushSpec(550.0, 216.0, 0.05), offset=None),
]


def _same(a: TrialResult, b: TrialResult) -> None:
    assert a.summary() == b.summary()
    if a.timeseries is None or b.timeseries is None:
        assert a.timeseries is b.timeseries
        return
    assert sorted(a.timeseries) == sorted(b.timeseries)
    for key, values in a.timeseries.items():
        assert np.array_equal(np.asarray(values), np.asarray(b.timeseries[key])), key


def _counting_steps(sim: Simulation) -> list[int]:
    """Count the physics steps ``sim``'s backend runs from now on (one entry per call)."""
    calls: list[int] = []
    step = sim.backend.step

    def counted(torques: np.ndarray, n: int) -> None:
        calls.append(n)
        step(torques, n)

    sim.backend.step = counted  # type: ignore[method-assign]
    return calls


@pytest.mark.slow
@pytest.mark.parametrize("overrides", [(), ("trial.max_steps=3",)])
def test_a_trial_from_the_checkpoint_is_the_trial_from_the_settled_state(
    compose_cfg: Callable, overrides: tuple[str, ...]
) -> None:
    cfg = compose_cfg(*overrides)
    shared, straight = Simulation(cfg), Simulation(cfg, checkpoints=False)
    try:
        learner = ConstantOffset()
        outcomes = set()
        for spec in SPECS:
            a = shared.run(spec, learner=learner)
            b = straight.run(spec, learner=learner)
            _same(a, b)
            outcomes.add(a.outcome)
        assert len(outcomes) >= 2, outcomes  # trials that end differently, not one kind
        # The learner's offset reached its trial, not the placeholder's zero.
        learned = shared.run(SPECS[3], learner=learner).summary()
        assert learned["offset"] == pytest.approx([0.04, 0.03])
    finally:
        shared.close()
        straight.close()


def test_trials_after_the_first_skip_the_steps_before_the_push(compose_cfg: Callable) -> None:
    cfg = compose_cfg()
    shared = Simulation(cfg)
    try:
        spec = TrialSpec(push=PushSpec(350.0, 0.0, 0.05), offset=(0.0, 0.0))
        shared.run(spec)  # the first trial runs the common beginning once
        calls = _counting_steps(shared)
        result = shared.run(spec)
        before_push = round(cfg.trial.push_start / shared.control_period)
        ticks = round(result.end_time / shared.control_period)
        assert len(calls) == ticks - before_push
        # A trial seen by an observer (a film, a video) runs every tick from the settled state.
        calls.clear()
        seen = shared.run(spec, observer=lambda s, desired: None)
        assert len(calls) == ticks
        assert seen.summary() == result.summary()
    finally:
        shared.close()


def test_a_backend_skips_the_ticks_before_the_push_only_if_it_copies_exactly(
    backend_sim: Simulation,
) -> None:
    spec = TrialSpec(push=PushSpec(250.0, 45.0, 0.05), offset=(0.0, 0.0))
    backend_sim.run(spec)
    calls = _counting_steps(backend_sim)
    try:
        result = backend_sim.run(spec)
    finally:
        del backend_sim.backend.step  # the instance attribute: back to the class's method
    ticks = round(result.end_time / backend_sim.control_period)
    exact = backend_sim.backend.checkpoint() is not None
    before_push = round(backend_sim.trial_cfg.push_start / backend_sim.control_period)
    assert len(calls) == (ticks - before_push if exact else ticks)
