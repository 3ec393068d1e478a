"""The two-layer model's manoeuvring side and plumbing (hydro.sim): decay, energy, actuators, table edges, bad input.

The seakeeping truths (RAO, spin, Munk, energy, Stokes drift) are in test_model.py, the numpy twin in
test_reference.py.
"""

import math

import numpy as np
import pytest

from hydro.constants import wavenumber
from hydro.sea.synthesis import SeaState, synthesise
from hydro.sim import kernel as K
from hydro.sim import kinematics as kin
from hydro.sim import lookup, table
from hydro.sim import model as SM
from hydro.sim.config import DampingConfig, SimConfig, TableConfig
from hydro.sim.lookup import invert6
from tests.hydro.decay import decay_period_and_ratio, roll_natural_frequency

SMALL = TableConfig(half_width_m=1.0, spacing_m=1.0, half_height_m=0.5, spacing_z_m=0.5)


def _regular(w, h, a, phase=0.3):
    return SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([a]),
                    phase=np.array([phase]), heading=np.array([h]))


def _calm():
    return _regular(1.0, 0.0, 0.0)


def _table_load(model, p):
    """The wave load per component the kernel interpolates at p (its refresh), relative to the incident wave there."""
    nc = len(model.omega)
    s = SM.blank_state(model, np.ones((1, nc)), np.zeros((1, nc)), np.asarray(p, dtype=float)[None])
    assert lookup.refresh(model, s, 0, np.asarray(p, dtype=float), np.empty((2, nc), dtype=complex),
                          np.empty((8, 12 * nc)), np.empty((6, 12)))
    return s.xt[0].T


def _run(model, sea, start, duration, *, cmd=None, record_dt=None, **kw):
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], np.asarray(start, dtype=float)[None], **kw)
    c = np.zeros(K.N_COMMANDS) if cmd is None else np.asarray(cmd, dtype=float)
    return SM.run(model, s, c, duration, model.sim_dt if record_dt is None else record_dt)[0]


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_roll_free_decay_matches_the_database(default_db, zeta):
    pos = (10.0, -30.0, -2.0)
    cfg = SimConfig(damping=DampingConfig(quadratic=(0.0,) * 6, roll_pitch_damping_ratio=zeta), table=SMALL,
                    sim_dt_s=0.01, ctrl_dt_s=0.01)
    model = SM.build_model(default_db, cfg, _calm(), pos, alone=True)
    res = _run(model, _calm(), pos, 60.0, record_dt=0.01, euler0=np.array([math.radians(5.0), 0.0, 0.0]))
    period, ratio = decay_period_and_ratio(res.t_s, res.pose[:, 3])
    wn = roll_natural_frequency(default_db, pos)
    assert period == pytest.approx(2 * math.pi / wn, rel=0.005)
    assert ratio == pytest.approx(zeta, abs=0.002)
    assert np.abs(res.pose[:, 3]).max() <= math.radians(5.0) * (1 + 1e-6)


def _energy(model, pose, nu):
    """½ νᵀ (M_RB + A∞) ν + ρgV·BG (1 − cos tilt), ν the body-frame velocities (calm water: the slow layer's).

    Far from the hull the upright A∞ is the body-fixed added mass of the body of revolution at any attitude."""
    rot = kin.rotation_matrix(kin.euler_to_quaternion(pose[3:]))
    ainf = np.einsum("ijkde->de", model.a_inf) / np.prod(model.a_inf.shape[:3])
    return 0.5 * nu @ (model.mass_rb + ainf) @ nu + model.phys[0] * model.phys[2] * (1.0 - rot[2, 2])


def test_energy_does_not_grow_in_calm_water_with_damping(default_db):
    # the table covers the seakeeping reference too, which runs ahead of x̄ while it slows down
    cfg = SimConfig(table=TableConfig(half_width_m=6.0, spacing_m=2.0, half_height_m=1.5, spacing_z_m=0.5))
    pos = (0.0, -25.0, -3.0)
    model = SM.build_model(default_db, cfg, _calm(), pos, alone=True)
    res = _run(model, _calm(), pos, 40.0, record_dt=0.1, euler0=np.radians([8.0, -4.0, 0.0]),
               nu0=np.array([0.1, -0.1, 0.05, 0.0, 0.0, 0.2]))
    assert res.status == K.STATUS_OK
    e = np.array([_energy(model, p, n) for p, n in zip(res.pose, res.nu, strict=True)])
    assert np.all(np.diff(e) <= 1e-9 * e[0])
    assert e[-1] < 0.1 * e[0]


