"""RAOs on the shipped default database: long-wave limits, damping, ship motion, the study's positions."""

import math

import numpy as np
import pytest

from hydro.bem.motion import solve_motion
from hydro.freq.rao import ExtraDamping, auh_rao, rao_rows, ship_rao, significant_response


def test_long_waves_neutral_body_follows_the_water(default_db):
    """A neutrally buoyant submerged body in long waves moves with the water particles: |RAO| → e^{kz}."""
    for w in (0.2, 0.3):
        k = w * w / 9.81
        for pos in ((10.0, -20.0, -2.0), (3.0, -2.4, -2.0)):
            for alone in (True, False):
                r = np.abs(auh_rao(default_db, pos, w, 0.0, alone=alone))
                assert r[0] == pytest.approx(math.exp(k * pos[2]), rel=0.01)  # surge
                assert r[2] == pytest.approx(math.exp(k * pos[2]), rel=0.01)  # heave
                assert r[1] < 0.01 and r[3] < 0.01


def test_ship_heaves_with_long_waves(default_db):
    r = ship_rao(default_db, 0.2, math.pi / 2)
    assert abs(r[2]) == pytest.approx(1.0, abs=0.01)
    assert abs(r[1]) == pytest.approx(1.0, abs=0.05)  # free in sway: follows the orbital motion


def test_added_mass_symmetric_and_damping_nonnegative(default_db):
    for pos in ((3.0, -2.4, -2.0), (0.0, -1.2, -2.0), (10.0, -30.0, -2.0)):
        for w in (0.5, 1.5, 3.0):
            c = default_db.coefficients(pos, w, 0.0)
            scale = np.abs(c.added_mass).max()
            assert np.allclose(c.added_mass, c.added_mass.T, atol=2e-3 * scale)
            # non-negative up to the BEM's noise floor: deep and slow, the damping itself is ~1e-6 of ω·A
            # (heave −2.8e-5 kg/s at 0.5 rad/s, 30 m out) — judged against ω·max|A|
            floor = 1e-5 * w * scale
            assert np.all(np.diag(c.damping) >= -floor)
            assert np.linalg.eigvalsh(0.5 * (c.damping + c.damping.T)).min() > -floor


def test_own_coefficients_approach_alone_away_from_the_hull(default_db):
    """The AUH's own added mass and damping beside the ship tend to its AUH-alone values with distance."""
    devs = []
    for y in (-1.2, -2.4, -5.0, -8.0):
        w = 1.5
        near = default_db.coefficients((0.0, y, -2.0), w, 0.0, model="near")
        alone = default_db.coefficients((0.0, y, -2.0), w, 0.0, model="alone")
        devs.append(np.abs(near.added_mass - alone.added_mass).max() / np.abs(alone.added_mass).max())
    print("max |A_near − A_alone| / max |A_alone| at y = −1.2, −2.4, −5, −8 m:", np.round(devs, 5))
    assert devs[-1] < 1e-3
    assert devs[-1] < devs[1] < devs[0]


def test_ship_excitation_does_not_fade_with_distance(default_db):
    """NOTES.md: the weather side's standing-wave pattern persists to 40 m (sway, beam sea, ω = 2.2)."""
    h = math.pi / 2
    alone = abs(auh_rao(default_db, (10.0, -2.4, -2.0), 2.2, h, alone=True)[1])
    ratios = [abs(auh_rao(default_db, (10.0, y, -2.0), 2.2, h)[1]) / alone for y in (-20.0, -30.0, -40.0)]
    assert max(ratios) > 1.3  # reflection on the weather side, tens of metres out
    lee = abs(auh_rao(default_db, (10.0, 10.0, -2.0), 2.2, h)[1]) / alone
    assert lee < 0.8  # shelter on the lee side


def test_quadratic_damping_equivalent_linearisation():
    """1-DOF check: B_eq = (8/3π) B_q ω |ξ| a, against the closed-form fixed point."""
    w, m, kk, bq, f = 1.0, 10.0, 25.0, 40.0, 3.0
    mass, stiff = np.diag([m] * 6), np.diag([kk] * 6)
    force = np.zeros(6, dtype=complex)
    force[2] = f
    xi = solve_motion(w, mass, stiff, np.zeros((6, 6)), np.zeros((6, 6)), force,
                      np.array([0, 0, bq, 0, 0, 0.0]), wave_amplitude_m=2.0)
    x = abs(xi[2])
    beq = 8 / (3 * math.pi) * bq * w * x * 2.0
    assert x == pytest.approx(f / abs(-w * w * m + 1j * w * beq + kk), rel=1e-6)
    assert x < f / abs(kk - w * w * m)


def test_quadratic_drag_acts_on_relative_velocity(default_db):
    """A body that follows the water feels no drag: the long-wave heave RAO stays e^{kz} with drag on."""
    w, pos = 0.3, (10.0, -30.0, -2.0)
    drag = ExtraDamping(quadratic=(200.0, 200.0, 500.0, 0, 0, 0), wave_amplitude_m=1.0)
    plain = abs(auh_rao(default_db, pos, w, 0.0, alone=True)[2])
    with_drag = abs(auh_rao(default_db, pos, w, 0.0, alone=True, damping=drag)[2])
    assert with_drag == pytest.approx(plain, rel=0.01)


def test_extra_linear_damping_lowers_the_roll_peak(default_db):
    pos = (10.0, -20.0, -2.0)
    omegas = default_db.omegas
    plain = np.array([abs(auh_rao(default_db, pos, w, math.pi / 2, alone=True)[3]) for w in omegas])
    damped = np.array([abs(auh_rao(default_db, pos, w, math.pi / 2, alone=True,
                                   damping=ExtraDamping(linear=(0, 0, 0, 20.0, 20.0, 0)))[3]) for w in omegas])
    assert damped.max() < plain.max()


def test_rao_rows_and_significant_response():
    omegas = np.array([0.5, 1.0])
    raos = np.array([[1, 0, 0.5, math.radians(2.0), 0, 0], [0.5, 0, 0.25, math.radians(1.0), 0, 0]], dtype=complex)
    rows = rao_rows(omegas, raos)
    assert rows[3] == (0.5, "roll", pytest.approx(2.0), "deg/m", 0.0)
    s = np.array([2.0, 2.0])
    sig = significant_response(omegas, raos, s)
    assert sig[0] == pytest.approx(4 * math.sqrt(0.5 * (1.0 * 2 + 0.25 * 2) * 0.5))


def test_bad_damping_input():
    with pytest.raises(ValueError, match="linear damping must be 6 non-negative values"):
        ExtraDamping(linear=(1.0, -2.0, 0, 0, 0, 0))
