"""Markers drawn into a rendered image, and captions: pixels only, never the simulated world.

A simulator whose renderer cannot add shapes to its scene (PyBullet's software renderer) gets
the markers of :mod:`pushrec.filmstrip` (arrows, spheres, floor discs) projected into the
image with the camera's own view and projection matrices (OpenGL convention, column-major as
PyBullet returns them). A floor disc is drawn only where the image shows the floor (the
renderer's segmentation mask), so a foot standing on it hides it, as in MuJoCo's pictures.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

DISC_SEGMENTS = 48  # polygon corners of a projected floor disc
ARROW_HEAD = (0.22, 2.6)  # head length as a fraction of the arrow, head width / shaft width


class Projection:
    """World points to pixels through a camera's 4 × 4 view and projection matrices.

    Args:
        view: 16 numbers, column-major (OpenGL), world → eye.
        proj: 16 numbers, column-major, eye → clip.
        width: image width, px.
        height: image height, px.
    """

    def __init__(self, view: Sequence[float], proj: Sequence[float], width: int, height: int):
        self.m = (
            np.asarray(proj, dtype=float).reshape(4, 4).T
            @ np.asarray(view, dtype=float).reshape(4, 4).T
        )
        self.width, self.height = width, height
        self.focal = float(np.asarray(proj, dtype=float)[5]) * height / 2  # px per unit at depth 1

    def __call__(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (n, 2) and depths (n,) of world points (n, 3); depth ≤ 0: behind the camera."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        clip = np.c_[p, np.ones(len(p))] @ self.m.T
        w = clip[:, 3]
        safe = np.where(np.abs(w) > 1e-9, w, 1e-9)
        px = (clip[:, 0] / safe + 1.0) * 0.5 * self.width
        py = (1.0 - clip[:, 1] / safe) * 0.5 * self.height
        return np.c_[px, py], w

    def size(self, metres: float, depth: float) -> float:
        """Pixels spanned by a length seen face-on at a depth (m)."""
        return metres * self.focal / max(depth, 1e-6)


def _rgba(value: Any) -> tuple[int, int, int, int]:
    r, g, b, a = (float(x) for x in value)
    return (round(255 * r), round(255 * g), round(255 * b), round(255 * a))


def draw_markers(
    image: np.ndarray,
    markers: list[dict[str, Any]],
    projection: Projection,
    *,
    floor: np.ndarray | None = None,
) -> np.ndarray:
    """Draw markers into an RGB image (a new array; ``image`` is not changed).

    Args:
        image: (h, w, 3) uint8.
        markers: dicts as the film strip builds them: ``kind`` ``arrow`` (``from``, ``to``,
            ``width`` m), ``sphere`` (``pos``, ``size[0]`` radius m) or ``disc`` (``pos`` on
            the floor, ``size[0]`` radius m); ``rgba`` in [0, 1].
        projection: the camera that rendered ``image``.
        floor: (h, w) bool, the pixels that show the floor (discs are drawn only there).
    """
    base = Image.fromarray(np.ascontiguousarray(image[:, :, :3])).convert("RGBA")
    for mk in sorted(markers, key=lambda m: m["kind"] != "disc"):  # floor first
        layer = Image.new("RGBA", base.size, (0, 0, 0, 0))
        pen = ImageDraw.Draw(layer)
        colour = _rgba(mk["rgba"])
        if mk["kind"] == "disc":
            centre = np.asarray(mk["pos"], dtype=float)
            a = np.linspace(0.0, 2 * np.pi, DISC_SEGMENTS, endpoint=False)
            r = float(np.asarray(mk["size"], dtype=float)[0])
            ring = centre + r * np.c_[np.cos(a), np.sin(a), np.zeros_like(a)]
            px, depth = projection(ring)
            if np.any(depth <= 0):
                continue
            pen.polygon([tuple(p) for p in px], fill=colour)
            if floor is not None:
                alpha = np.asarray(layer)[:, :, 3] * floor
                layer.putalpha(Image.fromarray(alpha.astype(np.uint8)))
        elif mk["kind"] == "sphere":
            (c,), (depth,) = projection(np.asarray(mk["pos"], dtype=float)[None])
            if depth <= 0:
                continue
            r = projection.size(float(np.asarray(mk["size"], dtype=float)[0]), depth)
            pen.ellipse([c[0] - r, c[1] - r, c[0] + r, c[1] + r], fill=colour)
        elif mk["kind"] == "arrow":
            ends = np.array([mk["from"], mk["to"]], dtype=float)
            px, depth = projection(ends)
            if np.any(depth <= 0):
                continue
            shaft = max(projection.size(float(mk["width"]), float(depth.mean())), 1.0)
            d = px[1] - px[0]
            length = float(np.hypot(*d))
            if length < 1.0:
                continue
            u, n = d / length, np.array([-d[1], d[0]]) / length
            head_len = ARROW_HEAD[0] * length
            neck = px[1] - head_len * u
            pen.line([tuple(px[0]), tuple(neck)], fill=colour, width=round(shaft))
            half = ARROW_HEAD[1] * shaft / 2
            pen.polygon([tuple(px[1]), tuple(neck + half * n), tuple(neck - half * n)], fill=colour)
        else:
            raise ValueError(f"marker kind {mk['kind']!r}; expected arrow, sphere or disc")
        base = Image.alpha_composite(base, layer)
    return np.asarray(base.convert("RGB")).copy()


def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Matplotlib's DejaVu Sans (it has Δ, ×, °), else Pillow's default font."""
    from matplotlib import font_manager

    try:
        return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)
    except OSError:
        return ImageFont.load_default(size=size)


def caption(image: np.ndarray, lines: Sequence[str], *, size: int = 16) -> np.ndarray:
    """Write lines of text in the image's top-left corner on a light band (a new array)."""
    img = Image.fromarray(np.ascontiguousarray(image[:, :, :3])).convert("RGBA")
    layer = Image.new("RGBA", img.size, (0, 0, 0, 0))
    pen = ImageDraw.Draw(layer)
    font = _font(size)
    y = 4
    for text in lines:
        box = pen.textbbox((6, y), text, font=font)
        pen.rectangle([box[0] - 3, box[1] - 2, box[2] + 3, box[3] + 2], fill=(255, 255, 255, 170))
        pen.text((6, y), text, font=font, fill=(20, 20, 20, 255))
        y = box[3] + 5
    return np.asarray(Image.alpha_composite(img, layer).convert("RGB")).copy()
