"""The slow layer's mean drift load: the ship's share of the database's mean second-order loads (hydro.sim.meandrift).

Checked by routes that do not go through the kernel: the database's own drift forms with the AUH on its RAO
(:func:`hydro.freq.drift.auh_drift`), and Newton's second law on the slow layer.
"""

import math

import numpy as np
import pytest

from hydro.constants import wavenumber
from hydro.freq.drift import auh_drift
from hydro.sea.synthesis import SeaState
from hydro.sim import kernel as K
from hydro.sim import model as SM
from hydro.sim.config import DampingConfig, SimConfig, TableConfig
from hydro.sim.kinematics import rotation_matrix
from hydro.sim.table import drift_damping

BOX = TableConfig(half_width_m=2.0, spacing_m=1.0, half_height_m=0.5, spacing_z_m=0.5)


def _regular(w, h, a):
    return SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([a]),
                    phase=np.array([0.3]), heading=np.array([h]))


def _ship_share(db, cfg, pos, w, h):
    """The database's mean drift load on the free AUH at pos, less the AUH alone's (per m²), no yaw moment."""
    dmp = drift_damping(cfg)
    near = auh_drift(db, pos, [w], h, damping=dmp, model="near").earth[0]
    alone = auh_drift(db, pos, [w], h, damping=dmp, model="alone").earth[0]
    out = db.blend_weight(pos[0], pos[1]) * (near - alone)
    out[5] = 0.0
    return out


@pytest.mark.parametrize("pos, omega, heading_deg", [((3.0, -3.0, -2.0), 1.6, 0.0), ((3.0, -3.0, -1.5), 2.4, 90.0)])
def test_the_mean_drift_load_is_the_databases_ship_share_at_the_auhs_position(default_db, pos, omega, heading_deg):
    """In a regular wave the Newman sum's load is a²·T: at a table node and one of the multibody's frequencies, T
    is the database's (the free AUH near the hull minus alone), within single precision; at −1.5 m by the waves'
    decay f(z)² from the multibody's −2 m layer."""
    cfg = SimConfig(table=BOX)
    h, a = math.radians(heading_deg), 0.2
    sea = _regular(omega, h, a)
    model = SM.build_model(default_db, cfg, sea, pos)
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], np.array([pos]))
    K.advance(model, s, np.zeros((1, K.N_COMMANDS)), 1, 0, np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1)), 0)
    p = s.phasor[0, 0]
    got = np.real(s.dr[0, :, 0] * p * np.conj(p))  # Re(D P̄) of one component: what the kernel applies
    if pos[2] == -2.0:
        want = _ship_share(default_db, cfg, pos, omega, h) * a * a
    else:  # the multibody grid has one depth layer: its load carried by f(z)²
        k = wavenumber(omega)
        want = _ship_share(default_db, cfg, (pos[0], pos[1], -2.0), omega, h) * a * a * math.exp(2 * k * (pos[2] + 2.0))
    assert np.abs(want).max() > 1e-3  # a real load (N) beside the hull
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-6 * np.abs(want).max())
    # far from the hull the ship's share is nothing
    far = SM.build_model(default_db, cfg, sea, (0.0, -25.0, -2.0))
    assert not far.drift.any()


def test_the_slow_layer_accelerates_under_the_mean_drift_load(default_db):
    """Newton: the same free AUH with and without the drift load; over 20 s the slow velocities part by
    (M_RB + A∞)⁻¹ F t (the load's mean F, ship axes; drag and damping off, the attitude held upright)."""
    cfg = SimConfig(table=BOX, damping=DampingConfig(quadratic=(0.0,) * 6))
    pos, w, h, a = (3.0, -3.0, -2.0), 1.6, 0.0, 0.3
    sea = _regular(w, h, a)
    model = SM.build_model(default_db, cfg, sea, pos)
    without = model._replace(drift=np.zeros_like(model.drift))
    vel = []
    for m in (model, without):
        s = SM.initial_state(m, sea.amplitude[None], sea.phase[None], np.array([pos]))
        for _ in range(20):  # 1 s at a time, the attitude held (the drift's roll moment would tilt it)
            K.advance(m, s, np.zeros((1, K.N_COMMANDS)), round(1.0 / m.sim_dt), 0, np.zeros((1, 1, K.N_POSE)),
                      np.zeros((1, 1)), 0)
            assert s.status[0] == K.STATUS_OK
            s.y[0, 3:7] = (1.0, 0.0, 0.0, 0.0)
            s.y[0, 10:13] = 0.0
        vel.append(rotation_matrix(s.y[0, 3:7]) @ s.y[0, 7:10])
        if m is model:
            dr, ainf = s.dr[0, :, 0].copy(), s.ainf[0].copy()
    force = dr * a * a  # Re(D P̄) of one component: a² T
    mass = model.mass_rb[:3, :3] + ainf[:3, :3]
    want = np.linalg.solve(mass, force[:3]) * 20.0
    got = vel[0] - vel[1]
    assert np.abs(want).max() > 1e-4  # m/s: measurable
    np.testing.assert_allclose(got, want, rtol=0.03, atol=0.03 * np.abs(want).max())
