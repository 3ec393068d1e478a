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
from numba import njit, prange

from hydro.config import check_range
from hydro.conventions import incident_phase
from hydro.database import HydroDatabase
from hydro.farfield import depth_factor, outgoing_phase, plane_wave_kinematics, rotate_axisymmetric
from hydro.radiation import added_mass_infinite, fit_radiation
from hydro.rao import auh_roll_pitch_damping, ship_rao
from hydro.seastate import SeaState
from hydro.simconfig import SimConfig

RESYNC_STEPS = 500
"""Steps between exact re-synchronisations of the wave phasors."""
RAD0 = 16
"""Index of the first radiation state: position 3, quaternion 4, ν 6, slow velocity 3."""
N_COMMANDS = 10
"""Command vector: thrust (4, N), vectoring angle (4, rad), buoyancy-engine volume rate (2, m³/s)."""
STATUS_OK, STATUS_LEFT_TABLE, STATUS_NONFINITE = 0, 1, 2
STATUS_TEXT = {STATUS_OK: "ok", STATUS_LEFT_TABLE: "left the coefficient table", STATUS_NONFINITE: "non-finite state"}
_FAST = {"reassoc", "contract", "arcp", "nsz"}
FASTMATH = _FAST
"""The kernel's fast-math flags (no ``nnan``/``ninf``: finiteness checks stay exact), for callers that inline it."""
"""LLVM fast-math flags of the kernels: reordering for SIMD, but NaN and infinity stay detectable."""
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


# ----------------------------------------------------------------------------------------- table
def _box_axis(centre: float, half: float, spacing: float, lo: float, hi: float) -> np.ndarray:
    n = int(math.floor(half / spacing + 1e-9))
    ax = centre + spacing * np.arange(-n, n + 1)
    ax = ax[(ax >= lo - 1e-9) & (ax <= hi + 1e-9)]
    return ax if len(ax) else np.array([centre])


def _interp_omega(omegas: np.ndarray, values: np.ndarray, w: np.ndarray, axis: int = 0) -> np.ndarray:
    """Linear interpolation of ``values`` along ``axis`` (the stored frequencies ``omegas``) to ``w`` (m,).

    The result has ``w``'s length in place of that axis (``w`` inside the stored band).
    """
    i1 = np.clip(np.searchsorted(omegas, w), 1, len(omegas) - 1)
    i0 = i1 - 1
    t = (w - omegas[i0]) / (omegas[i1] - omegas[i0])
    v0, v1 = np.take(values, i0, axis=axis), np.take(values, i1, axis=axis)
    shape = [1] * values.ndim
    shape[axis] = len(w)
    t = t.reshape(shape)
    return (1.0 - t) * v0 + t * v1


def _node_coefficients(db: HydroDatabase, p: np.ndarray, heading: float, alone: bool
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At one node and heading, per stored ω: A, B, incident-part, scattered and outgoing envelopes, coupling.

    The envelopes are what the database itself interpolates in ω, so linear interpolation of them to the
    components' frequencies reproduces :meth:`HydroDatabase.coefficients` at those frequencies.
    """
    nw = len(db.omegas)
    a, b = np.empty((nw, 6, 6)), np.empty((nw, 6, 6))
    inc, es, eo = (np.zeros((nw, 6), dtype=complex) for _ in range(3))
    cpl = np.zeros((nw, 6, 6), dtype=complex)
    w_near = 0.0 if alone else db.blend_weight(p[0], p[1])
    for iw, w in enumerate(db.omegas):
        w = float(w)
        k = float(db.k[iw])
        ip = complex(incident_phase(k, heading, p[0], p[1]))
        sp = complex(db.scatter_phase(k, heading, p[0], p[1]))
        op = complex(outgoing_phase(k, float(db.ship.horizontal_distance(p[0], p[1]))))
        al = db.coefficients(p, w, heading, model="alone")
        inc[iw] = al.excitation / ip
        if alone:
            a[iw], b[iw] = al.added_mass, al.damping
            continue
        c = db.coefficients(p, w, heading, model="blend")
        a[iw], b[iw] = c.added_mass, c.damping
        cpl[iw] = c.coupling / op
        if w_near >= 1.0:
            es[iw] = (c.excitation - al.excitation) / sp
        elif w_near <= 0.0:
            eo[iw] = (c.excitation - al.excitation) / op
        else:
            near = db.coefficients(p, w, heading, model="near")
            far = db.coefficients(p, w, heading, model="far")
            es[iw] = w_near * (near.excitation - al.excitation) / sp
            eo[iw] = (1.0 - w_near) * (far.excitation - al.excitation) / op
    return a, b, inc, es, eo, cpl


class NodeTable(NamedTuple):
    """The sea-independent part of a coefficient table (built once per box and heading set, cached).

    Per node: the radiation fit and A∞; per heading: the load envelopes at the database's frequencies.
    :func:`build_vehicle_model` turns it into a :class:`VehicleModel` for any sea in a fraction of a second.
    """

    xs: np.ndarray
    ys: np.ndarray
    zs: np.ndarray
    a_inf: np.ndarray
    """(nx, ny, nz, 6, 6)."""
    rad: np.ndarray
    """(nx, ny, nz, J, 6, 6)."""
    sigma: np.ndarray
    omc: np.ndarray
    inc: dict[float, np.ndarray]
    """heading → AUH-alone load relative to the incident wave (nz, nω, 6)."""
    env_s: dict[float, np.ndarray]
    """heading → scattered-load envelope (nx, ny, nz, nω, 6)."""
    env_o: dict[float, np.ndarray]
    """heading → outgoing-phase envelope of the far model's scattered load (nx, ny, nz, nω, 6)."""
    cpl: dict[float, np.ndarray]
    """heading → coupling envelope, force per unit ship motion (nx, ny, nz, nω, 6, 6)."""


_NODE_TABLES: dict[tuple, NodeTable] = {}
_NODE_TABLES_MAX = 8


def table_z_top(db: HydroDatabase) -> float:
    """The highest CG depth (m, ship frame) at which the upright AUH stays below the mean surface."""
    return -(db.cfg.auh.bg_m + 0.5 * db.cfg.auh.height_m) - 1e-3


def check_table_axes(db: HydroDatabase, axes: Sequence[Sequence[float] | np.ndarray]) -> tuple[np.ndarray, ...]:
    """Explicit table axes (x, y, z in m, ship frame) as ascending arrays inside the database, or ``ValueError``."""
    if len(axes) != 3:
        raise ValueError(f"table axes must be three (x, y, z), got {len(axes)}")
    fx, fy = db.far_axes
    bounds = ((float(fx[0]), float(fx[-1])), (float(fy[0]), float(fy[-1])), (float(db.alone_z[0]), table_z_top(db)))
    out = []
    for name, ax, (lo, hi) in zip("xyz", axes, bounds, strict=True):
        a = np.asarray(ax, dtype=float)
        if a.ndim != 1 or not len(a) or not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0.0):
            raise ValueError(f"table axis {name} must be a non-empty ascending list of finite values (m), got {a}")
        if a[0] < lo - 1e-9 or a[-1] > hi + 1e-9:
            raise ValueError(f"table axis {name} spans [{a[0]:g}, {a[-1]:g}] m; allowed: within [{lo:g}, {hi:g}] m "
                             f"(the database's extent{', below the surface' if name == 'z' else ''})")
        out.append(np.ascontiguousarray(a))
    return tuple(out)


