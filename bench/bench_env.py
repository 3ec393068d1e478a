"""Benchmark: environment steps per second (ctrl_dt = 0.1 s: two 0.05 s physics steps per env step).

    .venv/bin/python bench/bench_env.py [--env-id auh_gym/AUHRecovery-v4] [--vector 1 64 1024] [--steps 2000]

Random actions (drawn before the clock starts), autoreset on. Measured: one ``gymnasium.make`` env
(the Gymnasium wrappers included), the native vector env from ``gymnasium.make_vec`` at each
``--vector`` size, and Gymnasium's ``Pendulum-v1`` in the same run as a yardstick of this machine. Prints
steps per second, the ratio to the issue-4 targets (one env ≥ 20,000 steps/s; vector ≥ 200,000
env-steps/s) and to Pendulum-v1, measured just before each repeat (the best ratio of the repeats).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

TARGET_ONE, TARGET_VEC = 20_000.0, 200_000.0


def _pendulum(steps: int) -> float:
    """Steps per second of Gymnasium's Pendulum-v1 (gym.make, random actions): the machine's speed just now."""
    import gymnasium as gym

    env = gym.make("Pendulum-v1")
    env.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-2, 2, (steps, 1)).astype(np.float32)
    t0 = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def _single(env_id: str, steps: int, repeat: int) -> tuple[float, float]:
    """Best steps/s of one gym.make env and its best ratio to Pendulum-v1 measured just before each repeat."""
    import gymnasium as gym

    env = gym.make(env_id)
    env.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
    best, ratio = 0.0, 0.0
    for _ in range(repeat):
        pend = _pendulum(steps)
        t0 = time.perf_counter()
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        rate = steps / (time.perf_counter() - t0)
        best, ratio = max(best, rate), max(ratio, rate / pend)
    env.close()
    return best, ratio


def _vector(env_id: str, n: int, steps: int, repeat: int) -> tuple[float, float]:
    """Best env-steps/s of the native vector env of n envs and its best ratio to Pendulum-v1 (as :func:`_single`)."""
    import gymnasium as gym

    vec = gym.make_vec(env_id, num_envs=n)
    vec.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1, 1, (steps,) + vec.action_space.shape).astype(np.float32)
    for a in acts[:3]:
        vec.step(a)
    best, ratio = 0.0, 0.0
    for _ in range(repeat):
        pend = _pendulum(4000)
        t0 = time.perf_counter()
        for a in acts:
            vec.step(a)
        rate = n * steps / (time.perf_counter() - t0)
        best, ratio = max(best, rate), max(ratio, rate / pend)
    vec.close()
    return best, ratio


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env-id", default="auh_gym/AUHRecovery-v4")
    ap.add_argument("--vector", type=int, nargs="+", default=[1, 64, 1024])
    ap.add_argument("--steps", type=int, default=4000, help="env steps per measurement (vector: per sub-env ÷ n)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    import gymnasium as gym

    import auh_gym  # noqa: F401  (registers the ids)

    t0 = time.perf_counter()
    env = gym.make(args.env_id)  # builds or loads the cached coefficient table, compiles the reset's kernels
    made = time.perf_counter() - t0
    env.reset(seed=0)
    t0 = time.perf_counter()
    env.step(env.action_space.sample())  # compiles (or loads) the step kernel
    print(f"{args.env_id}: first make {made:.1f} s (table cache and numba cache), first step "
          f"{time.perf_counter() - t0:.1f} s (the step kernel's numba cache), {os.cpu_count()} cores")
    env.close()
    pend = _pendulum(args.steps)
    one, one_ratio = _single(args.env_id, args.steps, args.repeat)
    print("÷ Pendulum: against Pendulum-v1 measured just before each repeat (this machine's speed drifts by up to 2×"
          " within minutes)")
    print(f"{'what':<28}{'steps/s':>12}{'÷ target':>10}{'÷ Pendulum':>12}")
    print(f"{'Pendulum-v1 (gym.make)':<28}{pend:>12,.0f}{'':>10}{1.0:>12.2f}")
    print(f"{'one env (gym.make)':<28}{one:>12,.0f}{one / TARGET_ONE:>10.2f}{one_ratio:>12.2f}")
    for n in args.vector:
        steps = max(20, args.steps // n) if n > 1 else args.steps
        rate, ratio = _vector(args.env_id, n, steps, args.repeat)
        print(f"{f'vector env, {n} envs':<28}{rate:>12,.0f}{rate / TARGET_VEC:>10.2f}{ratio:>12.2f}")


if __name__ == "__main__":
    main()
