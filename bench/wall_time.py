"""Wall time of one pushrec command at this commit against a baseline commit, run in turns.

    python bench/wall_time.py [--baseline 2de90fc] [--repeats 3] [overrides ...]
    python bench/wall_time.py experiment=online

Each commit gets a fresh checkout of its own (``git worktree``, in a temporary folder), so
the current one compiles its kernels once, as a new clone does. Every run gets an empty
results store (``cache.dir`` a new folder) and tracks into its checkout's own MLflow store.
The two commits run one after the other, in turns (baseline first, then this commit first, and
so on), and each pair of runs gives a ratio, this commit's wall time over the baseline's: on a
machine whose speed drifts from minute to minute, runs minutes apart differ by more than the
code does, so the figure is the median of the pairs' ratios. The default command is
``experiment=offline``. Prints each run, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def checkout(commit: str, where: Path) -> Path:
    """A fresh checkout of ``commit`` at ``where`` (a detached git worktree)."""
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(where), commit],
        check=True,
    )
    return where


def timed_run(tree: Path, overrides: list[str], number: int) -> float:
    """Seconds one command takes in checkout ``tree``, with an empty store; raises if it fails."""
    store = tree / "outputs" / f"bench-cache-{number}"
    run_dir = tree / "outputs" / f"bench-run-{number}"
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    cmd = [
        sys.executable,
        "-m",
        "pushrec.cli",
        *overrides,
        f"cache.dir={store}",
        f"hydra.run.dir={run_dir}",
    ]
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"{tree.name}: {' '.join(overrides)} failed:\n{proc.stderr[-3000:]}")
    return wall


def main() -> None:
    """Run the turns and print."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--baseline", default="2de90fc", help="the commit to compare with")
    ap.add_argument("--repeats", type=int, default=3, help="pairs of runs")
    ap.add_argument("overrides", nargs="*", help="the command's overrides (experiment=offline)")
    args = ap.parse_args()
    overrides = args.overrides or ["experiment=offline"]
    head = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    tmp = Path(tempfile.mkdtemp(prefix="pushrec-wall-"))
    trees = {"baseline": checkout(args.baseline, tmp / "baseline")}
    trees["this"] = checkout("HEAD", tmp / "this")
    walls: dict[str, list[float]] = {"baseline": [], "this": []}
    ratios = []
    try:
        for i in range(args.repeats):
            order = ("baseline", "this") if i % 2 == 0 else ("this", "baseline")
            pair = {}
            for who in order:
                pair[who] = timed_run(trees[who], overrides, i)
                walls[who].append(pair[who])
                name = args.baseline if who == "baseline" else head
                print(f"pair {i + 1}: {name:>10} {pair[who]:7.1f} s", flush=True)
            ratios.append(pair["this"] / pair["baseline"])
            print(f"pair {i + 1}: ratio {ratios[-1]:.3f}", flush=True)
    finally:
        for tree in trees.values():
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=False
            )
        shutil.rmtree(tmp, ignore_errors=True)
    ratio = statistics.median(ratios)
    print(f"command     pushrec {' '.join(overrides)}")
    print(f"baseline    {args.baseline}: {', '.join(f'{w:.1f}' for w in walls['baseline'])} s")
    print(f"this        {head}: {', '.join(f'{w:.1f}' for w in walls['this'])} s")
    print(f"ratio       {ratio:.3f}  (median of the pairs' ratios; at most 0.5 is issue 12's aim)")
    out = {
        "command": overrides,
        "baseline": args.baseline,
        "this": head,
        "baseline_walls_s": [round(w, 1) for w in walls["baseline"]],
        "this_walls_s": [round(w, 1) for w in walls["this"]],
        "pair_ratios": [round(r, 3) for r in ratios],
        "ratio": round(ratio, 3),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
