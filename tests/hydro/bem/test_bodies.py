import dataclasses
import math

import numpy as np
import pytest

from hydro.bem.bodies import AUH, Ship, superellipse_volume
from hydro.bem.config import AUHConfig, HydroConfig, WaterConfig

W = WaterConfig()


def test_superellipse_volume_limits():
    a, c = 0.5, 0.22
    assert superellipse_volume(a, c, 1.0) == pytest.approx(2 * math.pi * a * a * c / 3, rel=1e-9)  # bi-cone
    assert superellipse_volume(a, c, 2.0) == pytest.approx(4 * math.pi * a * a * c / 3, rel=1e-9)  # spheroid


def test_lens_is_neutrally_buoyant_at_table1_mass():
    auh = AUH(AUHConfig(), W)
    assert W.rho_kg_m3 * auh.volume == pytest.approx(122.6, rel=1e-9)
    assert 1.0 < auh.exponent < 1.1  # close to a bi-cone, as NOTES.md expects
    # restoring m g BG ≈ 44.5 N m/rad (NOTES.md)
    assert auh.hydrostatic_stiffness[3, 3] == pytest.approx(122.6 * 9.81 * 0.037, rel=1e-9)
    assert auh.hydrostatic_stiffness[4, 4] == auh.hydrostatic_stiffness[3, 3]
    assert np.count_nonzero(auh.hydrostatic_stiffness) == 2


def test_spheroid_inertia_matches_closed_form():
    a, c = 0.5, 0.22
    m = W.rho_kg_m3 * 4 * math.pi * a * a * c / 3
    auh = AUH(AUHConfig(profile="ellipsoid", mass_kg=m), W)
    ixx, iyy, izz = auh.inertia
    assert ixx == pytest.approx(m * (a * a + c * c) / 5, rel=1e-6)
    assert izz == pytest.approx(2 * m * a * a / 5, rel=1e-6)
    assert iyy == ixx


def test_ellipsoid_at_table1_mass_is_refused_unless_allowed():
    with pytest.raises(ValueError, match=r"auh.mass_kg = 122.6 differs from the displaced mass"):
        _ = AUH(AUHConfig(profile="ellipsoid"), W).volume
    auh = AUH(AUHConfig(profile="ellipsoid", allow_net_buoyancy=True), W)
    assert auh.volume * W.rho_kg_m3 == pytest.approx(236.2, rel=1e-3)  # NOTES.md: 0.230 m³, 236 kg


def test_lens_mass_out_of_range():
    with pytest.raises(ValueError, match=r"allowed mass range \[118.1, 236.1\] kg"):
        _ = AUH(AUHConfig(mass_kg=50.0), W).exponent


def test_meridian_closes_on_axis_and_spans_height():
    auh = AUH(AUHConfig(), W)
    m = auh.meridian(12)
    assert m[0, 0] == 0 and m[-1, 0] == 0
    assert m[0, 2] == pytest.approx(-0.22) and m[-1, 2] == pytest.approx(0.22)
    assert m[:, 0].max() == pytest.approx(0.5)
    r, z = m[:, 0], m[:, 2]
    p = auh.exponent
    assert np.allclose((r / 0.5) ** p + np.abs(z / 0.22) ** p, 1.0)


def test_ship_mass_properties():
    cfg = HydroConfig()
    ship = Ship(cfg.ship, cfg.water)
    assert ship.mass == pytest.approx(69_700.0)  # ρLBT, NOTES.md ≈ 69.7 t
    gmt, gml = ship.metacentric_heights
    # box: KB = T/2, BM = B²/12T, KG = T
    assert gmt == pytest.approx(0.425 + 16 / (12 * 0.85) - 0.85)
    assert gml == pytest.approx(0.425 + 400 / (12 * 0.85) - 0.85)
    k = ship.hydrostatic_stiffness
    assert k[2, 2] == pytest.approx(1025 * 9.81 * 80)
    assert ship.horizontal_distance(0.0, 0.0) == 0.0
    assert ship.horizontal_distance(0.0, -5.0) == pytest.approx(3.0)
    assert ship.horizontal_distance(13.0, 6.0) == pytest.approx(5.0)


