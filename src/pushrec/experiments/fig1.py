"""``experiment=fig1``: the paper's Fig. 1 in one command.

The same push twice from the same settled state: with pure LIPM (a zero offset) and with the
learned offset of a saved learner, drawn as two film strips one above the other (``fig1.png``),
each headed by its outcome and stopping error, with the LIPM capture point (blue) and, below,
the learned step target (green) on the floor from the decision event on.

The learner is ``learner.load`` or, when that is null, the newest saved learner
(``learner.*``, whatever its format) of an off-line run under ``fig1.runs``. Its type comes
from that run's own config (``.hydra/config.yaml``), so a GP or kNN run loads as itself; it is
built with :func:`pushrec.learners.base.build`.

Each trial is run twice, without and with the camera: the pictures show the trial whose
numbers are reported, and the run fails if rendering changed any of them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pushrec.config import ConfigError, FilmstripConfig, to_schema
from pushrec.filmstrip import (
    LIPM_RGBA,
    TARGET_RGBA,
    FilmstripRecorder,
    FloorPoint,
    save_strips,
    scene_of,
)
from pushrec.learners.base import Learner, build
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.summary import outcome_line, push_line, push_summary, write_summary
from pushrec.trial import Simulation

OFFLINE_TARGET = "pushrec.experiments.offline.run"
SUFFIX_ORDER = (".json", ".skops", ".npz", ".pkl")  # which file loads, when a run has several


def _is_offline_run(run: Path) -> bool:
    saved = run / ".hydra" / "config.yaml"
    if not saved.is_file():
        return False
    target = OmegaConf.select(OmegaConf.load(saved), "experiment._target_")
    return target == OFFLINE_TARGET


def _learner_file(run: Path) -> Path | None:
    files = [p for p in run.glob("learner.*") if p.is_file()]
    if not files:
        return None
    rank = {s: i for i, s in enumerate(SUFFIX_ORDER)}
    return min(files, key=lambda p: (rank.get(p.suffix, len(rank)), p.name))


def latest_offline_learner(runs: Path) -> Path:
    """The saved learner of the newest off-line run under ``runs`` (by the file's time).

    Raises:
        FileNotFoundError: no off-line run with a saved learner is there.
    """
    found = []
    if runs.is_dir():
        for config in runs.rglob(".hydra/config.yaml"):
            run = config.parent.parent
            learner = _learner_file(run)
            if learner is not None and _is_offline_run(run):
                found.append((learner.stat().st_mtime, str(learner), learner))
    if not found:
        raise FileNotFoundError(
            f"experiment=fig1 found no off-line run with a saved learner (learner.*) under "
            f"fig1.runs={runs}; run `pushrec experiment=offline` first, or give "
            f"learner.load=<run directory>/<learner file>"
        )
    return max(found)[2]


def learner_config(cfg: DictConfig, path: Path) -> dict[str, Any]:
    """The learner block that loads ``path``: its run's own, else the composed ``learner``."""
    saved = path.parent / ".hydra" / "config.yaml"
    node = OmegaConf.select(OmegaConf.load(saved), "learner") if saved.is_file() else None
    if node is None:
        node = cfg.learner
    plain = OmegaConf.to_container(node, resolve=True)
    assert isinstance(plain, dict)
    plain["load"] = str(path)
    return plain


def _film(
    sim: Simulation,
    cfg: DictConfig,
    spec: TrialSpec,
    plain: TrialResult,
    learner: Learner | None,
) -> tuple[FilmstripRecorder, TrialResult]:
    """Run ``spec`` again with the camera, the final LIPM point (and target) on the floor."""
    since = plain.decision_time if plain.decision_time == plain.decision_time else 0.0
    points = [FloorPoint(plain.lipm_capture_point, LIPM_RGBA, since)]
    if learner is not None:
        points.append(FloorPoint(plain.desired_step, TARGET_RGBA, since))
    scene = scene_of(sim, cfg, spec.push, live_target=False, floor_points=tuple(points))
    film = FilmstripRecorder(
        sim.backend,
        to_schema(cfg.filmstrip, FilmstripConfig),
        scene,
        control_period=sim.control_period,
    )
    seen = sim.run(spec, learner=learner, observer=film)
    if seen.summary() != plain.summary():
        raise RuntimeError(
            "rendering changed the trial: "
            f"{plain.summary()} without the camera, {seen.summary()} with it"
        )
    note = film.shortfall(seen.end_time, seen.outcome)
    if note is not None:
        print(note)
    return film, seen


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Fig. 1: the same push with pure LIPM and with the learned offset; ``fig1.png``."""
    given = cfg.learner.get("load")
    if given:
        path = Path(str(given))
        print(f"fig1: learner {path} (learner.load)")
    else:
        path = latest_offline_learner(Path(str(cfg.fig1.runs)))
        print(f"fig1: learner {path} (the latest off-line run's, under fig1.runs={cfg.fig1.runs})")
    if not path.is_file():
        raise ConfigError(f"learner.load={path}: no such file")
    learner = learner_config(cfg, path)
    model = build(OmegaConf.create(learner))
    sim = Simulation(cfg)
    try:
        push = PushSpec.from_config(cfg.push)
        specs = {
            "lipm": TrialSpec(push=push, offset=(0.0, 0.0)),
            "learned": TrialSpec(push=push, offset=None),
        }
        chooser = {"lipm": None, "learned": model}
        plain = {k: sim.run(s, learner=chooser[k]) for k, s in specs.items()}
        films = {k: _film(sim, cfg, s, plain[k], chooser[k]) for k, s in specs.items()}
    finally:
        sim.close()
    name = str(learner.get("name", "learned"))
    strength = push_summary(push, float(cfg.robot.total_mass))
    headings = {
        "lipm": f"pure LIPM: {outcome_line(plain['lipm'])}",
        "learned": f"learned offset ({name}): {outcome_line(plain['learned'])}",
    }
    save_strips(
        [(films[k][0], headings[k]) for k in specs],
        out_dir / "fig1.png",
        title=f"{push_line(strength)}; on the floor: LIPM capture point (blue), "
        "learned step target (green)",
    )
    summary: dict[str, Any] = {
        "experiment": "fig1",
        "push": strength,
        "learner": name,
        "learner_file": str(path),
        **{f"{k}.{key}": v for k, r in plain.items() for key, v in r.summary().items()},
        "frames": len(films["lipm"][0].frames),
    }
    write_summary(out_dir, summary)
    for k in specs:
        print(f"{k}: {outcome_line(plain[k])}")
    return summary
