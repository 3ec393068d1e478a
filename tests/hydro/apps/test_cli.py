"""The `auh hydro …` commands on the small synthetic database."""

import csv
import math

import numpy as np
import pytest
import yaml

from agents.cli import main
from hydro.constants import DOF_NAMES


def test_rao_csv_contract(tmp_path, tiny_db_path, tiny_db):
    out = tmp_path / "rao.csv"
    assert main(["hydro", "rao", "--position", "0", "-3", "-1.5", "--heading-deg", "90", "--db", str(tiny_db_path),
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0].keys()) == ["omega_rad_s", "dof", "amplitude", "unit", "phase_deg"]
    assert len(rows) == 6 * len(tiny_db.omegas)
    assert [r["dof"] for r in rows[:6]] == list(DOF_NAMES)
    units = {r["dof"]: r["unit"] for r in rows}
    assert units["heave"] == "m/m" and units["roll"] == "deg/m"
    assert all(-180.0 <= float(r["phase_deg"]) <= 180.0 for r in rows)
    assert (tmp_path / "rao.png").stat().st_size > 10_000


def test_rao_alone_equals_library(tmp_path, tiny_db_path, tiny_db):
    from hydro.freq.rao import auh_rao

    out = tmp_path / "alone.csv"
    main(["hydro", "rao", "--position", "2", "-4", "-2.5", "--heading-deg", "30", "--alone", "--db",
          str(tiny_db_path), "--out", str(out)])
    rows = [r for r in csv.DictReader(out.open()) if r["dof"] == "pitch"]
    w = float(rows[1]["omega_rad_s"])
    lib = auh_rao(tiny_db, (2, -4, -2.5), w, math.radians(30), alone=True)
    assert float(rows[1]["amplitude"]) == pytest.approx(abs(lib[4]) * 180 / math.pi, rel=1e-5)


