"""The two-layer model's arrays: assembled from the node table for one sea, its states, and runs from steady state.

:func:`build_model` turns the database's coefficients on a box of nodes (:func:`hydro.sim.table.node_table`,
with the memory of :mod:`hydro.sim.memory`) into a :class:`SimModel` for one sea; :func:`initial_state` starts a
batch on the steady-state wave response of its initial slow state (:func:`steady_response`): no start-up
transient, no ramp; :func:`run` advances it with the numba kernel (:mod:`hydro.sim.kernel`) and records the total
motion. The equations are in the kernel's docstring and docs/physics.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from hydro.bem.database import HydroDatabase
from hydro.freq.rao import auh_roll_pitch_damping, ship_rao
from hydro.interp import hermite_axis, interp_axis
from hydro.sea.synthesis import SeaState
from hydro.sim import kernel as K
from hydro.sim.config import SimConfig
from hydro.sim.kinematics import body_velocity, euler_to_quaternion, quaternion_to_euler, rotation_matrix
from hydro.sim.lookup import refresh
from hydro.sim.table import node_table
from hydro.validation import check_range

MAX_PHASE_STEP = 0.5
"""Largest ω·sim_dt (rad) accepted: the phasor recurrences and RK4 lose accuracy beyond it."""
MAX_POLE_STEP = 0.5
"""Largest |λ_j|·sim_dt accepted for the memory's poles."""


class SimModel(NamedTuple):
    """Plain arrays the kernel needs: the coefficient table, the sea's components, the vehicle and its actuators."""

    xs: np.ndarray
    ys: np.ndarray
    zs: np.ndarray
    """Table axes (ship frame, m)."""
    z_hold: float
    """Above the table's top layer and up to this z (m) the top layer's coefficients are held."""
    hull: np.ndarray
    """Ship half-length and half-beam, m (2,)."""
    a_inf: np.ndarray
    """A∞ at the nodes (nx, ny, nz, 6, 6), ship axes, about the CG (the upright AUH)."""
    rad: np.ndarray
    """Memory residues C_j at the nodes (nx, ny, nz, J, 6, 6) (:class:`hydro.sim.memory.MemoryFit`)."""
    sigma: np.ndarray
    omega_d: np.ndarray
    """Shared poles: decay rates and damped frequencies (J,)."""
    env_inc: np.ndarray
    """AUH-alone wave load relative to the incident wave at the CG (nz, nc, 6) complex, depth decay divided out."""
    env_s: np.ndarray
    """Ship-scattered load envelope, scattered-wave phase removed (nx, ny, nz, nc, 6) complex."""
    env_o: np.ndarray
    """Ship-induced load envelope, outgoing phase e^{−ikd} removed (nx, ny, nz, nc, 6) complex."""
    scatter_on: np.ndarray
    """(nx, ny, nz) bool: the node's ``env_s`` is not all zero (past the multibody grid it is: the look-up skips it)."""
    drift: np.ndarray
    """The ship's share of the free AUH's mean drift load per m² of each component's amplitude
    (nx, ny, nzd, nc, 6) ship axes, f(z)² divided out (:mod:`hydro.sim.meandrift`); (0, 0, 0, nc, 6): none."""
    drift_z: np.ndarray
    """Its depth layers (nzd,), m."""
    omega: np.ndarray
    k: np.ndarray
    cos_b: np.ndarray
    sin_b: np.ndarray
    """Component frequencies (rad/s), wavenumbers (rad/m) and heading cosines and sines (nc,)."""
    depth: float
    """Water depth, m (inf: deep)."""
    mass_rb: np.ndarray
    """Rigid-body mass matrix about the CG (6, 6)."""
    lin_damp: np.ndarray
    """Linear damping (6, 6): roll and pitch as a fraction of critical plus the configured linear terms."""
    quad: np.ndarray
    """Quadratic drag per DOF (6,)."""
    current: np.ndarray
    """Current velocity, ship axes (3,), m/s."""
    phys: np.ndarray
    """ρ g V (N), m g (N), BG (m), ρ g (N/m³)."""
    thr_pos: np.ndarray
    thr_dir: np.ndarray
    """Thruster positions and horizontal directions, body frame (4, 3)."""
    thr_lim: np.ndarray
    """Per thruster: max thrust (N), thrust time constant (s), max vectoring angle (rad), its time constant (4, 4)."""
    eng_pos: np.ndarray
    """Buoyancy-engine positions, body frame (2, 3)."""
    eng_lim: np.ndarray
    """Per engine: max volume change (m³), max rate (m³/s) (2, 2)."""
    sim_dt: float
    refresh_m: float
    """The loads are re-interpolated when the seakeeping reference has moved this far, m."""
    follow_m: float
    """Between refreshes the loads are carried along their gradient to a point following it with this play, m."""
    follow_step_m: float
    """in steps of this much, m."""
    radiation_refresh_m: float
    """A∞, the memory residues and the mean drift are re-interpolated when it has moved this far, m."""
    transfer: np.ndarray
    """(ω_h², 2ζ_h ω_h, ω_s, ω_L, r_s, ω_h) (1/s², 1/s, rad/s, rad/s, m, rad/s; places :data:`hydro.sim.kernel.TR_K`
    …): how fast the seakeeping layer's free DOFs hand
    their low-frequency motion on, the bandwidth of the seakeeping reference x_s that the wave loads follow, the
    corner of the low-pass ξ_L whose motion is handed on, and how far x_s may be from x̄."""
    step_waves: np.ndarray
    """(6, nc): cos, sin of ω dt/2 and ω dt; k cos β, k sin β."""
    step_poles: np.ndarray
    """(11, J) exact propagators of the memory states (:func:`step_poles`)."""


