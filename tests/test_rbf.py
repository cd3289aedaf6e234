"""The on-line RBF memory (paper Eqs. 2–6) and the on-line update signal (Eqs. 3–4)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pushrec.config import ConfigError
from pushrec.learners.online import correction
from pushrec.learners.rbf import RbfMemory
from pushrec.records import DecisionState, TrialResult


def memory(**changes: Any) -> RbfMemory:
    """The paper's memory (§IV-C), with ``changes`` to its arguments."""
    args: dict[str, Any] = dict(
        networks=11, bin_width=0.03, count=66, spacing=0.03, radius=0.03, learning_gain=0.6
    )
    return RbfMemory(**(args | changes))


def decision(x: tuple[float, float], com_distance: float) -> DecisionState:
    return DecisionState(
        time=0.0,
        com=np.array([com_distance, 0.0, 0.9]),
        com_vel=np.array([0.5, 0.0, 0.0]),
        support_pos=np.zeros(3),
        support_yaw=0.0,
        cop=np.zeros(2),
        time_to_touchdown=0.2,
        lipm_point=np.array(x),
    )


def result(
    outcome: str, *, x=(0.3, 0.1), com_distance=0.05, error=0.2, final=(1.0, -0.5)
) -> TrialResult:
    return TrialResult(
        outcome=outcome,
        decision=decision(x, com_distance),
        stopping_error=error,
        offset=np.zeros(2),
        final_com_vel=np.array([*final, -1.0]),
    )


def test_paper_sizes() -> None:
    m = memory()
    assert m.weights.shape == (11, 4356, 2)
    spacing = np.diff(np.unique(m.centres[:, 0]))
    np.testing.assert_allclose(spacing, 0.03)


@pytest.mark.parametrize(
    ("distance", "network"),
    [
        (0.0, 0),
        (0.0299999, 0),
        (0.03, 1),
        (0.0600001, 2),
        (0.3299, 10),
        (0.33, 10),
        (5.0, 10),
        (-0.01, 0),
    ],
)
def test_network_selection_at_bin_edges(distance: float, network: int) -> None:
    assert memory().network(distance) == network


def test_one_update_moves_the_prediction_by_the_identity() -> None:
    m = memory()
    x, dist = np.array([0.217, -0.081]), 0.1
    before = m.predict(x, dist)
    r = result("fell", x=tuple(x), com_distance=dist)
    dv = m.update(r)
    assert dv is not None
    np.testing.assert_allclose(dv, 0.6 * 0.2 * np.array([1.0, -0.5]))  # ΔV = K · E · ẋ_final
    g = m.basis(x)
    np.testing.assert_allclose(m.predict(x, dist) - before, dv * (g**2).sum() / g.sum(), rtol=1e-12)
    # Only the network that was used changed.
    others = [k for k in range(11) if k != m.network(dist)]
    assert not np.any(m.weights[others])


def test_no_update_after_a_success() -> None:
    m = memory()
    assert m.update(result("stopped")) is None
    assert not np.any(m.weights)
    assert m.updates == 0


def test_stepped_counts_as_a_failure_and_no_stance_gives_no_update() -> None:
    assert correction(result("stepped"), 0.6) is not None
    assert correction(result("fell", error=float("nan")), 0.6) is None


def test_max_correction_caps_the_update_and_keeps_its_direction() -> None:
    hard = result("fell", error=3.0, final=(2.0, -1.0))
    free = correction(hard, 0.6)
    capped = correction(hard, 0.6, max_correction=0.1)
    assert free is not None and capped is not None
    np.testing.assert_allclose(free, 0.6 * 3.0 * np.array([2.0, -1.0]))
    assert np.linalg.norm(capped) == pytest.approx(0.1)
    np.testing.assert_allclose(capped / 0.1, free / np.linalg.norm(free))
    # Below the cap the paper's rule is untouched.
    small = result("fell", error=0.05, final=(0.5, 0.0))
    np.testing.assert_allclose(correction(small, 0.6, max_correction=0.1), [0.015, 0.0])


