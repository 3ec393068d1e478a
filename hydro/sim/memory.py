"""Radiation memory of the seakeeping layer: a common-pole state-space fit with K̂(0) = 0, stable and passive.

Cummins' memory μ(t) = ∫₀ᵗ K(t − τ) ξ̇(τ) dτ has the frequency response

    K̂(iω) = ∫₀^∞ K(t) e^{−iωt} dt = B(ω) + iω (A(ω) − A∞).

It is fitted as a sum over J poles shared by every DOF pair and every position of the AUH,

    K̂(s) ≈ Σ_j C_j h_j(s),    h_j(s) = s / (s² + 2ζ ω_j s + ω_j²),

a band-pass per pole with C_j symmetric positive semi-definite (6 × 6). That basis keeps three truths of
radiation by construction, whatever the data:

- **zero at zero frequency**, h_j(0) = 0: a steady velocity meets no memory force (a submerged body radiates no
  wave at ω = 0), so slow manoeuvring feels no false drag from the memory;
- **passivity**, Re h_j(iω) = 2ζω_jω² / ((ω_j² − ω²)² + 4ζ²ω_j²ω²) ≥ 0 with C_j ⪰ 0, so the fitted B(ω) is
  positive semi-definite at every ω and the memory only takes energy out; convex combinations of fits (the
  interpolation between nodes) stay passive;
- **stability**, poles λ_j = −ζω_j ± iω_j√(1 − ζ²) in the left half-plane, the same at every node.

In the time domain each pole is one complex state per DOF, ż = λ z + ξ̇ (z = x_c + i x_s, the responses of
e^{−σt}cos ω_d t and e^{−σt}sin ω_d t, σ = ζω_j, ω_d = ω_j√(1 − ζ²)), and h_j's impulse response is
e^{−σt}(cos ω_d t − (σ/ω_d) sin ω_d t), so μ = Σ_j C_j (x_c,j − (σ_j/ω_d,j) x_s,j).

The data: the node's A(ω), B(ω) on the database's band (to 3.5 rad/s), continued to ``omega_max`` (8 rad/s by
default) with the AUH alone's solved coefficients at the node's depth plus the ship's increment at the top of
the band (held for A, scaled with the AUH alone's damping for B), and the AUH alone's solved A∞ plus the same
increment. The C_j come from linear least squares on B and ω(A − A∞) in DOF-scaled coordinates, each projected
onto the positive semi-definite cone. :func:`memory_response` gives the fitted K̂(iω) for judging a fit by the
motion RAO it produces (:func:`hydro.sim.model.steady_response`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from hydro.validation import check_range

N_POLES = 20
"""Poles of the default fit, log-spaced over [ω_min, ω_max]."""
POLE_DAMPING = 0.1
"""Damping ratio ζ of every pole (centres ≈ 1.21 apart): chosen by the motion RAOs it gives (docs/physics.md)."""
OMEGA_MAX = 8.0
"""Upper end of the fitted band, rad/s: past the AUH's damping peak even just under the surface."""


class MemoryFit(NamedTuple):
    """K̂(s) ≈ Σ_j C_j s / (s² + 2ζω_j s + ω_j²): common poles, C_j ⪰ 0 (see the module docstring)."""

    sigma: np.ndarray
    """Decay rates σ_j = ζ ω_j (J,), 1/s."""
    omega_d: np.ndarray
    """Damped frequencies ω_j √(1 − ζ²) (J,), rad/s."""
    coeff: np.ndarray
    """Residue matrices C_j (J, 6, 6), symmetric positive semi-definite, kg/s."""
    a_inf: np.ndarray
    """Infinite-frequency added mass (6, 6) the fit is relative to."""
    r2_damping: np.ndarray
    """Coefficient of determination of the fitted B(ω) per DOF pair (6, 6) (1 where B is zero)."""
    r2_added_mass: np.ndarray
    """Coefficient of determination of the fitted A(ω) − A∞ per DOF pair (6, 6)."""


def poles(n_poles: int = N_POLES, omega_min: float = 0.2, omega_max: float = OMEGA_MAX,
          damping_ratio: float = POLE_DAMPING) -> tuple[np.ndarray, np.ndarray]:
    """The shared poles: decay rates σ_j and damped frequencies ω_d,j (J,) of log-spaced centres."""
    check_range("n_poles", n_poles, 2, 200)
    check_range("damping_ratio", damping_ratio, 0.0, 1.0, lo_open=True, hi_open=True)
    check_range("omega_min (rad/s)", omega_min, 0.0, omega_max, lo_open=True, hi_open=True)
    w0 = np.geomspace(omega_min, omega_max, int(n_poles))
    return damping_ratio * w0, w0 * np.sqrt(1.0 - damping_ratio**2)


