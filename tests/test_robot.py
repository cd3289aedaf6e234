"""The compiled model against the paper's Table I, and honest-physics properties of the model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from pushrec import robot as rb
from pushrec.trial import Simulation

TABLE_I = {
    "total_mass": 28.84,
    "body_mass": 16.0,
    "leg_mass": 6.42,
    "leg_length": 0.911,
    "standing_com_height": 0.945,
    "foot_width": 0.1,
    "foot_length": 0.203,
}


def _within(value: float, expected: float, rel: float = 0.01) -> bool:
    return abs(value - expected) <= rel * abs(expected)


@pytest.fixture(scope="module")
def model(sim: Simulation) -> mujoco.MjModel:
    return sim.backend.model  # type: ignore[attr-defined]


def _standing(model: mujoco.MjModel) -> mujoco.MjData:
    """Both legs straight, soles on the floor."""
    d = mujoco.MjData(model)
    d.qpos[2] = TABLE_I["leg_length"]
    mujoco.mj_forward(model, d)
    return d


def test_masses_match_table_i(model: mujoco.MjModel) -> None:
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, rb.TORSO)
    assert _within(float(model.body_subtreemass[torso]), TABLE_I["total_mass"])
    assert _within(float(model.body_mass[torso]), TABLE_I["body_mass"])
    for side in rb.SIDES:
        hip = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{side}_hip_yaw_link")
        assert _within(float(model.body_subtreemass[hip]), TABLE_I["leg_mass"]), side


def test_lengths_and_feet_match_table_i(model: mujoco.MjModel) -> None:
    d = _standing(model)
    for side in rb.SIDES:
        hip = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_hip_pitch")
        foot = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{side}_foot_g0")
        sole_z = d.geom_xpos[foot][2] - model.geom_size[foot][2]
        assert _within(float(d.xanchor[hip][2] - sole_z), TABLE_I["leg_length"]), side
        assert abs(sole_z) < 1e-9
        assert _within(2 * float(model.geom_size[foot][0]), TABLE_I["foot_length"])
        assert _within(2 * float(model.geom_size[foot][1]), TABLE_I["foot_width"])
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, rb.TORSO)
    assert _within(float(d.subtree_com[torso][2]), TABLE_I["standing_com_height"])


def test_twelve_torque_actuated_joints_with_limits(model: mujoco.MjModel, sim: Simulation) -> None:
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(model.nu)]
    assert names == rb.joint_names()
    assert len(names) == 12
    for i, name in enumerate(names):
        assert model.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT
        assert (
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, model.actuator_trnid[i, 0]) == name
        )
        assert model.actuator_gaintype[i] == mujoco.mjtGain.mjGAIN_FIXED  # a plain motor
        assert model.actuator_biastype[i] == mujoco.mjtBias.mjBIAS_NONE
        limit = getattr(sim.desc.cfg.joints, name.split("_", 1)[1]).torque_limit
        assert model.actuator_ctrllimited[i] and model.actuator_forcelimited[i]
        np.testing.assert_allclose(model.actuator_forcerange[i], [-limit, limit])
        joint = model.actuator_trnid[i, 0]
        assert model.jnt_limited[joint]


def test_no_equality_constraints_welds_or_fixed_feet(model: mujoco.MjModel) -> None:
    assert model.neq == 0
    assert model.njnt == 13  # one free joint + 12 hinges
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert all(model.jnt_type[1:] == mujoco.mjtJoint.mjJNT_HINGE)
    assert model.body_weldid[1] != 0  # the torso is not welded to the world
    assert np.all(model.body_mocapid == -1)


def test_legs_collide_with_each_other_but_not_themselves(model: mujoco.MjModel) -> None:
    def collide(g1: str, g2: str) -> bool:
        a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g1)
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g2)
        return bool(
            (model.geom_contype[a] & model.geom_conaffinity[b])
            or (model.geom_contype[b] & model.geom_conaffinity[a])
        )

    assert collide("left_foot_g0", "right_foot_g0")
    assert collide("left_shin_g0", "right_shin_g0")
    assert collide("left_thigh_g0", "right_foot_g0")
    assert collide("left_foot_g0", rb.FLOOR)
    assert not collide("left_thigh_g0", "left_foot_g0")


def test_stepping_under_noise_raises_no_warning(sim: Simulation) -> None:
    be = sim.backend
    be.restore(sim.initial)
    rng = np.random.default_rng(0)
    base = sim.control_systems((0.0, 0.0), None)
    for _ in range(500):
        s = be.state()
        tau = base(s, be.dynamics()) + rng.normal(0.0, 0.05, 12) * be.torque_limits
        be.step(tau, sim.decimation)
    assert be.warnings() == {}


@pytest.fixture(scope="module")
def bullet(compose_cfg):
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    cfg = compose_cfg("backend=pybullet")
    desc = rb.describe(OmegaConf.to_object(cfg.robot))  # type: ignore[arg-type]
    be = instantiate(cfg.backend, _partial_=True)(robot=desc)
    yield be
    be.close()


def test_urdf_as_loaded_by_pybullet_matches_the_compiled_mjcf(
    bullet, model: mujoco.MjModel
) -> None:
    import pybullet

    c, body = bullet.client, bullet.body
    names = {c.getJointInfo(body, j)[12].decode(): j for j in range(c.getNumJoints(body))}
    names[rb.TORSO] = -1
    assert len(names) == model.nbody - 1 == 13
    for name, link in names.items():
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        info = c.getDynamicsInfo(body, link)
        assert info[0] == pytest.approx(model.body_mass[bid], rel=0.01), name
        np.testing.assert_allclose(info[2], model.body_inertia[bid], rtol=0.01, err_msg=name)
        np.testing.assert_allclose(info[3], model.body_ipos[bid], atol=1e-6, err_msg=name)
    for j in range(c.getNumJoints(body)):
        ji = c.getJointInfo(body, j)
        assert ji[2] == pybullet.JOINT_REVOLUTE
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, ji[1].decode())
        np.testing.assert_allclose(ji[13], model.jnt_axis[jid], atol=1e-9)
        np.testing.assert_allclose([ji[8], ji[9]], model.jnt_range[jid], rtol=0.01, atol=1e-9)
        act = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, ji[1].decode())
        assert ji[10] == pytest.approx(model.actuator_forcerange[act][1], rel=0.01)


def test_standing_com_height_agrees_between_the_loaded_models(
    bullet, model: mujoco.MjModel
) -> None:
    c, body = bullet.client, bullet.body
    bullet.set_configuration(
        np.array([0.0, 0.0, TABLE_I["leg_length"]]), np.array([1.0, 0, 0, 0]), np.zeros(12)
    )
    masses, points = [], []
    for link in range(-1, c.getNumJoints(body)):
        masses.append(c.getDynamicsInfo(body, link)[0])
        pos = (
            c.getBasePositionAndOrientation(body)[0] if link < 0 else c.getLinkState(body, link)[0]
        )
        points.append(pos)
    com_pb = np.average(np.array(points), axis=0, weights=masses)
    d = _standing(model)
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, rb.TORSO)
    assert com_pb[2] == pytest.approx(float(d.subtree_com[torso][2]), rel=0.01)
    assert com_pb[2] == pytest.approx(TABLE_I["standing_com_height"], rel=0.01)
