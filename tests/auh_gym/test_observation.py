"""The one observation specification (auh_gym.observation): the kernel writes where it says, the spaces, the
documentation and the navigation filter take it from there."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from agents import navigation
from auh_gym import observation as O
from auh_gym.envs import recovery

from .conftest import RECOVERY, privileged_pd


@pytest.fixture(scope="module")
def ideal_run():
    """Observations of an ideal-sensor, privileged episode under a PD controller: (obs per step, n_act)."""
    env = gym.make(RECOVERY, overrides={"privileged": True, "sensors": "ideal",
                                        "start": {"range_m": [3.0, 3.0], "speed_m_s": [0.2, 0.2]}})
    obs, _ = env.reset(seed=3)
    out = [obs]
    for _ in range(40):
        obs, *_ = env.step(privileged_pd(obs))
        out.append(obs)
    env.close()
    return np.array(out), 7


def test_the_blocks_tile_the_vector():
    assert O.N_BASE_OBS == sum(b.size for b in O.BASE) == 33 and O.N_PRIV_OBS == 23
    starts = list(O.START.values())
    assert starts == sorted(starts) and starts[0] == 0
    assert (O.O_COS, O.O_SIN, O.O_ROLL, O.O_PITCH) == (O.O_HEADING, O.O_HEADING + 1, O.START["attitude"],
                                                       O.START["attitude"] + 1)


def test_the_kernel_writes_each_block_where_the_spec_puts_it(ideal_run):
    """With ideal sensors the measured blocks equal the privileged truth of the same quantity."""
    obs, n_act = ideal_run
    j = O.N_BASE_OBS + n_act
    true_att = obs[:, j + O.P_ATTITUDE:j + O.P_ATTITUDE + 3]
    true_nu = obs[:, j + O.P_BODY_VELOCITY:j + O.P_BODY_VELOCITY + 6]
    assert np.allclose(obs[:, O.O_COS] ** 2 + obs[:, O.O_SIN] ** 2, 1.0, atol=1e-5)
    yaw = np.arctan2(obs[:, O.O_SIN], obs[:, O.O_COS])
    assert np.allclose(np.angle(np.exp(1j * (yaw - true_att[:, 2]))), 0.0, atol=0.02)
    assert np.allclose(obs[:, O.O_ROLL:O.O_PITCH + 1], true_att[:, :2], atol=0.02)
    assert np.allclose(obs[:, O.O_RATES:O.O_RATES + 3], true_nu[:, 3:], atol=0.02)
    assert np.all(np.abs(obs[:, O.O_ENGINE]) <= 1.0) and np.all(obs[:, O.O_AGE] >= 0.0)
    rel_z = obs[:, j + O.P_POSITION + 2]  # CG − station point (−2 m, moving with the ship's small motion)
    assert np.allclose(obs[:, O.O_DEPTH], 2.0 - rel_z, atol=0.3)
    # the ship MRU: a fresh sample (optical, near the station) is the ship's true attitude, rates and the station's
    # acceleration of a step before
    true_ship = obs[:, j + O.P_SHIP:j + O.P_SHIP + 8]
    fresh = obs[:, O.O_SHIP_AGE] <= 0.11
    assert fresh.sum() > 20 and np.all(obs[fresh, O.O_SHIP_LINK] == 1.0)
    assert np.allclose(obs[fresh, O.O_SHIP_ATT:O.O_SHIP_ATT + 2], true_ship[fresh, :2], atol=0.01)
    assert np.allclose(obs[fresh, O.O_SHIP_RATES:O.O_SHIP_RATES + 3], true_ship[fresh, 2:5], atol=0.02)
    assert np.allclose(obs[fresh, O.O_STATION_ACC:O.O_STATION_ACC + 3], true_ship[fresh, 5:8], atol=0.1)
    mode = obs[:, O.O_DVL_MODE:O.O_DVL_MODE + 3]
    assert np.all(mode.sum(axis=1) <= 1.0) and np.all((mode == 0.0) | (mode == 1.0))


def test_the_spaces_take_their_bounds_from_the_spec():
    env = gym.make(RECOVERY, overrides={"privileged": True})
    lo, hi = env.observation_space.low, env.observation_space.high
    for b in O.BASE:
        s = O.START[b.name]
        assert np.allclose(lo[s:s + b.size], np.float32(b.lo)) and np.allclose(hi[s:s + b.size], np.float32(b.hi))
    j = O.N_BASE_OBS + env.action_space.shape[0]
    assert np.all(lo[O.N_BASE_OBS:j] == -1.0) and hi.shape == (j + O.N_PRIV_OBS,)
    p = j + O.P_ATTITUDE
    assert np.allclose(hi[p:p + 3], np.float32(math.pi))
    env.close()


def test_the_documentation_table_is_the_spec():
    doc = recovery.__doc__ or ""
    for b in (*O.BASE, *O.PRIVILEGED):
        assert f"| {b.what} | {b.frame} | {b.unit} |" in doc
    assert f"of {O.N_BASE_OBS} + n_actions (+ {O.N_PRIV_OBS} privileged)" in doc
    assert O.table() in (Path(__file__).resolve().parents[2] / "docs" / "environments.md").read_text()


def test_the_navigation_filter_reads_the_specs_indices():
    assert (navigation.O_TARGET, navigation.O_DVL, navigation.O_RATES) == (O.O_TARGET, O.O_DVL, O.O_RATES)
