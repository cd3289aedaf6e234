"""Film strips of a trial (paper Fig. 1).

Frames at a fixed interval, the push and the step target marked.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pushrec.backends.base import Backend, RobotState
from pushrec.config import FilmstripConfig


class FilmstripRecorder:
    """A trial observer that renders a frame every ``frame_interval`` seconds.

    Args:
        backend: the simulator being run (its ``render`` is used).
        cfg: frame interval, count, size and camera.
        push_start: s, when the push begins (simulation time).
        push_duration: s.
        push_vector: (3,) the push force, N (zero for none).
    """

    def __init__(
        self,
        backend: Backend,
        cfg: FilmstripConfig,
        *,
        push_start: float,
        push_duration: float,
        push_vector: np.ndarray,
    ) -> None:
        self.backend = backend
        self.cfg = cfg
        self.push_start = push_start
        self.push_duration = push_duration
        self.push_vector = np.asarray(push_vector, dtype=float)
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []
        self._next = push_start

    def __call__(self, state: RobotState, target: np.ndarray | None) -> None:
        """Render a frame if one is due."""
        if len(self.frames) >= self.cfg.frames or state.time + 1e-9 < self._next:
            return
        self._next += self.cfg.frame_interval
        markers: list[dict[str, Any]] = []
        in_push = self.push_start <= state.time < self.push_start + self.push_duration + 1e-9
        if in_push and np.linalg.norm(self.push_vector) > 0:
            tip = state.com + np.array([0.0, 0.0, 0.15])
            tail = tip - 0.45 * self.push_vector / np.linalg.norm(self.push_vector)
            markers.append(
                {
                    "kind": "arrow",
                    "from": tail,
                    "to": tip,
                    "width": 0.03,
                    "rgba": (0.9, 0.1, 0.1, 1),
                }
            )
            markers.append(
                {"kind": "sphere", "pos": tail, "size": (0.06, 0, 0), "rgba": (0.9, 0.2, 0.2, 1)}
            )
        if target is not None and np.all(np.isfinite(target)):
            markers.append(
                {
                    "kind": "disc",
                    "pos": (target[0], target[1], 0.002),
                    "size": (0.05, 0.002, 0),
                    "rgba": (0.1, 0.7, 0.2, 0.9),
                }
            )
        cam = self.cfg.camera
        lookat = np.array([state.com[0], state.com[1], cam.lookat_height])
        self.frames.append(
            self.backend.render(
                width=self.cfg.width,
                height=self.cfg.height,
                markers=markers,
                camera={
                    "lookat": lookat,
                    "distance": cam.distance,
                    "azimuth": cam.azimuth,
                    "elevation": cam.elevation,
                },
            )
        )
        self.times.append(state.time - self.push_start)

    def save(self, path: Path, title: str) -> Path:
        """Compose the frames into one PNG, left to right, top to bottom."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        n = len(self.frames)
        if n == 0:
            raise ValueError("no frames were rendered")
        cols = min(self.cfg.columns, n)
        rows = int(np.ceil(n / cols))
        h, w = self.frames[0].shape[:2]
        fig, axes = plt.subplots(
            rows, cols, figsize=(cols * w / 100, rows * h / 100 + 0.4), squeeze=False
        )
        for k, ax in enumerate(axes.ravel()):
            ax.axis("off")
            if k < n:
                ax.imshow(self.frames[k])
                ax.set_title(f"t = {self.times[k]:+.2f} s", fontsize=8)
        fig.suptitle(title, fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        return path
