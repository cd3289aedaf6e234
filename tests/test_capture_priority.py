"""Capture before attitude: the stance's CMP rule, the swing's step tracking, learning targets."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest
from omegaconf import DictConfig

from pushrec import evaluation as ev
from pushrec import lipm
from pushrec.backends.base import RobotState
from pushrec.config import CmpConfig
from pushrec.controllers.balance import ground_wrench
from pushrec.controllers.kinematics import rot_axis
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.trial import Simulation


def _cmp(state: RobotState, wrench: np.ndarray, support: str) -> np.ndarray:
    """Where the wrench's force line meets the floor (LIPM: com − f·h/f_z), world xy."""
    h = max(float(state.com[2] - state.feet[support].pos[2]), 0.1)
    return state.com[:2] - wrench[:2] * h / wrench[2]


@pytest.fixture(scope="module")
def tilted(sim: Simulation) -> RobotState:
    """The initial state with the torso rolled by 0.15 rad: its attitude PD asks for a moment."""
    s = sim.initial_state()
    return replace(s, base_rot=rot_axis(np.array([1.0, 0.0, 0.0]), 0.15) @ s.base_rot)


def _law(sim: Simulation, state: RobotState, **kw: object) -> np.ndarray:
    ctrl = sim.ctrl
    foot = state.feet["right"]
    return ground_wrench(
        state,
        support="right",
        com_height=0.92,
        yaw=0.0,
        gains=ctrl.balance,
        mass=sim.backend.dynamics().total_mass,
        gravity=ctrl.gravity,
        **{"cop_xy": foot.pos[:2].copy(), **kw},
    )


def test_the_cmp_rule_keeps_the_cmp_beyond_a_clamped_cop(
    sim: Simulation, tilted: RobotState
) -> None:
    """With a clamped CoP goal, the PD may not pull the CMP back, and it goes up to max_offset
    beyond the CoP toward the goal; without a clamp, or switched off, the law is unchanged."""
    foot = tilted.feet["right"]
    edge = foot.pos[:2] + np.array([0.0, 0.04])
    pd = _cmp(tilted, _law(sim, tilted, cop_xy=edge), "right") - edge
    assert np.linalg.norm(pd) > 0.01  # the tilted torso's PD moves the CMP off the CoP
    n = -pd / np.linalg.norm(pd)  # a goal on the side the PD pulls away from
    on = CmpConfig(enabled=True, max_offset=0.05, max_tilt=20.0)
    for beyond, want in [(0.1, 0.05), (0.02, 0.02)]:
        w = _law(sim, tilted, cop_xy=edge, cop_goal=edge + beyond * n, cmp=on)
        along = float((_cmp(tilted, w, "right") - edge) @ n)
        assert along == pytest.approx(want, abs=1e-9)
        assert w[2] == pytest.approx(_law(sim, tilted, cop_xy=edge)[2])  # f_z untouched
    off = replace(on, enabled=False)
    same = _law(sim, tilted, cop_xy=edge, cop_goal=edge + 0.1 * n, cmp=off)
    assert same.tolist() == _law(sim, tilted, cop_xy=edge).tolist()
    unclamped = _law(sim, tilted, cop_xy=edge, cop_goal=edge, cmp=on)
    assert unclamped.tolist() == _law(sim, tilted, cop_xy=edge).tolist()
    # A goal on the side the PD already pushes toward: its CMP is kept where it was.
    w = _law(sim, tilted, cop_xy=edge, cop_goal=edge - 0.001 * n, cmp=on)
    assert w.tolist() == _law(sim, tilted, cop_xy=edge).tolist()
    # A torso tilted beyond max_tilt: the PD has its way again.
    steep = replace(on, max_tilt=5.0)
    w = _law(sim, tilted, cop_xy=edge, cop_goal=edge + 0.1 * n, cmp=steep)
    assert w.tolist() == _law(sim, tilted, cop_xy=edge).tolist()


def _res(outcome: str, desired: tuple[float, float], actual: tuple[float, float]) -> TrialResult:
    r = TrialResult(outcome=outcome)
    r.desired_step, r.actual_step = np.array(desired), np.array(actual)
    return r