def node_table(db: HydroDatabase, cfg: SimConfig, start_s: Sequence[float] | np.ndarray, headings: Sequence[float],
               *, alone: bool = False, progress: bool = False,
               axes: Sequence[Sequence[float] | np.ndarray] | None = None,
               cache_dir: str | Path | None = None) -> NodeTable:
    """The coefficient nodes of ``cfg.table``'s box around ``start_s`` for the wave ``headings`` (rad), cached.

    ``axes`` (x, y, z node positions, m, ship frame) replace the box when given: an operating area that
    follows the database's own grid. Nodes the AUH cannot occupy (in the hull, above the surface) take the
    values of the nearest valid node: it cannot reach them without the collision that ends a simulation.
    Tables are kept in memory per process and, with ``cache_dir``, on disk (:mod:`hydro.tablecache`).
    """
    heads = tuple(sorted({round(float(np.mod(h, 2 * np.pi)), 9) for h in headings}))
    for h in heads:
        db.check_heading(h)
    if axes is None:
        p0 = db.check_position(start_s)
        tc = cfg.table
        fx, fy = db.far_axes
        xs = _box_axis(p0[0], tc.half_width_m, tc.spacing_m, float(fx[0]), float(fx[-1]))
        ys = _box_axis(p0[1], tc.half_width_m, tc.spacing_m, float(fy[0]), float(fy[-1]))
        zs = _box_axis(p0[2], tc.half_height_m, tc.spacing_z_m, float(db.alone_z[0]), table_z_top(db))
    else:
        xs, ys, zs = check_table_axes(db, axes)
    key = (str(db.path.resolve()), db.cfg.sha256(), xs.tobytes(), ys.tobytes(), zs.tobytes(), heads, alone)
    hit = _NODE_TABLES.get(key)
    if hit is not None:
        return hit
    if cache_dir is not None:
        from hydro import tablecache

        hit = tablecache.load(cache_dir, db, (xs, ys, zs), heads, alone)
        if hit is not None:
            _remember(key, hit)
            return hit
    out = _compute_node_table(db, xs, ys, zs, heads, alone, progress)
    _remember(key, out)
    if cache_dir is not None:
        tablecache.save(cache_dir, db, (xs, ys, zs), heads, alone, out)
    return out


def _remember(key: tuple, table: NodeTable) -> None:
    if len(_NODE_TABLES) >= _NODE_TABLES_MAX:
        _NODE_TABLES.pop(next(iter(_NODE_TABLES)))
    _NODE_TABLES[key] = table


NODE_BLOCK = 32
"""Nodes per unit of work when a large table is computed in worker processes."""
_FORK_DB: list[HydroDatabase] = []


def _node_block(points: list[np.ndarray], heads: tuple[float, ...], alone: bool) -> list:
    """Per point: None (in the hull, above the surface) or (A, B, [per heading: inc, scattered, outgoing, coupling])."""
    db = _FORK_DB[0]
    out: list = []
    for p in points:
        try:
            db.check_position(p)
        except ValueError:
            out.append(None)
            continue
        per_head = []
        a = b = None
        for h in heads:
            a, b, inc_h, es, eo, cp = _node_coefficients(db, p, h, alone)
            per_head.append((inc_h, es, eo, cp))
        out.append((a, b, per_head))
    return out


def _map_node_blocks(db: HydroDatabase, blocks: list[list[np.ndarray]], heads: tuple[float, ...], alone: bool):
    """Yield (block index list, rows) for every block: in forked worker processes when the table is large."""
    import os

    starts = np.cumsum([0] + [len(b) for b in blocks])
    work = int(starts[-1]) * max(len(heads), 1)
    workers = min(os.cpu_count() or 1, len(blocks))
    _FORK_DB[:] = [db]
    if work < 400 or workers < 2:
        for k, blk in enumerate(blocks):
            yield list(range(starts[k], starts[k + 1])), _node_block(blk, heads, alone)
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("fork")) as pool:
        futures = [pool.submit(_node_block, blk, heads, alone) for blk in blocks]
        for k, fut in enumerate(futures):
            yield list(range(starts[k], starts[k + 1])), fut.result()


def _compute_node_table(db: HydroDatabase, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, heads: tuple[float, ...],
                        alone: bool, progress: bool) -> NodeTable:
    nx, ny, nz, nw = len(xs), len(ys), len(zs), len(db.omegas)
    valid = np.zeros((nx, ny, nz), dtype=bool)
    a_nodes = np.zeros((nx, ny, nz, nw, 6, 6))
    b_nodes = np.zeros((nx, ny, nz, nw, 6, 6))
    inc = {h: np.zeros((nz, nw, 6), dtype=complex) for h in heads}
    env_s = {h: np.zeros((nx, ny, nz, nw, 6), dtype=complex) for h in heads}
    env_o = {h: np.zeros((nx, ny, nz, nw, 6), dtype=complex) for h in heads}
    cpl = {h: np.zeros((nx, ny, nz, nw, 6, 6), dtype=complex) for h in heads}
    idx = [(i, j, m) for i in range(nx) for j in range(ny) for m in range(nz)]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(idx) * len(heads), desc="coefficient table", unit="node")
    points = [np.array([xs[i], ys[j], zs[m]]) for i, j, m in idx]
    blocks = [list(range(k, min(k + NODE_BLOCK, len(idx)))) for k in range(0, len(idx), NODE_BLOCK)]
    for block, rows in _map_node_blocks(db, [[points[n] for n in blk] for blk in blocks], heads, alone):
        for n, row in zip(block, rows, strict=True):
            if bar is not None:
                bar.update(len(heads))
            if row is None:
                continue
            i, j, m = idx[n]
            valid[i, j, m] = True
            a_nodes[i, j, m], b_nodes[i, j, m] = row[0], row[1]  # A and B do not depend on the heading
            for h, (inc_h, es, eo, cp) in zip(heads, row[2], strict=True):
                inc[h][m], env_s[h][i, j, m], env_o[h][i, j, m], cpl[h][i, j, m] = inc_h, es, eo, cp
    if bar is not None:
        bar.close()
    if not valid.any():
        raise ValueError(f"no valid node in the coefficient table x {xs[[0, -1]].tolist()}, y {ys[[0, -1]].tolist()}, "
                         f"z {zs[[0, -1]].tolist()} m: every node is in the hull or above the surface")
    # divide out the wave's depth decay f(k, z) at the stored frequencies, as the database does for its
    # envelopes: the loads vary like e^{kz}, which linear interpolation in z would miss by ~3 % at 3 rad/s
    # between nodes 0.5 m apart; the kernel multiplies f back in at the actual depth
    decay = np.stack([depth_factor_vec(db.k, float(z), db.cfg.water.depth_m) for z in zs])  # (nz, nω)
    for h in heads:
        env_s[h] /= decay[None, None, :, :, None]
        env_o[h] /= decay[None, None, :, :, None]
        cpl[h] /= decay[None, None, :, :, None, None]
    _fill_invalid(valid, (a_nodes, b_nodes, *env_s.values(), *env_o.values(), *cpl.values()))
    for h in heads:  # the AUH-alone part needs no valid node: every depth layer, even one the hull blocks
        for m, z in enumerate(zs):
            for iw in range(nw):
                inc[h][m, iw] = rotate_axisymmetric(db.alone_coefficients(iw, float(z))[2], h) / decay[m, iw]
    a_inf = np.zeros((nx, ny, nz, 6, 6))
    fits = []
    seen: dict[bytes, tuple] = {}  # nodes with the same A(ω), B(ω) (far from the hull: the AUH alone) share a fit
    for i, j, m in idx:
        a, b = a_nodes[i, j, m], b_nodes[i, j, m]
        sig = a.tobytes() + b.tobytes()
        if sig not in seen:
            ainf = added_mass_infinite(db.omegas, a, b, t_max_s=60.0, dt_s=0.05).value
            seen[sig] = (0.5 * (ainf + ainf.T), fit_radiation(db.omegas, a, b, ainf))
        a_inf[i, j, m], fit = seen[sig]
        fits.append(fit)
    rad_c = np.stack([f.coeff for f in fits]).reshape(nx, ny, nz, len(fits[0].sigma), 6, 6)
    return NodeTable(xs, ys, zs, a_inf, np.ascontiguousarray(rad_c), np.asarray(fits[0].sigma, dtype=float),
                     np.asarray(fits[0].omega_c, dtype=float), inc, env_s, env_o, cpl)


