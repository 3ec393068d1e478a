"""`auh hydro build`: run the BEM tasks (cached, parallel) and write the database atomically."""

from __future__ import annotations

import time
from datetime import UTC, datetime
from pathlib import Path

from auh_runner.distributed import check_backend
from hydro.bem.config import HydroConfig
from hydro.bem.dbfile import assemble_dataset, write_database

DEFAULT_CACHE = Path(".cache") / "hydro"


def build_database(cfg: HydroConfig, out: str | Path, cache_root: str | Path = DEFAULT_CACHE, n_jobs: int = 2,
                   progress: bool = True, backend: str = "local", address: str | None = None,
                   max_retries: int = 2) -> tuple[Path, float]:
    """Build the database of ``cfg`` into ``out``; return the path and the wall time in s.

    Finished pieces (a task at one frequency) are cached in ``cache_root``, each file named by the hash of
    its own inputs: an interrupted build resumes, and a changed config recomputes only what it affects.
    ``backend="ray"`` solves the pieces as Ray tasks (``address``: see :func:`auh_runner.distributed.ray_session`);
    the database is the same as the local build's.
    """
    check_backend(backend)  # before the slow import below: a missing Ray is said at once
    from hydro.bem import solve as bem  # the only Capytaine importer, imported when a build is asked for

    t0 = time.perf_counter()
    cache, _ = bem.run_tasks(cfg, Path(cache_root), n_jobs=n_jobs, progress=progress, backend=backend,
                             address=address, max_retries=max_retries)
    tasks = {t.name: bem.load_task(cache, t, cfg) for t in bem.plan_tasks(cfg)}
    bem_seconds = sum(float(v.get("task_seconds", 0.0)) for v in tasks.values())
    prov = bem.mesh_provenance(cfg)
    secs = time.perf_counter() - t0
    prov.update({"created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
                 "build_seconds_this_run": round(secs, 1), "bem_task_seconds_total": round(bem_seconds, 1)})
    ds = assemble_dataset(cfg, tasks, prov)
    return write_database(ds, out), secs
