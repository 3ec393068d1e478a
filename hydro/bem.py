"""Build the hydrodynamic database with Capytaine (the only module that imports it).

Work is split into tasks — the AUH alone at each depth, the ship alone at each frequency (with its
scattered and radiated field at the far-grid points), and the AUH + ship multibody at each near-grid
position — and tasks into pieces, one frequency each (:class:`Piece`). Every piece is cached on disk as it
finishes, so an interrupted build resumes where it stopped. Pieces run in local processes or as Ray tasks
(:mod:`hydro.distributed`) with a progress bar; the database file is assembled from the cache and written
atomically by :func:`hydro.dbfile.write_database`.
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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

os.environ.setdefault("CAPYTAINE_CACHE_DIR", str(Path.cwd() / ".cache" / "capytaine"))
import capytaine as cpt  # noqa: E402
from capytaine.bem.airy_waves import froude_krylov_force  # noqa: E402

from hydro.bodies import AUH, Ship  # noqa: E402
from hydro.config import AUHConfig, HydroConfig, ShipConfig, WaterConfig  # noqa: E402
from hydro.constants import DOF_NAMES  # noqa: E402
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
    meridian = auh.meridian()
    raw = cpt.RotationSymmetricMesh.from_profile_points(meridian, n=auh.cfg.n_theta)
    widen = np.array([math.sqrt(auh.volume / raw.merged().volume), 1.0, 1.0])
    mesh = cpt.RotationSymmetricMesh.from_profile_points(meridian * widen, n=auh.cfg.n_theta, name="auh")
    if center_s is None:
        return mesh
    return mesh.merged().translated(np.asarray(center_s, dtype=float), name="auh")


def ship_meshes(ship: Ship) -> tuple[Any, Any]:
    """Hull mesh (box without its top) and interior lid mesh (slightly below z = 0) of the ship."""
    nx, ny, nz = ship.panel_counts()
    length, beam, draft = ship.cfg.length_m, ship.cfg.beam_m, ship.cfg.draft_m
    hull = cpt.mesh_parallelepiped(size=(length, beam, draft), center=(0.0, 0.0, -0.5 * draft),
                                   resolution=(nx, ny, nz), missing_sides={"top"}, name="ship")
    lp = ship.cfg.lid_panel_size_m
    lid = cpt.mesh_rectangle(size=(length, beam), center=(0.0, 0.0, -LID_DEPTH_FRACTION * draft),
                             resolution=(max(1, math.ceil(length / lp)), max(1, math.ceil(beam / lp))),
                             normal=(0.0, 0.0, 1.0), name="ship_lid")
    return hull, lid


def mesh_sha256(mesh: Any) -> str:
    """Hash of a mesh's vertices (rounded to 1e-9 m) and faces, for provenance."""
    h = hashlib.sha256()
    h.update(np.round(np.asarray(mesh.vertices, dtype=float), 9).tobytes())
    h.update(np.asarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


def _auh_body(auh: AUH, pos_s: tuple[float, float, float]) -> Any:
    """FloatingBody of the AUH with its CG at ``pos_s`` (m, ship frame), on a plain mesh."""
    cg = np.asarray(pos_s, dtype=float)
    mesh = auh_mesh(auh, tuple(cg + np.array([0.0, 0.0, auh.cfg.bg_m])))
    return cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=cg), center_of_mass=cg,
                            mass=auh.mass, name=AUH_NAME)


@functools.lru_cache(maxsize=4)
def _multibody(auh_cfg: AUHConfig, ship_cfg: ShipConfig, water: WaterConfig, pos_s: tuple[float, float, float]
               ) -> Any:
    """AUH at ``pos_s`` + ship, built once per process and position (meshing costs ~ a quarter of a piece's solve).

    A position's frequency pieces share it; Capytaine does not modify a body it solves.
    """
    auh, ship = AUH(auh_cfg, water), Ship(ship_cfg, water)
    auh.check_position(pos_s, ship)
    return _auh_body(auh, pos_s) + _ship_body(ship)


def _ship_body(ship: Ship) -> Any:
    hull, lid = ship_meshes(ship)
    cg = ship.center_of_mass
    return cpt.FloatingBody(mesh=hull, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=cg),
                            center_of_mass=cg, mass=ship.mass, name=SHIP_NAME)


