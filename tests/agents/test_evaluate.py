"""The evaluation harness, the leaderboard and their commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.cli import main
from agents.evaluate import METRICS, SPECTRUM_SAMPLES, evaluate, load_scenarios, spectrum, wilson_interval, write_json
from agents.leaderboard import load_results, markdown
from agents.policies import policy_factory

SMALL = """
env_id: auh_gym/AUHRecovery-v6
episodes: 2
seed: 5
scenarios:
  - name: calm
    options: {hs_m: 0.0, tp_s: 6.0, current_speed_m_s: 0.0, start_m: [3.0, -14.0, -2.0]}
  - name: following
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 0.0, start_m: [3.0, -14.0, -2.0]}
    overrides: {time_limit_s: 120.0}
"""


@pytest.fixture(scope="module")
def scen_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("eval") / "small.yaml"
    p.write_text(SMALL)
    return p


@pytest.fixture(scope="module")
def results(scen_file):
    sc = load_scenarios(scen_file)
    return {name: evaluate(name, policy_factory(name)[1], sc, progress=False) for name in ("pid", "random")}


def test_results_hold_every_metric_for_every_scenario(results):
    for doc in results.values():
        assert set(doc["scenarios"]) == {"calm", "following"} and doc["episodes"] == 2 and doc["seed"] == 5
        for r in doc["scenarios"].values():
            for k in METRICS:
                assert k in r
            assert 0.0 <= r["success_rate"] <= 1.0 and sum(r["outcomes"].values()) == 2
            assert len(r["per_episode"]) == 2 and [e["seed"] for e in r["per_episode"]] == [5, 6]
        for k in METRICS:
            assert k in doc["overall"]


def test_pid_succeeds_where_random_actions_do_not(results):
    pid, rnd = results["pid"]["scenarios"], results["random"]["scenarios"]
    assert pid["calm"]["success_rate"] == 1.0 and rnd["calm"]["success_rate"] == 0.0
    assert pid["calm"]["time_to_station_s"] is not None and pid["calm"]["rms_position_m"] < 1.0
    assert pid["calm"]["energy_used"] > 0.0
    assert pid["following"]["rms_roll_deg"] > pid["calm"]["rms_roll_deg"]  # waves roll the AUH


def test_the_same_seeds_give_the_same_results(scen_file, results):
    again = evaluate("pid", policy_factory("pid")[1], load_scenarios(scen_file), progress=False)
    assert again["scenarios"]["calm"]["per_episode"] == results["pid"]["scenarios"]["calm"]["per_episode"]


def test_leaderboard_ranks_and_writes_markdown_and_plots(results, tmp_path):
    paths = [write_json(doc, tmp_path / f"{n}.json") for n, doc in results.items()]
    assert not list(tmp_path.glob(".*"))  # the atomic write left no temp file
    table = markdown(load_results(paths))
    first_row = table.splitlines()[2]
    assert first_row.startswith("| pid |")  # the better success rate ranks first
    assert "| calm |" in table
    out = tmp_path / "board"
    assert main(["leaderboard", *map(str, paths), "--out", str(out)]) == 0
    assert (out / "leaderboard.md").is_file() and (out / "trajectories.png").stat().st_size > 5000
    assert (out / "station_motion.png").is_file() and (out / "success.png").stat().st_size > 5000
    lo, hi = results["pid"]["overall"]["success_ci"]
    assert f"[{100 * lo:.0f}–{100 * hi:.0f}]" in table.splitlines()[2]


@pytest.mark.parametrize("n", [1, 2, 8, 16, 80])
def test_the_wilson_interval_is_scipys(n):
    from scipy.stats import binomtest

    for k in range(n + 1):
        ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx([ref.low, ref.high], abs=1e-12)


def test_the_wilson_interval_holds_the_rate_and_narrows_with_episodes():
    for n in (4, 16, 64):
        lo, hi = wilson_interval(n // 4, n)
        assert 0.0 <= lo < 0.25 < hi <= 1.0
    assert wilson_interval(0, 8)[0] == 0.0 and wilson_interval(8, 8)[1] == 1.0
    widths = [np.diff(wilson_interval(n // 2, n))[0] for n in (8, 16, 64)]
    assert widths[0] > widths[1] > widths[2]
    with pytest.raises(ValueError, match="successes = 3 of n = 2"):
        wilson_interval(3, 2)


def test_the_spectrum_keeps_the_variance_and_finds_the_wave():
    dt, w0, amp = 0.1, 1.2, 3.0
    t = np.arange(3000) * dt
    x = amp * np.sin(w0 * t) + 0.5  # a mean the spectrum leaves out
    omega, s = spectrum(x, dt)
    assert np.trapezoid(s, omega) == pytest.approx(amp**2 / 2, rel=0.02)  # Parseval: the variance
    assert abs(omega[np.argmax(s)] - w0) <= omega[1] - omega[0]
    assert spectrum(x[:SPECTRUM_SAMPLES - 1], dt) is None


def test_the_results_hold_the_relative_roll_spectra_and_the_leaderboard_draws_them(tmp_path):
    p = tmp_path / "hold.yaml"
    p.write_text(SMALL.split("scenarios:")[0].replace("episodes: 2", "episodes: 1") + """scenarios:
  - name: hold
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 90.0, start_m: [3.0, -8.0, -2.0]}
    overrides: {time_limit_s: 200.0, success: {terminate: false}}
