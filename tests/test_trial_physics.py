"""Whole trials: honest physics, balance, capture regions, negative controls.

Tests taking ``backend_sim`` run the same body on MuJoCo and on PyBullet.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest

from pushrec.outcome import StoppedStateMonitor
from pushrec.protocols import offset_grid
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.trial import Simulation
from tests.physics_audit import PhysicsAudit

pytestmark = pytest.mark.slow

DIRECTIONS_150 = np.linspace(-45.0, 225.0, 8)  # evenly over [−45°, 225°], endpoints included


def push(force: float, angle: float) -> PushSpec:
    return PushSpec(force=force, angle_deg=angle, duration=0.05)


def _run_with(compose_cfg: Callable, spec: TrialSpec, *overrides: str) -> TrialResult:
    """One trial on a Simulation of its own, built with ``overrides`` and closed after."""
    other = Simulation(compose_cfg(*overrides))
    try:
        return other.run(spec)
    finally:
        other.close()


def centre_out(offsets: np.ndarray) -> np.ndarray:
    """The offsets ordered by distance from zero (ties keep grid order).

    The search order for a capture point near the LIPM point.
    """
    d = np.linalg.norm(offsets, axis=1)
    return offsets[np.argsort(d, kind="stable")]


def first(
    sim: Simulation, p: PushSpec, offsets: np.ndarray, outcomes: set[str]
) -> TrialResult | None:
    for off in offsets:
        r = sim.run(TrialSpec(push=p, offset=(float(off[0]), float(off[1]))))
        assert r.outcome != "error", (off, r.message)
        if r.outcome in outcomes:
            return r
    return None


def test_no_external_force_outside_the_push_and_torques_within_limits(
    backend_sim: Simulation,
) -> None:

    sim = backend_sim
    t_push = sim.t0 + float(sim.cfg.trial.push_start)
    for angle in (0.0, 270.0):  # a step, and a hop (its flight's torques too)
        audit = PhysicsAudit(sim, (t_push, t_push + 0.05))
        try:
            r = sim.run(TrialSpec(push=push(350.0, angle)))
        finally:
            audit.close()
        assert r.outcome in ("stopped", "fell", "stepped")
        assert audit.outside == 0
        assert audit.inside == 50  # 0.05 s at 1 ms
        assert audit.over == 0
        assert audit.forbidden == []  # no state reset or torque poke reached PyBullet mid-trial
        assert audit.motor_force == 0.0  # torques only: PyBullet's own motors stay off


def test_an_audited_trial_is_the_trial_itself(backend_sim: Simulation) -> None:
    """The audit observes every physics step and changes nothing, to the bit.

    (A wrapper that stepped the backend one step per call did change it: MuJoCo re-read the
    push's moment arm at every call instead of once per control tick, PyBullet reported the
    last step's contact instead of the tick's mean, and a chaotic trial ended differently.)
    """
    sim = backend_sim
    spec = TrialSpec(push=push(350.0, 288.0))  # a crossing step: small differences grow
    t_push = sim.t0 + float(sim.cfg.trial.push_start)
    saved, sim.checkpoints = sim.checkpoints, False  # the audit's start: the settled state
    try:
        plain = sim.run(spec)
        audit = PhysicsAudit(sim, (t_push, t_push + 0.05))
        try:
            seen = sim.run(spec)
        finally:
            audit.close()
    finally:
        sim.checkpoints = saved
    assert audit.inside == 50
    assert (seen.outcome, seen.end_time, seen.touchdown_time) == (
        plain.outcome,
        plain.end_time,
        plain.touchdown_time,
    )
    np.testing.assert_array_equal(seen.actual_step, plain.actual_step)
    np.testing.assert_array_equal(seen.final_com_vel, plain.final_com_vel)
    assert seen.stopping_error == plain.stopping_error or (
        np.isnan(seen.stopping_error) and np.isnan(plain.stopping_error)
    )


# Recoveries that stop. In failed crossing steps the legs flail at their torque limits and the
# first-order integrators' momentum drift reaches 15-22 % (it halves with the timestep: 22, 9.4,
# 3.9 % at 1, 0.5, 0.25 ms for 250 N at 300 deg on MuJoCo), a discretisation error, no force.
@pytest.mark.parametrize(("force", "angle"), [(350.0, 30.0), (250.0, 90.0)])
def test_momentum_balance_over_a_whole_trial(
    backend_sim: Simulation, force: float, angle: float
) -> None:
    """m·Δv of the CoM = ∫ (floor contact + push) dt + m·g·T, forces read at every step."""
    sim = backend_sim
    t_push = sim.t0 + float(sim.cfg.trial.push_start)
    start: list[np.ndarray] = []
    audit = PhysicsAudit(sim, (t_push, t_push + 0.05))
    try:
        sim.run(
            TrialSpec(push=push(force, angle)),
            observer=lambda s, _t: start.append(s.com_vel.copy()) if not start else None,
        )
        end = sim.backend.state().com_vel
    finally:
        audit.close()
    mass = sum(lk.mass for lk in sim.desc.links)
    gravity = float(sim.cfg.backend.gravity)
    residual = (
        mass * (end - start[0]) - audit.impulse - [0.0, 0.0, -mass * gravity * audit.duration]
    )
    # 1 % / 0.1 %: the integrators' first-order momentum drift (measured 0.04-0.09 % / 1e-5).
    assert np.hypot(*residual[:2]) <= 0.01 * force * 0.05, residual
    assert abs(residual[2]) <= 1e-3 * mass * gravity * audit.duration, residual


def test_undisturbed_balance_for_five_seconds(backend_sim: Simulation) -> None:
    sim = backend_sim
    th = sim.stopped
    late: list[bool] = []
    left_forces: list[float] = []

    def watch(s, _target) -> None:
        left_forces.append(s.feet["left"].normal_force)
        if s.time - sim.t0 >= 4.0:
            late.append(StoppedStateMonitor.instantaneous(s, "right", th))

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


@pytest.fixture(scope="module")
def crossing_sim(compose_cfg: Callable) -> Simulation:
    """The default simulation without the hop: a push toward the stance side crosses."""
    return Simulation(compose_cfg("controller.stepping.hop.enabled=false"))


def test_a_push_toward_the_stance_side_is_caught_by_a_crossing_step(
    crossing_sim: Simulation,
) -> None:
    # 200 N to the right and forward: the left foot must cross in front of the right (support)
    # foot. (With the 0.25 s swing of earlier stops 150 N at 270° was caught too; with 0.23 s
    # its first query no longer calls for a crossing step.)
    support = crossing_sim.initial_state().feet["right"].pos
    r = crossing_sim.run(TrialSpec(push=push(200.0, 288.0)))
    assert r.outcome == "stopped", r.outcome
    assert r.actual_step[1] < support[1] - 0.13  # landed beyond the support foot's far side
    assert np.linalg.norm(r.actual_step - r.desired_step) < 0.03  # where it was asked to


def test_a_push_toward_the_stance_side_is_caught_by_a_hop(
    sim: Simulation, crossing_sim: Simulation
) -> None:
    # 350 N to the right: the right (support) foot pushes off, flies and lands 20 cm to its
    # right, where the calculator asked; the left foot never touches the floor. The crossing
    # step does not stop the same push.
    support = sim.initial_state().feet["right"].pos
    r = sim.run(TrialSpec(push=push(350.0, 270.0), record=True))
    assert r.outcome == "stopped" and r.steps == 1, r.outcome
    assert r.actual_step[1] < support[1] - 0.15, r.actual_step
    assert np.linalg.norm(r.actual_step - r.desired_step) < 0.03
    ts = r.timeseries
    assert ts is not None
    phase = np.asarray(ts["phase"])
    hop = phase == "hop"
    assert hop.any() and not (phase == "swing").all()
    assert (np.asarray(ts["right_force"])[hop] == 0.0).sum() >= 3  # a flight: ticks in the air
    assert max(ts["left_force"]) == 0.0  # the free foot stayed up
    # The hop's flight is the step, not a lost support foot (that measure watches swings).
    assert r.support_air_time == 0.0
    assert crossing_sim.run(TrialSpec(push=push(350.0, 270.0))).outcome != "stopped"


def test_the_hop_lands_where_it_was_asked_and_predicts_a_ballistic_flight(
    sim: Simulation, compose_cfg: Callable
) -> None:
    # 350 N to the right, asked 10 cm beyond the LIPM point. The 0.12 s flight of stops 33-35
    # lands 3 cm or more short of it (the sole meets the floor before its sideways move ends);
    # the default 0.14 s flight lands within 3 cm, and a 0.16 s one within 1 cm.
    hop = "controller.stepping.hop"
    assert sim.cfg.controller.stepping.hop.flight_time == pytest.approx(0.14)
    assert sim.cfg.controller.stepping.hop.predict_flight
    far = TrialSpec(push=push(350.0, 270.0), offset=(0.0, -0.1))
    old = Simulation(compose_cfg(f"{hop}.flight_time=0.12", f"{hop}.predict_flight=false"))
    longest = Simulation(compose_cfg(f"{hop}.flight_time=0.16"))
    no_prediction = Simulation(compose_cfg(f"{hop}.predict_flight=false"))
    try:
        short, r, exact = old.run(far), sim.run(far), longest.run(far)
        at_lipm = [TrialSpec(push=push(f, 270.0), offset=(0.0, 0.0)) for f in (350.0, 400.0)]
        lipm_all_way = [no_prediction.run(spec) for spec in at_lipm]
    finally:
        for s in (old, longest, no_prediction):
            s.close()
    assert short.actual_step[1] - short.desired_step[1] > 0.03, (
        short.actual_step,
        short.desired_step,
    )
    assert np.linalg.norm(r.actual_step - r.desired_step) < 0.03, (r.actual_step, r.desired_step)
    assert np.linalg.norm(exact.actual_step - exact.desired_step) < 0.01
    # At the LIPM point itself: predicted to the path's end on the push-off's CoP, the point
    # lies 3 cm or more too far out and the hop steps past the capture region; predicted with
    # a ballistic flight to the floor contact (the default), it stops the robot.
    support_y = sim.initial_state().feet["right"].pos[1]
    for spec, without in zip(at_lipm, lipm_all_way, strict=True):
        predicted = sim.run(spec)
        assert without.outcome != "stopped" and predicted.outcome == "stopped", spec.push
        nearer = support_y - predicted.lipm_capture_point[1]
        assert support_y - without.lipm_capture_point[1] - nearer > 0.03


def test_a_hop_forward_and_to_the_right_gets_a_longer_flight(
    sim: Simulation, compose_cfg: Callable
) -> None:
    # 400 and 450 N at 306°: the hop must carry the support sole 0.17-0.23 m forward and
    # 0.3 m across. In the 0.14 s flight the support hip's pitch asks for several times its
    # torque limit, the sole scuffs along the floor and lands 5 cm out, and the robot falls;
    # with hop.flight_time_forward (0.15 s per m forward, the default) the flight is 0.17 s
    # and the hop lands within 2 cm of the desired step and stops the robot.
    assert sim.cfg.controller.stepping.hop.flight_time_forward == pytest.approx(0.15)
    flat = Simulation(compose_cfg("controller.stepping.hop.flight_time_forward=0"))
    try:
        for force in (400.0, 450.0):
            spec = TrialSpec(push=push(force, 306.0))
            short, longer = flat.run(spec), sim.run(spec)
            assert short.outcome == "fell", (force, short.outcome)
            assert np.linalg.norm(short.actual_step - short.desired_step) > 0.15
            assert longer.outcome == "stopped" and longer.steps == 1, (force, longer.outcome)
            assert np.linalg.norm(longer.actual_step - longer.desired_step) < 0.02
            assert longer.desired_step[0] > 0.15  # forward of the support sole
    finally:
        flat.close()


def test_the_hops_free_foot_stays_clear_of_the_floor_through_the_landing(
    sim: Simulation, compose_cfg: Callable
) -> None:
    # 150 N backward and to the right: a short hop. With the free leg held where it was
    # (``hop.free_lift=0``) the body's drop into the landing brings the free sole down to the
    # floor and the trial ends ``stepped``; raised 3 cm in the flight it stays up and stops.
    spec = TrialSpec(push=push(150.0, 225.0), record=True)
    low = _run_with(compose_cfg, spec, "controller.stepping.hop.free_lift=0.0")
    r = sim.run(spec)
    assert r.timeseries is not None and "hop" in set(r.timeseries["phase"])
    assert low.outcome == "stepped" and r.outcome == "stopped", (low.outcome, r.outcome)
    assert max(r.timeseries["left_force"]) == 0.0


@pytest.mark.parametrize(
    ("angle", "limits"),
    [
        # 336° (forward, a little to the right): the LIPM point lies beyond the support sole but
        # more than hop.max_ahead ahead of it (and the CoM velocity outside hop.directions).
        (
            336.0,
            ("controller.stepping.hop.max_ahead=null", "controller.stepping.hop.directions=null"),
        ),
        # 330°: the LIPM point lies within hop.max_ahead, but the CoM velocity points 30° from
        # forward toward the support side, outside hop.directions (40° on).
        (330.0, ("controller.stepping.hop.directions=null",)),
    ],
)
def test_a_push_forward_toward_the_stance_side_crosses_rather_than_hops(
    sim: Simulation, compose_cfg: Callable, angle: float, limits: tuple[str, ...]
) -> None:
    # 350 N: the left foot crosses, ahead of the support shin, and the robot stops; without the
    # limits that rule the hop out there (``limits`` lifts them) it hops and does not stop.
    hop = sim.cfg.controller.stepping.hop
    assert hop.max_ahead == pytest.approx(0.3) and hop.directions[0] == pytest.approx(40.0)
    r = sim.run(TrialSpec(push=push(350.0, angle), record=True))
    assert r.timeseries is not None and "hop" not in set(r.timeseries["phase"])
    assert r.outcome == "stopped"
    hopped = _run_with(compose_cfg, TrialSpec(push=push(350.0, angle), record=True), *limits)
    assert hopped.timeseries is not None and "hop" in set(hopped.timeseries["phase"])
    assert hopped.outcome != "stopped"


@pytest.mark.parametrize("angle", [321.0, 324.0])
def test_a_far_side_turn_stops_a_push_forward_toward_the_stance_side(
    sim: Simulation, compose_cfg: Callable, angle: float
) -> None:
    # 350 N forward and to the right (300 N at 318° and 321° until the slower kick ahead of
    # stop 39, which stops 318° without a turn): the first query's spot is short of the
    # support sole's far edge, so the swing is an ordinary one, but its spot then moves beyond
    # it and the left leg crosses in front. Without a turn the torso yaws freely the wrong
    # way (the swing hip falls back), the thighs meet while the foot comes down and it lands
    # on its toe: the trailing foot comes down. stepping.far_side_turn turns the torso as a
    # crossing step does.
    assert not sim.cfg.controller.stepping.far_side_turn
    spec = TrialSpec(push=push(350.0, angle))
    turned = _run_with(compose_cfg, spec, "controller.stepping.far_side_turn=true")
    assert sim.run(spec).outcome == "stepped"
    assert turned.outcome == "stopped", turned.outcome


@pytest.mark.parametrize("force", [350.0, 400.0])
def test_a_slower_kick_ahead_stops_a_push_forward_and_to_the_right(
    sim: Simulation, compose_cfg: Callable, force: float
) -> None:
    # 330°: the left foot's spot is 0.4 m ahead and beyond the support sole, a tandem step that
    # goes along x first. With the x move in 0.6 of the travel (stops 29-38) the knee
    # straightens before the foot goes sideways (29° against 46°, 0.11 s into the swing), the
    # leg swings round from the hip, the sole lands yawed about 65° (40°) and the trailing
    # foot comes down. In 0.7 of it (swing.tandem_x_fraction) the robot stops.
    assert sim.cfg.controller.swing.tandem_x_fraction == pytest.approx(0.7)
    spec = TrialSpec(push=push(force, 330.0))
    kicked = _run_with(compose_cfg, spec, "controller.swing.tandem_x_fraction=0.6")
    r = sim.run(spec)
    assert kicked.outcome != "stopped" and r.outcome == "stopped", (kicked.outcome, r.outcome)


def test_550N_stepping_30cm_short_does_not_stop(sim: Simulation) -> None:
    # The stance cannot stop the robot: it falls, or the trailing foot comes down (a second
    # step, which the one-step trial counts as a failure).
    r = sim.run(TrialSpec(push=push(550.0, 0.0), offset=(-0.3, 0.0), record=True))
    assert r.outcome in ("fell", "stepped"), r.outcome
    assert r.timeseries is not None and min(r.timeseries["com_vel_x"][-5:]) > 0.3  # still going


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
    from pushrec.records import OUTCOMES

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
    # The swing lands where it was sent to within 10 cm (the step error the paper reports).
    assert np.linalg.norm(r.actual_step - r.desired_step) < 0.1


SCRIPT = """
import hashlib, os, sys
os.environ.setdefault("MUJOCO_GL", "egl")
import numpy as np
from hydra import compose, initialize_config_dir
from pushrec.config import register
from pushrec.trial import Simulation
from pushrec.records import PushSpec, TrialSpec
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


