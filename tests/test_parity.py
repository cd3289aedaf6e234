"""MuJoCo and PyBullet agree on a fixed list of pushes and offsets (same robot, controllers)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from omegaconf import DictConfig

from pushrec.trial import PushSpec, TrialSpec
from tests.conftest import simulation

pytestmark = pytest.mark.slow

# (force N, direction deg, offset m): chosen so that on MuJoCo 6 stop and 4 fall.
CASES = [
    (150.0, 90.0, (0.0, 0.0)),
    (350.0, 0.0, (-0.08, 0.0)),
    (350.0, 90.0, (0.0, 0.0)),
    (250.0, 45.0, (0.0, 0.0)),
    (250.0, 135.0, (0.0, 0.0)),
    (450.0, 0.0, (-0.1, 0.0)),
    (350.0, 90.0, (0.0, -0.3)),
    (450.0, 90.0, (0.0, -0.3)),
    (250.0, 180.0, (0.25, 0.0)),
    (150.0, 135.0, (0.15, -0.15)),
    (250.0, 45.0, (-0.2, -0.2)),
    (350.0, 0.0, (-0.3, 0.0)),
]


def test_backends_agree_on_touchdown_state_and_outcome(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    runs = {
        b: [
            simulation(compose_cfg, b).run(TrialSpec(push=PushSpec(f, a, 0.05), offset=o))
            for f, a, o in CASES
        ]
        for b in ("mujoco", "pybullet")
    }
    mj, pb = runs["mujoco"], runs["pybullet"]
    assert sum(r.outcome == "stopped" for r in mj) >= 4
    assert sum(r.outcome == "fell" for r in mj) >= 4
    assert sum(a.outcome == b.outcome for a, b in zip(mj, pb, strict=True)) >= 10
    for (f, a, o), m, p in zip(CASES, mj, pb, strict=True):
        label = f"{f} N at {a}°, offset {o}"
        assert np.isfinite(m.touchdown_time) and np.isfinite(p.touchdown_time), label
        assert np.linalg.norm(m.touchdown_com - p.touchdown_com) < 0.02, label
        rel = np.linalg.norm(m.touchdown_com_vel - p.touchdown_com_vel) / np.linalg.norm(
            m.touchdown_com_vel
        )
        assert rel < 0.10, label
