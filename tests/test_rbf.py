"""The on-line RBF memory (paper Eqs. 2–6) and the on-line update signal (Eqs. 3–4)."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec.learners.online import correction
from pushrec.learners.rbf import RbfMemory
from pushrec.records import DecisionState, TrialResult


def memory() -> RbfMemory:
    return RbfMemory(
        networks=11, bin_width=0.03, count=66, spacing=0.03, radius=0.03, learning_gain=0.6
    )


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


def test_inputs_outside_the_grid_give_a_bounded_finite_offset() -> None:
    m = memory()
    for _ in range(50):
        m.update(result("fell", x=(0.9, 0.9)))
    for x in [(50.0, -50.0), (1e6, 1e6), (0.99, 0.99), (-2.0, 0.0)]:
        off = m.offset(decision(x, 0.05))
        assert np.all(np.isfinite(off))
        assert np.linalg.norm(off) <= np.abs(m.weights).sum(axis=(0, 1)).max() + 1e-12
    assert np.linalg.norm(m.offset(decision((50.0, 50.0), 0.05))) < 1e-12
