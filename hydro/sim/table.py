"""Node tables of the time domain: the database's coefficients on a box of nodes around the start, and their cache.

At every node (ship frame, m) and heading: A∞ and the memory fit of :mod:`hydro.sim.memory` (the node's A(ω), B(ω)
continued to 8 rad/s with the AUH alone's data and its solved A∞), and the wave-load envelopes per stored ω
(incident, scattered, radiated by the ship's RAO motion), each divided by the wave's depth decay;
:func:`hydro.sim.model.build_model` turns a table into the kernel's arrays for one sea. Tables are kept in memory
per process and on disk (:func:`load`, :func:`save`): a table over the environments' operating area takes a minute
or two, every later process loads it in a second or so. A disk entry's name is a hash of everything it depends on:
the database file (path, size, modification time and configuration hash), the node axes, the wave headings, the
alone flag and the source of the code that computes it (:data:`SOURCES`), so that a change to that code never
serves a stale table while a change to the kernel keeps it. Writes are atomic; a corrupt entry is recomputed.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from hydro.atomic import atomic_write
from hydro.bem.coefficients import nearest_passive
from hydro.bem.database import HydroDatabase
from hydro.bem.farfield import depth_factor, rotate_axisymmetric
from hydro.freq.drift import DriftModel
from hydro.freq.rao import ExtraDamping
from hydro.sim.config import SimConfig
from hydro.sim.meandrift import DriftTable, decay_squared, drift_omegas, node_drift
from hydro.sim.memory import OMEGA_MAX, MemoryFit, extend_band, fit_memory


def _box_axis(centre: float, half: float, spacing: float, lo: float, hi: float) -> np.ndarray:
    n = int(math.floor(half / spacing + 1e-9))
    ax = centre + spacing * np.arange(-n, n + 1)
    ax = ax[(ax >= lo - 1e-9) & (ax <= hi + 1e-9)]
    return ax if len(ax) else np.array([centre])


def node_coefficients(db: HydroDatabase, p: np.ndarray, heads: Sequence[float], alone: bool
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At one node, per stored ω: A, B; per heading, the scattered and outgoing load envelopes; the coupling.

    Returns A, B (nω, 6, 6), the scattered-phase and outgoing-phase envelopes of the ship's part of the load
    (len(heads), nω, 6) and the coupling envelope (nω, 6, 6): what :meth:`HydroDatabase.coefficients` gives at the
    stored frequencies, split as the kernel recombines it (``blend`` model; ``alone``: the AUH alone, no ship part).
    The envelopes are what the database itself interpolates in ω, so their cubic Hermite interpolation to the
    components' frequencies (:func:`hydro.interp.hermite_axis`, the database's own weights) reproduces
    :meth:`HydroDatabase.coefficients` at those frequencies. Each model is evaluated once per frequency for all
    headings (:meth:`HydroDatabase.envelopes`), not once per heading.
    """
    nw, nh = len(db.omegas), len(heads)
    a, b = np.empty((nw, 6, 6)), np.empty((nw, 6, 6))
    es, eo = np.zeros((nh, nw, 6), dtype=complex), np.zeros((nh, nw, 6), dtype=complex)
    cpl = np.zeros((nw, 6, 6), dtype=complex)
    w_near = 0.0 if alone else db.blend_weight(p[0], p[1])
    for iw in range(nw):
        if alone:
            a_al, b_al, _ = db.alone_coefficients(iw, float(p[2]))
            a[iw], b[iw] = a_al, nearest_passive(b_al)
            continue
        aw, bw, cw = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6), dtype=complex)
        for model, wgt, env in (("near", w_near, es), ("far", 1.0 - w_near, eo)):
            if wgt > 0.0:
                ea, eb, ex, ec = db.envelopes(model, iw, p)
                aw, bw, cw = aw + wgt * ea, bw + wgt * eb, cw + wgt * ec
                for ih, h in enumerate(heads):
                    env[ih, iw] = wgt * db.at_heading(ex, float(h))
        a[iw], b[iw], cpl[iw] = aw, nearest_passive(bw), cw
    return a, b, es, eo, cpl


