"""Controller helpers: minimum-jerk paths, the swing keep-out, CoP clamping, leg IK, bracing."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest
from omegaconf import DictConfig

from pushrec.backends.base import N_BASE, RobotState
from pushrec.controllers.balance import ground_wrench
from pushrec.controllers.hop import flight_leg_qdd
from pushrec.controllers.kinematics import (
    Kinematics,
    clamp_to_foot,
    heading_error,
    hypot,
    rot_axis,
    rot_z,
    rotvec,
)
from pushrec.controllers.stopping import StoppingControlSystem
from pushrec.controllers.swing import (
    Path,
    Quintic,
    SwingTrajectory,
    _first_clear,
    _linspace_at,
)
from pushrec.controllers.wholebody import (
    flight_torques,
    single_support,
    support_torques,
    task_scale,
)
from pushrec.trial import Simulation


def test_quintic_meets_its_boundary_conditions() -> None:
    q = Quintic.plan(
        0.1,
        0.5,
        np.array([0.0, 1.0]),
        np.array([1.0, -2.0]),
        np.array([3.0, 4.0]),
        np.array([2.0, 0.0]),
    )
    x, v, a = q(0.1)
    np.testing.assert_allclose(x, [0.0, 1.0])
    np.testing.assert_allclose(v, [1.0, -2.0])
    np.testing.assert_allclose(a, [3.0, 4.0])
    x, v, a = q(0.5)
    np.testing.assert_allclose(x, [2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-9)
    np.testing.assert_allclose(a, 0.0, atol=1e-9)


def _swing(
    target: tuple[float, float],
    crossing: bool = False,
    behind: float | None = None,
    reach_behind: float | None = None,
) -> SwingTrajectory:
    return SwingTrajectory(
        t0=0.0,
        start=np.array([0.0, 0.09, 0.05]),
        target_xy=np.array(target),
        duration=0.25,
        clearance=0.06,
        depth=0.03,
        rise_fraction=0.4,
        travel_fraction=0.85,
        keep_out=(np.zeros(2), np.array([0.233, 0.13])),
        crossing_distance=0.17,
        tandem_x_fraction=0.6,
        crossing_duration=0.3,
        crossing_clearance=0.1,
        crossing_lift_fraction=0.35,
        crossing_over_fraction=0.7,
        retarget_tolerance=0.002,
        max_step=0.65,
        side=1.0,  # the left foot, beside the right support foot
        crossing=crossing,
        tandem_x_fraction_behind=behind,
        max_step_behind=reach_behind,
    )


def test_compiled_quintic_values_are_the_python_ones() -> None:
    """The stopping stance evaluates its 6-joint lift path compiled: the same numbers."""
    rng = np.random.default_rng(3)
    q = Quintic.plan(0.2, 0.45, rng.normal(size=6), rng.normal(size=6), rng.normal(size=6),
                     rng.normal(size=6))  # fmt: skip
    out = np.empty((3, 6))
    for t in (0.1, 0.2, 0.3137, 0.45, 0.7):
        q.values_into(t, out)
        assert out.tolist() == [list(v) for v in q.values(t)]


def test_compiled_sampling_is_numpys_linspace_and_positions() -> None:
    """The swing's first-contact and shin-clear times: the samples NumPy's code took."""
    rng = np.random.default_rng(4)
    for k in range(300):
        start = float(rng.uniform(-1.0, 1.0))
        stop = start + float(rng.choice([0.0, rng.uniform(0.0, 0.5)]))
        if k % 10 == 0:  # a subnormal span: its step underflows to 0 (NumPy's special case)
            start, stop = 0.0, 5e-324 * int(rng.integers(1, 50))
        num = int(rng.integers(1, 300))
        ts = np.linspace(start, stop, num)
        assert [_linspace_at(start, stop, num, i) for i in range(num)] == ts.tolist()
        # A path of three pieces; the first sample at or below the floor, as numpy finds it.
        t0 = start + np.sort(rng.uniform(-0.1, 0.5, 3))
        t1 = np.append(t0[1:], t0[-1] + 0.2)
        rows = rng.normal(size=(3, 6)) * [0.05, 0.5, 1.0, 5.0, 10.0, 20.0]
        path = Path(start, np.zeros(1), [])
        path.pieces = [Quintic(a, b, [tuple(r)]) for a, b, r in zip(t0, t1, rows, strict=True)]
        z = path.positions(ts)
        want = float(ts[np.argmax(z <= 0.0)]) if np.any(z <= 0.0) else float(ts[-1])
        assert path.first_on_floor(start, stop, num) == want
        x = path.pieces[0].positions(ts)[:, 0]
        clear = np.abs(x - 0.01) >= 0.05
        want = float(ts[np.argmax(clear)]) if clear.any() else float(ts[-1])
        got = _first_clear(rows[0], float(t0[0]), float(t1[0]), start, stop, num, 0.01, 0.05)
        assert got == want


def test_the_reach_behind_the_support_sole_is_a_half_ellipse() -> None:
    """``max_step_behind``: straight back the step is pulled in to it, across and ahead the
    reach stays ``max_step``; unset, the reach is the half-circle it always was."""
    circle, ellipse = _swing((0.1, 0.2)), _swing((0.1, 0.2), reach_behind=0.45)
    for target, want in [
        ((-0.6, 0.0), (-0.45, 0.0)),  # straight back: the semi-axis
        ((0.6, 0.3), None),  # ahead: max_step, as without it
        ((0.0, 0.8), None),  # across: max_step
        ((-0.2, 0.3), None),  # behind but inside the ellipse: where asked
    ]:
        got = ellipse.reachable(np.array(target))
        assert np.allclose(got, circle.reachable(np.array(target)) if want is None else want)
    back = ellipse.reachable(np.array([-0.5, 0.5]))  # behind and across: on the ellipse
    assert back[0] > -0.5 and abs((back[0] / 0.45) ** 2 + (back[1] / 0.65) ** 2 - 1.0) < 1e-9
    assert np.allclose(back / np.linalg.norm(back), [-(0.5**0.5), 0.5**0.5])  # same direction
    assert np.allclose(circle.reachable(np.array([-0.6, 0.0])), [-0.6, 0.0])  # 0.6 < 0.65


def test_swing_ends_on_target_below_the_floor_and_lands_before_the_end() -> None:
    sw = _swing((0.3, 0.2))
    p = sw(0.25)[0]
    np.testing.assert_allclose(p, [0.3, 0.2, -0.03], atol=1e-9)
    assert 0.0 < sw.contact_time < 0.25
    assert sw(sw.contact_time)[0][2] <= 1e-3


@pytest.mark.parametrize(
    ("target", "expected"),
    [
        ((0.05, 0.05), (0.05, 0.13)),  # on the support foot: beside it
        ((0.1, -0.2), (0.17, -0.2)),  # far side, not a crossing step: ahead of the shin
        ((0.1, -0.1), (0.233, -0.1)),  # onto the support sole, far side: ahead of it
        ((0.2, -0.05), (0.233, -0.05)),  # onto its toe: ahead of it
        ((0.3, 0.0), (0.3, 0.0)),  # a tandem step ahead is allowed
        ((0.0, 1.3), (0.0, 0.65)),  # out of reach: pulled in to the longest step
    ],
)
def test_swing_target_moves_out_of_the_support_foot(target: tuple, expected: tuple) -> None:
    np.testing.assert_allclose(_swing(target).target_xy, expected, atol=1e-9)


def test_crossing_step_goes_ahead_and_high_before_it_goes_sideways() -> None:
    sw = _swing((0.05, -0.3), crossing=True)
    assert sw.crossing and sw.duration == pytest.approx(0.3)
    over = 0
    for t in np.linspace(0.0, 0.3, 301):
        p = sw(t)[0]
        if -0.13 < p[1] < 0.09 - 1e-6:  # while it moves across the support foot's band
            assert p[0] >= 0.17 - 1e-6  # it is ahead of the support shin
            assert p[2] >= 0.1 - 1e-6  # and at the crossing height
            over += 1
    assert over > 10  # the path does pass over the support foot's band
    np.testing.assert_allclose(sw(0.3)[0], [0.05, -0.3, -0.03], atol=1e-9)
    assert 0.21 < sw.contact_time < 0.3


def test_a_crossing_step_stays_beyond_the_support_foot_when_the_target_moves_back() -> None:
    sw = _swing((0.05, -0.3), crossing=True)
    np.testing.assert_allclose(sw.target_xy, [0.05, -0.3])  # beside the support foot: allowed
    sw.retarget(0.1, np.array([0.05, 0.2]))
    np.testing.assert_allclose(sw(0.3)[0][:2], [0.05, -0.13], atol=1e-9)


def test_a_tandem_step_is_not_a_crossing_step() -> None:
    sw = _swing((0.3, -0.05))
    assert not sw.crossing and sw.duration == pytest.approx(0.25)
    np.testing.assert_allclose(sw(0.25)[0], [0.3, -0.05, -0.03], atol=1e-9)


@pytest.mark.parametrize(("target", "fraction"), [((-0.4, -0.2), 0.4), ((0.4, -0.2), 0.6)])
def test_a_tandem_step_behind_has_its_own_x_fraction(target: tuple, fraction: float) -> None:
    """Behind the support foot the x move ends at ``tandem_x_fraction_behind`` of the travel
    (0.4 here), ahead at ``tandem_x_fraction`` (0.6); either way the foot lands on target."""
    sw = _swing(target, behind=0.4)
    t_travel = 0.85 * 0.25
    t_x = fraction * t_travel
    np.testing.assert_allclose(sw(t_x + 1e-9)[0][0], target[0], atol=1e-6)  # x done by then
    assert abs(sw(t_x - 0.02)[0][0] - target[0]) > 1e-3  # and not long before
    np.testing.assert_allclose(sw(0.25)[0], [*target, -0.03], atol=1e-9)


def test_clamp_to_foot() -> None:
    half = np.array([0.1, 0.05])
    out = clamp_to_foot(np.array([0.5, 0.01]), np.array([0.0, 0.0, 0.0]), np.eye(3), half)
    np.testing.assert_allclose(out, [0.1, 0.01])
    rot = rot_axis((0, 0, 1), np.pi / 2)
    out = clamp_to_foot(np.array([0.5, 0.0]), np.zeros(3), rot, half)
    np.testing.assert_allclose(out, [0.05, 0.0], atol=1e-12)


def test_rotvec_inverts_rot_axis() -> None:
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    np.testing.assert_allclose(rotvec(rot_axis(axis, 0.7)), 0.7 * axis, atol=1e-12)


def test_compiled_hypot_is_pythons_to_the_last_bit() -> None:
    """The compiled balance law's norm must round as the Python it replaced (math.hypot)."""
    rng = np.random.default_rng(0)
    xs = np.concatenate([rng.normal(size=20_000) * s for s in (1e-300, 1e-3, 1.0, 1e3, 1e300)])
    ys = xs[::-1] * rng.uniform(0.0, 2.0, xs.size)
    special = [(0.0, 0.0), (-3.0, 4.0), (5e-324, 5e-324), (math.inf, math.nan), (1.0, math.nan)]
    pairs = [*zip(xs.tolist(), ys.tolist(), strict=True), *special]
    differ = [(x, y) for x, y in pairs if not _same(hypot(x, y), math.hypot(x, y))]
    assert differ == []
    # libm's hypot, which compiled code would otherwise call, does differ on this sample
    assert any(np.hypot(x, y) != math.hypot(x, y) for x, y in pairs[20_000:60_000])


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def test_heading_error_is_the_rotation_vector_to_the_heading() -> None:
    rot = rot_axis((1.0, 0.0, 0.0), 0.2) @ rot_z(0.5)
    expected = rotvec(rot_z(0.3) @ rot.T)
    np.testing.assert_allclose(heading_error(0.3, rot), expected, atol=1e-15)
    np.testing.assert_allclose(heading_error(0.5, rot_z(0.5)), np.zeros(3), atol=1e-15)


