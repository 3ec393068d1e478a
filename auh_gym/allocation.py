"""Thrust allocation of the ``wrench`` action: a body wrench (X, Y, Z, K, M, N) → the four vectoring rim thrusters.

Thruster i at r_i pushes T_i (cos α_i d_i + sin α_i e_z): a horizontal component h_i = T_i cos α_i along its
direction d_i and a vertical one v_i = T_i sin α_i. These 8 virtual actuators u = (h_1…h_4, v_1…v_4) give the
wrench τ = B u, B (6, 8) with columns (d_i, r_i × d_i) and (e_z, r_i × e_z). The allocation is the least-norm
u = B⁺ τ (the least Σ T_i² for the wrench: for this layout the minimum of the QP min ‖u‖² s.t. B u = τ, with two
twist patterns in B's null space left at zero), then, where a thruster would exceed its limit
(√(h_i² + v_i²) > T_max), the whole wrench is scaled down together: the command's direction is kept and its
size is the largest the least-norm allocation reaches. Each thruster's thrust and angle follow from its two
components (T = sign(h)·√(h² + v²), α = atan(v / h)); the actuators' lags act on those.

Each action is scaled by its axis's attainable maximum alone (:func:`wrench_scale`): 1 on one axis drives the
most loaded thruster to its limit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

AXES = ("X", "Y", "Z", "K", "M", "N")
"""The wrench's axes, body frame (x forward, y to port, z up): forces (N), then moments (N·m)."""


def effectiveness(positions_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """B (6, 8): the body wrench per newton of each thruster's horizontal (4) and vertical (4) component."""
    pos = np.asarray(positions_m, dtype=float)
    dirs = np.asarray(directions, dtype=float)
    ez = np.array([0.0, 0.0, 1.0])
    cols = [np.concatenate([d, np.cross(r, d)]) for r, d in zip(pos, dirs, strict=True)]
    cols += [np.concatenate([ez, np.cross(r, ez)]) for r in pos]
    return np.array(cols).T


def allocation_matrix(thrusters: Sequence[Any]) -> tuple[np.ndarray, np.ndarray]:
    """B (6, 8) and the least-norm allocation B⁺ (8, 6) of the simulation config's thrusters.

    Raises ``ValueError`` if the thrusters cannot produce every axis of the wrench (B of rank < 6).
    """
    b = effectiveness(np.array([t.position_m for t in thrusters]), np.array([t.direction for t in thrusters]))
    rank = np.linalg.matrix_rank(b)
    if rank < 6:
        raise ValueError(f"thrusters: their wrench matrix has rank {rank}; the wrench action needs 6 (every axis)")
    return b, np.linalg.pinv(b)


def wrench_scale(alloc: np.ndarray, max_thrust_n: float) -> np.ndarray:
    """(6,) the wrench at action 1 per axis: each axis alone drives its most loaded thruster to ``max_thrust_n``."""
    load = np.hypot(alloc[:4], alloc[4:])  # (4, 6): each thruster's thrust per unit of each axis
    return max_thrust_n / load.max(axis=0)


def allocate(alloc: np.ndarray, wrench: np.ndarray, max_thrust_n: float) -> tuple[np.ndarray, np.ndarray]:
    """The virtual-actuator forces u (..., 8) for ``wrench`` (..., 6) and the scale applied (..., ≤ 1), as the kernel.

    For plots and analysis (the step kernel has its own compiled copy, tested against the physics).
    """
    u = np.asarray(wrench, dtype=float) @ alloc.T
    peak = np.hypot(u[..., :4], u[..., 4:]).max(axis=-1)
    f = np.where(peak > max_thrust_n, max_thrust_n / np.maximum(peak, 1e-300), 1.0)
    return u * f[..., None], f


OCTAGON_NORMALS = np.array([[math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)] for k in range(4)])
"""Normals of the four pairs of faces of the regular octagon inscribed in a thruster's (h, v) thrust circle."""
OCTAGON_INRADIUS = math.cos(math.pi / 8)
"""That octagon's inradius per unit of the circle's radius: |n_j · (h, v)| ≤ T_max cos(π/8) keeps the thrust
≤ T_max, and gives up at most 1 − cos(π/8) = 7.6 % of it (a linear inner bound, the MPC's)."""


