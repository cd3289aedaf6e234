"""The paper's figures, drawn with matplotlib and saved as PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from pushrec.trial import TrialResult


def capture_grid_figure(
    results: Sequence[TrialResult],
    *,
    lipm_point: np.ndarray,
    decision_com: np.ndarray,
    stance_foot: np.ndarray,
    foot_size: tuple[float, float],
    title: str,
    path: Path,
    position_scale: float = 0.5,
    velocity_scale: float = 0.05,
) -> Path:
    """Fig. 2: the outcome of stepping to every offset of one push's grid.

    Pink circles: capture points. Elsewhere, from each desired step location, a red arrow shows
    the support ankle → CoM vector and a green one the CoM velocity at the
    top of stance, scaled by ``position_scale`` and ``velocity_scale`` (s) so that neighbours'
    arrows stay apart. The black-and-white target is the CoM's ground projection at the (last)
    query, the blue rectangle the stance foot, the cross the LIPM capture point (grid centre).
    """
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    length, width = foot_size
    ax.add_patch(
        Rectangle(
            (stance_foot[0] - length / 2, stance_foot[1] - width / 2),
            length,
            width,
            facecolor="tab:blue",
            alpha=0.6,
            label="stance foot",
        )
    )
    markers = {"fell": "o", "stepped": "s", "timeout": "^", "error": "x"}
    for r in results:
        p = r.desired_step
        if r.outcome == "stopped":
            ax.plot(*p, "o", ms=11, color="hotpink", mec="k", mew=0.5)
            continue
        ax.plot(*p, markers.get(r.outcome, "."), ms=3, color="0.4")
        if np.all(np.isfinite(r.top_of_stance_com)) and np.all(np.isfinite(r.actual_step)):
            rel = (r.top_of_stance_com[:2] - r.actual_step) * position_scale
            vel = r.top_of_stance_com_vel[:2] * velocity_scale
            ax.arrow(*p, *rel, color="red", width=0.002, head_width=0.01, length_includes_head=True)
            ax.arrow(
                *p, *vel, color="green", width=0.002, head_width=0.01, length_includes_head=True
            )
    ax.plot(*decision_com[:2], "o", ms=12, color="k")
    ax.plot(*decision_com[:2], "o", ms=7, color="w")
    ax.plot(*decision_com[:2], "o", ms=3, color="k")
    ax.plot(*lipm_point, "+", ms=14, color="k", mew=1.5)
    ax.plot([], [], "o", color="hotpink", mec="k", label="capture point")
    ax.plot([], [], "-", color="red", label=f"top of stance: ankle → CoM × {position_scale:g}")
    ax.plot([], [], "-", color="green", label=f"top of stance: CoM velocity × {velocity_scale:g} s")
    ax.plot([], [], "+", color="k", label="LIPM capture point")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m, left)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
