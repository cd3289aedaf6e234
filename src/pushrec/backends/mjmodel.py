"""Named access to a compiled MuJoCo model of the robot: its state and equations of motion.

The MuJoCo backend reads its simulation through this view; the PyBullet backend uses the same
view on a never-stepped copy of the model as its rigid-body dynamics library, after copying
PyBullet's state into it. Either way the conventions of :mod:`pushrec.backends.base` hold.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numba import njit

from pushrec import robot as rb
from pushrec.backends.base import Dynamics, FootState, RobotState

Contacts = dict[str, tuple[float, np.ndarray]]  # side → (normal force N, CoP world)
_STATE_SIZE = 87  # floats ModelView.state gathers (see its _gather)


@njit(cache=True)
def _gather(
    parts: tuple[np.ndarray, ...],
    prev_com_vel: np.ndarray,
    prev_angmom: np.ndarray,
    inv_dt: float,
    out: np.ndarray,
) -> None:
    """Copy ``parts`` end to end into ``out``, then the rates after them.

    The rates: of the CoM velocity (``out[3:6]``) and of the angular momentum (``out[6:9]``),
    ``(now − prev)·inv_dt``, into the six floats after the parts (left as they are when
    ``inv_dt`` is 0).
    """
    k = 0
    for a in parts:
        for i in range(a.shape[0]):
            out[k] = a[i]
            k += 1
    if inv_dt != 0.0:
        for i in range(3):
            out[k + i] = (out[3 + i] - prev_com_vel[i]) * inv_dt
            out[k + 3 + i] = (out[6 + i] - prev_angmom[i]) * inv_dt


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """``idx`` as a slice if it is a run of consecutive addresses, else itself."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


