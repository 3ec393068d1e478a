"""Benchmark: what Ray costs against local processes, on this machine, for a small sweep and its kin.

    .venv/bin/python bench/bench_distributed.py [--trials 4] [--timesteps 2048] [--cpus 2]

Prints, each on the local backend (in-process and with 2 processes) and on a private local Ray instance:

- Ray's fixed costs: starting the instance, and the round trip of a trivial task (mean over 200);
- a small training sweep (PPO on AUHStationKeep-v6, ``--trials`` trials, each evaluated on 2 short episodes):
  wall time, Ray / local ratios, and whether the metrics agree;
- a small BEM build (the tests' micro config: 16 pieces) and the CI evaluation of LQR (3 scenarios × 2 episodes).

On one machine Ray can only add overhead (start-up, worker imports, serialisation); the figures say how much,
so that one knows what a cluster must win back.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ENV = "auh_gym/AUHStationKeep-v6"


def _noop(x: int) -> int:
    return x


def timed(fn, *a, **k):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn(*a, **k)
    return out, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=4, help="trials of the sweep (seeds)")
    ap.add_argument("--timesteps", type=int, default=2048, help="training steps per trial")
    ap.add_argument("--cpus", type=int, default=2, help="CPUs of the Ray instance")
    args = ap.parse_args()

    import ray
    from tests.hydro.test_build_distributed import micro_config

    from agents.evaluate import evaluate, load_scenarios
    from agents.policies import policy_factory
    from agents.sweep import plan_trials, sweep
    from auh_runner.distributed import map_unordered
    from hydro.bem.build import build_database

    rows: list[tuple[str, float, float, float, str]] = []
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        conf = tmp / "ppo.yml"
        conf.write_text(yaml.safe_dump({ENV: {"policy": "MlpPolicy", "n_envs": 2, "n_timesteps": args.timesteps,
                                              "normalize": True, "n_steps": 128, "batch_size": 128, "n_epochs": 2,
                                              "policy_kwargs": {"net_arch": [32, 32]}}}))
        scen_file = tmp / "scen.yaml"
        scen_file.write_text(yaml.safe_dump({"env_id": ENV, "episodes": 2, "seed": 7, "scenarios": [
            {"name": "short", "options": {"hs_m": 0.5, "tp_s": 5.0}, "overrides": {"time_limit_s": 30.0}}]}))
        scen = load_scenarios(scen_file)
        trials = plan_trials("ppo", list(range(args.trials)), {}, env_id=ENV, config=str(conf),
                             eval_every=10**9, eval_episodes=1)

        def run_sweep(name: str, **kw):  # type: ignore[no-untyped-def]
            doc, secs = timed(sweep, trials, scen, tmp / name, progress=False, **kw)
            return [t["overall"] for t in doc["trials"]], secs

        local1, t_l1 = run_sweep("l1")
        local2, t_l2 = run_sweep("l2", jobs=2)
        cfg = micro_config()
        _, t_bem_local = timed(build_database, cfg, tmp / "bl.nc", tmp / "cl", n_jobs=2, progress=False)
        name, make = policy_factory("lqr")
        ci = load_scenarios(ROOT / "configs" / "eval" / "ci.yaml")
        ev_local, t_ev_local = timed(evaluate, name, make, ci, progress=False)

        _, t_init = timed(ray.init, num_cpus=args.cpus, include_dashboard=False, log_to_driver=False)
        list(map_unordered(_noop, list(range(2 * args.cpus)), backend="ray"))  # start the workers
        t0 = time.perf_counter()
        list(map_unordered(_noop, list(range(200)), backend="ray"))
        t_task = (time.perf_counter() - t0) / 200
        remote, t_r = run_sweep("r", backend="ray")
        _, t_bem_ray = timed(build_database, cfg, tmp / "br.nc", tmp / "cr", backend="ray", progress=False)
        ev_ray, t_ev_ray = timed(evaluate, name, make, ci, progress=False, backend="ray")
        ray.shutdown()

    same_sweep = json.dumps(local1) == json.dumps(remote) == json.dumps(local2)
    ev_local.pop("wall_time_s"), ev_ray.pop("wall_time_s")
    same_ev = json.dumps(ev_local, sort_keys=True) == json.dumps(ev_ray, sort_keys=True)
    rows.append((f"sweep: {args.trials} PPO trials × {args.timesteps} steps + evaluation", t_l1, t_l2, t_r,
                 "identical" if same_sweep else "DIFFERENT"))
    rows.append(("BEM build: micro config, 16 pieces", float("nan"), t_bem_local, t_bem_ray, "see tests"))
    rows.append(("evaluate: LQR on configs/eval/ci.yaml", t_ev_local, float("nan"), t_ev_ray,
                 "identical" if same_ev else "DIFFERENT"))
    print(f"Ray fixed costs: start a {args.cpus}-CPU local instance {t_init:.1f} s; "
          f"a trivial task's round trip {1e3 * t_task:.2f} ms (mean of 200, warm workers)")
    print(f"{'job':58s} {'local 1':>9s} {'local 2':>9s} {'Ray':>9s} {'Ray/best local':>15s}  results")
    for label, a, b, c, same in rows:
        best = min(x for x in (a, b) if x == x)
        fa = f"{a:8.1f}s" if a == a else f"{'—':>9s}"
        fb = f"{b:8.1f}s" if b == b else f"{'—':>9s}"
        print(f"{label:58s} {fa} {fb} {c:8.1f}s {c / best:14.2f}×  {same}")
    print(f"sweep per trial: {t_l1 / args.trials:.1f} s in one process, {t_l2 / args.trials:.1f} s with 2 local "
          f"processes, {t_r / args.trials:.1f} s on Ray (Ray − 2 local processes: {(t_r - t_l2) / args.trials:+.1f} s "
          "per trial: worker start-up and imports, run folders pickled back)")


if __name__ == "__main__":
    main()
