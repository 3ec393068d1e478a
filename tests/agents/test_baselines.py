"""PID and LQR baselines: SB3's predict interface, a stable design, and the station reached on sensors alone."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import auh_gym  # noqa: F401
from agents.baselines import (
    N_LQR,
    EnvFacts,
    LQRPolicy,
    LQRWeights,
    PIDPolicy,
    RandomPolicy,
    lqr_design,
    ship_reference,
    station_model,
)
from auh_gym.observation import N_BASE_OBS, O_HEAVE, O_SHIP_AGE, O_SHIP_ATT, O_SHIP_RATES, O_STATION_VEL

CALM, RECOVERY = "auh_gym/AUHRecoveryCalm-v6", "auh_gym/AUHRecovery-v6"


def _episode(env_id: str, cls: type, seed: int, options: dict | None = None) -> tuple[dict, int]:
    env = gym.make(env_id)
    pol = cls(EnvFacts.of(env))
    obs, _ = env.reset(seed=seed, options=options)
    start = True
    for k in range(3000):
        act, state = pol.predict(obs, episode_start=np.array([start]))
        assert state is None and act.shape == (7,) and act.dtype == np.float32 and np.all(np.abs(act) <= 1)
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
    vec = gym.make_vec("auh_gym/AUHStationKeep-v6", num_envs=3)  # near the station: the integrators run
    pol = PIDPolicy(EnvFacts.of(vec))
    obs, _ = vec.reset(seed=0)
    act, _ = pol.predict(obs)
    assert act.shape == (3, 7)
    for _ in range(20):
        obs, *_ = vec.step(act)
        act, _ = pol.predict(obs)
    before = pol.integral.copy()
    assert np.all(np.abs(before) > 0)
    pol.predict(obs, episode_start=np.array([False, True, False]))
    dt = vec.unwrapped.cfg.ctrl_dt_s if hasattr(vec, "unwrapped") else vec.cfg.ctrl_dt_s
    err = pol.nav.pos.copy()
    err[:, 2] -= ship_reference(obs, pol.g.reference_horizon_s).heave  # the error to the station's heave
    np.testing.assert_allclose(pol.integral[1], err[1] * dt)  # restarted: one step's worth
    np.testing.assert_allclose(pol.integral[[0, 2]], before[[0, 2]] + err[[0, 2]] * dt)
    with pytest.raises(ValueError, match="episode_start"):
        pol.predict(obs, episode_start=np.array([True, False]))
    with pytest.raises(ValueError, match="shape"):
        pol.predict(np.zeros((3, 4)))


def test_the_lqr_design_is_a_stabilising_controller_of_its_model():
    model = station_model()
    k, ad, bd = lqr_design(model, 0.1, LQRWeights())
    assert k.shape == (6, N_LQR)
    closed = ad - bd @ k
    assert np.max(np.abs(np.linalg.eigvals(closed))) < 1.0
    # each axis pushes back against its own error: X on x, Y on y, Z on z, K on roll, M on pitch
    for i, j in ((0, 3), (1, 4), (2, 5), (3, 6), (4, 7)):
        assert k[i, j] > 0
    # the open loop is not stable (the free AUH drifts: position and its integral are pure integrators)
    assert np.max(np.abs(np.linalg.eigvals(ad))) >= 1.0 - 1e-12


def test_the_station_model_has_the_disc_s_large_heave_added_mass():
    m = station_model().mass
    assert m[0, 0] > 122.6 and m[2, 2] > 2 * m[0, 0]  # a disc: heave added mass ≫ surge


def test_the_ship_reference_trusts_a_fresh_sample_and_ignores_a_stale_one():
    obs = np.zeros((2, N_BASE_OBS + 7))
    obs[:, O_SHIP_ATT:O_SHIP_ATT + 2] = [0.05, -0.02]
    obs[:, O_SHIP_RATES:O_SHIP_RATES + 3] = [0.1, 0.0, 0.0]
    obs[:, O_HEAVE] = 0.2
    obs[:, O_STATION_VEL:O_STATION_VEL + 3] = [0.0, 0.1, -0.3]
    obs[:, O_SHIP_AGE] = [0.1, 5.0]
    ref = ship_reference(obs, 0.6)
    w = 1.0 - 0.1 / 0.6
    np.testing.assert_allclose(ref.attitude[0], w * np.array([0.05, -0.02]) + w * np.array([0.1, 0.0]) * 0.1)
    np.testing.assert_allclose(ref.heave[0], w * 0.2 + w * -0.3 * 0.1)
    assert np.all(ref.attitude[1] == 0) and ref.heave[1] == 0 and np.all(ref.velocity[1] == 0)


def test_the_baselines_refuse_thruster_actions_and_random_is_seeded():
    env = gym.make(CALM, overrides={"action_mode": "thrusters"})
    with pytest.raises(ValueError, match="action_mode"):
        PIDPolicy(EnvFacts.of(env))
    with pytest.raises(ValueError, match="action_mode"):
        LQRPolicy(EnvFacts.of(env))
    a = RandomPolicy(seed=3).predict(np.zeros((2, 35)))[0]
    b = RandomPolicy(seed=3).predict(np.zeros((2, 35)))[0]
    np.testing.assert_array_equal(a, b)
