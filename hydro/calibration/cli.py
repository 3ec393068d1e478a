"""``auh calibrate``: the calibration workflow (``--case --data --out``), ``synth``, ``simulate`` and ``effects``."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from hydro.constants import DOF_NAMES


class _EffectAction(argparse.Action):
    """``--effect ID`` starts a hidden effect; the ``--param NAME=VALUE`` after it belong to it."""

    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, value: Any,
                 option: str | None = None) -> None:
        items = list(getattr(ns, "hidden", None) or [])
        if option == "--effect":
            items.append((str(value), {}))
        else:
            if not items:
                parser.error("--param must follow the --effect it belongs to")
            name, sep, val = str(value).partition("=")
            try:
                items[-1][1][name.strip()] = float(val)
            except ValueError:
                parser.error(f"--param {value!r}: expected NAME=VALUE with a number")
            if not sep:
                parser.error(f"--param {value!r}: expected NAME=VALUE")
        ns.hidden = items


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``calibrate`` (and ``calibrate synth``, ``calibrate simulate``, ``calibrate effects``)."""
    p = sub.add_parser("calibrate", help="name the effect the model misses from measured RAOs, fit it, report",
                       description="Compare measured RAOs (tables or time series) with a case's model, name the "
                                   "missing effect(s) from the library, fit them and write DIR/report.json, "
                                   "report.md, before_after.png and corrected_case.yaml.")
    p.add_argument("--case", type=Path, help="calibration case YAML (configs/calibration/...)")
    p.add_argument("--data", type=Path, nargs="+", help="measured CSV file(s): RAO tables or time series")
    p.add_argument("--out", type=Path, help="output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (BEM solve on first use)")
    p.add_argument("--no-time-domain", action="store_true",
                   help="skip the time-domain runs of the measured conditions (time_domain.png, report section)")
    p.set_defaults(func=cmd_calibrate)
    cs = p.add_subparsers(dest="calibrate_cmd", required=False)
    s = cs.add_parser("synth", help="measured-style data from the model with hidden effects switched on")
    s.add_argument("--case", type=Path, required=True)
    s.add_argument("--effect", action=_EffectAction, dest="hidden", default=[], metavar="ID",
                   help="effect to hide in the data (repeatable; see `auh calibrate effects`)")
    s.add_argument("--param", action=_EffectAction, dest="hidden", metavar="NAME=VALUE",
                   help="a parameter of the --effect before it (unit as in the library)")
    s.add_argument("--noise", action="append", default=[], metavar="SIGMA",
                   help="standard deviation of the measurement noise in the data's own unit (deg/m, m/m); "
                        "UNIT=SIGMA (e.g. deg/m=0.5 m/m=0.005) gives one per unit; default 0")
    s.add_argument("--noise-rel", type=float, default=0.0, help="relative noise (fraction of the RAO), added in "
                                                                 "quadrature")
    s.add_argument("--seed", type=int, required=True)
    s.add_argument("--out", type=Path, required=True)
    s.set_defaults(func=cmd_synth)
    r = cs.add_parser("simulate", help="measured-style time series from the case in the time domain "
                                        "(regular waves, hidden effects, a simulation config's damping, noise)")
    r.add_argument("--case", type=Path, required=True)
    r.add_argument("--effect", action=_EffectAction, dest="hidden", default=[], metavar="ID",
                   help="effect to hide in the data (repeatable; see `auh calibrate effects`)")
    r.add_argument("--param", action=_EffectAction, dest="hidden", metavar="NAME=VALUE",
                   help="a parameter of the --effect before it (unit as in the library)")
    r.add_argument("--sim-config", type=Path, help="a simulation config whose damping (linear, quadratic, roll and "
                                                   "pitch ratio) the vehicle has (default: none beyond the case's)")
    r.add_argument("--noise-eta-m", type=float, default=0.001, help="wave gauge noise per sample, m (default 0.001)")
    r.add_argument("--noise-deg", type=float, default=0.05, help="attitude noise per sample, deg (default 0.05)")
    r.add_argument("--noise-m", type=float, default=0.001, help="translation noise per sample, m (default 0.001)")
    r.add_argument("--cycles", type=int, default=20, help="wave periods recorded per run after settling (20)")
    r.add_argument("--sample-hz", type=float, default=10.0, help="sampling rate of the record, Hz (10)")
    r.add_argument("--seed", type=int, required=True)
    r.add_argument("--out", type=Path, required=True)
    r.set_defaults(func=cmd_simulate)
    e = cs.add_parser("effects", help="print the effects library as JSON")
    e.set_defaults(func=cmd_effects)


def cmd_effects(args: argparse.Namespace) -> int:
    """Print the library."""
    from hydro.calibration.effects import library_json

    print(json.dumps(library_json(), indent=1, ensure_ascii=False))
    return 0


