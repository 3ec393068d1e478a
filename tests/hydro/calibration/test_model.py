"""The case model and the effects: each checked against an independent formula or hand computation."""

import math

import numpy as np
import pytest

from hydro.bem.motion import solve_motion_batch
from hydro.calibration.effects import LIBRARY, get_effect, library_json
from hydro.calibration.model import Terms


def _direct(model, cond, amp, terms):
    """Independent per-frequency solve of the linear model (no quadratic damping), numpy only."""
    out = []
    for i, w in enumerate(cond.omega):
        z = (-w**2 * (model.mass + cond.added_mass[i] + np.diag(terms.d_mass)) + 1j * w * (
            cond.damping[i] + np.diag(terms.b_linear)) + model.stiffness + np.diag(terms.d_stiffness))
        f = cond.excitation[i] + terms.b_linear * cond.velocity[i]
        out.append(np.linalg.solve(z, f))
    return np.array(out)


@pytest.fixture(scope="module")
def cond(synth_model):
    w = 2 * math.pi / np.array(synth_model.case.periods_s)
    return synth_model.at(w)


def _with(model, cond, effect_id, theta):
    t = Terms(len(cond.omega))
    get_effect(effect_id).apply(t, model, cond, np.asarray(theta, dtype=float))
    return t, model.respond(cond, np.full(len(cond.omega), 0.05), t)


def test_baseline_equals_a_direct_solve(synth_model, cond):
    t = Terms(len(cond.omega))
    r = synth_model.respond(cond, np.full(len(cond.omega), 0.05), t)
    np.testing.assert_allclose(r, _direct(synth_model, cond, 0.05, t), rtol=1e-12)


def test_linear_damping_is_the_fraction_of_critical(synth_model, cond):
    t, r = _with(synth_model, cond, "roll_linear_damping", [0.1])
    ixx = synth_model.mass[3, 3]
    k = synth_model.stiffness[3, 3]
    wn = synth_model.natural_omega(3)
    a44 = np.interp(wn, synth_model.omegas, synth_model.added[:, 3, 3])
    assert wn == pytest.approx(math.sqrt(k / (ixx + a44)), rel=1e-9)
    assert t.b_linear[3] == pytest.approx(0.1 * 2 * math.sqrt((ixx + a44) * k), rel=1e-6)
    np.testing.assert_allclose(r, _direct(synth_model, cond, 0.05, t), rtol=1e-12)


def test_quadratic_damping_matches_the_closed_form_of_a_one_dof_oscillator():
    """|x|² ((k − ω²m)² + (ωc|x|)²) = F² with c = (8/3π) b a ω: solved exactly as a quadratic in |x|²."""
    m, k, b, a, f = 14.0, 44.5, 30.0, 0.1, 3.0
    w = np.array([1.2, 1.78, 2.5])
    mass = np.diag([1.0, 1.0, 1.0, m, 1.0, 1.0])
    stiff = np.diag([1.0, 1.0, 1.0, k, 1.0, 1.0])
    force = np.zeros((3, 6), complex)
    force[:, 3] = f
    x = solve_motion_batch(w, mass, stiff, np.zeros((3, 6, 6)), np.zeros((3, 6, 6)), force,
                           np.array([0, 0, 0, b, 0, 0.0]), np.full(3, a))[:, 3]
    c = 8 / (3 * math.pi) * b * a * w
    d2 = (k - w**2 * m) ** 2
    u = (-d2 + np.sqrt(d2**2 + 4 * (w * c) ** 2 * f**2)) / (2 * (w * c) ** 2)
    np.testing.assert_allclose(np.abs(x), np.sqrt(u), rtol=1e-6)


def test_restoring_moves_the_natural_frequency(synth_model, cond):
    t, _ = _with(synth_model, cond, "restoring_bg", [0.01])
    dk = synth_model.rho_volume * synth_model.case.water.g_m_s2 * 0.01
    assert t.d_stiffness[3] == pytest.approx(dk) and t.d_stiffness[4] == pytest.approx(dk)
    assert dk / synth_model.stiffness[3, 3] == pytest.approx(0.01 / 0.037, rel=1e-6)  # K ∝ BG


