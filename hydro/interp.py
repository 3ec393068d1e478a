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


def hermite_weights(axis: np.ndarray, value: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices (4,) and weights (4,) of cubic Hermite interpolation on an ascending, possibly non-uniform axis.

    The slopes at the two nodes bracketing ``value`` are those of the parabola through each node and its two
    neighbours (at an end node, through it and the next two; on a two-node axis, the secant), so on a uniform axis
    this is Catmull–Rom (:func:`cubic_weights`) away from the ends, and any quadratic is reproduced exactly
    everywhere. Weights are linear in the data: apply them with :func:`bicubic` (or a tensordot).
    """
    x = np.asarray(axis, dtype=float)
    n = len(x)
    if n == 1:
        return np.zeros(4, dtype=int), np.array([0.0, 1.0, 0.0, 0.0])
    i = int(np.clip(np.searchsorted(x, value) - 1, 0, n - 2))
    h = x[i + 1] - x[i]
    t = float(np.clip((value - x[i]) / h, 0.0, 1.0))

    def slope(j: int) -> dict[int, float]:
        """Weights of the data in the slope at node j: the derivative there of the parabola through three nodes."""
        if n == 2:
            return {0: -1.0 / (x[1] - x[0]), 1: 1.0 / (x[1] - x[0])}
        nodes = (j - 1, j, j + 1) if 0 < j < n - 1 else ((0, 1, 2) if j == 0 else (n - 3, n - 2, n - 1))
        out = {}
        for m in nodes:  # d/dx of the Lagrange basis polynomial of node m, at x_j
            others = [q for q in nodes if q != m]
            num = sum(np.prod([x[j] - x[q] for q in others if q != r]) for r in others)
            out[m] = float(num / np.prod([x[m] - x[q] for q in others]))
        return out

    contrib: dict[int, float] = {}
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    contrib[i] = h00
    contrib[i + 1] = contrib.get(i + 1, 0.0) + h01
    for j, c in ((i, h10 * h), (i + 1, h11 * h)):
        for m, v in slope(j).items():
            contrib[m] = contrib.get(m, 0.0) + c * v
    keys = sorted(contrib)
    idx = np.array(keys + [keys[-1]] * (4 - len(keys)))  # at most four nodes; pad with zero weights
    weights = np.array([contrib[k] for k in keys] + [0.0] * (4 - len(keys)))
    return idx, weights


def bicubic(values: np.ndarray, cx: tuple[np.ndarray, np.ndarray], cy: tuple[np.ndarray, np.ndarray]
             ) -> np.ndarray:
    """Cubic interpolation of the two leading axes of ``values`` (separable Catmull–Rom)."""
    (ix, wx), (iy, wy) = cx, cy
    block = values[ix[:, None], iy[None, :]]  # (4, 4, ...)
    w2 = (wx[:, None] * wy[None, :]).reshape(16)
    return (w2 @ block.reshape(16, -1)).reshape(block.shape[2:])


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


def hermite_axis(values: np.ndarray, x: np.ndarray, x_new: np.ndarray, axis: int) -> np.ndarray:
    """``values`` sampled at ascending ``x`` along ``axis``, interpolated at ``x_new`` by :func:`hermite_weights`.

    The cubic counterpart of :func:`interp_axis` (and, like it, the array itself when ``x_new`` equals ``x``).
    """
    x, x_new = np.asarray(x, dtype=float), np.asarray(x_new, dtype=float)
    if x.shape == x_new.shape and np.allclose(x, x_new):
        return values
    v = np.moveaxis(np.asarray(values), axis, 0)
    w = np.zeros((len(x_new), len(x)))
    for n, xn in enumerate(x_new):
        idx, wt = hermite_weights(x, float(xn))
        np.add.at(w[n], idx, wt)
    return np.moveaxis(np.tensordot(w, v, axes=(1, 0)), 0, axis)


def smoothstep(u: np.ndarray | float) -> np.ndarray:
    """C¹ ramp from 0 (u ≤ 0) to 1 (u ≥ 1): 3u² − 2u³."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return np.asarray(u * u * (3.0 - 2.0 * u))
