"""Build the hydrodynamic database with Capytaine (the only module that imports it).

Work is split into tasks — the AUH alone at each depth, the ship alone at each frequency (with its
scattered and radiated field at the far-grid points), and the AUH + ship multibody at each near-grid
position — and tasks into pieces, one frequency each (:class:`Piece`). Every piece is cached on disk as it
finishes, so an interrupted build resumes where it stopped. Pieces run in local processes or as Ray tasks
(:mod:`auh_runner.distributed`) with a progress bar; the database file is assembled from the cache and written
atomically by :func:`hydro.bem.dbfile.write_database`.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import logging
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

os.environ.setdefault("CAPYTAINE_CACHE_DIR", str(Path.cwd() / ".cache" / "capytaine"))
import capytaine as cpt  # noqa: E402
from capytaine.bem.airy_waves import (  # noqa: E402, F401  (airy_waves_potential: for hydro.bem.checks)
    airy_waves_potential,
    airy_waves_velocity,
    froude_krylov_force,
)
from capytaine.bem.engines import DefaultMatrixEngine  # noqa: E402

from hydro.bem import tasks  # noqa: E402
from hydro.bem.blocks import KeptBlocks  # noqa: E402
from hydro.bem.bodies import AUH, Ship  # noqa: E402
from hydro.bem.config import AUHConfig, HydroConfig, ShipConfig, WaterConfig  # noqa: E402
from hydro.bem.drift import (  # noqa: E402
    MOTIONS,
    check_control_surfaces,  # noqa: F401  (re-exported)
    config_control_surface,
    rotated_fields,
    surface_qtf,
)
from hydro.bem.tasks import (  # noqa: E402, F401  (the build's planning and cache layer, re-exported)
    DRIFT_METHOD,
    FIELD_STEP_M,
    GREEN_FUNCTION_PRECISION,
    TASK_VERSIONS,
    Piece,
    Task,
    capytaine_version,
    far_points_half,
    load_task,
    merge_pieces,
    near_flow_points,
    pieces_of,
    plan_pieces,
    plan_tasks,
    solver_method,
)
from hydro.constants import DOF_NAMES, kn2ms  # noqa: E402
from hydro.conventions import capytaine_dof_name, from_capytaine  # noqa: E402

LOG = logging.getLogger(__name__)
cpt.set_logging(level="ERROR")

AUH_NAME = "auh"
LID_DEPTH_FRACTION = 0.01
"""The ship's lid lies this fraction of the draft below the free surface (just inside the hull)."""
SHIP_NAME = "ship"


# ----------------------------------------------------------------------------------------------- meshes
def auh_mesh(auh: AUH, center_s: tuple[float, float, float] | None = None) -> Any:
    """Capytaine mesh of the AUH hull with its CB at ``center_s`` (m, ship frame).

    Panels inscribed in the curved hull displace less than it (1.9 % less on 10 × 20 panels), which
    would make the AUH heavier than the water it displaces in the BEM's eyes; the meridian is therefore
    widened by √(V_exact / V_mesh), which makes the mesh volume exact while keeping the height.
    Without ``center_s`` it is the axisymmetric :class:`capytaine.RotationSymmetricMesh` at the origin,
    which Capytaine solves 4–10× faster; with it, a plain mesh (``RotationSymmetricMesh.translated``
    drops a negative y shift in Capytaine 3.0, so the merged mesh is translated instead).
    """
    mesh, merged = _auh_meshes(auh.cfg, auh.water)
    if center_s is None:
        return mesh
    return merged.translated(np.asarray(center_s, dtype=float), name="auh")


@functools.lru_cache(maxsize=8)
def _auh_meshes(auh_cfg: AUHConfig, water: WaterConfig) -> tuple[Any, Any]:
    """The AUH's axisymmetric mesh at the origin and its merged (plain) form, built once per process.

    Meshing and merging take 0.16 s, as long as a third of a multibody piece; every position translates the merged
    one (the same vertices as meshing there anew).
    """
    auh = AUH(auh_cfg, water)
    meridian = auh.meridian()
    raw = cpt.RotationSymmetricMesh.from_profile_points(meridian, n=auh.cfg.n_theta)
    widen = np.array([math.sqrt(auh.volume / raw.merged().volume), 1.0, 1.0])
    mesh = cpt.RotationSymmetricMesh.from_profile_points(meridian * widen, n=auh.cfg.n_theta, name="auh")
    return mesh, mesh.merged()


