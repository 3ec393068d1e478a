"""The build's units of work: tasks and their pieces, their cache keys, and how a build solves and caches them.

A task is one cached unit (the AUH alone at a depth, the ship alone at a frequency, the multibody at a position,
the multibody in a current); a piece is a task at one frequency (:class:`Piece`), what a worker solves. The
key of a piece hashes everything its result depends on (:meth:`Task.inputs`), so a changed configuration
recomputes only what it affects. :func:`run_tasks` solves the missing pieces in local processes or as Ray tasks
(:mod:`auh_runner.distributed`) and writes each into the cache as it arrives; the solving itself is
:func:`hydro.bem.solve.run_piece` (Capytaine is imported there only).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auh_runner.distributed import check_backend, map_unordered
from hydro.atomic import atomic_path
from hydro.bem.config import HydroConfig
from hydro.bem.drift import check_control_surfaces


@functools.cache
def capytaine_version() -> str:
    """The installed Capytaine's version (for cache keys and provenance), read without importing it.

    Read once per process: ``importlib.metadata`` parses the package's metadata anew on every call (4 ms), and a
    default build asks for it twice per piece (33 s of an 81 s assembly from a full cache).
    """
    return importlib.metadata.version("capytaine")


@functools.lru_cache(maxsize=8)
def _config_dict(cfg: HydroConfig) -> dict[str, Any]:
    """``cfg.to_dict()``, once per configuration (14 s over a default build's 8 380 piece keys). Not to be mutated."""
    return cfg.to_dict()


# ------------------------------------------------------------------------------------------------ tasks
FIELD_STEP_M = 0.25
"""Half-step (m) of the central differences giving the strain ∂u_z/∂x, ∂u_z/∂y at the fine flow grid's points.

A difference across 0.5 m is the strain averaged over half the AUH's diameter, not the strain at its centre (beside
the hull they differ by up to 3 % of the strain's largest value). That is what the small-body model of the ship's
flow should take: the multibody's remainder R over it came out smoother, and the RAOs against direct solves
closer (worst error at 2.85 rad/s 8.4 % against 14.3 % with a 0.05 m step)."""

TASK_VERSIONS = {"alone": 4, "alone_near": 2, "alone_increment": 1, "near": 4, "ship": 5, "inflow": 2}
"""Bumped for a kind of task whenever its meshing, solver settings or outputs change."""


@dataclass(frozen=True)
class Task:
    """One cached unit of work."""

    kind: str  # "alone", "alone_near", "alone_increment", "near", "ship" or "inflow"
    index: tuple[int, ...]

    def inputs(self, cfg: HydroConfig) -> dict[str, Any]:
        """Everything this task's result depends on (its cache key is the hash of it)."""
        d = _config_dict(cfg)
        common = {"kind": self.kind, "version": TASK_VERSIONS[self.kind], "water": d["water"],
                  "frequencies": d["frequencies"], "method": solver_method(self.kind),
                  "green_function": GREEN_FUNCTION_PRECISION[solver_method(self.kind)],
                  "capytaine": capytaine_version()}
        if self.kind == "alone":
            return {**common, "auh": d["auh"], "alone_mesh": d["alone_mesh"], "z_m": cfg.alone_z_m[self.index[0]],
                    "alone_high_frequencies": d["alone_high_frequencies"], "drift": d["drift"],
                    "drift_method": f"{DRIFT_METHOD}/{GREEN_FUNCTION_PRECISION[DRIFT_METHOD]}"}
        if self.kind == "alone_near":
            return {**common, "auh": d["auh"], "z_m": cfg.near_grid.z_m[self.index[0]], "drift": d["drift"]}
        if self.kind == "alone_increment":
            return {**common, "auh": d["auh"], "z_m": cfg.alone_z_m[self.index[0]]}
        if self.kind == "near":
            ng = cfg.near_grid
            i, j, k = self.index
            return {**common, "auh": d["auh"], "ship": d["ship"], "headings_deg": d["headings_deg"],
                    "position_m": [ng.x_m[i], ng.y_m[j], ng.z_m[k]], "drift": d["drift"]}
        if self.kind == "ship":
            return {**common, "ship": d["ship"], "headings_deg": d["headings_deg"], "far_grid": d["far_grid"],
                    "near_flow": [*cfg.near_flow_axes, list(cfg.near_grid.z_m)], "field_step_m": FIELD_STEP_M,
                    "omega_index": self.index[0]}
        if self.kind == "inflow":
            i, j = self.index
            return {**common, "frequencies": d["inflow_frequencies"], "auh": d["auh"], "ship": d["ship"],
                    "speed_kn": cfg.inflow_speeds_kn[i],
                    "position_m": list(cfg.inflow_positions_m[j]), "headings_deg": d["inflow_headings_deg"]}
        raise ValueError(f"task.kind = {self.kind!r}; allowed: {sorted(TASK_VERSIONS)}")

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
    """Capytaine formulation of a kind of task (part of its cache key).

    The AUH's own coefficients (``alone``) come from the direct (potential) formulation, the more accurate on
    coarse meshes (a deep sphere's added mass on 24 × 48 panels: +0.4 % against +3.5 % for the source one,
    tests/hydro/bem/test_bem_analytic.py). Every other kind needs the source strengths: the ship-alone solve for its
    field points, the forward-speed (inflow) solves because Capytaine solves them only so, and the multibody and
    its AUH-alone reference for the flow on the drift loads' control surface; the ship's increment is the
    difference of those two, taken in one formulation on one AUH mesh.
    """
    return "direct" if kind == "alone" else "indirect"


DRIFT_METHOD = "indirect"
"""Formulation of the AUH-alone solve that gives the drift loads' flow (a second solve; the first is direct)."""


def plan_tasks(cfg: HydroConfig) -> list[Task]:
    """All tasks of a build, the slow multibody ones first so that both workers stay busy."""
    ng = cfg.near_grid
    near = [Task("near", (i, j, k)) for i in range(len(ng.x_m)) for j in range(len(ng.y_m))
            for k in range(len(ng.z_m))]
    ships = [Task("ship", (i,)) for i in range(cfg.frequencies.count)]
    alone = [Task("alone", (i,)) for i in range(len(cfg.alone_z_m))]
    alone += [Task("alone_near", (i,)) for i in range(len(cfg.near_grid.z_m))]
    alone += [Task("alone_increment", (i,)) for i in range(len(cfg.alone_z_m))]
    inflow = [Task("inflow", (i, j)) for i in range(len(cfg.inflow_speeds_kn))
              for j in range(len(cfg.inflow_positions_m))]
    return near + inflow + ships + alone


def near_flow_points(cfg: HydroConfig) -> np.ndarray:
    """The fine flow grid's points (x, y, z) in m, shape (nx·ny·nz, 3), x slowest, z fastest."""
    ax, ay = cfg.near_flow_axes
    xx, yy, zz = np.meshgrid(ax, ay, np.asarray(cfg.near_grid.z_m), indexing="ij")
    return np.stack([xx.ravel(), yy.ravel(), zz.ravel()], axis=1)


def far_points_half(cfg: HydroConfig) -> np.ndarray:
    """Far-grid field points with y ≤ 0 (the rest follows by symmetry), shape (nx·ny_half, 3), m."""
    ax = cfg.far_grid.axis_m
    ay = ax[ax <= 0.0]
    xx, yy = np.meshgrid(ax, ay, indexing="ij")
    return np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, cfg.far_grid.z_m)], axis=1)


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
    if task.kind == "alone":  # the database's band, the high band above it, and A∞ (part = their count)
        return [Piece(task, k) for k in range(len(cfg.alone_omegas) + 1)]
    if task.kind in ("near", "alone_near"):  # the multibody and its reference, at the strided frequencies
        return [Piece(task, k) for k in cfg.near_frequency_indices]
    n = cfg.inflow_frequencies.count if task.kind == "inflow" else cfg.frequencies.count
    return [Piece(task, k) for k in range(n)]