class ModelView:
    """Robot quantities of one ``MjModel``/``MjData`` pair, by name.

    Args:
        model: the compiled robot (from :func:`pushrec.mjcf.compile_model`).
        data: its data, with kinematics and velocities up to date when read.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.model, self.data = model, data
        m = model
        names = rb.joint_names()
        jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
        self.qadr = np.array([m.jnt_qposadr[j] for j in jids])
        self.vadr = np.array([m.jnt_dofadr[j] for j in jids])
        if list(self.vadr) != list(range(6, 18)):
            raise RuntimeError(f"unexpected dof layout {self.vadr}; expected joints at 6..17")
        self.torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, rb.TORSO)
        self.foot_body = {
            s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, rb.foot_body(s)) for s in rb.SIDES
        }
        self.sole = {
            s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, rb.sole_site(s)) for s in rb.SIDES
        }
        self.total_mass = float(m.body_subtreemass[self.torso])
        # The joints' qpos and qvel addresses as slices when contiguous (faster than indices).
        self.q_index: slice | np.ndarray = _as_slice(self.qadr)
        self.qd_index: slice | np.ndarray = _as_slice(self.vadr)
        self._site = mujoco.mjtObj.mjOBJ_SITE
        self._sides = tuple(self.sole)
        self._soles = tuple(self.sole[side] for side in self._sides)
        # What state() gathers, as views of the data's arrays (MjData never reallocates them);
        # the soles' (angular, linear) velocities are computed into _vel first.
        self._vel = np.empty(12)
        d, b, (s0, s1) = data, self.torso, self._soles
        self._gather = (
            d.subtree_com[b],  # 0: com
            d.subtree_linvel[b],  # 3: com_vel
            d.subtree_angmom[b],  # 6: angmom
            d.qpos[0:3],  # 9: base_pos
            d.qvel[0:3],  # 12: base_lin_vel
            d.qpos[self.q_index],  # 15: q (12)
            d.qvel[self.qd_index],  # 27: qd (12)
            d.xmat[b],  # 39: base_rot (9)
            d.site_xpos[s0],  # 48: sole positions and rotations
            d.site_xmat[s0],
            d.site_xpos[s1],  # 60
            d.site_xmat[s1],
            self._vel,  # 72
            d.qvel[3:6],  # 84: base angular velocity, torso frame
        )
        # The soles' Jacobian points (views of site_xpos) and their bodies, by side.
        self._jac_points = tuple(
            (s, d.site_xpos[self.sole[s]], self.foot_body[s]) for s in rb.SIDES
        )
        if any(a.base is None for a in self._gather if a is not self._vel):
            raise RuntimeError("joint addresses are not contiguous: state() needs views")
        if sum(len(a) for a in self._gather) != _STATE_SIZE:
            raise RuntimeError("the state gather does not add up to _STATE_SIZE floats")
        self.reset_rates()

    def reset_rates(self) -> None:
        """Forget the previous sample (CoM acceleration and momentum rate restart at zero)."""
        self._prev: tuple[float, np.ndarray, np.ndarray] | None = None
        self._acc = (np.zeros(3), np.zeros(3))

    def state(self, t: float, contacts: Contacts, other_contact: bool) -> RobotState:
        """The robot's state at time ``t`` (rates by finite difference over the last sample)."""
        m, d = self.model, self.data
        mujoco.mj_subtreeVel(m, d)
        vel, (s0, s1) = self._vel, self._soles
        mujoco.mj_objectVelocity(m, d, self._site, s0, vel[0:6], 0)
        mujoco.mj_objectVelocity(m, d, self._site, s1, vel[6:12], 0)
        # One gather into a fresh buffer; the state's arrays are views of it. Its tail holds
        # the CoM acceleration and the momentum rate over the last sample (finite differences).
        buf = np.empty(_STATE_SIZE + 6)
        prev = self._prev
        if prev is not None and t > prev[0]:
            _gather(self._gather, prev[1], prev[2], 1.0 / (t - prev[0]), buf)
            self._acc = (buf[_STATE_SIZE : _STATE_SIZE + 3], buf[_STATE_SIZE + 3 :])
        else:
            _gather(self._gather, self._vel, self._vel, 0.0, buf)
        com, com_vel, angmom = buf[0:3], buf[3:6], buf[6:9]
        self._prev = (t, com_vel, angmom)
        base_rot = buf[39:48].reshape(3, 3)
        feet = {}
        for k, side in enumerate(self._sides):
            at, v = 48 + 12 * k, 72 + 6 * k
            fn, cop = contacts[side]
            pos = buf[at : at + 3]
            feet[side] = FootState(
                pos=pos,
                rot=buf[at + 3 : at + 12].reshape(3, 3),
                lin_vel=buf[v + 3 : v + 6],
                ang_vel=buf[v : v + 3],
                normal_force=fn,
                cop=cop if fn > 0 else pos,
            )
        return RobotState(
            time=t,
            com=com,
            com_vel=com_vel,
            com_acc=self._acc[0],
            angmom=angmom,
            angmom_rate=self._acc[1],
            base_pos=buf[9:12],
            base_rot=base_rot,
            base_lin_vel=buf[12:15],
            base_ang_vel=base_rot @ buf[84:87],
            q=buf[15:27],
            qd=buf[27:39],
            feet=feet,
            other_contact=other_contact,
        )

    def dynamics(self) -> Dynamics:
        """Mass matrix, bias forces (minus passive forces) and sole Jacobians."""
        m, d = self.model, self.data
        nv = m.nv
        mass = np.empty((nv, nv))  # mj_fullM, mj_jac and mj_jacDot write every entry
        mujoco.mj_fullM(m, d, mass)
        jac: dict[str, np.ndarray] = {}
        jdv: dict[str, np.ndarray] = {}
        jd = np.empty((6, nv))
        for s, point, body in self._jac_points:
            j = np.empty((6, nv))
            mujoco.mj_jac(m, d, j[0:3], j[3:6], point, body)
            mujoco.mj_jacDot(m, d, jd[0:3], jd[3:6], point, body)
            jac[s], jdv[s] = j, jd @ d.qvel
        return Dynamics(
            mass_matrix=mass,
            bias=d.qfrc_bias - d.qfrc_passive,
            foot_jac=jac,
            foot_jacdot_v=jdv,
            total_mass=self.total_mass,
        )
