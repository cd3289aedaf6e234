"""Static crossed stances (``pushrec.crossing_geometry``): postures, clearances, the CLI."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pushrec import robot as rb
from pushrec.crossing_geometry import CrossedStances, main
from pushrec.trial import Simulation


@pytest.fixture(scope="module")
def stances(sim: Simulation) -> CrossedStances:
    return CrossedStances(sim)


def _sole_geom_centre(st: CrossedStances, side: str) -> np.ndarray:
    body = st.model.body(rb.foot_body(side)).id
    g = next(g for g in range(st.model.ngeom) if st.model.geom_bodyid[g] == body)
    return st.data.geom_xpos[g].copy()


def test_posture_puts_both_soles_flat_where_asked(stances: CrossedStances) -> None:
    """The controllers' leg IK and MuJoCo's model agree on where the soles are."""
    half = float(stances.model.geom_size[stances._geoms["left"][-1]][2])
    for dx, dy, turn in ((0.2, -0.25, 0.0), (-0.15, -0.3, 15.0), (0.0, 0.18, 30.0)):
        assert stances.posture(dx, dy, turn, 0.5, 0.05) is not None
        left, right = _sole_geom_centre(stances, "left"), _sole_geom_centre(stances, "right")
        np.testing.assert_allclose(right, [0.0, 0.0, half], atol=1e-4)  # IK converges to 1e-5 m
        np.testing.assert_allclose(left, [dx, dy, half], atol=1e-4)  # IK converges to 1e-5 m
        body = stances.model.body(rb.foot_body("left")).id
        rot = stances.data.xmat[body].reshape(3, 3)
        assert rot[2, 2] == pytest.approx(1.0, abs=1e-6)  # flat
        # the left sole turns with the torso (clockwise: the left hip ahead)
        assert math.atan2(rot[1, 0], rot[0, 0]) == pytest.approx(-math.radians(turn), abs=1e-4)


def test_side_by_side_is_clear_and_crossed_in_place_overlaps(stances: CrossedStances) -> None:
    """Feet apart: the legs clear each other. Left sole straight across the right: they overlap
    for every hip placement. Far enough ahead, a crossed stance is clear."""
    apart = stances.best_clearance(0.0, 0.18, 0.0)
    assert apart > 0.03
    assert stances.best_clearance(0.0, -0.25, 0.0) < -0.03
    assert stances.best_clearance(0.3, -0.25, 0.0) > 0.0
    # the torso turn opens the front: a crossed landing 0.15 m ahead is clear at 30 degrees only
    assert stances.best_clearance(0.15, -0.25, 0.0) < 0.0
    assert stances.best_clearance(0.15, -0.25, 30.0) > 0.0


def test_out_of_reach_is_nan(stances: CrossedStances) -> None:
    assert math.isnan(stances.best_clearance(0.0, -0.9, 0.0))
    assert math.isnan(stances.clearance(0.8, 0.0, 0.0, 0.5, 0.0))


def test_the_posture_never_touches_the_simulation(sim: Simulation) -> None:
    """Posing stances uses its own MjData: the simulation's state is not changed by it."""
    st = CrossedStances(sim)  # it restores the settled state once, to read the posture
    before = sim.backend.data.qpos.copy()
    st.best_clearance(0.1, -0.2, 15.0)
    np.testing.assert_array_equal(sim.backend.data.qpos, before)
    assert isinstance(st.data, mujoco.MjData) and st.data is not sim.backend.data


def test_cli_prints_maps_and_draws(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "clearance.png"
    main(["--turns", "0", "--ahead", "0.0", "0.3", "0.15", "--across", "-0.3", "-0.2", "0.1",
          "--out", str(out)])  # fmt: skip
    text = capsys.readouterr().out
    assert "torso turn 0 deg" in text
    rows = [ln for ln in text.splitlines() if ln.strip().startswith(("-0.30", "-0.20"))]
    assert len(rows) == 2 and all(len(r.split()) == 4 for r in rows)
    assert out.stat().st_size > 10_000
