"""The main job: RAO report of the AUH beside its host ship and the reference study's comparisons.

Writes, under the output folder: CSVs and PNGs of RAOs at the study's positions (its Figs. 4–6), the
ship-influence table in beam seas, the near/far model agreement in the overlap, a station map, and
``report.md`` summarising the figures.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from hydro.apps.cli import write_rao_csv
from hydro.apps.plots import plot_drift, plot_lines, plot_raos, plot_records, plot_station_map
from hydro.atomic import atomic_text
from hydro.bem.database import HydroDatabase
from hydro.bem.drift import spectral_mean
from hydro.constants import DOF_NAMES, KNOT
from hydro.freq.defaults import STATION_MAP_DAMPING_RATIO as ZETA  # ζ, as the report prints it
from hydro.freq.drift import DriftModel, auh_drift
from hydro.freq.rao import ExtraDamping, auh_rao, auh_roll_pitch_damping, inflow_raos, ship_rao
from hydro.freq.response import auh_motion_record, ship_motion_record
from hydro.freq.stations import ranked, station_map, write_station_csv
from hydro.sea.spectra import spectrum
from hydro.sea.synthesis import synthesise
from hydro.sim.config import TableConfig, load_sim_config
from hydro.sim.memory import memory_response
from hydro.sim.run import STATUS_TEXT, describe, rao_damping, significant, simulate, wave_frequency
from hydro.sim.table import node_coefficients, node_radiation

TABLE2 = ((10.0, -2.4, -2.0), (7.0, -2.4, -2.0), (3.0, -2.4, -2.0))
"""Reference study, Table 2: positions along the ship (x), y = −2.4 m, z = −2 m."""
TABLE3 = ((10.0, -2.4, -2.0), (10.0, -5.0, -2.0), (10.0, -10.0, -2.0))
"""Reference study, Table 3: positions away from the ship (y), x = 10 m, z = −2 m."""
RECOMMENDED = (3.0, -2.4, -2.0)
SIM_CONFIG = Path("configs/sim/default.yaml")
TD_DURATION_S = 300.0
"""Length of the time-domain runs of Figs. 9-10 (the free AUH drifts slowly; the table covers ±6 m, ±1.5 m)."""
"""The study's chosen launch and recovery position."""
INFLUENCE_Y = (-2.4, -10.0, -20.0, -40.0, 2.4, 10.0)
INFLUENCE_OMEGA = (1.4, 2.2, 2.6, 3.0)
SEA_HS_M = 1.0
"""The study's irregular sea: P–M, Hs = 1 m; its peak ω0 = 0.4√(g/Hs) ≈ 1.25 rad/s gives Tp ≈ 5.0 s."""


def _raos(db: HydroDatabase, pos: Sequence[float], heading: float, alone: bool = False,
          roll_pitch_damping_ratio: float = 0.0) -> np.ndarray:
    ship = [ship_rao(db, w, heading) for w in db.omegas]
    damping = ExtraDamping(roll_pitch_damping_ratio=roll_pitch_damping_ratio)
    return np.array([auh_rao(db, pos, w, heading, alone=alone, ship_xi=s, damping=damping)
                     for w, s in zip(db.omegas, ship, strict=True)])


def _fmt(pos: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in pos) + ")"