def build_vehicle_model(db: HydroDatabase, cfg: SimConfig, sea: SeaState, start_s: Sequence[float] | np.ndarray, *,
                        alone: bool = False, progress: bool = False,
                        axes: Sequence[Sequence[float] | np.ndarray] | None = None,
                        cache_dir: str | Path | None = None,
                        table_headings: Sequence[float] | None = None) -> VehicleModel:
    """The kernel's arrays for ``sea`` on ``cfg.table``'s box around ``start_s`` (m, ship frame).

    The node table (the slow part, ~16 s for the default box) is cached per box, start and heading set;
    a new sea with the same headings then costs a fraction of a second. ``axes`` and ``cache_dir`` are
    passed to :func:`node_table`; ``table_headings`` (rad, a superset of the sea's) names the table to use,
    so that seas of fewer headings (or a calm one) share one table. ``alone`` leaves the ship out (its
    scattered and radiated waves).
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
    for h in nt.inc:
        sel = np.nonzero(comp_head == round(h, 9))[0]
        if not len(sel):
            continue
        w = sea.omega[sel]
        env_s[:, :, :, sel] = _interp_omega(db.omegas, nt.env_s[h], w, axis=3)
        rad = np.einsum("ijkcab,cb->ijkca", _interp_omega(db.omegas, nt.cpl[h], w, axis=3), xi_ship[sel])
        env_o[:, :, :, sel] = _interp_omega(db.omegas, nt.env_o[h], w, axis=3) + rad
        env_inc[:, sel] = _interp_omega(db.omegas, nt.inc[h], w, axis=1)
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


def _fill_invalid(valid: np.ndarray, arrays: tuple[np.ndarray, ...]) -> None:
    """Copy the nearest valid node's values into invalid nodes (index distance)."""
    good = np.argwhere(valid)
    for bad in np.argwhere(~valid):
        src = good[np.argmin(((good - bad) ** 2).sum(axis=1))]
        for arr in arrays:
            arr[tuple(bad)] = arr[tuple(src)]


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


# ----------------------------------------------------------------------------------------- kernel
@njit(cache=True, error_model="numpy")
def _bracket(ax, v):
    n = ax.shape[0]
    if n == 1:
        return 0, 0, 0.0
    i = 0
    while i < n - 2 and v > ax[i + 1]:
        i += 1
    t = (v - ax[i]) / (ax[i + 1] - ax[i])
    return i, i + 1, min(max(t, 0.0), 1.0)


@njit(cache=True, error_model="numpy")
def _depth_decay(k, z, depth):
    """f(z) of a linear wave's potential: e^{kz}, or cosh(k(z + h))/cosh(kh) (as hydro.farfield.depth_factor)."""
    if math.isinf(depth) or k * depth > 20.0:
        return math.exp(k * z)
    return math.cosh(k * (z + depth)) / math.cosh(k * depth)


@njit(cache=True, error_model="numpy")
def _refresh(m, s, b, p, wc, wi):
    """Interpolate the table at position p into the per-simulation cache of simulation b.

    ``wc`` (2, nc) complex and ``wi`` (6, 12): work arrays (see :func:`work_arrays`).
    """
    tol = 1e-6  # an axis of one node holds its coefficients whatever the position along it
    if ((m.xs.shape[0] > 1 and (p[0] < m.xs[0] - tol or p[0] > m.xs[-1] + tol))
            or (m.ys.shape[0] > 1 and (p[1] < m.ys[0] - tol or p[1] > m.ys[-1] + tol))
            or (m.zs.shape[0] > 1 and (p[2] < m.zs[0] - tol or p[2] > max(m.zs[-1], m.z_hold) + tol))):
        return False
    i0, i1, tx = _bracket(m.xs, p[0])
    j0, j1, ty = _bracket(m.ys, p[1])
    k0, k1, tz = _bracket(m.zs, min(p[2], m.zs[-1]))
    nj = m.sigma.shape[0]
    xt, ut, ainf, cr = s.xt[b], s.ut[b], s.ainf[b], s.cr[b]
    xt[:, :] = 0.0
    ut[:, :] = 0.0
    ainf[:, :] = 0.0
    cr[:, :] = 0.0
    # phases of the scattered and the radiated waves relative to the incident one at p
    xh = min(max(p[0], -m.hull[0]), m.hull[0])
    yh = min(max(p[1], -m.hull[1]), m.hull[1])
    dist = math.hypot(p[0] - xh, p[1] - yh)
    c0, c1 = s.active[b, 0], s.active[b, 1]
    rs, ro = wc[0], wc[1]
    for c in range(c0, c1):
        kc = m.k[c]
        a_s = kc * ((p[0] - xh) * m.cos_b[c] + (p[1] - yh) * m.sin_b[c]) - kc * dist
        a_o = kc * (p[0] * m.cos_b[c] + p[1] * m.sin_b[c]) - kc * dist
        rs[c] = complex(math.cos(a_s), math.sin(a_s))
        ro[c] = complex(math.cos(a_o), math.sin(a_o))
    for ii, wx in ((i0, 1.0 - tx), (i1, tx)):
        if wx == 0.0:
            continue
        for jj, wy in ((j0, 1.0 - ty), (j1, ty)):
            if wy == 0.0:
                continue
            for kk, wz in ((k0, 1.0 - tz), (k1, tz)):
                if wz == 0.0:
                    continue
                w = wx * wy * wz
                es, eo = m.env_s[ii, jj, kk], m.env_o[ii, jj, kk]
                for c in range(c0, c1):
                    fs, fo = w * rs[c], w * ro[c]
                    for d in range(6):
                        xt[c, d] += fs * es[c, d] + fo * eo[c, d]
                ai, rc = m.a_inf[ii, jj, kk], m.rad[ii, jj, kk]
                for d in range(6):
                    for e in range(6):
                        ainf[d, e] += w * ai[d, e]
                for j in range(nj):
                    for d in range(6):
                        for e in range(6):
                            cr[d, 6 * j + e] += w * rc[j, d, e]
    for kk, wz in ((k0, 1.0 - tz), (k1, tz)):
        if wz == 0.0:
            continue
        for c in range(c0, c1):
            for d in range(6):
                xt[c, d] += wz * m.env_inc[kk, c, d]
            for d in range(3):
                ut[c, d] += wz * m.vel_inc[kk, c, d]
    for c in range(c0, c1):  # the wave's depth decay at p, divided out of the table
        f = _depth_decay(m.k[c], p[2], m.depth)
        for d in range(6):
            xt[c, d] *= f
        for d in range(3):
            ut[c, d] *= f
    mi = s.minv[b]
    for d in range(6):
        for e in range(6):
            wi[d, e] = s.mrb[b, d, e] + ainf[d, e]
    _inv6(wi, mi)
    for d in range(3):
        s.ref[b, d] = p[d]
    return True


