"""The ``auh hydro …`` commands."""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydro.atomic import atomic_path
from hydro.freq.defaults import STATION_MAP_DAMPING_RATIO

if TYPE_CHECKING:
    from hydro.freq.rao import ExtraDamping

DEFAULT_DB = Path("data/hydro/default.nc")
DEFAULT_CONFIG = Path("configs/hydro/default.yaml")
"""Assumed roll/pitch damping (fraction of critical) of station maps until calibration (issue 6) measures it."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``hydro`` and its subcommands on the root parser's subparsers."""
    from hydro.calibration import cli as calibration_cli

    calibration_cli.add_parser(sub)
    p = sub.add_parser("hydro", help="hydrodynamic database, RAOs, station maps")
    hs = p.add_subparsers(dest="hydro_cmd", required=True)

    b = hs.add_parser("build", help="solve the BEM problems and write the database (resumable)")
    b.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    b.add_argument("--out", type=Path, default=None, help="default: data/hydro/<config name>.nc")
    b.add_argument("--cache", type=Path, default=Path(".cache/hydro"),
                   help="per-piece cache folder (a stopped build resumes from it)")
    b.add_argument("--jobs", type=int, default=2, help="local worker processes (default 2)")
    add_backend_arguments(b)
    b.add_argument("--no-progress", action="store_true")
    b.set_defaults(func=cmd_build)

    r = hs.add_parser("rao", help="6-DOF motion RAO of the AUH at one position, as CSV + plot")
    r.add_argument("--position", nargs=3, type=float, metavar=("X", "Y", "Z"), required=True,
                   help="AUH CG in the ship frame, m (z up)")
    r.add_argument("--heading-deg", type=float, required=True, help="wave heading, deg (0 = following sea)")
    r.add_argument("--alone", action="store_true", help="the AUH alone, without the ship")
    r.add_argument("--db", type=Path, default=None, help=f"database (default: the --config's, else {DEFAULT_DB})")
    r.add_argument("--out", type=Path, required=True, help="CSV file; a PNG plot is written beside it")
    r.add_argument("--config", type=Path, default=None,
                   help="simulation config (configs/sim/*.yaml): take its damping, so that the RAO describes the "
                        "same model as `auh simulate --config` (quadratic drag linearised at its wave_amplitude_m)")
    r.add_argument("--linear-damping", nargs=6, type=float, default=None, metavar="B",
                   help="extra linear damping per DOF (N s/m, N m s/rad)")
    r.add_argument("--quadratic-damping", nargs=6, type=float, default=None, metavar="BQ",
                   help="extra quadratic damping per DOF (N s²/m², N m s²/rad²)")
    r.add_argument("--wave-amplitude-m", type=float, default=None,
                   help="amplitude for linearising quadratic damping, m (default 1)")
    r.add_argument("--roll-pitch-damping-ratio", type=float, default=None,
                   help="viscous roll/pitch damping as a fraction of critical (default 0: inviscid BEM)")
    r.set_defaults(func=cmd_rao)

    d = hs.add_parser("drift", help="mean (drift) wave loads on the AUH at one position, as CSV + plot")
    d.add_argument("--position", nargs=3, type=float, metavar=("X", "Y", "Z"), required=True,
                   help="AUH CG in the ship frame, m (z up)")
    d.add_argument("--heading-deg", type=float, required=True, help="wave heading, deg (0 = following sea)")
    d.add_argument("--alone", action="store_true", help="the AUH alone, without the ship")
    d.add_argument("--fixed", action="store_true", help="the AUH held still (default: moving on its RAO)")
    d.add_argument("--db", type=Path, default=None, help=f"database (default: the --config's, else {DEFAULT_DB})")
    d.add_argument("--config", type=Path, default=None,
                   help="simulation config: the RAO's damping, as for `auh hydro rao --config`")
    d.add_argument("--roll-pitch-damping-ratio", type=float, default=None,
                   help=f"roll/pitch damping of the RAO, fraction of critical (default {STATION_MAP_DAMPING_RATIO})")
    d.add_argument("--hs-m", type=float, default=None, help="also print the mean load in this sea: Hs, m")
    d.add_argument("--tp-s", type=float, default=None, help="… and Tp, s")
    d.add_argument("--spectrum", choices=("pm", "jonswap"), default="pm")
    d.add_argument("--out", type=Path, required=True, help="CSV file; a PNG plot is written beside it")
    d.set_defaults(func=cmd_drift, linear_damping=None, quadratic_damping=None, wave_amplitude_m=None)

    m = hs.add_parser("station-map", help="rank recovery positions by the AUH's significant motion")
    m.add_argument("--db", type=Path, default=DEFAULT_DB)
    m.add_argument("--hs-m", type=float, default=1.0, help="significant wave height, m")
    m.add_argument("--tp-s", type=float, default=6.0, help="peak period, s")
    m.add_argument("--spectrum", choices=("pm", "jonswap"), default="pm")
    m.add_argument("--heading-deg", type=float, default=0.0)
    m.add_argument("--z-m", type=float, default=-2.0, help="depth of the AUH CG, m (negative)")
    m.add_argument("--x-range-m", nargs=2, type=float, default=(-20.0, 20.0))
    m.add_argument("--y-range-m", nargs=2, type=float, default=(-14.0, 14.0))
    m.add_argument("--spacing-m", type=float, default=2.0)
    m.add_argument("--roll-pitch-damping-ratio", type=float, default=STATION_MAP_DAMPING_RATIO,
                   help="viscous roll/pitch damping as a fraction of critical; without it the inviscid roll and "
                        f"pitch resonances decide the ranking (default {STATION_MAP_DAMPING_RATIO})")
    m.add_argument("--out", type=Path, default=Path("results/station_map.csv"))
    m.set_defaults(func=cmd_station_map)

    c = hs.add_parser("convergence", help="how RAOs change with panel count (AUH alone and beside the ship)")
    c.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    c.add_argument("--out", type=Path, default=Path("results/convergence"))
    c.set_defaults(func=cmd_convergence)


