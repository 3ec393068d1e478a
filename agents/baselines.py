"""Classical controllers behind the Stable-Baselines3 policy interface, on the navigation filter.

Every policy here answers ``predict(obs, state=None, episode_start=None, deterministic=True)`` with
``(actions, state)`` for one observation (n_obs,) or a batch (n_envs, n_obs), like an SB3 model, so the
evaluation harness runs all of them the same way. ``episode_start`` (a bool per env, as SB3's callers pass
it) restarts the navigation filter and the integrators of the envs that begin a new episode; the first
call of a batch size starts every env.

Actions are the env's ``wrench`` actions (X, Y, Z, N, buoyancy rate), each in [−1, 1].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.navigation import NavConfig, NavigationFilter
from auh_gym.config import resolve
from auh_gym.observation import O_RATES
from hydro.bem.database import HydroDatabase
from hydro.constants import LLOYD_EQUIVALENT
from hydro.sim.config import load_sim_config

N_WRENCH = 5


@dataclass(frozen=True)
class EnvFacts:
    """What a controller is told about the env it drives (from its config; nothing of the sea)."""

    ctrl_dt_s: float
    station_m: tuple[float, float, float]
    force_scale_n: tuple[float, float, float, float]
    """Wrench per unit action: X, Y, Z (N), N (N·m)."""
    action_mode: str = "wrench"

    @classmethod
    def of(cls, env: Any) -> EnvFacts:
        """The facts of a Gymnasium env or vector env built by :mod:`auh_gym`."""
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        eng = u.engine
        c = eng.cfg
        sx, sy, sz, sn = (float(v) for v in eng.action_scale)
        return cls(ctrl_dt_s=c.ctrl_dt_s, station_m=tuple(c.station_m), force_scale_n=(sx, sy, sz, sn),
                   action_mode=c.action_mode)


class BatchPolicy:
    """Shared batching of ``predict``: one observation or a batch in, the same shape of actions out."""

    n_act = N_WRENCH

    def _act(self, obs: np.ndarray, start: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
                ) -> tuple[np.ndarray, Any]:
        """SB3-style: actions for ``observation`` (n_obs,) or (n_envs, n_obs); the state is kept inside."""
        obs = np.asarray(observation, dtype=float)
        single = obs.ndim == 1
        obs2 = obs[None] if single else obs
        if obs2.ndim != 2 or obs2.shape[1] <= O_RATES + 2:
            raise ValueError(f"observation has shape {obs.shape}; expected (n_obs,) or (n_envs, n_obs)")
        n = obs2.shape[0]
        if episode_start is None:
            start = np.zeros(n, dtype=bool)
        else:
            start = np.asarray(episode_start, dtype=bool).reshape(-1)
            if start.shape != (n,):
                raise ValueError(f"episode_start has shape {start.shape}; expected ({n},)")
        act = np.clip(self._act(obs2, start), -1.0, 1.0).astype(np.float32)
        return (act[0] if single else act), state


def _navigate(pol: Any, obs: np.ndarray, start: np.ndarray, states: tuple[str, ...]) -> NavigationFilter:
    """The controller's navigation filter, updated with ``obs``.

    The per-env ``states`` (n, 3) of the envs that start an episode (all, for a new batch size) are zeroed and
    their filters restarted.
    """
    n = obs.shape[0]
    if pol.nav is None or pol.nav.n != n:
        pol.nav = NavigationFilter(n, pol.facts.station_m[2], pol.facts.ctrl_dt_s, pol.nav_cfg)
        for name in states:
            setattr(pol, name, np.zeros((n, 3)))
        start = np.ones(n, dtype=bool)
    if start.any():
        pol.nav.reset(start)
        for name in states:
            getattr(pol, name)[start] = 0.0
    pol.nav.update(obs)
    return pol.nav


class RandomPolicy(BatchPolicy):
    """Uniform random actions from a seeded generator (the floor of the leaderboard)."""

    def __init__(self, seed: int = 0, n_act: int = N_WRENCH) -> None:
        self.rng = np.random.default_rng(seed)
        self.n_act = n_act

    def _act(self, obs: np.ndarray, start: np.ndarray) -> np.ndarray:
        return self.rng.uniform(-1.0, 1.0, (obs.shape[0], self.n_act))


@dataclass(frozen=True)
class PIDGains:
    """Gains of :class:`PIDPolicy` (SI units). Defaults for the 122.6 kg AUH with ~60 kg of added mass."""

    approach_gain_s: float = 0.25
    """Desired velocity toward the station per metre of error, 1/s (a proportional guidance law)."""
    max_speed_m_s: float = 0.3
    """Limit of that desired horizontal speed. For a vehicle whose velocity keeps its direction in space, as this
    controller holds it, the disc's Munk moment overcomes its pitch and roll restoring at √(K55/(A33 − A11)) ≈
    0.42 m/s (docs/physics.md); 0.3 m/s keeps half the restoring (env ids -v3; it was 0.5, which tilted the disc
    into the hull)."""
    max_vertical_speed_m_s: float = 0.25
    velocity_gain_n_s_m: float = 180.0
    """Force per m/s of velocity error (the inner PID's P), N·s/m."""
    integral_gain_n_m_s: float = 6.0
    """Force per metre-second of accumulated position error (current, buoyancy offset), N/(m·s)."""
    integral_limit_n: float = 60.0
    """Anti-windup: the integral force stays within ± this, N."""
    integral_radius_m: float = 3.0
    """The integrators run only this close to the station (far out the guidance law saturates anyway)."""
    yaw_rate_gain_n_m_s: float = 60.0
    """Yaw moment per rad/s of yaw rate (the disc needs no heading; this stops it spinning), N·m·s."""


class PIDPolicy(BatchPolicy):
    """Depth, heading-rate and horizontal-position PID toward the station in the ship frame.

    Outer loop: a saturated proportional guidance law gives the desired velocity (ship frame) from the
    filtered position error; inner loop: force ∝ velocity error plus the integral of the position error;
    the horizontal force is turned into the body by the compass heading; yaw-rate damping on the IMU rate.
    The force scale of the env turns newtons into actions.
    """

    def __init__(self, facts: EnvFacts, gains: PIDGains | None = None, nav: NavConfig | None = None) -> None:
        if facts.action_mode != "wrench":
            raise ValueError(f"action_mode = {facts.action_mode!r}; the PID baseline drives 'wrench' actions")
        self.facts, self.g, self.nav_cfg = facts, gains or PIDGains(), nav
        self.nav: NavigationFilter | None = None
        self.integral = np.zeros((0, 3))

    def _act(self, obs: np.ndarray, start: np.ndarray) -> np.ndarray:
        g, dt = self.g, self.facts.ctrl_dt_s
        nav = _navigate(self, obs, start, ("integral",))
        err, vel = nav.pos, nav.vel
        # guidance: desired velocity toward the station, saturated
        vd = -g.approach_gain_s * err
        h = np.linalg.norm(vd[:, :2], axis=1, keepdims=True)
        vd[:, :2] *= np.minimum(1.0, g.max_speed_m_s / np.maximum(h, 1e-12))
        vd[:, 2] = np.clip(vd[:, 2], -g.max_vertical_speed_m_s, g.max_vertical_speed_m_s)
        near = np.linalg.norm(err, axis=1) < g.integral_radius_m
        self.integral[near] += err[near] * dt
        lim = g.integral_limit_n / max(g.integral_gain_n_m_s, 1e-12)
        np.clip(self.integral, -lim, lim, out=self.integral)
        force = g.velocity_gain_n_s_m * (vd - vel) - g.integral_gain_n_m_s * self.integral
        yaw = nav.yaw(obs)
        c, s = np.cos(yaw), np.sin(yaw)
        fx_b = c * force[:, 0] + s * force[:, 1]
        fy_b = -s * force[:, 0] + c * force[:, 1]
        sx, sy, sz, sn = self.facts.force_scale_n
        act = np.zeros((obs.shape[0], N_WRENCH))
        act[:, 0], act[:, 1], act[:, 2] = fx_b / sx, fy_b / sy, force[:, 2] / sz
        act[:, 3] = -g.yaw_rate_gain_n_m_s * obs[:, O_RATES + 2] / sn
        return act


@dataclass(frozen=True)
class LQRWeights:
    """Weights of :class:`LQRPolicy`'s cost Σ xᵀQx + uᵀRu per axis (SI units)."""

    position: float = 1.0
    """Per m² of position error."""
    velocity: float = 4.0
    """Per (m/s)² of velocity."""
    integral: float = 0.02
    """Per (m·s)² of the integrated position error (removes the offsets of current and buoyancy)."""
    force: float = 1e-4
    """Per N² of force."""
    max_error_m: float = 0.8
    """The position error fed to the regulator is clipped to this length (the approach from far out then
    runs at the regulator's speed for that error instead of saturating the thrusters): about 0.3 m/s, below the
    ≈ 0.42 m/s at which the disc's Munk moment overcomes its pitch restoring under control (env ids -v3; it was
    2.0, ~0.5 m/s, which flipped the disc within 10 s)."""
    drag_speed_m_s: float = 0.2
    """Speed at which the quadratic drag is linearised (8/(3π)·q·v, the describing-function value)."""


@dataclass(frozen=True)
class AxisModel:
    """One translational axis of the AUH at the station: (m + A) v̇ = −d v + F, F lagging its command."""

    mass_kg: float
    """Rigid-body mass plus the low-frequency added mass."""
    damping_n_s_m: float
    lag_s: float


def station_axes(db_path: str | None = None, station_m: tuple[float, float, float] = (3.0, -2.4, -2.0),
                 sim_config: str = "configs/sim/default.yaml", drag_speed_m_s: float = 0.2) -> list[AxisModel]:
    """The three translational axis models at the station, from the database and the simulation config.

    Mass: the AUH's plus the added mass at the database's lowest frequency (the slow manoeuvring motion);
    damping: the config's linear damping plus its quadratic drag linearised at ``drag_speed_m_s``; lag:
    the thrusters' time constant.
    """
    sim = load_sim_config(resolve(sim_config))
    db = HydroDatabase(resolve(db_path or sim.database))
    co = db.coefficients(np.asarray(station_m, dtype=float), float(db.omegas[0]), 0.0)
    added = np.diag(co[0])[:3]
    mass = db.cfg.auh.mass_kg
    lin = np.asarray(sim.damping.linear)[:3]
    quad = np.asarray(sim.damping.quadratic)[:3]
    lag = max(t.time_constant_s for t in sim.thrusters)
    return [AxisModel(mass + float(added[i]), float(lin[i] + LLOYD_EQUIVALENT * quad[i] * drag_speed_m_s), lag)
            for i in range(3)]


def lqr_gain(axis: AxisModel, dt: float, w: LQRWeights) -> np.ndarray:
    """Discrete-time LQR gain (1, 4) on the state (∫e, e, v, F) of one axis, zero-order hold at ``dt``."""
    from scipy.linalg import expm, solve_discrete_are

    m, d, tau = axis.mass_kg, axis.damping_n_s_m, axis.lag_s
    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0],
                  [0.0, 0.0, -d / m, 1.0 / m],
                  [0.0, 0.0, 0.0, -1.0 / tau]])
    b = np.array([[0.0], [0.0], [0.0], [1.0 / tau]])
    big = np.zeros((5, 5))
    big[:4, :4], big[:4, 4:] = a * dt, b * dt
    ez = expm(big)
    ad, bd = ez[:4, :4], ez[:4, 4:]
    q = np.diag([w.integral, w.position, w.velocity, 0.0])
    r = np.array([[w.force]])
    p = solve_discrete_are(ad, bd, q, r)
    return np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)


