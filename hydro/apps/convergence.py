"""`auh hydro convergence`: how the AUH's RAOs change with panel count.

Solves the AUH alone and the AUH + ship multibody at the study's recovery position, in beam seas,
for a few frequencies, on meshes from coarse to fine; reports each level's RAOs and their largest
relative change against the finest level. The default resolution (configs/hydro/default.yaml) is the
coarsest level within the tolerance the README states.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from hydro.apps.plots import plot_lines
from hydro.atomic import atomic_text
from hydro.bem.bodies import AUH, Ship
from hydro.bem.config import FarGridConfig, FrequencyConfig, HydroConfig, NearGridConfig, load_hydro_config
from hydro.bem.farfield import rotate_axisymmetric
from hydro.bem.motion import solve_motion, viscous_damping
from hydro.constants import DOF_NAMES, wavenumber
from hydro.conventions import incident_phase
from hydro.freq.defaults import STATION_MAP_DAMPING_RATIO as ZETA  # ζ, as the study prints it

LEVELS: tuple[tuple[str, int, int, float], ...] = (
    ("coarse", 6, 12, 1.0),
    ("medium", 10, 20, 0.5),
    ("fine", 14, 28, 0.35),
    ("finest", 20, 40, 0.25),
)
"""(name, AUH panels along the meridian, AUH panels around, ship panel size in m)."""
POSITION = (3.0, -2.4, -2.0)
HEADING_DEG = 90.0
OMEGAS = FrequencyConfig(min_rad_s=0.6, max_rad_s=3.0, count=5)


def _level_config(base: HydroConfig, n_profile: int, n_theta: int, panel_m: float) -> HydroConfig:
    return dataclasses.replace(
        base,
        auh=dataclasses.replace(base.auh, n_profile=n_profile, n_theta=n_theta),
        ship=dataclasses.replace(base.ship, panel_size_m=panel_m),
        frequencies=OMEGAS,
        near_grid=NearGridConfig(x_m=(POSITION[0],), y_m=(POSITION[1],), z_m=(POSITION[2],), frequency_stride=1),
        far_grid=FarGridConfig(half_width_m=5.0, spacing_m=5.0, z_m=POSITION[2]),
        alone_z_m=(POSITION[2],),
        alone_high_frequencies=_high_band(OMEGAS.max_rad_s),
    )


def _high_band(w_max: float) -> FrequencyConfig:
    """The smallest high band the AUH-alone task takes (the study looks at the database's band only)."""
    return FrequencyConfig(w_max + 0.25, w_max + 0.5, 2)


def level_raos(cfg: HydroConfig, roll_pitch_damping_ratio: float = 0.0) -> dict[str, np.ndarray]:
    """RAOs (n_omega, 6) of the AUH alone and beside the ship at :data:`POSITION` for one mesh level.

    ``roll_pitch_damping_ratio`` adds roll/pitch damping as a fraction of critical; the key
    ``roll_natural_frequency`` holds ω_n = √(K44 / (I44 + A44(ω_n))) of the AUH alone (rad/s).
    """
    from hydro.bem import solve as bem

    auh, ship = AUH(cfg.auh, cfg.water), Ship(cfg.ship, cfg.water)
    omegas = cfg.frequencies.omegas
    ih = int(np.argmin(np.abs(np.angle(np.exp(1j * (cfg.all_headings_rad - math.radians(HEADING_DEG)))))))
    h = float(cfg.all_headings_rad[ih])
    near = bem.run_task(bem.Task("near", (0, 0, 0)), cfg, n_threads=2)
    alone = bem.run_task(bem.Task("alone", (0,)), cfg, n_threads=2)  # the fine alone mesh (cfg.alone_mesh)
    alone = {k: v[:len(omegas)] for k, v in alone.items()  # its band (the high band and A∞ follow it)
             if k in ("added_mass", "damping", "froude_krylov", "diffraction")}
    ref = bem.run_task(bem.Task("alone_near", (0,)), cfg, n_threads=2)  # alone on this level's multibody mesh
    ships = [bem.run_task(bem.Task("ship", (i,)), cfg, n_threads=2) for i in range(len(omegas))]
    a_ship = np.stack([s["added_mass"] for s in ships])
    b_visc = viscous_damping(ship.mass_matrix, ship.hydrostatic_stiffness, omegas, a_ship,
                             {3: cfg.ship.roll_damping_ratio, 4: cfg.ship.pitch_damping_ratio})
    out: dict[str, list[np.ndarray]] = {"alone": [], "ship": []}

    b_auh = viscous_damping(auh.mass_matrix, auh.hydrostatic_stiffness, omegas, alone["added_mass"],
                            {3: roll_pitch_damping_ratio, 4: roll_pitch_damping_ratio})
    wn = math.sqrt(auh.hydrostatic_stiffness[3, 3] / auh.mass_matrix[3, 3])
    for _ in range(30):
        wn = math.sqrt(auh.hydrostatic_stiffness[3, 3]
                       / (auh.mass_matrix[3, 3] + float(np.interp(wn, omegas, alone["added_mass"][:, 3, 3]))))

    for n, w in enumerate(omegas):
        k = wavenumber(w, cfg.water.depth_m, cfg.water.g_m_s2)
        phase = complex(incident_phase(k, h, POSITION[0], POSITION[1]))
        xs = ships[n]["froude_krylov"][ih] + ships[n]["diffraction"][ih]
        xi_s = solve_motion(w, ship.mass_matrix, ship.hydrostatic_stiffness, ships[n]["added_mass"],
                            ships[n]["damping"] + b_visc, xs)
        x0 = rotate_axisymmetric(alone["froude_krylov"][n] + alone["diffraction"][n], h)
        x0_ref = rotate_axisymmetric(ref["froude_krylov"][n] + ref["diffraction"][n], h)
        # as the database assembles it: the fine AUH-alone part plus the ship's increment on this level's mesh
        x_near = near["froude_krylov"][n, ih] + near["diffraction"][n, ih] + (x0 - x0_ref) * phase
        a_near = near["added_mass"][n] + alone["added_mass"][n] - ref["added_mass"][n]
        b_near = near["damping"][n] + alone["damping"][n] - ref["damping"][n]
        coupling = w * w * near["coupling_added_mass"][n] - 1j * w * near["coupling_damping"][n]
        xi = solve_motion(w, auh.mass_matrix, auh.hydrostatic_stiffness, a_near, b_near + b_auh,
                          x_near + coupling @ xi_s)
        out["ship"].append(xi / phase)
        out["alone"].append(solve_motion(w, auh.mass_matrix, auh.hydrostatic_stiffness, alone["added_mass"][n],
                                         alone["damping"][n] + b_auh, x0))
    res = {k: np.array(v) for k, v in out.items()}
    res["roll_natural_frequency"] = np.array(wn)
    return res


ALONE_LEVELS: tuple[tuple[int, int], ...] = ((10, 20), (16, 20), (24, 32), (32, 32), (48, 64))
"""(panels along the meridian, around the axis) of the AUH-alone convergence table."""


def alone_convergence(base: HydroConfig, omega: float = 1.7) -> list[tuple[int, float, float, float, float]]:
    """AUH-alone (panels, A33, A44, |X_pitch|, roll ω_n) at z = −2 m and ``omega`` for :data:`ALONE_LEVELS`."""
    from hydro.bem import solve as bem

    rows = []
    for npf, nth in ALONE_LEVELS:
        cfg = dataclasses.replace(base, alone_mesh=dataclasses.replace(base.alone_mesh, n_profile=npf, n_theta=nth),
                                  frequencies=FrequencyConfig(omega, omega + 0.1, 2), alone_z_m=(POSITION[2],),
                                  alone_high_frequencies=_high_band(omega + 0.1))
        d = bem.run_task(bem.Task("alone", (0,)), cfg, n_threads=2)
        auh = AUH(cfg.auh, cfg.water)
        a44 = float(d["added_mass"][0, 3, 3])
        wn = math.sqrt(auh.hydrostatic_stiffness[3, 3] / (auh.mass_matrix[3, 3] + a44))
        rows.append((npf * nth, float(d["added_mass"][0, 2, 2]), a44,
                     float(abs(d["froude_krylov"][0, 4] + d["diffraction"][0, 4])), wn))
    return rows


def run_convergence(config: str | Path, out: str | Path) -> Path:
    """Run every level, write ``convergence.csv``, ``convergence.md`` and a plot into ``out``."""
    from tqdm.auto import tqdm

    base = load_hydro_config(config)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, panels, secs = {}, {}, {}

    for name, npf, nth, ps in tqdm(LEVELS, desc="mesh levels"):
        cfg = _level_config(base, npf, nth, ps)
        t0 = time.perf_counter()
        results[name] = level_raos(cfg, ZETA)
        secs[name] = time.perf_counter() - t0
        from hydro.bem import solve as bem

        prov = bem.mesh_provenance(cfg)
        panels[name] = (prov["auh_panels"], prov["ship_panels"] + prov["ship_lid_panels"])
    omegas = OMEGAS.omegas
    ref = results[LEVELS[-1][0]]
    rows, summary = [], {}
    for name, *_ in LEVELS:
        worst = 0.0
        for case in ("alone", "ship"):  # per-DOF worst change
            r, r_ref = np.abs(results[name][case]), np.abs(ref[case])
            scale = np.maximum(r_ref.max(axis=0), 1e-9)  # per DOF: change relative to the DOF's peak
            rel = np.abs(r - r_ref) / scale
            active = r_ref.max(axis=0) > 1e-3 * r_ref.max()
            worst = max(worst, float(rel[:, active].max()))
            for n, w in enumerate(omegas):
                for i, dof in enumerate(DOF_NAMES):
                    rows.append([name, panels[name][0], panels[name][1], case, f"{w:.3f}", dof,
                                 f"{r[n, i]:.6g}", f"{rel[n, i]:.4f}"])
        summary[name] = worst
    csv_path = out / "convergence.csv"
    with csv_path.open("w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["level", "auh_panels", "ship_panels", "case", "omega_rad_s", "dof", "amplitude",
                     "rel_change_vs_finest"])
        wr.writerows(rows)
    md = ["# Mesh convergence of the AUH's RAOs", "",
          f"Position {POSITION} m, heading {HEADING_DEG:g}°, ω = {', '.join(f'{w:g}' for w in omegas)} rad/s.",
          f"Roll and pitch damped at ζ = {ZETA:g} of critical: undamped, the submerged AUH's roll resonance has almost",
          "no radiation damping and its peak height is set by how close a frequency falls to ω_n, not by the mesh.",
          "Largest change of any DOF's RAO against the finest level, relative to that DOF's peak.", "",
          "| level | AUH panels | ship + lid panels | solve time (s) | max relative change | roll ω_n (rad/s) |",
          "|---|---|---|---|---|---|"]
    for name, *_ in LEVELS:
        md.append(f"| {name} | {panels[name][0]} | {panels[name][1]} | {secs[name]:.0f} | {summary[name]:.3f} | "
                  f"{float(results[name]['roll_natural_frequency']):.4f} |")
    md += ["", f"The AUH's own coefficients come from the AUH-alone solve (config `alone_mesh`, default "
           f"{base.alone_mesh.n_profile} × {base.alone_mesh.n_theta}); the multibody gives the ship's increment only.",
           "AUH alone, z = −2 m, ω = 1.7 rad/s (near the roll resonance):", "",
           "| panels | A33 (kg) | A44 (kg m²) | abs pitch excitation (N m/m) | roll ω_n (rad/s) |",
           "|---|---|---|---|---|"]
    md += [f"| {p} | {a33:.2f} | {a44:.4f} | {x5:.4f} | {wn:.4f} |"
           for p, a33, a44, x5, wn in alone_convergence(base)]
    atomic_text(out / "convergence.md", "\n".join(md) + "\n")
    plot_lines(np.arange(len(LEVELS)), {"max relative change": np.array([summary[n] for n, *_ in LEVELS])},
               "level (" + ", ".join(n for n, *_ in LEVELS) + ")", "vs finest", "RAO mesh convergence",
               out / "convergence.png")
    print("\n".join(md))
    return csv_path