# ------------------------------------------------------------------------------------------------ tasks
FIELD_STEP_M = 0.25
"""Half-step (m) of the central differences giving the strain ∂u_z/∂x, ∂u_z/∂y at field points."""

TASK_VERSIONS = {"alone": 3, "alone_near": 1, "near": 3, "ship": 2, "inflow": 1}
"""Bumped for a kind of task whenever its meshing, solver settings or outputs change."""


@dataclass(frozen=True)
class Task:
    """One cached unit of work."""

    kind: str  # "alone", "alone_near", "near", "ship" or "inflow"
    index: tuple[int, ...]

    def inputs(self, cfg: HydroConfig) -> dict[str, Any]:
        """Everything this task's result depends on (its cache key is the hash of it)."""
        d = cfg.to_dict()
        common = {"kind": self.kind, "version": TASK_VERSIONS[self.kind], "water": d["water"],
                  "frequencies": d["frequencies"], "method": solver_method(self.kind),
                  "field_step_m": FIELD_STEP_M, "capytaine": cpt.__version__}
        if self.kind == "alone":
            return {**common, "auh": d["auh"], "alone_mesh": d["alone_mesh"], "z_m": cfg.alone_z_m[self.index[0]]}
        if self.kind == "alone_near":
            return {**common, "auh": d["auh"], "z_m": cfg.near_grid.z_m[self.index[0]]}
        if self.kind == "near":
            ng = cfg.near_grid
            i, j, k = self.index
            return {**common, "auh": d["auh"], "ship": d["ship"], "headings_deg": d["headings_deg"],
                    "position_m": [ng.x_m[i], ng.y_m[j], ng.z_m[k]]}
        if self.kind == "ship":
            return {**common, "ship": d["ship"], "headings_deg": d["headings_deg"], "far_grid": d["far_grid"],
                    "omega_index": self.index[0]}
        if self.kind == "inflow":
            i, j = self.index
            return {**common, "frequencies": d["inflow_frequencies"], "auh": d["auh"], "ship": d["ship"],
                    "speed_kn": cfg.inflow_speeds_kn[i],
                    "position_m": list(cfg.inflow_positions_m[j]), "headings_deg": d["inflow_headings_deg"]}
        raise ValueError(f"task.kind = {self.kind!r}; allowed: 'alone', 'alone_near', 'near', 'ship', 'inflow'")

    def key(self, cfg: HydroConfig) -> str:
        """File stem of the task's cache entry: its kind and a hash of its inputs.

        Not its index, which shifts when a grid gains a point.
        """
        import json

        h = hashlib.sha256(json.dumps(self.inputs(cfg), sort_keys=True).encode()).hexdigest()[:20]
        return f"{self.kind}_{h}"

    @property
    def name(self) -> str:
        """Short label (kind and index), as a build's assembly refers to it."""
        return f"{self.kind}_" + "_".join(str(i) for i in self.index)


def solver_method(kind: str) -> str:
    """Capytaine formulation of a kind of task (part of its cache key)."""
    return "indirect" if kind in ("ship", "inflow") else "direct"


def plan_tasks(cfg: HydroConfig) -> list[Task]:
    """All tasks of a build, the slow multibody ones first so that both workers stay busy."""
    ng = cfg.near_grid
    near = [Task("near", (i, j, k)) for i in range(len(ng.x_m)) for j in range(len(ng.y_m))
            for k in range(len(ng.z_m))]
    ships = [Task("ship", (i,)) for i in range(cfg.frequencies.count)]
    alone = [Task("alone", (i,)) for i in range(len(cfg.alone_z_m))]
    alone += [Task("alone_near", (i,)) for i in range(len(cfg.near_grid.z_m))]
    inflow = [Task("inflow", (i, j)) for i in range(len(cfg.inflow_speeds_kn))
              for j in range(len(cfg.inflow_positions_m))]
    return near + inflow + ships + alone


