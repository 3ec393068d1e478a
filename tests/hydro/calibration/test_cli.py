"""``auh calibrate``, ``auh calibrate synth`` and ``auh calibrate effects``: the file and JSON contracts."""

import json

import pandas as pd
import pytest

from agents.cli import main
from hydro.calibration.case import load_case
from tests.conftest import ROOT
from tests.hydro.calibration.conftest import SYNTH, TABLE4


def test_effects_prints_the_library(capsys):
    assert main(["calibrate", "effects"]) == 0
    lib = json.loads(capsys.readouterr().out)
    for e in lib:
        assert set(e) >= {"id", "description", "parameters"}
        assert all(set(p) >= {"name", "unit", "lower", "upper"} for p in e["parameters"])
    assert lib[0]["parameters"][0]["name"] == "damping_ratio"


@pytest.fixture(scope="module")
def synth_csv(tmp_path_factory):
    out = tmp_path_factory.mktemp("synth") / "data.csv"
    assert main(["calibrate", "synth", "--case", str(SYNTH), "--effect", "roll_linear_damping", "--param",
                 "damping_ratio=0.12", "--noise", "deg/m=0.5", "--noise", "m/m=0.005", "--seed", "7",
                 "--out", str(out)]) == 0
    return out


def test_synth_writes_every_condition_with_phases(synth_csv):
    df = pd.read_csv(synth_csv, comment="#")
    case = load_case(SYNTH)
    assert len(df) == len(case.periods_s) * len(case.wave_heights_m) * len(case.dofs)
    assert {"period_s", "wave_height_m", "dof", "rao", "unit", "phase_deg", "sigma"} <= set(df.columns)
    assert set(df["wave_height_m"]) == {0.1, 0.2}
    assert set(df["unit"]) == {"deg/m", "m/m"}
    assert (df.loc[df.unit == "deg/m", "sigma"] == 0.5).all()
    assert "roll_linear_damping" in synth_csv.read_text().splitlines()[1]


def test_synth_single_noise_value_applies_in_every_unit(tmp_path):
    out = tmp_path / "d.csv"
    assert main(["calibrate", "synth", "--case", str(SYNTH), "--noise", "0.01", "--seed", "1", "--out", str(out)]) == 0
    assert (pd.read_csv(out, comment="#")["sigma"] == 0.01).all()


