"""The wrench action's allocation against the physics of the thrusters it drives.

Every wrench here is rebuilt from the thrusters' thrusts and angles by the thruster law itself, T (cos α d + sin α
e_z) at r, summed over the four (written out in this file), not by the allocation's own matrices: what the kernel
commands must push the vehicle as asked.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auh_gym import kernel
from auh_gym.allocation import allocate, allocation_matrix, effectiveness, wrench_scale
from auh_gym.config import load_env_config
from auh_gym.core import Engine
from hydro.sim.config import load_sim_config

TMAX = 122.6


@pytest.fixture(scope="module")
def engine() -> Engine:
    return Engine(load_env_config("configs/env/recovery_calm.yaml"), 1, progress=False)


def _wrench(eng: Engine, thrust: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """The body wrench of the thrusters at ``thrust`` (N) and ``angle`` (rad), by the thruster law."""
    out = np.zeros(6)
    for t, a, th in zip(thrust, angle, eng.sim.thrusters, strict=True):
        d = np.asarray(th.direction, dtype=float)
        f = t * (math.cos(a) * d + math.sin(a) * np.array([0.0, 0.0, 1.0]))
        out[:3] += f
        out[3:] += np.cross(np.asarray(th.position_m, dtype=float), f)
    return out


def _settled(eng: Engine, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The commanded thrusts and angles once the angles have reached their commands (the lags settled)."""
    e = eng.arrays
    angle, cmd, wk = np.zeros(4), np.zeros(10), np.zeros(kernel.POST_WORK)
    a = np.zeros(7)
    a[:len(action)] = action
    for _ in range(6):
        kernel._commands(eng.model, e, 0, a, angle, cmd, wk)
        angle = cmd[4:8].copy()
    kernel._commands(eng.model, e, 0, a, angle, cmd, wk)
    return cmd[:4].copy(), cmd[4:8].copy()


def test_each_axis_scale_is_the_hand_calculation_for_the_rim_layout(engine):
    # thrusters 0.45 m out at 45°, pushing tangentially: X or Y alone loads all four by X/(4 cos 45°); Z alone
    # by Z/4; K or M alone gives the vertical shares ±K/(4 · 0.3182); N alone the tangential ±N/(4 · 0.45)
    want = [4 * math.cos(math.pi / 4) * TMAX] * 2 + [4 * TMAX] + [4 * 0.3182 * TMAX] * 2 + [4 * 0.45 * TMAX]
    np.testing.assert_allclose(engine.action_scale, want, rtol=2e-4)


@pytest.mark.parametrize("axis", [3, 4, 5])
def test_a_pure_moment_command_gives_that_moment_and_no_net_force(engine, axis):
    action = np.zeros(6)
    action[axis] = 0.6
    thrust, angle = _settled(engine, action)
    assert np.all(np.abs(thrust) <= TMAX + 1e-9)
    w = _wrench(engine, thrust, angle)
    want = np.zeros(6)
    want[axis] = 0.6 * engine.action_scale[axis]
    np.testing.assert_allclose(w, want, atol=1e-6 * engine.action_scale[axis])


def test_attainable_wrenches_are_produced_exactly_and_as_the_least_norm_qp(engine):
    rng = np.random.default_rng(3)
    b, alloc = allocation_matrix(engine.sim.thrusters)
    for _ in range(20):
        a = rng.uniform(-1, 1, 6)
        u = alloc @ (a * engine.action_scale)
        a *= 0.9 * TMAX / np.hypot(u[:4], u[4:]).max()  # inside the limits
        thrust, angle = _settled(engine, a)
        np.testing.assert_allclose(_wrench(engine, thrust, angle), a * engine.action_scale, atol=1e-6)
        # the least Σ (h² + v²) that gives the wrench: the KKT system of min ‖u‖² s.t. B u = τ, solved directly
        tau = a * engine.action_scale
        kkt = np.block([[2 * np.eye(8), b.T], [b, np.zeros((6, 6))]])
        u = np.linalg.solve(kkt, np.concatenate([np.zeros(8), tau]))[:8]
        np.testing.assert_allclose(thrust ** 2, u[:4] ** 2 + u[4:] ** 2, rtol=1e-9, atol=1e-9)