def ship_meshes(ship: Ship) -> tuple[Any, Any]:
    """Hull mesh (box without its top) and interior lid mesh (slightly below z = 0) of the ship."""
    nx, ny, nz = ship.panel_counts()
    length, beam, draft = ship.cfg.length_m, ship.cfg.beam_m, ship.cfg.draft_m
    hull = cpt.mesh_parallelepiped(size=(length, beam, draft), center=(0.0, 0.0, -0.5 * draft),
                                   resolution=(nx, ny, nz), missing_sides={"top"}, name="ship")
    lp = ship.cfg.lid_panel_size_m
    lid = horizontal_rectangle_mesh((-0.5 * length, 0.5 * length), (-0.5 * beam, 0.5 * beam),
                                    -LID_DEPTH_FRACTION * draft, max(1, math.ceil(length / lp)),
                                    max(1, math.ceil(beam / lp)), name="ship_lid")
    return hull, lid


def horizontal_rectangle_mesh(x_m: tuple[float, float], y_m: tuple[float, float], z_m: float, nx: int, ny: int,
                              name: str) -> Any:
    """Horizontal rectangle x ∈ ``x_m``, y ∈ ``y_m`` at height ``z_m`` (m), nx × ny panels, normals up (+z).

    Built from its vertices rather than with ``cpt.mesh_rectangle``, which lays its first size along y: a ship
    lid of ``size=(length, beam)`` came out turned 90° (x ∈ [−2, 2], y ∈ [−10, 10] for the 20 × 4 m ship), two
    plates sticking out from midship under the free surface.
    """
    xs, ys = np.linspace(*x_m, nx + 1), np.linspace(*y_m, ny + 1)
    xx, yy = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, float(z_m))], axis=1)
    idx = np.arange(xx.size).reshape(xx.shape)
    faces = np.stack([idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()], axis=1)
    return cpt.Mesh(vertices=vertices, faces=faces, name=name)


def mesh_sha256(mesh: Any) -> str:
    """Hash of a mesh's vertices (rounded to 1e-9 m) and faces, for provenance."""
    h = hashlib.sha256()
    h.update(np.round(np.asarray(mesh.vertices, dtype=float), 9).tobytes())
    h.update(np.asarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


def rigid_body(mesh: Any, cg: np.ndarray, mass: float, name: str, lid: Any = None) -> Any:
    """A Capytaine rigid body (six DOFs about ``cg``, m) on ``mesh`` (and an interior ``lid``)."""
    return cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=cg),
                            center_of_mass=cg, mass=mass, name=name)


def _auh_body(auh: AUH, pos_s: tuple[float, float, float]) -> Any:
    """FloatingBody of the AUH with its CG at ``pos_s`` (m, ship frame), on a plain mesh."""
    cg = np.asarray(pos_s, dtype=float)
    return rigid_body(auh_mesh(auh, tuple(cg + np.array([0.0, 0.0, auh.bg]))), cg, auh.mass, AUH_NAME)


def plain_auh_mesh(auh: AUH, z_cg: float) -> Any:
    """The AUH's mesh as a plain (not axisymmetric) mesh, its CG at (0, 0, z_cg) m."""
    return auh_mesh(auh).merged().translated((0.0, 0.0, z_cg + auh.bg), name=AUH_NAME)


def check_body(cfg: HydroConfig, z_cg: float) -> tuple[Any, Any]:
    """(body, merged mesh) of the AUH of ``cfg.auh`` (its own mesh) alone, CG at (0, 0, z_cg) m: the checks' body."""
    auh = AUH(cfg.auh, cfg.water)
    mesh = plain_auh_mesh(auh, z_cg)
    return rigid_body(mesh, np.array([0.0, 0.0, z_cg]), auh.mass, AUH_NAME), mesh


@functools.lru_cache(maxsize=4)
def multibody(auh_cfg: AUHConfig, ship_cfg: ShipConfig, water: WaterConfig, pos_s: tuple[float, float, float]
               ) -> Any:
    """AUH at ``pos_s`` + ship, built once per process and position (meshing costs ~ a quarter of a piece's solve).

    A position's frequency pieces share it; Capytaine does not modify a body it solves.
    """
    auh, ship = AUH(auh_cfg, water), Ship(ship_cfg, water)
    auh.check_position(pos_s, ship)
    return _auh_body(auh, pos_s) + _ship_body_cached(ship_cfg, water)