def write_report(db_path: str | Path, out: str | Path) -> Path:
    """Compute every figure of the report into ``out``; return the path of ``report.md``."""
    from tqdm.auto import tqdm

    db = HydroDatabase(db_path)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# AUH beside its host ship: RAO report", "",
             f"Database `{db_path}` (config {db.cfg.sha256()[:12]}, Capytaine {db.ds.attrs.get('capytaine_version')}, "
             f"AUH {db.ds.attrs.get('auh_panels')} panels, ship {db.ds.attrs.get('ship_panels')} + lid "
             f"{db.ds.attrs.get('ship_lid_panels')} panels).", ""]
    steps = tqdm(total=6, desc="report", unit="part")

    # Figs. 4 and 5 of the study: positions of Tables 2 and 3, following sea.
    for name, table, dofs in (("fig4_table2_following", TABLE2, ("surge", "heave", "roll", "pitch")),
                              ("fig5_table3_following", TABLE3, ("surge", "heave", "pitch", "yaw"))):
        curves = {}
        for pos in table:
            r = _raos(db, pos, 0.0, roll_pitch_damping_ratio=ZETA)
            write_rao_csv(out / f"rao_{name}_{'_'.join(f'{v:g}' for v in pos)}.csv", db.omegas, r)
            curves[_fmt(pos)] = r
        plot_raos(db.omegas, curves, f"{name.split('_')[0].upper()}: AUH beside the ship, heading 0°, roll/pitch "
                  f"ζ = {ZETA:g}", out / f"{name}.png", dofs)
        lines += [f"## {name}", "", f"![{name}]({name}.png)", "",
                  f"Roll and pitch damped at ζ = {ZETA:g} of critical (inviscid, their resonance near 1.78 rad/s has "
                  "almost no radiation damping and its sampled peak says more about the frequency grid than the "
                  "hull; Fig. 6 shows both).", "", "| position (m) | " +
                  " | ".join(f"max {d}" for d in dofs) + " |", "|---|" + "---|" * len(dofs)]
        for label, r in curves.items():
            vals = [np.abs(r[:, i]).max() * (180 / math.pi if i > 2 else 1) for i in
                    (("surge", "sway", "heave", "roll", "pitch", "yaw").index(d) for d in dofs)]
            lines.append(f"| {label} | " + " | ".join(f"{v:.3f}" for v in vals) + " |")
        lines.append("")
        steps.update(1)

    # Fig. 6: the recommended position, AUH alone against AUH beside the ship.
    for hd in (0.0, 90.0):
        h = math.radians(hd)
        r_ship, r_alone = _raos(db, RECOMMENDED, h), _raos(db, RECOMMENDED, h, alone=True)
        r_ship_d = _raos(db, RECOMMENDED, h, roll_pitch_damping_ratio=ZETA)
        r_alone_d = _raos(db, RECOMMENDED, h, alone=True, roll_pitch_damping_ratio=ZETA)
        tag = f"fig6_alone_vs_ship_heading{hd:g}"
        write_rao_csv(out / f"rao_{tag}_ship.csv", db.omegas, r_ship)
        write_rao_csv(out / f"rao_{tag}_alone.csv", db.omegas, r_alone)
        plot_raos(db.omegas, {"beside ship": r_ship, "alone": r_alone, f"beside ship, ζ = {ZETA:g}": r_ship_d,
                              f"alone, ζ = {ZETA:g}": r_alone_d},
                  f"FIG6: AUH at {_fmt(RECOMMENDED)} m, heading {hd:g}°", out / f"{tag}.png")
        peak_s, peak_a = np.abs(r_ship).max(axis=0), np.abs(r_alone).max(axis=0)
        names = ("surge", "sway", "heave", "roll", "pitch", "yaw")
        unit = ["m/m"] * 3 + ["deg/m"] * 3
        scale = [1.0] * 3 + [180 / math.pi] * 3
        cells = [f"{d} {peak_s[i] / peak_a[i]:.2f}" if peak_a[i] > 1e-6 * peak_a.max() else
                 f"{d} (alone 0, beside {peak_s[i] * scale[i]:.3f} {unit[i]})" for i, d in enumerate(names)]
        lines += [f"## {tag}", "", f"![{tag}]({tag}.png)", "",
                  "Peak RAO beside the ship / peak RAO alone (inviscid): " + ", ".join(cells), "",
                  f"With roll/pitch damping ζ = {ZETA:g}: peak roll {np.degrees(np.abs(r_ship_d[:, 3]).max()):.1f} "
                  f"(alone {np.degrees(np.abs(r_alone_d[:, 3]).max()):.1f}) deg/m, peak pitch "
                  f"{np.degrees(np.abs(r_ship_d[:, 4]).max()):.1f} "
                  f"(alone {np.degrees(np.abs(r_alone_d[:, 4]).max()):.1f}) deg/m.", ""]
    steps.update(1)

    # Fig. 7: the recommended position in a current (inflow speeds), roll and yaw.
    if "inflow_added_mass" in db.ds:

        io = db.ds["inflow_omega"].values
        curves = {f"{u / KNOT:.1f} kn": r for u, r in inflow_raos(db, roll_pitch_damping_ratio=ZETA).items()}
        pos7 = tuple(float(db.ds[f"inflow_{c}"].values[0]) for c in "xyz")
        h7 = float(db.ds["inflow_heading"].values[0])
        tag = "fig7_inflow_speeds"
        plot_raos(io, curves, f"FIG7: AUH beside the ship at {_fmt(pos7)} m in a current, heading "
                  f"{math.degrees(h7):g}°, roll/pitch ζ = {ZETA:g}", out / f"{tag}.png",
                  ("surge", "heave", "roll", "pitch", "yaw"))
        lines += [f"## {tag}", "", f"![{tag}]({tag}.png)", "",
                  f"Roll/pitch damping ζ = {ZETA:g}; {len(io)} wave frequencies, plotted against the absolute wave "
                  "frequency (the bodies respond at the encounter frequency ω − kU cos β). All speeds, 0 kn "
                  "included, are coupled 12-DOF solves in Capytaine's source formulation on the multibody mesh "
                  "(forward speed needs it), so they compare with each other more closely than with the "
                  "zero-speed database.", "",
                  "| inflow | max roll (deg/m) | max yaw (deg/m) |", "|---|---|---|"]
        for label, r in curves.items():
            roll, yaw = np.degrees(np.abs(r[:, 3])).max(), np.degrees(np.abs(r[:, 5])).max()
            lines.append(f"| {label} | {roll:.3f} | {yaw:.3f} |")
        lines.append("")

    # How far the ship reaches: sway RAO in beam seas. (NOTES.md's independent check of this table was made with
    # the ship's lid turned 90°, as database version 1 was; the database is now checked against direct solves,
    # tests/hydro/bem/test_database_direct.py.)
    h = math.radians(90.0)
    lines += ["## Ship influence, beam sea (sway RAO, m/m, x = 10 m, z = −2 m)", "",
              "The AUH alone and beside the ship (weather side y < 0). The database against direct multibody "
              "solves: docs/database.md, *Checked against direct solves*.", "",
              "| ω (rad/s) | alone | " + " | ".join(f"y = {y:g}" for y in INFLUENCE_Y) + " |",
              "|---|---|" + "---|" * len(INFLUENCE_Y)]
    for w in INFLUENCE_OMEGA:
        alone = abs(auh_rao(db, (10.0, -2.4, -2.0), w, h, alone=True)[1])
        cells = [f"{alone:.3f}"]
        for y in INFLUENCE_Y:
            cells.append(f"{abs(auh_rao(db, (10.0, y, -2.0), w, h)[1]):.3f}")
        lines.append(f"| {w:g} | " + " | ".join(cells) + " |")
    lines.append("")
    ys = np.linspace(-45.0, 45.0, 181)
    ys = ys[np.abs(ys) > 2.0]
    series = {}
    for w in (1.4, 2.2, 3.0):
        alone = abs(auh_rao(db, (10.0, -2.4, -2.0), w, h, alone=True)[1])
        series[f"ω = {w:g} rad/s"] = np.array([abs(auh_rao(db, (10.0, y, -2.0), w, h)[1]) / alone for y in ys])
    plot_lines(ys, series, "y (m); weather side y < 0, waves travel toward +y", "sway RAO / AUH alone",
               "Beam sea, x = 10 m, z = −2 m", out / "ship_influence_beam_sway.png")
    lines += ["![influence](ship_influence_beam_sway.png)", ""]
    steps.update(1)

    # Near (multibody) and far (small-body) models where they overlap.
    lines += ["## Multibody and far-field models in the overlap", "",
              "Relative difference |X_near − X_far| / |X_near| of the AUH's excitation, heading 90°, z = −2 m.", "",
              "| position (m) | distance from hull (m) | ω = 1.0 | ω = 2.2 | ω = 3.0 |", "|---|---|---|---|---|"]
    for pos in ((0.0, -5.0, -2.0), (0.0, -8.0, -2.0), (10.0, -5.0, -2.0), (14.0, -6.0, -2.0)):
        cells = []
        for w in (1.0, 2.2, 3.0):
            xn = db.coefficients(pos, w, h, model="near").excitation
            xf = db.coefficients(pos, w, h, model="far").excitation
            cells.append(f"{np.linalg.norm(xn - xf) / np.linalg.norm(xn):.3f}")
        d = float(db.ship.horizontal_distance(pos[0], pos[1]))
        lines.append(f"| {_fmt(pos)} | {d:.1f} | " + " | ".join(cells) + " |")
    lines.append("")
    steps.update(1)

    # Fig. 8: the study's irregular sea (P–M, Hs = 1 m) as a seeded record.

    tp8 = 2 * math.pi / (0.4 * math.sqrt(db.cfg.water.g_m_s2 / SEA_HS_M))
    sea = synthesise("pm", SEA_HS_M, tp8, seed=0, n_components=200)
    t8 = np.arange(0.0, 600.0, 0.1)
    eta = sea.elevation(t8)
    plot_lines(t8, {"η at the ship frame origin": eta}, "t (s)", "η (m)",
               f"FIG8: P–M Hs {SEA_HS_M:g} m, Tp {tp8:.2f} s, 200 components, seed 0", out / "fig8_pm_sea.png")
    lines += ["## fig8_pm_sea", "", "![fig8](fig8_pm_sea.png)", "",
              f"Record of 600 s: 4σ = {4 * eta.std():.3f} m, highest crest {eta.max():.2f} m (target Hs "
              f"{SEA_HS_M:g} m; `auh waves` writes such records).", ""]

    # The time domain's memory fit at the recommended station, judged on the coefficients and on the motion RAO.

    p_rec = np.asarray(RECOMMENDED, dtype=float)
    a_w, b_w, *_ = node_coefficients(db, p_rec, (0.0,), False)
    a_inf, fit = node_radiation(db, a_w, b_w, float(p_rec[2]))
    k_fit = memory_response(fit, db.omegas)
    pairs = [(0, 0), (1, 1), (2, 2), (3, 3), (4, 4), (0, 4), (1, 3), (0, 2)]
    lines += ["## Radiation memory fit", "",
              f"The time domain's memory at {_fmt(RECOMMENDED)} m: {len(fit.sigma)} common band-pass poles "
              "(zero at zero frequency, passive, docs/physics.md), fitted on the database's band continued to 8 rad/s "
              "with the AUH alone's data and its solved A∞. Coefficient of determination on B(ω) and on A(ω) − A∞ "
              "per DOF pair, and the largest error of the motion it gives against the motion of the solved "
              "A(ω), B(ω) (same excitation, roll/pitch damping ζ = 0.1), relative to that DOF group's largest:", "",
              "| pair | R² on B | R² on A − A∞ |", "|---|---|---|"]
    for i, j in pairs:
        lines.append(f"| {DOF_NAMES[i]}–{DOF_NAMES[j]} | {fit.r2_damping[i, j]:.3f} | {fit.r2_added_mass[i, j]:.3f} |")

    mass = db.ds["auh_mass_matrix"].values.astype(float)
    stiff = db.ds["auh_hydrostatic_stiffness"].values.astype(float)
    lin = auh_roll_pitch_damping(db, float(p_rec[2]), 0.1)
    worst = np.zeros(6)
    for hd in (0.0, 90.0):
        for iw, w in enumerate(db.omegas):
            x = db.coefficients(RECOMMENDED, float(w), math.radians(hd)).excitation
            exact = np.linalg.solve(-w**2 * (mass + a_w[iw]) + 1j * w * (b_w[iw] + lin) + stiff, x)
            model = np.linalg.solve(-w**2 * (mass + a_inf) + 1j * w * (k_fit[iw] + lin) + stiff, x)
            for g in (slice(0, 3), slice(3, 6)):
                worst[g] = np.maximum(worst[g], np.abs(model[g] - exact[g]) / max(np.abs(exact[g]).max(), 1e-300))
    lines += ["", "| DOF | " + " | ".join(DOF_NAMES) + " |", "|---" * 7 + "|",
              "| largest motion error, headings 0° and 90° | " + " | ".join(f"{100 * v:.2f} %" for v in worst) + " |"]
    plot_lines(db.omegas, {"B33 solved": b_w[:, 2, 2], "B33 fitted": k_fit.real[:, 2, 2],
                           "B11 solved": b_w[:, 0, 0], "B11 fitted": k_fit.real[:, 0, 0]}, "ω (rad/s)",
               "B(ω) (N s/m)", f"Radiation damping at {_fmt(RECOMMENDED)} m and its memory fit",
               out / "radiation_fit.png")
    lines += ["", "![radiation fit](radiation_fit.png)", ""]

    # Figs. 9-10: the AUH at the recommended station in that sea: the study's RAO superposition and our
    # two-layer model (hydro.sim) with the same damping (configs/sim/default.yaml).

    sim_cfg = load_sim_config(SIM_CONFIG)
    sim_cfg = dataclasses.replace(sim_cfg, table=TableConfig(half_width_m=6.0, spacing_m=1.5, half_height_m=1.5,
                                                             spacing_z_m=0.5))
    lines += ["Figs. 9-10 are drawn twice: by RAO superposition (the study's \"time domain\") and by the "
              f"two-layer model of `auh simulate` with the damping of `{SIM_CONFIG}` (quadratic drag; the RAO uses "
              "its equivalent linearisation), so that the two describe the same vehicle. The time-domain AUH floats "
              "free: it also drifts slowly with the waves (their Stokes drift), so its significant motion is taken on "
              "the wave-frequency part (a 30 s moving mean removed).", ""]
    for fig, hd in (("fig9", 0.0), ("fig10", 90.0)):
        sea_b = synthesise("pm", SEA_HS_M, tp8, seed=0, n_components=200, heading=math.radians(hd),
                           omega_min_rad_s=float(db.omegas[0]), omega_max_rad_s=float(db.omegas[-1]))
        rec = auh_motion_record(db, sea_b, t8, RECOMMENDED, damping=rao_damping(sim_cfg))
        ship_rec = ship_motion_record(db, sea_b, t8)
        sim = simulate(db, sim_cfg, sea_b, RECOMMENDED, TD_DURATION_S)
        td_rec = np.full_like(rec, np.nan)
        n_td = min(len(t8), len(sim.t_s))
        td_rec[:n_td] = sim.auh[:n_td]
        tag = f"{fig}_auh_in_pm_sea_heading{hd:g}"
        plot_records(t8, {"AUH, RAO superposition": rec, "AUH, two-layer time domain": td_rec, "ship": ship_rec},
                     f"{fig.upper()}: AUH at {_fmt(RECOMMENDED)} m and the ship, P–M Hs {SEA_HS_M:g} m, heading "
                     f"{hd:g}°, roll/pitch ζ = {sim_cfg.damping.roll_pitch_damping_ratio:g}, quadratic drag",
                     out / f"{tag}.png")
        dt8 = float(t8[1] - t8[0])
        sig_rao, sig_td = significant(rec), significant(wave_frequency(td_rec, dt8))
        done = td_rec[np.isfinite(td_rec[:, 0])]
        drift = done[-1, :3] - done[0, :3]
        t_done = float(t8[len(done) - 1])
        lines += [f"## {tag}", "", f"![{tag}]({tag}.png)", "",
                  f"- RAO superposition, 4σ: {describe(sig_rao)}",
                  f"- two-layer time domain, 4σ of the wave-frequency part: {describe(sig_td)}; slow drift over "
                  f"{t_done:.0f} s: ({', '.join(f'{v:.2f}' for v in drift)}) m"
                  + ("" if sim.status == 0 else f" (then it {STATUS_TEXT[sim.status]})"),
                  f"- Components within the database's {db.omegas[0]:g}–{db.omegas[-1]:g} rad/s (the P–M energy "
                  "above 3.5 rad/s, about 2 %, is left out).", ""]

    lines += drift_section(db, out, tp8)
    lines += alone_radiation_section(db, out)

    # Station map in the study's irregular sea.
    tp = 2 * math.pi / (0.4 * math.sqrt(db.cfg.water.g_m_s2 / SEA_HS_M))
    for hd in (0.0, 90.0):
        xs, ys2 = np.arange(-20.0, 20.1, 2.0), np.arange(-12.0, 12.1, 2.0)
        res = station_map(db, xs, ys2, -2.0, math.radians(hd), SEA_HS_M, tp, "pm", progress=False,
                          damping=ExtraDamping(roll_pitch_damping_ratio=ZETA))
        tag = f"station_map_heading{hd:g}"
        write_station_csv(out / f"{tag}.csv", res)
        plot_station_map(res, db, f"P–M Hs {SEA_HS_M:g} m, Tp {tp:.2f} s, heading {hd:g}°, z −2 m, roll/pitch "
                         f"ζ = {ZETA:g}", out / f"{tag}.png")
        best = ranked(res)[:5]
        lines += [f"## {tag}", "", f"![{tag}]({tag}.png)", "",
                  "Best five stations (x, y in m: significant rim motion in m): " +
                  "; ".join(f"({x:g}, {y:g}): {v:.3f}" for x, y, v in best), ""]
        for pos in (RECOMMENDED, (10.0, -2.4, -2.0)):
            i, j = int(np.argmin(np.abs(xs - pos[0]))), int(np.argmin(np.abs(ys2 - round(pos[1] / 2) * 2)))
            lines.append(f"- near the study's position {_fmt(pos)}: grid point ({xs[i]:g}, {ys2[j]:g}) has "
                         f"{res['rim_index'][i, j]:.3f} m")
        lines.append("")
    steps.update(1)
    steps.close()
    return atomic_text(out / "report.md", "\n".join(lines) + "\n")