def far_points_half(cfg: HydroConfig) -> np.ndarray:
    """Far-grid field points with y ≤ 0 (the rest follows by symmetry), shape (nx·ny_half, 3), m."""
    ax = cfg.far_grid.axis_m
    ay = ax[ax <= 0.0]
    xx, yy = np.meshgrid(ax, ay, indexing="ij")
    return np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, cfg.far_grid.z_m)], axis=1)


def _solve(solver: Any, problems: list[Any], n_threads: int) -> list[Any]:
    """Solve ``problems``; raise ``RuntimeError`` with Capytaine's reason if any of them failed."""
    results = solver.solve_all(problems, n_threads=n_threads, progress_bar=False)
    failed = [r for r in results if type(r).__name__.startswith("Failed")]
    if failed:
        raise RuntimeError(f"Capytaine failed on {len(failed)} of {len(results)} problems "
                           f"(first: {failed[0].problem}): {failed[0].exception}")
    return list(results)


def _problems(body: Any, omega: float, headings: np.ndarray, cfg: HydroConfig | WaterConfig) -> list[Any]:
    w = cfg if isinstance(cfg, WaterConfig) else cfg.water
    kw = dict(omega=float(omega), rho=w.rho_kg_m3, g=w.g_m_s2, water_depth=w.depth_m)
    rad = [cpt.RadiationProblem(body=body, radiating_dof=d, **kw) for d in body.dofs]
    dif = [cpt.DiffractionProblem(body=body, wave_direction=float(b), **kw) for b in headings]
    return rad + dif


