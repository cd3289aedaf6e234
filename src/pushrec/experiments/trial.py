"""``experiment=trial``: one push, one capture step, its outcome and (optionally) its film."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from pushrec.filmstrip import FilmstripRecorder
from pushrec.learners.base import build
from pushrec.records import PushSpec, TrialSpec
from pushrec.summary import write_summary
from pushrec.trial import Simulation


def run(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    """Run one trial; write ``summary.json`` (and ``timeseries.csv``, ``filmstrip.png``)."""
    sim = Simulation(cfg)
    try:
        push = PushSpec.from_config(cfg.push)
        spec = TrialSpec(push=push, record=bool(cfg.record))
        film = None
        if cfg.render:
            film = FilmstripRecorder(
                sim.backend,
                cfg.filmstrip,
                push_start=sim.t0 + float(cfg.trial.push_start),
                push_duration=push.duration,
                push_vector=push.vector,
            )
        result = sim.run(spec, learner=build(cfg.learner), observer=film)
        summary: dict[str, Any] = {
            "experiment": "trial",
            "push": {"force": push.force, "angle_deg": push.angle_deg, "duration": push.duration},
            "learner": str(cfg.learner.name),
            **result.summary(),
        }
        write_summary(out_dir, summary)
        if result.timeseries is not None:
            import pandas as pd

            pd.DataFrame(result.timeseries).to_csv(out_dir / "timeseries.csv", index=False)
        if film is not None:
            title = (
                f"{push.force:g} N at {push.angle_deg:g}° for {push.duration:g} s: {result.outcome}"
            )
            film.save(out_dir / "filmstrip.png", title)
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
