"""Mean drift loads from Capytaine solves, against independent routes (:func:`hydro.bem.checks.alone_drift`).

Truths:
- a fixed, deeply submerged small sphere: the mean vertical force tends to G.I. Taylor's (1928) force on a body in
  a curved stream, F̄z = (3/2)ρV⟨(u·∇)u⟩_z = (3/2)ρV g k² e^{2kz} per m² of amplitude (|u|² of the incident wave is
  ω²e^{2kz}, constant in time), as kR → 0 and the free surface's images fade;
- the control surface against Capytaine's own far-field (Maruo–Newman) drift, from the Kochin functions of the
  same kind of solve: horizontal force and yaw, fixed and moving, within 5 %;
- Pinkster's pressure integral on a smooth body (sphere) against the control surface, in both frames, within 5 %,
  approaching it as the mesh is refined; on the knife-edge lens it converges too slowly to be the method (the
  reason the database integrates on a control surface);
- the mean moment about the axis of a body of revolution: zero in body axes (the normals cross it), and in earth
  axes for a fixed one;
- the control surface may be any closed surface in the water around the body;
- the flow of a wave from heading Δ is the heading-0 flow turned by Δ (the AUH is axisymmetric).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hydro.bem.checks import alone_drift
from hydro.bem.config import AUHConfig, DriftConfig, HydroConfig, WaterConfig
from hydro.bem.drift import body_axes, control_surface, mean_load
from hydro.bem.solve import far_field_drift

RHO, G = 1025.0, 9.81
WATER = WaterConfig(rho_kg_m3=RHO, g_m_s2=G)


def sphere_cfg(radius: float, mesh: tuple[int, int], bg: float = 0.0) -> HydroConfig:
    vol = 4.0 / 3.0 * math.pi * radius**3
    auh = AUHConfig(profile="ellipsoid", diameter_m=2 * radius, height_m=2 * radius, mass_kg=RHO * vol, bg_m=bg,
                    n_profile=mesh[0], n_theta=mesh[1])
    return HydroConfig(water=WATER, auh=auh, alone_z_m=(-10 * radius,),
                       drift=DriftConfig(radius_m=1.6 * radius, half_height_m=1.5 * radius,
                                                               n_polar=16, n_azimuth=32))


def lens_cfg(mesh: tuple[int, int] = (32, 32)) -> HydroConfig:
    return HydroConfig(water=WATER, auh=AUHConfig(n_profile=mesh[0], n_theta=mesh[1]))


def free_rao(sol, cfg: HydroConfig, omega: float, roll_pitch_damping_ratio: float = 0.1,  # type: ignore[no-untyped-def]
             amplitudes: np.ndarray | None = None) -> np.ndarray:
    """The alone AUH's motion (ours, phase at the CG) on its own coefficients, roll/pitch damped as asked.

    The waves of the solve have complex ``amplitudes`` (default: one wave of unit amplitude).
    """
    from hydro.bem.bodies import AUH
    from hydro.bem.motion import solve_motion, viscous_damping

    auh = AUH(cfg.auh, cfg.water)
    m, k = auh.mass_matrix, auh.hydrostatic_stiffness
    bv = viscous_damping(m, k, np.array([omega, omega + 1e-3]), np.stack([sol.added_mass] * 2),
                         {3: roll_pitch_damping_ratio, 4: roll_pitch_damping_ratio})
    c = np.ones(len(sol.excitation)) if amplitudes is None else np.asarray(amplitudes)
    return solve_motion(omega, m, k, sol.added_mass, sol.damping + bv, c @ sol.excitation)


def first_order_load(sol, omega: float, xi: np.ndarray,  # type: ignore[no-untyped-def]
                     amplitudes: np.ndarray | None = None) -> np.ndarray:
    c = np.ones(len(sol.excitation)) if amplitudes is None else np.asarray(amplitudes)
    return c @ sol.excitation + (omega**2 * sol.added_mass - 1j * omega * sol.damping) @ xi


def test_a_fixed_deep_small_sphere_feels_taylors_mean_vertical_force() -> None:
    """The deviation is the panels' (first order in their size, like the sphere's added mass, +4 % on 24 × 48 with
    the source formulation): extrapolated to zero panel size it vanishes; at kR = 0.2 a finite-size part remains."""
    radius, depth = 0.5, 4.0  # centre 8 radii down
    vol = 4.0 / 3.0 * math.pi * radius**3

    def ratio(mesh: tuple[int, int], kr: float) -> float:
        k = kr / radius
        sol = alone_drift(sphere_cfg(radius, mesh), -depth, math.sqrt(G * k))
        return float(mean_load(sol.surface, np.eye(6)[0])[2] / (1.5 * RHO * vol * G * k * k * math.exp(-2 * k * depth)))

    e24, e32 = ratio((24, 48), 0.05) - 1.0, ratio((32, 64), 0.05) - 1.0
    limit = (32 * e32 - 24 * e24) / 8  # e(h) = e0 + C h, h ∝ 1/n
    e24_long = ratio((24, 48), 0.2) - 1.0
    print(f"Taylor limit, kR = 0.05: +{e24:.4f} (24 × 48), +{e32:.4f} (32 × 64), extrapolated {limit:+.4f}; "
          f"kR = 0.2: +{e24_long:.4f}")
    # measured: +0.0377, +0.0291, extrapolated +0.0036; kR = 0.2 on 24 × 48: +0.054
    assert 0 < e32 < e24 < 0.05
    assert abs(limit) < 0.01
    assert e24_long > e24  # the finite-size correction grows with kR


@pytest.mark.parametrize("z, omega, heading_deg", [(-1.0, 3.0, 30.0), (-2.0, 1.8, 0.0), (-0.6, 2.4, 120.0)])
def test_control_surface_agrees_with_capytaines_far_field(z: float, omega: float, heading_deg: float) -> None:
    """Within 5 % of the far field's horizontal drift (and yaw within 5 % of it times the diameter).

    A free AUH in long waves follows the water: its drift is then a residual of 1–3 % of the fixed AUH's (measured
    at 1.8 rad/s, z = −2 m: 0.0027 against 0.0021 N/m², the fixed 0.082); the floor of 1 % of the fixed drift
    covers that.
    """
    cfg = lens_cfg()
    h = math.radians(heading_deg)
    sol = alone_drift(cfg, z, omega, (h,))
    xi = free_rao(sol, cfg, omega)
    fixed_scale = 0.0
    for label, motion in (("fixed", np.zeros(6, dtype=complex)), ("free", xi)):
        near = mean_load(sol.surface, np.concatenate([[1.0], motion[:5]]))
        far = far_field_drift(cfg, z, omega, h, motion)
        scale = float(np.hypot(*far[:2]))
        fixed_scale = fixed_scale or scale
        tol = 0.05 * scale + 0.01 * fixed_scale * (label == "free")
        print(label, z, omega, heading_deg, "surface", near[[0, 1, 5]], "far field", far)
        assert np.hypot(*(near[:2] - far[:2])) < tol, (label, near, far)
        assert abs(near[5] - far[2]) < tol * cfg.auh.diameter_m, (label, near, far)


def test_the_drift_moment_about_a_body_of_revolutions_axis_is_zero() -> None:
    """Two waves 70° apart make the lightly damped AUH roll and pitch about two axes: in earth axes its tilted axis
    then carries a mean moment about the vertical, in its own axes none (the hull's normals all cross its axis)."""
    cfg = lens_cfg()
    omega = 2.6
    sol = alone_drift(cfg, -1.0, omega, (math.radians(20.0), math.radians(90.0)))
    amps = np.array([1.0, 0.7 * np.exp(0.9j)])
    xi = free_rao(sol, cfg, omega, roll_pitch_damping_ratio=0.02, amplitudes=amps)
    z = np.concatenate([amps, xi[:5]])
    earth = mean_load(sol.surface, z)
    body = body_axes(earth, xi, first_order_load(sol, omega, xi, amps))
    fixed = mean_load(sol.surface, np.concatenate([amps, np.zeros(5)]))
    lever = 0.5 * cfg.auh.diameter_m
    print("yaw: fixed", fixed[5], "free, earth axes", earth[5], "body axes", body[5], "|F|", np.linalg.norm(body[:3]))
    assert abs(fixed[5]) < 1e-3 * lever * np.linalg.norm(fixed[:3])
    assert abs(earth[5]) > 2e-2 * lever * np.linalg.norm(earth[:3])  # the test is not idle
    # measured: earth −0.185 N·m/m², body 8.9e-4 (the two routes' discretisations differ: the flow on the surface,
    # the pressure on the panels), against 150 N/m² of body-axes force
    assert abs(body[5]) < 1e-2 * abs(earth[5]), (earth, body)


def test_pinkster_matches_the_control_surface_on_a_smooth_body() -> None:
    """Gaps against the fixed sphere's mean load (a free one's is a residual of its fixed and motion terms, each of
    that size); both frames, the CG 0.2 m below the centre so that the rotations count."""
    omega = math.sqrt(G * 0.8)
    gaps = []
    for mesh in ((16, 32), (32, 64)):
        cfg = sphere_cfg(1.0, mesh, bg=0.2)
        sol = alone_drift(cfg, -2.7, omega, (0.4,))
        xi = free_rao(sol, cfg, omega)
        z = np.concatenate([[1.0], xi[:5]])
        cs_e = mean_load(sol.surface, z)
        cs_b = body_axes(cs_e, xi, first_order_load(sol, omega, xi))
        cs_e_g = cs_e.copy()  # about the moving CG, as Pinkster's earth-axes moment is
        cs_e_g[3:] -= 0.5 * np.real(np.cross(xi[:3], np.conj(first_order_load(sol, omega, xi)[:3])))
        fixed_cs = mean_load(sol.surface, np.eye(6)[0])
        scale = np.abs(fixed_cs).max()
        gaps.append(max(np.abs(mean_load(sol.near_body, np.eye(6)[0]) - fixed_cs).max(),
                        np.abs(mean_load(sol.near_body, z) - cs_b).max(),
                        np.abs(mean_load(sol.near_earth, z) - cs_e_g).max()) / scale)
    # measured: 7.3 % on 16 × 32 panels, 3.8 % on 32 × 64 (first order in the panel size)
    print("Pinkster vs control surface, worst gap / the fixed sphere's load:", np.round(gaps, 4))
    assert gaps[1] < 0.05 and gaps[1] < 0.7 * gaps[0], gaps


def test_any_control_surface_gives_the_same_load() -> None:
    cfg = lens_cfg((16, 32))
    z_cg, omega = -1.5, 2.2
    c = np.array([0.0, 0.0, z_cg + cfg.auh.bg_m])
    forms = [alone_drift(cfg, z_cg, omega, (0.3,), surface=control_surface(c, a, h, 12, 24)).surface
             for a, h in ((0.65, 0.35), (0.75, 0.5), (1.2, 1.0))]
    scale = np.abs(forms[0]).max()
    # measured: 0.11 % and 0.61 % of the largest entry, the same on 12 × 24, 24 × 48 and 40 × 80 quadrature points:
    # not the quadrature's but the tabulated Green function's (its flow is harmonic to ~1e-3)
    for f in forms[1:]:
        assert np.abs(f - forms[0]).max() < 1e-2 * scale


def test_the_two_wave_form_is_the_turned_heading_zero_flow() -> None:
    """What the far model rests on: the database turns the AUH's heading-0 flow instead of solving each heading.

    The form of two waves from direct solves at 0° and Δ = 45° (three of the 15° steps) against the stored form
    turned by Δ, and a direct solve at an off-grid pair against the trigonometric interpolation between steps.
    """
    from hydro.bem.solve import Piece, Task, run_piece
    from hydro.freq.drift import periodic_interp

    cfg = dataclasses.replace(lens_cfg((16, 24)), alone_mesh=dataclasses.replace(lens_cfg().alone_mesh, n_profile=16,
                                                                                 n_theta=24),
                              alone_z_m=(-1.5,))
    omega = float(cfg.frequencies.omegas[18])
    piece = run_piece(Piece(Task("alone", (0,)), 18), cfg)  # the database's AUH-alone piece (fine-mesh settings)
    for delta_deg in (45.0, 37.0):
        d = math.radians(delta_deg)
        sol = alone_drift(dataclasses.replace(cfg, auh=dataclasses.replace(cfg.auh, n_profile=16, n_theta=24)),
                          -1.5, omega, (0.0, d))
        direct = sol.surface[:, 0, 1]  # Q[W(0), W(Δ)]
        stored = periodic_interp(piece["drift_ww_delta"], d)
        scale = np.abs(piece["drift_ww_delta"]).max()
        print(delta_deg, "direct", np.round(direct, 4), "stored", np.round(stored, 4))
        assert np.abs(direct - stored).max() < 2e-3 * scale, delta_deg