def test_sensor_lag_and_bias_only_touch_roll_and_pitch(synth_model, cond):
    base = synth_model.respond(cond, np.full(len(cond.omega), 0.05), Terms(len(cond.omega)))
    _, lag = _with(synth_model, cond, "attitude_sensor_lag", [0.1])
    np.testing.assert_allclose(lag[:, 3:5] / base[:, 3:5], np.repeat((1 / (1 + 1j * cond.omega * 0.1))[:, None], 2, 1),
                               rtol=1e-12)
    np.testing.assert_allclose(lag[:, :3], base[:, :3], rtol=1e-12)
    _, bias = _with(synth_model, cond, "attitude_sensor_bias", [0.1])
    np.testing.assert_allclose(bias[:, 3:5], 1.1 * base[:, 3:5], rtol=1e-12)


def test_wave_height_error_divides_every_rao(synth_model, cond):
    base = synth_model.respond(cond, np.full(len(cond.omega), 0.05), Terms(len(cond.omega)))
    _, r = _with(synth_model, cond, "wave_height_error", [0.1])
    np.testing.assert_allclose(r, base / 1.1, rtol=1e-12)


def test_accelerometer_reads_horizontal_acceleration_as_tilt(synth_model, cond):
    """φ_meas = φ + k (a_y − h φ̈)/g, θ_meas = θ − k (a_x + h θ̈)/g, a = −ω² ξ."""
    base = synth_model.respond(cond, np.full(len(cond.omega), 0.05), Terms(len(cond.omega)))
    k, h, g = 0.3, 0.1, synth_model.case.water.g_m_s2
    _, r = _with(synth_model, cond, "attitude_accel_contamination", [k, h])
    w2 = cond.omega**2
    np.testing.assert_allclose(r[:, 3], base[:, 3] + k * (-w2 * (base[:, 1] - h * base[:, 3])) / g, rtol=1e-12)
    np.testing.assert_allclose(r[:, 4], base[:, 4] - k * (-w2 * (base[:, 0] + h * base[:, 4])) / g, rtol=1e-12)
    np.testing.assert_allclose(r[:, :3], base[:, :3], rtol=1e-12)


def test_side_wall_mode_is_one_plus_amplitude_at_its_frequency(synth_model):
    w1 = synth_model.case.wall_omega
    c = synth_model.at(np.array([w1, 0.5 * w1 if 0.5 * w1 > synth_model.omegas[0] else 0.9, 1.7 * w1]))
    t = Terms(3)
    get_effect("flume_side_wall").apply(t, synth_model, c, np.array([0.6, 0.05]))
    assert t.force_gain[0] == pytest.approx(1.6, rel=1e-12)
    assert abs(t.force_gain[1] - 1) < 0.1 and abs(t.force_gain[2] - 1) < 0.1  # narrow band around ω1


def test_inviscid_roll_resonance_near_the_notes_value(table4_model):
    """NOTES.md: an inviscid Capytaine check put the flume roll resonance near T = 3.55 s."""
    assert 2 * math.pi / table4_model.natural_omega(3) == pytest.approx(3.55, abs=0.15)


def test_out_of_band_frequencies_are_refused(table4_model):
    with pytest.raises(ValueError, match="outside the case's BEM band"):
        table4_model.at(np.array([0.1]))


def test_library_contract():
    js = library_json()
    assert {"id", "description", "parameters"} <= set(js[0])
    ids = {e["id"] for e in js}
    for need in ("roll_linear_damping", "roll_quadratic_damping", "pitch_linear_damping", "roll_inertia",
                 "restoring_bg", "mass_buoyancy", "wave_height_error", "attitude_sensor_lag",
                 "attitude_sensor_bias", "attitude_accel_contamination", "flume_side_wall"):
        assert need in ids
    for e in LIBRARY.values():
        p0 = e.parameters[0]
        assert p0.lower <= 0.0 <= p0.upper  # the first parameter is the size, zero = absent
        assert all(s != 0 and p0.lower <= s <= p0.upper for s in e.sizes)
        assert set(e.signature) <= {"peak_height", "peak_shift", "low_freq_bias", "high_freq_bias",
                                    "amplitude_dependence", "phase_lag"}


def test_effect_parameter_checks():
    e = get_effect("roll_linear_damping")
    with pytest.raises(ValueError, match="outside its physical bounds"):
        e.check({"damping_ratio": 3.0})
    with pytest.raises(ValueError, match="unknown parameter"):
        e.check({"zeta": 0.1})
    with pytest.raises(ValueError, match="unknown effect"):
        get_effect("heave_magic")


def _solved(case, omegas):
    """The case's model on its own BEM solve (the AUH's mesh as the case has it) at ``omegas``, and its conditions."""
    from hydro.bem import flume as bem_flume
    from hydro.calibration.model import CaseModel, coefficient_dataset

    d = bem_flume.solve_auh_alone(case.auh, case.water, case.z_cg, omegas, np.array([case.heading]))
    model = CaseModel(case, coefficients=coefficient_dataset(case, omegas, d))
    return model, model.at(omegas)


