"""Where a crossing step can land: the legs' clearance in static crossed stances.

A push toward the support side (the right sector) needs a crossing step: the left sole lands
beyond the right one, and the legs cross. This module asks the robot's geometry alone where
that is possible. For a landing spot ``(dx, dy)`` of the left sole relative to the right sole
(both flat on the floor, the right one at the origin; ``dy < 0`` is across it) and a torso
turn (yaw, positive: the left hip ahead of the right one, as ``controller.stepping.
crossing_turn`` turns it), it builds the static posture (the torso upright at its standing
height or lower, its hip centre at a fraction of the way from the right sole to the left one),
solves both legs' inverse kinematics, rejects postures outside the joint ranges, and measures
the smallest distance between any collision geom of one leg and any of the other (MuJoCo's
``mj_geomDistance``; negative: they overlap by that much). The best clearance over the hip
placements tried is the spot's clearance: a landing spot whose clearance is negative for every
placement has no collision-free crossed stance at all, whatever the swing path, the timing or
the learner.

    python -m pushrec.crossing_geometry [--turns 0 15 30] [--landings] [--out PNG] [overrides]

prints one table per turn and draws them on one sheet. Nothing of the maps is simulated in
time. ``--landings`` also runs the off-line test pushes of the ``right`` sector
(``evaluate.sectors``) with pure LIPM (zero offset) and marks where their crossing steps
touched down, relative to the support sole, by outcome: the film of the experiment on the map
of what the legs allow.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from omegaconf import DictConfig

from pushrec import robot as rb
from pushrec.backends.base import RobotState
from pushrec.config import OfflineProtocolConfig, to_schema
from pushrec.controllers.kinematics import rot_z
from pushrec.protocols import offline_pushes
from pushrec.records import PushSpec, TrialResult, TrialSpec
from pushrec.sectors import sector_of, sectors_from_config
from pushrec.trial import Simulation

FRACTIONS = (0.3, 0.4, 0.5, 0.6, 0.7)  # hip centre's place from the right sole to the left
DROPS = (0.0, 0.05)  # m the hip centre sits below its standing height (knees bent)


@dataclass
class CrossedStances:
    """The robot's model and settled posture, ready to pose crossed stances."""

    sim: Simulation

    def __post_init__(self) -> None:
        if not hasattr(self.sim.backend, "model"):
            raise ValueError("crossing_geometry needs backend=mujoco (it measures MuJoCo geoms)")
        self.model = self.sim.backend.model
        self.data = mujoco.MjData(self.model)
        names = rb.joint_names()
        self._qadr = [int(self.model.joint(n).qposadr[0]) for n in names]
        start = self.sim.initial_state()
        self.q0 = start.q.copy()
        self.hip_height = float(start.base_pos[2] - start.feet["right"].pos[2])
        body = {s: {self.model.body(rb.foot_body(s)).id} for s in rb.SIDES}
        for s in rb.SIDES:  # every body of a leg: the foot's ancestors up to the torso
            b = next(iter(body[s]))
            while int(self.model.body_parentid[b]) != int(self.model.body(rb.TORSO).id):
                b = int(self.model.body_parentid[b])
                body[s].add(b)
        self._geoms = {
            s: [
                g
                for g in range(self.model.ngeom)
                if int(self.model.geom_bodyid[g]) in body[s] and self.model.geom_contype[g]
            ]
            for s in rb.SIDES
        }
        self._fromto = np.zeros(6)

    def posture(
        self, dx: float, dy: float, turn_deg: float, fraction: float, drop: float
    ) -> np.ndarray | None:
        """Joint angles of the stance (the 12 of ``robot.joint_names()``), None if impossible.

        Impossible: a sole out of reach, or a joint outside its range.
        """
        kin = self.sim.kin
        psi = -math.radians(turn_deg)  # the left hip ahead: the torso turns clockwise
        hip = np.array([fraction * dx, fraction * dy, self.hip_height - drop])
        rot = rot_z(psi)
        soles = {"right": (np.zeros(3), np.eye(3)), "left": (np.array([dx, dy, 0.0]), rot)}
        q = self.q0.copy()
        try:
            for side, (pos, frot) in soles.items():
                q = kin.leg_ik(side, rot.T @ (pos - hip), rot.T @ frot, q)
        except ValueError:
            return None
        lo, hi = kin.joint_ranges[:, 0], kin.joint_ranges[:, 1]
        if np.any(q < lo - 1e-9) or np.any(q > hi + 1e-9):
            return None
        d = self.data
        d.qpos[:3] = hip
        mujoco.mju_mat2Quat(d.qpos[3:7], rot.flatten())
        d.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, d)
        return q

    def clearance(
        self, dx: float, dy: float, turn_deg: float, fraction: float, drop: float
    ) -> float:
        """Smallest distance between the two legs' geoms in the stance, m (NaN: impossible)."""
        if self.posture(dx, dy, turn_deg, fraction, drop) is None:
            return float("nan")
        m, d, ft = self.model, self.data, self._fromto
        return min(
            mujoco.mj_geomDistance(m, d, a, b, 0.5, ft)
            for a in self._geoms["left"]
            for b in self._geoms["right"]
        )

    def best_clearance(
        self,
        dx: float,
        dy: float,
        turn_deg: float,
        fractions: Sequence[float] = FRACTIONS,
        drops: Sequence[float] = DROPS,
    ) -> float:
        """The largest clearance over the hip placements, m (NaN: no posture reaches)."""
        values = [
            self.clearance(dx, dy, turn_deg, f, z) for f, z in itertools.product(fractions, drops)
        ]
        finite = [v for v in values if math.isfinite(v)]
        return max(finite) if finite else float("nan")

    def clearance_map(self, xs: np.ndarray, ys: np.ndarray, turn_deg: float) -> np.ndarray:
        """``best_clearance`` on a grid: rows ``ys`` (across), columns ``xs`` (ahead), m."""
        return np.array([[self.best_clearance(x, y, turn_deg) for x in xs] for y in ys])