def test_thrusters_lag_saturate_and_push(default_db):
    """Thrust follows the command with the configured lag, is clipped at the limit, and a small surge thrust
    settles at the speed where quadratic drag balances it, (4 T cos 45°) = B_q u², with no sway or yaw."""
    cfg = SimConfig(table=TableConfig(half_width_m=0.0, half_height_m=0.0))
    pos = (0.0, -30.0, -2.0)
    model = SM.build_model(default_db, cfg, _calm(), pos, alone=True)
    tmax = cfg.thrusters[0].max_thrust_n
    surge = np.array([-1.0, -1.0, 1.0, 1.0])  # tangential thrusters at 45°, 135°, 225°, 315° → all push +x
    cmd = np.zeros(K.N_COMMANDS)
    cmd[:4] = 1e4 * surge
    s = SM.initial_state(model, np.zeros((1, 1)), np.zeros((1, 1)), np.array([pos]))
    SM.run(model, s, cmd, 0.2, model.sim_dt)  # one time constant
    assert s.act[0, :4] == pytest.approx(tmax * (1 - math.exp(-1.0)) * surge, rel=1e-9)
    SM.run(model, s, cmd, 4.0, model.sim_dt)
    assert s.act[0, :4] == pytest.approx(tmax * surge, rel=1e-8)
    # slowly: faster than ~0.4 m/s the disc's Munk moment (A33 − A11) u w overcomes its pitch restoring
    thrust = 4.0
    cmd[:4] = thrust * surge
    s = SM.initial_state(model, np.zeros((1, 1)), np.zeros((1, 1)), np.array([pos]))
    res = SM.run(model, s, cmd, 60.0, 0.1)[0]
    u = res.nu[-1, 0]
    assert u == pytest.approx(math.sqrt(4 * thrust * math.cos(math.pi / 4) / cfg.damping.quadratic[0]), rel=0.01)
    assert abs(res.nu[-1, 1]) < 1e-6 * u and abs(res.pose[-1, 5]) < 1e-6


def test_buoyancy_engines_are_rate_limited_and_trim(default_db):
    """Pumping fore +, aft − beyond the 10 ml/s limit: the volumes ramp at the limit, saturate at ±500 ml, and
    the AUH trims to the pitch where buoyancy restoring balances the engines' moment."""
    cfg = SimConfig(table=TableConfig(half_width_m=0.0, half_height_m=0.0))
    pos = (0.0, -30.0, -3.0)
    model = SM.build_model(default_db, cfg, _calm(), pos, alone=True)
    cmd = np.zeros(K.N_COMMANDS)
    cmd[8:10] = 1.0, -1.0
    s = SM.initial_state(model, np.zeros((1, 1)), np.zeros((1, 1)), np.array([pos]))
    SM.run(model, s, cmd, 10.0, 0.1)
    assert s.act[0, 8:10] == pytest.approx([100e-6, -100e-6], rel=1e-9)
    res = SM.run(model, s, cmd, 100.0, 0.1)[0]
    assert s.act[0, 8:10] == pytest.approx([500e-6, -500e-6], rel=1e-12)
    # ρgV·BG sin θ = Σ ρgΔV x_e cos θ; the fore bladder going up pitches the bow up (θ < 0 about +y)
    vol, bg, xe = default_db.auh.volume, default_db.cfg.auh.bg_m, cfg.buoyancy_engines[0].position_m[0]
    theta = math.atan(2 * 500e-6 * xe / (vol * bg))
    assert res.pose[-1, 4] == pytest.approx(-theta, rel=1e-3)
    assert abs(res.pose[-1, 2] - pos[2]) < 1e-3  # no net lift


