"""The navigation filter against filterpy's Kalman filter (a maintained, independent implementation) on the same
inputs: the same estimate and variance where every fix is fresh, and within millimetres where fixes arrive late
(filterpy then re-filters from the fix's time: the exact answer the filter's track shift approximates)."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from agents.navigation import NavConfig, NavigationFilter
from auh_gym.observation import N_BASE_OBS, O_AGE, O_COS, O_DEPTH, O_DVL, O_DVL_MODE, O_TARGET

DT = 0.1
STATION_Z = -2.0


def _inputs(steps: int, latency_steps: int, seed: int) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """A vehicle wandering at ~0.3 m/s (heading 0, level): observations (steps, n_obs), true track, fix steps."""
    rng = np.random.default_rng(seed)
    vel = np.cumsum(rng.normal(0.0, 0.02, (steps, 3)), axis=0) + [0.2, -0.1, 0.0]
    true = np.cumsum(vel * DT, axis=0) + [-12.0, -6.0, -0.5]
    obs = np.zeros((steps, N_BASE_OBS + 7))
    obs[:, O_COS] = 1.0
    obs[:, O_DEPTH] = -(true[:, 2] + STATION_Z)
    obs[:, O_DVL:O_DVL + 3] = vel + rng.normal(0.0, 0.01, (steps, 3))
    pings = list(range(0, steps, 10))  # a ping every second, the fix arriving latency_steps later
    fix, age = true[0], 0.0
    for k in range(steps):
        arrived = [p for p in pings if p + latency_steps == k]
        if k == 0:
            fix, age = true[0], 0.0
        elif arrived:
            p = arrived[0]
            fix, age = true[p] + rng.normal(0.0, 0.1, 3), (k - p) * DT
        else:
            age += DT
        obs[k, O_TARGET:O_TARGET + 3] = -fix  # station − fix, heading 0
        obs[k, O_AGE] = age
    fixes = [p + latency_steps for p in pings if 0 < p + latency_steps < steps]
    return obs, true, fixes


def _filterpy(obs: np.ndarray, fixes: list[int], latency_steps: int, cfg: NavConfig) -> np.ndarray:
    """filterpy's estimate at each step: a fix taken at step p and known at step k re-filters from p."""
    dvl = obs[:, O_DVL:O_DVL + 2]
    known: dict[int, tuple[np.ndarray, float]] = {}  # ping step → (fix, R)
    out = np.zeros((len(obs), 2))
    for k in range(len(obs)):
        if k in fixes:
            z = -obs[k, O_TARGET:O_TARGET + 2]
            rng = np.linalg.norm(obs[k, O_TARGET:O_TARGET + 3]) + cfg.transceiver_distance_m
            known[k - latency_steps] = (z, (cfg.usbl_sigma_m + cfg.usbl_sigma_rel * rng) ** 2)
        kf = KalmanFilter(dim_x=2, dim_z=2)
        kf.x = -obs[0, O_TARGET:O_TARGET + 2].copy()
        kf.F, kf.H, kf.B = np.eye(2), np.eye(2), DT * np.eye(2)
        kf.P = cfg.initial_sigma_m**2 * np.eye(2)
        kf.Q = (cfg.dvl_sigma_m_s * DT) ** 2 * np.eye(2)
        for j in range(1, k + 1):
            kf.predict(u=dvl[j])
            if j in known:
                z, r = known[j]
                kf.update(z, R=r * np.eye(2))
        out[k] = kf.x
    return out


def _ours(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    nav = NavigationFilter(1, STATION_Z, DT)
    est, var = [], []
    for k in range(len(obs)):
        nav.update(obs[None, k])
        est.append(nav.pos[0].copy())
        var.append(nav.var[0])
    return np.array(est), np.array(var)


def test_with_fresh_fixes_it_is_filterpys_kalman_filter():
    obs, true, fixes = _inputs(120, 0, seed=1)
    est, var = _ours(obs)
    ref = _filterpy(obs, fixes, 0, NavConfig())
    assert np.abs(est[:, :2] - ref).max() < 1e-12
    assert np.allclose(est[:, 2], true[:, 2])  # depth: the depth sensor's, exactly
    # its variance is filterpy's P[0, 0] too: rebuilt here for the last step
    kf_var = NavConfig().initial_sigma_m ** 2
    q = (NavConfig().dvl_sigma_m_s * DT) ** 2
    for k in range(1, len(obs)):
        kf_var += q
        if k in fixes:
            rng = np.linalg.norm(obs[k, O_TARGET:O_TARGET + 3]) + NavConfig().transceiver_distance_m
            r = (NavConfig().usbl_sigma_m + NavConfig().usbl_sigma_rel * rng) ** 2
            kf_var *= r / (kf_var + r)
    assert var[-1] == pytest.approx(kf_var, rel=1e-12)


@pytest.mark.parametrize("latency_steps", [3, 7])
def test_with_late_fixes_it_stays_within_millimetres_of_refiltering(latency_steps):
    obs, true, fixes = _inputs(150, latency_steps, seed=2)
    est, _ = _ours(obs)
    ref = _filterpy(obs, fixes, latency_steps, NavConfig())
    diff = np.abs(est[:, :2] - ref).max()
    assert diff < 3e-3, diff
    err_ours, err_ref = (np.sqrt(np.mean((e - true[:, :2]) ** 2)) for e in (est[:, :2], ref))
    assert err_ours == pytest.approx(err_ref, rel=0.05)  # as close to the truth


def test_water_tracking_it_is_filterpys_filter_on_position_and_current_and_finds_the_current():
    """Water track gives velocity through the water: the filter's second state, the current, is filterpy's too."""
    steps, current = 600, np.array([0.08, -0.05])
    obs, true, fixes = _inputs(steps, 0, seed=3)
    obs[:, O_DVL:O_DVL + 2] -= current  # the DVL sees the water carry the vehicle
    obs[:, O_DVL_MODE + 1] = 1.0  # water track
    cfg = NavConfig()
    nav = NavigationFilter(1, STATION_Z, DT, cfg)
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x = np.concatenate([-obs[0, O_TARGET:O_TARGET + 2], [0.0, 0.0]])
    kf.F = np.block([[np.eye(2), DT * np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
    kf.B = np.vstack([DT * np.eye(2), np.zeros((2, 2))])
    kf.H = np.hstack([np.eye(2), np.zeros((2, 2))])
    kf.P = np.diag([cfg.initial_sigma_m**2] * 2 + [cfg.current_sigma_m_s**2] * 2)
    kf.Q = np.diag([(cfg.dvl_sigma_m_s * DT) ** 2] * 2 + [cfg.current_walk_m_s**2 * DT] * 2)
    for k in range(steps):
        nav.update(obs[None, k])
        if k > 0:
            kf.predict(u=obs[k, O_DVL:O_DVL + 2])
            if k in fixes:
                rng = np.linalg.norm(obs[k, O_TARGET:O_TARGET + 3]) + cfg.transceiver_distance_m
                r = (cfg.usbl_sigma_m + cfg.usbl_sigma_rel * rng) ** 2
                kf.update(-obs[k, O_TARGET:O_TARGET + 2], R=r * np.eye(2))
        np.testing.assert_allclose(nav.pos[0, :2], kf.x[:2], atol=1e-10)
        np.testing.assert_allclose(nav.bias[0], kf.x[2:], atol=1e-10)
    assert np.abs(nav.bias[0] - current).max() < 0.02
    np.testing.assert_allclose(nav.vel[0, :2], obs[-1, O_DVL:O_DVL + 2] + nav.bias[0])