class NodeTable(NamedTuple):
    """The sea-independent part of a coefficient table (built once per box and heading set, cached).

    Per node: the radiation fit and A∞; per heading: the load envelopes at the database's frequencies.
    :func:`hydro.sim.model.build_model` turns it into a :class:`hydro.sim.model.SimModel` for any sea in a fraction
    of a second. Its coefficients hold single precision (:func:`single`), so that a table read from the disk cache
    (stored in single precision, compressed) equals the one just computed.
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
    """The memory's shared poles: decay rates and damped frequencies (J,)."""
    inc: dict[float, np.ndarray]
    """heading → AUH-alone load relative to the incident wave (nz, nω, 6)."""
    env_s: dict[float, np.ndarray]
    """heading → scattered-load envelope (nx, ny, nz, nω, 6)."""
    env_o: dict[float, np.ndarray]
    """heading → outgoing-phase envelope of the far model's scattered load (nx, ny, nz, nω, 6)."""
    cpl: dict[float, np.ndarray]
    """heading → coupling envelope, force per unit ship motion (nx, ny, nz, nω, 6, 6); one array for every heading
    (the coupling does not depend on the wave's heading), held and cached once."""
    drift: DriftTable | None = None
    """The ship's share of the free AUH's mean drift loads on the x, y nodes (:mod:`hydro.sim.meandrift`; None:
    the AUH alone)."""


_NODE_TABLES: dict[tuple, NodeTable] = {}
_NODE_TABLES_MAX = 8


def table_z_top(db: HydroDatabase) -> float:
    """The highest CG depth (m, ship frame) at which the upright AUH stays below the mean surface."""
    return -(db.auh.bg + 0.5 * db.cfg.auh.height_m) - 1e-3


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
    Tables are kept in memory per process and, with ``cache_dir``, on disk (:func:`load`, :func:`save`).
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
    damping = drift_damping(cfg)
    key = (str(db.path.resolve()), db.cfg.sha256(), xs.tobytes(), ys.tobytes(), zs.tobytes(), heads, alone, damping)
    hit = _NODE_TABLES.get(key)
    if hit is not None:
        return hit
    if cache_dir is not None:
        hit = load(cache_dir, db, (xs, ys, zs), heads, alone, damping)
        if hit is not None:
            _remember(key, hit)
            return hit
    out = _compute_node_table(db, xs, ys, zs, heads, alone, progress)
    if not alone:
        out = out._replace(drift=_compute_drift(db, xs, ys, heads, damping, progress))
    _remember(key, out)
    if cache_dir is not None:
        save(cache_dir, db, (xs, ys, zs), heads, alone, out, damping)
    return out


def drift_damping(cfg: SimConfig) -> ExtraDamping:
    """The linear damping the AUH's RAO takes in the mean-drift table.

    The seakeeping layer's own: linear terms and roll and pitch as a fraction of critical (the quadratic drag is
    the slow layer's).
    """
    return ExtraDamping(linear=cfg.damping.linear, roll_pitch_damping_ratio=cfg.damping.roll_pitch_damping_ratio)


def _remember(key: tuple, table: NodeTable) -> None:
    if len(_NODE_TABLES) >= _NODE_TABLES_MAX:
        _NODE_TABLES.pop(next(iter(_NODE_TABLES)))
    _NODE_TABLES[key] = table


NODE_BLOCK = 32
"""Nodes per unit of work when a large table is computed in worker processes."""
_FORK_DB: list[HydroDatabase] = []
_FORK_DRIFT: list[DriftModel] = []


_FITS: dict[bytes, tuple[np.ndarray, MemoryFit]] = {}
_FITS_MAX = 4096
"""Fits kept per process (the distinct nodes of a default table's depth layer, several times over)."""


def node_radiation(db: HydroDatabase, a: np.ndarray, b: np.ndarray, z: float) -> tuple[np.ndarray, MemoryFit]:
    """A∞ and the memory fit (:func:`hydro.sim.memory.fit_memory`) of a node's A(ω), B(ω) (nω, 6, 6) at depth z (m).

    The band is continued to 8 rad/s (or the AUH alone's last solved frequency, if lower) with the AUH alone's data
    at z and its solved A∞ (:func:`extend_band`).
    Nodes with the same A(ω), B(ω) (far from the hull: the AUH alone at that depth) share one fit, kept per process.
    """
    sig = a.tobytes() + b.tobytes() + repr(float(z)).encode()
    hit = _FITS.get(sig)
    if hit is not None:
        return hit
    alone = db.alone_radiation(float(z))
    top = min(OMEGA_MAX, float(alone[0][-1]))  # a database solved to less than 8 rad/s: as far as it goes
    w, a_x, b_x, ainf = extend_band(db.omegas, a, b, *alone, omega_max=max(top, float(db.omegas[-1])))
    hit = (ainf, fit_memory(w, a_x, b_x, ainf, band_top=float(db.omegas[-1])))
    if len(_FITS) >= _FITS_MAX:
        _FITS.clear()
    _FITS[sig] = hit
    return hit


