"""Radiation memory from the frequency-domain coefficients: retardation functions K(t) and A(∞).

Cummins' equation needs, per DOF pair, the retardation function and the infinite-frequency added mass:

    K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω,        A(ω) = A(∞) − (1/ω) ∫₀^∞ K(t) sin(ωt) dt   (Ogilvie 1964).

B is known on the database's frequencies only; below the first one it is taken to fall linearly to
B(0) = 0 (a submerged 3-D body radiates nothing at zero frequency), above the last one to zero (the
submerged AUH's damping decays like e^{2kz}). A(∞) is estimated at every stored frequency from Ogilvie's
relation and averaged; the spread of those estimates is the check of the whole chain. The state-space
fit (:func:`fit_radiation`, :func:`state_space`) uses poles shared by every position and positive
semi-definite residue matrices, so it is stable and passive, and stays so when interpolated.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from hydro.config import check_range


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


# ------------------------------------------------------------------------------------------ state space
class RadiationFit(NamedTuple):
    """K(t) ≈ Σ_j C_j e^{−σ_j t} cos(ω_j t): shared, stable poles; positive semi-definite C_j (passive)."""

    sigma: np.ndarray
    """Decay rates σ_j > 0 (J,), 1/s."""
    omega_c: np.ndarray
    """Centre frequencies ω_j (J,), rad/s."""
    coeff: np.ndarray
    """Coefficient matrices C_j (J, 6, 6), each symmetric positive semi-definite."""
    a_inf: np.ndarray
    """Infinite-frequency added mass (6, 6)."""
    r2_damping: np.ndarray
    """Coefficient of determination of the fitted B(ω) per DOF pair (6, 6) (1 where B is zero)."""
    r2_added_mass: np.ndarray
    """Coefficient of determination of the fitted A(ω) − A(∞) per DOF pair (6, 6)."""


def lorentz_basis(omega: np.ndarray, sigma: np.ndarray, omega_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Damping and added-mass transforms (n, J) of the kernels e^{−σ_j t} cos(ω_j t).

    B_j(ω) = ∫₀^∞ e^{−σt} cos(ω_j t) cos(ωt) dt = ½[σ/(σ² + (ω − ω_j)²) + σ/(σ² + (ω + ω_j)²)] ≥ 0,
    A_j(ω) = −(1/ω) ∫₀^∞ e^{−σt} cos(ω_j t) sin(ωt) dt
           = −(1/2ω)[(ω − ω_j)/(σ² + (ω − ω_j)²) + (ω + ω_j)/(σ² + (ω + ω_j)²)].
    """
    w = np.asarray(omega, dtype=float)[:, None]
    dm, dp = w - omega_c[None, :], w + omega_c[None, :]
    s2 = sigma[None, :] ** 2
    b = 0.5 * (sigma[None, :] / (s2 + dm**2) + sigma[None, :] / (s2 + dp**2))
    a = -0.5 / w * (dm / (s2 + dm**2) + dp / (s2 + dp**2))
    return b, a


def _r2(data: np.ndarray, model: np.ndarray) -> np.ndarray:
    ss = np.sum((data - data.mean(axis=0)) ** 2, axis=0)
    res = np.sum((data - model) ** 2, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ss > 1e-30 * np.max(np.abs(data)) ** 2 + 1e-300, 1.0 - res / ss, 1.0)


def fit_radiation(omegas: np.ndarray, added_mass: np.ndarray, damping: np.ndarray, a_inf: np.ndarray,
                  n_poles: int = 16, sigma_over_spacing: float = 1.0) -> RadiationFit:
    """Fit K(t) with shared poles to B(ω) and A(ω) − A(∞) of a 6 × 6 radiation problem.

    The poles are fixed — centres evenly over the stored band, decay rates a multiple of their spacing —
    so that every position of the database shares them (interpolating the C_j then keeps the model
    stable and, C_j staying positive semi-definite under convex combination, passive). The C_j are fitted
    by linear least squares to B and ω(A − A∞) together, then each is projected onto the positive
    semi-definite cone, which makes B_fit(ω) = Σ C_j B_j(ω) positive semi-definite at every ω.
    """
    from hydro.database import nearest_passive

    check_range("n_poles", n_poles, 2, 200)
    w = np.asarray(omegas, dtype=float)
    centres = np.linspace(w[0], w[-1], int(n_poles))
    sigma = np.full_like(centres, sigma_over_spacing * (centres[1] - centres[0]))
    bb, ba = lorentz_basis(w, sigma, centres)
    design = np.concatenate([bb, w[:, None] * ba], axis=0)  # (2n, J)
    da = np.asarray(added_mass, dtype=float) - a_inf[None]
    target = np.concatenate([np.asarray(damping, dtype=float), w[:, None, None] * da], axis=0).reshape(2 * len(w), 36)
    coef, *_ = np.linalg.lstsq(design, target, rcond=None)
    coef = coef.reshape(len(centres), 6, 6)
    # project in DOF-scaled coordinates (a congruence, which keeps positive semi-definiteness) so that the
    # small rotational terms are not swamped by the translational ones
    scale_sq = np.abs(target.reshape(2 * len(w), 6, 6)).max(axis=0).diagonal().copy()
    scale = 1.0 / np.sqrt(np.where(scale_sq > 0.0, scale_sq, 1.0))
    sc = np.outer(scale, scale)
    coef = np.stack([nearest_passive(0.5 * (c + c.T) * sc) / sc for c in coef])
    b_fit = np.einsum("nj,jab->nab", bb, coef)
    a_fit = np.einsum("nj,jab->nab", ba, coef)
    n = len(w)
    r2_b = _r2(np.asarray(damping, dtype=float).reshape(n, 36), b_fit.reshape(n, 36)).reshape(6, 6)
    r2_a = _r2(da.reshape(n, 36), a_fit.reshape(n, 36)).reshape(6, 6)
    return RadiationFit(sigma, centres, coef, np.asarray(a_inf, dtype=float), r2_b, r2_a)


def fitted_kernel(fit: RadiationFit, t_s: np.ndarray) -> np.ndarray:
    """K_fit(t) (m, 6, 6) of a :class:`RadiationFit`."""
    t = np.asarray(t_s, dtype=float)[:, None]
    phi = np.exp(-fit.sigma[None, :] * t) * np.cos(fit.omega_c[None, :] * t)  # (m, J)
    return np.einsum("mj,jab->mab", phi, fit.coeff)


def state_space(fit: RadiationFit) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of ẋ = A x + B v, F_rad,memory = −C x with impulse response C e^{At} B = K_fit(t).

    Two states per pole and DOF: the pair (x_c, x_s) of ẋ_c = −σ x_c − ω_j x_s + v, ẋ_s = ω_j x_c − σ x_s
    has x_c = ∫ e^{−σ(t−τ)} cos(ω_j (t−τ)) v(τ) dτ. States are ordered (pole, c/s, DOF); A is stable
    (eigenvalues −σ_j ± iω_j).
    """
    nj = len(fit.sigma)
    n = 12 * nj
    a = np.zeros((n, n))
    b = np.zeros((n, 6))
    c = np.zeros((6, n))
    eye = np.eye(6)
    for j, (s, wj) in enumerate(zip(fit.sigma, fit.omega_c, strict=True)):
        ic, is_ = slice(12 * j, 12 * j + 6), slice(12 * j + 6, 12 * j + 12)
        a[ic, ic], a[ic, is_] = -s * eye, -wj * eye
        a[is_, ic], a[is_, is_] = wj * eye, -s * eye
        b[ic] = eye
        c[:, ic] = fit.coeff[j]
    return a, b, c
