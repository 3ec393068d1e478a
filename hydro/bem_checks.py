"""Direct BEM solves at any point, to check the database against (no interpolation, no far-field model).

Built from :mod:`hydro.bem`'s solver pieces (Capytaine is imported there only).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hydro.bem import (
    AUH_NAME,
    SHIP_NAME,
    _alone_body_cached,
    _multibody,
    _near_drift,
    _problems,
    _ship_body,
    _solve,
    _solver,
    _split,
    field_velocity,
    solver_method,
)
from hydro.bodies import Ship
from hydro.config import HydroConfig


def direct_solve(cfg: HydroConfig, pos_s: tuple[float, float, float], omega: float) -> dict[str, np.ndarray]:
    """Everything the database would give at an arbitrary position and frequency, solved there directly.

    The multibody at ``pos_s`` (m, ship frame) exactly as a near piece (its coefficients, its coupling to the ship's
    motion, its excitation for every heading with the phase at the ship frame's origin, its drift blocks); the AUH
    alone on the multibody's AUH mesh and on the fine mesh at the same depth; the ship alone. What checks the
    database's interpolation and its far-field models against the truth (tests/hydro/test_database_direct.py).
    """
    headings = cfg.all_headings_rad
    solver = _solver("indirect")
    body = _multibody(cfg.auh, cfg.ship, cfg.water, tuple(float(v) for v in pos_s))
    pbs = _problems(body, omega, headings, cfg)
    res = _solve(solver, pbs, 1)
    own = _split(res, AUH_NAME, AUH_NAME, len(headings), omega, pbs)
    cross = _split(res, AUH_NAME, SHIP_NAME, len(headings), omega, pbs, loads=False)
    out = {"added_mass": own["added_mass"], "damping": own["damping"], "coupling_added_mass": cross["added_mass"],
           "coupling_damping": cross["damping"], "excitation": own["froude_krylov"] + own["diffraction"]}
    out.update(_near_drift(solver, res, pbs, cfg, (float(pos_s[0]), float(pos_s[1]), float(pos_s[2]))))
    z = float(pos_s[2])
    coarse = _alone_body_cached(cfg.auh, cfg.water, z)
    pbc = _problems(coarse, omega, np.array([0.0]), cfg)
    rc = _solve(_solver(solver_method("alone_near")), pbc, 1)
    dc = _split(rc, None, None, 1, omega, pbc)
    out.update(coarse_added_mass=dc["added_mass"], coarse_damping=dc["damping"],
               coarse_excitation=(dc["froude_krylov"] + dc["diffraction"])[0])
    fine_cfg = dataclasses.replace(cfg.auh, n_profile=cfg.alone_mesh.n_profile, n_theta=cfg.alone_mesh.n_theta)
    fine = _alone_body_cached(fine_cfg, cfg.water, z)
    pbf = _problems(fine, omega, np.array([0.0]), cfg)
    df = _split(_solve(_solver("direct"), pbf, 1), None, None, 1, omega, pbf)
    out.update(fine_added_mass=df["added_mass"], fine_damping=df["damping"],
               fine_excitation=(df["froude_krylov"] + df["diffraction"])[0])
    ship = _ship_body(Ship(cfg.ship, cfg.water))
    pbs_s = _problems(ship, omega, headings, cfg)
    ds_ = _split(_solve(_solver(solver_method("ship")), pbs_s, 1), None, None, len(headings), omega, pbs_s)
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
    body = _ship_body(Ship(cfg.ship, cfg.water))
    pbs = _problems(body, float(omega), cfg.all_headings_rad, cfg)
    solver = _solver(solver_method("ship"))
    res = _solve(solver, pbs, 1)
    n = len(pts)
    dx, dy = np.array([step_m, 0.0, 0.0]), np.array([0.0, step_m, 0.0])
    vel = field_velocity(solver, res, np.concatenate([pts, pts + dx, pts - dx, pts + dy, pts - dy]))
    strain = np.stack([(vel[n:2 * n, :, 2] - vel[2 * n:3 * n, :, 2]) / (2 * step_m),
                       (vel[3 * n:4 * n, :, 2] - vel[4 * n:, :, 2]) / (2 * step_m)], axis=-1)
    return {"velocity": vel[:n], "strain": strain}
