"""Benchmark: the two-layer AUH kernel (hydro.sim) at the default sim_dt (0.05 s) with 200 wave components.

    .venv/bin/python bench/bench_sim.py [--batches 1 64 1024] [--duration-s 120] [--sim-dt-s 0.05]
                                        [--components 200] [--profile]

``--components 24`` runs the environments' sea (24 components of the one heading an episode draws) instead of
the bench's own 200.

An uncontrolled AUH at the recovery station (3, −2.4, −2) m in a P–M sea (Hs 1 m, Tp 6 s, following),
every simulation of a batch with its own random phases on one coefficient table (as the environment
runs them). Prints physics steps per second and the real-time factor (simulated seconds per wall
second), best of ``--repeat`` runs, against the targets of issue 15: one AUH ≥ 3,000×; a batch ≥ 20,000× in
aggregate. A simulation that stops early (it left the table) would flatter the figures, so the script
refuses to report if any did. Starting each simulation on its steady state (the frequency-domain solve of every
component) is timed apart. Gymnasium's Pendulum-v1 is timed just before each measurement: this machine's speed
drifts by up to 2× within minutes, and a figure means little without it. ``--profile`` also splits a step's
cost: 24 against 200 components (the wave pass), the loads refreshed every 1 cm against every step, A∞ and the
memory too (the refreshes), 64 simulations on both cores.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

TARGET_ONE, TARGET_BATCH = 3000.0, 20000.0
START = (3.0, -2.4, -2.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 64, 1024])
    ap.add_argument("--duration-s", type=float, default=120.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sim-dt-s", type=float, default=None, help="physics step (default: the SimConfig default)")
    ap.add_argument("--components", type=int, default=200, help="wave components of the P–M sea (≥ 1)")
    ap.add_argument("--profile", action="store_true", help="also split a step's cost (wave pass, refresh)")
    args = ap.parse_args()
    if args.components < 1:
        raise SystemExit(f"--components = {args.components}; allowed: a positive integer")

    from hydro.bem.database import HydroDatabase
    from hydro.sea.synthesis import synthesise
    from hydro.sim import kernel as K
    from hydro.sim import model as SM
    from hydro.sim.config import SimConfig, TableConfig

    db = HydroDatabase("data/hydro/default.nc")
    sea = synthesise("pm", 1.0, 6.0, seed=0, n_components=args.components, omega_min_rad_s=float(db.omegas[0]),
                     omega_max_rad_s=float(db.omegas[-1]))
    dt = SimConfig().sim_dt_s if args.sim_dt_s is None else args.sim_dt_s
    cfg = SimConfig(sim_dt_s=dt, ctrl_dt_s=dt, table=TableConfig(half_width_m=6.0, spacing_m=1.5, half_height_m=1.0))
    t0 = time.perf_counter()
    model = SM.build_model(db, cfg, sea, START)
    print(f"coefficient table {len(model.xs)}×{len(model.ys)}×{len(model.zs)} nodes built in "
          f"{time.perf_counter() - t0:.1f} s; {len(model.sigma)} memory poles "
          f"({K.RAD0 + 12 * len(model.sigma)} states), {len(model.omega)} wave components, sim_dt {dt} s, "
          f"{os.cpu_count()} cores")
    n = int(round(args.duration_s / dt))
    rec, eta = np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))

    def fresh(nb: int) -> SM.SimState:
        rng = np.random.default_rng(nb)
        return SM.initial_state(model, np.repeat(sea.amplitude[None], nb, axis=0),
                                rng.uniform(0.0, 2 * np.pi, (nb, len(sea.omega))), np.array(START))

    K.advance(model, fresh(2), np.zeros((2, K.N_COMMANDS)), 10, 0, rec, eta, 0)  # compile / load the cache
    t0 = time.perf_counter()
    fresh(64)
    print(f"steady-state start: {1e3 * (time.perf_counter() - t0) / 64:.2f} ms per simulation "
          f"({len(model.omega)} components)")
    for nb in args.batches:
        best, pend = np.inf, 0.0
        for _ in range(args.repeat):
            s = fresh(nb)
            yard = pendulum()
            t0 = time.perf_counter()
            K.advance(model, s, np.zeros((nb, K.N_COMMANDS)), n, 0, rec, eta, 0)
            took = time.perf_counter() - t0
            if took < best:
                best, pend = took, yard
            if (s.status != K.STATUS_OK).any() or (s.steps != n).any():
                raise SystemExit(f"batch {nb}: {(s.status != K.STATUS_OK).sum()} simulations stopped early; "
                                 "enlarge the table")
        rtf = nb * args.duration_s / best
        target = TARGET_ONE if nb == 1 else TARGET_BATCH
        print(f"batch {nb:5d}: {nb * n / best:11.0f} steps/s, {1e6 * best / (nb * n):5.2f} µs/step, "
              f"real-time factor {rtf:8.0f}× ({rtf / target:.2f} × the {target:.0f}× target; Pendulum-v1 "
              f"{pend:,.0f} steps/s just before)")
    if args.profile:
        profile(db, cfg, os.cpu_count() or 1)


def pendulum(steps: int = 5000) -> float:
    """Steps per second of Gymnasium's Pendulum-v1 (gym.make, zero actions): the machine's speed just now."""
    import gymnasium as gym

    env = gym.make("Pendulum-v1")
    env.reset(seed=0)
    a = np.zeros(1, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(a)
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def profile(db, cfg, cores: int) -> None:  # type: ignore[no-untyped-def]
    """Per simulation-step and core: 24 and 200 components, refreshed every 1 cm and every step."""
    from hydro.sea.synthesis import synthesise
    from hydro.sim import kernel as K
    from hydro.sim import model as SM

    nb, n = 64, 3000
    rec, eta = np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    cost = {}
    for nc in (24, 200):
        sea = synthesise("pm", 1.0, 6.0, seed=0, n_components=nc, omega_min_rad_s=float(db.omegas[0]),
                         omega_max_rad_s=float(db.omegas[-1]))
        model = SM.build_model(db, cfg, sea, START)
        for every, rad_every in ((cfg.table.refresh_m, cfg.table.radiation_refresh_m),
                                 (0.0, cfg.table.radiation_refresh_m), (0.0, 0.0)):
            m = model._replace(refresh_m=every, radiation_refresh_m=rad_every)
            rng = np.random.default_rng(0)
            s = SM.initial_state(m, np.repeat(sea.amplitude[None], nb, axis=0), rng.uniform(0.0, 2 * np.pi, (nb, nc)),
                                 np.array(START))
            K.advance(m, s, np.zeros((nb, K.N_COMMANDS)), 10, 0, rec, eta, 0)
            t0 = time.perf_counter()
            K.advance(m, s, np.zeros((nb, K.N_COMMANDS)), n, 0, rec, eta, 0)
            cost[nc, every, rad_every] = 1e6 * (time.perf_counter() - t0) * min(cores, nb) / (nb * n)
    r = (cfg.table.refresh_m, cfg.table.radiation_refresh_m)
    c24, c200 = (cost[nc, r[0], r[1]] for nc in (24, 200))
    wave = (c200 - c24) / 176
    loads = [cost[nc, 0.0, r[1]] - cost[nc, r[0], r[1]] for nc in (24, 200)]
    both = [cost[nc, 0.0, 0.0] - cost[nc, r[0], r[1]] for nc in (24, 200)]
    print(f"profile (µs per simulation-step per core): {c24:.2f} with 24 components, {c200:.2f} with 200 (the wave "
          f"pass {wave:.4f} a component); refreshing the loads every step adds {loads[0]:.2f} (24 components) and "
          f"{loads[1]:.2f} (200), A∞, the memory and the drift too {both[0]:.2f} and {both[1]:.2f}")


if __name__ == "__main__":
    main()
