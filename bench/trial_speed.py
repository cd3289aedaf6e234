"""Trial-loop speed against raw physics on the same model.

    python bench/trial_speed.py [--backend mujoco] [--repeats 5] [--profile] [overrides ...]

Raw physics: MuJoCo's ``mj_step(model, data, nstep)`` or PyBullet's ``stepSimulation()``
from the settled initial state. Trial loop: ``Simulation.run`` on a fixed set of pushes with
the default controller and control rate. Each trial is followed at once by raw physics of the
same number of steps, and the ratio is taken per pass over the pushes (its median over the
passes), so that a machine whose speed drifts between seconds does not move the ratio.
Every trial is simulated from the settled state (``Simulation(cfg, checkpoints=False)``):
this bench times the loop per physics step it runs. Starting trials from the copy of their
common beginning (the default) saves steps, not time per step; ``bench/sweep_speed.py`` and
the wall times of the README measure that.
Prints a table, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

from hydra import compose, initialize_config_dir

from pushrec.config import register
from pushrec.records import PushSpec, TrialSpec
from pushrec.trial import Simulation

CONF = Path(__file__).resolve().parents[1] / "conf"
PUSHES = [(f, a) for f in (150.0, 350.0, 550.0) for a in (0.0, 90.0, 180.0, -45.0)]


def raw_seconds(sim: Simulation, steps: int, chunk: int = 500) -> float:
    """Seconds of raw physics for ``steps`` steps on the same model from the same state.

    MuJoCo: ``mj_step(model, data, nstep)`` (its actuators hold ``ctrl``). PyBullet:
    ``stepSimulation()`` with the torques re-sent before every step, as the trial loop must
    (``TORQUE_CONTROL`` lasts one step: sent once, the rest of the chunk times a limp robot).
    The robot starts from the settled state with the torques it balances with, and starts
    again from there every ``chunk`` steps (it is not controlled: left alone it would fall).
    """
    be = sim.backend
    state = sim.initial_state()
    tau = sim.control_systems((0.0, 0.0), None)(state, be.dynamics())
    done, elapsed = 0, 0.0
    while done < steps:
        n = min(chunk, steps - done)
        be.restore(sim.initial)
        if hasattr(be, "client"):  # PyBullet
            import pybullet

            c, body, joints, forces = be.client, be.body, be.joints, tau.tolist()
            # Looked up once, as the trial loop does (BulletClient builds a partial per lookup)
            set_torques, step_simulation = c.setJointMotorControlArray, c.stepSimulation
            t = time.perf_counter()
            for _ in range(n):
                set_torques(body, joints, pybullet.TORQUE_CONTROL, forces=forces)
                step_simulation()
        else:
            import mujoco

            be.data.ctrl[:] = tau
            t = time.perf_counter()
            mujoco.mj_step(be.model, be.data, n)
        elapsed += time.perf_counter() - t
        done += n
    return elapsed


def paired_pass(sim: Simulation) -> tuple[float, float, int, dict[str, int]]:
    """One pass over the fixed pushes: each trial, then raw physics of the same length.

    Returns (loop seconds, raw seconds, physics steps, outcomes). Each trial and its raw
    reference run within a fraction of a second of each other, so a machine whose speed
    drifts (a shared host, a clock that changes) slows both alike and their ratio holds.
    """
    dt = sim.backend.timestep
    loop = raw = 0.0
    steps, outcomes = 0, {}
    for f, a in PUSHES:
        t = time.perf_counter()
        r = sim.run(TrialSpec(push=PushSpec(force=f, angle_deg=a, duration=0.05)))
        loop += time.perf_counter() - t
        n = round(r.end_time / dt)
        raw += raw_seconds(sim, n)
        steps += n
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    return loop, raw, steps, outcomes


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


def physics_in_trials(sim: Simulation) -> float:
    """Steps/s of the simulator's own step calls inside the trial loop (the loop's ceiling).

    Times MuJoCo's ``mj_step1``/``mj_step2``/``mj_step`` or PyBullet's ``stepSimulation`` and
    ``setJointMotorControlArray`` (the raw reference re-sends the torques too) as the fixed
    pushes run (a timer around each call, nothing else). The trials' physics is not
    the raw reference's: pushes, two feet on the floor and crossing legs make more contacts
    than standing still, so even a loop with no overhead would stay below ratio 1.
    """
    spent = [0.0]

    def timed(f: Callable[..., Any]) -> Callable[..., Any]:
        def g(*a: Any, **k: Any) -> Any:
            t = time.perf_counter()
            out = f(*a, **k)
            spent[0] += time.perf_counter() - t
            return out

        return g

    be = sim.backend
    if hasattr(be, "client"):  # PyBullet: the client's methods are looked up per call
        names = ("stepSimulation", "setJointMotorControlArray")
        for n in names:
            setattr(be.client, n, timed(getattr(be.client, n)))
        try:
            _, steps, _ = loop_steps_per_s(sim)
        finally:
            for n in names:
                delattr(be.client, n)
    else:
        import mujoco

        names = ("mj_step", "mj_step1", "mj_step2")
        saved = {n: getattr(mujoco, n) for n in names}
        for n in names:
            setattr(mujoco, n, timed(saved[n]))
        try:
            _, steps, _ = loop_steps_per_s(sim)
        finally:
            for n in names:
                setattr(mujoco, n, saved[n])
    return steps / spent[0]


# Where a control tick's time goes: (label, module file suffix, function) entry points whose
# cumulative time --profile reports, nested ones indented under their parent. Compiled (numba)
# kernels are invisible to cProfile: their time is their Python caller's.
PROFILE = (
    ("backend: state read", "backends/mujoco.py|backends/pybullet.py", "state"),
    ("backend: dynamics (M, h, J)", "backends/mujoco.py|backends/pybullet.py", "dynamics"),
    ("backend: step (physics)", "backends/mujoco.py|backends/pybullet.py", "step"),
    ("end rules and measures", "outcome.py", "check"),
    ("control systems", "controllers/capture.py", "__call__"),
    ("  Stepping Control System", "controllers/stepping.py", "__call__"),
    ("    step-location calculator + learner", "step_location.py", "__call__"),
    ("    calculator's decision state", "step_location.py", "decision_state"),
    ("    swing path", "controllers/swing.py", "__call__"),
    ("    swing re-plan", "controllers/swing.py", "retarget"),
    ("    single support (balance law + solve)", "controllers/wholebody.py", "single_support"),
    ("  Stopping Control System (compiled)", "controllers/stopping.py", "__call__"),
    ("recording", "recording.py", "tick"),
)


def profile(sim: Simulation) -> None:
    """Run the fixed pushes under cProfile; print each part's time per control tick."""
    import cProfile
    import pstats

    prof = cProfile.Profile()
    prof.enable()
    _, steps, _ = loop_steps_per_s(sim)
    prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    ticks = steps / sim.decimation
    total = sum(tt for (_, _, tt, _, _) in stats.values())
    print(f"profile over {ticks:.0f} control ticks (cProfile adds overhead to Python code):")
    print(f"  {'whole tick':40s} {1e6 * total / ticks:8.1f} µs")
    for label, files, func in PROFILE:
        cum = sum(
            ct
            for (path, _, name), (_, _, _, ct, _) in stats.items()
            if name == func and any(path.endswith(f) for f in files.split("|"))
        )
        print(f"  {label:40s} {1e6 * cum / ticks:8.1f} µs  {100 * cum / total:5.1f} %")


