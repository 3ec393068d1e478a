"""The operating area: its coefficient-table nodes on the database's own grid, and the inside test."""

from __future__ import annotations

import numpy as np

from auh_gym.config import AreaConfig
from hydro.bem.database import HydroDatabase

FAR_STRIDE = 2
"""Every FAR_STRIDE-th far-grid node is a table node: the far field's envelopes (their outgoing phase divided out)
are smooth over the far grid's 1.25 m, and the table then takes half the time and space (docs/results.md)."""


def _axis(near: np.ndarray, far: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Nodes of one axis over [lo, hi].

    The database's near-grid nodes within it, every :data:`FAR_STRIDE`-th far-grid node outside the near span
    (counted outward from it), and the ends.
    """
    pts = {lo, hi}
    pts.update(float(v) for v in near if lo < v < hi)
    below = [float(v) for v in far if lo < v < near[0]][::-1]
    above = [float(v) for v in far if near[-1] < v < hi]
    pts.update(below[FAR_STRIDE - 1::FAR_STRIDE])
    pts.update(above[FAR_STRIDE - 1::FAR_STRIDE])
    return np.array(sorted(pts))


def table_axes(db: HydroDatabase, area: AreaConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node axes (x, y, z in m, ship frame) of the coefficient table over ``area``."""
    fx, fy = db.far_axes
    xs = _axis(np.asarray(db.ds["near_x"].values, dtype=float), fx, *area.x_m)
    ys = _axis(np.asarray(db.ds["near_y"].values, dtype=float), fy, *area.y_m)
    return xs, ys, np.asarray(area.z_nodes_m, dtype=float)
