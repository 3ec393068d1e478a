"""The numba kernel against its plain-numpy twin (hydro.sim.reference): the same steps, agreement to rounding.

The twin is written from the documented equations as matrix products (its own table look-up, actuators, wave
sums, memory propagators, Kirchhoff terms, drag, restoring, total pose) and follows the kernel's integration
scheme, so after 200 steps every state, cache and record must agree within 1e-9 of its own scale (measured:
~1e-13). Cases: a free AUH in a P–M sea beside the hull, thrusters and buoyancy engines, a current with tilt,
spin and per-simulation vehicle parameters, far out with the ship left out, and leaving the table.
"""

import math

import numpy as np
import pytest

from hydro.sea.synthesis import SeaState, synthesise
from hydro.sim import kernel as K
from hydro.sim import lookup
from hydro.sim import model as SM
from hydro.sim import reference as R
from hydro.sim.config import CurrentConfig, SimConfig, TableConfig

SMALL = TableConfig(half_width_m=1.0, spacing_m=1.0, half_height_m=0.5, spacing_z_m=0.5)
HULL = (3.0, -2.4, -2.0)
FAR = (0.0, -25.0, -3.0)
TOL = 1e-9
N_STEPS = 200
REC_EVERY = 10


def _pm(heading_deg, seed, n=30):
    return synthesise("pm", 0.8, 6.0, seed=seed, n_components=n, omega_min_rad_s=0.3, omega_max_rad_s=3.4,
                      heading=math.radians(heading_deg))


@pytest.fixture(scope="module")
def models(default_db):
    """Models reused by every case: beside the hull (calm water, and in a current), and far out alone."""
    sea = _pm(225.0, seed=3)
    # at 0.02 s steps: the command sequences below are timed in steps (a truth of the code, not of the step size)
    hull = SM.build_model(default_db, SimConfig(table=SMALL, sim_dt_s=0.02), sea, HULL)
    cur_cfg = SimConfig(table=SMALL, current=CurrentConfig(speed_m_s=0.3, direction_deg=30.0), sim_dt_s=0.02)
    current = SM.build_model(default_db, cur_cfg, sea, HULL)._replace(refresh_m=0.002,
                                                                      radiation_refresh_m=0.006)  # many refreshes
    # and the seakeeping reference held within 0.1 mm of x̄ + ξ_Q: its clip (stages and phasors moved back) every step
    transfer = current.transfer.copy()
    transfer[K.TR_RS] = 1e-4
    current = current._replace(transfer=transfer)
    swell, wind = _pm(0.0, seed=5, n=12), _pm(135.0, seed=6, n=18)  # two headings: both parts of Newman's drift
    bimodal = SeaState(*(np.concatenate([getattr(swell, f), getattr(wind, f)])
                         for f in ("omega", "k", "amplitude", "phase", "heading")))
    alone = SM.build_model(default_db, SimConfig(table=SMALL, sim_dt_s=0.02), bimodal, FAR, alone=True)
    return {"hull": (hull, sea), "current": (current, sea), "alone": (alone, bimodal)}


def _copy(state):
    return SM.SimState(*(np.array(a, copy=True) for a in state))


def _start(model, amp, phase, start, **kw):
    """A batch on its steady state, its cache emptied (the first step refreshes it) and 80 steps before a resync."""
    s = SM.initial_state(model, amp, phase, np.asarray(start, dtype=float), **kw)
    s.ref[:] = np.nan
    s.steps[:] = K.RESYNC_STEPS - 80
    return s


def _rel(got, want):
    """max |got − want| over the block's own scale, max |want| (0 when both are zero)."""
    scale = float(np.abs(want).max())
    err = float(np.abs(np.asarray(got) - np.asarray(want)).max())
    return err / scale if scale > 0.0 else err