def parse_noise(items: list[str]) -> dict[str, float]:
    """``["0.5"]`` → the same σ for every unit; ``["deg/m=0.5", "m/m=0.005"]`` → per unit."""
    from hydro.calibration.data import UNITS

    out: dict[str, float] = {}
    for it in items:
        unit, sep, val = it.rpartition("=")
        try:
            v = float(val)
        except ValueError:
            raise ValueError(f"--noise {it!r}: expected SIGMA or UNIT=SIGMA with a number") from None
        if not v >= 0 or math.isinf(v):
            raise ValueError(f"--noise {it!r}: sigma must be finite and >= 0")
        if sep:
            if unit not in UNITS:
                raise ValueError(f"--noise {it!r}: unit {unit!r} unknown; allowed: {sorted(UNITS)}")
            out[unit] = v
        else:
            out.update(dict.fromkeys(UNITS, v))
    return out


def synthesize(case_path: Path, hidden: list[tuple[str, dict[str, float]]], noise: dict[str, float],
               noise_rel: float, seed: int, progress: bool = False) -> Any:
    """Observations of every condition of the case file with ``hidden`` effects, and the case."""
    from hydro.calibration.case import load_case
    from hydro.calibration.model import CaseModel

    case = load_case(case_path)
    obs, _ = synthesize_with_model(CaseModel(case, progress=progress), hidden, noise, noise_rel, seed)
    return obs, case


def every_condition(case: Any) -> tuple[np.ndarray, np.ndarray]:
    """Every period (s) at every wave height (m) of the case, as two aligned arrays, periods outermost."""
    return (np.repeat(np.asarray(case.periods_s), len(case.wave_heights_m)),
            np.tile(np.asarray(case.wave_heights_m), len(case.periods_s)))


def synthesize_with_model(model: Any, hidden: list[tuple[str, dict[str, float]]], noise: dict[str, float],
                          noise_rel: float, seed: int) -> tuple[Any, np.ndarray]:
    """Every condition of the model's case (each period at each wave height, each DOF), with phases.

    Returns the noisy observations and the noise-free truth (complex, SI) per row. Noise is complex
    Gaussian with standard deviation σ per component (so about σ on the amplitude), σ from ``noise``
    (per unit: ``{"deg/m": 0.5, "m/m": 0.005}``) and ``noise_rel`` × |RAO| in quadrature.
    """
    from hydro.calibration.data import UNITS, Observations, default_sigma
    from hydro.calibration.effects import get_effect
    from hydro.calibration.fit import Problem

    case = model.case
    effects = tuple(get_effect(i) for i, _ in hidden)
    thetas = tuple(e.check(p) for e, (_, p) in zip(effects, hidden, strict=True))
    per, hts = every_condition(case)
    dofs = [DOF_NAMES.index(d) for d in case.dofs]
    w = np.repeat(2 * math.pi / per, len(dofs))
    h = np.repeat(hts, len(dofs))
    dof = np.tile(dofs, len(per))
    units = tuple("deg/m" if DOF_NAMES[d] in ("roll", "pitch", "yaw") else "m/m" for d in dof)
    f = np.array([UNITS[u] for u in units])
    blank = Observations(w, h, dof, np.ones(len(w), dtype=complex), np.ones(len(w), dtype=bool), np.ones(len(w)),
                         units)
    clean = Problem(model, blank).predict(effects, thetas)
    sig = np.sqrt(np.array([noise.get(u, 0.0) for u in units]) ** 2 * f**2 + (noise_rel * np.abs(clean)) ** 2)
    rng = np.random.default_rng(seed)
    noisy = clean + sig * (rng.standard_normal(len(w)) + 1j * rng.standard_normal(len(w)))
    reported = np.where(sig > 0, sig, default_sigma(case, dof, np.abs(clean)))
    return Observations(w, h, dof, noisy, np.ones(len(w), dtype=bool), reported, units), clean


def cmd_synth(args: argparse.Namespace) -> int:
    """Write synthetic measured data."""
    from hydro.calibration.data import write_rao_table

    try:
        noise = parse_noise(args.noise)
        obs, case = synthesize(args.case, args.hidden or [], noise, args.noise_rel, args.seed, progress=True)
    except ValueError as exc:
        print(f"auh calibrate synth: {exc}", file=sys.stderr)
        return 2
    hidden = "; ".join(f"{i} {p}" for i, p in args.hidden) or "none"
    write_rao_table(obs, args.out, header=f"synthetic data of case {case.name} (auh calibrate synth, seed "
                                          f"{args.seed})\nhidden effects: {hidden}\nnoise: {args.noise or ['0']} "
                                          f"relative {args.noise_rel}")
    print(f"wrote {obs.n} conditions to {args.out}")
    return 0