def _split(results: list[Any], body_name: str | None, radiating_body: str | None, n_heading: int,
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


@dataclass(frozen=True)
class Piece:
    """One unit of distributed work: a task at one frequency (``part``), or a whole task (``part = None``).

    The multibody, AUH-alone and inflow tasks split by frequency (a position × frequency piece is one
    Capytaine solve of all its radiation and diffraction problems); the ship-alone task is already one
    frequency. Each piece is cached on its own, so a lost worker loses one solve at most.
    """

    task: Task
    part: int | None

    def key(self, cfg: HydroConfig) -> str:
        """File stem of the piece's cache entry (the task's key and the frequency index)."""
        k = self.task.key(cfg)
        return k if self.part is None else f"{k}_w{self.part:03d}"

    @property
    def name(self) -> str:
        """Short label: the task's and the frequency index."""
        return self.task.name if self.part is None else f"{self.task.name}@w{self.part}"


def pieces_of(task: Task, cfg: HydroConfig) -> list[Piece]:
    """The pieces of ``task``, in frequency order."""
    if task.kind == "ship":
        return [Piece(task, None)]
    n = cfg.inflow_frequencies.count if task.kind == "inflow" else cfg.frequencies.count
    return [Piece(task, k) for k in range(n)]


def plan_pieces(cfg: HydroConfig) -> list[Piece]:
    """Every piece of a build, task by task in :func:`plan_tasks` order."""
    return [p for t in plan_tasks(cfg) for p in pieces_of(t, cfg)]


def merge_pieces(task: Task, parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """A task's arrays from its pieces' (stacked along frequency; ``task_seconds`` summed)."""
    secs = float(sum(float(p.get("task_seconds", 0.0)) for p in parts))
    if task.kind == "ship":
        out = dict(parts[0])
    else:
        axis = 1 if task.kind == "inflow" else 0  # inflow arrays are (heading, ω, ...)
        out = {k: np.stack([p[k] for p in parts], axis=axis) for k in parts[0] if k != "task_seconds"}
    out["task_seconds"] = np.array(secs)
    return out


_SOLVERS: dict[str, Any] = {}


def _solver(kind: str) -> Any:
    """One BEM solver per formulation and process (its engine and Green-function tables are reused)."""
    method = solver_method(kind)
    if method not in _SOLVERS:
        _SOLVERS[method] = cpt.BEMSolver(method=method)
    return _SOLVERS[method]


def run_piece(piece: Piece, cfg: HydroConfig, n_threads: int = 1) -> dict[str, np.ndarray]:
    """Solve one piece with Capytaine; return its arrays in our conventions (no frequency axis)."""
    task = piece.task
    # The direct (potential) formulation is the more accurate on coarse meshes (a deep sphere's added mass on
    # 24 × 48 panels: +0.4 % against +3.5 % for the source formulation, tests/hydro/test_bem_analytic.py); the
    # ship-alone solve needs the source strengths for its field points and Capytaine solves forward speed
    # (the inflow tasks) only with sources, so these two keep the indirect one.
    solver = _solver(task.kind)
    headings = cfg.all_headings_rad
    if task.kind == "ship":
        w = float(cfg.frequencies.omegas[task.index[0]])
        body = _ship_body(Ship(cfg.ship, cfg.water))
        pbs = _problems(body, w, headings, cfg)
        res = _solve(solver, pbs, n_threads)
        d = _split(res, None, None, len(headings), w, pbs)
        d.update(_far_field(solver, res, cfg))
        return d
    if piece.part is None:
        raise ValueError(f"piece.part = None for a {task.kind!r} task; allowed: a frequency index")
    if task.kind == "inflow":
        return _inflow(task, piece.part, cfg, solver, n_threads)
    w = float(cfg.frequencies.omegas[piece.part])
    if task.kind in ("alone", "alone_near"):
        if task.kind == "alone":  # the AUH's own coefficients: the fine axisymmetric mesh
            am = cfg.alone_mesh
            auh_cfg = dataclasses.replace(cfg.auh, n_profile=am.n_profile, n_theta=am.n_theta)
            z = cfg.alone_z_m[task.index[0]]
        else:  # the reference for the ship's increment: the multibody's AUH mesh
            auh_cfg, z = cfg.auh, cfg.near_grid.z_m[task.index[0]]
        body = _alone_body_cached(auh_cfg, cfg.water, z)
        pbs = _problems(body, w, np.array([0.0]), cfg)
        d = _split(_solve(solver, pbs, n_threads), None, None, 1, w, pbs)
        return {k: (v[0] if k in ("froude_krylov", "diffraction") else v) for k, v in d.items()}
    if task.kind == "near":
        i, j, k = task.index
        ng = cfg.near_grid
        pos = (ng.x_m[i], ng.y_m[j], ng.z_m[k])
        body = _multibody(cfg.auh, cfg.ship, cfg.water, pos)
        pbs = _problems(body, w, headings, cfg)
        res = _solve(solver, pbs, n_threads)
        own = _split(res, AUH_NAME, AUH_NAME, len(headings), w, pbs)
        cross = _split(res, AUH_NAME, SHIP_NAME, len(headings), w, pbs, loads=False)
        return {"added_mass": own["added_mass"], "damping": own["damping"],
                "coupling_added_mass": cross["added_mass"], "coupling_damping": cross["damping"],
                "froude_krylov": own["froude_krylov"], "diffraction": own["diffraction"]}
    raise ValueError(f"task.kind = {task.kind!r}; allowed: 'alone', 'alone_near', 'near', 'ship', 'inflow'")


def run_task(task: Task, cfg: HydroConfig, n_threads: int = 1) -> dict[str, np.ndarray]:
    """Solve a whole task (all its pieces, here) and return its arrays in our conventions."""
    return merge_pieces(task, [run_piece(p, cfg, n_threads) for p in pieces_of(task, cfg)])


@functools.lru_cache(maxsize=4)
def _alone_body_cached(auh_cfg: AUHConfig, water: WaterConfig, z_cg: float) -> Any:
    """:func:`_alone_body`, built once per process and depth (the fine mesh's meshing outweighs its solve)."""
    return _alone_body(AUH(auh_cfg, water), z_cg)


def _alone_body(auh: AUH, z_cg: float) -> Any:
    """The AUH alone with its CG at (0, 0, z_cg), on the (faster) axisymmetric mesh."""
    cg = np.array([0.0, 0.0, z_cg])
    mesh = auh_mesh(auh).translated((0.0, 0.0, z_cg + auh.cfg.bg_m))
    return cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=cg), center_of_mass=cg,
                            mass=auh.mass, name=AUH_NAME)


def capytaine_version() -> str:
    """The Capytaine version (for provenance: other modules do not import Capytaine)."""
    return str(cpt.__version__)


