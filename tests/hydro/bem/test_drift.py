"""The drift-load algebra of :mod:`hydro.bem.drift` against closed forms (no BEM here).

Truths:
- a control surface's quadrature reproduces the spheroid's area, ∬n dS = 0 and ∬x n_x dS = V;
- the mean momentum flux of a flow without a body through any closed surface is zero (incident waves alone,
  one or two of them);
- a fixed sphere in an oscillating non-uniform potential flow U(x) = U₀ + G x feels G.I. Taylor's mean force
  (3/2)ρV⟨G U₀⟩ = (3/4)ρV Re(Ĝ Û₀*), and no moment about its centre; the control surface gives it on any surface
  around the sphere, and Pinkster's pressure integral on the sphere gives the same, moving sphere included;
- the body-axes conversion equals the cycle mean of Rᵀ(t)F(t) sampled in time;
- the ship-motion contraction, the rotation of a form and the trigonometric interpolation equal their
  brute-force definitions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydro.bem.drift import (
    DriftQTF,
    body_axes,
    control_surface,
    mean_load,
    near_field_qtf,
    rotate_qtf,
    rotated_fields,
    rotation_about_z,
    spectral_mean,
    surface_qtf,
    with_ship_motion,
)
from hydro.bem.farfield import plane_wave_kinematics
from hydro.freq.drift import periodic_interp

RHO, G = 1025.0, 9.81


def spheroid_area(a: float, c: float) -> float:
    """Area of the spheroid with semi-axes a, a, c (oblate c < a, prolate c > a)."""
    if abs(a - c) < 1e-12:
        return 4 * math.pi * a * a
    if c < a:
        e = math.sqrt(1 - c * c / (a * a))
        return 2 * math.pi * a * a * (1 + (1 - e * e) / e * math.atanh(e))
    e = math.sqrt(1 - a * a / (c * c))
    return 2 * math.pi * a * a * (1 + c / (a * e) * math.asin(e))


@pytest.mark.parametrize("a, c", [(0.75, 0.75), (0.75, 0.5), (0.6, 1.1)])
def test_control_surface_quadrature(a: float, c: float) -> None:
    cs = control_surface(np.array([1.0, -2.0, -3.0]), a, c, 40, 64)
    assert cs.weights.sum() == pytest.approx(spheroid_area(a, c), rel=1e-7)
    assert np.allclose(cs.weights @ cs.normals, 0.0, atol=1e-10)
    vol = 4.0 / 3.0 * math.pi * a * a * c
    rel = cs.points - np.array([1.0, -2.0, -3.0])
    for k in range(3):  # ∬ x_k n_k dS = V (divergence theorem)
        assert np.sum(cs.weights * rel[:, k] * cs.normals[:, k]) == pytest.approx(vol, rel=1e-8)
    assert np.allclose(np.linalg.norm(cs.normals, axis=1), 1.0)
    assert np.all(np.sum(rel * cs.normals, axis=1) > 0)  # outward


def incident_velocity(points: np.ndarray, omega: float, heading: float) -> np.ndarray:
    """Deep-water unit wave (our convention) at points (n, 3): u = ∇[(ig/ω) e^{kz} e^{−ik(x cos β + y sin β)}]."""
    k = omega * omega / G
    u0, _ = plane_wave_kinematics(omega, k, 0.0, G, heading)
    ph = np.exp(k * points[:, 2] - 1j * k * (points[:, 0] * math.cos(heading) + points[:, 1] * math.sin(heading)))
    return u0[None, :] * ph[:, None]


def test_no_body_no_mean_load() -> None:
    cs = control_surface(np.array([0.3, 0.1, -2.0]), 0.9, 0.6, 16, 32)
    u = np.stack([incident_velocity(cs.points, 1.7, 0.0), incident_velocity(cs.points, 1.7, 1.1)])
    q = surface_qtf(u, cs, np.array([0.0, 0.0, -2.0]), RHO)
    scale = RHO * G * 0.9**2  # a load the size of the surface's
    assert np.abs(q).max() < 1e-8 * scale


def taylor_flow(points: np.ndarray, u0: np.ndarray, grad: np.ndarray, a: float, center: np.ndarray) -> np.ndarray:
    """Velocity of U₀ + G x around a fixed sphere of radius a: φ = U₀·x(1 + a³/2r³) + ½ xᵀGx (1 + ⅔ a⁵/r⁵)."""
    x = points - center
    r2 = np.sum(x * x, axis=1)
    r = np.sqrt(r2)
    f1, f2 = 1 + 0.5 * a**3 / r**3, 1 + (2.0 / 3.0) * a**5 / r**5
    df1, df2 = -1.5 * a**3 / r**5, -(10.0 / 3.0) * a**5 / r**7  # (1/r) d/dr
    ux = x @ u0
    quad = 0.5 * np.einsum("pi,ij,pj->p", x, grad, x)
    return (u0[None] * f1[:, None] + ux[:, None] * df1[:, None] * x
            + (x @ grad.T) * f2[:, None] + quad[:, None] * df2[:, None] * x)


def sphere_panels(a: float, center: np.ndarray, n: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    cs = control_surface(center, a, a, n, 2 * n)
    return cs.points, cs.normals, cs.weights


def test_taylor_force_on_a_fixed_sphere_in_a_nonuniform_flow() -> None:
    a, center = 0.5, np.array([0.0, 0.0, -3.0])
    u0 = np.array([0.3 + 0.2j, -0.1j, 0.4])
    grad = np.array([[0.2, 0.05j, 0.1], [0.05j, -0.3 + 0.1j, 0.0], [0.1, 0.0, 0.1 - 0.1j]])  # symmetric, traceless
    vol = 4.0 / 3.0 * math.pi * a**3
    expected = 0.75 * RHO * vol * np.real(grad @ np.conj(u0))
    scale = np.abs(expected).max()
    for radius, half in ((0.7, 0.7), (1.3, 0.9), (0.8, 2.0)):
        cs = control_surface(center, radius, half, 24, 48)
        q = surface_qtf(taylor_flow(cs.points, u0, grad, a, center)[None], cs, center, RHO)
        load = np.real(q[:, 0, 0])
        assert np.allclose(load[:3], expected, atol=2e-6 * scale), (radius, load, expected)
        assert np.abs(load[3:]).max() < 2e-6 * scale  # no moment about the centre
    # Pinkster's pressure integral on the (exactly sampled) sphere gives it too
    p, n, w = sphere_panels(a, center)
    vel = taylor_flow(p, u0, grad, a, center)[None]
    body, earth = near_field_qtf(p, n, w, np.zeros((1, len(w)), dtype=complex), vel, 1.0, center, RHO)
    assert np.allclose(np.real(body[:3, 0, 0]), expected, atol=1e-6 * scale)
    assert np.allclose(body, earth)  # a fixed body: the frames agree


def test_near_field_and_control_surface_agree_for_a_moving_sphere() -> None:
    """Pinkster's motion terms: a sphere translating and rotating in the flow, analytic potentials throughout."""
    a, center, omega = 0.5, np.array([0.0, 0.0, -3.0]), 1.3
    u0 = np.array([0.3 + 0.2j, -0.1j, 0.4])
    grad = np.array([[0.2, 0.05j, 0.1], [0.05j, -0.3 + 0.1j, 0.0], [0.1, 0.0, 0.1 - 0.1j]])

    def radiation(points: np.ndarray, j: int) -> tuple[np.ndarray, np.ndarray]:
        """Potential and velocity per unit translation j of the sphere (iω a³/2r³ e_j·x); rotation moves no water."""
        x = points - center
        r = np.linalg.norm(x, axis=1)
        if j >= 3:
            return np.zeros(len(r), dtype=complex), np.zeros((len(r), 3), dtype=complex)
        e = np.eye(3)[j]
        phi = -1j * omega * 0.5 * a**3 * (x @ e) / r**3
        vel = -1j * omega * 0.5 * a**3 * (e[None] / r[:, None] ** 3 - 3 * (x @ e)[:, None] * x / r[:, None] ** 5)
        return phi, vel

    def wave_potential(points: np.ndarray) -> np.ndarray:
        x = points - center
        r = np.linalg.norm(x, axis=1)
        return (x @ u0) * (1 + 0.5 * a**3 / r**3) + 0.5 * np.einsum("pi,ij,pj->p", x, grad, x) * (
            1 + (2.0 / 3.0) * a**5 / r**5)

    p, n, w = sphere_panels(a, center)
    pots = [wave_potential(p)] + [radiation(p, j)[0] for j in range(5)]
    vels = [taylor_flow(p, u0, grad, a, center)] + [radiation(p, j)[1] for j in range(5)]
    body, earth = near_field_qtf(p, n, w, np.array(pots), np.array(vels), omega, center, RHO)
    cs = control_surface(center, 1.1, 0.9, 24, 48)
    vcs = np.array([taylor_flow(cs.points, u0, grad, a, center)] + [radiation(cs.points, j)[1] for j in range(5)])
    q = surface_qtf(vcs, cs, center, RHO)
    xi = np.array([0.4 - 0.1j, 0.2j, -0.3 + 0.2j, 0.15 + 0.05j, -0.1j])
    z = np.concatenate([[1.0], xi])
    f_earth = mean_load(earth, z)
    f_cs = mean_load(q, z)
    scale = np.abs(f_cs[:3]).max()
    # earth axes: the control surface's moment is about the fixed point; about the moving centre it loses <ξ × F>
    first = np.array([1j * omega * RHO * np.sum(w[:, None] * (pots[0] + sum(z[j + 1] * pots[j + 1]
                                                                          for j in range(5)))[:, None] * n, axis=0)])
    f_cs_g = f_cs.copy()
    f_cs_g[3:] -= 0.5 * np.real(np.cross(xi[:3], np.conj(first[0])))
    assert np.allclose(f_earth, f_cs_g, atol=1e-5 * scale), (f_earth, f_cs_g)
    # body axes: the conversion of the control surface's load equals Pinkster's first two terms
    first6 = np.concatenate([first[0], np.zeros(3)])  # the flow's moment about the centre vanishes (sphere)
    conv = body_axes(f_cs, np.concatenate([xi, [0.0]]), first6)
    assert np.allclose(mean_load(body, z), conv, atol=1e-5 * scale)
    assert not np.allclose(mean_load(body, z), f_earth, atol=1e-3 * scale)  # the frames do differ here