def sector_test_pushes(cfg: DictConfig, sector: str) -> list[PushSpec]:
    """The off-line test grid's pushes (``push.test``) in one sector of ``evaluate.sectors``."""
    sectors = sectors_from_config(cfg.evaluate.sectors)
    return [
        p
        for p in offline_pushes(to_schema(cfg.push, OfflineProtocolConfig), "test")
        if sector_of(p.angle_deg, sectors) == sector
    ]


def right_sector_landings(sim: Simulation, cfg: DictConfig) -> list[tuple[np.ndarray, str, float]]:
    """Touchdowns of the ``right`` sector's off-line test pushes, pure LIPM.

    Each: the swing sole's touchdown relative to the support sole at that instant, in the
    support sole's own heading frame (m; the support foot turns and slides during many
    crossing steps), the trial's outcome, and how far the support sole has turned on the floor
    since the trial began (degrees, counter-clockwise positive). Trials without a touchdown
    are left out.
    """
    out = []
    for push in sector_test_pushes(cfg, "right"):
        support: list[tuple[float, np.ndarray, np.ndarray]] = []

        def watch(state: RobotState, _desired: object, log: list = support) -> None:
            foot = state.feet["right"]
            log.append((state.time, foot.pos[:2].copy(), foot.rot[:2, :2].copy()))

        r: TrialResult = sim.run(TrialSpec(push=push, offset=(0.0, 0.0)), observer=watch)
        if not np.all(np.isfinite(r.actual_step)):
            continue
        _, pos, rot = [s for s in support if s[0] <= sim.t0 + r.touchdown_time + 1e-9][-1]
        start = support[0][2]
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        turned = math.degrees(yaw - math.atan2(start[1, 0], start[0, 0]))
        out.append((rot_z(yaw)[:2, :2].T @ (r.actual_step - pos), r.outcome, turned))
    return out


def table(xs: np.ndarray, ys: np.ndarray, values: np.ndarray, turn_deg: float) -> str:
    """One turn's map as text, in cm (``ik``: no posture within reach and joint ranges)."""
    lines = [
        f"torso turn {turn_deg:g} deg: best leg-to-leg clearance, cm "
        "(rows: left sole across the right one; columns: ahead of it)",
        "    dy \\ dx " + " ".join(f"{x:+6.2f}" for x in xs),
    ]
    for y, row in zip(ys, values, strict=True):
        cells = ["    ik" if not math.isfinite(v) else f"{100 * v:+6.1f}" for v in row]
        lines.append(f"      {y:+5.2f} " + " ".join(cells))
    return "\n".join(lines)