def _compare(model, state, schedule=((N_STEPS // 2, 0.0), (N_STEPS // 2, 0.0))):
    """Advance copies of ``state`` by the kernel and by the twin through ``schedule``, calls of (steps, commands
    (10,) or (nb, 10) held); the worst relative error of every state, cache and record, and the kernel's state."""
    ks, ts = _copy(state), _copy(state)
    nb, nj = state.y.shape[0], len(model.sigma)
    n_rec = sum(n for n, _ in schedule) // REC_EVERY
    rec, eta = np.full((nb, n_rec + 1, K.N_POSE), np.nan), np.full((nb, n_rec + 1), np.nan)
    t_rec, t_eta = np.full((nb, n_rec, K.N_POSE), np.nan), np.full((nb, n_rec), np.nan)
    done = 0
    for n, commands in schedule:
        cmd = np.ascontiguousarray(np.broadcast_to(np.asarray(commands, dtype=float), (nb, K.N_COMMANDS)))
        at = done // REC_EVERY
        K.advance(model, ks, cmd, n, REC_EVERY, rec, eta, at)
        for b in range(nb):
            p, e = R.step(model, ts, b, cmd[b], n, REC_EVERY)
            t_rec[b, at:at + len(p)] = p
            t_eta[b, at:at + len(e)] = e
        done += n
    np.testing.assert_array_equal(ts.status, ks.status)
    np.testing.assert_array_equal(ts.steps, ks.steps)
    errs = {}
    blocks = {"slow position": slice(0, 3), "slow attitude": slice(3, 7), "slow velocity": slice(7, 13),
              "wave motion": slice(13, 19), "wave velocity": slice(19, 25),
              "memory x_c": slice(K.RAD0, K.RAD0 + 6 * nj), "memory x_s": slice(K.RAD0 + 6 * nj, K.RAD0 + 12 * nj)}
    for b in range(nb):
        for name, sl in blocks.items():
            errs[f"{name} [{b}]"] = _rel(ts.y[b, sl], ks.y[b, sl])
        # the slow states relative to their change over the run too (x̄ moves by mm in a 4 s sea)
        for name in ("slow position", "slow attitude"):
            sl = blocks[name]
            errs[f"{name} change [{b}]"] = _rel(ts.y[b, sl] - state.y[b, sl], ks.y[b, sl] - state.y[b, sl])
        ok = ~np.isnan(rec[b, 1:, 0])
        for name, sl in (("pose position", slice(0, 3)), ("pose attitude", slice(3, 7)),
                         ("pose velocity", slice(7, 10)), ("pose rate", slice(10, 13))):
            errs[f"{name} [{b}]"] = _rel(t_rec[b, ok, sl], rec[b, 1:, sl][ok])
        errs[f"eta [{b}]"] = _rel(t_eta[b, ok], eta[b, 1:][ok])
        assert np.isnan(t_rec[b, ~ok]).all()
    for name in ("act", "phasor", "theta", "t", "ref", "fol", "xt", "xg", "sd", "sdg", "ainf", "cr", "minv"):
        errs[name] = _rel(getattr(ts, name), getattr(ks, name))
    bad = {k: v for k, v in errs.items() if not v <= TOL}
    assert not bad, f"kernel and twin differ beyond {TOL:g} of their scale: {bad}"
    return max(errs.values()), ks


def test_the_twins_table_look_up_is_the_kernels(models):
    """Inside, at nodes, on edges, above the top layer (held), out of the table; deep and finite depth."""
    model, sea = models["hull"]
    nc = len(model.omega)
    for m in (model, model._replace(depth=30.0), model._replace(depth=4.0)):
        for p in ((3.0, -2.4, -2.0), (2.37, -3.1, -2.21), (4.0, -1.4, -1.5), (2.0, -3.4, -2.5), (3.3, -2.0, -1.5),
                  (4.0 + 5e-7, -2.4, -2.0), (4.1, -2.4, -2.0), (3.0, -3.5, -2.0), (3.0, -2.4, -2.6),
                  (3.0, -2.4, -1.4)):
            p = np.array(p)
            ks = SM.blank_state(m, sea.amplitude[None], sea.phase[None], p[None])
            ts = _copy(ks)
            inside = lookup.refresh(m, ks, 0, p, np.empty((2, nc), dtype=complex),
                                    np.empty((8, 12 * nc)), np.empty((6, 12)))
            assert R.refresh(m, ts, 0, p) == inside
            for name in ("xt", "sd", "dr", "xg", "sdg", "drg", "cell", "fol", "dre", "ainf", "cr", "minv", "ref",
                         "ref_rad"):
                got, want = getattr(ts, name), getattr(ks, name)
                if inside and name == "cell":  # bounds, some infinite
                    np.testing.assert_array_equal(got, want)
                elif inside:
                    assert _rel(got, want) < 1e-13, (p, name)
                else:
                    np.testing.assert_array_equal(got, want)  # untouched
    k = np.array([0.01, 0.3, 1.2, 6.0])
    for depth in (math.inf, 4.0, 30.0):
        for z in (-0.5, -3.0):
            assert R.depth_decay(k, z, depth) == pytest.approx([lookup.depth_decay(v, z, depth)[0] for v in k],
                                                               rel=1e-14)
            assert R.stokes_decay(k, z, depth) == pytest.approx([lookup.stokes_decay(v, z, depth) for v in k],
                                                                rel=1e-14)


def test_a_free_auh_in_a_pm_sea_beside_the_hull(models):
    model, sea = models["hull"]
    rng = np.random.default_rng(1)
    phase = np.stack([sea.phase, rng.uniform(0.0, 2 * np.pi, len(sea.phase))])
    s = _start(model, np.stack([sea.amplitude] * 2), phase, [HULL, (3.4, -2.1, -1.8)])
    err, ks = _compare(model, s)
    assert (ks.status == K.STATUS_OK).all() and (ks.steps == s.steps + N_STEPS).all()
    assert err < TOL


def test_thrusters_and_buoyancy_engines(models):
    """Three command sets in turn: thrust past its limit (briefly: 122.6 N would push the AUH off the table),
    vectoring angles past theirs, an engine pumping past its rate into its volume limit, then back; the second
    vehicle under a yaw couple and with vertical thrust."""
    model, sea = models["hull"]
    cmd = np.zeros((3, 2, K.N_COMMANDS))
    cmd[0, 0] = [0.0, 500.0, 0.0, 0.0, 0.4, 3.0, -3.0, 0.0, 1.0, -4e-6]
    cmd[1, 0] = [-10.0, 8.0, 6.0, -4.0, 0.2, -0.3, 1.0, 0.5, -1.0, 4e-6]
    cmd[2, 0] = [4.0, -3.0, 2.0, -5.0, 0.8, -0.6, 1.2, 3.0, 2e-6, 1e-6]
    cmd[:, 1, :4] = 0.5  # a yaw couple
    cmd[1:, 1, 4:8] = [math.pi / 2, 0.3, -0.2, 0.0]
    cmd[:, 1, 8:10] = [5e-6, -3e-6]
    s = _start(model, np.stack([sea.amplitude] * 2), np.stack([sea.phase] * 2), [HULL] * 2,
               volume0_m3=np.array([[4.99e-4, -1e-4], [0.0, 0.0]]))
    err, ks = _compare(model, s, ((10, cmd[0]), (90, cmd[1]), (100, cmd[2])))
    vmax, rmax = model.eng_lim[0]
    assert ks.act[0, 8] == pytest.approx(vmax - 90 * model.sim_dt * rmax + 100 * model.sim_dt * 2e-6, rel=1e-9)
    assert ks.act[0, 7] == pytest.approx(model.thr_lim[3, 2], rel=1e-3)  # the vectoring limit
    assert (ks.status == K.STATUS_OK).all() and abs(ks.y[1, 12]) > 0.05
    assert err < TOL


def test_a_current_with_tilt_spin_and_randomised_vehicles(models):
    """A 0.3 m/s current at 30°, tilted and spinning and translating; the second vehicle with its own current,
    drag, mass (still axisymmetric), linear damping and buoyancy; coefficients refreshed every 2 mm, the reference
    clipped to 0.1 mm of x̄ + ξ_Q at every step."""
    model, sea = models["current"]
    s = _start(model, np.stack([sea.amplitude] * 2), np.stack([sea.phase] * 2), [HULL, (2.8, -2.6, -2.2)],
               euler0=np.radians([[8.0, -6.0, 30.0], [-12.0, 4.0, 170.0]]),
               nu0=np.array([[0.1, -0.05, 0.03, 0.2, -0.15, 0.3], [-0.08, 0.1, -0.02, -0.1, 0.25, -0.4]]))
    s.cur[1] = [-0.2, 0.1, 0.02]
    s.quad[1] *= [1.3, 0.7, 1.1, 2.0, 0.5, 3.0]
    s.mrb[1] = np.diag(np.diag(s.mrb[1]) * [1.05, 1.05, 1.05, 0.9, 0.9, 1.2])
    s.lind[1] += np.diag([5.0, 5.0, 8.0, 0.5, 0.5, 0.2])
    s.phys[1, 0] *= 1.002
    SM.settle(model, s, [1])
    s.ref[:] = np.nan
    err, ks = _compare(model, s, ((70, 0.0), (60, 0.0), (70, 0.0)))
    assert (ks.status == K.STATUS_OK).all()
    assert np.linalg.norm(ks.y[:, :3] - s.y[:, :3], axis=1).min() > 0.02  # ≥ 10 refreshes each
    gap = np.linalg.norm(ks.y[:, K.XS:K.XS + 3] - ks.y[:, :3] - ks.y[:, K.HL + 8:K.HL + 11], axis=1)
    assert np.allclose(gap, 1e-4, rtol=1e-6)  # on the clip's sphere
    assert err < TOL


def test_far_from_the_hull_alone_in_a_two_heading_sea(models):
    """The ship left out; the first and last components without a wave (a sub-range of active components)."""
    model, sea = models["alone"]
    amp = np.stack([sea.amplitude, 1.5 * sea.amplitude])
    amp[1, :3] = amp[1, -2:] = 0.0
    s = _start(model, amp, np.stack([sea.phase] * 2), [FAR, (0.5, -25.6, -2.7)], nu0=[0.05, 0.0, 0.0, 0, 0, 0.1])
    assert s.active[1].tolist() == [3, len(sea.omega) - 2]
    err, _ = _compare(model, s)
    assert err < TOL


def test_leaving_the_table(models):
    """Both stop at the same step, the state as it was when the slow position crossed the table's edge."""
    model, sea = models["hull"]
    s = _start(model, sea.amplitude[None], sea.phase[None], [(3.9, -2.4, -2.0)], nu0=[0.5, 0.0, 0.0, 0, 0, 0])
    err, ks = _compare(model, s)
    assert ks.status[0] == K.STATUS_LEFT_TABLE and 0 < ks.steps[0] - s.steps[0] < N_STEPS
    assert err < TOL


def test_the_work_array_carving_returns_its_own_view_from_python_and_in_the_kernel():
    """``_take`` returns an array, so it is compiled with reference counting (hydro/sim/jit.py): called from Python it
    gives ws[at:at + n] and the next offset, a view on ws (compiled without counting it gave the whole array)."""
    ws = np.arange(10.0)
    view, nxt = K._take(ws, 2, 3)
    assert nxt == 5 and view.tolist() == [2.0, 3.0, 4.0]
    view[0] = -1.0
    assert ws[2] == -1.0
