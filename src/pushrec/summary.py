"""``summary.json``: an experiment's headline numbers, as strict JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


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
