"""Trial-loop speed against raw physics on the same model.

    python bench/trial_speed.py [--backend mujoco] [--repeats 3] [hydra overrides ...]

Raw physics: MuJoCo's ``mj_step(model, data, nstep)`` or PyBullet's ``stepSimulation()``
from the settled initial state. Trial loop: ``Simulation.run`` on a fixed set of pushes with
the default controller and control rate. Prints a table, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from hydra import compose, initialize_config_dir

from pushrec.config import register
from pushrec.records import PushSpec, TrialSpec
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"
PUSHES = [(f, a) for f in (150.0, 350.0, 550.0) for a in (0.0, 90.0, 180.0, -45.0)]


def raw_steps_per_s(sim: Simulation, steps: int, chunk: int = 500) -> float:
    """Raw physics speed on the same model from the same state, torques held.

    MuJoCo: ``mj_step(model, data, nstep)`` (its actuators hold ``ctrl``). PyBullet:
    ``stepSimulation()`` with the torques re-sent before every step, as the trial loop must
    (``TORQUE_CONTROL`` lasts one step: sent once, the rest of the chunk times a limp robot).
    """
    be = sim.backend
    state = sim.initial_state()
    tau = sim.control_systems((0.0, 0.0), None)(state, be.dynamics())
    done, elapsed = 0, 0.0
    while done < steps:
        be.restore(sim.initial)
        if hasattr(be, "client"):  # PyBullet
            import pybullet

            c, body, joints, forces = be.client, be.body, be.joints, tau.tolist()
            t = time.perf_counter()
            for _ in range(chunk):
                c.setJointMotorControlArray(body, joints, pybullet.TORQUE_CONTROL, forces=forces)
                c.stepSimulation()
        else:
            import mujoco

            be.data.ctrl[:] = tau
            t = time.perf_counter()
            mujoco.mj_step(be.model, be.data, chunk)
        elapsed += time.perf_counter() - t
        done += chunk
    return done / elapsed


def loop_steps_per_s(sim: Simulation) -> tuple[float, int, dict[str, int]]:
    """Physics steps per second of the real trial path, over the fixed pushes."""
    dt = sim.backend.timestep
    steps, outcomes = 0, {}
    t = time.perf_counter()
    for f, a in PUSHES:
        r = sim.run(TrialSpec(push=PushSpec(force=f, angle_deg=a, duration=0.05)))
        steps += round(r.end_time / dt)
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    return steps / (time.perf_counter() - t), steps, outcomes


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--backend", default="mujoco")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. controller.control_hz=200")
    args = ap.parse_args()
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"backend={args.backend}", *args.overrides])
    sim = Simulation(cfg)
    loop = max(loop_steps_per_s(sim)[0] for _ in range(args.repeats))
    _, steps, outcomes = loop_steps_per_s(sim)
    raw = max(raw_steps_per_s(sim, steps) for _ in range(args.repeats))
    sim.close()
    hz = float(cfg.controller.control_hz)
    print(f"backend            {args.backend}")
    print(f"pushes             {len(PUSHES)} ({outcomes}), {steps} physics steps")
    print(f"raw physics        {raw:10.0f} steps/s")
    print(f"trial loop         {loop:10.0f} steps/s  (control at {hz:g} Hz)")
    print(f"ratio              {loop / raw:10.3f}")
    print(
        json.dumps(
            {
                "backend": args.backend,
                "raw_steps_per_s": round(raw, 1),
                "loop_steps_per_s": round(loop, 1),
                "ratio": round(loop / raw, 4),
                "control_hz": hz,
            }
        )
    )


if __name__ == "__main__":
    main()