def test_buoyancy_and_vectored_thrust_lift(default_db):
    """+500 ml in both engines, or all four thrusters turned 90° up: the AUH rises at the speed where heave
    drag balances the lift, without turning."""
    cfg = SimConfig(table=TableConfig(half_width_m=0.0, half_height_m=0.0))
    pos = (0.0, -30.0, -5.0)
    model = SM.build_model(default_db, cfg, _calm(), pos, alone=True)
    rg = default_db.cfg.water.rho_kg_m3 * default_db.cfg.water.g_m_s2
    s = SM.initial_state(model, np.zeros((1, 1)), np.zeros((1, 1)), np.array([pos]), volume0_m3=np.array([5e-4, 5e-4]))
    res = SM.run(model, s, np.zeros(K.N_COMMANDS), 20.0, 0.1)[0]
    assert res.nu[-1, 2] == pytest.approx(math.sqrt(2 * 5e-4 * rg / cfg.damping.quadratic[2]), rel=0.01)
    cmd = np.zeros(K.N_COMMANDS)
    cmd[4:8] = math.pi / 2
    s2 = SM.initial_state(model, np.zeros((1, 1)), np.zeros((1, 1)), np.array([pos]))
    SM.run(model, s2, cmd, 5.0, 0.1)  # turn the thrusters up first, then push
    cmd[:4] = 50.0
    res2 = SM.run(model, s2, cmd, 20.0, 0.1)[0]
    assert res2.nu[-1, 2] == pytest.approx(math.sqrt(200.0 / cfg.damping.quadratic[2]), rel=0.01)
    assert abs(res2.nu[-1, 5]) < 1e-5 and abs(res2.nu[-1, 0]) < 1e-5  # the angle lag leaves ~1e-7 rad


def test_quaternion_euler_round_trip():
    rng = np.random.default_rng(0)
    e = np.stack([rng.uniform(-3, 3, 50), rng.uniform(-1.5, 1.5, 50), rng.uniform(-3, 3, 50)], axis=1)
    assert np.allclose(kin.quaternion_to_euler(kin.euler_to_quaternion(e)), e, atol=1e-12)
    q = kin.euler_to_quaternion(np.array([0.0, 0.0, 0.5]))
    assert kin.rotation_matrix(q) @ np.array([1.0, 0, 0]) == pytest.approx([math.cos(0.5), math.sin(0.5), 0.0])


def test_leaving_the_table_stops_the_simulation_with_a_status(default_db):
    cfg = SimConfig(table=TableConfig(half_width_m=1.0, spacing_m=1.0, half_height_m=0.0))
    # one depth node: the depth is free; x and y are bounded by the ±1 m box
    pos = (0.0, -30.0, -2.0)
    model = SM.build_model(default_db, cfg, _calm(), pos, alone=True)
    res = _run(model, _calm(), pos, 30.0, cmd=[-1e3, -1e3, 1e3, 1e3, 0, 0, 0, 0, 0, 0], record_dt=0.1)
    assert res.status == K.STATUS_LEFT_TABLE
    ok = np.isfinite(res.pose[:, 0])
    assert res.pose[ok, 0].max() == pytest.approx(1.0, abs=0.2)
    assert not ok[-1]


def test_bad_input_is_refused(default_db):
    pos = (3.0, -2.4, -2.0)
    model = SM.build_model(default_db, SimConfig(table=SMALL), _calm(), pos)
    s = SM.initial_state(model, np.zeros((1, 1)), np.zeros((1, 1)), np.array([pos]))
    bad = np.zeros(K.N_COMMANDS)
    bad[2] = np.nan
    with pytest.raises(ValueError, match=r"commands\[0, 2\] = nan"):
        SM.run(model, s, bad, 1.0, 0.1)
    bad[2] = np.inf
    with pytest.raises(ValueError, match="not finite"):
        SM.run(model, s, bad, 1.0, 0.1)
    with pytest.raises(ValueError, match="sim_dt_s"):
        SM.build_model(default_db, SimConfig(sim_dt_s=0.5, ctrl_dt_s=0.5, table=SMALL), _calm(), pos)
    with pytest.raises(ValueError, match="position x"):
        SM.build_model(default_db, SimConfig(table=SMALL), _calm(), (80.0, 0.0, -2.0))
    with pytest.raises(ValueError, match="above the free surface"):
        SM.build_model(default_db, SimConfig(table=SMALL), _calm(), (3.0, -2.4, -0.1))
    with pytest.raises(ValueError, match="rad/s"):
        SM.build_model(default_db, SimConfig(table=SMALL), _regular(5.0, 0.0, 0.1), pos)


