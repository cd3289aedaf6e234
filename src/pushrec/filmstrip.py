"""Film strips of a trial (paper Fig. 1): frames at a fixed interval, the push and targets marked.

:class:`Scene` says what is drawn in a frame (the push arrow while the push acts, the live step
target, fixed floor points such as the LIPM capture point) and where the camera looks; the
film strip here and the video of :mod:`pushrec.video` both draw through it, with the
backend's ``render`` (which never touches the physics).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from pushrec.backends.base import Backend, RobotState
from pushrec.config import CameraConfig, ConfigError, FilmstripConfig, to_schema
from pushrec.records import PushSpec
from pushrec.trial import Simulation

PUSH_RGBA = (0.9, 0.1, 0.1, 1.0)
TARGET_RGBA = (0.1, 0.7, 0.2, 0.9)  # the step target (live, or the learned one in Fig. 1)
LIPM_RGBA = (0.15, 0.35, 0.95, 0.9)  # the LIPM capture point
DISC_RADIUS = 0.05  # m, a point drawn on the floor
ARROW_LENGTH = 0.45  # m
ARROW_LIFT = 0.15  # m, the arrow's tip above the CoM


def whole_periods(value: float, period: float, key: str) -> int:
    """``value`` as a whole number (≥ 1) of control periods, or a ValueError naming ``key``."""
    n = round(value / period)
    if n < 1 or abs(n * period - value) > 1e-9:
        raise ValueError(
            f"{key}={value:g} s is not a whole number of control periods ({period:g} s); "
            f"frames fall on control ticks: use a multiple of {period:g} s"
        )
    return n


@dataclass(frozen=True)
class FloorPoint:
    """A point drawn on the floor as a disc from ``since`` (trial time, s) on."""

    xy: np.ndarray  # (2,) world, m
    rgba: tuple[float, float, float, float]
    since: float = 0.0


class Scene:
    """The markers and the camera of one trial's pictures.

    Args:
        camera: the free camera (follows the CoM).
        t0: simulation time at which the trial starts, s.
        push_start: s after ``t0``.
        push_duration: s.
        push_vector: (3,) the push force, N (zero for none).
        live_target: draw the step target the controller is heading for, as it changes.
        floor_points: fixed points drawn on the floor.
    """

    def __init__(
        self,
        camera: CameraConfig,
        *,
        t0: float,
        push_start: float,
        push_duration: float,
        push_vector: np.ndarray,
        live_target: bool = True,
        floor_points: tuple[FloorPoint, ...] = (),
    ) -> None:
        self.cam = camera
        self.t0 = t0
        self.push_start = push_start
        self.push_duration = push_duration
        self.push_vector = np.asarray(push_vector, dtype=float)
        self.live_target = live_target
        self.floor_points = floor_points

    def markers(self, state: RobotState, target: np.ndarray | None) -> list[dict[str, Any]]:
        """Shapes to draw at this instant (marker dicts of ``Backend.render``)."""
        out: list[dict[str, Any]] = []
        t = state.time - self.t0
        force = float(np.linalg.norm(self.push_vector))
        if self.push_start <= t < self.push_start + self.push_duration + 1e-9 and force > 0:
            tip = state.com + np.array([0.0, 0.0, ARROW_LIFT])
            tail = tip - ARROW_LENGTH * self.push_vector / force
            out.append({"kind": "arrow", "from": tail, "to": tip, "width": 0.03, "rgba": PUSH_RGBA})
            out.append({"kind": "sphere", "pos": tail, "size": (0.06, 0, 0), "rgba": PUSH_RGBA})
        for p in self.floor_points:
            if t + 1e-9 >= p.since and np.all(np.isfinite(p.xy)):
                out.append(_disc(p.xy, p.rgba))
        if self.live_target and target is not None and np.all(np.isfinite(target)):
            out.append(_disc(target, TARGET_RGBA))
        return out

    def camera(self, state: RobotState) -> dict[str, Any]:
        """The free camera, looking at the CoM."""
        return {
            "lookat": np.array([state.com[0], state.com[1], self.cam.lookat_height]),
            "distance": self.cam.distance,
            "azimuth": self.cam.azimuth,
            "elevation": self.cam.elevation,
        }


def _disc(xy: np.ndarray, rgba: tuple[float, ...]) -> dict[str, Any]:
    return {
        "kind": "disc",
        "pos": (float(xy[0]), float(xy[1]), 0.002),
        "size": (DISC_RADIUS, 0.002, 0),
        "rgba": rgba,
    }


class FilmstripRecorder:
    """A trial observer that renders ``cfg.frames`` frames, ``cfg.frame_interval`` s apart.

    The first frame is at the start of the push. Frames fall on control ticks, so the interval
    must be a whole number of control periods.

    Args:
        backend: the simulator being run (its ``render`` is used).
        cfg: frame interval, count, size and camera.
        scene: what is drawn.
        control_period: s between control ticks.
    """

    def __init__(
        self, backend: Backend, cfg: FilmstripConfig, scene: Scene, *, control_period: float
    ) -> None:
        self.backend = backend
        self.cfg = cfg
        self.scene = scene
        self.period = control_period
        self.every = whole_periods(cfg.frame_interval, control_period, "filmstrip.frame_interval")
        if cfg.frames < 1:
            raise ValueError(f"filmstrip.frames={cfg.frames}; expected at least 1")
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []  # s after the push starts

    def __call__(self, state: RobotState, target: np.ndarray | None) -> None:
        """Render a frame if one is due at this control tick."""
        tick = round((state.time - self.scene.t0 - self.scene.push_start) / self.period)
        if tick < 0 or tick % self.every or tick // self.every < len(self.frames):
            return
        if len(self.frames) >= self.cfg.frames:
            return
        self.frames.append(
            self.backend.render(
                width=self.cfg.width,
                height=self.cfg.height,
                markers=self.scene.markers(state, target),
                camera=self.scene.camera(state),
            )
        )
        self.times.append(tick * self.period)

    def shortfall(self, end_time: float, outcome: str) -> str | None:
        """Why fewer frames than asked were drawn (``end_time``: trial time, s), or None."""
        n, want = len(self.frames), self.cfg.frames
        if n >= want:
            return None
        after = end_time - self.scene.push_start
        return (
            f"film strip: {n} of filmstrip.frames={want} frames: the trial ended ({outcome}) "
            f"{after:.2f} s after the push started, before frame {n + 1} at "
            f"{n * self.cfg.frame_interval:.2f} s (filmstrip.frame_interval="
            f"{self.cfg.frame_interval:g} s); ask for fewer frames or a shorter interval"
        )

    def save(self, path: Path, title: str) -> Path:
        """Compose the frames into one PNG, left to right, top to bottom."""
        return save_strips([(self, "")], path, title=title)


def save_strips(
    strips: list[tuple[FilmstripRecorder, str]], path: Path, *, title: str, columns: int = 0
) -> Path:
    """Several film strips one above the other in one PNG, each under its own heading.

    Args:
        strips: (recorder, heading) pairs.
        path: the PNG to write.
        title: the figure's title.
        columns: frames per row (0: each recorder's ``filmstrip.columns``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if any(len(r.frames) == 0 for r, _ in strips):
        raise ValueError("no frames were rendered")
    cols = [min(columns or r.cfg.columns, len(r.frames)) for r, _ in strips]
    rows = [int(np.ceil(len(r.frames) / c)) for (r, _), c in zip(strips, cols, strict=True)]
    h, w = strips[0][0].frames[0].shape[:2]
    heading = 0.35 if any(head for _, head in strips) else 0.0
    cell = (w / 100 + 0.06, h / 100 + 0.24)  # in: a frame, its gap and its time label
    heights = [n * cell[1] + heading for n in rows]
    top = 0.5  # in, the figure's title
    fig = plt.figure(figsize=(max(cols) * cell[0], sum(heights) + top))
    subs = np.atleast_1d(fig.subfigures(len(strips) + 1, 1, height_ratios=[top, *heights]))[1:]
    for sub, (rec, head), c, n, height in zip(subs, strips, cols, rows, heights, strict=True):
        axes = np.atleast_1d(sub.subplots(n, c, squeeze=False)).ravel()
        sub.subplots_adjust(
            left=0.005,
            right=0.995,
            bottom=0.005,
            top=1 - heading / height,
            wspace=0.04,
            hspace=0.12,
        )
        for k, ax in enumerate(axes):
            ax.axis("off")
            if k < len(rec.frames):
                ax.imshow(rec.frames[k])
                ax.set_title(f"t = {rec.times[k]:+.2f} s", fontsize=8)
        if head:
            sub.suptitle(head, fontsize=10, x=0.005, ha="left", y=1 - 0.05 / height, va="top")
    fig.suptitle(title, fontsize=11, y=1 - 0.12 / (sum(heights) + top), va="top")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


RENDER_MODES = ("none", "filmstrip", "video")


def render_mode(value: Any) -> str:
    """``render``: false → ``none``, true → ``filmstrip``, ``video`` → ``video``."""
    if isinstance(value, bool):
        return "filmstrip" if value else "none"
    if isinstance(value, str) and value.lower() in ("false", "true", "video"):
        return {"false": "none", "true": "filmstrip", "video": "video"}[value.lower()]
    raise ConfigError(f"render={value!r}; expected false, true (a film strip) or video")


def scene_of(sim: Simulation, cfg: DictConfig, push: PushSpec, **kw: Any) -> Scene:
    """The pictures' scene of one trial of ``sim`` (``kw``: live target, floor points)."""
    return Scene(
        to_schema(cfg.filmstrip, FilmstripConfig).camera,
        t0=sim.t0,
        push_start=float(cfg.trial.push_start),
        push_duration=push.duration,
        push_vector=push.vector if push.force > 0 else np.zeros(3),
        **kw,
    )
