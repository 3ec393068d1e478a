"""Measured data: RAO tables (validation, units, round trip) and time series (first-harmonic analysis)."""

import math

import numpy as np
import pytest

from hydro.calibration.case import load_case
from hydro.calibration.data import read_measurements, read_rao_table, read_time_series, write_rao_table
from tests.hydro.calibration.conftest import SYNTH, TABLE4

HEADER = "period_s,wave_height_m,dof,rao,unit,phase_deg,sigma\n"


@pytest.fixture(scope="module")
def case():
    return load_case(SYNTH)


def _write(tmp_path, text, name="d.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_table4_file_reads_in_si_with_the_cases_uncertainty():
    c = load_case(TABLE4)
    o = read_rao_table(TABLE4.parents[2] / "data" / "measured" / "table4_roll.csv", c)
    assert o.n == 9 and not o.has_phase.any() and np.isnan(o.wave_height).all()
    assert o.amplitude[5] == pytest.approx(math.radians(82.2))
    assert o.period_s[0] == pytest.approx(1.0)
    # σ = √((1 deg/m)² + (5 % of the value)²)
    assert o.sigma[5] == pytest.approx(math.radians(math.hypot(1.0, 0.05 * 82.2)))


def test_round_trip_with_phases_and_sigma(tmp_path, case):
    p = _write(tmp_path, HEADER + "2.0,0.1,roll,30.0,deg/m,-45.0,0.5\n2.0,0.1,heave,0.4,m/m,10.0,0.01\n"
                                  "2.0,0.2,roll,28.0,deg/m,-40.0,0.5\n")
    o = read_rao_table(p, case)
    assert o.value[0] == pytest.approx(math.radians(30.0) * np.exp(-1j * math.radians(45.0)))
    assert o.sigma[1] == pytest.approx(0.01)
    q = write_rao_table(o, tmp_path / "again.csv", header="round trip")
    o2 = read_rao_table(q, case)
    np.testing.assert_allclose(o2.value, o.value, rtol=1e-7)
    np.testing.assert_allclose(o2.sigma, o.sigma, rtol=1e-7)
    assert q.read_text().startswith("# round trip")


def test_omega_column_instead_of_period(tmp_path, case):
    p = _write(tmp_path, "omega_rad_s,dof,rao,unit\n3.14159265,roll,20,deg/m\n")
    assert read_rao_table(p, case).period_s[0] == pytest.approx(2.0)


@pytest.mark.parametrize("text, match", [
    ("period_s,dof,unit\n1,roll,deg/m\n", r"missing column\(s\) \['rao'\]"),
    ("dof,rao,unit\nroll,1,deg/m\n", "missing column period_s"),
    ("period_s,dof,rao,unit\n1,twist,3,deg/m\n", "unknown dof"),
    ("period_s,dof,rao,unit\n0,roll,3,deg/m\n", "period_s must be positive"),
    ("period_s,dof,rao,unit\n-1.5,roll,3,deg/m\n", "period_s must be positive"),
    ("period_s,dof,rao,unit\n1,roll,3,deg/m\n1,roll,4,deg/m\n", "duplicated condition"),
    ("period_s,dof,rao,unit\n1,heave,3,deg/m\n", "does not fit dof"),
    ("period_s,dof,rao,unit\n1,roll,3,furlong\n", "unit 'furlong' unknown"),
    ("period_s,dof,rao,unit\n1,roll,-3,deg/m\n", "non-negative"),
    ("period_s,dof,rao,unit,sigma\n1,roll,3,deg/m,0\n", "sigma must be positive"),
])
def test_bad_tables_say_what_is_wrong(tmp_path, case, text, match):
    with pytest.raises(ValueError, match=match):
        read_rao_table(_write(tmp_path, text), case)


def _series(tmp_path, period=2.0, amp=0.05, rao_deg=30.0, phase_deg=-60.0, offset_deg=0.0, noise=0.0, seconds=40.0,
            seed=0, dt=0.02):
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, seconds, dt)
    w = 2 * math.pi / period
    eta = amp * np.cos(w * t) + noise * 0.01 * rng.standard_normal(len(t))
    roll = rao_deg * amp * np.cos(w * t + math.radians(phase_deg)) + offset_deg + noise * rng.standard_normal(len(t))
    heave = 0.45 * amp * np.cos(w * t + 0.3)
    p = tmp_path / f"ts_{period}_{seed}.csv"
    np.savetxt(p, np.stack([t, eta, roll, heave], 1), delimiter=",", header="t_s,eta_m,roll_deg,heave_m",
               comments="")
    return p


