"""Whole trials: honest physics, balance, capture regions, negative controls.

Tests taking ``backend_sim`` run the same body on MuJoCo and on PyBullet.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import mujoco
import numpy as np
import pytest

from pushrec import lipm
from pushrec.protocols import centre_out, offset_grid
from pushrec.trial import PushSpec, Simulation, TrialResult, TrialSpec

pytestmark = pytest.mark.slow

DIRECTIONS_150 = np.linspace(-45.0, 225.0, 8)  # evenly over [−45°, 225°], endpoints included


def push(force: float, angle: float) -> PushSpec:
    return PushSpec(force=force, angle_deg=angle, duration=0.05)


def first(
    sim: Simulation, p: PushSpec, offsets: np.ndarray, outcomes: set[str]
) -> TrialResult | None:
    for off in offsets:
        r = sim.run(TrialSpec(push=p, offset=(float(off[0]), float(off[1]))))
        assert r.outcome != "error", (off, r.message)
        if r.outcome in outcomes:
            return r
    return None


class StepAudit:
    """Wraps the backend's step so every physics step is checked: external force only inside
    the push window, every actuator force within its limit."""

    def __init__(self, sim: Simulation, window: tuple[float, float]) -> None:
        self.sim, self.window = sim, window
        self.outside, self.over, self.inside = 0, 0, 0
        be = sim.backend
        self._orig = be.step
        limits = be.torque_limits

        def step(torques: np.ndarray, n: int) -> None:
            for _ in range(n):
                t = be.time
                self._orig(torques, 1)
                ext = be.external_force()
                in_window = window[0] - 1e-9 <= t < window[1] - 1e-9
                if np.linalg.norm(ext) > 0:
                    self.inside += in_window
                    self.outside += not in_window
                self.over += int(np.any(np.abs(be.applied_torques()) > limits + 1e-9))

        be.step = step  # type: ignore[method-assign]

    def close(self) -> None:
        self.sim.backend.step = self._orig  # type: ignore[method-assign]


def test_no_external_force_outside_the_push_and_torques_within_limits(
    backend_sim: Simulation,
) -> None:
    sim = backend_sim
    t_push = sim.t0 + float(sim.cfg.trial.push_start)
    audit = StepAudit(sim, (t_push, t_push + 0.05))
    try:
        r = sim.run(TrialSpec(push=push(350.0, 0.0)))
    finally:
        audit.close()
    assert r.outcome in ("stopped", "fell", "stepped")
    assert audit.outside == 0
    assert audit.inside == 50  # 0.05 s at 1 ms
    assert audit.over == 0


def test_undisturbed_balance_for_five_seconds(backend_sim: Simulation) -> None:
    sim = backend_sim
    th = sim.thresholds
    late: list[bool] = []
    left_forces: list[float] = []

    def watch(s, _target) -> None:
        left_forces.append(s.feet["left"].normal_force)
        if s.time - sim.t0 >= 4.0:
            late.append(lipm.StoppedStateMonitor.instantaneous(s, "right", th))

    r = sim.run(TrialSpec(push=push(0.0, 0.0), record=True), observer=watch)
    assert r.outcome == "stopped"
    assert r.end_time == pytest.approx(5.0, abs=0.01)
    assert np.isnan(r.decision_time)  # never needed a step
    assert len(late) >= 0.99 * sim.ctrl.control_hz and all(late)  # every tick of the last second
    assert max(left_forces) == 0.0  # the raised foot never touched the floor
    assert r.timeseries is not None and np.all(r.timeseries["left_force"] == 0.0)


@pytest.mark.parametrize("angle", DIRECTIONS_150)
def test_150N_has_a_capture_point_on_a_5x5_grid(backend_sim: Simulation, angle: float) -> None:
    r = first(backend_sim, push(150.0, angle), centre_out(offset_grid(5, 0.15)), {"stopped"})
    assert r is not None, f"no capture point for 150 N at {angle:.1f}°"


def test_350N_forward_15x15_grid_holds_a_capture_point_and_a_fall(backend_sim: Simulation) -> None:
    grid = centre_out(offset_grid(15, 0.15))
    assert first(backend_sim, push(350.0, 0.0), grid, {"stopped"}) is not None
    assert first(backend_sim, push(350.0, 0.0), grid[::-1], {"fell"}) is not None


@pytest.mark.parametrize(("force", "angle"), [(350.0, 90.0), (550.0, 0.0)])
def test_15x15_grid_holds_a_capture_point_and_a_fall(
    sim: Simulation, force: float, angle: float
) -> None:
    grid = centre_out(offset_grid(15, 0.15))
    assert first(sim, push(force, angle), grid, {"stopped"}) is not None
    assert first(sim, push(force, angle), grid[::-1], {"fell"}) is not None


def test_550N_stepping_30cm_short_falls(sim: Simulation) -> None:
    r = sim.run(TrialSpec(push=push(550.0, 0.0), offset=(-0.3, 0.0)))
    assert r.outcome == "fell"


@pytest.mark.parametrize("angle", [0.0, 90.0])
def test_negative_control_stepping_behind_the_com_never_stops(
    sim: Simulation, angle: float
) -> None:
    a = np.radians(angle)
    off = -0.4 * np.array([np.cos(a), np.sin(a)])  # towards the stance foot's side of the CoM
    r = sim.run(TrialSpec(push=push(350.0, angle), offset=(float(off[0]), float(off[1]))))
    assert r.outcome in ("fell", "stepped")


def test_same_spec_twice_same_time_series_finite_and_known_outcomes(
    backend_sim: Simulation,
) -> None:
    from pushrec.trial import OUTCOMES

    spec = TrialSpec(push=push(350.0, 30.0), record=True)
    a, b = backend_sim.run(spec), backend_sim.run(spec)
    assert a.timeseries is not None and b.timeseries is not None
    for key, col in a.timeseries.items():
        np.testing.assert_array_equal(col, b.timeseries[key], err_msg=key)
        if col.dtype.kind == "f":
            assert np.all(np.isfinite(col)), key
    for force, angle in [(0.0, 0.0), (150.0, 90.0), (350.0, 180.0), (550.0, -45.0)]:
        r = backend_sim.run(TrialSpec(push=push(force, angle)))
        assert r.outcome in OUTCOMES and r.outcome != "error", r.message


def test_pushed_trial_measures_are_consistent(sim: Simulation) -> None:
    r = sim.run(TrialSpec(push=push(350.0, 0.0)))
    assert r.decision is not None
    assert r.decision_time > 0.0
    assert r.touchdown_time > r.decision_time
    assert np.isfinite(r.stopping_error) and r.stopping_error >= 0.0
    np.testing.assert_allclose(r.desired_step, r.lipm_capture_point + r.offset)
    assert np.linalg.norm(r.actual_step - r.desired_step) < 0.1


SCRIPT = """
import hashlib, os, sys
os.environ.setdefault("MUJOCO_GL", "egl")
import numpy as np
from hydra import compose, initialize_config_dir
from pushrec.config import register
from pushrec.trial import PushSpec, Simulation, TrialSpec
register()
with initialize_config_dir(config_dir=sys.argv[1], version_base="1.3"):
    cfg = compose(config_name="config")
