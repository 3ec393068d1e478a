"""The two-layer model (hydro.sim): truths it must keep, checked on the shipped database.

Each test checks physics, not the code against itself: the frequency-domain RAO of the database, a body of
revolution that cannot spin, the Munk moment of potential flow, energy without damping, the Stokes drift.
"""

import math

import numpy as np
import pytest

from hydro.constants import wavenumber
from hydro.freq.rao import ExtraDamping, auh_rao
from hydro.sea.synthesis import SeaState, synthesise
from hydro.sim import kernel as K
from hydro.sim import model as SM
from hydro.sim import run as td
from hydro.sim.config import DampingConfig, SimConfig, TableConfig

SMALL = TableConfig(half_width_m=1.0, spacing_m=1.0, half_height_m=0.5, spacing_z_m=0.5)
LINEAR = SimConfig(damping=DampingConfig(quadratic=(0.0,) * 6, roll_pitch_damping_ratio=0.1), table=SMALL,
                   wave_ramp_s=0.0)


def _regular(w, h, a, phase=0.3):
    return SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([a]),
                    phase=np.array([phase]), heading=np.array([h]))


def _start(model, sea, pos, **kw):
    return SM.initial_state(model, sea.amplitude[None], sea.phase[None], np.asarray(pos, dtype=float)[None], **kw)


@pytest.mark.parametrize("pos, omega, heading_deg", [
    ((3.0, -2.4, -2.0), 1.5, 90.0), ((10.0, -2.4, -2.0), 2.5, 0.0), ((10.0, -5.0, -2.0), 1.2, 45.0),
    ((-6.0, -8.0, -2.0), 1.8, 135.0), ((0.0, -25.0, -0.6), 1.2, 90.0), ((3.0, -2.6, -0.7), 2.0, 45.0)])
def test_regular_wave_runs_on_the_frequency_domain_rao_from_the_start(default_db, pos, omega, heading_deg):
    """1 % and 2° in every DOF above 10 % of its group's largest, over the first 60 s: no start-up transient.

    The reference is the database's own RAO (A(ω), B(ω) as solved); the model's differs by its memory fit and
    its table. Beside the hull, far out, and 0.6-0.7 m below the surface."""
    h, a = math.radians(heading_deg), 0.01
    sea = _regular(omega, h, a)
    model = SM.build_model(default_db, LINEAR, sea, pos)
    res = SM.run(model, _start(model, sea, pos), np.zeros(K.N_COMMANDS), 60.0, model.sim_dt)[0]
    assert res.status == K.STATUS_OK
    x = res.pose - np.concatenate([pos, [0.0, 0.0, 0.0]])
    got = td.steady_amplitude(res.t_s, x, omega, 0.0)
    rao = auh_rao(default_db, pos, omega, h, damping=ExtraDamping(roll_pitch_damping_ratio=0.1))
    want = td.origin_phase_rao(default_db, rao, pos, omega, h) * a * np.exp(0.3j)
    for group in (slice(0, 3), slice(3, 6)):
        ref = np.abs(want[group]).max()
        for g, w_ in zip(got[group], want[group], strict=True):
            if abs(w_) >= 0.1 * ref:
                assert abs(g) == pytest.approx(abs(w_), rel=0.01)
                assert np.degrees(abs(np.angle(g / w_))) < 2.0
    # and the first 10 s already hold that amplitude (a start-up transient would beat against it)
    first = res.t_s <= 10.0 + 1e-9
    early = td.steady_amplitude(res.t_s[first], x[first], omega, 0.0)
    big = np.abs(got) >= 0.1 * np.abs(got).max()
    assert np.abs(early[big] / got[big] - 1.0).max() < 0.01


@pytest.mark.parametrize("pos, heading_deg", [((0.0, -25.0, -3.0), 45.0), ((3.0, -2.4, -2.0), 0.0),
                                               ((3.0, -2.4, -2.0), 225.0)])
def test_a_free_auh_in_a_pm_sea_neither_spins_nor_sinks(default_db, pos, heading_deg):
    """No moment about a body of revolution's own axis: mean yaw rate < 1e-4 rad/s over 600 s; no mean vertical
    drift beyond 0.2 m (the default drag and damping; far out and beside the hull, the waves running along it or
    away from it: it drifts with them, by its Stokes drift), the ship's mean drift load left out (next test)."""
    sea = synthesise("pm", 0.8, 6.0, seed=3, n_components=60, omega_min_rad_s=0.3,
                     omega_max_rad_s=3.4, heading=math.radians(heading_deg))
    cfg = SimConfig(table=TableConfig(half_width_m=8.0, spacing_m=2.0, half_height_m=1.5, spacing_z_m=0.5),
                       wave_ramp_s=0.0)
    model = SM.build_model(default_db, cfg, sea, pos)
    # beside the hull the ship's mean drift load has a vertical part (a few mN), which a neutrally buoyant body
    # with no vertical restoring follows: without it the free AUH must not drift; with it, see the test below
    model = model._replace(drift=np.zeros_like(model.drift))
    res = SM.run(model, _start(model, sea, pos), np.zeros(K.N_COMMANDS), 600.0, 0.1)[0]
    assert res.status == K.STATUS_OK
    yaw = np.unwrap(res.pose[:, 5])
    assert abs(yaw[-1] - yaw[0]) / 600.0 < 1e-4
    assert abs(np.mean(res.pose[-600:, 2]) - np.mean(res.pose[:600, 2])) < 0.2


