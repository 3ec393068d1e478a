"""Radiation memory from the frequency-domain coefficients: retardation functions K(t) and A(∞).

Cummins' equation needs, per DOF pair, the retardation function and the infinite-frequency added mass:

    K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω,        A(ω) = A(∞) − (1/ω) ∫₀^∞ K(t) sin(ωt) dt   (Ogilvie 1964).

B is known on the database's frequencies only; below the first one it is taken to fall linearly to
B(0) = 0 (a submerged 3-D body radiates nothing at zero frequency), above the last one to zero (the
submerged AUH's damping decays like e^{2kz}). A(∞) is estimated at every stored frequency from Ogilvie's
relation and averaged; the spread of those estimates is the check of the whole chain. The time domain's
state-space memory is fitted in :mod:`hydro.sim.memory`.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from hydro.validation import check_range


def _padded(omegas: np.ndarray, damping: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and damping with ω = 0 (B = 0) prepended; damping shape (n, ...)."""
    w = np.concatenate([[0.0], np.asarray(omegas, dtype=float)])
    b = np.concatenate([np.zeros_like(damping[:1]), damping], axis=0)
    return w, b


def retardation(omegas: np.ndarray, damping: np.ndarray, t_s: np.ndarray) -> np.ndarray:
    """K(t) for times ``t_s`` (m,) from B(ω) (n, …) on ascending ``omegas`` (n,), rad/s.

    The cosine transform of the piecewise-linear B(ω) is taken in closed form on each interval
    [ω_a, ω_b] (∫ (b_a + s(ω − ω_a)) cos ωt dω = [(b_a + s(ω − ω_a)) sin(ωt)/t + s cos(ωt)/t²]), so the
    result does not alias at long t.

    Returns
    -------
    ndarray, shape (m, …), in the units of B per second.
    """
    damping = np.asarray(damping, dtype=float)
    w, b = _padded(omegas, damping)
    flat = b.reshape(len(w), -1)  # (n + 1, P)
    t = np.asarray(t_s, dtype=float)[:, None, None]  # (m, 1, 1)
    wa, wb = w[:-1, None], w[1:, None]  # (n, 1)
    ba, bb = flat[:-1], flat[1:]  # (n, P)
    slope = (bb - ba) / (wb - wa)
    with np.errstate(divide="ignore", invalid="ignore"):
        prim_b = bb * np.sin(wb * t) / t + slope * np.cos(wb * t) / t**2
        prim_a = ba * np.sin(wa * t) / t + slope * np.cos(wa * t) / t**2
        val = np.sum(prim_b - prim_a, axis=1)  # (m, P)
    at_zero = np.sum(0.5 * (ba + bb) * (wb - wa), axis=0)  # t = 0: the trapezoid area
    val = np.where(t[:, 0] == 0.0, at_zero[None, :], val)
    return (2.0 / np.pi * val).reshape((len(t),) + damping.shape[1:])


class InfiniteFrequencyAddedMass(NamedTuple):
    """A(∞) from Ogilvie's relation, with the spread of its per-frequency estimates."""

    value: np.ndarray
    """A(∞), mean of the per-frequency estimates (…)."""
    spread: np.ndarray
    """Standard deviation of the per-frequency estimates (…); small when A, B and K are consistent."""
    estimates: np.ndarray
    """Per-frequency estimates (n, …)."""


def added_mass_infinite(omegas: np.ndarray, added_mass: np.ndarray, damping: np.ndarray,
                        t_max_s: float = 120.0, dt_s: float = 0.01) -> InfiniteFrequencyAddedMass:
    """Estimate A(∞) = A(ω) + (1/ω) ∫₀^T K(t) sin(ωt) dt at every stored ω and average.

    Parameters
    ----------
    omegas : ndarray, shape (n,)
        Ascending frequencies, rad/s.
    added_mass, damping : ndarray, shape (n, …)
        A(ω) and B(ω).
    t_max_s, dt_s : float
        Length and step of the K(t) record (s); K must have died out by ``t_max_s``.
    """
    check_range("t_max_s", t_max_s, 0.0, 1e5, lo_open=True)
    check_range("dt_s", dt_s, 0.0, t_max_s, lo_open=True)
    w = np.asarray(omegas, dtype=float)
    b = np.asarray(damping, dtype=float)
    ogilvie = _ogilvie_matrix(w.tobytes(), float(t_max_s), float(dt_s))  # (n, n)
    est = np.asarray(added_mass, dtype=float) + np.tensordot(ogilvie, b, axes=(1, 0))
    return InfiniteFrequencyAddedMass(est.mean(axis=0), est.std(axis=0), est)


@functools.lru_cache(maxsize=16)
def _ogilvie_matrix(omegas: bytes, t_max_s: float, dt_s: float) -> np.ndarray:
    """L (n, n) with (1/ω_i) ∫₀^T K(t) sin(ω_i t) dt = Σ_j L_ij B(ω_j), for K from :func:`retardation`.

    K is linear in B, and so is Ogilvie's integral: built once per frequency grid (the K(t) record of every DOF pair
    took 50 ms per call, and a coefficient table asks once per node).
    """
    w = np.frombuffer(omegas, dtype=float)
    t = np.arange(0.0, t_max_s + 0.5 * dt_s, dt_s)
    k = retardation(w, np.eye(len(w)), t)  # (m, n): K(t) of a unit B at each stored ω
    sin = np.sin(np.outer(w, t))  # (n, m)
    return np.asarray((sin * np.gradient(t)[None, :]) @ k / w[:, None])
