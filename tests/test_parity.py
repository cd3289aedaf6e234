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
    for r in rows:
        label = f"{r.force} N at {r.angle_deg}°, offset {r.offset}: {r.mujoco.outcome} on "
        label += f"MuJoCo, {r.pybullet.outcome} on PyBullet"
        assert np.isfinite(r.mujoco.touchdown_time), label
        assert np.isfinite(r.pybullet.touchdown_time), label
        # 2 cm and 10 %: soft (MuJoCo) against rigid (PyBullet) stance contact and cone shapes.
        assert r.com_gap < 0.02, label
        assert r.velocity_gap < 0.10, label
        # What learning reads, on every case: whether the one step stopped the robot, and the
        # stopping error (Eq. 1's minimum over the stance) within 25 % (+1 mJ/kg).
        assert (r.mujoco.outcome == "stopped") == (r.pybullet.outcome == "stopped"), label
        e_m, e_p = r.mujoco.stopping_error, r.pybullet.stopping_error
        assert abs(e_m - e_p) <= 1e-3 + 0.25 * max(e_m, e_p), label
        # Not compared: how a failed stance ends (`stepped` or `fell`). Once the support foot
        # rolls over, whether the trailing foot meets the floor before the torso passes the
        # fall line differs between the soft and the rigid contact (3 of 12 on one machine
        # kind, 2 on another); the outcome's kind is in the label of any failure above.