def peak_rss_mb() -> float:
    """Peak resident memory of this process, MiB (``ru_maxrss`` is in KiB on Linux)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--backend", default="mujoco")
    ap.add_argument("--repeats", type=int, default=5, help="runs of each measurement (median)")
    ap.add_argument("--profile", action="store_true", help="also print where a tick's time goes")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. controller.control_hz=200")
    args = ap.parse_args()
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"backend={args.backend}", *args.overrides])
    sim = Simulation(cfg, checkpoints=False)
    paired_pass(sim)  # warm-up: the kernels loaded, the caches filled
    loops, raws, ratios = [], [], []
    steps, outcomes = 0, {}
    for _ in range(args.repeats):
        loop_s, raw_s, steps, outcomes = paired_pass(sim)
        loops.append(steps / loop_s)
        raws.append(steps / raw_s)
        ratios.append(raw_s / loop_s)
    inside = physics_in_trials(sim)
    if args.profile:
        profile(sim)
    sim.close()
    loop, raw, ratio = (statistics.median(x) for x in (loops, raws, ratios))
    hz = float(cfg.controller.control_hz)
    print(f"backend            {args.backend}")
    print(f"pushes             {len(PUSHES)} ({outcomes}), {steps} physics steps")
    print(f"raw physics        {raw:10.0f} steps/s  (median of {args.repeats})")
    print(f"trial loop         {loop:10.0f} steps/s  (control at {hz:g} Hz)")
    print(f"ratio              {ratio:10.3f}  (median of the passes' ratios)")
    print(
        f"physics in trials  {inside:10.0f} steps/s  (the simulator's own calls in the loop: "
        f"ceiling ratio {inside / raw:.3f})"
    )
    print(f"peak memory        {peak_rss_mb():10.0f} MiB (resident, this process)")
    print(
        json.dumps(
            {
                "backend": args.backend,
                "raw_steps_per_s": round(raw, 1),
                "loop_steps_per_s": round(loop, 1),
                "ratio": round(ratio, 4),
                "control_hz": hz,
                "repeats": args.repeats,
                "peak_rss_mb": round(peak_rss_mb(), 1),
                "physics_in_trials_steps_per_s": round(inside, 1),
            }
        )
    )


if __name__ == "__main__":
    main()
