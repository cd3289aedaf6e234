"""The initial posture: balancing on one foot, the other raised, CoM over the support sole."""

from __future__ import annotations

import numpy as np

from pushrec.controllers.kinematics import Kinematics


def single_leg_posture(
    kin: Kinematics,
    *,
    support: str,
    com_height: float,
    lift_height: float,
    tol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The single-leg posture by fixed-point iteration on the torso position.

    Torso upright, support sole flat at the world origin, free sole flat under its hip
    ``lift_height`` above the floor, whole-body CoM ``com_height`` above the support sole centre.

    Returns:
        (base_pos (3,), base_quat (4,) w-x-y-z, q (12,)).

    Raises:
        ValueError: if the posture cannot be reached.
    """
    free = "left" if support == "right" else "right"
    q = np.zeros(12)
    for leg in (0, 6):  # start with bent knees, so Newton stays on the knee-forward branch
        q[leg + 2 : leg + 5] = (-0.25, 0.5, -0.25)
    base = np.array([0.0, -kin.hip_offset[support][1], com_height - 0.06])
    rot = np.eye(3)
    for _ in range(100):
        q = kin.leg_ik(support, -base, rot, q)
        free_sole = kin.hip_offset[free] + np.array([0.0, 0.0, lift_height - base[2]])
        q = kin.leg_ik(free, free_sole, rot, q)
        err = np.array([0.0, 0.0, com_height]) - (base + kin.com(q))
        if float(err @ err) < tol:
            return base, np.array([1.0, 0.0, 0.0, 0.0]), q
        base = base + err
    raise ValueError(f"no single-leg posture with CoM height {com_height} m (residual {err})")
