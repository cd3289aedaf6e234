"""Pictures and the files behind them: the standard URDF, film strips, videos, Fig. 1, push
strength as physics and the LIPM capture bound."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest
from omegaconf import DictConfig

from pushrec import capture_bound as cb
from pushrec import filmstrip, urdf
from pushrec import robot as rb
from pushrec.config import (
    ControllerConfig,
    FilmstripConfig,
    RobotConfig,
    VideoConfig,
    to_schema,
)
from pushrec.experiments import trial as trial_experiment
from pushrec.filmstrip import TARGET_RGBA, FilmstripRecorder, Scene
from pushrec.mjcf import compile_model
from pushrec.records import PushSpec, TrialSpec
from pushrec.summary import push_strength
from pushrec.trial import Simulation
from pushrec.video import VideoRecorder
from tests.conftest import BACKENDS, pushrec, run_dir, simulation

pytestmark = pytest.mark.slow  # renders frames and simulates trials


@pytest.fixture(scope="module")
def desc(compose_cfg: Callable[..., DictConfig]) -> rb.RobotDescription:
    return rb.describe(to_schema(compose_cfg().robot, RobotConfig))


# --- the standard URDF --------------------------------------------------------------------------


def strict_urdf_problems(text: str, capfd: pytest.CaptureFixture[str]) -> list[str]:
    """What urdfdom (through pinocchio) rejects in a URDF, or builds other than written.

    urdfdom logs a geometry it cannot parse and pinocchio then drops it, so the check is both:
    no error from the parser, and every ``<visual>`` and ``<collision>`` element of the file
    built, with its shape and size.
    """
    import pinocchio as pin

    capfd.readouterr()
    model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    built = {
        kind: pin.buildGeomFromUrdfString(model, text, getattr(pin.GeometryType, kind.upper()))
        for kind in ("visual", "collision")
    }
    out, err = capfd.readouterr()
    problems = [ln for ln in (out + err).splitlines() if "Error" in ln or "Warning" in ln]
    root = ET.fromstring(text)
    for kind, geoms in built.items():
        written = [
            (link.get("name"), el.find("geometry")[0])  # type: ignore[index]
            for link in root.iter("link")
            for el in link.findall(kind)
        ]
        objects = list(geoms.geometryObjects)
        if len(objects) != len(written):
            problems.append(f"{kind}: {len(written)} elements written, {len(objects)} built")
            continue
        for (link, shape), obj in zip(written, objects, strict=True):
            g = obj.geometry
            if model.frames[obj.parentFrame].name != link:
                problems.append(f"{kind} {obj.name} on {model.frames[obj.parentFrame].name}")
            if shape.tag == "cylinder":
                got = (type(g).__name__, g.radius, 2 * g.halfLength)
                want = ("Cylinder", float(shape.get("radius")), float(shape.get("length")))
            elif shape.tag == "sphere":
                got = (type(g).__name__, g.radius)
                want = ("Sphere", float(shape.get("radius")))
            elif shape.tag == "box":
                got = (type(g).__name__, *(2 * np.asarray(g.halfSide)))
                want = ("Box", *(float(x) for x in shape.get("size").split()))
            else:
                problems.append(f"{kind} of {link}: <{shape.tag}> is not URDF geometry")
                continue
            if got[0] != want[0] or not np.allclose(got[1:], want[1:], rtol=1e-5):
                problems.append(f"{kind} of {link}: wrote {want}, built {got}")
    return problems


def test_urdf_passes_a_strict_parser(desc: rb.RobotDescription, capfd) -> None:
    assert strict_urdf_problems(urdf.to_urdf(desc), capfd) == []


def test_the_strict_check_rejects_a_capsule(capfd) -> None:
    # The negative control: the URDF this project wrote before (PyBullet's capsule) fails.
    capsule = """<?xml version="1.0"?><robot name="r"><link name="a">
      <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>
      </inertial><visual><geometry><capsule radius="0.05" length="0.3"/></geometry></visual>
      <collision><geometry><capsule radius="0.05" length="0.3"/></geometry></collision>
    </link></robot>"""
    problems = strict_urdf_problems(capsule, capfd)
    assert any("elements written" in p for p in problems), problems


def test_urdf_uses_only_urdf_geometry_and_keeps_the_capsules_shape(
    desc: rb.RobotDescription,
) -> None:
    root = ET.fromstring(urdf.to_urdf(desc))
    tags = {g[0].tag for g in root.iter("geometry")}
    assert tags <= {"box", "cylinder", "sphere"}, tags
    thigh = desc.link("left_thigh").geoms[0]
    half = thigh.size[1]
    link = next(lk for lk in root.iter("link") if lk.get("name") == "left_thigh")
    shapes = sorted(
        (c.find("geometry")[0].tag, round(float(c.find("origin").get("xyz").split()[2]), 6))  # type: ignore[index, union-attr]
        for c in link.findall("collision")
    )
    z = thigh.pos[2]
    # A capsule: a cylinder of its length between two spheres of its radius (6 digits written).
    assert shapes == [
        ("cylinder", round(z, 6)),
        ("sphere", round(z - half, 6)),
        ("sphere", round(z + half, 6)),
    ]


def test_pybullet_loads_the_capsules_as_cylinder_and_spheres(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    import pybullet
    from hydra.utils import instantiate

    cfg = compose_cfg("backend=pybullet")
    d = rb.describe(to_schema(cfg.robot, RobotConfig))
    be = instantiate(cfg.backend, _partial_=True)(robot=d)
    try:
        c = be.client
        link = next(
            j
            for j in range(c.getNumJoints(be.body))
            if c.getJointInfo(be.body, j)[12] == b"left_shin"
        )
        kinds = sorted(s[2] for s in c.getCollisionShapeData(be.body, link))
        assert kinds == sorted([pybullet.GEOM_CYLINDER, pybullet.GEOM_SPHERE, pybullet.GEOM_SPHERE])
    finally:
        be.close()


def test_both_simulators_draw_the_same_pelvis_and_head(desc: rb.RobotDescription) -> None:
    """Visual only: the physics URDF has no visual element, the MJCF's extras take no contact."""
    mj = compile_model(desc, timestep=0.001, gravity=9.81)
    torso = next(
        lk for lk in ET.fromstring(urdf.to_urdf(desc)).iter("link") if lk.get("name") == "torso"
    )
    drawn = {
        (v.find("geometry")[0].tag, tuple(float(x) for x in v.find("origin").get("xyz").split()))  # type: ignore[index, union-attr]
        for v in torso.findall("visual")
    }
    for name in ("pelvis", "head"):
        g = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_GEOM, name)
        assert mj.geom_contype[g] == 0 and mj.geom_conaffinity[g] == 0
        kind = "box" if mj.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX else "sphere"
        assert (kind, tuple(round(float(x), 6) for x in mj.geom_pos[g])) in drawn, name
    assert len(drawn) == 3  # the torso box, the pelvis, the head
    assert "<visual>" not in urdf.to_urdf(desc, visuals=False)