class SimState(NamedTuple):
    """Per-simulation arrays (leading axis: the batch), advanced in place by :func:`hydro.sim.kernel.advance`."""

    y: np.ndarray
    """(nb, 25 + 12J): the layout of :mod:`hydro.sim.kernel`."""
    act: np.ndarray
    """(nb, 10): thrust (4, N), vectoring angle (4, rad), buoyancy-engine volume (2, m³)."""
    phasor: np.ndarray
    """(nb, nc) complex: P_c, the incident wave component at the slow position."""
    theta: np.ndarray
    """(nb, nc): the phase of P_c, accumulated exactly (for re-synchronisation)."""
    amp: np.ndarray
    """(nb, nc): component amplitudes, m."""
    t: np.ndarray
    steps: np.ndarray
    status: np.ndarray
    """(nb,): time (s), steps taken, :data:`hydro.sim.kernel.STATUS_OK` or why the simulation stopped."""
    ref: np.ndarray
    """(nb, 3): the seakeeping reference at the last refresh of the loads (NaN: refresh now)."""
    ref_rad: np.ndarray
    """(nb, 3): and at the last refresh of A∞, the memory and the mean drift (NaN: refresh now)."""
    dre: np.ndarray
    """(nb, nc, 6): the ship's share of the mean drift per m² at ``ref_rad``, f(z)² divided out."""
    xt: np.ndarray
    sd: np.ndarray
    dr: np.ndarray
    """(nb, 6, nc) complex: load per unit phasor at ``ref``; (nb, nc): √(Stokes drift per m² of amplitude) there;
    (nb, 6, nc): the ship's share of the mean drift load per m² of amplitude there (ship axes). DOF before
    component: the layout of the kernel's wave pass."""
    xg: np.ndarray
    sdg: np.ndarray
    drg: np.ndarray
    """Their gradients at ``ref``, which carry them between refreshes (:func:`hydro.sim.lookup.follow`): (nb, 3, 6,
    nc) complex ∂xt/∂(x, y, z), per m; (nb, nc) ∂sd/∂z and (nb, 6, nc) the slope in depth of dr's f(z)² (its
    table's own variation in x, y and over its depth layers is refreshed with A∞)."""
    cell: np.ndarray
    """(nb, 6): the box around ``ref`` in which that gradient holds (:func:`hydro.sim.lookup.cell_bounds`)."""
    fol: np.ndarray
    """(nb, 3): the point the loads are carried to along it, which follows x_s with ``follow_m`` of play (``ref`` at
    a refresh)."""
    minv: np.ndarray
    ainf: np.ndarray
    cr: np.ndarray
    """(nb, 6, 6) (M_RB + A∞)⁻¹ and A∞ (ship axes), (nb, 6, 6J) memory residues cr[b, d, 6j + e] = C_j[d, e]."""
    cur: np.ndarray
    quad: np.ndarray
    mrb: np.ndarray
    lind: np.ndarray
    phys: np.ndarray
    """Per-simulation vehicle parameters (current (3), drag (6), M_RB, linear damping, ``phys``): randomisable."""
    active: np.ndarray
    """(nb, 2) int: the components [lo, hi) that carry a wave (:func:`active_range`)."""


