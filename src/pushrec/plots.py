"""The paper's figures, drawn with matplotlib and saved as PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from pushrec.evaluation import nearest_to_stopping
from pushrec.records import TrialResult


def _save(fig: Any, path: Path, *, dpi: int = 120, bbox_inches: str | None = None) -> Path:
    """Write ``fig`` to ``path`` as PNG and free it (laid out tightly unless ``bbox_inches``)."""
    if bbox_inches is None:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi, bbox_inches=bbox_inches)
    plt.close(fig)
    return path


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

    Pink circles: capture points at the desired step locations; a black dot joined to each by
    a thin line: where that step actually landed. Elsewhere, from each desired step location, a
    red arrow shows the support ankle → CoM vector and a green one the CoM velocity at the
    top of stance, scaled by ``position_scale`` and ``velocity_scale`` (s) so that neighbours'
    arrows stay apart. The black-and-white target is the CoM's ground projection at the (last)
    query, the blue rectangle the stance foot, the cross the LIPM capture point (grid centre).
    """
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    draw_capture_grid(
        ax,
        results,
        lipm_point=lipm_point,
        decision_com=decision_com,
        stance_foot=stance_foot,
        foot_size=foot_size,
        position_scale=position_scale,
        velocity_scale=velocity_scale,
    )
    ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=7)
    return _save(fig, path)


def draw_capture_grid(
    ax: Any,
    results: Sequence[TrialResult],
    *,
    lipm_point: np.ndarray,
    decision_com: np.ndarray,
    stance_foot: np.ndarray,
    foot_size: tuple[float, float],
    position_scale: float = 0.5,
    velocity_scale: float = 0.05,
    arrows: bool = True,
    failed_steps: bool = False,
    marker_scale: float = 1.0,
) -> None:
    """One capture grid on the axes ``ax`` (see :func:`capture_grid_figure`).

    No title and no legend are drawn, only labelled; ``arrows=False`` leaves out the
    top-of-stance arrows, ``failed_steps=True`` marks where the trials that did not stop
    actually stepped (small red dots); ``marker_scale`` shrinks the markers for small panels.
    """
    ms = marker_scale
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
            ax.plot(*p, "o", ms=11 * ms, color="hotpink", mec="k", mew=0.5)
            if np.all(np.isfinite(r.actual_step)):
                q = r.actual_step
                ax.plot([p[0], q[0]], [p[1], q[1]], "-", color="k", lw=0.6)
                ax.plot(*q, "o", ms=2.5 * max(ms, 0.6), color="k")
            continue
        ax.plot(*p, markers.get(r.outcome, "."), ms=3 * ms, color="0.4")
        if failed_steps and np.all(np.isfinite(r.actual_step)):
            ax.plot(*r.actual_step, ".", ms=2.5 * max(ms, 0.6), color="tab:red", alpha=0.6)
        finite = np.all(np.isfinite(r.top_of_stance_com)) and np.all(np.isfinite(r.actual_step))
        if arrows and finite:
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
    ax.plot([], [], "o", color="hotpink", mec="k", label="capture point (desired step)")
    ax.plot([], [], "o-", ms=2.5, color="k", lw=0.6, label="its actual step")
    if failed_steps:
        ax.plot([], [], ".", ms=5, color="tab:red", label="actual step of a trial that failed")
    if arrows:
        ax.plot([], [], "-", color="red", label=f"top of stance: ankle → CoM × {position_scale:g}")
        ax.plot(
            [], [], "-", color="green", label=f"top of stance: CoM velocity × {velocity_scale:g} s"
        )
    ax.plot([], [], "+", color="k", label="LIPM capture point")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m, left)")
    ax.grid(alpha=0.3)


