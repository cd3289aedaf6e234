"""Push protocols and offset grids (the paper's §IV-B grids)."""

from __future__ import annotations

import numpy as np


def offset_grid(n: int, span: float) -> np.ndarray:
    """An ``n × n`` grid of step offsets spanning ``±span`` m in x and y, shape (n², 2).

    Raises:
        ValueError: for fewer than one point per axis or a negative span.
    """
    if n < 1 or span < 0:
        raise ValueError(f"offset grid needs n >= 1 and span >= 0, got n={n}, span={span}")
    axis = np.linspace(-span, span, n) if n > 1 else np.zeros(1)
    gx, gy = np.meshgrid(axis, axis, indexing="xy")
    return np.column_stack([gx.ravel(), gy.ravel()])


def centre_out(offsets: np.ndarray) -> np.ndarray:
    """The offsets ordered by distance from zero (ties keep grid order).

    The search order for a capture point near the LIPM point.
    """
    d = np.linalg.norm(offsets, axis=1)
    return offsets[np.argsort(d, kind="stable")]
