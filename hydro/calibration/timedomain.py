"""A calibration case in the time domain: regular waves, the drag as it is, the instruments in time.

At one regular wave of frequency ω and stated amplitude a (true amplitude a_t = f_a a, the gauge reading η/f_a),
in our e^{+iωt} convention, z up, about the AUH's CG, the motion ξ(t) solves

    (M + ΔM + A(ω)) ξ̈ + B(ω) ξ̇ + B_lin (ξ̇ − u) + B_q |ξ̇ − u| ∘ (ξ̇ − u) + (K + ΔK) ξ = r(t) Re{g_F X(ω) a_t e^{iωt}},

u(t) = r(t) Re{u(ω) a_t e^{iωt}} the water's velocity at the CG (and the equivalent roll and pitch rates of its
vertical velocity across the disc), r(t) a raised-cosine ramp, and M, K, A, B, X, ΔM, ΔK, B_lin, B_q, g_F, f_a the
very terms of :meth:`hydro.calibration.model.CaseModel.respond` (:class:`hydro.calibration.model.Terms`). What
differs from the frequency domain is the physics of time: the quadratic drag acts as |v|v, not by its
equivalent linearisation; the run starts from rest and is analysed only once it has settled; an
accelerometer-aided attitude sensor reads the recorded accelerations; and the RAO is taken, like a measured one,
from the first harmonics of the recorded motion and wave (:func:`hydro.calibration.data.read_time_series`).

The radiation force is A(ω)ξ̈ + B(ω)ξ̇ at the wave's frequency (constant coefficients, as regular-wave flume
models use): once the start transient has gone, a motion periodic at ω meets exactly that force (Cummins' memory
of a periodic motion). The sea model's common-pole memory fit (:mod:`hydro.sim.memory`) was tried on Table 4's
case and holds the flume's finite-depth coefficients too loosely for the roll notch: its steady roll differed from
the frequency domain by up to 84 % (docs/calibration.md). The higher harmonics that the drag makes meet A(ω), B(ω)
too; they are small and not analysed.

A sensor's filter (lag, scale factor: ``Terms.out_gain``, a gain g at ω) is applied to the record's first harmonic
Y, x + Re{(g − 1) Y e^{iωt}}: exact for what the analysis takes, the higher harmonics pass it unfiltered.
Integration: classical Runge–Kutta, ``STEPS_PER_CYCLE`` steps or more per wave period and a whole number per sample.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import pandas as pd
from numba import njit

from hydro.calibration.data import MIN_CYCLES, ROTATION_DOFS, harmonics, run_raos
from hydro.calibration.fit import Fit, Problem
from hydro.calibration.model import CaseModel, Conditions, Terms
from hydro.calibration.simconfig import DEFAULT_SIM_CONFIG, EXPERIMENT, calibrated_sim_config
from hydro.constants import DOF_NAMES, LLOYD_EQUIVALENT
from hydro.sim.config import DampingConfig, SimConfig, load_sim_config

STEPS_PER_CYCLE = 64
"""Fewest integration steps per wave period."""
RAMP_CYCLES = 3.0
"""Length of the start ramp in wave periods."""
WINDOW_CYCLES = 4
"""Settling is judged on successive windows of this many periods."""
SETTLE_TOL = 1e-5
"""A run has settled when the first harmonics of two successive windows agree to this fraction, DOF by DOF."""
MIN_SETTLE_CYCLES = 10
"""Fewest periods run before settling is judged."""
SETTLE_DECAYS = 12.0
"""...and fewest decay times of the slowest free oscillation (e^{−12} ≈ 6e-6 of it left), from the eigenvalues of
the linear system with the drag equivalently linearised: windows alone can be fooled when the free oscillation's
period fits a whole number of times into one."""
MAX_SETTLE_S = 1500.0
"""Longest a run is left to settle, in s; one that has not by then is reported as not settled."""
SETTLE_FLOOR = 1e-9
"""...and DOFs whose first harmonic is below this fraction of the largest are held to it absolutely (a DOF the wave
leaves at rest has only round-off to settle)."""
ACTIVE_DOF = 1e-6
"""A DOF moves with the wave when its motion exceeds this fraction of the largest (the decay times' modes)."""
MODE_SHARE = 1e-3
"""A free mode counts when this fraction of its displacement lies in DOFs that move with the wave."""


class FlumeRun(NamedTuple):
    """One regular-wave run after it settled: what the wave gauge and the instruments recorded."""

    t_s: np.ndarray
    """(m,) sample times, s (from the start of the run)."""
    eta_m: np.ndarray
    """(m,) what the wave gauge at the AUH reads, m."""
    motion: np.ndarray
    """(m, 6) what the instruments report: translations m, rotations rad."""
    omega: float
    """The wave's frequency, rad/s."""
    settled: bool
    """Whether the run ran its decay times and two successive windows agreed to :data:`SETTLE_TOL`, both within
    :data:`MAX_SETTLE_S`."""
    settle_s: float
    """When the recorded part begins, s."""


@njit(cache=True)
def _rhs(x: np.ndarray, v: np.ndarray, t: float, m_inv: np.ndarray, b: np.ndarray, b_lin: np.ndarray,
         b_q: np.ndarray, k: np.ndarray, f_re: np.ndarray, f_im: np.ndarray, u_re: np.ndarray, u_im: np.ndarray,
         omega: float, ramp_s: float, acc: np.ndarray, f: np.ndarray) -> None:
    """The accelerations ``acc`` (6,) at (x, v, t); ``f`` (6,) is work space (the loads)."""
    r = 0.5 * (1.0 - math.cos(math.pi * t / ramp_s)) if t < ramp_s else 1.0
    c, s = math.cos(omega * t), math.sin(omega * t)
    for i in range(6):
        rel = v[i] - r * (u_re[i] * c - u_im[i] * s)
        f[i] = r * (f_re[i] * c - f_im[i] * s) - b_lin[i] * rel - b_q[i] * abs(rel) * rel
        for j in range(6):
            f[i] -= b[i, j] * v[j] + k[i, j] * x[j]
    for i in range(6):
        a = 0.0
        for j in range(6):
            a += m_inv[i, j] * f[j]
        acc[i] = a


@njit(cache=True)
def _advance(x: np.ndarray, v: np.ndarray, t0: float, dt: float, n_samples: int, every: int, m_inv: np.ndarray,
             b: np.ndarray, b_lin: np.ndarray, b_q: np.ndarray, k: np.ndarray, f_re: np.ndarray, f_im: np.ndarray,
             u_re: np.ndarray, u_im: np.ndarray, omega: float, ramp_s: float, out_x: np.ndarray, out_v: np.ndarray,
             out_a: np.ndarray) -> None:
    """RK4 from (x, v) at t0 over n_samples × every steps (x, v updated in place), the state after each sample."""
    k1, k2, k3, k4 = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    xa, va, v2, v3, f = np.empty(6), np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    t = t0
    for n in range(n_samples):
        for _ in range(every):
            _rhs(x, v, t, m_inv, b, b_lin, b_q, k, f_re, f_im, u_re, u_im, omega, ramp_s, k1, f)
            for i in range(6):
                xa[i] = x[i] + 0.5 * dt * v[i]
                va[i] = v[i] + 0.5 * dt * k1[i]
            _rhs(xa, va, t + 0.5 * dt, m_inv, b, b_lin, b_q, k, f_re, f_im, u_re, u_im, omega, ramp_s, k2, f)
            v2[:] = va
            for i in range(6):
                xa[i] = x[i] + 0.5 * dt * v2[i]
                va[i] = v[i] + 0.5 * dt * k2[i]
            _rhs(xa, va, t + 0.5 * dt, m_inv, b, b_lin, b_q, k, f_re, f_im, u_re, u_im, omega, ramp_s, k3, f)
            v3[:] = va
            for i in range(6):
                xa[i] = x[i] + dt * v3[i]
                va[i] = v[i] + dt * k3[i]
            _rhs(xa, va, t + dt, m_inv, b, b_lin, b_q, k, f_re, f_im, u_re, u_im, omega, ramp_s, k4, f)
            for i in range(6):
                x[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + va[i])
                v[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            t += dt
        _rhs(x, v, t, m_inv, b, b_lin, b_q, k, f_re, f_im, u_re, u_im, omega, ramp_s, k1, f)
        for i in range(6):
            out_x[n, i] = x[i]
            out_v[n, i] = v[i]
            out_a[n, i] = k1[i]


def simulate_runs(model: CaseModel, cond: Conditions, amplitude_m: np.ndarray, terms: Terms, *, cycles: int = 20,
                  sample_hz: float = 10.0) -> list[FlumeRun]:
    """One settled run per condition of ``cond`` at stated wave amplitudes ``amplitude_m`` (n,).

    ``cycles`` periods are recorded at ``sample_hz`` (the instruments' rate; the integration steps are finer).
    """
    if cycles < MIN_CYCLES:
        raise ValueError(f"cycles = {cycles}: at least {MIN_CYCLES} wave periods must be recorded")
    if not 0.0 < sample_hz <= 1000.0:
        raise ValueError(f"sample_hz = {sample_hz}: must lie in (0, 1000] Hz")
    if terms.cg_dz:
        cond = model.moved_cg(cond, terms.cg_dz)
    g = model.case.water.g_m_s2
    mass = model.mass + np.diag(terms.d_mass)
    k = model.stiffness + np.diag(terms.d_stiffness)
    tau = _decay_times(model, cond, amplitude_m, terms, mass, k)
    runs = []
    for i, w in enumerate(np.asarray(cond.omega, dtype=float)):
        a_t = float(amplitude_m[i]) * terms.amplitude_factor
        force = cond.excitation[i] * (1.0 if terms.force_gain is None else terms.force_gain[i]) * a_t
        vel = cond.velocity[i] * a_t
        m_inv = np.linalg.inv(mass + cond.added_mass[i])
        per = 2.0 * math.pi / w
        dt_s = 1.0 / sample_hz
        every = max(1, math.ceil(STEPS_PER_CYCLE * dt_s / per))
        dt = dt_s / every
        args = (m_inv, np.ascontiguousarray(cond.damping[i]), np.ascontiguousarray(terms.b_linear, dtype=float),
                np.ascontiguousarray(terms.b_quadratic, dtype=float), np.ascontiguousarray(k),
                force.real.copy(), force.imag.copy(), vel.real.copy(), vel.imag.copy(), float(w), RAMP_CYCLES * per)
        x, v, t = np.zeros(6), np.zeros(6), 0.0
        win = max(2, round(WINDOW_CYCLES * per * sample_hz))
        bufs = [np.empty((win, 6)) for _ in range(3)]
        prev, settled = None, False
        t_min = max(MIN_SETTLE_CYCLES * per, SETTLE_DECAYS * tau[i])
        while t < MAX_SETTLE_S:
            _advance(x, v, t, dt, win, every, *args, *bufs)
            times = t + dt_s * np.arange(1, win + 1)
            t = float(times[-1])
            now = harmonics(times, bufs[0], w)
            if prev is not None and t >= t_min:
                size = np.abs(now)
                if np.all(np.abs(now - prev) <= SETTLE_TOL * size + SETTLE_FLOOR * size.max()):
                    settled = True
                    break
            prev = now
        n_rec = math.ceil(cycles * per * sample_hz) + 1  # spans the whole cycles
        out = [np.empty((n_rec, 6)) for _ in range(3)]
        settle_s = t
        _advance(x, v, t, dt, n_rec, every, *args, *out)
        times = t + dt_s * np.arange(1, n_rec + 1)
        runs.append(FlumeRun(times, a_t * np.cos(w * times) / terms.amplitude_factor,
                             _instruments(times, out[0], out[2], w, g, terms, i), float(w), settled, settle_s))
    return runs


def _decay_times(model: CaseModel, cond: Conditions, amplitude_m: np.ndarray, terms: Terms, mass: np.ndarray,
                 k: np.ndarray) -> np.ndarray:
    """Decay time 1/σ (s, (n,)) of the slowest free oscillation at each condition (inf: one that does not decay).

    From the eigenvalues of the linear system at the wave's frequency, the drag taken at its equivalent
    linearisation on the frequency domain's motion; non-oscillatory modes (a free DOF's drift) are left out, since
    the harmonic analysis fits a drift, and so are modes of DOFs the wave leaves at rest (pitch in beam waves).
    """
    xi = model.motion(cond, amplitude_m, terms)
    amp = np.asarray(amplitude_m, dtype=float) * terms.amplitude_factor
    rel = np.abs(cond.velocity - 1j * cond.omega[:, None] * xi) * amp[:, None]
    out = np.empty(len(cond.omega))
    for i in range(len(cond.omega)):
        b = cond.damping[i] + np.diag(terms.b_linear + LLOYD_EQUIVALENT * terms.b_quadratic * rel[i])
        m_inv = np.linalg.inv(mass + cond.added_mass[i])
        a = np.block([[np.zeros((6, 6)), np.eye(6)], [-m_inv @ k, -m_inv @ b]])
        lam, vec = np.linalg.eig(a)
        active = np.abs(xi[i]) > ACTIVE_DOF * np.abs(xi[i]).max()  # a mode the wave does not move stays at rest
        share = np.linalg.norm(vec[:6][active], axis=0) / np.maximum(np.linalg.norm(vec[:6], axis=0), 1e-300)
        osc = lam[(np.abs(lam.imag) > 1e-6) & (share > MODE_SHARE)]  # oscillatory: Im λ above round-off, 1/s
        sigma = float(np.min(-osc.real)) if osc.size else math.inf
        out[i] = 1.0 / sigma if sigma > 0.0 else math.inf
    return out


def _instruments(t: np.ndarray, x: np.ndarray, acc: np.ndarray, omega: float, g: float, terms: Terms, i: int
                 ) -> np.ndarray:
    """What the instruments report of the motion x with accelerations ẍ (m, 6) at times t: the terms' sensors."""
    rep = x.copy()
    if terms.accel_gain:  # an accelerometer-aided tilt reads a/g at the sensor: roll + a_y/g, pitch − a_x/g
        h = terms.sensor_height
        rep[:, 3] += terms.accel_gain * (acc[:, 1] - h * acc[:, 3]) / g
        rep[:, 4] -= terms.accel_gain * (acc[:, 0] + h * acc[:, 4]) / g
    if terms.out_gain is not None:  # a filter's gain at ω on the record's first harmonic Y: + Re{(g − 1) Y e^{iωt}}
        y = harmonics(t, rep, omega)
        rep = rep + ((terms.out_gain[i] - 1.0) * y)[None, :] * np.exp(1j * omega * t)[:, None]
        rep = rep.real
    return rep


def add_sim_damping(terms: Terms, model: CaseModel, damping: DampingConfig) -> Terms:
    """``terms`` with a simulation config's damping added.

    Its linear and quadratic damping per DOF, and its roll and pitch damping ratio ζ as 2ζ√((I + A(ωn))K) of the
    case's own water (what carries from flume to sea is the ratio: :mod:`hydro.calibration.simconfig`).
    """
    terms.b_linear = terms.b_linear + np.asarray(damping.linear, dtype=float)
    terms.b_linear[3:5] += damping.roll_pitch_damping_ratio * model.critical[3:5]
    terms.b_quadratic = terms.b_quadratic + np.asarray(damping.quadratic, dtype=float)
    return terms


def time_domain_response(model: CaseModel, cond: Conditions, amplitude_m: np.ndarray, terms: Terms, *,
                         cycles: int = 20, sample_hz: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """The time-domain counterpart of :meth:`CaseModel.respond`, and whether each run settled (n,).

    What the instruments report per m of stated wave amplitude (n, 6), complex, SI, taken from settled runs by the
    measured data's harmonic analysis (:func:`hydro.calibration.data.run_raos`).
    """
    runs = simulate_runs(model, cond, amplitude_m, terms, cycles=cycles, sample_hz=sample_hz)
    out = np.zeros((len(runs), 6), dtype=complex)
    for i, r in enumerate(runs):
        cols = {DOF_NAMES[d]: (d, "rad" if DOF_NAMES[d] in ROTATION_DOFS else "m", r.motion[:, d]) for d in range(6)}
        out[i] = run_raos(r.t_s, r.eta_m, cols, 0.0).value
    return out, np.array([r.settled for r in runs])


def runs_frame(runs: list[FlumeRun], dofs: list[int], noise: dict[str, float], seed: int) -> pd.DataFrame:
    """Measured-style time series of ``runs``: columns ``run, t_s, eta_m, <dof>_m | <dof>_deg``.

    Gaussian noise of standard deviation ``noise["eta_m"]`` (m), ``noise["m"]`` on translations (m) and
    ``noise["deg"]`` on rotations (deg), each sample independent; time from the start of each run (its settling
    left out).
    """
    rng = np.random.default_rng(seed)
    parts = []
    for k, r in enumerate(runs):
        n = len(r.t_s)
        d: dict[str, np.ndarray] = {"run": np.full(n, k), "t_s": r.t_s - r.t_s[0],
                                    "eta_m": r.eta_m + noise.get("eta_m", 0.0) * rng.standard_normal(n)}
        for j in dofs:
            rot = DOF_NAMES[j] in ROTATION_DOFS
            x = np.degrees(r.motion[:, j]) if rot else r.motion[:, j]
            d[f"{DOF_NAMES[j]}_{'deg' if rot else 'm'}"] = x + noise.get("deg" if rot else "m", 0.0) * \
                rng.standard_normal(n)
        parts.append(pd.DataFrame(d))
    return pd.concat(parts, ignore_index=True)


VARIANTS = {
    "case": "the case's model as it stood (the frequency domain's 'before'), in the time domain",
    "named": "the model with the named effects (the frequency domain's 'after'), in the time domain",
    "sim_default": "the simulator as shipped, before this calibration: configs/sim/default.yaml's damping on the "
                   "case's model",
    "sim_calibrated": "the simulator after calibration: DIR/sim_config.yaml's damping on the case's model",
    "sim_calibrated_experiment": "DIR/sim_config.yaml's damping and the named effects of the experiment (wave gauge, "
                                 "attitude sensor, flume), which the simulator does not carry",
}
"""The time-domain runs of a calibration report, by key (``report.json``'s ``time_domain.variants``)."""


def comparison(prob: Problem, fit: Fit, result: dict[str, Any], *, cycles: int = 20) -> dict[str, Any]:
    """The measured conditions run in the time domain (``report.json``'s ``time_domain``, JSON-ready).

    Each of :data:`VARIANTS`, against the data and against the frequency domain with the same terms.
    """
    model, o = prob.model, prob.obs
    sims = {"sim_default": load_sim_config(DEFAULT_SIM_CONFIG),
            "sim_calibrated": SimConfig.from_dict(calibrated_sim_config(result)[0])}
    terms = {"case": prob.terms(prob.cond), "named": prob.terms(prob.cond, fit.effects, fit.thetas)}
    terms |= {k: add_sim_damping(prob.terms(prob.cond), model, c.damping) for k, c in sims.items()}
    exp = [(e, th) for e, th in zip(fit.effects, fit.thetas, strict=True) if e.id in EXPERIMENT]
    terms["sim_calibrated_experiment"] = add_sim_damping(
        prob.terms(prob.cond, tuple(e for e, _ in exp), tuple(th for _, th in exp)), model,
        sims["sim_calibrated"].damping)
    f = o.to_si_factor()
    rows: list[dict[str, Any]] = [{"period_s": float(o.period_s[i]), "wave_height_m": float(o.wave_height[i]),
                                   "dof": DOF_NAMES[o.dof[i]], "unit": o.unit[i],
                                   "measured": float(o.amplitude[i] / f[i])} for i in range(o.n)]
    out: dict[str, Any] = {"method": "regular waves from rest, analysed once settled, by the measured data's "
                                     "harmonic analysis (hydro.calibration.timedomain)",
                           "cycles": cycles, "variants": dict(VARIANTS), "error": {}, "unsettled": {}}
    for key, t in terms.items():
        td, settled = time_domain_response(model, prob.cond, prob.amplitude, t, cycles=cycles)
        fd = prob.model.respond(prob.cond, prob.amplitude, t)
        at, fd_at = td[prob.row_combo, o.dof], fd[prob.row_combo, o.dof]
        for i, r in enumerate(rows):
            r[f"td_{key}"] = float(np.abs(at[i]) / f[i])
            r[f"fd_{key}"] = float(np.abs(fd_at[i]) / f[i])
        out["error"][f"td_{key}"] = prob.error(at)
        out["error"][f"fd_{key}"] = prob.error(fd_at)
        out["unsettled"][key] = sorted({round(float(2 * math.pi / w), 9) for w in prob.cond.omega[~settled]})
        out[f"max_td_fd_difference_{key}"] = float(np.max(np.abs(at - fd_at) / np.abs(fd_at)))
    out["conditions"] = rows
    return out