def test_urdf_inertias_as_parsed_by_urdfdom_match_the_mjcf(desc: rb.RobotDescription) -> None:
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf.to_urdf(desc), pin.JointModelFreeFlyer())
    mj = compile_model(desc, timestep=0.001, gravity=9.81)
    assert pin.computeTotalMass(model) == pytest.approx(desc.cfg.total_mass, rel=1e-6)
    for lk in desc.links:
        joint = model.frames[model.getFrameId(lk.name)].parentJoint
        bid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, lk.name)
        inertia = model.inertias[joint]
        assert inertia.mass == pytest.approx(mj.body_mass[bid], rel=1e-5), lk.name
        np.testing.assert_allclose(inertia.lever, mj.body_ipos[bid], atol=1e-6, err_msg=lk.name)
        np.testing.assert_allclose(
            np.diag(inertia.inertia), mj.body_inertia[bid], rtol=1e-4, err_msg=lk.name
        )


# --- render: false | true | video ---------------------------------------------------------------


def test_render_takes_false_true_or_video(compose_cfg: Callable[..., DictConfig]) -> None:
    mode = filmstrip.render_mode
    assert mode(compose_cfg("render=false").render) == "none"
    assert mode(compose_cfg("render=true").render) == "filmstrip"
    assert mode(compose_cfg("render=video").render) == "video"
    assert mode(compose_cfg().render) == "none"  # the YAML default, a boolean
    with pytest.raises(ValueError, match="render='movie'; expected false, true"):
        mode(compose_cfg("render=movie").render)