def step_poles(sigma: np.ndarray, omega_d: np.ndarray, dt: float) -> np.ndarray:
    """(15, J) propagators of the memory states, λ = −σ + iω_d.

    Over dt/2, e^{λdt/2} and (e^{λdt/2} − 1)/λ (re, im each); over dt, E = e^{λdt}, G = (E − 1)/λ and
    H = (E − 1 − λdt)/λ² (re, im each); σ/ω_d, the weight of x_s in the memory force; over dt/2,
    (e^{λdt/2} − 1 − λdt/2)/λ² (re, im); ones and zeros (the propagator over no time).
    """
    lam = -np.asarray(sigma, dtype=float) + 1j * np.asarray(omega_d, dtype=float)
    eh = np.exp(0.5 * dt * lam)
    gh = (eh - 1.0) / lam
    hh = (eh - 1.0 - 0.5 * dt * lam) / lam**2
    ef = np.exp(dt * lam)
    gf = (ef - 1.0) / lam
    hf = (ef - 1.0 - lam * dt) / lam**2
    return np.ascontiguousarray(np.stack([eh.real, eh.imag, gh.real, gh.imag, ef.real, ef.imag, gf.real, gf.imag,
                                          hf.real, hf.imag, np.asarray(sigma) / np.asarray(omega_d), hh.real,
                                          hh.imag, np.ones_like(hh.real), np.zeros_like(hh.real)]))