def add_waves_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``auh waves`` (a seeded sea-state record)."""
    w = sub.add_parser("waves", help="synthesise a seeded sea-state record: CSV t_s, eta_m and a plot")
    w.add_argument("--spectrum", choices=("pm", "jonswap"), default="pm")
    w.add_argument("--hs-m", type=float, required=True, help="significant wave height, m")
    w.add_argument("--tp-s", type=float, required=True, help="peak period, s")
    w.add_argument("--gamma", type=float, default=None, help="JONSWAP peak enhancement (default: DNV rule)")
    w.add_argument("--duration-s", type=float, default=1800.0)
    w.add_argument("--dt-s", type=float, default=0.1)
    w.add_argument("--seed", type=int, default=0)
    w.add_argument("--heading-deg", type=float, default=0.0, help="mean wave heading, deg")
    w.add_argument("--n-components", type=int, default=200)
    w.add_argument("--random-amplitudes", action="store_true", help="Rayleigh amplitudes (Gaussian sea)")
    w.add_argument("--spreading", choices=("cos2s", "cosn"), default=None, help="short-crested sea")
    w.add_argument("--spreading-s", type=float, default=10.0)
    w.add_argument("--depth-m", type=float, default=math.inf)
    w.add_argument("--point", nargs=2, type=float, action="append", metavar=("X", "Y"), default=[],
                   help="also the elevation at this ship-frame point (m); repeatable")
    w.add_argument("--out", type=Path, required=True)
    w.set_defaults(func=cmd_waves)


DEFAULT_SIM_CONFIG = Path("configs/sim/default.yaml")


def add_simulate_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``auh simulate``."""
    s = sub.add_parser("simulate", help="uncontrolled (or fixed-thrust) AUH beside the ship in waves: CSV + plot")
    s.add_argument("--config", type=Path, default=DEFAULT_SIM_CONFIG, help="simulation config (configs/sim/)")
    s.add_argument("--db", type=Path, default=None, help="database (default: the config's)")
    kind = s.add_mutually_exclusive_group()
    kind.add_argument("--regular", action="store_true", help="a regular wave (--omega-rad-s, --amplitude-m)")
    kind.add_argument("--spectrum", choices=("pm", "jonswap"), default=None, help="an irregular sea (default pm)")
    s.add_argument("--omega-rad-s", type=float, default=None, help="regular-wave frequency, rad/s")
    s.add_argument("--amplitude-m", type=float, default=None, help="regular-wave amplitude, m")
    s.add_argument("--hs-m", type=float, default=None, help="significant wave height, m")
    s.add_argument("--tp-s", type=float, default=None, help="peak period, s")
    s.add_argument("--gamma", type=float, default=None, help="JONSWAP peak enhancement (default: DNV rule)")
    s.add_argument("--n-components", type=int, default=200)
    s.add_argument("--random-amplitudes", action="store_true", help="Rayleigh amplitudes (Gaussian sea)")
    s.add_argument("--heading-deg", type=float, required=True, help="wave heading, deg (0 = following sea)")
    s.add_argument("--position", nargs=3, type=float, metavar=("X", "Y", "Z"), required=True,
                   help="AUH start (CG), ship frame, m (z up)")
    s.add_argument("--duration-s", type=float, required=True)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--thrust-n", nargs=4, type=float, default=None, metavar="T", help="fixed thrust per thruster, N")
    s.add_argument("--vector-deg", nargs=4, type=float, default=None, metavar="D",
                   help="fixed vectoring angle per thruster, deg (toward +z)")
    s.add_argument("--buoyancy-ml", nargs=2, type=float, default=None, metavar="V",
                   help="buoyancy-engine volumes (held), ml")
    s.add_argument("--alone", action="store_true", help="the AUH alone, without the ship")
    s.add_argument("--out", type=Path, required=True, help="CSV file; a PNG plot is written beside it")
    s.set_defaults(func=cmd_simulate)


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run ``auh simulate``."""
    from hydro.apps.plots import plot_records
    from hydro.bem.database import HydroDatabase
    from hydro.sim.config import load_sim_config
    from hydro.sim.kernel import STATUS_OK
    from hydro.sim.run import (
        STATUS_TEXT,
        commands_from,
        describe,
        irregular_sea,
        regular_sea,
        significant,
        simulate,
        write_simulation_csv,
    )

    cfg = load_sim_config(args.config)
    db = HydroDatabase(_database_path(args))
    h = math.radians(args.heading_deg)
    if args.regular:
        for flag, v in (("--omega-rad-s", args.omega_rad_s), ("--amplitude-m", args.amplitude_m)):
            if v is None:
                raise ValueError(f"--regular needs {flag}")
        sea = regular_sea(db, args.omega_rad_s, args.amplitude_m, h)
        what = f"regular wave ω {args.omega_rad_s:g} rad/s, a {args.amplitude_m:g} m"
    else:
        for flag, v in (("--hs-m", args.hs_m), ("--tp-s", args.tp_s)):
            if v is None:
                raise ValueError(f"an irregular sea needs {flag} (or give --regular)")
        spectrum = args.spectrum or "pm"
        sea = irregular_sea(db, spectrum, args.hs_m, args.tp_s, h, args.seed, args.n_components, args.gamma,
                            args.random_amplitudes)
        what = f"{spectrum} Hs {args.hs_m:g} m, Tp {args.tp_s:g} s, seed {args.seed}"
    cmd = commands_from(args.thrust_n, args.vector_deg)
    rec = simulate(db, cfg, sea, args.position, args.duration_s, commands=cmd, buoyancy_ml=args.buoyancy_ml,
                   alone=args.alone, progress=sys.stderr.isatty())
    csv_path = write_simulation_csv(args.out, rec)
    series = {"AUH (two-layer time domain)": rec.auh}
    if not args.alone:
        series["ship (RAO superposition)"] = rec.ship
    png = plot_records(rec.t_s, series, f"AUH from ({', '.join(f'{v:g}' for v in args.position)}) m, {what}, "
                       f"heading {args.heading_deg:g}°", csv_path.with_suffix(".png"))
    print(f"wrote {csv_path} and {png}")
    print(f"AUH significant motion (4σ after the first quarter): {describe(significant(rec.auh))}")
    if rec.status != STATUS_OK:
        last = rec.t_s[np.isfinite(rec.auh[:, 0])][-1]
        hint = (f" (enlarge table.half_width_m / half_height_m in {args.config})" if rec.status == 1 else "")
        print(f"auh: warning: the simulation stopped at t = {last:.1f} s: the AUH {STATUS_TEXT[rec.status]}{hint}; "
              "the CSV ends there", file=sys.stderr)
        return 1
    return 0


def cmd_waves(args: argparse.Namespace) -> int:
    """Run ``auh waves``."""
    from hydro.apps.plots import plot_lines
    from hydro.sea.synthesis import synthesise
    from hydro.validation import check_range

    check_range("--duration-s", args.duration_s, 0.0, 1e6, lo_open=True)
    check_range("--dt-s", args.dt_s, 0.0, args.duration_s, lo_open=True)
    sea = synthesise(args.spectrum, args.hs_m, args.tp_s, seed=args.seed, n_components=args.n_components,
                     heading=math.radians(args.heading_deg), random_amplitudes=args.random_amplitudes,
                     spreading_kind=args.spreading, spreading_s=args.spreading_s, depth_m=args.depth_m,
                     gamma=args.gamma)
    t = np.arange(0.0, args.duration_s + 0.5 * args.dt_s, args.dt_s)
    cols = {"eta_m": sea.elevation(t)}
    for x, y in args.point:
        cols[f"eta_m_at_{x:g}_{y:g}"] = sea.elevation(t, x, y)
    with atomic_path(args.out) as tmp, tmp.open("w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["t_s", *cols])
        for n, tn in enumerate(t):
            wr.writerow([f"{tn:.4f}", *(f"{c[n]:.6f}" for c in cols.values())])
    shown = t <= min(args.duration_s, 600.0)
    png = plot_lines(t[shown], {k: v[shown] for k, v in cols.items()}, "t (s)", "η (m)",
                     f"{args.spectrum} Hs {args.hs_m:g} m, Tp {args.tp_s:g} s, seed {args.seed}; record Hs = "
                     f"{4 * cols['eta_m'].std():.3f} m", args.out.with_suffix(".png"))
    print(f"wrote {args.out} and {png}")
    return 0


def add_backend_arguments(p: argparse.ArgumentParser) -> None:
    """``--backend``, ``--address`` and ``--max-retries``, the same on every command that can scale out."""
    from auh_runner.distributed import BACKENDS, DEFAULT_MAX_RETRIES

    p.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local processes (default) or a Ray cluster (needs pip install 'auh-recovery[distributed]')")
    p.add_argument("--address", default=None,
                   help="Ray cluster address (default: $RAY_ADDRESS, else a private local Ray instance)")
    p.add_argument("--max-retries", type=int, default=DEFAULT_MAX_RETRIES,
                   help=f"retries of a failed task (default {DEFAULT_MAX_RETRIES})")


def cmd_build(args: argparse.Namespace) -> int:
    """Run ``auh hydro build``."""
    from hydro.bem.build import build_database
    from hydro.bem.config import load_hydro_config

    cfg = load_hydro_config(args.config)
    out = args.out or Path("data/hydro") / f"{cfg.name}.nc"
    path, secs = build_database(cfg, out, args.cache, n_jobs=args.jobs, progress=not args.no_progress,
                                backend=args.backend, address=args.address, max_retries=args.max_retries)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB) in {secs:.0f} s ({args.backend} backend)")
    return 0


def _extra_damping(args: argparse.Namespace) -> ExtraDamping:
    from hydro.freq.rao import ExtraDamping

    flags = {"--linear-damping": args.linear_damping, "--quadratic-damping": args.quadratic_damping,
             "--wave-amplitude-m": args.wave_amplitude_m, "--roll-pitch-damping-ratio": args.roll_pitch_damping_ratio}
    if args.config is not None:
        given = [k for k, v in flags.items() if v is not None]
        if given:
            raise ValueError(f"{', '.join(given)} and --config both set the damping; give one of them")
        from hydro.sim.config import load_sim_config
        from hydro.sim.run import rao_damping

        return rao_damping(load_sim_config(args.config))
    return ExtraDamping(linear=tuple(args.linear_damping or (0.0,) * 6),
                        quadratic=tuple(args.quadratic_damping or (0.0,) * 6),
                        wave_amplitude_m=1.0 if args.wave_amplitude_m is None else args.wave_amplitude_m,
                        roll_pitch_damping_ratio=args.roll_pitch_damping_ratio or 0.0)


def _database_path(args: argparse.Namespace) -> Path:
    """--db, else the --config's database, else the default."""
    if args.db is not None:
        return Path(args.db)
    if getattr(args, "config", None) is not None:
        from hydro.sim.config import load_sim_config

        return Path(load_sim_config(args.config).database)
    return DEFAULT_DB


