"""`auh simulate`, `auh hydro rao --config` and the simulation config, on the small synthetic database."""

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.cli import main
from hydro.constants import wavenumber
from hydro.sim.config import SimConfig, load_sim_config
from hydro.sim.run import CSV_COLUMNS

ROOT = Path(__file__).resolve().parents[3]
POS = ("0", "-3", "-1.5")


@pytest.fixture
def sim_yaml(tmp_path, tiny_db_path):
    """The default config with the tiny database and a small coefficient table."""
    data = yaml.safe_load((ROOT / "configs" / "sim" / "default.yaml").open())
    data["database"] = str(tiny_db_path)
    data["table"] = {"half_width_m": 3.0, "spacing_m": 1.0, "half_height_m": 0.0}
    path = tmp_path / "sim.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _rows(path):
    return list(csv.DictReader(path.open()))


def test_simulate_csv_contract(tmp_path, sim_yaml, tiny_db):
    from hydro.freq.response import ship_motion_record
    from hydro.sim.run import regular_sea

    out = tmp_path / "run.csv"
    assert main(["simulate", "--config", str(sim_yaml), "--regular", "--omega-rad-s", "1.2", "--amplitude-m", "0.1",
                 "--heading-deg", "30", "--position", *POS, "--duration-s", "20", "--seed", "1",
                 "--out", str(out)]) == 0
    rows = _rows(out)
    assert tuple(rows[0].keys()) == CSV_COLUMNS
    assert len(rows) == 201  # 0 … 20 s every ctrl_dt_s = 0.1 s
    t = np.array([float(r["t_s"]) for r in rows])
    assert np.allclose(np.diff(t), 0.1)
    # η is the incident wave at the AUH: a cos(ωt − k(x cos β + y sin β)) at the start position early on
    k, b = wavenumber(1.2), math.radians(30)
    want = 0.1 * np.cos(1.2 * t - k * (0.0 * math.cos(b) - 3.0 * math.sin(b)))
    eta = np.array([float(r["eta_m"]) for r in rows])
    assert np.allclose(eta[:50], want[:50], atol=1e-4)
    # the ship's motions are its RAO response to the same sea
    ship = ship_motion_record(tiny_db, regular_sea(tiny_db, 1.2, 0.1, b), t)
    got = np.array([[float(r[c]) for c in CSV_COLUMNS[8:]] for r in rows])
    assert np.allclose(got[:, :3], ship[:, :3], atol=1e-5)
    assert np.allclose(got[:, 3:], np.degrees(ship[:, 3:]), atol=1e-3)
    # it starts on its steady wave response: the heave swings as much in the first 5 s as in the last 5 s
    heave = np.array([float(r["heave_m"]) for r in rows])
    assert np.ptp(heave) > 1e-3
    assert np.ptp(heave[:50]) == pytest.approx(np.ptp(heave[-50:]), rel=0.05)
    assert out.with_suffix(".png").stat().st_size > 10_000


def test_simulate_irregular_with_fixed_thrust(tmp_path, sim_yaml):
    out = tmp_path / "thrust.csv"
    assert main(["simulate", "--config", str(sim_yaml), "--spectrum", "jonswap", "--hs-m", "0.3", "--tp-s", "5",
                 "--heading-deg", "90", "--position", *POS, "--duration-s", "10", "--thrust-n", "-3", "-3", "3",
                 "3", "--out", str(out)]) == 0
    rows = _rows(out)
    assert float(rows[-1]["surge_m"]) > 0.05  # the four tangential thrusters push it forward
    assert np.isfinite([float(r["eta_m"]) for r in rows]).all()


@pytest.mark.parametrize("extra, match", [
    (["--spectrum", "pm", "--hs-m", "1", "--tp-s", "0"], "tp_s = 0"),
    (["--spectrum", "pm", "--hs-m", "-1", "--tp-s", "5"], "hs_m = -1"),
    (["--regular", "--amplitude-m", "0.1"], "--regular needs --omega-rad-s"),
    (["--regular", "--omega-rad-s", "9", "--amplitude-m", "0.1"], "omega"),
    (["--spectrum", "pm", "--hs-m", "1", "--tp-s", "5", "--thrust-n", "nan", "0", "0", "0"], "not finite"),
])
def test_simulate_bad_input_exits_2(tmp_path, sim_yaml, capsys, extra, match):
    code = main(["simulate", "--config", str(sim_yaml), "--heading-deg", "0", "--position", *POS,
                 "--duration-s", "5", *extra, "--out", str(tmp_path / "x.csv")])
    assert code == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_simulate_position_outside_the_database(tmp_path, sim_yaml, capsys):
    code = main(["simulate", "--config", str(sim_yaml), "--regular", "--omega-rad-s", "1", "--amplitude-m", "0.1",
                 "--heading-deg", "0", "--position", "40", "0", "-1.5", "--duration-s", "5",
                 "--out", str(tmp_path / "x.csv")])
    assert code == 2
    assert "position x (m) = 40" in capsys.readouterr().err


def test_simulate_too_large_a_time_step(tmp_path, sim_yaml, capsys):
    data = yaml.safe_load(sim_yaml.open())
    data.update(sim_dt_s=0.5, ctrl_dt_s=0.5)
    sim_yaml.write_text(yaml.safe_dump(data))
    code = main(["simulate", "--config", str(sim_yaml), "--regular", "--omega-rad-s", "1.9", "--amplitude-m", "0.1",
                 "--heading-deg", "0", "--position", *POS, "--duration-s", "5", "--out", str(tmp_path / "x.csv")])
    assert code == 2
    assert "sim_dt_s = 0.5 s is too large" in capsys.readouterr().err