def build_model(db: HydroDatabase, cfg: SimConfig, sea: SeaState, start_s: Sequence[float] | np.ndarray, *,
                alone: bool = False, progress: bool = False,
                axes: Sequence[Sequence[float] | np.ndarray] | None = None,
                cache_dir: str | Path | None = None, table_headings: Sequence[float] | None = None) -> SimModel:
    """The kernel's arrays for ``sea`` on ``cfg.table``'s box around ``start_s`` (m, ship frame).

    The node table (the slow part) is cached per box, start and heading set (:func:`hydro.sim.table.node_table`);
    a new sea with the same headings then costs a fraction of a second. ``axes`` (x, y, z node positions, m)
    replace the box; ``cache_dir`` keeps the table on disk; ``table_headings`` (rad, a superset of the sea's) names
    the table to use, so that seas of fewer headings (or a calm one) share one table. ``alone`` leaves the ship out
    (its scattered and radiated waves).
    """
    db.check_band(sea.omega)
    comp_head = np.round(np.mod(sea.heading, 2 * np.pi), 9)
    heads = list(comp_head) if table_headings is None else list(table_headings)
    have = set(np.round(np.mod(heads, 2 * np.pi), 9).tolist())
    if not set(comp_head.tolist()) <= have:
        raise ValueError(f"table_headings {table_headings} must include every heading of the sea's components")
    nt = node_table(db, cfg, start_s, heads, alone=alone, progress=progress, axes=axes, cache_dir=cache_dir)
    nx, ny, nz, nc = len(nt.xs), len(nt.ys), len(nt.zs), len(sea.omega)
    xi_ship = (np.zeros((nc, 6), dtype=complex) if alone else
               np.array([ship_rao(db, float(w), float(h)) for w, h in zip(sea.omega, sea.heading, strict=True)]))
    env_s = np.zeros((nx, ny, nz, nc, 6), dtype=complex)
    env_o = np.zeros((nx, ny, nz, nc, 6), dtype=complex)
    env_inc = np.zeros((nz, nc, 6), dtype=complex)
    nzd = 0 if nt.drift is None else len(nt.drift.z)
    drift = np.zeros((nx if nzd else 0, ny if nzd else 0, nzd, nc, 6))
    for h in nt.inc:
        sel = np.nonzero(comp_head == round(h, 9))[0]
        if not len(sel):
            continue
        w = sea.omega[sel]
        env_s[:, :, :, sel] = hermite_axis(nt.env_s[h], db.omegas, w, axis=3)
        rad = np.einsum("ijkcab,cb->ijkca", hermite_axis(nt.cpl[h], db.omegas, w, axis=3), xi_ship[sel])
        env_o[:, :, :, sel] = hermite_axis(nt.env_o[h], db.omegas, w, axis=3) + rad
        env_inc[:, sel] = hermite_axis(nt.inc[h], db.omegas, w, axis=1)
        if nt.drift is not None:
            drift[:, :, :, sel] = interp_axis(nt.drift.load[h], nt.drift.omega, w, axis=3)
    water, auh = db.cfg.water, db.auh
    rg = water.rho_kg_m3 * water.g_m_s2
    d = cfg.damping
    lin = np.diag(d.linear) + auh_roll_pitch_damping(db, float(np.mean(nt.zs)), d.roll_pitch_damping_ratio)
    cd = math.radians(cfg.current.direction_deg)
    dt = float(cfg.sim_dt_s)
    omega, k = np.asarray(sea.omega, dtype=float), np.asarray(sea.k, dtype=float)
    cos_b, sin_b = np.cos(sea.heading), np.sin(sea.heading)
    model = SimModel(
        xs=np.ascontiguousarray(nt.xs, dtype=float), ys=np.ascontiguousarray(nt.ys, dtype=float),
        zs=np.ascontiguousarray(nt.zs, dtype=float), z_hold=float(nt.zs[-1]),
        hull=np.array([0.5 * db.cfg.ship.length_m, 0.5 * db.cfg.ship.beam_m]), a_inf=nt.a_inf,
        rad=np.ascontiguousarray(nt.rad), sigma=nt.sigma, omega_d=nt.omc, env_inc=env_inc, env_s=env_s, env_o=env_o,
        scatter_on=np.ascontiguousarray(np.abs(env_s).reshape(nx, ny, nz, -1).max(axis=-1, initial=0.0) > 0.0),
        drift=np.ascontiguousarray(drift),
        drift_z=np.zeros(0) if nt.drift is None else np.ascontiguousarray(nt.drift.z, dtype=float),
        omega=omega, k=k, cos_b=cos_b, sin_b=sin_b, depth=float(water.depth_m),
        mass_rb=np.asarray(db.ds["auh_mass_matrix"].values, dtype=float), lin_damp=np.ascontiguousarray(lin),
        quad=np.asarray(d.quadratic, dtype=float),
        current=np.array([cfg.current.speed_m_s * math.cos(cd), cfg.current.speed_m_s * math.sin(cd), 0.0]),
        phys=np.array([rg * auh.volume, auh.mass * water.g_m_s2, auh.bg, rg]),
        thr_pos=np.array([t.position_m for t in cfg.thrusters]), thr_dir=np.array([t.direction for t in cfg.thrusters]),
        thr_lim=np.array([[t.max_thrust_n, t.time_constant_s, math.radians(t.max_vector_deg), t.vector_time_constant_s]
                          for t in cfg.thrusters]),
        eng_pos=np.array([e.position_m for e in cfg.buoyancy_engines]),
        eng_lim=np.array([[e.max_volume_ml * 1e-6, e.max_rate_ml_s * 1e-6] for e in cfg.buoyancy_engines]),
        sim_dt=dt, refresh_m=float(cfg.table.refresh_m),
        radiation_refresh_m=float(cfg.table.radiation_refresh_m), follow_m=float(cfg.table.follow_m),
        follow_step_m=float(cfg.table.follow_step_m),
        transfer=np.array([cfg.handover_rad_s**2, 2.0 * cfg.handover_damping_ratio * cfg.handover_rad_s,
                           cfg.reference_rad_s, cfg.handover_filter_rad_s, cfg.reference_max_offset_m,
                           cfg.handover_rad_s]),
        step_waves=np.ascontiguousarray(np.stack([np.cos(0.5 * dt * omega), np.sin(0.5 * dt * omega),
                                                  np.cos(dt * omega), np.sin(dt * omega), k * cos_b, k * sin_b])),
        step_poles=step_poles(nt.sigma, nt.omc, dt))
    check_axisymmetric_mass(model.mass_rb)
    check_time_step(model)
    return model


