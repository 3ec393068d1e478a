"""The frequency-domain model of a calibration case, with the library's effects switched in.

At each tested (ω, wave height), in our e^{+iωt} convention and SI units, about the AUH's CG:

    [−ω²(M + A(ω) + ΔM) + iω(B(ω) + B_lin + B_eq) + K + ΔK] ξ = g_F(ω) X(ω),

B_eq the equivalent linearisation of quadratic damping at the true wave amplitude (:func:`hydro.bem.motion.
solve_motion_batch`), A, B, X the case's own BEM solve (the AUH alone in the case's water). What the
instruments report is then ξ_meas = g_out(ω) (ξ + contamination) per m of *stated* wave amplitude. The
effects (:mod:`hydro.calibration.effects`) only fill in the :class:`Terms`; this module owns the equations.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from hydro.bem.bodies import AUH
from hydro.bem.dbfile import write_database
from hydro.bem.farfield import plane_wave_kinematics
from hydro.bem.motion import solve_motion_batch, viscous_damping
from hydro.calibration.case import CaseConfig, resolve_path, wave_number
from hydro.sim.table import default_cache_dir

LOG = logging.getLogger(__name__)
COEFFICIENT_SCHEMA = 1
"""Version of the case-coefficient file layout."""


@dataclass
class Terms:
    """What the switched-on effects add to the equations at n conditions (filled in by the effects)."""

    n: int
    d_mass: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """Added to the diagonal of M + A (kg, kg·m²)."""
    d_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """Added to the diagonal of K (N/m, N·m/rad)."""
    b_linear: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """Linear damping per DOF (N·s/m, N·m·s/rad)."""
    b_quadratic: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """Quadratic damping per DOF (N·s²/m², N·m·s²/rad²)."""
    amplitude_factor: float = 1.0
    """True wave amplitude over the stated one (a wave gauge that reads high: < 1)."""
    force_gain: np.ndarray | None = None
    """Complex factor on the wave excitation per condition, shape (n,) (the flume's cross mode)."""
    out_gain: np.ndarray | None = None
    """Complex factor on what the instruments report per condition and DOF, shape (n, 6) (sensor lag, bias)."""
    accel_gain: float = 0.0
    """Fraction of horizontal acceleration / g the attitude sensor reads as tilt (roll ← sway, pitch ← surge)."""
    sensor_height: float = 0.0
    """Height of the attitude sensor above the CG in m (its acceleration includes the rotation's lever arm)."""
    cg_dz: float = 0.0
    """Move of the CG relative to the hull along z in m (ballast moved): the coefficients, taken about the CG, are
    transferred to the new point (:func:`transfer_z`) and the water's velocity is taken there."""

    def gain_force(self, g: np.ndarray) -> None:
        """Multiply the excitation by ``g`` (n,)."""
        self.force_gain = g if self.force_gain is None else self.force_gain * g

    def gain_out(self, g: np.ndarray) -> None:
        """Multiply the reported motion by ``g`` (n, 6)."""
        self.out_gain = g if self.out_gain is None else self.out_gain * g


def coefficients_path(case: CaseConfig) -> Path:
    """Where the case's coefficients live: its ``bem.coefficients`` file, else the user cache by hash."""
    if case.bem.coefficients:
        return resolve_path(case.bem.coefficients)
    root = default_cache_dir().parent / "calibration"  # beside the environments' node tables
    return root / f"{case.name}-{case.bem_sha256()[:16]}.nc"


def load_coefficients(case: CaseConfig, progress: bool = True, rebuild: bool = False) -> xr.Dataset:
    """The case's BEM coefficients: read from file if it matches the case, else solved and written atomically."""
    path = coefficients_path(case)
    if path.is_file() and not rebuild:
        ds = xr.load_dataset(path, engine="h5netcdf")
        if ds.attrs.get("bem_sha256") == case.bem_sha256() and int(ds.attrs.get("schema", -1)) == COEFFICIENT_SCHEMA:
            return ds
        LOG.warning("%s was solved for another case set-up; solving again", path)
    from hydro.bem import flume as bem_flume  # Capytaine lives under hydro.bem.solve only

    omegas = case.bem_omegas()
    heading = np.array([case.heading])
    d = bem_flume.solve_auh_alone(_bem_auh(case), case.water, case.z_cg, omegas, heading, n_threads=2,
                                  progress=progress)
    fl = case.flume
    if fl is not None and fl.walls_in_bem:  # the walls' increment, between like (source-formulation) solves
        walled, open_water = (bem_flume.solve_auh_in_channel(_bem_auh(case), case.water, case.z_cg, omegas, heading,
                                                             width, fl.images_exact, fl.images_point, n_threads=2,
                                                             progress=progress) for width in (fl.width_m, None))
        d = {k: v + (walled[k] - open_water[k]) for k, v in d.items()}
    ds = coefficient_dataset(case, omegas, d)
    write_database(ds, path)
    return ds


def coefficient_dataset(case: CaseConfig, omegas: np.ndarray, d: dict[str, np.ndarray]) -> xr.Dataset:
    """The case's coefficient file's contents from a solve's arrays (:func:`hydro.bem.flume.solve_auh_alone`'s)."""
    from hydro.bem import solve as bem  # Capytaine lives there only

    fl = case.flume
    exc = d["froude_krylov"][:, 0] + d["diffraction"][:, 0]
    ds = xr.Dataset(
        {"added_mass": (("omega", "dof_i", "dof_j"), d["added_mass"], {"units": "kg, kg m, kg m2"}),
         "radiation_damping": (("omega", "dof_i", "dof_j"), d["damping"], {"units": "kg/s, kg m/s, kg m2/s"}),
         "excitation_re": (("omega", "dof_i"), exc.real, {"units": "N/m, N m/m", "long_name": "FK + diffraction"}),
         "excitation_im": (("omega", "dof_i"), exc.imag, {"units": "N/m, N m/m"})},
        coords={"omega": ("omega", omegas, {"units": "rad/s"})},
        attrs={"schema": COEFFICIENT_SCHEMA, "bem_sha256": case.bem_sha256(), "case": case.name,
               "capytaine_version": bem.capytaine_version(), "created": datetime.now(UTC).isoformat(),
               "convention": "e^{+i omega t}, z up, about the AUH's CG, phase at the CG",
               "z_cg_m": case.z_cg, "heading_rad": case.heading, "water_depth_m": str(case.water.depth_m),
               "flume_walls": (f"images, width {fl.width_m} m, {fl.images_exact} exact and {fl.images_point} point "
                               "images per side" if fl is not None and fl.walls_in_bem else "none")})
    return ds


def _bem_auh(case: CaseConfig) -> Any:
    """The case's AUH with its BEM mesh resolution."""
    return dataclasses.replace(case.auh, n_profile=case.bem.n_profile, n_theta=case.bem.n_theta)


class CaseModel:
    """The case's model: coefficients interpolated to any conditions, effects applied, responses solved."""

    def __init__(self, case: CaseConfig, coefficients: xr.Dataset | None = None, progress: bool = True) -> None:
        self.case = case
        ds = coefficients if coefficients is not None else load_coefficients(case, progress=progress)
        self.omegas = ds["omega"].values
        self.added = ds["added_mass"].values
        self.damping = ds["radiation_damping"].values
        self.excitation = ds["excitation_re"].values + 1j * ds["excitation_im"].values
        auh = AUH(case.auh, case.water)
        self.mass = auh.mass_matrix
        self.stiffness = auh.hydrostatic_stiffness
        self.rho_volume = case.water.rho_kg_m3 * auh.volume
        self.bg = auh.bg
        self.gyration_sq = auh.gyration_sq
        """Squared radii of gyration (m², 3) of a homogeneous solid of the outer shape (the free-flooding water's)."""
        self.critical = np.diag(viscous_damping(self.mass, self.stiffness, self.omegas, self.added,
                                                {3: 1.0, 4: 1.0}))
        """Critical damping 2√((I + ΔI(ωn)) K) of roll and pitch (N·m·s/rad), zero elsewhere."""

    def natural_omega(self, dof: int) -> float | None:
        """Undamped natural frequency ω = √(K/(I + A(ω))) of a DOF with restoring, else None."""
        k = self.stiffness[dof, dof]
        if k <= 0:
            return None
        wn = math.sqrt(k / self.mass[dof, dof])
        for _ in range(50):
            wn = math.sqrt(k / (self.mass[dof, dof] + float(np.interp(wn, self.omegas, self.added[:, dof, dof]))))
        return wn

    def check_band(self, omega: np.ndarray) -> None:
        """Refuse frequencies outside the solved band (no extrapolation)."""
        lo, hi = self.omegas[0], self.omegas[-1]
        bad = omega[(omega < lo - 1e-9) | (omega > hi + 1e-9)]
        if bad.size:
            raise ValueError(f"frequencies {np.round(bad, 3).tolist()} rad/s lie outside the case's BEM band "
                             f"[{lo:.3f}, {hi:.3f}] rad/s; widen bem.frequencies in the case")

    def at(self, omega: np.ndarray) -> Conditions:
        """Coefficients interpolated (linearly in ω) at the conditions' frequencies."""
        omega = np.asarray(omega, dtype=float)
        self.check_band(omega)

        def interp(v: np.ndarray) -> np.ndarray:
            flat = v.reshape(len(self.omegas), -1)
            out = np.stack([np.interp(omega, self.omegas, flat[:, j]) for j in range(flat.shape[1])], axis=-1)
            return out.reshape((len(omega),) + v.shape[1:])

        exc = interp(self.excitation.real) + 1j * interp(self.excitation.imag)
        return Conditions(omega, interp(self.added), interp(self.damping), exc, self.velocity(omega, self.case.z_cg))

    def velocity(self, omega: np.ndarray, z: float) -> np.ndarray:
        """The water's velocity (n, 6) per m of amplitude at height z on the AUH's axis.

        Its translation, and the equivalent roll and pitch rates of a flat disc (the vertical velocity's slopes
        across it).
        """
        g, depth = self.case.water.g_m_s2, self.case.water.depth_m
        u = np.zeros((len(omega), 6), dtype=complex)
        for i, w in enumerate(omega):
            vel, strain = plane_wave_kinematics(float(w), wave_number(self.case, float(w)), z, g,
                                                self.case.heading, depth)
            # w(x, y) ≈ w0 + y ∂w/∂y + x ∂w/∂x is what a rotation (p, q) gives: p = ∂w/∂y, q = −∂w/∂x
            u[i, :3] = vel
            u[i, 3], u[i, 4] = strain[1], -strain[0]
        return u

    def moved_cg(self, cond: Conditions, dz: float) -> Conditions:
        """The conditions about a CG moved ``dz`` (m) along the body's z axis, the hull where it was."""
        t = transfer_z(dz)
        return Conditions(cond.omega, t.T @ cond.added_mass @ t, t.T @ cond.damping @ t, cond.excitation @ t,
                          self.velocity(cond.omega, self.case.z_cg + dz))

    def respond(self, cond: Conditions, amplitude_m: np.ndarray, terms: Terms) -> np.ndarray:
        """What the instruments report per m of stated wave amplitude, shape (n, 6), SI (m/m, rad/m)."""
        if terms.cg_dz:
            cond = self.moved_cg(cond, terms.cg_dz)
        w = cond.omega
        xi = self.motion(cond, amplitude_m, terms)
        if terms.accel_gain:  # an accelerometer-aided tilt reads a/g: roll + a_y/g, pitch − a_x/g (z up)
            h = terms.sensor_height  # at height h the sensor moves by (ξx + hθ, ξy − hφ)
            ax = -(w**2) * (xi[:, 0] + h * xi[:, 4]) / self.case.water.g_m_s2
            ay = -(w**2) * (xi[:, 1] - h * xi[:, 3]) / self.case.water.g_m_s2
            xi = xi.copy()
            xi[:, 3] += terms.accel_gain * ay
            xi[:, 4] -= terms.accel_gain * ax
        xi = xi * terms.amplitude_factor
        return xi if terms.out_gain is None else xi * terms.out_gain

    def motion(self, cond: Conditions, amplitude_m: np.ndarray, terms: Terms) -> np.ndarray:
        """The motion ξ (n, 6) per m of *true* wave amplitude, SI, ``cond`` already about the terms' CG.

        The drag is linearised at the true amplitude; the instruments are :meth:`respond`'s.
        """
        force = cond.excitation if terms.force_gain is None else cond.excitation * terms.force_gain[:, None]
        force = force + terms.b_linear * cond.velocity  # viscous damping acts on the velocity relative to the water
        return solve_motion_batch(cond.omega, self.mass + np.diag(terms.d_mass),
                                  self.stiffness + np.diag(terms.d_stiffness), cond.added_mass,
                                  cond.damping + np.diag(terms.b_linear), force, terms.b_quadratic,
                                  np.asarray(amplitude_m) * terms.amplitude_factor, cond.velocity)


def transfer_z(dz: float) -> np.ndarray:
    """L (6, 6): the motion about a point P, q_P = L q', from the motion q' about P' = P + (0, 0, dz).

    ξ_P = ξ' − θ × (0, 0, dz); forces and coefficients go as F' = Lᵀ F, A' = Lᵀ A L (so X'₄ = X₄ + dz X₂: a CG
    lowered by ΔBG, dz = −ΔBG, takes the roll moment X₄ − ΔBG·X₂).
    """
    t = np.eye(6)
    t[0, 4] = -dz
    t[1, 3] = dz
    return t


@dataclass(frozen=True)
class Conditions:
    """Coefficients at n test frequencies."""

    omega: np.ndarray
    """(n,) rad/s."""
    added_mass: np.ndarray
    """(n, 6, 6)."""
    damping: np.ndarray
    """(n, 6, 6)."""
    excitation: np.ndarray
    """(n, 6) complex, per m of wave amplitude."""
    velocity: np.ndarray
    """(n, 6) complex: the incident wave's orbital velocity at the CG per m of amplitude, and the equivalent
    roll and pitch rates of its vertical velocity across the disc (∂w/∂y, −∂w/∂x)."""
