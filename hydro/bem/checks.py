"""Direct BEM solves to check the database against: at any point, and the AUH alone's drift loads by two routes.

At any point: no interpolation, no far-field model. The drift loads: the control surface and Pinkster's pressure
integral. Built from :mod:`hydro.bem.solve`'s solver pieces (Capytaine is imported there only; its incident-wave
functions come through it).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from hydro.bem.bodies import Ship
from hydro.bem.config import HydroConfig
from hydro.bem.drift import MOTIONS, ControlSurface, config_control_surface, near_field_qtf, surface_qtf
from hydro.bem.solve import (
    AUH_NAME,
    SHIP_NAME,
    airy_waves_potential,
    airy_waves_velocity,
    alone_body_cached,
    check_body,
    field_velocity,
    multibody,
    near_drift,
    problems,
    ship_body,
    solve,
    solver_for,
    solver_method,
    split_results,
    surface_velocity,
)
from hydro.constants import DOF_NAMES
from hydro.conventions import capytaine_dof_name, from_capytaine


def direct_solve(cfg: HydroConfig, pos_s: tuple[float, float, float], omega: float) -> dict[str, np.ndarray]:
    """Everything the database would give at an arbitrary position and frequency, solved there directly.

    The multibody at ``pos_s`` (m, ship frame) exactly as a near piece (its coefficients, its coupling to the ship's
    motion, its excitation for every heading with the phase at the ship frame's origin, its drift blocks); the AUH
    alone on the multibody's AUH mesh and on the fine mesh at the same depth; the ship alone. What checks the
    database's interpolation and its far-field models against the truth (tests/hydro/bem/test_database_direct.py).
    """
    headings = cfg.all_headings_rad
    solver = solver_for("indirect")
    body = multibody(cfg.auh, cfg.ship, cfg.water, tuple(float(v) for v in pos_s))
    pbs = problems(body, omega, headings, cfg)
    res = solve(solver, pbs, 1)
    own = split_results(res, AUH_NAME, AUH_NAME, len(headings), omega, pbs)
    cross = split_results(res, AUH_NAME, SHIP_NAME, len(headings), omega, pbs, loads=False)
    out = {"added_mass": own["added_mass"], "damping": own["damping"], "coupling_added_mass": cross["added_mass"],
           "coupling_damping": cross["damping"], "excitation": own["froude_krylov"] + own["diffraction"]}
    out.update(near_drift(solver, res, pbs, cfg, (float(pos_s[0]), float(pos_s[1]), float(pos_s[2]))))
    z = float(pos_s[2])
    coarse = alone_body_cached(cfg.auh, cfg.water, z)
    pbc = problems(coarse, omega, np.array([0.0]), cfg)
    rc = solve(solver_for(solver_method("alone_near")), pbc, 1)
    dc = split_results(rc, None, None, 1, omega, pbc)
    out.update(coarse_added_mass=dc["added_mass"], coarse_damping=dc["damping"],
               coarse_excitation=(dc["froude_krylov"] + dc["diffraction"])[0])
    fine_cfg = dataclasses.replace(cfg.auh, n_profile=cfg.alone_mesh.n_profile, n_theta=cfg.alone_mesh.n_theta)
    fine = alone_body_cached(fine_cfg, cfg.water, z)
    pbf = problems(fine, omega, np.array([0.0]), cfg)
    df = split_results(solve(solver_for("direct"), pbf, 1), None, None, 1, omega, pbf)
    out.update(fine_added_mass=df["added_mass"], fine_damping=df["damping"],
               fine_excitation=(df["froude_krylov"] + df["diffraction"])[0])
    ship = ship_body(Ship(cfg.ship, cfg.water))
    pbs_s = problems(ship, omega, headings, cfg)
    ds_ = split_results(solve(solver_for(solver_method("ship")), pbs_s, 1), None, None, len(headings), omega, pbs_s)
    out.update(ship_added_mass=ds_["added_mass"], ship_damping=ds_["damping"],
               ship_excitation=ds_["froude_krylov"] + ds_["diffraction"])
    return out


def ship_flow(cfg: HydroConfig, omega: float, points: np.ndarray, step_m: float = 0.05) -> dict[str, np.ndarray]:
    """The ship alone's flow at arbitrary field points, solved directly (no grid).

    Returns ``velocity`` (points, 6 + headings, 3) and ``strain`` (points, 6 + headings, 2): u and ∂u_z/∂x,
    ∂u_z/∂y by central differences ``step_m`` apart, for its radiated waves (per unit motion in each of its DOFs)
    and its scattered waves (per m of incident amplitude, every heading of ``cfg.all_headings_rad``), ours.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    body = ship_body(Ship(cfg.ship, cfg.water))
    pbs = problems(body, float(omega), cfg.all_headings_rad, cfg)
    solver = solver_for(solver_method("ship"))
    res = solve(solver, pbs, 1)
    n = len(pts)
    dx, dy = np.array([step_m, 0.0, 0.0]), np.array([0.0, step_m, 0.0])
    vel = field_velocity(solver, res, np.concatenate([pts, pts + dx, pts - dx, pts + dy, pts - dy]))
    strain = np.stack([(vel[n:2 * n, :, 2] - vel[2 * n:3 * n, :, 2]) / (2 * step_m),
                       (vel[3 * n:4 * n, :, 2] - vel[4 * n:, :, 2]) / (2 * step_m)], axis=-1)
    return {"velocity": vel[:n], "strain": strain}


class AloneDrift(NamedTuple):
    """One AUH-alone solve at one frequency, for checking the drift loads (see :func:`alone_drift`)."""

    added_mass: np.ndarray
    """(6, 6) about the CG, kg, kg·m, kg·m²."""
    damping: np.ndarray
    """(6, 6) radiation damping."""
    excitation: np.ndarray
    """(h, 6) complex, per m of wave amplitude of each heading, phase at the CG (ours)."""
    surface: np.ndarray
    """(6, h + 5, h + 5) control-surface form over (the waves, surge … pitch): earth axes about the mean CG."""
    near_body: np.ndarray
    """(6, h + 5, h + 5) Pinkster's pressure integral on the panels, body axes."""
    near_earth: np.ndarray
    """(6, h + 5, h + 5) the same in earth axes."""


def alone_drift(cfg: HydroConfig, z_cg: float, omega: float, headings: Sequence[float] = (0.0,),
                surface: ControlSurface | None = None) -> AloneDrift:
    """The AUH of ``cfg.auh`` (its own mesh) alone, CG at (0, 0, z_cg) m, one source solve at ``omega`` (rad/s).

    Gives its first-order coefficients and its drift form over the waves from ``headings`` (rad) and its motions,
    twice over: on the control surface (``surface`` or the configured one) and by Pinkster's pressure integral
    with Capytaine's velocities on the panels. A check of the database's method;
    :func:`hydro.bem.solve.far_field_drift` is a
    third, independent route.
    """
    cg = np.array([0.0, 0.0, z_cg])
    body, mesh = check_body(cfg, z_cg)
    solver = solver_for("indirect")
    nh = len(headings)
    pbs = problems(body, omega, np.asarray(headings, dtype=float), cfg)
    res = solve(solver, pbs, 1)
    d = split_results(res, None, None, nh, omega, pbs)
    cs = surface if surface is not None else config_control_surface(cfg, (0.0, 0.0, z_cg), near_ship=False)
    vel = surface_velocity(solver, res, pbs, cs.points)
    index = {r.radiating_dof: i for i, r in enumerate(res) if hasattr(r, "radiating_dof")}
    rows = list(range(len(res) - nh, len(res))) + [index[capytaine_dof_name(dd)] for dd in DOF_NAMES[:MOTIONS]]
    rho = cfg.water.rho_kg_m3
    form = surface_qtf(vel[rows], cs, cg, rho)
    centers = np.asarray(mesh.faces_centers)
    on_body = from_capytaine(np.stack([solver.compute_velocity(mesh, r) for r in res]))  # panels, with the jump
    pot = from_capytaine(np.stack([r.potential for r in res]))
    for j in range(len(res) - nh, len(res)):  # a diffraction result holds the scattered part only
        on_body[j] = on_body[j] + from_capytaine(airy_waves_velocity(centers, pbs[j]))
        pot[j] = pot[j] + from_capytaine(airy_waves_potential(centers, pbs[j]))
    nb, ne = near_field_qtf(centers, np.asarray(mesh.faces_normals), np.asarray(mesh.faces_areas), pot[rows],
                            on_body[rows], omega, cg, rho, n_waves=nh)
    return AloneDrift(d["added_mass"], d["damping"], d["froude_krylov"] + d["diffraction"], form, nb, ne)
