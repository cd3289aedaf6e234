"""``summary.json`` (strict JSON), and pushes and outcomes as a summary gives them."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from pushrec.records import PushSpec, TrialResult


def _strict(value: Any) -> Any:
    """Replace non-finite floats (an empty phase's rate, say) by ``None``: JSON has no NaN."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict(v) for v in value]
    return value


def write_summary(out_dir: Path, summary: dict[str, Any]) -> Path:
    """Write ``summary`` to ``out_dir/summary.json`` (NaN and infinities as ``null``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "summary.json"
    path.write_text(json.dumps(_strict(summary), indent=2, allow_nan=False) + "\n")
    return path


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


def push_line(push: dict[str, float]) -> str:
    """``550 N at 0° for 0.05 s (27.5 N·s, Δv 0.95 m/s)`` from a summary's push block."""
    return (
        f"{push['force']:g} N at {push['angle_deg']:g}° for {push['duration']:g} s "
        f"({push['impulse']:.1f} N·s, Δv {push['delta_v']:.2f} m/s)"
    )


def outcome_line(result: TrialResult) -> str:
    """``stopped, stopping error 0.0123 J/kg`` (the error as n/a when there is none).

    A trial of more than one capture step says so: ``stopped after 2 steps, stopping error of
    the first stance …``; one whose support foot left the floor during a swing says for how
    long (``…, support foot off the floor 0.06 s in a swing``).
    """
    err = result.stopping_error
    text = "n/a" if not np.isfinite(err) else f"{err:.4f} J/kg"
    if result.steps > 1:
        line = f"{result.outcome} after {result.steps} steps, first stance's stopping error {text}"
    else:
        line = f"{result.outcome}, stopping error {text}"
    air = result.support_air_time
    if np.isfinite(air) and air > 0.0:
        line += f", support foot off the floor {air:.2f} s in a swing"
    return line