def simulate_case(case_path: Path, hidden: list[tuple[str, dict[str, float]]], sim_config: Path | None,
                  noise: dict[str, float], seed: int, cycles: int = 20, sample_hz: float = 10.0) -> tuple[Any, Any]:
    """Time series of every period at every wave height of the case, and the case.

    The series: a DataFrame (:func:`hydro.calibration.timedomain.runs_frame`).
    """
    from hydro.calibration.case import load_case
    from hydro.calibration.effects import get_effect
    from hydro.calibration.fit import fill_terms, fixed_effects
    from hydro.calibration.model import CaseModel
    from hydro.calibration.timedomain import add_sim_damping, runs_frame, simulate_runs
    from hydro.sim.config import load_sim_config

    case = load_case(case_path)
    for name, v in noise.items():
        if not 0.0 <= v < math.inf:
            raise ValueError(f"--noise-{name.replace('_', '-')} = {v}: must be finite and >= 0")
    effects = tuple(get_effect(i) for i, _ in hidden)
    thetas = tuple(e.check(p) for e, (_, p) in zip(effects, hidden, strict=True))
    model = CaseModel(case, progress=False)
    per, hts = every_condition(case)
    amp = 0.5 * hts
    cond = model.at(2 * math.pi / per)
    terms = fill_terms(model, [*fixed_effects(case), *zip(effects, thetas, strict=True)], cond)
    if sim_config is not None:
        terms = add_sim_damping(terms, model, load_sim_config(sim_config).damping)
    runs = simulate_runs(model, cond, amp, terms, cycles=cycles, sample_hz=sample_hz)
    unsettled = [f"{2 * math.pi / r.omega:.3g}" for r in runs if not r.settled]
    if unsettled:
        raise ValueError(f"the runs at T = {', '.join(unsettled)} s did not settle; give the vehicle damping "
                         "(--sim-config, or a damping effect)")
    return runs_frame(runs, [DOF_NAMES.index(d) for d in case.dofs], noise, seed), case


def cmd_simulate(args: argparse.Namespace) -> int:
    """Write a measured-style time series."""
    from hydro.atomic import atomic_write

    noise = {"eta_m": args.noise_eta_m, "deg": args.noise_deg, "m": args.noise_m}
    try:
        df, case = simulate_case(args.case, args.hidden or [], args.sim_config, noise, args.seed, args.cycles,
                                 args.sample_hz)
    except (ValueError, FileNotFoundError) as exc:
        print(f"auh calibrate simulate: {exc}", file=sys.stderr)
        return 2
    hidden = "; ".join(f"{i} {p}" for i, p in args.hidden) or "none"
    head = (f"# time series of case {case.name} in the time domain (auh calibrate simulate, seed {args.seed})\n"
            f"# hidden effects: {hidden}; damping of {args.sim_config or 'the case alone'}\n"
            f"# noise per sample: eta {args.noise_eta_m} m, rotations {args.noise_deg} deg, translations "
            f"{args.noise_m} m; sampled at {args.sample_hz} Hz after each run settled\n")
    atomic_write(args.out, lambda fh: (fh.write(head), df.to_csv(fh, index=False, float_format="%.7g")))
    print(f"wrote {df['run'].nunique()} runs ({len(df)} samples) to {args.out}")
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Run the workflow and write the report."""
    from hydro.calibration.case import load_case
    from hydro.calibration.data import read_measurements
    from hydro.calibration.fit import calibrate
    from hydro.calibration.model import CaseModel
    from hydro.calibration.report import write_report

    missing = [n for n in ("case", "data", "out") if getattr(args, n) is None]
    if missing:
        print(f"auh calibrate: missing {', '.join('--' + m for m in missing)} (or use `auh calibrate synth` / "
              "`auh calibrate effects`)", file=sys.stderr)
        return 2
    try:
        case = load_case(args.case)
        obs = read_measurements(list(args.data), case)
        model = CaseModel(case, progress=not args.no_progress)
        result = calibrate(model, obs)
        if not args.no_time_domain:
            from hydro.calibration.timedomain import comparison

            result["time_domain"] = comparison(result["_prob"], result["_fit"], result)
    except (ValueError, FileNotFoundError) as exc:
        print(f"auh calibrate: {exc}", file=sys.stderr)
        return 2
    given = "the data's sigma column" if "sigma" in _columns(args.data) else (
        f"the case's assumption (σ = √({case.measurement.sigma_deg_m} deg/m or {case.measurement.sigma_m_m} m/m)² "
        f"+ ({case.measurement.sigma_rel} × RAO)²))")
    out = write_report(result, args.out, [str(p) for p in args.data], given)
    names = ", ".join(f"{e['id']} {e['parameters']}" for e in result["effects"]) or "nothing"
    print(f"verdict {result['verdict']}: {names}")
    print(f"mean relative RAO error {100 * result['baseline_error']:.1f} % -> {100 * result['final_error']:.1f} % "
          f"(leave-one-out {100 * result['loo_error']:.1f} %)")
    if "time_domain" in result:
        e = result["time_domain"]["error"]
        pct = {k: f"{100 * v:.1f} %" for k, v in e.items()}
        print(f"time domain: simulator {pct['td_sim_default']} as shipped, {pct['td_sim_calibrated']} with "
              f"sim_config.yaml ({pct['td_sim_calibrated_experiment']} with the experiment's effects); named effects "
              f"{pct['td_named']}")
    print(f"report in {out}/report.md")
    return 0


def _columns(paths: list[Path]) -> set[str]:
    import pandas as pd

    cols: set[str] = set()
    for p in paths:
        cols |= {c.strip() for c in pd.read_csv(p, comment="#", nrows=0).columns}
    return cols | ({"sigma"} if "t_s" in cols else set())