def test_own_kinematics_match_the_simulator(sim: Simulation) -> None:
    kin: Kinematics = sim.kin
    s = sim.initial_state()
    for side in ("left", "right"):
        pos, _ = kin.sole(s.q, side)
        np.testing.assert_allclose(s.base_rot @ pos + s.base_pos, s.feet[side].pos, atol=1e-9)
    np.testing.assert_allclose(s.base_rot @ kin.com(s.q) + s.base_pos, s.com, atol=1e-9)
    assert kin.torque_limits.tolist() == sim.backend.torque_limits.tolist()
    q = kin.leg_ik("right", np.array([0.05, -0.1, -0.85]), np.eye(3), s.q)
    np.testing.assert_allclose(kin.sole(q, "right")[0], [0.05, -0.1, -0.85], atol=1e-6)


def test_flight_torques_give_the_joint_accelerations(sim: Simulation) -> None:
    sim.initial_state()
    dyn = sim.backend.dynamics()
    qdd = np.random.default_rng(0).normal(size=12)
    tau = flight_torques(dyn, qdd)
    # With no contact: M v̇ + h = Sᵀτ.
    vdot = np.linalg.solve(dyn.mass_matrix, np.r_[np.zeros(N_BASE), tau] - dyn.bias)
    np.testing.assert_allclose(vdot[N_BASE:], qdd, atol=1e-8)