def solve_auh_alone(auh_cfg: AUHConfig, water: WaterConfig, z_cg: float, omegas: np.ndarray,
                    headings_rad: np.ndarray, n_threads: int = 1, progress: bool = False) -> dict[str, np.ndarray]:
    """The AUH alone (no ship), CG at (0, 0, ``z_cg``), on its axisymmetric mesh: a small experiment's BEM.

    Used for cases such as the reference study's wave flume (finite depth, no host ship).

    Returns
    -------
    dict
        ``added_mass``, ``damping`` (n_omega, 6, 6) about the CG, ``froude_krylov``, ``diffraction``
        (n_omega, n_heading, 6) per m of wave amplitude, phase at the CG, our e^{+iωt} convention.
    """
    from tqdm.auto import tqdm

    auh = AUH(auh_cfg, water)
    body = _alone_body(auh, z_cg)
    solver = cpt.BEMSolver(method=solver_method("alone"))
    headings = np.asarray(headings_rad, dtype=float)
    out: dict[str, list[np.ndarray]] = {}
    for w in tqdm(np.asarray(omegas, dtype=float), desc="BEM (AUH alone)", disable=not progress):
        pbs = _problems(body, float(w), headings, water)
        d = _split(_solve(solver, pbs, n_threads), None, None, len(headings), float(w), pbs)
        for k, v in d.items():
            out.setdefault(k, []).append(v)
    return {k: np.stack(v) for k, v in out.items()}


def _inflow(task: Task, part: int, cfg: HydroConfig, solver: Any, n_threads: int) -> dict[str, np.ndarray]:
    """AUH + ship in a current at inflow frequency ``part``: 12 × 12 coefficients at the encounter frequency.

    Arrays are per heading (heading, ...); :func:`merge_pieces` stacks the frequencies as axis 1.
    """
    from hydro.constants import kn2ms

    i, j = task.index
    speed = kn2ms(cfg.inflow_speeds_kn[i])
    pos = cfg.inflow_positions_m[j]
    body = _multibody(cfg.auh, cfg.ship, cfg.water, tuple(pos))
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
        res = _solve(solver, pbs, n_threads)
        we = float(res[0].encounter_omega)
        rows["added_mass"].append([[res[c].forces[r].real / we**2 for c in range(12)] for r in names])
        rows["damping"].append([[res[c].forces[r].imag / we for c in range(12)] for r in names])
        rows["diffraction"].append(from_capytaine(np.array([res[-1].forces[r] for r in names])))
        fk = froude_krylov_force(pbs[-1])
        rows["froude_krylov"].append(from_capytaine(np.array([fk[r] for r in names])))
        rows["encounter_omega"].append(we)
    return {k: np.array(v) for k, v in rows.items()}  # (heading, ...)


def _far_field(solver: Any, results: list[Any], cfg: HydroConfig) -> dict[str, np.ndarray]:
    """Local flow of the ship's radiated (per DOF) and scattered (per heading) waves at the far-grid points.

    Returns ``far_velocity`` (points, 6 + headings, 3) and ``far_strain`` (points, 6 + headings, 2): the
    velocity u and ∂u_z/∂x, ∂u_z/∂y (= φ_xz, φ_yz), per unit ship motion or wave amplitude, ours.
    """
    pts = far_points_half(cfg)
    n = len(pts)
    dx, dy = np.array([FIELD_STEP_M, 0.0, 0.0]), np.array([0.0, FIELD_STEP_M, 0.0])
    allpts = np.concatenate([pts, pts + dx, pts - dx, pts + dy, pts - dy])
    r0 = results[0]
    gf = dict(free_surface=r0.free_surface, water_depth=r0.water_depth, wavenumber=r0.encounter_wavenumber)
    grad = solver.engine.build_fullK_matrix(allpts, r0.body.mesh_including_lid, **gf)
    sources = np.stack([r.sources for r in results], axis=1)  # (panels, 6 radiation + headings)
    vel = from_capytaine(np.stack([grad[c] @ sources for c in range(3)], axis=-1))  # (5n, src, 3)
    u = vel[:n]
    strain = np.stack([(vel[n:2 * n, :, 2] - vel[2 * n:3 * n, :, 2]) / (2 * FIELD_STEP_M),
                       (vel[3 * n:4 * n, :, 2] - vel[4 * n:, :, 2]) / (2 * FIELD_STEP_M)], axis=-1)
    return {"far_velocity": u, "far_strain": strain}


