"""Issue 11's reporting: direction sectors, force bands, capture points at the actual steps."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec import evaluation as ev
from pushrec import sectors as sec
from pushrec.config import ConfigError
from pushrec.records import PushSpec, TrialResult


@pytest.fixture(scope="module")
def evaluate(compose_cfg: Callable[..., DictConfig]) -> DictConfig:
    """The ``evaluate`` block of conf/config.yaml, as every run gets it (composed once)."""
    return compose_cfg().evaluate


@pytest.fixture(scope="module")
def sectors(evaluate: DictConfig) -> list[sec.Sector]:
    """The sectors of conf/config.yaml."""
    return sec.sectors_from_config(evaluate.sectors)


@pytest.mark.parametrize(
    ("angle", "name"),
    [
        # The edges, as issue 11 writes them: right is the closed [225°, 315°]; the other two
        # edges go to the first sector listed that holds them (forward before left before back).
        (225.0, "right"),
        (315.0, "right"),
        (45.0, "forward"),
        (135.0, "left"),
        # Inside.
        (0.0, "forward"),
        (90.0, "left"),
        (180.0, "backward"),
        (270.0, "right"),
        (314.999, "right"),
        (315.001, "forward"),
        (224.999, "backward"),
        (45.001, "left"),
        # Any turn.
        (-45.0, "right"),
        (405.0, "forward"),
        (-90.0, "right"),
        (359.9999, "forward"),
    ],
)
def test_a_direction_goes_to_its_sector(sectors: list[sec.Sector], angle: float, name: str) -> None:
    assert sec.sector_of(angle, sectors) == name


def test_the_paper_test_grid_splits_as_the_issue_counts(sectors: list[sec.Sector]) -> None:
    # 20 directions every 18°: issue 11's table has 45 of its 180 pushes in the right sector.
    names = [sec.sector_of(18.0 * k, sectors) for k in range(20)]
    assert names.count("right") == 5  # 234, 252, 270, 288, 306 (× 9 forces = 45)
    assert sum(names.count(n) for n in ("forward", "left", "backward")) == 15


def _cfg(*arcs: tuple[float, float]) -> DictConfig:
    return OmegaConf.create(
        [{"name": f"s{i}", "start": a, "end": b} for i, (a, b) in enumerate(arcs)]
    )


@pytest.mark.parametrize(
    ("arcs", "where"),
    [
        (((0.0, 90.0), (90.0, 180.0), (180.0, 350.0)), "355°"),  # a gap
        (((0.0, 180.0), (90.0, 360.0)), "135°"),  # an overlap
    ],
)
def test_sectors_that_do_not_cover_the_circle_once_fail_naming_where(
    arcs: tuple[tuple[float, float], ...], where: str
) -> None:
    with pytest.raises(ConfigError, match=f"evaluate.sectors: the direction {where}"):
        sec.sectors_from_config(_cfg(*arcs))


def test_one_full_circle_sector_is_a_partition() -> None:
    (only,) = sec.sectors_from_config(_cfg((10.0, 10.0)))
    assert only.width == 360.0 and only.contains(200.0)


def test_force_bands_include_their_ends(evaluate: DictConfig) -> None:
    bands = {b.name: b for b in sec.force_bands_from_config(evaluate.force_bands)}
    high = bands["450-550"]  # issue 11's table row
    assert high.contains(450.0) and high.contains(550.0) and not high.contains(449.9)
    with pytest.raises(ConfigError, match="min=5 > max=1"):
        sec.force_bands_from_config(OmegaConf.create([{"name": "x", "min": 5.0, "max": 1.0}]))


def _result(outcome: str, error: float, desired: tuple[float, float], actual: tuple[float, float]):
    r = TrialResult(outcome=outcome, stopping_error=error)
    r.desired_step, r.actual_step = np.array(desired), np.array(actual)
    return r


def test_the_report_counts_per_sector_and_band(sectors: list[sec.Sector]) -> None:
    pushes = [
        PushSpec(force=f, angle_deg=a, duration=0.05)
        for f, a in [(150, 0), (500, 0), (500, 270), (300, 90)]
    ]
    results = [
        _result("stopped", 0.1, (0.3, 0.0), (0.32, 0.0)),
        _result("fell", 0.3, (0.4, 0.0), (0.4, 0.04)),
        _result("stepped", 0.5, (0.1, -0.3), (0.1, -0.3)),
        TrialResult(outcome="fell"),  # no stance: no E², no step
    ]
    out = sec.report("test", pushes, {"lipm": sec.Outcomes.from_results(results)}, sectors, [])
    assert out["test.sector.forward.lipm.n"] == 2
    assert out["test.sector.forward.lipm.stopped"] == 1
    assert out["test.sector.forward.lipm.mse_stopping_error"] == pytest.approx((0.01 + 0.09) / 2)
    assert out["test.sector.forward.lipm.median_sq_stopping_error"] == pytest.approx(0.05)
    assert out["test.sector.forward.lipm.step_error_mean"] == pytest.approx(0.03)
    assert out["test.sector.right.lipm.n"] == 1 and out["test.sector.right.lipm.stopped"] == 0
    assert out["test.sector.left.lipm.n"] == 1
    assert np.isnan(out["test.sector.left.lipm.mse_stopping_error"])  # no stance there
    assert out["test.sector.backward.lipm.n"] == 0
    assert sum(out[f"test.sector.{s.name}.lipm.n"] for s in sectors) == len(pushes)
    band = sec.ForceBand("450-550", 450.0, 550.0)
    out = sec.report("t", pushes, {"x": sec.Outcomes.from_results(results)}, sectors, [band])
    assert out["t.band.450-550.x.n"] == 2 and out["t.band.450-550.x.stopped"] == 0
    text = sec.table(out, "t", ["x"], [("sector", "forward"), ("band", "450-550")])
    assert "sector forward" in text and "1/2" in text and "0/2" in text


def test_a_controller_that_lands_where_it_likes_earns_one_capture_point() -> None:
    centre, n, span = np.array([0.2, 0.1]), 5, 0.1  # 5 cm apart
    offsets = [(dx, dy) for dx in np.linspace(-span, span, n) for dy in np.linspace(-span, span, n)]
    # Every offset stops, but every step lands on one spot: one cell.
    same = [
        _result("stopped", 0.0, (centre[0] + dx, centre[1] + dy), (0.21, 0.1)) for dx, dy in offsets
    ]
    assert ev.stopped(same) == 25
    assert ev.capture_cells(same, centre, n, span) == {(2, 2)}
    # Steps that land where they were asked earn every cell.
    exact = [
        _result("stopped", 0.0, (centre[0] + dx, centre[1] + dy), (centre[0] + dx, centre[1] + dy))
        for dx, dy in offsets
    ]
    assert len(ev.capture_cells(exact, centre, n, span)) == 25
    # A landing beyond the grid's outer half-spacing, or no landing, earns none.
    assert ev.grid_cell(np.array([0.2 + 0.1 + 0.026, 0.1]), centre, n, span) is None
    assert ev.grid_cell(np.array([0.2 + 0.1 + 0.024, 0.1]), centre, n, span) == (4, 2)
    assert ev.grid_cell(np.array([np.nan, 0.1]), centre, n, span) is None
    assert (
        ev.capture_cells([_result("fell", 0.1, (0.2, 0.1), (0.2, 0.1))], centre, n, span) == set()
    )


def test_step_errors_are_desired_to_actual_distances() -> None:
    rs = [_result("stopped", 0.0, (0.0, 0.0), (0.03, 0.04)), TrialResult(outcome="fell")]
    d = ev.step_errors(rs)
    assert d[0] == pytest.approx(0.05) and np.isnan(d[1])
    assert ev.step_error_mean(rs) == pytest.approx(0.05) == ev.step_error_max(rs)
    rs.append(_result("fell", 0.2, (0.0, 0.0), (0.0, 0.1)))
    assert ev.step_error_max(rs) == pytest.approx(0.1)
    assert ev.median_sq_stopping_error(rs) == pytest.approx((0.0 + 0.04) / 2)