@pytest.mark.parametrize("heading_deg", [0.0, 225.0])
def test_a_free_auh_beside_the_hull_sinks_or_rises_as_its_mean_drift_load_says(default_db, heading_deg):
    """Beside the hull the ship's mean drift load is on: the free AUH still does not spin (< 1e-4 rad/s), and its
    vertical drift over 600 s is what its mean vertical load gives a body of mass M = M_RB + A∞ against its heave
    drag q: M z̈ = F̄(z) − q|ż|ż, F̄(z) = Σ_c a_c² T_c e^{2k_c(z − z₀)} (the Newman sum's mean from the table at the
    start, carried down by the waves' decay), solved here by explicit Euler, within 30 % (the AUH also drifts a few
    metres along and off the hull, where T differs)."""
    pos = (3.0, -2.4, -2.0)
    sea = synthesise("pm", 0.8, 6.0, seed=3, n_components=60, omega_min_rad_s=0.3,
                     omega_max_rad_s=3.4, heading=math.radians(heading_deg))
    cfg = SimConfig(table=TableConfig(half_width_m=8.0, spacing_m=2.0, half_height_m=1.5, spacing_z_m=0.5),
                       wave_ramp_s=0.0)
    model = SM.build_model(default_db, cfg, sea, pos)
    s = _start(model, sea, pos)
    a2t = s.amp[0] ** 2 * s.dr[0, 2, :]
    mass, q = float(s.mrb[0, 2, 2] + s.ainf[0, 2, 2]), float(model.quad[2])
    res = SM.run(model, s, np.zeros(K.N_COMMANDS), 600.0, 0.1)[0]
    assert res.status == K.STATUS_OK
    yaw = np.unwrap(res.pose[:, 5])
    assert abs(yaw[-1] - yaw[0]) / 600.0 < 1e-4
    got = np.mean(res.pose[-600:, 2]) - np.mean(res.pose[:600, 2])  # 60 s means, 540 s apart
    z, v, h, zs = 0.0, 0.0, 0.05, []
    for _ in range(12000):
        v += h * (float(np.sum(a2t * np.exp(2.0 * model.k * z))) - q * abs(v) * v) / mass
        z += h * v
        zs.append(z)
    zs = np.array(zs)
    want = zs[-1200:].mean() - zs[:1200].mean()
    assert abs(want) > 0.2  # a drift the no-drift bound above would refuse
    assert got == pytest.approx(want, rel=0.30)


def test_munk_moment_of_a_pitched_auh_moving_through_calm_water(default_db):
    """Calm water, speed U at pitch θ: the pitching moment is (A33 − A11) U² sin θ cos θ within 1 %."""
    sea = _regular(1.0, 0.0, 0.0)
    pos = (0.0, -25.0, -3.0)
    model = SM.build_model(default_db, LINEAR, sea, pos)
    u_speed, th = 0.5, math.radians(8.0)
    s = _start(model, sea, pos, euler0=np.array([0.0, th, 0.0]),
               nu0=np.array([u_speed * math.cos(th), 0.0, -u_speed * math.sin(th), 0.0, 0.0, 0.0]))
    s.phys[0, 2] = 0.0  # no BG: the hydrostatic moment would add to the Munk moment
    s.lind[0] = 0.0
    y0 = s.y[0, 7:13].copy()
    K.advance(model, s, np.zeros((1, K.N_COMMANDS)), 1, 0, np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1)), 0)
    nudot = (s.y[0, 7:13] - y0) / model.sim_dt
    mass = s.mrb[0] + s.ainf[0]
    moment = (mass @ nudot)[4]  # what the body feels about its y axis
    a = s.ainf[0]
    uu, ww = u_speed * math.cos(th), -u_speed * math.sin(th)
    assert moment == pytest.approx((a[2, 2] - a[0, 0]) * uu * ww, rel=0.01)
    assert moment == pytest.approx(-(a[2, 2] - a[0, 0]) * u_speed**2 * math.sin(th) * math.cos(th), rel=0.01)