def stopping_error_map_figure(
    offsets: np.ndarray,
    results: Sequence[TrialResult],
    *,
    title: str,
    path: Path,
    learned: dict[str, Any] | None = None,
) -> Path:
    """One push's stopping error (Eq. 1) over its offset grid, on a log colour scale.

    Each cell is one grid trial at its offset from the LIPM capture point (cm); pink circles
    mark the trials that stopped, crosses those that fell, a white-edged square the least error
    of the grid and the plus the LIPM point itself (zero offset). A cell without a stopping
    stance (a fall before touchdown) is left blank. The map shows where, short of a capture
    region, a step comes nearest to stopping: the evidence for a push no step stops.
    ``learned`` (``name``, ``offset`` m, ``outcome``, ``stopping_error``; None where the trial
    has none) marks a learner's own trial of the push with an orange diamond.
    """
    from matplotlib.colors import LogNorm

    off = np.asarray(offsets, dtype=float) * 100.0  # cm
    xs, ys = np.unique(np.round(off[:, 0], 6)), np.unique(np.round(off[:, 1], 6))
    e = np.full((len(ys), len(xs)), np.nan)
    for (x, y), r in zip(np.round(off, 6), results, strict=True):
        e[np.searchsorted(ys, y), np.searchsorted(xs, x)] = abs(float(r.stopping_error))
    e[~np.isfinite(e)] = np.nan
    finite = e[np.isfinite(e) & (e > 0)]
    vmin = max(float(finite.min()) if finite.size else 1e-4, 1e-6)
    norm = LogNorm(vmin=vmin, vmax=max(float(finite.max()) if finite.size else 1.0, vmin * 10))
    fig, ax = plt.subplots(figsize=(6.4, 5.4))
    im = ax.pcolormesh(
        xs, ys, np.ma.masked_invalid(e), norm=norm, cmap="viridis", shading="nearest"
    )
    for (x, y), r in zip(off, results, strict=True):
        if r.outcome == "stopped":
            ax.plot(x, y, "o", ms=6, color="hotpink", mec="k", mew=0.5)
        elif r.outcome == "fell":
            ax.plot(x, y, "x", ms=4, color="w", mew=0.8)
    if (i := nearest_to_stopping(results)) is not None:
        least = abs(float(results[i].stopping_error))
        ax.plot(*off[i], "s", ms=11, mfc="none", mec="w", mew=1.5)
        ax.plot([], [], "s", mfc="none", mec="k", label=f"least error {least:.3g} J/kg")
    ax.plot(0.0, 0.0, "+", ms=16, color="w", mew=2.0)
    ax.plot([], [], "+", color="k", label="LIPM capture point (zero offset)")
    if learned is not None and learned["offset"] is not None:
        lx, ly = (np.asarray(learned["offset"], dtype=float) * 100.0).tolist()
        e = learned["stopping_error"]
        label = f"{learned['name']}'s offset: {learned['outcome']}" + (
            f", E {e:.3g}" if e is not None else ""
        )
        ax.plot(lx, ly, "D", ms=8, color="tab:orange", mec="k", label=label)
    ax.plot([], [], "o", color="hotpink", mec="k", label="stopped")
    ax.plot([], [], "x", color="k", label="fell")
    ax.set_aspect("equal")
    ax.set_xlabel("offset x (cm, forward)")
    ax.set_ylabel("offset y (cm, left)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=7)
    fig.colorbar(im, ax=ax, label="stopping error E (J/kg)")
    ax.set_title(title, fontsize=10)
    return _save(fig, path, bbox_inches="tight")


def capture_sheet_figure(
    panels: Sequence[dict[str, Any]],
    *,
    foot_size: tuple[float, float],
    columns: int,
    title: str,
    path: Path,
    marker_scale: float = 1.0,
) -> Path:
    """Several capture grids on one sheet, one panel each, on common axes limits.

    Args:
        panels: each with ``results``, ``lipm_point``, ``decision_com`` and ``title``.
        foot_size: (length, width) of the stance foot, m (drawn at the origin).
        columns: panels per row.
        title: the sheet's title.
        path: the PNG to write.
        marker_scale: marker size relative to :func:`capture_grid_figure`'s.
    """
    rows = -(-len(panels) // columns)
    fig, axes = plt.subplots(
        rows, columns, figsize=(3.6 * columns, 3.6 * rows + 0.6), squeeze=False
    )
    points = [np.zeros(2)]
    for pn in panels:
        points += [r.desired_step for r in pn["results"]] + [r.actual_step for r in pn["results"]]
    xy = np.array([p for p in points if np.all(np.isfinite(p))])
    lo, hi = xy.min(axis=0) - 0.05, xy.max(axis=0) + 0.05
    for ax, pn in zip(axes.ravel(), panels, strict=False):
        draw_capture_grid(
            ax,
            pn["results"],
            lipm_point=pn["lipm_point"],
            decision_com=pn["decision_com"],
            stance_foot=np.zeros(2),
            foot_size=foot_size,
            arrows=False,
            failed_steps=True,
            marker_scale=marker_scale,
        )
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_title(pn["title"], fontsize=8)
    for ax in axes.ravel()[len(panels) :]:
        ax.axis("off")
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=7)
    fig.suptitle(title, fontsize=10)
    # Room above the panels for every line of the title (tight_layout leaves the top to it).
    top = 1.0 - 0.2 * (title.count("\n") + 1) / fig.get_figheight()
    fig.tight_layout(rect=(0.0, 0.04, 1.0, top))
    return _save(fig, path, bbox_inches="tight")


def offset_fit_figure(
    theta: np.ndarray,
    offsets: np.ndarray,
    *,
    predicted: np.ndarray,
    curves: tuple[np.ndarray, np.ndarray, np.ndarray] | None,
    outliers: dict[str, np.ndarray] | None,
    title: str,
    path: Path,
) -> Path:
    """Fig. 3: measured offsets against the CoM velocity angle at the decision event.

    The offsets are the capture-region centroids; angle left, magnitude right, with the
    learner's fit.

    Args:
        theta: (n,) CoM velocity angle of each training push, degrees.
        offsets: (n, 2) measured offsets, m.
        predicted: (n, 2) the learner's offsets at the same decision states.
        curves: optional (θ grid, magnitude, angle in degrees) of a curve fit.
        outliers: optional masks ``{"magnitude": …, "angle": …}`` of points the fit dropped.
        title: figure title.
        path: PNG to write.
    """
    ang = np.degrees(np.arctan2(offsets[:, 1], offsets[:, 0]))
    mag = np.hypot(offsets[:, 0], offsets[:, 1])
    p_ang = np.degrees(np.arctan2(predicted[:, 1], predicted[:, 0]))
    p_mag = np.hypot(predicted[:, 0], predicted[:, 1])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, y, py, key, label in (
        (axes[0], ang, p_ang, "angle", "offset angle (deg)"),
        (axes[1], mag, p_mag, "magnitude", "offset magnitude (m)"),
    ):
        out = outliers.get(key) if outliers else None
        inl = np.ones(len(theta), dtype=bool) if out is None else ~out
        ax.plot(theta[inl], y[inl], "o", color="tab:blue", ms=5, label="measured")
        if out is not None and out.any():
            ax.plot(theta[out], y[out], "x", color="tab:red", ms=7, label="outlier (not fitted)")
        ax.plot(theta, py, "+", color="k", ms=7, label="learner at the same states")
        if curves is not None:
            grid, c_mag, c_ang = curves
            yc = np.array(c_ang if key == "angle" else c_mag, dtype=float)
            if key == "angle":  # break the line where the angle wraps at ±180°
                yc[1:][np.abs(np.diff(yc)) > 180.0] = np.nan
            ax.plot(grid, yc, "-", color="tab:orange", label="fit")
        ax.set_xlabel("CoM velocity angle at the decision event (deg)")
        ax.set_ylabel(label)
        ax.set_xlim(-180, 180)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-180, 180)
    axes[1].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def _finite_values(values: dict[str, np.ndarray]) -> np.ndarray:
    """Every finite value of the panels, flat, and a 1 (so that a scale has a top)."""
    return np.concatenate([v[np.isfinite(v)].ravel() for v in values.values()] + [np.ones(1)])


