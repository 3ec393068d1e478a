"""Node tables (:func:`hydro.vehicle_table.node_table`) on disk, so that a large operating area is computed once.

A table over the environments' operating area takes minutes (tens of milliseconds per node and heading);
every later process loads it in well under a second. An entry's name is a hash of everything it depends
on: the database file (path, size, modification time and configuration hash), the node axes, the wave
headings, the alone flag and the source of the code that computes it — the table functions of
:mod:`hydro.vehicle` and the whole of the modules they use — so that a change to that code never serves a
stale table, while a change to the time-domain kernel keeps it. Writes are atomic (a temporary file, then a
rename); a corrupt entry is recomputed.
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from hydro.database import HydroDatabase
    from hydro.vehicle_table import NodeTable

LOG = logging.getLogger(__name__)
_SOURCES = ("vehicle_table.py", "radiation.py", "database.py", "farfield.py", "conventions.py", "rao.py", "dbfile.py",
            "config.py", "interp.py", "motion.py", "sim/memory.py")
"""Modules whose code determines a table's values."""


def default_cache_dir() -> Path:
    """``$AUH_CACHE_DIR/tables`` if set, else ``~/.cache/auh-recovery/tables``."""
    root = os.environ.get("AUH_CACHE_DIR")
    return (Path(root) if root else Path.home() / ".cache" / "auh-recovery") / "tables"


def _code_hash() -> str:
    h = hashlib.sha256()
    here = Path(__file__).parent
    for name in _SOURCES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


def entry_name(db: HydroDatabase, axes: tuple[np.ndarray, ...], heads: tuple[float, ...], alone: bool,
               memory: bool = False) -> str:
    """File name of the cache entry of this table."""
    st = db.path.stat()
    h = hashlib.sha256()
    for part in (str(db.path.resolve()), str(st.st_size), str(st.st_mtime_ns), db.cfg.sha256(), repr(heads),
                 repr(alone), _code_hash()) + (("memory",) if memory else ()):
        h.update(part.encode())
    for ax in axes:
        h.update(np.asarray(ax, dtype=float).tobytes())
    return f"table-{h.hexdigest()[:24]}.npz"


def load(cache_dir: str | Path, db: HydroDatabase, axes: tuple[np.ndarray, ...], heads: tuple[float, ...],
         alone: bool, memory: bool = False) -> NodeTable | None:
    """The cached table, or ``None`` if there is none (or it cannot be read)."""
    from hydro.vehicle_table import NodeTable

    path = Path(cache_dir) / entry_name(db, axes, heads, alone, memory)
    if not path.is_file():
        return None
    try:
        with np.load(path) as f:
            per_head = {name: {h: f[f"{name}_{i}"] for i, h in enumerate(heads)} for name in ("inc", "env_s", "env_o")}
            per_head["cpl"] = dict.fromkeys(heads, f["cpl"])  # one coupling array for every heading
            return NodeTable(f["xs"], f["ys"], f["zs"], f["a_inf"], f["rad"], f["sigma"], f["omc"],
                             per_head["inc"], per_head["env_s"], per_head["env_o"], per_head["cpl"])
    except (OSError, KeyError, ValueError) as exc:
        LOG.warning("ignoring the unreadable coefficient-table cache %s (%s); recomputing it", path, exc)
        return None


def save(cache_dir: str | Path, db: HydroDatabase, axes: tuple[np.ndarray, ...], heads: tuple[float, ...],
         alone: bool, table: NodeTable, memory: bool = False) -> Path:
    """Write ``table`` atomically into ``cache_dir``; returns its path."""
    d = Path(cache_dir)
    d.mkdir(parents=True, exist_ok=True)
    path = d / entry_name(db, axes, heads, alone, memory)
    arrays = {"xs": table.xs, "ys": table.ys, "zs": table.zs, "a_inf": table.a_inf, "rad": table.rad,
              "sigma": table.sigma, "omc": table.omc}
    for name in ("inc", "env_s", "env_o"):
        for i, h in enumerate(heads):
            arrays[f"{name}_{i}"] = getattr(table, name)[h]
    arrays["cpl"] = table.cpl[heads[0]]  # one array for every heading (NodeTable.cpl): written once
    fd, tmp = tempfile.mkstemp(dir=d, suffix=".npz.tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)  # type: ignore[arg-type]
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
