"""PID and LQR baselines: SB3's predict interface, a stable design, and the station reached on sensors alone."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import auh_gym  # noqa: F401
from agents.baselines import (
    AxisModel,
    EnvFacts,
    LQRPolicy,
    LQRWeights,
    PIDPolicy,
    RandomPolicy,
    lqr_gain,
    station_axes,
)

CALM, RECOVERY = "auh_gym/AUHRecoveryCalm-v5", "auh_gym/AUHRecovery-v5"


def _episode(env_id: str, cls: type, seed: int, options: dict | None = None) -> tuple[dict, int]:
    env = gym.make(env_id)
    pol = cls(EnvFacts.of(env))
    obs, _ = env.reset(seed=seed, options=options)
    start = True
    for k in range(3000):
        act, state = pol.predict(obs, episode_start=np.array([start]))
        assert state is None and act.shape == (5,) and act.dtype == np.float32 and np.all(np.abs(act) <= 1)
        start = False
        obs, _, term, trunc, info = env.step(act)
        if term or trunc:
            return info, k + 1
    raise AssertionError("no end")


@pytest.mark.parametrize("cls", [PIDPolicy, LQRPolicy])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_baselines_reach_and_hold_the_station_in_calm_water_on_their_sensors(cls, seed):
    info, steps = _episode(CALM, cls, seed)
    assert info["outcome"] == "success" and info["is_success"] and steps < 1200


@pytest.mark.parametrize("cls", [PIDPolicy, LQRPolicy])
def test_the_baselines_reach_and_hold_the_station_in_a_following_sea(cls):
    info, _ = _episode(RECOVERY, cls, 0, {"hs_m": 0.5, "tp_s": 5.0, "heading_deg": 0.0})
    assert info["outcome"] == "success"


def test_predict_batches_and_episode_start_restarts_only_those_envs():
    vec = gym.make_vec("auh_gym/AUHStationKeep-v5", num_envs=3)  # near the station: the integrators run
    pol = PIDPolicy(EnvFacts.of(vec))
    obs, _ = vec.reset(seed=0)
    act, _ = pol.predict(obs)
    assert act.shape == (3, 5)
    for _ in range(20):
        obs, *_ = vec.step(act)
        act, _ = pol.predict(obs)
    before = pol.integral.copy()
    assert np.all(np.abs(before) > 0)
    pol.predict(obs, episode_start=np.array([False, True, False]))
    dt = vec.unwrapped.cfg.ctrl_dt_s if hasattr(vec, "unwrapped") else vec.cfg.ctrl_dt_s
    np.testing.assert_allclose(pol.integral[1], pol.nav.pos[1] * dt)  # restarted: one step's worth
    np.testing.assert_allclose(pol.integral[[0, 2]], before[[0, 2]] + pol.nav.pos[[0, 2]] * dt)
    with pytest.raises(ValueError, match="episode_start"):
        pol.predict(obs, episode_start=np.array([True, False]))
    with pytest.raises(ValueError, match="shape"):
        pol.predict(np.zeros((3, 4)))


def test_the_lqr_design_is_a_stabilising_controller_of_its_model():
    from scipy.linalg import expm

    for ax in station_axes():
        k = lqr_gain(ax, 0.1, LQRWeights())
        m, d, tau = ax.mass_kg, ax.damping_n_s_m, ax.lag_s
        a = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, -d / m, 1 / m], [0, 0, 0, -1 / tau]])
        b = np.array([[0], [0], [0], [1 / tau]])
        big = np.zeros((5, 5))
        big[:4, :4], big[:4, 4:] = a * 0.1, b * 0.1
        ez = expm(big)
        closed = ez[:4, :4] - ez[:4, 4:] @ k
        assert np.max(np.abs(np.linalg.eigvals(closed))) < 1.0
        assert np.all(k[0, :3] > 0)  # pushes back against error, integral and velocity


def test_the_station_model_has_the_disc_s_large_heave_added_mass():
    ax = station_axes()
    assert ax[0].mass_kg > 122.6 and ax[2].mass_kg > 2 * ax[0].mass_kg  # a disc: heave added mass ≫ surge
    assert all(isinstance(a, AxisModel) and a.damping_n_s_m > 0 for a in ax)


def test_the_baselines_refuse_thruster_actions_and_random_is_seeded():
    env = gym.make(CALM, overrides={"action_mode": "thrusters"})
    with pytest.raises(ValueError, match="action_mode"):
        PIDPolicy(EnvFacts.of(env))
    with pytest.raises(ValueError, match="action_mode"):
        LQRPolicy(EnvFacts.of(env))
    a = RandomPolicy(seed=3).predict(np.zeros((2, 21)))[0]
    b = RandomPolicy(seed=3).predict(np.zeros((2, 21)))[0]
    np.testing.assert_array_equal(a, b)
