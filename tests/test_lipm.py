"""The paper's measures: capture point, stopping energy (Eq. 1), top of stance, Stopped State."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec import lipm
from pushrec.backends.base import RobotState
from pushrec.config import StoppedConfig
from pushrec.outcome import StoppedStateMonitor, TopOfStance, has_fallen
from tests.conftest import robot_state

G = 9.81


def test_capture_point_formula() -> None:
    xi = lipm.capture_point(np.array([0.1, -0.2]), np.array([0.5, 0.3]), 0.9, G)
    np.testing.assert_allclose(xi, [0.1 + 0.5 * np.sqrt(0.9 / G), -0.2 + 0.3 * np.sqrt(0.9 / G)])


def test_capture_point_after_a_flight_integrates_the_two_phases() -> None:
    """LIPM on the CoP, then ballistic: against a fine Euler integration of the same model."""
    x0, v0, p = np.array([0.02, -0.05]), np.array([0.3, -0.7]), np.array([0.0, -0.01])
    height, stance, flight = 0.9, 0.05, 0.12
    w2, dt = G / height, 1e-6
    x, v = x0.copy(), v0.copy()
    for _ in range(round(stance / dt)):
        v = v + w2 * (x - p) * dt
        x = x + v * dt
    x = x + v * flight  # no horizontal force in the air
    expected = x + v / np.sqrt(w2)
    got = lipm.capture_point_after_flight(x0, v0, p, height, G, stance, flight)
    np.testing.assert_allclose(got, expected, atol=1e-5)
    # No flight: the LIPM's prediction p + (ξ − p)·e^{ωt}.
    xi = lipm.capture_point(x0, v0, height, G)
    np.testing.assert_allclose(
        lipm.capture_point_after_flight(x0, v0, p, height, G, stance, 0.0),
        p + (xi - p) * np.exp(np.sqrt(w2) * stance),
    )
    # A flight moves the capture point by the takeoff velocity times its length, less than
    # the LIPM on the CoP would over the same time (it diverges from the CoP).
    lipm_all = p + (xi - p) * np.exp(np.sqrt(w2) * (stance + flight))
    assert np.linalg.norm(got - p) < np.linalg.norm(lipm_all - p)


@pytest.mark.parametrize(
    ("x", "v", "height", "expected"),
    [
        ((0.0, 0.0), (0.0, 0.0), 0.9, 0.0),
        ((0.0, 0.0), (0.3, 0.4), 0.9, 0.125),  # ½·0.5² : kinetic only
        ((0.1, 0.0), (0.0, 0.0), 0.981, 0.05),  # ½·(9.81/0.981)·0.1² = 0.05
        ((0.03, 0.04), (1.0, 0.0), 0.981, 0.5 + 0.5 * 10.0 * 0.0025),
    ],
)
def test_stopping_energy_eq1_by_hand(x: tuple, v: tuple, height: float, expected: float) -> None:
    assert lipm.stopping_energy(np.array(x), np.array(v), height, G) == pytest.approx(
        expected, rel=1e-12
    )


def _lipm_stance(
    x0: np.ndarray, v0: np.ndarray, foot: np.ndarray, z: float, t_end: float, dt: float = 1e-4
):
    """Integrate the ideal LIPM ẍ = (g/z)(x − foot) and return positions and velocities."""
    w2 = G / z
    xs, vs = [x0.copy()], [v0.copy()]
    x, v = x0.copy(), v0.copy()
    for _ in range(round(t_end / dt)):
        v = v + w2 * (x - foot) * dt
        x = x + v * dt
        xs.append(x.copy())
        vs.append(v.copy())
    return np.array(xs), np.array(vs)


def test_stepping_at_the_lipm_capture_point_leaves_near_zero_stopping_energy() -> None:
    z = 0.9
    x0, v0 = np.array([0.0, 0.0]), np.array([0.6, 0.25])
    step = lipm.capture_point(x0, v0, z, G)
    xs, vs = _lipm_stance(x0, v0, step, z, 2.5)
    e = [lipm.stopping_energy(x - step, v, z, G) for x, v in zip(xs, vs, strict=True)]
    assert e[0] > 0.1
    assert min(e) < 1e-4  # the sampled LIPM stance passes the foot between two samples
    # Stepping 5 cm short of it leaves a clear residual: the measure separates good from bad.
    short = step - 0.05 * v0 / np.linalg.norm(v0)
    xs, vs = _lipm_stance(x0, v0, short, z, 2.5)
    assert min(lipm.stopping_energy(x - short, v, z, G) for x, v in zip(xs, vs, strict=True)) > 0.01


def _state(
    t: float, *, speed: float = 0.0, left_force: float = 0.0, com_z: float = 0.9
) -> RobotState:
    return robot_state(
        time=t,
        com=(0.0, 0.0, com_z),
        com_vel=(speed, 0.0, 0.0),
        feet={"left": ((0, 0.18, 0), left_force), "right": ((0, 0, 0), 280.0)},
    )


TH = StoppedConfig(
    com_speed=0.05,
    angular_momentum=0.5,
    com_acceleration=0.5,
    angular_momentum_rate=2.0,
    dwell=0.25,
)


def test_stopped_state_needs_the_dwell_and_one_foot() -> None:
    mon = StoppedStateMonitor(TH)
    times = np.arange(0.0, 0.3, 0.004)
    flags = [mon.update(_state(t), "right") for t in times]
    assert not any(f for f, t in zip(flags, times, strict=True) if t < 0.25 - 1e-9)
    assert flags[-1]
    # A transient pass (top of stance) is not a stop.
    mon = StoppedStateMonitor(TH)
    seq = [_state(t, speed=0.0 if 0.1 < t < 0.2 else 0.3) for t in times]
    assert not any(mon.update(s, "right") for s in seq)
    # The other foot on the floor is not a one-foot Stopped State.
    mon = StoppedStateMonitor(TH)
    assert not any(mon.update(_state(t, left_force=10.0), "right") for t in times)


def test_top_of_stance_keeps_the_minimum() -> None:
    top = TopOfStance(height=0.9, gravity=G)
    for t, v in [(0.0, 0.5), (0.1, 0.2), (0.2, 0.3)]:
        top.update(_state(t, speed=v), "right")
    assert top.error == pytest.approx(0.5 * 0.2**2)
    assert top.state is not None and top.state.time == 0.1


def test_fall_by_com_height() -> None:
    assert has_fallen(_state(0.0, com_z=0.6), 0.65)
    assert not has_fallen(_state(0.0, com_z=0.7), 0.65)
