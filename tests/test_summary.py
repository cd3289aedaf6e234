"""summary.json is strict JSON: a phase with no trials reports null, never NaN."""

from __future__ import annotations

import json
from pathlib import Path

from pushrec.summary import write_summary


def _reject(token: str) -> float:
    raise ValueError(f"non-standard JSON constant {token}")


def test_non_finite_numbers_become_null(tmp_path: Path) -> None:
    path = write_summary(
        tmp_path / "run",
        {"learning": {"success_rate": float("nan"), "trials": 0}, "e": [1.0, float("inf")]},
    )
    parsed = json.loads(path.read_text(), parse_constant=_reject)
    assert parsed == {"learning": {"success_rate": None, "trials": 0}, "e": [1.0, None]}
