"""Write a calibration's results.

``report.json``, ``report.md``, ``before_after.png``, ``time_domain.png``, ``corrected_case.yaml`` and
``sim_config.yaml``.

Every file is written atomically (temporary file in the same folder, then renamed).
"""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hydro import __version__
from hydro.atomic import atomic_write
from hydro.calibration.fit import Fit, Problem
from hydro.calibration.simconfig import sim_config_text
from hydro.constants import DOF_NAMES

VERDICT_TEXT = {
    "named": "the misfit is explained by the effect(s) named below",
    "ambiguous": "the misfit is explained, but by more than one effect equally well: see the look-alikes and the "
                 "measurement that would separate them",
    "unexplained": "the misfit exceeds the noise and no effect in the library explains it",
    "no_discrepancy": "the model agrees with the data within their uncertainty; nothing is named",
}


def _clean(o: Any) -> Any:
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_clean(v) for v in o]
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def condition_table(prob: Problem, fit: Fit) -> list[dict[str, Any]]:
    """Per measured row: period, wave height, DOF, measured, baseline and corrected amplitude (data units)."""
    o = prob.obs
    f = o.to_si_factor()
    base = np.abs(prob.predict()) / f
    final = np.abs(prob.predict(fit.effects, fit.thetas)) / f
    return [{"period_s": float(o.period_s[i]), "wave_height_m": float(o.wave_height[i]),
             "dof": DOF_NAMES[o.dof[i]], "unit": o.unit[i], "measured": float(o.amplitude[i] / f[i]),
             "sigma": float(o.sigma[i] / f[i]), "baseline": float(base[i]), "corrected": float(final[i])}
            for i in range(o.n)]


def corrected_case(prob: Problem, fit: Fit) -> dict[str, Any]:
    """The case with the named effects switched into its model (the corrected model configuration)."""
    d = prob.case.to_dict()
    d["effects"] = list(d["effects"]) + [{"id": e.id, "parameters": p}
                                         for e, p in zip(fit.effects, fit.parameters(), strict=True)]
    return d


