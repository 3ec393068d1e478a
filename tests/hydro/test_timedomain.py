"""The linear Cummins model at a station against the frequency-domain RAO and its own numpy twin."""

import math

import numpy as np
import pytest

from hydro import timedomain as td
from hydro.constants import wavenumber
from hydro.rao import ExtraDamping, auh_rao
from hydro.seastate import SeaState, synthesise
from tests.hydro.decay import decay_period_and_ratio, roll_natural_frequency

POS = (3.0, -2.4, -2.0)
DAMP = ExtraDamping(roll_pitch_ratio=0.1)


def _regular(w, h, a=0.5, phase=0.3):
    return SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([a]),
                    phase=np.array([phase]), heading=np.array([h]))


@pytest.mark.parametrize("omega, heading_deg", [(0.8, 0.0), (1.5, 90.0), (2.5, 0.0), (1.2, 45.0)])
def test_regular_wave_settles_on_the_rao(default_db, omega, heading_deg):
    h = math.radians(heading_deg)
    model = td.build_station_model(default_db, POS, _regular(omega, h), DAMP)
    t, x = td.simulate(model, 200.0, 0.02)
    got = td.steady_amplitude(t, x, omega, 120.0)  # the constant drift of the unrestrained DOFs is fitted out
    want = td.origin_phase_rao(default_db, auh_rao(default_db, POS, omega, h, damping=DAMP), POS, omega, h)
    want = want * 0.5 * np.exp(0.3j)
    for group in (slice(0, 3), slice(3, 6)):
        ref = np.abs(want[group]).max()
        for g, w_ in zip(got[group], want[group], strict=True):
            if abs(w_) >= 0.1 * ref:  # the DOFs that matter: 2 % and 3°
                assert abs(g) == pytest.approx(abs(w_), rel=0.02)
                assert np.degrees(abs(np.angle(g / w_))) < 3.0
            elif abs(w_) > 1e-2 * ref:  # small ship-induced cross motions (e.g. sway in a following sea)
                assert abs(g) == pytest.approx(abs(w_), rel=0.05)
                assert np.degrees(abs(np.angle(g / w_))) < 6.0


def test_numba_kernel_and_numpy_twin_agree(default_db):
    sea = synthesise("pm", 1.0, 6.0, seed=4, n_components=5, omega_min_rad_s=0.5, omega_max_rad_s=3.0)
    model = td.build_station_model(default_db, POS, sea, DAMP)
    _, fast = td.simulate(model, 10.0, 0.02)
    _, slow = td.simulate_numpy(model, 10.0, 0.02)
    assert np.allclose(fast, slow, rtol=1e-9, atol=1e-12)
    assert np.abs(fast).max() > 1e-3  # it moved


def _calm():
    return SeaState(omega=np.array([1.0]), k=np.array([0.1]), amplitude=np.array([0.0]), phase=np.array([0.0]),
                    heading=np.array([0.0]))


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_roll_free_decay_matches_the_database(default_db, zeta):
    """Free roll decay: the natural period √(K/(I + A44(ωn))) of the database and the damping ratio asked."""
    pos = (10.0, -30.0, -2.0)
    model = td.build_station_model(default_db, pos, _calm(), ExtraDamping(roll_pitch_ratio=zeta), alone=True)
    xi0 = np.zeros(6)
    xi0[3] = math.radians(5.0)
    t, x = td.simulate(model, 60.0, 0.01, xi0)
    period, ratio = decay_period_and_ratio(t, x[:, 3])
    wn = roll_natural_frequency(default_db, pos)
    assert period == pytest.approx(2 * math.pi / wn, rel=0.005)
    assert ratio == pytest.approx(zeta, abs=0.002)  # radiation damping of the deep AUH's roll is ~1e-5
    # no energy appears from nowhere: the undamped swing never exceeds its start
    assert np.abs(x[:, 3]).max() <= xi0[3] * (1 + 1e-6)
