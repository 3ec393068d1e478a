"""One uncontrolled (or fixed-command) AUH run beside the ship: the engine behind ``auh simulate``.

The AUH runs on the two-layer model of :mod:`hydro.sim.model` from the steady state of its start (no ramp, no
start-up transient); the ship's six motions come from its RAOs in the same sea (one-way
coupling: the 70 t ship is not disturbed by the 0.12 t AUH). The CSV contract:
``t_s, eta_m, surge_m, sway_m, heave_m, roll_deg, pitch_deg, yaw_deg, ship_surge_m, ship_sway_m,
ship_heave_m, ship_roll_deg, ship_pitch_deg, ship_yaw_deg`` — η the incident elevation at the AUH (its slow
horizontal position), the AUH's total motion (slow ⊕ wave-frequency) about its start pose in the ship frame, the
ship's about its mean pose.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from hydro.atomic import atomic_path
from hydro.bem.database import HydroDatabase
from hydro.constants import DOF_NAMES, wavenumber
from hydro.conventions import incident_phase
from hydro.freq.rao import ExtraDamping
from hydro.freq.response import ship_motion_record
from hydro.sea.spectra import check_sea
from hydro.sea.synthesis import SeaState, synthesise
from hydro.sim import kernel as K
from hydro.sim import model as SM
from hydro.sim.config import SimConfig
from hydro.validation import check_range

CSV_COLUMNS = ("t_s", "eta_m", "surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg",
               "ship_surge_m", "ship_sway_m", "ship_heave_m", "ship_roll_deg", "ship_pitch_deg", "ship_yaw_deg")


class SimulationRecord(NamedTuple):
    """What one run produced (times of the control/output step)."""

    t_s: np.ndarray
    eta_m: np.ndarray
    auh: np.ndarray
    """AUH motion about its start pose (n, 6): m, rad (yaw unwrapped)."""
    ship: np.ndarray
    """Ship motion about its mean pose (n, 6): m, rad."""
    status: int
    """:data:`hydro.sim.kernel.STATUS_OK`, or why the run stopped early (:data:`STATUS_TEXT`; rows after are NaN)."""


def regular_sea(db: HydroDatabase, omega_rad_s: float, amplitude_m: float, heading: float) -> SeaState:
    """A regular wave (phase 0 at the origin), checked against the database's band."""
    omega = db.check_omega(omega_rad_s)
    check_range("amplitude_m", amplitude_m, 0.0, 20.0)
    k = wavenumber(omega, db.cfg.water.depth_m, db.cfg.water.g_m_s2)
    return SeaState(omega=np.array([omega]), k=np.array([k]), amplitude=np.array([float(amplitude_m)]),
                    phase=np.zeros(1), heading=np.array([float(heading)]))


def irregular_sea(db: HydroDatabase, spectrum: str, hs_m: float, tp_s: float, heading: float, seed: int,
                  n_components: int = 200, gamma: float | None = None, random_amplitudes: bool = False
                  ) -> SeaState:
    """A seeded sea whose components lie within the database (0.5 ωp … 4 ωp, clipped to the stored band)."""
    check_sea(hs_m, tp_s)
    wp = 2.0 * math.pi / tp_s
    lo, hi = max(0.5 * wp, float(db.omegas[0])), min(4.0 * wp, float(db.omegas[-1]))
    if lo >= hi:
        raise ValueError(f"tp_s = {tp_s:g} s puts the spectrum (0.5–4 ωp = {0.5 * wp:.2f}–{4 * wp:.2f} rad/s) "
                         f"outside the database's {db.omegas[0]:g}–{db.omegas[-1]:g} rad/s")
    return synthesise(spectrum, hs_m, tp_s, seed=seed, n_components=n_components, omega_min_rad_s=lo,
                      omega_max_rad_s=hi, heading=heading, depth_m=db.cfg.water.depth_m, gamma=gamma,
                      random_amplitudes=random_amplitudes, g=db.cfg.water.g_m_s2)


def commands_from(thrust_n: Sequence[float] | None = None, vector_deg: Sequence[float] | None = None
                  ) -> np.ndarray:
    """A fixed command vector: thrust per thruster (N) and vectoring angles (deg); buoyancy engines held."""
    cmd = np.zeros(K.N_COMMANDS)
    for name, vals, sl, scale in (("thrust_n", thrust_n, slice(0, 4), 1.0),
                                  ("vector_deg", vector_deg, slice(4, 8), math.pi / 180)):
        if vals is None:
            continue
        v = np.asarray(vals, dtype=float)
        if v.shape != (4,):
            raise ValueError(f"{name} must have 4 values (one per thruster), got {list(vals)}")
        cmd[sl] = v * scale
    return SM.check_commands(cmd, 1)[0]