@functools.lru_cache(maxsize=2)
def _ship_body_cached(ship_cfg: ShipConfig, water: WaterConfig) -> Any:
    """:func:`ship_body`, built once per process (every multibody position reuses the ship's meshes)."""
    return ship_body(Ship(ship_cfg, water))


def ship_body(ship: Ship) -> Any:
    """The ship as a Capytaine rigid body with its lid (irregular frequencies)."""
    hull, lid = ship_meshes(ship)
    return rigid_body(hull, ship.center_of_mass, ship.mass, SHIP_NAME, lid)


def solve(solver: Any, problems: list[Any], n_threads: int | None) -> list[Any]:
    """Solve ``problems``; raise ``RuntimeError`` with Capytaine's reason if any of them failed.

    ``n_threads`` limits Capytaine's thread pools for these problems; ``None`` leaves them as the caller set them
    (:func:`solve_piece` limits them once per piece: Capytaine's own limit rescans the process's libraries for
    every problem, 35 ms of a 0.6 s multibody piece).
    """
    results = solver.solve_all(problems, n_threads=n_threads, progress_bar=False)
    failed = [r for r in results if type(r).__name__.startswith("Failed")]
    if failed:
        raise RuntimeError(f"Capytaine failed on {len(failed)} of {len(results)} problems "
                           f"(first: {failed[0].problem}): {failed[0].exception}")
    return list(results)


def problems(body: Any, omega: float, headings: np.ndarray, cfg: HydroConfig | WaterConfig) -> list[Any]:
    """The radiation problems of every DOF of ``body`` and a diffraction problem per heading, at ``omega``."""
    w = cfg if isinstance(cfg, WaterConfig) else cfg.water
    kw = dict(omega=float(omega), rho=w.rho_kg_m3, g=w.g_m_s2, water_depth=w.depth_m)
    rad = [cpt.RadiationProblem(body=body, radiating_dof=d, **kw) for d in body.dofs]
    dif = [cpt.DiffractionProblem(body=body, wave_direction=float(b), **kw) for b in headings]
    return rad + dif


def split_results(results: list[Any], body_name: str | None, radiating_body: str | None, n_heading: int,
           omega: float, problems: list[Any], loads: bool = True) -> dict[str, np.ndarray]:
    """Added mass, damping (6 × 6), FK and diffraction (heading × 6) on ``body_name``'s DOFs, ours."""
    rows = [capytaine_dof_name(d, body_name) for d in DOF_NAMES]
    cols = [capytaine_dof_name(d, radiating_body) for d in DOF_NAMES]
    rad = {r.radiating_dof: r for r in results[: len(results) - n_heading]}
    a = np.array([[rad[c].forces[r].real / omega**2 for c in cols] for r in rows])
    b = np.array([[rad[c].forces[r].imag / omega for c in cols] for r in rows])
    if not loads:
        return {"added_mass": a, "damping": b}
    dif_res = results[len(results) - n_heading:]
    dif = np.array([[res.forces[r] for r in rows] for res in dif_res])
    fk_all = [froude_krylov_force(pb) for pb in problems[len(problems) - n_heading:]]
    fk = np.array([[f[r] for r in rows] for f in fk_all])
    return {"added_mass": a, "damping": b, "froude_krylov": from_capytaine(fk),
            "diffraction": from_capytaine(dif)}


_SOLVERS: dict[str, Any] = {}


