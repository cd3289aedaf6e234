"""Sweep throughput on 1 and 2 workers: trials/s of a fixed slice of the paper's training sweep.

    python bench/sweep_speed.py [--parallel local|dask] [--trials 256] [--repeats 5] [overrides]

The slice: ``--trials`` trials taken at an even stride from the 11,250 trials of
``experiment=offline``'s training sweep (every push stepped to every offset of its grid), so it
holds near and far offsets, weak and strong pushes. ``--parallel local``: joblib with
``n_jobs=1`` (in this process) and ``n_jobs=2`` (two worker processes); ``--parallel dask``: a
``LocalCluster`` of 1 and of 2 worker processes (one thread each; with a single worker joblib
runs the batches in this process, as it does for ``n_jobs=1``). Each setting is warmed up
first (workers started, simulations settled), then ``--repeats`` rounds sweep the slice once
with each setting in turn (1 worker, then 2; no results store; with ``--parallel dask`` each
setting's sweeps run in a block, one LocalCluster at a time), so that a machine whose speed
drifts over minutes slows both alike: the ratio is the median of the rounds' ratios, the
median wall time of each setting gives its trials/s, and the CPU time of this process and its
workers per trial shows what parallelism costs apart from waiting for a core. The slice is 256
trials, about 5 s on two workers: with 64 (about 1 s) the last batch, which one worker runs
while the other waits, and the pool's start-up of each sweep weighed enough to move the ratio
by 0.1–0.2 between runs. Peak resident
memory (VmHWM) of this process and of its worker processes is printed, and the load average
before and after (other work on the same cores lowers the ratio).

The reference, measured in the same run: raw physics (``mj_step`` on the same model, from the
settled state with its balancing torques, as ``bench/trial_speed.py`` times it) in one process
and in two at once, on a two-process joblib pool. Its ratio, two processes' steps/s over one's, is
what this machine gives to work that shares nothing (no Python, no data, no pool traffic):
two cores that each run slower when both are busy (a shared host, shared caches, a clock that
drops under load) cap the sweep's ratio there, not the sweep. Prints a table, then one
JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import psutil
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, OmegaConf

from pushrec.cluster import open_engine
from pushrec.config import OfflineProtocolConfig, register, to_schema
from pushrec.experiments.offline import _pushes
from pushrec.parallel import map_trials
from pushrec.protocols import offset_grid
from pushrec.trial import Simulation, TrialSpec

CONF = Path(__file__).resolve().parents[1] / "conf"


def training_slice(cfg: DictConfig, n: int) -> list[TrialSpec]:
    """``n`` trials at an even stride through the training sweep's trials, in sweep order."""
    proto = to_schema(cfg.push, OfflineProtocolConfig)
    offsets = offset_grid(proto.offsets.n, proto.offsets.span)
    specs = [
        TrialSpec(push=p, offset=(float(dx), float(dy)))
        for p in _pushes(proto, "train")
        for dx, dy in offsets
    ]
    stride = max(1, len(specs) // n)
    return specs[::stride][:n]


def peak_rss_mb(pid: int) -> float:
    """Peak resident memory of one process (VmHWM), MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def worker_peaks() -> list[float]:
    """Peak resident memory of each live worker process below this one, MiB."""
    out = []
    for p in psutil.Process().children(recursive=True):
        cmd = " ".join(p.cmdline())
        if "resource_tracker" not in cmd:
            try:
                out.append(peak_rss_mb(p.pid))
            except FileNotFoundError:
                continue
    return out


def cpu_seconds() -> float:
    """CPU time (user + system) used so far by this process and its live worker processes, s."""
    total = 0.0
    for p in [psutil.Process(), *psutil.Process().children(recursive=True)]:
        try:
            t = p.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += t.user + t.system
    return total


def _sweep(cfg: DictConfig, specs: list[TrialSpec], n_jobs: int) -> tuple[float, float]:
    """One sweep of ``specs``: (wall s, CPU s of this process and its workers)."""
    batch = int(cfg.parallel.batch_size)
    t, c = time.perf_counter(), cpu_seconds()
    map_trials(cfg, specs, n_jobs=n_jobs, batch_size=batch, desc=f"{n_jobs} workers")
    return time.perf_counter() - t, cpu_seconds() - c


def _warm(cfg: DictConfig, specs: list[TrialSpec], n_jobs: int) -> None:
    """Workers started and their simulations settled, before any clock runs."""
    batch = int(cfg.parallel.batch_size)
    map_trials(cfg, specs[: 2 * batch * n_jobs], n_jobs=n_jobs, batch_size=batch, desc="warm")


def measure(
    cfgs: dict[int, DictConfig], specs: list[TrialSpec], repeats: int, in_turns: bool
) -> dict:
    """Warm up, then ``repeats`` sweeps of ``specs`` with each setting (workers → config).

    ``in_turns``: the settings take turns within each of ``repeats`` rounds (1 worker, then
    2), so a machine whose speed drifts over minutes slows both alike. Otherwise (a Dask
    cluster per setting: joblib's Dask backend is one global setting, so two clusters cannot
    be open at once) each setting runs its sweeps in a block. The ratio is the median of the
    rounds' ratios (sweep i of one setting against sweep i of the other).
    """
    walls: dict[int, list[float]] = {n: [] for n in cfgs}
    cpus: dict[int, list[float]] = {n: [] for n in cfgs}
    peaks: list[float] = []

    def record(n_jobs: int) -> None:
        wall, cpu = _sweep(cfgs[n_jobs], specs, n_jobs)
        walls[n_jobs].append(wall)
        cpus[n_jobs].append(cpu)

    if in_turns:
        for n_jobs, cfg in cfgs.items():
            _warm(cfg, specs, n_jobs)
        for _ in range(repeats):
            for n_jobs in cfgs:
                record(n_jobs)
        peaks = worker_peaks()
    else:
        for n_jobs, cfg in cfgs.items():
            with open_engine(cfg.parallel):
                _warm(cfg, specs, n_jobs)
                for _ in range(repeats):
                    record(n_jobs)
                peaks = worker_peaks()
    rows: dict = {}
    for n_jobs in cfgs:
        wall = statistics.median(walls[n_jobs])
        rows[n_jobs] = {
            "trials_per_s": round(len(specs) / wall, 3),
            "median_wall_s": round(wall, 2),
            "cpu_ms_per_trial": round(1000 * statistics.median(cpus[n_jobs]) / len(specs), 1),
            "walls_s": [round(w, 2) for w in walls[n_jobs]],
        }
    rows[2]["worker_peak_rss_mb"] = [round(m) for m in peaks]
    pairs = [a / b for a, b in zip(walls[1], walls[2], strict=True)]
    rows["ratio"] = statistics.median(pairs)
    rows["pair_ratios"] = [round(r, 3) for r in pairs]
    return rows


def raw_rate(cfg: DictConfig, seconds: float, chunk: int = 500) -> float:
    """Raw MuJoCo steps/s in this process for about ``seconds`` of wall time.

    The robot starts from the settled state with the torques it balances with, and starts
    again from there every ``chunk`` steps (``bench/trial_speed.py``'s raw reference).
    """
    import mujoco

    sim = Simulation(cfg, checkpoints=False)
    be = sim.backend
    state = sim.initial_state()
    tau = sim.control_systems((0.0, 0.0), None)(state, be.dynamics())
    model, data = be.model, be.data
    steps, spent = 0, 0.0
    while spent < seconds:
        be.restore(sim.initial)
        data.ctrl[:] = tau
        t = time.perf_counter()
        mujoco.mj_step(model, data, chunk)
        spent += time.perf_counter() - t
        steps += chunk
    sim.close()
    return steps / spent


def raw_scaling(cfg: DictConfig, seconds: float, repeats: int) -> dict:
    """Raw physics steps/s in one process and in two at once (the machine's own ratio).

    Both settings run as tasks of one warm two-process joblib pool, so the pair overlaps from
    its start; each task builds its simulation before it starts its clock. The median of
    ``repeats`` rounds.
    """
    from joblib import Parallel, delayed

    one, two = [], []
    with Parallel(n_jobs=2) as pool:
        pool(delayed(raw_rate)(cfg, 0.2) for _ in range(2))  # warm: workers up, imports done
        for _ in range(repeats):
            one.append(pool(delayed(raw_rate)(cfg, seconds) for _ in range(1))[0])
            two.append(sum(pool(delayed(raw_rate)(cfg, seconds) for _ in range(2))))
    r1, r2 = statistics.median(one), statistics.median(two)
    return {"one_steps_per_s": round(r1), "two_steps_per_s": round(r2), "ratio": round(r2 / r1, 3)}


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--parallel", choices=("local", "dask"), default="local")
    ap.add_argument("--trials", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument(
        "--raw-seconds", type=float, default=3.0, help="seconds of raw physics per reference task"
    )
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. parallel.batch_size=4")
    args = ap.parse_args()
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=[
                "experiment=offline",
                f"parallel={args.parallel}",
                "cache.enabled=false",
                *args.overrides,
            ],
        )
    specs = training_slice(cfg, args.trials)
    load_before = os.getloadavg()[0]
    cfgs = {}
    for workers in (1, 2):
        run_cfg = cfg.copy()
        OmegaConf.update(run_cfg, "parallel.n_jobs", workers)
        if args.parallel == "dask":
            OmegaConf.update(run_cfg, "parallel.n_workers", workers)
        cfgs[workers] = run_cfg
    rows = measure(cfgs, specs, args.repeats, in_turns=args.parallel == "local")
    ratio = rows["ratio"]
    raw = raw_scaling(cfg, args.raw_seconds, args.repeats)
    parent = peak_rss_mb(os.getpid())
    print(f"engine             {args.parallel}")
    print(f"slice              {len(specs)} training trials, median of {args.repeats} sweeps")
    for w in (1, 2):
        r = rows[w]
        print(
            f"{w} worker{'s' if w > 1 else ' '}          {r['trials_per_s']:8.2f} trials/s  "
            f"(median {r['median_wall_s']} s, {r['cpu_ms_per_trial']} CPU ms/trial)"
        )
    print(f"ratio 2/1          {ratio:8.2f}  (median of the rounds' {rows['pair_ratios']})")
    print(f"worker peak RSS    {rows[2]['worker_peak_rss_mb']} MiB")
    print(
        f"raw physics        {raw['one_steps_per_s']:8d} steps/s in 1 process, "
        f"{raw['two_steps_per_s']} in 2 at once (median of {args.repeats})"
    )
    print(f"raw ratio 2/1      {raw['ratio']:8.2f}  (this machine's own: work that shares nothing)")
    print(f"sweep / raw ratio  {ratio / raw['ratio']:8.2f}")
    print(f"parent peak RSS    {parent:8.0f} MiB")
    load = (load_before, os.getloadavg()[0])
    print(f"load average       {load[0]:.1f} before, {load[1]:.1f} after (other work on the cores)")
    print(
        json.dumps(
            {
                "parallel": args.parallel,
                "trials": len(specs),
                "repeats": args.repeats,
                "one": rows[1],
                "two": rows[2],
                "ratio": round(ratio, 3),
                "pair_ratios": rows["pair_ratios"],
                "raw": raw,
                "ratio_of_raw": round(ratio / raw["ratio"], 3),
                "parent_peak_rss_mb": round(parent),
                "cpus": os.cpu_count(),
                "load_average": [round(x, 2) for x in load],
            }
        )
    )


if __name__ == "__main__":
    main()
