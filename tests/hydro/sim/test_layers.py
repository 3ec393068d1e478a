"""How the two layers share the motion (hydro.sim): the seakeeping reference and the hand-over, checked on truths.

- a vehicle shaken at the wave frequency by its own thrust (what a controller answering the waves does) keeps its
  seakeeping layer at zero mean: the linear layer sees linear loads only; with the loads taken along the shaken
  slow position and nothing handed over, the same run drifts it by metres within a minute;
- the seakeeping reference is the slow position itself while the vehicle moves at constant velocity;
- the hand-over moves the seakeeping layer's low-frequency motion to the manoeuvring layer and keeps the total.
"""

import math

import numpy as np
import pytest

from hydro.constants import wavenumber
from hydro.sea.synthesis import SeaState
from hydro.sim import kernel as K
from hydro.sim import model as SM
from hydro.sim.config import DampingConfig, SimConfig, TableConfig

BESIDE = (3.0, -2.6, -2.2)
BOX = TableConfig(half_width_m=2.0, spacing_m=1.0, half_height_m=1.0, spacing_z_m=0.5)


def _regular(w, h, a, phase=0.3):
    return SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([a]),
                    phase=np.array([phase]), heading=np.array([h]))


def _shaken(default_db, **cfg_kw):
    """300 s beside the hull in a 0.3 m, 1.2 rad/s following wave, the four thrusters vectored up and pushing
    15 sin(ωt) N each (±60 N of heave at the wave's frequency): the seakeeping layer's translation every 0.1 s."""
    w = 1.2
    sea = _regular(w, 0.0, 0.3)
    model = SM.build_model(default_db, SimConfig(table=BOX, **cfg_kw), sea, BESIDE)
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], np.asarray(BESIDE)[None])
    cmd = np.zeros((1, K.N_COMMANDS))
    cmd[0, 4:8] = math.pi / 2
    rec, eta = np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    xi = []
    for _ in range(3000):
        cmd[0, :4] = 15.0 * math.sin(w * s.t[0])
        K.advance(model, s, cmd, round(0.1 / model.sim_dt), 0, rec, eta, 0)
        if s.status[0] != K.STATUS_OK:
            break
        xi.append(s.y[0, 13:16].copy())
    return np.array(xi), s


def test_a_vehicle_shaken_at_the_wave_frequency_keeps_its_seakeeping_layer_at_zero_mean(default_db):
    xi, s = _shaken(default_db)
    assert s.status[0] == K.STATUS_OK
    x_bar, x_s = s.y[0, :3], s.y[0, K.XS:K.XS + 3]
    assert np.abs(xi[-500:].mean(axis=0)).max() < 0.05  # the last 50 s: no drift
    assert np.abs(xi).max() < 0.4  # the wave's own motion, ~0.3 m
    assert np.linalg.norm(x_bar - np.asarray(BESIDE)) < 1.0  # the slow layer stays too
    assert np.linalg.norm(x_s - x_bar) < 0.25  # x̄ itself shakes by ~0.1 m


def test_the_same_vehicle_drifts_when_loads_follow_the_shaken_slow_position_and_nothing_is_handed_on(default_db):
    """The failure the reference and the hand-over remove (a bandwidth of 2 rad/s: x_s is x̄ at 1.2 rad/s)."""
    xi, _ = _shaken(default_db, handover_rad_s=0.0, reference_rad_s=2.0)
    assert np.abs(xi).max() > 1.0  # (drag on the drifting layer's low-frequency velocity may push it off the table)


def test_the_seakeeping_reference_is_the_slow_position_at_constant_velocity(default_db):
    """Calm water, no drag: 60 s at 0.3 m/s, 29° off the ship's axis (a pure surge: no Munk moment, a constant
    velocity); x_s = x̄ throughout, to rounding."""
    sea = _regular(1.0, 0.0, 0.0)
    pos = np.array([0.0, -25.0, -3.0])
    cfg = SimConfig(damping=DampingConfig(quadratic=(0.0,) * 6, roll_pitch_damping_ratio=0.1),
                    table=TableConfig(half_width_m=20.0, spacing_m=5.0, half_height_m=1.0, spacing_z_m=1.0))
    model = SM.build_model(default_db, cfg, sea, pos, alone=True)
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], pos[None], euler0=np.array([0.0, 0.0, 0.5]),
                         nu0=np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]))
    rec, eta = np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    for _ in range(60):
        K.advance(model, s, np.zeros((1, K.N_COMMANDS)), round(1.0 / model.sim_dt), 0, rec, eta, 0)
        assert np.abs(s.y[0, K.XS:K.XS + 3] - s.y[0, :3]).max() < 1e-9
    assert np.linalg.norm(s.y[0, :2] - pos[:2]) == pytest.approx(18.0, rel=1e-3)


def test_the_hand_over_empties_the_seakeeping_layer_and_keeps_the_total_position(default_db):
    """Calm water, the AUH alone, started with 0.2 m of wave-frequency surge and −0.15 m of heave and at rest: after
    600 s the seakeeping layer holds under 2 % of it, the slow layer the rest; the total moved by under 10 % of it
    (the radiation memory's reaction to the hand-over's slow acceleration is all that acts on the total)."""
    sea = _regular(1.0, 0.0, 0.0)
    pos = np.array([0.0, -25.0, -3.0])
    model = SM.build_model(default_db, SimConfig(table=BOX), sea, pos, alone=True)
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], pos[None])
    offset = np.array([0.2, 0.0, -0.15])
    s.y[0, 13:16] = offset
    s.y[0, K.HL:K.HL + 3] = offset  # the low-pass starts on it
    total0 = s.y[0, :3] + s.y[0, 13:16]
    rec, eta = np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    K.advance(model, s, np.zeros((1, K.N_COMMANDS)), round(600.0 / model.sim_dt), 0, rec, eta, 0)
    assert s.status[0] == K.STATUS_OK
    y = s.y[0]
    assert np.abs(y[13:16]).max() < 0.02 * 0.2
    np.testing.assert_allclose(y[:3] - pos, offset, atol=0.1 * 0.2)
    assert np.abs(y[:3] + y[13:16] - total0).max() < 0.1 * 0.2