def test_learning_targets_of_a_region_with_steps_out_of_reach() -> None:
    """The paper's centroid counts a desired step the foot did not reach; the other rules
    do not, and ``deepest`` picks the reached capture point farthest from the failures."""
    offsets = np.array([[x, y] for x in (-0.1, 0.0, 0.1) for y in (-0.1, 0.0, 0.1)])
    outcomes = {
        (-0.1, -0.1): ("fell", 0.0),
        (-0.1, 0.0): ("stopped", 0.0),
        (-0.1, 0.1): ("stopped", 0.0),
        (0.0, -0.1): ("stepped", 0.0),
        (0.0, 0.0): ("stopped", 0.0),
        (0.0, 0.1): ("stopped", 0.0),
        (0.1, -0.1): ("stepped", 0.0),
        (0.1, 0.0): ("stopped", 0.0),
        (0.1, 0.1): ("stopped", 0.3),  # out of reach: it landed 0.3 m short
    }
    results = []
    for dx, dy in offsets:
        outcome, short = outcomes[(round(dx, 1), round(dy, 1))]
        results.append(_res(outcome, (dx, dy), (dx - short, dy)))
    stopped = offsets[[r.outcome == "stopped" for r in results]]
    centroid = ev.capture_target(offsets, results, "centroid", 0.02)
    assert centroid is not None and np.allclose(centroid, stopped.mean(axis=0))
    reached = stopped[~np.all(np.isclose(stopped, [0.1, 0.1]), axis=1)]
    reachable = ev.capture_target(offsets, results, "reachable", 0.02)
    assert reachable is not None and np.allclose(reachable, reached.mean(axis=0))
    # Distance to the nearest failed or unreached offset: 0.1 for every reached capture point
    # but (-0.1, 0.1), which is 0.2 from (-0.1, -0.1) and from (0.1, 0.1).
    deepest = ev.capture_target(offsets, results, "deepest", 0.02)
    assert deepest is not None and np.allclose(deepest, [-0.1, 0.1])
    falls = [_res("fell", tuple(o), tuple(o)) for o in offsets]
    assert all(ev.capture_target(offsets, falls, rule, 0.02) is None for rule in ev.TARGET_RULES)
    with pytest.raises(ValueError, match="expected one of centroid, reachable, deepest"):
        ev.capture_target(offsets, results, "middle", 0.02)


def test_a_push_with_no_capture_region_falls_back_to_its_least_error_reached_step() -> None:
    """``fallback=least_error``: no trial stopped, so the target is the reached step that stood
    with the least stopping error; not a fall, not a step that landed out of reach."""
    offsets = np.array([[x, 0.0] for x in (-0.1, 0.0, 0.1, 0.2)])
    cases = [
        ("stepped", 0.0, 0.30),
        ("fell", 0.0, 0.01),
        ("stepped", 0.0, 0.05),
        ("stepped", 0.1, 0.02),
    ]
    results = []
    for (dx, dy), (outcome, short, energy) in zip(offsets, cases, strict=True):
        r = _res(outcome, (dx, dy), (dx - short, dy))
        r.stopping_error = energy
        results.append(r)
    for rule in ev.TARGET_RULES:
        assert ev.capture_target(offsets, results, rule, 0.02) is None  # default: none
        assert ev.capture_target(offsets, results, rule, 0.02, "none") is None
        target = ev.capture_target(offsets, results, rule, 0.02, "least_error")
        assert target is not None and np.allclose(target, [0.1, 0.0])
    # A push that has a capture region keeps its rule's target.
    results[0].outcome = "stopped"
    assert np.allclose(
        ev.capture_target(offsets, results, "reachable", 0.02, "least_error"), [-0.1, 0]
    )
    assert ev.capture_target(offsets, [results[1]] * 4, "reachable", 0.02, "least_error") is None
    with pytest.raises(ValueError, match="expected one of none, least_error"):
        ev.capture_target(offsets, results, "reachable", 0.02, "nearest")


def test_the_trial_nearest_to_stopping_counts_every_outcome_but_no_missing_stance() -> None:
    """The grid's least stopping error (``experiment=grid``'s map and ``least_error``): a fall
    counts, a trial without a stopping stance (non-finite error) does not, the sign is dropped."""
    results = [_res(o, (0.0, 0.0), (0.0, 0.0)) for o in ("stepped", "fell", "fell", "stepped")]
    for r, e in zip(results, (0.30, 0.04, float("inf"), -0.02), strict=True):
        r.stopping_error = e
    assert ev.nearest_to_stopping(results) == 3
    results[3].stopping_error = float("nan")
    assert ev.nearest_to_stopping(results) == 1
    for r in results:
        r.stopping_error = float("inf")
    assert ev.nearest_to_stopping(results) is None
    assert ev.nearest_to_stopping([]) is None


