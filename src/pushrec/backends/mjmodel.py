"""Named access to a compiled MuJoCo model of the robot: its state and equations of motion.

The MuJoCo backend reads its simulation through this view; the PyBullet backend uses the same
view on a never-stepped copy of the model as its rigid-body dynamics library, after copying
PyBullet's state into it. Either way the conventions of :mod:`pushrec.backends.base` hold.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numba import carray, njit

from pushrec import robot as rb
from pushrec.backends import mjcall
from pushrec.backends.base import Dynamics, FootState, RobotState
from pushrec.fmath import matvec3

_STATE_SIZE = 95  # floats ModelView.state gathers (see its _read_state)


@njit(cache=True)
def _read_state(
    m: int,
    d: int,
    site: int,
    soles: np.ndarray,
    parts: np.ndarray,
    vel: np.ndarray,
    prev_com_vel: np.ndarray,
    prev_angmom: np.ndarray,
    inv_dt: float,
    out: np.ndarray,
) -> None:
    """The state read of :meth:`ModelView.state`, after ``mj_step1``, into ``out``.

    First MuJoCo's ``mj_subtreeVel``, and the soles' ``mj_objectVelocity`` (world frame) into
    ``vel``. Then the buffers ``parts`` names (rows of address and length, float64) copied end
    to end into ``out``, and after them the rates: of the CoM velocity (``out[3:6]``) and of
    the angular momentum (``out[6:9]``), ``(now − prev)·inv_dt`` (left as they are when
    ``inv_dt`` is 0). Last the base's angular velocity in the world frame, ``R ω_local`` (the
    torso rotation ``out[39:48]`` times ``out[84:87]``).
    """
    mjcall.subtree_vel(m, d)
    mjcall.object_velocity(m, d, site, soles[0], vel[0:6].ctypes.data, 0)
    mjcall.object_velocity(m, d, site, soles[1], vel[6:12].ctypes.data, 0)
    k = 0
    for j in range(parts.shape[0]):
        a = carray(mjcall.float_pointer(parts[j, 0]), (parts[j, 1],))
        for i in range(a.shape[0]):
            out[k] = a[i]
            k += 1
    if inv_dt != 0.0:
        for i in range(3):
            out[k + i] = (out[3 + i] - prev_com_vel[i]) * inv_dt
            out[k + 3 + i] = (out[6 + i] - prev_angmom[i]) * inv_dt
    matvec3(out[39:48].reshape((3, 3)), out[84:87], out[k + 6 : k + 9])


@njit(cache=True)
def _read_dynamics(
    m: int,
    d: int,
    bodies: np.ndarray,
    soles: np.ndarray,
    site_xpos: np.ndarray,
    mass: np.ndarray,
    jac0: np.ndarray,
    jac1: np.ndarray,
    jd0: np.ndarray,
    jd1: np.ndarray,
    qfrc_bias: np.ndarray,
    qfrc_passive: np.ndarray,
    bias: np.ndarray,
) -> None:
    """MuJoCo's ``mj_fullM``, both soles' ``mj_jac`` and ``mj_jacDot``, and ``h``.

    Sole ``k`` is site ``soles[k]`` (its centre ``site_xpos[soles[k]]``) on body ``bodies[k]``;
    ``jac_k`` and ``jd_k`` take the linear rows, then the angular ones;
    ``bias = qfrc_bias − qfrc_passive``.
    """
    mjcall.full_m(m, d, mass.ctypes.data)
    p = site_xpos[soles[0]].ctypes.data
    mjcall.jac(m, d, jac0[0:3].ctypes.data, jac0[3:6].ctypes.data, p, bodies[0])
    mjcall.jac_dot(m, d, jd0[0:3].ctypes.data, jd0[3:6].ctypes.data, p, bodies[0])
    p = site_xpos[soles[1]].ctypes.data
    mjcall.jac(m, d, jac1[0:3].ctypes.data, jac1[3:6].ctypes.data, p, bodies[1])
    mjcall.jac_dot(m, d, jd1[0:3].ctypes.data, jd1[3:6].ctypes.data, p, bodies[1])
    for i in range(bias.shape[0]):
        bias[i] = qfrc_bias[i] - qfrc_passive[i]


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
        # The addresses the compiled reads pass to MuJoCo's C functions (see mjcall).
        self._m, self._d = int(m._address), int(data._address)
        self._site = int(mujoco.mjtObj.mjOBJ_SITE)
        self._sides = tuple(self.sole)
        self._soles = np.array([self.sole[side] for side in self._sides], dtype=np.int64)
        # What state() gathers, as views of the data's arrays (MjData never reallocates them);
        # the soles' (angular, linear) velocities are computed into _vel first.
        self._vel = np.empty(12)
        # The feet's contacts with the floor, per side of rb.SIDES: normal force (N), then the
        # centre of pressure (world; zero when the foot carries no force). The backend writes
        # them before each state read.
        self.contacts = np.zeros((len(self._sides), 4))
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
            self.contacts.reshape(-1),  # 87: normal force, CoP per foot (a view)
        )
        # What dynamics() fills, once: its buffers and the views of the data it reads.
        nv = m.nv
        self._mass = np.empty((nv, nv))
        self._bias = np.empty(nv)
        jac = {s: np.empty((6, nv)) for s in self._sides}
        jdv = {s: np.empty(6) for s in self._sides}
        self._jd = tuple(np.empty((6, nv)) for _ in self._sides)  # J̇ of each sole
        self._jdv = tuple(jdv[s] for s in self._sides)
        self._eom_args = (
            np.array([self.foot_body[s] for s in self._sides], dtype=np.int64),
            self._soles,
            d.site_xpos,
            self._mass,
            *(jac[s] for s in self._sides),
            *self._jd,
            d.qfrc_bias,
            d.qfrc_passive,
            self._bias,
        )
        self._qvel = d.qvel
        self._dynamics = Dynamics(
            mass_matrix=self._mass,
            bias=self._bias,
            foot_jac=jac,
            foot_jacdot_v=jdv,
            total_mass=self.total_mass,
        )
        if any(a.base is None for a in self._gather if a is not self._vel):  # views only
            raise RuntimeError("joint addresses are not contiguous: state() needs views")
        if not all(a.flags.c_contiguous and a.dtype == np.float64 for a in self._gather):
            raise RuntimeError("state() gathers contiguous float64 buffers only")
        # ... handed to the compiled read by address (the views above keep them alive)
        self._parts = np.array([(a.ctypes.data, a.size) for a in self._gather], dtype=np.uint64)
        if sum(len(a) for a in self._gather) != _STATE_SIZE:
            raise RuntimeError("the state gather does not add up to _STATE_SIZE floats")
        self.reset_rates()
        self._check_compiled_reads()

    def _check_compiled_reads(self) -> None:
        """Raise unless the compiled reads give the bindings' results to the bit.

        The kernels call MuJoCo's C functions by the signatures of ``mjcall``; a MuJoCo
        release that changed one fails here, not quietly. Checked on the data as it is, with
        every joint moving (so that J̇ is not zero); the data's positions and velocities are
        put back afterwards.
        """
        m, d = self.model, self.data
        qpos, qvel = d.qpos.copy(), d.qvel.copy()
        d.qvel[:] = 0.1 * np.arange(1, m.nv + 1)
        mujoco.mj_forward(m, d)
        self.dynamics()
        buf, vel = np.empty(_STATE_SIZE + 9), np.empty(12)
        _read_state(
            self._m, self._d, self._site, self._soles, self._parts, self._vel, vel, vel, 0.0, buf
        )
        mass, lin, ang = np.empty_like(self._mass), np.empty((3, m.nv)), np.empty((3, m.nv))
        mujoco.mj_fullM(m, d, mass)
        same = np.array_equal(mass, self._mass)
        for k, side in enumerate(self._sides):
            point, body = d.site_xpos[self._soles[k]], self.foot_body[side]
            mujoco.mj_jac(m, d, lin, ang, point, body)
            same = same and np.array_equal(np.vstack([lin, ang]), self._dynamics.foot_jac[side])
            mujoco.mj_jacDot(m, d, lin, ang, point, body)
            same = same and np.array_equal(np.vstack([lin, ang]), self._jd[k])
        mujoco.mj_subtreeVel(m, d)
        for k in range(2):
            mujoco.mj_objectVelocity(m, d, self._site, self._soles[k], vel[6 * k : 6 * k + 6], 0)
        same = same and np.array_equal(vel, self._vel) and bool(np.any(self._jd[0]))
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_forward(m, d)
        if not same:
            raise RuntimeError(
                f"MuJoCo {mujoco.__version__}: the compiled state read disagrees with the "
                "bindings (a changed C signature? see pushrec.backends.mjcall)"
            )

    def reset_rates(self) -> None:
        """Forget the previous sample (CoM acceleration and momentum rate restart at zero)."""
        self._prev: tuple[float, np.ndarray, np.ndarray] | None = None
        self._acc = (np.zeros(3), np.zeros(3))

    def rates(self) -> tuple[object, ...]:
        """The previous sample the finite-difference rates use (for a checkpoint)."""
        return (self._prev, self._acc)

    def set_rates(self, rates: tuple[object, ...]) -> None:
        """Return to :meth:`rates`' sample (its arrays are never written again)."""
        self._prev, self._acc = rates  # type: ignore[assignment]

    def state(self, t: float, other_contact: bool) -> RobotState:
        """The robot's state at time ``t`` (rates by finite difference over the last sample).

        The feet's contacts are those the backend last wrote into :attr:`contacts`;
        ``other_contact``: whether a body other than a foot touches the floor.
        """
        # One compiled read into a fresh buffer; the state's arrays are views of it. Its tail
        # holds the CoM acceleration and the momentum rate over the last sample (finite
        # differences) and the base's angular velocity in the world frame.
        buf = np.empty(_STATE_SIZE + 9)
        prev, vel = self._prev, self._vel
        args = self._m, self._d, self._site, self._soles, self._parts, vel
        if prev is not None and t > prev[0]:
            _read_state(*args, prev[1], prev[2], 1.0 / (t - prev[0]), buf)
            self._acc = (buf[_STATE_SIZE : _STATE_SIZE + 3], buf[_STATE_SIZE + 3 : _STATE_SIZE + 6])
        else:
            _read_state(*args, vel, vel, 0.0, buf)
        com, com_vel, angmom = buf[0:3], buf[3:6], buf[6:9]
        self._prev = (t, com_vel, angmom)
        f0, f1 = buf[87:95:4].tolist()
        pos0, pos1 = buf[48:51], buf[60:63]
        feet = {
            self._sides[0]: FootState.of(
                pos0, buf[51:60].reshape(3, 3), buf[75:78], buf[72:75], f0,
                buf[88:91] if f0 > 0 else pos0,
            ),
            self._sides[1]: FootState.of(
                pos1, buf[63:72].reshape(3, 3), buf[81:84], buf[78:81], f1,
                buf[92:95] if f1 > 0 else pos1,
            ),
        }  # fmt: skip
        return RobotState.of(
            t,
            com,
            com_vel,
            self._acc[0],
            angmom,
            self._acc[1],
            buf[9:12],
            buf[39:48].reshape(3, 3),
            buf[12:15],
            buf[_STATE_SIZE + 6 :],
            buf[15:27],
            buf[27:39],
            feet,
            other_contact,
        )

    def dynamics(self) -> Dynamics:
        """Mass matrix, bias forces (minus passive forces) and sole Jacobians.

        The arrays are this view's buffers, refilled at every call: a :class:`Dynamics` holds
        for the state it was read at, until the next call (the control tick that reads it).
        """
        # mj_fullM, mj_jac and mj_jacDot write every entry
        _read_dynamics(self._m, self._d, *self._eom_args)
        (jd0, jd1), (jdv0, jdv1), qvel = self._jd, self._jdv, self._qvel
        np.dot(jd0, qvel, out=jdv0)  # J̇v: NumPy's BLAS call, as matmul's, with less overhead
        np.dot(jd1, qvel, out=jdv1)
        return self._dynamics