def basis(omega: np.ndarray, sigma: np.ndarray, omega_d: np.ndarray) -> np.ndarray:
    """h_j(iω) (n, J) complex: the band-pass iω / (ω_0² − ω² + 2iσω), ω_0² = σ² + ω_d²."""
    w = np.asarray(omega, dtype=float)[:, None]
    w02 = (sigma**2 + omega_d**2)[None, :]
    return 1j * w / (w02 - w**2 + 2j * sigma[None, :] * w)


def memory_response(fit: MemoryFit, omega: np.ndarray) -> np.ndarray:
    """Fitted K̂(iω) = B_fit + iω(A_fit − A∞), (n, 6, 6) complex."""
    return np.einsum("nj,jab->nab", basis(omega, fit.sigma, fit.omega_d), fit.coeff)


def memory_kernel(fit: MemoryFit, t_s: np.ndarray) -> np.ndarray:
    """The fitted retardation function K(t) (m, 6, 6): Σ_j C_j e^{−σ_j t}(cos ω_j t − (σ_j/ω_j) sin ω_j t)."""
    t = np.asarray(t_s, dtype=float)[:, None]
    phi = np.exp(-fit.sigma[None, :] * t) * (np.cos(fit.omega_d[None, :] * t)
                                            - (fit.sigma / fit.omega_d)[None, :] * np.sin(fit.omega_d[None, :] * t))
    return np.einsum("mj,jab->mab", phi, fit.coeff)


def _r2(data: np.ndarray, model: np.ndarray) -> np.ndarray:
    ss = np.sum((data - data.mean(axis=0)) ** 2, axis=0)
    res = np.sum((data - model) ** 2, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ss > 1e-30 * np.max(np.abs(data)) ** 2 + 1e-300, 1.0 - res / ss, 1.0)


@njit(cache=True, fastmath=False)
def _project_psd(c: np.ndarray, out: np.ndarray, a: np.ndarray, v: np.ndarray, tmp: np.ndarray) -> None:
    """Write into ``out`` the nearest symmetric PSD matrix (Frobenius norm) to the symmetric c (n, n), V max(Λ, 0) Vᵀ.

    The eigen-decomposition by cyclic Jacobi rotations (to the rounding of the largest element), started in the
    orthonormal basis ``v`` holds on entry (the last call's eigenvectors, in which a slowly changing c is nearly
    diagonal) and left there with the new eigenvectors: for the 6 × 6 blocks of the fit's iterations several times
    faster than a LAPACK call per matrix. ``v`` is re-orthonormalised on entry (modified Gram–Schmidt), so that
    rounding cannot accumulate in it over the fit's thousands of calls, and c is scaled by its largest element,
    so that the sums of squares neither overflow nor underflow. c must be finite (:func:`_psd_least_squares`
    checks).
    """
    n = c.shape[0]
    for j in range(n):  # modified Gram–Schmidt on v's columns
        for q in range(j):
            dot = 0.0
            for k in range(n):
                dot += v[k, q] * v[k, j]
            for k in range(n):
                v[k, j] -= dot * v[k, q]
        nrm = 0.0
        for k in range(n):
            nrm += v[k, j] * v[k, j]
        nrm = math.sqrt(nrm)
        for k in range(n):
            v[k, j] /= nrm
    big = 0.0
    for i in range(n):
        for j in range(n):
            big = max(big, abs(c[i, j]))
    if big == 0.0:
        for i in range(n):
            for j in range(n):
                out[i, j] = 0.0
        return
    for i in range(n):  # a = vᵀ (c / big) v
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += c[i, k] * v[k, j]
            tmp[i, j] = acc / big
    for i in range(n):
        for j in range(i, n):
            acc = 0.0
            for k in range(n):
                acc += v[k, i] * tmp[k, j]
            a[i, j] = acc
            a[j, i] = acc
    for _sweep in range(60):
        off, tot = 0.0, 0.0
        for i in range(n):
            tot += a[i, i] * a[i, i]
            for j in range(i + 1, n):
                off += a[i, j] * a[i, j]
        if off <= 1e-30 * tot or off == 0.0:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                cs = 1.0 / math.sqrt(t * t + 1.0)
                sn = t * cs
                for k in range(n):  # columns p, q of A (and rows, by symmetry)
                    akp, akq = a[k, p], a[k, q]
                    a[k, p] = cs * akp - sn * akq
                    a[k, q] = sn * akp + cs * akq
                for k in range(n):
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k] = cs * apk - sn * aqk
                    a[q, k] = sn * apk + cs * aqk
                for k in range(n):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p] = cs * vkp - sn * vkq
                    v[k, q] = sn * vkp + cs * vkq
    for i in range(n):
        for j in range(i, n):
            acc = 0.0
            for k in range(n):
                lam = a[k, k]
                if lam > 0.0:
                    acc += v[i, k] * lam * v[j, k]
            out[i, j] = acc * big
            out[j, i] = acc * big