def _node_block(points: list[np.ndarray], heads: tuple[float, ...], alone: bool) -> list:
    """Per point: None (in the hull, above the surface) or the node's whole work, done where the block runs.

    That is :func:`node_coefficients`' (A, B, env_s, env_o, cpl) followed by :func:`node_radiation`'s (A∞, fit).
    """
    db = _FORK_DB[0]
    out: list = []
    for p in points:
        try:
            db.check_position(p)
        except ValueError:
            out.append(None)
            continue
        row = node_coefficients(db, p, heads, alone)
        out.append(row + node_radiation(db, row[0], row[1], float(p[2])))
    return out


def _drift_block(points: list[np.ndarray], heads: tuple[float, ...], damping: ExtraDamping) -> list:
    """Per point: :func:`hydro.sim.meandrift.node_drift` (None in the hull)."""
    db, dm = _FORK_DB[0], _FORK_DRIFT[0]
    alone: dict = {}
    out: list = []
    for p in points:
        try:
            db.check_position(p)
        except ValueError:
            out.append(None)
            continue
        out.append(node_drift(db, dm, p, heads, damping, alone))
    return out


def _map_blocks(db: HydroDatabase, blocks: list[list[np.ndarray]], work_per_point: int, fn, *args):
    """Yield (block index list, rows) of ``fn(block, *args)`` for every block.

    In forked worker processes when the work is large.
    """
    import os

    starts = np.cumsum([0] + [len(b) for b in blocks])
    work = int(starts[-1]) * max(work_per_point, 1)
    workers = min(os.cpu_count() or 1, len(blocks))
    _FORK_DB[:] = [db]
    if work < 400 or workers < 2:
        for k, blk in enumerate(blocks):
            yield list(range(starts[k], starts[k + 1])), fn(blk, *args)
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    db.materialise()  # the forked workers inherit the derived grids instead of each building them
    if _FORK_DRIFT:
        _ = _FORK_DRIFT[0]._near_env

    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("fork")) as pool:
        futures = [pool.submit(fn, blk, *args) for blk in blocks]
        for k, fut in enumerate(futures):
            yield list(range(starts[k], starts[k + 1])), fut.result()


def _compute_drift(db: HydroDatabase, xs: np.ndarray, ys: np.ndarray, heads: tuple[float, ...],
                   damping: ExtraDamping, progress: bool) -> DriftTable:
    """The ship's share of the mean drift on the x, y nodes and the multibody grid's depths (f(z)² divided out)."""
    zd = np.asarray(db.near_axes[2], dtype=float)
    om = drift_omegas(db)
    load = {h: np.zeros((len(xs), len(ys), len(zd), len(om), 6)) for h in heads}
    idx = [(i, j, m) for i in range(len(xs)) for j in range(len(ys)) for m in range(len(zd))
           if db.blend_weight(float(xs[i]), float(ys[j])) > 0.0]
    if not idx:
        return DriftTable(zd, om, {h: single(v) for h, v in load.items()})
    _FORK_DRIFT[:] = [DriftModel(db)]
    points = [np.array([xs[i], ys[j], zd[m]]) for i, j, m in idx]
    blocks = [list(range(k, min(k + 8, len(idx)))) for k in range(0, len(idx), 8)]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(idx), desc="mean-drift table", unit="node")
    work = len(heads) * len(om)  # mean-drift forms (a few ms each)
    for block, rows in _map_blocks(db, [[points[n] for n in blk] for blk in blocks], work, _drift_block, heads,
                                   damping):
        for n, row in zip(block, rows, strict=True):
            if bar is not None:
                bar.update(1)
            if row is None:
                continue
            i, j, m = idx[n]
            for ih, h in enumerate(heads):
                load[h][i, j, m] = row[ih]
    if bar is not None:
        bar.close()
    _FORK_DRIFT.clear()
    f2 = np.stack([decay_squared(db, om, float(z)) for z in zd])  # (nz, nω)
    return DriftTable(zd, om, {h: single(v / f2[None, None, :, :, None]) for h, v in load.items()})


