"""The operating area: its coefficient-table nodes on the database's own grid, and the inside test."""

from __future__ import annotations

import numpy as np

from auh_gym.config import AreaConfig
from hydro.database import HydroDatabase


def _axis(near: np.ndarray, far: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The database's near-grid nodes within [lo, hi], its far-grid nodes outside the near span, and the ends."""
    pts = {lo, hi}
    pts.update(float(v) for v in near if lo < v < hi)
    pts.update(float(v) for v in far if lo < v < hi and not near[0] <= v <= near[-1])
    return np.array(sorted(pts))


def table_axes(db: HydroDatabase, area: AreaConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node axes (x, y, z in m, ship frame) of the coefficient table over ``area``."""
    fx, fy = db.far_axes
    xs = _axis(np.asarray(db.ds["near_x"].values, dtype=float), fx, *area.x_m)
    ys = _axis(np.asarray(db.ds["near_y"].values, dtype=float), fy, *area.y_m)
    return xs, ys, np.asarray(area.z_nodes_m, dtype=float)