def test_drift_csv_contract_and_the_library(tmp_path, tiny_db_path, tiny_db, capsys):
    from hydro.freq.drift import auh_drift
    from hydro.freq.rao import ExtraDamping

    out = tmp_path / "drift.csv"
    assert main(["hydro", "drift", "--position", "0", "-3", "-1.5", "--heading-deg", "90", "--db", str(tiny_db_path),
                 "--hs-m", "1", "--tp-s", "5", "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0].keys()) == ["omega_rad_s", "dof", "drift_earth", "drift_body", "unit"]
    assert len(rows) == 6 * len(tiny_db.omegas) and [r["dof"] for r in rows[:6]] == list(DOF_NAMES)
    assert {r["dof"]: r["unit"] for r in rows}["roll"] == "N m/m2" and rows[2]["unit"] == "N/m2"
    lib = auh_drift(tiny_db, (0.0, -3.0, -1.5), tiny_db.omegas, math.radians(90), damping=ExtraDamping(
        roll_pitch_damping_ratio=0.1))
    assert float(rows[6 + 2]["drift_earth"]) == pytest.approx(lib.earth[1, 2], rel=1e-5)
    assert float(rows[6 + 1]["drift_body"]) == pytest.approx(lib.body[1, 1], rel=1e-5, abs=1e-9)
    assert "mean load in pm Hs 1 m, Tp 5 s (earth axes)" in capsys.readouterr().out
    assert (tmp_path / "drift.png").stat().st_size > 10_000
    held = tmp_path / "held.csv"
    assert main(["hydro", "drift", "--position", "0", "-3", "-1.5", "--heading-deg", "90", "--fixed", "--db",
                 str(tiny_db_path), "--out", str(held)]) == 0
    held_rows = list(csv.DictReader(held.open()))
    assert all(r["drift_earth"] == r["drift_body"] for r in held_rows)  # nothing moves: the frames agree
    assert main(["hydro", "drift", "--position", "0", "-3", "-1.5", "--heading-deg", "90", "--hs-m", "1", "--db",
                 str(tiny_db_path), "--out", str(held)]) == 2
    assert "--hs-m and --tp-s go together" in capsys.readouterr().err


@pytest.mark.parametrize("args, match", [
    (["--position", "0", "0", "-0.5"], "inside the ship's hull"),
    (["--position", "0", "-3", "0.2"], "above the free surface"),
])
def test_rao_bad_input_exits_2(tmp_path, tiny_db_path, capsys, args, match):
    code = main(["hydro", "rao", *args, "--heading-deg", "0", "--db", str(tiny_db_path), "--out",
                 str(tmp_path / "x.csv")])
    assert code == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_station_map(tmp_path, tiny_db_path):
    out = tmp_path / "map.csv"
    assert main(["hydro", "station-map", "--db", str(tiny_db_path), "--hs-m", "0.5", "--tp-s", "4", "--z-m", "-1.5",
                 "--x-range-m", "-4", "4", "--y-range-m", "-4", "4", "--spacing-m", "2", "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert rows[0]["rank"] == "1"
    vals = [float(r["rim_index_m"]) for r in rows]
    assert vals == sorted(vals) and all(v > 0 for v in vals)
    assert len(rows) == 25  # all 5 × 5 stations are valid at z = −1.5 m (below the 0.3 m draft)
    assert (tmp_path / "map.png").exists()


def test_build_command_and_resume(tmp_path, tiny_cfg, monkeypatch):
    from hydro.bem import solve as bem

    cfg_path = tmp_path / "tiny.yaml"
    cfg_path.write_text(yaml.safe_dump(tiny_cfg.to_dict()))
    cache = tmp_path / "cache"
    out = tmp_path / "db.nc"
    assert main(["hydro", "build", "--config", str(cfg_path), "--out", str(out), "--cache", str(cache),
                 "--no-progress"]) == 0
    assert out.exists()
    pieces = bem.plan_pieces(tiny_cfg)
    # one piece per (position, frequency) of the multibody and of the AUH alone (the multibody and its AUH-alone
    # reference at every `frequency_stride`-th frequency and the last; the fine AUH alone also at every frequency of
    # its high band and at infinite frequency; the AUH alone on the multibody's mesh at every depth and frequency),
    # per ship frequency, and per (speed, position, frequency) in a current
    c = tiny_cfg
    nw, ng = c.frequencies.count, c.near_grid
    n_near = len(ng.x_m) * len(ng.y_m) * len(ng.z_m)
    n_inflow = len(c.inflow_speeds_kn) * len(c.inflow_positions_m) * c.inflow_frequencies.count
    assert (nw, ng.frequency_stride, c.near_frequency_indices) == (4, 2, [0, 2, 3])
    n_strided = 3
    n_alone = len(c.alone_z_m) * (nw + c.alone_high_frequencies.count + 1) + len(ng.z_m) * n_strided
    n_alone += len(c.alone_z_m) * nw
    assert len(pieces) == n_near * n_strided + nw + n_alone + n_inflow == 177
    assert len(list(cache.glob("*.npz"))) == len(pieces)
    # an interrupted build: one piece's result lost; the rebuild redoes only that one
    victim = sorted(cache.glob("near_*.npz"))[3]
    victim.unlink()
    lost = [p.name for p in pieces if p.key(tiny_cfg) == victim.stem]
    _, timings = bem.run_tasks(tiny_cfg, cache, n_jobs=1, progress=False)
    assert list(timings) == lost and len(lost) == 1 and "@w" in lost[0]


def test_waves_csv_contract(tmp_path):
    out = tmp_path / "sea.csv"
    assert main(["waves", "--spectrum", "pm", "--hs-m", "1", "--tp-s", "8", "--duration-s", "1800", "--dt-s", "0.1",
                 "--seed", "0", "--out", str(out), "--point", "10", "-2.4"]) == 0
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0].keys()) == ["t_s", "eta_m", "eta_m_at_10_-2.4"]
    assert len(rows) == 18001 and float(rows[-1]["t_s"]) == pytest.approx(1800.0)
    eta = [float(r["eta_m"]) for r in rows]
    assert 4 * float(np.std(eta)) == pytest.approx(1.0, rel=0.1)
    assert (tmp_path / "sea.png").exists()
    again = tmp_path / "again.csv"
    main(["waves", "--hs-m", "1", "--tp-s", "8", "--duration-s", "1800", "--dt-s", "0.1", "--seed", "0",
          "--out", str(again)])
    assert [r["eta_m"] for r in csv.DictReader(again.open())] == [r["eta_m"] for r in rows]


def test_waves_bad_input(tmp_path, capsys):
    assert main(["waves", "--hs-m", "1", "--tp-s", "0", "--out", str(tmp_path / "x.csv")]) == 2
    assert "tp_s = 0 is outside the allowed range [0.5, 40]" in capsys.readouterr().err


@pytest.mark.parametrize("z, match", [("1", r"--z-m = 1 is outside the allowed range \[-4, -1\]"),
                                      ("-9", r"--z-m = -9 is outside the allowed range")])
def test_station_map_bad_depth(tmp_path, tiny_db_path, capsys, z, match):
    code = main(["hydro", "station-map", "--db", str(tiny_db_path), "--z-m", z, "--out", str(tmp_path / "m.csv")])
    assert code == 2
    import re

    assert re.search(match, capsys.readouterr().err)


@pytest.mark.slow
def test_convergence_command(tmp_path):
    """The full mesh-convergence study (about a minute): finer levels approach the finest."""
    from hydro.bem.config import HydroConfig

    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump(HydroConfig().to_dict()))
    assert main(["hydro", "convergence", "--config", str(cfg_path), "--out", str(tmp_path / "conv")]) == 0
    rows = list(csv.DictReader((tmp_path / "conv" / "convergence.csv").open()))
    worst = {lvl: max(float(r["rel_change_vs_finest"]) for r in rows if r["level"] == lvl)
             for lvl in ("coarse", "medium", "fine")}
    assert worst["fine"] < worst["medium"] < worst["coarse"]
    assert worst["fine"] < 0.15
