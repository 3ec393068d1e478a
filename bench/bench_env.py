"""Benchmark: environment steps per second (ctrl_dt = 0.1 s: two 0.05 s physics steps per env step).

    .venv/bin/python bench/bench_env.py [--env-id auh_gym/AUHRecovery-v6] [--vector 1 64 1024] [--steps 2000]

Random actions (drawn before the clock starts), autoreset on. Measured: one ``gymnasium.make`` env
(the Gymnasium wrappers included), the native vector env from ``gymnasium.make_vec`` at each
``--vector`` size, and Gymnasium's ``Pendulum-v1`` in the same run as a yardstick of this machine. Prints
steps per second, the ratio to the issue-4 targets (one env ≥ 20,000 steps/s; vector ≥ 200,000
env-steps/s) and to Pendulum-v1, measured just before each repeat (the best ratio of the repeats).

``--profile`` splits a vector env step at 64 and 1024 envs, from one snapshot taken 30 random steps into the
episodes and restored before each repeat: the step kernel on one thread and on both, the kernel with the
coefficient look-ups switched off (the refresh distances made infinite: what the look-ups cost), and the Python
side (``vec.step`` less the kernel: autoresets, info, copies). µs per env step and its ratio to Pendulum-v1.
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


def _snapshot(arrays: tuple) -> list[np.ndarray]:  # type: ignore[type-arg]
    return [a.copy() for a in arrays]


def _restore(arrays: tuple, snap: list[np.ndarray]) -> None:  # type: ignore[type-arg]
    for a, b in zip(arrays, snap, strict=True):
        np.copyto(a, b)


def _time_engine(vec, acts: np.ndarray, snaps: tuple, nthreads: int, off: bool, repeat: int) -> float:  # type: ignore[no-untyped-def,type-arg]
    """Best µs per env step of the engine's step (the compiled kernel's entry) from the snapshot, on nthreads."""
    import numba

    eng = vec.engine
    model = eng.model
    threads = numba.get_num_threads()
    numba.set_num_threads(nthreads)
    if off:  # refresh distances infinite: the loads and the radiation part are never looked up again
        eng.model = model._replace(refresh_m=1e9, radiation_refresh_m=1e9)
    mask = np.ones(vec.num_envs, dtype=bool)
    rngs = [np.random.default_rng(i) for i in range(vec.num_envs)]
    best = np.inf
    try:
        for _ in range(repeat):
            _restore(eng.state, snaps[0])
            _restore(eng.arrays, snaps[1])
            if off:
                eng.state.cell[:] = (-np.inf, np.inf, -np.inf, np.inf, -np.inf, np.inf)
            t0 = time.perf_counter()
            for a in acts:
                eng.step(a, mask, rngs)
            best = min(best, (time.perf_counter() - t0) / acts.size * acts.shape[2] * 1e6)
    finally:
        eng.model = model
        numba.set_num_threads(threads)
    return best


def _python_side(vec, acts32: np.ndarray, snaps: tuple, repeat: int) -> float:  # type: ignore[no-untyped-def,type-arg]
    """Best µs per env step of ``vec.step`` less the engine's step, the two timed within the same calls."""
    eng = vec.engine
    engine_step, spent = eng.step, [0.0]

    def timed_step(*a, **k):  # type: ignore[no-untyped-def]
        t = time.perf_counter()
        engine_step(*a, **k)
        spent[0] += time.perf_counter() - t

    eng.step = timed_step
    best = np.inf
    try:
        for _ in range(repeat):
            _restore(eng.state, snaps[0])
            _restore(eng.arrays, snaps[1])
            spent[0] = 0.0
            t0 = time.perf_counter()
            for a in acts32:
                vec.step(a)
            best = min(best, (time.perf_counter() - t0 - spent[0]) / acts32.size * acts32.shape[2] * 1e6)
    finally:
        eng.step = engine_step
    return best


def profile(env_id: str, sizes: list[int], steps: int = 20, repeat: int = 3) -> None:
    """Print where a vector env step's time goes (see the module docstring), µs per env step, best of ``repeat``."""
    import gymnasium as gym
    import numba

    print(f"profile (µs per env step, best of {repeat}; P: a Pendulum-v1 step measured just before)")
    print(f"{'envs':>6}{'kernel, 1 thread':>18}{'no look-ups':>15}{'kernel, 2 threads':>19}{'no look-ups':>15}"
          f"{'Python side':>13}{'Pendulum':>10}")
    for n in sizes:
        vec = gym.make_vec(env_id, num_envs=n)
        vec.reset(seed=0)
        rng = np.random.default_rng(1)
        for _ in range(30):
            vec.step(rng.uniform(-1, 1, (n,) + vec.single_action_space.shape).astype(np.float32))
        eng = vec.engine  # type: ignore[attr-defined]
        acts = rng.uniform(-1, 1, (steps, n, eng.n_act))
        snaps = (_snapshot(eng.state), _snapshot(eng.arrays))
        pend = min(1e6 / _pendulum(3000) for _ in range(2))
        k1, k1_off = (_time_engine(vec, acts, snaps, 1, off, repeat) for off in (False, True))
        k2, k2_off = (_time_engine(vec, acts, snaps, numba.get_num_threads(), off, repeat) for off in (False, True))
        side = _python_side(vec, acts.astype(np.float32), snaps, repeat)
        vec.close()
        cells = [f"{k:.2f} ({k / pend:.2f} P)" for k in (k1, k1_off, k2, k2_off)]
        print(f"{n:>6}{cells[0]:>18}{cells[1]:>15}{cells[2]:>19}{cells[3]:>15}{side:>13.2f}{pend:>10.2f}")
    print("(a vector env reaches k × Pendulum when its whole step costs 1/k of a Pendulum step: 2.5× ↔ 0.40 P)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env-id", default="auh_gym/AUHRecovery-v6")
    ap.add_argument("--vector", type=int, nargs="+", default=[1, 64, 1024])
    ap.add_argument("--steps", type=int, default=4000, help="env steps per measurement (vector: per sub-env ÷ n)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--profile", action="store_true", help="also split a vector env step (64 and 1024 envs)")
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
    if args.profile:
        profile(args.env_id, [64, 1024], repeat=args.repeat)


if __name__ == "__main__":
    main()