def test_calibrate_writes_the_report_contract(synth_csv, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["calibrate", "--case", str(SYNTH), "--data", str(synth_csv), "--out", str(out), "--no-progress"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert rep["verdict"] == "named"
    assert 0 < rep["final_error"] < rep["baseline_error"]
    (e,) = rep["effects"]
    assert e["id"] == "roll_linear_damping" and set(e) >= {"id", "parameters", "ci", "evidence"}
    assert e["parameters"]["damping_ratio"] == pytest.approx(0.12, rel=0.1)
    assert "damping_ratio" in e["ci"]
    for f in ("report.md", "before_after.png", "time_domain.png", "corrected_case.yaml", "sim_config.yaml"):
        assert (out / f).stat().st_size > 200
    td = rep["time_domain"]  # the named effects in the time domain: as in the frequency domain where runs settle
    assert set(td["variants"]) <= {k.removeprefix("td_") for k in td["error"]}
    assert len(td["conditions"]) == rep["n_conditions"]
    settled = [r for r in td["conditions"] if round(r["period_s"], 6) not in
               {round(p, 6) for p in td["unsettled"]["named"]}]
    assert settled and all(r["td_named"] == pytest.approx(r["fd_named"], rel=1e-3) for r in settled)
    assert td["unsettled"]["named"]  # this synthetic vehicle has no pitch damping: its resonance never settles
    assert "## In the time domain" in (out / "report.md").read_text()
    # the calibrated damping reaches the simulator: a complete config it reads as it is
    from hydro.sim.config import load_sim_config

    sim, default = load_sim_config(out / "sim_config.yaml"), load_sim_config(ROOT / "configs" / "sim" / "default.yaml")
    assert sim.damping.roll_pitch_damping_ratio == pytest.approx(e["parameters"]["damping_ratio"], rel=1e-9)
    assert sim.damping.roll_pitch_damping_ratio != default.damping.roll_pitch_damping_ratio
    lo, hi = sim.damping.roll_pitch_damping_ratio_interval  # the envs draw within the calibration's interval
    assert [lo, hi] == pytest.approx(e["ci"]["damping_ratio"], rel=1e-9)
    assert sim.damping.quadratic[3:5] == (0.0, 0.0)  # a ratio fitted alone: the data needed no quadratic drag
    assert sim.database == default.database and sim.thrusters == default.thrusters
    header = [x for x in (out / "sim_config.yaml").read_text().splitlines() if x.startswith("#")]
    assert any("roll_pitch_damping_ratio" in x and "roll_linear_damping" in x for x in header)
    assert "named" in capsys.readouterr().out
    # the corrected model explains the same data: calibrating against it finds nothing left
    again = tmp_path / "again"
    assert main(["calibrate", "--case", str(out / "corrected_case.yaml"), "--data", str(synth_csv), "--out",
                 str(again), "--no-progress"]) == 0
    assert json.loads((again / "report.json").read_text())["verdict"] == "no_discrepancy"


def test_table4_command(tmp_path):
    out = tmp_path / "t4"
    assert main(["calibrate", "--case", str(TABLE4), "--data", str(ROOT / "data" / "measured" / "table4_roll.csv"),
                 "--out", str(out), "--no-progress"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert rep["baseline_error"] > rep["final_error"]
    assert rep["conditions"][5]["measured"] == pytest.approx(82.2)
    # every step taken predicts the left-out periods no worse than the one before; one the BIC wanted is refused
    # on Table 4 (three effects on nine points) and the leave-one-out figure is the better for it
    taken = [st["loo_error"] for st in rep["steps"] if st["accepted"]]
    assert all(b <= a * 1.02 for a, b in zip([rep["baseline_error"], *taken], taken, strict=False))
    refused = [st for st in rep["steps"] if st["loo_rejected"]]
    assert refused and rep["loo_error"] < refused[0]["loo_error"]
    assert rep["loo_error"] == pytest.approx(taken[-1])


@pytest.mark.parametrize("argv, match", [
    (["--effect", "heave_magic", "--param", "x=1"], "unknown effect"),
    (["--effect", "roll_linear_damping", "--param", "zeta=0.1"], "unknown parameter"),
    (["--effect", "roll_linear_damping", "--param", "damping_ratio=5"], "physical bounds"),
    (["--noise", "furlong/m=1"], "unit 'furlong/m' unknown"),
])
def test_synth_bad_input(tmp_path, capsys, argv, match):
    code = main(["calibrate", "synth", "--case", str(SYNTH), "--seed", "1", "--out", str(tmp_path / "x.csv"), *argv])
    assert code == 2
    assert match in capsys.readouterr().err


def test_param_before_effect_is_an_error(tmp_path):
    with pytest.raises(SystemExit):
        main(["calibrate", "synth", "--case", str(SYNTH), "--param", "a=1", "--seed", "1", "--out", str(tmp_path)])


def test_calibrate_needs_its_options(capsys):
    assert main(["calibrate", "--case", str(SYNTH)]) == 2
    assert "--data" in capsys.readouterr().err


def test_simulated_time_series_name_the_hidden_drag(tmp_path, capsys):
    """Series from the time-domain model (drag as |v|v, noise per sample) through the time-series path: the
    frequency-domain fit names the drag hidden in them and sizes it."""
    damped = ROOT / "configs" / "calibration" / "flume_synthetic_damped.yaml"
    series = tmp_path / "series.csv"
    assert main(["calibrate", "simulate", "--case", str(damped), "--effect", "roll_quadratic_damping", "--param",
                 "coefficient=30", "--seed", "4", "--out", str(series)]) == 0
    df = pd.read_csv(series, comment="#")
    assert {"run", "t_s", "eta_m", "roll_deg", "pitch_deg", "heave_m"} <= set(df.columns)
    assert df["run"].nunique() == 18
    out = tmp_path / "rep"
    assert main(["calibrate", "--case", str(damped), "--data", str(series), "--out", str(out), "--no-progress",
                 "--no-time-domain"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert [e["id"] for e in rep["effects"]] == ["roll_quadratic_damping"]
    assert rep["effects"][0]["parameters"]["coefficient"] == pytest.approx(30.0, rel=0.05)
    assert "time_domain" not in rep


def test_simulate_refuses_runs_that_do_not_settle(tmp_path, capsys):
    assert main(["calibrate", "simulate", "--case", str(TABLE4), "--seed", "1", "--out", str(tmp_path / "x.csv")]) == 2
    assert "did not settle" in capsys.readouterr().err