@pytest.mark.parametrize("pos", [(3.0, -2.4, -2.0), (10.0, -6.5, -2.0), (0.0, -9.0, -2.5)])
def test_tabulated_load_equals_the_database_at_the_nodes(default_db, pos):
    """Near, blend and far zones: the table's wave load per component (incident-relative) equals
    HydroDatabase.coefficients' excitation + coupling · ship RAO at a node."""
    from hydro.conventions import incident_phase
    from hydro.freq.rao import ship_rao

    sea = synthesise("pm", 1.0, 6.0, seed=3, n_components=6, omega_min_rad_s=0.5, omega_max_rad_s=3.0,
                     heading=math.radians(45.0))
    model = SM.build_model(default_db, SimConfig(table=SMALL), sea, pos)
    xt = _table_load(model, pos)
    for c, (w, h) in enumerate(zip(sea.omega, sea.heading, strict=True)):
        co = default_db.coefficients(pos, float(w), float(h))
        want = (co.excitation + co.coupling @ ship_rao(default_db, float(w), float(h)))
        want = want / complex(incident_phase(float(sea.k[c]), float(h), pos[0], pos[1]))
        # the table takes the wave's depth decay f(k, z) at each component's own k, the database interpolates
        # f · envelope between its stored frequencies: both second-order accurate, up to ~1 % apart
        assert np.linalg.norm(xt[c] - want) < 1e-2 * np.linalg.norm(want)


def test_a_second_sea_reuses_the_node_table(default_db):
    pos = (3.0, -2.4, -2.0)
    seas = [synthesise("pm", 1.0, 6.0, seed=s, n_components=5, omega_min_rad_s=0.5, omega_max_rad_s=3.0)
            for s in (1, 2)]
    cfg = SimConfig(table=SMALL)
    m1 = SM.build_model(default_db, cfg, seas[1], pos)
    table._NODE_TABLES.clear()
    m2 = SM.build_model(default_db, cfg, seas[0], pos)
    m3 = SM.build_model(default_db, cfg, seas[1], pos)  # from the cached node table of seas[0]
    for name in ("env_s", "env_o", "env_inc", "a_inf", "rad"):
        assert np.array_equal(getattr(m1, name), getattr(m3, name)), name
    assert not np.array_equal(m2.env_o, m3.env_o)


def test_a_depth_layer_inside_the_hull_still_carries_the_incident_load(default_db):
    """Just under the keel the box's upper layer lies in the hull: the AUH-alone load must still be there,
    and between layers the table follows the database (the depth decay is divided out, then put back)."""
    from hydro.conventions import incident_phase
    from hydro.freq.rao import ship_rao

    pos = (0.0, 0.0, -1.5)
    sea = synthesise("pm", 1.0, 6.0, seed=5, n_components=4, omega_min_rad_s=0.8, omega_max_rad_s=3.0)
    model = SM.build_model(default_db, SimConfig(table=TableConfig(half_width_m=0.0, half_height_m=0.5)),
                                  sea, pos)
    assert np.abs(model.env_inc).min(axis=(1, 2)).min() > 0  # every layer
    p = np.array([0.0, 0.0, -1.2])  # reachable, between the z = −1.5 node and the blocked z = −1.0 layer
    xt = _table_load(model, p)
    for c, (w, h) in enumerate(zip(sea.omega, sea.heading, strict=True)):
        co = default_db.coefficients(p, float(w), float(h))
        want = (co.excitation + co.coupling @ ship_rao(default_db, float(w), float(h)))
        want = want / complex(incident_phase(float(sea.k[c]), float(h), p[0], p[1]))
        assert np.linalg.norm(xt[c] - want) < 0.03 * np.linalg.norm(want)


def test_per_simulation_parameters_match_a_model_with_those_defaults(default_db):
    """A batch whose second simulation has its own current, drag, mass matrix and damping (scenario
    randomisation) runs exactly as a lone simulation of a model built with those values."""
    cfg = SimConfig(table=TableConfig(half_width_m=0.0, half_height_m=0.0))
    pos = np.array([0.0, -30.0, -3.0])
    sea = _regular(1.2, 0.5, 0.2)
    model = SM.build_model(default_db, cfg, sea, pos, alone=True)
    cur, quad = np.array([0.2, -0.1, 0.0]), model.quad * 1.3
    mrb = model.mass_rb.copy()
    mrb[3:, 3:] *= 1.2
    lind = model.lin_damp * 0.7
    other = model._replace(current=cur, quad=quad, mass_rb=mrb, lin_damp=lind)
    cmd = np.zeros((2, K.N_COMMANDS))
    cmd[:, :4] = [3.0, -2.0, 1.0, 4.0]
    batch = SM.initial_state(model, np.repeat(sea.amplitude[None], 2, 0), np.repeat(sea.phase[None], 2, 0), pos)
    batch.cur[1], batch.quad[1], batch.mrb[1], batch.lind[1] = cur, quad, mrb, lind
    SM.settle(model, batch, [1])  # the steady start of that vehicle
    lone = SM.initial_state(other, sea.amplitude[None], sea.phase[None], pos)
    rec, eta = np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    K.advance(model, batch, cmd, 500, 0, rec, eta, 0)
    K.advance(other, lone, cmd[1:], 500, 0, rec, eta, 0)
    assert np.array_equal(batch.y[1], lone.y[0])
    assert not np.allclose(batch.y[0, :13], lone.y[0, :13], atol=1e-3)