@njit(cache=True, error_model="numpy")
def _inv6(w, out):
    """Invert the 6×6 matrix w[:, :6] into out (Gauss–Jordan, partial pivoting; w (6, 12) is overwritten).

    Written out rather than ``np.linalg.inv`` so the kernel has no raising path (a singular matrix gives
    non-finite values, which the kernel reports as a non-finite state).
    """
    for d in range(6):
        for e in range(6):
            w[d, 6 + e] = 1.0 if d == e else 0.0
    for col in range(6):
        piv, big = col, abs(w[col, col])
        for row in range(col + 1, 6):
            if abs(w[row, col]) > big:
                piv, big = row, abs(w[row, col])
        if piv != col:
            for e in range(12):
                w[col, e], w[piv, e] = w[piv, e], w[col, e]
        inv = 1.0 / w[col, col]
        for e in range(12):
            w[col, e] *= inv
        for row in range(6):
            if row != col:
                f = w[row, col]
                if f != 0.0:
                    for e in range(12):
                        w[row, e] -= f * w[col, e]
    for d in range(6):
        for e in range(6):
            out[d, e] = w[d, 6 + e]


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _rot_at(y, i, r):
    """Rotation matrix (body → ship axes) of the unit quaternion y[i:i+4] into r (3, 3), without a slice."""
    w, x, yy, z = y[i], y[i + 1], y[i + 2], y[i + 3]
    r[0, 0] = 1 - 2 * (yy * yy + z * z)
    r[0, 1] = 2 * (x * yy - w * z)
    r[0, 2] = 2 * (x * z + w * yy)
    r[1, 0] = 2 * (x * yy + w * z)
    r[1, 1] = 1 - 2 * (x * x + z * z)
    r[1, 2] = 2 * (yy * z - w * x)
    r[2, 0] = 2 * (x * z - w * yy)
    r[2, 1] = 2 * (yy * z + w * x)
    r[2, 2] = 1 - 2 * (x * x + yy * yy)


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, y, dy, r, work):
    """dy/dt with the wave load fw, orbital velocity uw (ship axes) and thruster wrench tau (body) held.

    Newton–Euler in ship axes (inertial): (M_RB,s + A∞) ν̇_s = F_s − ω_s × (I_s ω_s), ν_s = (v, ω) in ship
    axes. The database's coefficients are those of the upright AUH in ship axes (yaw does not matter for the
    axisymmetric hull), so added mass, radiation memory and wave loads are used there as they are, mutually
    consistent at any attitude (a neutrally buoyant AUH follows the water): the linear-seakeeping reading of
    the data. Body-frame loads (restoring, buoyancy engines, drag, damping, thrusters) are turned with R.
    (M_RB,s + A∞)⁻¹ uses the unrotated inertia (O(roll², pitch²) in the rotational inertia); the gyroscopic
    term uses the exact I_s = R I_b Rᵀ. The Munk moment −v̄_r × (A∞ v̄_r) of manoeuvring uses the slowly
    varying velocity relative to the current v̄_r (a state, low-passed with ``munk_filter_s``) so that
    wave-frequency motion does not feed it. Written with scalars because it runs four times per step.
    """
    _rot_at(y, 3, r)
    vh0, vh1, vh2 = y[7], y[8], y[9]
    wh0, wh1, wh2 = y[10], y[11], y[12]
    dy[0], dy[1], dy[2] = vh0, vh1, vh2
    # quaternion kinematics with the angular velocity in ship axes: q̇ = ½ (0, ω_s) ⊗ q
    qw, qx, qy, qz = y[3], y[4], y[5], y[6]
    dy[3] = -0.5 * (wh0 * qx + wh1 * qy + wh2 * qz)
    dy[4] = 0.5 * (qw * wh0 + wh1 * qz - wh2 * qy)
    dy[5] = 0.5 * (qw * wh1 + wh2 * qx - wh0 * qz)
    dy[6] = 0.5 * (qw * wh2 + wh0 * qy - wh1 * qx)
    # slowly varying velocity, for the manoeuvring (Munk) moment
    kf = m.munk_rate
    dy[13] = kf * (vh0 - y[13])
    dy[14] = kf * (vh1 - y[14])
    dy[15] = kf * (vh2 - y[15])
    g0, g1, g2, g3, g4, g5 = frad[0], frad[1], frad[2], frad[3], frad[4], frad[5]  # radiation memory
    # body-frame velocities and the velocity relative to the water (orbital + current) for the drag
    v0 = r[0, 0] * vh0 + r[1, 0] * vh1 + r[2, 0] * vh2
    v1 = r[0, 1] * vh0 + r[1, 1] * vh1 + r[2, 1] * vh2
    v2 = r[0, 2] * vh0 + r[1, 2] * vh1 + r[2, 2] * vh2
    w0 = r[0, 0] * wh0 + r[1, 0] * wh1 + r[2, 0] * wh2
    w1 = r[0, 1] * wh0 + r[1, 1] * wh1 + r[2, 1] * wh2
    w2 = r[0, 2] * wh0 + r[1, 2] * wh1 + r[2, 2] * wh2
    cur, mrb = s.cur[b], s.mrb[b]
    c0, c1, c2 = uw[0] + cur[0], uw[1] + cur[1], uw[2] + cur[2]
    u0 = v0 - (r[0, 0] * c0 + r[1, 0] * c1 + r[2, 0] * c2)
    u1 = v1 - (r[0, 1] * c0 + r[1, 1] * c1 + r[2, 1] * c2)
    u2 = v2 - (r[0, 2] * c0 + r[1, 2] * c1 + r[2, 2] * c2)
    # body-frame loads: restoring (weight at the CG, buoyancy BG above it), buoyancy engines, drag, damping
    ph = s.phys[b]
    rho_gv, weight, bg, rg = ph[0], ph[1], ph[2], ph[3]
    ez0, ez1, ez2 = r[2, 0], r[2, 1], r[2, 2]  # Rᵀ e_z
    net = rho_gv - weight
    f3 = -bg * rho_gv * ez1
    f4 = bg * rho_gv * ez0
    f5 = 0.0
    for i in range(m.eng_pos.shape[0]):
        fb = rg * vol[i]
        net += fb
        px, py, pz = m.eng_pos[i, 0], m.eng_pos[i, 1], m.eng_pos[i, 2]
        f3 += fb * (py * ez2 - pz * ez1)
        f4 += fb * (pz * ez0 - px * ez2)
        f5 += fb * (px * ez1 - py * ez0)
    q = s.quad[b]
    f0 = net * ez0 - q[0] * abs(u0) * u0
    f1 = net * ez1 - q[1] * abs(u1) * u1
    f2 = net * ez2 - q[2] * abs(u2) * u2
    f3 -= q[3] * abs(w0) * w0
    f4 -= q[4] * abs(w1) * w1
    f5 -= q[5] * abs(w2) * w2
    ld = s.lind[b]
    f0 += tau[0] - (ld[0, 0] * v0 + ld[0, 1] * v1 + ld[0, 2] * v2 + ld[0, 3] * w0 + ld[0, 4] * w1 + ld[0, 5] * w2)
    f1 += tau[1] - (ld[1, 0] * v0 + ld[1, 1] * v1 + ld[1, 2] * v2 + ld[1, 3] * w0 + ld[1, 4] * w1 + ld[1, 5] * w2)
    f2 += tau[2] - (ld[2, 0] * v0 + ld[2, 1] * v1 + ld[2, 2] * v2 + ld[2, 3] * w0 + ld[2, 4] * w1 + ld[2, 5] * w2)
    f3 += tau[3] - (ld[3, 0] * v0 + ld[3, 1] * v1 + ld[3, 2] * v2 + ld[3, 3] * w0 + ld[3, 4] * w1 + ld[3, 5] * w2)
    f4 += tau[4] - (ld[4, 0] * v0 + ld[4, 1] * v1 + ld[4, 2] * v2 + ld[4, 3] * w0 + ld[4, 4] * w1 + ld[4, 5] * w2)
    f5 += tau[5] - (ld[5, 0] * v0 + ld[5, 1] * v1 + ld[5, 2] * v2 + ld[5, 3] * w0 + ld[5, 4] * w1 + ld[5, 5] * w2)
    # total load in ship axes: R f_b + waves − radiation memory − gyroscopic − Munk
    i0, i1, i2 = mrb[3, 3] * w0, mrb[4, 4] * w1, mrb[5, 5] * w2  # I_b ω_b
    l0 = r[0, 0] * i0 + r[0, 1] * i1 + r[0, 2] * i2  # R I_b ω_b = I_s ω_s
    l1 = r[1, 0] * i0 + r[1, 1] * i1 + r[1, 2] * i2
    l2 = r[2, 0] * i0 + r[2, 1] * i1 + r[2, 2] * i2
    s0, s1, s2 = y[13] - cur[0], y[14] - cur[1], y[15] - cur[2]
    p0 = ainf[0, 0] * s0 + ainf[0, 1] * s1 + ainf[0, 2] * s2
    p1 = ainf[1, 0] * s0 + ainf[1, 1] * s1 + ainf[1, 2] * s2
    p2 = ainf[2, 0] * s0 + ainf[2, 1] * s1 + ainf[2, 2] * s2
    fs = work
    fs[0] = r[0, 0] * f0 + r[0, 1] * f1 + r[0, 2] * f2 + fw[0] - g0
    fs[1] = r[1, 0] * f0 + r[1, 1] * f1 + r[1, 2] * f2 + fw[1] - g1
    fs[2] = r[2, 0] * f0 + r[2, 1] * f1 + r[2, 2] * f2 + fw[2] - g2
    # potential-flow moment (waves − radiation memory − Munk): pressure acts normal to a hull of revolution,
    # so it has no moment about the hull's own axis n = R e_z; the upright-body data would give it one once
    # the AUH tilts (and spin it up), so that component is removed
    m0 = fw[3] - g3 - (s1 * p2 - s2 * p1)
    m1 = fw[4] - g4 - (s2 * p0 - s0 * p2)
    m2 = fw[5] - g5 - (s0 * p1 - s1 * p0)
    n0, n1, n2 = r[0, 2], r[1, 2], r[2, 2]
    mn = m0 * n0 + m1 * n1 + m2 * n2
    fs[3] = r[0, 0] * f3 + r[0, 1] * f4 + r[0, 2] * f5 + m0 - mn * n0 - (wh1 * l2 - wh2 * l1)
    fs[4] = r[1, 0] * f3 + r[1, 1] * f4 + r[1, 2] * f5 + m1 - mn * n1 - (wh2 * l0 - wh0 * l2)
    fs[5] = r[2, 0] * f3 + r[2, 1] * f4 + r[2, 2] * f5 + m2 - mn * n2 - (wh0 * l1 - wh1 * l0)
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += minv[d, e] * fs[e]
        dy[7 + d] = acc


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _actuate(m, act, cmd, dt, lag, trig, tau):
    """Advance the actuator states one step toward the commands and return their body-frame wrench in tau.

    ``lag`` (8,): the per-step first-order factors 1 − e^{−dt/τ}; ``trig`` (4, 3): the last vectoring angle
    with its cosine and sine (recomputed only when the angle moves).
    """
    for i in range(4):
        tmax, vmax = m.thr_lim[i, 0], m.thr_lim[i, 2]
        tc = min(max(cmd[i], -tmax), tmax)
        act[i] += lag[i] * (tc - act[i])
        ac = min(max(cmd[4 + i], -vmax), vmax)
        act[4 + i] += lag[4 + i] * (ac - act[4 + i])
        if abs(act[4 + i] - trig[i, 0]) > 1e-12:
            trig[i, 0], trig[i, 1], trig[i, 2] = act[4 + i], math.cos(act[4 + i]), math.sin(act[4 + i])
    for i in range(2):
        vmax, rmax = m.eng_lim[i, 0], m.eng_lim[i, 1]
        rate = min(max(cmd[8 + i], -rmax), rmax)
        act[8 + i] = min(max(act[8 + i] + rate * dt, -vmax), vmax)
    for d in range(6):
        tau[d] = 0.0
    for i in range(4):
        ca, sa = trig[i, 1], trig[i, 2]
        f0 = act[i] * ca * m.thr_dir[i, 0]
        f1 = act[i] * ca * m.thr_dir[i, 1]
        f2 = act[i] * sa
        px, py, pz = m.thr_pos[i, 0], m.thr_pos[i, 1], m.thr_pos[i, 2]
        tau[0] += f0
        tau[1] += f1
        tau[2] += f2
        tau[3] += py * f2 - pz * f1
        tau[4] += pz * f0 - px * f2
        tau[5] += px * f1 - py * f0


