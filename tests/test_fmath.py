"""The compiled floating-point pieces round as they claim, and the fast state builders."""

from __future__ import annotations

from dataclasses import fields
from fractions import Fraction

import numpy as np
import pytest

from pushrec.backends.base import FootState, RobotState
from pushrec.fmath import fused_multiply_add, matvec3


def _exact_fma(a: float, b: float, c: float) -> float:
    return float(Fraction(a) * Fraction(b) + Fraction(c))


def test_fma_rounds_once() -> None:
    rng = np.random.default_rng(0)
    triples = rng.normal(size=(20_000, 3)) * 10.0 ** rng.integers(-8, 8, size=(20_000, 3))
    for a, b, c in triples:
        assert fused_multiply_add(a, b, c) == _exact_fma(a, b, c)
    # A case where rounding the product first loses the answer: (1 + 2⁻³⁰)² − (1 + 2⁻²⁹).
    x = 1.0 + 2.0**-30
    assert x * x - (1.0 + 2.0**-29) == 0.0
    assert fused_multiply_add(x, x, -(1.0 + 2.0**-29)) == 2.0**-60


def test_matvec3_is_its_fused_formula() -> None:
    rng = np.random.default_rng(1)
    out = np.empty(3)
    for _ in range(2_000):
        r, x = rng.normal(size=(3, 3)), rng.normal(size=3)
        matvec3(r, x, out)
        want = [
            _exact_fma(r[i, 2], x[2], _exact_fma(r[i, 0], x[0], r[i, 1] * x[1])) for i in range(3)
        ]
        assert out.tolist() == want


def _blas_architecture() -> str | None:
    from threadpoolctl import threadpool_info

    infos = [i for i in threadpool_info() if i.get("user_api") == "blas"]
    return infos[0].get("architecture") if infos else None


@pytest.mark.skipif(
    _blas_architecture() != "Haswell",
    reason="matvec3 follows the rounding of OpenBLAS's Haswell dgemv kernel (NumPy's R @ x there)",
)
def test_matvec3_rounds_as_numpy_on_the_blas_it_was_read_from() -> None:
    rng = np.random.default_rng(2)
    out = np.empty(3)
    for _ in range(100_000):
        r = rng.normal(size=(3, 3)) * 10.0 ** rng.integers(-3, 3)
        x = rng.normal(size=3)
        matvec3(r, x, out)
        assert out.tolist() == (r @ x).tolist()


def test_the_fast_builders_set_every_field() -> None:
    """``of`` builds the same objects as the dataclass constructors (a new field needs both)."""
    rng = np.random.default_rng(3)
    foot_values = [rng.normal(size=3), np.eye(3), rng.normal(size=3), rng.normal(size=3), 1.5]
    foot_values.append(rng.normal(size=3))
    foot = FootState.of(*foot_values)
    names = [f.name for f in fields(FootState)]
    assert sorted(vars(foot)) == sorted(names)
    assert all(getattr(foot, n) is v for n, v in zip(names, foot_values, strict=True))
    assert repr(foot) == repr(FootState(*foot_values))

    vec = [rng.normal(size=3) for _ in range(8)]
    state_values: list[object] = [0.25, *vec[:6], np.eye(3), *vec[6:]]  # time … base_ang_vel
    state_values += [rng.normal(size=12), rng.normal(size=12), {"left": foot}, False]
    state = RobotState.of(*state_values)  # type: ignore[arg-type]
    names = [f.name for f in fields(RobotState)]
    assert len(state_values) == len(names)
    assert sorted(vars(state)) == sorted(names)
    assert all(getattr(state, n) is v for n, v in zip(names, state_values, strict=True))
    assert repr(state) == repr(RobotState(*state_values))  # type: ignore[arg-type]
    with pytest.raises(AttributeError):
        state.time = 1.0  # type: ignore[misc]  # still frozen
