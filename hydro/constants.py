"""Physical constants and unit conversions: the only place they are written."""

from __future__ import annotations

import math

RHO_SEAWATER = 1025.0
"""Density of sea water in kg/m³ (the reference study's value, NOTES.md)."""

G = 9.81
"""Gravitational acceleration in m/s²."""

KNOT = 1852.0 / 3600.0
"""One knot in m/s (international nautical mile per hour)."""

KGF = 9.80665
"""One kilogram-force in N (standard gravity)."""

DEEP_KH = 20.0
"""Beyond this k·h (wavenumber times depth) the water counts as deep: tanh kh = 1 to 8e-18, and cosh ratios are
taken as exponentials (which do not overflow)."""

LLOYD_EQUIVALENT = 8.0 / (3.0 * math.pi)
"""Equivalent linearisation of quadratic drag b|v|v for a sinusoidal v of amplitude V: B_eq = (8/3π) b V, the
first harmonic's share (Lloyd's energy equivalence)."""

DOF_NAMES: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""Rigid-body degrees of freedom, in this order everywhere (translations in m, rotations in rad)."""

Y_MIRROR_SIGNS: tuple[float, ...] = (1.0, -1.0, 1.0, -1.0, 1.0, -1.0)
"""Sign each DOF takes under the reflection y → -y (port/starboard mirror in the ship frame)."""


def deg2rad(angle_deg: float) -> float:
    """Convert degrees to radians."""
    return angle_deg * math.pi / 180.0


def rad2deg(angle_rad: float) -> float:
    """Convert radians to degrees."""
    return angle_rad * 180.0 / math.pi


def kn2ms(speed_kn: float) -> float:
    """Convert knots to m/s."""
    return speed_kn * KNOT


def deep_water_wavenumber(omega: float, g: float = G) -> float:
    """Wavenumber k = ω²/g of a deep-water wave (rad/m) for ω in rad/s."""
    return omega * omega / g


def wavenumber(omega: float, depth: float = math.inf, g: float = G) -> float:
    """Wavenumber (rad/m) from the linear dispersion relation ω² = g k tanh(k h).

    Parameters
    ----------
    omega : float
        Angular frequency in rad/s (> 0).
    depth : float
        Water depth in m (default infinite).
    g : float
        Gravitational acceleration in m/s².
    """
    if omega <= 0.0:
        raise ValueError(f"omega must be > 0 rad/s, got {omega}")
    if depth <= 0.0:
        raise ValueError(f"depth must be > 0 m or inf, got {depth}")
    k = omega * omega / g
    if math.isinf(depth) or k * depth > DEEP_KH:
        return k
    # Newton iterations on f(k) = g k tanh(k h) - ω², started from the deep-water value.
    for _ in range(50):
        t = math.tanh(k * depth)
        f = g * k * t - omega * omega
        df = g * t + g * k * depth * (1.0 - t * t)
        step = f / df
        k -= step
        if abs(step) < 1e-12 * k:
            break
    return k
