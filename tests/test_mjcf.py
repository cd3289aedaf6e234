"""The MjSpec-built model equals the one the old MJCF string writer produced, field by field."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pushrec import robot as rb
from pushrec.config import RobotConfig, to_schema
from pushrec.mjcf import compile_model, to_mjcf

LEGACY = Path(__file__).resolve().parent / "data" / "table1_legacy.xml"
OPTIONS = {"integrator": "implicitfast", "cone": "elliptic", "solver": "Newton"}
OPTIONS |= {"iterations": 50, "impratio": 1.0}
# The one collision table gives the floor conaffinity 15 (it touches every part) where the old
# writer gave 1: every other geom's conaffinity holds the floor's bit, so under MuJoCo's
# either-way rule the same pairs collide (tests/test_robot.py checks the pairs). The world
# body's aggregate of its geoms' conaffinity follows.
ALLOWED = {"geom_conaffinity", "body_conaffinity"}


def _arrays(m: mujoco.MjModel) -> dict[str, np.ndarray]:
    out = {}
    for name in dir(m):
        if name.startswith("_"):
            continue
        value = getattr(m, name)
        if isinstance(value, np.ndarray):
            out[name] = value
    return out


@pytest.fixture(scope="module")
def desc(compose_cfg: Callable) -> rb.RobotDescription:
    return rb.describe(to_schema(compose_cfg().robot, RobotConfig))


def test_the_spec_compiles_to_the_legacy_model(desc: rb.RobotDescription) -> None:
    old = mujoco.MjModel.from_xml_string(LEGACY.read_text())
    new = compile_model(desc, timestep=0.001, gravity=9.81, options=OPTIONS)
    a, b = _arrays(old), _arrays(new)
    assert set(a) == set(b)
    differ = [k for k in sorted(a) if a[k].shape != b[k].shape or not np.array_equal(a[k], b[k])]
    assert set(differ) <= ALLOWED, differ
    floor = mujoco.mj_name2id(new, mujoco.mjtObj.mjOBJ_GEOM, rb.FLOOR)
    changed = np.flatnonzero(a["geom_conaffinity"] != b["geom_conaffinity"])
    assert changed.tolist() == [floor]
    assert np.flatnonzero(a["body_conaffinity"] != b["body_conaffinity"]).tolist() == [0]
    for k in ("nq", "nv", "nu", "nbody", "ngeom", "nsite", "njnt"):
        assert getattr(old, k) == getattr(new, k), k


def test_its_xml_compiles_to_the_same_model(desc: rb.RobotDescription) -> None:
    spec_model = compile_model(desc, timestep=0.001, gravity=9.81, options=OPTIONS)
    xml_model = mujoco.MjModel.from_xml_string(
        to_mjcf(desc, timestep=0.001, gravity=9.81, options=OPTIONS)
    )
    a, b = _arrays(spec_model), _arrays(xml_model)
    # MjSpec writes joint ranges in radians to 6 digits: they come back within 5e-6 rad.
    np.testing.assert_allclose(a.pop("jnt_range"), b.pop("jnt_range"), rtol=0, atol=5e-6)
    assert [k for k in a if not np.array_equal(a[k], b[k])] == []


def test_a_bad_option_names_the_key_and_the_choices(desc: rb.RobotDescription) -> None:
    with pytest.raises(ValueError, match=r"backend.cone='round'.*elliptic"):
        compile_model(desc, timestep=0.001, gravity=9.81, options={"cone": "round"})
