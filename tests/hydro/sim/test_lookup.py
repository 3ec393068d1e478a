"""The kernel's table look-up (hydro.sim.lookup): the loads' gradient, following it, and the box where it holds.

Truths: the gradient the refresh returns is the derivative of the interpolated loads (central differences of the
refresh itself); carrying the loads along it leaves a second-order error (halving the move quarters it) within the
documented ½(2kd)²; the kernel refreshes when the seakeeping reference leaves a table cell or crosses a hull plane.
"""

import math

import numpy as np
import pytest

from hydro.sea.synthesis import synthesise
from hydro.sim import kernel as K
from hydro.sim import lookup
from hydro.sim import model as SM
from hydro.sim.config import SimConfig, TableConfig

BESIDE, BOW = (3.0, -2.4, -2.0), (10.5, -3.0, -2.0)
"""Tables beside the hull and around its bow's plane (x = L/2 = 10 m)."""


@pytest.fixture(scope="module")
def models(default_db):
    sea = synthesise("pm", 1.0, 5.0, seed=2, n_components=12, omega_min_rad_s=0.4, omega_max_rad_s=3.4,
                     heading=math.radians(135.0))
    cfg = SimConfig(table=TableConfig(half_width_m=2.0, spacing_m=1.0, half_height_m=0.5, spacing_z_m=0.5))
    out = {name: SM.build_model(default_db, cfg, sea, at) for name, at in (("beside", BESIDE), ("bow", BOW))}
    out["beside"] = out["beside"]._replace(z_hold=-0.5)  # its top layer (−1.5 m) held up to −0.5 m
    return out, sea


def _refresh(model, sea, p):
    nc = len(model.omega)
    p = np.asarray(p, dtype=float)
    s = SM.blank_state(model, sea.amplitude[None], sea.phase[None], p[None])
    assert lookup.refresh(model, s, 0, p, np.empty((2, nc), dtype=complex), np.empty((8, 12 * nc)),
                          np.empty((6, 12)))
    return s


POINTS = [("beside", (3.3, -2.7, -2.2)), ("beside", (2.6, -3.3, -1.7)), ("beside", (3.6, -1.8, -2.3)),
          ("beside", (3.2, -2.6, -1.1)), ("bow", (11.3, -3.3, -2.2)), ("bow", (9.4, -2.2, -1.8))]
"""Inside cells, off their planes: beside the hull, under its side (|y| < B/2), above the top layer (held), past the
bow (the nearest hull point is its corner) and alongside the bow."""


@pytest.mark.parametrize("name, p", POINTS)
def test_the_gradient_is_the_derivative_of_the_interpolated_loads(models, name, p):
    mods, sea = models
    model, p = mods[name], np.asarray(p)
    s = _refresh(model, sea, p)
    h = 1e-6
    for a in range(3):
        e = np.zeros(3)
        e[a] = h
        hi, lo = _refresh(model, sea, p + e), _refresh(model, sea, p - e)
        fd = (hi.xt[0] - lo.xt[0]) / (2 * h)
        scale = np.abs(s.xg[0]).max()
        assert np.abs(s.xg[0, a] - fd).max() < 1e-6 * scale, (name, p, a)
    fd_sd = (hi.sd[0] - lo.sd[0]) / (2 * h)  # a = 2: along z
    assert np.abs(s.sdg[0] - fd_sd).max() < 1e-6 * np.abs(s.sdg[0]).max()
    if model.drift.shape[0]:
        fd_dr = (hi.dr[0] - lo.dr[0]) / (2 * h)
        assert np.abs(s.drg[0] - fd_dr).max() <= 1e-6 * max(np.abs(s.drg[0]).max(), 1e-30)


@pytest.mark.parametrize("name, p", POINTS)
def test_following_the_gradient_leaves_a_second_order_error(models, name, p):
    """From a refresh at p to p + d u in the same box: the followed load's error against a refresh there falls by
    about four when d halves, and at d = 0.1 m stays within ½(2 k_max d)² of the largest load."""
    mods, sea = models
    model, p = mods[name], np.asarray(p)
    s = _refresh(model, sea, p)
    rng = np.random.default_rng(7)
    kmax = float(model.k.max())
    for _ in range(3):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        errs = {}
        for d in (0.1, 0.02, 0.01):
            q = p + d * u
            assert np.all(s.cell[0, 0::2] <= q) and np.all(q <= s.cell[0, 1::2]), "the move leaves the box"
            want = _refresh(model, sea, q).xt[0].T
            got = SM.loads_at(s, 0, q)
            errs[d] = np.abs(got - want).max() / np.abs(want).max()
        assert 3.0 < errs[0.02] / errs[0.01] < 5.0, errs
        assert errs[0.1] < 0.5 * (2.0 * kmax * 0.1) ** 2, errs
        held = np.abs(s.xt[0] - _refresh(model, sea, p + 0.1 * u).xt[0]).max()
        assert errs[0.1] < 0.2 * held / np.abs(s.xt[0]).max()  # far better than holding the load


