"""The ``auh`` command: one entry point with subcommands (heavy imports happen per subcommand)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hydro.atomic import atomic_text


def build_parser() -> argparse.ArgumentParser:
    """The root parser with all subcommands."""
    from hydro.apps import cli as hydro_cli

    root = argparse.ArgumentParser(prog="auh", description="AUH recovery toolkit")
    sub = root.add_subparsers(dest="cmd", required=True)
    hydro_cli.add_parser(sub)
    hydro_cli.add_waves_parser(sub)
    hydro_cli.add_simulate_parser(sub)
    rep = sub.add_parser("report", help="the main job: RAO report and the reference study's comparisons")
    rep.add_argument("--db", type=Path, default=hydro_cli.DEFAULT_DB)
    rep.add_argument("--out", type=Path, default=Path("results/report"))
    rep.set_defaults(func=_report)
    al = sub.add_parser("allocation", help="plot the attainable wrench set of the wrench action's allocation")
    al.add_argument("--sim-config", type=Path, default=Path("configs/sim/default.yaml"))
    al.add_argument("--out", type=Path, default=Path("results/allocation/attainable_wrench.png"))
    al.set_defaults(func=_allocation)
    ev = sub.add_parser("evaluate", help="seeded rollouts of a policy over a scenario set, metrics to JSON")
    ev.add_argument("--policy", required=True,
                    help="pid, lqr, mpc, oracle (privileged), random, or the path of a trained policy")
    ev.add_argument("--scenarios", type=Path, default=Path("configs/eval/standard.yaml"))
    ev.add_argument("--episodes", type=int, default=None, help="per scenario (default: the scenario file's)")
    ev.add_argument("--seed", type=int, default=None, help="episode k uses seed + k (default: the file's)")
    ev.add_argument("--out", type=Path, required=True)
    hydro_cli.add_backend_arguments(ev)
    ev.add_argument("--chunk-episodes", type=int, default=None,
                    help="split each scenario into units of this many episodes (default: one unit per scenario)")
    ev.add_argument("--no-progress", action="store_true")
    ev.set_defaults(func=_evaluate)
    tr = sub.add_parser("train", help="train a policy with Stable-Baselines3 from an RL-Zoo-style config")
    tr.add_argument("--algo", required=True, choices=["ppo", "sac", "td3"])
    tr.add_argument("--config", default=None, help="hyperparameter YAML (default configs/agents/ALGO.yml)")
    tr.add_argument("--env-id", default="auh_gym/AUHRecovery-v6")
    tr.add_argument("--timesteps", type=int, default=None, help="default: the config's n_timesteps")
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--n-envs", type=int, default=None)
    tr.add_argument("--out", default=None, help="run folder (default runs/ALGO/ENV_seedS_TIME)")
    tr.add_argument("--resume", default=None, metavar="RUN", help="continue the run in this folder")
    tr.add_argument("--eval-every", type=int, default=50_000, help="steps between evaluations")
    tr.add_argument("--eval-episodes", type=int, default=16)
    tr.add_argument("--checkpoint-every", type=int, default=200_000)
    tr.add_argument("--no-progress", action="store_true")
    tr.set_defaults(func=_train)
    sw = sub.add_parser("sweep", help="train every grid point × seed, evaluate each, rank them in one leaderboard")
    sw.add_argument("--algo", required=True, choices=["ppo", "sac", "td3"])
    sw.add_argument("--config", default=None, help="hyperparameter YAML (default configs/agents/ALGO.yml)")
    sw.add_argument("--seeds", type=int, nargs="+", required=True, help="training seeds, e.g. --seeds 0 1 2")
    sw.add_argument("--grid", nargs="*", default=[], metavar="KEY=V1,V2",
                    help="hyperparameters to sweep over the config's, e.g. learning_rate=3e-4,1e-3 "
                         "policy_kwargs.net_arch=[[64,64],[128,128]] (all combinations)")
    sw.add_argument("--env-id", default="auh_gym/AUHRecovery-v6")
    sw.add_argument("--timesteps", type=int, default=None, help="per trial (default: the config's n_timesteps)")
    sw.add_argument("--n-envs", type=int, default=None)
    sw.add_argument("--eval-every", type=int, default=50_000, help="steps between a trial's periodic evaluations")
    sw.add_argument("--eval-episodes", type=int, default=16, help="episodes of a periodic evaluation")
    sw.add_argument("--scenarios", type=Path, default=Path("configs/eval/ci.yaml"),
                    help="the scenario set every trial's policy is evaluated on")
    sw.add_argument("--episodes", type=int, default=None, help="per scenario (default: the scenario file's)")
    sw.add_argument("--torch-threads", type=int, default=1, help="torch threads (and Ray CPUs) per trial")
    sw.add_argument("--jobs", type=int, default=1, help="local worker processes (default 1)")
    sw.add_argument("--out", type=Path, default=None, help="sweep folder (default runs/sweeps/ALGO_TIME)")
    hydro_cli.add_backend_arguments(sw)
    sw.add_argument("--no-progress", action="store_true")
    sw.set_defaults(func=_sweep)
    lb = sub.add_parser("leaderboard", help="several `auh evaluate` results as a Markdown table and plots")
    lb.add_argument("results", type=Path, nargs="+")
    lb.add_argument("--out", type=Path, default=Path("results/leaderboard"))
    lb.set_defaults(func=_leaderboard)
    sc = sub.add_parser("schema", help="write the YAML configs' JSON Schemas (editors check files against them)")
    sc.add_argument("--out", type=Path, default=Path("configs/schema"))
    sc.add_argument("--check", action="store_true", help="only report stale schemas (exit 1 if any)")
    sc.set_defaults(func=_schema)
    return root


def _allocation(args: argparse.Namespace) -> int:
    import tempfile

    from auh_gym.allocation import allocation_matrix, plot_attainable, wrench_scale
    from auh_gym.config import resolve
    from hydro.sim.config import load_sim_config

    thr = load_sim_config(resolve(str(args.sim_config))).thrusters
    _, alloc = allocation_matrix(thr)
    scale = wrench_scale(alloc, min(t.max_thrust_n for t in thr))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=args.out.parent, suffix=".png", delete=False) as tmp:
        plot_attainable(thr, tmp.name)
    Path(tmp.name).replace(args.out)
    print("wrench at action 1: " + ", ".join(f"{a} {v:.0f}" for a, v in zip("XYZKMN", scale, strict=True))
          + f" (N, N·m); figure {args.out}")
    return 0


def _schema(args: argparse.Namespace) -> int:
    from agents.schemas import stale_schemas, write_schemas

    if args.check:
        stale = stale_schemas(args.out)
        print(f"stale schemas in {args.out}: {stale} (run `auh schema`)" if stale else f"{args.out}: up to date")
        return 1 if stale else 0
    print("wrote " + ", ".join(str(p) for p in write_schemas(args.out)))
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from agents.evaluate import evaluate, load_scenarios, write_json
    from agents.policies import policy_factory

    scen = load_scenarios(args.scenarios)
    name, make = policy_factory(args.policy)
    doc = evaluate(name, make, scen, episodes=args.episodes, seed=args.seed, progress=not args.no_progress,
                   backend=args.backend, address=args.address, chunk_episodes=args.chunk_episodes,
                   max_retries=args.max_retries)
    out = write_json(doc, args.out)
    o = doc["overall"]
    print(f"{name}: success {100 * o['success_rate']:.0f} %, RMS position "
          f"{o['rms_position_m'] if o['rms_position_m'] is None else round(o['rms_position_m'], 3)} m, "
          f"collisions {o['collisions']}, breaches {o['breaches']} ({doc['wall_time_s']} s) -> {out}")
    return 0


def _train(args: argparse.Namespace) -> int:
    from agents.train import TrainArgs, train

    run = train(TrainArgs(algo=args.algo, env_id=args.env_id, config=args.config, timesteps=args.timesteps,
                          seed=args.seed, n_envs=args.n_envs, out=args.out, resume=args.resume,
                          eval_every=args.eval_every, eval_episodes=args.eval_episodes,
                          checkpoint_every=args.checkpoint_every, progress=not args.no_progress))
    print(f"wrote {run}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    import time

    from agents.evaluate import load_scenarios
    from agents.sweep import parse_grid, plan_trials, sweep
    from auh_runner.distributed import check_backend

    check_backend(args.backend)
    trials = plan_trials(args.algo, args.seeds, parse_grid(args.grid), env_id=args.env_id, config=args.config,
                         timesteps=args.timesteps, n_envs=args.n_envs, eval_every=args.eval_every,
                         eval_episodes=args.eval_episodes, torch_threads=args.torch_threads)
    scen = load_scenarios(args.scenarios)
    out = args.out or Path("runs/sweeps") / f"{args.algo}_{time.strftime('%Y%m%d-%H%M%S')}"
    doc = sweep(trials, scen, out, episodes=args.episodes, backend=args.backend, jobs=args.jobs,
                address=args.address, max_retries=args.max_retries, progress=not args.no_progress)
    best = doc["by_params"][0]
    point = ", ".join(f"{k}={v}" for k, v in best["params"].items()) or "the config's"
    print(f"{len(trials)} trials in {doc['wall_time_s']} s ({args.backend}); best grid point: {point} "
          f"(success {100 * (best['metrics']['success_rate']['mean'] or 0):.0f} % over seeds {best['seeds']}) "
          f"-> {out / 'sweep.md'}")
    return 0


def _leaderboard(args: argparse.Namespace) -> int:
    from agents.leaderboard import load_results, markdown, plots

    docs = load_results(args.results)
    table = markdown(docs)
    args.out.mkdir(parents=True, exist_ok=True)
    figs = plots(docs, args.out)
    md = args.out / "leaderboard.md"
    body = "# Leaderboard\n\n" + table + "\n" + "\n".join(f"![{f.stem}]({f.name})" for f in figs) + "\n"
    atomic_text(md, body)
    print(table)
    print(f"wrote {md} and {', '.join(str(f) for f in figs)}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from hydro.apps.report import write_report

    path = write_report(args.db, args.out)
    print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run ``auh``; user errors (bad values, missing files) print one line and exit with status 2."""
    from auh_runner.distributed import BackendUnavailableError, TaskFailedError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError, BackendUnavailableError) as exc:
        print(f"auh: error: {exc}", file=sys.stderr)
        return 2
    except TaskFailedError as exc:  # finished tasks are kept (cached): the same command resumes
        print(f"auh: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
