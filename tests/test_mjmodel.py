"""The compiled state read: MuJoCo's C functions called from kernels, as the bindings give them."""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
import pytest
from hydra.utils import instantiate

from pushrec import robot as rb
from pushrec.backends import mjmodel
from pushrec.backends.mjmodel import ModelView
from pushrec.config import RobotConfig, to_schema


@pytest.fixture(scope="module")
def model(compose_cfg: Callable) -> mujoco.MjModel:
    """The MuJoCo backend's model, as the default config builds it."""
    cfg = compose_cfg()
    desc = rb.describe(to_schema(cfg.robot, RobotConfig))
    return instantiate(cfg.backend, _partial_=True)(robot=desc).model


def _moving(model: mujoco.MjModel) -> mujoco.MjData:
    """The robot in a posture of its own, every dof moving."""
    d = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    d.qpos[2] = 0.9
    d.qpos[7:] = rng.uniform(-0.3, 0.3, model.nq - 7)
    d.qvel[:] = rng.uniform(-1.0, 1.0, model.nv)
    mujoco.mj_forward(model, d)
    return d


def test_the_compiled_reads_equal_the_bindings(model: mujoco.MjModel) -> None:
    d = _moving(model)
    view = ModelView(model, d)
    state, dyn = view.state(0.0, False), view.dynamics()
    mass = np.empty((model.nv, model.nv))
    mujoco.mj_fullM(model, d, mass)
    assert np.array_equal(dyn.mass_matrix, mass)
    assert np.array_equal(dyn.bias, d.qfrc_bias - d.qfrc_passive)
    for side in rb.SIDES:
        site, body = view.sole[side], view.foot_body[side]
        lin, ang = np.empty((3, model.nv)), np.empty((3, model.nv))
        mujoco.mj_jac(model, d, lin, ang, d.site_xpos[site], body)
        assert np.array_equal(dyn.foot_jac[side], np.vstack([lin, ang]))
        mujoco.mj_jacDot(model, d, lin, ang, d.site_xpos[site], body)
        assert np.array_equal(dyn.foot_jacdot_v[side], np.vstack([lin, ang]) @ d.qvel)
        vel = np.empty(6)
        mujoco.mj_objectVelocity(model, d, mujoco.mjtObj.mjOBJ_SITE, site, vel, 0)
        foot = state.feet[side]
        assert np.array_equal(foot.ang_vel, vel[:3]) and np.array_equal(foot.lin_vel, vel[3:])
        assert np.any(foot.lin_vel != 0.0)
    mujoco.mj_subtreeVel(model, d)
    assert np.array_equal(state.com_vel, d.subtree_linvel[view.torso])
    assert np.array_equal(state.angmom, d.subtree_angmom[view.torso])


def test_a_read_that_disagrees_with_the_bindings_is_refused(
    model: mujoco.MjModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    """What a MuJoCo release with another C signature would do: the view is not built."""
    real = mjmodel._read_dynamics

    def off_by_one(*args: object) -> None:
        real(*args)
        args[5][0, 0] += 1.0  # type: ignore[index]  # the mass matrix

    monkeypatch.setattr(mjmodel, "_read_dynamics", off_by_one)
    with pytest.raises(RuntimeError, match="compiled state read disagrees"):
        ModelView(model, _moving(model))


def test_the_check_puts_the_data_back(model: mujoco.MjModel) -> None:
    d = _moving(model)
    qpos, qvel = d.qpos.copy(), d.qvel.copy()
    ModelView(model, d)
    assert np.array_equal(d.qpos, qpos) and np.array_equal(d.qvel, qvel)
