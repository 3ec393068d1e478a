"""The database file: its schema, assembly from BEM results, atomic writing and validated reading.

The file holds, in our conventions (:mod:`hydro.conventions`) and SI units:

- the AUH alone at several depths on a fine axisymmetric mesh (heading 0; other headings by axisymmetry),
  and on the multibody's AUH mesh: at the multibody grid's depths (the reference of the ship's increment) and at
  every depth and frequency (the calibration of the small-body model of that increment),
- the ship alone (its 6 × 6 coefficients and excitation for every heading),
- the AUH + ship multibody at every near-grid position (the AUH's own 6 × 6 added mass and damping, its
  coupling to the ship's motion, its Froude–Krylov and diffraction loads with the ship fixed),
- the ship's flow for the small-body load model of :mod:`hydro.bem.farfield`: its scattered wave (per heading) and
  radiated wave (per unit ship motion), as velocity on the far grid (waves alone out there: the strain follows)
  and as velocity and strain φ_xz, φ_yz on the fine flow grid over the multibody grid.

The excitation is stored as its two parts (Froude–Krylov and diffraction); their sum is computed.
Complex arrays are stored as ``<name>_re`` / ``<name>_im`` float32 pairs.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from hydro import __version__
from hydro.atomic import atomic_path
from hydro.bem.bodies import AUH, Ship
from hydro.bem.config import HydroConfig, config_sha256
from hydro.bem.drift import MOTIONS, with_ship_motion
from hydro.bem.motion import solve_motion, viscous_damping
from hydro.constants import DOF_NAMES, Y_MIRROR_SIGNS, kn2ms, wavenumber
from hydro.conventions import incident_phase

SCHEMA_VERSION = 5
"""Version of the file layout; bumped whenever a variable is added, renamed or changes meaning."""

COMPLEX_VARS = ("alone_froude_krylov", "alone_diffraction", "ship_froude_krylov", "ship_diffraction",
                "near_froude_krylov", "near_diffraction", "near_alone_froude_krylov",
                "near_alone_diffraction", "increment_alone_froude_krylov", "increment_alone_diffraction",
                "far_scattered_velocity", "far_radiated_velocity",
                "near_flow_scattered_velocity", "near_flow_scattered_strain", "near_flow_radiated_velocity",
                "near_flow_radiated_strain", "alone_drift_ww",
                "alone_drift_wr", "alone_drift_rr", "near_alone_drift_wr", "near_alone_drift_rr", "near_drift_wr",
                "near_drift_rr")
REQUIRED_VARS = ("auh_mass_matrix", "auh_hydrostatic_stiffness", "ship_mass_matrix",
                 "ship_hydrostatic_stiffness", "alone_added_mass", "alone_radiation_damping",
                 "ship_added_mass", "ship_radiation_damping", "near_added_mass", "near_radiation_damping",
                 "near_coupling_added_mass", "near_coupling_damping", "near_alone_added_mass",
                 "near_alone_radiation_damping", "increment_alone_added_mass", "alone_added_mass_inf",
                 "near_alone_drift_ww",
                 "near_drift_ww") + COMPLEX_VARS
UNITS = {
    "added_mass": "kg, kg m, kg m2 (by DOF pair)", "radiation_damping": "kg/s, kg m/s, kg m2/s (by DOF pair)",
    "froude_krylov": "N/m, N m/m (per metre of wave amplitude)", "diffraction": "N/m, N m/m",
    "mass_matrix": "kg, kg m2", "hydrostatic_stiffness": "N/m, N m/rad",
    "velocity": "m/s/m (per metre of incident wave amplitude)", "strain": "1/s/m",
    "velocity_rad": "m/s/m or m/s/rad (per unit ship motion)", "strain_rad": "1/s/m or 1/s/rad",
    "drift": "N/m2, N m/m2 (per square metre of wave amplitude)",
    "drift_motion": "N/m2 per m/m or rad/m of motion (force, moment by load DOF)",
    "drift_motion2": "N/m2 per (m/m or rad/m)^2 of motion",
}
MOTION_NAMES = DOF_NAMES[:MOTIONS]
"""The AUH motions of the drift forms (a body of revolution's yaw moves no water)."""


# ------------------------------------------------------------------------------------------- assembly
def mirrored_drift(half: np.ndarray, y_half: np.ndarray, block: str, heading_map: np.ndarray) -> np.ndarray:
    """A multibody drift block (x, y, z, ω, …) on the full y axis from its y ≤ 0 half.

    ``block`` "ww" (…, heading, load), "wr" (…, heading, load, motion) or "rr" (…, load, motion, motion): loads
    and motions take the mirror signs of their DOFs, headings map β → −β.
    """
    s = np.asarray(Y_MIRROR_SIGNS)
    sm = s[:MOTIONS]
    sig = {"ww": s, "wr": s[:, None] * sm[None, :], "rr": s[:, None, None] * sm[None, :, None] * sm[None, None, :]}
    mir = np.flip(half, axis=1)
    if block != "rr":
        mir = np.take(mir, heading_map, axis=4)
    _, sl = full_axis(y_half)
    return np.concatenate([half, (mir * sig[block])[:, sl]], axis=1)


def mirror_heading_map(headings: np.ndarray) -> np.ndarray:
    """Index of the heading −β for each stored heading β (rad): the mirror image y → −y of a wave."""
    return np.array([int(np.argmin(np.abs(np.angle(np.exp(1j * (-h - headings)))))) for h in headings])


def mirrored_flow(half: np.ndarray, y_half: np.ndarray, kind: str, heading_map: np.ndarray | None = None,
                  y_axis: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The ship's flow on the full y axis from its y ≤ 0 half (``y_axis`` of ``half``), with the full axis.

    ``kind`` "scattered_velocity", "scattered_strain", "radiated_velocity" or "radiated_strain": the last axis
    holds vector components (u_x, u_y, u_z; or φ_xz, φ_yz), whose y parts change sign; the axis before it holds
    the headings (scattered: mapped β → −β) or the ship's DOFs (radiated: their mirror signs).
    """
    y_full, sl = full_axis(y_half)
    comp = np.array([1.0, -1.0, 1.0]) if kind.endswith("velocity") else np.array([1.0, -1.0])
    mir = np.flip(half, axis=y_axis) * comp
    if kind.startswith("scattered"):
        if heading_map is None:
            raise ValueError("mirrored_flow of a scattered flow needs the heading_map")
        mir = np.take(mir, heading_map, axis=-2)
    else:
        mir = mir * np.asarray(Y_MIRROR_SIGNS)[:, None]
    index: list[Any] = [slice(None)] * mir.ndim
    index[y_axis] = sl
    return np.concatenate([half, mir[tuple(index)]], axis=y_axis), y_full


def full_axis(y_half: np.ndarray) -> tuple[np.ndarray, slice]:
    """Full axis from its y ≤ 0 half; the slice picks the mirrored part without a duplicated 0."""
    y_half = np.asarray(y_half)
    skip = 1 if np.isclose(y_half[-1], 0.0) else 0
    return np.concatenate([y_half, -y_half[::-1][skip:]]), slice(skip, None)


def assemble_dataset(cfg: HydroConfig, tasks: dict[str, dict[str, np.ndarray]], provenance: dict[str, Any]
                     ) -> xr.Dataset:
    """Build the database dataset from finished tasks (see :func:`hydro.bem.solve.plan_tasks`)."""
    auh, ship = AUH(cfg.auh, cfg.water), Ship(cfg.ship, cfg.water)
    omegas = cfg.frequencies.omegas
    headings = cfg.all_headings_rad
    nh = len(headings)
    heading_map = mirror_heading_map(headings)
    s = np.asarray(Y_MIRROR_SIGNS)
    ng, nw = cfg.near_grid, len(omegas)

    alone = [tasks[f"alone_{i}"] for i in range(len(cfg.alone_z_m))]
    ships = [tasks[f"ship_{i}"] for i in range(nw)]
    nx, nyh, nz = len(ng.x_m), len(ng.y_m), len(ng.z_m)

    def near_stack(key: str) -> np.ndarray:
        return np.stack([np.stack([np.stack([tasks[f"near_{i}_{j}_{k}"][key] for k in range(nz)])
                                   for j in range(nyh)]) for i in range(nx)])

    y_full, msl = full_axis(np.asarray(ng.y_m))
    near: dict[str, np.ndarray] = {}
    for key, sig in (("added_mass", np.outer(s, s)), ("damping", np.outer(s, s)),
                     ("coupling_added_mass", np.outer(s, s)), ("coupling_damping", np.outer(s, s)),
                     ("froude_krylov", s), ("diffraction", s)):
        half = near_stack(key)  # (x, y, z, ω, ...)
        mir = np.flip(half, axis=1)
        if key in ("froude_krylov", "diffraction"):
            mir = np.take(mir, heading_map, axis=4)
        mir = mir * sig
        near[key] = np.concatenate([half, mir[:, msl]], axis=1)

    near.update(_near_drift_half(cfg, near_stack, ships))

    far_axis = cfg.far_grid.axis_m
    fy_half = far_axis[far_axis <= 0.0]
    far: dict[str, np.ndarray] = {}  # the ship's flow on y ≤ 0 only: HydroDatabase mirrors it (half the file)
    for key in ("far_velocity",):
        arr = np.stack([t[key] for t in ships])  # (ω, points, 6 rad + nh, components)
        nc = arr.shape[-1]
        arr = arr.reshape(nw, len(far_axis), len(fy_half), 6 + nh, nc).transpose(1, 2, 0, 3, 4)  # (x,y,ω,src,c)
        far["rad" + key[3:]], far["sca" + key[3:]] = arr[..., :6, :], arr[..., 6:, :]
    fx_n, fy_n = (np.asarray(a) for a in cfg.near_flow_axes)
    for key in ("near_velocity", "near_strain"):
        arr = np.stack([t[key] for t in ships])  # (ω, points, src, components), points x slowest then y then z
        arr = arr.reshape(nw, len(fx_n), len(fy_n), len(ng.z_m), 6 + nh, arr.shape[-1]).transpose(1, 2, 3, 0, 4, 5)
        far["flow_rad" + key[4:]], far["flow_sca" + key[4:]] = arr[..., :6, :], arr[..., 6:, :]

    dof6 = ("dof", "dof_j")
    ds = xr.Dataset(
        coords={
            "omega": ("omega", omegas, {"units": "rad/s", "long_name": "wave angular frequency"}),
            "near_omega": ("near_omega", omegas[cfg.near_frequency_indices], {"units": "rad/s", "long_name":
                           "wave angular frequency of the multibody solves (every near_grid.frequency_stride-th)"}),
            "heading": ("heading", headings, {"units": "rad", "long_name":
                        "direction the waves travel toward, from the ship's x axis toward y"}),
            "dof": ("dof", list(DOF_NAMES), {"long_name": "influenced degree of freedom"}),
            "dof_j": ("dof_j", list(DOF_NAMES), {"long_name": "radiating degree of freedom"}),
            "ship_dof": ("ship_dof", list(DOF_NAMES), {"long_name": "ship degree of freedom"}),
            "alone_z": ("alone_z", np.asarray(cfg.alone_z_m), {"units": "m", "long_name": "AUH CG depth, alone"}),
            "alone_omega": ("alone_omega", cfg.alone_omegas, {"units": "rad/s", "long_name":
                            "wave angular frequency of the AUH-alone solves: omega, then a higher band"}),
            "delta": ("delta", 2 * np.pi * np.arange(cfg.drift.n_azimuth) / cfg.drift.n_azimuth,
                      {"units": "rad", "long_name": "heading of a second wave relative to the first"}),
            "motion": ("motion", list(MOTION_NAMES), {"long_name": "AUH motion of the drift forms"}),
            "motion_j": ("motion_j", list(MOTION_NAMES), {"long_name": "AUH motion of the drift forms"}),
            "near_x": ("near_x", np.asarray(ng.x_m), {"units": "m", "long_name": "AUH CG x, ship frame"}),
            "near_y": ("near_y", y_full, {"units": "m", "long_name": "AUH CG y, ship frame"}),
            "near_y_half": ("near_y_half", np.asarray(ng.y_m), {"units": "m", "long_name":
                            "AUH CG y, ship frame, y <= 0 (drift forms: the side y > 0 follows by mirror symmetry)"}),
            "near_z": ("near_z", np.asarray(ng.z_m), {"units": "m", "long_name": "AUH CG z, ship frame"}),
            "far_x": ("far_x", far_axis, {"units": "m", "long_name": "field point x, ship frame"}),
            "far_y": ("far_y", fy_half, {"units": "m", "long_name": "field point y, ship frame (y <= 0; the side "
                      "y > 0 follows by mirror symmetry)"}),
            "flow_x": ("flow_x", fx_n, {"units": "m", "long_name": "fine flow grid x, ship frame"}),
            "flow_y": ("flow_y", fy_n, {"units": "m", "long_name": "fine flow grid y, ship frame (y <= 0; mirrored)"}),
            "component": ("component", ["x", "y", "z"], {"long_name": "vector component, ship frame"}),
            "strain": ("strain", ["dxz", "dyz"], {"long_name": "d(u_z)/dx, d(u_z)/dy"}),
        })

    def put(name: str, dims: Sequence[str], value: np.ndarray, units: str, long_name: str) -> None:
        value = np.asarray(value)
        if np.iscomplexobj(value):
            ds[name + "_re"] = (tuple(dims), value.real.astype(np.float32), {"units": units, "long_name":
                               long_name + " (real part)"})
            ds[name + "_im"] = (tuple(dims), value.imag.astype(np.float32), {"units": units, "long_name":
                               long_name + " (imaginary part)"})
        else:
            ds[name] = (tuple(dims), value.astype(np.float32 if value.ndim > 2 else np.float64),
                        {"units": units, "long_name": long_name})

    put("auh_mass_matrix", dof6, auh.mass_matrix, UNITS["mass_matrix"], "AUH rigid-body mass matrix about its CG")
    put("auh_hydrostatic_stiffness", dof6, auh.hydrostatic_stiffness, UNITS["hydrostatic_stiffness"],
        "AUH restoring matrix about its CG (submerged: roll and pitch only)")
    put("ship_mass_matrix", dof6, ship.mass_matrix, UNITS["mass_matrix"], "ship mass matrix about its CG")
    put("ship_hydrostatic_stiffness", dof6, ship.hydrostatic_stiffness, UNITS["hydrostatic_stiffness"],
        "ship restoring matrix about its CG")
    az = ("alone_z", "alone_omega")
    put("alone_added_mass", (*az, *dof6), np.stack([t["added_mass"] for t in alone]), UNITS["added_mass"],
        "AUH-alone added mass")
    put("alone_radiation_damping", (*az, *dof6), np.stack([t["damping"] for t in alone]),
        UNITS["radiation_damping"], "AUH-alone radiation damping")
    put("alone_froude_krylov", (*az, "dof"), np.stack([t["froude_krylov"] for t in alone]),
        UNITS["froude_krylov"], "AUH-alone Froude-Krylov force, heading 0, phase at the AUH CG")
    put("alone_diffraction", (*az, "dof"), np.stack([t["diffraction"] for t in alone]), UNITS["diffraction"],
        "AUH-alone diffraction force, heading 0, phase at the AUH CG")
    put("alone_added_mass_inf", ("alone_z", *dof6), np.stack([t["added_mass_inf"] for t in alone]),
        UNITS["added_mass"], "AUH-alone added mass at infinite frequency (Capytaine's omega = inf problem)")
    _put_drift(ds, cfg, tasks, near, put)
    put("ship_added_mass", ("omega", *dof6), np.stack([t["added_mass"] for t in ships]), UNITS["added_mass"],
        "ship added mass")
    put("ship_radiation_damping", ("omega", *dof6), np.stack([t["damping"] for t in ships]),
        UNITS["radiation_damping"], "ship radiation damping")
    put("ship_froude_krylov", ("omega", "heading", "dof"), np.stack([t["froude_krylov"] for t in ships]),
        UNITS["froude_krylov"], "ship Froude-Krylov force, phase at the ship frame origin")
    put("ship_diffraction", ("omega", "heading", "dof"), np.stack([t["diffraction"] for t in ships]),
        UNITS["diffraction"], "ship diffraction force")
    alone_near = [tasks[f"alone_near_{i}"] for i in range(len(ng.z_m))]
    zn = ("near_z", "near_omega")
    put("near_alone_added_mass", (*zn, *dof6), np.stack([t["added_mass"] for t in alone_near]), UNITS["added_mass"],
        "AUH-alone added mass on the multibody's AUH mesh (reference of the ship's increment)")
    put("near_alone_radiation_damping", (*zn, *dof6), np.stack([t["damping"] for t in alone_near]),
        UNITS["radiation_damping"], "AUH-alone radiation damping on the multibody's AUH mesh")
    put("near_alone_froude_krylov", (*zn, "dof"), np.stack([t["froude_krylov"] for t in alone_near]),
        UNITS["froude_krylov"], "AUH-alone Froude-Krylov force on the multibody's AUH mesh, heading 0, at its CG")
    put("near_alone_diffraction", (*zn, "dof"), np.stack([t["diffraction"] for t in alone_near]),
        UNITS["diffraction"], "AUH-alone diffraction force on the multibody's AUH mesh, heading 0, at its CG")
    inc = [tasks[f"alone_increment_{i}"] for i in range(len(cfg.alone_z_m))]
    zi = ("alone_z", "omega")
    put("increment_alone_added_mass", (*zi, *dof6), np.stack([t["added_mass"] for t in inc]), UNITS["added_mass"],
        "AUH-alone added mass on the multibody's AUH mesh at every depth and frequency (calibrates the small-body "
        "model of the ship's increment)")
    put("increment_alone_froude_krylov", (*zi, "dof"), np.stack([t["froude_krylov"] for t in inc]),
        UNITS["froude_krylov"], "AUH-alone Froude-Krylov force on the multibody's AUH mesh, heading 0, at its CG")
    put("increment_alone_diffraction", (*zi, "dof"), np.stack([t["diffraction"] for t in inc]),
        UNITS["diffraction"], "AUH-alone diffraction force on the multibody's AUH mesh, heading 0, at its CG")
    nd = ("near_x", "near_y", "near_z", "near_omega")
    put("near_added_mass", (*nd, *dof6), near["added_mass"], UNITS["added_mass"], "AUH added mass beside the ship")
    put("near_radiation_damping", (*nd, *dof6), near["damping"], UNITS["radiation_damping"],
        "AUH radiation damping beside the ship")
    put("near_coupling_added_mass", (*nd, "dof", "ship_dof"), near["coupling_added_mass"], UNITS["added_mass"],
        "force on the AUH per unit ship acceleration (cross added mass)")
    put("near_coupling_damping", (*nd, "dof", "ship_dof"), near["coupling_damping"], UNITS["radiation_damping"],
        "force on the AUH per unit ship velocity (cross damping)")
    put("near_froude_krylov", (*nd, "heading", "dof"), near["froude_krylov"], UNITS["froude_krylov"],
        "AUH Froude-Krylov force beside the fixed ship, phase at the ship frame origin")
    put("near_diffraction", (*nd, "heading", "dof"), near["diffraction"], UNITS["diffraction"],
        "AUH diffraction force beside the fixed ship, phase at the ship frame origin")
    nf = ("flow_x", "flow_y", "near_z", "omega")
    put("near_flow_scattered_velocity", (*nf, "heading", "component"), far["flow_sca_velocity"], UNITS["velocity"],
        "fluid velocity of the ship's scattered wave on the fine grid over the multibody grid (y <= 0)")
    put("near_flow_scattered_strain", (*nf, "heading", "strain"), far["flow_sca_strain"], UNITS["strain"],
        "d(u_z)/dx and d(u_z)/dy of the ship's scattered wave on the fine grid (y <= 0)")
    put("near_flow_radiated_velocity", (*nf, "ship_dof", "component"), far["flow_rad_velocity"],
        UNITS["velocity_rad"], "fluid velocity of the ship's radiated wave on the fine grid (y <= 0)")
    put("near_flow_radiated_strain", (*nf, "ship_dof", "strain"), far["flow_rad_strain"], UNITS["strain_rad"],
        "d(u_z)/dx and d(u_z)/dy of the ship's radiated wave on the fine grid (y <= 0)")
    fd = ("far_x", "far_y", "omega")
    put("far_scattered_velocity", (*fd, "heading", "component"), far["sca_velocity"], UNITS["velocity"],
        "fluid velocity of the ship's scattered wave (diffraction, ship fixed) per m of incident amplitude")
    put("far_radiated_velocity", (*fd, "ship_dof", "component"), far["rad_velocity"], UNITS["velocity_rad"],
        "fluid velocity of the ship's radiated wave per unit ship motion (m or rad)")

    if cfg.inflow_speeds_kn:
        _put_inflow(ds, cfg, tasks, put)

    ds.attrs.update({
        "title": "auh-recovery hydrodynamic database",
        "schema_version": SCHEMA_VERSION,
        "software": f"auh-recovery {__version__}",
        "conventions": "x(t) = Re(X exp(+i omega t)); ship frame: origin at the ship CG on the waterline, "
                       "x forward, z up; SI units, radians",
        "rho_kg_m3": cfg.water.rho_kg_m3, "g_m_s2": cfg.water.g_m_s2,
        "water_depth_m": "inf" if math.isinf(cfg.water.depth_m) else cfg.water.depth_m,
        "far_grid_z_m": cfg.far_grid.z_m,
        "config_sha256": cfg.sha256(),
        "config_json": json.dumps(cfg.to_dict(), sort_keys=True),
    })
    ds.attrs.update({k: v for k, v in provenance.items()})
    return ds


def ship_raos(cfg: HydroConfig, ships: list[dict[str, np.ndarray]]) -> np.ndarray:
    """The ship's RAO (ω, heading, 6), phase at the ship frame's origin, from its pieces.

    The same solve as :func:`hydro.freq.rao.ship_rao` makes from the file.
    """
    ship = Ship(cfg.ship, cfg.water)
    a = np.stack([t["added_mass"] for t in ships])
    b_visc = viscous_damping(ship.mass_matrix, ship.hydrostatic_stiffness, cfg.frequencies.omegas, a,
                             {3: cfg.ship.roll_damping_ratio, 4: cfg.ship.pitch_damping_ratio})
    return np.array([[solve_motion(float(w), ship.mass_matrix, ship.hydrostatic_stiffness, t["added_mass"],
                                   t["damping"] + b_visc, t["froude_krylov"][ih] + t["diffraction"][ih])
                      for ih in range(len(cfg.all_headings_rad))] for w, t in zip(cfg.frequencies.omegas, ships,
                                                                                  strict=True)])


def _near_drift_half(cfg: HydroConfig, near_stack: Any, ships: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The multibody drift forms (y ≤ 0): the ship moving on its RAO, the wave's phase at the AUH's CG."""
    ng, headings, sel = cfg.near_grid, cfg.all_headings_rad, cfg.near_frequency_indices
    xi = ship_raos(cfg, ships)[sel]  # (near ω, h, 6)
    k = np.array([wavenumber(w, cfg.water.depth_m, cfg.water.g_m_s2) for w in cfg.frequencies.omegas[sel]])
    xx, yy = np.meshgrid(np.asarray(ng.x_m), np.asarray(ng.y_m), indexing="ij")
    phase = np.stack([np.stack([incident_phase(kk, h, xx, yy) for h in headings], axis=-1) for kk in k], axis=-2)
    blocks = {key: near_stack(key) for key in ("drift_ww", "drift_ws", "drift_wa", "drift_ss", "drift_sa")}
    # blocks (x, y, z, ω, …); the ship's RAO and the phase broadcast over x, y, z
    ww, wr = with_ship_motion(blocks, xi[None, None, None], phase[:, :, None])
    rr = near_stack("drift_aa")
    return {"drift_ww": ww, "drift_wr": wr, "drift_rr": rr}  # y ≤ 0: :func:`mirrored_drift` gives the rest


def _put_drift(ds: xr.Dataset, cfg: HydroConfig, tasks: dict[str, dict[str, np.ndarray]],
               near: dict[str, np.ndarray], put: Any) -> None:
    """The mean drift forms (:mod:`hydro.bem.drift`): AUH alone (fine mesh), its multibody-mesh reference, multibody."""
    alone = [tasks[f"alone_{i}"] for i in range(len(cfg.alone_z_m))]
    alone_near = [tasks[f"alone_near_{i}"] for i in range(len(cfg.near_grid.z_m))]
    note = ("earth axes, about the AUH's mean CG; per m2 of wave amplitude with the AUH's motion (surge..pitch) "
            "relative to the incident wave at its CG: F = ww + 2 Re(wr xi) + xi^H rr xi")
    az, zn = ("alone_z", "omega"), ("near_z", "near_omega")
    put("alone_drift_ww", (*az, "delta", "dof"), np.stack([t["drift_ww_delta"] for t in alone]), UNITS["drift"],
        "AUH-alone mean load of a wave from heading 0 against one from heading delta (delta = 0: one wave); "
        + note)
    put("alone_drift_wr", (*az, "dof", "motion"), np.stack([t["drift_wr"] for t in alone]), UNITS["drift_motion"],
        "AUH-alone drift form, wave (heading 0) x motion; " + note)
    put("alone_drift_rr", (*az, "dof", "motion", "motion_j"), np.stack([t["drift_rr"] for t in alone]),
        UNITS["drift_motion2"], "AUH-alone drift form, motion x motion; " + note)
    put("near_alone_drift_ww", (*zn, "dof"), np.stack([t["drift_ww"] for t in alone_near]), UNITS["drift"],
        "AUH-alone drift form on the multibody's AUH mesh (reference of the ship's increment), heading 0; " + note)
    put("near_alone_drift_wr", (*zn, "dof", "motion"), np.stack([t["drift_wr"] for t in alone_near]),
        UNITS["drift_motion"], "AUH-alone drift form on the multibody's AUH mesh, wave x motion, heading 0")
    put("near_alone_drift_rr", (*zn, "dof", "motion", "motion_j"), np.stack([t["drift_rr"] for t in alone_near]),
        UNITS["drift_motion2"], "AUH-alone drift form on the multibody's AUH mesh, motion x motion")
    nd = ("near_x", "near_y_half", "near_z", "near_omega")
    put("near_drift_ww", (*nd, "heading", "dof"), near["drift_ww"], UNITS["drift"],
        "AUH mean drift load beside the ship (moving on its RAO), AUH fixed; " + note)
    put("near_drift_wr", (*nd, "heading", "dof", "motion"), near["drift_wr"], UNITS["drift_motion"],
        "AUH drift form beside the ship, wave x motion; " + note)
    put("near_drift_rr", (*nd, "dof", "motion", "motion_j"), near["drift_rr"], UNITS["drift_motion2"],
        "AUH drift form beside the ship, motion x motion; " + note)


def _put_inflow(ds: xr.Dataset, cfg: HydroConfig, tasks: dict[str, dict[str, np.ndarray]], put: Any) -> None:
    """Add the current (forward-speed) multibody solves of the study's Fig. 7."""
    ns, npnt = len(cfg.inflow_speeds_kn), len(cfg.inflow_positions_m)
    pos = np.asarray(cfg.inflow_positions_m)
    names12 = [f"{b}_{d}" for b in ("auh", "ship") for d in DOF_NAMES]
    ds.coords["inflow_speed"] = ("inflow_speed", [kn2ms(v) for v in cfg.inflow_speeds_kn],
                                 {"units": "m/s", "long_name": "speed of both bodies along +x through the water"})
    ds.coords["inflow_point"] = ("inflow_point", np.arange(npnt))
    for c, name in enumerate(("x", "y", "z")):
        ds.coords[f"inflow_{name}"] = ("inflow_point", pos[:, c], {"units": "m", "long_name": f"AUH CG {name}"})
    ds.coords["inflow_heading"] = ("inflow_heading", np.radians(cfg.inflow_headings_deg), {"units": "rad"})
    ds.coords["inflow_omega"] = ("inflow_omega", cfg.inflow_frequencies.omegas,
                                 {"units": "rad/s", "long_name": "wave angular frequency (absolute)"})
    ds.coords["dof12"] = ("dof12", names12)
    ds.coords["dof12_j"] = ("dof12_j", names12)

    def stack(key: str) -> np.ndarray:
        return np.stack([np.stack([tasks[f"inflow_{i}_{j}"][key] for j in range(npnt)]) for i in range(ns)])

    dims = ("inflow_speed", "inflow_point", "inflow_heading", "inflow_omega")
    put("inflow_added_mass", (*dims, "dof12", "dof12_j"), stack("added_mass"), UNITS["added_mass"],
        "AUH + ship added mass in a current, at the encounter frequency")
    put("inflow_radiation_damping", (*dims, "dof12", "dof12_j"), stack("damping"), UNITS["radiation_damping"],
        "AUH + ship radiation damping in a current")
    put("inflow_froude_krylov", (*dims, "dof12"), stack("froude_krylov"), UNITS["froude_krylov"],
        "Froude-Krylov force in a current")
    put("inflow_diffraction", (*dims, "dof12"), stack("diffraction"), UNITS["diffraction"],
        "diffraction force in a current")
    put("inflow_encounter_omega", dims, stack("encounter_omega"), "rad/s", "encounter frequency")


def write_database(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to netCDF atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    enc = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars if ds[v].ndim >= 2}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", encoding=enc)
    return path


def read_database(path: str | Path, expect_config: HydroConfig | None = None) -> tuple[xr.Dataset, HydroConfig]:
    """Open a database file, check its schema and provenance, and return it with its configuration.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it is not a readable netCDF database, its schema version differs, a variable is missing,
        values are not finite, or its configuration hash does not match ``expect_config``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"hydro database not found: {path} (build it with `auh hydro build`)")
    try:
        ds = xr.load_dataset(path, engine="h5netcdf")
    except Exception as exc:  # corrupted or not netCDF
        raise ValueError(f"{path} is not a readable netCDF hydro database ({type(exc).__name__}: {exc})") from exc
    ver = ds.attrs.get("schema_version")
    if ver is None or int(ver) != SCHEMA_VERSION:
        raise ValueError(f"{path}: schema_version = {ver}, this software reads schema_version = {SCHEMA_VERSION}; "
                         "rebuild the database with `auh hydro build`")
    missing = [v for v in REQUIRED_VARS
               if v not in ds and not (v in COMPLEX_VARS and f"{v}_re" in ds and f"{v}_im" in ds)]
    if missing:
        raise ValueError(f"{path}: variables missing from the database: {missing}")
    for v in ds.data_vars:
        if not np.all(np.isfinite(ds[v].values)):
            raise ValueError(f"{path}: variable {v} holds non-finite values (NaN or inf)")
    try:
        stored = json.loads(ds.attrs["config_json"])
    except (KeyError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: provenance attribute config_json is missing or unreadable") from exc
    if config_sha256(stored) != ds.attrs.get("config_sha256"):
        raise ValueError(f"{path}: config_sha256 {ds.attrs.get('config_sha256')!r} does not match its own "
                         f"config_json ({config_sha256(stored)}); the file was altered")
    cfg = HydroConfig.from_dict(stored)
    if expect_config is not None and expect_config != cfg:
        raise ValueError(f"{path} was built from config {cfg.sha256()[:12]} but config "
                         f"{expect_config.sha256()[:12]} was expected; rebuild with `auh hydro build`")
    return ds, cfg


def complex_var(ds: xr.Dataset, name: str) -> np.ndarray:
    """A complex variable from its stored real and imaginary parts (complex128)."""
    return ds[name + "_re"].values.astype(np.float64) + 1j * ds[name + "_im"].values.astype(np.float64)
