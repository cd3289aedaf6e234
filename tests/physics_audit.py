"""What the simulator itself did at every physics step of a trial, read from its own data.

The audit does not ask the backend what it applied: on MuJoCo it reads ``MjData`` (actuator
forces, ``xfrc_applied``, ``qfrc_applied``, the constraint forces of each floor contact); on
PyBullet it stands between the backend and its ``BulletClient`` and records every call that
reaches the engine (torques sent, external forces, any reset of the robot's state) and reads
the contact forces the engine reports after each ``stepSimulation``.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import pybullet

from pushrec.backends.mujoco import MujocoBackend
from pushrec.trial import Simulation

RESETS = ("resetBasePositionAndOrientation", "resetBaseVelocity", "resetJointState")


class _BulletRecorder:
    """A proxy of a ``BulletClient`` that records what is sent to the engine."""

    def __init__(self, client: Any, audit: PhysicsAudit) -> None:
        self._client, self._audit = client, audit

    def __getattr__(self, name: str) -> Any:
        attr = getattr(self._client, name)
        if name == "setJointMotorControlArray":

            def send(body: int, joints: list[int], mode: int, **kw: Any) -> Any:
                forces = np.asarray(kw.get("forces", []), dtype=float)
                if mode == pybullet.TORQUE_CONTROL:
                    self._audit.sent_torques = forces
                else:  # a motor switched on would move the joints by itself
                    self._audit.motor_force = max(self._audit.motor_force, *np.abs(forces), 0.0)
                return attr(body, joints, mode, **kw)

            return send
        if name == "applyExternalForce":

            def push(body: int, link: int, force: Any, pos: Any, frame: int) -> Any:
                self._audit.step_push += np.asarray(force, dtype=float)
                return attr(body, link, force, pos, frame)

            return push
        if name in RESETS or name == "applyExternalTorque":
            self._audit.forbidden.append(name)
        return attr


class PhysicsAudit:
    """Checks and integrates every physics step, through the backend's ``physics_step_hook``.

    The backend then steps one physics step at a time but computes what it computes without
    the audit (the torques and the push's wrench held per call as usual), so the audited
    trial is the trial itself, to the bit (``test_honest_physics``).

    After a trial: ``outside``/``inside`` count the physics steps with an external force
    outside/inside ``window``; ``over`` the steps with an actuator beyond its limit;
    ``forbidden`` the state resets or torque pokes sent during the trial and ``motor_force``
    the largest force given to a PyBullet position or velocity motor (restoring a snapshot
    switches the default motors off, with force 0);
    ``impulse`` (3,) the time integral of floor contact force + push; ``duration`` the time
    the audit saw. While it is on, trials run from the settled state, every tick (no start
    from the copy of the ticks before the push, ``Simulation.checkpoints``): it sees every
    physics step of the trial.
    """

    def __init__(self, sim: Simulation, window: tuple[float, float]) -> None:
        self.sim, self.window = sim, window
        self.outside = self.inside = self.over = 0
        self.forbidden: list[str] = []
        self.motor_force = 0.0  # N·m, the largest force allowed to a PyBullet motor
        self.sent_torques = np.zeros(12)
        self.step_push = np.zeros(3)
        self.impulse = np.zeros(3)
        self.duration = 0.0
        be = sim.backend
        self._checkpoints, sim.checkpoints = sim.checkpoints, False
        self._mujoco = isinstance(be, MujocoBackend)
        limits = be.torque_limits
        dt = be.timestep
        if not self._mujoco:
            self._client = be.client  # type: ignore[attr-defined]
            be.client = _BulletRecorder(self._client, self)  # type: ignore[attr-defined]

        def on_step(t: float) -> None:
            push, applied, contact = self._read()
            self.step_push = np.zeros(3)
            in_window = window[0] - 1e-9 <= t < window[1] - 1e-9
            if np.linalg.norm(push) > 0:
                self.inside += in_window
                self.outside += not in_window
            self.over += int(np.any(np.abs(applied) > limits + 1e-9))
            self.impulse += (contact + push) * dt
            self.duration += dt

        be.physics_step_hook = on_step

    def _read(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(external force, actuator torques, floor contact force on the robot) of the step."""
        be = self.sim.backend
        if self._mujoco:
            m, d = be.model, be.data  # type: ignore[attr-defined]
            assert not np.any(d.qfrc_applied), "generalized forces applied to the robot"
            floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
            total, f6 = np.zeros(3), np.zeros(6)
            for i in range(d.ncon):
                c = d.contact[i]
                if floor not in (c.geom1, c.geom2):
                    continue
                mujoco.mj_contactForce(m, d, i, f6)
                world = c.frame.reshape(3, 3).T @ f6[:3]  # the force geom1 exerts on geom2
                total += world if c.geom1 == floor else -world
            return d.xfrc_applied[:, :3].sum(axis=0), d.actuator_force.copy(), total
        total = np.zeros(3)
        for cp in self._client.getContactPoints(bodyA=be.body, bodyB=be.plane):  # type: ignore[attr-defined]
            total += cp[9] * np.asarray(cp[7])  # normal force, on A (the robot) along n_B→A
            total += cp[10] * np.asarray(cp[11]) + cp[12] * np.asarray(cp[13])  # friction on A
        return self.step_push.copy(), self.sent_torques.copy(), total

    def close(self) -> None:
        """Take the hook off and give the backend its client back."""
        be = self.sim.backend
        be.physics_step_hook = None
        self.sim.checkpoints = self._checkpoints
        if not self._mujoco:
            be.client = self._client  # type: ignore[attr-defined]
