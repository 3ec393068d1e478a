"""The synthetic calibration study: is every effect in the library named from data in which it is hidden?

For every effect at its two sizes (``Effect.sizes``) and two noise levels, ``--trials`` seeded data sets of
the synthetic design (``configs/calibration/flume_synthetic.yaml``: 5 motions with phases, 9 periods,
2 wave heights) are made with the effect hidden and calibrated. Printed per cell and overall: how often the
right effect is named (target ≥ 90 %), the median relative error of its size parameter (target ≤ 10 %),
the median shrink of the gap between the model and the noise-free truth (target ≥ 70 %); on data with no
hidden effect, how often nothing is named (target ≥ 95 %); and on the reference study's own design (roll
amplitudes only, one wave height: ``configs/calibration/flume_table4.yaml``), how often linear against quadratic
roll damping comes out ``ambiguous``. Without the inverse crime: free-flooding water hidden in a BEM solve of the
changed disc hull (``configs/calibration/flume_synthetic_disc.yaml``), not in the effect the model fits; quadratic
roll or pitch drag hidden in time series of the time-domain model (``configs/calibration/flume_synthetic_damped.yaml``,
read by the measured data's time-series path); and the flume's walls in the truth (``flume_table4_walls.yaml``'s
BEM with images), alone or with free-flooding water hidden, fitted by the model without walls.

    python bench/bench_calibration.py [--trials 10] [--jobs 2] [--out results/bench/calibration.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CASE = ROOT / "configs" / "calibration" / "flume_synthetic.yaml"
TABLE4_CASE = ROOT / "configs" / "calibration" / "flume_table4.yaml"
NOISE = {"low": ({"deg/m": 0.5, "m/m": 0.005}, 0.0), "high": ({"deg/m": 1.5, "m/m": 0.015}, 0.0)}
"""Measurement noise of the two levels: σ per component of the complex RAO in the data's units, and relative."""
TABLE4_NOISE = {"table4": ({"deg/m": 1.0, "m/m": 0.01}, 0.05)}
"""The uncertainty flume_table4.yaml assumes for Table 4 (1 deg/m and 5 %, in quadrature)."""

_STATE: dict = {}


def _model(single_height: bool) -> object:
    from hydro.calibration.case import load_case
    from hydro.calibration.model import CaseModel, load_coefficients

    key = "table4" if single_height else "synthetic"
    if key not in _STATE:
        case = load_case(TABLE4_CASE if single_height else CASE)
        if single_height:
            case = dataclasses.replace(case, wave_heights_m=(0.2,))
        _STATE[key] = CaseModel(case, coefficients=load_coefficients(case, progress=False))
    return _STATE[key]


def trial(job: tuple[str | None, dict[str, float], str, int, bool]) -> dict:
    """One synthetic data set calibrated; what was named against what was hidden."""
    from hydro.calibration.cli import synthesize_with_model
    from hydro.calibration.fit import Problem, calibrate

    effect_id, params, noise, seed, single = job
    model = _model(single)
    hidden = [(effect_id, params)] if effect_id else []
    absolute, rel = (NOISE | TABLE4_NOISE)[noise]
    obs, truth = synthesize_with_model(model, hidden, absolute, rel, seed)
    if single:  # amplitudes only, like Table 4
        obs = dataclasses.replace(obs, value=np.abs(obs.value).astype(complex), has_phase=np.zeros(obs.n, bool))
    res = calibrate(model, obs)
    fit, prob = res.pop("_fit"), res.pop("_prob")
    assert isinstance(prob, Problem)
    a = np.abs(truth)
    base_gap = float(np.mean(np.abs(np.abs(prob.predict()) - a) / a))
    final_gap = float(np.mean(np.abs(np.abs(prob.predict(fit.effects, fit.thetas)) - a) / a))
    named = [e["id"] for e in res["effects"]]
    out = {"effect": effect_id, "params": params, "noise": noise, "seed": seed, "verdict": res["verdict"],
           "named": named, "gap_shrink": 1.0 - final_gap / base_gap if base_gap > 0 else 0.0,
           "baseline_error": res["baseline_error"], "final_error": res["final_error"]}
    if effect_id and named and named[0] == effect_id:
        (name, true), = list(params.items())[:1]
        out["param_rel_error"] = abs(res["effects"][0]["parameters"][name] - true) / abs(true)
    if single:
        out["look_alikes"] = [x["effects"][-1] for e in res["effects"] for x in e["evidence"]["look_alikes"]]
    return out