class _CachingEngine(DefaultMatrixEngine):
    """Capytaine's default engine, keeping two things it would otherwise build again.

    - **The ship's self-influence** (:class:`hydro.bem.blocks.KeptBlocks`): a plain mesh that ends with the panels
      named by :meth:`keep` gets its S and K assembled from blocks, the ship's taken from a cache; bit for bit the
      whole-mesh matrices.
    - **The last gradient matrix.** A forward-speed solve needs ∇Φ on the hull for every problem, and Capytaine
      3.0 rebuilds the gradient matrix (3 × panels × panels) each time although the twelve radiation problems of a
      piece share one encounter frequency: 0.37 s of a current piece's 0.43 s per problem. Kept for the same
      meshes (by identity) and parameters, the same matrix is returned.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._last_fullk: tuple[Any, Any, dict[str, Any], Any] | None = None
        self.blocks = KeptBlocks()

    def keep(self, mesh: Any) -> None:
        """Keep the self-influence blocks of ``mesh`` (a plain mesh) for meshes that end with its panels."""
        self.blocks.keep(mesh)

    def _build_matrices_with_symmetries(self, mesh1: Any, mesh2: Any, *, diagonal_term_in_double_layer: bool = True,
                                        **gf_params: Any) -> Any:
        if mesh1 is mesh2 and diagonal_term_in_double_layer and isinstance(mesh1, cpt.Mesh):  # not symmetric meshes
            built = self.blocks.assemble(self.green_function, mesh1, **gf_params)
            if built is not None:
                return built
        return super()._build_matrices_with_symmetries(
            mesh1, mesh2, diagonal_term_in_double_layer=diagonal_term_in_double_layer, **gf_params)

    def build_fullK_matrix(self, mesh1: Any, mesh2: Any, **gf_params: Any) -> Any:  # noqa: N802 (Capytaine's name)
        hit = self._last_fullk
        if hit is not None and hit[0] is mesh1 and hit[1] is mesh2 and hit[2] == gf_params:
            return hit[3]
        fullk = super().build_fullK_matrix(mesh1, mesh2, **gf_params)
        self._last_fullk = (mesh1, mesh2, dict(gf_params), fullk)
        return fullk


def clear_solvers() -> None:
    """Forget this process's solvers, with the matrices, LUs and ship blocks their engines keep (for timings)."""
    _SOLVERS.clear()


def solver_for(method: str) -> Any:
    """One BEM solver per formulation and process (its engine and Green-function tables are reused)."""
    if method not in _SOLVERS:
        gf = cpt.Delhommeau(floating_point_precision=GREEN_FUNCTION_PRECISION[method])
        _SOLVERS[method] = cpt.BEMSolver(method=method, engine=_CachingEngine(green_function=gf))
    return _SOLVERS[method]


def run_piece(piece: Piece, cfg: HydroConfig, n_threads: int | None = 1) -> dict[str, np.ndarray]:
    """Solve one piece with Capytaine; return its arrays in our conventions (no frequency axis).

    ``n_threads``: Capytaine's threads per problem (``None``: as the caller set them, see :func:`solve`).
    """
    task = piece.task
    solver = solver_for(solver_method(task.kind))
    headings = cfg.all_headings_rad
    if task.kind == "ship":
        w = float(cfg.frequencies.omegas[task.index[0]])
        body = ship_body(Ship(cfg.ship, cfg.water))
        pbs = problems(body, w, headings, cfg)
        res = solve(solver, pbs, n_threads)
        d = split_results(res, None, None, len(headings), w, pbs)
        d.update(_far_field(solver, res, cfg))
        return d
    if piece.part is None:
        raise ValueError(f"piece.part = None for a {task.kind!r} task; allowed: a frequency index")
    if task.kind in ("near", "inflow"):  # every multibody mesh ends with the ship's panels
        solver.engine.keep(_ship_body_cached(cfg.ship, cfg.water).mesh_including_lid)
    if task.kind == "inflow":
        return _inflow(task, piece.part, cfg, solver, n_threads)
    if task.kind == "alone":
        return _alone_piece(task, piece.part, cfg, n_threads)
    w = float(cfg.frequencies.omegas[piece.part])
    if task.kind == "alone_near":  # the reference for the ship's increment: the multibody's AUH mesh
        z = cfg.near_grid.z_m[task.index[0]]
        body = alone_body_cached(cfg.auh, cfg.water, z)
        pbs = problems(body, w, np.array([0.0]), cfg)
        res = solve(solver, pbs, n_threads)
        d = split_results(res, None, None, 1, w, pbs)
        out = {k: (v[0] if k in ("froude_krylov", "diffraction") else v) for k, v in d.items()}
        q = _drift_forms(solver, res, pbs, None, cfg, (0.0, 0.0, z))  # (6, 6, 6): wave, then the AUH's motions
        out.update(drift_ww=np.real(q[:, 0, 0]), drift_wr=q[:, 0, 1:], drift_rr=q[:, 1:, 1:])
        return out
    if task.kind == "alone_increment":  # the small-body model of the ship's increment is calibrated on this mesh
        body = alone_body_cached(cfg.auh, cfg.water, cfg.alone_z_m[task.index[0]])
        pbs = problems(body, w, np.array([0.0]), cfg)
        d = split_results(solve(solver, pbs, n_threads), None, None, 1, w, pbs)
        return {"added_mass": d["added_mass"], "froude_krylov": d["froude_krylov"][0],
                "diffraction": d["diffraction"][0]}
    if task.kind == "near":
        i, j, k = task.index
        ng = cfg.near_grid
        pos = (ng.x_m[i], ng.y_m[j], ng.z_m[k])
        body = multibody(cfg.auh, cfg.ship, cfg.water, pos)
        pbs = problems(body, w, headings, cfg)
        res = solve(solver, pbs, n_threads)
        own = split_results(res, AUH_NAME, AUH_NAME, len(headings), w, pbs)
        cross = split_results(res, AUH_NAME, SHIP_NAME, len(headings), w, pbs, loads=False)
        out = {"added_mass": own["added_mass"], "damping": own["damping"],
               "coupling_added_mass": cross["added_mass"], "coupling_damping": cross["damping"],
               "froude_krylov": own["froude_krylov"], "diffraction": own["diffraction"]}
        out.update(near_drift(solver, res, pbs, cfg, pos))
        return out
    raise ValueError(f"task.kind = {task.kind!r}; allowed: {sorted(TASK_VERSIONS)}")