def simulate(db: HydroDatabase, cfg: SimConfig, sea: SeaState, start_s: Sequence[float], duration_s: float, *,
             commands: np.ndarray | None = None, buoyancy_ml: Sequence[float] | None = None, alone: bool = False,
             progress: bool = False) -> SimulationRecord:
    """Run the AUH from ``start_s`` (m, ship frame) for ``duration_s`` with fixed ``commands``.

    Its slow state starts at rest and its wave-frequency motion on the steady state of the sea there.
    """
    check_range("duration_s", duration_s, 0.0, 1e6, lo_open=True)
    start = db.check_position(start_s)
    model = SM.build_model(db, cfg, sea, start, alone=alone, progress=progress)
    vol = None
    if buoyancy_ml is not None:
        vol = np.asarray(buoyancy_ml, dtype=float) * 1e-6
        lim = np.array([e.max_volume_ml for e in cfg.buoyancy_engines]) * 1e-6
        if vol.shape != (2,) or np.any(np.abs(vol) > lim) or not np.all(np.isfinite(vol)):
            raise ValueError(f"buoyancy_ml = {list(buoyancy_ml)}; allowed: 2 finite values within "
                             f"±{lim * 1e6} ml")
    state = SM.initial_state(model, sea.amplitude[None], sea.phase[None], start[None], volume0_m3=vol)
    cmd = np.zeros(K.N_COMMANDS) if commands is None else commands
    res = SM.run(model, state, cmd, duration_s, cfg.ctrl_dt_s)[0]
    status = res.status
    hit = _first_contact(db, res.pose[:, :3])
    if hit is not None:  # the record ends where the AUH touches the hull or breaks the surface
        i, status = hit
        res.pose[i + 1:] = np.nan
        res.eta_m[i + 1:] = np.nan
    auh = res.pose - np.concatenate([start, [0.0, 0.0, 0.0]])
    ok = np.isfinite(auh[:, 0])
    auh[ok, 5] = np.unwrap(auh[ok, 5])
    ship = np.full_like(auh, np.nan) if alone else ship_motion_record(db, sea, res.t_s)
    return SimulationRecord(res.t_s, res.eta_m, auh, ship, status)


STATUS_HULL, STATUS_SURFACE = 3, 4
"""Why a run stopped beyond :data:`hydro.sim.kernel.STATUS_TEXT`: the AUH touched the hull, or broke the surface."""
STATUS_TEXT = {**K.STATUS_TEXT, STATUS_HULL: "touched the ship's hull", STATUS_SURFACE: "broke the surface"}


def _first_contact(db: HydroDatabase, pos_s: np.ndarray) -> tuple[int, int] | None:
    """First record (index, status) at which the AUH breaks the surface or overlaps the ship's hull.

    The test is :meth:`hydro.bem.bodies.AUH.contact`, the one behind the database's position check.
    """
    surface, hull = db.auh.contact(pos_s, db.ship)
    bad = np.nonzero(surface | hull)[0]
    if not len(bad):
        return None
    i = int(bad[0])
    return i, (STATUS_SURFACE if surface[i] else STATUS_HULL)


def write_simulation_csv(path: Path, rec: SimulationRecord) -> Path:
    """Write the CSV contract (:data:`CSV_COLUMNS`) atomically; rows after an early stop are left out."""
    ok = np.isfinite(rec.auh[:, 0])
    deg = np.array([1.0, 1.0, 1.0, 180 / math.pi, 180 / math.pi, 180 / math.pi])
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for i in np.nonzero(ok)[0]:
            w.writerow([f"{rec.t_s[i]:.4f}", f"{rec.eta_m[i]:.6f}", *(f"{v:.6g}" for v in rec.auh[i] * deg),
                        *(f"{v:.6g}" for v in rec.ship[i] * deg)])
    return path


def rao_damping(cfg: SimConfig) -> ExtraDamping:
    """The frequency-domain equivalent of the time-domain damping of ``cfg`` (quadratic drag linearised)."""
    d = cfg.damping
    return ExtraDamping(linear=d.linear, quadratic=d.quadratic, wave_amplitude_m=d.wave_amplitude_m,
                        roll_pitch_damping_ratio=d.roll_pitch_damping_ratio)


def significant(rec: np.ndarray) -> np.ndarray:
    """4σ per DOF of a motion record (n, 6), the start transient (first quarter of what ran) left out."""
    x = rec[np.all(np.isfinite(rec), axis=1)]
    x = x[len(x) // 4:]
    return 4.0 * x.std(axis=0) if len(x) > 1 else np.full(6, np.nan)


def describe(sig: np.ndarray) -> str:
    """'surge 0.12 m, …, yaw 1.3 deg' of a 4σ vector."""
    return ", ".join(f"{d} {sig[i] * (180 / math.pi if i > 2 else 1):.3f} {'deg' if i > 2 else 'm'}"
                     for i, d in enumerate(DOF_NAMES))


def wave_frequency(rec: np.ndarray, dt_s: float, window_s: float = 30.0) -> np.ndarray:
    """The record minus its moving mean over ``window_s`` (the slow drift removed), same shape; NaN rows kept."""
    n = max(1, int(round(window_s / dt_s)))
    out = np.full_like(rec, np.nan)
    ok = np.isfinite(rec[:, 0])
    x = rec[ok]
    if len(x) <= n:
        return out
    kernel = np.ones(n) / n
    mean = np.stack([np.convolve(x[:, i], kernel, mode="same") for i in range(x.shape[1])], axis=1)
    half = n // 2
    resid = x - mean
    resid[:half] = np.nan  # the edges of the moving mean are biased
    resid[len(x) - half:] = np.nan
    out[np.nonzero(ok)[0]] = resid
    return out


def steady_amplitude(t: np.ndarray, x: np.ndarray, omega: float, t_from: float) -> np.ndarray:
    """Complex amplitude X (…) of x ≈ Re(X e^{iωt}) + trend over t ≥ t_from (s), by least squares; x (n, …)."""
    sel = t >= t_from
    tt = t[sel]
    basis = np.stack([np.cos(omega * tt), -np.sin(omega * tt), np.ones_like(tt), tt], axis=1)
    coef, *_ = np.linalg.lstsq(basis, x[sel], rcond=None)
    return coef[0] + 1j * coef[1]


def origin_phase_rao(db: HydroDatabase, rao: np.ndarray, pos_s: Sequence[float], omega: float, heading: float
                     ) -> np.ndarray:
    """An :func:`~hydro.freq.rao.auh_rao` result (phase at the AUH) with its phase referred to the ship origin."""
    k = wavenumber(omega, db.cfg.water.depth_m, db.cfg.water.g_m_s2)
    return rao * complex(incident_phase(k, heading, pos_s[0], pos_s[1]))
