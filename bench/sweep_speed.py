"""Sweep throughput on 1 and 2 workers: trials/s of a fixed slice of the paper's training sweep.

    python bench/sweep_speed.py [--parallel local|dask] [--trials 64] [--repeats 5] [overrides]

The slice: ``--trials`` trials taken at an even stride from the 11,250 trials of
``experiment=offline``'s training sweep (every push stepped to every offset of its grid), so it
holds near and far offsets, weak and strong pushes. ``--parallel local``: joblib with
``n_jobs=1`` (in this process) and ``n_jobs=2`` (two worker processes); ``--parallel dask``: a
``LocalCluster`` of 1 and of 2 worker processes (one thread each; with a single worker joblib
runs the batches in this process, as it does for ``n_jobs=1``). Each setting is warmed up
first (workers started, simulations settled), then the slice is swept ``--repeats`` times with
no results store; the median wall time gives trials/s, and the CPU time of this process and
its workers per trial shows what parallelism costs apart from waiting for a core. Peak resident
memory (VmHWM) of this process and of its worker processes is printed, and the load average
before and after (other work on the same cores lowers the ratio). Prints a table, then one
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
from pushrec.trial import TrialSpec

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


def measure(cfg: DictConfig, specs: list[TrialSpec], n_jobs: int, repeats: int) -> dict:
    """Warm up, then the median wall time of ``repeats`` sweeps of ``specs``."""
    batch = int(cfg.parallel.batch_size)
    with open_engine(cfg.parallel):
        map_trials(cfg, specs[: 2 * batch * n_jobs], n_jobs=n_jobs, batch_size=batch, desc="warm")
        walls, cpus = [], []
        for _ in range(repeats):
            t, c = time.perf_counter(), cpu_seconds()
            map_trials(cfg, specs, n_jobs=n_jobs, batch_size=batch, desc=f"{n_jobs} workers")
            walls.append(time.perf_counter() - t)
            cpus.append(cpu_seconds() - c)
        workers = worker_peaks()
    wall = statistics.median(walls)
    return {
        "trials_per_s": round(len(specs) / wall, 3),
        "median_wall_s": round(wall, 2),
        "cpu_ms_per_trial": round(1000 * statistics.median(cpus) / len(specs), 1),
        "walls_s": [round(w, 2) for w in walls],
        "worker_peak_rss_mb": [round(m) for m in workers],
    }


def main() -> None:
    """Measure and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--parallel", choices=("local", "dask"), default="local")
    ap.add_argument("--trials", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=5)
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
    rows = {}
    for workers in (1, 2):
        run_cfg = cfg.copy()
        OmegaConf.update(run_cfg, "parallel.n_jobs", workers)
        if args.parallel == "dask":
            OmegaConf.update(run_cfg, "parallel.n_workers", workers)
        rows[workers] = measure(run_cfg, specs, workers, args.repeats)
    ratio = rows[2]["trials_per_s"] / rows[1]["trials_per_s"]
    parent = peak_rss_mb(os.getpid())
    print(f"engine             {args.parallel}")
    print(f"slice              {len(specs)} training trials, median of {args.repeats} sweeps")
    for w, r in rows.items():
        print(
            f"{w} worker{'s' if w > 1 else ' '}          {r['trials_per_s']:8.2f} trials/s  "
            f"(median {r['median_wall_s']} s, {r['cpu_ms_per_trial']} CPU ms/trial; "
            f"worker peak RSS {r['worker_peak_rss_mb']} MiB)"
        )
    print(f"ratio 2/1          {ratio:8.2f}")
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
                "parent_peak_rss_mb": round(parent),
                "cpus": os.cpu_count(),
                "load_average": [round(x, 2) for x in load],
            }
        )
    )


if __name__ == "__main__":
    main()