DISC_CASE = ROOT / "configs" / "calibration" / "flume_synthetic_disc.yaml"


def _disc_models(dv: float) -> tuple[object, object]:
    """The disc model, and the truth: a BEM solve of the disc with ``dv`` m³ more water inside, the hull in place."""
    from hydro.bem.bodies import AUH
    from hydro.calibration.case import load_case
    from hydro.calibration.model import CaseModel

    if ("disc", dv) not in _STATE:
        base = load_case(DISC_CASE)
        a0 = AUH(base.auh, base.water)
        auh1 = dataclasses.replace(base.auh, free_flooding_volume_m3=a0.flood_volume + dv, allow_net_buoyancy=True)
        a1 = AUH(auh1, base.water)
        changed = dataclasses.replace(base, name=f"disc_flooded_{dv:g}", auh=auh1,
                                      cg_above_bottom_m=base.cg_above_bottom_m + a0.bg - a1.bg,
                                      bem=dataclasses.replace(base.bem, coefficients=""))  # the user cache
        _STATE[("disc", dv)] = (CaseModel(base, progress=False), CaseModel(changed, progress=False))
    return _STATE[("disc", dv)]


def crime_free_trial(job: tuple[float, str, int]) -> dict:
    """Free-flooding water hidden in a BEM solve of the changed disc, not in the effect; the disc model fits it."""
    from hydro.calibration.cli import synthesize_with_model
    from hydro.calibration.fit import calibrate

    dv, noise, seed = job
    model, truth_model = _disc_models(dv)
    absolute, rel = NOISE[noise]
    obs, _ = synthesize_with_model(truth_model, [], absolute, rel, seed)
    res = calibrate(model, obs)
    named = [e["id"] for e in res["effects"]]
    out = {"effect": "free_flooding_volume (BEM of the changed body)", "dv": dv, "noise": noise, "seed": seed,
           "verdict": res["verdict"], "named": named, "baseline_error": res["baseline_error"],
           "final_error": res["final_error"], "loo_error": res["loo_error"]}
    if named[:1] == ["free_flooding_volume"]:
        out["param_rel_error"] = abs(res["effects"][0]["parameters"]["volume_m3"] - dv) / dv
    return out


TD_CASE = ROOT / "configs" / "calibration" / "flume_synthetic_damped.yaml"
TD_EFFECTS = ("roll_quadratic_damping", "pitch_quadratic_damping")
"""Effects hidden in the time-domain trials: nonlinear ones, which the frequency domain only linearises."""
TD_NOISE = {"eta_m": 0.001, "deg": 0.05, "m": 0.001}
"""Noise per sample of the time-domain trials: wave gauge and translations 1 mm, attitude 0.05 deg."""


