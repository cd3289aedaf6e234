"""The ``pushrec`` command end to end, as a user runs it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from pushrec.cli import objective_value, sweep_overrides

KEYS = (
    "outcome",
    "stopping_error",
    "lipm_capture_point",
    "desired_step",
    "actual_step",
    "decision_com_velocity",
)


def run_cli(
    tmp_path: Path, *overrides: str, env: dict[str, str] | None = None
) -> tuple[Path, list[str]]:
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "pushrec.cli", f"hydra.run.dir={out}", "tracking=none", *overrides],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    lines = proc.stdout.strip().splitlines()
    return out, lines


@pytest.mark.slow
def test_one_pushed_trial_writes_summary_and_names_its_directory(tmp_path: Path) -> None:
    out, lines = run_cli(
        tmp_path, "experiment=trial", "push.force=350", "push.angle_deg=90", "record=true"
    )
    assert Path(lines[-1]) == out
    assert lines[-2].startswith("outcome=")
    summary = json.loads((out / "summary.json").read_text())
    for key in KEYS:
        assert key in summary
    assert summary["outcome"] in ("stopped", "fell", "stepped", "timeout")
    for key in ("lipm_capture_point", "desired_step", "actual_step"):
        assert len(summary[key]) == 2
    push = {"force": 350.0, "angle_deg": 90.0, "duration": 0.05, "impulse": 17.5}
    assert summary["push"] == {**push, "delta_v": pytest.approx(17.5 / 28.84)}  # Δv = J/m
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    for col in ("time", "phase", "com_x", "com_vel_y", "ankle_x", "cop_x", "tau_left_knee"):
        assert col in header
    table = pd.read_csv(out / "timeseries.csv")
    # Settled on its right foot before the push: that sole flat, the torso upright.
    assert table["right_sole_tilt"].iloc[0] < 1.0 and table["torso_tilt"].iloc[0] < 2.0
    assert table["left_sole_tilt"].between(0.0, 180.0).all()


@pytest.mark.slow
def test_the_last_line_names_the_directory_when_pybullet_prints_into_a_pipe(
    tmp_path: Path,
) -> None:
    """PyBullet's C prints (``argv[0]=`` when a plugin loads) leave the run directory last.

    Into a pipe C's stdio buffers until exit; with Python buffering too (no
    ``PYTHONUNBUFFERED``) those lines came after the CLI's last one unless flushed at once.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    out, lines = run_cli(
        tmp_path, "backend=pybullet", "push.force=0", "trial.duration=1.0", env=env
    )
    assert Path(lines[-1]) == out
    assert lines[-2].startswith("outcome=")


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_undisturbed_trial_and_film_strip(tmp_path: Path, backend: str) -> None:
    out, _ = run_cli(
        tmp_path,
        f"backend={backend}",
        "push.force=0",
        "trial.duration=1.0",
        "render=true",
        "filmstrip.frames=4",
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "stopped"
    assert summary["actual_step"] is None  # no step was needed
    png = (out / "filmstrip.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image as mpimg

    img = mpimg.imread(out / "filmstrip.png")
    assert img.shape[0] > 100 and img.shape[1] > 300
    assert img[..., :3].std() > 0.05  # a picture, not a blank canvas


@pytest.mark.slow
def test_capture_region_experiment_writes_its_figure(tmp_path: Path) -> None:
    out, _ = run_cli(
        tmp_path, "experiment=grid", "push.force=350", "grid.n=3", f"cache.dir={tmp_path}/cache"
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"] == 9
    assert summary["capture_points"] == summary["outcomes.stopped"]
    assert (out / "fig2_capture_grid.png").stat().st_size > 10_000
    assert (out / "grid.csv").read_text().count("\n") == 10
    # The error map and the grid's least stopping error, read back from the table.
    assert (out / "fig_stopping_error_grid.png").stat().st_size > 10_000
    table = pd.read_csv(out / "grid.csv")
    best = table.loc[table["stopping_error"].abs().idxmin()]
    assert summary["least_error"] == pytest.approx(abs(best["stopping_error"]))
    assert summary["least_error_offset"] == pytest.approx([best["dx"], best["dy"]])
    assert summary["least_error_outcome"] == best["outcome"]
    assert "learned" not in summary  # pure LIPM: no learner's trial to mark


# --- before any trial: the command line is checked by Hydra's own parser and composition ----


def pushrec_fails(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(
        [sys.executable, "-m", "pushrec.cli", *args, f"cache.dir={tmp_path}/cache"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert not (tmp_path / "cache").exists()  # nothing ran
    assert "Traceback" not in proc.stderr
    return proc


@pytest.mark.slow  # one CLI process each
@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["push.forse=3"], ["'push.forse'", "Allowed keys in 'push'", "Did you mean 'push.force'"]),
        (["learner=cubik"], ["learner/cubik", "'cubic'", "Did you mean 'learner=cubic'"]),
        (["trial.duration=abc"], ["bad value for 'trial.duration'", "abc"]),
        (["-m", "learner=cubic,cubik"], ["learner/cubik", "Did you mean 'learner=cubic'"]),
        (["-m", "push.forse=1,2"], ["'push.forse'", "Did you mean 'push.force'"]),
        (["push.force=[1"], ["push.force=[1"]),  # the override grammar itself
        # A capture grid with a learner: its file is checked before any grid trial runs.
        (["experiment=grid", "learner=gp", "learner.load=none.skops"], ["none.skops: no such"]),
    ],
)
def test_a_bad_command_line_fails_with_one_clear_line(
    tmp_path: Path, args: list[str], said: list[str]
) -> None:
    proc = pushrec_fails(tmp_path, *args, f"hydra.run.dir={tmp_path}/run")
    ours = [line for line in proc.stderr.splitlines() if line.startswith("pushrec:")]
    assert len(ours) == 1, proc.stderr
    for text in said:
        assert text in proc.stderr, (text, proc.stderr)


@pytest.mark.slow  # a CLI process with the Optuna sweeper
def test_an_optuna_study_without_an_objective_fails_before_any_trial(tmp_path: Path) -> None:
    proc = pushrec_fails(
        tmp_path,
        "-m",
        "hydra/sweeper=gain_study",
        "experiment=offline_smoke",
        "tracking=none",
        f"hydra.sweep.dir={tmp_path}/study",
    )
    assert "objective=" in proc.stderr


def test_sweep_overrides_are_read_by_hydras_parser() -> None:
    args = ["-m", "experiment=offline", "learner=gp,knn", "push.seed=range(0,3)", "+x=[1,2]"]
    assert sweep_overrides(args) == ["learner=gp,knn", "push.seed=range(0,3)"]
    assert sweep_overrides(["push.force=[1"]) == []  # not parsable: Hydra reports it


def test_the_objective_is_a_number_of_the_summary() -> None:
    summary = {"test.learned.stopped": 4, "learner": "gp", "push": {"force": 350.0}}
    assert objective_value(summary, "test.learned.stopped") == 4.0
    assert objective_value(summary, "push.force") == 350.0
    assert objective_value(summary, None) is None
    with pytest.raises(SystemExit) as exc:
        objective_value(summary, "learner")
    assert exc.value.code == 2
