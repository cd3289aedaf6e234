"""The stopping stance on both feet (``controller.stopping.next_step.stance=double``)."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec.backends.base import FootState, RobotState
from pushrec.config import ConfigError, validate
from pushrec.controllers.double_stance import (
    _double_stance_wrenches,
    _nearest_in_polygon,
    holds_capture_point,
    support_polygon,
)
from pushrec.controllers.kinematics import rot_z
from pushrec.controllers.wholebody import _double_support_torques
from pushrec.records import PushSpec, TrialSpec
from pushrec.trial import Simulation
from tests.conftest import robot_state
from tests.physics_audit import PhysicsAudit

HX, HY = 0.09, 0.04  # CoP half extents of a sole


def _two_feet(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    pos = np.zeros((2, 3))
    pos[1, :2] = rng.uniform(-0.4, 0.4, 2)
    rot = np.array([rot_z(rng.uniform(-0.6, 0.6)) for _ in range(2)])
    return pos, rot


def _corners(pos: np.ndarray, rot: np.ndarray) -> np.ndarray:
    return np.array(
        [
            p[:2] + r[:2, :2] @ (sx * HX, sy * HY)
            for p, r in zip(pos, rot, strict=True)
            for sx in (-1, 1)
            for sy in (-1, 1)
        ]
    )


def test_the_support_polygon_is_the_convex_hull_of_both_soles_and_clamps_to_its_nearest_point() -> (
    None
):
    rng = np.random.default_rng(3)
    for _ in range(50):
        pos, rot = _two_feet(rng)
        hull = support_polygon(pos, rot, HX, HY, np.ones(2, dtype=np.bool_))
        corners = _corners(pos, rot)
        # Counter-clockwise, convex, and every sole corner inside or on it.
        edges = np.roll(hull, -1, axis=0) - hull
        turns = (
            edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1]
            - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
        )
        assert (turns > 0).all()
        for c in corners:
            assert _nearest_in_polygon(hull, *c)[2] < 1e-12
        # Its vertices are sole corners.
        assert all(np.min(np.linalg.norm(corners - v, axis=1)) < 1e-12 for v in hull)
        # A point outside goes to the nearest point of the boundary (checked against a dense
        # sampling of the edges); a point inside stays where it is.
        ends = zip(hull, np.roll(hull, -1, 0), strict=True)
        along = np.linspace(0, 1, 400)[:, None]
        samples = np.concatenate([a + along * (b - a) for a, b in ends])
        for x in rng.uniform(-0.7, 0.7, (20, 2)):
            qx, qy, d = _nearest_in_polygon(hull, *x)
            if d == 0.0:
                assert (qx, qy) == tuple(x)
                continue
            brute = np.linalg.norm(samples - x, axis=1).min()
            assert d <= brute + 1e-12 and d > brute - 2e-3
            assert _nearest_in_polygon(hull, qx, qy)[2] < 1e-9
    # One sole alone: its own rectangle.
    pos, rot = _two_feet(rng)
    hull = support_polygon(pos, rot, HX, HY, np.array([True, False]))
    assert len(hull) == 4
    np.testing.assert_allclose(sorted(map(tuple, hull)), sorted(map(tuple, _corners(pos, rot)[:4])))


def test_the_floor_wrench_is_split_between_the_feet_with_its_cop_where_the_law_put_it() -> None:
    gains = np.array([60.0, 15.0, 0.5, 3.0, 400.0, 40.0, 0.7, 100.0, 10.0, 0.03])
    rng = np.random.default_rng(5)
    for _ in range(30):
        pos = np.zeros((2, 3))
        # Feet side by side, the CoM between them (the law's CoP then needs no clamp).
        pos[1, :2] = (rng.uniform(-0.03, 0.03), rng.uniform(0.15, 0.3))
        rot = np.array([np.eye(3), np.eye(3)])
        com = np.array([*(0.5 * pos[1, :2] + rng.uniform(-0.02, 0.02, 2)), 0.9])
        vel = np.array([*rng.uniform(-0.05, 0.05, 2), 0.0])
        wrenches, cop = np.empty((2, 6)), np.empty(2)
        args = np.array([2.0, HX, HY, 0.92, 0.86])
        _double_stance_wrenches(
            com, vel, np.zeros(3), np.eye(3), com - [0, 0, 0.1], pos, rot,
            np.array([[0, 0.1, 0], [0, -0.1, 0]]), args, 0.0, gains, 30.0, 9.81, wrenches, cop,
        )  # fmt: skip
        # Every foot pushes (its share of the normal force is between 0 and all of it), and
        # the feet's forces are parallel shares of one force.
        fz = wrenches[:, 2]
        assert (fz >= 0).all() and fz.sum() > 0
        np.testing.assert_allclose(wrenches[0, :3] * fz[1], wrenches[1, :3] * fz[0], atol=1e-9)
        # The resultant's centre of pressure is the commanded one: the moments about the
        # commanded CoP of the two wrenches (each about its own sole centre) have no
        # horizontal part.
        moment = np.zeros(3)
        for i in range(2):
            r = np.array([*(pos[i, :2] - cop), 0.0])
            moment += wrenches[i, 3:] + np.cross(r, wrenches[i, :3])
        np.testing.assert_allclose(moment[:2], 0.0, atol=1e-9)
        # The CoP lies in the support polygon.
        hull = support_polygon(pos, rot, HX, HY, np.ones(2, dtype=np.bool_))
        assert _nearest_in_polygon(hull, *cop)[2] < 1e-12


def test_the_two_contact_solve_satisfies_the_equations_of_motion(sim: Simulation) -> None:
    sim.backend.restore(sim.initial)
    dyn = sim.backend.dynamics()
    m, h = dyn.mass_matrix, dyn.bias
    j1, j2 = dyn.foot_jac["right"], dyn.foot_jac["left"]
    rng = np.random.default_rng(7)
    wrenches = np.array([[5, -3, 200, 1, -2, 0.5], [-4, 2, 90, -1, 3, -0.2]], dtype=float)
    vel = rng.normal(0, 0.01, (2, 6))
    tau = np.empty(12)
    # A vanishing Tikhonov term, so that the rows hold exactly (the controller's 1e-6 trades a
    # little of the contact rows' accuracy for finite torques near a straight knee).
    assert _double_support_torques(
        m, h, j1, dyn.foot_jacdot_v["right"], j2, dyn.foot_jacdot_v["left"], wrenches, vel,
        20.0, 1e-12, 1.0 / dyn.total_mass, tau,
    )  # fmt: skip
    # Recover v̇ from the actuated rows' τ and check every row: M v̇ + h = Sᵀτ + Σ J_iᵀ λ_i,
    # and each sole's acceleration is the damped one the contact rows ask for.
    s = np.zeros((18, 12))
    s[6:, :] = np.eye(12)
    rhs = s @ tau + j1.T @ wrenches[0] + j2.T @ wrenches[1] - h
    vdot = np.linalg.solve(m, rhs)
    np.testing.assert_allclose(
        j1 @ vdot, -dyn.foot_jacdot_v["right"] - 20.0 * vel[0], rtol=0, atol=1e-6
    )
    np.testing.assert_allclose(
        j2 @ vdot, -dyn.foot_jacdot_v["left"] - 20.0 * vel[1], rtol=0, atol=1e-6
    )


def test_the_stance_after_a_follow_up_step_must_be_single_double_or_auto(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    cfg = compose_cfg("trial.max_steps=3")
    assert cfg.controller.stopping.next_step.stance == "single"  # today's N-step results
    bad = OmegaConf.to_container(cfg)
    bad["controller"]["stopping"]["next_step"]["stance"] = "both"
    with pytest.raises(ConfigError, match=r"next_step.stance='both': expected 'single'.*'auto'"):
        validate(OmegaConf.create(bad))
    bad["controller"]["stopping"]["next_step"]["stance"] = "auto"
    bad["controller"]["stopping"]["next_step"]["auto_margin"] = -0.01
    with pytest.raises(ConfigError, match=r"next_step.auto_margin=-0.01: expected a finite"):
        validate(OmegaConf.create(bad))


def _standing(com_xy: tuple[float, float], com_vel_xy: tuple[float, float]) -> RobotState:
    """The right foot just landed at the origin, the left one down 0.3 m behind and 0.2 m left."""
    return robot_state(
        time=1.0,
        com=(*com_xy, 0.8),
        com_vel=(*com_vel_xy, 0.0),
        feet={"left": ((-0.3, 0.2, 0.0), 100.0), "right": ((0.0, 0.0, 0.0), 100.0)},
    )


def test_the_auto_stance_takes_both_feet_where_only_both_soles_hold_the_capture_point(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    cfg = compose_cfg("trial.max_steps=3")
    sim = Simulation(cfg)
    try:
        ctrl, kin = sim.ctrl, sim.kin
    finally:
        sim.close()
    w = float(np.sqrt(float(cfg.gravity) / 0.8))

    def holds(xi: tuple[float, float], margin: float = 0.0) -> bool:
        # A CoM at rest over the capture point ξ (ξ = c + v/ω with v = 0): ξ = c.
        state = _standing(xi, (0.0, 0.0))
        return holds_capture_point(ctrl, kin, state, "right", margin)

    assert holds((-0.15, 0.1))  # between the soles: only both hold it
    assert not holds((0.0, 0.0))  # over the new sole: it holds ξ alone
    assert not holds((0.3, -0.2))  # beyond both: neither does
    assert not holds((0.0, 0.15))  # beside the hull, 4 cm out
    assert holds((0.0, 0.15), margin=0.05)
    # The capture point, not the CoM: a CoM over the new sole moving toward the trailing foot.
    moving = _standing((0.0, 0.0), (-0.15 * w, 0.1 * w))
    assert holds_capture_point(ctrl, kin, moving, "right", 0.0)
    # A trailing foot in the air (after a hop) holds nothing.
    raised = _standing((-0.15, 0.1), (0.0, 0.0))
    f = raised.feet["left"]
    raised.feet["left"] = FootState(f.pos, f.rot, f.lin_vel, f.ang_vel, 0.0, f.cop)
    assert not holds_capture_point(ctrl, kin, raised, "right", 0.0)


NO_HOP = "controller.stepping.hop.enabled=false"


@pytest.fixture(scope="module")
def double_finish(compose_cfg: Callable[..., DictConfig]) -> Iterator[Simulation]:
    sim = Simulation(
        compose_cfg("trial.max_steps=3", "controller.stopping.next_step.stance=double", NO_HOP)
    )
    yield sim
    sim.close()


@pytest.mark.slow
def test_a_push_the_single_stance_cannot_stop_ends_stopped_on_both_feet(
    compose_cfg: Callable[..., DictConfig], double_finish: Simulation
) -> None:
    # 550 N toward the back (and a little to the right), first step without the hop (which
    # stops this push in one): with the trailing foot lifted after each step the robot falls
    # after the third; kept down after the second step, it stops.
    push = PushSpec(force=550.0, angle_deg=198.0, duration=0.05)
    single = Simulation(compose_cfg("trial.max_steps=3", NO_HOP))
    try:
        assert single.run(TrialSpec(push=push)).outcome == "fell"
    finally:
        single.close()
    t_push = double_finish.t0 + float(double_finish.cfg.trial.push_start)
    audit = PhysicsAudit(double_finish, (t_push, t_push + 0.05))
    try:
        r = double_finish.run(TrialSpec(push=push, record=True))
    finally:
        audit.close()
    assert (r.outcome, r.steps) == ("stopped", 2)
    ts = r.timeseries
    assert ts is not None
    assert ts["phase"][-1] == "double"
    # Stopped with both feet carrying the robot, about half each.
    left, right = ts["left_force"][-1], ts["right_force"][-1]
    assert min(left, right) > 0.3 * (left + right)
    assert audit.outside == 0 and audit.over == 0
