"""Detect → rank → fit → select → repeat: which missing effect explains the misfit, and how sure we are.

1. Detect: χ² of the measured RAOs against the model, weighted by their uncertainty, tested against
   the χ² distribution (level ``alpha``): no significant misfit → ``no_discrepancy``.
2. Rank: each library effect's signature on this design (the change a small dose of it makes, whitened)
   is projected on the residual; the projection is the χ² it could remove to first order.
3. Fit: the best-ranked candidates, each added to the effects already named, by bounded least squares
   (parameters scaled to their bounds) from several starts.
4. Select: the lowest BIC = χ² + p ln n, if its χ² drop passes a likelihood-ratio test at ``alpha``
   (Bonferroni over the candidates). Rivals within ``ambiguity_delta_bic`` are look-alikes; a bootstrap
   over conditions says how often the best still wins; below ``min_stability`` the step is
   ``ambiguous`` and the measurement that would separate them is proposed. Held-out conditions (each
   period left out in turn, predicted from a fit to the rest) are reported with every step, not used
   as a veto: on a sparse design a resonance is seen at one period only, and no fit to the other
   periods can predict it (Table 4's damping rests on its T = 3.5 s point alone).
5. Repeat while the residual exceeds the noise and a further effect is justified; then report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize, stats

from hydro.calibration.case import CaseConfig
from hydro.calibration.data import Observations, default_sigma
from hydro.calibration.effects import LIBRARY, SIGNATURE_FEATURES, Effect, get_effect
from hydro.calibration.model import CaseModel, Conditions, Terms
from hydro.constants import DOF_NAMES

START_FRACTIONS = (0.03, -0.03, 0.15, -0.15, 0.5, -0.5)
"""Starts of a new effect's size, as fractions of its bound on that side of zero (smallest first)."""
RANK_PROBE = 0.5
"""The dose (× the effect's small synthetic size) whose change is the signature used for ranking."""
MAX_NFEV = 200
"""Function evaluations per start of a least-squares fit."""
LOO_TOLERANCE = 0.02
"""A step after the first is confirmed when its held-out χ² (each period predicted by a refit without it:
:meth:`Problem.heldout`, phases included where measured) is no more than this fraction above the step before's.
The first answers a detected misfit and is not held to it: on a sparse design one effect may show at one period
only (a flume mode between two test periods), which no fit to the others predicts. (The amplitude metric's
leave-one-out error is reported, not used: it cannot see an effect that moves phases, such as a sensor's lag.)"""
PEAK_NEAR = 0.12
"""Rows within this fraction of a DOF's natural frequency make the ``peak_height`` feature."""
PEAK_FLANKS = ((0.6, 0.95), (1.05, 1.6))
"""Bands below and above the natural frequency (× ωn) whose difference is the ``peak_shift`` feature."""
SEPARATION_PERIODS = 24
"""Periods, spread over the case's BEM band, searched for the measurement that separates look-alikes."""
PHASE_PREFERENCE = 1.5
"""A measurement that needs phases must separate this many times better than amplitudes alone to be proposed."""


@dataclass
class Fit:
    """An effect set fitted to the data."""

    effects: tuple[Effect, ...]
    thetas: tuple[np.ndarray, ...]
    chi2: float
    n_obs: int

    @property
    def n_params(self) -> int:
        """Fitted parameters."""
        return sum(len(t) for t in self.thetas)

    @property
    def bic(self) -> float:
        """Bayesian information criterion χ² + p ln n (σ known)."""
        return self.chi2 + self.n_params * math.log(self.n_obs)

    @property
    def ids(self) -> tuple[str, ...]:
        """Effect ids."""
        return tuple(e.id for e in self.effects)

    def parameters(self) -> list[dict[str, float]]:
        """``{name: value}`` per effect."""
        return [{p.name: float(v) for p, v in zip(e.parameters, t, strict=True)}
                for e, t in zip(self.effects, self.thetas, strict=True)]


def fixed_effects(case: CaseConfig) -> list[tuple[Effect, np.ndarray]]:
    """The effects the case itself switches on, with their parameter vectors."""
    return [(get_effect(e.id), get_effect(e.id).check(e.parameters)) for e in case.effects]


