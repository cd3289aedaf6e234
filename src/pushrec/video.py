"""The video of a trial (``render=video``): ``trial.mp4``, real time, then the push slowed down.

The real-time part has a frame every ``1/video.fps`` s of trial time from the start of the
trial; the slow-motion part a frame every ``1/(video.fps · video.slow_motion)`` s over
``video.slow_duration`` s from ``video.slow_start`` s after the push starts, played at the
same frame rate. Frames fall on control ticks and are drawn through the film strip's
:class:`~pushrec.filmstrip.Scene` (push arrow, step target); each frame carries a caption.
Encoded as H.264 by the ``ffmpeg`` that ``imageio-ffmpeg`` ships.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pushrec.backends import overlay
from pushrec.backends.base import Backend, RobotState
from pushrec.config import VideoConfig
from pushrec.filmstrip import Scene, whole_periods

BLOCK = 16  # px: the encoder's macro block; frame sides must be multiples of it


class VideoRecorder:
    """A trial observer that renders the frames of both parts of the video.

    Args:
        backend: the simulator being run (its ``render`` is used).
        cfg: frame rate, slow-motion factor and window, frame size.
        scene: what is drawn (and the camera).
        control_period: s between control ticks.
    """

    def __init__(
        self, backend: Backend, cfg: VideoConfig, scene: Scene, *, control_period: float
    ) -> None:
        for key in ("width", "height"):
            value = getattr(cfg, key)
            if value < BLOCK or value % BLOCK:
                raise ValueError(f"video.{key}={value}; expected a multiple of {BLOCK} px")
        if cfg.slow_motion < 1:
            raise ValueError(f"video.slow_motion={cfg.slow_motion}; expected at least 1")
        self.backend = backend
        self.cfg = cfg
        self.scene = scene
        self.period = control_period
        self.real_every = whole_periods(1.0 / cfg.fps, control_period, "1/video.fps")
        self.slow_every = whole_periods(
            1.0 / (cfg.fps * cfg.slow_motion), control_period, "1/(video.fps·video.slow_motion)"
        )
        start = scene.push_start + cfg.slow_start
        self.slow_ticks = (
            round(start / control_period),
            round((start + cfg.slow_duration) / control_period),
        )
        self.real: list[tuple[float, np.ndarray]] = []  # (trial time s, frame)
        self.slow: list[tuple[float, np.ndarray]] = []

    def __call__(self, state: RobotState, target: np.ndarray | None) -> None:
        """Render a frame if either part wants one at this control tick."""
        tick = round((state.time - self.scene.t0) / self.period)
        lo, hi = self.slow_ticks
        real = tick % self.real_every == 0
        slow = lo <= tick < hi and (tick - lo) % self.slow_every == 0
        if not (real or slow):
            return
        frame = self.backend.render(
            width=self.cfg.width,
            height=self.cfg.height,
            markers=self.scene.markers(state, target),
            camera=self.scene.camera(state),
        )
        t = tick * self.period
        if real:
            self.real.append((t, frame))
        if slow:
            self.slow.append((t, frame))

    @property
    def frame_count(self) -> int:
        """Frames in the file: the real-time part and the slow-motion part."""
        return len(self.real) + len(self.slow)

    def save(self, path: Path, title: list[str]) -> Path:
        """Encode both parts, captioned (``title``: lines), into one MP4 (H.264, ``video.fps``)."""
        import imageio.v2 as imageio

        if not self.real:
            raise ValueError("no video frames were rendered")
        push = self.scene.push_start
        parts = [("real time", self.real), (f"slow motion ×{self.cfg.slow_motion}", self.slow)]
        with imageio.get_writer(
            path,
            format="FFMPEG",  # type: ignore[arg-type]
            fps=self.cfg.fps,
            codec="libx264",
            pixelformat="yuv420p",
            macro_block_size=BLOCK,
            ffmpeg_log_level="error",
        ) as writer:
            for name, frames in parts:
                for t, frame in frames:
                    lines = [*title, f"{name}   t = {t - push:+.2f} s from the push"]
                    writer.append_data(overlay.caption(frame, lines))  # type: ignore[attr-defined]
        return path
