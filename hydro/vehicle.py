"""The AUH in waves beside the ship: 6-DOF nonlinear Cummins model with coefficients that follow it.

Newton–Euler in ship axes (the mean ship frame is inertial), per simulation::

    (M_RB + A∞(p̄)) ν̇_s = F_wave(p̄, t) − Σ_j C_j(p̄) x_j − ω × (I_s ω) − v̄_r × (A∞ v̄_r) + R f_b(q, ν, u, ΔV, τ)
    ṗ_s = v_s,   q̇ = ½ (0, ω_s) ⊗ q,   ẋ_j = A_j x_j + ν_s   (radiation states, shared poles)

- Kinematics: unit quaternion q (body → ship axes), any attitude and heading; ZYX Euler angles on output.
- Frame of the hydrodynamics: the database holds the upright AUH's coefficients in ship axes (its yaw does
  not matter: the hull is axisymmetric), and they are used there as they are, so added mass, radiation
  memory and wave loads stay consistent with one another at any attitude (a neutrally buoyant AUH follows
  the water): the linear-seakeeping reading of the data. Body-frame loads f_b — restoring (weight at the
  CG, buoyancy BG above it), the two buoyancy engines, quadratic drag on the velocity relative to the water
  (incident orbital velocity + current), linear damping (roll/pitch as a fraction of critical) and the
  thrusters — are turned into ship axes with R.
- Coefficients follow the AUH: they are tabulated on a box of nodes around the start
  (:func:`build_vehicle_model`) and re-interpolated (trilinear) whenever the slowly varying position p̄
  has moved ``table.refresh_m``. p̄ is a critically damped second-order low-pass of the CG position
  (``wave_frame_filter_s``): manoeuvres move it, the wave-frequency oscillation does not (feeding that back
  would add a partial, spurious second-order wave force).
- Radiation memory: the shared-pole fit of :mod:`hydro.radiation` at every node; the states are the same
  at every position (only the residues C_j move), so the interpolated model stays stable.
- Wave load per component c: Re(X̃_c(p̄) P_c(t)) with P_c = a_c e^{i(ω_c t + φ_c − k_c(x̄ cos β_c + ȳ sin β_c))}
  the incident wave at p̄ (so that the AUH's own manoeuvring gives the encounter frequency) and X̃_c its
  load relative to that wave: the AUH-alone part, the ship's scattered part (envelope × the phase of the
  scattered wave, as the database interpolates it) and the part radiated by the ship's own RAO motion
  (envelope × e^{−ikd}); each envelope is tabulated and interpolated, the phases are evaluated exactly.
  Pressure has no moment about the axis of a hull of revolution, so the component of the potential-flow
  moment along the tilted AUH's axis (which the upright-body data would otherwise give it) is removed.
- Munk moment of manoeuvring on the slowly varying velocity v̄ relative to the current (a state,
  low-passed with ``munk_filter_s``); it makes the disc pitch-unstable above ≈ 0.4 m/s of through-water
  speed, as potential flow says (A33 − A11 ≈ 254 kg against K55 = 44.5 N·m/rad).
- Actuators: four vectoring thrusters (first-order lag on thrust and on vectoring angle, saturation) and
  two buoyancy engines (volume rate-limited and saturated). Commands are held over a control step.

Integration: fixed-step RK4 of the rigid body (16 states) with the wave load, orbital velocity and
radiation force evaluated once per step at its middle (phasors advanced by recurrence, no trigonometry in
the step, re-synchronised exactly every ``RESYNC_STEPS``; the radiation states propagated exactly over
half a step with ν held); the radiation states then advance exactly over the step for ν linear between
its ends. :func:`advance` is the numba kernel, batched and parallel over simulations that share
one table (each with its own phases); :func:`advance_numpy` is its plain-numpy twin for the tests.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from hydro.config import check_range
from hydro.database import HydroDatabase
from hydro.farfield import plane_wave_kinematics
from hydro.interp import hermite_axis
from hydro.rao import auh_roll_pitch_damping, ship_rao
from hydro.seastate import SeaState
from hydro.simconfig import SimConfig
from hydro.vehicle_kernel import (  # noqa: F401
    FASTMATH,
    N_CHUNKS,
    N_COMMANDS,
    RAD0,
    RESYNC_STEPS,
    STATUS_LEFT_TABLE,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_TEXT,
    _advance_one,
    _inv6,
    _rot_at,
    advance,
    work_arrays,
)
from hydro.vehicle_numpy import _interp_np, _rot_np, advance_numpy  # noqa: F401
from hydro.vehicle_table import (  # noqa: F401
    _NODE_TABLES,
    NodeTable,
    check_table_axes,
    depth_factor_vec,
    node_table,
    table_z_top,
)

MAX_PHASE_STEP = 0.5
"""Largest ω·sim_dt (rad) accepted: the phasor recurrences and RK4 lose accuracy beyond it."""
MAX_POLE_STEP = 0.5
"""Largest |σ + iω_c|·sim_dt accepted for the radiation states (RK4 is stable to 2.8, accurate well below)."""



class VehicleModel(NamedTuple):
    """Plain arrays the kernel needs: the coefficient table, the sea's components, the vehicle and actuators."""

    xs: np.ndarray
    ys: np.ndarray
    zs: np.ndarray
    """Table axes (ship frame, m)."""
    a_inf: np.ndarray
    """A(∞) at the nodes (nx, ny, nz, 6, 6), ship axes."""
    rad: np.ndarray
    """Radiation residues C_j at the nodes (nx, ny, nz, J, 6, 6)."""
    sigma: np.ndarray
    omc: np.ndarray
    """Shared poles: decay rates and centre frequencies (J,)."""
    env_inc: np.ndarray
    """AUH-alone wave load relative to the incident wave at the CG (nz, nc, 6) complex."""
    vel_inc: np.ndarray
    """Incident orbital velocity relative to the incident wave (nz, nc, 3) complex, ship axes."""
    env_s: np.ndarray
    """Ship-scattered load envelope, scattered-wave phase removed (nx, ny, nz, nc, 6) complex."""
    env_o: np.ndarray
    """Ship-induced load envelope, outgoing phase e^{−ikd} removed (nx, ny, nz, nc, 6) complex."""
    omega: np.ndarray
    k: np.ndarray
    cos_b: np.ndarray
    sin_b: np.ndarray
    """Component frequencies (rad/s), wavenumbers (rad/m) and heading cosines/sines (nc,)."""
    hull: np.ndarray
    """Ship half-length and half-beam, m (2,)."""
    mass_rb: np.ndarray
    """Rigid-body mass matrix about the CG (6, 6)."""
    lin_damp: np.ndarray
    """Linear damping, body frame (6, 6)."""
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
    ramp_s: float
    """The wave load rises as ½(1 − cos(πt/ramp_s)) over the first ``ramp_s`` (0: none), s."""
    munk_rate: float
    """1 / the time constant of the slow velocity that drives the Munk terms, 1/s."""
    filter_s: float
    """Time constant of the slowly varying position at which the wave loads and coefficients are taken, s."""
    depth: float
    """Water depth, m (inf: deep); the tabulated loads are stored divided by the wave's depth decay."""
    step_waves: np.ndarray
    """(6, nc) per-step constants of the components: cos, sin of ω dt/2 and ω dt; k cos β, k sin β
    (derived from the fields above by :func:`step_constants`; rebuild them if you replace those)."""
    step_poles: np.ndarray
    """(9, J) exact propagators of the radiation states over dt/2 and dt (:func:`step_constants`)."""
    z_hold: float
    """Above the table's top layer and up to this z (m) the top layer's coefficients are held (the depth decay
    still follows z) instead of stopping: an operating area that reaches the surface, where breaching ends an
    episode. Default: the top layer itself (no hold)."""


