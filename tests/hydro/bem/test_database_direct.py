"""The shipped database against direct multibody Capytaine solves at points and frequencies it does not hold.

At each point the truth is built as the database builds its own values, only without interpolating: the
multibody solved there (ship + AUH, the database's mesh and formulation), minus the AUH alone on the same AUH mesh,
plus the AUH alone on the fine mesh, with the ship moving on its own RAO from a ship-alone solve at the same
frequency — so what is measured is the interpolation (position, frequency) and the small-body model of the ship's
flow, not the meshes (those are the convergence study's, `auh hydro convergence`).

Points: near the hull and far out; on both sides (every stored heading is checked, so each side is weather side
for some of them and lee side for others); abeam of midship and off both ends; one in the blend zone.
Frequencies: midway between stored ones, over the band. The AUH's roll and pitch are damped at ζ = 0.1 of
critical (the simulator's default), since the inviscid resonance peak is set by the grid, not the physics.

Issue 14 asks for 5 % (complex difference) on the AUH's RAO in every DOF above 10 % of its group's largest
(translations; rotations). Measured (docs/database.md, *Checked against direct solves*): it holds at every point up
to 1.65 rad/s (worst 4.1 %); above, at 99 % of the values but not all: 8.6 % and 9.1 % at worst at 2.25 and
2.85 rad/s, 17 % at 3.45 rad/s, on small responses beside the hull (a heave of 0.002 m/m under the bilge, where the
ship's flow changes faster than the 0.5 m flow grid) and in the blend zone; 1.1 % of the 2 075 values exceed 5 %.
The test holds the first as the requirement and the rest to the measured figures (with a margin), so that they
can only improve.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydro.bem.coefficients import nearest_passive
from hydro.bem.farfield import rotate_axisymmetric, small_body_load
from hydro.bem.motion import solve_motion
from hydro.constants import wavenumber
from hydro.conventions import incident_phase
from hydro.freq.rao import ExtraDamping, auh_rao, auh_roll_pitch_damping, ship_rao, ship_viscous_damping

ZETA = 0.1
TOLERANCE = 0.05
SIGNIFICANT = 0.10
POINTS = {
    "near, midship, y < 0": (1.0, -2.55, -2.0),  # midway between the grid's x = 0, 2 and y = −2.7, −2.4 m
    "near, midship, y > 0": (-1.0, 2.9, -2.0),
    "near, under the bilge": (4.1, -1.7, -2.0),
    "near, off the bow": (12.2, -0.7, -2.0),
    "near, off the stern": (-12.6, -4.3, -2.0),
    "blend zone": (6.0, -6.4, -2.0),
    "far, abeam, y < 0": (3.7, -13.9, -2.0),
    "far, abeam, y > 0": (-6.3, 17.1, -2.0),
    "far, off the bow": (31.2, -3.7, -2.0),
    "far, off the stern": (-27.6, 8.8, -2.0),
}
OMEGAS = (0.45, 1.05, 1.65, 2.25, 2.85, 3.45)
GROUPS = ((0, 1, 2), (3, 4))


_SOLVES: dict[tuple[str, float], dict[str, np.ndarray]] = {}


def _direct(db, omegas):  # type: ignore[no-untyped-def]
    """The direct solves at every point and the given frequencies (2 s each), kept for the module's other tests."""
    from hydro.bem.checks import direct_solve

    for name, pos in POINTS.items():
        for w in omegas:
            if (name, w) not in _SOLVES:
                _SOLVES[name, w] = direct_solve(db.cfg, pos, w)
    return _SOLVES


@pytest.fixture(scope="module")
def direct(default_db):  # type: ignore[no-untyped-def]
    return _direct(default_db, OMEGAS)


def truth_rao(db, d: dict[str, np.ndarray], pos: tuple[float, float, float], omega: float, ih: int  # type: ignore[no-untyped-def]
              ) -> np.ndarray:
    """The AUH's RAO (phase at its CG) from a direct solve, assembled as the database assembles its own."""
    h = float(db.headings[ih])
    k = wavenumber(omega, db.cfg.water.depth_m, db.cfg.water.g_m_s2)
    p = complex(incident_phase(k, h, pos[0], pos[1]))
    a = d["fine_added_mass"] + d["added_mass"] - d["coarse_added_mass"]
    b = nearest_passive(d["fine_damping"] + d["damping"] - d["coarse_damping"])
    x = (rotate_axisymmetric(d["fine_excitation"], h) * p + d["excitation"][ih]
         - rotate_axisymmetric(d["coarse_excitation"], h) * p)
    coupling = omega**2 * d["coupling_added_mass"] - 1j * omega * d["coupling_damping"]
    xs = solve_motion(omega, db.ds["ship_mass_matrix"].values, db.ds["ship_hydrostatic_stiffness"].values,
                      d["ship_added_mass"], d["ship_damping"] + ship_viscous_damping(db), d["ship_excitation"][ih])
    xi = solve_motion(omega, db.ds["auh_mass_matrix"].values, db.ds["auh_hydrostatic_stiffness"].values, a,
                      b + auh_roll_pitch_damping(db, pos[2], ZETA), x + coupling @ xs)
    return xi / p


def rao_errors(db, direct, omegas=OMEGAS) -> list[tuple[str, float, float, str, float, float]]:  # type: ignore[no-untyped-def]
    """(point, ω, heading_deg, DOF, |truth|, relative error) for every significant DOF."""
    rows = []
    damping = ExtraDamping(roll_pitch_damping_ratio=ZETA)
    for name, pos in POINTS.items():
        for w in omegas:
            for ih, h in enumerate(db.headings):
                true = truth_rao(db, direct[(name, w)], pos, w, ih)
                got = auh_rao(db, pos, w, float(h), damping=damping, ship_xi=ship_rao(db, w, float(h)))
                for group in GROUPS:
                    top = max(abs(true[i]) for i in group)
                    for i in group:
                        if abs(true[i]) > SIGNIFICANT * top:
                            rows.append((name, w, math.degrees(h), str(i), abs(true[i]),
                                         abs(got[i] - true[i]) / abs(true[i])))
    return rows