def test_energy_is_kept_in_calm_water_without_damping(default_db):
    """Tilt, spin and translation, no drag and no damping: ½νᵀMν + BG's potential kept to 1e-4 over 60 s."""
    sea = _regular(1.0, 0.0, 0.0)
    pos = (0.0, -25.0, -3.0)
    cfg = SimConfig(damping=DampingConfig(quadratic=(0.0,) * 6, roll_pitch_damping_ratio=0.0),
                    table=TableConfig(half_width_m=6.0, spacing_m=2.0, half_height_m=1.5, spacing_z_m=0.5))
    model = SM.build_model(default_db, cfg, sea, pos, alone=True)
    s = _start(model, sea, pos, euler0=np.array([0.2, -0.15, 0.5]), nu0=np.array([0.05, -0.03, 0.02, 0.1, -0.05, 0.3]))

    def energy(y):
        mass = s.mrb[0] + s.ainf[0]  # axisymmetric far out: the body-fixed added mass is the upright one
        nu = y[7:13]
        r = np.empty((3, 3))
        K.rotation(y, 3, r)
        return 0.5 * nu @ mass @ nu + s.phys[0, 0] * s.phys[0, 2] * (1.0 - r[2, 2])

    e0 = energy(s.y[0])
    rec = np.zeros((1, 1, K.N_POSE))
    K.advance(model, s, np.zeros((1, K.N_COMMANDS)), round(60.0 / model.sim_dt), 0, rec, np.zeros((1, 1)), 0)
    assert s.status[0] == K.STATUS_OK
    assert abs(energy(s.y[0]) / e0 - 1.0) < 1e-4
    assert abs(s.y[0, 12]) > 0.2  # it really spun


@pytest.mark.parametrize("z", [-2.0, -5.0])
def test_a_free_auh_drifts_with_the_stokes_drift(default_db, z):
    """Far from the ship (AUH alone, ka ≈ 0.07): the mean drift velocity is a²ωk e^{2kz} within 10 %.

    Started drifting at that speed, it keeps it: without the waves' drift the drag would take 80 % of it away in
    600 s, and any other mean force would speed it up or slow it down.
    """
    omega, a = 1.2, 0.5
    k = wavenumber(omega)
    sea = _regular(omega, math.radians(90.0), a)
    pos = (0.0, -25.0, z)
    cfg = SimConfig(table=TableConfig(half_width_m=30.0, spacing_m=10.0, half_height_m=1.0, spacing_z_m=0.5))
    model = SM.build_model(default_db, cfg, sea, pos, alone=True)
    stokes = a * a * omega * k * math.exp(2 * k * z)
    res = SM.run(model, _start(model, sea, pos, nu0=np.array([0.0, stokes, 0.0, 0.0, 0.0, 0.0])),
                 np.zeros(K.N_COMMANDS), 900.0, 0.1)[0]
    assert res.status == K.STATUS_OK
    t, y = res.t_s, res.pose[:, 1]
    late = t >= 300.0
    drift = np.polyfit(t[late], y[late], 1)[0]
    assert drift == pytest.approx(stokes, rel=0.10)


def test_a_start_outside_the_table_is_refused(default_db):
    sea = _regular(1.0, 0.0, 0.01)
    model = SM.build_model(default_db, LINEAR, sea, (0.0, -25.0, -3.0))
    with pytest.raises(ValueError, match="outside the coefficient table"):
        _start(model, sea, (5.0, -25.0, -3.0))


def test_a_mass_matrix_that_is_not_axisymmetric_is_refused(default_db):
    # the kernel turns only A-infinity with the heading: exact for a body of revolution, wrong otherwise
    sea = _regular(1.0, 0.0, 0.01)
    model = SM.build_model(default_db, LINEAR, sea, (0.0, -25.0, -3.0))
    state = SM.blank_state(model, sea.amplitude[None], sea.phase[None], np.array([[0.0, -25.0, -3.0]]))
    state.mrb[0, 4, 4] *= 1.2  # I_yy != I_xx
    with pytest.raises(ValueError, match="axisymmetric"):
        SM.settle(model, state, [0])
    state.mrb[0] = model.mass_rb
    state.mrb[0, :3, :3] *= 1.1  # scaled masses and inertias keep the symmetry
    state.mrb[0, 3:, 3:] *= 0.9
    SM.settle(model, state, [0])


@pytest.mark.parametrize("kw, match", [
    ({"roll_pitch_damping_ratio": 0.1, "roll_pitch_damping_ratio_interval": (0.12, 0.3)}, r"interval\[0\]"),
    ({"roll_pitch_damping_ratio": 0.1, "roll_pitch_damping_ratio_interval": (0.05, 0.08)}, r"interval\[1\]"),
    ({"roll_pitch_damping_ratio": 0.0, "roll_pitch_damping_ratio_interval": (0.0, 0.2)}, "> 0"),
    ({"roll_pitch_damping_ratio": 0.1, "roll_pitch_damping_ratio_interval": (0.1,)}, "pair"),
])
def test_a_damping_interval_must_hold_its_ratio(kw, match):
    with pytest.raises(ValueError, match=match):
        DampingConfig(**kw)
    assert DampingConfig(roll_pitch_damping_ratio=0.1,
                         roll_pitch_damping_ratio_interval=[0.08, 0.3]).roll_pitch_damping_ratio_interval == (0.08, 0.3)
