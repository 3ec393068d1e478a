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
    return root


def _report(args: argparse.Namespace) -> int:
    from hydro.report import write_report

    path = write_report(args.db, args.out)
    print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run ``auh``; user errors (bad values, missing files) print one line and exit with status 2."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError) as exc:
        print(f"auh: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