def _alone_piece(task: Task, part: int, cfg: HydroConfig, n_threads: int | None) -> dict[str, np.ndarray]:
    """The AUH alone on its fine axisymmetric mesh at one frequency of :attr:`HydroConfig.alone_omegas`, or A∞.

    In the database's band it also gives the drift forms for two wave directions, from a second (source)
    solve: the wave from heading 0 against waves from every Δ = m·2π/n_azimuth (the turned heading-0 flow).
    """
    am = cfg.alone_mesh
    auh_cfg = dataclasses.replace(cfg.auh, n_profile=am.n_profile, n_theta=am.n_theta)
    z = cfg.alone_z_m[task.index[0]]
    body = alone_body_cached(auh_cfg, cfg.water, z)
    omegas = cfg.alone_omegas
    w_ = cfg.water
    if part == len(omegas):  # infinite frequency: the free surface acts as φ = 0
        pbs = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=np.inf, rho=w_.rho_kg_m3, g=w_.g_m_s2,
                                    water_depth=w_.depth_m) for d in body.dofs]
        res = solve(solver_for("direct"), pbs, n_threads)
        names = [capytaine_dof_name(d) for d in DOF_NAMES]
        rad = {r.radiating_dof: r for r in res}
        return {"added_mass_inf": np.array([[rad[c].added_mass[r] for c in names] for r in names])}
    w = float(omegas[part])
    pbs = problems(body, w, np.array([0.0]), cfg)
    d = split_results(solve(solver_for("direct"), pbs, n_threads), None, None, 1, w, pbs)
    out = {k: (v[0] if k in ("froude_krylov", "diffraction") else v) for k, v in d.items()}
    if part < cfg.frequencies.count:
        src_solver = solver_for(DRIFT_METHOD)
        res = solve(src_solver, pbs, n_threads)
        cs = config_control_surface(cfg, (0.0, 0.0, z), near_ship=False)
        vel = surface_velocity(src_solver, res, pbs, cs.points)
        wave, motions = vel[-1], _auh_motion_fields(vel, res, None)
        dr = cfg.drift
        turned = np.stack([rotated_fields(wave, dr.n_polar, dr.n_azimuth, m) for m in range(dr.n_azimuth)])
        rho, cg = w_.rho_kg_m3, np.array([0.0, 0.0, z])
        out["drift_ww_delta"] = surface_qtf(wave[None], cs, cg, rho, right=turned)[:, 0, :].T  # (Δ, 6)
        out["drift_wr"] = surface_qtf(wave[None], cs, cg, rho, right=motions)[:, 0, :]  # (6, 5)
        out["drift_rr"] = surface_qtf(motions, cs, cg, rho)  # (6, 5, 5)
    return out


def surface_velocity(solver: Any, results: list[Any], problems: list[Any], points: np.ndarray) -> np.ndarray:
    """Total first-order velocity (results, points, 3) at ``points``, ours.

    The source distribution's field, plus the incident wave's for a diffraction problem.
    """
    vel = field_velocity(solver, results, points)  # (points, results, 3), ours
    for j, pb in enumerate(problems):
        if isinstance(pb, cpt.DiffractionProblem):
            vel[:, j] += from_capytaine(airy_waves_velocity(points, pb))
    return np.transpose(vel, (1, 0, 2))


_MERGED: dict[int, Any] = {}