def test_a_hops_flight_gives_the_sole_the_acceleration_asked_for(sim: Simulation) -> None:
    """In flight the sole's acceleration follows from the joints' through the ballistic base."""
    sim.initial_state()
    dyn = sim.backend.dynamics()
    rng = np.random.default_rng(2)
    asked, given = rng.normal(size=6), rng.normal(size=12)
    qdd = flight_leg_qdd(dyn, "right", asked, given)
    np.testing.assert_array_equal(qdd[:6], given[:6])  # the left leg's, as given
    tau = flight_torques(dyn, qdd)
    vdot = np.linalg.solve(dyn.mass_matrix, np.r_[np.zeros(N_BASE), tau] - dyn.bias)
    sole = dyn.foot_jac["right"] @ vdot + dyn.foot_jacdot_v["right"]
    np.testing.assert_allclose(sole, asked, atol=1e-8)
    np.testing.assert_allclose(vdot[N_BASE:], qdd, atol=1e-8)


@pytest.mark.parametrize("task", ["joint", "cartesian"])
def test_single_support_is_the_balance_law_then_the_solve(sim: Simulation, task: str) -> None:
    """The one compiled call gives the torques of its two steps called one by one."""
    state = sim.initial_state()
    dyn = sim.backend.dynamics()
    ctrl, foot = sim.ctrl, state.feet["right"]
    rng = np.random.default_rng(1)
    free = {"free_qdd" if task == "joint" else "free_acc": rng.normal(size=6)}
    cop = foot.pos[:2] + np.array([0.03, -0.01])
    law = {"cop_xy": cop, "com_height": 0.9, "yaw": 0.1, "gains": ctrl.balance}
    wrench = ground_wrench(state, support="right", mass=dyn.total_mass, gravity=ctrl.gravity, **law)
    assert wrench[2] > 0.5 * dyn.total_mass * ctrl.gravity  # the floor pushes up
    stepwise = support_torques(
        dyn,
        support="right",
        wrench=wrench,
        support_vel=np.concatenate([foot.lin_vel, foot.ang_vel]),
        free="left",
        contact_damping=ctrl.balance.contact_damping,
        regularization=ctrl.balance.regularization,
        **free,
    )
    fused = single_support(state, dyn, support="right", gravity=ctrl.gravity, **law, **free)
    assert fused.tolist() == stepwise.tolist()


