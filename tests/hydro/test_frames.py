import math

import numpy as np
import pytest

from hydro.frames import compass_to_wave_heading, earth_to_ship, ship_to_earth, wave_heading_to_compass
from hydro.sea.synthesis import synthesise


def test_ship_heading_north_and_east():
    # bow north: forward is north, port is west, up is −down
    assert np.allclose(ship_to_earth(np.array([1.0, 0.0, 0.0]), 0.0), [1.0, 0.0, 0.0])
    assert np.allclose(ship_to_earth(np.array([0.0, 1.0, 0.0]), 0.0), [0.0, -1.0, 0.0])
    assert np.allclose(ship_to_earth(np.array([0.0, 0.0, -2.0]), 0.0), [0.0, 0.0, 2.0])
    # bow east: forward is east, port is north
    assert np.allclose(ship_to_earth(np.array([1.0, 0.0, 0.0]), math.pi / 2), [0.0, 1.0, 0.0])
    assert np.allclose(ship_to_earth(np.array([0.0, 1.0, 0.0]), math.pi / 2), [1.0, 0.0, 0.0])


def test_round_trip_and_handedness():
    rng = np.random.default_rng(1)
    p = rng.normal(size=(10, 3))
    for psi in (0.3, 2.0, -1.1):
        q = ship_to_earth(p, psi, (5.0, -7.0))
        assert np.allclose(earth_to_ship(q, psi, (5.0, -7.0)), p)
        # both frames are right-handed: the mapping's determinant is +1
        jac = np.stack([ship_to_earth(e, psi) for e in np.eye(3)], axis=1)
        assert np.linalg.det(jac) == pytest.approx(1.0)


def test_wave_directions():
    # ship heading north, following sea (β = 0) travels north; beam sea toward port (β = 90°) travels west
    assert wave_heading_to_compass(0.0, 0.0) == pytest.approx(0.0)
    assert wave_heading_to_compass(math.pi / 2, 0.0) == pytest.approx(3 * math.pi / 2)
    assert compass_to_wave_heading(wave_heading_to_compass(0.7, 2.1), 2.1) == pytest.approx(0.7)


def test_elevation_is_the_same_in_both_frames():
    sea = synthesise("pm", 1.0, 6.0, seed=2, n_components=30, heading=0.4)
    t = np.linspace(0, 30, 61)
    psi, origin = 1.2, (100.0, -50.0)
    p_s = np.array([7.0, -3.0, 0.0])
    p_n = ship_to_earth(p_s, psi, origin)
    assert np.allclose(sea.elevation_earth(t, p_n[0], p_n[1], psi, origin), sea.elevation(t, 7.0, -3.0))