def _nearest_psd(c: np.ndarray) -> np.ndarray:
    """The nearest symmetric positive semi-definite matrix (Frobenius norm) to the symmetric part of c."""
    n = c.shape[0]
    out = np.empty((n, n))
    _project_psd(np.ascontiguousarray(0.5 * (c + c.T), dtype=float), out, np.empty((n, n)), np.eye(n),
                 np.empty((n, n)))
    return out


ADDED_MASS_WEIGHT = 0.3
"""Weight of the ω(A − A∞) rows against the B rows: A(ω) follows from B(ω) by causality, and the solved A∞ and
high-frequency A carry the mesh's error; B is what the motion RAO's damping is made of."""
TAIL_WEIGHT = 0.03
"""Weight of the rows above the database's band (see :func:`fit_memory`)."""
FIT_ITERATIONS = 400
"""Accelerated projected-gradient iterations of the constrained least squares."""


def _psd_least_squares(design: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Min Σ_r ‖Σ_j design[r, j] C_j − target[r]‖² over symmetric C_j ⪰ 0 (J, 6, 6); FISTA with eigen-projection."""
    g = design.T @ design  # (J, J)
    rhs = np.einsum("rj,rab->jab", design, 0.5 * (target + np.swapaxes(target, 1, 2)))
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(rhs))):
        raise ValueError("the memory fit's data hold non-finite values (A(ω), B(ω) or A∞); allowed: finite numbers")
    step = 1.0 / max(float(np.linalg.eigvalsh(g)[-1]), 1e-300)
    return _fista(np.ascontiguousarray(g), np.ascontiguousarray(rhs), step, FIT_ITERATIONS)


@njit(cache=True, fastmath=False)
def _positive_definite(c: np.ndarray, low: np.ndarray) -> bool:
    """Whether the symmetric c (n, n) is positive definite: its Cholesky factor (into ``low``) exists."""
    n = c.shape[0]
    for j in range(n):
        d = c[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 0.0:
            return False
        low[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            e = c[i, j]
            for k in range(j):
                e -= low[i, k] * low[j, k]
            low[i, j] = e / low[j, j]
    return True


@njit(cache=True, fastmath=False)
def _fista(g: np.ndarray, rhs: np.ndarray, step: float, iterations: int) -> np.ndarray:
    """FISTA on ½‖·‖² with gradient g C − rhs (J, n, n), each C_j projected onto the PSD cone (:func:`_project_psd`)."""
    nj, n = rhs.shape[0], rhs.shape[1]
    c = np.zeros_like(rhs)
    c_new = np.zeros_like(rhs)
    yk = np.zeros_like(rhs)
    trial = np.empty((n, n))
    a, tmp = np.empty((n, n)), np.empty((n, n))
    basis = np.zeros((nj, n, n))  # per C_j: the eigenvectors of its last projection (Jacobi's start)
    for j in range(nj):
        for p in range(n):
            basis[j, p, p] = 1.0
    tk = 1.0
    for _ in range(iterations):
        for j in range(nj):
            for p in range(n):
                for q in range(p, n):
                    grad = -rhs[j, p, q]
                    for k in range(nj):
                        grad += g[j, k] * yk[k, p, q]
                    trial[p, q] = yk[j, p, q] - step * grad
                    trial[q, p] = trial[p, q]
            if _positive_definite(trial, a):  # inside the cone: the projection is the matrix itself
                for p in range(n):
                    for q in range(n):
                        c_new[j, p, q] = trial[p, q]
            else:
                _project_psd(trial, c_new[j], a, basis[j], tmp)
        t_new = 0.5 * (1.0 + math.sqrt(1.0 + 4.0 * tk * tk))
        mom = (tk - 1.0) / t_new
        for j in range(nj):
            for p in range(n):
                for q in range(n):
                    yk[j, p, q] = c_new[j, p, q] + mom * (c_new[j, p, q] - c[j, p, q])
                    c[j, p, q] = c_new[j, p, q]
        tk = t_new
    return c


def fit_memory(omegas: np.ndarray, added_mass: np.ndarray, damping: np.ndarray, a_inf: np.ndarray, *,
               n_poles: int = N_POLES, damping_ratio: float = POLE_DAMPING,
               omega_max: float | None = None, band_top: float | None = None) -> MemoryFit:
    """Fit :class:`MemoryFit` to A(ω), B(ω) (n, 6, 6) at ``omegas`` (n,) rad/s and A∞ (6, 6).

    The poles span [ω_min, ``omega_max``] (default: the last frequency). The C_j are fitted by least squares to
    B and ω(A − A∞) together under the constraint C_j ⪰ 0 (accelerated projected gradient), in coordinates
    scaled per DOF (a congruence, which keeps positive semi-definiteness) so that the small rotational terms
    weigh as much as the translational ones. Frequencies above ``band_top`` (rad/s; default: none) weigh
    :data:`TAIL_WEIGHT`: the continued band is there to carry the memory's high-frequency behaviour and A∞, and
    at the surface its damping peak (5 rad/s, 20 times the band's) would otherwise buy its fit with the band's.
    """
    w = np.asarray(omegas, dtype=float)
    if w.ndim != 1 or len(w) < 3 or np.any(np.diff(w) <= 0.0) or w[0] <= 0.0:
        raise ValueError(f"omegas must be ≥ 3 ascending positive frequencies (rad/s), got {w}")
    sigma, omega_d = poles(n_poles, float(w[0]), float(w[-1] if omega_max is None else omega_max), damping_ratio)
    h = basis(w, sigma, omega_d)  # (n, J)
    da = np.asarray(added_mass, dtype=float) - np.asarray(a_inf, dtype=float)[None]
    target = np.concatenate([np.asarray(damping, dtype=float), ADDED_MASS_WEIGHT * w[:, None, None] * da], axis=0)
    scale_sq = np.abs(target).max(axis=0).diagonal().copy()
    scale = 1.0 / np.sqrt(np.where(scale_sq > 0.0, scale_sq, 1.0))
    sc = np.outer(scale, scale)
    design = np.concatenate([h.real, ADDED_MASS_WEIGHT * h.imag], axis=0)  # (2n, J)
    rows = np.ones(len(w)) if band_top is None else np.where(w <= band_top + 1e-9, 1.0, TAIL_WEIGHT)
    rows = np.concatenate([rows, rows])
    coef = _psd_least_squares(design * rows[:, None], target * sc[None] * rows[:, None, None]) / sc[None]
    k_fit = np.einsum("nj,jab->nab", h, coef)
    n = len(w)
    r2_b = _r2(np.asarray(damping, dtype=float).reshape(n, 36), k_fit.real.reshape(n, 36)).reshape(6, 6)
    r2_a = _r2(da.reshape(n, 36), (k_fit.imag / w[:, None, None]).reshape(n, 36)).reshape(6, 6)
    return MemoryFit(sigma, omega_d, coef, np.asarray(a_inf, dtype=float), r2_b, r2_a)


def extend_band(omegas: np.ndarray, added_mass: np.ndarray, damping: np.ndarray, alone_omegas: np.ndarray,
                alone_added_mass: np.ndarray, alone_damping: np.ndarray, alone_a_inf: np.ndarray,
                omega_max: float = OMEGA_MAX) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A node's A(ω), B(ω) on the database's band continued to ``omega_max`` with the AUH alone's data, and its A∞.

    Above the band's top ω_t the AUH alone's coefficients at the node's depth are used with the ship's increment
    at ω_t, ΔA = A(ω_t) − A_alone(ω_t) held (short waves do not reach the ship, but the wall's image stays in the
    added mass) and ΔB scaled by D ΔB D, D = diag(√(B_alone,ii(ω)/B_alone,ii(ω_t)));
    A∞ = A∞_alone + ΔA. Returns (ω, A, B, A∞).
    """
    w = np.asarray(omegas, dtype=float)
    wa = np.asarray(alone_omegas, dtype=float)
    top = float(w[-1])
    check_range("omega_max (rad/s)", omega_max, top, float(wa[-1]))

    def at_top(v: np.ndarray) -> np.ndarray:
        flat = v.reshape(len(wa), -1)
        return np.array([np.interp(top, wa, flat[:, i]) for i in range(flat.shape[1])]).reshape(v.shape[1:])

    d_a = added_mass[-1] - at_top(alone_added_mass)
    b_top = at_top(alone_damping)
    d_b = damping[-1] - b_top
    sel = (wa > top + 1e-9) & (wa <= omega_max + 1e-9)
    diag = np.einsum("...ii->...i", alone_damping[sel])  # (m, 6): the AUH alone's damping per DOF
    d_top = b_top.diagonal()
    r = np.sqrt(np.clip(np.where(d_top > 0.0, diag / np.where(d_top > 0.0, d_top, 1.0), 0.0), 0.0, None))
    scaled = r[:, :, None] * d_b[None] * r[:, None, :]  # a congruence of ΔB per ω: its sign structure kept
    a_ext = np.concatenate([added_mass, alone_added_mass[sel] + d_a[None]], axis=0)
    b_ext = np.concatenate([damping, alone_damping[sel] + scaled], axis=0)
    a_inf = np.asarray(alone_a_inf, dtype=float) + d_a
    return (np.concatenate([w, wa[sel]]), a_ext, 0.5 * (b_ext + np.swapaxes(b_ext, 1, 2)),
            0.5 * (a_inf + a_inf.T))
