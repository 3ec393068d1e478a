"""Cummins time-domain model of the AUH at a station (linear: small motions, fixed coefficients).

    (M + A∞) ν̇ = F_wave(t) − C x_r − (B_lin) ν − K ξ,   ξ̇ = ν,   ẋ_r = A_r x_r + B_r ν,

with the radiation memory ∫K(t − τ)ν(τ)dτ = C x_r from :func:`hydro.radiation.state_space` and the wave
force a sum of the sea's components (excitation with the ship fixed plus the ship's radiated waves from its
own RAO motion). Integrated by fixed-step RK4; the kernel is numba-compiled and batched over independent
simulations (radiation states in their 2 × 2 block form), and :func:`simulate_numpy`, on the dense
state-space matrices, is its plain-numpy twin for the tests. The full model (moving coefficients,
nonlinear kinematics, drag, actuators) is :mod:`hydro.vehicle`; this linear one is its reference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from hydro.constants import wavenumber
from hydro.conventions import incident_phase
from hydro.database import HydroDatabase
from hydro.radiation import RadiationFit, added_mass_infinite, fit_radiation, state_space
from hydro.rao import ExtraDamping, auh_roll_pitch_damping, ship_rao
from hydro.seastate import SeaState


@dataclass(frozen=True)
class LinearStationModel:
    """Matrices of the linear Cummins model at one station, and the wave force of one sea."""

    mass: np.ndarray
    """M + A(∞), (6, 6)."""
    stiffness: np.ndarray
    """Restoring K, (6, 6)."""
    damping: np.ndarray
    """Linear viscous damping, (6, 6)."""
    ss_a: np.ndarray
    """Radiation state matrix (n_r, n_r)."""
    ss_b: np.ndarray
    """Radiation input matrix (n_r, 6)."""
    ss_c: np.ndarray
    """Radiation output matrix (6, n_r)."""
    force: np.ndarray
    """Complex force per component (n_c, 6): F(t) = Re Σ force_n e^{iω_n t}."""
    omega: np.ndarray
    """Component frequencies (n_c,), rad/s."""
    fit: RadiationFit
    """The radiation fit behind ``ss_*`` (the numba kernel uses its block form directly)."""


def build_station_model(db: HydroDatabase, pos_s: Sequence[float], sea: SeaState,
                        damping: ExtraDamping | None = None, alone: bool = False) -> LinearStationModel:
    """The linear model of the AUH at ``pos_s`` (m, ship frame) in ``sea`` (components within the database)."""
    damping = damping or ExtraDamping()
    model = "alone" if alone else "blend"
    coeffs = [db.coefficients(pos_s, w, 0.0, model=model) for w in db.omegas]
    a = np.stack([c.added_mass for c in coeffs])
    b = np.stack([c.damping for c in coeffs])
    a_inf = added_mass_infinite(db.omegas, a, b).value
    fit = fit_radiation(db.omegas, a, b, a_inf)
    ss_a, ss_b, ss_c = state_space(fit)
    force = []
    for w, h, amp, ph in zip(sea.omega, sea.heading, sea.amplitude, sea.phase, strict=True):
        c = db.coefficients(pos_s, float(w), float(h), model=model)
        x = c.excitation if alone else c.excitation + c.coupling @ ship_rao(db, float(w), float(h))
        force.append(x * amp * np.exp(1j * ph))
    lin = np.diag(damping.linear) + auh_roll_pitch_damping(db, float(pos_s[2]), damping.roll_pitch_ratio)
    return LinearStationModel(db.ds["auh_mass_matrix"].values + a_inf, db.ds["auh_hydrostatic_stiffness"].values,
                              lin, ss_a, ss_b, ss_c, np.array(force), np.asarray(sea.omega, dtype=float), fit)


def _rhs_numpy(m: LinearStationModel, minv: np.ndarray, t: float, y: np.ndarray) -> np.ndarray:
    xi, nu, xr = y[:6], y[6:12], y[12:]
    f = np.real(np.exp(1j * m.omega * t) @ m.force)
    acc = minv @ (f - m.ss_c @ xr - m.damping @ nu - m.stiffness @ xi)
    return np.concatenate([nu, acc, m.ss_a @ xr + m.ss_b @ nu])


def simulate_numpy(m: LinearStationModel, duration_s: float, sim_dt: float, xi0: np.ndarray | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """RK4 from rest or ``xi0``; times (n,) and motions ξ (n, 6), m and rad. The twin of :func:`simulate_batch`."""
    minv = np.linalg.inv(m.mass)
    n = int(round(duration_s / sim_dt)) + 1
    y = np.zeros(12 + m.ss_a.shape[0])
    if xi0 is not None:
        y[:6] = xi0
    out = np.empty((n, 6))
    t = np.arange(n) * sim_dt
    for i in range(n):
        out[i] = y[:6]
        k1 = _rhs_numpy(m, minv, t[i], y)
        k2 = _rhs_numpy(m, minv, t[i] + 0.5 * sim_dt, y + 0.5 * sim_dt * k1)
        k3 = _rhs_numpy(m, minv, t[i] + 0.5 * sim_dt, y + 0.5 * sim_dt * k2)
        k4 = _rhs_numpy(m, minv, t[i] + sim_dt, y + sim_dt * k3)
        y = y + sim_dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, out


@njit(cache=True)
def _wave_force(f_re, f_im, z_re, z_im, out):
    """Wave force Re Σ_c force_c e^{iω_c t} into ``out`` (6,), from the phasors z = e^{iω_c t}."""
    for d in range(6):
        out[d] = 0.0
    for c in range(z_re.shape[0]):
        for d in range(6):
            out[d] += f_re[c, d] * z_re[c] - f_im[c, d] * z_im[c]


@njit(cache=True)
def _rhs(minv, kmat, dmat, sigma, omc, coeff, fw, y, dy):
    """Right-hand side for wave force ``fw`` (6,); radiation states in 2 × 2 blocks (pole j: x_c, x_s per DOF)."""
    nj = sigma.shape[0]
    f = np.empty(6)
    for d in range(6):
        s = fw[d]
        for e in range(6):
            s -= kmat[d, e] * y[e] + dmat[d, e] * y[6 + e]
        for j in range(nj):
            base = 12 + 12 * j
            for e in range(6):
                s -= coeff[j, d, e] * y[base + e]
        f[d] = s
    for d in range(6):
        dy[d] = y[6 + d]
        acc = 0.0
        for e in range(6):
            acc += minv[d, e] * f[e]
        dy[6 + d] = acc
    for j in range(nj):
        base = 12 + 12 * j
        for e in range(6):
            xc, xs = y[base + e], y[base + 6 + e]
            dy[base + e] = -sigma[j] * xc - omc[j] * xs + y[6 + e]
            dy[base + 6 + e] = omc[j] * xc - sigma[j] * xs


@njit(cache=True, parallel=True)
def simulate_batch(minv, kmat, dmat, sigma, omc, coeff, f_re, f_im, omega, n_steps, sim_dt, y0):
    """RK4 for a batch of seas (f_re, f_im: (n_batch, n_c, 6); omega: (n_batch, n_c)) from states y0 (n_batch, ny).

    The wave force is advanced by phasor recurrence (z ← z e^{iω dt/2}, renormalised each step), no trig in
    the loop; the batch runs in parallel over the cores. Returns motions ξ (n_batch, n_steps, 6).
    """
    nb = f_re.shape[0]
    ny = 12 + 12 * sigma.shape[0]
    nc = omega.shape[1]
    out = np.empty((nb, n_steps, 6))
    for b in prange(nb):
        k1, k2, k3, k4 = np.empty(ny), np.empty(ny), np.empty(ny), np.empty(ny)
        tmp = np.empty(ny)
        f0, fh, f1 = np.empty(6), np.empty(6), np.empty(6)
        z_re, z_im = np.ones(nc), np.zeros(nc)
        h_re, h_im = np.cos(0.5 * sim_dt * omega[b]), np.sin(0.5 * sim_dt * omega[b])
        zh_re, zh_im = np.empty(nc), np.empty(nc)
        y = y0[b].copy()
        for i in range(n_steps):
            for d in range(6):
                out[b, i, d] = y[d]
            for c in range(nc):
                zh_re[c] = z_re[c] * h_re[c] - z_im[c] * h_im[c]
                zh_im[c] = z_re[c] * h_im[c] + z_im[c] * h_re[c]
            _wave_force(f_re[b], f_im[b], z_re, z_im, f0)
            _wave_force(f_re[b], f_im[b], zh_re, zh_im, fh)
            for c in range(nc):
                zr = zh_re[c] * h_re[c] - zh_im[c] * h_im[c]
                zi = zh_re[c] * h_im[c] + zh_im[c] * h_re[c]
                norm = 1.0 / np.sqrt(zr * zr + zi * zi)
                z_re[c], z_im[c] = zr * norm, zi * norm
            _wave_force(f_re[b], f_im[b], z_re, z_im, f1)
            _rhs(minv, kmat, dmat, sigma, omc, coeff, f0, y, k1)
            for j in range(ny):
                tmp[j] = y[j] + 0.5 * sim_dt * k1[j]
            _rhs(minv, kmat, dmat, sigma, omc, coeff, fh, tmp, k2)
            for j in range(ny):
                tmp[j] = y[j] + 0.5 * sim_dt * k2[j]
            _rhs(minv, kmat, dmat, sigma, omc, coeff, fh, tmp, k3)
            for j in range(ny):
                tmp[j] = y[j] + sim_dt * k3[j]
            _rhs(minv, kmat, dmat, sigma, omc, coeff, f1, tmp, k4)
            for j in range(ny):
                y[j] += sim_dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    return out


def simulate(m: LinearStationModel, duration_s: float, sim_dt: float, xi0: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """The numba kernel for one sea, from rest or from displacement ``xi0`` (6,): times (n,), motions ξ (n, 6)."""
    n = int(round(duration_s / sim_dt)) + 1
    y0 = np.zeros((1, 12 + m.ss_a.shape[0]))
    if xi0 is not None:
        y0[0, :6] = xi0
    out = simulate_batch(np.linalg.inv(m.mass), m.stiffness, m.damping, m.fit.sigma, m.fit.omega_c, m.fit.coeff,
                         np.ascontiguousarray(m.force.real[None]), np.ascontiguousarray(m.force.imag[None]),
                         m.omega[None].copy(), n, sim_dt, y0)
    return np.arange(n) * sim_dt, out[0]


def steady_amplitude(t: np.ndarray, x: np.ndarray, omega: float, t_from: float) -> np.ndarray:
    """Complex amplitude X (…) of x ≈ Re(X e^{iωt}) + trend over t ≥ t_from, by least squares."""
    sel = t >= t_from
    tt = t[sel]
    basis = np.stack([np.cos(omega * tt), -np.sin(omega * tt), np.ones_like(tt), tt], axis=1)
    coef, *_ = np.linalg.lstsq(basis, x[sel], rcond=None)
    return coef[0] + 1j * coef[1]


def origin_phase_rao(db: HydroDatabase, rao: np.ndarray, pos_s: Sequence[float], omega: float, heading: float
                     ) -> np.ndarray:
    """An :func:`hydro.rao.auh_rao` result (phase at the AUH) with its phase referred to the origin."""
    k = wavenumber(omega, db.cfg.water.depth_m, db.cfg.water.g_m_s2)
    return rao * complex(incident_phase(k, heading, pos_s[0], pos_s[1]))