def plot_before_after(prob: Problem, fit: Fit, path: Path) -> None:
    """Measured RAO (with 1σ bars) against the baseline and the corrected model, one panel per DOF."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    o, case, model = prob.obs, prob.case, prob.model
    dofs = sorted(set(o.dof.tolist()))
    heights = np.where(np.isfinite(o.wave_height), o.wave_height, case.wave_height_nominal)
    f_si = o.to_si_factor()
    lo = max(0.9 * o.period_s.min(), 2 * math.pi / model.omegas[-1])
    hi = min(1.1 * o.period_s.max(), 2 * math.pi / model.omegas[0])
    t_grid = np.linspace(lo, hi, 200)
    cond = model.at(2 * math.pi / t_grid)
    fig, axes = plt.subplots(len(dofs), 1, figsize=(7.0, 3.2 * len(dofs)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, dof in zip(axes[:, 0], dofs, strict=True):
        rows = o.dof == dof
        unit = o.unit[int(np.flatnonzero(rows)[0])]
        scale = 1.0 / f_si[rows][0]
        for k, h in enumerate(sorted(set(heights[rows].tolist()))):
            c = colours[k % len(colours)]
            amp = np.full(len(t_grid), 0.5 * h)
            b = np.abs(prob.response(cond, amp)[:, dof]) * scale
            a = np.abs(prob.response(cond, amp, fit.effects, fit.thetas)[:, dof]) * scale
            label = f"H = {h:g} m" + ("" if np.isfinite(o.wave_height[rows]).all() else " (assumed)")
            ax.plot(t_grid, b, ":", color=c, lw=1.2, label=f"baseline, {label}")
            ax.plot(t_grid, a, "-", color=c, lw=1.6, label=f"corrected, {label}")
            sel = rows & (heights == h)
            ax.errorbar(o.period_s[sel], o.amplitude[sel] * scale, yerr=o.sigma[sel] * scale, fmt="o", color=c,
                        ms=4, capsize=2, label=f"measured, {label}")
        top = np.nanmax(o.amplitude[rows] * scale)
        ax.set_ylim(0, 2.5 * top)
        ax.set_xlabel("wave period (s)")
        ax.set_ylabel(f"{DOF_NAMES[dof]} RAO ({unit})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    named = ", ".join(fit.ids) or "nothing"
    axes[0, 0].set_title(f"{case.name}: named {named}", fontsize=9)
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=130), binary=True)
    plt.close(fig)


def markdown(result: dict[str, Any]) -> str:
    """``report.md``: the verdict, the errors, the named effects and what the data cannot tell apart."""
    rem = result["remaining_misfit"]
    lines = [f"# Calibration of case `{result['case']['name']}`", "",
             f"**Verdict: `{result['verdict']}`**: {VERDICT_TEXT[result['verdict']]}.", "",
             f"- Data: {', '.join(result['data']['files'])} ({result['n_conditions']} conditions, "
             f"{result['n_observations']} observations); uncertainty: {result['data']['sigma_source']}.",
             f"- Misfit of the model as it stood: χ² = {result['detection']['chi2']:.1f} on "
             f"{result['detection']['dof']} observations, p = {result['detection']['p_value']:.2g} "
             f"(level {result['detection']['alpha']}).",
             f"- Mean relative error of the RAO amplitude: **{100 * result['baseline_error']:.1f} % before, "
             f"{100 * result['final_error']:.1f} % after**.",
             "",
             "| mean relative error | before | after |", "|---|---|---|",
             f"| in sample (the effects fitted to every condition) | {100 * result['baseline_error']:.1f} % | "
             f"{100 * result['final_error']:.1f} % |",
             f"| leave-one-out (each period predicted with the effects refitted without it) | "
             f"{100 * result['baseline_error']:.1f} % | {100 * result['loo_error']:.1f} % |",
             "",
             f"- What remains: χ² = {rem['chi2']:.1f} on {rem['dof']} degrees of freedom, p = {rem['p_value']:.2g} "
             f"({'consistent with the noise' if rem['consistent_with_noise'] else 'beyond the noise'}).",
             ""]
    if result["effects"]:
        lines += ["## Effects named", "", "| step | effect | parameters (95 % interval) | Δχ² | ΔBIC | bootstrap "
                  "stability | look-alikes | leave-one-out error after |", "|---|---|---|---|---|---|---|---|"]
        for e in result["effects"]:
            ev = e["evidence"]
            ps = "; ".join(f"{n} = {v:.4g} {e['units'][n]}" + (
                f" [{e['ci'][n][0]:.3g}, {e['ci'][n][1]:.3g}]" if n in e["ci"] else "")
                for n, v in e["parameters"].items())
            la = ", ".join(f"{'+'.join(x['effects'][-1:])} (ΔBIC {x['delta_bic']:.1f})" for x in ev["look_alikes"])
            loo = ev.get("loo_error_after")
            lines.append(f"| {ev['step']} | `{e['id']}` | {ps} | {ev['delta_chi2']:.1f} | {ev['delta_bic']:.1f} | "
                         f"{ev['bootstrap_stability']:.2f} | {la or 'none'} | "
                         f"{'—' if loo is None else f'{100 * loo:.1f} %'} |")
        lines.append("")
        for k, st in enumerate(result.get("steps", [])):
            if st.get("loo_rejected"):
                best = st["fitted"][0]["effects"][-1]
                prev = result["effects"][-1]["evidence"].get("loo_error_after") if result["effects"] else None
                lines.append(f"- Step {k + 1}: `{best}` won on BIC but predicted the left-out periods worse "
                             f"(held-out χ² {st['heldout_chi2_before']:.1f} → {st['heldout_chi2_after']:.1f}; "
                             f"leave-one-out error {'' if prev is None else f'{100 * prev:.1f} % → '}"
                             f"{100 * st['loo_error']:.1f} %): not taken, the selection stops there.")
        for e in result["effects"]:
            if e["evidence"]["at_bound"]:
                lines.append(f"- `{e['id']}`: {', '.join(e['evidence']['at_bound'])} sits at its physical bound: the "
                             "data want more of it than is plausible, a sign that the model misses something the "
                             "library does not hold.")
            sep = e["evidence"]["separating_measurement"]
            if sep:
                lines.append(f"- `{e['id']}` is not told apart from its look-alike by these data: {sep['why']}. "
                             f"Measure that to separate them.")
        lines.append("")
    lines += ["## Conditions", "", "| T (s) | H (m) | DOF | measured | σ | baseline | corrected |",
              "|---|---|---|---|---|---|---|"]
    for r in result["conditions"]:
        h = "?" if r["wave_height_m"] is None else f"{r['wave_height_m']:g}"
        lines.append(f"| {r['period_s']:.3g} | {h} | {r['dof']} | {r['measured']:.4g} | {r['sigma']:.2g} | "
                     f"{r['baseline']:.4g} | {r['corrected']:.4g} |")
    lines += ["", "Units as in the data (" + ", ".join(sorted({r['unit'] for r in result['conditions']})) + "). "
              "Before/after plot: `before_after.png`; corrected model: `corrected_case.yaml`.", ""]
    if result.get("time_domain"):
        lines += time_domain_markdown(result["time_domain"])
    return "\n".join(lines)


SAME_ERROR = 1e-3
"""Two mean relative errors closer than this (0.1 point) are the same prediction, for the report's words."""
TD_COLUMNS = ("case", "sim_default", "sim_calibrated", "sim_calibrated_experiment", "named")
TD_HEADS = ("case as it stood", "simulator as shipped", "simulator after (sim_config.yaml)",
            "simulator after + experiment", "named effects")


