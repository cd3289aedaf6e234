"""The recorder's measures that no end rule reads: the support foot's time off the floor, tilts."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from pushrec.controllers.kinematics import rot_axis
from pushrec.recording import SupportAirTime, tilt_deg
from pushrec.records import PushSpec, TrialResult
from pushrec.sectors import Outcomes, report, sectors_from_config


def feed(ticks: list[tuple[float, bool, bool]], end: float) -> float:
    air = SupportAirTime()
    for t, swing, contact in ticks:
        air.update(t, swing, contact)
    air.close(end)
    return air.longest


def test_an_interval_runs_from_the_first_tick_off_to_the_first_tick_back() -> None:
    ticks = [(0.00, True, True), (0.01, True, False), (0.02, True, False), (0.03, True, True)]
    assert feed(ticks, end=0.5) == pytest.approx(0.02)


def test_the_longest_interval_counts_and_one_tick_off_is_one_period() -> None:
    ticks = [(0.00, True, False), (0.01, True, True)]  # one tick off
    ticks += [(0.02, True, False), (0.03, True, False), (0.04, True, False), (0.05, True, True)]
    assert feed(ticks, end=0.5) == pytest.approx(0.03)
    assert feed(ticks[:2], end=0.5) == pytest.approx(0.01)


def test_only_swings_count_and_a_touchdown_or_the_end_closes_an_interval() -> None:
    # Off the floor outside a swing (balance, stance) is not counted.
    assert feed([(0.0, False, False), (0.1, False, False)], end=0.2) == 0.0
    # The swing ends (touchdown) while the old support foot is in the air.
    assert feed([(0.0, True, False), (0.04, False, False)], end=0.3) == pytest.approx(0.04)
    # The trial ends in the swing.
    assert feed([(0.0, True, True), (0.1, True, False)], end=0.25) == pytest.approx(0.15)
    assert feed([], end=1.0) == 0.0


def test_the_sector_report_counts_lost_supports_from_the_threshold() -> None:
    arcs = sectors_from_config(
        OmegaConf.create(
            [
                {"name": "right", "start": 225.0, "end": 315.0},
                {"name": "rest", "start": 315.0, "end": 225.0},
            ]
        )
    )
    pushes = [PushSpec(force=300.0, angle_deg=a, duration=0.05) for a in (270, 250, 260, 0, 90)]
    results = [TrialResult(outcome="fell", support_air_time=x) for x in (0.2, 0.03, 0.02, 0.0)]
    results.insert(2, TrialResult(outcome="error"))  # not measured (NaN): not counted
    out = report(
        "t", pushes, {"x": Outcomes.from_results(results, support_lost_after=0.03)}, arcs, []
    )
    assert out["t.sector.right.x.support_lost"] == 2  # 0.03 s counts (three ticks)
    assert out["t.sector.rest.x.support_lost"] == 0
    assert "t.sector.right.x.support_lost" not in report(
        "t", pushes, {"x": Outcomes.from_results(results)}, arcs, []
    )


def test_the_outcome_line_says_when_the_support_foot_left_the_floor() -> None:
    from pushrec.summary import outcome_line

    base = dict(outcome="fell", stopping_error=0.5, steps=1)
    assert outcome_line(TrialResult(**base, support_air_time=0.06)).endswith(
        "support foot off the floor 0.06 s in a swing"
    )
    assert "support foot" not in outcome_line(TrialResult(**base, support_air_time=0.0))
    assert "support foot" not in outcome_line(TrialResult(outcome="error"))  # not measured


def test_tilt_is_the_angle_of_a_body_z_axis_from_vertical_whatever_the_heading() -> None:
    """``*_sole_tilt`` and ``torso_tilt`` of the time series: a sole on its toe shows, a yaw not."""
    assert tilt_deg(np.eye(3)) == pytest.approx(0.0, abs=1e-12)
    yaw = rot_axis((0.0, 0.0, 1.0), 1.2)
    assert tilt_deg(yaw) == pytest.approx(0.0, abs=1e-9)
    for axis in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)):
        for deg in (5.0, 30.0, 80.0, 120.0):
            rot = yaw @ rot_axis(axis, np.radians(deg))
            assert tilt_deg(rot) == pytest.approx(deg, abs=1e-9)
    assert tilt_deg(rot_axis((1.0, 0.0, 0.0), np.pi)) == pytest.approx(180.0)
