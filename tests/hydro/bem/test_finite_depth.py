"""Finite water depth through the whole pipeline (BEM, database, RAOs) on the small synthetic set-up."""

import dataclasses
import math

import numpy as np
import pytest

from hydro.bem.config import WaterConfig
from hydro.constants import wavenumber
from tests.conftest import ROOT


@pytest.fixture(scope="module")
def shallow_db(tmp_path_factory, tiny_cfg):
    from hydro.bem.build import build_database
    from hydro.bem.database import HydroDatabase

    cfg = dataclasses.replace(tiny_cfg, name="tiny-shallow", water=WaterConfig(depth_m=8.0))
    path, _ = build_database(cfg, tmp_path_factory.mktemp("shallow") / "db.nc", ROOT / ".cache" / "hydro-tests",
                             progress=False)
    return HydroDatabase(path)


def test_depth_is_recorded(shallow_db):
    assert shallow_db.ds.attrs["water_depth_m"] == 8.0
    assert shallow_db.k[0] == pytest.approx(wavenumber(0.5, 8.0))
    assert shallow_db.k[0] > 0.5**2 / 9.81  # longer-than-deep-water waves are shorter at finite depth


def test_neutral_body_follows_finite_depth_orbits(shallow_db):
    """Long waves in 8 m of water: the AUH's surge and heave follow the particle orbits,
    cosh(k(z+h))/sinh(kh) horizontally and sinh(k(z+h))/sinh(kh) vertically (per m of amplitude)."""
    from hydro.freq.rao import auh_rao

    w, z, h = 0.5, -2.5, 8.0
    k = wavenumber(w, h)
    r = np.abs(auh_rao(shallow_db, (0.0, -8.0, z), w, 0.0, alone=True))
    assert r[0] == pytest.approx(math.cosh(k * (z + h)) / math.sinh(k * h), rel=0.02)
    assert r[2] == pytest.approx(math.sinh(k * (z + h)) / math.sinh(k * h), rel=0.02)
    assert r[0] > 1.2  # shallow water: the orbits are flattened ellipses, wider than the wave amplitude