def _scene(sim: Simulation, cfg: DictConfig, push: PushSpec) -> Scene:
    return filmstrip.scene_of(sim, cfg, push)


def _period(sim: Simulation) -> float:
    return sim.control_period


SMALL = ("filmstrip.width=80", "filmstrip.height=96", "video.width=64", "video.height=48")


def test_a_trial_is_identical_with_rendering_on_and_off(
    backend_sim: Simulation, compose_cfg: Callable[..., DictConfig]
) -> None:
    cfg = compose_cfg(*SMALL)
    push = PushSpec(force=350.0, angle_deg=90.0, duration=0.05)
    spec = TrialSpec(push=push, record=True)
    plain = backend_sim.run(spec)
    scene = _scene(backend_sim, cfg, push)
    film = FilmstripRecorder(
        backend_sim.backend,
        to_schema(cfg.filmstrip, FilmstripConfig),
        scene,
        control_period=_period(backend_sim),
    )
    video = VideoRecorder(
        backend_sim.backend,
        to_schema(cfg.video, VideoConfig),
        scene,
        control_period=_period(backend_sim),
    )

    def both(state, target) -> None:  # type: ignore[no-untyped-def]
        film(state, target)
        video(state, target)

    seen = backend_sim.run(spec, observer=both)
    assert plain.outcome == "stopped"
    assert len(film.frames) == film.cfg.frames and video.frame_count > 100  # it did render
    assert seen.summary() == plain.summary()
    assert plain.timeseries is not None and seen.timeseries is not None
    for key, values in plain.timeseries.items():
        np.testing.assert_array_equal(seen.timeseries[key], values, err_msg=key)


@pytest.mark.parametrize("backend", BACKENDS)
def test_render_video_writes_a_playable_mp4(
    backend: str, compose_cfg: Callable[..., DictConfig], tmp_path: Path
) -> None:
    cfg = compose_cfg(
        f"backend={backend}",
        "render=video",
        "push.force=350",
        "push.angle_deg=90",
        "trial.duration=0.6",
        "video.width=128",
        "video.height=96",
    )
    summary = trial_experiment.run(cfg, tmp_path)
    reader = imageio.get_reader(tmp_path / "trial.mp4")
    try:
        count = reader.count_frames()
        assert reader.get_meta_data()["size"] == (128, 96)
        assert reader.get_data(count - 1).shape == (96, 128, 3)
    finally:
        reader.close()
    # Frames on the control ticks the trial ran (the last tick ends it and is not drawn): one
    # every 1/fps s in real time, one every 1/(fps·4) s in the slow part from the push on.
    v = cfg.video
    period = 1.0 / float(cfg.controller.control_hz)
    ticks = round(summary["end_time"] / period)
    real = len(range(0, ticks, round(1 / (v.fps * period))))
    lo = round((float(cfg.trial.push_start) + v.slow_start) / period)
    hi = round((float(cfg.trial.push_start) + v.slow_start + v.slow_duration) / period)
    step = round(1 / (v.fps * v.slow_motion * period))
    slow = len(range(max(lo, 0), min(hi, ticks), step))
    assert count == summary["video_frames"] == real + slow
    assert summary["push"]["impulse"] == pytest.approx(17.5)


def test_film_strip_draws_the_frames_asked_or_says_why_not(
    sim: Simulation, compose_cfg: Callable[..., DictConfig]
) -> None:
    push = PushSpec(force=350.0, angle_deg=90.0, duration=0.05)
    for frames in (18, 400):
        cfg = compose_cfg(*SMALL, f"filmstrip.frames={frames}")
        film = FilmstripRecorder(
            sim.backend,
            to_schema(cfg.filmstrip, FilmstripConfig),
            _scene(sim, cfg, push),
            control_period=_period(sim),
        )
        result = sim.run(TrialSpec(push=push), observer=film)
        n = len(film.frames)
        np.testing.assert_allclose(film.times, 0.04 * np.arange(n), atol=1e-9)
        note = film.shortfall(result.end_time, result.outcome)
        if frames == 18:
            assert n == 18 and note is None
        else:
            assert 18 < n < 400
            assert note is not None and f"{n} of filmstrip.frames=400" in note, note


