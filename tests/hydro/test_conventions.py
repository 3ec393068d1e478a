import numpy as np
import pytest

from hydro.constants import DOF_NAMES, Y_MIRROR_SIGNS
from hydro.conventions import capytaine_dof_name, from_capytaine, incident_phase, to_capytaine


def test_conversion_is_conjugation_and_does_not_touch_input():
    x = np.array([1 + 2j, -3j, 4.0])
    before = x.copy()
    y = from_capytaine(x)
    assert np.array_equal(y, np.conj(before))
    assert np.array_equal(x, before)
    assert np.array_equal(to_capytaine(y), before)


def test_conversion_flips_the_sign_of_a_quarter_period_lead():
    # A signal leading the elevation by 90° is +i in e^{+iωt} and −i in e^{−iωt}.
    t = np.linspace(0, 2 * np.pi, 7)
    ours = from_capytaine(-1j)
    capy_signal = np.real(-1j * np.exp(-1j * t))
    ours_signal = np.real(ours * np.exp(1j * t))
    assert np.allclose(capy_signal, ours_signal)
    assert ours == pytest.approx(1j)


def test_incident_phase_travels_toward_heading():
    k = 0.4
    # a crest at the origin at t = 0 reaches x = d at ωt = kd: phase −kd in our convention
    assert np.angle(incident_phase(k, 0.0, 1.0, 0.0)) == pytest.approx(-0.4)
    assert np.angle(incident_phase(k, np.pi / 2, 0.0, 1.0)) == pytest.approx(-0.4)
    assert np.angle(incident_phase(k, np.pi / 2, 1.0, 0.0)) == pytest.approx(0.0, abs=1e-12)


def test_dof_names_and_mirror_signs():
    assert capytaine_dof_name("heave") == "Heave"
    assert capytaine_dof_name("yaw", "auh") == "auh__Yaw"
    with pytest.raises(ValueError, match=r"dof = 'bob' is not a DOF name; allowed: \['surge'"):
        capytaine_dof_name("bob")
    s = dict(zip(DOF_NAMES, Y_MIRROR_SIGNS, strict=True))
    assert s == {"surge": 1, "sway": -1, "heave": 1, "roll": -1, "pitch": 1, "yaw": -1}


def test_capytaine_froude_krylov_phase_converted():
    """FK surge force on a small deep sphere: ours leads the elevation at its centre by 90°.

    Pressure p = ρ g a e^{kz} e^{i(ωt − kx)}; F_x = −∮p n_x dS = −∫∂p/∂x dV = i k ρ g V a e^{kz} (small body),
    so in our e^{+iωt} convention F_x/a is +i times a positive number (sphere centred at x = 0).
    """
    import math

    from hydro.bem import solve as bem
    from hydro.bem.config import AUHConfig, FrequencyConfig, HydroConfig

    cfg = HydroConfig(auh=AUHConfig(profile="ellipsoid", diameter_m=0.5, height_m=0.5, bg_m=0.0,
                                    mass_kg=1025 * math.pi * 0.5**3 / 6, n_profile=8, n_theta=16),
                      frequencies=FrequencyConfig(min_rad_s=1.0, max_rad_s=1.5, count=2), alone_z_m=(-3.0,))
    out = bem.run_task(bem.Task("alone", (0,)), cfg)
    k = 1.0 / 9.81
    fx = out["froude_krylov"][0, 0]
    assert np.angle(fx, deg=True) == pytest.approx(90.0, abs=0.5)
    vol = math.pi * 0.5**3 / 6
    assert abs(fx) == pytest.approx(k * 1025 * 9.81 * vol * math.exp(-3.0 * k), rel=0.02)
