"""The navigation filter against the true state: exact with ideal sensors, close with typical ones."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import auh_gym  # noqa: F401
from agents.navigation import NavigationFilter, rotation_ship_from_body
from auh_gym.observation import N_BASE_OBS

J = N_BASE_OBS + 7  # the privileged block's start (wrench actions)

CALM = "auh_gym/AUHRecoveryCalm-v6"


def _run(overrides: dict, steps: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Estimates, truth (position, velocity), filter velocities and the raw (held) fixes of one driven episode."""
    env = gym.make(CALM, overrides={"privileged": True, **overrides})
    obs, _ = env.reset(seed=seed, options={"start_m": [0.0, -15.0, -2.5], "yaw_deg": 30.0})
    cfg = env.unwrapped.cfg
    nav = NavigationFilter(1, cfg.station_m[2], cfg.ctrl_dt_s)
    rng = np.random.default_rng(seed)
    est, true, vel, raw = [], [], [], []
    a = np.zeros(7, np.float32)
    for k in range(steps):
        nav.update(obs[None, :J])
        est.append(nav.pos[0].copy())
        raw.append(nav._fix(obs[None, :J])[0])
        vel.append(nav.vel[0].copy())
        true.append(obs[J:J + 6].copy())
        if k % 20 == 0:  # a new random horizontal push every 2 s
            a = rng.uniform(-0.3, 0.3, 7).astype(np.float32)
            a[3:5] = 0.0  # no roll or pitch moment
            a[6] = 0.0  # nor buoyancy
        a[2] = np.clip(-0.3 * (obs[J + 2] + 0.5) - 0.6 * obs[J + 5], -0.5, 0.5)  # hold 2.5 m depth (true state)
        obs, _, term, trunc, _ = env.step(a)
        assert not (term or trunc)
    return np.array(est), np.array(true), np.array(vel), np.array(raw)


def test_rotation_is_a_proper_rotation_and_matches_a_yaw_turn():
    r = rotation_ship_from_body(np.array([0.1]), np.array([-0.2]), np.array([math.cos(0.7)]), np.array([math.sin(0.7)]))
    np.testing.assert_allclose(r[0] @ r[0].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r[0]) == pytest.approx(1.0)
    y = rotation_ship_from_body(np.zeros(1), np.zeros(1), np.array([0.0]), np.array([1.0]))[0]
    np.testing.assert_allclose(y @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)


def test_with_ideal_sensors_the_estimate_is_the_true_position_within_dead_reckoning_error():
    est, true, vel, _ = _run({"sensors": "ideal"}, 300)
    err = np.linalg.norm(est - true[:, :3], axis=1)
    assert np.max(err[:, None]) < 0.05  # DVL dead reckoning between exact (late) fixes
    # ideal DVL + exact attitude: the true velocity, but for the filter's estimate of the water's velocity (the DVL
    # water-tracks out here; calm water has none, and the estimate stays within 5 mm/s of it)
    np.testing.assert_allclose(vel, true[:, 3:6], atol=5e-3)


def test_with_typical_sensors_the_filter_beats_the_raw_fixes():
    for seed in (3, 4):
        est, true, _, fixes = _run({"sensors": "typical"}, 600, seed=seed)
        err = np.linalg.norm(est[:, :2] - true[:, :2], axis=1)
        raw = np.linalg.norm(fixes[:, :2] - true[:, :2], axis=1)
        assert np.median(err) < 0.5 * np.median(raw) and np.median(err) < 0.1 and np.max(err) < 0.3
    assert np.abs(est[:, 2] - true[:, 2]).max() < 0.1  # depth sensor


def test_bad_observation_shapes_are_refused():
    nav = NavigationFilter(2, -2.0, 0.1)
    with pytest.raises(ValueError, match="shape"):
        nav.update(np.zeros((3, 21)))
    with pytest.raises(ValueError, match="n_envs"):
        NavigationFilter(0, -2.0, 0.1)