def plan_pieces(cfg: HydroConfig) -> list[Piece]:
    """Every piece of a build, task by task in :func:`plan_tasks` order."""
    return [p for t in plan_tasks(cfg) for p in pieces_of(t, cfg)]


def merge_pieces(task: Task, parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """A task's arrays from its pieces' (stacked along frequency; ``task_seconds`` summed)."""
    secs = float(sum(float(p.get("task_seconds", 0.0)) for p in parts))
    extra: dict[str, np.ndarray] = {}
    if task.kind == "alone":  # the last piece is the infinite frequency
        extra, parts = {k: v for k, v in parts[-1].items() if k != "task_seconds"}, parts[:-1]
    if task.kind == "ship":
        out = dict(parts[0])
    else:
        axis = 1 if task.kind == "inflow" else 0  # inflow arrays are (heading, ω, ...)
        keys = dict.fromkeys(k for p in parts for k in p if k != "task_seconds")
        # drift forms exist in the database's band only: stacked over the pieces that have them (the first ones)
        out = {k: np.stack([p[k] for p in parts if k in p], axis=axis) for k in keys}
    out.update(extra)
    out["task_seconds"] = np.array(secs)
    return out


_SOLVERS: dict[str, Any] = {}


GREEN_FUNCTION_PRECISION = {"direct": "float64", "indirect": "float32"}
"""Arithmetic of Capytaine's Green function per formulation (part of every piece's cache key).

The source formulation solves the multibody, ship and current pieces, nine in ten of a build's time; in single
precision a multibody piece takes 0.44 s against 0.53 s, and its coefficients, loads and drift forms move by at
most 1.3e-5 of their largest value (the database stores float32 anyway). The AUH alone's own coefficients, cheap,
stay in double precision.
"""


# ------------------------------------------------------------------------------------------------ cache
def _save_atomic(path: Path, arrays: dict[str, np.ndarray]) -> None:
    with atomic_path(path) as tmp:
        np.savez(tmp, **arrays)  # type: ignore[arg-type]


def run_tasks(cfg: HydroConfig, cache_root: Path, n_jobs: int = 2, progress: bool = True, backend: str = "local",
              address: str | None = None, max_retries: int = 2,
              *, solve: Callable[[tuple[Piece, HydroConfig, int]], dict[str, np.ndarray]],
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
        ``ray``: one Ray task per piece (1 CPU each); see :mod:`auh_runner.distributed`.
    address : str, optional
        The Ray cluster (default ``RAY_ADDRESS``, else a private local instance).
    max_retries : int
        Retries of a failed piece (on Ray, also of one whose worker died).
    solve : callable
        Solves one ``(piece, cfg, n_threads)`` item: :func:`hydro.bem.solve.solve_item` (Capytaine), or a test's
        fault injector around it. It is handed in, so that planning and caching never import the solver.
    """
    from tqdm.auto import tqdm

    check_backend(backend)
    check_control_surfaces(cfg)
    cache = cache_root
    cache.mkdir(parents=True, exist_ok=True)
    pieces = plan_pieces(cfg)
    todo = [p for p in pieces if not (cache / f"{p.key(cfg)}.npz").exists()]
    timings: dict[str, float] = {}
    n_threads = 1 if backend == "ray" else max(1, (os.cpu_count() or 2) // max(1, n_jobs))
    bar = tqdm(total=len(pieces), initial=len(pieces) - len(todo), desc=f"BEM pieces ({backend})", unit="piece",
               disable=not progress)
    results = map_unordered(solve, [(p, cfg, n_threads) for p in todo], backend=backend,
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
