"""The linearised manoeuvring model against its truths: a body of revolution's symmetries, the restoring and
resonance of the submerged disc, the configured roll damping as a fraction of critical, and clear refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hydro.bem.database import HydroDatabase
from hydro.sim.config import load_sim_config
from hydro.sim.linear import manoeuvring_model

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def model():
    sim = load_sim_config(ROOT / "configs/sim/default.yaml")
    db = HydroDatabase(ROOT / sim.database)
    return manoeuvring_model(db, sim, (3.0, -12.0, -2.0)), db, sim


def test_a_body_of_revolution_far_from_the_ship_has_its_symmetric_matrices(model):
    lm, _, _ = model
    m = lm.mass
    assert m[0, 0] == pytest.approx(m[1, 1], rel=2e-3) and m[3, 3] == pytest.approx(m[4, 4], rel=2e-3)
    assert m[0, 4] == pytest.approx(-m[1, 3], rel=2e-2)  # surge–pitch and sway–roll couple with opposite signs
    np.testing.assert_allclose(m, m.T, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(m) > 0) and np.all(np.linalg.eigvalsh(lm.damping) >= 0)


def test_restoring_is_the_buoyancy_above_the_cg_and_the_resonance_follows(model):
    lm, db, _ = model
    w = db.cfg.water
    k = w.rho_kg_m3 * w.g_m_s2 * db.auh.volume * db.auh.bg
    np.testing.assert_allclose(np.diag(lm.stiffness), [0, 0, 0, k, k, 0])
    a, _ = lm.state_space()
    lam = np.linalg.eigvals(a)
    osc = lam[np.abs(lam.imag) > 0.5]
    wn = np.abs(osc)  # undamped natural frequency of each oscillatory pole pair
    np.testing.assert_allclose(np.sort(wn), np.repeat(lm.natural_frequencies(), 2), rtol=2e-2)


def test_roll_and_pitch_are_damped_at_the_configured_fraction_of_critical(model):
    lm, _, sim = model
    a, _ = lm.state_space()
    lam = np.linalg.eigvals(a)
    osc = lam[np.abs(lam.imag) > 0.5]
    zeta = -osc.real / np.abs(osc)
    # the ratio is set at the roll resonance's added mass; the model's added mass is the low-frequency one, and the
    # linearised yaw-free quadratic drag adds none in roll and pitch
    np.testing.assert_allclose(zeta, sim.damping.roll_pitch_damping_ratio, rtol=0.05)


def test_bad_points_and_speeds_are_refused(model):
    _, db, sim = model
    with pytest.raises(ValueError, match="position_s"):
        manoeuvring_model(db, sim, (1.0, 2.0))
    with pytest.raises(ValueError, match="speed_m_s"):
        manoeuvring_model(db, sim, (3.0, -12.0, -2.0), speed_m_s=-1.0)
