"""Whole-body inverse dynamics for single support: joint torques from a desired ground wrench.

The support foot is held still (a contact constraint), the wrench the floor applies to it is
chosen by the balance law (:mod:`pushrec.controllers.balance`), and the free foot follows a
desired acceleration. With ``M v̇ + h = Sᵀτ + J_cᵀλ`` the unknown accelerations v̇ solve

- the floating-base rows: ``M_b v̇ = J_c,bᵀ λ − h_b`` (Newton–Euler of the whole robot),
- the contact rows: ``J_c v̇ = −J̇_c v − k_c J_c v`` (the support foot stays put),
- the free-foot rows: ``J_f v̇ = a_f − J̇_f v``,

and the joint torques follow from the actuated rows: ``τ = M_a v̇ + h_a − J_c,aᵀ λ``.
The system is solved with a small Tikhonov term so that a straight leg stays finite. With a
joint-space free-leg task its accelerations are known and only the base and support-leg
accelerations (12) are solved for.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pushrec.backends.base import N_BASE, Dynamics, FootState, RobotState
from pushrec.config import BalanceConfig
from pushrec.controllers.balance import _ground_wrench, gain_vector
from pushrec.controllers.kinematics import Kinematics

# The first generalized-velocity column of each leg's six joints.
_LEG0 = {"left": N_BASE, "right": N_BASE + 6}


def eom_args(dyn: Dynamics, support: str, free: str) -> tuple[np.ndarray, ...]:
    """What the compiled solves read of the equations of motion, in their order.

    ``(M, h, J_support, J̇v_support, J_free, J̇v_free)``.
    """
    return (
        dyn.mass_matrix,
        dyn.bias,
        dyn.foot_jac[support],
        dyn.foot_jacdot_v[support],
        dyn.foot_jac[free],
        dyn.foot_jacdot_v[free],
    )


def solved(ok: bool, tau: np.ndarray) -> np.ndarray:
    """``tau`` if a compiled solve succeeded; a singular system raises ``LinAlgError``."""
    if not ok:
        raise np.linalg.LinAlgError("singular whole-body system (its normal matrix is not SPD)")
    return tau


def support_torques(
    dyn: Dynamics,
    *,
    support: str,
    wrench: np.ndarray,
    support_vel: np.ndarray,
    free: str,
    free_acc: np.ndarray | None = None,
    free_qdd: np.ndarray | None = None,
    contact_damping: float,
    regularization: float,
) -> np.ndarray:
    """Joint torques (12,) that realise ``wrench`` on the support foot.

    The free leg follows either a sole acceleration (``free_acc``, a Cartesian task) or joint
    accelerations (``free_qdd``, a joint-space task that stays well-posed with a straight knee).

    Args:
        dyn: equations of motion now.
        support: side of the support foot.
        wrench: (6,) force then moment about the support sole centre, world frame (N, N·m).
        support_vel: (6,) current velocity of the support sole (linear, angular), for damping.
        free: side of the free (swing or trailing) foot.
        free_acc: (6,) desired linear and angular acceleration of the free sole, world.
        free_qdd: (6,) desired joint accelerations of the free leg, hip to ankle.
        contact_damping: 1/s, gain that removes residual support-foot velocity.
        regularization: Tikhonov weight on v̇ (dimensionless, relative).
    """
    joint_space = free_qdd is not None
    if not joint_space:
        assert free_acc is not None, "give free_acc or free_qdd"
    tau = np.empty(dyn.mass_matrix.shape[0] - N_BASE)
    ok = _support_torques(
        *eom_args(dyn, support, free),
        np.asarray(wrench, dtype=float),
        np.asarray(support_vel, dtype=float),
        np.asarray(free_qdd if joint_space else free_acc, dtype=float),
        _LEG0[support],
        _LEG0[free],
        joint_space,
        float(contact_damping),
        float(regularization) ** 2,
        1.0 / dyn.total_mass,
        tau,
    )
    return solved(ok, tau)


@njit(cache=True)
def _least_squares(a: np.ndarray, b: np.ndarray, reg2: float, y: np.ndarray) -> bool:
    """``(AᵀA + reg2·I) y = Aᵀb`` by Cholesky into ``y``; False if not positive definite."""
    rows, n = a.shape
    # Normal equations and their Cholesky factor (lower triangle, in place).
    g = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            acc = 0.0
            for k in range(rows):
                acc += a[k, i] * a[k, j]
            g[i, j] = acc
        g[i, i] += reg2
        acc = 0.0
        for k in range(rows):
            acc += a[k, i] * b[k]
        y[i] = acc
    for j in range(n):
        d = g[j, j]
        for k in range(j):
            d -= g[j, k] * g[j, k]
        if not d > 0.0:
            return False
        d = np.sqrt(d)
        g[j, j] = d
        for i in range(j + 1, n):
            acc = g[i, j]
            for k in range(j):
                acc -= g[i, k] * g[j, k]
            g[i, j] = acc / d
    for i in range(n):  # forward, then back substitution
        acc = y[i]
        for k in range(i):
            acc -= g[i, k] * y[k]
        y[i] = acc / g[i, i]
    for i in range(n - 1, -1, -1):
        acc = y[i]
        for k in range(i + 1, n):
            acc -= g[k, i] * y[k]
        y[i] = acc / g[i, i]
    return True


@njit(cache=True)
def _support_torques(
    m: np.ndarray,
    bias: np.ndarray,
    jc: np.ndarray,
    jc_dv: np.ndarray,
    jf: np.ndarray,
    jf_dv: np.ndarray,
    wrench: np.ndarray,
    support_vel: np.ndarray,
    task: np.ndarray,
    sup0: int,
    fre0: int,
    joint_space: bool,
    damping: float,
    reg2: float,
    scale: float,
    tau: np.ndarray,
) -> bool:
    """The solve of :func:`support_torques`, compiled; writes ``tau``, False if singular.

    ``task`` is the free leg's joint accelerations (``joint_space``) or its sole acceleration.
    Rows of ``A v = b``: base rows scaled by ``scale`` (1/mass), contact rows, and (Cartesian
    task) free-foot rows; the unknowns are all of v̇, or with a joint-space task only the
    base and support-leg columns. ``(AᵀA + reg2·I) x = Aᵀb`` is solved by Cholesky.
    """
    nv = m.shape[0]
    n = 12 if joint_space else nv
    rows = 12 if joint_space else 18
    cols = np.empty(n, dtype=np.int64)
    for k in range(N_BASE):
        cols[k] = k
    if joint_space:
        for k in range(6):
            cols[N_BASE + k] = sup0 + k
    else:
        for k in range(N_BASE, nv):
            cols[k] = k
    a = np.empty((rows, n))
    b = np.empty(rows)
    for i in range(N_BASE):
        r = 0.0  # base rows: M_b v̇ = J_c,bᵀ λ − h_b  (− M_b,free q̈_free)
        for k in range(6):
            r += jc[k, i] * wrench[k]
        r -= bias[i]
        if joint_space:
            for k in range(6):
                r -= m[i, fre0 + k] * task[k]
        b[i] = r * scale
        for j in range(n):
            a[i, j] = m[i, cols[j]] * scale
    for i in range(6):  # contact rows: J_c v̇ = −J̇_c v − k_c v_c
        b[N_BASE + i] = -jc_dv[i] - damping * support_vel[i]
        for j in range(n):
            a[N_BASE + i, j] = jc[i, cols[j]]
    if not joint_space:
        for i in range(6):  # free-foot rows: J_f v̇ = a_f − J̇_f v
            b[12 + i] = task[i] - jf_dv[i]
            for j in range(n):
                a[12 + i, j] = jf[i, j]
    y = np.empty(n)
    if not _least_squares(a, b, reg2, y):
        return False
    vdot = np.empty(nv)
    if joint_space:
        for k in range(N_BASE):
            vdot[k] = y[k]
        for k in range(6):
            vdot[sup0 + k] = y[N_BASE + k]
            vdot[fre0 + k] = task[k]
    else:
        for k in range(nv):
            vdot[k] = y[k]
    # Actuated rows: τ = M_a v̇ + h_a − J_c,aᵀ λ.
    for i in range(nv - N_BASE):
        acc = bias[N_BASE + i]
        for k in range(nv):
            acc += m[N_BASE + i, k] * vdot[k]
        for k in range(6):
            acc -= jc[k, N_BASE + i] * wrench[k]
        tau[i] = acc
    return True


@njit(cache=True)
def _double_support_torques(
    m: np.ndarray,
    bias: np.ndarray,
    j1: np.ndarray,
    j1_dv: np.ndarray,
    j2: np.ndarray,
    j2_dv: np.ndarray,
    wrenches: np.ndarray,
    sole_vel: np.ndarray,
    damping: float,
    reg2: float,
    scale: float,
    tau: np.ndarray,
) -> bool:
    """Joint torques that realise a wrench on each of two soles held on the floor.

    ``wrenches`` (2, 6): force then moment about each sole centre, world; ``sole_vel`` (2, 6):
    each sole's (linear, angular) velocity, for the contact damping. Rows of ``A v̇ = b``: the
    base rows ``M_b v̇ = J_1,bᵀλ_1 + J_2,bᵀλ_2 − h_b`` (scaled by ``scale``, 1/mass) and both
    soles' contact rows ``J_i v̇ = −J̇_i v − k_c v_i``: 18 rows for the 18 unknowns, solved as
    :func:`_support_torques` solves its own; ``τ = M_a v̇ + h_a − Σ J_i,aᵀ λ_i``. Writes
    ``tau``; False if singular.
    """
    nv = m.shape[0]
    a = np.empty((N_BASE + 12, nv))
    b = np.empty(N_BASE + 12)
    for i in range(N_BASE):
        r = -bias[i]
        for k in range(6):
            r += j1[k, i] * wrenches[0, k] + j2[k, i] * wrenches[1, k]
        b[i] = r * scale
        for j in range(nv):
            a[i, j] = m[i, j] * scale
    for i in range(6):
        b[N_BASE + i] = -j1_dv[i] - damping * sole_vel[0, i]
        b[N_BASE + 6 + i] = -j2_dv[i] - damping * sole_vel[1, i]
        for j in range(nv):
            a[N_BASE + i, j] = j1[i, j]
            a[N_BASE + 6 + i, j] = j2[i, j]
    vdot = np.empty(nv)
    if not _least_squares(a, b, reg2, vdot):
        return False
    for i in range(nv - N_BASE):
        acc = bias[N_BASE + i]
        for k in range(nv):
            acc += m[N_BASE + i, k] * vdot[k]
        for k in range(6):
            acc -= j1[k, N_BASE + i] * wrenches[0, k] + j2[k, N_BASE + i] * wrenches[1, k]
        tau[i] = acc
    return True


def flight_torques(dyn: Dynamics, qdd: np.ndarray) -> np.ndarray:
    """Joint torques (12,) that give joint accelerations ``qdd`` with no floor contact.

    Without contact the base rows are ``M_bb v̇_b + M_ba q̈ + h_b = 0`` (the body is ballistic),
    so ``v̇_b`` follows from ``q̈`` and ``τ = M_ab v̇_b + M_aa q̈ + h_a``.
    """
    m, h = dyn.mass_matrix, dyn.bias
    base_acc = np.linalg.solve(m[0:N_BASE, 0:N_BASE], -h[0:N_BASE] - m[0:N_BASE, N_BASE:] @ qdd)
    return m[N_BASE:, 0:N_BASE] @ base_acc + m[N_BASE:, N_BASE:] @ qdd + h[N_BASE:]


def reachable_com_height(
    state: RobotState,
    *,
    side: str,
    foot_xy: np.ndarray,
    nominal: float,
    kin: Kinematics,
    reach: float,
    lead: np.ndarray | None = None,
) -> float:
    """CoM height above the floor that lets leg ``side`` reach ``foot_xy`` (≤ ``nominal``), m.

    The hip may be at most ``reach · leg_length`` from the sole; the CoM keeps its current
    height above the hip. ``lead`` (2,) is how far the hip will have moved horizontally by the
    time the foot gets there (e.g. the LIPM prediction of the CoM until touchdown).
    """
    return _reachable_com_height(
        state.base_rot,
        state.base_pos,
        kin.hip_offset[side],
        float(state.com[2]),
        float(foot_xy[0]),
        float(foot_xy[1]),
        0.0 if lead is None else float(lead[0]),
        0.0 if lead is None else float(lead[1]),
        float(nominal),
        float(reach * kin.leg_length),
    )


@njit(cache=True)
def _reachable_com_height(
    r: np.ndarray,
    base: np.ndarray,
    off: np.ndarray,
    com_z: float,
    fx: float,
    fy: float,
    lead_x: float,
    lead_y: float,
    nominal: float,
    max_len: float,
) -> float:
    """:func:`reachable_com_height`, compiled."""
    # The hip: the torso origin plus the rotated hip offset.
    hip = np.empty(3)
    for i in range(3):
        hip[i] = base[i] + (r[i, 0] * off[0] + r[i, 1] * off[1] + r[i, 2] * off[2])
    hx, hy = hip[0] + lead_x, hip[1] + lead_y
    d2 = (fx - hx) ** 2 + (fy - hy) ** 2
    hip_max = math.sqrt(max(max_len**2 - d2, 0.0))
    return min(nominal, hip_max + (com_z - hip[2]))


def single_support(
    state: RobotState,
    dyn: Dynamics,
    *,
    support: str,
    cop_xy: np.ndarray,
    com_height: float,
    yaw: float,
    free_acc: np.ndarray | None = None,
    free_qdd: np.ndarray | None = None,
    gains: BalanceConfig,
    gravity: float,
    torque_limits: np.ndarray | None = None,
) -> np.ndarray:
    """Balance law + inverse dynamics: the joint torques of one control tick.

    One compiled call: the ground wrench of :func:`~pushrec.controllers.balance.ground_wrench`
    and the solve of :func:`support_torques`. With ``torque_limits`` (N·m, joint order) the
    free foot's task is scaled down (:func:`task_scale`) where it would drive a joint torque
    beyond its limit: the support wrench comes first.
    """
    joint_space = free_qdd is not None
    if not joint_space:
        assert free_acc is not None, "give free_acc or free_qdd"
    free = "left" if support == "right" else "right"
    foot = state.feet[support]
    task = np.asarray(free_qdd if joint_space else free_acc, dtype=float)
    args = (state, dyn, support, free, foot, cop_xy, com_height, yaw)
    tau = _solve_single(*args, task, joint_space, gains, gravity)
    if torque_limits is not None and np.any(np.abs(tau) > torque_limits):
        tau0 = _solve_single(*args, np.zeros_like(task), joint_space, gains, gravity)
        alpha = task_scale(tau0, tau, torque_limits)
        tau = tau0 + alpha * (tau - tau0)
    return tau


def task_scale(tau0: np.ndarray, tau1: np.ndarray, limits: np.ndarray) -> float:
    """The largest α in [0, 1] with ``|τ0 + α(τ1 − τ0)| ≤ max(limit, |τ0|)`` for every joint.

    τ is affine in the free foot's task, so τ0 (no task) and τ1 (the full task) give every α.
    """
    bound = np.maximum(limits, np.abs(tau0))
    d = tau1 - tau0
    alpha = 1.0
    for t0, di, b in zip(tau0.tolist(), d.tolist(), bound.tolist(), strict=True):
        if di > 1e-12:
            alpha = min(alpha, (b - t0) / di)
        elif di < -1e-12:
            alpha = min(alpha, (-b - t0) / di)
    return max(alpha, 0.0)


def _solve_single(
    state: RobotState,
    dyn: Dynamics,
    support: str,
    free: str,
    foot: FootState,
    cop_xy: np.ndarray,
    com_height: float,
    yaw: float,
    task: np.ndarray,
    joint_space: bool,
    gains: BalanceConfig,
    gravity: float,
) -> np.ndarray:
    """:func:`single_support`'s one compiled call for one free-foot task."""
    tau = np.empty(dyn.mass_matrix.shape[0] - N_BASE)
    ok = _single_support(
        state.com,
        state.com_vel,
        state.base_ang_vel,
        state.base_rot,
        foot.pos,
        foot.lin_vel,
        foot.ang_vel,
        float(cop_xy[0]),
        float(cop_xy[1]),
        float(cop_xy[0]),
        float(cop_xy[1]),
        float(com_height),
        float(yaw),
        gain_vector(gains),
        *eom_args(dyn, support, free),
        task,
        _LEG0[support],
        _LEG0[free],
        joint_space,
        float(gains.contact_damping),
        float(gains.regularization) ** 2,
        float(dyn.total_mass),
        float(gravity),
        tau,
    )
    return solved(ok, tau)