def test_task_scale_is_the_largest_share_of_the_task_within_the_limits() -> None:
    limits = np.array([10.0, 10.0, 10.0])
    # Within the limits: the whole task.
    assert task_scale(np.zeros(3), np.array([5.0, -9.0, 0.0]), limits) == 1.0
    # Joint 1 would reach -20: half the task brings it to -10, the limit.
    assert task_scale(np.array([0.0, 0.0, 1.0]), np.array([4.0, -20.0, 1.0]), limits) == 0.5
    # A joint the support wrench alone drives past its limit (12) may stay there, not go on.
    tau0, tau1 = np.array([12.0, 0.0, 0.0]), np.array([16.0, 2.0, 0.0])
    assert task_scale(tau0, tau1, limits) == 0.0
    # ...and a task that brings it back toward the limit is taken whole.
    assert task_scale(tau0, np.array([8.0, 2.0, 0.0]), limits) == 1.0


def test_a_scaled_swing_task_keeps_the_torques_within_the_limits(sim: Simulation) -> None:
    """With ``torque_limits`` the free foot's task yields; the support wrench's torques stay."""
    state = sim.initial_state()
    dyn = sim.backend.dynamics()
    ctrl, foot = sim.ctrl, state.feet["right"]
    limits = sim.kin.torque_limits
    law = {
        "cop_xy": foot.pos[:2],
        "com_height": 0.9,
        "yaw": 0.0,
        "gains": ctrl.balance,
        "gravity": ctrl.gravity,
    }
    hard = np.array([0.0, -300.0, 0.0, 0.0, 0.0, 0.0])  # 30 g sideways: past the hip's limits
    full = single_support(state, dyn, support="right", free_acc=hard, **law)
    none = single_support(state, dyn, support="right", free_acc=np.zeros(6), **law)
    assert np.any(np.abs(full) > limits)  # the case the scaling is for
    assert np.all(np.abs(none) <= limits)
    scaled = single_support(state, dyn, support="right", free_acc=hard, torque_limits=limits, **law)
    assert np.all(np.abs(scaled) <= limits + 1e-9)
    assert np.max(np.abs(scaled) / limits) > 1.0 - 1e-9  # as much of the task as fits
    alpha = task_scale(none, full, limits)
    assert 0.0 < alpha < 1.0
    np.testing.assert_allclose(scaled, none + alpha * (full - none), atol=1e-9)
    # The torques are affine in the task: the scaled task's own solve gives the same torques.
    direct = single_support(state, dyn, support="right", free_acc=alpha * hard, **law)
    np.testing.assert_allclose(scaled, direct, atol=1e-6)
    # A task within the limits is left alone.
    easy = np.array([0.0, -1.0, 0.0, 0.0, 0.0, 0.0])
    plain = single_support(state, dyn, support="right", free_acc=easy, **law)
    same = single_support(state, dyn, support="right", free_acc=easy, torque_limits=limits, **law)
    assert same.tolist() == plain.tolist()


