"""Benchmark: the linear Cummins kernel (hydro.timedomain) at sim_dt = 0.02 s with 200 wave components.

    .venv/bin/python bench/bench_timedomain.py [--batches 1 64 256]

Prints physics steps per second and the real-time factor (simulated seconds per wall second) for one AUH
and for batches, against the issue-3 targets (one AUH ≥ 3,000×; a batch ≥ 20,000× in aggregate).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

SIM_DT = 0.02
TARGET_ONE, TARGET_BATCH = 3000.0, 20000.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 64, 256])
    ap.add_argument("--duration-s", type=float, default=60.0)
    args = ap.parse_args()

    from hydro import timedomain as td
    from hydro.database import HydroDatabase
    from hydro.rao import ExtraDamping
    from hydro.seastate import synthesise

    db = HydroDatabase("data/hydro/default.nc")
    sea = synthesise("pm", 1.0, 6.0, seed=0, n_components=200, omega_min_rad_s=float(db.omegas[0]),
                     omega_max_rad_s=float(db.omegas[-1]))
    m = td.build_station_model(db, (3.0, -2.4, -2.0), sea, ExtraDamping(roll_pitch_ratio=0.1))
    minv = np.linalg.inv(m.mass)
    n = int(round(args.duration_s / SIM_DT))
    ny = 12 + 12 * len(m.fit.sigma)
    print(f"{len(m.fit.sigma)} radiation poles ({ny} states), {len(m.omega)} wave components, sim_dt {SIM_DT} s")
    td.simulate_batch(minv, m.stiffness, m.damping, m.fit.sigma, m.fit.omega_c, m.fit.coeff,
                      m.force.real[None].copy(), m.force.imag[None].copy(), m.omega[None].copy(), 10, SIM_DT,
                      np.zeros((1, ny)))  # compile
    for nb in args.batches:
        fr = np.repeat(m.force.real[None], nb, axis=0)
        fi = np.repeat(m.force.imag[None], nb, axis=0)
        om = np.repeat(m.omega[None], nb, axis=0)
        t0 = time.perf_counter()
        td.simulate_batch(minv, m.stiffness, m.damping, m.fit.sigma, m.fit.omega_c, m.fit.coeff, fr, fi, om, n,
                          SIM_DT, np.zeros((nb, ny)))
        wall = time.perf_counter() - t0
        rtf = nb * args.duration_s / wall
        target = TARGET_ONE if nb == 1 else TARGET_BATCH
        print(f"batch {nb:5d}: {nb * n / wall:10.0f} steps/s, real-time factor {rtf:9.0f}× "
              f"({rtf / target:.2f} × the {target:.0f}× target)")


if __name__ == "__main__":
    main()
