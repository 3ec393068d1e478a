"""Motion RAOs of the AUH (alone or beside the ship) and of the ship; ranking of recovery stations.

Equation of motion of the AUH at one frequency (our e^{+iωt} convention, about its CG):

    [−ω²(M + A) + iω(B + B_lin + B_eq) + K] ξ = X + F_c ξ_ship,

with F_c the force per unit ship motion (one-way coupling: the 70 t ship is not disturbed by the
0.12 t AUH) and B_eq the equivalent linearisation of quadratic damping B_q|ẋ|ẋ at the motion amplitude,
B_eq = (8/3π) B_q a |u − iωξ| on the velocity relative to the water (Lloyd's energy equivalence), iterated
to a fixed point. The water's velocity u is the incident wave's orbital velocity at the AUH (the ship's
scattered flow is left out of the drag).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from hydro.bem.coefficients import AUHCoefficients
from hydro.bem.database import HydroDatabase
from hydro.bem.farfield import plane_wave_kinematics
from hydro.bem.motion import solve_motion, viscous_damping
from hydro.constants import DOF_NAMES, wavenumber
from hydro.conventions import incident_phase
from hydro.validation import check_range

ROTATIONS = (3, 4, 5)


@dataclass(frozen=True)
class ExtraDamping:
    """Damping Capytaine cannot give (viscous), per DOF of the AUH."""

    linear: tuple[float, ...] = (0.0,) * 6
    """Linear damping per DOF, N·s/m or N·m·s/rad."""
    quadratic: tuple[float, ...] = (0.0,) * 6
    """Quadratic damping per DOF, N·s²/m² or N·m·s²/rad²."""
    wave_amplitude_m: float = 1.0
    """Wave amplitude in m at which quadratic damping is linearised."""
    roll_pitch_damping_ratio: float = 0.0
    """Linear roll and pitch damping as a fraction of critical, D = 2ζ√((I + ΔI) K) (the reference study's
    eq. 16 correction), ΔI the AUH-alone added inertia at the natural frequency."""

    def __post_init__(self) -> None:
        check_range("roll_pitch_damping_ratio", self.roll_pitch_damping_ratio, 0.0, 2.0)
        for name in ("linear", "quadratic"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != 6 or any(x < 0 for x in v):
                raise ValueError(f"{name} damping must be 6 non-negative values, got {v}")
            object.__setattr__(self, name, v)
        if not self.wave_amplitude_m > 0:
            raise ValueError(f"wave_amplitude_m = {self.wave_amplitude_m}; allowed: > 0")


@lru_cache(maxsize=256)
def auh_roll_pitch_damping(db: HydroDatabase, z: float, ratio: float) -> np.ndarray:
    """AUH roll and pitch damping (6 × 6) at a fraction ``ratio`` of critical, at CG depth z (m).

    Cached per database, depth and ratio: RAO sweeps and station maps ask for it at every frequency.
    The returned array is shared; do not modify it.
    """
    if ratio == 0.0:
        zero = np.zeros((6, 6))
        zero.flags.writeable = False
        return zero
    added = np.stack([db.alone_coefficients(iw, z)[0] for iw in range(len(db.omegas))])
    out = viscous_damping(db.ds["auh_mass_matrix"].values, db.ds["auh_hydrostatic_stiffness"].values, db.omegas,
                          added, {3: ratio, 4: ratio})
    out.flags.writeable = False
    return out


@lru_cache(maxsize=16)
def ship_viscous_damping(db: HydroDatabase) -> np.ndarray:
    """Ship roll and pitch viscous damping (6 × 6) from the database's configured ratios (cached, shared)."""
    out = viscous_damping(db.ds["ship_mass_matrix"].values, db.ds["ship_hydrostatic_stiffness"].values,
                          db.omegas, db.ds["ship_added_mass"].values,
                          {3: db.cfg.ship.roll_damping_ratio, 4: db.cfg.ship.pitch_damping_ratio})
    out.flags.writeable = False
    return out


def ship_rao(db: HydroDatabase, omega: float, heading: float) -> np.ndarray:
    """Ship motion per m of wave amplitude (complex, phase at the ship frame origin), shape (6,)."""
    return _ship_rao(db, float(omega), float(heading)).copy()


@lru_cache(maxsize=4096)
def _ship_rao(db: HydroDatabase, omega: float, heading: float) -> np.ndarray:
    """:func:`ship_rao`, kept per database, frequency and heading (a table asks for each at every node)."""
    a, b, x = db.ship_coefficients(omega, heading)
    return solve_motion(omega, db.ds["ship_mass_matrix"].values, db.ds["ship_hydrostatic_stiffness"].values,
                        a, b + ship_viscous_damping(db), x)


@lru_cache(maxsize=16)
def _auh_matrices(db: HydroDatabase) -> tuple[np.ndarray, np.ndarray]:
    """The AUH's mass matrix and hydrostatic stiffness (6, 6), read once per database."""
    return db.ds["auh_mass_matrix"].values, db.ds["auh_hydrostatic_stiffness"].values


