"""Test reports per push-direction sector and force band (issue 11).

The sectors and bands come from ``evaluate.sectors`` and ``evaluate.force_bands``. A sector is
the closed arc from ``start`` counter-clockwise to ``end`` (degrees from the forward axis, 90°
pushes the robot to its left); a direction on an edge between two sectors goes to the one
listed first, and the sectors must cover the circle without overlapping. A force band is
[``min``, ``max``] N, inclusive; a push may lie in several bands or in none.

Per sector (and band) and per calculator (``lipm``, ``learned``, ``oracle``) the report gives
the pushes ``n``, how many ``stopped``, the mean and the median of E² (J²/kg², E the stopping
error of Eq. 1; pushes without a stopping stance left out, as in the whole-set numbers) and,
where the calculator has one, the mean desired-to-actual step error (m).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pushrec.config import ConfigError
from pushrec.evaluation import step_errors
from pushrec.records import PushSpec, TrialResult

# Directions within this many degrees of an edge count as on it (float round-off of a grid's
# 360·k/n, not a protocol number).
EDGE_TOLERANCE_DEG = 1e-9


@dataclass(frozen=True)
class Sector:
    """The closed arc of push directions from ``start`` counter-clockwise to ``end``, degrees."""

    name: str
    start: float
    end: float

    @property
    def width(self) -> float:
        """The arc's width, degrees, in (0, 360]."""
        w = (self.end - self.start) % 360.0
        return 360.0 if w == 0.0 else w

    def contains(self, angle_deg: float) -> bool:
        """Whether the direction ``angle_deg`` (any turn) lies on the arc, edges included."""
        rel = (angle_deg - self.start) % 360.0
        return rel <= self.width + EDGE_TOLERANCE_DEG or rel >= 360.0 - EDGE_TOLERANCE_DEG


@dataclass(frozen=True)
class ForceBand:
    """Push forces in [``min``, ``max``] N."""

    name: str
    min: float
    max: float

    def contains(self, force: float) -> bool:
        """Whether ``force`` (N) lies in the band, ends included."""
        return self.min <= force <= self.max


def sectors_from_config(node: Any) -> list[Sector]:
    """The sectors of ``evaluate.sectors``, checked to cover the circle without overlap.

    Raises:
        ConfigError: for no sectors, a repeated name, a width of zero or 360° among several,
            or sectors that leave a gap or overlap (naming the direction where they do).
    """
    out = [Sector(str(s.name), float(s.start), float(s.end)) for s in node]
    if not out:
        raise ConfigError("evaluate.sectors=[]: expected sectors that cover the circle")
    names = [s.name for s in out]
    if len(set(names)) != len(names):
        raise ConfigError(f"evaluate.sectors: names {names}: expected each name once")
    # Every elementary arc between two consecutive edges must lie in exactly one sector.
    edges = sorted({s.start % 360.0 for s in out} | {s.end % 360.0 for s in out})
    for a, b in zip(edges, [*edges[1:], edges[0] + 360.0], strict=True):
        mid = (a + b) / 2.0
        inside = [s.name for s in out if s.contains(mid)]
        if len(inside) != 1:
            what = "no sector" if not inside else f"{len(inside)} sectors ({', '.join(inside)})"
            raise ConfigError(
                f"evaluate.sectors: the direction {mid % 360.0:g}° lies in {what}: expected "
                "closed arcs {name, start, end} (degrees, counter-clockwise) that cover the "
                "circle without overlapping"
            )
    return out


def force_bands_from_config(node: Any) -> list[ForceBand]:
    """The bands of ``evaluate.force_bands``.

    Raises:
        ConfigError: for a repeated name or a band with ``min > max``.
    """
    out = [ForceBand(str(b.name), float(b.min), float(b.max)) for b in node]
    names = [b.name for b in out]
    if len(set(names)) != len(names):
        raise ConfigError(f"evaluate.force_bands: names {names}: expected each name once")
    for b in out:
        if not b.min <= b.max:
            raise ConfigError(
                f"evaluate.force_bands.{b.name}: min={b.min:g} > max={b.max:g}: expected min <= max"
            )
    return out


def sector_of(angle_deg: float, sectors: Sequence[Sector]) -> str:
    """The name of the first listed sector that holds the direction ``angle_deg``."""
    for s in sectors:
        if s.contains(angle_deg):
            return s.name
    raise ValueError(f"no sector holds {angle_deg:g}° (check with sectors_from_config first)")


