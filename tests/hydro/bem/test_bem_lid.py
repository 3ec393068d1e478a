"""The ship's interior lid: it lies inside the hull's waterplane, covers it, and removes the irregular frequency.

Capytaine's ``mesh_rectangle`` lays its first size along y, which once turned the 20 × 4 m ship's lid 90° (two
8 m plates sticking out from midship just under the free surface). The truths here are geometric (the lid is
the waterplane) and physical: without a lid the source formulation fails at the box's first irregular
frequency, where the interior Dirichlet problem of the hull has an eigenvalue, and there the heave radiation
damping comes out negative, i.e. the hull would draw energy from the waves it radiates; with the lid it is
positive and smooth.
"""

from __future__ import annotations

import math

import capytaine as cpt
import numpy as np
import pytest

from hydro.bem.bodies import Ship
from hydro.bem.config import AUHConfig, ShipConfig, WaterConfig
from hydro.bem.solve import LID_DEPTH_FRACTION, multibody, ship_body, ship_meshes

WATER = WaterConfig()
SHIPS = [ShipConfig(), ShipConfig(length_m=4.0, beam_m=1.0, draft_m=0.3, panel_size_m=0.5, lid_panel_size_m=0.5),
         ShipConfig(length_m=7.3, beam_m=1.9, draft_m=0.4, panel_size_m=0.35, lid_panel_size_m=0.8),
         ShipConfig(length_m=3.0, beam_m=6.0, draft_m=1.0)]  # wider than long: a turned lid shows at once


def first_irregular_frequency(cfg: ShipConfig, g: float) -> float:
    """ω (rad/s) of the box's first interior mode sin(πx/L) sin(πy/B) sinh(k(z + T)), k = π√(1/L² + 1/B²).

    The interior "free surface" at the waterplane asks ω² = g k coth(kT).
    """
    k = math.pi * math.hypot(1.0 / cfg.length_m, 1.0 / cfg.beam_m)
    return math.sqrt(g * k / math.tanh(k * cfg.draft_m))


@pytest.mark.parametrize("cfg", SHIPS, ids=["default", "tiny", "odd", "wide"])
def test_every_lid_lies_inside_its_hulls_waterplane_and_covers_it(cfg: ShipConfig) -> None:
    ship = Ship(cfg, WATER)
    hull, lid = ship_meshes(ship)
    half_l, half_b = 0.5 * cfg.length_m, 0.5 * cfg.beam_m
    v = np.asarray(lid.vertices)
    tol = 1e-9
    assert np.all(np.abs(v[:, 0]) <= half_l + tol) and np.all(np.abs(v[:, 1]) <= half_b + tol)
    assert np.allclose(v[:, 2], -LID_DEPTH_FRACTION * cfg.draft_m)
    assert -cfg.draft_m < v[0, 2] < 0.0
    # it covers the waterplane: its corners are the hull's, its area is L·B, its panels face up
    assert np.allclose(v[:, 0].min(), -half_l) and np.allclose(v[:, 0].max(), half_l)
    assert np.allclose(v[:, 1].min(), -half_b) and np.allclose(v[:, 1].max(), half_b)
    assert lid.faces_areas.sum() == pytest.approx(cfg.length_m * cfg.beam_m, rel=1e-12)
    assert np.allclose(lid.faces_normals, [0.0, 0.0, 1.0])
    # the hull's own waterline is the same rectangle
    hv = np.asarray(hull.vertices)
    assert np.allclose([hv[:, 0].min(), hv[:, 0].max(), hv[:, 1].min(), hv[:, 1].max()],
                       [-half_l, half_l, -half_b, half_b])
    # the lid panels are about the configured size along both sides
    nx, ny = math.ceil(cfg.length_m / cfg.lid_panel_size_m), math.ceil(cfg.beam_m / cfg.lid_panel_size_m)
    assert lid.nb_faces == nx * ny


def test_the_bodies_the_build_solves_carry_that_lid() -> None:
    cfg = SHIPS[0]
    for body in (ship_body(Ship(cfg, WATER)), multibody(AUHConfig(), cfg, WATER, (3.0, -2.4, -2.0))):
        lid = body.lid_mesh
        assert lid is not None
        v = np.asarray(lid.vertices)
        assert np.abs(v[:, 0]).max() == pytest.approx(10.0) and np.abs(v[:, 1]).max() == pytest.approx(2.0)


def test_the_lid_removes_the_first_irregular_frequency() -> None:
    cfg = SHIPS[0]
    ship = Ship(cfg, WATER)
    hull, lid = ship_meshes(ship)
    w_irr = first_irregular_frequency(cfg, WATER.g_m_s2)
    assert w_irr == pytest.approx(3.643, abs=1e-3)  # above the database's 3.5 rad/s, but it reaches into it
    omegas = w_irr + np.array([-0.02, 0.0, 0.02])
    damping = {}
    for name, lid_mesh in (("none", None), ("lid", lid)):
        cg = ship.center_of_mass
        body = cpt.FloatingBody(mesh=hull, lid_mesh=lid_mesh, dofs=cpt.rigid_body_dofs(rotation_center=cg),
                                center_of_mass=cg, name="ship")
        solver = cpt.BEMSolver(method="indirect")
        damping[name] = np.array([
            solver.solve(cpt.RadiationProblem(body=body, radiating_dof="Heave", omega=float(w), rho=WATER.rho_kg_m3,
                                              g=WATER.g_m_s2), _check_wavelength=False).forces["Heave"].imag / w
            for w in omegas])
    # measured: without the lid B33 = +19.4, −71.3, −176 t/s across ω_irr ± 0.02; with it positive and smooth
    assert damping["none"][1] < 0.0, damping
    assert np.all(damping["lid"] > 0.0), damping
    smooth = 0.5 * (damping["lid"][0] + damping["lid"][2])
    assert abs(damping["lid"][1] - smooth) < 0.01 * smooth, damping
