"""Verification of the Capytaine pipeline (:func:`hydro.bem.solve.run_task`, "alone" tasks) against analytic results.

Bodies are spheres and a thin oblate spheroid built through :class:`hydro.bem.config.AUHConfig` with
``profile="ellipsoid"``, so the whole chain (meridian → axisymmetric mesh → CG/rotation centre →
Capytaine → our e^{+iωt} convention) is exercised. Every solve uses the axisymmetric mesh, 2–3
frequencies and at most a few thousand panels; the module runs in ~15 s on 2 cores.

Accuracy of the pipeline's solver. ``run_task`` solves the AUH with Capytaine's *direct* (potential)
formulation, constant panels and centroid collocation, on a mesh whose meridian :func:`hydro.bem.solve.auh_mesh`
widens radially by √(V / V_inscribed) so that it displaces exactly the analytic volume V (to 1e-14). The
Froude–Krylov force is then exact to ≤ 2e-6. The sphere's added mass converges from above, against ρV/2
(with its 0.02 % / 0.04 % wall-image correction at 10 radii depth): surge / heave +1.17 % / +2.81 % on
12×24 panels, +0.36 % / +0.76 % on 24×48, +0.18 % / +0.31 % on 40×80 — observed orders 1.4–1.9, not a
clean power of h. Most of it is the widening itself: it makes the sphere a slightly oblate polyhedron
(radius × 1.0036 at 24×48), raising heave more than surge; on the unwidened inscribed mesh the same
solver gives −0.12 % / −0.35 % at 24×48 (and a −0.71 % volume). Tolerances below are set from these
measured errors with a margin of about 1.5–3, and the convergence tests check monotone, at least
first-order convergence without assuming an asymptotic rate (no Richardson extrapolation).

Notation: a = radius, c = polar semi-axis, V = displaced volume, ρ = water density, k = ω²/g (deep water),
z_c = depth of the body's centre (< 0). DOF order surge, sway, heave, roll, pitch, yaw.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy import integrate

from hydro.bem.bodies import AUH
from hydro.bem.config import AloneMeshConfig, AUHConfig, DriftConfig, FrequencyConfig, HydroConfig, WaterConfig
from hydro.bem.solve import Task, auh_mesh, run_task

RHO = 1025.0
G = 9.81
WATER = WaterConfig(rho_kg_m3=RHO, g_m_s2=G)

SPHERE_D = 1.0
SPHERE_A = 0.5 * SPHERE_D
SPHERE_V = math.pi * SPHERE_D**3 / 6.0
DEEP_ZC = -5.0
"""Centre depth of the 'deep' bodies: 10 radii. Rigid-wall image corrections ~ (3/8)(a/|z_c|)³ ≈ 4e-4."""
SPHERE_BG = 0.1
"""The deep sphere's CG is put 0.1 m below its centre to exercise the rotation-centre bookkeeping."""
N_FINE = (24, 48)
"""(n_profile, n_theta) of the reference sphere mesh: 1152 panels."""

TRANSLATION = (0, 1, 2)


# ------------------------------------------------------------------------------------------- helpers
def ellipsoid_cfg(diameter: float, height: float, z_cg: tuple[float, ...], omegas: tuple[float, float, int],
                  mesh: tuple[int, int], bg: float = 0.0) -> HydroConfig:
    """A spheroid hull (neutrally buoyant) solved alone at CG depths ``z_cg`` for ``omegas`` = (min, max, n)."""
    volume = math.pi * diameter**2 * height / 6.0
    auh = AUHConfig(profile="ellipsoid", diameter_m=diameter, height_m=height, mass_kg=RHO * volume,
                    bg_m=bg, n_profile=mesh[0], n_theta=mesh[1])
    return HydroConfig(auh=auh, water=WATER, frequencies=FrequencyConfig(*omegas), alone_z_m=z_cg,
                       headings_deg=(0.0,), alone_mesh=AloneMeshConfig(n_profile=mesh[0], n_theta=mesh[1]),
                       alone_high_frequencies=high_band(omegas[1]),
                       drift=DriftConfig(radius_m=0.5 * diameter + 0.25, half_height_m=0.5 * height + 0.25))


def high_band(top: float) -> FrequencyConfig:
    """A small band just above ``top`` (rad/s): the alone task always solves one; its values are tested too."""
    return FrequencyConfig(1.05 * top, 1.1 * top, 2)


