"""What the vehicle learns of the ship, and the success rule relative to it.

- An AUH moved exactly with the ship (at the station point, with the ship's attitude and rates) holds the station
  by the rule, while the ship's own roll rate exceeds the rate tolerance: the rule is relative to the ship.
- The ship MRU's samples are the ship's true motion when ideal: over the optical link one control step late near
  the station, over the acoustic link seconds late far out; switched off, the block reads nothing.
- The DVL's mode follows the geometry, and its water-track reference is linear wave theory's orbital velocity
  (its truths: the surface's vertical velocity is ∂η/∂t, the seabed's is zero, deep water is the long-depth limit).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import gymnasium as gym
import numpy as np
import pytest

from auh_gym import kernel, sensors
from auh_gym.config import load_env_config
from auh_gym.observation import (
    N_BASE_OBS,
    O_DVL_MODE,
    O_HEAVE,
    O_SHIP_AGE,
    O_SHIP_ATT,
    O_SHIP_LINK,
    O_SHIP_RATES,
    O_STATION_ACC,
    P_SHIP,
)
from hydro.sim import kernel as V
from hydro.sim.kinematics import euler_to_quaternion
from tests.auh_gym.conftest import KEEP, RECOVERY

BEAM = {"hs_m": 1.0, "tp_s": 6.0, "heading_deg": 90.0, "current_speed_m_s": 0.0}


def _ship_now(eng, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The ship's motion (6,) and velocity (6,) at time t, by the RAO superposition of env 0's sea."""
    s, e = eng.state, eng.arrays
    c0, c1 = s.active[0]
    c = np.arange(c0, c1)
    wave = s.amp[0, c] * np.exp(1j * (eng.omega[c] * t + e.phase[0, c]))  # the incident wave at the origin
    z = wave @ e.xi_ship[c]
    return z.real, (1j * eng.omega[c] * wave @ e.xi_ship[c]).real


def test_an_auh_moving_exactly_with_the_ship_holds_the_station_though_the_ship_rolls():
    env = gym.make(KEEP, overrides={"success": {"terminate": True}})
    env.reset(seed=3, options=BEAM)
    eng = env.unwrapped.engine
    m, s, e = eng.model, eng.state, eng.arrays
    st = np.asarray(eng.cfg.station_m)
    obs, terms = np.zeros((1, eng.n_obs)), np.zeros((1, 7))
    pw, r = np.zeros(kernel.POST_WORK), np.zeros((3, 3))
    ship_rates, codes = [], []
    dt = eng.cfg.ctrl_dt_s
    for k in range(1, 121):
        t = 50.0 + k * dt
        ship, shipv = _ship_now(eng, t)
        rot, w = ship[3:], shipv[3:]
        y = s.y[0]
        y[:] = 0.0
        y[0:3] = st + ship[:3] + np.cross(rot, st)  # the station point, riding on the ship
        y[3:7] = euler_to_quaternion(rot)
        y[19:22] = shipv[:3] + np.cross(w, st)  # its velocity (ship axes), and the ship's angular velocity
        y[22:25] = w
        s.t[0] = t
        e.track[0, 3] = V.RESYNC_STEPS - 1  # the kernel's ship motion computed afresh at t
        codes.append(kernel._post(m, s, e, 0, False, obs[0], terms[0], pw, r))
        ship_rates.append(np.degrees(np.linalg.norm(w)))
        assert terms[0, 2] == pytest.approx(0.0, abs=0.01)  # no motion relative to the station and the ship
    tol = eng.cfg.success.rate_tol_deg_s
    assert max(ship_rates) > 2 * tol  # the ship rolls faster than the rule allows the AUH relative to it
    hold = int(round(eng.cfg.success.hold_s / dt))
    assert codes[:hold - 1] == [kernel.RUNNING] * (hold - 1) and codes[hold - 1] == kernel.SUCCESS


def test_an_ideal_optical_link_gives_the_true_ship_motion_one_step_late():
    env = gym.make(KEEP, overrides={"sensors": "ideal", "privileged": True})
    obs, _ = env.reset(seed=1, options={**BEAM, "start_m": (3.0, -3.0, -2.0)})
    j = N_BASE_OBS + 7 + P_SHIP
    prev = None
    for _ in range(30):
        obs, *_ = env.step(np.zeros(7, np.float32))
        if prev is not None:
            assert obs[O_SHIP_LINK] == 1.0
            assert obs[O_SHIP_AGE] == pytest.approx(0.1, abs=1e-6)
            np.testing.assert_allclose(obs[O_SHIP_ATT:O_SHIP_ATT + 2], prev[:2], atol=1e-6)
            np.testing.assert_allclose(obs[O_SHIP_RATES:O_SHIP_RATES + 3], prev[2:5], atol=1e-6)
        prev = obs[j:j + 5].copy()
    assert np.abs(obs[O_SHIP_ATT]) > 1e-3  # the beam sea rolls the ship