@njit(cache=True, error_model="numpy")
def _unpack(s, b, xr, xi, c0, nc):
    """Copy the refreshed complex tables of simulation b's nc active components c0… into real (9, ≥ nc) arrays."""
    for c in range(nc):
        for d in range(6):
            xr[d, c] = s.xt[b, c0 + c, d].real
            xi[d, c] = s.xt[b, c0 + c, d].imag
        for d in range(3):
            xr[6 + d, c] = s.ut[b, c0 + c, d].real
            xi[6 + d, c] = s.ut[b, c0 + c, d].imag


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _matvec6(a, x, out):
    """Out (6,) = a (6, n) @ x (n,), six contiguous dot products in one sweep."""
    g0 = g1 = g2 = g3 = g4 = g5 = 0.0
    for i in range(x.shape[0]):
        xi = x[i]
        g0 += a[0, i] * xi
        g1 += a[1, i] * xi
        g2 += a[2, i] * xi
        g3 += a[3, i] * xi
        g4 += a[4, i] * xi
        g5 += a[5, i] * xi
    out[0], out[1], out[2], out[3], out[4], out[5] = g0, g1, g2, g3, g4, g5


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _wave_pass(xr, xi, pr, pi, hr, hi, fr, fi, kx, ky, dx, dy, out):
    """One sweep over the components: mid-step load and orbital velocity (9,) into ``out``; phasors advanced.

    The phasors (pr + i pi) are advanced in place to the end of the step.

    The phasor of component c turns by e^{iω dt} in time and by e^{iδ}, δ = −k(cos β Δx + sin β Δy), along
    the filtered path; e^{iδ} is taken by its Taylor series (|δ| ≪ 1: 2nd order at mid-step, 3rd at the end).
    """
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = 0.0
    for c in range(pr.shape[0]):
        dl = -(kx[c] * dx + ky[c] * dy)
        h = 0.5 * dl
        er, ei = 1.0 - 0.5 * h * h, h
        br = hr[c] * er - hi[c] * ei
        bi = hr[c] * ei + hi[c] * er
        p_r, p_i = pr[c], pi[c]
        qr = p_r * br - p_i * bi
        qi = p_r * bi + p_i * br
        a0 += xr[0, c] * qr - xi[0, c] * qi
        a1 += xr[1, c] * qr - xi[1, c] * qi
        a2 += xr[2, c] * qr - xi[2, c] * qi
        a3 += xr[3, c] * qr - xi[3, c] * qi
        a4 += xr[4, c] * qr - xi[4, c] * qi
        a5 += xr[5, c] * qr - xi[5, c] * qi
        a6 += xr[6, c] * qr - xi[6, c] * qi
        a7 += xr[7, c] * qr - xi[7, c] * qi
        a8 += xr[8, c] * qr - xi[8, c] * qi
        er, ei = 1.0 - 0.5 * dl * dl, dl - dl * dl * dl / 6.0
        br = fr[c] * er - fi[c] * ei
        bi = fr[c] * ei + fi[c] * er
        pr[c] = p_r * br - p_i * bi
        pi[c] = p_r * bi + p_i * br
    out[0], out[1], out[2], out[3], out[4] = a0, a1, a2, a3, a4
    out[5], out[6], out[7], out[8] = a5, a6, a7, a8


