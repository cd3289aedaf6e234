"""``experiment=offline``: the paper's off-line learning (§IV-B) and its test (§V-A).

1. Training sweep: every training push stepped to every offset of the grid around the LIPM
   point (trials from the shared results store are re-used).
2. Per push, the capture region (offsets that stopped) and its centroid (``push.target``) →
   the target offset; the learner fits the decision state (of the push's zero-offset trial)
   → that offset. The learner sees decision states only, never the push.
3. Test: every test push with pure LIPM and with the learned calculator; the pushes that are
   not training pushes are also reported on their own (``test.heldout``); the paired outcomes
   give an exact McNemar test. ``evaluate.oracle=true`` also sweeps a grid per test push;
   ``evaluate.oracle_wide.sector`` then widens the grid of that sector's pushes it finds no
   capture point for (:mod:`pushrec.oracle_wide`, ``fig_oracle_wide_<sector>.png``).
4. ``push.test.random.enabled=true``: the same test on a random set of pushes over the test
   grid's ranges (``test_random.*``), so that results cannot be tuned to the grid's points.
5. Each set is also reported per direction sector and force band (:mod:`pushrec.sectors`,
   ``test.sector.*``, ``test.band.*``) and printed as a table at the end of the run.
6. ``margin=gp``: a capturability margin (:mod:`pushrec.learners.margin`) fitted on the
   training sweep predicts per test push whether one step stops it (``test.margin.*``,
   ``margin_p`` in ``test.csv``, ``fig_margin_calibration.png``).
7. ``trial.max_steps=N`` (N > 1): the test trials may take up to N capture steps; the
   training sweep and the oracle stay one-step (what is learned is the one-step capture point),
   and the summary counts the pushes stopped within 1, …, N steps (``test.*.stopped_within.k``;
   per push in ``fig_steps.png``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from pushrec import evaluation as ev
from pushrec import oracle_wide, plots, push_strength
from pushrec import sectors as sec
from pushrec.config import OfflineProtocolConfig, to_schema
from pushrec.learners import margin as margin_mod
from pushrec.learners.base import (
    NoOffset,
    OfflineLearner,
    build,
    fingerprint,
    require,
    save_learner,
)
from pushrec.learners.cubic import CubicOffset
from pushrec.oracle import Oracle, oracle_summary, sweep_oracle
from pushrec.parallel import Sweep, map_configured
from pushrec.protocols import offline_pushes, offset_grid
from pushrec.records import OffsetSample, PushSpec, TrialResult, TrialSpec
from pushrec.store import TrialStore, open_store
from pushrec.summary import write_summary


def test_config(cfg: DictConfig) -> DictConfig:
    """The config the test trials run under.

    ``test_backend=pybullet`` (a config group, composed and validated by Hydra like
    ``backend``, so ``test_backend.erp=0.1`` works) swaps the simulator for the test, so that
    offsets learned on one backend are tested on the other. Unset, the test runs on ``backend``.
    """
    if cfg.get("test_backend") is None:
        return cfg
    plain = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(plain, dict)
    plain["backend"] = plain.pop("test_backend")
    return OmegaConf.create(plain)


def one_step_config(cfg: DictConfig) -> DictConfig:
    """The config with ``trial.max_steps=1``: the training sweep's and the oracle's.

    The off-line learner learns one-step capture points (the paper's), and the oracle counts
    them, whatever step budget the test trials get (the store keys one-step trials without
    what only follow-up steps read, so the sweep is shared with one-step runs).
    """
    if int(cfg.trial.max_steps) == 1:
        return cfg
    one = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
    one.trial.max_steps = 1
    return one


def _key(p: PushSpec) -> tuple[float, float]:
    return (round(p.force, 6), round(p.angle_deg % 360.0, 6))


def _heldout(pushes: list[PushSpec], train_pushes: list[PushSpec]) -> np.ndarray:
    """Per push, whether it is not a training push (same force and direction)."""
    train_keys = {_key(p) for p in train_pushes}
    return np.array([_key(p) not in train_keys for p in pushes], dtype=bool)


def _sweep(
    cfg: DictConfig, specs: list[TrialSpec], store: TrialStore | None, desc: str, **kw: Any
) -> Sweep:
    return map_configured(cfg, specs, store=store, desc=desc, **kw)


def train(
    cfg: DictConfig, proto: OfflineProtocolConfig, store: TrialStore | None
) -> dict[str, Any]:
    """The training sweep and the learning samples (one per push with a capture point)."""
    pushes = offline_pushes(proto, "train")
    offsets = offset_grid(proto.offsets.n, proto.offsets.span)
    nominal = _sweep(
        cfg, [TrialSpec(push=p, offset=(0.0, 0.0)) for p in pushes], store, "train: LIPM"
    )
    specs = [TrialSpec(push=p, offset=(float(dx), float(dy))) for p in pushes for dx, dy in offsets]
    grid = _sweep(cfg, specs, store, "train: offset grid")
    n = len(offsets)
    samples: list[OffsetSample] = []
    per_push = []
    for i, p in enumerate(pushes):
        block = grid.results[i * n : (i + 1) * n]
        target = ev.capture_target(
            offsets, block, proto.target.rule, proto.target.tolerance, proto.target.fallback
        )
        decision = nominal.results[i].decision
        per_push.append((p, block, target, nominal.results[i]))
        if target is not None and decision is not None:
            samples.append(OffsetSample(decision=decision, offset=target))
    return {
        "pushes": pushes,
        "offsets": offsets,
        "per_push": per_push,
        "samples": samples,
        "simulated": grid.simulated,
        "reused": grid.reused,
        "retried": grid.retried,
        "trials": len(specs),
    }


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Train, fit, test; write summary.json, the tables, the learner and Figs. 2–4."""
    proto = to_schema(cfg.push, OfflineProtocolConfig)
    sectors = sec.sectors_from_config(cfg.evaluate.sectors)  # checked before any trial
    bands = sec.force_bands_from_config(cfg.evaluate.force_bands)
    lost_after = float(cfg.evaluate.support_lost_after)
    wide_sector = oracle_wide.check(cfg, sectors)
    store = open_store(cfg)
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        learner = build(cfg.learner)
        if learner is None:
            raise ValueError("experiment=offline needs a learner (learner=none is pure LIPM)")
        to_fit = None  # a loaded learner, or pure LIPM, is tested as it is
        if not cfg.learner.get("load") and not isinstance(learner, NoOffset):
            need = "experiment=offline without learner.load=PATH"
            to_fit = require(learner, OfflineLearner, name=str(cfg.learner.name), needed_by=need)
        tr = train(one_step_config(cfg), proto, store)
        if to_fit is not None:
            to_fit.fit(tr["samples"])
        save_learner(learner, out_dir)
        margin = margin_mod.build(cfg.margin)
        if margin is not None:
            margin.fit(
                *margin_mod.training_set(
                    tr["per_push"],
                    tr["offsets"],
                    learner,
                    margin.label_radius,
                    margin.label_fraction,
                )
            )
        tcfg = test_config(cfg)
        sets = ["test", "test_random"] if proto.test.random.enabled else ["test"]
        tests = {name: _test_set(tcfg, proto, name, learner, store) for name in sets}
        t = tests["test"]
        summary = _summary(cfg, tr, t["pushes"], t["lipm_sweep"], t["learned_sweep"])
        summary["test.backend"] = str(tcfg.backend._target_).rsplit(".", 1)[-1]
        summary["test.backend_config"] = OmegaConf.to_container(tcfg.backend, resolve=True)
        for name, ts in tests.items():
            if name != "test":
                summary.update(_set_summary(name, ts["lipm_sweep"], ts["learned_sweep"]))
            if cfg.evaluate.oracle:
                ts["oracle"] = _oracle(one_step_config(tcfg), proto, ts, store, name)
                summary.update(oracle_summary(name, ts["oracle"], ts["learned"]))
                if wide_sector is not None:
                    summary.update(
                        oracle_wide.report(
                            one_step_config(tcfg),
                            name,
                            ts["pushes"],
                            ts["oracle"],
                            sectors,
                            wide_sector,
                            store,
                            out_dir,
                        )
                    )
            summary.update(_sector_report(name, ts, sectors, bands, lost_after))
            summary.update(_steps_summary(name, ts, int(tcfg.trial.max_steps)))
            if margin is not None:
                summary.update(_margin_report(name, ts, margin, tr, out_dir))
        for name, ts in tests.items():
            _write_test_table(
                out_dir / f"{name}.csv", ts, sectors, total_mass=float(cfg.robot.total_mass)
            )
        _write_tables(out_dir, tr, total_mass=float(cfg.robot.total_mass))
        _figures(cfg, out_dir, tr, learner, t["pushes"], t["lipm"], t["learned"])
        summary.update(
            push_strength.report(cfg, out_dir, tr["pushes"], t["pushes"], t["lipm"], t["learned"])
        )
    finally:
        if store is not None:
            store.close()
    write_summary(out_dir, summary)
    n, p = summary["test.trials"], summary["test.mcnemar_p"]
    lipm = f"{summary['test.lipm.stopped']}/{n} (E² {summary['test.lipm.mse_stopping_error']:.4f})"
    mse = summary["test.learned.mse_stopping_error"]
    lrn = f"{summary['test.learned.stopped']}/{n} (E² {mse:.4f})"
    print(f"learner={summary['learner']} stopped: LIPM {lipm}, learned {lrn}, McNemar p={p:.3g}")
    print(
        f"Δv {summary['test.delta_v_min']:.2f}–{summary['test.delta_v_max']:.2f} m/s; "
        f"{summary['test.beyond_one_step_bound']}/{n} test pushes beyond the LIPM one-step "
        f"bound (T = {summary['bound.swing_time']:.3f} s); stopped beyond it: LIPM "
        f"{summary['test.lipm.stopped_beyond_one_step_bound']}, learned "
        f"{summary['test.learned.stopped_beyond_one_step_bound']}"
    )
    whos = ["lipm", "learned", *(["oracle"] if cfg.evaluate.oracle else [])]
    groups = [("sector", s.name) for s in sectors] + [("band", b.name) for b in bands]
    for name in tests:
        print(sec.table(summary, name, whos, groups))
        if (steps := int(tcfg.trial.max_steps)) > 1:
            within = {
                who: "/".join(
                    str(summary[f"{name}.{who}.stopped_within.{k}"]) for k in range(1, steps + 1)
                )
                for who in ("lipm", "learned")
            }
            print(
                f"{name}: stopped within 1/…/{steps} steps: LIPM {within['lipm']}, "
                f"learned {within['learned']} (of {summary[f'{name}.trials']})"
            )
        lrn, lipm = summary[f"{name}.step_error_mean"], summary[f"{name}.lipm.step_error_mean"]
        print(f"{name}: step error (desired to actual), mean: learned {lrn:.3f}, LIPM {lipm:.3f} m")
    return summary


def _test_set(
    cfg: DictConfig,
    proto: OfflineProtocolConfig,
    name: str,
    learner: Any,
    store: TrialStore | None,
) -> dict[str, Any]:
    """One test set, with pure LIPM and with the learned calculator.

    ``name`` is ``test`` (the grid) or ``test_random`` (the random set).
    """
    pushes = offline_pushes(proto, name)
    key = fingerprint(learner)
    lipm_sweep = _sweep(
        cfg, [TrialSpec(push=p, offset=(0.0, 0.0)) for p in pushes], store, f"{name}: LIPM"
    )
    learned_sweep = _sweep(
        cfg,
        [TrialSpec(push=p, offset=None, learner_key=key) for p in pushes],
        store,
        f"{name}: learned",
        learner=learner,
    )
    return {
        "pushes": pushes,
        "lipm_sweep": lipm_sweep,
        "learned_sweep": learned_sweep,
        "lipm": lipm_sweep.results,
        "learned": learned_sweep.results,
        "oracle": None,
    }


def _summary(
    cfg: DictConfig,
    tr: dict[str, Any],
    test_pushes: list[PushSpec],
    lipm_sweep: Sweep,
    learned_sweep: Sweep,
) -> dict[str, Any]:
    lipm, learned = lipm_sweep.results, learned_sweep.results
    held = np.flatnonzero(_heldout(test_pushes, tr["pushes"])).tolist()
    return {
        "experiment": "offline",
        "learner": str(cfg.learner.name),
        "train.pushes": len(tr["pushes"]),
        "train.trials": tr["trials"],
        "train.pushes_with_capture_point": len(tr["samples"]),
        "train.simulated": tr["simulated"],
        "train.errors": sum(r.outcome == "error" for _, b, _, _ in tr["per_push"] for r in b),
        "train.reused": tr["reused"],
        "train.retried": tr["retried"],
        **_set_summary("test", lipm_sweep, learned_sweep),
        "test.heldout.pushes": len(held),
        "test.heldout.lipm.stopped": ev.stopped([lipm[i] for i in held]),
        "test.heldout.learned.stopped": ev.stopped([learned[i] for i in held]),
    }


def _set_summary(prefix: str, lipm_sweep: Sweep, learned_sweep: Sweep) -> dict[str, Any]:
    """The headline numbers of one test set under ``prefix`` (``test``, ``test_random``)."""
    lipm, learned = lipm_sweep.results, learned_sweep.results
    p, only_learned, only_lipm = ev.mcnemar_exact(
        [r.outcome == "stopped" for r in learned], [r.outcome == "stopped" for r in lipm]
    )
    out: dict[str, Any] = {
        f"{prefix}.trials": len(lipm),
        f"{prefix}.simulated": lipm_sweep.simulated + learned_sweep.simulated,
        f"{prefix}.reused": lipm_sweep.reused + learned_sweep.reused,
        f"{prefix}.retried": lipm_sweep.retried + learned_sweep.retried,
    }
    for who, res in (("lipm", lipm), ("learned", learned)):
        out[f"{prefix}.{who}.stopped"] = ev.stopped(res)
        out[f"{prefix}.{who}.mse_stopping_error"] = ev.mse_stopping_error(res)
        out[f"{prefix}.{who}.median_sq_stopping_error"] = ev.median_sq_stopping_error(res)
        out[f"{prefix}.{who}.no_stance"] = ev.no_stance(res)
        out[f"{prefix}.{who}.errors"] = sum(r.outcome == "error" for r in res)
    out.update(
        {
            f"{prefix}.mcnemar_p": p,
            f"{prefix}.mcnemar_only_learned": only_learned,
            f"{prefix}.mcnemar_only_lipm": only_lipm,
            # Final desired step (the calculator's last answer) to touchdown, m.
            f"{prefix}.step_error_mean": ev.step_error_mean(learned),
            f"{prefix}.step_error_max": ev.step_error_max(learned),
            f"{prefix}.lipm.step_error_mean": ev.step_error_mean(lipm),
            f"{prefix}.lipm.step_error_max": ev.step_error_max(lipm),
        }
    )
    return out


def _margin_report(
    prefix: str,
    ts: dict[str, Any],
    margin: margin_mod.CapturabilityMargin,
    tr: dict[str, Any],
    out_dir: Path,
) -> dict[str, Any]:
    """The margin on one test set: P(one step stops) per push, AUC, Brier, calibration.

    Scored against the learned trials (stopped after one step), on all pushes and on those
    that are not training pushes (``heldout``); the figure shows both.
    """
    learned = ts["learned"]
    p = margin.probability([r.decision for r in learned])
    ts["margin_p"] = p
    y = margin_mod.one_step_stops(learned)
    held = _heldout(ts["pushes"], tr["pushes"])
    bins = margin.calibration_bins
    sets = {
        "all": margin_mod.scores(y, p, bins),
        "heldout": margin_mod.scores(y[held], p[held], bins),
    }
    out: dict[str, Any] = {f"{prefix}.margin.name": margin.name}
    for which, sc in sets.items():
        key = f"{prefix}.margin" if which == "all" else f"{prefix}.margin.heldout"
        for k in ("n", "positives", "auc", "brier"):
            out[f"{key}.{k}"] = sc[k]
    plots.margin_calibration_figure(
        {k: (v.get("calibration"), v["auc"], v["n"]) for k, v in sets.items()},
        p=p,
        stopped=y,
        title=f"capturability margin ({margin.name}) on {prefix}: P(one step stops) vs outcome",
        path=out_dir / f"fig_margin_calibration{'' if prefix == 'test' else '_' + prefix}.png",
    )
    return out


def _steps_summary(prefix: str, ts: dict[str, Any], max_steps: int) -> dict[str, Any]:
    """With ``max_steps`` > 1: per learner, the pushes stopped within k = 1..N steps."""
    if max_steps == 1:
        return {}
    out: dict[str, Any] = {f"{prefix}.max_steps": max_steps}
    for who in ("lipm", "learned"):
        res = ts[who]
        for k in range(1, max_steps + 1):
            out[f"{prefix}.{who}.stopped_within.{k}"] = sum(
                r.outcome == "stopped" and r.steps <= k for r in res
            )
        out[f"{prefix}.{who}.fell"] = sum(r.outcome == "fell" for r in res)
    return out


def _oracle(
    cfg: DictConfig,
    proto: OfflineProtocolConfig,
    ts: dict[str, Any],
    store: TrialStore | None,
    name: str,
) -> Oracle:
    """The oracle of a test set on ``evaluate.oracle_grid`` (null fields: the training grid's)."""
    g = cfg.evaluate.oracle_grid
    n = int(g.n) if g.n is not None else proto.offsets.n
    span = float(g.span) if g.span is not None else proto.offsets.span
    return sweep_oracle(
        cfg, ts["pushes"], ts["lipm"], store, n=n, span=span, desc=f"{name}: oracle grid"
    )


def _sector_report(
    prefix: str,
    ts: dict[str, Any],
    sectors: list[sec.Sector],
    bands: list[sec.ForceBand],
    support_lost_after: float,
) -> dict[str, Any]:
    outcomes = {
        who: sec.Outcomes.from_results(ts[who], support_lost_after=support_lost_after)
        for who in ("lipm", "learned")
    }
    if ts["oracle"] is not None:
        outcomes["oracle"] = ts["oracle"].outcomes()
    return sec.report(prefix, ts["pushes"], outcomes, sectors, bands)


def _row(prefix: str, r: TrialResult) -> dict[str, Any]:
    return {
        f"{prefix}outcome": r.outcome,
        f"{prefix}steps": r.steps,
        f"{prefix}stopping_error": r.stopping_error,
        f"{prefix}lipm_x": r.lipm_capture_point[0],
        f"{prefix}lipm_y": r.lipm_capture_point[1],
        f"{prefix}desired_x": r.desired_step[0],
        f"{prefix}desired_y": r.desired_step[1],
        f"{prefix}actual_x": r.actual_step[0],
        f"{prefix}actual_y": r.actual_step[1],
        f"{prefix}support_air_time": r.support_air_time,
    }


def _write_tables(out_dir: Path, tr: dict[str, Any], *, total_mass: float) -> None:
    rows = []
    for p, block, _, _ in tr["per_push"]:
        for (dx, dy), r in zip(tr["offsets"], block, strict=True):
            rows.append(
                {
                    "force": p.force,
                    "angle_deg": p.angle_deg,
                    **push_strength.strength_columns(p, total_mass),
                    "dx": dx,
                    "dy": dy,
                    **_row("", r),
                }
            )
    pd.DataFrame(rows).to_csv(out_dir / "train.csv", index=False)


def _write_test_table(
    path: Path, ts: dict[str, Any], sectors: list[sec.Sector], *, total_mass: float
) -> None:
    """``test.csv`` (or ``test_random.csv``): one row per push, LIPM and learned side by side.

    With the oracle also ``oracle_stopped`` (any offset of its grid stopped the push), its
    capture points at the desired and at the actual steps and its best E² (J²/kg²).
    """
    oracle = ts["oracle"]
    rows = []
    for i, (p, a, b) in enumerate(zip(ts["pushes"], ts["lipm"], ts["learned"], strict=True)):
        row = {
            "force": p.force,
            "angle_deg": p.angle_deg,
            "sector": sec.sector_of(p.angle_deg, sectors),
            **push_strength.strength_columns(p, total_mass),
            **_row("lipm_", a),
            **_row("learned_", b),
        }
        if ts.get("margin_p") is not None:
            row["margin_p"] = float(ts["margin_p"][i])  # P(one step stops), the margin's
        if oracle is not None:
            row["oracle_stopped"] = bool(oracle.stopped[i])
            row["oracle_capture_points"] = int(oracle.capture_points[i])
            row["oracle_capture_points_actual"] = int(oracle.capture_points_actual[i])
            row["oracle_best_sq_stopping_error"] = float(oracle.best_sq_error[i])
        rows.append(row)
    pd.DataFrame(rows).to_csv(path, index=False)


def _figures(
    cfg: DictConfig,
    out_dir: Path,
    tr: dict[str, Any],
    learner: Any,
    test_pushes: list[PushSpec],
    lipm: list[TrialResult],
    learned: list[TrialResult],
) -> None:
    # Fig. 2: the training push closest to the configured one.
    want = np.array(cfg.evaluate.figure_push, dtype=float)
    best = min(
        tr["per_push"],
        key=lambda x: (
            abs(x[0].force - want[0]) + abs(((x[0].angle_deg - want[1] + 180) % 360) - 180)
        ),
    )
    p, block, _, nominal = best
    plots.capture_grid_figure(
        block,
        lipm_point=nominal.lipm_capture_point,
        decision_com=nominal.decision.com if nominal.decision is not None else np.zeros(3),
        stance_foot=np.zeros(2),
        foot_size=(float(cfg.robot.foot_length), float(cfg.robot.foot_width)),
        title=f"training push {p.force:g} N at {p.angle_deg:g}°: {ev.stopped(block)} capture pts",
        path=out_dir / "fig2_capture_grid.png",
    )
    # Fig. 3: measured offsets and the fit.
    samples: list[OffsetSample] = tr["samples"]
    theta = np.array([s.decision.com_velocity_angle for s in samples])
    offs = np.array([s.offset for s in samples]).reshape(-1, 2)
    pred = np.array([learner.offset(s.decision) for s in samples]).reshape(-1, 2)
    curves = None
    if isinstance(learner, CubicOffset) and len(samples):
        grid = np.linspace(-180, 180, 361)
        mag, ang = learner.curves(grid)
        curves = (grid, mag, ang)
    plots.offset_fit_figure(
        theta,
        offs,
        predicted=pred,
        curves=curves,
        outliers=learner.outliers if isinstance(learner, CubicOffset) else None,
        title=f"capture-region centroids, {len(samples)} training pushes; {type(learner).__name__}",
        path=out_dir / "fig3_offset_fit.png",
    )
    # Fig. 4: stopping error per test push.
    forces = np.unique([q.force for q in test_pushes])
    angles = np.unique([q.angle_deg for q in test_pushes])
    shape = (len(forces), len(angles))

    def grid_of(results: list[TrialResult], f: Any) -> np.ndarray:
        out = np.full(shape, np.nan)
        for q, r in zip(test_pushes, results, strict=True):
            out[np.searchsorted(forces, q.force), np.searchsorted(angles, q.angle_deg)] = f(r)
        return out

    err = {
        "LIPM": grid_of(lipm, lambda r: r.stopping_error),
        "learned": grid_of(learned, lambda r: r.stopping_error),
    }
    stops = {
        "LIPM": grid_of(lipm, lambda r: r.outcome == "stopped") == 1,
        "learned": grid_of(learned, lambda r: r.outcome == "stopped") == 1,
    }
    plots.stopping_error_figure(
        forces,
        angles,
        err,
        stops,
        title="stopping error per test push",
        path=out_dir / "fig4_stopping_error.png",
    )

    # Where the foot did not land where the calculator asked (issue 11: capture points count at
    # the actual steps).
    def step_error(r: TrialResult) -> float:
        return float(ev.step_errors([r])[0])

    plots.step_error_figure(
        forces,
        angles,
        {"LIPM": grid_of(lipm, step_error), "learned": grid_of(learned, step_error)},
        stops,
        tolerance=float(cfg.push.target.tolerance),
        title="desired-to-actual step error per test push",
        path=out_dir / "fig_step_error.png",
    )
    # Recovery in up to N steps (issue 16): how each push ended and in how many steps.
    if (max_steps := int(cfg.trial.max_steps)) > 1:

        def outcome_of(results: list[TrialResult]) -> np.ndarray:
            out = np.full(shape, "", dtype=object)
            for q, r in zip(test_pushes, results, strict=True):
                out[np.searchsorted(forces, q.force), np.searchsorted(angles, q.angle_deg)] = (
                    r.outcome
                )
            return out

        plots.steps_figure(
            forces,
            angles,
            {"LIPM": outcome_of(lipm), "learned": outcome_of(learned)},
            {
                "LIPM": np.nan_to_num(grid_of(lipm, lambda r: r.steps)).astype(int),
                "learned": np.nan_to_num(grid_of(learned, lambda r: r.steps)).astype(int),
            },
            max_steps=max_steps,
            title=f"test pushes with up to {max_steps} capture steps",
            path=out_dir / "fig_steps.png",
        )
