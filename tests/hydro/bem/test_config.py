import dataclasses
import math
from pathlib import Path

import pytest

from hydro.bem.config import HydroConfig, load_hydro_config

ROOT = Path(__file__).resolve().parents[3]


def test_default_yaml_equals_dataclass_defaults():
    cfg = load_hydro_config(ROOT / "configs" / "hydro" / "default.yaml")
    assert cfg.sha256() == HydroConfig().sha256()
    assert math.isinf(cfg.water.depth_m)


def test_study_positions_are_on_the_default_grid():
    cfg = HydroConfig()
    for x in (3.0, 7.0, 10.0):
        assert x in cfg.near_grid.x_m
    assert -2.4 in cfg.near_grid.y_m and -5.0 in cfg.near_grid.y_m
    assert cfg.near_grid.z_m == (-2.0,)
    assert cfg.far_grid.half_width_m >= 40.0
    omegas = cfg.frequencies.omegas
    assert omegas[0] <= 0.2 and omegas[-1] >= 3.5 and len(omegas) >= 30


def test_headings_mirrored():
    h = HydroConfig().all_headings_rad
    assert h == pytest.approx([math.radians(d) for d in range(0, 360, 45)])


def test_hash_changes_with_content():
    a = HydroConfig()
    b = dataclasses.replace(a, headings_deg=(0.0, 90.0))
    assert a.sha256() != b.sha256()
    assert HydroConfig.from_dict(a.to_dict()).sha256() == a.sha256()


@pytest.mark.parametrize("data, match", [
    ({"water": {"depth_m": -5}}, r"water.depth_m = -5 is outside the allowed range \(0, inf\]"),
    ({"water": {"rho_kg_m3": 10}}, r"water.rho_kg_m3 = 10"),
    ({"auh": {"profile": "torpedo"}}, r"auh.profile = 'torpedo'; allowed values are 'lens', 'ellipsoid'"),
    ({"auh": {"colour": "red"}}, r"auh: unknown key\(s\) \['colour'\]"),
    ({"bogus": 1}, r"unknown key\(s\) \['bogus'\]"),
    ({"headings_deg": [0, 200]}, r"headings_deg = 200 is outside the allowed range \[0, 180\]"),
    ({"near_grid": {"y_m": [-3, 2]}}, r"near_grid.y_m must be ≤ 0"),
    ({"near_grid": {"x_m": [3, 1]}}, r"strictly ascending"),
    ({"blend": {"inner_m": 5, "outer_m": 4}}, r"blend.outer_m = 4"),
    ({"alone_z_m": [-3, -0.1]}, r"alone_z_m: max -0.1 m leaves the AUH above the free surface"),
    ({"frequencies": {"min_rad_s": 0}}, r"frequencies.min_rad_s = 0"),
    ({"far_grid": {"z_m": -0.5}}, r"far_grid.z_m = -0.5 m would put field points inside the hull; allowed < -0.85"),
    ({"far_grid": {"half_width_m": 50, "spacing_m": 3}},
     r"far_grid.half_width_m = 50 must be a multiple of far_grid.spacing_m = 3"),
])
def test_bad_config_names_field_value_and_range(data, match):
    with pytest.raises(ValueError, match=match):
        HydroConfig.from_dict(data)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="hydro config not found"):
        load_hydro_config(tmp_path / "nope.yaml")