def time_domain_trial(job: tuple[str | None, float, int]) -> dict:
    """Time series from the time-domain model with a nonlinear effect hidden, through the time-series path."""
    import tempfile

    from hydro.calibration.case import load_case
    from hydro.calibration.cli import simulate_case
    from hydro.calibration.data import read_measurements
    from hydro.calibration.fit import calibrate
    from hydro.calibration.model import CaseModel

    effect_id, size, seed = job
    hidden = [(effect_id, {"coefficient": size})] if effect_id else []
    df, case = simulate_case(TD_CASE, hidden, None, TD_NOISE, seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "series.csv"
        df.to_csv(path, index=False)
        obs = read_measurements([path], case)
    if "td" not in _STATE:
        _STATE["td"] = CaseModel(load_case(TD_CASE), progress=False)
    res = calibrate(_STATE["td"], obs)
    named = [e["id"] for e in res["effects"]]
    out = {"effect": effect_id, "size": size, "seed": seed, "verdict": res["verdict"], "named": named,
           "baseline_error": res["baseline_error"], "final_error": res["final_error"]}
    if effect_id and named[:1] == [effect_id]:
        out["param_rel_error"] = abs(res["effects"][0]["parameters"]["coefficient"] - size) / size
    return out


WALLS_CASE = ROOT / "configs" / "calibration" / "flume_table4_walls.yaml"


def walls_trial(job: tuple[float, str, int]) -> dict:
    """Data from the walled BEM (Table 4's case, roll with phases at both heights) with free-flooding water hidden
    (``dv`` m³; 0: the walls alone), fitted by the model without walls."""
    from hydro.calibration.case import load_case
    from hydro.calibration.cli import synthesize_with_model
    from hydro.calibration.fit import calibrate
    from hydro.calibration.model import CaseModel

    dv, noise, seed = job
    if "walls" not in _STATE:
        _STATE["walls"] = (CaseModel(load_case(WALLS_CASE), progress=False),
                           CaseModel(load_case(TABLE4_CASE), progress=False))
    truth, model = _STATE["walls"]
    absolute, rel = NOISE[noise]
    obs, _ = synthesize_with_model(truth, [("free_flooding_volume", {"volume_m3": dv})] if dv else [], absolute,
                                   rel, seed)
    res = calibrate(model, obs)
    named = [e["id"] for e in res["effects"]]
    out = {"effect": "walls" + (" + free_flooding_volume" if dv else " alone"), "dv": dv, "noise": noise,
           "seed": seed, "verdict": res["verdict"], "named": named, "final_error": res["final_error"]}
    if dv and named[:1] == ["free_flooding_volume"]:
        out["param_rel_error"] = abs(res["effects"][0]["parameters"]["volume_m3"] - dv) / dv
    return out


def _tally(rs: list[dict], effect_id: str | None) -> tuple[float, float, list[str]]:
    """Of a cell's trials: the fraction naming ``effect_id`` first (None: naming nothing), its size's median
    relative error, and the other outcomes (verdict: names)."""
    ok = [r for r in rs if (r["verdict"] == "named" and r["named"][:1] == [effect_id] if effect_id
                            else not r["named"])]
    perr = [r["param_rel_error"] for r in rs if "param_rel_error" in r]
    wrong = sorted({f"{r['verdict']}:{'+'.join(r['named'])}" for r in rs if r not in ok})
    return len(ok) / len(rs), float(np.median(perr)) if perr else math.nan, wrong


def main() -> int:
    """Run the study and print its figures."""
    from hydro.calibration.effects import LIBRARY

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10, help="data sets per (effect, size, noise) cell")
    ap.add_argument("--null-trials", type=int, default=60, help="data sets with no hidden effect")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench" / "calibration.json")
    args = ap.parse_args()
    jobs = []
    for e in LIBRARY.values():
        for size in e.sizes:
            for noise in NOISE:
                for t in range(args.trials):
                    jobs.append((e.id, {e.parameters[0].name: size}, noise, 1000 * t + 7, False))
    nulls = [(None, {}, noise, 5000 + t, False) for noise in NOISE for t in range(args.null_trials // 2)]
    pairs = (("roll_linear_damping", "damping_ratio", (0.05, 0.2)),
             ("roll_quadratic_damping", "coefficient", (15.0, 60.0)),
             ("wave_height_error", "scale_error", (0.05, 0.15)), ("attitude_sensor_bias", "scale_error", (0.05, 0.15)))
    amb = [(eid, {name: v}, noise, 9000 + t, True) for eid, name, sizes in pairs
           for v in sizes for noise in (*NOISE, *TABLE4_NOISE) for t in range(args.trials)]
    flood_sizes = LIBRARY["free_flooding_volume"].sizes  # m³ of water hidden in the changed disc's BEM
    crime_free = [(dv, noise, 7000 + t) for dv in flood_sizes for noise in NOISE for t in range(args.trials)]
    td_jobs = [(eid, size, 11000 + t) for eid in TD_EFFECTS for size in LIBRARY[eid].sizes
               for t in range(args.trials)] + [(None, 0.0, 12000 + t) for t in range(args.trials)]
    walls_jobs = [(dv, noise, 13000 + t) for dv in (0.0, *flood_sizes) for noise in NOISE for t in range(args.trials)]
    t0 = time.time()
    with Pool(args.jobs) as pool:
        results = list(pool.imap(trial, jobs + nulls + amb, chunksize=2))
        crime_res = list(pool.imap(crime_free_trial, crime_free, chunksize=max(1, args.trials)))
        td_res = list(pool.imap(time_domain_trial, td_jobs, chunksize=2))
        walls_res = list(pool.imap(walls_trial, walls_jobs, chunksize=2))
    wall = time.time() - t0
    main_res = results[:len(jobs)]
    null_res = results[len(jobs):len(jobs) + len(nulls)]
    amb_res = results[len(jobs) + len(nulls):]
    print(f"{len(results)} calibrations in {wall:.0f} s ({wall / len(results):.2f} s each on {args.jobs} processes)\n")
    print(f"{'effect':32s} {'size':>8s} {'noise':>5s} {'named':>6s} {'param err':>9s} {'gap shrink':>10s}  "
          "verdicts / wrong names")
    cells = []
    for e in LIBRARY.values():
        for size in e.sizes:
            for noise in NOISE:
                rs = [r for r in main_res if r["effect"] == e.id and r["params"][e.parameters[0].name] == size
                      and r["noise"] == noise]
                rate, perr, wrong = _tally(rs, e.id)
                cell = {"effect": e.id, "size": size, "noise": noise, "named_rate": rate,
                        "param_median_rel_error": perr,
                        "gap_shrink_median": float(np.median([r["gap_shrink"] for r in rs]))}
                cells.append(cell)
                print(f"{e.id:32s} {size:8.4g} {noise:>5s} {100 * cell['named_rate']:5.0f}% "
                      f"{100 * cell['param_median_rel_error']:8.1f}% {100 * cell['gap_shrink_median']:9.0f}%  "
                      f"{', '.join(wrong)[:80]}")
    named_all = np.mean([c["named_rate"] for c in cells])
    good_cells = np.mean([c["named_rate"] >= 0.9 for c in cells])
    perr_all = float(np.nanmedian([c["param_median_rel_error"] for c in cells]))
    shrink_all = float(np.median([c["gap_shrink_median"] for c in cells]))
    null_ok = np.mean([not r["named"] for r in null_res])
    amb_rows = []
    for eid in dict.fromkeys(r["effect"] for r in amb_res):
        for noise in (*NOISE, *TABLE4_NOISE):
            rs = [r for r in amb_res if r["effect"] == eid and r["noise"] == noise]
            amb_rows.append({"effect": eid, "noise": noise,
                             "ambiguous": np.mean([r["verdict"] == "ambiguous" for r in rs]),
                             "named_right": np.mean([r["verdict"] == "named" and r["named"][:1] == [eid] for r in rs]),
                             "look_alikes": sorted({x for r in rs for x in r.get("look_alikes", [])})})
    print(f"\nright effect named: {100 * named_all:.1f} % of {len(main_res)} trials; cells at >= 90 %: "
          f"{100 * good_cells:.0f} % of {len(cells)} (target: every cell >= 90 %)")
    print(f"size parameter: median relative error {100 * perr_all:.1f} % over the cells' medians (target <= 10 %)")
    print(f"gap to the noise-free truth: median shrink {100 * shrink_all:.0f} % (target >= 70 %)")
    print(f"no hidden effect: nothing named in {100 * null_ok:.1f} % of {len(null_res)} trials (target >= 95 %)")
    print("\nthe reference study's design (roll amplitudes only, one wave height 0.2 m):")
    for a in amb_rows:
        print(f"  {a['effect']:24s} noise {a['noise']:6s}: ambiguous {100 * a['ambiguous']:4.0f} %, named alone "
              f"{100 * a['named_right']:4.0f} %; look-alikes {', '.join(a['look_alikes']) or '-'}")
    print("\nwithout the inverse crime (data from a BEM solve of the disc with more water inside it, fitted by the "
          "disc model; flume_synthetic_disc.yaml):")
    crime_rows = []
    for dv in flood_sizes:
        for noise in NOISE:
            rs = [r for r in crime_res if r["dv"] == dv and r["noise"] == noise]
            rate, perr, wrong = _tally(rs, "free_flooding_volume")
            row = {"dv_m3": dv, "noise": noise, "named_rate": rate, "param_median_rel_error": perr,
                   "loo_error_median": float(np.median([r["loo_error"] for r in rs]))}
            crime_rows.append(row)
            print(f"  free_flooding_volume {dv:5.3f} m³ noise {noise:>4s}: named {100 * row['named_rate']:4.0f} %, "
                  f"size error {100 * row['param_median_rel_error']:5.1f} %, leave-one-out "
                  f"{100 * row['loo_error_median']:5.1f} %  {', '.join(wrong)[:60]}")
    print("\nwithout the inverse crime, in time: series from the time-domain model (drag as |v|v, 20 periods at "
          "10 Hz, noise 1 mm and 0.05 deg per sample), read by the time-series path, fitted by the frequency "
          "domain (flume_synthetic_damped.yaml):")
    td_rows = []
    for eid in (*TD_EFFECTS, None):
        for size in (LIBRARY[eid].sizes if eid else (0.0,)):
            rs = [r for r in td_res if r["effect"] == eid and r["size"] == size]
            rate, perr, wrong = _tally(rs, eid)
            alone = float(np.mean([r["named"] == [eid] for r in rs])) if eid else rate
            td_rows.append({"effect": eid, "size": size, "named_rate": rate, "named_alone_rate": alone,
                             "param_median_rel_error": perr})
            label = f"{eid} {size:g}" if eid else "nothing hidden (nothing named)"
            print(f"  {label:34s}: {100 * rate:4.0f} % (alone {100 * alone:4.0f} %), size error {100 * perr:5.2f} %  "
                  f"{', '.join(wrong)[:60]}")
    print("\nthe flume's walls in the truth (BEM with images, flume_table4_walls.yaml; roll with phases at both "
          "heights), fitted by the model without walls:")
    walls_rows = []
    for dv in (0.0, *flood_sizes):
        for noise in NOISE:
            rs = [r for r in walls_res if r["dv"] == dv and r["noise"] == noise]
            rate, perr, wrong = _tally(rs, "free_flooding_volume" if dv else None)
            walls_rows.append({"dv_m3": dv, "noise": noise, "named_rate": rate, "param_median_rel_error": perr})
            label = f"walls + free_flooding_volume {dv:g} m³" if dv else "walls alone (nothing named)"
            print(f"  {label:40s} noise {noise:>4s}: {100 * rate:4.0f} %, size error {100 * perr:5.1f} %  "
                  f"{', '.join(wrong)[:60]}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"cells": cells, "null_nothing_named": null_ok, "table4_design": amb_rows,
                                    "crime_free": crime_rows, "time_domain": td_rows, "walls": walls_rows,
                                    "trials": results + crime_res + td_res + walls_res, "wall_s": wall},
                                   indent=1, default=float))
    print(f"details in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
