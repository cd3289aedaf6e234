"""``experiment=online``: learning capture points from a stream of random pushes (§IV-C, §V-B).

Three phases: ``pre`` (learning off), ``learn`` (learning on: every trial is followed by the
learner's ``update``, in order, as on a robot), ``post`` (learning off, the same pushes as
``pre``). The frozen phases are sweeps on all workers (:func:`pushrec.parallel.map_configured`),
the learning phase goes in order (:class:`pushrec.parallel.LearningSweep`: each trial with the
learner as the one before left it; the next trials run ahead on the other workers and are kept
while no update changes the learner); every trial goes through the results store, keyed by
the learner's state, so a different memory is never served a cached trial and an interrupted
stream resumes.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from pushrec import plots, sectors
from pushrec.config import OnlineProtocolConfig, to_schema
from pushrec.learners.base import OnlineLearner, build, fingerprint, require, save_learner
from pushrec.learners.rbf import RbfMemory
from pushrec.parallel import LearningSweep, Sweep, map_configured
from pushrec.protocols import streams
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.store import TrialStore, open_store
from pushrec.summary import write_summary
from pushrec.tracking import History


def _learning_phase(
    cfg: DictConfig,
    learner: Any,
    pushes: list[PushSpec],
    store: TrialStore | None,
    snapshots: list[int],
) -> tuple[list[TrialResult], dict[int, Any], LearningSweep, int]:
    """Trials in order, the learner updated after each, and how many gave it a correction.

    Memory copies at the snapshot counts.

    On every worker: :class:`~pushrec.parallel.LearningSweep`.
    """
    from tqdm import tqdm

    sweep = LearningSweep(cfg, store, fingerprint)
    results, shots, falls, updates = [], {}, 0, 0
    bar = tqdm(total=len(pushes), desc="learn", unit="trial", dynamic_ncols=True)
    try:
        for i, (_, r) in enumerate(sweep.results(pushes, learner), start=1):
            updates += learner.update(r) is not None
            results.append(r)
            falls += r.outcome != "stopped"
            if i in snapshots and isinstance(learner, RbfMemory):
                shots[i] = np.array(learner.weights, copy=True)
            bar.update()
            bar.set_postfix(failures=falls, discarded=sweep.discarded)
    finally:
        bar.close()
        sweep.close()
    return results, shots, sweep, updates


def run(cfg: DictConfig, out_dir: Path, *, history: History | None = None) -> dict[str, Any]:
    """Run the three phases; write summary.json, the per-trial table, the memory, Figs. 5–6.

    Args:
        cfg: the composed config.
        out_dir: the run directory.
        history: if given, receives the learning curve over all trials (step = trial index):
            ``online.success`` (1 stopped, 0 not) and ``online.success_running`` (Fig. 5's
            running average).
    """
    t_start = time.time()
    proto = to_schema(cfg.push, OnlineProtocolConfig)
    phases = cfg.online.phases
    pushes = streams(proto, phases)
    name = str(cfg.learner.name)
    learner = require(build(cfg.learner), OnlineLearner, name=name, needed_by="experiment=online")
    store = open_store(cfg)
    out_dir.mkdir(parents=True, exist_ok=True)

    def frozen_phase(phase: str) -> Sweep:
        """A phase with learning off: the learner as it is now, on every worker."""
        key = fingerprint(learner)
        specs = [TrialSpec(push=p, offset=None, learner_key=key) for p in pushes[phase]]
        return map_configured(cfg, specs, store=store, learner=learner, desc=phase)

    try:
        pre = frozen_phase("pre")
        learn_results, shots, learning, updates = _learning_phase(
            cfg, learner, pushes["learn"], store, [int(x) for x in cfg.online.snapshots]
        )
        post = frozen_phase("post")
    finally:
        if store is not None:
            store.close()
    save_learner(learner, out_dir)
    summary = _summary(
        cfg, pushes, pre, learn_results, learning, updates, post, learner, time.time() - t_start
    )
    _outputs(cfg, out_dir, pushes, pre.results, learn_results, post.results, learner, shots)
    every = pre.results + learn_results + post.results
    write_summary(out_dir, summary)
    if history is not None:
        success = np.array([r.outcome == "stopped" for r in every], dtype=float)
        history.add("online.success", success)
        history.add(
            "online.success_running",
            plots.running_average(success, int(cfg.online.running_window)),
        )
    print(
        f"learner={summary['learner']} success: pre {summary['pre.success_rate']:.3f}, "
        f"post {summary['post.success_rate']:.3f}; learning failures {summary['learning.falls']}"
        f"/{summary['learning.trials']}, updates {summary['learning.updates']}"
    )
    if "max_steps" in summary:
        print(
            f"up to {summary['max_steps']} steps: no fall pre {summary['pre.no_fall_rate']:.3f}, "
            f"learning {summary['learning.no_fall_rate']:.3f}, "
            f"post {summary['post.no_fall_rate']:.3f}; steps per trial, post "
            f"{summary['post.steps_mean']:.2f}"
        )
    return summary


def _no_fall_rate(results: list[TrialResult]) -> float:
    """Fraction of trials that did not end in a fall (nor a numerical error)."""
    ok = [r.outcome not in ("fell", "error") for r in results]
    return float(np.mean(ok)) if results else float("nan")


def _rate(results: list[TrialResult]) -> float:
    return float(np.mean([r.outcome == "stopped" for r in results])) if results else float("nan")


def _sector_report(
    cfg: DictConfig,
    pushes: dict[str, list[PushSpec]],
    pre: list[TrialResult],
    post: list[TrialResult],
) -> dict[str, Any]:
    """``online.sector.<sector>.<pre|post>.*``: the frozen phases per ``evaluate.sectors``.

    Per sector: the pushes ``n``, how many ``stopped`` before and after learning, E² (mean and
    median), ``support_lost`` (the support foot off the floor in a swing for
    ``evaluate.support_lost_after`` or longer), and for ``post`` how many it ``gained`` (stopped
    only after) and ``lost``, over the pushes both phases have (``post`` repeats the first
    ``online.phases.post`` of ``pre``'s pushes; the phases may differ in length, or be empty).
    """
    lost_after = float(cfg.evaluate.support_lost_after)
    before = sectors.Outcomes.from_results(pre, support_lost_after=lost_after)
    after = sectors.Outcomes.from_results(post, support_lost_after=lost_after)
    both = min(len(pre), len(post))
    gained, lost = np.zeros(len(post), dtype=bool), np.zeros(len(post), dtype=bool)
    gained[:both] = after.stopped[:both] & ~before.stopped[:both]
    lost[:both] = before.stopped[:both] & ~after.stopped[:both]
    after.flags.update(gained=gained, lost=lost)
    arcs = sectors.sectors_from_config(cfg.evaluate.sectors)
    out = sectors.report("online", pushes["pre"], {"pre": before}, arcs, [])
    out.update(sectors.report("online", pushes["post"], {"post": after}, arcs, []))
    return out


def _summary(
    cfg: DictConfig,
    pushes: dict[str, list[PushSpec]],
    pre: Sweep,
    learn: list[TrialResult],
    learning: LearningSweep,
    updates: int,
    post: Sweep,
    learner: Any,
    wall: float,
) -> dict[str, Any]:
    out: dict[str, Any] = {
        "experiment": "online",
        "learner": str(cfg.learner.name),
        "pre.trials": len(pre.results),
        "pre.success_rate": _rate(pre.results),
        "pre.simulated": pre.simulated,
        "pre.errors": sum(r.outcome == "error" for r in pre.results),
        "pre.reused": pre.reused,
        "pre.retried": pre.retried,
        "learning.trials": len(learn),
        "learning.falls": sum(r.outcome != "stopped" for r in learn),
        "learning.success_rate": _rate(learn),
        "learning.simulated": learning.simulated,
        "learning.errors": sum(r.outcome == "error" for r in learn),
        "learning.reused": learning.reused,
        "learning.retried": learning.retried,
        "learning.discarded": learning.discarded,
        "learning.updates": updates,  # trials that gave the learner a correction (Eq. 4)
        "post.trials": len(post.results),
        "post.success_rate": _rate(post.results),
        "post.simulated": post.simulated,
        "post.errors": sum(r.outcome == "error" for r in post.results),
        "post.reused": post.reused,
        "post.retried": post.retried,
        "wall_time_s": wall,
    }
    if int(cfg.trial.max_steps) > 1:
        # Up to N capture steps per trial: how often the robot did not fall, and how many
        # steps it took on average.
        out["max_steps"] = int(cfg.trial.max_steps)
        for name, res in (("pre", pre.results), ("learning", learn), ("post", post.results)):
            out[f"{name}.no_fall_rate"] = _no_fall_rate(res)
            out[f"{name}.steps_mean"] = float(np.mean([r.steps for r in res])) if res else np.nan
    out.update(_sector_report(cfg, pushes, pre.results, post.results))
    if isinstance(learner, RbfMemory):
        every = pre.results + learn + post.results
        idx = [learner.network(r.decision.com_distance) for r in every if r.decision is not None]
        out["queries_per_network"] = np.bincount(idx, minlength=learner.networks).tolist()
    return out


def _outputs(
    cfg: DictConfig,
    out_dir: Path,
    pushes: dict[str, list[PushSpec]],
    pre: list[TrialResult],
    learn: list[TrialResult],
    post: list[TrialResult],
    learner: Any,
    shots: dict[int, Any],
) -> None:
    rows = []
    for phase, results in (("pre", pre), ("learn", learn), ("post", post)):
        for p, r in zip(pushes[phase], results, strict=True):
            rows.append(
                {
                    "phase": phase,
                    "force": p.force,
                    "angle_deg": p.angle_deg,
                    "outcome": r.outcome,
                    "stopping_error": r.stopping_error,
                    "offset_x": r.offset[0],
                    "offset_y": r.offset[1],
                    "com_distance": r.decision.com_distance if r.decision else np.nan,
                    "support_air_time": r.support_air_time,
                }
            )
    pd.DataFrame(rows).to_csv(out_dir / "trials.csv", index=False)
    both = min(len(pre), len(post))  # post repeats pre's first pushes
    plots.online_outcomes_figure(
        pushes["pre"][:both],
        pre[:both],
        post[:both],
        title=f"on-line learning, {cfg.learner.name}: the frozen phases' pushes",
        path=out_dir / "fig_online_outcomes.png",
    )
    success = np.array([r.outcome == "stopped" for r in pre + learn + post], dtype=float)
    n_pre, n_learn = len(pre), len(learn)
    plots.learning_curve_figure(
        success,
        boundaries=(n_pre, n_pre + n_learn),
        window=int(cfg.online.average_window),
        running=int(cfg.online.running_window),
        title=f"on-line learning, {cfg.learner.name}",
        path=out_dir / "fig5_learning_curve.png",
    )
    if shots and isinstance(learner, RbfMemory):
        plots.memory_figure(
            learner,
            shots,
            foot_size=(float(cfg.robot.foot_length), float(cfg.robot.foot_width)),
            path=out_dir / "fig6_memory.png",
        )