def test_an_unattainable_wrench_is_scaled_down_with_its_direction_kept(engine):
    a = np.array([1.0, 0.0, 1.0, 0.0, 1.0, 0.0])
    thrust, angle = _settled(engine, a)
    w = _wrench(engine, thrust, angle)
    want = a * engine.action_scale
    assert np.max(np.abs(thrust)) == pytest.approx(TMAX, rel=1e-9)  # the most loaded thruster at its limit
    cos = w @ want / (np.linalg.norm(w) * np.linalg.norm(want))
    assert cos == pytest.approx(1.0, abs=1e-9) and np.linalg.norm(w) < np.linalg.norm(want)
    _, f = allocate(allocation_matrix(engine.sim.thrusters)[1], want, TMAX)
    assert np.linalg.norm(w) == pytest.approx(f * np.linalg.norm(want), rel=1e-9)


def test_while_the_angles_turn_the_thrusts_push_along_the_command(engine):
    """From angles far from their targets the fast thrusts give less of the wrench rather than another one."""
    rng = np.random.default_rng(5)
    e = engine.arrays
    cmd, wk = np.zeros(10), np.zeros(kernel.POST_WORK)
    worst = 0.0
    for _ in range(200):
        a = np.zeros(7)
        a[:6] = rng.uniform(-0.5, 0.5, 6)
        angle = rng.uniform(-math.pi / 2, math.pi / 2, 4)
        kernel._commands(engine.model, e, 0, a, angle, cmd, wk)
        w = _wrench(engine, cmd[:4], angle) / engine.action_scale  # in action units
        along = w @ a[:6] / np.linalg.norm(a[:6])
        across = np.linalg.norm(w - along * a[:6] / np.linalg.norm(a[:6]))
        assert along >= -1e-9  # never against the command
        worst = max(worst, across / np.linalg.norm(a[:6]))
    assert worst < 0.35, worst


def test_a_sign_change_of_a_vertical_push_reverses_the_thrust_instead_of_turning_through_horizontal(engine):
    cmd, wk = np.zeros(10), np.zeros(kernel.POST_WORK)
    a = np.zeros(7)
    a[2] = -0.3  # push down, with every thruster turned straight up
    up = np.full(4, math.pi / 2)
    kernel._commands(engine.model, engine.arrays, 0, a, up, cmd, wk)
    np.testing.assert_allclose(cmd[4:8], up)  # the angles stay up
    np.testing.assert_allclose(cmd[:4], -0.3 * engine.action_scale[2] / 4, rtol=1e-9)  # and the thrusts reverse
    np.testing.assert_allclose(_wrench(engine, cmd[:4], up), [0, 0, -0.3 * engine.action_scale[2], 0, 0, 0],
                               atol=1e-9)


def test_thrusters_that_cannot_span_the_wrench_are_refused():
    sim = load_sim_config("configs/sim/default.yaml")
    flat = [dataclasses.replace(t, position_m=(0.0, 0.0, 0.0)) for t in sim.thrusters]
    with pytest.raises(ValueError, match="rank"):
        allocation_matrix(flat)


def test_effectiveness_columns_are_force_and_moment_of_unit_components():
    b = effectiveness(np.array([[1.0, 2.0, 0.5]]), np.array([[0.0, 1.0, 0.0]]))
    np.testing.assert_allclose(b[:, 0], [0, 1, 0, *np.cross([1, 2, 0.5], [0, 1, 0])])
    np.testing.assert_allclose(b[:, 1], [0, 0, 1, *np.cross([1, 2, 0.5], [0, 0, 1])])
    rim = np.array([[0.3, 0.3, 0], [-0.3, 0.3, 0], [-0.3, -0.3, 0], [0.3, -0.3, 0]])
    tangent = np.array([[-1, 1, 0], [-1, -1, 0], [1, -1, 0], [1, 1, 0]]) / math.sqrt(2)
    assert wrench_scale(np.linalg.pinv(effectiveness(rim, tangent)), 100.0)[2] == pytest.approx(400.0)  # Z: 4 × 100