def test_first_harmonic_recovers_amplitude_phase_and_ignores_a_constant_bias(tmp_path, case):
    """A sensor's constant offset has no first harmonic: the RAO is the same with and without it."""
    o = read_time_series(_series(tmp_path, offset_deg=3.0), case)
    roll = o.value[o.dof == 3][0]
    assert abs(roll) == pytest.approx(math.radians(30.0), rel=1e-6)
    assert math.degrees(np.angle(roll)) == pytest.approx(-60.0, abs=1e-4)
    assert o.wave_height[0] == pytest.approx(0.1, rel=1e-6)
    assert o.period_s[0] == pytest.approx(2.0, rel=1e-6)
    heave = o.value[o.dof == 2][0]
    assert heave == pytest.approx(0.45 * np.exp(0.3j), rel=1e-6)


def test_uncertainty_from_the_spread_across_cycles(tmp_path, case):
    """With noise, the reported σ matches the scatter of the estimate over independent records (within 50 %)."""
    est, sig = [], []
    for seed in range(12):
        o = read_time_series(_series(tmp_path, noise=0.2, seed=seed, period=1.7), case)
        r = o.value[o.dof == 3][0]
        est.append(r)
        sig.append(o.sigma[o.dof == 3][0])
    est = np.array(est)
    scatter = math.sqrt(0.5 * (est.real.var(ddof=1) + est.imag.var(ddof=1)))
    assert np.median(sig) == pytest.approx(scatter, rel=0.5)
    assert abs(np.mean(est)) == pytest.approx(math.radians(30.0), rel=0.02)


def test_short_or_bad_series_are_refused(tmp_path, case):
    with pytest.raises(ValueError, match="whole wave cycles"):
        read_time_series(_series(tmp_path, seconds=5.0, period=2.0), case)
    p = tmp_path / "bad.csv"
    p.write_text("t_s,eta_m,roll_m\n0,0,0\n0.1,0,0\n")
    with pytest.raises(ValueError, match="is not a motion"):
        read_time_series(p, case)
    p.write_text("t_s,roll_deg\n0,0\n")
    with pytest.raises(ValueError, match="eta_m"):
        read_time_series(p, case)


def test_mixed_files_are_joined(tmp_path, case):
    o = read_measurements([_series(tmp_path, period=2.0), _series(tmp_path, period=3.0, seed=1),
                           _write(tmp_path, "period_s,dof,rao,unit\n4,roll,20,deg/m\n", "t.csv")], case)
    assert o.n == 5 and o.has_phase.sum() == 4
    with pytest.raises(FileNotFoundError):
        read_measurements([tmp_path / "nope.csv"], case)


@pytest.mark.parametrize("start_s", [0.0, 0.37, 1.1])
def test_higher_harmonics_do_not_leak_into_the_first(tmp_path, case, start_s):
    """A second-order wave at the gauge and a motion that follows only its first harmonic: the first harmonics'
    ratio is 1 wherever the record starts, and a slow drift beside them changes nothing."""
    t = np.arange(start_s, start_s + 60.0, 0.05)
    w = 2 * math.pi / 3.0
    eta = 0.05 * np.cos(w * t) + 0.009 * np.cos(2 * w * t + 0.4) + 0.002 * np.cos(3 * w * t + 1.0)
    heave = 0.05 * np.cos(w * t) + 0.01 + 0.002 * t + 1e-4 * t**2
    p = tmp_path / "h.csv"
    np.savetxt(p, np.stack([t, eta, heave], 1), delimiter=",", header="t_s,eta_m,heave_m", comments="")
    o = read_time_series(p, case)
    assert o.value[0] == pytest.approx(1.0, abs=1e-4)
    assert o.wave_height[0] == pytest.approx(0.1, rel=1e-4)
