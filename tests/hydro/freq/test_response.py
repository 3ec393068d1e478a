import math

import numpy as np
import pytest

from hydro.freq.rao import auh_rao, ship_rao
from hydro.freq.response import auh_motion_record, ship_motion_record
from hydro.sea.synthesis import synthesise


def test_single_component_reproduces_the_rao(default_db):
    sea = synthesise("pm", 1.0, 6.0, seed=1, n_components=1, omega_min_rad_s=1.2, omega_max_rad_s=1.2001,
                     heading=math.pi / 2)
    w, a = float(sea.omega[0]), float(sea.amplitude[0])
    t = np.linspace(0.0, 2 * math.pi / w, 400, endpoint=False)
    ship = ship_motion_record(default_db, sea, t)
    assert np.abs(ship).max(axis=0) == pytest.approx(np.abs(ship_rao(default_db, w, math.pi / 2)) * a, rel=1e-3,
                                                     abs=1e-9)
    pos = (3.0, -2.4, -2.0)
    auh = auh_motion_record(default_db, sea, t, pos)
    assert np.abs(auh).max(axis=0) == pytest.approx(np.abs(auh_rao(default_db, pos, w, math.pi / 2)) * a,
                                                    rel=1e-3, abs=1e-9)
    # in long-ish waves the AUH moves with the water: heave in phase with the elevation above it, lagging kx
    eta = sea.elevation(t, pos[0], pos[1])
    assert np.corrcoef(eta, auh[:, 2])[0, 1] > 0.9


def test_record_variance_matches_the_response_spectrum(default_db):
    sea = synthesise("pm", 1.0, 6.0, seed=2, n_components=120, omega_min_rad_s=0.3, omega_max_rad_s=3.4)
    t = np.arange(0.0, 3 * 3600.0, 0.5)
    rec = ship_motion_record(default_db, sea, t)
    raos = np.array([ship_rao(default_db, w, 0.0) for w in sea.omega])
    expected = np.sqrt(0.5 * np.sum(np.abs(raos) ** 2 * sea.amplitude[:, None] ** 2, axis=0))
    assert rec.std(axis=0)[[0, 2, 4]] == pytest.approx(expected[[0, 2, 4]], rel=0.05)


def test_band_outside_the_database(default_db):
    sea = synthesise("pm", 1.0, 4.0, seed=0, n_components=10)  # 0.79–6.3 rad/s
    with pytest.raises(ValueError, match=r"the database holds \[0.2, 3.5\] rad/s"):
        ship_motion_record(default_db, sea, np.array([0.0]))
