"""Floating-point building blocks for compiled kernels, rounded as the NumPy they replace.

A kernel that takes over a NumPy expression must round exactly as it did, or every result
after it changes. Two pieces for that:

- :func:`fma`, the fused multiply-add ``a·b + c`` with one rounding (LLVM's ``llvm.fma``
  intrinsic: the CPU's instruction, or libm's exact ``fma`` where there is none);
- :func:`matvec3`, a 3 × 3 matrix times a 3-vector in the order of the dgemv kernel NumPy's
  ``R @ x`` reaches through OpenBLAS on x86-64 with FMA (``y_i = r_i2·x_2 + (r_i0·x_0 +
  r_i1·x_1)``, each ``+`` fused with the product before it). A BLAS with another kernel may
  round ``R @ x`` differently; this function always rounds the same way.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def fma(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
    """``a·b + c`` rounded once (compiled code only)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@njit(cache=True)
def fused_multiply_add(a: float, b: float, c: float) -> float:
    """:func:`fma` callable from Python (for tests and checks)."""
    return fma(a, b, c)


@njit(cache=True)
def matvec3(r: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """``out = r @ x`` for a (3, 3) ``r``, rounded as NumPy's (see the module docstring)."""
    for i in range(3):
        out[i] = fma(r[i, 2], x[2], fma(r[i, 0], x[0], r[i, 1] * x[1]))
