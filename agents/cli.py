"""The ``auh`` command: one entry point with subcommands (heavy imports happen per subcommand)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def build_parser() -> argparse.ArgumentParser:
    """The root parser with all subcommands."""
    from hydro import cli as hydro_cli

    root = argparse.ArgumentParser(prog="auh", description="AUH recovery toolkit")
    sub = root.add_subparsers(dest="cmd", required=True)
    hydro_cli.add_parser(sub)
    hydro_cli.add_waves_parser(sub)
    hydro_cli.add_simulate_parser(sub)
    rep = sub.add_parser("report", help="the main job: RAO report and the reference study's comparisons")
    rep.add_argument("--db", type=Path, default=hydro_cli.DEFAULT_DB)
    rep.add_argument("--out", type=Path, default=Path("results/report"))
    rep.set_defaults(func=_report)
    ev = sub.add_parser("evaluate", help="seeded rollouts of a policy over a scenario set, metrics to JSON")
    ev.add_argument("--policy", required=True, help="pid, lqr, random, or the path of a trained policy")
    ev.add_argument("--scenarios", type=Path, default=Path("configs/eval/standard.yaml"))
    ev.add_argument("--episodes", type=int, default=None, help="per scenario (default: the scenario file's)")
    ev.add_argument("--seed", type=int, default=None, help="episode k uses seed + k (default: the file's)")
    ev.add_argument("--out", type=Path, required=True)
    ev.add_argument("--no-progress", action="store_true")
    ev.set_defaults(func=_evaluate)
    tr = sub.add_parser("train", help="train a policy with Stable-Baselines3 from an RL-Zoo-style config")
    tr.add_argument("--algo", required=True, choices=["ppo", "sac", "td3"])
    tr.add_argument("--config", default=None, help="hyperparameter YAML (default configs/agents/ALGO.yml)")
    tr.add_argument("--env-id", default="auh_gym/AUHRecovery-v0")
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
    lb = sub.add_parser("leaderboard", help="several `auh evaluate` results as a Markdown table and plots")
    lb.add_argument("results", type=Path, nargs="+")
    lb.add_argument("--out", type=Path, default=Path("results/leaderboard"))
    lb.set_defaults(func=_leaderboard)
    return root


def _evaluate(args: argparse.Namespace) -> int:
    from agents.evaluate import evaluate, load_scenarios, write_json
    from agents.policies import policy_factory

    scen = load_scenarios(args.scenarios)
    name, make = policy_factory(args.policy)
    doc = evaluate(name, make, scen, episodes=args.episodes, seed=args.seed, progress=not args.no_progress)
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


def _leaderboard(args: argparse.Namespace) -> int:
    from agents.leaderboard import load_results, markdown, plots

    docs = load_results(args.results)
    table = markdown(docs)
    args.out.mkdir(parents=True, exist_ok=True)
    figs = plots(docs, args.out)
    md = args.out / "leaderboard.md"
    body = "# Leaderboard\n\n" + table + "\n" + "\n".join(f"![{f.stem}]({f.name})" for f in figs) + "\n"
    tmp = md.with_suffix(".md.tmp")
    tmp.write_text(body)
    tmp.replace(md)
    print(table)
    print(f"wrote {md} and {', '.join(str(f) for f in figs)}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from hydro.report import write_report

    path = write_report(args.db, args.out)
    print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run ``auh``; user errors (bad values, missing files) print one line and exit with status 2."""
    from hydro.distributed import BackendUnavailableError, TaskFailedError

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