@dataclass
class Outcomes:
    """One calculator's result per push of a test set.

    Attributes:
        stopped: (n,) whether the push was stopped.
        sq_error: (n,) E², J²/kg² (NaN without a stopping stance).
        step_error: (n,) desired-to-actual step distance, m (NaN without a touchdown), or None
            where the calculator has no single step (the oracle).
        flags: further per-push booleans counted like ``stopped`` (name → (n,)).
    """

    stopped: np.ndarray
    sq_error: np.ndarray
    step_error: np.ndarray | None = None
    flags: dict[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def from_results(
        cls, results: Sequence[TrialResult], *, support_lost_after: float | None = None
    ) -> Outcomes:
        """The outcomes of one trial per push.

        With ``support_lost_after`` (s), the flag ``support_lost``: the support foot was off the
        floor for that long or longer during a swing (``TrialResult.support_air_time``).
        """
        e = np.array([r.stopping_error for r in results], dtype=float)
        flags = {}
        if support_lost_after is not None:
            air = np.array([r.support_air_time for r in results], dtype=float)
            flags["support_lost"] = air >= support_lost_after - 1e-9
        return cls(
            stopped=np.array([r.outcome == "stopped" for r in results], dtype=bool),
            sq_error=e**2,
            step_error=step_errors(results),
            flags=flags,
        )


def _mean(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.mean(x)) if len(x) else float("nan")


def _median(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.median(x)) if len(x) else float("nan")


def counts(o: Outcomes, mask: np.ndarray) -> dict[str, Any]:
    """The counts of one calculator over the pushes that ``mask`` selects.

    ``n``, ``stopped``, ``mse_stopping_error`` and ``median_sq_stopping_error`` (J²/kg²), with
    ``step_error_mean`` (m) where the calculator has steps, and each flag's count.
    """
    out: dict[str, Any] = {
        "n": int(mask.sum()),
        "stopped": int(o.stopped[mask].sum()),
        "mse_stopping_error": _mean(o.sq_error[mask]),
        "median_sq_stopping_error": _median(o.sq_error[mask]),
    }
    if o.step_error is not None:
        out["step_error_mean"] = _mean(o.step_error[mask])
    for name, flag in o.flags.items():
        out[name] = int(flag[mask].sum())
    return out


def report(
    prefix: str,
    pushes: Sequence[PushSpec],
    outcomes: Mapping[str, Outcomes],
    sectors: Sequence[Sector],
    bands: Sequence[ForceBand],
) -> dict[str, Any]:
    """Summary keys ``<prefix>.sector.<sector>.<who>.*`` and ``<prefix>.band.<band>.<who>.*``.

    Args:
        prefix: ``test`` or ``test_random``.
        pushes: the test set.
        outcomes: per calculator (``lipm``, ``learned``, ``oracle``), one entry per push.
        sectors: direction sectors (:func:`sectors_from_config`).
        bands: force bands (:func:`force_bands_from_config`).
    """
    names = np.array([sector_of(p.angle_deg, sectors) for p in pushes], dtype=object)
    forces = np.array([p.force for p in pushes], dtype=float)
    out: dict[str, Any] = {}
    for s in sectors:
        mask = names == s.name
        for who, o in outcomes.items():
            for k, v in counts(o, mask).items():
                out[f"{prefix}.sector.{s.name}.{who}.{k}"] = v
    for b in bands:
        mask = np.array([b.contains(f) for f in forces], dtype=bool)
        for who, o in outcomes.items():
            for k, v in counts(o, mask).items():
                out[f"{prefix}.band.{b.name}.{who}.{k}"] = v
    return out


def _cell(summary: Mapping[str, Any], key: str, fmt: str) -> str:
    v = summary.get(key)
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "n/a"
    return format(v, fmt)


def table(
    summary: Mapping[str, Any],
    prefix: str,
    whos: Sequence[str],
    groups: Sequence[tuple[str, str]],
) -> str:
    """A compact text table of a report: one line per sector or band.

    Each calculator's column is ``stopped/n E²mean E²median``; the oracle's adds the pushes
    with a capture point at an actual step (``@actual``).

    Args:
        summary: holds the keys of :func:`report`.
        prefix: ``test`` or ``test_random``.
        whos: the calculators to show.
        groups: (``sector`` or ``band``, name) per line.
    """
    head = f"{prefix:<22}" + "".join(f" | {w + ': stopped, E² mean, median':<38}" for w in whos)
    lines = [head.rstrip()]
    for kind, name in groups:
        row = f"{kind + ' ' + name:<22}"
        for w in whos:
            k = f"{prefix}.{kind}.{name}.{w}."
            stop = f"{_cell(summary, k + 'stopped', 'd')}/{_cell(summary, k + 'n', 'd')}"
            if f"{k}stopped_actual" in summary:
                stop += f" ({_cell(summary, k + 'stopped_actual', 'd')} @actual)"
            mse = _cell(summary, k + "mse_stopping_error", ".4f")
            med = _cell(summary, k + "median_sq_stopping_error", ".4f")
            row += f" | {stop:<20} {mse:>7} {med:>7}  "
        lines.append(row.rstrip())
    return "\n".join(lines)