def _push_grid_panels(
    forces: np.ndarray,
    angles: np.ndarray,
    values: dict[str, np.ndarray],
    stops: dict[str, np.ndarray],
    *,
    norm: Any,
    cmap: str,
    label: str,
    panel_titles: dict[str, str],
    title: str,
    path: Path,
    extend: str = "neither",
) -> Path:
    """One (force × direction) colour map per calculator on one scale, stopped pushes dotted."""
    fig, axes = plt.subplots(1, len(values), figsize=(5.5 * len(values), 4), squeeze=False)
    im = None
    for ax, (name, v) in zip(axes[0], values.items(), strict=True):
        im = ax.pcolormesh(
            angles, forces, np.ma.masked_invalid(v), norm=norm, cmap=cmap, shading="nearest"
        )
        fy, ax_ = np.nonzero(stops[name])
        ax.plot(angles[ax_], forces[fy], "o", color="hotpink", mec="k", ms=6, label="stopped")
        ax.set_title(panel_titles[name], fontsize=9)
        ax.set_xlabel("push direction (deg)")
        ax.set_ylabel("push force (N, 0.05 s)")
    assert im is not None
    fig.colorbar(im, ax=axes[0].tolist(), label=label, extend=extend)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path, bbox_inches="tight")


def stopping_error_figure(
    forces: np.ndarray,
    angles: np.ndarray,
    errors: dict[str, np.ndarray],
    stops: dict[str, np.ndarray],
    *,
    title: str,
    path: Path,
) -> Path:
    """Fig. 4: stopping error of every test push, one panel per calculator, one colour scale.

    Args:
        forces: (F,) push magnitudes, N.
        angles: (A,) push directions, degrees.
        errors: panel name → (F, A) stopping error, J/kg (NaN: no stopping stance).
        stops: panel name → (F, A) booleans, pushes that ended in a Stopped State (dots).
        title: figure title.
        path: PNG to write.
    """
    from matplotlib.colors import LogNorm

    finite = _finite_values(errors)
    vmin = max(float(finite[finite > 0].min()) if (finite > 0).any() else 1e-4, 1e-4)
    norm = LogNorm(vmin=vmin, vmax=max(float(finite.max()), vmin * 10))
    titles = {}
    for name, e in errors.items():
        ms = float(np.nanmean(e**2)) if np.isfinite(e).any() else float("nan")
        titles[name] = (
            f"{name}: {int(stops[name].sum())}/{e.size} stopped, mean E² = {ms:.4f} J²/kg²"
        )
    return _push_grid_panels(
        forces, angles, errors, stops, norm=norm, cmap="viridis",
        label="stopping error E (J/kg)", panel_titles=titles, title=title, path=path,
    )  # fmt: skip