def test_the_box_is_the_cell_cut_by_the_hull_planes(models):
    mods, sea = models
    model = mods["bow"]
    half_l, half_b = model.hull
    assert half_l == pytest.approx(10.0)
    p = (9.6, -2.2, -1.8)  # x cell [9.5, 10.5] cut by the bow's plane at 10; y cell [-3, -2] cut by the side's at -B/2
    s = _refresh(model, sea, p)
    i = np.searchsorted(model.xs, p[0]) - 1
    j = np.searchsorted(model.ys, p[1]) - 1
    k = np.searchsorted(model.zs, p[2]) - 1
    want = [model.xs[i], min(model.xs[i + 1], half_l), max(model.ys[j], -half_b) if p[1] > -half_b else model.ys[j],
            min(model.ys[j + 1], -half_b) if p[1] < -half_b else model.ys[j + 1], model.zs[k], model.zs[k + 1]]
    want = np.array(want) + lookup.BOX_MARGIN_M * np.array([-1, 1] * 3)  # widened, but within the table
    ends = np.array([model.xs[0], model.xs[-1], model.ys[0], model.ys[-1], model.zs[0],
                     max(model.zs[-1], model.z_hold)]) + lookup.BOX_MARGIN_M * np.array([-1, 1] * 3)
    want = np.clip(want, np.repeat(ends[0::2], 2), np.repeat(ends[1::2], 2))
    np.testing.assert_allclose(s.cell[0], want)
    high = _refresh(mods["beside"], sea, (3.2, -2.6, -1.1))  # above the top layer: from it up to z_hold
    assert high.cell[0, 4] == mods["beside"].zs[-1] - lookup.BOX_MARGIN_M
    assert high.cell[0, 5] == mods["beside"].z_hold + lookup.BOX_MARGIN_M


def test_the_kernel_refreshes_on_leaving_the_box(models):
    """Driven along x at 0.25 m/s with refresh_m = 1 m, on a y and a z node plane, the loads are refreshed only where
    the seakeeping reference crosses a node plane (every 1 m) or the bow's plane (x = 10 m), each time within one
    step past the box's margin beyond it, and not at every wobble across the planes it moves along."""
    mods, sea = models
    model = mods["bow"]._replace(refresh_m=1.0, radiation_refresh_m=1.0)
    u = 0.25
    s = SM.initial_state(model, np.zeros((1, len(model.omega))), np.zeros((1, len(model.omega))),
                         np.array([[8.7, -3.0, -2.0]]), nu0=np.array([u, 0.0, 0.0, 0.0, 0.0, 0.0]))
    s.ref[:] = np.nan
    cmd, rec, eta = np.zeros((1, K.N_COMMANDS)), np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    refs = []
    for _ in range(200):  # 10 s: from 8.7 m to about 11.2 m
        K.advance(model, s, cmd, 1, 0, rec, eta, 0)
        s.y[0, 3:7] = (1.0, 0.0, 0.0, 0.0)
        s.y[0, 7:13] = (u, 0.0, 0.0, 0.0, 0.0, 0.0)
        if not refs or s.ref[0, 0] != refs[-1]:
            refs.append(float(s.ref[0, 0]))
    planes = np.union1d(model.xs, [model.hull[0]])
    assert len(refs) == 4, refs  # the start, 9.5, 10 (the bow), 10.5
    for x in refs[1:]:
        past = x - lookup.BOX_MARGIN_M - planes
        assert np.any((past >= 0.0) & (past <= u * model.sim_dt * 1.01)), (x, refs)


def test_a_refresh_does_not_make_the_loads_jump(models):
    """Driven at 0.25 m/s across the table beside the hull, the applied loads change at a refresh (every 10 cm, or a
    new cell) by no more than at one of the loads' point's 2 mm steps: the refresh leaves that point where it was
    (set back onto x_s it would jump by its 1 cm of play, six times a step)."""
    mods, sea = models
    model = mods["beside"]
    u = np.array([0.25, -0.1, 0.02])
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], np.array([[1.6, -1.8, -2.1]]),
                         nu0=np.concatenate([u, np.zeros(3)]))
    cmd, rec, eta = np.zeros((1, K.N_COMMANDS)), np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    last, last_ref, last_fol = SM.loads_at(s, 0, s.fol[0]), s.ref[0].copy(), s.fol[0].copy()
    at_refresh, at_step = [], []
    for _ in range(240):  # 12 s, 3 m
        K.advance(model, s, cmd, 1, 0, rec, eta, 0)
        assert s.status[0] == K.STATUS_OK
        s.y[0, 3:7] = (1.0, 0.0, 0.0, 0.0)
        s.y[0, 7:13] = np.concatenate([u, np.zeros(3)])
        now = SM.loads_at(s, 0, s.fol[0])
        jump = np.abs(now - last).max() / np.abs(now).max()
        if np.any(s.ref[0] != last_ref):
            at_refresh.append(jump)
        elif np.any(s.fol[0] != last_fol):
            at_step.append(jump)
        last, last_ref, last_fol = now, s.ref[0].copy(), s.fol[0].copy()
    assert len(at_refresh) >= 20 and len(at_step) >= 100
    assert max(at_refresh) < 1.5 * max(at_step), (max(at_refresh), max(at_step))
