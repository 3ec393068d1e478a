"""Wave spectra (one-sided, in rad/s) and directional spreading.

Pierson–Moskowitz in its two-parameter (Hs, Tp) and wind-speed forms, JONSWAP (γ, σa, σb; γ by the DNV
rule as an option), cos-2s and cosⁿ spreading. The reference study's eqs. 12–14 differ from these
standard forms (NOTES.md): its exponent constant 0.78 g⁴ should be 0.74 g⁴ (the wind-speed form, with
U at 19.5 m), its U = 6.85·Hs should read U = 6.85·√Hs (from Hs = 0.21 U²/g), and ω0 = 0.4√(g/Hs) is the
spectral peak, not a resonance. Tested against their own moments (m0 = Hs²/16, peak at ωp = 2π/Tp).
"""

from __future__ import annotations

import math

import numpy as np

from hydro.validation import check_range

JONSWAP_SIGMA_LOW = 0.07
"""JONSWAP peak width below the peak (Hasselmann et al. 1973)."""
JONSWAP_SIGMA_HIGH = 0.09
"""JONSWAP peak width above the peak."""
HS_MAX_M = 30.0
"""Largest significant wave height the sea functions accept, m (twice the highest measured: a guard on typos)."""
TP_RANGE_S = (0.5, 40.0)
"""Peak periods the sea functions accept, s."""


def check_sea(hs_m: float, tp_s: float | None = None, *, wave: bool = False) -> None:
    """Hs (and Tp) within the sea functions' bounds (``wave``: Hs > 0), else a ``ValueError`` naming them."""
    check_range("hs_m", hs_m, 0.0, HS_MAX_M, lo_open=wave)
    if tp_s is not None:
        check_range("tp_s", tp_s, *TP_RANGE_S)


def pierson_moskowitz(omega: np.ndarray, hs_m: float, tp_s: float) -> np.ndarray:
    """Pierson–Moskowitz (Bretschneider, ITTC two-parameter) spectrum S(ω) in m²·s/rad.

    S(ω) = (5/16) Hs² ωp⁴ ω⁻⁵ exp(−(5/4)(ωp/ω)⁴), ωp = 2π/Tp.
    """
    check_sea(hs_m, tp_s)
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / tp_s
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = 5.0 / 16.0 * hs_m**2 * wp**4 * w**-5.0 * np.exp(-1.25 * (wp / w) ** 4)
    return np.where(w > 0.0, s, 0.0)


PM_ALPHA = 8.1e-3
"""Phillips constant of the Pierson–Moskowitz spectrum (the study's 0.78 = α g² for g = 9.81)."""
PM_BETA = 0.74
"""Exponent constant of the wind-speed Pierson–Moskowitz form (wind at 19.5 m above the sea)."""


def pierson_moskowitz_wind(omega: np.ndarray, wind_speed_m_s: float, g: float = 9.81) -> np.ndarray:
    """Pierson–Moskowitz spectrum from the wind speed U at 19.5 m: S = α g² ω⁻⁵ exp(−β (g/(Uω))⁴), m²·s/rad.

    Its significant height is Hs = 2√(α/β) U²/g ≈ 0.21 U²/g and its peak ωp = (4β/5)^{1/4} g/U ≈ 0.88 g/U.
    """
    check_range("wind_speed_m_s", wind_speed_m_s, 0.0, 60.0, lo_open=True)
    w = np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = PM_ALPHA * g * g * w**-5.0 * np.exp(-PM_BETA * (g / (wind_speed_m_s * w)) ** 4)
    return np.where(w > 0.0, s, 0.0)


def dnv_gamma(hs_m: float, tp_s: float) -> float:
    """JONSWAP peak enhancement by the DNV rule (DNV-RP-C205 §3.5.5.5) from Tp/√Hs."""
    check_sea(hs_m, wave=True)
    r = tp_s / math.sqrt(hs_m)
    if r <= 3.6:
        return 5.0
    if r >= 5.0:
        return 1.0
    return math.exp(5.75 - 1.15 * r)


def jonswap(omega: np.ndarray, hs_m: float, tp_s: float, gamma: float | None = 3.3,
            sigma_a: float = JONSWAP_SIGMA_LOW, sigma_b: float = JONSWAP_SIGMA_HIGH) -> np.ndarray:
    """JONSWAP spectrum S(ω) in m²·s/rad, normalised so that its m0 is exactly Hs²/16.

    S(ω) = α S_PM(ω) γ^r, r = exp(−(ω − ωp)²/(2σ²ωp²)) with σ = σa below the peak and σb above;
    α is computed by quadrature; ``gamma=None`` takes γ from the DNV rule (:func:`dnv_gamma`).
    """
    if gamma is None:
        gamma = dnv_gamma(hs_m, tp_s)
    check_range("gamma", gamma, 1.0, 10.0)
    check_range("sigma_a", sigma_a, 0.0, 1.0, lo_open=True)
    check_range("sigma_b", sigma_b, 0.0, 1.0, lo_open=True)
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / tp_s

    def shape(x: np.ndarray) -> np.ndarray:
        sig = np.where(x <= wp, sigma_a, sigma_b)
        return pierson_moskowitz(x, hs_m, tp_s) * gamma ** np.exp(-((x - wp) ** 2) / (2 * sig**2 * wp**2))

    grid = np.linspace(0.05 * wp, 20.0 * wp, 20000)
    m0 = np.trapezoid(shape(grid), grid)
    alpha = (hs_m**2 / 16.0) / m0 if m0 > 0 else 0.0
    return alpha * shape(w)


def spectrum(name: str, omega: np.ndarray, hs_m: float, tp_s: float, gamma: float | None = 3.3) -> np.ndarray:
    """Spectrum by name: ``pm`` (Pierson–Moskowitz) or ``jonswap`` (``gamma=None``: the DNV rule)."""
    if name == "pm":
        return pierson_moskowitz(omega, hs_m, tp_s)
    if name == "jonswap":
        return jonswap(omega, hs_m, tp_s, gamma)
    raise ValueError(f"spectrum = {name!r}; allowed: 'pm', 'jonswap'")


def spreading(theta: np.ndarray, mean_heading: float, kind: str = "cos2s", s: float = 10.0) -> np.ndarray:
    """Directional spreading D(θ) (1/rad, ∫D dθ = 1) about ``mean_heading`` (rad).

    ``cos2s``: D ∝ cos^{2s}((θ − θ0)/2) over the circle (Longuet-Higgins); ``cosn``: D ∝ cosⁿ(θ − θ0)
    within ±π/2 (n = ``s``). The normalisation is computed by quadrature.
    """
    check_range("spreading exponent s", s, 0.0, 200.0, lo_open=True)
    th = np.asarray(theta, dtype=float)
    grid = np.linspace(-math.pi, math.pi, 20001)

    def shape(x: np.ndarray) -> np.ndarray:
        d = np.angle(np.exp(1j * (x - mean_heading)))
        if kind == "cos2s":
            return np.cos(0.5 * d) ** (2.0 * s)
        if kind == "cosn":
            return np.where(np.abs(d) < 0.5 * math.pi, np.abs(np.cos(d)) ** s, 0.0)
        raise ValueError(f"spreading = {kind!r}; allowed: 'cos2s', 'cosn'")

    return shape(th) / np.trapezoid(shape(grid + mean_heading), grid)
