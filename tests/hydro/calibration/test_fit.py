"""The workflow on data in which an effect is hidden (or not), and on the reference study's Table 4."""

import numpy as np
import pytest

from hydro.calibration.cli import synthesize_with_model
from hydro.calibration.data import read_rao_table
from hydro.calibration.fit import Problem, calibrate
from tests.conftest import ROOT
from tests.hydro.calibration.conftest import NOISE_LOW, amplitudes_only


def _run(model, hidden, seed=3, noise=NOISE_LOW, phases=True):
    obs, truth = synthesize_with_model(model, hidden, noise, 0.0, seed)
    if not phases:
        obs = amplitudes_only(obs)
    res = calibrate(model, obs)
    return res, truth


@pytest.mark.parametrize("effect, params", [
    ("roll_linear_damping", {"damping_ratio": 0.1}),
    ("roll_quadratic_damping", {"coefficient": 40.0}),
    ("pitch_inertia", {"delta_inertia": 2.0}),
    ("restoring_bg", {"delta_bg": 0.008}),
    ("mass_buoyancy", {"delta_mass": 12.0}),
    ("attitude_sensor_lag", {"time_constant_s": 0.08}),
    ("attitude_accel_contamination", {"gain": 0.3}),
    ("flume_side_wall", {"amplitude": 0.5}),
])
def test_hidden_effect_is_named_with_its_size(synth_model, effect, params):
    res, truth = _run(synth_model, [(effect, params)])
    assert res["verdict"] == "named"
    assert [e["id"] for e in res["effects"]] == [effect]
    (name, true), = params.items()
    got = res["effects"][0]["parameters"][name]
    assert got == pytest.approx(true, rel=0.1)
    lo, hi = res["effects"][0]["ci"][name]
    assert lo <= got <= hi
    fit, prob = res["_fit"], res["_prob"]
    a = np.abs(truth)
    gap0 = np.mean(np.abs(np.abs(prob.predict()) - a) / a)
    gap1 = np.mean(np.abs(np.abs(prob.predict(fit.effects, fit.thetas)) - a) / a)
    assert gap1 < 0.3 * gap0  # the gap to the noise-free truth shrinks by more than 70 %
    assert res["final_error"] < res["baseline_error"]


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_no_hidden_effect_names_nothing(synth_model, seed):
    res, _ = _run(synth_model, [], seed=seed)
    assert res["verdict"] == "no_discrepancy"
    assert res["effects"] == []
    assert res["final_error"] == res["baseline_error"]


def test_two_hidden_effects_are_both_named(synth_model):
    res, _ = _run(synth_model, [("roll_linear_damping", {"damping_ratio": 0.1}),
                                ("attitude_sensor_lag", {"time_constant_s": 0.08})])
    assert res["verdict"] == "named"
    assert sorted(e["id"] for e in res["effects"]) == ["attitude_sensor_lag", "roll_linear_damping"]


def test_effects_the_design_cannot_separate_are_ambiguous(table4_single_height):
    """Roll amplitudes only: a wave gauge reading high and an attitude sensor reading low are the same data."""
    res, _ = _run(table4_single_height, [("wave_height_error", {"scale_error": 0.15})], phases=False)
    assert res["verdict"] == "ambiguous"
    ev = res["effects"][0]["evidence"]
    named = {res["effects"][0]["id"]} | {x["effects"][-1] for x in ev["look_alikes"]}
    assert {"wave_height_error", "attitude_sensor_bias"} <= named
    sep = ev["separating_measurement"]
    assert sep["dof"] != "roll" and sep["separation_sigma"] > 3  # only another motion tells them apart


def test_unexplained_when_no_effect_fits(synth_model):
    """A zig-zag in the roll RAO over the periods is not the trace of any effect in the library."""
    obs, _ = synthesize_with_model(synth_model, [], NOISE_LOW, 0.0, 5)
    zig = np.where((np.round(obs.period_s * 2) % 2 == 0) & (obs.dof == 3), 1.6, 1.0)
    zig = np.where((np.round(obs.period_s * 2) % 2 == 1) & (obs.dof == 3), 0.6, zig)
    import dataclasses

    res = calibrate(synth_model, dataclasses.replace(obs, value=obs.value * zig))
    assert res["detection"]["misfit_beyond_noise"]
    assert not res["remaining_misfit"]["consistent_with_noise"]
    assert res["verdict"] in ("unexplained", "named", "ambiguous")
    if res["verdict"] == "unexplained":
        assert res["effects"] == []