def test_restoring_bg_equals_a_direct_solve_of_the_changed_body():
    """ΔBG with the hull where it was is the CG moved ΔBG down: the effect's transferred coefficients and RAO equal
    a BEM solve of that body (bg + ΔBG, CG ΔBG lower), to the solver's precision."""
    import dataclasses

    from hydro.calibration.case import load_case
    from tests.hydro.calibration.conftest import TABLE4

    dbg = 0.02
    base = load_case(TABLE4)
    base = dataclasses.replace(base, auh=dataclasses.replace(base.auh, n_profile=12, n_theta=16))
    changed = dataclasses.replace(base, auh=dataclasses.replace(base.auh, bg_m=base.auh.bg_m + dbg),
                                  cg_above_bottom_m=base.cg_above_bottom_m - dbg)
    omegas = 2 * math.pi / np.array([4.5, 3.5, 2.5, 1.5])  # ascending

    (m0, c0), (m1, c1) = _solved(base, omegas), _solved(changed, omegas)
    t = Terms(len(omegas))
    get_effect("restoring_bg").apply(t, m0, c0, np.array([dbg]))
    moved = m0.moved_cg(c0, t.cg_dz)
    for a, b in ((moved.added_mass, c1.added_mass), (moved.damping, c1.damping), (moved.excitation, c1.excitation),
                 (moved.velocity, c1.velocity)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-5 * np.abs(b).max())
    assert np.abs(c0.excitation[:, 3] - c1.excitation[:, 3]).max() > 1e-3 * np.abs(c1.excitation[:, 3]).max()
    amp = np.full(len(omegas), 0.05)
    r0, r1 = m0.respond(c0, amp, t), m1.respond(c1, amp, Terms(len(omegas)))
    np.testing.assert_allclose(r0[:, 3], r1[:, 3], rtol=1e-5)  # roll
    np.testing.assert_allclose(r0, r1, rtol=0, atol=1e-5 * np.abs(r1).max())


def test_free_flooding_volume_equals_a_direct_solve_of_the_changed_body():
    """More water inside the disc's outer shape, the hull where it was: the effect equals the case with that water
    in its AUH (mass, inertia, CG, restoring and the BEM coefficients about the new CG)."""
    import dataclasses

    from hydro.bem.bodies import AUH
    from hydro.calibration.case import load_case
    from tests.conftest import ROOT

    dv = 0.03
    base = load_case(ROOT / "configs" / "calibration" / "flume_table4_disc.yaml")
    base = dataclasses.replace(base, auh=dataclasses.replace(base.auh, n_profile=16, n_theta=16))
    a0 = AUH(base.auh, base.water)
    auh1 = dataclasses.replace(base.auh, free_flooding_volume_m3=a0.flood_volume + dv, allow_net_buoyancy=True)
    a1 = AUH(auh1, base.water)
    changed = dataclasses.replace(base, auh=auh1, cg_above_bottom_m=base.cg_above_bottom_m + a0.bg - a1.bg)
    omegas = 2 * math.pi / np.array([5.0, 3.5, 2.5, 1.5])

    (m0, c0), (m1, c1) = _solved(base, omegas), _solved(changed, omegas)
    t = Terms(len(omegas))
    get_effect("free_flooding_volume").apply(t, m0, c0, np.array([dv]))
    np.testing.assert_allclose(np.diag(m0.mass) + t.d_mass, np.diag(m1.mass), rtol=1e-12)
    np.testing.assert_allclose(np.diag(m0.stiffness) + t.d_stiffness, np.diag(m1.stiffness), rtol=1e-12)
    assert t.cg_dz == pytest.approx(changed.z_cg - base.z_cg, rel=1e-12) and t.cg_dz > 0  # the CG rises
    moved = m0.moved_cg(c0, t.cg_dz)
    for a, b in ((moved.added_mass, c1.added_mass), (moved.excitation, c1.excitation), (moved.velocity, c1.velocity)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-5 * np.abs(b).max())
    amp = np.full(len(omegas), 0.05)
    r0, r1 = m0.respond(c0, amp, t), m1.respond(c1, amp, Terms(len(omegas)))
    np.testing.assert_allclose(r0[:, 3], r1[:, 3], rtol=1e-5)
    assert np.abs(r0[:, 3] - m0.respond(c0, amp, Terms(len(omegas)))[:, 3]).max() > 0.01 * np.abs(r1[:, 3]).max()