def test_a_frame_interval_off_the_control_ticks_is_refused(
    sim: Simulation, compose_cfg: Callable[..., DictConfig]
) -> None:
    cfg = compose_cfg("filmstrip.frame_interval=0.025")
    with pytest.raises(ValueError, match=r"filmstrip.frame_interval=0.025 s is not a whole"):
        FilmstripRecorder(
            sim.backend,
            to_schema(cfg.filmstrip, FilmstripConfig),
            _scene(sim, cfg, PushSpec(force=0.0, angle_deg=0.0, duration=0.05)),
            control_period=_period(sim),
        )


def _changed_centroid(backend, camera: dict, marker: dict) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    bare = backend.render(width=160, height=200, markers=[], camera=camera)
    marked = backend.render(width=160, height=200, markers=[marker], camera=camera)
    changed = np.any(np.abs(marked.astype(int) - bare.astype(int)) > 30, axis=2)
    rows, cols = np.nonzero(changed)
    return np.array([cols.mean(), rows.mean()]), marked[changed].mean(axis=0)


def test_pybullet_pictures_carry_the_markers_where_mujoco_draws_them(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    camera = {"lookat": np.array([0.1, 0.0, 0.7]), "distance": 3.0, "azimuth": 135.0}
    camera["elevation"] = -10.0
    disc = {
        "kind": "disc",
        "pos": (0.45, 0.25, 0.002),  # on the floor ahead of the robot, clear of its feet
        "size": (0.05, 0.002, 0.0),
        "rgba": TARGET_RGBA,
    }
    where = {}
    for name in BACKENDS:
        sim = simulation(compose_cfg, name)
        before = sim.initial_state()
        centre, colour = _changed_centroid(sim.backend, camera, disc)
        after = sim.backend.state()
        np.testing.assert_array_equal(after.com, before.com)  # drawing moved nothing
        assert colour[1] > colour[0] + 40 and colour[1] > colour[2] + 40, (name, colour)
        where[name] = centre
    # The same camera and projection: the disc lands on the same pixels (slack: MuJoCo draws
    # a thin cylinder with its rim and antialiasing, PyBullet a flat polygon).
    np.testing.assert_allclose(where["pybullet"], where["mujoco"], atol=3.0)


def test_pybullet_pictures_show_the_robot_as_it_is_simulated(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    """The physics client has no renderer; a second client poses a visual copy to draw."""
    sim = simulation(compose_cfg, "pybullet")
    be = sim.backend
    c = be.client
    r = sim.run(TrialSpec(push=PushSpec(force=250.0, angle_deg=90.0, duration=0.05)))
    assert r.outcome != "error"
    camera = {"lookat": np.array([0.0, 0.0, 0.6]), "distance": 2.5, "azimuth": 180.0}
    image = be.render(width=120, height=160, markers=[], camera={**camera, "elevation": -5.0})
    pc, body = be._picture[0], be._picture[1]
    for got, want in zip(
        pc.getBasePositionAndOrientation(body),
        c.getBasePositionAndOrientation(be.body),
        strict=True,
    ):
        np.testing.assert_allclose(got, want, atol=1e-12)
    q = [s[0] for s in c.getJointStates(be.body, be.joints)]
    q_picture = [s[0] for s in pc.getJointStates(body, be._picture[3])]
    np.testing.assert_allclose(q_picture, q, atol=1e-12)
    px = image.reshape(-1, 3).astype(int)
    for part in ("left", "right", "torso"):
        want = np.array(rb.RGBA[part][:3]) * 255
        assert (np.abs(px - want).max(axis=1) < 60).sum() > 20, part  # each part is in sight


# --- push strength and the capture bound --------------------------------------------------------


def test_push_strength_is_the_impulse_and_the_velocity_change() -> None:
    s = push_strength(550.0, 0.05, 28.84)
    assert s["impulse"] == pytest.approx(27.5)
    assert s["delta_v"] == pytest.approx(27.5 / 28.84)


def test_capture_bound_is_koolens() -> None:
    w, t, r, step = 3.3, 0.3, np.array([0.05]), np.array([0.5])
    one = cb.capture_bound(1, omega=w, swing_time=t, first=step, second=step, reach=r)
    assert one[0] == pytest.approx(w * (0.05 + 0.5 * np.exp(-w * t)))
    many = cb.capture_bound(60, omega=w, swing_time=t, first=step, second=step, reach=r)
    assert many[0] == pytest.approx(w * (0.05 + 0.5 / (np.exp(w * t) - 1)))
    none = cb.capture_bound(0, omega=w, swing_time=t, first=step, second=step, reach=r)
    assert none[0] == pytest.approx(w * 0.05)


def test_the_bound_follows_the_controllers_swing_rule(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    cfg = compose_cfg()
    ctrl = to_schema(cfg.controller, ControllerConfig)
    robot = to_schema(cfg.robot, RobotConfig)
    reach = cb.step_reach(np.array([0.0, 90.0, 180.0, 270.0]), ctrl, robot)
    longest = ctrl.swing.max_step
    # Every direction: the longest step (one sample of the target line short at most); to the
    # right the left foot crosses in front of the support foot and may land beside it.
    np.testing.assert_allclose(reach, longest, atol=longest / cb.REACH_SAMPLES)
    # Without crossing steps no step lands straight to the right (the swing rule's spot is a
    # tandem step ahead of the support shin); the other directions keep their reach.
    tandem_ctrl = replace(ctrl, stepping=replace(ctrl.stepping, crossing=False))
    tandem = cb.step_reach(np.array([0.0, 90.0, 180.0, 270.0]), tandem_ctrl, robot)
    np.testing.assert_allclose(tandem[:3], reach[:3])
    assert tandem[3] == 0.0
    angles = np.arange(0.0, 360.0, 30.0)
    b = cb.bounds(angles, ctrl, robot, lipm_height=0.9, swing_time=0.25, steps=(1, 2, 3))
    assert np.all(b[1] <= b[2] + 1e-12) and np.all(b[2] <= b[3] + 1e-12)
    half = (robot.foot_length / 2 - ctrl.balance.cop_margin, 0.0)
    assert cb.cop_reach(np.array([0.0]), half)[0] == pytest.approx(0.0915)


# --- Fig. 1 and the off-line report, from a smoke run ------------------------------------------


@pytest.mark.slow
def test_offline_report_and_fig1_from_a_smoke_run(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    offline = pushrec(
        "experiment=offline_smoke",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.run.dir={runs}/day/00-00-00-offline_smoke",
    )
    out = run_dir(offline)
    summary = json.loads((out / "summary.json").read_text())
    for key in ("test.delta_v_max", "train.impulse_min", "bound.swing_time"):
        assert key in summary, key
    assert summary["test.impulse_max"] == pytest.approx(350.0 * 0.05)
    assert (out / "fig_capture_bound.png").is_file()
    import pandas as pd

    test = pd.read_csv(out / "test.csv")
    np.testing.assert_allclose(test["impulse"], test["force"] * test["duration"])
    np.testing.assert_allclose(test["delta_v"], test["impulse"] / 28.84)
    assert {"impulse", "delta_v"} <= set(pd.read_csv(out / "train.csv").columns)
    learner = next(out.glob("learner.*"))

    small = ("filmstrip.width=96", "filmstrip.height=120", "push.force=350", "tracking=none")
    found = pushrec("experiment=fig1", f"fig1.runs={runs}", *small, f"hydra.run.dir={tmp_path}/f")
    assert f"fig1: learner {learner}" in found.stdout
    fig = json.loads((run_dir(found) / "summary.json").read_text())
    assert fig["learner_file"] == str(learner)
    assert fig["lipm.outcome"] in ("stopped", "fell", "stepped", "timeout")
    assert fig["learned.offset"] is not None and any(abs(x) > 1e-6 for x in fig["learned.offset"])
    assert fig["lipm.offset"] == [0.0, 0.0]
    image = imageio.imread(run_dir(found) / "fig1.png")
    assert image.shape[0] > 2 * 120 and image.shape[1] >= 10 * 96  # two strips of ten frames

    given = pushrec(
        "experiment=fig1", f"learner.load={learner}", *small, f"hydra.run.dir={tmp_path}/g"
    )
    again = json.loads((run_dir(given) / "summary.json").read_text())
    assert again["learned.desired_step"] == fig["learned.desired_step"]

    none = pushrec("experiment=fig1", f"fig1.runs={tmp_path}/empty", "tracking=none", check=False)
    assert none.returncode != 0
    assert "found no off-line run with a saved learner" in none.stderr