@pytest.mark.parametrize("pos, match", [
    ((3.0, -2.4, -0.1), r"above the free surface; allowed z < -0.257"),
    ((0.0, -1.0, -0.5), r"inside the ship's hull"),
    ((9.8, 0.0, -0.6), r"inside the ship's hull"),
])
def test_check_position_rejects(pos, match):
    cfg = HydroConfig()
    with pytest.raises(ValueError, match=match):
        AUH(cfg.auh, cfg.water).check_position(pos, Ship(cfg.ship, cfg.water))


def test_check_position_accepts_study_positions_and_under_keel():
    cfg = HydroConfig()
    auh, ship = AUH(cfg.auh, cfg.water), Ship(cfg.ship, cfg.water)
    for pos in ((3, -2.4, -2), (10, -10, -2), (0, 0, -2), (0, -2.6, -0.3)):
        auh.check_position(pos, ship)


def test_gyradius_config_changes_inertia():
    cfg = HydroConfig()
    a = Ship(cfg.ship, cfg.water).mass_matrix
    b = Ship(dataclasses.replace(cfg.ship, roll_gyradius_over_beam=0.4), cfg.water).mass_matrix
    assert b[3, 3] / a[3, 3] == pytest.approx((0.4 / 0.35) ** 2)


def test_disc_profile_volume_and_inertia_against_closed_forms():
    """Table 1's outer shape: a fully rounded rim is a cylinder core plus half a torus (Pappus); a rim → 0 is a
    cylinder, whose inertia is m(3R² + H²)/12 about a diameter and mR²/2 about the axis."""
    r, c = 0.5, 0.22
    full = AUH(AUHConfig(profile="disc"), W)
    pappus = math.pi * (r - c) ** 2 * 2 * c + 0.5 * math.pi * c * c * 2 * math.pi * (r - c + 4 * c / (3 * math.pi))
    assert full.outer_volume == pytest.approx(pappus, rel=1e-9)
    sharp = AUH(AUHConfig(profile="disc", rim_radius_m=1e-4, free_flooding_volume_m3=0.0, allow_net_buoyancy=True), W)
    assert sharp.outer_volume == pytest.approx(math.pi * r * r * 2 * c, rel=1e-3)
    m = sharp.mass
    ixx, _, izz = sharp.inertia
    assert ixx == pytest.approx(m * (3 * r * r + (2 * c) ** 2) / 12, rel=2e-3)
    assert izz == pytest.approx(m * r * r / 2, rel=2e-3)
    pts = full.meridian(40)
    assert pts[0, 0] == 0 and pts[-1, 0] == 0 and pts[:, 2].min() == pytest.approx(-c) and pts[:, 0].max() == r
    # the meridian's own solid of revolution has the profile's volume (trapezoids of a fine meridian)
    fine = full.meridian(4000)
    rr, zz = fine[:, 0], fine[:, 2]
    vol = abs(np.sum(np.pi * 0.5 * (rr[1:] ** 2 + rr[:-1] ** 2) * np.diff(zz)))
    assert vol == pytest.approx(full.outer_volume, rel=1e-4)


def test_free_flooding_water_moves_with_the_hull_and_keeps_the_restoring():
    auh = AUH(AUHConfig(profile="disc"), W)
    rho = W.rho_kg_m3
    assert auh.flood_volume == pytest.approx(auh.outer_volume - 122.6 / rho)  # neutral: the default volume
    assert auh.mass == pytest.approx(rho * auh.volume)
    assert auh.mass_matrix[0, 0] == pytest.approx(auh.mass)
    # the water, centred on the CB, moves the CG up; ρgV·BG stays the dry vehicle's m g BG
    assert auh.bg == pytest.approx(0.037 * 122.6 / auh.mass)
    assert auh.hydrostatic_stiffness[3, 3] == pytest.approx(122.6 * W.g_m_s2 * 0.037, rel=1e-9)
    with pytest.raises(ValueError, match="more than the disc's outer shape displaces"):
        _ = AUH(AUHConfig(profile="disc", mass_kg=400.0), W).mass
    with pytest.raises(ValueError, match="rim_radius_m"):
        AUHConfig(profile="lens", rim_radius_m=0.1)
    with pytest.raises(ValueError, match="rim_radius_m"):
        AUHConfig(profile="disc", rim_radius_m=0.3)
