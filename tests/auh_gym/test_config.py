"""Environment configs: the shipped files load, inherit, validate and name what is wrong."""

from __future__ import annotations

import pytest

from auh_gym import ENV_IDS
from auh_gym.config import EnvConfig, load_env_config, sensor_presets


@pytest.mark.parametrize("path", sorted(set(ENV_IDS.values())))
def test_every_registered_config_loads(path):
    cfg = load_env_config(path)
    assert isinstance(cfg, EnvConfig)
    assert cfg.substeps * cfg.sim_dt_s == pytest.approx(cfg.ctrl_dt_s)


def test_station_keeping_inherits_the_recovery_config_and_changes_only_what_it_says():
    rec, keep = load_env_config("configs/env/recovery.yaml"), load_env_config("configs/env/station_keep.yaml")
    assert keep.time_limit_s == 120.0 and keep.start.range_m == (0.0, 2.0) and not keep.success.terminate
    assert keep.sea == rec.sea and keep.reward == rec.reward and keep.station_m == rec.station_m
    calm = load_env_config("configs/env/recovery_calm.yaml")
    assert calm.sea.calm and not rec.sea.calm and calm.current.speed_m_s == (0.0, 0.0)


def test_overrides_merge_deeply():
    cfg = load_env_config("configs/env/recovery.yaml", {"sea": {"hs_m": [0.5, 0.5]}, "sensors": "degraded"})
    assert cfg.sea.hs_m == (0.5, 0.5) and cfg.sea.tp_s == (4.0, 8.0)
    assert cfg.sensors.usbl.dropout_prob == sensor_presets()["degraded"]["usbl"]["dropout_prob"]
    part = load_env_config("configs/env/recovery.yaml", {"sensors": {"preset": "ideal", "imu": {"period_s": 0.5}}})
    assert part.sensors.imu.period_s == 0.5 and part.sensors.imu.attitude_sigma_deg == 0.0


@pytest.mark.parametrize(("over", "words"), [
    ({"bogus_key": 1}, ["bogus_key", "allowed"]),
    ({"sea": {"hs": [1, 2]}}, ["hs", "sea"]),
    ({"sensors": {"usbl": {"noise": 1}}}, ["noise", "usbl"]),
    ({"sensors": "perfect"}, ["perfect", "ideal"]),
    ({"ctrl_dt_s": 0.05, "sim_dt_s": 0.03}, ["ctrl_dt_s", "multiple"]),
    ({"action_mode": "torque"}, ["action_mode", "torque", "wrench"]),
    ({"station_m": [3.0, -2.4, 5.0]}, ["station_m[2]", "area"]),
    ({"start": {"range_m": [12.0, 60.0]}}, ["start.range_m", "outside the area"]),
    ({"sea": {"hs_m": [2.0, 1.0]}}, ["hs_m"]),
])
def test_bad_config_values_name_the_field(over, words):
    with pytest.raises(ValueError) as err:
        load_env_config("configs/env/recovery.yaml", over)
    for w in words:
        assert w in str(err.value)


def test_a_missing_config_file_is_named():
    with pytest.raises(FileNotFoundError, match="nothere.yaml"):
        load_env_config("configs/env/nothere.yaml")