class VehicleState(NamedTuple):
    """Per-simulation arrays (leading axis: the batch), advanced in place by :func:`advance`."""

    y: np.ndarray
    """(nb, 16 + 12J): CG position (3, ship frame), quaternion (4, w x y z), ν_s (6, ship axes), slow velocity v̄
    (3, ship axes), radiation states (x_c of pole j, DOF e at 16 + 6j + e; x_s at 16 + 6J + 6j + e)."""
    act: np.ndarray
    """(nb, 10): thrust (4, N), vectoring angle (4, rad), buoyancy-engine volume (2, m³)."""
    phasor: np.ndarray
    """(nb, nc) complex: P_c, the incident wave component at the AUH."""
    theta: np.ndarray
    """(nb, nc): the phase of P_c, accumulated exactly (for re-synchronisation)."""
    amp: np.ndarray
    """(nb, nc): component amplitudes, m."""
    t: np.ndarray
    """(nb,): time, s."""
    steps: np.ndarray
    """(nb,) int: steps taken."""
    status: np.ndarray
    """(nb,) int: :data:`STATUS_OK` or why the simulation stopped."""
    pbar: np.ndarray
    """(nb, 6): the slowly varying (filtered) CG position at which waves and coefficients are evaluated, and
    its rate (a critically damped second-order low-pass of the CG position)."""
    ref: np.ndarray
    """(nb, 3): position of the last coefficient refresh (NaN: refresh now)."""
    xt: np.ndarray
    """(nb, nc, 6) complex: interpolated wave load per component at ``ref``."""
    ut: np.ndarray
    """(nb, nc, 3) complex: interpolated orbital velocity per component."""
    minv: np.ndarray
    """(nb, 6, 6): (M_RB + A∞)⁻¹ at ``ref`` (ship axes)."""
    ainf: np.ndarray
    """(nb, 6, 6): A∞ at ``ref`` (ship axes)."""
    cr: np.ndarray
    """(nb, 6, 6J): radiation residues at ``ref``, cr[b, d, 6j + e] = C_j[d, e]."""
    cur: np.ndarray
    """(nb, 3): current velocity, ship axes, m/s (per simulation: scenario randomisation)."""
    quad: np.ndarray
    """(nb, 6): quadratic drag per DOF."""
    mrb: np.ndarray
    """(nb, 6, 6): rigid-body mass matrix about the CG."""
    lind: np.ndarray
    """(nb, 6, 6): linear damping, body frame."""
    phys: np.ndarray
    """(nb, 4): ρ g V (N), m g (N), BG (m), ρ g (N/m³)."""
    active: np.ndarray
    """(nb, 2) int: the components [lo, hi) that carry a wave (every other amplitude is zero), which alone the
    kernel visits: a batch on a table of several headings pays only for its own sea. Set from ``amp`` by
    :func:`active_range`; a caller changing ``amp`` sets it again."""




