import math

import numpy as np
import pytest
from scipy import signal

from hydro.constants import wavenumber
from hydro.sea.spectra import dnv_gamma, pierson_moskowitz, pierson_moskowitz_wind, spreading
from hydro.sea.synthesis import synthesise

W = np.linspace(0.01, 40.0, 400001)


def test_wind_speed_form_moments():
    u = 10.0
    s = pierson_moskowitz_wind(W, u)
    hs = 4 * math.sqrt(np.trapezoid(s, W))
    assert hs == pytest.approx(2 * math.sqrt(8.1e-3 / 0.74) * u * u / 9.81, rel=1e-3)  # ≈ 0.21 U²/g
    assert W[np.argmax(s)] == pytest.approx((4 * 0.74 / 5) ** 0.25 * 9.81 / u, rel=1e-3)
    # the study's U = 6.85 √Hs: the wind form then agrees with the Hs form of the same Hs
    hs1 = 1.0
    s_wind = pierson_moskowitz_wind(W, 6.85 * math.sqrt(hs1))
    assert 4 * math.sqrt(np.trapezoid(s_wind, W)) == pytest.approx(hs1, rel=0.01)


def test_dnv_gamma_rule():
    assert dnv_gamma(4.0, 7.0) == 5.0  # Tp/√Hs = 3.5
    assert dnv_gamma(1.0, 6.0) == 1.0  # 6 ≥ 5
    assert dnv_gamma(1.0, 4.0) == pytest.approx(math.exp(5.75 - 1.15 * 4.0))


@pytest.mark.parametrize("kind, s", [("cos2s", 1.0), ("cos2s", 15.0), ("cosn", 2.0)])
def test_spreading_is_normalised_and_centred(kind, s):
    th = np.linspace(-math.pi, math.pi, 20001) + 0.7
    d = spreading(th, 0.7, kind, s)
    assert np.trapezoid(d, th) == pytest.approx(1.0, rel=1e-4)
    assert th[np.argmax(d)] == pytest.approx(0.7, abs=1e-3)
    with pytest.raises(ValueError, match="spreading = 'gauss'"):
        spreading(th, 0.0, "gauss")


def test_record_has_the_target_significant_height_and_spectrum():
    sea = synthesise("pm", 1.0, 6.0, seed=3, n_components=400, omega_min_rad_s=0.3, omega_max_rad_s=5.0)
    assert sea.significant_height == pytest.approx(1.0, rel=0.01)
    dt = 0.25
    t = np.arange(0.0, 4 * 3600.0, dt)
    eta = sea.elevation(t)
    assert 4 * eta.std() == pytest.approx(1.0, rel=0.05)
    f, p = signal.welch(eta, fs=1 / dt, nperseg=4096)
    w, s_w = 2 * math.pi * f, p / (2 * math.pi)  # one-sided, per rad/s
    band = (w > 0.6) & (w < 2.5)
    target = pierson_moskowitz(w[band], 1.0, 6.0)
    assert np.trapezoid(s_w[band], w[band]) == pytest.approx(np.trapezoid(target, w[band]), rel=0.05)
    assert w[np.argmax(s_w)] == pytest.approx(2 * math.pi / 6.0, rel=0.08)


def test_seeds_frequencies_and_dispersion():
    a = synthesise("jonswap", 2.0, 8.0, seed=1, n_components=50, depth_m=15.0)
    b = synthesise("jonswap", 2.0, 8.0, seed=1, n_components=50, depth_m=15.0)
    c = synthesise("jonswap", 2.0, 8.0, seed=2, n_components=50, depth_m=15.0)
    assert np.array_equal(a.phase, b.phase) and np.array_equal(a.omega, b.omega)
    assert not np.allclose(a.phase, c.phase)
    edges = np.linspace(0.5 * 2 * math.pi / 8, 4 * 2 * math.pi / 8, 51)
    assert np.all((a.omega > edges[:-1]) & (a.omega < edges[1:]))  # one jittered frequency per bin
    assert np.allclose(a.k, [wavenumber(w, 15.0) for w in a.omega])  # k from the jittered frequency


def test_rayleigh_amplitudes_have_the_same_mean_square():
    det = synthesise("pm", 1.0, 6.0, seed=0, n_components=20000)
    ray = synthesise("pm", 1.0, 6.0, seed=0, n_components=20000, random_amplitudes=True)
    assert np.mean(ray.amplitude**2) == pytest.approx(np.mean(det.amplitude**2), rel=0.03)
    assert np.std(ray.amplitude) > 0.1 * np.mean(ray.amplitude)


def test_short_crested_headings_spread_about_the_mean():
    sea = synthesise("pm", 1.0, 6.0, seed=5, n_components=4000, heading=1.0, spreading_kind="cos2s", spreading_s=8)
    d = np.angle(np.exp(1j * (sea.heading - 1.0)))
    assert abs(np.mean(d)) < 0.03
    assert 0.2 < np.std(d) < 0.6  # cos-2s with s = 8: σθ ≈ √(2/(s+1)) ≈ 0.47 rad


def test_elevation_travels_toward_the_heading():
    sea = synthesise("pm", 1.0, 6.0, seed=0, n_components=1, omega_min_rad_s=1.0, omega_max_rad_s=1.0001)
    k, w = sea.k[0], sea.omega[0]
    t = np.linspace(0.0, 20.0, 401)
    # a crest seen at x = 0 at time t arrives at x = d at time t + d k / ω
    d = 5.0
    assert np.allclose(sea.elevation(t, 0.0, 0.0), sea.elevation(t + d * k / w, d, 0.0), atol=1e-9)


def test_bad_inputs():
    with pytest.raises(ValueError, match=r"tp_s = 0 is outside the allowed range \[0.5, 40\]"):
        synthesise("pm", 1.0, 0.0, seed=0)
    with pytest.raises(ValueError, match=r"hs_m = -1 is outside the allowed range"):
        synthesise("pm", -1.0, 6.0, seed=0)
