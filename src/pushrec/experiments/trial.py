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
from pushrec.filmstrip import FilmstripRecorder, render_mode, scene_of
from pushrec.learners.base import build
from pushrec.records import PushSpec, TrialSpec
from pushrec.summary import outcome_line, push_line, push_summary, write_summary
from pushrec.trial import Simulation
from pushrec.video import VideoRecorder


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Run one trial; write ``summary.json`` (and ``timeseries.csv``, the film or the video)."""
    mode = render_mode(cfg.render)
    sim = Simulation(cfg)
    try:
        push = PushSpec.from_config(cfg.push)
        spec = TrialSpec(push=push, record=bool(cfg.record))
        scene = scene_of(sim, cfg, push)
        recorder: FilmstripRecorder | VideoRecorder | None = None
        if mode == "filmstrip":
            recorder = FilmstripRecorder(
                sim.backend,
                to_schema(cfg.filmstrip, FilmstripConfig),
                scene,
                control_period=sim.control_period,
            )
        elif mode == "video":
            recorder = VideoRecorder(
                sim.backend,
                to_schema(cfg.video, VideoConfig),
                scene,
                control_period=sim.control_period,
            )
        result = sim.run(spec, learner=build(cfg.learner), observer=recorder)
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
            + (f" steps={result.steps}" if result.steps > 1 else "")
            + (f" ({result.message.splitlines()[0]})" if result.message else "")
        )
        return summary
    finally:
        sim.close()
