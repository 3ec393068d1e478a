"""The operating area's coefficient-table axes (auh_gym.area): the near grid whole, the far grid thinned, accurate."""

import math

import numpy as np

from auh_gym.area import FAR_STRIDE, table_axes
from auh_gym.config import load_env_config
from hydro.constants import wavenumber
from hydro.freq.rao import ship_rao
from hydro.sea.synthesis import SeaState
from hydro.sim import lookup
from hydro.sim import model as SM
from hydro.sim.config import SimConfig


def test_the_table_keeps_the_near_grid_and_every_other_far_node(default_db):
    area = load_env_config("configs/env/recovery.yaml").area
    xs, ys, _ = table_axes(default_db, area)
    fx, fy = default_db.far_axes
    for ax, near, far, (lo, hi) in ((xs, default_db.near_axes[0], fx, area.x_m), (ys, default_db.near_axes[1], fy,
                                                                                  area.y_m)):
        assert ax[0] == lo and ax[-1] == hi and np.all(np.diff(ax) > 0)
        inside = near[(near > lo) & (near < hi)]
        assert np.isin(inside, ax).all()
        outer = far[(far > lo) & (far < hi) & ((far < near[0]) | (far > near[-1]))]
        kept = np.isin(outer, ax)
        assert FAR_STRIDE == 2 and 0.4 < kept.mean() < 0.6  # every other one


def test_the_thinned_far_table_gives_the_database_s_load_between_its_nodes(default_db):
    """A cell of the thinned far grid (2.5 m): at its centre the table's interpolated load (incident, scattered and
    the ship's radiation on its RAO) is the database's within 0.5 % of each group's largest at 2 rad/s and 3 % at
    3 rad/s (the full 1.25 m far grid: 0.2 % and 1.2 %; docs/results.md)."""
    area = load_env_config("configs/env/recovery.yaml").area
    xs, ys, _ = table_axes(default_db, area)
    p = np.array([20.6, -12.0, -2.2])
    i, j = np.searchsorted(xs, p[0]), np.searchsorted(ys, p[1])
    axes = (xs[i - 1:i + 1], ys[j - 1:j + 1], np.array([-2.5, -2.0]))
    assert axes[0][1] - axes[0][0] == 2.5 and axes[1][1] - axes[1][0] == 2.5
    h = math.radians(300.0)
    for w, tol in ((2.0, 0.005), (3.0, 0.03)):
        sea = SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([1.0]),
                       phase=np.array([0.0]), heading=np.array([h]))
        model = SM.build_model(default_db, SimConfig(), sea, p, axes=axes)
        s = SM.blank_state(model, np.ones((1, 1)), np.zeros((1, 1)), p[None])
        assert lookup.refresh(model, s, 0, p, np.empty((2, 1), dtype=complex), np.empty((8, 12)),
                              np.empty((6, 12)))
        got = s.xt[0, :, 0] * np.exp(-1j * model.k[0] * (p[0] * math.cos(h) + p[1] * math.sin(h)))  # origin's phase
        c = default_db.coefficients(p, w, h)
        want = c.excitation + c.coupling @ ship_rao(default_db, w, h)
        for g in (slice(0, 3), slice(3, 6)):
            assert np.abs(got[g] - want[g]).max() < tol * np.abs(want[g]).max()