def fill_terms(model: CaseModel, effects: list[tuple[Effect, np.ndarray]], cond: Conditions) -> Terms:
    """What ``effects`` (with their parameter vectors) add to the equations at ``cond``."""
    t = Terms(len(cond.omega))
    for e, th in effects:
        e.apply(t, model, cond, th)
    return t


class Problem:
    """Measured RAOs and the case's model: residuals, fits and predictions of any effect set."""

    def __init__(self, model: CaseModel, obs: Observations) -> None:
        self.model, self.obs, self.case = model, obs, model.case
        heights = np.where(np.isfinite(obs.wave_height), obs.wave_height, self.case.wave_height_nominal)
        key = np.stack([np.round(obs.omega, 9), np.round(heights, 9)], axis=1)
        uniq, self.row_combo = np.unique(key, axis=0, return_inverse=True)
        self.row_combo = self.row_combo.ravel()
        self.cond = model.at(uniq[:, 0])
        self.amplitude = 0.5 * uniq[:, 1]
        self.fixed = fixed_effects(self.case)
        self.n_obs = int(np.sum(1 + obs.has_phase))
        self.periods = np.unique(np.round(obs.period_s, 6))
        measured = {DOF_NAMES[i] for i in np.unique(obs.dof)}
        self.candidates = [e for e in LIBRARY.values() if set(e.dofs) & measured
                           and not (e.needs_flume and self.case.flume is None)
                           and e.id not in {f.id for f, _ in self.fixed}]

    # ------------------------------------------------------------------------------------------ model
    def response(self, cond: Conditions, amplitude: np.ndarray, effects: tuple[Effect, ...] = (),
                 thetas: tuple[np.ndarray, ...] = ()) -> np.ndarray:
        """Reported response (n, 6) at any conditions with the case's fixed effects plus ``effects``."""
        return self.model.respond(cond, amplitude, self.terms(cond, effects, thetas))

    def terms(self, cond: Conditions, effects: tuple[Effect, ...] = (), thetas: tuple[np.ndarray, ...] = ()
              ) -> Terms:
        """What the case's fixed effects plus ``effects`` add to the equations at ``cond``."""
        return fill_terms(self.model, [*self.fixed, *zip(effects, thetas, strict=True)], cond)

    def predict(self, effects: tuple[Effect, ...] = (), thetas: tuple[np.ndarray, ...] = ()) -> np.ndarray:
        """Model RAO at every row (complex, SI)."""
        return self.response(self.cond, self.amplitude, effects, thetas)[self.row_combo, self.obs.dof]

    def residual(self, pred: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Whitened residuals (2n,): real and imaginary parts where phases were measured, else amplitudes."""
        o = self.obs
        r = np.where(o.has_phase, pred - o.value, np.abs(pred) - o.amplitude) / o.sigma
        out = np.stack([r.real, np.where(o.has_phase, r.imag, 0.0)], axis=1)
        return (out if rows is None else out[rows]).ravel()

    def error(self, pred: np.ndarray) -> float:
        """The reference study's metric: mean relative error of the RAO amplitude (a fraction)."""
        a = self.obs.amplitude
        return float(np.mean(np.abs(np.abs(pred) - a) / a))

    # -------------------------------------------------------------------------------------------- fit
    def fit(self, effects: tuple[Effect, ...], starts: list[tuple[np.ndarray, ...]], rows: np.ndarray | None = None,
            n_obs: int | None = None) -> Fit:
        """Bounded least squares of ``effects`` from each start; the best."""
        lo = np.concatenate([[p.lower for p in e.parameters] for e in effects]) if effects else np.zeros(0)
        hi = np.concatenate([[p.upper for p in e.parameters] for e in effects]) if effects else np.zeros(0)
        sizes = [len(e.parameters) for e in effects]
        cuts = np.cumsum(sizes)[:-1]

        def split(u: np.ndarray) -> tuple[np.ndarray, ...]:
            return tuple(np.split(lo + u * (hi - lo), cuts)) if effects else ()

        def fun(u: np.ndarray) -> np.ndarray:
            return self.residual(self.predict(effects, split(u)), rows)

        n = self.n_obs if n_obs is None else n_obs
        if not effects:
            return Fit((), (), float(np.sum(fun(np.zeros(0)) ** 2)), n)
        best: Fit | None = None
        for s in starts:
            u0 = np.clip((np.concatenate(s) - lo) / (hi - lo), 0.0, 1.0)
            res = optimize.least_squares(fun, u0, bounds=(0.0, 1.0), method="trf", max_nfev=MAX_NFEV,
                                         diff_step=1e-5, x_scale=1.0)
            f = Fit(effects, split(res.x), float(2.0 * res.cost), n)
            if best is None or f.chi2 < best.chi2:
                best = f
        assert best is not None
        return best

    def starts_for(self, base: Fit, new: Effect, count: int) -> list[tuple[np.ndarray, ...]]:
        """Starts of ``base``'s effects plus ``new``: ``base`` warm, ``new``'s size on a spread of values.

        A start at which ``new`` changes nothing (a flat stretch: free-flooding water taken away from a hull that
        has none) is passed over for the next: a fit cannot leave it.
        """
        out = []
        ref = self.predict(base.effects, base.thetas)
        for f in START_FRACTIONS:
            p0 = new.parameters[0]
            v = f * (p0.upper if f > 0 else -p0.lower)
            if not p0.lower <= v <= p0.upper or (f < 0 and p0.lower >= 0):
                continue
            theta = np.array([v] + [p.default for p in new.parameters[1:]])
            if np.allclose(self.predict((*base.effects, new), (*base.thetas, theta)), ref, rtol=1e-12, atol=0.0):
                continue
            out.append((*base.thetas, theta))
            if len(out) == count:
                break
        return out

    def n_rows(self, rows: np.ndarray | None) -> int:
        """Observation count of a row selection (phase rows count twice)."""
        hp = self.obs.has_phase
        return int(np.sum(1 + (hp if rows is None else hp[rows])))

    # --------------------------------------------------------------------------------------- ranking
    def rank(self, base: Fit) -> list[tuple[Effect, float]]:
        """Candidates by the χ² their signature could remove from ``base``'s residual (first order)."""
        r0 = self.residual(self.predict(base.effects, base.thetas))
        out = []
        for e in self.candidates:
            if e.id in base.ids:
                continue
            th = np.array([RANK_PROBE * e.sizes[0]] + [p.default for p in e.parameters[1:]])
            j = self.residual(self.predict((*base.effects, e), (*base.thetas, th))) - r0
            jj = float(j @ j)
            if jj < 1e-12:
                out.append((e, 0.0))
                continue
            proj = float(-(j @ r0))
            signed = e.parameters[0].lower < 0
            out.append((e, proj**2 / jj if (proj > 0 or signed) else 0.0))
        return sorted(out, key=lambda x: -x[1])

    def heldout(self, effects: tuple[Effect, ...], warm: tuple[np.ndarray, ...]) -> HeldOut:
        """Each period left out in turn, ``effects`` fitted on the rest (warm start) and the period predicted.

        One set of fits for both figures of :class:`HeldOut`; without effects nothing is fitted (in sample).
        """
        a = self.obs.amplitude
        per = np.round(self.obs.period_s, 6)
        rel = np.zeros(len(a))
        chi2, each = [], []
        for t in self.periods:
            test = per == t
            f = self.fit(effects, [warm], rows=np.flatnonzero(~test)) if effects else None
            pred = self.predict(effects, f.thetas if f else ())
            chi2.append(float(np.sum(self.residual(pred, np.flatnonzero(test)) ** 2)))
            rel[test] = np.abs(np.abs(pred[test]) - a[test]) / a[test]
            each.append(float(np.mean(rel[test])))
        return HeldOut(np.array(chi2), float(np.mean(rel)), each)

    def cv_chi2(self, effects: tuple[Effect, ...], warm: tuple[np.ndarray, ...]) -> np.ndarray:
        """Held-out χ² per fold (:meth:`heldout`)."""
        return self.heldout(effects, warm).chi2

    def loo_error(self, effects: tuple[Effect, ...], warm: tuple[np.ndarray, ...]) -> tuple[float, list[float]]:
        """Leave-one-out error over every row, and each period's own (:meth:`heldout`).

        The study's metric, mean relative error of the RAO amplitude (fractions), each period predicted by a refit
        without it.
        """
        h = self.heldout(effects, warm)
        return h.error, h.by_period


@dataclass(frozen=True)
class HeldOut:
    """Each period predicted with the effects refitted without it (:meth:`Problem.heldout`)."""

    chi2: np.ndarray
    """Held-out χ² per period (whitened, phases included where measured)."""
    error: float
    """The study's metric over every row so predicted (a fraction): the leave-one-out error."""
    by_period: list[float]
    """The same per period."""


@dataclass
class Step:
    """One round of the selection."""

    ranking: list[tuple[str, float]]
    fits: list[Fit]
    accepted: Fit | None = None
    delta_chi2: float = 0.0
    delta_bic: float = 0.0
    p_value: float = 1.0
    cv_before: float = 0.0
    cv_after: float = 0.0
    cv_improved: float = 0.0
    """Fraction of held-out folds predicted better."""
    look_alikes: list[Fit] = field(default_factory=list)
    stability: float = 1.0
    ambiguous: bool = False
    separating: dict[str, Any] | None = None
    loo_error: float | None = None
    """Leave-one-out error with this step's effects (:meth:`Problem.loo_error`)."""
    loo_rejected: bool = False
    """The step's best fit won on BIC but predicted the left-out periods worse (held-out χ²): not taken, the
    selection stops."""


def signature_features(problem: Problem, pred: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """The features of the relative amplitude change from ``ref`` to ``pred`` (and their phase difference)."""
    o = problem.obs
    rr = (np.abs(pred) - np.abs(ref)) / np.maximum(np.abs(ref), 1e-12)
    w = o.omega
    out = dict.fromkeys(SIGNATURE_FEATURES, 0.0)
    peaks = {i: problem.model.natural_omega(i) for i in np.unique(o.dof)}
    near, below, above = [], [], []
    for i, wp in peaks.items():
        if wp is None:
            continue
        x = w[o.dof == i] / wp
        idx = np.flatnonzero(o.dof == i)
        (b0, b1), (a0, a1) = PEAK_FLANKS
        near += list(idx[np.abs(x - 1) < PEAK_NEAR])
        below += list(idx[(x >= b0) & (x < b1)])
        above += list(idx[(x > a0) & (x <= a1)])
    if near:
        out["peak_height"] = float(np.mean(rr[near]))
    if below and above:
        out["peak_shift"] = float(np.mean(rr[above]) - np.mean(rr[below]))
    lo_w, hi_w = np.quantile(w, [1 / 3, 2 / 3])
    out["low_freq_bias"] = float(np.mean(rr[w <= lo_w]))
    out["high_freq_bias"] = float(np.mean(rr[w >= hi_w]))
    h = o.wave_height
    if np.isfinite(h).all() and len(np.unique(h)) > 1:
        out["amplitude_dependence"] = float(np.mean(rr[h == h.max()]) - np.mean(rr[h == h.min()]))
    if o.has_phase.any():
        out["phase_lag"] = float(np.degrees(np.mean(np.angle(pred[o.has_phase] / ref[o.has_phase]))))
    return out


def _cosine(a: dict[str, float], b: dict[str, float]) -> float:
    va, vb = np.array(list(a.values())), np.array(list(b.values()))
    na, nb = np.linalg.norm(va), np.linalg.norm(vb)
    return float(va @ vb / (na * nb)) if na > 0 and nb > 0 else 0.0


def _bootstrap(problem: Problem, fits: list[Fit], count: int, rng: np.random.Generator
               ) -> tuple[np.ndarray, list[list[np.ndarray]]]:
    """Refit each fit on ``count`` resamples of the conditions; wins (count, len(fits)) and thetas of fits[0]."""
    n = problem.obs.n
    wins = np.zeros((count, len(fits)), dtype=bool)
    thetas: list[list[np.ndarray]] = []
    for b in range(count):
        rows = rng.integers(0, n, n)
        nn = problem.n_rows(rows)
        refits = [problem.fit(f.effects, [f.thetas], rows=rows, n_obs=nn) for f in fits]
        wins[b, int(np.argmin([f.bic for f in refits]))] = True
        thetas.append(list(refits[0].thetas))
    return wins, thetas


def separating_measurement(problem: Problem, a: Fit, b: Fit) -> dict[str, Any]:
    """The condition (DOF, period, wave height) at which fits ``a`` and ``b`` differ most, in σ of the case."""
    case, model = problem.case, problem.model
    lo_w, hi_w = model.omegas[0], model.omegas[-1]
    periods = np.unique(np.concatenate([case.periods_s, np.linspace(2 * math.pi / hi_w, 2 * math.pi / lo_w,
                                                                  SEPARATION_PERIODS)]))
    heights = sorted(set(case.wave_heights_m) | {0.5 * min(case.wave_heights_m), 2.0 * max(case.wave_heights_m)})
    best: dict[str, Any] = {"separation_sigma": 0.0}
    for h in heights:
        w = 2 * math.pi / periods
        cond, amp = model.at(w), np.full(len(w), 0.5 * h)
        ra = problem.response(cond, amp, a.effects, a.thetas)
        rb = problem.response(cond, amp, b.effects, b.thetas)
        for i in range(5):
            dof = np.full(len(w), i)
            sig = default_sigma(case, dof, np.abs(ra[:, i]))
            for quantity, diff in (("amplitude", np.abs(np.abs(ra[:, i]) - np.abs(rb[:, i]))),
                                   ("amplitude and phase", np.abs(ra[:, i] - rb[:, i]))):
                k = int(np.argmax(diff / sig))
                s = float(diff[k] / sig[k])
                if s > best["separation_sigma"] * (1.0 if quantity == "amplitude" else PHASE_PREFERENCE):
                    best = {"dof": DOF_NAMES[i], "period_s": float(periods[k]), "wave_height_m": float(h),
                            "quantity": quantity, "separation_sigma": s}
    best["why"] = (f"{' + '.join(a.ids)} and {' + '.join(b.ids)} predict {best.get('dof')} "
                   f"{best.get('quantity')} at T = {best.get('period_s', 0):.2f} s, H = "
                   f"{best.get('wave_height_m', 0):.2f} m differently by {best['separation_sigma']:.1f} σ")
    return best


def calibrate(model: CaseModel, obs: Observations, progress: bool = False) -> dict[str, Any]:
    """Run the workflow on ``obs``; a JSON-ready result (see :mod:`hydro.calibration.report`)."""
    s = model.case.calibration
    prob = Problem(model, obs)
    rng = np.random.default_rng(s.seed)
    base = prob.fit((), [()])
    pred0 = prob.predict()
    detect_p = float(stats.chi2.sf(base.chi2, prob.n_obs))
    out: dict[str, Any] = {"n_conditions": obs.n, "n_observations": prob.n_obs,
                           "detection": {"chi2": base.chi2, "dof": prob.n_obs, "p_value": detect_p,
                                         "alpha": s.alpha, "misfit_beyond_noise": detect_p < s.alpha},
                           "baseline_error": prob.error(pred0), "steps": []}
    current = base
    held: HeldOut | None = None  # current's held-out predictions, once made
    steps: list[Step] = []
    if detect_p < s.alpha:
        for _ in range(s.max_effects):
            if stats.chi2.sf(current.chi2, max(prob.n_obs - current.n_params, 1)) >= s.alpha:
                break  # what is left is noise
            ranking = prob.rank(current)
            pool = [e for e, score in ranking[: s.candidates] if score > 1.0]
            if not pool:
                break
            fits = sorted((prob.fit((*current.effects, e), prob.starts_for(current, e, s.starts)) for e in pool),
                          key=lambda f: f.bic)
            step = Step([(e.id, float(sc)) for e, sc in ranking], fits)
            steps.append(step)
            best = fits[0]
            step.delta_chi2 = current.chi2 - best.chi2
            step.delta_bic = best.bic - current.bic
            dp = best.n_params - current.n_params
            step.p_value = float(stats.chi2.sf(step.delta_chi2, dp) * len(pool))
            if step.p_value >= s.alpha or best.bic >= current.bic:
                break
            before = held if held is not None else prob.heldout(current.effects, current.thetas)
            after = prob.heldout(best.effects, best.thetas)
            step.cv_before, step.cv_after = float(before.chi2.sum()), float(after.chi2.sum())
            step.cv_improved = float(np.mean(after.chi2 < before.chi2))
            step.look_alikes = [f for f in fits[1:] if f.bic - best.bic < s.ambiguity_delta_bic]
            if step.look_alikes and s.bootstrap:
                wins, _ = _bootstrap(prob, [best, *step.look_alikes], s.bootstrap, rng)
                step.stability = float(wins[:, 0].mean())
                step.ambiguous = step.stability < s.min_stability
            elif step.look_alikes:
                step.stability, step.ambiguous = 0.0, True
            if step.ambiguous:
                step.separating = separating_measurement(prob, best, step.look_alikes[0])
            step.loo_error = after.error
            if current.effects and step.cv_after > step.cv_before * (1.0 + LOO_TOLERANCE):
                step.loo_rejected = True  # the information criterion's choice, not confirmed out of sample
                break
            step.accepted = best
            current, held = best, after
    final_pred = prob.predict(current.effects, current.thetas)
    out["final_error"] = prob.error(final_pred)
    # the named effects refitted without each condition in turn (the selection itself saw every condition)
    final_held = held if held is not None else prob.heldout(current.effects, current.thetas)
    out["loo_error"], out["loo_error_by_period"] = final_held.error, final_held.by_period
    rem_dof = max(prob.n_obs - current.n_params, 1)
    out["remaining_misfit"] = {"chi2": current.chi2, "dof": rem_dof,
                               "p_value": float(stats.chi2.sf(current.chi2, rem_dof)),
                               "consistent_with_noise": bool(stats.chi2.sf(current.chi2, rem_dof) >= s.alpha)}
    accepted = [st for st in steps if st.accepted is not None]
    if not out["detection"]["misfit_beyond_noise"]:
        verdict = "no_discrepancy"
    elif not accepted:
        verdict = "unexplained"
    else:
        verdict = "ambiguous" if any(st.ambiguous for st in accepted) else "named"
    out["verdict"] = verdict
    # confidence intervals of the final set: bootstrap over conditions (percentiles), else the Jacobian's
    cis: list[dict[str, list[float]]] = [{} for _ in current.effects]
    if current.effects and s.bootstrap:
        _, th = _bootstrap(prob, [current], s.bootstrap, rng)
        for k, e in enumerate(current.effects):
            vals = np.array([t[k] for t in th])
            for j, p in enumerate(e.parameters):
                cis[k][p.name] = [float(np.percentile(vals[:, j], 2.5)), float(np.percentile(vals[:, j], 97.5))]
    # amplitude-only rows take the model's phase, so their features compare amplitudes only
    measured = np.where(obs.has_phase, obs.value, obs.amplitude * np.exp(1j * np.angle(pred0)))
    residual_features = signature_features(prob, measured, pred0)
    effects = []
    for k, (e, st) in enumerate(zip(current.effects, accepted, strict=True)):
        alone = prob.predict((e,), (current.thetas[k],))
        feats = signature_features(prob, alone, pred0)
        effects.append({
            "id": e.id, "parameters": current.parameters()[k], "ci": cis[k],
            "units": {p.name: p.unit for p in e.parameters},
            "evidence": {
                "step": k + 1, "rank": [r[0] for r in st.ranking].index(e.id) + 1,
                "delta_chi2": st.delta_chi2, "p_value": min(st.p_value, 1.0),
                "delta_bic": st.delta_bic,
                "heldout_chi2_before": st.cv_before, "heldout_chi2_after": st.cv_after,
                "heldout_fraction_improved": st.cv_improved,
                "bootstrap_stability": st.stability, "ambiguous": st.ambiguous, "loo_error_after": st.loo_error,
                "look_alikes": [{"effects": list(f.ids), "delta_bic": f.bic - st.accepted.bic,  # type: ignore[union-attr]
                                 "parameters": f.parameters()[-1]} for f in st.look_alikes],
                "separating_measurement": st.separating,
                "at_bound": [p.name for p, v in zip(e.parameters, current.thetas[k], strict=True)
                             if min(v - p.lower, p.upper - v) <= 1e-6 * (p.upper - p.lower)],
                "signature": list(e.signature), "signature_features": feats,
                "signature_match": _cosine(feats, residual_features)}})
    out["effects"] = effects
    out["residual_features"] = residual_features
    out["steps"] = [{"ranking": st.ranking[:8], "fitted": [{"effects": list(f.ids), "chi2": f.chi2, "bic": f.bic,
                                                            "parameters": f.parameters()} for f in st.fits],
                     "accepted": list(st.accepted.ids) if st.accepted else None,
                     "loo_error": st.loo_error, "loo_rejected": st.loo_rejected,
                     "heldout_chi2_before": st.cv_before, "heldout_chi2_after": st.cv_after} for st in steps]
    out["_fit"] = current
    out["_prob"] = prob
    return out