class LQRPolicy(BatchPolicy):
    """A discrete-time LQR per translational axis, designed from the model linearised at the station.

    State per axis: the integrated and the (clipped) position error and the velocity from the navigation
    filter, and the thrust it commanded (its own model of the lagging thrusters). Designed on
    :func:`station_axes` (mass + low-frequency added mass, linear + linearised quadratic damping, thruster
    lag); the horizontal forces are turned into the body by the compass heading; yaw-rate damping as PID's.
    """

    def __init__(self, facts: EnvFacts, axes: list[AxisModel] | None = None, weights: LQRWeights | None = None,
                 nav: NavConfig | None = None, yaw_rate_gain_n_m_s: float = 60.0) -> None:
        if facts.action_mode != "wrench":
            raise ValueError(f"action_mode = {facts.action_mode!r}; the LQR baseline drives 'wrench' actions")
        self.facts, self.w, self.nav_cfg = facts, weights or LQRWeights(), nav
        self.axes = axes or station_axes(station_m=facts.station_m, drag_speed_m_s=self.w.drag_speed_m_s)
        self.gains = np.vstack([lqr_gain(ax, facts.ctrl_dt_s, self.w) for ax in self.axes])  # (3, 4)
        self.alpha = np.array([1.0 - np.exp(-facts.ctrl_dt_s / ax.lag_s) for ax in self.axes])
        self.kr = yaw_rate_gain_n_m_s
        self.nav: NavigationFilter | None = None
        self.integral, self.force = np.zeros((0, 3)), np.zeros((0, 3))

    def _act(self, obs: np.ndarray, start: np.ndarray) -> np.ndarray:
        n = obs.shape[0]
        nav = _navigate(self, obs, start, ("integral", "force"))
        e = nav.pos.copy()
        length = np.linalg.norm(e, axis=1, keepdims=True)
        e *= np.minimum(1.0, self.w.max_error_m / np.maximum(length, 1e-12))
        near = length[:, 0] < self.w.max_error_m
        self.integral[near] += e[near] * self.facts.ctrl_dt_s
        k = self.gains
        cmd = -(k[None, :, 0] * self.integral + k[None, :, 1] * e + k[None, :, 2] * nav.vel
                + k[None, :, 3] * self.force)
        sx, sy, sz, sn = self.facts.force_scale_n
        limit = np.array([min(sx, sy), min(sx, sy), sz])
        cmd = np.clip(cmd, -limit, limit)
        self.force += self.alpha * (cmd - self.force)  # the thrust the lagging thrusters now give
        yaw = nav.yaw(obs)
        c, s = np.cos(yaw), np.sin(yaw)
        act = np.zeros((n, N_WRENCH))
        act[:, 0] = (c * cmd[:, 0] + s * cmd[:, 1]) / sx
        act[:, 1] = (-s * cmd[:, 0] + c * cmd[:, 1]) / sy
        act[:, 2] = cmd[:, 2] / sz
        act[:, 3] = -self.kr * obs[:, O_RATES + 2] / sn
        return act