def plot(
    xs: np.ndarray,
    ys: np.ndarray,
    maps: dict[float, np.ndarray],
    out: Path,
    title: str,
    landings: Sequence[tuple[np.ndarray, str, float]] = (),
) -> None:
    """The maps side by side: clearance in colour, collision-free spots outlined, landings."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        1, len(maps), figsize=(4.6 * len(maps) + 1.2, 4.8), squeeze=False, layout="constrained"
    )
    marks = {"stopped": ("o", "k"), "stepped": ("^", "tab:blue"), "fell": ("x", "tab:purple")}
    step_x, step_y = (xs[1] - xs[0]) / 2, (ys[1] - ys[0]) / 2
    extent = (xs[0] - step_x, xs[-1] + step_x, ys[0] - step_y, ys[-1] + step_y)
    for ax, (turn, values) in zip(axes[0], maps.items(), strict=True):
        im = ax.imshow(
            100 * values, origin="lower", extent=extent, cmap="RdYlGn", vmin=-8, vmax=8,
            aspect="equal",
        )  # fmt: skip
        ax.contour(xs, ys, values, levels=[0.0], colors="k", linewidths=1.2)
        ax.add_patch(plt.Rectangle((-0.1015, -0.05), 0.203, 0.1, fill=False, color="tab:red"))
        for outcome, (marker, colour) in marks.items():
            pts = np.array([p for p, o, _ in landings if o == outcome]).reshape(-1, 2)
            if len(pts):
                ax.scatter(pts[:, 0], pts[:, 1], marker=marker, c=colour, s=22, label=outcome)
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], max(extent[3], 0.06))
        ax.set_title(f"torso turn {turn:g}°")
        ax.set_xlabel("left sole ahead of the right sole (m)")
    axes[0][0].set_ylabel("left sole across (m; < 0: beyond the right sole)")
    if landings:
        axes[0][0].legend(
            loc="upper left", fontsize=7, title="LIPM, right sector", title_fontsize=7
        )
    fig.colorbar(im, ax=axes[0].tolist(), label="leg-to-leg clearance (cm; < 0: overlap)")
    fig.suptitle(title)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> None:
    """Print the clearance maps for the default config plus overrides; draw them."""
    from hydra import compose, initialize_config_dir

    from pushrec.config import CONF_DIR, register

    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--turns", type=float, nargs="+", default=[0.0, 15.0, 30.0])
    ap.add_argument("--ahead", type=float, nargs=3, default=[-0.3, 0.35, 0.05], metavar="X")
    ap.add_argument("--across", type=float, nargs=3, default=[-0.45, 0.05, 0.05], metavar="Y")
    ap.add_argument("--landings", action="store_true", help="mark the right sector's touchdowns")
    ap.add_argument("--out", type=Path, default=Path("outputs/crossing_clearance.png"))
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (backend=mujoco only)")
    args = ap.parse_args(argv)
    register()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg: DictConfig = compose(config_name="config", overrides=["push=offline", *args.overrides])
    xs = np.round(np.arange(args.ahead[0], args.ahead[1] + 1e-9, args.ahead[2]), 4)
    ys = np.round(np.arange(args.across[0], args.across[1] + 1e-9, args.across[2]), 4)
    sim = Simulation(cfg)
    stances = CrossedStances(sim)
    maps = {t: stances.clearance_map(xs, ys, t) for t in args.turns}
    for t, values in maps.items():
        print(table(xs, ys, values, t), end="\n\n")
    landings = right_sector_landings(sim, cfg) if args.landings else []
    blocked = {t: 0 for t in args.turns}
    for rel, outcome, turned in landings:
        best = {t: stances.best_clearance(float(rel[0]), float(rel[1]), t) for t in args.turns}
        cells = ", ".join(f"{t:g} deg {100 * c:+.1f} cm" for t, c in best.items())
        print(
            f"touchdown ({rel[0]:+.3f}, {rel[1]:+.3f}) m, {outcome}, support sole turned "
            f"{turned:+.0f} deg: best clearance {cells}"
        )
        for t, c in best.items():
            blocked[t] += not c > 0.0
    for t, n in blocked.items():
        print(
            f"torso turn {t:g} deg: {n} of {len(landings)} right-sector touchdowns land where "
            "no static crossed stance is collision-free"
        )
    if landings:
        turns = np.abs([t for _, _, t in landings])
        print(
            f"support sole turned on the floor by touchdown: median {np.median(turns):.0f} deg, "
            f"{int(np.sum(turns > 10))} of {len(turns)} by more than 10 deg, "
            f"largest {turns.max():.0f} deg"
        )
    title = "Static crossed stances: the left sole landing beyond the right sole"
    plot(xs, ys, maps, args.out, title, landings)
    print(args.out)


if __name__ == "__main__":
    main()
