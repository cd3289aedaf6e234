"""Pictures and the files behind them: the standard URDF, film strips, videos, Fig. 1, push
strength as physics and the LIPM capture bound."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable

import mujoco
import numpy as np
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec import robot as rb
from pushrec import urdf
from pushrec.config import RobotConfig, to_schema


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


def test_urdf_inertias_as_parsed_by_urdfdom_match_the_mjcf(desc: rb.RobotDescription) -> None:
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf.to_urdf(desc), pin.JointModelFreeFlyer())
    mj = mujoco.MjModel.from_xml_string(rb.to_mjcf(desc, timestep=0.001, gravity=9.81))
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


_ = OmegaConf  # used by the tests below