def test_body_axes_is_the_cycle_mean_of_the_rotated_load() -> None:
    rng = np.random.default_rng(3)
    xi = rng.normal(size=6) + 1j * rng.normal(size=6)
    first = rng.normal(size=6) + 1j * rng.normal(size=6)
    earth2 = rng.normal(size=6)  # the second-order earth-axes mean, any value
    eps = 1e-4
    t = np.linspace(0.0, 2 * math.pi, 400, endpoint=False)
    acc = np.zeros(6)
    for tt in t:  # Rᵀ F with R = I + [εα×] (first order), F = F⁽¹⁾ε; loads about the moving CG
        e = np.exp(1j * tt)
        alpha, trans = eps * np.real(xi[3:] * e), eps * np.real(xi[:3] * e)
        f, m = eps * np.real(first[:3] * e), eps * np.real(first[3:] * e)
        fb = f - np.cross(alpha, f)
        mb = (m - np.cross(trans, f)) - np.cross(alpha, m - np.cross(trans, f))
        acc += np.concatenate([fb, mb])
    sampled = acc / len(t) / eps**2  # the mean second-order part per ε²
    got = body_axes(earth2, xi, first) - earth2
    assert np.allclose(got, sampled, atol=1e-3 * np.abs(got).max())


def test_ship_motion_contraction_equals_the_form_of_the_combined_wave() -> None:
    rng = np.random.default_rng(1)
    nh = 3
    nb = nh + 6 + 5
    m = rng.normal(size=(6, nb, nb)) + 1j * rng.normal(size=(6, nb, nb))
    q = 0.5 * (m + np.conj(np.swapaxes(m, 1, 2)))  # Hermitian per load
    hs, ss, aa = slice(0, nh), slice(nh, nh + 6), slice(nh + 6, nb)
    blocks = {"drift_ww": np.real(np.stack([q[:, h, h] for h in range(nh)])),
              "drift_ws": np.transpose(q[:, hs, ss], (1, 0, 2)), "drift_wa": np.transpose(q[:, hs, aa], (1, 0, 2)),
              "drift_ss": q[:, ss, ss], "drift_sa": q[:, ss, aa]}
    xi_s = rng.normal(size=(nh, 6)) + 1j * rng.normal(size=(nh, 6))
    phase = np.exp(1j * rng.uniform(0, 2 * np.pi, nh))
    ww, wr = with_ship_motion(blocks, xi_s, phase)
    xi = rng.normal(size=5) + 1j * rng.normal(size=5)
    for h in range(nh):
        z = np.zeros(nb, dtype=complex)  # wave = (W_h + Σ ξ_s S_s) / P, then the AUH's motions
        z[h] = 1.0 / phase[h]
        z[ss] = xi_s[h] / phase[h]
        z[aa] = xi
        brute = mean_load(q, z)
        form = DriftQTF(ww[h], wr[h], q[:, aa, aa])
        assert np.allclose(form.load(xi), brute)
        assert np.allclose(mean_load(form.full(), np.concatenate([[1.0], xi])), brute)


