"""Push protocols: the off-line grids (§IV-B), offset grids, the on-line random streams (§IV-C).

Also the off-line random test set (issue 11), drawn over the test grid's ranges.

All deterministic: the random streams are drawn from ``numpy.random.SeedSequence(seed)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pushrec.config import (
    OfflineProtocolConfig,
    OfflineTestConfig,
    OnlineProtocolConfig,
    PushGridConfig,
    RangeConfig,
)
from pushrec.records import PushSpec


def values(r: RangeConfig) -> np.ndarray:
    """``count`` evenly spaced values from ``min`` to ``max`` inclusive."""
    if r.count < 1:
        raise ValueError(f"a range needs count >= 1, got {r.count}")
    return np.linspace(r.min, r.max, r.count) if r.count > 1 else np.array([r.min])


def push_grid(
    grid: PushGridConfig, *, duration: float, point: tuple[float, float, float]
) -> list[PushSpec]:
    """Forces × directions, force-major; directions evenly over a full turn."""
    if grid.directions < 1:
        raise ValueError(f"a push grid needs directions >= 1, got {grid.directions}")
    angles = grid.first_direction + 360.0 * np.arange(grid.directions) / grid.directions
    return [
        PushSpec(force=float(f), angle_deg=float(a), duration=duration, point=point)
        for f in values(grid.forces)
        for a in angles
    ]


def random_test_pushes(
    test: OfflineTestConfig, *, duration: float, point: tuple[float, float, float]
) -> list[PushSpec]:
    """The random test set: ``test.random.count`` pushes from ``test.random.seed``.

    Forces uniform in [``test.forces.min``, ``test.forces.max``] N, directions uniform over a
    full turn from ``test.first_direction`` (degrees): the ranges of the test grid, so the two
    sets measure the same thing and the random one cannot be tuned to the grid's points.

    Raises:
        ValueError: for fewer than one push.
    """
    r = test.random
    if r.count < 1:
        raise ValueError(f"push.test.random.count needs >= 1 push, got {r.count}")
    rng = np.random.default_rng(np.random.SeedSequence(r.seed))
    forces = rng.uniform(test.forces.min, test.forces.max, r.count)
    angles = test.first_direction + rng.uniform(0.0, 360.0, r.count)
    return [
        PushSpec(force=float(f), angle_deg=float(a), duration=duration, point=point)
        for f, a in zip(forces, angles, strict=True)
    ]


def offset_grid(n: int, span: float) -> np.ndarray:
    """An ``n × n`` grid of step offsets spanning ``±span`` m in x and y, shape (n², 2).

    Raises:
        ValueError: for fewer than one point per axis or a negative span.
    """
    if n < 1 or span < 0:
        raise ValueError(f"offset grid needs n >= 1 and span >= 0, got n={n}, span={span}")
    axis = np.linspace(-span, span, n) if n > 1 else np.zeros(1)
    axis[np.isclose(axis, 0.0, atol=1e-12)] = 0.0  # an exact zero: the LIPM point itself
    gx, gy = np.meshgrid(axis, axis, indexing="xy")
    return np.column_stack([gx.ravel(), gy.ravel()])


def draw_pushes(
    proto: OnlineProtocolConfig, n: int, seed: np.random.SeedSequence
) -> list[PushSpec]:
    """``n`` random pushes: force and direction uniform in their intervals."""
    rng = np.random.default_rng(seed)
    forces = rng.uniform(proto.forces.min, proto.forces.max, n)
    angles = rng.uniform(proto.directions.min, proto.directions.max, n)
    point = (float(proto.point[0]), float(proto.point[1]), float(proto.point[2]))
    return [
        PushSpec(force=float(f), angle_deg=float(a), duration=proto.duration, point=point)
        for f, a in zip(forces, angles, strict=True)
    ]


def streams(proto: OnlineProtocolConfig, phases: Any) -> dict[str, list[PushSpec]]:
    """The pushes of each phase.

    ``post`` repeats ``pre`` (both drawn from one seed, the learning phase from another).
    """
    frozen, learning = np.random.SeedSequence(proto.seed).spawn(2)
    shared = draw_pushes(proto, max(int(phases.pre), int(phases.post)), frozen)
    return {
        "pre": shared[: int(phases.pre)],
        "learn": draw_pushes(proto, int(phases.learn), learning),
        "post": shared[: int(phases.post)],
    }


OFFLINE_SETS = ("train", "test", "test_random")


def offline_pushes(proto: OfflineProtocolConfig, which: str) -> list[PushSpec]:
    """The off-line protocol's pushes: the ``train`` or ``test`` grid or the ``test_random`` set."""
    point = (float(proto.point[0]), float(proto.point[1]), float(proto.point[2]))
    if which == "test_random":
        return random_test_pushes(proto.test, duration=proto.duration, point=point)
    if which not in OFFLINE_SETS:
        raise ValueError(f"off-line push set {which!r}: expected one of {', '.join(OFFLINE_SETS)}")
    grid = proto.train if which == "train" else proto.test
    return push_grid(grid, duration=proto.duration, point=point)