# ------------------------------------------------------------------------------------------------ cache
def _save_atomic(path: Path, arrays: dict[str, np.ndarray]) -> None:
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **arrays)  # type: ignore[arg-type]
    os.replace(tmp, path)


def solve_piece(piece: Piece, cfg: HydroConfig, n_threads: int = 1) -> dict[str, np.ndarray]:
    """One piece with ``n_threads`` BLAS/OpenMP threads, its wall time in ``task_seconds`` (a worker's job)."""
    from threadpoolctl import threadpool_limits

    t0 = time.perf_counter()
    with threadpool_limits(limits=n_threads):
        arrays = run_piece(piece, cfg, n_threads=n_threads)
    arrays["task_seconds"] = np.array(time.perf_counter() - t0)
    return arrays


def _solve_item(item: tuple[Piece, HydroConfig, int]) -> dict[str, np.ndarray]:
    return solve_piece(*item)


def run_tasks(cfg: HydroConfig, cache_root: Path, n_jobs: int = 2, progress: bool = True, backend: str = "local",
              address: str | None = None, max_retries: int = 2,
              solve: Callable[[tuple[Piece, HydroConfig, int]], dict[str, np.ndarray]] | None = None,
              ) -> tuple[Path, dict[str, float]]:
    """Solve every piece of ``cfg`` not yet in the cache; return the cache folder and per-piece seconds.

    A piece's cache entry is named by the hash of its task's inputs (:meth:`Task.inputs`) and its frequency
    index, so changing one part of a configuration recomputes only what depends on it, and a stopped build
    resumes. Workers only solve; this process writes each result into the cache (atomically) as it arrives,
    so a cluster needs no shared file system.

    Parameters
    ----------
    cfg : HydroConfig
        The build.
    cache_root : Path
        The cache folder (created if missing).
    n_jobs : int
        Local worker processes (``backend="local"``).
    progress : bool
        Show a progress bar.
    backend : {"local", "ray"}
        ``ray``: one Ray task per piece (1 CPU each); see :mod:`hydro.distributed`.
    address : str, optional
        The Ray cluster (default ``RAY_ADDRESS``, else a private local instance).
    max_retries : int
        Retries of a failed piece (on Ray, also of one whose worker died).
    solve : callable, optional
        Solves one ``(piece, cfg, n_threads)`` item (default :func:`solve_piece`; tests inject faults here).
    """
    from tqdm.auto import tqdm

    from hydro.distributed import check_backend, map_unordered

    check_backend(backend)
    cache = cache_root
    cache.mkdir(parents=True, exist_ok=True)
    pieces = plan_pieces(cfg)
    todo = [p for p in pieces if not (cache / f"{p.key(cfg)}.npz").exists()]
    timings: dict[str, float] = {}
    n_threads = 1 if backend == "ray" else max(1, (os.cpu_count() or 2) // max(1, n_jobs))
    bar = tqdm(total=len(pieces), initial=len(pieces) - len(todo), desc=f"BEM pieces ({backend})", unit="piece",
               disable=not progress)
    results = map_unordered(solve or _solve_item, [(p, cfg, n_threads) for p in todo], backend=backend,
                            jobs=n_jobs, address=address, max_retries=max_retries, labels=[p.name for p in todo])
    for i, arrays in results:
        piece = todo[i]
        _save_atomic(cache / f"{piece.key(cfg)}.npz", arrays)
        timings[piece.name] = float(arrays.get("task_seconds", 0.0))
        bar.update(1)
        bar.set_postfix_str(piece.name)
    bar.close()
    return cache, timings


def load_task(cache: Path, task: Task, cfg: HydroConfig) -> dict[str, np.ndarray]:
    """Arrays of one finished task (its pieces merged)."""
    parts = []
    for piece in pieces_of(task, cfg):
        with np.load(cache / f"{piece.key(cfg)}.npz") as f:
            parts.append({k: f[k] for k in f.files})
    return merge_pieces(task, parts)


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
            "auh_mesh_volume_m3": float(am.volume), "capytaine_version": cpt.__version__}