def build_vehicle_model(db: HydroDatabase, cfg: SimConfig, sea: SeaState, start_s: Sequence[float] | np.ndarray, *,
                        alone: bool = False, progress: bool = False,
                        axes: Sequence[Sequence[float] | np.ndarray] | None = None,
                        cache_dir: str | Path | None = None,
                        table_headings: Sequence[float] | None = None, memory: bool = False) -> VehicleModel:
    """The kernel's arrays for ``sea`` on ``cfg.table``'s box around ``start_s`` (m, ship frame).

    The node table (the slow part, ~16 s for the default box) is cached per box, start and heading set;
    a new sea with the same headings then costs a fraction of a second. ``axes`` and ``cache_dir`` are
    passed to :func:`node_table`; ``table_headings`` (rad, a superset of the sea's) names the table to use,
    so that seas of fewer headings (or a calm one) share one table. ``alone`` leaves the ship out (its
    scattered and radiated waves). ``memory``: the two-layer model's radiation fits (:mod:`hydro.sim.memory`).
    """
    db.check_band(sea.omega)
    comp_head = np.round(np.mod(sea.heading, 2 * np.pi), 9)
    heads = list(comp_head) if table_headings is None else list(table_headings)
    have = set(np.round(np.mod(heads, 2 * np.pi), 9).tolist())
    if not set(comp_head.tolist()) <= have:
        raise ValueError(f"table_headings {table_headings} must include every heading of the sea's components")
    nt = node_table(db, cfg, start_s, heads, alone=alone, progress=progress, axes=axes, cache_dir=cache_dir,
                    memory=memory)
    nx, ny, nz, nc = len(nt.xs), len(nt.ys), len(nt.zs), len(sea.omega)
    xi_ship = (np.zeros((nc, 6), dtype=complex) if alone else
               np.array([ship_rao(db, float(w), float(h)) for w, h in zip(sea.omega, sea.heading, strict=True)]))
    env_s = np.zeros((nx, ny, nz, nc, 6), dtype=complex)
    env_o = np.zeros((nx, ny, nz, nc, 6), dtype=complex)
    env_inc = np.zeros((nz, nc, 6), dtype=complex)
    for h in nt.inc:
        sel = np.nonzero(comp_head == round(h, 9))[0]
        if not len(sel):
            continue
        w = sea.omega[sel]
        env_s[:, :, :, sel] = hermite_axis(nt.env_s[h], db.omegas, w, axis=3)
        rad = np.einsum("ijkcab,cb->ijkca", hermite_axis(nt.cpl[h], db.omegas, w, axis=3), xi_ship[sel])
        env_o[:, :, :, sel] = hermite_axis(nt.env_o[h], db.omegas, w, axis=3) + rad
        env_inc[:, sel] = hermite_axis(nt.inc[h], db.omegas, w, axis=1)
    vel = np.zeros((nz, nc, 3), dtype=complex)
    water = db.cfg.water
    for m, z in enumerate(nt.zs):
        for c in range(nc):
            vel[m, c] = plane_wave_kinematics(float(sea.omega[c]), float(sea.k[c]), float(z), water.g_m_s2,
                                              float(sea.heading[c]), water.depth_m)[0]
    # the loads are stored divided by the wave's depth decay (node_table), the velocity is divided here; the
    # kernel puts f(z) back at the actual depth
    decay = np.stack([depth_factor_vec(sea.k, float(z), water.depth_m) for z in nt.zs])  # (nz, nc)
    vel /= decay[:, :, None]
    return _assemble(db, cfg, sea, (nt.xs, nt.ys, nt.zs), nt.a_inf, nt.rad, nt.sigma, nt.omc, env_inc, vel,
                     env_s, env_o)