def step_error_figure(
    forces: np.ndarray,
    angles: np.ndarray,
    errors: dict[str, np.ndarray],
    stops: dict[str, np.ndarray],
    *,
    tolerance: float,
    title: str,
    path: Path,
    scale_max: float = 0.2,
) -> Path:
    """Desired-to-actual step error of every test push (where the foot did not land as asked).

    Args:
        forces: (F,) push magnitudes, N.
        angles: (A,) push directions, degrees.
        errors: panel name → (F, A) distance from the desired step to the touchdown, m (NaN:
            no touchdown).
        stops: panel name → (F, A) booleans, pushes that ended in a Stopped State (dots).
        tolerance: m; each panel's title counts the pushes that landed farther than this.
        title: figure title.
        path: PNG to write.
        scale_max: m, the top of the colour scale (farther misses get its colour).
    """
    from matplotlib.colors import Normalize

    cm = {name: e * 100.0 for name, e in errors.items()}
    finite = _finite_values(cm)
    top = max(float(finite.max()), 1.0)
    vmax = min(top, scale_max * 100.0)  # a few far misses would wash out the rest
    norm = Normalize(vmin=0.0, vmax=vmax)
    titles = {}
    for name, e in cm.items():
        mean = float(np.nanmean(e)) if np.isfinite(e).any() else float("nan")
        far = int(np.sum(e[np.isfinite(e)] > tolerance * 100.0))
        titles[name] = (
            f"{name}: mean {mean:.1f} cm, {far}/{e.size} beyond {tolerance * 100:g} cm, "
            f"{int(stops[name].sum())} stopped"
        )
    return _push_grid_panels(
        forces, angles, cm, stops, norm=norm, cmap="magma",
        label="step error, desired to actual (cm)", panel_titles=titles, title=title, path=path,
        extend="max" if top > vmax else "neither",
    )  # fmt: skip


