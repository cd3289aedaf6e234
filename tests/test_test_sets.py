"""Issue 11's push sets: the off-line random test set and the full-circle on-line stream."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from omegaconf import DictConfig, OmegaConf

from pushrec import sectors as sec
from pushrec.config import (
    ConfigError,
    OfflineProtocolConfig,
    OnlineProtocolConfig,
    to_schema,
    validate,
)
from pushrec.protocols import random_test_pushes, streams

CONF = Path(__file__).resolve().parents[1] / "conf"


@pytest.fixture(scope="module")
def offline(compose_cfg: Callable[..., DictConfig]) -> DictConfig:
    """``experiment=offline`` as composed (once: composing takes a few tenths of a second)."""
    return compose_cfg("experiment=offline")


def _random(proto: OfflineProtocolConfig, **random: int) -> list:
    test = dataclasses.replace(proto.test, random=dataclasses.replace(proto.test.random, **random))
    return random_test_pushes(test, duration=proto.duration, point=(0.0, 0.0, 0.0))


def test_the_random_test_set_is_off_by_default_and_sized_by_config(offline: DictConfig) -> None:
    assert offline.push.test.random.enabled is False
    proto = to_schema(offline.push, OfflineProtocolConfig)
    assert len(_random(proto)) == 180
    assert len(_random(proto, count=7)) == 7
    bad = OmegaConf.to_container(offline)
    bad["push"]["test"]["random"]["count"] = 0
    with pytest.raises(ConfigError, match=r"push.test.random.count=0: expected a whole number"):
        validate(OmegaConf.create(bad))


def test_the_random_test_set_is_its_seeds_and_spans_the_test_ranges(offline: DictConfig) -> None:
    proto = to_schema(offline.push, OfflineProtocolConfig)
    a, b = _random(proto), _random(proto)
    assert a == b  # the same pushes, bit for bit, from the same seed
    assert [p.force for p in _random(proto, seed=12)] != [p.force for p in a]
    forces = np.array([p.force for p in a])
    angles = np.array([p.angle_deg for p in a])
    t = proto.test
    assert forces.min() >= t.forces.min and forces.max() <= t.forces.max
    assert angles.min() >= t.first_direction and angles.max() < t.first_direction + 360.0
    assert all(p.duration == proto.duration for p in a)
    # Uniform over the ranges: with 180 uniform pushes a sector expects 45 (σ ≈ 5.8) and a
    # 100 N stretch of the 400 N range 45: 25 is over 3σ below either.
    sectors = sec.sectors_from_config(offline.evaluate.sectors)
    names = [sec.sector_of(p.angle_deg, sectors) for p in a]
    assert all(names.count(s) > 25 for s in ("forward", "left", "backward", "right"))
    lo = t.forces.min
    assert all(
        ((forces >= lo + 100 * k) & (forces < lo + 100 * (k + 1))).sum() > 25 for k in range(4)
    )


def test_online_full_is_the_paper_stream_over_the_full_circle(
    compose_cfg: Callable[..., DictConfig],
) -> None:
    full = compose_cfg("experiment=online", "push=online_full")
    paper = OmegaConf.load(CONF / "push" / "online.yaml")
    assert full.experiment.name == "online" and full.trial.fall_torso_height == 0.85
    d = full.push.directions
    assert d.max - d.min == 360.0
    assert full.push.forces == paper.forces and full.push.duration == paper.duration
    pushes = streams(to_schema(full.push, OnlineProtocolConfig), full.online.phases)
    angles = np.array([p.angle_deg for p in pushes["learn"]]) % 360.0
    # The paper's stream leaves out (225°, 315°); a full circle puts a quarter there (2000
    # pushes: σ ≈ 1 %, so 0.20–0.30 cannot fail by chance).
    assert 0.20 < ((angles >= 225.0) & (angles <= 315.0)).mean() < 0.30
    assert paper.directions.max - paper.directions.min == 270.0