def _assemble(db: HydroDatabase, cfg: SimConfig, sea: SeaState, axes: tuple[np.ndarray, ...], a_inf: np.ndarray,
              rad_c: np.ndarray, sigma: np.ndarray, omc: np.ndarray, env_inc: np.ndarray, vel: np.ndarray,
              env_s: np.ndarray, env_o: np.ndarray) -> VehicleModel:
    water = db.cfg.water
    auh = db.auh
    rg = water.rho_kg_m3 * water.g_m_s2
    d = cfg.damping
    lin = np.diag(d.linear) + auh_roll_pitch_damping(db, float(np.mean(axes[2])), d.roll_pitch_damping_ratio)
    cur = cfg.current
    cd = math.radians(cur.direction_deg)
    thr_lim = np.array([[t.max_thrust_n, t.time_constant_s, math.radians(t.max_vector_deg), t.vector_time_constant_s]
                        for t in cfg.thrusters])
    eng_lim = np.array([[e.max_volume_ml * 1e-6, e.max_rate_ml_s * 1e-6] for e in cfg.buoyancy_engines])
    cos_b, sin_b = np.cos(sea.heading), np.sin(sea.heading)
    step_waves, step_poles = step_constants(np.asarray(sea.omega, dtype=float), np.asarray(sea.k, dtype=float), cos_b,
                                            sin_b, sigma, omc, float(cfg.sim_dt_s))
    model = VehicleModel(
        xs=np.ascontiguousarray(axes[0], dtype=float), ys=np.ascontiguousarray(axes[1], dtype=float),
        zs=np.ascontiguousarray(axes[2], dtype=float), a_inf=a_inf, rad=np.ascontiguousarray(rad_c),
        sigma=sigma, omc=omc,
        env_inc=env_inc, vel_inc=vel, env_s=env_s, env_o=env_o,
        omega=np.asarray(sea.omega, dtype=float), k=np.asarray(sea.k, dtype=float),
        cos_b=cos_b, sin_b=sin_b,
        hull=np.array([0.5 * db.cfg.ship.length_m, 0.5 * db.cfg.ship.beam_m]),
        mass_rb=np.asarray(db.ds["auh_mass_matrix"].values, dtype=float),
        lin_damp=np.ascontiguousarray(lin), quad=np.asarray(d.quadratic, dtype=float),
        current=np.array([cur.speed_m_s * math.cos(cd), cur.speed_m_s * math.sin(cd), 0.0]),
        phys=np.array([rg * auh.volume, auh.mass * water.g_m_s2, db.cfg.auh.bg_m, rg]),
        thr_pos=np.array([t.position_m for t in cfg.thrusters]), thr_dir=np.array([t.direction for t in cfg.thrusters]),
        thr_lim=thr_lim, eng_pos=np.array([e.position_m for e in cfg.buoyancy_engines]), eng_lim=eng_lim,
        sim_dt=float(cfg.sim_dt_s), refresh_m=float(cfg.table.refresh_m), ramp_s=float(cfg.wave_ramp_s),
        filter_s=float(cfg.wave_frame_filter_s), munk_rate=1.0 / float(cfg.munk_filter_s),
        depth=float(db.cfg.water.depth_m), step_waves=step_waves, step_poles=step_poles, z_hold=float(axes[2][-1]))
    check_time_step(model)
    return model