def test_above_the_top_layer_the_coefficients_are_held_only_with_z_hold(default_db):
    """Rising above the table's top layer stops the run (left the table) unless ``z_hold`` allows it."""
    cfg = SimConfig(table=TableConfig(half_width_m=0.0, half_height_m=0.5, spacing_z_m=0.5))
    pos = np.array([0.0, -30.0, -1.6])
    model = SM.build_model(default_db, cfg, _regular(1.0, 0.0, 0.05), pos, alone=True)
    assert model.zs[-1] == pytest.approx(-1.1) and model.z_hold == model.zs[-1]
    up = np.array([3e-4, 3e-4])  # lighter by 0.6 l: rises at ~0.07 m/s

    def rise(mdl):
        s = SM.initial_state(mdl, np.array([[0.05]]), np.zeros((1, 1)), pos[None], volume0_m3=up)
        return s, SM.run(mdl, s, np.zeros(K.N_COMMANDS), 16.0, 0.1)[0]

    s, res = rise(model)
    assert res.status == K.STATUS_LEFT_TABLE
    held = model._replace(z_hold=-0.3)
    s, res = rise(held)
    assert res.status == K.STATUS_OK and res.pose[-1, 2] > -1.0


def test_active_range_covers_every_non_zero_amplitude():
    amp = np.zeros((4, 10))
    amp[0, 3:6] = 1.0
    amp[1, [2, 8]] = 0.5
    amp[3, :] = 0.1
    np.testing.assert_array_equal(SM.active_range(amp), [[3, 6], [2, 9], [0, 0], [0, 10]])


def test_the_kernel_visits_only_the_active_components_and_gets_the_same_motion(default_db):
    """A batch on a table of two headings: the silent heading's components are skipped, the result equal."""
    sea1 = synthesise("pm", 1.0, 6.0, seed=2, n_components=6, omega_min_rad_s=0.5, omega_max_rad_s=3.0)
    two = SeaState(omega=np.tile(sea1.omega, 2), k=np.tile(sea1.k, 2), amplitude=np.tile(sea1.amplitude, 2),
                   phase=np.tile(sea1.phase, 2), heading=np.repeat([0.0, np.pi / 2], 6))
    pos = np.array([3.0, -2.4, -2.0])
    model = SM.build_model(default_db, SimConfig(table=SMALL), two, pos)
    amp = np.concatenate([np.zeros(6), sea1.amplitude])[None]
    ph = np.tile(sea1.phase, 2)[None]
    s1 = SM.initial_state(model, amp, ph, pos[None])
    assert s1.active.tolist() == [[6, 12]]
    s2 = SM.initial_state(model, amp, ph, pos[None])
    s2.active[:] = (0, 12)  # every component visited (the first six with zero amplitude)
    cmd = np.array([[20.0, -10.0, 5.0, 15.0, 0.3, -0.2, 0.1, 0.0, 5e-6, -5e-6]])
    rec1, rec2, eta = np.zeros((1, 301, K.N_POSE)), np.zeros((1, 301, K.N_POSE)), np.zeros((1, 301))
    K.advance(model, s1, cmd, 300, 1, rec1, eta, 0)
    K.advance(model, s2, cmd, 300, 1, rec2, eta, 0)
    np.testing.assert_allclose(rec1, rec2, rtol=1e-10, atol=1e-12)
    assert np.abs(rec1[0, -1, :3] - pos).max() > 0.01


def test_the_kernel_inverse_matches_numpy():
    rng = np.random.default_rng(3)
    for _ in range(20):
        a = rng.normal(size=(6, 6)) + 6 * np.eye(6)
        a[[0, 4]] = a[[4, 0]]  # needs pivoting
        w, out = np.zeros((6, 12)), np.zeros((6, 6))
        w[:, :6] = a
        invert6(w, out)
        np.testing.assert_allclose(out, np.linalg.inv(a), rtol=1e-10, atol=1e-12)
    w = np.zeros((6, 12))  # singular: non-finite, not an exception
    out = np.zeros((6, 6))
    invert6(w, out)
    assert not np.all(np.isfinite(out))
