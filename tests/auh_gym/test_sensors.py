"""The sensor models against what they must do: exact when ideal, latency = range / c, noise ∝ range, dropouts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auh_gym import sensors
from auh_gym.config import load_env_config

RNG = np.random.default_rng(7)


def _params(preset: str, **usbl: float) -> np.ndarray:
    over = {"sensors": {"preset": preset, "usbl": usbl}} if usbl else {"sensors": preset}
    return sensors.pack_params(load_env_config("configs/env/recovery.yaml", over).sensors)


def _draws(n: int) -> np.ndarray:
    d = np.empty((n, sensors.N_NOISE))
    k = sensors.N_NORMALS
    d[:, :k] = RNG.standard_normal((n, k))
    d[:, k:] = RNG.random((n, sensors.N_NOISE - k))
    return d


def _fixes(sp: np.ndarray, pos: np.ndarray, ship: np.ndarray, n: int, q: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    out, lat = np.full((n, 3), np.nan), np.empty(n)
    fix = np.empty(3)
    for i, draw in enumerate(_draws(n)):
        lat[i] = sensors.usbl_ping(sp, q, pos, ship, draw, fix)
        if lat[i] >= 0.0:
            out[i] = fix
    return out, lat


def test_an_ideal_usbl_fixes_the_true_position_after_range_over_sound_speed():
    sp = _params("ideal")
    pos = np.array([3.0, -20.0, -2.0])
    fixes, lat = _fixes(sp, pos, np.zeros(6), 50)
    assert np.all(lat >= 0.0)  # no dropouts
    np.testing.assert_allclose(fixes, np.tile(pos, (50, 1)), atol=1e-9)
    cfg = load_env_config("configs/env/recovery.yaml", {"sensors": "ideal"}).sensors.usbl
    slant = float(np.linalg.norm(pos - np.asarray(cfg.transceiver_m)))
    np.testing.assert_allclose(lat, slant / cfg.sound_speed_m_s + cfg.processing_latency_s, rtol=1e-12)


def test_ideal_usbl_in_a_moving_ship_is_compensated_exactly():
    """With full motion compensation and no attitude error, the ship's own roll and heave change nothing."""
    sp = _params("ideal")
    pos = np.array([3.0, -15.0, -2.0])
    ship = np.array([0.05, -0.02, 0.3, math.radians(4.0), math.radians(-2.0), math.radians(1.0)])
    fixes, _ = _fixes(sp, pos, ship, 5)
    np.testing.assert_allclose(fixes, np.tile(pos, (5, 1)), atol=1e-9)


def test_uncompensated_ship_roll_moves_the_fix_by_roll_times_range():
    sp = _params("ideal", motion_compensation=0.0)
    cfg = load_env_config("configs/env/recovery.yaml", {"sensors": "ideal"}).sensors.usbl
    pos = np.array([cfg.transceiver_m[0], cfg.transceiver_m[1] - 20.0, cfg.transceiver_m[2]])  # 20 m abeam
    roll = math.radians(3.0)
    fixes, _ = _fixes(sp, pos, np.array([0, 0, 0, roll, 0, 0]), 1)
    # the transceiver rolled by φ sees the AUH turned by −φ about x and reports it in the unrolled frame
    assert np.linalg.norm(fixes[0] - pos) == pytest.approx(2 * 20.0 * math.sin(roll / 2), rel=1e-9)


@pytest.mark.parametrize("slant_m", [5.0, 40.0])
def test_typical_usbl_error_grows_with_range(slant_m):
    sp = _params("typical", dropout_prob=0.0, dropout_prob_per_m=0.0, motion_compensation=1.0,
                 attitude_sigma_deg=0.0)
    cfg = load_env_config("configs/env/recovery.yaml").sensors.usbl
    t = np.asarray(cfg.transceiver_m)
    pos = t + np.array([0.0, -slant_m, 0.0])
    fixes, _ = _fixes(sp, pos, np.zeros(6), 4000)
    err = fixes - pos
    # along the line of sight (y): range noise σ = σ0 + σ_rel r; across it (x, z): bearing noise r σ_b
    sig_range = cfg.range_sigma_m + cfg.range_sigma_rel * slant_m
    sig_cross = slant_m * math.radians(cfg.bearing_sigma_deg)
    assert err[:, 1].std() == pytest.approx(sig_range, rel=0.06)
    assert err[:, 0].std() == pytest.approx(sig_cross, rel=0.06)
    assert err[:, 2].std() == pytest.approx(sig_cross, rel=0.06)


def test_usbl_dropouts_follow_their_probability_and_grow_with_range():
    sp = _params("typical", dropout_prob=0.05, dropout_prob_per_m=0.01)
    cfg = load_env_config("configs/env/recovery.yaml").sensors.usbl
    t = np.asarray(cfg.transceiver_m)
    for slant in (0.0, 30.0):
        _, lat = _fixes(sp, t + np.array([0.0, -slant, -1e-3]), np.zeros(6), 20000)
        assert np.mean(lat < 0) == pytest.approx(0.05 + 0.01 * slant, abs=0.01)


def test_onboard_sensors_ideal_are_exact_and_noise_scales_with_quality():
    pos, euler, nu = np.array([1.0, -5.0, -2.5]), np.array([0.1, -0.05, 1.2]), np.array([0.3, -0.1, 0.05, 0.01,
                                                                                         0.02, -0.03])
    due = np.ones(sensors.N_SENSORS)
    meas = np.zeros(sensors.N_MEAS)
    sensors.sample_onboard(_params("ideal"), 1.0, due, pos, euler, nu, nu[:3], 2.0, _draws(1)[0], meas)
    np.testing.assert_allclose(meas, [2.5, 1.2, *nu[:3], 0.1, -0.05, *nu[3:], 2.0], atol=1e-12)
    sp = _params("typical")
    spread = []
    for q in (0.5, 2.0):
        rows = []
        for d in _draws(3000):
            sensors.sample_onboard(sp, q, due, pos, euler, nu, nu[:3], 2.0, d, meas)
            rows.append(meas.copy())
        spread.append(np.std(rows, axis=0))
    imu = load_env_config("configs/env/recovery.yaml").sensors.imu
    assert spread[0][5] == pytest.approx(0.5 * math.radians(imu.attitude_sigma_deg), rel=0.08)
    np.testing.assert_allclose(spread[1][[0, 1, 5, 6, 7]] / spread[0][[0, 1, 5, 6, 7]], 4.0, rtol=0.1)


def test_a_sensor_not_due_holds_its_last_sample():
    meas = np.arange(sensors.N_MEAS, dtype=float)
    before = meas.copy()
    sensors.sample_onboard(_params("typical"), 1.0, np.zeros(sensors.N_SENSORS), np.zeros(3), np.zeros(3),
                           np.zeros(6), np.zeros(3), 1.0, _draws(1)[0], meas)
    np.testing.assert_array_equal(meas, before)


def test_the_flume_preset_is_the_reference_study_attitude_sensor():
    imu = load_env_config("configs/env/recovery.yaml", {"sensors": "flume"}).sensors.imu
    assert imu.attitude_sigma_deg == 0.05 and imu.period_s == pytest.approx(0.1)
