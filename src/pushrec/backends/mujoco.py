"""MuJoCo backend: the robot of :mod:`pushrec.robot` compiled from generated MJCF.

Control ticks use MuJoCo's split step: ``mj_step1`` computes kinematics, the mass matrix and
the bias forces for the current ``qpos``/``qvel`` (read by :meth:`state` and
:meth:`dynamics`), the controller sets ``ctrl``, ``mj_step2`` finishes that physics step and
the remaining steps of the control period run inside MuJoCo (``mj_step(nstep=n-1)``). Foot
contact forces are read after the last physics step of each period (they are the constraint
forces of that step, i.e. one physics step old at the next tick; MuJoCo's soft contacts make
them close to the period's mean).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numba import njit

from pushrec import robot as rb
from pushrec.backends.base import Dynamics, Push, RobotState, SimulatorClock
from pushrec.backends.mjmodel import ModelView
from pushrec.mjcf import compile_model

_WARNING_NAMES = [n for n in mujoco.mjtWarning.__members__ if n != "mjNWARNING"]


@njit(cache=True)
def _foot_contacts(
    geom: np.ndarray,
    pos: np.ndarray,
    addr: np.ndarray,
    force: np.ndarray,
    floor: int,
    lut: np.ndarray,
    out: np.ndarray,
) -> bool:
    """Each foot's floor normal force and centre of pressure, from the contacts in order.

    ``out[k] = (Σ fₙ, CoP x, y, z)`` for foot ``k`` of ``lut`` (geom id → foot index, −1 for
    other geoms), the CoP zero when the foot carries no force; ``fₙ = force[addr[i]]`` for
    contact ``i`` (``geom`` pairs, ``pos``). Returns whether a geom other than a foot's
    touches the floor.
    """
    sums = np.zeros((out.shape[0], 4))
    other = False
    for i in range(geom.shape[0]):
        g1, g2 = geom[i, 0], geom[i, 1]
        if g1 != floor and g2 != floor:
            continue
        k = lut[g2 if g1 == floor else g1]
        if k < 0:
            other = True
            continue
        f = force[addr[i]]
        sums[k, 0] += f
        sums[k, 1] += f * pos[i, 0]
        sums[k, 2] += f * pos[i, 1]
        sums[k, 3] += f * pos[i, 2]
    for k in range(out.shape[0]):
        fn = sums[k, 0]
        out[k, 0] = fn
        for j in range(1, 4):
            out[k, j] = sums[k, j] / fn if fn > 1e-9 else 0.0
    return other


@dataclass(frozen=True)
class _Checkpoint:
    """:meth:`MujocoBackend.checkpoint`: MuJoCo's data and what the wrapper keeps beside it."""

    data: mujoco.MjData
    steps: int
    fresh: bool
    push: Push | None
    push_steps: tuple[int, int]
    pushing: bool
    other_contact: bool
    contacts: np.ndarray
    rates: tuple[object, ...]


@njit(cache=True)
def _clip_into(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, out: np.ndarray) -> None:
    """``out = min(max(x, lo), hi)`` elementwise (a NaN stays NaN, as with NumPy's)."""
    for i in range(x.shape[0]):
        v = x[i]
        if v < lo[i]:
            v = lo[i]
        elif v > hi[i]:
            v = hi[i]
        out[i] = v