""")
    doc = evaluate("pid", policy_factory("pid")[1], load_scenarios(p), progress=False)
    r = doc["scenarios"]["hold"]
    sp, ep = r["spectra"], r["per_episode"][0]
    assert sp is not None and sp["episodes"] == 1 and len(sp["omega_rad_s"]) == len(sp["roll_deg2_s_rad"])
    var = np.trapezoid(sp["roll_deg2_s_rad"], sp["omega_rad_s"])  # the variance below 5 rad/s
    assert 0.8 * ep["rms_roll_deg"] ** 2 < var < 1.2 * ep["rms_roll_deg"] ** 2, (var, ep["rms_roll_deg"] ** 2)
    assert 0.5 < sp["omega_rad_s"][int(np.argmax(sp["roll_deg2_s_rad"]))] < 2.5  # the 5 s sea's band, not 0
    out = tmp_path / "board"
    assert main(["leaderboard", str(write_json(doc, tmp_path / "pid.json")), "--out", str(out)]) == 0
    assert (out / "roll_pitch_spectra.png").stat().st_size > 5000


def test_results_carry_the_success_interval(results):
    for doc in results.values():
        for r in [*doc["scenarios"].values(), doc["overall"]]:
            lo, hi = r["success_ci"]
            assert 0.0 <= lo <= r["success_rate"] <= hi <= 1.0


def test_evaluate_command_writes_json(scen_file, tmp_path, capsys):
    out = tmp_path / "lqr.json"
    assert main(["evaluate", "--policy", "lqr", "--scenarios", str(scen_file), "--episodes", "1", "--out", str(out),
                 "--no-progress"]) == 0
    doc = json.loads(out.read_text())
    assert doc["policy"] == "lqr" and doc["episodes"] == 1
    assert "lqr: success" in capsys.readouterr().out


@pytest.mark.parametrize(("argv", "words"), [
    (["--policy", "mpcc"], ["mpcc", "pid"]),
    (["--policy", "pid", "--scenarios", "configs/eval/none.yaml"], ["none.yaml", "not found"]),
])
def test_bad_evaluate_input_exits_2_with_one_line(argv, words, tmp_path, capsys):
    assert main(["evaluate", *argv, "--out", str(tmp_path / "x.json"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err


@pytest.mark.parametrize(("text", "words"), [
    ("scenarios: []\n", ["non-empty"]),
    ("bogus: 1\nscenarios: [{name: a}]\n", ["bogus"]),
    ("scenarios: [{name: a}, {name: a}]\n", ["twice"]),
    ("scenarios: [{name: a, option: {}}]\n", ["scenario 0"]),
])
def test_bad_scenario_files_are_named(text, words, tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    with pytest.raises(ValueError) as err:
        load_scenarios(p)
    for w in words:
        assert w in str(err.value)


def test_an_unknown_scenario_option_is_named(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("episodes: 1\nscenarios: [{name: a, options: {wave_height_m: 1.0}}]\n")
    with pytest.raises(ValueError, match="wave_height_m"):
        evaluate("pid", policy_factory("pid")[1], load_scenarios(p), progress=False)


def test_results_of_different_scenario_sets_are_not_compared(results, tmp_path):
    a = dict(results["pid"])
    b = dict(results["random"], scenario_file="other.yaml")
    with pytest.raises(ValueError, match="different scenario sets"):
        load_results([write_json(a, tmp_path / "a.json"), write_json(b, tmp_path / "b.json")])
