"""Benchmark: the controllers' time per step, the MPC's against the LQR's (issue 18).

    .venv/bin/python bench/bench_mpc.py [--envs 16] [--steps 600] [--hs-m 1.0] [--heading-deg 90]

The same recorded observations (a beam-sea station-keeping run of ``--envs`` envs under the LQR, so that the
thrust limits bind now and then) are fed to the LQR, the MPC and the oracle (the MPC on the true state); the
clock counts only their ``predict``. Prints ms per batch step and per env step, the ratio to the LQR, and for
the MPCs the share of env steps that needed an OSQP solve and its mean time. The env step of the same batch is
the yardstick: a controller is usable in `auh evaluate` while it costs no more than a few env steps.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    import gymnasium as gym

    import auh_gym  # noqa: F401
    from agents.baselines import EnvFacts, LQRPolicy
    from agents.mpc import MPCPolicy
    from auh_gym.observation import N_BASE_OBS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--hs-m", type=float, default=1.0)
    ap.add_argument("--heading-deg", type=float, default=90.0)
    a = ap.parse_args()
    vec = gym.make_vec("auh_gym/AUHStationKeep-v6", num_envs=a.envs, overrides={"privileged": True})
    facts = EnvFacts.of(vec)
    n_pol = N_BASE_OBS + 7
    lqr = LQRPolicy(facts)
    obs, _ = vec.reset(seed=0, options={"hs_m": a.hs_m, "tp_s": 6.0, "heading_deg": a.heading_deg})
    record, start = [], np.ones(a.envs, dtype=bool)
    t_env = 0.0
    for _ in range(a.steps):
        record.append(obs.copy())
        act, _ = lqr.predict(obs[:, :n_pol], episode_start=start)
        start[:] = False
        t0 = time.perf_counter()
        obs, *_ = vec.step(act)
        t_env += time.perf_counter() - t0
    vec.close()
    env_ms = 1e3 * t_env / a.steps
    print(f"env step ({a.envs} envs): {env_ms:.2f} ms per batch step")
    rows = []
    for name, pol, full in (("lqr", LQRPolicy(facts), False), ("mpc", MPCPolicy(facts), False),
                            ("oracle", MPCPolicy(facts, privileged=True), True)):
        start = np.ones(a.envs, dtype=bool)
        t0 = time.perf_counter()
        for o in record:
            pol.predict(o if full else o[:, :n_pol], episode_start=start)
            start[:] = False
        ms = 1e3 * (time.perf_counter() - t0) / a.steps
        rows.append((name, ms, pol))
    base = rows[0][1]
    for name, ms, pol in rows:
        line = (f"{name:7s} {ms:7.2f} ms per batch step, {1e3 * ms / a.envs:7.1f} µs per env step, "
                f"{ms / base:5.2f} × LQR, {ms / env_ms:5.2f} × env step")
        if hasattr(pol, "solves"):
            total = pol.solves + pol.unconstrained
            line += f"; OSQP on {100 * pol.solves / max(total, 1):.1f} % of env steps, {pol.fallbacks} fallbacks"
        print(line)


if __name__ == "__main__":
    main()