def test_rao_with_the_simulation_config_uses_its_damping(tmp_path, sim_yaml, tiny_db):
    from hydro.freq.rao import auh_rao
    from hydro.sim.run import rao_damping

    out = tmp_path / "rao.csv"
    assert main(["hydro", "rao", "--position", *POS, "--heading-deg", "90", "--config", str(sim_yaml),
                 "--out", str(out)]) == 0
    rows = [r for r in _rows(out) if r["dof"] == "roll"]
    w = float(rows[2]["omega_rad_s"])
    damped = auh_rao(tiny_db, (0.0, -3.0, -1.5), w, math.pi / 2, damping=rao_damping(load_sim_config(sim_yaml)))
    bare = auh_rao(tiny_db, (0.0, -3.0, -1.5), w, math.pi / 2)
    assert float(rows[2]["amplitude"]) == pytest.approx(abs(damped[3]) * 180 / math.pi, rel=1e-5)
    assert abs(abs(damped[3]) - abs(bare[3])) > 1e-3 * abs(bare[3])  # the config's damping did something


def test_rao_refuses_config_and_damping_flags_together(tmp_path, sim_yaml, capsys):
    code = main(["hydro", "rao", "--position", *POS, "--heading-deg", "90", "--config", str(sim_yaml),
                 "--roll-pitch-damping-ratio", "0.2", "--out", str(tmp_path / "r.csv")])
    assert code == 2
    assert "--roll-pitch-damping-ratio and --config both set the damping" in capsys.readouterr().err


def test_default_sim_yaml_equals_dataclass_defaults():
    got, want = load_sim_config(ROOT / "configs" / "sim" / "default.yaml"), SimConfig()
    for name in ("database", "sim_dt_s", "ctrl_dt_s", "wave_ramp_s", "wave_frame_filter_s", "munk_filter_s",
                 "current", "buoyancy_engines", "table"):
        assert getattr(got, name) == getattr(want, name), name
    # the damping too, but for the calibration's interval, which only the YAML gives (an interval belongs to the
    # ratio it was measured with, so the dataclass cannot default it for any ratio a user sets)
    assert dataclasses.replace(got.damping, roll_pitch_damping_ratio_interval=None) == want.damping
    lo, hi = got.damping.roll_pitch_damping_ratio_interval
    assert lo < want.damping.roll_pitch_damping_ratio < hi
    for a, b in zip(got.thrusters, want.thrusters, strict=True):  # the YAML rounds cos 45° to 4 digits
        assert np.allclose(a.position_m, b.position_m, atol=1e-4)
        assert np.allclose(a.direction, b.direction, atol=1e-4)
        assert (a.max_thrust_n, a.time_constant_s, a.max_vector_deg) == (b.max_thrust_n, b.time_constant_s,
                                                                          b.max_vector_deg)


@pytest.mark.parametrize("data, match", [
    ({"sim_dt_s": 0.02, "ctrl_dt_s": 0.05}, "whole multiple"),
    ({"damping": {"roll_pitch_damping_ratio": 5}}, "damping.roll_pitch_damping_ratio = 5 is outside"),
    ({"damping": {"quadratic": [1, 2, 3]}}, "damping.quadratic must be 6"),
    ({"dampng": {}}, "unknown key"),
    ({"thrusters": [{"position_m": [0, 0, 0], "direction": [1, 0, 0]}]}, "four vectoring thrusters"),
    ({"thrusters": [{"position_m": [0, 0, 0], "direction": [0, 0, 1]}] * 4}, "must be horizontal"),
    ({"buoyancy_engines": [{"position_m": [0, 0, 0], "max_rate_ml_s": -1}] * 2}, "max_rate_ml_s = -1"),
    ({"current": {"speed_m_s": 9}}, "current.speed_m_s = 9"),
])
def test_bad_sim_config_names_the_field(tmp_path, data, match):
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=match):
        load_sim_config(p)


@pytest.mark.parametrize("position, why", [(("0", "-3", "-1.5"), "broke the surface"),
                                           (("0", "0", "-1.5"), "touched the ship's hull")])
def test_simulate_stops_where_the_auh_surfaces_or_hits_the_hull(tmp_path, sim_yaml, capsys, position, why):
    """With both buoyancy engines at +500 ml the AUH rises (≈ 0.14 m/s): beside the ship it breaks the
    surface, under it it meets the keel; the CSV ends with the first record in contact and the command
    exits 1."""
    out = tmp_path / "rise.csv"
    code = main(["simulate", "--config", str(sim_yaml), "--regular", "--omega-rad-s", "1.0", "--amplitude-m", "0.01",
                 "--heading-deg", "0", "--position", *position, "--duration-s", "40", "--buoyancy-ml", "500", "500",
                 "--out", str(out)])
    assert code == 1
    assert why in capsys.readouterr().err
    rows = _rows(out)
    assert 20 < len(rows) < 401
    tops = [-1.5 + float(r["heave_m"]) + 0.037 + 0.22 for r in rows[-2:]]
    limit = 0.0 if why == "broke the surface" else -0.3  # the surface, or the tiny ship's keel
    assert tops[0] < limit <= tops[1]  # the last row is the first in contact