N_CHUNKS = 64
"""A batch is stepped in at most this many chunks of simulations, each with its own work array."""


@njit(cache=True)
def work_arrays(m):
    """The work arrays of :func:`_advance_one`, one set per thread and reused for every simulation it steps.

    Made once per batch chunk: a per-call ``np.empty`` would cost an allocation, and a reshape or a raising
    operation in the kernel would stop numba pruning the reference counts of every array of ``m`` and ``s``
    at each call (atomic operations that two threads fight over).
    """
    nc = m.omega.shape[0]
    n6 = 6 * m.sigma.shape[0]
    ws = np.empty(4 * RAD0 + (RAD0 + 12 * m.sigma.shape[0]) + 33 + 15 + 3 * nc + 12 + n6 + 6 + 8 + 16)
    return ws, np.empty((7, 3)), np.empty((2, 9, nc)), np.empty((2, nc), dtype=np.complex128), np.empty((6, 12))


@njit(cache=True, error_model="numpy")
def _take(ws, at, n):
    """The view ws[at:at + n] and the next offset (the work array carved without allocating)."""
    return ws[at:at + n], at + n


@njit(cache=True, inline="always", fastmath=_FAST, error_model="numpy")
def _advance_one(m, s, b, cmd, n_steps, rec_every, rec, eta, rec_start, wk):
    """Advance simulation b ``n_steps`` steps; ``wk``: private work arrays from :func:`work_arrays`."""
    ws, wr, wx, wc, wi = wk
    dt = m.sim_dt
    c0 = s.active[b, 0]
    nc = s.active[b, 1] - c0  # the active components c0 … c0 + nc − 1 (local index c ↔ component c0 + c)
    ny = s.y.shape[1]
    y = s.y[b]
    k1, at = _take(ws, 0, RAD0)
    k2, at = _take(ws, at, RAD0)
    k3, at = _take(ws, at, RAD0)
    k4, at = _take(ws, at, RAD0)
    tmp, at = _take(ws, at, ny)
    r = wr[0:3]
    work, at = _take(ws, at, 33)
    fwu, at = _take(ws, at, 9)
    tau, at = _take(ws, at, 6)
    fw, uw = fwu[0:6], fwu[6:9]
    # per-simulation scalars and small rows live in the thread's work array (no false sharing between threads)
    act, at = _take(ws, at, 10)
    pbar, at = _take(ws, at, 6)
    for d in range(10):
        act[d] = s.act[b, d]
    for d in range(6):
        pbar[d] = s.pbar[b, d]
    t = s.t[b]
    nstep = s.steps[b]
    theta, at = _take(ws, at, nc)
    for c in range(nc):
        theta[c] = s.theta[b, c0 + c]
    omega, amp = m.omega[c0:c0 + nc], s.amp[b, c0:c0 + nc]
    pr, at = _take(ws, at, nc)
    pi, at = _take(ws, at, nc)
    for c in range(nc):
        pr[c], pi[c] = s.phasor[b, c0 + c].real, s.phasor[b, c0 + c].imag
    # per-step phasor turns and the exact propagators of the radiation states over dt/2 and dt
    sw = m.step_waves
    c1 = c0 + nc
    hr, hi, fr, fi = sw[0, c0:c1], sw[1, c0:c1], sw[2, c0:c1], sw[3, c0:c1]
    kx, ky = sw[4, c0:c1], sw[5, c0:c1]
    xr, xi = wx[0], wx[1]  # (9, ≥ nc)
    nj = m.sigma.shape[0]
    n6 = 6 * nj
    sq = m.step_poles
    eh_r, eh_i, gh_r, e_r, e_i, g_r, g_i, h_r, h_i = sq[0], sq[1], sq[2], sq[3], sq[4], sq[5], sq[6], sq[7], sq[8]
    nun, at = _take(ws, at, 6)
    frad, at = _take(ws, at, 6)
    xmid, at = _take(ws, at, n6)
    if not math.isnan(s.ref[b, 0]):
        _unpack(s, b, xr, xi, c0, nc)
    dpb, at = _take(ws, at, 3)
    prate, at = _take(ws, at, 3)
    wf = 1.0 / m.filter_s if m.filter_s > 0.0 else 0.0
    lag, at = _take(ws, at, 8)
    trig = wr[3:7]
    for i in range(4):
        lag[i] = 1.0 - math.exp(-dt / m.thr_lim[i, 1])
        lag[4 + i] = 1.0 - math.exp(-dt / m.thr_lim[i, 3])
        trig[i, 0], trig[i, 1], trig[i, 2] = act[4 + i], math.cos(act[4 + i]), math.sin(act[4 + i])
    status = s.status[b]
    # views made once, not per step (each view costs an atomic reference count)
    vol = act[8:10]
    minv, ainf, cr = s.minv[b], s.ainf[b], s.cr[b]
    for step in range(n_steps):
        if status != STATUS_OK:
            break
        moved = 0.0
        for d in range(3):
            moved += (pbar[d] - s.ref[b, d]) ** 2
        if not moved <= m.refresh_m ** 2:  # NaN ref: first step
            if not _refresh(m, s, b, pbar, wc, wi):
                status = STATUS_LEFT_TABLE
                break
            _unpack(s, b, xr, xi, c0, nc)
        _actuate(m, act, cmd, dt, lag, trig, tau)
        # the slowly varying position this step moves to (second-order low-pass of the CG position)
        for d in range(3):
            if wf > 0.0:  # critically damped 2nd-order filter: wave-frequency motion leaks ∝ 1/(ωτ)²
                prate[d] = pbar[3 + d] + dt * (wf * wf * (y[d] - pbar[d]) - 2.0 * wf * pbar[3 + d])
                dpb[d] = dt * prate[d]
            else:  # the instantaneous CG: p̄ goes to the predicted end-of-step position
                prate[d] = 0.0
                dpb[d] = y[d] + dt * y[7 + d] - pbar[d]
        # wave load at mid-step (the phasors advanced half a step in time and along the filtered path) and,
        # in the same pass, the phasors at the end of the step (one sweep over the components)
        resync = (nstep + 1) % RESYNC_STEPS == 0
        _wave_pass(xr, xi, pr, pi, hr, hi, fr, fi, kx, ky, dpb[0], dpb[1], fwu)
        tm = t + 0.5 * dt
        if tm < m.ramp_s:
            g = 0.5 * (1.0 - math.cos(math.pi * tm / m.ramp_s))
            for d in range(9):
                fwu[d] *= g
        # radiation memory at mid-step: the states propagated exactly over dt/2 with ν held
        for d in range(6):
            nun[d] = y[7 + d]
        for j in range(nj):
            for e in range(6):
                ic = RAD0 + 6 * j + e
                xmid[6 * j + e] = eh_r[j] * y[ic] - eh_i[j] * y[ic + n6] + gh_r[j] * nun[e]
        _matvec6(cr, xmid, frad)
        # RK4 of the rigid body (16 states) with the wave, radiation and actuator loads held
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, y, k1, r, work)
        for j in range(RAD0):
            tmp[j] = y[j] + 0.5 * dt * k1[j]
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, tmp, k2, r, work)
        for j in range(RAD0):
            tmp[j] = y[j] + 0.5 * dt * k2[j]
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, tmp, k3, r, work)
        for j in range(RAD0):
            tmp[j] = y[j] + dt * k3[j]
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, tmp, k4, r, work)
        ok = True
        for j in range(RAD0):
            y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            if not math.isfinite(y[j]):
                ok = False
        # radiation states over the step, exactly for ν linear between the step's ends:
        # z ← E z + G ν_n + H (ν_{n+1} − ν_n)/dt, z = x_c + i x_s, E = e^{λ dt}, λ = −σ + iω_c
        for j in range(nj):
            for e in range(6):
                ic = RAD0 + 6 * j + e
                zr, zi = y[ic], y[ic + n6]
                sl = (y[7 + e] - nun[e]) / dt
                y[ic] = e_r[j] * zr - e_i[j] * zi + g_r[j] * nun[e] + h_r[j] * sl
                y[ic + n6] = e_r[j] * zi + e_i[j] * zr + g_i[j] * nun[e] + h_i[j] * sl
        qn = math.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2 + y[6] ** 2)
        for d in range(3, 7):
            y[d] /= qn
        if not ok:
            status = STATUS_NONFINITE
            break
        nstep += 1
        t += dt
        for d in range(3):
            pbar[d] += dpb[d]
            pbar[3 + d] = prate[d]
        for c in range(nc):
            theta[c] += omega[c] * dt - (kx[c] * dpb[0] + ky[c] * dpb[1])
        if resync:  # exact phasors from the accumulated phases
            for c in range(nc):
                pr[c] = amp[c] * math.cos(theta[c])
                pi[c] = amp[c] * math.sin(theta[c])
        if rec_every > 0 and (step + 1) % rec_every == 0:
            i = rec_start + (step + 1) // rec_every
            for d in range(13):
                rec[b, i, d] = y[d]
            e = 0.0
            for c in range(nc):
                e += pr[c]
            eta[b, i] = e
    s.status[b] = status
    s.t[b] = t
    s.steps[b] = nstep
    for d in range(10):
        s.act[b, d] = act[d]
    for d in range(6):
        s.pbar[b, d] = pbar[d]
    for c in range(nc):
        s.theta[b, c0 + c] = theta[c]
        s.phasor[b, c0 + c] = complex(pr[c], pi[c])


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _advance_range(m, s, commands, n_steps, rec_every, rec, eta, rec_start, lo, hi):
    """Advance simulations lo … hi − 1 one after another with one set of work arrays.

    The per-simulation code is inlined, so the arrays of ``m`` and ``s`` are reference-counted once per call,
    not once per simulation.
    """
    wk = work_arrays(m)
    for b in range(lo, hi):
        _advance_one(m, s, b, commands[b], n_steps, rec_every, rec, eta, rec_start, wk)