def test_far_out_only_the_acoustic_link_reaches_late_and_slow():
    env = gym.make(RECOVERY, overrides={"sensors": "ideal"})
    cfg = env.unwrapped.engine.cfg.sensors
    obs, _ = env.reset(seed=0, options=BEAM)
    assert obs[O_SHIP_AGE] >= 1e4 - 1e-3  # nothing yet at launch
    ages, links = [], []
    for _ in range(80):
        obs, *_ = env.step(np.zeros(7, np.float32))
        ages.append(float(obs[O_SHIP_AGE]))
        links.append(float(obs[O_SHIP_LINK]))
    got = [a for a in ages if a < 1e3]
    assert got and set(links) == {0.0}
    slant = 10.0  # the start is ≥ 12 m from the station, ~10 m and more from the transceiver
    assert min(got) >= slant / cfg.usbl.sound_speed_m_s + cfg.ship_mru.acoustic_latency_s - 0.1
    assert max(got) <= cfg.ship_mru.acoustic_period_s + 1.0


def test_a_switched_off_ship_mru_reads_nothing():
    env = gym.make(KEEP, overrides={"sensors": {"preset": "typical", "ship_mru": {"enabled": False}}})
    obs, _ = env.reset(seed=0, options=BEAM)
    for _ in range(20):
        obs, *_ = env.step(np.zeros(7, np.float32))
    assert np.all(obs[O_SHIP_ATT:O_STATION_ACC + 3] == 0.0) and obs[O_SHIP_AGE] >= 1e4 - 1e-3
    assert obs[O_HEAVE] == 0.0


def test_the_dvl_hull_tracks_under_the_ship_and_water_tracks_far_out():
    keep = gym.make(KEEP, overrides={"sensors": "ideal"})  # no dropout of the first sample
    obs, _ = keep.reset(seed=0, options={"start_m": (3.0, -2.4, -2.0)})
    np.testing.assert_array_equal(obs[O_DVL_MODE:O_DVL_MODE + 3], [0, 0, 1])  # hull track below the bilge
    far = gym.make(RECOVERY, overrides={"sensors": "ideal"})
    obs, _ = far.reset(seed=0)
    np.testing.assert_array_equal(obs[O_DVL_MODE:O_DVL_MODE + 3], [0, 1, 0])  # deep water: water track


def _sp(**dvl: object) -> np.ndarray:
    return sensors.pack_params(load_env_config("configs/env/recovery.yaml", {"sensors": {"dvl": dvl}}).sensors)


def test_the_dvl_mode_follows_the_geometry():
    sp = _sp()
    hull = dict(ship_half_length_m=10.0, ship_half_beam_m=2.0, ship_draft_m=0.85)
    at = np.array([3.0, -2.4, -2.0])
    assert sensors.dvl_mode(sp, at, math.inf, **hull) == sensors.DVL_HULL
    assert sensors.dvl_mode(sp, np.array([3.0, -6.0, -2.0]), math.inf, **hull) == sensors.DVL_WATER  # beams miss
    assert sensors.dvl_mode(sp, at, 50.0, **hull) == sensors.DVL_BOTTOM  # 48 m above a seabed in range
    assert sensors.dvl_mode(sp, at, 500.0, **hull) == sensors.DVL_HULL
    assert sensors.dvl_mode(_sp(hull_track=False), at, math.inf, **hull) == sensors.DVL_WATER


class _Sea(NamedTuple):
    depth: float
    k: np.ndarray
    omega: np.ndarray
    cos_b: np.ndarray
    sin_b: np.ndarray


class _Waves(NamedTuple):
    amp: np.ndarray
    phasor: np.ndarray


def _orbital(depth: float, k: float, theta: float, z: float) -> np.ndarray:
    omega = math.sqrt(9.81 * k * (math.tanh(k * depth) if math.isfinite(depth) else 1.0))
    m = _Sea(depth, np.array([k]), np.array([omega]), np.array([0.6]), np.array([0.8]))
    s = _Waves(np.array([[0.5]]), np.array([[0.5 * complex(math.cos(theta), math.sin(theta))]]))
    out = np.zeros(3)
    sensors.orbital_velocity(m, s, 0, 0, 1, 1.0, z, out)
    return out, omega


def test_the_orbital_velocity_keeps_linear_wave_theory_s_truths():
    # at the surface of deep water the vertical velocity is ∂η/∂t of η = a cos θ, θ = ωt + …: −a ω sin θ
    theta = 0.7
    v, omega = _orbital(math.inf, 0.3, theta, 0.0)
    assert v[2] == pytest.approx(-0.5 * omega * math.sin(theta), rel=1e-12)
    assert math.hypot(v[0], v[1]) == pytest.approx(0.5 * omega * math.cos(theta), rel=1e-12)
    assert v[1] / v[0] == pytest.approx(0.8 / 0.6)  # along the heading
    # decay e^{kz} with depth
    deep, _ = _orbital(math.inf, 0.3, theta, -4.0)
    assert deep[2] / v[2] == pytest.approx(math.exp(-1.2), rel=1e-12)
    # finite depth: no flow through the seabed, and the deep-water limit when kh is large
    bed, _ = _orbital(20.0, 0.3, theta, -20.0)
    assert bed[2] == pytest.approx(0.0, abs=1e-12) and abs(bed[0]) > 0.0
    long, _ = _orbital(200.0, 0.3, theta, -4.0)
    np.testing.assert_allclose(long, deep, rtol=1e-9)
