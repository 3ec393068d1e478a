"""The MPC baseline: the LQR's move when no limit binds, the thrusters' limits kept when they do, the same optimum
as an independent solver of its QP, and the oracle holding the station on the true state."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy.optimize import LinearConstraint, minimize

import auh_gym  # noqa: F401
from agents.baselines import N_LQR, EnvFacts, LQRWeights
from agents.mpc import MPCPolicy, MPCSettings, condensed_qp, thrust_rows
from auh_gym.allocation import allocate, allocation_matrix, wrench_scale
from hydro.sim.config import load_sim_config
from hydro.sim.linear import LinearModel

MASS = np.diag([150.0, 150.0, 405.0, 14.0, 14.0, 9.3])


def _facts() -> EnvFacts:
    thr = load_sim_config("configs/sim/default.yaml").thrusters
    _, alloc = allocation_matrix(thr)
    tmax = min(t.max_thrust_n for t in thr)
    scale = tuple(float(v) for v in wrench_scale(alloc, tmax))
    return EnvFacts(ctrl_dt_s=0.1, station_m=(3.0, -2.4, -2.0), force_scale_n=scale,  # type: ignore[arg-type]
                    allocation=tuple(tuple(float(v) for v in row) for row in alloc), max_thrust_n=tmax)


def _model() -> LinearModel:
    damping = np.diag([60.0, 60.0, 200.0, 8.0, 8.0, 5.0])
    stiffness = np.diag([0.0, 0.0, 0.0, 44.5, 44.5, 0.0])
    return LinearModel(MASS, damping, stiffness, 0.2, 0.3)


def _policy(free_first: bool = True, **kw) -> MPCPolicy:
    settings = MPCSettings(horizon_steps=10, eps=1e-7, max_iter=20000, free_first=free_first)
    return MPCPolicy(_facts(), model=_model(), settings=settings, **kw)


def _state(scale: float, seed: int = 0) -> np.ndarray:
    x = np.random.default_rng(seed).normal(0.0, 1.0, (1, N_LQR)) * scale
    x[:, 14:20] = 0.0
    return x


@pytest.mark.parametrize("free_first", [True, False])
def test_without_active_limits_the_first_move_is_the_lqr_move(free_first):
    pol = _policy(free_first)
    x, ff = _state(0.01), np.array([[5.0, -3.0, 0.0, 0.0, 0.0, 0.0]])
    lqr = ff - x @ pol.gain.T
    assert np.all(np.abs(lqr) < 0.3 * np.asarray(pol.facts.force_scale_n))  # no limit is near
    assert np.allclose(pol._command(x, ff), lqr, rtol=0, atol=1e-3 * np.abs(lqr).max())
    assert pol.fallbacks == 0 and pol.solves == (0 if free_first else 1)


def test_a_large_error_is_met_within_every_thruster_s_limit_where_the_lqr_exceeds_it():
    pol = _policy()
    facts = pol.facts
    x, ff = _state(3.0, seed=1), np.zeros((1, 6))
    lqr = np.clip(ff - x @ pol.gain.T, -pol.scale, pol.scale)
    alloc = np.asarray(facts.allocation)
    _, f_lqr = allocate(alloc, lqr, facts.max_thrust_n)
    assert f_lqr[0] < 0.9  # the clipped LQR asks more than the thrusters give: the allocation scales it down
    cmd = pol._command(x, ff)
    u, f = allocate(alloc, cmd, facts.max_thrust_n)
    thrust = np.hypot(u[0, :4], u[0, 4:])
    assert f[0] == 1.0 and thrust.max() <= facts.max_thrust_n * (1 + 1e-4)
    assert thrust.max() >= 0.9 * facts.max_thrust_n  # and it uses the authority there is


def test_the_octagon_rows_bound_each_thruster_s_thrust_from_inside():
    facts = _facts()
    scale = np.asarray(facts.force_scale_n)
    g = thrust_rows(np.asarray(facts.allocation), scale)
    rng = np.random.default_rng(3)
    a = rng.uniform(-1, 1, (2000, 6))
    inside = np.all(np.abs(a @ g.T) <= facts.max_thrust_n * np.cos(np.pi / 8), axis=1)
    u, _ = allocate(np.asarray(facts.allocation), a * scale, facts.max_thrust_n)
    thrust = np.hypot(u[:, :4], u[:, 4:]).max(axis=1)
    assert inside.any() and np.all(thrust[inside] <= facts.max_thrust_n * (1 + 1e-9))
    # and not much more: every wrench within cos(π/8) of the limit on each thruster passes
    assert np.all(inside[thrust <= facts.max_thrust_n * np.cos(np.pi / 8) ** 2])


def test_the_qp_optimum_is_the_one_an_independent_solver_finds():
    pol = _policy()
    x, ff = _state(3.0, seed=2), np.zeros((1, 6))
    cmd = pol._command(x, ff)[0] / pol.scale
    nh = pol.settings.horizon_steps
    hess, lin = pol.hess, pol.lin @ x[0]
    rows = np.vstack([np.eye(nh * 6), np.kron(np.eye(nh), pol.g)])
    lim = np.concatenate([np.ones(nh * 6), np.full(nh * 16, pol.limit)])
    res = minimize(lambda v: 0.5 * v @ hess @ v + lin @ v, np.zeros(nh * 6), jac=lambda v: hess @ v + lin,
                   constraints=[LinearConstraint(rows, -lim, lim)], method="trust-constr",
                   options={"gtol": 1e-10, "xtol": 1e-12, "maxiter": 5000})
    assert np.allclose(cmd, res.x[:6], atol=2e-3)


def test_the_condensed_prediction_is_the_model_stepped_forward():
    pol = _policy()
    nh = pol.settings.horizon_steps
    rng = np.random.default_rng(4)
    x0, a = rng.normal(size=N_LQR), rng.uniform(-1, 1, nh * 6)
    q, r, p = np.eye(N_LQR), np.zeros((6, 6)), np.eye(N_LQR)
    hess, lin = condensed_qp(pol.ad, pol.bd, q, r, p, nh, pol.scale)
    x, free, cost = x0.copy(), x0.copy(), 0.0
    const = 0.0
    for k in range(nh):
        x = pol.ad @ x + pol.bd @ (a[6 * k:6 * k + 6] * pol.scale)
        free = pol.ad @ free  # the unforced prediction: the cost's constant part
        cost += x @ x
        const += free @ free
    assert np.isclose(0.5 * a @ hess @ a + a @ lin @ x0 + const, cost, rtol=1e-9)


def test_settings_and_missing_allocation_are_refused_with_the_field_named():
    with pytest.raises(ValueError, match="horizon_steps"):
        MPCSettings(horizon_steps=0)
    facts = _facts()
    from dataclasses import replace

    with pytest.raises(ValueError, match="allocation"):
        MPCPolicy(replace(facts, allocation=None), model=_model())


def test_the_oracle_holds_the_station_in_a_head_sea_on_the_true_state():
    env = gym.make("auh_gym/AUHStationKeep-v6", overrides={"privileged": True})
    pol = MPCPolicy(EnvFacts.of(env), weights=LQRWeights(), privileged=True)
    obs, _ = env.reset(seed=0, options={"hs_m": 0.5, "tp_s": 5.0, "heading_deg": 180.0})
    start = True
    for _ in range(600):
        act, _ = pol.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, term, trunc, info = env.step(act)
        if term or trunc:
            break
    assert info["is_success"] and pol.fallbacks <= pol.solves // 100
