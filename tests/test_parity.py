"""MuJoCo and PyBullet agree on a fixed list of pushes and offsets (same robot, controllers)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from omegaconf import DictConfig

from pushrec.parity import compare
from tests.conftest import simulation

pytestmark = pytest.mark.slow


def test_backends_agree_on_touchdown_state_and_outcome(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    rows = compare(lambda b: simulation(compose_cfg, b))
    assert len(rows) >= 12
    assert sum(r.mujoco.outcome == "stopped" for r in rows) >= 4
    assert sum(r.mujoco.outcome != "stopped" for r in rows) >= 4  # falls and second steps
    # 10 of 12: two simulators differ near a capture region's edge (falls that graze a foot).
    assert sum(r.mujoco.outcome == r.pybullet.outcome for r in rows) >= 10
    for r in rows:
        label = f"{r.force} N at {r.angle_deg}°, offset {r.offset}"
        assert np.isfinite(r.mujoco.touchdown_time), label
        assert np.isfinite(r.pybullet.touchdown_time), label
        # 2 cm and 10 %: soft (MuJoCo) against rigid (PyBullet) stance contact and cone shapes.
        assert r.com_gap < 0.02, label
        assert r.velocity_gap < 0.10, label
