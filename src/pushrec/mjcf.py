"""The robot as a MuJoCo model, built with MuJoCo's own model-building API (``mujoco.MjSpec``).

One :class:`~pushrec.robot.RobotDescription` gives the scene: the floor (optional), a light,
the kinematic tree with its joints, inertias, collision geoms and sole sites, and one torque
motor per joint. Default classes carry the colours of the two legs and the torso; numbers are
rounded to 6 significant digits, as MJCF text would carry them, so the model is the same
whether it is compiled from the spec or from its XML (:func:`to_mjcf`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from pushrec import robot as rb
from pushrec.config import ConfigError

_GEOM = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
_OPTIONS = {
    "integrator": ("integrator", mujoco.mjtIntegrator, "mjINT_"),
    "cone": ("cone", mujoco.mjtCone, "mjCONE_"),
    "solver": ("solver", mujoco.mjtSolver, "mjSOL_"),
}
_INTEGRATOR_NAMES = {"implicitfast": "IMPLICITFAST", "implicit": "IMPLICIT", "rk4": "RK4"}


def _r(x: float) -> float:
    """A number as MJCF text would carry it (6 significant digits)."""
    return float(f"{x:.6g}")


def _v(xs: tuple[float, ...] | list[float] | np.ndarray) -> list[float]:
    return [_r(x) for x in xs]


def _enum(kind: str, value: str) -> int:
    _, enum, prefix = _OPTIONS[kind]
    name = _INTEGRATOR_NAMES.get(value.lower(), value.upper()) if kind == "integrator" else value
    try:
        return int(getattr(enum, prefix + name.upper()))
    except AttributeError:
        known = [n.removeprefix(prefix).lower() for n in enum.__members__ if n.startswith(prefix)]
        raise ConfigError(f"backend.{kind}={value!r}; expected one of {known}") from None


def build_spec(
    desc: rb.RobotDescription,
    *,
    timestep: float,
    gravity: float,
    options: dict[str, str | float | int] | None = None,
    floor: bool = True,
) -> mujoco.MjSpec:
    """The scene as an ``MjSpec`` (compile it with ``.compile()``).

    Args:
        desc: the robot.
        timestep: physics step, s.
        gravity: m/s², along −z.
        options: ``integrator``, ``cone``, ``solver`` (names), ``iterations``, ``impratio``.
        floor: include the floor (a model used only for its dynamics needs none).
    """
    cfg = desc.cfg
    spec = mujoco.MjSpec()
    spec.modelname = cfg.name
    spec.compiler.degree = True
    spec.compiler.autolimits = True
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = _r(timestep)
    spec.option.gravity = [0.0, 0.0, _r(-gravity)]
    for key, value in (options or {}).items():
        if key in _OPTIONS:
            setattr(spec.option, _OPTIONS[key][0], _enum(key, str(value)))
        elif key == "iterations":
            spec.option.iterations = int(value)
        elif key == "impratio":
            spec.option.impratio = _r(float(value))
        else:
            raise ConfigError(f"unknown MuJoCo option {key!r}")
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
    spec.visual.quality.shadowsize = 0
    for part, rgba in rb.RGBA.items():
        spec.add_default(part, spec.default).geom.rgba = list(rgba)
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256,
        height=256,
        rgb1=[0.82, 0.82, 0.80],
        rgb2=[0.70, 0.70, 0.68],
    )
    textures = [""] * int(mujoco.mjtTextureRole.mjNTEXROLE)
    textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = "grid"
    spec.add_material(name="grid", textures=textures, texrepeat=[10, 10], reflectance=0.0)
    world = spec.worldbody
    world.add_light(
        name="sun",
        pos=[0, 0, 4],
        dir=[0, 0, -1],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,
    )
    friction = _v([cfg.friction, cfg.spin_friction, cfg.roll_friction])
    if floor:
        group, mask = rb.COLLISION[rb.FLOOR]
        world.add_geom(
            name=rb.FLOOR,
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[20, 20, 0.1],
            material="grid",
            contype=group,
            conaffinity=mask,
            condim=3,
            friction=friction,
        )
    children: dict[str | None, list[rb.Link]] = {}
    for lk in desc.links:
        children.setdefault(lk.parent, []).append(lk)

    def add(parent: mujoco.MjsBody, lk: rb.Link) -> None:
        part = lk.side or rb.TORSO
        group, mask = rb.COLLISION[part]
        body = parent.add_body(name=lk.name, pos=_v(lk.pos))
        if lk.joint is None:
            body.add_freejoint(name="root")
        else:
            body.add_joint(
                name=lk.joint,
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=_v(lk.axis),
                range=_v(lk.range_deg),
                damping=_r(lk.damping),
                armature=_r(lk.armature),
            )
        body.explicitinertial = True
        body.mass, body.ipos, body.inertia = _r(lk.mass), _v(lk.com), _v(lk.inertia)
        default = spec.find_default(part)
        for i, g in enumerate(lk.geoms):
            body.add_geom(
                default,
                name=f"{lk.name}_g{i}",
                type=_GEOM[g.kind],
                size=_v(g.size) + [0.0] * (3 - len(g.size)),
                pos=_v(g.pos),
                contype=group,
                conaffinity=mask,
                friction=friction,
                condim=3,
            )
        if lk.name == rb.foot_body(lk.side or ""):
            body.add_site(
                name=rb.sole_site(lk.side or ""),
                pos=[0, 0, _r(-cfg.ankle_height)],
                size=[0.01, 0.005, 0.005],
            )
        if lk.name == rb.TORSO:
            _torso_visuals(spec, body, lk, cfg)
        for child in children.get(lk.name, []):
            add(body, child)

    add(world, next(lk for lk in desc.links if lk.parent is None))
    by_joint = {lk.joint: lk for lk in desc.links if lk.joint}
    for name in rb.joint_names():
        limit = _r(by_joint[name].torque_limit)
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_motor()
        act.ctrllimited = act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = act.forcerange = [-limit, limit]
    return spec


def _torso_visuals(
    spec: mujoco.MjSpec, body: mujoco.MjsBody, lk: rb.Link, cfg: rb.RobotConfig
) -> None:
    """A site at the torso CoM, a pelvis block and a head: visual only (no mass, no contact)."""
    default = spec.find_default(rb.TORSO)
    body.add_site(name="torso_com", pos=_v(lk.com), size=[0.01, 0.005, 0.005])
    kinds = {"box": mujoco.mjtGeom.mjGEOM_BOX, "sphere": mujoco.mjtGeom.mjGEOM_SPHERE}
    for name, g in rb.torso_visuals(cfg, lk):
        size = _v(g.size) if g.kind == "box" else [_r(g.size[0]), 0.0, 0.0]
        body.add_geom(
            default,
            name=name,
            type=kinds[g.kind],
            size=size,
            pos=_v(g.pos),
            contype=0,
            conaffinity=0,
            mass=0,
        )


def compile_model(desc: rb.RobotDescription, **kw: object) -> mujoco.MjModel:
    """The compiled scene (keywords as :func:`build_spec`)."""
    return build_spec(desc, **kw).compile()  # type: ignore[arg-type]


def to_mjcf(desc: rb.RobotDescription, **kw: object) -> str:
    """The scene as MJCF text (keywords as :func:`build_spec`)."""
    spec = build_spec(desc, **kw)  # type: ignore[arg-type]
    spec.compile()
    return spec.to_xml()