def _xi_at_touchdown(sim: Simulation, spec: TrialSpec) -> tuple[TrialResult, np.ndarray]:
    """The trial, and the LIPM capture point relative to the swing sole when it touched down."""
    seen: list[np.ndarray] = []

    def watch(state: RobotState, desired: object) -> None:
        if not seen and state.feet["left"].normal_force > 5.0 and state.com_vel[1] > 0.3:
            h = float(state.com[2] - state.feet["left"].pos[2])
            xi = lipm.capture_point(state.com[:2], state.com_vel[:2], h, sim.ctrl.gravity)
            seen.append(xi - state.feet["left"].pos[:2])

    result = sim.run(spec, observer=watch)
    return result, seen[0]


@pytest.mark.slow
def test_tracking_the_step_and_the_cmp_rule_stop_a_short_step(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    """350 N to the left, a step 4.3 cm short of the LIPM point: with the β law and the PD's
    CMP the robot does not stop; with the swing tracking the step, ξ lands nearer the sole
    centre (by a few mm: the support CoP reaches its edge early), and with the stance's CMP
    rule as well it stops."""
    spec = TrialSpec(push=PushSpec(350.0, 90.0, 0.05), offset=(0.0, -0.0429))
    old = Simulation(
        compose_cfg("controller.stepping.track_step=false", "controller.stopping.cmp.enabled=false")
    )
    tracked = Simulation(compose_cfg("controller.stopping.cmp.enabled=false"))
    both = Simulation(compose_cfg())
    r_old, xi_old = _xi_at_touchdown(old, spec)
    _, xi_tracked = _xi_at_touchdown(tracked, spec)
    r_both, _ = _xi_at_touchdown(both, spec)
    assert r_old.outcome != "stopped"
    assert abs(xi_tracked[1]) < abs(xi_old[1]) - 0.002  # the support CoP saturates early
    assert r_both.outcome == "stopped", r_both.outcome


@pytest.mark.slow
def test_a_weak_push_toward_the_support_side_gets_a_late_crossing_step(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    """150 N to the right: the decision event's LIPM point is short of the support sole's far
    edge, the later queries' beyond it. Without ``crossing_window`` (the default) the step
    stays on the left of the support foot (behind it) and the robot does not stop; with a
    window the swing is re-planned as a crossing step that lands beyond the support foot, and
    it stops. (Both without the hop, which stops this push with the support foot.)"""
    spec = TrialSpec(push=PushSpec(150.0, 270.0, 0.05), offset=(0.0, 0.0))
    no_hop = "controller.stepping.hop.enabled=false"
    late = Simulation(compose_cfg("controller.stepping.crossing_window=0.05", no_hop))
    never = Simulation(compose_cfg(no_hop))
    assert never.cfg.controller.stepping.crossing_window == 0
    support_y = float(late.initial_state().feet["right"].pos[1])
    r_late, r_never = late.run(spec), never.run(spec)
    assert r_never.outcome != "stopped"
    assert r_never.actual_step[1] > support_y - 0.05  # not beyond the sole's far edge
    assert r_late.outcome == "stopped"
    assert r_late.actual_step[1] < support_y - 0.1  # crossed


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("push.target.rule", "middle", "push.target.rule='middle': expected 'centroid'"),
        ("push.target.tolerance", -0.01, "push.target.tolerance=-0.01: expected a finite"),
        ("push.target.fallback", "nearest", "push.target.fallback='nearest': expected 'none'"),
        ("controller.stepping.crossing_window", -1.0, "crossing_window=-1.0: expected"),
        ("controller.stepping.far_side_turn_time", 0.0, "far_side_turn_time=0.0: expected"),
        ("controller.stopping.cmp.max_offset", -0.05, "cmp.max_offset=-0.05: expected"),
        ("controller.stopping.cmp.max_tilt", 120.0, "cmp.max_tilt=120.0: expected"),
    ],
)
def test_bad_capture_settings_name_the_key_and_what_is_allowed(
    compose_cfg: Callable[..., DictConfig], key: str, value: object, message: str
) -> None:
    from omegaconf import OmegaConf

    from pushrec.config import ConfigError, validate

    cfg = compose_cfg("experiment=offline_smoke")
    validate(cfg)  # the defaults pass
    bad = OmegaConf.to_container(cfg)
    node = bad
    *path, last = key.split(".")
    for part in path:
        node = node[part]
    node[last] = value
    with pytest.raises(ConfigError, match=message.replace(".", r"\.").replace("(", r"\(")):
        validate(OmegaConf.create(bad))
