"""``experiment=trial``: one push, one capture step, its outcome and (optionally) its pictures.

``render=true`` writes the film strip ``filmstrip.png``, ``render=video`` the video
``trial.mp4``; neither touches the physics.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from pushrec.config import FilmstripConfig, VideoConfig, to_schema
from pushrec.filmstrip import FilmstripRecorder, Scene
from pushrec.summary import write_summary
from pushrec.trial import PushSpec, Simulation, TrialResult, TrialSpec
from pushrec.video import VideoRecorder

RENDER_MODES = ("none", "filmstrip", "video")


def render_mode(value: Any) -> str:
    """``render``: false → ``none``, true → ``filmstrip``, ``video`` → ``video``."""
    if isinstance(value, bool):
        return "filmstrip" if value else "none"
    if isinstance(value, str) and value.lower() in ("false", "true", "video"):
        return {"false": "none", "true": "filmstrip", "video": "video"}[value.lower()]
    raise ValueError(f"render={value!r}; expected false, true (a film strip) or video")


def push_from_cfg(cfg: DictConfig) -> PushSpec:
    """The ``push`` config block as a :class:`PushSpec`."""
    p = cfg.push
    return PushSpec(
        force=float(p.force),
        angle_deg=float(p.angle_deg),
        duration=float(p.duration),
        point=(float(p.point[0]), float(p.point[1]), float(p.point[2])),
    )


def push_strength(force: float, duration: float, total_mass: float) -> dict[str, float]:
    """A push as physics: its impulse J = F·T (N·s) and the velocity change Δv = J/m (m/s).

    Args:
        force: N.
        duration: s.
        total_mass: kg, the whole robot's mass.
    """
    impulse = force * duration
    return {"impulse": impulse, "delta_v": impulse / total_mass}


def push_summary(push: PushSpec, total_mass: float) -> dict[str, float]:
    """The push block of a summary: force, direction, duration, impulse and Δv."""
    return {
        "force": push.force,
        "angle_deg": push.angle_deg,
        "duration": push.duration,
        **push_strength(push.force, push.duration, total_mass),
    }


def scene_of(sim: Simulation, cfg: DictConfig, push: PushSpec, **kw: Any) -> Scene:
    """The pictures' scene of one trial of ``sim`` (``kw``: live target, floor points)."""
    return Scene(
        to_schema(cfg.filmstrip, FilmstripConfig).camera,
        t0=sim.t0,
        push_start=float(cfg.trial.push_start),
        push_duration=push.duration,
        push_vector=push.vector if push.force > 0 else np.zeros(3),
        **kw,
    )


def control_period(sim: Simulation) -> float:
    """Seconds between control ticks."""
    return sim.decimation * sim.backend.timestep


def push_line(push: dict[str, float]) -> str:
    """``550 N at 0° for 0.05 s (27.5 N·s, Δv 0.95 m/s)`` from a summary's push block."""
    return (
        f"{push['force']:g} N at {push['angle_deg']:g}° for {push['duration']:g} s "
        f"({push['impulse']:.1f} N·s, Δv {push['delta_v']:.2f} m/s)"
    )


def outcome_line(result: TrialResult) -> str:
    """``stopped, stopping error 0.0123 J/kg`` (the error as n/a when there is none)."""
    err = result.stopping_error
    return f"{result.outcome}, stopping error " + (f"{err:.4f} J/kg" if np.isfinite(err) else "n/a")


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Run one trial; write ``summary.json`` (and ``timeseries.csv``, the film or the video)."""
    mode = render_mode(cfg.render)
    sim = Simulation(cfg)
    try:
        push = push_from_cfg(cfg)
        spec = TrialSpec(push=push, record=bool(cfg.record))
        scene = scene_of(sim, cfg, push)
        recorder: FilmstripRecorder | VideoRecorder | None = None
        if mode == "filmstrip":
            recorder = FilmstripRecorder(
                sim.backend,
                to_schema(cfg.filmstrip, FilmstripConfig),
                scene,
                control_period=control_period(sim),
            )
        elif mode == "video":
            recorder = VideoRecorder(
                sim.backend,
                to_schema(cfg.video, VideoConfig),
                scene,
                control_period=control_period(sim),
            )
        result = sim.run(spec, observer=recorder)
        summary: dict[str, Any] = {
            "experiment": "trial",
            "push": push_summary(push, float(cfg.robot.total_mass)),
            "learner": str(cfg.learner.name),
            **result.summary(),
        }
        title = [push_line(summary["push"]), outcome_line(result)]
        if isinstance(recorder, FilmstripRecorder):
            note = recorder.shortfall(result.end_time, result.outcome)
            if note is not None:
                print(note)
            summary["filmstrip_frames"] = len(recorder.frames)
            recorder.save(out_dir / "filmstrip.png", ": ".join(title))
        elif isinstance(recorder, VideoRecorder):
            summary["video_frames"] = recorder.frame_count
            recorder.save(out_dir / "trial.mp4", title)
        write_summary(out_dir, summary)
        if result.timeseries is not None:
            import pandas as pd

            pd.DataFrame(result.timeseries).to_csv(out_dir / "timeseries.csv", index=False)
        err = summary["stopping_error"]
        step = summary["actual_step"]
        print(
            f"outcome={result.outcome} stopping_error="
            f"{'n/a' if err is None else f'{err:.4f} J/kg'} actual_step="
            f"{'n/a' if step is None else np.round(step, 3).tolist()}"
            + (f" ({result.message.splitlines()[0]})" if result.message else "")
        )
        return summary
    finally:
        sim.close()
