"""PyBullet backend: the robot of :mod:`pushrec.robot` loaded from generated URDF.

The simulation is PyBullet's own (its own ``BulletClient`` in DIRECT mode, never the module
global connection): contacts, friction, joint limits and integration. Joints are torque
controlled (the default velocity motors are switched off, PyBullet's default link damping is
set to zero), the torques are re-sent every physics step, and so is the push, since PyBullet
clears external forces after each step.

PyBullet reports a link's centre-of-mass frame, not its URDF frame: poses and velocities are
converted to the URDF frames, the conventions of :mod:`pushrec.backends.base`. The equations of
motion the controllers need (mass matrix, bias forces, Jacobians) come from the same robot
description compiled by MuJoCo, used here only as a rigid-body dynamics library (no floor, no
contacts, never stepped), evaluated at PyBullet's state.

PyBullet clamps every joint's speed at 100 rad/s by default, a clamp that does not conserve
momentum: a falling robot's light feet and shins reach it, and the CoM's velocity then jumped by
3 m/s in 0.03 s with nothing touching the floor. The clamp is moved out of reach
(:data:`NO_JOINT_SPEED_CLAMP`): MuJoCo has none, and the URDF's velocity limit is not enforced by
either simulator.
"""

from __future__ import annotations

import contextlib
import ctypes
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pybullet
from pybullet_utils import bullet_client

from pushrec import robot as rb
from pushrec import urdf
from pushrec.backends import overlay
from pushrec.backends.base import Dynamics, RobotState, SimulatorClock
from pushrec.backends.mjmodel import ModelView
from pushrec.mjcf import compile_model


def flush_c_stdout() -> None:
    """Flush C's stdio buffers now.

    PyBullet prints through them (``argv[0]=`` when a plugin loads). Into a pipe C buffers
    until the process exits, so that line would come after everything Python printed, the
    CLI's last line (the run directory) included.
    """
    with contextlib.suppress(OSError, AttributeError, TypeError):  # no C library to call
        ctypes.CDLL(None).fflush(None)


RENDER_FOV_DEG = 45.0  # vertical field of view, as MuJoCo's default free camera
# rad/s: PyBullet's joint-speed clamp (its maxJointVelocity, 100 by default) set far above any
# speed a joint reaches, so that no clamp breaks the conservation of momentum (module docstring)
NO_JOINT_SPEED_CLAMP = 1.0e4


def _rot(xyzw: Any) -> np.ndarray:
    return np.array(pybullet.getMatrixFromQuaternion(xyzw)).reshape(3, 3)


