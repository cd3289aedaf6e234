"""Issue 11's reports end to end: off-line sectors, oracle and random set; grid sheets."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pushrec.tracking import numeric_metrics
from tests.conftest import pushrec, run_dir

pytestmark = pytest.mark.slow

SECTORS = ("forward", "left", "backward", "right")
BANDS = ("150-250", "300-400", "450-550")
WHO = ("lipm", "learned", "oracle")


def _check_set(s: dict, prefix: str, table: pd.DataFrame) -> None:
    n = s[f"{prefix}.trials"]
    assert len(table) == n
    for who in WHO:
        per = [s[f"{prefix}.sector.{name}.{who}.n"] for name in SECTORS]
        stops = [s[f"{prefix}.sector.{name}.{who}.stopped"] for name in SECTORS]
        assert sum(per) == n  # the sectors cover the circle once
        assert all(0 <= k <= m for k, m in zip(stops, per, strict=True))
        assert sum(stops) == s[f"{prefix}.{who}.stopped"]
        for name in SECTORS:
            mse = s[f"{prefix}.sector.{name}.{who}.mse_stopping_error"]
            med = s[f"{prefix}.sector.{name}.{who}.median_sq_stopping_error"]
            assert (mse is None) == (med is None)  # both or neither (no stance in the sector)
            assert mse is None or (mse >= 0 and med >= 0)
        assert sum(s[f"{prefix}.band.{b}.{who}.n"] for b in BANDS) <= n
    # The support lost in a swing: test.csv's air times against the summary's counts.
    for who in ("lipm", "learned"):
        air = table[f"{who}_support_air_time"]
        assert (air >= 0).all() and (air < 5.0).all()  # s, at most a trial's length
        lost = {name: s[f"{prefix}.sector.{name}.{who}.support_lost"] for name in SECTORS}
        assert sum(lost.values()) == int((air >= 0.03 - 1e-9).sum())
        assert all(k <= s[f"{prefix}.sector.{name}.{who}.n"] for name, k in lost.items())
    for name in SECTORS:
        k = f"{prefix}.sector.{name}.oracle."
        assert s[k + "stopped_actual"] <= s[k + "stopped"]
        assert (table["sector"] == name).sum() == s[k + "n"]
    # test.csv's oracle columns agree with the summary.
    assert table["oracle_stopped"].dtype == bool
    assert int(table["oracle_stopped"].sum()) == s[f"{prefix}.oracle.stopped"]
    assert (table["oracle_capture_points_actual"] <= table["oracle_capture_points"]).all()
    assert (table["oracle_stopped"] == (table["oracle_capture_points"] > 0)).all()
    best = table["oracle_best_sq_stopping_error"]
    assert (best.dropna() >= 0).all()
    # The smoke's 3 × 3 oracle grid holds the zero offset, the LIPM trial itself: the oracle's
    # best E² is at most LIPM's, and it stops every push LIPM stops.
    lipm_sq = table["lipm_stopping_error"] ** 2
    staged = lipm_sq.notna()
    assert (best[staged] <= lipm_sq[staged]).all()
    assert (table["oracle_stopped"] | (table["lipm_outcome"] != "stopped")).all()
    for who in ("", "lipm."):
        mean, top = s[f"{prefix}.{who}step_error_mean"], s[f"{prefix}.{who}step_error_max"]
        assert 0 <= mean <= top
    # m: a step lands within a metre of its LIPM target. (Not of the smoke's learned one: a
    # cubic fitted on two training directions may ask for a spot metres away, and the swing
    # lands at most swing.max_step from the support foot.)
    assert s[f"{prefix}.lipm.step_error_max"] < 1.0


def _check_wide(s: dict, prefix: str, table: pd.DataFrame, out: Path) -> None:
    """The right sector's pushes without an oracle capture point, on the wider grid."""
    k = f"{prefix}.oracle_wide.right"
    none = table[(table["sector"] == "right") & ~table["oracle_stopped"]]
    assert s[k + ".pushes"] == len(none) == len(s[k + ".per_push"])
    assert s[k + ".grid"] == "3x3 ±0.3 m"
    swept = {(f, a) for f, a, _, _ in s[k + ".per_push"]}
    assert swept == set(zip(none["force"], none["angle_deg"], strict=True))
    assert 0 <= s[k + ".with_capture_point_actual"] <= s[k + ".with_capture_point"] <= len(none)
    assert s[k + ".capture_points"] == sum(c for _, _, c, _ in s[k + ".per_push"])
    figure, csv = (
        out / f"fig_oracle_wide_right{'' if prefix == 'test' else '_' + prefix}.png",
        (out / f"oracle_wide_right{'' if prefix == 'test' else '_' + prefix}.csv"),
    )
    assert figure.exists() == csv.exists() == (len(none) > 0)
    if len(none):
        assert len(pd.read_csv(csv)) == 9 * len(none)


def test_offline_smoke_reports_sectors_the_oracle_and_the_random_set(tmp_path: Path) -> None:
    proc = pushrec(
        "experiment=offline_smoke",
        "evaluate.oracle=true",
        "push.test.random.enabled=true",
        "push.test.random.count=4",
        "evaluate.oracle_wide.sector=right",
        "evaluate.oracle_wide.n=3",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.run.dir={tmp_path}/run",
    )
    out = run_dir(proc)
    s = json.loads((out / "summary.json").read_text())
    assert s["test.trials"] == 8 and s["test_random.trials"] == 4
    table = pd.read_csv(out / "test.csv")
    _check_set(s, "test", table)
    _check_wide(s, "test", table, out)
    random = pd.read_csv(out / "test_random.csv")
    _check_set(s, "test_random", random)
    _check_wide(s, "test_random", random, out)
    assert random["force"].between(150.0, 350.0).all()  # the smoke test grid's force range
    metrics = numeric_metrics(s)  # what MLflow gets
    assert "test.sector.right.learned.stopped" in metrics
    assert "test_random.band.150-250.oracle.n" in metrics
    # The log's table: one line per sector and band, for both sets.
    assert proc.stdout.count("sector right") == 2 and proc.stdout.count("band 450-550") == 2


def test_grid_sheet_counts_capture_points_at_the_actual_steps(tmp_path: Path) -> None:
    proc = pushrec(
        "experiment=grid_sheet",
        "grid.n=3",
        "grid_sheet.directions=[90,270]",
        f"cache.dir={tmp_path}/cache",
        "tracking=none",
        f"hydra.run.dir={tmp_path}/run",
    )
    out = run_dir(proc)
    s = json.loads((out / "summary.json").read_text())
    assert s["directions"] == [90.0, 270.0]
    for a in ("90", "270"):
        d = s[f"direction.{a}"]
        assert d["trials"] == 9
        assert 0 <= d["capture_points_actual"] <= d["capture_points"] == d["outcomes.stopped"]
        assert d["stopped_off_grid"] <= d["capture_points"]
        assert np.isfinite(d["step_error_mean"]) and d["step_error_mean"] <= d["step_error_max"]
    table = pd.read_csv(out / "grid_sheet.csv")
    assert len(table) == 18 and set(table["angle_deg"]) == {90.0, 270.0}
    assert (out / "fig_grid_sheet.png").stat().st_size > 20_000