def _air_from_timeseries(r: TrialResult) -> float:
    """The support foot's longest time off the floor in a swing, from the recorded ticks."""
    ts = r.timeseries
    assert ts is not None
    longest, since = 0.0, None
    for t, phase, side, *forces in zip(
        ts["time"], ts["phase"], ts["support"], ts["left_force"], ts["right_force"], strict=True
    ):
        force = forces[0] if side == "left" else forces[1]
        if phase == "swing" and force <= 0.0:
            since = t if since is None else since
        elif since is not None:
            longest, since = max(longest, t - since), None
    if since is not None:
        longest = max(longest, r.end_time - since)
    return longest


def test_support_air_time_sees_a_crossing_swing_lose_the_support_foot(
    sim: Simulation, crossing_sim: Simulation
) -> None:
    # 350 N backward-right without the hop: the left leg crosses, the right (support) sole rolls
    # over its edge and leaves the floor before the step lands. 150 N to the left: it never
    # leaves.
    lost = crossing_sim.run(TrialSpec(push=push(350.0, 252.0), record=True))
    kept = sim.run(TrialSpec(push=push(150.0, 90.0), record=True))
    assert lost.support_air_time >= 0.05, lost.support_air_time
    assert kept.support_air_time == 0.0 and kept.outcome == "stopped"
    for r in (lost, kept):
        assert r.support_air_time == pytest.approx(_air_from_timeseries(r), abs=1e-9)
        assert r.summary()["support_air_time"] == r.support_air_time
    # Recording the ticks changes nothing.
    again = crossing_sim.run(TrialSpec(push=push(350.0, 252.0)))
    assert again.support_air_time == lost.support_air_time
