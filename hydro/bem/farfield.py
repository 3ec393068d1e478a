"""Small-body load model: the AUH in the wave field that the ship scatters and radiates.

Far from the hull (beyond the multibody grid) the AUH, 1 m across, is small against the ship and, at
most frequencies, against the waves. Its load from the ship's scattered and radiated waves is built from
the local flow at its centre — velocity u and strain φ_xz = ∂u_z/∂x, φ_yz = ∂u_z/∂y, from the ship-alone
solution at field points — and from its own coefficients (our e^{+iωt} convention, u̇ = iωu):

    F_x = c_h iω u_x,   F_y = c_h iω u_y,   F_z = c_v iω u_z,
    M_y = α iω u_x + β iω φ_xz,   M_x = −α iω u_y − β iω φ_yz,   M_z = 0 (axisymmetric hull).

α = ρV·BG + A_51 is G.I. Taylor's uniform-acceleration moment about the CG (buoyancy BG above the CG
plus the surge-pitch added mass); c_h, c_v and β are fixed, frequency by frequency, so that the model
reproduces the AUH-alone excitation in a plane wave exactly (in long waves c_h → ρV + A_11 and
c_v → ρV + A_33, Taylor's small-body limit). A plane-wave-only model (equivalent amplitude and direction
from φ and its phase gradient) was tried first and failed where the field is not locally plane: at the
nodes of the ship's antisymmetric radiated waves and in its near field at low frequency.

For a field of waves alone (any superposition of plane waves of one frequency: the ship's scattered and
radiated waves away from its hull) the model is not an approximation for a body of revolution: each plane
wave's load is reproduced exactly, by calibration at heading 0 and by rotation, and load and kinematics are
both linear in the waves' amplitudes. (Put another way, a body of revolution feels only the axisymmetric and
the first azimuthal harmonics of the field about its axis, and those are set by u at its centre.) What it
leaves out is the AUH's own waves coming back off the hull, and the local flow beside the hull; and it is
exact only for the body on which it is calibrated, so the database calibrates it on the multibody's AUH mesh,
on which the ship's increment is defined.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydro.constants import DEEP_KH


def depth_factor(k: float, z: np.ndarray | float, depth: float = math.inf) -> np.ndarray:
    """Vertical decay f(z) of a linear wave's potential: e^{kz}, or cosh(k(z+h))/cosh(kh) in depth h (m)."""
    z = np.asarray(z, dtype=float)
    if math.isinf(depth) or k * depth > DEEP_KH:
        return np.exp(k * z)
    return np.cosh(k * (z + depth)) / np.cosh(k * depth)


class SmallBodyModel(NamedTuple):
    """Coefficients of the small-body load model at one frequency and depth (complex)."""

    c_h: complex
    """Horizontal force per unit horizontal fluid acceleration, kg."""
    c_v: complex
    """Vertical force per unit vertical fluid acceleration, kg."""
    alpha: complex
    """Pitch moment per unit surge fluid acceleration, kg·m."""
    beta: complex
    """Pitch moment per unit rate of strain iω φ_xz, kg·m²."""


def vertical_wavenumber(k: float, z: float, depth: float = math.inf) -> float:
    """f'(z)/f(z) of a linear wave's potential, rad/m: k in deep water, k tanh(k(z + h)) in depth h."""
    if math.isinf(depth) or k * depth > DEEP_KH:
        return k
    return k * math.tanh(k * (z + depth))


def plane_wave_kinematics(omega: float, k: float, z: float, g: float, heading: float = 0.0,
                          depth: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (3,) and strain (φ_xz, φ_yz) (2,) at (0, 0, z) of a unit-amplitude wave, our convention.

    φ = (i g / ω) f(z) e^{−ik(x cos β + y sin β)}.
    """
    phi = 1j * g / omega * float(depth_factor(k, z, depth))
    kz = vertical_wavenumber(k, z, depth)
    c, s = math.cos(heading), math.sin(heading)
    u = np.array([-1j * k * c * phi, -1j * k * s * phi, kz * phi])
    strain = np.array([-1j * k * c * u[2], -1j * k * s * u[2]])
    return u, strain


def small_body_model(x0: np.ndarray, added_mass: np.ndarray, rho_volume: float, bg: float, omega: float,
                     k: float, z: float, g: float, depth: float = math.inf) -> SmallBodyModel:
    """Calibrate the small-body model on the AUH-alone excitation ``x0`` (heading 0, phase at the CG).

    Parameters
    ----------
    x0 : ndarray of complex, shape (6,)
        AUH-alone excitation in a unit wave travelling toward +x, at depth z, our convention.
    added_mass : ndarray, shape (6, 6)
        AUH-alone added mass about the CG at (ω, z).
    rho_volume : float
        Displaced mass ρV, kg.
    bg : float
        Height of the centre of buoyancy above the CG, m.
    omega, k : float
        Angular frequency (rad/s) and wavenumber (rad/m).
    z : float
        Depth of the CG, m.
    g : float
        Gravity, m/s².
    depth : float
        Water depth, m.
    """
    u, strain = plane_wave_kinematics(omega, k, z, g, 0.0, depth)
    iw = 1j * omega
    alpha = rho_volume * bg + float(added_mass[4, 0])
    return SmallBodyModel(c_h=complex(x0[0] / (iw * u[0])), c_v=complex(x0[2] / (iw * u[2])), alpha=alpha,
                          beta=complex((x0[4] - alpha * iw * u[0]) / (iw * strain[0])))


def wave_strain(u: np.ndarray, k_v: float) -> np.ndarray:
    """Strain (φ_xz, φ_yz) (..., 2) of a field of waves alone from its velocity ``u`` (..., 3).

    Every component of a linear wave's potential decays with depth as f(z), so ∂u_x/∂z = (f'/f) u_x = k_v u_x,
    with k_v = :func:`vertical_wavenumber` (k in deep water). Exact for any superposition of waves of one
    frequency, not for the local (non-wave) flow beside a hull.
    """
    u = np.asarray(u, dtype=complex)
    return k_v * u[..., :2]


def small_body_load(model: SmallBodyModel, omega: float, u: np.ndarray, strain: np.ndarray) -> np.ndarray:
    """Load (..., 6) on the AUH from the local flow: velocity ``u`` (..., 3), strain ``strain`` (..., 2)."""
    u = np.asarray(u, dtype=complex)
    strain = np.asarray(strain, dtype=complex)
    iw = 1j * omega
    ux, uy, uz = u[..., 0], u[..., 1], u[..., 2]
    return np.stack([model.c_h * iw * ux, model.c_h * iw * uy, model.c_v * iw * uz,
                     -model.alpha * iw * uy - model.beta * iw * strain[..., 1],
                     model.alpha * iw * ux + model.beta * iw * strain[..., 0], 0.0 * ux], axis=-1)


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