def check_axisymmetric_mass(mass_rb: np.ndarray, field: str = "auh_mass_matrix") -> None:
    """Raise ``ValueError`` unless the rigid-body mass matrix is unchanged by a turn about the body's z axis.

    The kernel turns only A∞ with the heading (its (M_RB + A∞)⁻¹ is Tᵀ(M_RB + TA∞Tᵀ)⁻¹T), which is exact only when
    T M_RB Tᵀ = M_RB: equal surge and sway masses, I_xx = I_yy, no x–y products. The AUH is a body of revolution.
    """
    c, s_ = math.cos(0.7), math.sin(0.7)
    t3 = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.zeros((6, 6))
    t[:3, :3] = t[3:, 3:] = t3
    m = np.asarray(mass_rb, dtype=float)
    err = float(np.abs(t @ m @ t.T - m).max())
    if err > 1e-9 * max(float(np.abs(m).max()), 1.0):
        raise ValueError(f"{field} must be axisymmetric about the body's z axis (m11 = m22, I_xx = I_yy, no x-y "
                         f"products); a turn of 0.7 rad changes it by {err:.3g} (allowed 1e-9 relative): "
                         f"diagonal {np.diag(m).round(4).tolist()}")


def check_time_step(model: SimModel) -> None:
    """Raise ``ValueError`` if ``sim_dt`` is too large for the waves or the memory's poles."""
    dt = model.sim_dt
    w_max = float(np.max(model.omega)) if len(model.omega) else 0.0
    pole = float(np.max(np.hypot(model.sigma, model.omega_d)))
    lim = min(MAX_PHASE_STEP / max(w_max, 1e-12), MAX_POLE_STEP / pole)
    if dt > lim:
        raise ValueError(f"sim_dt_s = {dt:g} s is too large for the highest wave frequency ({w_max:.2f} rad/s) and "
                         f"the fastest memory pole (|s| = {pole:.2f} rad/s); allowed sim_dt_s ≤ {lim:.4f} s")


def active_range(amp: np.ndarray) -> np.ndarray:
    """(nb, 2) int: per simulation the smallest component range [lo, hi) holding every non-zero amplitude."""
    amp = np.atleast_2d(amp)
    nz = amp != 0.0
    lo = np.where(nz.any(axis=1), nz.argmax(axis=1), 0)
    hi = np.where(nz.any(axis=1), amp.shape[1] - nz[:, ::-1].argmax(axis=1), 0)
    return np.stack([lo, hi], axis=1).astype(np.int64)


def check_commands(commands: np.ndarray, nb: int) -> np.ndarray:
    """Commands as a (nb, 10) float array, or ``ValueError`` naming the first non-finite entry."""
    c = np.asarray(commands, dtype=float)
    c = np.broadcast_to(c, (nb, K.N_COMMANDS)) if c.ndim == 1 else c
    if c.shape != (nb, K.N_COMMANDS):
        raise ValueError(f"commands must have shape ({nb}, {K.N_COMMANDS}), got {c.shape}")
    bad = np.argwhere(~np.isfinite(c))
    if len(bad):
        b, j = (int(v) for v in bad[0])
        raise ValueError(f"commands[{b}, {j}] = {c[b, j]} is not finite; allowed: finite numbers "
                         f"(thrust N, vectoring angle rad, buoyancy-engine rate m³/s)")
    return np.ascontiguousarray(c)