def step_constants(omega: np.ndarray, k: np.ndarray, cos_b: np.ndarray, sin_b: np.ndarray, sigma: np.ndarray,
                   omc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's per-step constants: (6, nc) phasor turns and wavenumber components, (9, J) propagators.

    Poles λ = −σ + iω_c: over dt/2, e^{λdt/2} (re, im) and Re((e^{λdt/2} − 1)/λ); over dt, E = e^{λdt},
    G = (E − 1)/λ and H = (E − 1 − λdt)/λ² (re, im each).
    """
    waves = np.stack([np.cos(0.5 * dt * omega), np.sin(0.5 * dt * omega), np.cos(dt * omega), np.sin(dt * omega),
                      k * cos_b, k * sin_b])
    lam = -np.asarray(sigma, dtype=float) + 1j * np.asarray(omc, dtype=float)
    eh = np.exp(0.5 * dt * lam)
    ef = np.exp(dt * lam)
    gf = (ef - 1.0) / lam
    hf = (ef - 1.0 - lam * dt) / lam**2
    poles = np.stack([eh.real, eh.imag, ((eh - 1.0) / lam).real, ef.real, ef.imag, gf.real, gf.imag, hf.real, hf.imag])
    return np.ascontiguousarray(waves), np.ascontiguousarray(poles)


def check_time_step(model: VehicleModel) -> None:
    """Raise ``ValueError`` if ``sim_dt`` is too large for the waves or the radiation states."""
    dt = model.sim_dt
    w_max = float(np.max(model.omega)) if len(model.omega) else 0.0
    pole = float(np.max(np.hypot(model.sigma, model.omc)))
    lim = min(MAX_PHASE_STEP / max(w_max, 1e-12), MAX_POLE_STEP / pole)
    if dt > lim:
        raise ValueError(f"sim_dt_s = {dt:g} s is too large for the highest wave frequency ({w_max:.2f} rad/s) and "
                         f"the fastest radiation pole (|s| = {pole:.2f} rad/s); allowed sim_dt_s ≤ {lim:.4f} s")


# ----------------------------------------------------------------------------------------- state
def initial_state(model: VehicleModel, sea_amplitude: np.ndarray, sea_phase: np.ndarray, start_s: np.ndarray,
                  euler0: np.ndarray | None = None, nu0: np.ndarray | None = None,
                  volume0_m3: np.ndarray | None = None) -> VehicleState:
    """States of a batch: amplitudes and phases (nb, nc), starts (nb, 3) m, attitudes (nb, 3) rad (roll, pitch, yaw).

    The vehicle's parameters (current, drag, mass matrix, linear damping, ``phys``) start as the model's, one
    copy per simulation, which a caller may then change per simulation (scenario randomisation).
    """
    amp = np.atleast_2d(np.asarray(sea_amplitude, dtype=float))
    ph = np.atleast_2d(np.asarray(sea_phase, dtype=float))
    nb, nc = amp.shape
    start = np.broadcast_to(np.asarray(start_s, dtype=float), (nb, 3))
    nj = len(model.sigma)
    y = np.zeros((nb, RAD0 + 12 * nj))
    y[:, :3] = start
    e = np.zeros((nb, 3)) if euler0 is None else np.broadcast_to(np.asarray(euler0, dtype=float), (nb, 3))
    y[:, 3:7] = euler_to_quaternion(e)
    if nu0 is not None:  # given in the body frame
        rot = np.stack([_rot_np(q) for q in y[:, 3:7]])
        nu_b = np.broadcast_to(np.asarray(nu0, dtype=float), (nb, 6))
        y[:, 7:10] = np.einsum("bij,bj->bi", rot, nu_b[:, :3])
        y[:, 10:13] = np.einsum("bij,bj->bi", rot, nu_b[:, 3:])
        y[:, 13:16] = y[:, 7:10]  # the slow velocity starts at the velocity
    act = np.zeros((nb, N_COMMANDS))
    if volume0_m3 is not None:
        act[:, 8:10] = volume0_m3
    theta = ph - model.k[None, :] * (start[:, :1] * model.cos_b[None, :] + start[:, 1:2] * model.sin_b[None, :])
    return VehicleState(y=y, act=act, phasor=amp * np.exp(1j * theta), theta=theta.copy(), amp=amp.copy(),
                        t=np.zeros(nb), steps=np.zeros(nb, dtype=np.int64), status=np.zeros(nb, dtype=np.int64),
                        pbar=np.concatenate([start, np.zeros((nb, 3))], axis=1),
                        ref=np.full((nb, 3), np.nan), xt=np.zeros((nb, nc, 6), dtype=complex),
                        ut=np.zeros((nb, nc, 3), dtype=complex), minv=np.zeros((nb, 6, 6)),
                        ainf=np.zeros((nb, 6, 6)), cr=np.zeros((nb, 6, 6 * nj)),
                        cur=np.repeat(model.current[None], nb, axis=0), quad=np.repeat(model.quad[None], nb, axis=0),
                        mrb=np.repeat(model.mass_rb[None], nb, axis=0),
                        lind=np.repeat(model.lin_damp[None], nb, axis=0), phys=np.repeat(model.phys[None], nb, axis=0),
                        active=active_range(amp))


def active_range(amp: np.ndarray) -> np.ndarray:
    """(nb, 2) int: per simulation the smallest component range [lo, hi) holding every non-zero amplitude."""
    amp = np.atleast_2d(amp)
    nz = amp != 0.0
    lo = np.where(nz.any(axis=1), nz.argmax(axis=1), 0)
    hi = np.where(nz.any(axis=1), amp.shape[1] - nz[:, ::-1].argmax(axis=1), 0)
    return np.stack([lo, hi], axis=1).astype(np.int64)


def euler_to_quaternion(e: np.ndarray) -> np.ndarray:
    """Quaternions (…, 4) (w, x, y, z) of ZYX Euler angles (…, 3) (roll φ, pitch θ, yaw ψ), rad."""
    e = np.asarray(e, dtype=float)
    cr, sr = np.cos(0.5 * e[..., 0]), np.sin(0.5 * e[..., 0])
    cp, sp = np.cos(0.5 * e[..., 1]), np.sin(0.5 * e[..., 1])
    cy, sy = np.cos(0.5 * e[..., 2]), np.sin(0.5 * e[..., 2])
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)


def quaternion_to_euler(q: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (…, 3) (roll, pitch, yaw), rad, of unit quaternions (…, 4) (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def body_velocity(q: np.ndarray, nu_s: np.ndarray) -> np.ndarray:
    """Body-frame velocities (n, 6) from quaternions (n, 4) and ship-axes velocities ν_s (n, 6); NaN rows stay."""
    out = np.full_like(nu_s, np.nan)
    ok = np.all(np.isfinite(q), axis=1)
    rot = np.stack([_rot_np(qq) for qq in q[ok]]) if ok.any() else np.zeros((0, 3, 3))
    out[ok, :3] = np.einsum("bji,bj->bi", rot, nu_s[ok, :3])
    out[ok, 3:] = np.einsum("bji,bj->bi", rot, nu_s[ok, 3:])
    return out


def check_commands(commands: np.ndarray, nb: int) -> np.ndarray:
    """Commands as a (nb, 10) float array, or ``ValueError`` naming the first non-finite entry."""
    c = np.asarray(commands, dtype=float)
    c = np.broadcast_to(c, (nb, N_COMMANDS)) if c.ndim == 1 else c
    if c.shape != (nb, N_COMMANDS):
        raise ValueError(f"commands must have shape ({nb}, {N_COMMANDS}), got {c.shape}")
    bad = np.argwhere(~np.isfinite(c))
    if len(bad):
        b, j = (int(v) for v in bad[0])
        raise ValueError(f"commands[{b}, {j}] = {c[b, j]} is not finite; allowed: finite numbers "
                         f"(thrust N, vectoring angle rad, buoyancy-engine rate m³/s)")
    return np.ascontiguousarray(c)


# ----------------------------------------------------------------------------------------- driver
class SimulationResult(NamedTuple):
    """Records of one simulation."""

    t_s: np.ndarray
    """Times (n,), s."""
    pose: np.ndarray
    """CG position (n, 3) m (ship frame) and ZYX Euler angles (n, 3) rad → (n, 6)."""
    nu: np.ndarray
    """Body-frame velocities (n, 6), m/s and rad/s."""
    eta_m: np.ndarray
    """Incident-wave elevation at the AUH's horizontal position (n,), m."""
    status: int
    """Why it stopped (:data:`STATUS_TEXT`)."""


def run(model: VehicleModel, state: VehicleState, commands: np.ndarray, duration_s: float, record_dt_s: float
        ) -> list[SimulationResult]:
    """Advance a batch for ``duration_s`` with ``commands`` (nb, 10) held; records every ``record_dt_s``."""
    nb = state.y.shape[0]
    cmd = check_commands(commands, nb)
    check_range("duration_s", duration_s, 0.0, 1e7, lo_open=True)
    every = int(round(record_dt_s / model.sim_dt))
    if every < 1 or abs(every * model.sim_dt - record_dt_s) > 1e-9 * max(1.0, record_dt_s):
        raise ValueError(f"record_dt_s = {record_dt_s} must be a whole multiple of sim_dt_s = {model.sim_dt}")
    n_steps = int(round(duration_s / model.sim_dt))
    n_rec = n_steps // every + 1
    rec = np.full((nb, n_rec, 13), np.nan)
    eta = np.full((nb, n_rec), np.nan)
    rec[:, 0] = state.y[:, :13]
    eta[:, 0] = state.phasor.real.sum(axis=1)
    advance(model, state, cmd, n_steps, every, rec, eta, 0)
    out = []
    t = np.arange(n_rec) * every * model.sim_dt
    for b in range(nb):
        pose = np.concatenate([rec[b, :, :3], quaternion_to_euler(rec[b, :, 3:7])], axis=1)
        out.append(SimulationResult(t, pose, body_velocity(rec[b, :, 3:7], rec[b, :, 7:13]), eta[b],
                                    int(state.status[b])))
    return out
