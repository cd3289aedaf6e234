"""The robot of :mod:`pushrec.robot` written as a standard URDF (format version 1.0).

Only elements of the URDF format: ``box``, ``cylinder`` and ``sphere`` geometry (``capsule`` is
a PyBullet extension, and urdfdom accepts it only from its version 1.1 on). A capsule of the
description becomes a cylinder and two end spheres, both as visual and as collision elements:
together they are exactly the capsule's shape, so PyBullet collides the same legs as before
and MuJoCo's capsules and the URDF's compounds have the same surface. Masses and inertias are
written per link, never derived from the geometry.
"""

from __future__ import annotations

import numpy as np

from pushrec.robot import _RGBA, TORSO, Geom, RobotDescription, _f, torso_visuals


def primitives(g: Geom) -> list[tuple[str, tuple[float, float, float]]]:
    """The URDF geometry elements of one shape, each with its origin in the link frame.

    Args:
        g: a box, sphere or capsule (capsule size: radius, half length of the cylinder), m.

    Returns:
        ``(element, origin)`` pairs: a capsule is a cylinder along z and two spheres at its
        ends.
    """
    if g.kind == "box":
        return [(f'<box size="{_f([2 * s for s in g.size])}"/>', g.pos)]
    if g.kind == "sphere":
        return [(f'<sphere radius="{g.size[0]:.6g}"/>', g.pos)]
    if g.kind == "capsule":
        radius, half = g.size
        x, y, z = g.pos
        return [
            (f'<cylinder radius="{radius:.6g}" length="{2 * half:.6g}"/>', g.pos),
            (f'<sphere radius="{radius:.6g}"/>', (x, y, z + half)),
            (f'<sphere radius="{radius:.6g}"/>', (x, y, z - half)),
        ]
    raise ValueError(f"geometry kind {g.kind!r} has no URDF form; expected box, sphere, capsule")


def to_urdf(desc: RobotDescription, *, visuals: bool = True) -> str:
    """Write the robot as a standard URDF, from the same tree as the MJCF.

    Every link keeps the MJCF body's frame, mass, CoM and principal inertia; joints keep their
    axes, ranges, damping and torque limits (``effort``). Rotor inertia (armature) has no URDF
    field; the PyBullet backend reports it. ``visuals=False`` leaves out the visual elements
    and materials (a robot for physics only: nothing of the dynamics changes).
    """
    lines = ['<?xml version="1.0"?>', f'<robot name="{desc.cfg.name}">']
    for part, rgba in _RGBA.items() if visuals else ():
        lines.append(f'  <material name="{part}"><color rgba="{rgba}"/></material>')
    for lk in desc.links:
        lines.append(f'  <link name="{lk.name}">')
        ix, iy, iz = lk.inertia
        inertia = f'ixx="{ix:.6g}" iyy="{iy:.6g}" izz="{iz:.6g}" ixy="0" ixz="0" iyz="0"'
        lines.append(
            f'    <inertial><origin xyz="{_f(lk.com)}" rpy="0 0 0"/><mass value="{lk.mass:.6g}"/>'
            f"<inertia {inertia}/></inertial>"
        )
        part = lk.side or "torso"
        extras = [g for _, g in torso_visuals(desc.cfg, lk)] if lk.name == TORSO else []
        for g in [*lk.geoms, *(extras if visuals else [])]:
            for element, origin in primitives(g):
                shape = f'<origin xyz="{_f(origin)}" rpy="0 0 0"/><geometry>{element}</geometry>'
                if visuals:
                    lines.append(f'    <visual>{shape}<material name="{part}"/></visual>')
                if g.collide:
                    lines.append(f"    <collision>{shape}</collision>")
        lines.append("  </link>")
        if lk.joint is not None:
            lo, hi = np.radians(lk.range_deg)
            lines += [
                f'  <joint name="{lk.joint}" type="revolute">',
                f'    <parent link="{lk.parent}"/><child link="{lk.name}"/>',
                f'    <origin xyz="{_f(lk.pos)}" rpy="0 0 0"/><axis xyz="{_f(lk.axis)}"/>',
                f'    <limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{lk.torque_limit:.6g}"'
                f' velocity="{desc.cfg.joint_velocity_limit:.6g}"/>',
                f'    <dynamics damping="{lk.damping:.6g}" friction="0"/>',
                "  </joint>",
            ]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