@njit(cache=True)
def _single_support(
    com: np.ndarray,
    com_vel: np.ndarray,
    base_ang_vel: np.ndarray,
    base_rot: np.ndarray,
    foot_pos: np.ndarray,
    foot_lin_vel: np.ndarray,
    foot_ang_vel: np.ndarray,
    cop_x: float,
    cop_y: float,
    goal_x: float,
    goal_y: float,
    com_height: float,
    yaw: float,
    gains: np.ndarray,
    m: np.ndarray,
    bias: np.ndarray,
    jc: np.ndarray,
    jc_dv: np.ndarray,
    jf: np.ndarray,
    jf_dv: np.ndarray,
    task: np.ndarray,
    sup0: int,
    fre0: int,
    joint_space: bool,
    damping: float,
    reg2: float,
    mass: float,
    gravity: float,
    tau: np.ndarray,
) -> bool:
    """:func:`single_support`, compiled: the ground wrench, then the whole-body solve."""
    wrench = np.empty(6)
    _ground_wrench(
        com, com_vel, base_ang_vel, base_rot, foot_pos, cop_x, cop_y, goal_x, goal_y, com_height,
        yaw, gains, mass, gravity, wrench,
    )  # fmt: skip
    support_vel = np.empty(6)
    support_vel[0:3] = foot_lin_vel
    support_vel[3:6] = foot_ang_vel
    return _support_torques(
        m, bias, jc, jc_dv, jf, jf_dv, wrench, support_vel, task, sup0, fre0, joint_space,
        damping, reg2, 1.0 / mass, tau,
    )  # fmt: skip