DRIFT_Y = np.concatenate([np.linspace(-40.0, -2.6, 40), np.linspace(2.6, 20.0, 18)])
"""Positions (y, m) of the beam-sea drift profile at x = 3 m, z = −2 m."""


def drift_section(db: HydroDatabase, out: Path, tp_s: float) -> list[str]:
    """Mean drift loads: coefficients at the recommended station, and their mean across the beam in the study's sea."""
    dm = DriftModel(db)
    damping = ExtraDamping(roll_pitch_damping_ratio=ZETA)
    s = spectrum("pm", db.omegas, SEA_HS_M, tp_s)
    lines = ["## Mean drift loads", "",
             "Second-order mean loads from the database's drift forms (`auh hydro drift`), per m² of wave amplitude, "
             f"earth axes, moment about the AUH's CG; the free AUH on its RAO with roll/pitch ζ = {ZETA:g}. Means in "
             f"the study's P–M sea (Hs {SEA_HS_M:g} m, Tp {tp_s:.2f} s) are 2∫S(ω)D(ω)dω over the database's band.", "",
             "| station | heading | AUH | mean F_x (N) | mean F_y (N) | mean F_z (N) |", "|---|---|---|---|---|---|"]
    for hd in (0.0, 90.0):
        h = math.radians(hd)
        curves = {}
        for label, pos, alone in (("beside ship", RECOMMENDED, False), ("alone", RECOMMENDED, True)):
            for fixed in (True, False):
                res = auh_drift(db, pos, db.omegas, h, damping=damping, fixed=fixed,
                                model="alone" if alone else "blend", drift=dm)
                tag = f"{label}, {'held' if fixed else 'free'}"
                curves[tag] = res.earth
                m = spectral_mean(db.omegas, res.earth, s)
                lines.append(f"| {_fmt(pos)} | {hd:g}° | {tag} | {m[0]:.3g} | {m[1]:.3g} | {m[2]:.3g} |")
        plot_drift(db.omegas, curves, f"Mean drift load at {_fmt(RECOMMENDED)} m, heading {hd:g}°, earth axes",
                   out / f"drift_station_heading{hd:g}.png")
    lines += ["", "![drift, following sea](drift_station_heading0.png)",
              "![drift, beam sea](drift_station_heading90.png)", ""]
    h = math.radians(90.0)
    profile = {}
    for fixed in (True, False):
        means = [spectral_mean(db.omegas, auh_drift(db, (3.0, float(y), -2.0), db.omegas, h, damping=damping,
                                                    fixed=fixed, drift=dm).earth, s) for y in DRIFT_Y]
        profile[f"F_y, {'held' if fixed else 'free'}"] = np.array(means)[:, 1]
        profile[f"F_z, {'held' if fixed else 'free'}"] = np.array(means)[:, 2]
    alone_mean = spectral_mean(db.omegas, auh_drift(db, (3.0, -30.0, -2.0), db.omegas, h, damping=damping,
                                                    fixed=True, model="alone", drift=dm).earth, s)
    plot_lines(DRIFT_Y, profile, "y (m); weather side y < 0, waves travel toward +y", "mean load (N)",
               f"Mean drift load across the beam, x = 3 m, z = −2 m, P–M Hs {SEA_HS_M:g} m, Tp {tp_s:.2f} s, beam sea",
               out / "drift_beam_profile.png")
    lines += ["![drift across the beam](drift_beam_profile.png)", "",
              f"The held AUH alone (no ship) in that sea: F_y {alone_mean[1]:.3g} N, F_z {alone_mean[2]:.3g} N. Beside "
              "the hull the ship's reflected waves set up a standing pattern on the weather side whose gradient "
              "pushes a held AUH sideways; a free AUH follows the water and feels much less.", ""]
    return lines