def steps_figure(
    forces: np.ndarray,
    angles: np.ndarray,
    outcomes: dict[str, np.ndarray],
    steps: dict[str, np.ndarray],
    *,
    max_steps: int,
    title: str,
    path: Path,
) -> Path:
    """Recovery in up to N steps: how each test push ended and in how many capture steps.

    One (force × direction) panel per calculator: a cell is "stopped in k" (k = 1…N, darker
    green for more steps), ``stepped`` (no Stopped State after N steps, no fall), ``fell`` or
    another outcome (a timeout, an error); its number is the steps taken.

    Args:
        forces: (F,) push magnitudes, N.
        angles: (A,) push directions, degrees.
        outcomes: panel name → (F, A) outcome strings (``""``: no push there).
        steps: panel name → (F, A) capture steps taken.
        max_steps: ``trial.max_steps``.
        title: figure title.
        path: PNG to write.
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    greens = plt.get_cmap("Greens")(np.linspace(0.45, 0.9, max_steps))
    labels = [f"stopped in {k}" for k in range(1, max_steps + 1)] + ["stepped", "fell", "other"]
    colours = [*greens, "tab:orange", "tab:red", "0.6"]
    cmap = ListedColormap(colours)
    norm = BoundaryNorm(np.arange(len(colours) + 1) - 0.5, len(colours))

    def code(outcome: str, k: int) -> float:
        if outcome == "":
            return np.nan
        if outcome == "stopped":
            return float(min(max(k, 1), max_steps) - 1)
        if outcome in ("stepped", "fell"):
            return float(max_steps + (outcome == "fell"))
        return float(max_steps + 2)

    fig, axes = plt.subplots(1, len(outcomes), figsize=(6.5 * len(outcomes), 4.2), squeeze=False)
    im = None
    for ax, (name, out) in zip(axes[0], outcomes.items(), strict=True):
        k = steps[name]
        codes = np.vectorize(code, otypes=[float])(out, k)
        im = ax.pcolormesh(
            angles, forces, np.ma.masked_invalid(codes), cmap=cmap, norm=norm, shading="nearest"
        )
        for i, j in zip(*np.nonzero(np.isfinite(codes)), strict=True):
            ax.text(angles[j], forces[i], str(int(k[i, j])), ha="center", va="center", fontsize=6)
        within = [int(np.sum((out == "stopped") & (k <= n))) for n in range(1, max_steps + 1)]
        ax.set_title(
            f"{name}: stopped within 1/…/{max_steps} {'/'.join(map(str, within))}, "
            f"fell {int(np.sum(out == 'fell'))} of {int(np.isfinite(codes).sum())}",
            fontsize=9,
        )
        ax.set_xlabel("push direction (deg)")
        ax.set_ylabel("push force (N, 0.05 s)")
    assert im is not None
    bar = fig.colorbar(im, ax=axes[0].tolist(), ticks=np.arange(len(colours)))
    bar.ax.set_yticklabels(labels, fontsize=8)
    fig.suptitle(f"{title} (the number: capture steps taken)", fontsize=10)
    return _save(fig, path, bbox_inches="tight")


def running_average(x: np.ndarray, window: int) -> np.ndarray:
    """Forward/reverse running average (the paper's Fig. 5 filter).

    Padded on each side with the mean of the first/last ``window`` samples.
    """
    x = np.asarray(x, dtype=float)
    w = max(1, min(window, len(x)))
    padded = np.concatenate([np.full(w, x[:w].mean()), x, np.full(w, x[-w:].mean())])
    kernel = np.ones(w) / w
    fwd = np.convolve(padded, kernel, mode="same")
    both = np.convolve(fwd[::-1], kernel, mode="same")[::-1]
    return both[w:-w]


def learning_curve_figure(
    success: np.ndarray,
    *,
    boundaries: tuple[int, int],
    window: int,
    running: int,
    title: str,
    path: Path,
) -> Path:
    """Fig. 5: success per trial, averaged, with the learning phase marked.

    ``window``-trial averages and a ``running``-trial forward/reverse running average;
    learning is on between the two dashed lines.

    Args:
        success: (n,) 1 for a Stopped State, 0 otherwise, in trial order.
        boundaries: trial indices where learning starts and stops.
        window: trials per averaged point.
        running: running-average window.
        title: figure title.
        path: PNG to write.
    """
    n = len(success)
    fig, ax = plt.subplots(figsize=(8, 3.8))
    starts = np.arange(0, n, window)
    means = [success[s : s + window].mean() for s in starts]
    ax.plot(starts + window / 2, means, "o", color="tab:blue", label=f"{window}-trial average")
    ax.plot(
        np.arange(n),
        running_average(success, running),
        "-",
        color="tab:orange",
        label=f"{running}-trial running average",
    )
    for b in boundaries:
        ax.axvline(b, color="k", ls="--", lw=1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("trial")
    ax.set_ylabel("success rate")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return _save(fig, path)


def _memory_offsets(
    memory: Any, pts: np.ndarray, weights: list[np.ndarray], chunk: int = 1024
) -> np.ndarray:
    """Offsets (len(weights), networks, points, 2) of each weight set at ``pts`` (Eq. 5).

    Evaluated ``chunk`` points at a time: the full (points × centres) Gaussian basis of the
    figure's grid would take about 1.5 GB.
    """
    w = np.stack(weights, axis=2)  # (networks, centres, shots, 2)
    n_net, n_centres = w.shape[0], w.shape[1]
    w_flat = np.moveaxis(w, 1, 0).reshape(n_centres, -1)  # (centres, networks·shots·2)
    out = np.empty((len(pts), w_flat.shape[1]))
    for s in range(0, len(pts), chunk):
        d2 = ((pts[s : s + chunk, None, :] - memory.centres[None, :, :]) ** 2).sum(axis=2)
        out[s : s + chunk] = np.exp(-d2 / memory.radius**2) @ w_flat
    out = out.reshape(len(pts), n_net, len(weights), 2)
    return np.transpose(out, (2, 1, 0, 3))


def memory_figure(
    memory: Any, shots: dict[int, np.ndarray], *, foot_size: tuple[float, float], path: Path
) -> Path:
    """Fig. 6: offset magnitude over the capture-point plane, per network and snapshot.

    One column per CoM-distance network, one row per snapshot (learning-phase trials), log
    scale from 3 to 30 cm; the support foot (blue) and the network's CoM-distance ring (black).

    Args:
        memory: the RBF memory (its centres, radius, bin width).
        shots: learning-phase trial count → weights (networks, count², 2).
        foot_size: (length, width) of the support foot, m.
        path: PNG to write.
    """
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Circle

    extent = 0.6
    axis = np.linspace(-extent, extent, 121)
    gx, gy = np.meshgrid(axis, axis, indexing="xy")
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    rows, cols = len(shots), memory.networks
    offsets = _memory_offsets(memory, pts, [w for _, w in sorted(shots.items())])
    fig, axes = plt.subplots(rows, cols, figsize=(1.6 * cols, 1.7 * rows + 0.6), squeeze=False)
    norm = LogNorm(vmin=0.03, vmax=0.3)
    im = None
    length, width = foot_size
    for r, count in enumerate(sorted(shots)):
        for k in range(cols):
            ax = axes[r, k]
            off = offsets[r, k]
            mag = np.clip(np.hypot(off[:, 0], off[:, 1]).reshape(gx.shape), 0.03, 0.3)
            im = ax.pcolormesh(axis, axis, mag, norm=norm, cmap="jet", shading="nearest")
            ax.add_patch(
                Rectangle((-length / 2, -width / 2), length, width, color="blue", alpha=0.8)
            )
            for radius in (k * memory.bin_width, (k + 1) * memory.bin_width):
                ax.add_patch(Circle((0, 0), radius, fill=False, color="k", lw=0.8))
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_aspect("equal")
            if r == 0:
                ax.set_title(
                    f"{k * memory.bin_width:.2f}–{(k + 1) * memory.bin_width:.2f} m", fontsize=7
                )
            if k == 0:
                ax.set_ylabel(f"after {count}", fontsize=8)
    assert im is not None
    fig.colorbar(im, ax=axes.ravel().tolist(), label="offset magnitude (m)", shrink=0.8)
    fig.suptitle(
        "RBF memory: LIPM capture point (x, y) relative to the support foot, ±0.6 m", fontsize=9
    )
    return _save(fig, path, dpi=110, bbox_inches="tight")


def capture_bound_figure(
    angles: np.ndarray,
    delta_v: np.ndarray,
    stops: dict[str, np.ndarray],
    *,
    bound_angles: np.ndarray,
    bounds: dict[int, np.ndarray],
    title: str,
    path: Path,
) -> Path:
    """Stopped / not stopped per test push on axes of direction and Δv, with the LIPM bounds.

    Args:
        angles: (P,) push directions, degrees in [0, 360).
        delta_v: (P,) velocity change of each push, J/m, m/s.
        stops: panel name → (P,) booleans, pushes that ended in a Stopped State.
        bound_angles: (B,) directions of the bound curves, degrees.
        bounds: N → (B,) the largest Δv the LIPM stops in N steps, m/s.
        title: figure title.
        path: PNG to write.
    """
    styles = {1: "-", 2: "--", 3: ":"}
    top = max(float(np.max(delta_v)), *(float(np.max(b)) for b in bounds.values())) * 1.08
    fig, axes = plt.subplots(1, len(stops), figsize=(5.8 * len(stops), 4.2), squeeze=False)
    for ax, (name, stop) in zip(axes[0], stops.items(), strict=True):
        stop = np.asarray(stop, dtype=bool)
        ax.plot(angles[stop], delta_v[stop], "o", color="tab:green", mec="k", ms=6, label="stopped")
        ax.plot(angles[~stop], delta_v[~stop], "x", color="tab:red", ms=6, label="not stopped")
        for n, b in bounds.items():
            label = f"LIPM {n}-step bound"
            ax.plot(bound_angles, b, styles.get(n, "-."), color="k", lw=1.2, label=label)
        ax.set_xlim(0, 360)
        ax.set_ylim(0, top)
        ax.set_xticks(np.arange(0, 361, 45))
        ax.set_xlabel("push direction (deg; 90 = to the left, 270 = to the right)")
        ax.set_ylabel("Δv = J/m (m/s)")
        ax.set_title(f"{name}: {int(stop.sum())}/{stop.size} stopped", fontsize=9)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return _save(fig, path, bbox_inches="tight")


def margin_calibration_figure(
    sets: dict[str, tuple[dict[str, list[float]] | None, float, int]],
    *,
    p: np.ndarray,
    stopped: np.ndarray,
    title: str,
    path: Path,
) -> Path:
    """Reliability diagram of the capturability margin, and its probabilities by outcome.

    Args:
        sets: name → (calibration curve ``{"predicted", "observed"}`` or None, AUC, n).
        p: (P,) predicted P(one step stops) per test push (NaN: no decision state).
        stopped: (P,) whether one step stopped the push.
        title: figure title.
        path: PNG to write.
    """
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    ax.plot([0, 1], [0, 1], ":", color="0.5", lw=1, label="perfectly calibrated")
    for (name, (curve, auc, n)), style in zip(sets.items(), ("o-", "s--"), strict=False):
        if curve is None:
            continue
        label = f"{name} (n = {n}, AUC {auc:.3f})"
        ax.plot(curve["predicted"], curve["observed"], style, ms=5, label=label)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("predicted P(one step stops)")
    ax.set_ylabel("observed fraction stopped in one step")
    ax.set_title("calibration (bins of predicted probability)", fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ok = np.isfinite(p)
    y = np.asarray(stopped, dtype=bool)
    edges = np.linspace(0, 1, 21)
    bx.hist(p[ok & y], bins=edges, alpha=0.7, color="tab:green", label="stopped in one step")
    bx.hist(p[ok & ~y], bins=edges, alpha=0.7, color="tab:red", label="not stopped in one step")
    bx.set_xlabel("predicted P(one step stops)")
    bx.set_ylabel("test pushes")
    bx.set_title("predicted probability by outcome", fontsize=9)
    bx.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path, dpi=110)


def online_outcomes_figure(
    pushes: Sequence[Any],
    pre: Sequence[TrialResult],
    post: Sequence[TrialResult],
    *,
    title: str,
    path: Path,
) -> Path:
    """Where on-line learning helped and where it hurt: the frozen phases' pushes, seen from above.

    Three polar panels over the same pushes (direction: 0° forward, up; 90°, the robot's
    left, to the left; radius: force, N): the outcome before learning, after learning, and
    the change (gained: stopped only after; lost: stopped only before).

    Args:
        pushes: the pre phase's pushes (the post phase repeats them), with ``force`` and
            ``angle_deg``.
        pre: their results before learning.
        post: their results after learning.
        title: figure title.
        path: PNG to write.
    """
    theta = np.radians([float(p.angle_deg) for p in pushes])
    force = np.array([float(p.force) for p in pushes])
    before = np.array([r.outcome for r in pre], dtype=object)
    after = np.array([r.outcome for r in post], dtype=object)
    styles = {
        "stopped": ("o", "tab:green", 10),
        "stepped": ("s", "tab:orange", 12),
        "fell": ("x", "tab:red", 16),
    }
    fig, axes = plt.subplots(1, 3, figsize=(14, 5), subplot_kw={"projection": "polar"})
    for ax, outcome, name in ((axes[0], before, "before"), (axes[1], after, "after")):
        for kind, (marker, colour, size) in styles.items():
            m = outcome == kind
            ax.scatter(theta[m], force[m], s=size, marker=marker, c=colour, label=kind, lw=0.8)
        other = ~np.isin(outcome, list(styles))
        if other.any():  # a timeout (or an error)
            ax.scatter(theta[other], force[other], s=12, marker="^", c="k", label="other")
        rate = float(np.mean(outcome == "stopped")) if len(outcome) else float("nan")
        ax.set_title(f"{name} learning: {100 * rate:.1f} % stopped", fontsize=10)
    ok_before, ok_after = before == "stopped", after == "stopped"
    groups = (
        (ok_before & ok_after, "o", "0.8", 8, "stopped both"),
        (~ok_before & ~ok_after, "x", "0.55", 12, "failed both"),
        (~ok_before & ok_after, "^", "tab:green", 22, "gained"),
        (ok_before & ~ok_after, "v", "tab:red", 22, "lost"),
    )
    for m, marker, colour, size, label in groups:
        axes[2].scatter(
            theta[m], force[m], s=size, marker=marker, c=colour, lw=0.8,
            label=f"{label} ({int(m.sum())})",
        )  # fmt: skip
    axes[2].set_title("change", fontsize=10)
    top = float(force.max()) if len(force) else 1.0
    for ax in axes:
        ax.set_theta_zero_location("N")  # forward up; counter-clockwise: left to the left
        ax.set_ylim(0.0, top * 1.05)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=2)
    fig.suptitle(f"{title} (direction: 0° forward, 90° left; radius: force, N)", fontsize=11)
    return _save(fig, path, bbox_inches="tight")