def _velocity_matrix(solver: Any, result: Any, points: np.ndarray) -> Any:
    """∇G (3, points, panels) of the solved body's sources at field points (Capytaine's ``build_fullK_matrix``).

    Called on the Green function directly with the body's mesh merged once per process: the engine merges it
    into a fresh copy on every call, whose panel geometry Capytaine 3.0 then recomputes face by face in Python
    (0.39 s of the 0.57 s a multibody piece's call took).
    """
    mesh = result.body.mesh_including_lid
    merged = _MERGED.get(id(mesh))
    if merged is None or merged[0] is not mesh:
        merged = (mesh, mesh if isinstance(mesh, cpt.Mesh) else mesh.merged())
        if len(_MERGED) > 64:
            _MERGED.clear()
        _MERGED[id(mesh)] = merged
    _, grad = solver.engine.green_function.evaluate(
        points, merged[1], free_surface=result.free_surface, water_depth=result.water_depth,
        wavenumber=result.encounter_wavenumber, adjoint_double_layer=True, early_dot_product=False,
        diagonal_term_in_double_layer=True)
    return grad


def _auh_motion_fields(vel: np.ndarray, results: list[Any], body_name: str | None) -> np.ndarray:
    """The AUH's radiation flows (surge … pitch) among the rows of ``vel`` (per unit motion), shape (5, n, 3)."""
    index = {r.radiating_dof: i for i, r in enumerate(results) if hasattr(r, "radiating_dof")}
    return np.stack([vel[index[capytaine_dof_name(d, body_name)]] for d in DOF_NAMES[:MOTIONS]])


def _drift_forms(solver: Any, results: list[Any], problems: list[Any], body_name: str | None, cfg: HydroConfig,
                 cg_s: tuple[float, float, float]) -> np.ndarray:
    """Drift form (6, 6, 6) of an AUH-alone solve at heading 0 over (wave, surge … pitch)."""
    cs = config_control_surface(cfg, cg_s, near_ship=False)
    vel = surface_velocity(solver, results, problems, cs.points)
    basis = np.concatenate([vel[-1:], _auh_motion_fields(vel, results, body_name)])
    return surface_qtf(basis, cs, np.asarray(cg_s, dtype=float), cfg.water.rho_kg_m3)


def near_drift(solver: Any, results: list[Any], problems: list[Any], cfg: HydroConfig,
                pos: tuple[float, float, float]) -> dict[str, np.ndarray]:
    """Drift-form blocks of a multibody piece over its waves, the ship's radiation and the AUH's.

    The basis: W_h, the incident plus scattered (by both bodies) wave per heading with its phase at the ship
    frame's origin; S, the ship's radiation per unit ship motion; A, the AUH's (surge … pitch). The ship's RAO,
    known only once the ship pieces are done, combines W and S when the database is assembled.
    """
    cs = config_control_surface(cfg, pos, near_ship=True)
    vel = surface_velocity(solver, results, problems, cs.points)
    nh = len(cfg.all_headings_rad)
    index = {r.radiating_dof: i for i, r in enumerate(results) if hasattr(r, "radiating_dof")}
    ship = np.stack([vel[index[capytaine_dof_name(d, SHIP_NAME)]] for d in DOF_NAMES])
    basis = np.concatenate([vel[-nh:], ship, _auh_motion_fields(vel, results, AUH_NAME)])
    q = surface_qtf(basis, cs, np.asarray(pos, dtype=float), cfg.water.rho_kg_m3)  # (6, nh + 11, nh + 11)
    hs, ss, aa = slice(0, nh), slice(nh, nh + 6), slice(nh + 6, nh + 6 + MOTIONS)
    diag = np.arange(nh)
    return {"drift_ww": np.real(q[:, diag, diag]).T, "drift_ws": np.transpose(q[:, hs, ss], (1, 0, 2)),
            "drift_wa": np.transpose(q[:, hs, aa], (1, 0, 2)), "drift_ss": q[:, ss, ss], "drift_sa": q[:, ss, aa],
            "drift_aa": q[:, aa, aa]}


def run_task(task: Task, cfg: HydroConfig, n_threads: int = 1) -> dict[str, np.ndarray]:
    """Solve a whole task (all its pieces, here) and return its arrays in our conventions."""
    return merge_pieces(task, [run_piece(p, cfg, n_threads) for p in pieces_of(task, cfg)])


@functools.lru_cache(maxsize=4)
def alone_body_cached(auh_cfg: AUHConfig, water: WaterConfig, z_cg: float) -> Any:
    """:func:`alone_body`, built once per process and depth (the fine mesh's meshing outweighs its solve)."""
    return alone_body(AUH(auh_cfg, water), z_cg)


