"""Benchmark: build the default hydrodynamic database from scratch and time its use.

    .venv/bin/python bench/bench_database_build.py [--config configs/hydro/default.yaml] [--jobs 2]

Prints the wall time of a full build (fresh cache) against the 25-minute budget, the time per kind of
BEM piece (a task at one frequency), the database size, and how fast the interpolating database answers
(coefficients and RAOs).
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

TARGET_S = 25 * 60
"""The build budget (issue 14: ≤ 25 min on 2 cores)."""


def yardstick(cfg) -> float:  # type: ignore[no-untyped-def]
    """Seconds one multibody piece (mid-grid position, top frequency) takes here from cold matrices: best of 5.

    Each run gets a fresh solver, so nothing of the previous run's matrices is reused (Capytaine keeps the last
    matrices and their LU; the build's engine keeps the ship's block). Timings on these machines vary by up to 2×
    (between machines, and on one machine over an hour); the build's wall time over this figure is comparable
    across them.
    """
    from hydro.bem import solve as bem

    ng = cfg.near_grid
    task = bem.Task("near", (len(ng.x_m) // 2, len(ng.y_m) // 2, 0))
    piece, warm = bem.Piece(task, cfg.frequencies.count - 1), bem.Piece(task, cfg.frequencies.count - 2)
    times = []
    for _ in range(6):  # the first also builds the meshes and the Green function's tables
        bem.clear_solvers()
        bem.run_piece(warm, cfg)  # a solver with its tables, but other matrices and another ship block
        t = time.perf_counter()
        bem.run_piece(piece, cfg)
        times.append(time.perf_counter() - t)
    bem.clear_solvers()
    return min(times[1:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--config", type=Path, default=Path("configs/hydro/default.yaml"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--db", type=Path, default=None, help="skip the build and time this database only")
    ap.add_argument("--keep", type=Path, default=None, help="copy the freshly built database here")
    ap.add_argument("--cache", type=Path, default=None,
                    help="build into this (new or empty) cache folder and keep it, rather than a temporary one")
    args = ap.parse_args()
    if args.cache is not None and args.cache.exists() and any(args.cache.iterdir()):
        raise ValueError(f"--cache {args.cache} is not empty; a full build needs an empty cache")

    from hydro.bem.config import load_hydro_config
    from hydro.bem.database import HydroDatabase
    from hydro.freq.rao import auh_rao, ship_rao

    cfg = load_hydro_config(args.config)
    with tempfile.TemporaryDirectory() as tmp:
        if args.db is None:
            from hydro.bem import solve as bem
            from hydro.bem.build import build_database

            yard = yardstick(cfg)
            print(f"yardstick (this machine, now): one multibody piece solves in {yard:.3f} s"
                  " (best of 5, cold matrices)")
            t0 = time.perf_counter()
            cache = args.cache if args.cache is not None else Path(tmp) / "cache"
            path, _ = build_database(cfg, Path(tmp) / "db.nc", cache, n_jobs=args.jobs)
            wall = time.perf_counter() - t0
            per_kind: dict[str, list[float]] = {}
            for pc in bem.plan_pieces(cfg):
                with np.load(cache / f"{pc.key(cfg)}.npz") as f:
                    per_kind.setdefault(pc.task.kind, []).append(float(f["task_seconds"]))
            print(f"full build: {wall:.0f} s wall on {args.jobs} workers = {wall / TARGET_S:.2f} × the 25 min budget"
                  f" = {wall / yard:.0f} yardstick pieces")
            for kind, secs in per_kind.items():
                print(f"  {kind:10s}: {len(secs):4d} pieces, {np.mean(secs):6.1f} s each, {np.sum(secs):7.0f} s in all")
            print(f"  database size: {path.stat().st_size / 1e6:.1f} MB")
            if args.keep is not None:
                import shutil

                shutil.copyfile(path, args.keep)
                print(f"  kept a copy at {args.keep}")
        else:
            path = args.db
        db = HydroDatabase(path)
        t0 = time.perf_counter()
        _ = db._near, db._far, db._alone  # envelopes are built once, on first use
        t_env = time.perf_counter() - t0
        rng = np.random.default_rng(0)
        pts = [(rng.uniform(-40, 40), rng.uniform(-40, -6), -2.0) for _ in range(100)]
        pts += [(rng.uniform(-14, 14), rng.uniform(-7, -3), -2.0) for _ in range(100)]
        t0 = time.perf_counter()
        for p in pts:
            db.coefficients(p, 1.234, 0.7)
        t_coef = (time.perf_counter() - t0) / len(pts)
        xi = ship_rao(db, 1.234, 0.7)
        t0 = time.perf_counter()
        for p in pts:
            auh_rao(db, p, 1.234, 0.7, ship_xi=xi)
        t_rao = (time.perf_counter() - t0) / len(pts)
        print(f"database load + envelopes: {t_env:.2f} s; coefficients(): {1e3 * t_coef:.2f} ms per call; "
              f"auh_rao(): {1e3 * t_rao:.2f} ms per call; a 34-frequency RAO ≈ {34 * t_rao:.2f} s")
        print(f"(frequency grid {len(db.omegas)} values {db.omegas[0]:.2f}–{db.omegas[-1]:.2f} rad/s, "
              f"{len(db.headings)} headings every {math.degrees(db.headings[1] - db.headings[0]):.0f}°)")


if __name__ == "__main__":
    main()