def solve(cfg: HydroConfig, i: int = 0) -> dict[str, Any]:
    """Run the 'alone' task at ``cfg.alone_z_m[i]``; add omegas, k, the exact and the mesh volume."""
    res = dict(run_task(Task("alone", (i,)), cfg, n_threads=2))
    auh = AUH(cfg.auh, cfg.water)
    res["omega"] = cfg.alone_omegas
    res["k"] = res["omega"] ** 2 / cfg.water.g_m_s2
    res["volume"] = auh.volume
    res["mesh_volume"] = float(auh_mesh(auh).merged().volume)
    res["z_c"] = cfg.alone_z_m[i] + cfg.auh.bg_m
    res["radius"] = auh.radius
    return res


def normaliser(length: float) -> np.ndarray:
    """6×6 matrix L^{n_i + n_j} (n = 0 for translations, 1 for rotations) making coefficients commensurable."""
    n = np.array([0, 0, 0, 1, 1, 1])
    return length ** (n[:, None] + n[None, :])


def phase_error_deg(value: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """Angle of value / expected in degrees, in (-180, 180]."""
    return np.degrees(np.angle(np.asarray(value) / np.asarray(expected)))


def lamb_oblate_coefficients(c_over_a: float) -> tuple[float, float]:
    """Added-mass coefficients (axial k_z, equatorial k_x) of an oblate spheroid (c < a) in infinite fluid.

    Lamb, *Hydrodynamics*, 6th ed. (1932), Art. 114 (translation of an ellipsoid along a principal axis):
    the added mass is k ρ V with k = α₀ / (2 − α₀) and α₀ = abc ∫₀^∞ dλ / ((a_i² + λ) Δ(λ)),
    Δ = √((a² + λ)(b² + λ)(c² + λ)), a_i the semi-axis along the motion; α₀ + β₀ + γ₀ = 2. For the
    oblate spheroid a = b > c with eccentricity e = √(1 − c²/a²) the integral for the axis of symmetry is
    γ₀ = (2 / e²) [1 − √(1 − e²) arcsin(e) / e] (tabulated e.g. in Korotkin, *Added masses of ship
    structures* (2009)), and α₀ = β₀ = (2 − γ₀) / 2. Sphere (e → 0): γ₀ = 2/3, k = 1/2. Disc (c → 0):
    2 − γ₀ ≈ π c / a, so k_z ρ V → (2a / πc) ρ (4/3) π a² c = (8/3) ρ a³.
    """
    if not 0.0 < c_over_a < 1.0:
        raise ValueError(f"c_over_a = {c_over_a} must be in (0, 1) for an oblate spheroid")
    e = math.sqrt(1.0 - c_over_a**2)
    gamma0 = 2.0 / e**2 * (1.0 - math.sqrt(1.0 - e**2) * math.asin(e) / e)
    alpha0 = 0.5 * (2.0 - gamma0)
    return gamma0 / (2.0 - gamma0), alpha0 / (2.0 - alpha0)


def lamb_integral(a: float, b: float, c: float, axis: int) -> float:
    """Lamb's α₀, β₀ or γ₀ (``axis`` = 0, 1, 2) by direct quadrature of its defining integral."""
    semi = (a, b, c)[axis]

    def f(t: float) -> float:  # λ = t / (1 − t) maps [0, ∞) onto [0, 1); dλ = dt / (1 − t)²
        lam = t / (1.0 - t)
        delta = math.sqrt((a * a + lam) * (b * b + lam) * (c * c + lam))
        return 1.0 / ((semi * semi + lam) * delta) / (1.0 - t) ** 2

    val, _ = integrate.quad(f, 0.0, 1.0, limit=400, epsabs=0.0, epsrel=1e-11, points=[1e-6, 1e-4, 1e-2])
    return a * b * c * val


# ------------------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def deep_sphere() -> dict[str, Any]:
    """Sphere a = 0.5 m, centre at 10 radii depth, CG 0.1 m below the centre, ω = 0.3 and 1.0 rad/s."""
    cfg = ellipsoid_cfg(SPHERE_D, SPHERE_D, (DEEP_ZC - SPHERE_BG,), (0.3, 1.0, 2), N_FINE, bg=SPHERE_BG)
    return solve(cfg)


@pytest.fixture(scope="module")
def sphere_mesh_series(deep_sphere: dict[str, Any]) -> dict[tuple[int, int], dict[str, Any]]:
    """The deep sphere on a coarse, the reference and a fine mesh (the latter 3200 panels, ~4 s)."""
    out = {N_FINE: deep_sphere}
    for mesh in ((12, 24), (40, 80)):
        out[mesh] = solve(ellipsoid_cfg(SPHERE_D, SPHERE_D, (DEEP_ZC - SPHERE_BG,), (0.3, 1.0, 2), mesh,
                                        bg=SPHERE_BG))
    return out


@pytest.fixture(scope="module")
def wall_spheres() -> tuple[dict[str, Any], dict[str, Any]]:
    """Sphere (bg = 0) at centre depth 1 m (= 2 radii) and 5 m, at very low frequency (ω = 0.05, 0.1 rad/s)."""
    cfg = ellipsoid_cfg(SPHERE_D, SPHERE_D, (DEEP_ZC, -1.0), (0.05, 0.1, 2), N_FINE)
    return solve(cfg, 1), solve(cfg, 0)


DISC_C_OVER_A = 0.05


@pytest.fixture(scope="module")
def thin_discs() -> dict[tuple[int, int], dict[str, Any]]:
    """Oblate spheroid D = 1 m, height 0.05 m (c/a = 0.05), centre 10 radii deep, on two meshes."""
    out = {}
    for mesh in ((12, 24), (24, 48)):
        cfg = ellipsoid_cfg(SPHERE_D, DISC_C_OVER_A * SPHERE_D, (DEEP_ZC,), (0.3, 1.0, 2), mesh)
        out[mesh] = solve(cfg)
    return out


@pytest.fixture(scope="module")
def lens_near_surface() -> dict[str, Any]:
    """The study's lens AUH (default AUHConfig, bg = 0.037 m) at CG depth 0.6 m, strong wave effects."""
    cfg = HydroConfig(auh=AUHConfig(n_profile=16, n_theta=32), water=WATER,
                      frequencies=FrequencyConfig(1.0, 3.0, 3), alone_z_m=(-0.6,), headings_deg=(0.0,),
                      alone_mesh=AloneMeshConfig(n_profile=16, n_theta=32), alone_high_frequencies=high_band(3.0))
    return solve(cfg)


# ------------------------------------------------------------------------- 0. the analytic formulas
def test_lamb_closed_form_matches_integral_and_limits() -> None:
    a = 0.5
    for ratio in (0.9, 0.5, 0.05, 0.02):
        c = ratio * a
        kz, kx = lamb_oblate_coefficients(ratio)
        g0 = lamb_integral(a, a, c, 2)
        a0 = lamb_integral(a, a, c, 0)
        assert abs(g0 + 2.0 * a0 - 2.0) < 1e-8  # α₀ + β₀ + γ₀ = 2
        assert kz == pytest.approx(g0 / (2.0 - g0), rel=1e-7)
        assert kx == pytest.approx(a0 / (2.0 - a0), rel=1e-7)
    # sphere limit 1/2 (e → 0, cancellation-limited in double precision, hence 1e-4)
    assert lamb_oblate_coefficients(1.0 - 1e-6)[0] == pytest.approx(0.5, rel=1e-4)
    assert lamb_oblate_coefficients(1.0 - 1e-6)[1] == pytest.approx(0.5, rel=1e-4)
    # disc limit: with s = c/a, 2 − γ₀ = π s − 4 s² + O(s³), so k_z ρ V / ((8/3) ρ a³) = k_z π s / 2
    # = 1 + (4/π − π/2) s + O(s²) = 1 − 0.298 s + O(s²)
    for ratio in (1e-1, 5e-2, 1e-2, 1e-3, 1e-4):
        kz, _ = lamb_oblate_coefficients(ratio)
        disc = kz * math.pi * ratio / 2.0
        assert abs(disc - (1.0 + (4.0 / math.pi - math.pi / 2.0) * ratio)) < 2.0 * ratio**2, (ratio, disc)


# ---------------------------------------------------------------------------- 1. deeply submerged sphere
def test_deep_sphere_translational_added_mass(deep_sphere: dict[str, Any]) -> None:
    """A_11 = A_22 = A_33 → ρV/2 (potential flow around a sphere in unbounded fluid)."""
    a_an = 0.5 * RHO * SPHERE_V
    assert deep_sphere["volume"] == pytest.approx(SPHERE_V, rel=1e-12)
    am = deep_sphere["added_mass"]
    for j in TRANSLATION:
        # measured +0.38 … +0.40 % (surge, sway) and +0.79 … +0.84 % (heave), ω = 0.3 … 1 rad/s: the mesh
        # error (mostly the radial widening, see the module docstring) plus the 0.02–0.05 % free-surface effect
        assert np.all(np.abs(am[:, j, j] / a_an - 1.0) < 0.015), (j, am[:, j, j] / a_an)
    # axisymmetry: surge and sway identical
    np.testing.assert_allclose(am[:, 0, 0], am[:, 1, 1], rtol=1e-9)
    # the free surface 10 radii above changes A by < 0.1 % between ω = 0.3 and 1.0 rad/s (measured 0.02 % surge,
    # 0.05 % heave)
    np.testing.assert_allclose(am[0, TRANSLATION, TRANSLATION], am[1, TRANSLATION, TRANSLATION], rtol=1e-3)


def test_deep_sphere_added_mass_converges(sphere_mesh_series: dict[tuple[int, int], dict[str, Any]]) -> None:
    """Errors shrink monotonically with refinement, from above and at least at first order, toward ρV/2.

    Reference at ω = 0.3 rad/s, where k · 2|z_c| = 0.09 and the free surface acts as a rigid wall:
    ρV/2 · (1 + c ε³), ε = a/|z_c| = 0.1, c = 3/8 (heave) or 3/16 (surge) (Lamb, Art. 98; see the wall
    test), a +0.04 % / +0.02 % correction. Measured errors on 12×24, 24×48, 40×80 panels: surge +1.17,
    +0.36, +0.18 %; heave +2.81, +0.76, +0.31 %. The error ratios 3.2, 2.1 (surge) and 3.7, 2.4 (heave)
    exceed the first-order ratios n₂/n₁ = 2, 1.67 but correspond to orders 1.4–1.9 that drift with n: the
    O(h²) radial widening of the mesh and the solver's own error (of opposite sign, see the module
    docstring) do not combine into one power of h, so no extrapolation is attempted.
    """
    meshes = sorted(sphere_mesh_series)  # (12, 24), (24, 48), (40, 80)
    n = np.array([m[0] for m in meshes], dtype=float)
    z_c = sphere_mesh_series[meshes[0]]["z_c"]
    assert z_c == DEEP_ZC
    eps3 = (SPHERE_A / abs(z_c)) ** 3
    for j, coef in ((0, 3.0 / 16.0), (2, 3.0 / 8.0)):
        a_ref = 0.5 * RHO * SPHERE_V * (1.0 + coef * eps3)
        err = np.array([sphere_mesh_series[m]["added_mass"][0, j, j] / a_ref - 1.0 for m in meshes])
        assert np.all(err > 0.0), (j, err)  # from above on every mesh
        # each refinement divides the error by more than n₂/n₁ (at least first order, hence also monotone)
        assert np.all(err[:-1] / err[1:] > n[1:] / n[:-1]), (j, err)
        assert err[-1] < 0.005, (j, err)  # measured +0.18 % surge, +0.31 % heave on 3200 panels
    # every mesh displaces exactly the analytic volume (hydro.bem.solve.auh_mesh widens the inscribed polyhedron,
    # whose own deficit would be −2.8 %, −0.71 %, −0.26 %)
    for m in meshes:
        assert sphere_mesh_series[m]["mesh_volume"] == pytest.approx(SPHERE_V, rel=1e-12), m


def test_deep_sphere_rotation_centre(deep_sphere: dict[str, Any]) -> None:
    """With the CG bg below the centre, rotations about the CG translate the sphere by bg × angle.

    A rotation about the sphere's centre displaces no fluid (normal velocity (Ω × r)·n = 0), so about the
    CG at r_G = c − (0, 0, bg): pitch = surge × bg, roll = sway × (−bg). Hence A15 = A51 = bg A11,
    A55 = bg² A11, A24 = A42 = −bg A22, A44 = bg² A22, A66 = 0, and likewise for damping; the pressure
    force on a sphere passes through its centre, so the pitch moment about the CG is bg × surge force.
    The widened polyhedron is not a sphere (its panels are not exactly normal to the radius): measured
    deviations ≤ 0.02 % (A), ≤ 0.07 % (B, at ω = 1 rad/s) and ≤ 0.05 % (FK and diffraction moments).
    """
    bg = SPHERE_BG
    am, bd = deep_sphere["added_mass"], deep_sphere["damping"]
    for mat in (am, bd):
        np.testing.assert_allclose(mat[:, 0, 4], bg * mat[:, 0, 0], rtol=2e-3)
        np.testing.assert_allclose(mat[:, 4, 0], bg * mat[:, 0, 0], rtol=2e-3)
        np.testing.assert_allclose(mat[:, 4, 4], bg**2 * mat[:, 0, 0], rtol=2e-3)
        np.testing.assert_allclose(mat[:, 1, 3], -bg * mat[:, 1, 1], rtol=2e-3)
        np.testing.assert_allclose(mat[:, 3, 3], bg**2 * mat[:, 1, 1], rtol=2e-3)
    assert np.all(np.abs(am[:, 5, 5]) < 1e-6 * RHO * SPHERE_V * SPHERE_A**2)
    for key in ("froude_krylov", "diffraction"):
        f = deep_sphere[key]
        np.testing.assert_allclose(f[:, 4], bg * f[:, 0], rtol=2e-3)
        assert np.all(np.abs(f[:, [1, 3, 5]]) < 1e-6 * np.abs(f[:, [0]]))  # head waves: no sway/roll/yaw


def test_deep_sphere_damping_small_and_haskind(deep_sphere: dict[str, Any]) -> None:
    """Wave damping at 10 radii depth is tiny and matches the Haskind relation.

    Haskind (deep water, 3D; Newman, J. Ship Res. 6 (1962); Newman, *Marine Hydrodynamics* (1977) ch. 6):
    B_jj = k / (8π ρ g C_g) ∫₀^{2π} |X_j(β)|² dβ with C_g = g / (2ω). For a body of revolution X_3 does
    not depend on β and X_1(β) = X_1(0) cos β, so B33 = ω k |X3|² / (2 ρ g²) and B11 = ω k |X1|² / (4 ρ g²).
    With the long-wave excitation |X| = (ρV + ρV/2) ω² e^{k z_c} (see the excitation test):
    B33 = (9/8) ρ V² ω⁵ k e^{2 k z_c} / g² and B11 = B33 / 2.
    """
    om, k, zc = deep_sphere["omega"], deep_sphere["k"], deep_sphere["z_c"]
    am, bd = deep_sphere["added_mass"], deep_sphere["damping"]
    x = deep_sphere["froude_krylov"] + deep_sphere["diffraction"]
    for j in TRANSLATION:
        # measured B/(ωA) = 4e-7 / 8e-7 (surge / heave, ω = 0.3) and 2.3e-4 / 4.5e-4 (ω = 1): barely any waves
        assert np.all(bd[:, j, j] < 1e-3 * om * am[:, j, j])
        assert np.all(bd[:, j, j] > 0.0)
    # Haskind with the BEM's own excitation: independent solves (radiation vs diffraction), each with its
    # own mesh error; measured B/Haskind = 1.0029 … 1.0055 (heave), 1.0018 (surge) on 24×48 and
    # 1.0018 / 1.0012 on 40×80
    hask33 = om * k * np.abs(x[:, 2]) ** 2 / (2.0 * RHO * G**2)
    hask11 = om * k * np.abs(x[:, 0]) ** 2 / (4.0 * RHO * G**2)
    np.testing.assert_allclose(bd[:, 2, 2], hask33, rtol=0.015)
    np.testing.assert_allclose(bd[:, 0, 0], hask11, rtol=0.015)
    # analytic small-body value: carries the excitation's error twice (|X|² with |X| +0.27 % / +0.13 %, see
    # the excitation test), the Haskind mismatch above and O((ka)²); measured +0.85 … +1.08 % (heave) and
    # +0.43 … +0.45 % (surge)
    b33_an = 9.0 / 8.0 * RHO * SPHERE_V**2 * om**5 * k * np.exp(2.0 * k * zc) / G**2
    np.testing.assert_allclose(bd[:, 2, 2], b33_an, rtol=0.02)
    np.testing.assert_allclose(bd[:, 0, 0], 0.5 * b33_an, rtol=0.02)


# ------------------------------------------------------------------------ 1b. sphere near the free surface
def test_sphere_near_surface_low_frequency_wall_limit(wall_spheres: tuple[dict[str, Any], dict[str, Any]]
                                                      ) -> None:
    """As ω → 0 the free-surface condition ω²φ/g − ∂φ/∂z = 0 becomes a rigid wall ∂φ/∂z = 0 (image of the
    same sign), and the sphere's added mass at centre distance h from a wall is, to first order in
    ε³ = (a/h)³, ρV/2 · (1 + 3/8 ε³) moving normal to it and ρV/2 · (1 + 3/16 ε³) parallel to it
    (Lamb, *Hydrodynamics*, Art. 98; next terms O(ε⁶) ≈ 0.1 % at ε = 1/2).

    Taking the ratio to the same mesh at 10 radii depth cancels most of the mesh error (+0.75 % heave,
    +0.36 % surge there), leaving a 4.6 % (heave) / 2.3 % (surge) free-surface effect that is checked to
    5 % of itself (measured 1.9–2.0 % and 1.0–1.2 % of it) — this also pins the sign: the high-frequency
    limit φ = 0 would lower A by as much. The near sphere's A is also checked against the analytic value
    itself (measured +0.84 % heave, +0.39 % surge: the mesh error plus O(ε⁶) ≈ 0.07 %).
    """
    near, deep = wall_spheres
    assert near["z_c"] == -1.0 and deep["z_c"] == DEEP_ZC
    eps3 = (SPHERE_A / abs(near["z_c"])) ** 3
    eps3_deep = (SPHERE_A / abs(deep["z_c"])) ** 3
    for j, coef in ((2, 3.0 / 8.0), (0, 3.0 / 16.0), (1, 3.0 / 16.0)):
        ratio = near["added_mass"][:, j, j] / deep["added_mass"][:, j, j]
        expected = (1.0 + coef * eps3) / (1.0 + coef * eps3_deep)
        np.testing.assert_allclose(ratio - 1.0, expected - 1.0, rtol=0.05, err_msg=f"dof {j}")
        a_wall = 0.5 * RHO * SPHERE_V * (1.0 + coef * eps3)
        np.testing.assert_allclose(near["added_mass"][:, j, j], a_wall, rtol=0.015, err_msg=f"dof {j}")
    # at these frequencies (k a ≤ 5e-4) there is essentially no wave damping (measured B/(ωA) ≤ 1.3e-9)
    om = near["omega"]
    assert np.all(near["damping"][:, 2, 2] < 1e-3 * om * near["added_mass"][:, 2, 2])


# ----------------------------------------------------------------------------------- 2. thin-disc limit
def test_thin_disc_heave_added_mass(thin_discs: dict[tuple[int, int], dict[str, Any]]) -> None:
    """Very oblate spheroid (c/a = 0.05) broadside: A33 → Lamb's value, close to the disc's (8/3) ρ a³.

    Measured A33 / Lamb − 1: +9.28 % (12×24) and +2.19 % (24×48), the same on both frequencies. About half
    is the mesh widening: at fixed volume it enlarges the rim radius by √(V / V_inscribed) (× 1.0036 at
    24×48) and A33 ∝ a³; on the unwidened inscribed mesh the same solver gives +4.6 % and +1.09 %. The
    error is not in an asymptotic regime (measured +0.90 % on 32×64 and −0.21 % on 48×96: it changes sign),
    so no extrapolation is made; the test asserts the error on the finer mesh and at least a first-order
    reduction from the coarser one (measured ratio 4.2 for n_profile 12 → 24).
    """
    a = 0.5 * SPHERE_D
    c = DISC_C_OVER_A * a
    kz, _ = lamb_oblate_coefficients(DISC_C_OVER_A)
    volume = 4.0 / 3.0 * math.pi * a * a * c
    a_lamb = kz * RHO * volume
    a_disc = 8.0 / 3.0 * RHO * a**3
    assert a_lamb / a_disc == pytest.approx(0.9854, abs=1e-4)  # the spheroid's thickness lowers A by 1.5 %
    coarse, fine = thin_discs[(12, 24)], thin_discs[(24, 48)]
    assert fine["volume"] == pytest.approx(volume, rel=1e-12)
    for res in (coarse, fine):
        assert res["mesh_volume"] == pytest.approx(volume, rel=1e-12)
    err_c = coarse["added_mass"][:, 2, 2] / a_lamb - 1.0
    err_f = fine["added_mass"][:, 2, 2] / a_lamb - 1.0
    assert np.all(np.abs(err_f) < 0.03), err_f  # measured +2.19 %
    assert np.all(np.abs(err_f) < 0.5 * np.abs(err_c)), (err_c, err_f)  # 12 → 24: at least first order
    # the disc limit itself, within the 1.5 % thickness effect plus the mesh error (measured +0.70 %)
    assert np.all(np.abs(fine["added_mass"][:, 2, 2] / a_disc - 1.0) < 0.02)
    # edgewise (surge) the thin spheroid displaces almost no fluid: A11 = k_x ρ V with k_x = 0.0383 (Lamb),
    # 0.3 % of A33; measured +0.33 % (12×24) and +0.12 … +0.13 % (24×48)
    _, kx = lamb_oblate_coefficients(DISC_C_OVER_A)
    np.testing.assert_allclose(coarse["added_mass"][:, 0, 0], kx * RHO * volume, rtol=0.01)
    np.testing.assert_allclose(fine["added_mass"][:, 0, 0], kx * RHO * volume, rtol=0.005)


# --------------------------------------------------------------------- 3. long-wave excitation, phases
def test_sphere_froude_krylov_long_wave_and_phase(deep_sphere: dict[str, Any]) -> None:
    """Froude–Krylov force on the sphere, magnitude and phase in our e^{+iωt} convention.

    Incident wave η = Re(a e^{i(ωt − kx)}): potential Φ = (i g a / ω) e^{kz − ikx} (so that
    η = −(1/g) ∂φ/∂t at z = 0), dynamic pressure P = −iωρΦ = ρ g a e^{kz − ikx}. The FK force is
    F = −∫_S P n dS = −∫_V ∇P dV (n out of the body). The integrand e^{k(z − ix)} is harmonic, so by the
    mean-value theorem its integral over a ball is exactly V times its value at the centre:
        F_3 = −ρ g k a V e^{k z_c} = −ρ V ω² a e^{k z_c}     (phase 180°: a crest pushes a submerged body
                                                             down — the fluid there accelerates downward)
        F_1 = +i ρ g k a V e^{k z_c} = +i ρ V ω² a e^{k z_c}  (phase +90°: leads the elevation at x = 0).
    Both are ρV times the fluid acceleration at the centre. The heave phase is insensitive to the time
    convention (the force is real); the surge phase (+i, not −i) is the test of the e^{-iωt} → e^{+iωt}
    conversion. The mesh displaces exactly V (:func:`hydro.bem.solve.auh_mesh` widens the inscribed polyhedron)
    but is not a ball, so the mean-value theorem holds up to O((ka)²) times its out-of-roundness (0.4 %):
    measured |F / F_exact − 1| = 1e-8 (ω = 0.3 rad/s) and 1.7e-6 (ω = 1 rad/s), phases exact to 1e-11°.
    """
    om, k, zc = deep_sphere["omega"], deep_sphere["k"], deep_sphere["z_c"]
    fk = deep_sphere["froude_krylov"]
    assert deep_sphere["mesh_volume"] == pytest.approx(SPHERE_V, rel=1e-12)
    ref = RHO * SPHERE_V * om**2 * np.exp(k * zc)
    np.testing.assert_allclose(fk[:, 2], -ref, rtol=1e-4)
    np.testing.assert_allclose(fk[:, 0], 1j * ref, rtol=1e-4)
    assert np.all(np.abs(phase_error_deg(fk[:, 2], -1.0)) < 0.01)
    assert np.all(np.abs(phase_error_deg(fk[:, 0], 1j)) < 0.01)


def test_sphere_excitation_long_wave_taylor(deep_sphere: dict[str, Any]) -> None:
    """Total excitation X = FK + diffraction of a small body in long waves (G. I. Taylor, Proc. R. Soc.
    A 120 (1928); Newman (1977) ch. 6): X_j = (ρV + A_jj) × the fluid acceleration a_j at the centre, i.e.
    X_3 = −(ρV + A33) ω² e^{k z_c} and X_1 = +i (ρV + A11) ω² e^{k z_c}; for the sphere A = ρV/2, so
    |X| = 1.5 ρ V ω² e^{k z_c} (corrections O((ka)²) ≤ 0.3 % and O(e^{2 k z_c} (ka)³) here).
    """
    om, k, zc = deep_sphere["omega"], deep_sphere["k"], deep_sphere["z_c"]
    x = deep_sphere["froude_krylov"] + deep_sphere["diffraction"]
    ref = 1.5 * RHO * SPHERE_V * om**2 * np.exp(k * zc)
    # measured +0.26 … +0.28 % (heave), +0.13 % (surge): FK exact (volume-exact mesh), diffraction
    # +0.79 … +0.84 % / +0.38 … +0.40 % high (as the added mass), a third of X
    np.testing.assert_allclose(np.abs(x[:, 2]), ref, rtol=0.01)
    np.testing.assert_allclose(np.abs(x[:, 0]), ref, rtol=0.01)
    # phases: heave 180°, surge +90° (wave damping shifts them by ~B/(ωA) < 1e-3 rad = 0.06°; measured
    # ≤ 0.009°)
    assert np.all(np.abs(phase_error_deg(x[:, 2], -1.0)) < 0.1)
    assert np.all(np.abs(phase_error_deg(x[:, 0], 1j)) < 0.1)
    # the diffraction part alone is the added mass times the fluid acceleration: this ties the diffraction
    # solve to the radiation solve on the same mesh (measured agreement: real parts 1e-7, the complex
    # ratio 4.5e-4 at ω = 1 rad/s — the wave-damping phase B/(ωA))
    am = deep_sphere["added_mass"]
    acc = om**2 * np.exp(k * zc)
    np.testing.assert_allclose(deep_sphere["diffraction"][:, 2], -am[:, 2, 2] * acc, rtol=2e-3)
    np.testing.assert_allclose(deep_sphere["diffraction"][:, 0], 1j * am[:, 0, 0] * acc, rtol=2e-3)


# ---------------------------------------------------------------------- 4. symmetry and energy balance
@pytest.mark.parametrize("case", ["deep_sphere", "lens_near_surface"])
def test_matrices_symmetric_damping_nonnegative(case: str, request: pytest.FixtureRequest) -> None:
    """A and B are symmetric (Green's theorem) and B is positive semi-definite (radiated power ≥ 0).

    Coefficients are normalised by ρV L^{n_i+n_j} (A) and ωρV L^{n_i+n_j} (B), L = radius, and the
    asymmetry is bounded by 2e-3 of the largest normalised coefficient: a BEM does not enforce the
    reciprocity exactly (measured ≤ 1.4e-4 for the 16×32 lens, ≤ 2.1e-8 for the 24×48 sphere; e.g. the
    lens's B15 and B51 differ by up to 9 % of their size at 16×32 and 5 % at 32×64 — a small difference of
    large surge/pitch terms that shrinks with the mesh).
    """
    res = request.getfixturevalue(case)
    scale = normaliser(res["radius"])
    rho_v = RHO * res["volume"]
    for i, om in enumerate(res["omega"]):
        an = res["added_mass"][i] / (rho_v * scale)
        bn = res["damping"][i] / (om * rho_v * scale)
        assert np.abs(an - an.T).max() < 2e-3 * np.abs(an).max(), (om, np.abs(an - an.T).max())
        assert np.abs(bn - bn.T).max() < 2e-3 * np.abs(bn).max(), (om, np.abs(bn - bn.T).max())
        assert np.all(np.diag(bn) >= -1e-9 * np.abs(bn).max()), np.diag(bn)
        eig = np.linalg.eigvalsh(0.5 * (bn + bn.T))
        assert eig.min() >= -2e-3 * eig.max(), eig
        # the added mass of a body in an ideal fluid is positive definite on the translations
        assert np.all(np.linalg.eigvalsh(0.5 * (an + an.T)[:3, :3]) > 0.0)


def test_lens_near_surface_haskind(lens_near_surface: dict[str, Any]) -> None:
    """Haskind relation for the lens AUH at 0.6 m CG depth, where waves matter (B33/(ωA33) up to 0.08).

    Same formulas as for the deep sphere (body of revolution, deep water): B33 = ω k |X3|² / (2ρg²),
    B11 = ω k |X1|² / (4ρg²). Measured B/Haskind − 1: +0.77 … +0.84 % (heave) and +0.31 % (surge) on
    16×32 panels, +0.32 … +0.37 % / +0.09 % on 32×64.
    """
    om, k = lens_near_surface["omega"], lens_near_surface["k"]
    bd = lens_near_surface["damping"]
    x = lens_near_surface["froude_krylov"] + lens_near_surface["diffraction"]
    np.testing.assert_allclose(bd[:, 2, 2], om * k * np.abs(x[:, 2]) ** 2 / (2.0 * RHO * G**2), rtol=0.015)
    np.testing.assert_allclose(bd[:, 0, 0], om * k * np.abs(x[:, 0]) ** 2 / (4.0 * RHO * G**2), rtol=0.015)
    assert np.max(bd[:, 2, 2] / (om * lens_near_surface["added_mass"][:, 2, 2])) > 0.01  # waves matter here