def auh_rao(db: HydroDatabase, pos_s: Sequence[float], omega: float, heading: float, *, alone: bool = False,
            damping: ExtraDamping | None = None, model: str = "blend", ship_xi: np.ndarray | None = None,
            coefficients: AUHCoefficients | None = None) -> np.ndarray:
    """AUH motion per m of wave amplitude (complex, phase relative to the incident wave at the AUH's CG).

    Parameters
    ----------
    db : HydroDatabase
        The loaded database.
    pos_s : sequence of float, shape (3,)
        AUH CG in the ship frame, m.
    omega : float
        Wave angular frequency, rad/s.
    heading : float
        Wave heading, rad (direction the waves travel toward).
    alone : bool
        Ignore the ship (its scattered and radiated waves and its motion).
    damping : ExtraDamping, optional
        Extra linear / quadratic damping.
    model : str
        Interpolation model of :meth:`HydroDatabase.coefficients` when not ``alone``.
    ship_xi : ndarray of complex, shape (6,), optional
        Ship RAO at (omega, heading) if already computed (see :func:`ship_rao`).
    coefficients : AUHCoefficients, optional
        :meth:`HydroDatabase.coefficients` at this point, frequency, heading and model, if already computed.

    Returns
    -------
    ndarray of complex, shape (6,): m/m for translations, rad/m for rotations.
    """
    damping = damping or ExtraDamping()
    c = coefficients or db.coefficients(pos_s, omega, heading, model="alone" if alone else model)
    rhs = c.excitation
    if not alone:
        rhs = rhs + c.coupling @ (ship_rao(db, omega, heading) if ship_xi is None else ship_xi)
    kk = wavenumber(omega, db.cfg.water.depth_m, db.cfg.water.g_m_s2)
    phase = complex(incident_phase(kk, float(np.mod(heading, 2 * np.pi)), pos_s[0], pos_s[1]))
    b_extra = np.diag(damping.linear) + auh_roll_pitch_damping(db, float(pos_s[2]), damping.roll_pitch_damping_ratio)
    u = np.zeros(6, dtype=complex)
    if any(damping.quadratic):  # drag on the velocity relative to the incident wave's orbital flow
        u[:3] = plane_wave_kinematics(omega, kk, float(pos_s[2]), db.cfg.water.g_m_s2, heading,
                                      db.cfg.water.depth_m)[0] * phase
    mass, stiffness = _auh_matrices(db)
    xi = solve_motion(omega, mass, stiffness, c.added_mass, c.damping + b_extra, rhs,
                      np.asarray(damping.quadratic), damping.wave_amplitude_m, u)
    return xi / phase


def inflow_raos(db: HydroDatabase, point: int = 0, heading_index: int = 0, roll_pitch_damping_ratio: float = 0.0
                ) -> dict[float, np.ndarray]:
    """AUH RAOs (n_omega, 6) in a current, per inflow speed (m/s), from the coupled 12-DOF AUH + ship solve.

    Frequencies are the database's ``inflow_omega`` (absolute wave frequencies); the coefficients are at the
    encounter frequency ω_e = ω − kU cos β, at which the bodies respond.
    """
    ds = db.ds
    if "inflow_added_mass" not in ds:
        raise ValueError(f"{db.path} holds no inflow solves; set inflow_speeds_kn in its config and rebuild")
    m = np.zeros((12, 12))
    k = np.zeros((12, 12))
    m[:6, :6], m[6:, 6:] = ds["auh_mass_matrix"].values, ds["ship_mass_matrix"].values
    k[:6, :6], k[6:, 6:] = ds["auh_hydrostatic_stiffness"].values, ds["ship_hydrostatic_stiffness"].values
    bv = np.zeros((12, 12))
    bv[6:, 6:] = ship_viscous_damping(db)
    bv[:6, :6] = auh_roll_pitch_damping(db, float(ds["inflow_z"].values[point]), roll_pitch_damping_ratio)
    out = {}
    for i, u in enumerate(ds["inflow_speed"].values):
        sel = ds.isel(inflow_speed=i, inflow_point=point, inflow_heading=heading_index)
        a, b = sel["inflow_added_mass"].values, sel["inflow_radiation_damping"].values
        x = (sel["inflow_froude_krylov_re"] + sel["inflow_diffraction_re"]).values + 1j * (
            sel["inflow_froude_krylov_im"] + sel["inflow_diffraction_im"]).values
        we = sel["inflow_encounter_omega"].values
        out[float(u)] = np.array([solve_motion12(float(we[n]), m, k, a[n], b[n] + bv, x[n])[:6]
                                  for n in range(len(we))])
    return out


def solve_motion12(omega_e: float, mass: np.ndarray, stiffness: np.ndarray, added_mass: np.ndarray,
                   damping: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Solve the coupled [−ωe²(M + A) + iωe B + K] ξ = F of any size (here AUH + ship, 12 DOFs)."""
    z = -omega_e**2 * (mass + added_mass) + 1j * omega_e * damping + stiffness
    return np.linalg.solve(z, force)


def rao_rows(omegas: np.ndarray, raos: np.ndarray) -> list[tuple[float, str, float, str, float]]:
    """Long-format rows (omega_rad_s, dof, amplitude, unit, phase_deg) of RAOs shaped (n_omega, 6)."""
    rows = []
    for w, r in zip(omegas, raos, strict=True):
        for i, dof in enumerate(DOF_NAMES):
            rot = i in ROTATIONS
            amp = abs(r[i]) * (180.0 / math.pi if rot else 1.0)
            rows.append((float(w), dof, float(amp), "deg/m" if rot else "m/m", float(np.degrees(np.angle(r[i])))))
    return rows


def significant_response(omegas: np.ndarray, raos: np.ndarray, s_wave: np.ndarray) -> np.ndarray:
    """Significant double amplitude 4√m0 of each DOF's response spectrum |RAO|²·S, shape (6,)."""
    sr = np.abs(raos) ** 2 * s_wave[:, None]
    return 4.0 * np.sqrt(np.trapezoid(sr, omegas, axis=0))