def time_domain_markdown(td: dict[str, Any]) -> list[str]:
    """The time-domain section of ``report.md``."""
    err = td["error"]
    lines = ["## In the time domain", "",
             f"Each measured condition run in the time domain: {td['method']}, {td['cycles']} periods analysed.",
             ""]
    lines += [f"- `{k}`: {v}." for k, v in td["variants"].items()]
    lines += ["", "| mean relative error | " + " | ".join(TD_HEADS) + " |", "|---|" + "---|" * len(TD_COLUMNS),
              "| time domain | " + " | ".join(f"{100 * err[f'td_{k}']:.1f} %" for k in TD_COLUMNS) + " |",
              "| frequency domain, same terms | " + " | ".join(f"{100 * err[f'fd_{k}']:.1f} %" for k in TD_COLUMNS)
              + " |",
              "| largest time/frequency-domain difference | "
              + " | ".join(f"{100 * td[f'max_td_fd_difference_{k}']:.2g} %" for k in TD_COLUMNS) + " |", ""]
    if abs(err["td_sim_default"] - err["td_sim_calibrated"]) < SAME_ERROR:
        lines += ["- The simulator as shipped already carries this calibration's damping (or one that predicts the "
                  "same): its columns agree.", ""]
    bad = {k: v for k, v in td["unsettled"].items() if v}
    for k, v in bad.items():
        at = ", ".join(f"{p:.3g}" for p in v)
        lines.append(f"- `{k}` did not settle at T = {at} s (its harmonic is that of the last periods run).")
    if bad:
        lines.append("")
    lines += ["| T (s) | DOF | measured | " + " | ".join(TD_HEADS) + " |", "|---|---|---|" + "---|" * len(TD_COLUMNS)]
    for r in td["conditions"]:
        lines.append(f"| {r['period_s']:.3g} | {r['dof']} | {r['measured']:.4g} | "
                     + " | ".join(f"{r[f'td_{k}']:.4g}" for k in TD_COLUMNS) + " |")
    lines += ["", "Time-domain plot: `time_domain.png`.", ""]
    return lines


