"""Interpolation on the database's axes: linear brackets, multilinear and Catmull–Rom (bicubic) weights."""

from __future__ import annotations

import numpy as np


def bracket(axis: np.ndarray, value: float) -> tuple[int, int, float]:
    """Indices and weight for linear interpolation on an ascending axis (value inside it)."""
    if len(axis) == 1:
        return 0, 0, 0.0
    i = int(np.clip(np.searchsorted(axis, value) - 1, 0, len(axis) - 2))
    t = (value - axis[i]) / (axis[i + 1] - axis[i])
    return i, i + 1, float(np.clip(t, 0.0, 1.0))


def multilinear(values: np.ndarray, brackets: list[tuple[int, int, float]]) -> np.ndarray:
    """Interpolate the leading ``len(brackets)`` axes of ``values``."""
    out = values
    for i0, i1, t in brackets:
        out = (1.0 - t) * out[i0] + t * out[i1] if t > 0.0 else out[i0]
    return out


def cubic_weights(axis: np.ndarray, value: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices (4,) and Catmull–Rom weights (4,) for cubic interpolation on a uniform axis (edges clamped)."""
    n = len(axis)
    h = (axis[-1] - axis[0]) / (n - 1)
    u = (value - axis[0]) / h
    i = int(np.clip(np.floor(u), 0, n - 2))
    t = float(np.clip(u - i, 0.0, 1.0))
    w = np.array([(-t + 2 * t * t - t**3) / 2, (2 - 5 * t * t + 3 * t**3) / 2, (t + 4 * t * t - 3 * t**3) / 2,
                  (-t * t + t**3) / 2])
    idx = np.clip(np.arange(i - 1, i + 3), 0, n - 1)
    return idx, w


def bicubic(values: np.ndarray, cx: tuple[np.ndarray, np.ndarray], cy: tuple[np.ndarray, np.ndarray]
             ) -> np.ndarray:
    """Cubic interpolation of the two leading axes of ``values`` (separable Catmull–Rom)."""
    (ix, wx), (iy, wy) = cx, cy
    block = values[np.ix_(ix, iy)]
    return np.tensordot(wx, np.tensordot(wy, block, axes=(0, 1)), axes=(0, 0))


def interp_axis(values: np.ndarray, x: np.ndarray, x_new: np.ndarray, axis: int) -> np.ndarray:
    """``values`` sampled at ascending ``x`` along ``axis``, linearly interpolated at ``x_new`` (inside x's range).

    Returns the array itself when ``x_new`` equals ``x`` (to round-off: stored axes are float32).
    """
    x, x_new = np.asarray(x, dtype=float), np.asarray(x_new, dtype=float)
    if x.shape == x_new.shape and np.allclose(x, x_new):
        return values
    v = np.moveaxis(np.asarray(values), axis, 0)
    i = np.clip(np.searchsorted(x, x_new) - 1, 0, len(x) - 2)
    t = np.clip((x_new - x[i]) / (x[i + 1] - x[i]), 0.0, 1.0).reshape((-1,) + (1,) * (v.ndim - 1))
    return np.moveaxis((1.0 - t) * v[i] + t * v[i + 1], 0, axis)