def alone_body(auh: AUH, z_cg: float) -> Any:
    """The AUH alone with its CG at (0, 0, z_cg), on the (faster) axisymmetric mesh."""
    mesh = auh_mesh(auh).translated((0.0, 0.0, z_cg + auh.bg))
    return rigid_body(mesh, np.array([0.0, 0.0, z_cg]), auh.mass, AUH_NAME)


def far_field_drift(cfg: HydroConfig, z_cg: float, omega: float, heading: float, rao: np.ndarray) -> np.ndarray:
    """Capytaine's far-field (Maruo–Newman, Kochin-function) mean drift: (F_x, F_y, M_z) per m² of wave amplitude.

    The AUH of ``cfg.auh`` alone, CG at (0, 0, z_cg) m, moving on ``rao`` ((6,) ours, phase at the CG; zero for a
    fixed AUH); M_z about its vertical axis. An independent implementation (Capytaine's), from the momentum flux at
    infinity, against which the control surface is checked.
    """
    import xarray as xr
    from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force

    body, _ = check_body(cfg, z_cg)
    names = [capytaine_dof_name(dd) for dd in DOF_NAMES]
    w = cfg.water
    theta = np.linspace(-0.5, 2 * np.pi + 0.5, 721)  # Capytaine asks the headings strictly inside the range
    beta = float(np.mod(heading, 2 * np.pi))
    ds = xr.Dataset(coords={"omega": [omega], "wave_direction": [beta], "theta": theta, "radiating_dof": names,
                            "rho": w.rho_kg_m3, "g": w.g_m_s2, "water_depth": w.depth_m})
    data = solver_for("indirect").fill_dataset(ds, body, hydrostatics=False, progress_bar=False)
    x = xr.DataArray(np.asarray(from_capytaine(rao), dtype=complex).reshape(1, 1, 6),
                     dims=["omega", "wave_direction", "radiating_dof"],
                     coords={"omega": [omega], "wave_direction": [beta], "radiating_dof": names})
    ff = far_field_mean_drift_force(x, data)
    return np.array([float(np.real(ff[v].values.ravel()[0]))
                     for v in ("drift_force_surge", "drift_force_sway", "drift_force_yaw")])


def _inflow(task: Task, part: int, cfg: HydroConfig, solver: Any, n_threads: int | None) -> dict[str, np.ndarray]:
    """AUH + ship in a current at inflow frequency ``part``: 12 × 12 coefficients at the encounter frequency.

    Arrays are per heading (heading, ...); :func:`merge_pieces` stacks the frequencies as axis 1.
    """
    i, j = task.index
    speed = kn2ms(cfg.inflow_speeds_kn[i])
    pos = cfg.inflow_positions_m[j]
    body = multibody(cfg.auh, cfg.ship, cfg.water, tuple(pos))
    names = [capytaine_dof_name(d, b) for b in (AUH_NAME, SHIP_NAME) for d in DOF_NAMES]
    w_ = cfg.water
    w = float(cfg.inflow_frequencies.omegas[part])
    rows: dict[str, list[Any]] = {"added_mass": [], "damping": [], "froude_krylov": [], "diffraction": [],
                                  "encounter_omega": []}
    for hdeg in cfg.inflow_headings_deg:
        kw = dict(omega=w, rho=w_.rho_kg_m3, g=w_.g_m_s2, water_depth=w_.depth_m, forward_speed=speed,
                  wave_direction=math.radians(hdeg))
        pbs = [cpt.RadiationProblem(body=body, radiating_dof=d, **kw) for d in names]
        pbs.append(cpt.DiffractionProblem(body=body, **kw))
        res = solve(solver, pbs, n_threads)
        we = float(res[0].encounter_omega)
        rows["added_mass"].append([[res[c].forces[r].real / we**2 for c in range(12)] for r in names])
        rows["damping"].append([[res[c].forces[r].imag / we for c in range(12)] for r in names])
        rows["diffraction"].append(from_capytaine(np.array([res[-1].forces[r] for r in names])))
        fk = froude_krylov_force(pbs[-1])
        rows["froude_krylov"].append(from_capytaine(np.array([fk[r] for r in names])))
        rows["encounter_omega"].append(we)
    return {k: np.array(v) for k, v in rows.items()}  # (heading, ...)


