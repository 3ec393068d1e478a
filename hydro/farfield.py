"""Small-body load model: the AUH in the wave field that the ship scatters and radiates.

Far from the hull (beyond the multibody grid) the ship's scattered and radiated waves are, seen from a
body 1 m across, locally plane: at each field point the ship-alone solution's potential φ and its
gradient give the amplitude a and direction θ of the equivalent plane wave,

    φ = (i g a / ω) f(z) e^{−i k·x}     (our e^{+iωt} convention, f(z) = e^{kz} in deep water),
    a = −i ω φ / (g f(z)),               k_vec = Re(i ∇_h φ / φ),   θ = atan2(k_y, k_x).

The AUH's load from that wave is its own (AUH-alone) excitation for heading θ, scaled by a. Because the
hull is axisymmetric, the excitation for any heading is the heading-0 one rotated (see
:func:`rotate_axisymmetric`). Where the multibody grid and the field-point grid overlap the two models
are compared (tests/hydro/test_farfield.py, ``bench/``).
"""

from __future__ import annotations

import math

import numpy as np


def depth_factor(k: float, z: np.ndarray | float, depth: float = math.inf) -> np.ndarray:
    """Vertical decay f(z) of a linear wave's potential: e^{kz}, or cosh(k(z+h))/cosh(kh) in depth h (m)."""
    z = np.asarray(z, dtype=float)
    if math.isinf(depth) or k * depth > 20.0:
        return np.exp(k * z)
    return np.cosh(k * (z + depth)) / np.cosh(k * depth)


def plane_wave_equivalent(phi: np.ndarray, grad_phi: np.ndarray, omega: float, k: float, z: float,
                          g: float, depth: float = math.inf) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Locally plane wave (amplitude, direction) that has potential ``phi`` and gradient ``grad_phi``.

    Parameters
    ----------
    phi : ndarray of complex, shape (...)
        Potential (m²/s per unit source amplitude) in our convention.
    grad_phi : ndarray of complex, shape (..., 3)
        Its gradient (m/s).
    omega, k : float
        Angular frequency (rad/s) and wavenumber (rad/m).
    z : float
        Depth of the points (m, negative).
    g : float
        Gravity (m/s²).
    depth : float
        Water depth (m).

    Returns
    -------
    amplitude : ndarray of complex, shape (...)
        Elevation amplitude a of the equivalent wave (m per unit source) with its phase at the point.
    direction : ndarray of float, shape (...)
        Direction θ (rad) the equivalent wave travels toward.
    wavenumber_ratio : ndarray of float, shape (...)
        |Re k_vec| / k: 1 for a plane wave; far from 1 where the field is not locally plane.
    """
    phi = np.asarray(phi, dtype=complex)
    grad_phi = np.asarray(grad_phi, dtype=complex)
    amp = -1j * omega * phi / (g * depth_factor(k, z, depth))
    with np.errstate(divide="ignore", invalid="ignore"):
        kvec = np.real(1j * grad_phi[..., :2] / phi[..., None])
    kvec = np.nan_to_num(kvec)
    direction = np.arctan2(kvec[..., 1], kvec[..., 0])
    ratio = np.hypot(kvec[..., 0], kvec[..., 1]) / k
    return amp, direction, ratio


def rotate_axisymmetric(x0: np.ndarray, theta: np.ndarray | float) -> np.ndarray:
    """Excitation of an axisymmetric body for heading θ from the one for heading 0.

    A rotation by θ about the vertical axis turns the force (surge, sway) and the moment (roll, pitch)
    vectors by θ; heave and yaw are unchanged. For heading 0 symmetry makes sway, roll and yaw zero.

    Parameters
    ----------
    x0 : ndarray of complex, shape (..., 6)
        Excitation for heading 0, DOFs in :data:`hydro.constants.DOF_NAMES` order.
    theta : array_like of float
        Heading(s) in rad; broadcast against ``x0[..., 0]``.

    Returns
    -------
    ndarray of complex, shape broadcast(x0[..., 0], theta) + (6,)
    """
    x0 = np.asarray(x0, dtype=complex)
    th = np.asarray(theta, dtype=float)
    c, s = np.cos(th), np.sin(th)
    fx, fy, fz, mx, my, mz = (x0[..., i] for i in range(6))
    out = np.stack([c * fx - s * fy, s * fx + c * fy, fz + 0 * c,
                    c * mx - s * my, s * mx + c * my, mz + 0 * c], axis=-1)
    return out


def outgoing_phase(k: float, distance: np.ndarray | float) -> np.ndarray:
    """Phase e^{−ikd} of a wave that has travelled ``distance`` (m) away from the hull (our convention).

    Dividing the ship-induced part of a load by it before interpolating over position leaves a slowly
    varying envelope; multiplying back restores the phase at the actual position.
    """
    return np.exp(-1j * k * np.asarray(distance, dtype=float))