def test_anti_windup_takes_back_the_shortfall_of_a_step_that_landed_short() -> None:
    # Eq. 4 asks for more offset along the fall (ΔV = 0.6·0.2·(1, −0.5) = (0.12, −0.06)); the
    # foot landed 0.25 m short of the desired step, so the update also takes back the 0.20 m
    # of that shortfall beyond the 0.05 m tolerance: the next desired step starts from the
    # step the foot took.
    r = result("fell")
    r.desired_step = np.array([0.30, -0.45])
    r.actual_step = np.array([0.30, -0.20])
    paper = correction(r, 0.6)
    wound = correction(r, 0.6, anti_windup=0.05)
    assert paper is not None and wound is not None
    np.testing.assert_allclose(paper, [0.12, -0.06])
    np.testing.assert_allclose(wound, [0.12, -0.06 + 0.20])
    # Within the tolerance (an ordinary 3 cm tracking error) the paper's rule is untouched.
    r.actual_step = np.array([0.30, -0.42])
    np.testing.assert_allclose(correction(r, 0.6, anti_windup=0.05), paper)
    # No step taken (a fall before touchdown: NaN) gives no correction of the shortfall.
    r.actual_step = np.full(2, np.nan)
    np.testing.assert_allclose(correction(r, 0.6, anti_windup=0.05), paper)
    # A success still gives no update at all.
    ok = result("stopped")
    ok.desired_step, ok.actual_step = np.array([0.3, -0.45]), np.array([0.3, -0.2])
    assert correction(ok, 0.6, anti_windup=0.05) is None


def test_a_memory_with_anti_windup_moves_back_toward_the_step_taken() -> None:
    def grown(anti_windup: float | None) -> RbfMemory:
        m = memory(max_correction=0.1, anti_windup=anti_windup)
        m.apply(x, 0.05, np.array([0.0, -0.6]))  # an offset that ran away to the right
        return m

    r = result("fell", error=0.05, final=(0.0, -0.2))  # Eq. 4: 6 mm further right
    x = r.decision.lipm_point_rel
    before = grown(None).predict(x, 0.05)
    assert before[1] < -0.25
    r.offset = before
    r.desired_step = r.decision.lipm_point + before
    r.actual_step = r.decision.lipm_point + np.array([0.0, -0.1])  # the leg reached 0.1 m
    paper, wound = grown(None), grown(0.05)
    paper.update(r)
    wound.update(r)
    assert paper.predict(x, 0.05)[1] < before[1]  # Eq. 4: further out, where it cannot step
    assert wound.predict(x, 0.05)[1] > before[1] + 0.05  # back toward the step it took


@pytest.mark.parametrize("bad", [-0.01, float("inf"), float("nan"), "far"])
def test_a_bad_anti_windup_names_the_key(bad: object) -> None:
    with pytest.raises(ConfigError, match=r"learner\.anti_windup=.*expected null"):
        memory(networks=1, count=3, anti_windup=bad)


def test_learn_from_says_what_a_trial_that_handed_over_teaches() -> None:
    """``learn_from=first_step``: a first stance that handed over to a follow-up step failed,
    ended ``stopped`` or not, with the hand-over velocity; ``single_step``: such a trial
    teaches nothing; ``outcome`` (the default) keeps the trial's outcome and final velocity;
    a one-step trial is the same under all three."""
    two = result("stopped")
    two.handover_com_vel = np.array([0.2, 0.4, 0.0])
    assert correction(two, 0.6) is None  # stopped after 2 steps: no update by its outcome
    np.testing.assert_allclose(correction(two, 0.6, learn_from="first_step"), [0.024, 0.048])
    fell = result("fell")
    fell.handover_com_vel = two.handover_com_vel
    np.testing.assert_allclose(correction(fell, 0.6), [0.12, -0.06])  # the final velocity
    np.testing.assert_allclose(correction(fell, 0.6, learn_from="first_step"), [0.024, 0.048])
    # single_step: a trial that handed over teaches nothing, whatever its outcome.
    assert correction(two, 0.6, learn_from="single_step") is None
    assert correction(fell, 0.6, learn_from="single_step") is None
    for one in (result("stopped"), result("stepped"), result("fell")):  # no hand-over
        a = correction(one, 0.6)
        for rule in ("first_step", "single_step"):
            b = correction(one, 0.6, learn_from=rule)
            assert (a is None and b is None) or np.array_equal(a, b)
    m = memory(learn_from="first_step")
    assert m.update(two) is not None and m.updates == 1
    with pytest.raises(ConfigError, match=r"learner\.learn_from='last'.*expected one of outcome"):
        memory(networks=1, count=3, learn_from="last")


def test_inputs_outside_the_grid_give_a_bounded_finite_offset() -> None:
    m = memory()
    for _ in range(50):
        m.update(result("fell", x=(0.9, 0.9)))
    for x in [(50.0, -50.0), (1e6, 1e6), (0.99, 0.99), (-2.0, 0.0)]:
        off = m.offset(decision(x, 0.05))
        assert np.all(np.isfinite(off))
        assert np.linalg.norm(off) <= np.abs(m.weights).sum(axis=(0, 1)).max() + 1e-12
    assert np.linalg.norm(m.offset(decision((50.0, 50.0), 0.05))) < 1e-12