def test_rotating_a_form_rotates_its_loads_and_motions() -> None:
    rng = np.random.default_rng(2)
    m = rng.normal(size=(6, 6, 6)) + 1j * rng.normal(size=(6, 6, 6))
    q = DriftQTF.from_full(0.5 * (m + np.conj(np.swapaxes(m, 1, 2))))
    xi = rng.normal(size=5) + 1j * rng.normal(size=5)
    th = 0.7
    r6 = rotation_about_z(th)
    # in axes turned by θ the motion is Rᵀξ; the load turns back by R
    assert np.allclose(rotate_qtf(q, th).load(xi), r6 @ q.load(r6[:5, :5].T @ xi))
    assert np.allclose(rotate_qtf(rotate_qtf(q, th), -th).rr, q.rr)


def test_rotated_fields_turn_a_flow() -> None:
    cs = control_surface(np.zeros(3), 1.0, 0.8, 6, 24)
    u = incident_velocity(cs.points + np.array([0.0, 0.0, -2.0]), 1.2, 0.0)
    for m in (1, 5, 13):
        turned = rotated_fields(u, 6, 24, m)
        direct = incident_velocity(cs.points + np.array([0.0, 0.0, -2.0]), 1.2, 2 * math.pi * m / 24)
        assert np.allclose(turned, direct)


def test_periodic_interpolation_is_exact_for_trigonometric_polynomials() -> None:
    n = 24
    d = 2 * np.pi * np.arange(n) / n

    def f(x: np.ndarray | float) -> np.ndarray:
        return np.asarray(0.3 + np.cos(x) - 0.2j * np.sin(3 * x) + 0.05 * np.cos(11 * x))

    for x in (0.0, 0.37, 2.9, -1.3):
        assert np.allclose(periodic_interp(f(d), x), f(x))


def test_spectral_mean_of_a_flat_drift_coefficient() -> None:
    from hydro.sea.spectra import spectrum

    w = np.linspace(0.2, 6.0, 3000)
    s = spectrum("pm", w, 1.0, 6.0)
    drift = np.ones((len(w), 6)) * np.arange(1, 7)
    m0 = np.trapezoid(s, w)
    assert np.allclose(spectral_mean(w, drift, s), 2 * m0 * np.arange(1, 7))