@njit(cache=True, parallel=True, error_model="numpy")
def advance(m, s, commands, n_steps, rec_every, rec, eta, rec_start):
    """Advance every simulation of the batch ``n_steps`` physics steps with ``commands`` (nb, 10) held.

    Every ``rec_every`` steps (0: never) the position, quaternion and ν_s (13) go to ``rec[b, i]`` and the
    incident elevation at the AUH to ``eta[b, i]``, i counted from ``rec_start``.
    """
    nb = s.y.shape[0]
    nchunk = min(nb, N_CHUNKS)
    for ch in prange(nchunk):
        _advance_range(m, s, commands, n_steps, rec_every, rec, eta, rec_start, ch * nb // nchunk,
                       (ch + 1) * nb // nchunk)


# ----------------------------------------------------------------------------------------- numpy twin
def _rot_np(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _weights_np(ax: np.ndarray, v: float) -> np.ndarray:
    """Linear-interpolation weights of the nodes of ``ax`` at ``v``."""
    if len(ax) == 1:
        return np.ones(1)
    return np.array([np.interp(v, ax, row) for row in np.eye(len(ax))])


def depth_factor_vec(k: np.ndarray, z: float, depth: float) -> np.ndarray:
    """The wave's depth decay f(z) for wavenumbers ``k`` (the numpy form of the kernel's)."""
    return np.array([float(depth_factor(float(kk), z, depth)) for kk in k])


def _inside_np(m: VehicleModel, p: np.ndarray) -> bool:
    """Whether p lies in the table's box (an axis of one node is free), as the kernel's refresh decides."""
    tol = 1e-6
    tops = (m.xs[-1], m.ys[-1], max(m.zs[-1], m.z_hold))
    return all(len(ax) == 1 or ax[0] - tol <= v <= top + tol
               for ax, v, top in zip((m.xs, m.ys, m.zs), p, tops, strict=True))


def _interp_np(m: VehicleModel, p: np.ndarray, mass_rb: np.ndarray) -> tuple[np.ndarray, ...]:
    """Table at p by tensor-product linear weights (numpy twin of the kernel's refresh)."""
    wx, wy, wz = _weights_np(m.xs, p[0]), _weights_np(m.ys, p[1]), _weights_np(m.zs, p[2])
    w3 = np.einsum("i,j,k->ijk", wx, wy, wz)
    xh, yh = np.clip(p[0], -m.hull[0], m.hull[0]), np.clip(p[1], -m.hull[1], m.hull[1])
    dist = math.hypot(p[0] - xh, p[1] - yh)
    rs = np.exp(1j * (m.k * ((p[0] - xh) * m.cos_b + (p[1] - yh) * m.sin_b) - m.k * dist))
    ro = np.exp(1j * (m.k * (p[0] * m.cos_b + p[1] * m.sin_b) - m.k * dist))
    xt = (np.einsum("ijk,ijkcd->cd", w3, m.env_s) * rs[:, None] + np.einsum("ijk,ijkcd->cd", w3, m.env_o) * ro[:, None]
          + np.einsum("k,kcd->cd", wz, m.env_inc))
    ut = np.einsum("k,kcd->cd", wz, m.vel_inc)
    f = np.asarray(depth_factor_vec(m.k, float(p[2]), m.depth))
    xt, ut = xt * f[:, None], ut * f[:, None]
    ainf = np.einsum("ijk,ijkde->de", w3, m.a_inf)
    cr = np.einsum("ijk,ijkpde->pde", w3, m.rad)
    return xt, ut, np.linalg.inv(mass_rb + ainf), ainf, cr


def _rhs_np(m: VehicleModel, s: VehicleState, b: int, minv: np.ndarray, ainf: np.ndarray, frad: np.ndarray,
            fw: np.ndarray, uw: np.ndarray, tau: np.ndarray, vol: np.ndarray, y: np.ndarray) -> np.ndarray:
    rot = _rot_np(y[3:7])
    tr = np.kron(np.eye(2), rot)
    nu_s = y[7:13]
    nu_b = tr.T @ nu_s
    q = y[3:7]
    om_s = nu_s[3:]
    qdot = 0.5 * np.array([-om_s @ q[1:], *(q[0] * om_s + np.cross(om_s, q[1:]))])
    vbar = y[13:16]
    vbar_dot = m.munk_rate * (nu_s[:3] - vbar)
    v, om = nu_b[:3], nu_b[3:]
    vr = v - rot.T @ (uw + s.cur[b])
    rho_gv, weight, bg, rg = s.phys[b]
    ez = rot.T @ np.array([0.0, 0.0, 1.0])
    f_b = np.zeros(6)
    f_b[:3] += (rho_gv - weight) * ez
    f_b[3:] += np.cross([0.0, 0.0, bg], rho_gv * ez)
    for i in range(len(vol)):
        f_b[:3] += rg * vol[i] * ez
        f_b[3:] += np.cross(m.eng_pos[i], rg * vol[i] * ez)
    f_b[:3] -= s.quad[b, :3] * np.abs(vr) * vr
    f_b[3:] -= s.quad[b, 3:] * np.abs(om) * om
    f_b += tau - s.lind[b] @ nu_b
    inertia_s = rot @ np.diag(np.diag(s.mrb[b])[3:]) @ rot.T
    slow = vbar - s.cur[b]
    pot = fw - frad
    pot[3:] -= np.cross(slow, ainf[:3, :3] @ slow)
    axis = rot[:, 2]
    pot[3:] -= (pot[3:] @ axis) * axis  # no pressure moment about the axis of a hull of revolution
    f_s = tr @ f_b + pot
    f_s[3:] -= np.cross(om_s, inertia_s @ om_s)
    return np.concatenate([nu_s[:3], qdot, minv @ f_s, vbar_dot])


def _actuate_np(m: VehicleModel, act: np.ndarray, cmd: np.ndarray, dt: float) -> np.ndarray:
    lim = m.thr_lim
    act[:4] += (1 - np.exp(-dt / lim[:, 1])) * (np.clip(cmd[:4], -lim[:, 0], lim[:, 0]) - act[:4])
    act[4:8] += (1 - np.exp(-dt / lim[:, 3])) * (np.clip(cmd[4:8], -lim[:, 2], lim[:, 2]) - act[4:8])
    rate = np.clip(cmd[8:10], -m.eng_lim[:, 1], m.eng_lim[:, 1])
    act[8:10] = np.clip(act[8:10] + rate * dt, -m.eng_lim[:, 0], m.eng_lim[:, 0])
    f = act[:4, None] * (np.cos(act[4:8])[:, None] * m.thr_dir + np.sin(act[4:8])[:, None] * np.array([0, 0, 1.0]))
    return np.concatenate([f.sum(axis=0), np.cross(m.thr_pos, f).sum(axis=0)])


def advance_numpy(m: VehicleModel, s: VehicleState, commands: np.ndarray, n_steps: int) -> np.ndarray:
    """Plain-numpy twin of :func:`advance` (one simulation at a time, no recording); returns the states (nb, n, 13)."""
    dt = m.sim_dt
    nb = s.y.shape[0]
    wf = 1.0 / m.filter_s if m.filter_s > 0.0 else 0.0
    nj = len(m.sigma)
    out = np.zeros((nb, n_steps, 13))
    for b in range(nb):
        cache = _interp_np(m, s.ref[b], s.mrb[b]) if np.all(np.isfinite(s.ref[b])) else None
        for i in range(n_steps):
            if s.status[b] != STATUS_OK:
                out[b, i:] = np.nan
                break
            y = s.y[b]
            pbar = s.pbar[b, :3].copy()
            if cache is None or np.sum((pbar - s.ref[b]) ** 2) > m.refresh_m**2:
                if not _inside_np(m, pbar):
                    s.status[b] = STATUS_LEFT_TABLE
                    out[b, i:] = np.nan
                    break
                cache = _interp_np(m, pbar, s.mrb[b])
                s.ref[b] = pbar
            xt, ut, minv, ainf, cr = cache
            tau = _actuate_np(m, s.act[b], commands[b], dt)
            if wf > 0.0:
                prate = s.pbar[b, 3:] + dt * (wf * wf * (y[:3] - pbar) - 2.0 * wf * s.pbar[b, 3:])
                dpb = dt * prate
            else:
                prate, dpb = np.zeros(3), y[:3] + dt * y[7:10] - pbar
            dl = -0.5 * m.k * (m.cos_b * dpb[0] + m.sin_b * dpb[1])
            pm = s.phasor[b] * np.exp(0.5j * m.omega * dt) * (1 - 0.5 * dl**2 + 1j * dl)
            tm = s.t[b] + 0.5 * dt
            g = 0.5 * (1 - math.cos(math.pi * tm / m.ramp_s)) if tm < m.ramp_s else 1.0
            fw = g * np.real(pm @ xt)
            uw = g * np.real(pm @ ut)
            vol = s.act[b, 8:10]
            lam = -m.sigma + 1j * m.omc
            z = y[RAD0:RAD0 + 6 * nj].reshape(nj, 6) + 1j * y[RAD0 + 6 * nj:].reshape(nj, 6)
            nu_n = y[7:13].copy()
            eh = np.exp(lam * 0.5 * dt)[:, None]
            z_mid = eh * z + ((eh - 1) / lam[:, None]) * nu_n[None, :]
            frad = np.einsum("pde,pe->d", cr, z_mid.real)
            rb = y[:RAD0]
            k1 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb)
            k2 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb + 0.5 * dt * k1)
            k3 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb + 0.5 * dt * k2)
            k4 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb + dt * k3)
            y[:RAD0] += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            ef = np.exp(lam * dt)[:, None]
            lam2 = lam[:, None]
            slope = ((y[7:13] - nu_n) / dt)[None, :]
            z = ef * z + (ef - 1) / lam2 * nu_n[None, :] + (ef - 1 - lam2 * dt) / lam2**2 * slope
            y[RAD0:RAD0 + 6 * nj] = z.real.ravel()
            y[RAD0 + 6 * nj:] = z.imag.ravel()
            y[3:7] /= np.linalg.norm(y[3:7])
            s.steps[b] += 1
            s.t[b] += dt
            s.pbar[b] = np.concatenate([pbar + dpb, prate])
            dl = -m.k * (m.cos_b * dpb[0] + m.sin_b * dpb[1])
            s.theta[b] += m.omega * dt + dl
            if s.steps[b] % RESYNC_STEPS == 0:
                s.phasor[b] = s.amp[b] * np.exp(1j * s.theta[b])
            else:
                s.phasor[b] = s.phasor[b] * np.exp(1j * m.omega * dt) * (1 - 0.5 * dl**2 + 1j * (dl - dl**3 / 6))
            out[b, i] = y[:13]
    return out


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
