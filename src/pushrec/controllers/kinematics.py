"""Kinematic helpers shared by the controllers.

Rotations, the robot's own forward kinematics and leg inverse kinematics (from the robot
description, no simulator), and foot geometry.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from pushrec import robot as rb

if TYPE_CHECKING:
    from pushrec.backends.base import RobotState


def rot_axis(axis: np.ndarray | tuple[float, float, float], angle: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues; the coordinate axes directly)."""
    c, s = math.cos(angle), math.sin(angle)
    if tuple(axis) == (1.0, 0.0, 0.0):
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    if tuple(axis) == (0.0, 1.0, 0.0):
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    if tuple(axis) == (0.0, 0.0, 1.0):
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    a = np.asarray(axis, dtype=float)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def rot_z(angle: float) -> np.ndarray:
    """Rotation about the vertical axis."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotvec(rot: np.ndarray) -> np.ndarray:
    """Rotation vector (axis × angle, rad) of a rotation matrix."""
    return np.array(_rotvec(np.ascontiguousarray(rot, dtype=float)))


def heading_error(yaw: float, rot: np.ndarray) -> tuple[float, float, float]:
    """Rotation vector of ``rot_z(yaw) · rotᵀ``: the turn from a frame to level heading ``yaw``.

    Plain floats, for the orientation PDs that run every control tick.
    """
    return _heading_error(float(yaw), rot)


@njit(cache=True)
def _rotvec(r: np.ndarray) -> tuple[float, float, float]:
    """Rotation vector of a (3, 3) rotation matrix, compiled (the angle from its trace)."""
    cos = min(1.0, max(-1.0, (r[0, 0] + r[1, 1] + r[2, 2] - 1.0) / 2.0))
    angle = math.acos(cos)
    k = 0.5 if angle < 1e-6 else angle / (2.0 * math.sin(angle))
    return k * (r[2, 1] - r[1, 2]), k * (r[0, 2] - r[2, 0]), k * (r[1, 0] - r[0, 1])


@njit(cache=True)
def _heading_error(yaw: float, r: np.ndarray) -> tuple[float, float, float]:
    """:func:`heading_error`, compiled: ``rot_z(yaw) · rᵀ`` formed entry by entry."""
    c, s = math.cos(yaw), math.sin(yaw)
    prod = np.empty((3, 3))
    for j in range(3):
        prod[0, j] = c * r[j, 0] - s * r[j, 1]
        prod[1, j] = s * r[j, 0] + c * r[j, 1]
        prod[2, j] = r[j, 2]
    return _rotvec(prod)


@njit(cache=True)
def _two_product(x: float, y: float) -> tuple[float, float]:
    """``x·y`` and its rounding error, exactly (Dekker's product with Veltkamp's split)."""
    z = x * y
    c = 134217729.0 * x
    xh = c - (c - x)
    xl = x - xh
    c = 134217729.0 * y
    yh = c - (c - y)
    yl = y - yh
    return z, ((xh * yh - z) + xh * yl + xl * yh) + xl * yl


@njit(cache=True)
def hypot(a: float, b: float) -> float:
    """``math.hypot(a, b)`` to the last bit, compiled (CPython's scaled, corrected norm).

    Compiled code calling libm's ``hypot`` would round differently about once in 200 calls,
    which would change results that the Python balance law produced before it was compiled.
    """
    x0, x1 = abs(a), abs(b)
    if math.isinf(x0) or math.isinf(x1):
        return math.inf
    if math.isnan(x0) or math.isnan(x1):
        return math.nan
    big = max(x0, x1)
    if big == 0.0:
        return big
    _, e = math.frexp(big)
    if e < -1023:  # subnormal: bring into the normal range first
        tiny = 2.2250738585072014e-308
        return tiny * hypot(x0 / tiny, x1 / tiny)
    scale = math.ldexp(1.0, -e)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for x in (x0 * scale, x1 * scale):
        hi, lo = _two_product(x, x)
        total = csum + hi
        frac2 += (csum - total) + hi
        csum = total
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi, lo = _two_product(-h, h)
    total = csum + hi
    frac2 += (csum - total) + hi
    csum = total
    frac1 += lo
    h += (csum - 1.0 + (frac1 + frac2)) / (2.0 * h)
    return h / scale


def yaw_of(rot: np.ndarray) -> float:
    """Heading (rad) of a frame's x axis projected on the floor."""
    return math.atan2(float(rot[1, 0]), float(rot[0, 0]))


class Kinematics:
    """Forward kinematics, CoM and leg IK of a robot description (torso frame based).

    Args:
        desc: the robot description.
    """

    def __init__(self, desc: rb.RobotDescription) -> None:
        self.desc = desc
        self.links = desc.links
        self.mass = sum(lk.mass for lk in desc.links)
        names = rb.joint_names()
        self._qi = {lk.name: names.index(lk.joint) for lk in desc.links if lk.joint}
        cfg = desc.cfg
        self.foot_half = np.array([cfg.foot_length / 2, cfg.foot_width / 2])
        self.hip_offset = {
            s: np.array([0.0, (1 if s == "left" else -1) * cfg.hip_width / 2, 0.0])
            for s in rb.SIDES
        }
        self.leg_length = cfg.leg_length
        self._sole_offset = np.array([0.0, 0.0, -cfg.ankle_height])
        by_name = {lk.name: lk for lk in desc.links}
        self._chains: dict[str, list[tuple[rb.Link, np.ndarray, int]]] = {}
        for side in rb.SIDES:
            chain, node = [], by_name[rb.foot_body(side)]
            while node.parent is not None:
                chain.append((node, np.asarray(node.pos, dtype=float), self._qi[node.name]))
                node = by_name[node.parent]
            self._chains[side] = chain[::-1]
        axes = {(1.0, 0.0, 0.0): 0, (0.0, 1.0, 0.0): 1, (0.0, 0.0, 1.0): 2}
        if any(tuple(lk.axis) not in axes for ch in self._chains.values() for lk, _, _ in ch):
            raise ValueError("leg joints must turn about a coordinate axis of their link")
        # Each leg's chain as arrays for the compiled walk: offsets, joint indices, axes.
        self._chain_arrays = {
            side: (
                np.array([off for _, off, _ in chain]),
                np.array([qi for _, _, qi in chain], dtype=np.int64),
                np.array([axes[tuple(lk.axis)] for lk, _, _ in chain], dtype=np.int64),
            )
            for side, chain in self._chains.items()
        }
        by_joint = {lk.joint: lk.range_deg for lk in desc.links if lk.joint}
        self.joint_ranges = np.radians(np.array([by_joint[n] for n in names]))  # (12, 2), rad
        self.torque_limits = desc.torque_limits()  # (12,), N·m, in ``names`` order

    def frames(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Each link's frame (position, rotation) in the torso frame."""
        out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for lk in self.links:
            if lk.parent is None:
                out[lk.name] = (np.zeros(3), np.eye(3))
                continue
            pp, pr = out[lk.parent]
            pos = pp + pr @ np.asarray(lk.pos)
            rot = pr @ rot_axis(lk.axis, float(q[self._qi[lk.name]])) if lk.joint else pr
            out[lk.name] = (pos, rot)
        return out

    def com(self, q: np.ndarray) -> np.ndarray:
        """Whole-body CoM in the torso frame."""
        fr = self.frames(q)
        acc = np.zeros(3)
        for lk in self.links:
            p, r = fr[lk.name]
            acc += lk.mass * (p + r @ np.asarray(lk.com))
        return acc / self.mass

    def sole(self, q: np.ndarray, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Sole centre position and foot rotation in the torso frame (walks one leg only)."""
        offsets, qidx, axes = self._chain_arrays[side]
        return _chain_pose(offsets, qidx, axes, np.asarray(q, dtype=float), self._sole_offset)

    def leg_ik(
        self,
        side: str,
        pos: np.ndarray,
        rot: np.ndarray,
        q: np.ndarray,
        *,
        iterations: int = 50,
        tol: float = 1e-10,
    ) -> np.ndarray:
        """Joint angles that put a sole at ``pos``/``rot`` (torso frame), by Newton's method.

        Returns a copy of ``q`` with that leg's six joints changed.

        Raises:
            ValueError: if the pose is out of reach.
        """
        q = q.copy()
        idx = [rb.joint_names().index(f"{side}_{j}") for j in rb.JOINT_TYPES]
        eps = 1e-6
        for _ in range(iterations):
            p, r = self.sole(q, side)
            err = np.concatenate([pos - p, rotvec(rot @ r.T)])
            if float(err @ err) < tol:
                return q
            jac = np.zeros((6, 6))
            for k, i in enumerate(idx):
                dq = q.copy()
                dq[i] += eps
                p2, r2 = self.sole(dq, side)
                jac[:, k] = np.concatenate([(p2 - p) / eps, rotvec(r2 @ r.T) / eps])
            q[idx] += np.linalg.lstsq(jac, err, rcond=1e-8)[0]
        raise ValueError(
            f"{side} sole pose {pos} is out of reach (residual {np.linalg.norm(err):.3g})"
        )

    def raised_sole(self, state: RobotState, side: str, lift: float, yaw: float) -> np.ndarray:
        """Joint angles (12,) with ``side``'s sole ``lift`` m higher, level at heading ``yaw``.

        The torso pose is the state's (the lift is relative to it); only that leg's joints
        change. Raises ``ValueError`` (:meth:`leg_ik`) if the pose is out of reach.
        """
        rot, base = state.base_rot, state.base_pos
        sole = state.feet[side].pos + np.array([0.0, 0.0, lift])
        return self.leg_ik(side, rot.T @ (sole - base), rot.T @ rot_z(yaw), state.q)


@njit(cache=True)
def _chain_pose(
    offsets: np.ndarray, qidx: np.ndarray, axes: np.ndarray, q: np.ndarray, tip: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pose of a point ``tip`` on the last link of a joint chain (compiled).

    Joint k sits at ``offsets[k]`` in its parent's frame and turns by ``q[qidx[k]]`` about the
    coordinate axis ``axes[k]`` (0: x, 1: y, 2: z). Returns (position (3,), rotation (3, 3)).
    """
    p = np.zeros(3)
    r = np.eye(3)
    for k in range(len(qidx)):
        o = offsets[k]
        for i in range(3):
            p[i] += r[i, 0] * o[0] + r[i, 1] * o[1] + r[i, 2] * o[2]
        c, s = np.cos(q[qidx[k]]), np.sin(q[qidx[k]])
        a = (axes[k] + 1) % 3  # the two columns the rotation mixes: (a, b) = (y, z), (z, x), (x, y)
        b = (axes[k] + 2) % 3
        for i in range(3):
            ra, rb = r[i, a], r[i, b]
            r[i, a] = c * ra + s * rb
            r[i, b] = c * rb - s * ra
    pos = np.empty(3)
    for i in range(3):
        pos[i] = p[i] + r[i, 0] * tip[0] + r[i, 1] * tip[1] + r[i, 2] * tip[2]
    return pos, r


def clamp_to_foot(
    point_xy: np.ndarray,
    sole_pos: np.ndarray,
    sole_rot: np.ndarray,
    half: np.ndarray | tuple[float, float],
) -> np.ndarray:
    """Nearest point to ``point_xy`` inside a foot rectangle (half extents ``half``, m)."""
    return np.array(
        _clamp_to_foot(
            float(point_xy[0]),
            float(point_xy[1]),
            sole_pos,
            sole_rot,
            float(half[0]),
            float(half[1]),
        )
    )


@njit(cache=True)
def _clamp_to_foot(
    x: float, y: float, sole_pos: np.ndarray, sole_rot: np.ndarray, hx: float, hy: float
) -> tuple[float, float]:
    """:func:`clamp_to_foot`, compiled: the point in the sole's yaw frame, clamped, and back."""
    yaw = math.atan2(sole_rot[1, 0], sole_rot[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    px, py = sole_pos[0], sole_pos[1]
    dx, dy = x - px, y - py
    lx = min(hx, max(-hx, c * dx + s * dy))
    ly = min(hy, max(-hy, -s * dx + c * dy))
    return px + c * lx - s * ly, py + s * lx + c * ly
