"""The flume case in the time domain: truths it must keep.

- Linear terms: the settled motion of the time integration equals the frequency domain's complex solve (an
  independent route: Runge-Kutta from rest and a harmonic fit against a 6 x 6 linear solve).
- Quadratic drag as |v|v: its first harmonic agrees with Lloyd's equivalent linearisation to the describing
  function's accuracy, and differs from the undragged motion by far more.
- The instruments in time: an accelerometer-aided tilt read from the recorded accelerations, a sensor's lag and a
  wave gauge that reads high give what the frequency domain's instrument model gives.
- An undamped resonance does not settle, and says so.
"""

import math

import numpy as np
import pytest

from hydro.calibration.data import harmonics
from hydro.calibration.effects import get_effect
from hydro.calibration.fit import fill_terms
from hydro.calibration.timedomain import add_sim_damping, simulate_runs, time_domain_response
from hydro.sim.config import DampingConfig


def _terms(model, cond, *effects):
    return fill_terms(model, [(get_effect(i), get_effect(i).check(p)) for i, p in effects], cond)


@pytest.fixture(scope="module")
def table4(table4_model):
    per = np.array(table4_model.case.periods_s)
    return table4_model, table4_model.at(2 * math.pi / per), np.full(len(per), 0.075)


def test_linear_motion_equals_the_frequency_domain(table4):
    model, cond, amp = table4
    t = _terms(model, cond, ("roll_linear_damping", {"damping_ratio": 0.1}))
    td, settled = time_domain_response(model, cond, amp, t)
    fd = model.respond(cond, amp, t)
    assert settled.all()
    assert np.abs(td[:, 3] - fd[:, 3]).max() < 1e-4 * np.abs(fd[:, 3]).max()
    assert np.abs(td[:, 1] - fd[:, 1]).max() < 1e-4 * np.abs(fd[:, 1]).max()  # sway, the coupled DOF


def test_quadratic_drag_in_time_agrees_with_its_equivalent_linearisation(table4):
    model, cond, amp = table4
    lin = _terms(model, cond, ("roll_linear_damping", {"damping_ratio": 0.05}))
    t = _terms(model, cond, ("roll_linear_damping", {"damping_ratio": 0.05}),
               ("roll_quadratic_damping", {"coefficient": 60.0}))
    td, settled = time_domain_response(model, cond, amp, t)
    fd, fd_lin = model.respond(cond, amp, t), model.respond(cond, amp, lin)
    assert settled.all()
    rel = np.abs(td[:, 3] - fd[:, 3]) / np.abs(fd[:, 3])
    assert rel.max() < 0.01
    assert np.abs(fd[:, 3] / fd_lin[:, 3] - 1).max() > 0.2  # the drag matters where it is tested (the resonance)


def test_instruments_in_time_read_what_the_frequency_domain_says(table4):
    model, cond, amp = table4
    base = ("roll_linear_damping", {"damping_ratio": 0.1})
    for extra in (("attitude_accel_contamination", {"gain": 0.5, "sensor_height_m": 0.1}),
                  ("attitude_sensor_lag", {"time_constant_s": 0.2}),
                  ("wave_height_error", {"scale_error": 0.2})):
        t = _terms(model, cond, base, extra)
        td, _ = time_domain_response(model, cond, amp, t)
        fd = model.respond(cond, amp, t)
        plain = model.respond(cond, amp, _terms(model, cond, base))
        assert np.abs(td[:, 3] - fd[:, 3]).max() < 1e-4 * np.abs(fd[:, 3]).max(), extra[0]
        assert np.abs(fd[:, 3] - plain[:, 3]).max() > 0.05 * np.abs(plain[:, 3]).max(), extra[0]


def test_the_gauge_reads_the_stated_wave(table4):
    model, cond, amp = table4
    t = _terms(model, cond, ("roll_linear_damping", {"damping_ratio": 0.1}), ("wave_height_error",
                                                                              {"scale_error": 0.25}))
    (run,) = simulate_runs(model, model.at(cond.omega[:1]), amp[:1], t)
    assert abs(complex(harmonics(run.t_s, run.eta_m, run.omega))) == pytest.approx(amp[0], rel=1e-9)


def test_an_undamped_resonance_does_not_settle(table4):
    model, cond, amp = table4
    i = list(model.case.periods_s).index(3.5)  # the potential-flow roll resonance (541 deg/m)
    one = model.at(cond.omega[i:i + 1])
    (run,) = simulate_runs(model, one, amp[:1], _terms(model, one))
    assert not run.settled


def test_a_simulation_configs_damping_is_the_ratio_of_the_cases_critical(table4_model):
    model = table4_model
    cond = model.at(np.array([2.0]))
    t = add_sim_damping(_terms(model, cond), model, DampingConfig(roll_pitch_damping_ratio=0.2, quadratic=(1.0,) * 6,
                                                                  linear=(3.0,) * 6))
    assert t.b_linear[3] == pytest.approx(3.0 + 0.2 * 2.0 * math.sqrt((model.mass[3, 3] + np.interp(
        model.natural_omega(3), model.omegas, model.added[:, 3, 3])) * model.stiffness[3, 3]), rel=1e-9)
    assert t.b_linear[0] == 3.0 and (t.b_quadratic == 1.0).all()


def test_harmonics_fit_a_drift_beside_the_wave():
    """A free model in a flume wanders: a mean and a linear drift do not leak into the first harmonic."""
    t = np.arange(0.0, 40.0, 0.1)
    w = 2 * math.pi / 2.5
    x = 0.3 + 0.02 * t + 0.5 * np.cos(w * t + 0.7)
    assert complex(harmonics(t, x, w)) == pytest.approx(0.5 * np.exp(0.7j), abs=1e-12)


def test_a_free_oscillation_whose_period_fits_the_windows_is_not_taken_for_settled(table4):
    """With roll damping 0.001 of critical, at ωn/ω = 0.75 a free roll oscillation comes back in phase in every
    4-period window; its decay time (a few hundred seconds) says it has not gone."""
    model, _, amp = table4
    wn = model.natural_omega(3)
    one = model.at(np.array([0.75 * wn]))
    (run,) = simulate_runs(model, one, amp[:1], _terms(model, one, ("roll_linear_damping", {"damping_ratio": 0.001})))
    assert not run.settled
    (damped,) = simulate_runs(model, one, amp[:1], _terms(model, one, ("roll_linear_damping", {"damping_ratio": 0.1})))
    assert damped.settled


def test_cycles_recorded_are_cycles_analysed(table4):
    model, cond, amp = table4
    one = model.at(cond.omega[:1])
    (run,) = simulate_runs(model, one, amp[:1], _terms(model, one, ("roll_linear_damping", {"damping_ratio": 0.1})),
                           cycles=3)
    assert (run.t_s[-1] - run.t_s[0]) >= 3 * 2 * math.pi / run.omega