def write_rao_csv(path: Path, omegas: np.ndarray, raos: np.ndarray) -> Path:
    """Write the long-format RAO CSV (columns omega_rad_s, dof, amplitude, unit, phase_deg) atomically."""
    from hydro.freq.rao import rao_rows

    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["omega_rad_s", "dof", "amplitude", "unit", "phase_deg"])
        for row in rao_rows(omegas, raos):
            w.writerow([f"{row[0]:.6g}", row[1], f"{row[2]:.6g}", row[3], f"{row[4]:.3f}"])
    return path


def cmd_rao(args: argparse.Namespace) -> int:
    """Run ``auh hydro rao``."""
    from hydro.apps.plots import plot_raos
    from hydro.bem.database import HydroDatabase
    from hydro.freq.rao import auh_rao

    damping = _extra_damping(args)
    db = HydroDatabase(_database_path(args))
    h = math.radians(args.heading_deg)
    db.check_position(args.position)
    db.check_heading(h)
    raos = np.array([auh_rao(db, args.position, w, h, alone=args.alone, damping=damping) for w in db.omegas])
    csv_path = write_rao_csv(args.out, db.omegas, raos)
    label = "AUH alone" if args.alone else "AUH beside ship"
    title = f"{label} at ({', '.join(f'{v:g}' for v in args.position)}) m, heading {args.heading_deg:g}°"
    png = plot_raos(db.omegas, {label: raos}, title, csv_path.with_suffix(".png"))
    print(f"wrote {csv_path} and {png}")
    return 0


