"""Interpolation of the shipped database between its nodes, against direct solves at those points.

The hard cases: short waves (ω = 3 rad/s, λ = 6.8 m) along the hull's side and out in the far field,
on the ship-induced part of the load alone (the incident part is exact everywhere).
"""

import dataclasses
import math

import numpy as np
import pytest

from hydro.config import FarGridConfig, FrequencyConfig, NearGridConfig
from hydro.farfield import small_body_load

OMEGA = 3.0


def _ship_induced(db, pos, h, model):
    c = db.coefficients(pos, OMEGA, h, model=model)
    return c.excitation - db.coefficients(pos, OMEGA, h, model="alone").excitation


@pytest.mark.parametrize("heading_deg", [0.0, 45.0, 90.0])
def test_near_grid_midpoint_along_the_side(default_db, heading_deg):
    from hydro import bem

    pos = (4.0, -2.4, -2.0)  # between the nodes x = 3 and x = 5
    cfg = dataclasses.replace(default_db.cfg, frequencies=FrequencyConfig(OMEGA, OMEGA + 0.1, 2),
                              near_grid=NearGridConfig(x_m=(pos[0],), y_m=(pos[1],), z_m=(pos[2],)))
    direct = bem.run_task(bem.Task("near", (0, 0, 0)), cfg)
    ih = int(np.argmin(np.abs(np.degrees(default_db.headings) - heading_deg)))
    h = float(default_db.headings[ih])
    truth = direct["froude_krylov"][0, ih] + direct["diffraction"][0, ih]
    truth = truth - default_db.coefficients(pos, OMEGA, h, model="alone").excitation
    ours = _ship_induced(default_db, pos, h, "near")
    err = np.linalg.norm(ours - truth) / np.linalg.norm(truth)
    print(f"near midpoint, heading {heading_deg:g}°: ship-induced load error {err:.3f}")
    assert err < 0.25


def test_far_grid_midpoints(default_db):
    from hydro import bem

    half = 1.25  # field points half-way between the database's 2.5 m nodes
    cfg = dataclasses.replace(default_db.cfg, frequencies=FrequencyConfig(OMEGA, OMEGA + 0.1, 2),
                              far_grid=FarGridConfig(half_width_m=21.25, spacing_m=half, z_m=-2.0))
    ship = bem.run_task(bem.Task("ship", (0,)), cfg)
    pts = bem.far_points_half(cfg)
    iw = int(np.argmin(np.abs(default_db.omegas - OMEGA)))
    sb = default_db._small_body(iw, -2.0)
    errs = []
    for pos in ((1.25, -11.25, -2.0), (13.75, -8.75, -2.0), (-18.75, -16.25, -2.0), (6.25, -21.25, -2.0)):
        n = int(np.argmin(np.linalg.norm(pts[:, :2] - np.array(pos[:2]), axis=1)))
        assert np.allclose(pts[n, :2], pos[:2])
        for ih in (0, 1, 2):  # 0°, 45°, 90°
            h = float(default_db.headings[ih])
            load = small_body_load(sb, OMEGA, ship["far_velocity"][n, 6 + ih], ship["far_strain"][n, 6 + ih])
            ours = _ship_induced(default_db, pos, h, "far")
            errs.append(np.linalg.norm(ours - load) / np.linalg.norm(load))
    print(f"far midpoints: ship-induced load error median {np.median(errs):.3f}, max {np.max(errs):.3f}")
    assert np.median(errs) < 0.1
    assert np.max(errs) < 0.3


def test_heading_interpolation_is_exact_for_the_incident_part(default_db):
    pos = (10.0, -30.0, -2.0)
    for hd in (10.0, 100.0, 200.0):
        alone = default_db.coefficients(pos, 1.2, math.radians(hd), model="alone").excitation
        ref = default_db.coefficients((0.0, -30.0, -2.0), 1.2, 0.0, model="alone").excitation
        assert np.abs(alone[2]) == pytest.approx(np.abs(ref[2]), rel=1e-9)  # heave does not depend on heading
