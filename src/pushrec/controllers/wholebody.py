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

import numpy as np

from pushrec.backends.base import N_BASE, Dynamics, RobotState
from pushrec.config import BalanceConfig
from pushrec.controllers.balance import ground_wrench
from pushrec.controllers.kinematics import Kinematics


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
    m = dyn.mass_matrix
    jc = dyn.foot_jac[support]
    nv = m.shape[0]
    sup = slice(N_BASE + (0 if support == "left" else 6), N_BASE + (6 if support == "left" else 12))
    fre = slice(N_BASE + (0 if free == "left" else 6), N_BASE + (6 if free == "left" else 12))
    rhs_base = jc[:, 0:N_BASE].T @ wrench - dyn.bias[0:N_BASE]
    rhs_contact = -dyn.foot_jacdot_v[support] - contact_damping * support_vel
    # Scale the base rows (mass-sized) to unit size so the regularisation weighs rows alike.
    scale = 1.0 / dyn.total_mass
    if free_qdd is not None:
        # Joint-space free leg: its accelerations are known; 12 unknowns (base, support leg).
        cols = np.r_[0:N_BASE, sup]
        a = np.empty((12, 12))
        a[0:N_BASE] = m[0:N_BASE, cols] * scale
        a[N_BASE:] = jc[:, cols]
        b = np.concatenate([(rhs_base - m[0:N_BASE, fre] @ free_qdd) * scale, rhs_contact])
        at = a.T
        lhs = at @ a
        lhs.flat[::13] += regularization**2
        vdot = np.zeros(nv)
        vdot[cols] = np.linalg.solve(lhs, at @ b)
        vdot[fre] = free_qdd
    else:
        assert free_acc is not None, "give free_acc or free_qdd"
        jf = dyn.foot_jac[free]
        a = np.empty((18, nv))
        a[0:N_BASE] = m[0:N_BASE] * scale
        a[6:12] = jc
        a[12:18] = jf
        b = np.concatenate([rhs_base * scale, rhs_contact, free_acc - dyn.foot_jacdot_v[free]])
        at = a.T
        lhs = at @ a
        lhs.flat[:: nv + 1] += regularization**2
        vdot = np.linalg.solve(lhs, at @ b)
    return m[N_BASE:] @ vdot + dyn.bias[N_BASE:] - jc[:, N_BASE:].T @ wrench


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
    hip = state.base_pos + state.base_rot @ kin.hip_offset[side]
    hip_xy = hip[:2] if lead is None else hip[:2] + lead
    d2 = float(np.sum((foot_xy - hip_xy) ** 2))
    hip_max = np.sqrt(max((reach * kin.leg_length) ** 2 - d2, 0.0))
    return float(min(nominal, hip_max + (state.com[2] - hip[2])))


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
) -> np.ndarray:
    """Balance law + inverse dynamics: the joint torques of one control tick."""
    wrench = ground_wrench(
        state,
        support=support,
        cop_xy=cop_xy,
        com_height=com_height,
        yaw=yaw,
        gains=gains,
        mass=dyn.total_mass,
        gravity=gravity,
    )
    foot = state.feet[support]
    return support_torques(
        dyn,
        support=support,
        wrench=wrench,
        support_vel=np.concatenate([foot.lin_vel, foot.ang_vel]),
        free="left" if support == "right" else "right",
        free_acc=free_acc,
        free_qdd=free_qdd,
        contact_damping=gains.contact_damping,
        regularization=gains.regularization,
    )
