"""The parametric humanoid of the paper's Table I, and the simulator files generated from it.

One description (:class:`~pushrec.config.RobotConfig`, values in ``conf/robot/*.yaml``) builds a
kinematic tree of :class:`Link` objects; :mod:`pushrec.mjcf` builds the MuJoCo model from it
(with ``mujoco.MjSpec``) and :mod:`pushrec.urdf` writes the URDF from the same tree. The torso
is one rigid body ("mass in body" of Table I); each leg has six links and six actuated joints:
hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.

Frames: x forward, y left, z up. The torso frame sits at the midpoint of the two hip joints.
Sign conventions of the joints (right-hand rule about the joint axis): hip/knee/ankle pitch
about +y (positive hip pitch swings the leg back, positive knee flexes, positive ankle pitch
points the toes down); hip/ankle roll about +x; hip yaw about +z.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pushrec.config import ConfigError, RobotConfig

SIDES: tuple[str, str] = ("left", "right")
JOINT_TYPES: tuple[str, ...] = (
    "hip_yaw",
    "hip_roll",
    "hip_pitch",
    "knee",
    "ankle_pitch",
    "ankle_roll",
)
TORSO = "torso"
FLOOR = "floor"


def joint_names() -> list[str]:
    """Actuated joint names, in actuator order: left leg then right leg, hip to ankle."""
    return [f"{side}_{j}" for side in SIDES for j in JOINT_TYPES]


def foot_body(side: str) -> str:
    """Name of the foot link of a leg."""
    return f"{side}_foot"


def sole_site(side: str) -> str:
    """Name of the site at the centre of a sole (the foot's reference point on the ground)."""
    return f"{side}_sole"


@dataclass(frozen=True)
class Geom:
    """A collision/visual shape attached to a link, in the link frame."""

    kind: str  # "box" | "capsule" | "sphere"
    size: tuple[float, ...]  # box: half sizes; capsule: (radius, half length); sphere: (radius,)
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    collide: bool = True


@dataclass
class Link:
    """One rigid body of the tree, with the joint that connects it to its parent."""

    name: str
    parent: str | None
    pos: tuple[float, float, float]  # link frame origin in the parent frame, m
    mass: float  # kg
    com: tuple[float, float, float]  # in the link frame, m
    inertia: tuple[float, float, float]  # principal moments about the CoM, axes = link frame
    joint: str | None = None  # actuated joint name, None for the floating torso
    axis: tuple[float, float, float] = (0.0, 0.0, 0.0)
    range_deg: tuple[float, float] = (0.0, 0.0)
    torque_limit: float = 0.0
    damping: float = 0.0
    armature: float = 0.0
    side: str | None = None
    geoms: list[Geom] = field(default_factory=list)


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    """Principal moments (kg·m²) of a solid box with full side lengths sx, sy, sz (m)."""
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def _rod_inertia(m: float, r: float, length: float) -> tuple[float, float, float]:
    """Principal moments of a solid cylinder along z (radius r, length in m)."""
    ixx = m * (3 * r**2 + length**2) / 12
    return (ixx, ixx, m * r**2 / 2)


def _small_inertia(m: float, r: float = 0.04) -> tuple[float, float, float]:
    """Solid sphere of radius r: for the small hip and ankle links."""
    i = 0.4 * m * r**2
    return (i, i, i)


@dataclass(frozen=True)
class RobotDescription:
    """The kinematic tree and the numbers derived from the config."""

    cfg: RobotConfig
    links: list[Link]

    def link(self, name: str) -> Link:
        """The link with this name (KeyError names the known links)."""
        for lk in self.links:
            if lk.name == name:
                return lk
        raise KeyError(f"no link {name!r}; links are {[lk.name for lk in self.links]}")

    def torque_limits(self) -> np.ndarray:
        """(12,) actuator torque limits, N·m, in :func:`joint_names` order."""
        limit = {lk.joint: lk.torque_limit for lk in self.links if lk.joint}
        return np.array([limit[n] for n in joint_names()], dtype=float)


def _joint_range(cfg: RobotConfig, jtype: str, side: str) -> tuple[float, float]:
    lo, hi = getattr(cfg.joints, jtype).range_deg
    if side == "right" and jtype in ("hip_yaw", "hip_roll", "ankle_roll"):
        lo, hi = -hi, -lo  # mirror about the sagittal plane
    return (float(lo), float(hi))


def _leg(cfg: RobotConfig, side: str) -> list[Link]:
    sign = 1.0 if side == "left" else -1.0
    lm = cfg.link_masses
    shin = cfg.leg_length - cfg.thigh_length - cfg.ankle_height
    f = cfg.link_com_fraction

    def jlink(jtype: str, **kw: object) -> Link:
        jc = getattr(cfg.joints, jtype)
        return Link(
            joint=f"{side}_{jtype}",
            range_deg=_joint_range(cfg, jtype, side),
            torque_limit=jc.torque_limit,
            damping=jc.damping,
            armature=jc.armature,
            side=side,
            **kw,  # type: ignore[arg-type]
        )

    ft = cfg.foot_thickness
    sole_z = -cfg.ankle_height
    return [
        jlink(
            "hip_yaw",
            name=f"{side}_hip_yaw_link",
            parent=TORSO,
            pos=(0.0, sign * cfg.hip_width / 2, 0.0),
            mass=lm.hip_yaw,
            com=(0.0, 0.0, 0.0),
            inertia=_small_inertia(lm.hip_yaw),
            axis=(0.0, 0.0, 1.0),
        ),
        jlink(
            "hip_roll",
            name=f"{side}_hip_roll_link",
            parent=f"{side}_hip_yaw_link",
            pos=(0.0, 0.0, 0.0),
            mass=lm.hip_roll,
            com=(0.0, 0.0, 0.0),
            inertia=_small_inertia(lm.hip_roll),
            axis=(1.0, 0.0, 0.0),
        ),
        jlink(
            "hip_pitch",
            name=f"{side}_thigh",
            parent=f"{side}_hip_roll_link",
            pos=(0.0, 0.0, 0.0),
            mass=lm.thigh,
            com=(0.0, 0.0, -f * cfg.thigh_length),
            inertia=_rod_inertia(lm.thigh, cfg.thigh_radius, cfg.thigh_length),
            axis=(0.0, 1.0, 0.0),
            geoms=[
                Geom(
                    "capsule",
                    (cfg.thigh_radius, cfg.thigh_length / 2 - cfg.thigh_radius),
                    (0.0, 0.0, -cfg.thigh_length / 2),
                )
            ],
        ),
        jlink(
            "knee",
            name=f"{side}_shin",
            parent=f"{side}_thigh",
            pos=(0.0, 0.0, -cfg.thigh_length),
            mass=lm.shin,
            com=(0.0, 0.0, -f * shin),
            inertia=_rod_inertia(lm.shin, cfg.shin_radius, shin),
            axis=(0.0, 1.0, 0.0),
            geoms=[
                Geom(
                    "capsule",
                    (cfg.shin_radius, shin / 2 - cfg.shin_radius),
                    (0.0, 0.0, -shin / 2),
                )
            ],
        ),
        jlink(
            "ankle_pitch",
            name=f"{side}_ankle_link",
            parent=f"{side}_shin",
            pos=(0.0, 0.0, -shin),
            mass=lm.ankle,
            com=(0.0, 0.0, 0.0),
            inertia=_small_inertia(lm.ankle, 0.03),
            axis=(0.0, 1.0, 0.0),
        ),
        jlink(
            "ankle_roll",
            name=foot_body(side),
            parent=f"{side}_ankle_link",
            pos=(0.0, 0.0, 0.0),
            mass=lm.foot,
            com=(0.0, 0.0, sole_z + ft / 2),
            inertia=_box_inertia(lm.foot, cfg.foot_length, cfg.foot_width, ft),
            axis=(1.0, 0.0, 0.0),
            geoms=[
                Geom(
                    "box",
                    (cfg.foot_length / 2, cfg.foot_width / 2, ft / 2),
                    (0.0, 0.0, sole_z + ft / 2),
                )
            ],
        ),
    ]


def describe(cfg: RobotConfig) -> RobotDescription:
    """Build the tree; solve the torso CoM height so the standing CoM matches Table I.

    Raises:
        ValueError: if the masses do not add up, or the geometry is inconsistent.
    """
    lm = cfg.link_masses
    leg_sum = lm.hip_yaw + lm.hip_roll + lm.thigh + lm.shin + lm.ankle + lm.foot
    if abs(leg_sum - cfg.leg_mass) > 1e-6:
        raise ConfigError(
            f"robot.link_masses add up to {leg_sum:.4f} kg, expected leg_mass={cfg.leg_mass}"
        )
    total = cfg.body_mass + 2 * cfg.leg_mass
    if abs(total - cfg.total_mass) > 1e-6:
        raise ConfigError(
            f"body_mass + 2 leg_mass = {total:.4f} kg, expected total_mass={cfg.total_mass}"
        )
    shin = cfg.leg_length - cfg.thigh_length - cfg.ankle_height
    if shin <= 2 * cfg.shin_radius:
        raise ConfigError(
            f"shin length {shin:.3f} m is too short; check leg_length and thigh_length"
        )
    if cfg.foot_thickness > cfg.ankle_height:
        raise ConfigError("robot.foot_thickness must not exceed robot.ankle_height")

    legs = [lk for side in SIDES for lk in _leg(cfg, side)]
    # Leg CoM height with straight legs: each link's CoM = hip height + chain offsets + com.
    moment = 0.0
    for lk in legs:
        z = cfg.leg_length
        node: Link | None = lk
        while node is not None and node.parent != TORSO:
            z += node.pos[2]
            node = next(x for x in legs if x.name == node.parent)  # type: ignore[union-attr]
        z += lk.com[2]
        moment += lk.mass * z
    torso_com_abs = (cfg.total_mass * cfg.standing_com_height - moment) / cfg.body_mass
    torso_com = torso_com_abs - cfg.leg_length
    sx, sy, sz = cfg.torso_size
    torso = Link(
        name=TORSO,
        parent=None,
        pos=(0.0, 0.0, cfg.leg_length),
        mass=cfg.body_mass,
        com=(0.0, 0.0, torso_com),
        inertia=_box_inertia(cfg.body_mass, sx, sy, sz),
        geoms=[Geom("box", (sx / 2, sy / 2, sz / 2), (0.0, 0.0, torso_com))],
    )
    return RobotDescription(cfg=cfg, links=[torso, *legs])


def torso_visuals(cfg: RobotConfig, torso: Link) -> list[tuple[str, Geom]]:
    """The pelvis block and the head that both simulators draw on the torso (no mass, no contact).

    Pictures only: the torso's mass, inertia and collision box are the Link's.
    """
    pelvis = Geom(
        "box",
        (cfg.torso_size[0] / 2, cfg.hip_width / 2 + 0.03, 0.06),
        (0.0, 0.0, 0.06),
        collide=False,
    )
    head_z = torso.com[2] + cfg.torso_size[2] / 2 + 0.1
    head = Geom("sphere", (0.09,), (0.0, 0.0, head_z), collide=False)
    return [("pelvis", pelvis), ("head", head)]


def _f(v: tuple[float, ...] | list[float] | np.ndarray) -> str:
    return " ".join(f"{x:.6g}" for x in v)


# Colours of the two legs and the torso in pictures (both simulators), RGBA.
RGBA: dict[str, tuple[float, float, float, float]] = {
    "left": (0.35, 0.55, 0.85, 1.0),
    "right": (0.85, 0.45, 0.35, 1.0),
    "torso": (0.75, 0.75, 0.72, 1.0),
}
_RGBA = {part: " ".join(f"{x:g}" for x in rgba) for part, rgba in RGBA.items()}

# Collision filtering, one table for both simulators: part → (its group bit, the groups it
# touches). The floor touches everything; each leg touches the floor and the other leg, not
# itself; the torso only the floor. PyBullet collides a pair when each one's group is in the
# other's mask; MuJoCo when either one's contype is in the other's conaffinity: with
# contype = group and conaffinity = mask both give the same pairs.
COLLISION: dict[str, tuple[int, int]] = {
    FLOOR: (1, 1 | 2 | 4 | 8),
    "left": (2, 1 | 4),
    "right": (4, 1 | 2),
    TORSO: (8, 1),
}
