import math

import numpy as np
import pytest

from hydro.bem.farfield import (
    depth_factor,
    outgoing_phase,
    plane_wave_kinematics,
    rotate_axisymmetric,
    small_body_load,
    small_body_model,
    vertical_wavenumber,
    wave_strain,
)
from hydro.constants import wavenumber

G = 9.81
RNG = np.random.default_rng(20261213)


def _random_x0():
    x0 = RNG.normal(size=6) + 1j * RNG.normal(size=6)
    x0[[1, 3, 5]] = 0.0  # heading 0: no sway, roll, yaw on an axisymmetric body
    return x0


def test_rotation_by_zero_is_identity_and_quarter_turn_maps_surge_to_sway():
    x0 = _random_x0()
    assert np.allclose(rotate_axisymmetric(x0, 0.0), x0)
    r = rotate_axisymmetric(x0, math.pi / 2)
    assert r[1] == pytest.approx(x0[0]) and abs(r[0]) < 1e-12
    assert r[3] == pytest.approx(-x0[4]) and abs(r[4]) < 1e-12  # pitch moment turns into −roll
    assert r[2] == pytest.approx(x0[2])


def test_rotation_composes():
    x0 = _random_x0()
    assert np.allclose(rotate_axisymmetric(rotate_axisymmetric(x0, 0.4), 0.9), rotate_axisymmetric(x0, 1.3))


@pytest.mark.parametrize("depth", [math.inf, 6.0])
def test_small_body_model_exact_for_plane_waves_of_any_heading(depth):
    omega, z = 1.7, -2.0
    from hydro.constants import wavenumber

    k = wavenumber(omega, depth)
    x0 = _random_x0()
    added = np.diag(RNG.uniform(5, 300, size=6))
    added[4, 0] = added[0, 4] = 0.7
    model = small_body_model(x0, added, 122.6, 0.037, omega, k, z, G, depth)
    for heading in np.linspace(-math.pi, math.pi, 9):
        u, s = plane_wave_kinematics(omega, k, z, G, heading, depth)
        assert np.allclose(small_body_load(model, omega, u, s), rotate_axisymmetric(x0, heading), rtol=1e-12)


def test_small_body_model_long_wave_limit_is_taylor():
    """In long waves the calibrated horizontal coefficient tends to ρV + A11 for a Taylor-like excitation."""
    omega, z = 0.2, -2.0
    k = omega**2 / G
    rho_v, a11, a33 = 122.6, 28.0, 300.0
    u, s = plane_wave_kinematics(omega, k, z, G)
    x0 = np.zeros(6, dtype=complex)
    x0[0] = (rho_v + a11) * 1j * omega * u[0]
    x0[2] = (rho_v + a33) * 1j * omega * u[2]
    model = small_body_model(x0, np.diag([a11, a11, a33, 0, 0, 0]), rho_v, 0.0, omega, k, z, G)
    assert model.c_h == pytest.approx(rho_v + a11)
    assert model.c_v == pytest.approx(rho_v + a33)


def test_plane_wave_kinematics_follow_potential_theory():
    omega, z = 1.2, -3.0
    k = omega**2 / G
    u, s = plane_wave_kinematics(omega, k, z, G, 0.0)
    # deep-water orbital velocity amplitude ω a e^{kz}, circular orbits: |u_x| = |u_z|
    assert abs(u[0]) == pytest.approx(omega * math.exp(k * z))
    assert abs(u[2]) == pytest.approx(abs(u[0]))
    # in our convention elevation η = a e^{iωt} at x = 0; u_x is in phase with η under a crest
    assert np.angle(u[0]) == pytest.approx(0.0, abs=1e-12)
    assert np.angle(u[2]) == pytest.approx(math.pi / 2)  # vertical velocity leads by 90°
    assert s[0] == pytest.approx(-1j * k * u[2])


def test_depth_factor_and_vertical_wavenumber():
    k = 0.5
    assert depth_factor(k, -2.0) == pytest.approx(math.exp(-1.0))
    assert depth_factor(k, -2.0, 5.0) == pytest.approx(math.cosh(1.5) / math.cosh(2.5))
    assert vertical_wavenumber(k, -2.0, 5.0) == pytest.approx(k * math.tanh(1.5))
    assert vertical_wavenumber(k, -2.0) == k


def test_outgoing_phase_is_unit_and_retarded():
    ph = outgoing_phase(0.3, np.array([0.0, 10.0]))
    assert np.allclose(np.abs(ph), 1.0)
    assert np.angle(ph[1]) == pytest.approx(np.angle(np.exp(-3j)))


@pytest.mark.parametrize("depth", [math.inf, 6.0])
def test_wave_strain_of_a_superposition_of_plane_waves(depth):
    """φ_xz = k_v u_x for any sum of waves of one frequency: against each plane wave's analytic strain."""
    omega, z = 1.9, -2.0
    k = wavenumber(omega, depth, G)
    kv = vertical_wavenumber(k, z, depth)
    u_sum, s_sum = np.zeros(3, dtype=complex), np.zeros(2, dtype=complex)
    for heading, amp in ((0.3, 1.0), (2.1, 0.4 - 0.2j), (4.0, 0.7j)):
        u, s = plane_wave_kinematics(omega, k, z, G, heading, depth)
        u_sum, s_sum = u_sum + amp * u, s_sum + amp * s
    assert np.allclose(wave_strain(u_sum, kv), s_sum, rtol=1e-12, atol=1e-15)


def test_small_body_model_is_exact_for_any_superposition_of_plane_waves():
    """Calibrated at heading 0, the model gives an axisymmetric body's load in a sum of waves from any headings."""
    omega, z, k = 2.4, -1.5, 2.4**2 / G
    x0 = _random_x0()
    model = small_body_model(x0, np.diag([30.0, 30.0, 280.0, 5.0, 5.0, 0.0]), 122.6, 0.037, omega, k, z, G)
    u_sum, s_sum, load = np.zeros(3, dtype=complex), np.zeros(2, dtype=complex), np.zeros(6, dtype=complex)
    for heading, amp in ((0.0, 1.0), (1.1, -0.5j), (2.9, 0.3 + 0.1j), (5.0, 0.8)):
        u, s = plane_wave_kinematics(omega, k, z, G, heading)
        u_sum, s_sum = u_sum + amp * u, s_sum + amp * s
        load = load + amp * rotate_axisymmetric(x0, heading)
    assert np.allclose(small_body_load(model, omega, u_sum, s_sum), load, rtol=1e-10)
