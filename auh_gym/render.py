"""Pictures of an episode: a top view and a side view of the ship, the AUH, the station and the sea surface.

``rgb_array`` frames come from a matplotlib figure drawn off-screen (Agg), so they work headless and with
Gymnasium's ``RecordVideo``; ``human`` shows the same figure in a window.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from auh_gym.core import OUTCOMES
from hydro.sim.kinematics import euler_angles

if TYPE_CHECKING:
    from auh_gym.core import Engine

TRAIL = 600
"""Positions kept for the track drawn behind the AUH."""
SURFACE_POINTS = 160


class Renderer:
    """Draws sub-env ``b`` of an :class:`auh_gym.core.Engine`."""

    def __init__(self, engine: Engine, human: bool = False) -> None:
        import matplotlib

        if not human:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.engine = engine
        self.human = human
        self.plt = plt
        self.fig = plt.figure(figsize=(8.0, 6.0), dpi=80) if human else matplotlib.figure.Figure(figsize=(8.0, 6.0),
                                                                                                   dpi=80)
        if not human:
            FigureCanvasAgg(self.fig)
        self.trail: list[np.ndarray] = []

    def clear(self) -> None:
        """Forget the track (a new episode)."""
        self.trail = []

    def frame(self, b: int) -> np.ndarray:
        """The picture (H, W, 3) uint8 of sub-env b now."""
        eng = self.engine
        s, e, m = eng.state, eng.arrays, eng.model
        cfg = eng.cfg
        pos = s.y[b, :3].copy()
        if np.all(np.isfinite(pos)):
            self.trail.append(pos)
            self.trail = self.trail[-TRAIL:]
        ship = eng.db.cfg.ship
        auh = eng.db.auh
        half_l, half_b = 0.5 * ship.length_m, 0.5 * ship.beam_m
        st = np.asarray(cfg.station_m)
        fix = e.fix[b, :3]
        t = float(s.t[b])
        a = cfg.area
        self.fig.clf()
        top, side = self.fig.subplots(2, 1, gridspec_kw={"height_ratios": [3, 2]})
        # top view
        top.add_patch(_ship_outline(half_l, half_b))
        top.plot(*np.array(self.trail)[:, :2].T if self.trail else ([], []), color="0.6", lw=1)
        top.add_patch(self.plt.Circle((pos[0], pos[1]), auh.radius, color="tab:orange", zorder=3))
        yaw = _yaw(s.y[b, 3:7])
        top.plot([pos[0], pos[0] + 1.5 * math.cos(yaw)], [pos[1], pos[1] + 1.5 * math.sin(yaw)], color="tab:orange")
        top.plot(st[0], st[1], marker="x", color="tab:green", ms=10, mew=2, label="station")
        top.plot(fix[0], fix[1], marker="+", color="tab:red", ms=9, mew=1.5, label="last USBL fix")
        top.set_xlim(*a.x_m)
        top.set_ylim(*a.y_m)
        top.set_aspect("equal")
        top.set_xlabel("x (m, ship frame)")
        top.set_ylabel("y (m)")
        top.legend(loc="lower right", fontsize=7)
        code = int(eng.codes[b])

        top.set_title(f"t = {t:5.1f} s   distance {e.track[b, 0]:5.2f} m   hold {e.track[b, 1]:4.1f} s   "
                      f"{OUTCOMES[code]}", fontsize=9)
        # side view (x–z): hull, surface along x at the AUH's y, AUH as a tilted ellipse
        xs = np.linspace(a.x_m[0], a.x_m[1], SURFACE_POINTS)
        eta = _surface(m, s, e, b, xs, pos[1], t, cfg.wave_ramp_s)
        side.fill_between(xs, eta, a.z_m[0] - 1.0, color="tab:blue", alpha=0.12)
        side.plot(xs, eta, color="tab:blue", lw=1)
        side.add_patch(self.plt.Rectangle((-half_l, -ship.draft_m), 2 * half_l, ship.draft_m + 1.0, color="0.35"))
        pitch = _pitch(s.y[b, 3:7])
        from matplotlib.patches import Ellipse

        side.add_patch(Ellipse((pos[0], pos[2]), 2 * auh.radius, 2 * auh.half_height, angle=-math.degrees(pitch),
                               color="tab:orange", zorder=3))
        side.plot(st[0], st[2], marker="x", color="tab:green", ms=10, mew=2)
        side.set_xlim(*a.x_m)
        side.set_ylim(a.z_m[0] - 0.5, 1.5)
        side.set_xlabel("x (m)")
        side.set_ylabel("z (m)")
        self.fig.tight_layout()
        self.fig.canvas.draw()
        img = np.asarray(self.fig.canvas.buffer_rgba())[:, :, :3].copy()  # type: ignore[attr-defined]
        if self.human:
            self.plt.pause(0.001)
        return img

    def close(self) -> None:
        """Close the window (human mode)."""
        if self.human:
            self.plt.close(self.fig)


def _ship_outline(half_l: float, half_b: float):
    from matplotlib.patches import Polygon

    bow = half_l + half_b  # a pointed bow drawn for orientation (the hull is a box)
    pts = [(-half_l, -half_b), (half_l, -half_b), (bow, 0.0), (half_l, half_b), (-half_l, half_b)]
    return Polygon(pts, closed=True, color="0.35")


def _yaw(q: np.ndarray) -> float:
    return float(euler_angles(*(float(v) for v in q[:4]))[2])


def _pitch(q: np.ndarray) -> float:
    return float(euler_angles(*(float(v) for v in q[:4]))[1])


def _surface(m, s, e, b: int, xs: np.ndarray, y: float, t: float, ramp_s: float) -> np.ndarray:
    """Incident elevation along x at the given y (m)."""
    g = 0.5 * (1.0 - math.cos(math.pi * t / ramp_s)) if t < ramp_s else 1.0
    ph = (m.omega[None] * t + e.phase[b][None]
          - m.k[None] * (xs[:, None] * m.cos_b[None] + y * m.sin_b[None]))
    return g * (s.amp[b][None] * np.cos(ph)).sum(axis=1)