class MujocoBackend(SimulatorClock):
    """One MuJoCo simulation of the robot.

    Args:
        robot: the robot description.
        timestep: physics step, s.
        gravity: m/s².
        integrator: MuJoCo integrator name (``implicitfast``, ``Euler``, ...).
        cone: friction cone (``elliptic`` or ``pyramidal``).
        solver: constraint solver (``Newton``, ``CG``, ``PGS``).
        iterations: solver iterations per step.
        impratio: frictional-to-normal impedance ratio.
    """

    def __init__(
        self,
        robot: rb.RobotDescription,
        *,
        timestep: float,
        gravity: float,
        integrator: str,
        cone: str,
        solver: str,
        iterations: int,
        impratio: float,
    ) -> None:
        super().__init__(robot, timestep)
        self.model = compile_model(
            robot,
            timestep=timestep,
            gravity=gravity,
            options={
                "integrator": integrator,
                "cone": cone,
                "solver": solver,
                "iterations": iterations,
                "impratio": impratio,
            },
        )
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.view = ModelView(m, self.data)
        self._qadr = self.view.qadr
        self._torso = self.view.torso
        self._floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, rb.FLOOR)
        self._foot_geoms = {
            s: {g for g in range(m.ngeom) if m.geom_bodyid[g] == self.view.foot_body[s]}
            for s in rb.SIDES
        }
        # geom id → index of its foot in rb.SIDES, or −1 for a geom that is not a foot's
        self._geom_lut = np.full(m.ngeom, -1, dtype=np.int64)
        for k, s in enumerate(rb.SIDES):
            self._geom_lut[sorted(self._foot_geoms[s])] = k
        self._bad = [
            int(getattr(mujoco.mjtWarning, n))
            for n in ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL")
        ]
        self._elliptic = m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._warning_counts = self.data.warning.number  # a view: MuJoCo's live counters
        self._xfrc = self.data.xfrc_applied[self._torso]  # a view: the torso's applied wrench
        self._pushing = False
        self._neg_limits = -self._limits
        self._ctrl = self.data.ctrl  # a view: the actuators' inputs
        self._fresh = False  # whether mj_step1 ran for the current qpos/qvel
        self._contacts = self.view.contacts  # what _read_contacts writes, per rb.SIDES
        self._other_contact = False
        self._renderer: mujoco.Renderer | None = None
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION

    # --- set-up -----------------------------------------------------------------------------
    def set_configuration(self, base_pos: np.ndarray, base_quat: np.ndarray, q: np.ndarray) -> None:
        """Place the robot at rest (initialisation only); resets time to 0."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[0:3] = base_pos
        self.data.qpos[3:7] = base_quat
        self.data.qpos[self._qadr] = q
        self._after_reset(0)

    def _after_reset(self, step_count: int) -> None:
        self.steps = step_count
        self.data.time = step_count * self.timestep
        self._fresh = False
        self.view.reset_rates()
        self._push = None
        self.data.xfrc_applied[:] = 0.0
        self._pushing = False  # whether the push's force is in xfrc_applied
        mujoco.mj_forward(self.model, self.data)
        self._read_contacts()
        self._fresh = True

    def snapshot(self) -> np.ndarray:
        """Full integration state, MuJoCo's warning counters and the step counter."""
        size = mujoco.mj_stateSize(self.model, self._state_spec)
        buf = np.empty(size)
        mujoco.mj_getState(self.model, self.data, buf, self._state_spec)
        w = self.data.warning
        counters = [
            float(x) for i in range(len(_WARNING_NAMES)) for x in (w[i].number, w[i].lastinfo)
        ]
        return np.concatenate([buf, counters, [float(self.steps)]])

    def restore(self, snap: np.ndarray) -> None:
        """Return to a snapshot taken by :meth:`snapshot`, warning counters included.

        ``mj_setState`` leaves ``data.warning`` alone; :meth:`unstable` reads those counters
        cumulatively, so without this one blow-up would mark every later trial unstable.
        """
        n = 2 * len(_WARNING_NAMES)
        state, counters = snap[: -1 - n], snap[-1 - n : -1]
        mujoco.mj_setState(self.model, self.data, state, self._state_spec)
        for i in range(len(_WARNING_NAMES)):
            self.data.warning[i].number = round(counters[2 * i])
            self.data.warning[i].lastinfo = round(counters[2 * i + 1])
        self._after_reset(round(snap[-1]))

    def checkpoint(self) -> _Checkpoint:
        """A copy of the whole ``MjData`` (``mj_copyData``) and of this wrapper's own state."""
        data = mujoco.MjData(self.model)
        mujoco.mj_copyData(data, self.model, self.data)
        return _Checkpoint(
            data=data,
            steps=self.steps,
            fresh=self._fresh,
            push=self._push,
            push_steps=self._push_steps,
            pushing=self._pushing,
            other_contact=self._other_contact,
            contacts=self._contacts.copy(),
            rates=self.view.rates(),
        )

    def resume(self, point: object) -> None:
        """Copy a :meth:`checkpoint` back into this ``MjData``.

        Its buffers stay where they are: the compiled reads hold their addresses.
        """
        assert isinstance(point, _Checkpoint)
        mujoco.mj_copyData(self.data, self.model, point.data)
        self.steps, self._fresh = point.steps, point.fresh
        self._push, self._push_steps, self._pushing = point.push, point.push_steps, point.pushing
        self._other_contact = point.other_contact
        self._contacts[:] = point.contacts
        self.view.set_rates(point.rates)

    # --- stepping ---------------------------------------------------------------------------
    def _ensure_fresh(self) -> None:
        if not self._fresh:
            mujoco.mj_step1(self.model, self.data)
            self._fresh = True

    def _set_push_force(self, active: bool) -> None:
        xfrc = self._xfrc
        if not active or self._push is None:
            if self._pushing:
                xfrc[:] = 0.0
                self._pushing = False
            return
        self._pushing = True
        d = self.data
        rot = d.xmat[self._torso].reshape(3, 3)
        point = d.xpos[self._torso] + rot @ np.asarray(self._push.point, dtype=float)
        com = d.xipos[self._torso]
        xfrc[0:3] = self._push.force
        r, f = point - com, self._push.force
        xfrc[3:6] = (
            r[1] * f[2] - r[2] * f[1],
            r[2] * f[0] - r[0] * f[2],
            r[0] * f[1] - r[1] * f[0],
        )

    def step(self, torques: np.ndarray, n: int) -> None:
        """Hold ``torques`` (clipped to the limits) for ``n`` physics steps."""
        _clip_into(torques, self._neg_limits, self._limits, self._ctrl)  # clipped
        remaining = n
        while remaining > 0:
            k = self.steps
            chunk = remaining
            if self._push is not None:
                s0, s1 = self._push_steps
                if k >= s1:  # the push is over: its force off, and no more checks this trial
                    self._set_push_force(False)
                    self._push = None
                else:  # run up to the next push boundary at most
                    active = s0 <= k
                    chunk = max(1, min(remaining, (s1 if active else s0) - k))
                    self._set_push_force(active)
            hook = self.physics_step_hook
            if hook is None:
                self._advance(chunk)
            else:  # the same steps, one at a time (mj_step(m, d, n) is n one-step calls)
                for _ in range(chunk):
                    t = self.time
                    self._advance(1)
                    hook(t)
            remaining -= chunk
        self._read_contacts()

    def _advance(self, n: int) -> None:
        """``n`` physics steps (the first completes a fresh state's ``mj_step1``), counted."""
        m, d = self.model, self.data
        if self._fresh:
            mujoco.mj_step2(m, d)
            self._fresh = False
            if n > 1:
                mujoco.mj_step(m, d, n - 1)
        else:
            mujoco.mj_step(m, d, n)
        self.steps += n

    def _read_contacts(self) -> None:
        """Per-foot normal force and CoP from the constraint forces of the last step."""
        m, d = self.model, self.data
        con = d.contact
        if self._elliptic:
            # With elliptic cones the first row of a contact's block is its normal force.
            addr, force = con.efc_address, d.efc_force
        else:
            f6 = np.zeros(6)
            force = np.empty(d.ncon)
            for i in range(d.ncon):
                mujoco.mj_contactForce(m, d, i, f6)
                force[i] = f6[0]
            addr = np.arange(d.ncon)
        self._other_contact = _foot_contacts(
            con.geom, con.pos, addr, force, self._floor, self._geom_lut, self._contacts
        )

    # --- reading ----------------------------------------------------------------------------
    def state(self) -> RobotState:
        """The robot's state at the current time (runs ``mj_step1`` if needed)."""
        self._ensure_fresh()
        return self.view.state(self.time, self._other_contact)

    def dynamics(self) -> Dynamics:
        """Mass matrix, bias forces and sole Jacobians at the current state."""
        self._ensure_fresh()
        return self.view.dynamics()

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far, by name."""
        counts = [self.data.warning[i].number for i in range(len(_WARNING_NAMES))]
        return {n: int(c) for n, c in zip(_WARNING_NAMES, counts, strict=True) if c > 0}

    def unstable(self) -> bool:
        """Whether the simulator flagged a numerical instability (bad qacc, qpos or qvel)."""
        n = self._warning_counts
        return bool(n[self._bad[0]] or n[self._bad[1]] or n[self._bad[2]])

    # --- pictures ---------------------------------------------------------------------------
    def render(
        self, *, width: int, height: int, markers: list[dict[str, object]], camera: dict[str, float]
    ) -> np.ndarray:
        """Render the robot now from a free camera, with marker spheres and arrows added."""
        self._ensure_fresh()
        if self._renderer is None or (self._renderer.width, self._renderer.height) != (
            width,
            height,
        ):
            self.close()
            self._renderer = mujoco.Renderer(self.model, height=height, width=width)
        r = self._renderer
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = camera["lookat"]
        cam.distance = camera["distance"]
        cam.azimuth = camera["azimuth"]
        cam.elevation = camera["elevation"]
        r.update_scene(self.data, camera=cam)
        scn = r.scene
        for mk in markers:
            if scn.ngeom >= scn.maxgeom:
                break
            g = scn.geoms[scn.ngeom]
            rgba = np.asarray(mk["rgba"], dtype=np.float32)
            if mk["kind"] == "arrow":
                mujoco.mjv_initGeom(
                    g,
                    mujoco.mjtGeom.mjGEOM_ARROW,
                    np.zeros(3),
                    np.zeros(3),
                    np.eye(3).ravel(),
                    rgba,
                )
                mujoco.mjv_connector(
                    g,
                    mujoco.mjtGeom.mjGEOM_ARROW,
                    float(mk["width"]),  # type: ignore[arg-type]
                    np.asarray(mk["from"], dtype=float),
                    np.asarray(mk["to"], dtype=float),
                )
            else:
                size = np.asarray(mk["size"], dtype=float)
                kind = (
                    mujoco.mjtGeom.mjGEOM_CYLINDER
                    if mk["kind"] == "disc"
                    else mujoco.mjtGeom.mjGEOM_SPHERE
                )
                mujoco.mjv_initGeom(
                    g, kind, size, np.asarray(mk["pos"], dtype=float), np.eye(3).ravel(), rgba
                )
            scn.ngeom += 1
        return r.render().copy()

    def close(self) -> None:
        """Release the renderer (the model and data are freed with the object)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