def octagon_rows(alloc: np.ndarray) -> np.ndarray:
    """G (16, 6): each thruster's four octagon faces n_j · (h_i, v_i) per unit of each wrench axis (columns).

    A wrench τ keeps every thruster within T_max under the least-norm allocation ``alloc`` if |G τ| ≤ T_max
    :data:`OCTAGON_INRADIUS` row by row.
    """
    a = np.asarray(alloc, dtype=float)
    return np.array([n[0] * a[i] + n[1] * a[4 + i] for i in range(4) for n in OCTAGON_NORMALS])


def attainable(alloc: np.ndarray, direction: np.ndarray, max_thrust_n: float) -> np.ndarray:
    """The largest wrench along each ``direction`` (..., 6) that the least-norm allocation reaches: its length factor.

    The boundary of the attainable wrench set: t·d with t = T_max / max_i |(h_i, v_i)| per unit d.
    """
    u = np.asarray(direction, dtype=float) @ alloc.T
    return max_thrust_n / np.maximum(np.hypot(u[..., :4], u[..., 4:]).max(axis=-1), 1e-300)


PLANES = ((0, 1), (2, 3), (3, 4), (0, 5), (1, 3), (0, 4))
"""The wrench planes of :func:`plot_attainable`: X–Y, Z–K, K–M, X–N, Y–K, X–M."""


def plot_attainable(thrusters: Sequence[Any], out: Any, mpc_bound: bool = True) -> Any:
    """Write the attainable wrench set's sections through the origin (:data:`PLANES`) to ``out`` (PNG); the figure.

    Each panel: the exact boundary (the other four axes at zero), the action's box (each axis's scale) and, with
    ``mpc_bound``, the MPC's inner bound (each thruster's octagon, :mod:`agents.mpc`).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    b, alloc = allocation_matrix(thrusters)
    tmax = min(t.max_thrust_n for t in thrusters)
    scale = wrench_scale(alloc, tmax)
    units = ("N", "N", "N", "N·m", "N·m", "N·m")
    th = np.linspace(0.0, 2.0 * np.pi, 721)
    fig, axes = plt.subplots(2, 3, figsize=(11, 7.2))
    for ax, (i, j) in zip(axes.ravel(), PLANES, strict=True):
        d = np.zeros((th.size, 6))
        d[:, i], d[:, j] = np.cos(th), np.sin(th)
        t = attainable(alloc, d, tmax)
        ax.fill(t * d[:, i], t * d[:, j], color="tab:blue", alpha=0.25, lw=0)
        ax.plot(t * d[:, i], t * d[:, j], color="tab:blue", lw=1.5, label="attainable")
        if mpc_bound:
            face = np.abs(d @ octagon_rows(alloc).T).max(axis=1)
            tm = tmax * OCTAGON_INRADIUS / np.maximum(face, 1e-300)
            ax.plot(tm * d[:, i], tm * d[:, j], color="tab:orange", lw=1.0, ls="--", label="MPC's bound")
        si, sj = scale[i], scale[j]
        ax.plot([-si, si, si, -si, -si], [-sj, -sj, sj, sj, -sj], color="0.4", lw=0.8, ls=":", label="action box")
        ax.set_xlabel(f"{AXES[i]} ({units[i]})")
        ax.set_ylabel(f"{AXES[j]} ({units[j]})")
        ax.set_aspect("auto")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="lower left", fontsize=8)
    fig.suptitle(f"Attainable wrench of the four vectoring rim thrusters (each ≤ {tmax:g} N), sections through 0")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    return fig