DRIFT_COLUMNS = ("omega_rad_s", "dof", "drift_earth", "drift_body", "unit")


def write_drift_csv(path: Path, omegas: np.ndarray, earth: np.ndarray, body: np.ndarray) -> Path:
    """Write the long-format drift CSV (columns of :data:`DRIFT_COLUMNS`) atomically."""
    from hydro.constants import DOF_NAMES

    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(DRIFT_COLUMNS)
        for n, om in enumerate(omegas):
            for i, dof in enumerate(DOF_NAMES):
                w.writerow([f"{om:.6g}", dof, f"{earth[n, i]:.6g}", f"{body[n, i]:.6g}", "N m/m2" if i > 2 else "N/m2"])
    return path


def cmd_drift(args: argparse.Namespace) -> int:
    """Run ``auh hydro drift``."""
    from hydro.apps.plots import plot_drift
    from hydro.bem.database import HydroDatabase
    from hydro.bem.drift import spectral_mean
    from hydro.freq.drift import auh_drift
    from hydro.sea.spectra import spectrum

    if args.roll_pitch_damping_ratio is None and args.config is None:
        args.roll_pitch_damping_ratio = STATION_MAP_DAMPING_RATIO
    if (args.hs_m is None) != (args.tp_s is None):
        raise ValueError("--hs-m and --tp-s go together (the sea of the mean load); give both or neither")
    damping = _extra_damping(args)
    db = HydroDatabase(_database_path(args))
    h = math.radians(args.heading_deg)
    db.check_position(args.position)
    db.check_heading(h)
    res = auh_drift(db, args.position, db.omegas, h, damping=damping, fixed=args.fixed,
                    model="alone" if args.alone else "blend")
    csv_path = write_drift_csv(args.out, res.omegas, res.earth, res.body)
    label = ("AUH alone" if args.alone else "AUH beside ship") + (", held" if args.fixed else ", free")
    where = ", ".join(f"{v:g}" for v in args.position)
    title = f"Mean drift load, {label}, at ({where}) m, heading {args.heading_deg:g}°"
    png = plot_drift(res.omegas, {"earth axes": res.earth, "body axes": res.body}, title, csv_path.with_suffix(".png"))
    print(f"wrote {csv_path} and {png}")
    if args.hs_m is not None:
        s = spectrum(args.spectrum, res.omegas, args.hs_m, args.tp_s)
        for frame, loads in (("earth", res.earth), ("body", res.body)):
            mean = spectral_mean(res.omegas, loads, s)
            print(f"mean load in {args.spectrum} Hs {args.hs_m:g} m, Tp {args.tp_s:g} s ({frame} axes): "
                  f"F = ({mean[0]:.3g}, {mean[1]:.3g}, {mean[2]:.3g}) N, M = ({mean[3]:.3g}, {mean[4]:.3g}, "
                  f"{mean[5]:.3g}) N m (components within {res.omegas[0]:g}–{res.omegas[-1]:g} rad/s)")
    return 0