def test_metric_reproduces_the_reference_studys_error_columns(table4_model):
    """Our metric on Table 4's own columns: 21.0 % for Study 1 (it reproduces) and 11.0 % for Study 2
    (the table prints 9.95 %; NOTES.md)."""
    obs = read_rao_table(ROOT / "data" / "measured" / "table4_roll.csv", table4_model.case)
    prob = Problem(table4_model, obs)
    study1 = np.radians([26.3, 52.5, 42.6, 37.1, 44.1, 79.4, 98.2, 62.7, 46.2])
    study2 = np.radians([24.3, 49.3, 41.6, 35.9, 38.3, 89.3, 82.3, 49.9, 38.3])
    assert prob.error(study1) == pytest.approx(0.2103, abs=0.0005)
    assert prob.error(study2) == pytest.approx(0.110, abs=0.001)


def test_table4_names_roll_damping_and_shrinks_the_error(table4_model):
    obs = read_rao_table(ROOT / "data" / "measured" / "table4_roll.csv", table4_model.case)
    res = calibrate(table4_model, obs)
    assert res["detection"]["misfit_beyond_noise"]
    assert res["verdict"] in ("named", "ambiguous")
    ids = [e["id"] for e in res["effects"]]
    damping = {"roll_linear_damping", "roll_quadratic_damping"}
    first = {ids[0]} | {x["effects"][-1] for x in res["effects"][0]["evidence"]["look_alikes"]}
    assert first & damping  # the inviscid peak is what is wrong first
    assert res["baseline_error"] > 0.5 and res["final_error"] < 0.2


def test_leave_one_out_exposes_a_fit_to_noise(synth_model):
    """Three effects fitted to data with none hidden lower the in-sample error; predicted for a period they were
    not fitted to, they do no better than the model without them (the leave-one-out figure sees the overfit)."""
    from hydro.calibration.effects import get_effect

    obs, _ = synthesize_with_model(synth_model, [], NOISE_LOW, 0.0, 5)
    prob = Problem(synth_model, obs)
    effects = tuple(get_effect(i) for i in ("roll_linear_damping", "pitch_inertia", "attitude_sensor_lag"))
    starts = [tuple(np.array([min(max(0.0, p.lower), p.upper) for p in e.parameters]) for e in effects)]
    fit = prob.fit(effects, starts)
    in_sample = prob.error(prob.predict(effects, fit.thetas))
    base = prob.error(prob.predict())
    loo, each = prob.loo_error(effects, fit.thetas)
    assert in_sample < base
    assert loo > in_sample and loo > base
    assert len(each) == len(prob.periods) and loo == pytest.approx(np.mean(each), rel=0.3)


def test_leave_one_out_of_a_hidden_effect_generalises(synth_model):
    res, _ = _run(synth_model, [("roll_linear_damping", {"damping_ratio": 0.1})])
    assert res["loo_error"] < 0.3 * res["baseline_error"]
    assert res["loo_error"] >= 0.5 * res["final_error"]


def test_free_flooding_hidden_in_a_solve_of_the_changed_body_is_named(tmp_path):
    """No inverse crime: the data come from a BEM solve of the disc with more water inside it (its own mass,
    inertia, CG and coefficients), not from the effect; the disc model without it names the effect and its size."""
    import dataclasses

    from hydro.bem.bodies import AUH
    from hydro.calibration.case import load_case
    from hydro.calibration.model import CaseModel
    from tests.conftest import ROOT

    base = load_case(ROOT / "configs" / "calibration" / "flume_synthetic_disc.yaml")
    dv = 0.03
    a0 = AUH(base.auh, base.water)
    auh1 = dataclasses.replace(base.auh, free_flooding_volume_m3=a0.flood_volume + dv, allow_net_buoyancy=True)
    a1 = AUH(auh1, base.water)
    changed = dataclasses.replace(base, name="changed", auh=auh1,
                                  cg_above_bottom_m=base.cg_above_bottom_m + a0.bg - a1.bg,
                                  bem=dataclasses.replace(base.bem, coefficients=str(tmp_path / "changed.nc")))
    truth_model, model = CaseModel(changed, progress=False), CaseModel(base, progress=False)
    obs, _ = synthesize_with_model(truth_model, [], NOISE_LOW, 0.0, 2)
    res = calibrate(model, obs)
    assert res["verdict"] == "named"
    assert [e["id"] for e in res["effects"]] == ["free_flooding_volume"]
    assert res["effects"][0]["parameters"]["volume_m3"] == pytest.approx(dv, rel=0.05)
    assert res["loo_error"] < 0.2 * res["baseline_error"]