def field_velocity(solver: Any, results: list[Any], points: np.ndarray) -> np.ndarray:
    """Velocity (points, results, 3) at ``points`` of the source distributions of one body's solved problems, ours.

    The field of the body's waves alone: the incident wave of a diffraction problem is not added.
    """
    sources = np.stack([r.sources for r in results], axis=1)  # (panels, results)
    grad = _velocity_matrix(solver, results[0], points)
    return np.asarray(from_capytaine(np.stack([grad[c] @ sources for c in range(3)], axis=-1)))


def _far_field(solver: Any, results: list[Any], cfg: HydroConfig) -> dict[str, np.ndarray]:
    """Local flow of the ship's radiated (per DOF) and scattered (per heading) waves at the field points.

    Returns ``far_velocity`` (points, 6 + headings, 3) on the far grid (its y ≤ 0 half), and ``near_velocity``,
    ``near_strain`` (points, 6 + headings, 2) on the fine flow grid over the multibody grid: the velocity u and
    ∂u_z/∂x, ∂u_z/∂y (= φ_xz, φ_yz), per unit ship motion or wave amplitude, ours. Far out the flow is waves
    alone, whose strain follows from the velocity (φ_xz = k_v u_x, :func:`hydro.bem.farfield.wave_strain`), so it is
    not stored there; beside the hull the local, non-wave flow is not, and it is.
    """
    out = {"far_velocity": field_velocity(solver, results, far_points_half(cfg))}
    pts = near_flow_points(cfg)
    n = len(pts)
    dx, dy = np.array([FIELD_STEP_M, 0.0, 0.0]), np.array([0.0, FIELD_STEP_M, 0.0])
    vel = field_velocity(solver, results, np.concatenate([pts, pts + dx, pts - dx, pts + dy, pts - dy]))
    out["near_velocity"] = vel[:n]
    out["near_strain"] = np.stack([(vel[n:2 * n, :, 2] - vel[2 * n:3 * n, :, 2]) / (2 * FIELD_STEP_M),
                                   (vel[3 * n:4 * n, :, 2] - vel[4 * n:, :, 2]) / (2 * FIELD_STEP_M)], axis=-1)
    return out


def mesh_provenance(cfg: HydroConfig) -> dict[str, Any]:
    """Panel counts and hashes of the meshes a build uses."""
    auh, ship = AUH(cfg.auh, cfg.water), Ship(cfg.ship, cfg.water)
    am = auh_mesh(auh).merged()
    amesh = cfg.alone_mesh
    fine = auh_mesh(AUH(dataclasses.replace(cfg.auh, n_profile=amesh.n_profile, n_theta=amesh.n_theta),
                        cfg.water)).merged()
    hull, lid = ship_meshes(ship)
    return {"auh_panels": int(am.nb_faces), "auh_mesh_sha256": mesh_sha256(am),
            "auh_alone_panels": int(fine.nb_faces), "auh_alone_mesh_sha256": mesh_sha256(fine),
            "ship_panels": int(hull.nb_faces), "ship_mesh_sha256": mesh_sha256(hull),
            "ship_lid_panels": int(lid.nb_faces), "ship_lid_sha256": mesh_sha256(lid),
            "auh_mesh_volume_m3": float(am.volume), "capytaine_version": capytaine_version()}


def solve_piece(piece: Piece, cfg: HydroConfig, n_threads: int = 1) -> dict[str, np.ndarray]:
    """One piece with ``n_threads`` BLAS/OpenMP threads, its wall time in ``task_seconds`` (a worker's job)."""
    from threadpoolctl import threadpool_limits

    t0 = time.perf_counter()
    with threadpool_limits(limits=n_threads):
        arrays = run_piece(piece, cfg, n_threads=None)
    arrays["task_seconds"] = np.array(time.perf_counter() - t0)
    return arrays


def solve_item(item: tuple[Piece, HydroConfig, int]) -> dict[str, np.ndarray]:
    """:func:`solve_piece` of a (piece, config, threads) item (a pool's job)."""
    return solve_piece(*item)


def run_tasks(cfg: HydroConfig, cache_root: Path, n_jobs: int = 2, progress: bool = True, backend: str = "local",
              address: str | None = None, max_retries: int = 2,
              solve: Callable[[tuple[Piece, HydroConfig, int]], dict[str, np.ndarray]] | None = None,
              ) -> tuple[Path, dict[str, float]]:
    """:func:`hydro.bem.tasks.run_tasks` with Capytaine as the solver (``solve``: another, e.g. a test's faults)."""
    return tasks.run_tasks(cfg, cache_root, n_jobs, progress, backend, address, max_retries,
                           solve=solve or solve_item)
