"""Seeded synthesis of a sea state as a sum of regular wave components.

η(x, y, t) = Σ a_n cos(ω_n t − k_n (x cos β_n + y sin β_n) + φ_n)   (ship frame, our e^{+iωt} convention)

Frequencies: one per bin of width Δω, drawn uniformly within its bin (the reference study's eq. 15), so
that the record does not repeat within 2π/Δω; the wavenumber is computed from the drawn frequency with
the finite-depth dispersion relation. Amplitudes: a_n = √(2 S(ω_n) Δω) (the study's form, default) or
Rayleigh-distributed with the same mean square (the Gaussian-sea model). Phases uniform. Headings: the
mean heading (long-crested, default) or drawn from a spreading function (short-crested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydro.constants import G, wavenumber
from hydro.frames import earth_to_ship
from hydro.sea.spectra import check_sea, spectrum, spreading
from hydro.validation import check_range


@dataclass(frozen=True)
class SeaState:
    """The components of a synthesised sea (arrays of shape (n,)); built by :func:`synthesise`."""

    omega: np.ndarray
    """Angular frequencies, rad/s."""
    k: np.ndarray
    """Wavenumbers, rad/m."""
    amplitude: np.ndarray
    """Amplitudes, m."""
    phase: np.ndarray
    """Phases, rad."""
    heading: np.ndarray
    """Directions the components travel toward, rad (ship frame)."""

    def elevation(self, t_s: np.ndarray | float, x_s: float = 0.0, y_s: float = 0.0) -> np.ndarray:
        """Surface elevation (m) at ship-frame point (x, y) m, for times ``t_s`` (s), shape of ``t_s``."""
        t = np.asarray(t_s, dtype=float)
        arg = (self.omega[:, None] * t.ravel()[None, :]
               - (self.k * (x_s * np.cos(self.heading) + y_s * np.sin(self.heading)))[:, None]
               + self.phase[:, None])
        return (self.amplitude[:, None] * np.cos(arg)).sum(axis=0).reshape(t.shape)

    def elevation_earth(self, t_s: np.ndarray | float, north_m: float, east_m: float, ship_heading: float,
                        ship_origin_n: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """Surface elevation (m) at the earth-frame (NED) point (north, east).

        The ship is at ``ship_origin_n`` with compass heading ``ship_heading`` (rad); the components'
        headings are in the ship frame.
        """
        p = earth_to_ship(np.array([north_m, east_m, 0.0]), ship_heading, ship_origin_n)
        return self.elevation(t_s, float(p[0]), float(p[1]))

    @property
    def significant_height(self) -> float:
        """4 √m0 of the components, m."""
        return 4.0 * math.sqrt(0.5 * float(np.sum(self.amplitude**2)))


def synthesise(spectrum_name: str, hs_m: float, tp_s: float, *, seed: int, n_components: int = 200,
               omega_min_rad_s: float | None = None, omega_max_rad_s: float | None = None,
               heading: float = 0.0, random_amplitudes: bool = False, spreading_kind: str | None = None,
               spreading_s: float = 10.0, depth_m: float = math.inf, gamma: float | None = 3.3,
               g: float = G) -> SeaState:
    """A seeded sea state.

    Parameters
    ----------
    spectrum_name : {"pm", "jonswap"}
        Frequency spectrum (:func:`hydro.sea.spectra.spectrum`).
    hs_m, tp_s : float
        Significant wave height (m) and peak period (s).
    seed : int
        Seed of the random frequencies, phases, amplitudes and headings.
    n_components : int
        Number of components (one per frequency bin).
    omega_min_rad_s, omega_max_rad_s : float, optional
        Frequency band; default 0.5 ωp to 4 ωp.
    heading : float
        Mean wave heading, rad.
    random_amplitudes : bool
        Rayleigh-distributed amplitudes instead of a_n = √(2SΔω).
    spreading_kind : {None, "cos2s", "cosn"}
        Short-crested spreading of the headings; ``None`` for a long-crested sea.
    spreading_s : float
        Spreading exponent.
    depth_m : float
        Water depth, m.
    gamma : float or None
        JONSWAP peak enhancement (None: DNV rule).
    g : float
        Gravity, m/s².
    """
    check_sea(hs_m, tp_s)
    check_range("n_components", n_components, 1, 100_000)
    rng = np.random.default_rng(seed)
    wp = 2.0 * math.pi / tp_s
    lo = 0.5 * wp if omega_min_rad_s is None else omega_min_rad_s
    hi = 4.0 * wp if omega_max_rad_s is None else omega_max_rad_s
    check_range("omega_min_rad_s", lo, 0.0, hi, lo_open=True, hi_open=True)
    n = int(n_components)
    edges = np.linspace(lo, hi, n + 1)
    dw = edges[1] - edges[0]
    omega = edges[:-1] + dw * rng.uniform(size=n)  # one random frequency per bin (eq. 15)
    k = np.array([wavenumber(w, depth_m, g) for w in omega])
    s = spectrum(spectrum_name, omega, hs_m, tp_s, gamma)
    mean_sq = 2.0 * s * dw
    amp = np.sqrt(-mean_sq * np.log(1.0 - rng.uniform(size=n))) if random_amplitudes else np.sqrt(mean_sq)
    phase = rng.uniform(0.0, 2.0 * math.pi, size=n)
    if spreading_kind is None:
        head = np.full(n, float(heading))
    else:
        grid = np.linspace(heading - math.pi, heading + math.pi, 4001)
        cdf = np.cumsum(spreading(grid, heading, spreading_kind, spreading_s))
        cdf /= cdf[-1]
        head = np.interp(rng.uniform(size=n), cdf, grid)
    return SeaState(omega=omega, k=k, amplitude=amp, phase=phase, heading=head)