def blank_state(model: SimModel, sea_amplitude: np.ndarray, sea_phase: np.ndarray, start_s: np.ndarray,
                euler0: np.ndarray | None = None, nu0: np.ndarray | None = None,
                volume0_m3: np.ndarray | None = None) -> SimState:
    """States of a batch at rest in its slow state, with no wave-frequency motion yet (see :func:`initial_state`).

    Amplitudes and phases (nb, nc) of the sea's components at the ship frame's origin, starts (nb, 3) m,
    attitudes (nb, 3) rad (roll, pitch, yaw), slow body velocities (nb, 6), engine volumes (nb, 2) m³.
    """
    amp = np.atleast_2d(np.asarray(sea_amplitude, dtype=float))
    ph = np.atleast_2d(np.asarray(sea_phase, dtype=float))
    nb, nc = amp.shape
    start = np.broadcast_to(np.asarray(start_s, dtype=float), (nb, 3))
    nj = len(model.sigma)
    y = np.zeros((nb, K.RAD0 + 12 * nj))
    y[:, :3] = start
    e = np.zeros((nb, 3)) if euler0 is None else np.broadcast_to(np.asarray(euler0, dtype=float), (nb, 3))
    y[:, 3:7] = euler_to_quaternion(e)
    if nu0 is not None:
        y[:, 7:13] = np.broadcast_to(np.asarray(nu0, dtype=float), (nb, 6))
    start_reference(model, y)
    act = np.zeros((nb, K.N_COMMANDS))
    if volume0_m3 is not None:
        act[:, 8:10] = volume0_m3
    theta = ph - model.k[None, :] * (start[:, :1] * model.cos_b[None, :] + start[:, 1:2] * model.sin_b[None, :])
    return SimState(y=y, act=act, phasor=amp * np.exp(1j * theta), theta=theta.copy(), amp=amp.copy(),
                    t=np.zeros(nb), steps=np.zeros(nb, dtype=np.int64), status=np.zeros(nb, dtype=np.int64),
                    ref=np.full((nb, 3), np.nan), ref_rad=np.full((nb, 3), np.nan), dre=np.zeros((nb, nc, 6)),
                    xt=np.zeros((nb, 6, nc), dtype=complex),
                    sd=np.zeros((nb, nc)), dr=np.zeros((nb, 6, nc)), xg=np.zeros((nb, 3, 6, nc), dtype=complex),
                    sdg=np.zeros((nb, nc)), drg=np.zeros((nb, 6, nc)), cell=np.full((nb, 6), np.nan),
                    fol=np.full((nb, 3), np.nan),
                    minv=np.zeros((nb, 6, 6)), ainf=np.zeros((nb, 6, 6)), cr=np.zeros((nb, 6, 6 * nj)),
                    cur=np.repeat(model.current[None], nb, axis=0), quad=np.repeat(model.quad[None], nb, axis=0),
                    mrb=np.repeat(model.mass_rb[None], nb, axis=0), lind=np.repeat(model.lin_damp[None], nb, axis=0),
                    phys=np.repeat(model.phys[None], nb, axis=0), active=active_range(amp))


def start_reference(model: SimModel, y: np.ndarray) -> None:
    """Start the seakeeping reference's filter stages on the slow position moving at its velocity v.

    f_k = x̄ + (3 − k) v/ω_s, the stages' steady state on a ramp, so that x_s = x̄ from the start at constant velocity.
    """
    v = np.einsum("bij,bj->bi", rotation_matrix(y[:, 3:7]), y[:, 7:10])
    for k in range(3):
        y[:, K.XS_F + 3 * k:K.XS_F + 3 * k + 3] = y[:, 0:3] + (2 - k) * v / model.transfer[K.TR_WS]