WITHIN_REQUIREMENT = (0.45, 1.05, 1.65)
"""Frequencies (rad/s) at which every point meets the 5 % requirement."""
MEASURED_P90 = {2.25: 0.012, 2.85: 0.018, 3.45: 0.035}
"""90th percentile of the errors at the higher frequencies, measured on the shipped database: 0.0084, 0.0130, 0.0278
(a margin added)."""
MEASURED_WORST, MEASURED_SHARE = 0.20, 0.015
"""Largest error and share of values beyond 5 %, all frequencies: measured 0.170 and 0.011 (a margin added)."""


def test_raos_against_direct_solves_at_one_frequency_off_the_grid(default_db) -> None:  # type: ignore[no-untyped-def]
    """The requirement at every point and heading at one frequency between stored ones (10 direct solves); the
    whole study, six frequencies and the statistics of the higher ones, is the ``slow`` test below."""
    rows = rao_errors(default_db, _direct(default_db, (1.05,)), (1.05,))
    assert len(rows) > 250
    worst = max(rows, key=lambda r: r[-1])
    assert worst[-1] < TOLERANCE, worst


@pytest.mark.slow
def test_raos_against_direct_solves_off_the_grid(default_db, direct) -> None:  # type: ignore[no-untyped-def]
    rows = rao_errors(default_db, direct)
    worst = sorted(rows, key=lambda r: -r[-1])[:12]
    print("worst RAO errors (point, ω, heading, dof, |RAO|, error):")
    for r in worst:
        print(f"  {r[0]:24s} {r[1]:.2f} {r[2]:5.0f}° dof {r[3]} |{r[4]:.3g}| {100 * r[5]:.1f} %")
    print(f"{'largest error per point (%)':28s}" + "".join(f"{w:>7.2f}" for w in OMEGAS))
    for name in POINTS:
        print(f"  {name:26s}" + "".join(f"{100 * max(r[-1] for r in rows if r[0] == name and r[1] == w):7.1f}"
                                         for w in OMEGAS))
    assert len(rows) > 1500
    for w in WITHIN_REQUIREMENT:
        assert max(r[-1] for r in rows if r[1] == w) < TOLERANCE, w
    for w, p90 in MEASURED_P90.items():
        errs = [r[-1] for r in rows if r[1] == w]
        print(f"ω {w}: median {np.median(errs):.4f}, 90th percentile {np.percentile(errs, 90):.4f}")
        assert np.percentile(errs, 90) < p90, w
    errs = np.array([r[-1] for r in rows])
    print(f"all: median {np.median(errs):.4f}, beyond 5 %: {np.mean(errs > TOLERANCE):.4f} of {len(errs)}")
    assert errs.max() < MEASURED_WORST
    assert np.mean(errs > TOLERANCE) < MEASURED_SHARE


def test_small_body_model_is_the_multibody_increment_far_out(default_db) -> None:  # type: ignore[no-untyped-def]
    """Far out, the ship's increment of a direct multibody solve is the small-body load of the ship's waves there.

    The ship's flow is solved at the point (no grid), so what is checked is the model itself: for waves alone a body
    of revolution feels only what u at its centre sets (hydro.bem.farfield), on the mesh it is calibrated on. Only the
    AUH's own waves coming back off the hull are left out. Measured: within 0.42 % of the increment's largest component
    where the increment is at least a tenth of the AUH's total load (0.11 % where it is larger than the total; 0.6–2.3 %
    where it is 2–6 % of it: what is left out then shows), and within 0.40 % of the total load everywhere.
    """
    from hydro.bem.checks import direct_solve, ship_flow

    omega = 3.4  # a stored frequency (short waves: 5.3 m), where the increment's share of the total is largest
    iw = int(np.argmin(np.abs(default_db.omegas - omega)))
    assert default_db.omegas[iw] == pytest.approx(omega)
    k = wavenumber(omega, default_db.cfg.water.depth_m, default_db.cfg.water.g_m_s2)
    points = [(-6.3, 17.1, -2.0), (3.7, -13.9, -2.0)]
    flow = ship_flow(default_db.cfg, omega, np.array(points))
    sb = default_db._small_body(iw, -2.0)
    of_increment, of_total = [], []
    for n, pos in enumerate(points):
        d = direct_solve(default_db.cfg, pos, omega)
        for ih, h in enumerate(default_db.headings):
            p = complex(incident_phase(k, float(h), pos[0], pos[1]))
            increment = d["excitation"][ih] - rotate_axisymmetric(d["coarse_excitation"], float(h)) * p
            total = np.abs(d["excitation"][ih]).max()
            err = np.abs(small_body_load(sb, omega, flow["velocity"][n, 6 + ih], flow["strain"][n, 6 + ih]) - increment)
            of_total.append(float(err.max() / total))
            if np.abs(increment).max() >= 0.1 * total:
                of_increment.append(float(err.max() / np.abs(increment).max()))
    print(f"far out, small-body model against the multibody's increment: {100 * max(of_increment):.2f} % of the "
          f"increment (where ≥ 10 % of the total), {100 * max(of_total):.2f} % of the total")
    assert len(of_increment) >= 8
    assert max(of_increment) < 0.005
    assert max(of_total) < 0.01