class PybulletBackend(SimulatorClock):
    """One PyBullet simulation of the robot.

    Args:
        robot: the robot description.
        timestep: physics step, s.
        gravity: m/s².
        solver_iterations: constraint solver iterations per step.
        erp: error reduction parameter of contacts and joint limits.
        restitution: coefficient of restitution of the feet and the floor.
    """

    def __init__(
        self,
        robot: rb.RobotDescription,
        *,
        timestep: float,
        gravity: float,
        solver_iterations: int,
        erp: float,
        restitution: float,
    ) -> None:
        super().__init__(robot, timestep)
        self.desc = robot
        self._world = {"gravity": gravity, "iterations": solver_iterations, "erp": erp}
        self._restitution = restitution
        self.client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        # No renderer in the physics client: without it PyBullet builds no visual shapes, which
        # were most of the world's rebuild at every trial's restore (the URDF's own, and the
        # white stand-ins it makes from collision shapes). Pictures come from a second client.
        renderer = self.client.loadPlugin("tinyRendererPlugin")
        if renderer >= 0:
            self.client.unloadPlugin(renderer)
        flush_c_stdout()
        self._dir = tempfile.TemporaryDirectory(prefix="pushrec-urdf-")
        self._urdf = Path(self._dir.name) / f"{robot.cfg.name}.urdf"
        self._urdf.write_text(urdf.to_urdf(robot, visuals=False))  # physics only (above)
        self._picture: tuple[bullet_client.BulletClient, int, int, list[int]] | None = None
        self._snapshots = 0
        self._build_world()
        self._torso_com = np.asarray(robot.link(rb.TORSO).com, dtype=float)
        # The controllers' model: the same description, compiled by MuJoCo, never stepped.
        self.model = compile_model(robot, timestep=timestep, gravity=gravity, floor=False)
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        self.model.dof_armature[:] = 0.0  # URDF has no rotor inertia: the model matches the plant
        self.data = mujoco.MjData(self.model)
        self.view = ModelView(self.model, self.data)
        self._synced_at = -1

    def _build_world(self) -> None:
        """Floor and robot in an empty world, with every engine and contact setting."""
        c, robot, w = self.client, self.desc, self._world
        restitution = self._restitution
        c.setGravity(0.0, 0.0, -w["gravity"])
        c.setTimeStep(self.timestep)
        c.setPhysicsEngineParameter(
            numSolverIterations=w["iterations"], erp=w["erp"], contactERP=w["erp"]
        )
        friction = robot.cfg.friction
        plane = c.createMultiBody(0.0, c.createCollisionShape(pybullet.GEOM_PLANE))
        c.changeDynamics(plane, -1, lateralFriction=friction, restitution=restitution)
        g_floor, m_floor = rb.COLLISION[rb.FLOOR]
        c.setCollisionFilterGroupMask(plane, -1, g_floor, m_floor)
        self.plane = plane
        flags = (
            pybullet.URDF_USE_INERTIA_FROM_FILE
            | pybullet.URDF_USE_SELF_COLLISION
            | pybullet.URDF_MAINTAIN_LINK_ORDER
            | pybullet.URDF_USE_IMPLICIT_CYLINDER  # the exact cylinder, not a mesh hull
        )
        self.body = c.loadURDF(
            str(self._urdf), [0, 0, 1], [0, 0, 0, 1], useFixedBase=False, flags=flags
        )
        names = rb.joint_names()
        by_name = {
            c.getJointInfo(self.body, j)[1].decode(): j for j in range(c.getNumJoints(self.body))
        }
        self.joints = [by_name[n] for n in names]  # PyBullet joint indices, joint order
        link_names = {
            c.getJointInfo(self.body, j)[12].decode(): j for j in range(c.getNumJoints(self.body))
        }
        link_names[rb.TORSO] = -1
        self._foot_link = {s: link_names[rb.foot_body(s)] for s in rb.SIDES}
        # What the per-step contact query needs, looked up once: robot, floor, left and right foot.
        self._contact_query = (self.body, plane, self._foot_link["left"], self._foot_link["right"])
        for lk in robot.links:
            idx = link_names[lk.name]
            side = lk.side or "torso"
            grp, mask = rb.COLLISION[side]
            c.setCollisionFilterGroupMask(self.body, idx, grp, mask)
            c.changeDynamics(
                self.body,
                idx,
                lateralFriction=friction,
                restitution=restitution,
                linearDamping=0.0,
                angularDamping=0.0,
                jointDamping=lk.damping if lk.joint else 0.0,
            )
            if lk.joint:
                c.changeDynamics(self.body, idx, maxJointVelocity=NO_JOINT_SPEED_CLAMP)
        c.setJointMotorControlArray(
            self.body, self.joints, pybullet.VELOCITY_CONTROL, forces=[0.0] * len(self.joints)
        )

    # --- set-up -----------------------------------------------------------------------------
    def set_configuration(self, base_pos: np.ndarray, base_quat: np.ndarray, q: np.ndarray) -> None:
        """Place the robot at rest; PyBullet's base pose is its CoM frame."""
        c = self.client
        w, x, y, z = base_quat
        xyzw = [x, y, z, w]
        com = np.asarray(base_pos) + _rot(xyzw) @ self._torso_com
        c.resetBasePositionAndOrientation(self.body, com.tolist(), xyzw)
        c.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0])
        for j, angle in zip(self.joints, q, strict=True):
            c.resetJointState(self.body, j, float(angle), 0.0)
        self._after_reset(0)

    def _after_reset(self, steps: int) -> None:
        self.steps = steps
        self._period_other = self._contacts()
        self._push = None
        self.view.reset_rates()
        self._synced_at = -1

    def snapshot(self) -> np.ndarray:
        """The PyBullet world saved to a file (its number) and the step counter."""
        number = self._snapshots
        self._snapshots += 1
        self.client.saveBullet(str(self._snapshot_file(number)))
        return np.array([float(number), float(self.steps)])

    def _snapshot_file(self, number: int) -> Path:
        return Path(self._dir.name) / f"snapshot-{number}.bullet"

    def restore(self, snap: np.ndarray) -> None:
        """Return to a snapshot taken by :meth:`snapshot`, in a freshly built world.

        ``restoreState`` alone leaves the engine's contact caches as the last trial left them,
        so a trial's result depended (in its fifth digit) on the trial before it: the world is
        emptied and rebuilt first, so every trial starts from the same engine state.
        """
        self.client.resetSimulation()
        self._build_world()
        self.client.restoreState(fileName=str(self._snapshot_file(round(snap[0]))))
        self._after_reset(round(snap[1]))

    def checkpoint(self) -> None:
        """None: PyBullet's saved states do not resume exactly (see :meth:`restore`)."""
        return None

    def resume(self, point: object) -> None:
        """Not offered: :meth:`checkpoint` gives none."""
        raise NotImplementedError("PyBullet backend: no exact checkpoints")

    # --- stepping ---------------------------------------------------------------------------
    def step(self, torques: np.ndarray, n: int) -> None:
        """Hold ``torques`` (clipped to the limits) for ``n`` physics steps."""
        c, body = self.client, self.body
        # The client's methods, looked up once (BulletClient builds a partial per lookup).
        set_torques, step_simulation = c.setJointMotorControlArray, c.stepSimulation
        contact_points = c.getContactPoints
        forces = self.clip(torques).tolist()
        joints, torque_control = self.joints, pybullet.TORQUE_CONTROL
        contact_sums = self._contact_sums
        hook = self.physics_step_hook
        # The period's sums per foot: force, then force × the step's CoP (plain floats).
        lf = lx = ly = lz = rf = rx = ry = rz = 0.0
        other = False
        for _ in range(n):
            set_torques(body, joints, torque_control, forces=forces)
            if self._push is not None and self.push_active(self.steps):
                pos, orn = c.getBasePositionAndOrientation(body)
                rot = _rot(orn)
                origin = np.asarray(pos) - rot @ self._torso_com
                point = origin + rot @ np.asarray(self._push.point)
                c.applyExternalForce(
                    body, -1, self._push.force.tolist(), point.tolist(), pybullet.WORLD_FRAME
                )
            step_simulation()
            self.steps += 1
            if hook is not None:
                hook(self.time - self._dt)
            a0, a1, a2, a3, b0, b1, b2, b3, touched = contact_sums(contact_points)
            other = other or touched
            # Through the step's CoP (force × CoP, not the moment itself): the numbers of the
            # step-by-step CoP average this backend has always reported.
            cx, cy, cz = (a1 / a0, a2 / a0, a3 / a0) if a0 > 1e-9 else (0.0, 0.0, 0.0)
            lf += a0
            lx += a0 * cx
            ly += a0 * cy
            lz += a0 * cz
            cx, cy, cz = (b1 / b0, b2 / b0, b3 / b0) if b0 > 1e-9 else (0.0, 0.0, 0.0)
            rf += b0
            rx += b0 * cx
            ry += b0 * cy
            rz += b0 * cz
        # PyBullet's contacts are impulsive: report the period's mean force (and its CoP), so a
        # landing impulse inside the period is not missed by sampling only its last step.
        self._write_contacts({"left": (lf, lx, ly, lz), "right": (rf, rx, ry, rz)}, n)
        self._period_other = other

    # --- reading ----------------------------------------------------------------------------
    def _sync(self) -> None:
        """Copy PyBullet's state into the dynamics model (URDF frames, MuJoCo coordinates)."""
        if self._synced_at == self.steps:
            return
        c, body, d = self.client, self.body, self.data
        pos, orn = c.getBasePositionAndOrientation(body)
        lin, ang = c.getBaseVelocity(body)
        rot = _rot(orn)
        offset = rot @ self._torso_com
        (wx, wy, wz), (ox, oy, oz), (vx, vy, vz) = ang, offset.tolist(), lin
        js = c.getJointStates(body, self.joints)
        d.qpos[0:3] = pos
        d.qpos[0:3] -= offset  # the origin: the CoM frame less the torso CoM's offset
        x, y, z, w_ = orn
        d.qpos[3:7] = (w_, x, y, z)  # MuJoCo's order
        d.qpos[self.view.q_index] = [s[0] for s in js]
        # v_origin = v_com − ω × offset (plain floats: np.cross costs ~100 µs here)
        d.qvel[0:3] = (vx - (wy * oz - wz * oy), vy - (wz * ox - wx * oz), vz - (wx * oy - wy * ox))
        d.qvel[3:6] = rot.T @ np.asarray(ang)  # MuJoCo: free-joint angular velocity, body frame
        d.qvel[6:] = [s[1] for s in js]
        # What the view reads, and only that (no collision or constraint solve: the dynamics
        # model never steps): kinematics, CoM frames, mass matrix, velocities, bias forces.
        m = self.model
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_crb(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_passive(m, d)
        mujoco.mj_rne(m, d, 0, d.qfrc_bias)
        self._synced_at = self.steps

    def _contact_sums(
        self, contact_points: Callable[..., Any] | None = None
    ) -> tuple[float, float, float, float, float, float, float, float, bool]:
        """This step's ``Σ fₙ, Σ fₙ·x, Σ fₙ·y, Σ fₙ·z``, left foot then right, and other contact.

        The last item: whether anything but the feet touches the floor. Plain floats (this runs
        every physics step); ``contact_points``: the client's ``getContactPoints``, if looked up
        already.
        """
        body, plane, left, right = self._contact_query
        a0 = a1 = a2 = a3 = b0 = b1 = b2 = b3 = 0.0
        other = False
        points = contact_points or self.client.getContactPoints
        for cp in points(bodyA=body, bodyB=plane):
            link, fn = cp[3], cp[9]
            if link == left:
                p = cp[6]
                a0 += fn
                a1 += fn * p[0]
                a2 += fn * p[1]
                a3 += fn * p[2]
            elif link == right:
                p = cp[6]
                b0 += fn
                b1 += fn * p[0]
                b2 += fn * p[1]
                b3 += fn * p[2]
            else:
                other = other or fn > 0.0
        return a0, a1, a2, a3, b0, b1, b2, b3, other

    def _contacts(self) -> bool:
        """This step's contacts into the view's :attr:`~ModelView.contacts`; other contact."""
        a0, a1, a2, a3, b0, b1, b2, b3, other = self._contact_sums()
        self._write_contacts({"left": (a0, a1, a2, a3), "right": (b0, b1, b2, b3)}, 1)
        return other

    def _write_contacts(self, sums: dict[str, tuple[float, float, float, float]], n: int) -> None:
        """Per foot ``Σ fₙ, Σ fₙ·x, Σ fₙ·y, Σ fₙ·z`` over ``n`` steps into the view's contacts.

        The mean normal force and the centre of pressure (zero where the foot carries none).
        """
        for row, side in zip(self.view.contacts, rb.SIDES, strict=True):
            f, mx, my, mz = sums[side]
            row[:] = (f / n, mx / f, my / f, mz / f) if f > 1e-9 else (f / n, 0.0, 0.0, 0.0)

    def state(self) -> RobotState:
        """The robot's state now (PyBullet's, in the URDF frames)."""
        self._sync()
        return self.view.state(self.time, self._period_other)

    def dynamics(self) -> Dynamics:
        """Equations of motion at PyBullet's current state (the MuJoCo-compiled model)."""
        self._sync()
        return self.view.dynamics()

    def warnings(self) -> dict[str, int]:
        """PyBullet raises no warnings of its own; a non-finite state shows as instability."""
        return {} if not self.unstable() else {"non_finite_state": 1}

    def unstable(self) -> bool:
        """Whether the base pose or velocity stopped being finite."""
        pos, orn = self.client.getBasePositionAndOrientation(self.body)
        lin, ang = self.client.getBaseVelocity(self.body)
        return not bool(np.all(np.isfinite([*pos, *orn, *lin, *ang])))

    def render(
        self, *, width: int, height: int, markers: list[dict[str, object]], camera: dict[str, float]
    ) -> np.ndarray:
        """An RGB frame from PyBullet's software renderer, with the markers drawn in.

        The markers are not bodies in the world: they are projected into the image with the
        camera's view and projection matrices (:mod:`pushrec.backends.overlay`), so rendering cannot
        touch the physics. Floor discs are drawn only where the image shows the floor.
        """
        c, plane = self._picture_world()
        # MuJoCo's free camera: it looks along (azimuth, elevation) at ``lookat`` from
        # ``distance`` away, so both backends' pictures are taken from the same place.
        az, el = np.radians(camera["azimuth"]), np.radians(camera["elevation"])
        forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        target = np.asarray(camera["lookat"], dtype=float)
        eye = target - float(camera["distance"]) * forward
        view = c.computeViewMatrix(eye.tolist(), target.tolist(), [0.0, 0.0, 1.0])
        proj = c.computeProjectionMatrixFOV(
            fov=RENDER_FOV_DEG, aspect=width / height, nearVal=0.05, farVal=20.0
        )
        _, _, rgba, _, seg = c.getCameraImage(
            width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER
        )
        image = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
        floor = np.asarray(seg).reshape(height, width) == plane
        return overlay.draw_markers(
            image,
            markers,  # type: ignore[arg-type]
            overlay.Projection(view, proj, width, height),
            floor=floor,
        )

    def _picture_world(self) -> tuple[bullet_client.BulletClient, int]:
        """A second client with the robot's visual shapes, posed as the simulated robot is now.

        Built at the first picture; it never steps. Returns the client and its floor's id.
        """
        if self._picture is None:
            c = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
            path = Path(self._dir.name) / f"{self.desc.cfg.name}-visual.urdf"
            path.write_text(urdf.to_urdf(self.desc))
            plane = c.createMultiBody(0.0, c.createCollisionShape(pybullet.GEOM_PLANE))
            flags = (  # the physics robot's frames: its base frame is the CoM frame in the file
                pybullet.URDF_USE_INERTIA_FROM_FILE
                | pybullet.URDF_MAINTAIN_LINK_ORDER
                | pybullet.URDF_USE_IMPLICIT_CYLINDER
            )
            body = c.loadURDF(str(path), [0, 0, 1], [0, 0, 0, 1], flags=flags)
            by_name = {c.getJointInfo(body, j)[1].decode(): j for j in range(c.getNumJoints(body))}
            self._picture = (c, body, plane, [by_name[n] for n in rb.joint_names()])
        c, body, plane, joints = self._picture
        pos, orn = self.client.getBasePositionAndOrientation(self.body)
        c.resetBasePositionAndOrientation(body, pos, orn)
        states = self.client.getJointStates(self.body, self.joints)
        for j, s in zip(joints, states, strict=True):
            c.resetJointState(body, j, s[0])
        return c, plane

    def close(self) -> None:
        """Disconnect from PyBullet."""
        if self._picture is not None:
            with contextlib.suppress(pybullet.error):
                self._picture[0].disconnect()
            self._picture = None
        if getattr(self, "client", None) is not None:
            with contextlib.suppress(pybullet.error):
                self.client.disconnect()
            self.client = None  # type: ignore[assignment]
        self._dir.cleanup()
