"""Node tables on explicit axes and their disk cache (hydro.sim.table)."""

import numpy as np
import pytest

from hydro.sim import table as V
from hydro.sim import table as tablecache
from hydro.sim.config import SimConfig

AXES = (np.array([2.0, 3.0]), np.array([-3.5, -2.4]), np.array([-2.5, -2.0]))


def test_a_cached_table_loads_equal_and_a_corrupt_one_is_recomputed(default_db, tmp_path):
    V._NODE_TABLES.clear()
    heads = [0.0, round(np.pi / 2, 9)]  # node_table keys its headings rounded to 1e-9 rad
    made = V.node_table(default_db, SimConfig(), None, heads, axes=AXES, cache_dir=tmp_path)
    files = list(tmp_path.glob("table-*.npz"))
    assert len(files) == 1
    V._NODE_TABLES.clear()
    damping = V.drift_damping(SimConfig())
    assert tablecache.load(tmp_path, default_db, AXES, tuple(heads), False) is None  # keyed by the drift's damping
    loaded = tablecache.load(tmp_path, default_db, AXES, tuple(heads), False, damping)
    assert loaded is not None
    assert made.drift is not None and loaded.drift is not None
    assert np.array_equal(loaded.drift.z, made.drift.z) and np.array_equal(loaded.drift.omega, made.drift.omega)
    for h in heads:
        assert np.array_equal(loaded.drift.load[h], made.drift.load[h])
        assert np.abs(made.drift.load[h]).max() > 0.0  # beside the hull the ship adds to the drift
    for name in ("xs", "ys", "zs", "a_inf", "rad", "sigma", "omc"):
        assert np.array_equal(getattr(loaded, name), getattr(made, name))
    for name in ("inc", "env_s", "env_o", "cpl"):
        for h in heads:
            assert np.array_equal(getattr(loaded, name)[h], getattr(made, name)[h])
    # the coupling does not depend on the heading: one array, held and written once
    assert made.cpl[heads[0]] is made.cpl[heads[1]] and loaded.cpl[heads[0]] is loaded.cpl[heads[1]]
    with np.load(files[0]) as f:
        assert "cpl" in f.files and not any(k.startswith("cpl_") for k in f.files)
    files[0].write_bytes(b"not a zip file")
    again = V.node_table(default_db, SimConfig(), None, heads, axes=AXES, cache_dir=tmp_path)
    assert np.array_equal(again.rad, made.rad)
    assert tablecache.load(tmp_path, default_db, AXES, tuple(heads), False, damping) is not None  # rewritten


def test_the_cache_key_follows_the_axes_and_headings(default_db):
    a = tablecache.entry_name(default_db, AXES, (0.0,), False)
    assert a != tablecache.entry_name(default_db, AXES, (0.0, 1.5707963268), False)
    assert a != tablecache.entry_name(default_db, (AXES[0] + 0.5, AXES[1], AXES[2]), (0.0,), False)
    assert a != tablecache.entry_name(default_db, AXES, (0.0,), True)
    assert a == tablecache.entry_name(default_db, tuple(ax.copy() for ax in AXES), (0.0,), False)


@pytest.mark.parametrize("axes, match", [
    ((np.array([3.0, 2.0]), AXES[1], AXES[2]), "ascending"),
    ((AXES[0], AXES[1], np.array([-2.0, 0.5])), "below the surface"),
    ((np.array([0.0, 80.0]), AXES[1], AXES[2]), "within"),
    ((AXES[0], AXES[1]), "three")])
def test_bad_axes_are_refused(default_db, axes, match):
    with pytest.raises(ValueError, match=match):
        V.check_table_axes(default_db, axes)