def plot_time_domain(prob: Problem, td: dict[str, Any], path: Path) -> None:
    """Measured RAO against the time-domain runs (markers) and the frequency domain before calibration (line)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    o = prob.obs
    rows = td["conditions"]
    dofs = sorted({r["dof"] for r in rows}, key=DOF_NAMES.index)
    fig, axes = plt.subplots(len(dofs), 1, figsize=(7.0, 3.2 * len(dofs)), squeeze=False)
    f_si = o.to_si_factor()
    for ax, dof in zip(axes[:, 0], dofs, strict=True):
        sel = [i for i, r in enumerate(rows) if r["dof"] == dof]
        per = np.array([rows[i]["period_s"] for i in sel])
        order = np.argsort(per)
        base = np.abs(prob.predict())[sel] / f_si[sel]
        ax.plot(per[order], base[order], ":", color="grey", lw=1.2, label="potential flow (frequency domain)")
        ax.errorbar(per, [rows[i]["measured"] for i in sel], yerr=o.sigma[sel] / f_si[sel], fmt="o", color="k",
                    ms=5, capsize=2, label="measured")
        for k, (key, head) in enumerate(zip(TD_COLUMNS, TD_HEADS, strict=True)):
            v = np.array([rows[i][f"td_{key}"] for i in sel])
            ax.plot(per[order], v[order], ["v:", "s--", "^-", "D-", "x:"][k], ms=5, lw=1.0,
                    label=f"{head}: {100 * td['error'][f'td_{key}']:.1f} %")
        ax.set_ylim(0, 2.5 * max(rows[i]["measured"] for i in sel))
        ax.set_xlabel("wave period (s)")
        ax.set_ylabel(f"{dof} RAO ({rows[sel[0]]['unit']})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0, 0].set_title(f"{prob.case.name}: time-domain runs (mean relative error in the legend)", fontsize=9)
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=130), binary=True)
    plt.close(fig)


def write_report(result: dict[str, Any], out: str | Path, data_files: list[str], sigma_source: str) -> Path:
    """Write the report files into ``out``; return the folder.

    report.json, report.md, corrected_case.yaml, sim_config.yaml (:mod:`hydro.calibration.simconfig`),
    before_after.png, and time_domain.png when the result holds a ``time_domain`` comparison
    (:func:`hydro.calibration.timedomain.comparison`).
    """
    out = Path(out)
    fit, prob = result.pop("_fit"), result.pop("_prob")
    result["case"] = {"name": prob.case.name, "source": prob.case.source}
    result["data"] = {"files": list(data_files), "sigma_source": sigma_source}
    result["metric"] = "mean over the measured rows of |model − measured| / measured, RAO amplitude (a fraction)"
    result["conditions"] = condition_table(prob, fit)
    result["created"] = datetime.now(UTC).isoformat()
    result["software"] = {"auh-recovery": __version__}
    amb = [e for e in result["effects"] if e["evidence"]["ambiguous"]]
    result["look_alikes"] = [x for e in amb for x in e["evidence"]["look_alikes"]]
    result["separating_measurement"] = amb[0]["evidence"]["separating_measurement"] if amb else None
    clean = _clean(result)
    atomic_write(out / "report.json", lambda fh: json.dump(clean, fh, indent=1, ensure_ascii=False))
    atomic_write(out / "report.md", lambda fh: fh.write(markdown(clean)))
    header = (f"# Corrected model of case {prob.case.name}: written by `auh calibrate` on "
              f"{result['created'][:10]}\n# from {', '.join(data_files)}; verdict {result['verdict']}.\n")
    atomic_write(out / "corrected_case.yaml", lambda fh: (fh.write(header), yaml.safe_dump(
        _clean(corrected_case(prob, fit)), fh, sort_keys=False, allow_unicode=True)))

    text = sim_config_text(clean, prob.case.name, list(data_files), result["created"])
    atomic_write(out / "sim_config.yaml", lambda fh: fh.write(text))
    plot_before_after(prob, fit, out / "before_after.png")
    if clean.get("time_domain"):
        plot_time_domain(prob, clean["time_domain"], out / "time_domain.png")
    return out