r = Simulation(cfg).run(TrialSpec(push=PushSpec(350.0, 30.0, 0.05), record=True))
h = hashlib.sha256()
for k in sorted(r.timeseries):
    h.update(k.encode()); h.update(np.ascontiguousarray(r.timeseries[k]).tobytes())
print(r.outcome, h.hexdigest())
"""


def test_same_spec_same_time_series_in_two_fresh_processes(compose_cfg: Callable) -> None:
    from tests.conftest import CONF

    runs = [
        subprocess.run(
            [sys.executable, "-c", SCRIPT, str(CONF)], capture_output=True, text=True, check=True
        ).stdout.split()[-2:]
        for _ in range(2)
    ]
    assert runs[0] == runs[1]
    assert runs[0][0] in ("stopped", "fell", "stepped", "timeout")
    assert mujoco is not None


def test_a_numerical_blow_up_is_an_error_outcome_not_a_crash(compose_cfg: Callable) -> None:
    # A speed limit no pushed trial can meet stands in for a blow-up: the trial ends as
    # ``error`` with its message, and the caller (a sweep) carries on.
    sim = Simulation(compose_cfg("trial.max_com_speed=0.2"))
    try:
        r = sim.run(TrialSpec(push=push(350.0, 0.0)))
        assert r.outcome == "error"
        assert "numerically unstable" in r.message and "max_com_speed" in r.message
        assert sim.run(TrialSpec(push=push(0.0, 0.0))).outcome == "stopped"
    finally:
        sim.close()