def steady_response(model: SimModel, state: SimState, b: int) -> tuple[np.ndarray, np.ndarray]:
    """The seakeeping layer's frequency response at simulation b's refreshed slow position.

    Returns Ξ (nc, 6) complex, the wave-frequency motion per unit phasor of each component, and the memory
    transfers (nc, J, 2) complex of x_c and x_s per unit input: the model's own steady state,
    Ξ = [−ω²(M_RB + A∞) + iω(K̂(iω) + D_lin) + C]⁻¹ X, K̂ = Σ_j C_j h_j(iω) (:mod:`hydro.sim.memory`).
    """
    w = model.omega
    lam_s, lam_d = model.sigma[None, :], model.omega_d[None, :]
    iw = 1j * w[:, None]
    den = (iw + lam_s) ** 2 + lam_d**2
    hc, hs = (iw + lam_s) / den, lam_d / den  # x_c, x_s per unit input (nc, J)
    nj = len(model.sigma)
    cj = state.cr[b].reshape(6, nj, 6).transpose(1, 0, 2)  # (J, 6, 6)
    kh = np.einsum("cj,jab->cab", hc - (model.sigma / model.omega_d)[None, :] * hs, cj)
    mass = state.mrb[b] + state.ainf[b]
    stiff = np.zeros((6, 6))
    stiff[3, 3] = stiff[4, 4] = state.phys[b, 0] * state.phys[b, 2]
    lhs = (-(w**2)[:, None, None] * mass[None] + iw[:, :, None] * (kh + state.lind[b][None]) + stiff[None])
    xi = np.linalg.solve(lhs, state.xt[b].T[..., None])[..., 0]
    return xi, np.stack([hc, hs], axis=-1)


def loads_at(state: SimState, b: int, p: np.ndarray) -> np.ndarray:
    """(nc, 6) complex: the wave load per unit phasor of simulation b carried from its last refresh to p (m).

    X(ref) + ∇X·(p − ref) (:func:`hydro.sim.lookup.follow`); at p = ``state.fol[b]`` it is what the kernel applies
    now, its real part times the phasor being the force (N) and moment (N·m).
    """
    dp = np.asarray(p, dtype=float) - state.ref[b]
    return (state.xt[b] + np.tensordot(dp, state.xg[b], axes=1)).T


def initial_state(model: SimModel, sea_amplitude: np.ndarray, sea_phase: np.ndarray, start_s: np.ndarray,
                  euler0: np.ndarray | None = None, nu0: np.ndarray | None = None,
                  volume0_m3: np.ndarray | None = None) -> SimState:
    """States of a batch (as :func:`blank_state`) started on the steady-state wave response of their slow state.

    The wave-frequency motion, its velocity and the memory states are the model's own steady response to the
    sea at the start (:func:`steady_response`), so a run has no start-up transient and needs no ramp.
    """
    state = blank_state(model, sea_amplitude, sea_phase, start_s, euler0, nu0, volume0_m3)
    settle(model, state, range(state.y.shape[0]))
    return state


