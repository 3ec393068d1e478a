"""Wave spectra (one-sided, in rad/s): Pierson–Moskowitz and JONSWAP, two-parameter (Hs, Tp) forms.

The reference study's eqs. 12–14 contain errors (NOTES.md); these are the standard forms, tested
against their own moments (m0 = Hs²/16, peak at ωp = 2π/Tp).
"""

from __future__ import annotations

import math

import numpy as np

from hydro.config import check_range

JONSWAP_SIGMA_LOW = 0.07
"""JONSWAP peak width below the peak (Hasselmann et al. 1973)."""
JONSWAP_SIGMA_HIGH = 0.09
"""JONSWAP peak width above the peak."""


def pierson_moskowitz(omega: np.ndarray, hs_m: float, tp_s: float) -> np.ndarray:
    """Pierson–Moskowitz (Bretschneider, ITTC two-parameter) spectrum S(ω) in m²·s/rad.

    S(ω) = (5/16) Hs² ωp⁴ ω⁻⁵ exp(−(5/4)(ωp/ω)⁴), ωp = 2π/Tp.
    """
    check_range("hs_m", hs_m, 0.0, 30.0)
    check_range("tp_s", tp_s, 0.5, 40.0)
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / tp_s
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = 5.0 / 16.0 * hs_m**2 * wp**4 * w**-5.0 * np.exp(-1.25 * (wp / w) ** 4)
    return np.where(w > 0.0, s, 0.0)


def jonswap(omega: np.ndarray, hs_m: float, tp_s: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP spectrum S(ω) in m²·s/rad, normalised so that its m0 is exactly Hs²/16.

    S(ω) = α S_PM(ω) γ^r, r = exp(−(ω − ωp)²/(2σ²ωp²)); α is computed by quadrature.
    """
    check_range("gamma", gamma, 1.0, 10.0)
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / tp_s

    def shape(x: np.ndarray) -> np.ndarray:
        sig = np.where(x <= wp, JONSWAP_SIGMA_LOW, JONSWAP_SIGMA_HIGH)
        return pierson_moskowitz(x, hs_m, tp_s) * gamma ** np.exp(-((x - wp) ** 2) / (2 * sig**2 * wp**2))

    grid = np.linspace(0.05 * wp, 20.0 * wp, 20000)
    m0 = np.trapezoid(shape(grid), grid)
    alpha = (hs_m**2 / 16.0) / m0 if m0 > 0 else 0.0
    return alpha * shape(w)


def spectrum(name: str, omega: np.ndarray, hs_m: float, tp_s: float, gamma: float = 3.3) -> np.ndarray:
    """Spectrum by name: ``pm`` (Pierson–Moskowitz) or ``jonswap``."""
    if name == "pm":
        return pierson_moskowitz(omega, hs_m, tp_s)
    if name == "jonswap":
        return jonswap(omega, hs_m, tp_s, gamma)
    raise ValueError(f"spectrum = {name!r}; allowed: 'pm', 'jonswap'")