def cmd_station_map(args: argparse.Namespace) -> int:
    """Run ``auh hydro station-map``."""
    from hydro.apps.plots import plot_station_map
    from hydro.bem.database import HydroDatabase
    from hydro.freq.stations import ranked, station_map, write_station_csv
    from hydro.validation import check_range

    db = HydroDatabase(args.db)
    if args.spacing_m <= 0:
        raise ValueError(f"--spacing-m = {args.spacing_m}; allowed: > 0")
    check_range("--z-m", args.z_m, float(db.alone_z[0]), min(float(db.alone_z[-1]),
                                                           -(db.auh.half_height + db.auh.bg) - 1e-9))
    xs = np.arange(args.x_range_m[0], args.x_range_m[1] + 1e-9, args.spacing_m)
    ys = np.arange(args.y_range_m[0], args.y_range_m[1] + 1e-9, args.spacing_m)
    h = db.check_heading(math.radians(args.heading_deg))
    from hydro.freq.rao import ExtraDamping

    res = station_map(db, xs, ys, args.z_m, h, args.hs_m, args.tp_s, args.spectrum,
                      damping=ExtraDamping(roll_pitch_damping_ratio=args.roll_pitch_damping_ratio))
    write_station_csv(args.out, res)
    png = plot_station_map(res, db, f"Hs {args.hs_m:g} m, Tp {args.tp_s:g} s ({args.spectrum}), heading "
                           f"{args.heading_deg:g}°, z {args.z_m:g} m, roll/pitch ζ {args.roll_pitch_damping_ratio:g}",
                           args.out.with_suffix(".png"))
    if not res["valid"].any():
        raise ValueError(f"no station of --x-range-m {args.x_range_m} × --y-range-m {args.y_range_m} at --z-m "
                         f"{args.z_m} lies in the database's area outside the hull")
    best = ranked(res)[:5]
    print("best stations (x, y, rim index m):", ", ".join(f"({x:g}, {y:g}): {v:.3f}" for x, y, v in best))
    print(f"wrote {args.out} and {png}")
    return 0


def cmd_convergence(args: argparse.Namespace) -> int:
    """Run ``auh hydro convergence``."""
    from hydro.apps.convergence import run_convergence

    run_convergence(args.config, args.out)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point for ``python -m hydro.apps.cli``."""
    root = argparse.ArgumentParser(prog="auh")
    sub = root.add_subparsers(dest="cmd", required=True)
    add_parser(sub)
    args = root.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