def settle(model: SimModel, state: SimState, batch: Sequence[int] | range) -> None:
    """Put simulations ``batch`` on the steady-state wave response of their slow state now (see :func:`initial_state`).

    Raises ``ValueError`` if a slow position lies outside the coefficient table.
    """
    nj = len(model.sigma)
    nc = len(model.omega)
    wc, wa, wi = np.empty((2, nc), dtype=complex), np.empty((8, 12 * nc)), np.empty((6, 12))
    for b in batch:
        check_axisymmetric_mass(state.mrb[b], f"mass matrix of simulation {b}")
        p = np.ascontiguousarray(state.y[b, K.XS:K.XS + 3])
        if not refresh(model, state, b, p, wc, wa, wi):
            raise ValueError(f"start position {p.tolist()} m is outside the coefficient table x [{model.xs[0]:g}, "
                             f"{model.xs[-1]:g}], y [{model.ys[0]:g}, {model.ys[-1]:g}], z [{model.zs[0]:g}, "
                             f"{max(model.zs[-1], model.z_hold):g}] m")
        xi, hcs = steady_response(model, state, b)
        lo, hi = state.active[b]
        ph = np.zeros(len(model.omega), dtype=complex)
        ph[lo:hi] = state.phasor[b, lo:hi]
        z = xi * ph[:, None]  # (nc, 6): each component's motion now
        vel = 1j * model.omega[:, None] * z
        y = state.y[b]
        y[13:19] = z.real.sum(axis=0)
        y[19:25] = vel.real.sum(axis=0)
        # the hand-over filter's own steady state: ξ_L = ω_L²/(iω + ω_L)² ξ per component
        w_l = model.transfer[K.TR_WL]
        low = (w_l**2 / (1j * model.omega + w_l) ** 2)[:, None] * z[:, list(K.FREE)]
        y[K.HL:K.HL + 4] = low.real.sum(axis=0)
        y[K.HL + 4:K.HL + 8] = (1j * model.omega[:, None] * low).real.sum(axis=0)
        w_h = model.transfer[K.TR_WH]  # and ξ_Q = ω_h/(iω + ω_h) ξ_L
        y[K.HL + 8:K.HL + 11] = ((w_h / (1j * model.omega + w_h))[:, None] * low[:, :3]).real.sum(axis=0)
        for j in range(nj):
            y[K.RAD0 + 6 * j:K.RAD0 + 6 * j + 6] = (hcs[:, j, 0, None] * vel).real.sum(axis=0)
            y[K.RAD0 + 6 * nj + 6 * j:K.RAD0 + 6 * nj + 6 * j + 6] = (hcs[:, j, 1, None] * vel).real.sum(axis=0)


class SimulationResult(NamedTuple):
    """Records of one simulation: the total motion (slow ⊕ wave-frequency)."""

    t_s: np.ndarray
    """Times (n,), s."""
    pose: np.ndarray
    """CG position (n, 3) m (ship frame) and ZYX Euler angles (n, 3) rad → (n, 6)."""
    nu: np.ndarray
    """Body-frame velocities (n, 6), m/s and rad/s."""
    eta_m: np.ndarray
    """Incident-wave elevation at the AUH's slow horizontal position (n,), m."""
    status: int
    """Why it stopped (:data:`hydro.sim.kernel.STATUS_TEXT`)."""


def run(model: SimModel, state: SimState, commands: np.ndarray, duration_s: float, record_dt_s: float
        ) -> list[SimulationResult]:
    """Advance a batch for ``duration_s`` with ``commands`` (nb, 10) held.

    Records the total motion every ``record_dt_s`` (a whole multiple of ``sim_dt``).
    """
    nb = state.y.shape[0]
    cmd = check_commands(commands, nb)
    check_range("duration_s", duration_s, 0.0, 1e7, lo_open=True)
    every = int(round(record_dt_s / model.sim_dt))
    if every < 1 or abs(every * model.sim_dt - record_dt_s) > 1e-9 * max(1.0, record_dt_s):
        raise ValueError(f"record_dt_s = {record_dt_s} must be a whole multiple of sim_dt_s = {model.sim_dt}")
    n_steps = int(round(duration_s / model.sim_dt))
    n_rec = n_steps // every + 1
    rec = np.full((nb, n_rec, K.N_POSE), np.nan)
    eta = np.full((nb, n_rec), np.nan)
    for b in range(nb):
        K.total_pose(state.y[b], rec[b, 0])
    eta[:, 0] = state.phasor.real.sum(axis=1)
    K.advance(model, state, cmd, n_steps, every, rec, eta, 0)
    t = np.arange(n_rec) * every * model.sim_dt
    out = []
    for b in range(nb):
        pose = np.concatenate([rec[b, :, :3], quaternion_to_euler(rec[b, :, 3:7])], axis=1)
        out.append(SimulationResult(t, pose, body_velocity(rec[b, :, 3:7], rec[b, :, 7:13]), eta[b],
                                    int(state.status[b])))
    return out