@pytest.mark.parametrize("scaling", [False, True])
def test_the_stepping_controller_scales_its_swing_only_when_asked(
    compose_cfg: Callable[..., DictConfig], monkeypatch: pytest.MonkeyPatch, scaling: bool
) -> None:
    """``controller.stepping.task_scaling`` hands the torque limits to the solve, or not."""
    from pushrec.controllers import wholebody
    from pushrec.records import PushSpec, TrialSpec

    shares: list[float] = []

    def spy(tau0: np.ndarray, tau1: np.ndarray, limits: np.ndarray) -> float:
        shares.append(task_scale(tau0, tau1, limits))
        return shares[-1]

    monkeypatch.setattr(wholebody, "task_scale", spy)
    sim = Simulation(compose_cfg(f"controller.stepping.task_scaling={str(scaling).lower()}"))
    push = PushSpec(550.0, 0.0, 0.05, (0.0, 0.0, 0.0))  # a long step: the swing hip saturates
    sim.run(TrialSpec(push=push, offset=(0.0, 0.0)))
    sim.close()
    if scaling:
        assert shares and min(shares) < 1.0
    else:
        assert shares == []


def _airborne(s: RobotState, side: str, t: float) -> RobotState:
    foot = replace(s.feet[side], normal_force=0.0)
    return replace(s, time=t, feet={**s.feet, side: foot})


def test_stopping_braces_only_when_the_support_foot_stays_off_the_floor(sim: Simulation) -> None:
    s = sim.initial_state()  # on the right foot
    dyn = sim.backend.dynamics()
    ctrl = StoppingControlSystem(sim.ctrl, sim.kin, support="right", state=s)
    dt, after = 1.0 / sim.ctrl.control_hz, sim.ctrl.stopping.brace_after
    t = s.time
    # A bounce shorter than brace_after, then contact again: the stance goes on.
    n_bounce = round(after / dt)
    for k in range(n_bounce):
        ctrl(_airborne(s, "right", t + k * dt), dyn)
    ctrl(replace(s, time=t + n_bounce * dt), dyn)
    assert ctrl.brace_time is None
    # Off the floor for brace_after: the controller braces, holding the posture it had.
    t1 = t + (n_bounce + 1) * dt
    for k in range(n_bounce + 1):
        tau = ctrl(_airborne(s, "right", t1 + k * dt), dyn)
    assert ctrl.brace_time == pytest.approx(t1 + after)
    sp = sim.ctrl.stopping
    np.testing.assert_allclose(tau, flight_torques(dyn, -sp.brace_kd * s.qd), atol=1e-9)


def test_swing_time_follows_the_step_length_between_its_two_durations() -> None:
    from pushrec.config import SwingConfig
    from pushrec.controllers.swing import swing_duration

    sw = SwingConfig(duration=0.23, short_duration=0.2, short_travel=0.1, long_travel=0.5)
    got = [swing_duration(sw, d) for d in (0.0, 0.1, 0.3, 0.5, 0.9)]
    np.testing.assert_allclose(got, [0.2, 0.2, 0.215, 0.23, 0.23], atol=1e-12)
    assert swing_duration(replace(sw, short_duration=0.23), 0.3) == 0.23  # off: one time


def test_a_short_step_lands_sooner_with_a_shorter_short_swing(
    sim: Simulation, compose_cfg: Callable[..., DictConfig]
) -> None:
    from pushrec.records import PushSpec, TrialSpec

    quick = Simulation(compose_cfg("controller.swing.short_duration=0.2"))
    try:
        spec = TrialSpec(push=PushSpec(force=150.0, angle_deg=90.0, duration=0.05))
        slow, fast = sim.run(spec), quick.run(spec)
    finally:
        quick.close()
    assert slow.outcome != "error" and fast.outcome != "error"
    assert fast.touchdown_time < slow.touchdown_time - 0.005