def alone_radiation_section(db: HydroDatabase, out: Path) -> list[str]:
    """The AUH alone's radiation over its whole solved band: damping past its peak, added mass onto A∞."""
    lines = ["## Radiation of the AUH alone, to the solved infinite frequency", "",
             f"Solved at {len(db.alone_omegas)} frequencies up to {db.alone_omegas[-1]:g} rad/s and at ω = ∞ "
             "(Capytaine's infinite-frequency problem): the data a radiation-memory fit needs.", "",
             "| CG depth (m) | A_11(ω_top)/A∞ − 1 | A_33(ω_top)/A∞ − 1 | A_44(ω_top)/A∞ − 1 | peak B_33 at ω "
             "(rad/s) | B_33(ω_top)/peak |", "|---|---|---|---|---|---|"]
    curves = {}
    for z in db.alone_z:
        w, a, b, ainf = db.alone_radiation(float(z))
        ip = int(np.argmax(b[:, 2, 2]))
        cells = [f"{a[-1, i, i] / ainf[i, i] - 1:+.4f}" for i in (0, 2, 3)]
        tail = b[-1, 2, 2] / b[ip, 2, 2]  # round-off below 1e-12 (either sign) is printed as such
        lines.append(f"| {z:g} | " + " | ".join(cells) + f" | {w[ip]:.2f} | "
                     + (f"{tail:.2e}" if abs(tail) >= 1e-12 else "< 1e-12") + " |")
        if z in (-0.6, -1.0, -2.0, -5.0):
            curves[f"A33/A∞ − 1, z {z:g} m"] = a[:, 2, 2] / ainf[2, 2] - 1
            curves[f"B33 / its peak, z {z:g} m"] = b[:, 2, 2] / b[:, 2, 2].max()
    plot_lines(db.alone_omegas, curves, "ω (rad/s)", "ratio", "AUH alone: heave added mass against the solved A∞, "
               "and heave damping (normalised)", out / "alone_radiation.png")
    lines += ["", "![radiation of the AUH alone](alone_radiation.png)", ""]
    return lines
