"""Attitude kinematics of the time domain: quaternions, ZYX Euler angles, rotations, body velocities.

Quaternions are unit (w, x, y, z) and turn body axes into ship axes; Euler angles are ZYX (roll φ, pitch θ, yaw ψ),
rad. The kernel's own scalar forms are :func:`hydro.sim.kernel.rotation` and :func:`hydro.sim.kernel.total_pose`;
the Euler angles of a quaternion are written once, :func:`euler_angles`, for the kernels and for arrays alike.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hydro.sim.jit import hot


@hot()
def euler_angles(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """ZYX Euler angles (roll, pitch, yaw), rad, of the unit quaternion (w, x, y, z): scalar, callable from kernels."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(min(max(2.0 * (w * y - z * x), -1.0), 1.0))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


@njit(cache=True)
def _euler_rows(q: np.ndarray, out: np.ndarray) -> None:
    for i in range(q.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = euler_angles(q[i, 0], q[i, 1], q[i, 2], q[i, 3])


def euler_to_quaternion(e: np.ndarray) -> np.ndarray:
    """Quaternions (…, 4) (w, x, y, z) of ZYX Euler angles (…, 3) (roll φ, pitch θ, yaw ψ), rad."""
    e = np.asarray(e, dtype=float)
    cr, sr = np.cos(0.5 * e[..., 0]), np.sin(0.5 * e[..., 0])
    cp, sp = np.cos(0.5 * e[..., 1]), np.sin(0.5 * e[..., 1])
    cy, sy = np.cos(0.5 * e[..., 2]), np.sin(0.5 * e[..., 2])
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)


def quaternion_to_euler(q: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (…, 3) (roll, pitch, yaw), rad, of unit quaternions (…, 4) (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    flat = np.ascontiguousarray(q.reshape(-1, 4))
    out = np.empty((flat.shape[0], 3))
    _euler_rows(flat, out)
    return out.reshape(q.shape[:-1] + (3,))


def rotation_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (…, 3, 3), body → ship axes, of unit quaternions (…, 4) (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    rows = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def body_velocity(q: np.ndarray, nu_s: np.ndarray) -> np.ndarray:
    """Body-frame velocities (n, 6) from quaternions (n, 4) and ship-axes velocities ν_s (n, 6); NaN rows stay NaN."""
    out = np.full_like(np.asarray(nu_s, dtype=float), np.nan)
    ok = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(nu_s), axis=1)
    rot = rotation_matrix(q[ok])
    out[ok, :3] = np.einsum("bji,bj->bi", rot, nu_s[ok, :3])
    out[ok, 3:] = np.einsum("bji,bj->bi", rot, nu_s[ok, 3:])
    return out