def _compute_node_table(db: HydroDatabase, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, heads: tuple[float, ...],
                        alone: bool, progress: bool) -> NodeTable:
    nx, ny, nz, nw = len(xs), len(ys), len(zs), len(db.omegas)
    valid = np.zeros((nx, ny, nz), dtype=bool)
    inc = {h: np.zeros((nz, nw, 6), dtype=complex) for h in heads}
    env_s = {h: np.zeros((nx, ny, nz, nw, 6), dtype=complex) for h in heads}
    env_o = {h: np.zeros((nx, ny, nz, nw, 6), dtype=complex) for h in heads}
    cpl_all = np.zeros((nx, ny, nz, nw, 6, 6), dtype=complex)  # the coupling does not depend on the heading
    a_inf = np.zeros((nx, ny, nz, 6, 6))
    rad_c: np.ndarray | None = None  # (nx, ny, nz, J, 6, 6) once the first fit gives J
    sigma = omega_c = np.zeros(0)
    idx = [(i, j, m) for i in range(nx) for j in range(ny) for m in range(nz)]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(idx) * len(heads), desc="coefficient table", unit="node")
    points = [np.array([xs[i], ys[j], zs[m]]) for i, j, m in idx]
    blocks = [list(range(k, min(k + NODE_BLOCK, len(idx)))) for k in range(0, len(idx), NODE_BLOCK)]
    for block, rows in _map_blocks(db, [[points[n] for n in blk] for blk in blocks], len(heads), _node_block,
                                   heads, alone):
        for n, row in zip(block, rows, strict=True):
            if bar is not None:
                bar.update(len(heads))
            if row is None:
                continue
            i, j, m = idx[n]
            valid[i, j, m] = True
            cpl_all[i, j, m] = row[4]
            for ih, h in enumerate(heads):  # the AUH-alone part (no valid node needed) is filled in below
                env_s[h][i, j, m], env_o[h][i, j, m] = row[2][ih], row[3][ih]
            a_inf[i, j, m], fit = row[5], row[6]
            if rad_c is None:
                rad_c, sigma, omega_c = (np.zeros((nx, ny, nz, *fit.coeff.shape)), np.asarray(fit.sigma, dtype=float),
                                         np.asarray(fit.omega_d, dtype=float))
            rad_c[i, j, m] = fit.coeff
    if bar is not None:
        bar.close()
    if not valid.any() or rad_c is None:
        raise ValueError(f"no valid node in the coefficient table x {xs[[0, -1]].tolist()}, y {ys[[0, -1]].tolist()}, "
                         f"z {zs[[0, -1]].tolist()} m: every node is in the hull or above the surface")
    # divide out the wave's depth decay f(k, z) at the stored frequencies, as the database does for its
    # envelopes: the loads vary like e^{kz}, which linear interpolation in z would miss by ~3 % at 3 rad/s
    # between nodes 0.5 m apart; the kernel multiplies f back in at the actual depth
    decay = np.stack([depth_factor_vec(db.k, float(z), db.cfg.water.depth_m) for z in zs])  # (nz, nω)
    for h in heads:
        env_s[h] /= decay[None, None, :, :, None]
        env_o[h] /= decay[None, None, :, :, None]
    cpl_all /= decay[None, None, :, :, None, None]
    _fill_invalid(valid, (a_inf, rad_c, cpl_all, *env_s.values(), *env_o.values()))
    for h in heads:  # the AUH-alone part needs no valid node: every depth layer, even one the hull blocks
        for m, z in enumerate(zs):
            for iw in range(nw):
                inc[h][m, iw] = rotate_axisymmetric(db.alone_coefficients(iw, float(z))[2], h) / decay[m, iw]
    return NodeTable(xs, ys, zs, single(a_inf), single(np.ascontiguousarray(rad_c)), sigma, omega_c,
                     {h: single(v) for h, v in inc.items()}, {h: single(v) for h, v in env_s.items()},
                     {h: single(v) for h, v in env_o.items()}, dict.fromkeys(heads, single(cpl_all)))


def single(a: np.ndarray) -> np.ndarray:
    """``a`` rounded to single precision and held in double (float64, complex128): the table's precision.

    Seven digits are far finer than the database's own accuracy (its BEM meshes, ~1 %); in single precision the
    cache entry of the environments' table takes half the disk.
    """
    if np.iscomplexobj(a):
        return np.asarray(a, dtype=np.complex64).astype(np.complex128)
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def _fill_invalid(valid: np.ndarray, arrays: tuple[np.ndarray, ...]) -> None:
    """Copy the nearest valid node's values into invalid nodes (index distance)."""
    good = np.argwhere(valid)
    for bad in np.argwhere(~valid):
        src = good[np.argmin(((good - bad) ** 2).sum(axis=1))]
        for arr in arrays:
            arr[tuple(bad)] = arr[tuple(src)]


def depth_factor_vec(k: np.ndarray, z: float, depth: float) -> np.ndarray:
    """The wave's depth decay f(z) for wavenumbers ``k`` (the numpy form of the kernel's)."""
    return np.array([float(depth_factor(float(kk), z, depth)) for kk in k])


