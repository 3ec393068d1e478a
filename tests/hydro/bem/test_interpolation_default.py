"""Interpolation of the shipped database between its nodes, against direct solves at those points.

The hard cases: short waves (ω = 3 rad/s, λ = 6.8 m) along the hull's side and out in the far field,
on the ship-induced part of the load alone (the incident part is exact everywhere).
"""

import dataclasses
import math

import numpy as np
import pytest

from hydro.bem.config import FrequencyConfig, NearGridConfig
from hydro.bem.farfield import rotate_axisymmetric, small_body_load
from hydro.conventions import incident_phase


@pytest.mark.parametrize("omega, tol", [(2.2, 0.01), (3.0, 0.02)])  # measured ≤ 0.1 %, ≤ 0.3 % (v1: 5.9 %, 15 %)
def test_near_grid_midpoint_along_the_side(default_db, omega, tol):
    from hydro.bem import solve as bem

    pos = (4.0, -2.4, -2.0)  # between the nodes x = 3 and x = 5, beside the hull
    cfg = dataclasses.replace(default_db.cfg, frequencies=FrequencyConfig(omega, omega + 0.1, 2),
                              near_grid=NearGridConfig(x_m=(pos[0],), y_m=(pos[1],), z_m=(pos[2],)))
    direct = bem.run_task(bem.Task("near", (0, 0, 0)), cfg)
    coarse = bem.run_task(bem.Task("alone_near", (0,)), cfg)  # the AUH alone on the multibody's mesh
    errs = []
    for ih in range(5):  # 0° … 180°
        h = float(default_db.headings[ih])
        inc = incident_phase(omega**2 / 9.81, h, pos[0], pos[1])
        ref = rotate_axisymmetric(coarse["froude_krylov"][0] + coarse["diffraction"][0], h) * inc
        truth = direct["froude_krylov"][0, ih] + direct["diffraction"][0, ih] - ref  # the ship's increment
        alone = default_db.coefficients(pos, omega, h, model="alone").excitation
        ours = default_db.coefficients(pos, omega, h, model="near").excitation - alone
        errs.append(np.linalg.norm(ours - truth) / np.linalg.norm(truth))
    print(f"near midpoint at {omega} rad/s: ship-induced load error by heading {np.round(errs, 3)}")
    assert max(errs) < tol


@pytest.mark.parametrize("omega, tol_median, tol_max_total", [(1.5, 0.001, 0.002), (2.2, 0.002, 0.005),
                                                              (3.0, 0.01, 0.01)])
# measured: medians 0.01 %, 0.04 %, 0.25 %; on the total at most 0.03 %, 0.12 %, 0.37 % (2.5 m grid: 10 %, 25 %)
def test_far_grid_midpoints(default_db, omega, tol_median, tol_max_total):
    """Half-way between the 1.25 m far-grid nodes, against the same model on the ship's flow solved there."""
    from hydro.bem.checks import ship_flow

    points = np.array([(0.625, -11.875, -2.0), (13.125, -8.125, -2.0), (-18.125, -16.875, -2.0),
                       (5.625, -21.875, -2.0), (-24.375, -6.875, -2.0), (16.875, -3.125, -2.0)])
    axis = default_db.far_axes[0]
    for p in points[:, :2].ravel():  # each coordinate half-way between two far-grid nodes
        assert np.min(np.abs(axis - p)) == pytest.approx(0.5 * (axis[1] - axis[0]))
    flow = ship_flow(default_db.cfg, omega, points)
    iw = int(np.argmin(np.abs(default_db.omegas - omega)))
    assert default_db.omegas[iw] == pytest.approx(omega)
    sb = default_db._small_body(iw, -2.0)
    ship_err, total_err = [], []
    for n, pos in enumerate(points):
        assert not default_db._in_flow_grid(pos[0], pos[1])
        for ih in range(5):
            h = float(default_db.headings[ih])
            load = small_body_load(sb, omega, flow["velocity"][n, 6 + ih], flow["strain"][n, 6 + ih])
            alone = default_db.coefficients(pos, omega, h, model="alone").excitation
            ours = default_db.coefficients(pos, omega, h, model="far").excitation - alone
            ship_err.append(np.linalg.norm(ours - load) / np.linalg.norm(load))
            total_err.append(np.linalg.norm(ours - load) / np.linalg.norm(load + alone))
    print(f"far midpoints at {omega} rad/s: ship-induced load error median {np.median(ship_err):.4f}, "
          f"max {np.max(ship_err):.3f}; on the total excitation max {np.max(total_err):.4f}")
    assert np.median(ship_err) < tol_median
    assert np.max(total_err) < tol_max_total


def test_far_strain_follows_from_the_velocity(default_db):
    """Far out the ship's flow is waves alone: φ_xz = k u_x, φ_yz = k u_y, checked on a direct solve."""
    from hydro.bem.checks import ship_flow
    from hydro.bem.farfield import vertical_wavenumber, wave_strain
    from hydro.constants import wavenumber

    omega = 2.5
    points = np.array([(3.1, -14.2, -2.0), (-22.4, 9.7, -2.0), (31.0, -2.2, -3.0)])
    flow = ship_flow(default_db.cfg, omega, points)
    w = default_db.cfg.water
    k = wavenumber(omega, w.depth_m, w.g_m_s2)
    kv = np.array([vertical_wavenumber(k, float(z), w.depth_m) for z in points[:, 2]])
    derived = wave_strain(flow["velocity"], kv[:, None, None])
    err = np.abs(derived - flow["strain"]) / np.abs(flow["strain"]).max(axis=(0, 2), keepdims=True)
    print(f"far strain from the velocity, largest error per source {np.round(err.max(axis=(0, 2)), 4)}")
    assert err.max() < 0.01


def test_heading_interpolation_is_exact_for_the_incident_part(default_db):
    pos = (10.0, -30.0, -2.0)
    for hd in (10.0, 100.0, 200.0):
        alone = default_db.coefficients(pos, 1.2, math.radians(hd), model="alone").excitation
        ref = default_db.coefficients((0.0, -30.0, -2.0), 1.2, 0.0, model="alone").excitation
        assert np.abs(alone[2]) == pytest.approx(np.abs(ref[2]), rel=1e-9)  # heave does not depend on heading