# ------------------------------------------------------------------------------------------ disk cache
LOG = logging.getLogger(__name__)
SOURCES = ("sim/table.py", "sim/memory.py", "sim/meandrift.py", "bem/database.py", "bem/farfield.py", "conventions.py",
           "freq/rao.py", "bem/dbfile.py", "bem/config.py", "validation.py", "interp.py", "bem/motion.py",
           "freq/drift.py", "bem/drift.py")
"""Modules whose code determines a table's values."""


def default_cache_dir() -> Path:
    """``$AUH_CACHE_DIR/tables`` if set, else ``~/.cache/auh-recovery/tables``."""
    root = os.environ.get("AUH_CACHE_DIR")
    return (Path(root) if root else Path.home() / ".cache" / "auh-recovery") / "tables"


def _code_hash() -> str:
    h = hashlib.sha256()
    here = Path(__file__).parent.parent  # hydro/
    for name in SOURCES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


def entry_name(db: HydroDatabase, axes: tuple[np.ndarray, ...], heads: tuple[float, ...], alone: bool,
               damping: ExtraDamping | None = None) -> str:
    """File name of the cache entry of this table (``damping``: the mean-drift table's, :func:`drift_damping`)."""
    st = db.path.stat()
    h = hashlib.sha256()
    for part in (str(db.path.resolve()), str(st.st_size), str(st.st_mtime_ns), db.cfg.sha256(), repr(heads),
                 repr(alone), repr(damping), _code_hash()):
        h.update(part.encode())
    for ax in axes:
        h.update(np.asarray(ax, dtype=float).tobytes())
    return f"table-{h.hexdigest()[:24]}.npz"


def load(cache_dir: str | Path, db: HydroDatabase, axes: tuple[np.ndarray, ...], heads: tuple[float, ...],
         alone: bool, damping: ExtraDamping | None = None) -> NodeTable | None:
    """The cached table, or ``None`` if there is none (or it cannot be read)."""
    path = Path(cache_dir) / entry_name(db, axes, heads, alone, damping)
    if not path.is_file():
        return None
    try:
        with np.load(path) as f:
            def wide(name: str) -> np.ndarray:  # stored in single precision: back to double
                a = f[name]
                return a.astype(np.complex128 if np.iscomplexobj(a) else np.float64)

            per_head = {name: {h: wide(f"{name}_{i}") for i, h in enumerate(heads)}
                        for name in ("inc", "env_s", "env_o")}
            per_head["cpl"] = dict.fromkeys(heads, wide("cpl"))  # one coupling array for every heading
            drift = None
            if "drift_z" in f:
                drift = DriftTable(f["drift_z"], f["drift_omega"], {h: wide(f"drift_{i}") for i, h in enumerate(heads)})
            return NodeTable(f["xs"], f["ys"], f["zs"], wide("a_inf"), wide("rad"), f["sigma"], f["omc"],
                             per_head["inc"], per_head["env_s"], per_head["env_o"], per_head["cpl"], drift)
    except (OSError, KeyError, ValueError) as exc:
        LOG.warning("ignoring the unreadable coefficient-table cache %s (%s); recomputing it", path, exc)
        return None


def save(cache_dir: str | Path, db: HydroDatabase, axes: tuple[np.ndarray, ...], heads: tuple[float, ...],
         alone: bool, table: NodeTable, damping: ExtraDamping | None = None) -> Path:
    """Write ``table`` atomically into ``cache_dir``; returns its path."""
    d = Path(cache_dir)
    d.mkdir(parents=True, exist_ok=True)
    path = d / entry_name(db, axes, heads, alone, damping)

    def narrow(a: np.ndarray) -> np.ndarray:  # the table holds single precision (single): stored as such
        return np.asarray(a, dtype=np.complex64 if np.iscomplexobj(a) else np.float32)

    arrays = {"xs": table.xs, "ys": table.ys, "zs": table.zs, "a_inf": narrow(table.a_inf), "rad": narrow(table.rad),
              "sigma": table.sigma, "omc": table.omc}
    for name in ("inc", "env_s", "env_o"):
        for i, h in enumerate(heads):
            arrays[f"{name}_{i}"] = narrow(getattr(table, name)[h])
    arrays["cpl"] = narrow(table.cpl[heads[0]])  # one array for every heading (NodeTable.cpl): written once
    if table.drift is not None:
        arrays["drift_z"], arrays["drift_omega"] = table.drift.z, table.drift.omega
        for i, h in enumerate(heads):
            arrays[f"drift_{i}"] = narrow(table.drift.load[h])
    return atomic_write(path, lambda f: np.savez_compressed(f, **arrays), binary=True)  # type: ignore[arg-type]
