"""Classical controllers behind the Stable-Baselines3 policy interface, on the navigation filter.

Every policy here answers ``predict(obs, state=None, episode_start=None, deterministic=True)`` with
``(actions, state)`` for one observation (n_obs,) or a batch (n_envs, n_obs), like an SB3 model, so the
evaluation harness runs all of them the same way. ``episode_start`` (a bool per env, as SB3's callers pass
it) restarts the navigation filter and the integrators of the envs that begin a new episode; the first
call of a batch size starts every env.

Actions are the env's ``wrench`` actions (X, Y, Z, K, M, N, buoyancy rate), each in [−1, 1]. Both controllers hold
the station's position and the ship's roll and pitch: they know the ship's motion from what the observation gives
of it (the ship MRU's last sample, trusted as it is fresh: :func:`ship_reference`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from agents.navigation import NavConfig, NavigationFilter
from auh_gym.config import resolve
from auh_gym.core import N_WRENCH_ACTIONS
from auh_gym.observation import (
    N_BASE_OBS,
    N_PRIV_OBS,
    O_DVL_MODE,
    O_HEAVE,
    O_PITCH,
    O_RATES,
    O_ROLL,
    O_SHIP_AGE,
    O_SHIP_ATT,
    O_SHIP_RATES,
    O_STATION_ACC,
    O_STATION_VEL,
    P_ATTITUDE,
    P_BODY_VELOCITY,
    P_POSITION,
    P_SHIP,
    P_VELOCITY,
)
from hydro.bem.database import HydroDatabase
from hydro.sim.config import load_sim_config
from hydro.sim.linear import LinearModel, manoeuvring_model

N_WRENCH = N_WRENCH_ACTIONS


@dataclass(frozen=True)
class EnvFacts:
    """What a controller is told about the env it drives (from its config; nothing of the sea)."""

    ctrl_dt_s: float
    station_m: tuple[float, float, float]
    force_scale_n: tuple[float, float, float, float, float, float]
    """Wrench per unit action: X, Y, Z (N), K, M, N (N·m)."""
    action_mode: str = "wrench"
    keel_lever_m: float = 1.15
    """Height of the ship's keel above the station (the hull-track DVL's point above it), m."""
    allocation: tuple[tuple[float, ...], ...] | None = None
    """The env's least-norm allocation B⁺ (8, 6): each thruster's horizontal (4) and vertical (4) force per unit
    of wrench (:mod:`auh_gym.allocation`); None when unknown."""
    max_thrust_n: float = 122.6
    """Each thruster's thrust limit, N."""

    @classmethod
    def of(cls, env: Any) -> EnvFacts:
        """The facts of a Gymnasium env or vector env built by :mod:`auh_gym`."""
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        eng = u.engine
        c = eng.cfg
        scale = tuple(float(v) for v in eng.action_scale)
        alloc = tuple(tuple(float(v) for v in row) for row in eng.allocation)
        return cls(ctrl_dt_s=c.ctrl_dt_s, station_m=tuple(c.station_m), force_scale_n=scale,  # type: ignore[arg-type]
                   action_mode=c.action_mode, keel_lever_m=-eng.db.cfg.ship.draft_m - c.station_m[2],
                   allocation=alloc, max_thrust_n=float(eng.max_thrust_n))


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


class ShipReference(NamedTuple):
    """What to hold relative to, from the ship MRU's last sample (:func:`ship_reference`), ship's mean frame."""

    attitude: np.ndarray
    """(n, 2) the ship's roll and pitch, rad."""
    rates: np.ndarray
    """(n, 3) its rates p, q, r, rad/s."""
    heave: np.ndarray
    """(n,) the station point's heave, m."""
    velocity: np.ndarray
    """(n, 3) its velocity, m/s."""
    acceleration: np.ndarray
    """(n, 3) its acceleration, m/s²."""


def ship_reference(obs: np.ndarray, horizon_s: float) -> ShipReference:
    """The ship's motion now from the ship MRU's last sample, carried forward over its age, trusted as it is fresh.

    The sample is trusted by the weight max(0, 1 − age / ``horizon_s``): a fresh optical sample nearly fully, an
    acoustic one seconds old not at all (then the reference is the ship's mean: upright, at the mean station).
    """
    age = obs[:, O_SHIP_AGE]
    w = np.clip(1.0 - age / max(horizon_s, 1e-9), 0.0, 1.0)[:, None]
    lead = np.minimum(age, horizon_s)[:, None]
    rates = w * obs[:, O_SHIP_RATES:O_SHIP_RATES + 3]
    att = w * obs[:, O_SHIP_ATT:O_SHIP_ATT + 2] + rates[:, :2] * lead
    acc = w * obs[:, O_STATION_ACC:O_STATION_ACC + 3]
    vel = w * obs[:, O_STATION_VEL:O_STATION_VEL + 3] + acc * lead
    heave = w[:, 0] * obs[:, O_HEAVE] + vel[:, 2] * lead[:, 0]
    return ShipReference(att, rates, heave, vel, acc)


def relative_velocity(nav: NavigationFilter, obs: np.ndarray, ref: ShipReference, lever_m: float) -> np.ndarray:
    """(n, 3) the velocity relative to the station point, ship frame, m/s.

    Hull track gives it relative to the hull point above, which moves with the ship as the station does but for
    the ship's rotation about their vertical distance ``lever_m`` (station below the keel); the other modes give
    it over ground (the water's velocity estimated by the filter), less the station's.
    """
    vel = nav.vel.copy()
    hull = obs[:, O_DVL_MODE + 2] > 0.5
    w = ref.rates
    vel[hull, 0] += w[hull, 1] * lever_m
    vel[hull, 1] -= w[hull, 0] * lever_m
    vel[~hull] -= ref.velocity[~hull]
    return vel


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
    attitude_gain_n_m_rad: float = 180.0
    """Roll and pitch moment per rad of attitude relative to the ship's, N·m/rad: with the restoring
    ρgV·BG = 44.5 N·m/rad and I + A ≈ 14 kg·m², a closed loop near 4 rad/s, above the 1.78 rad/s roll resonance."""
    attitude_rate_gain_n_m_s: float = 85.0
    """Roll and pitch moment per rad/s of rate relative to the ship's, N·m·s (ζ ≈ 0.8 with the above)."""
    reference_horizon_s: float = 0.6
    """The ship MRU sample's trust falls to 0 at this age (:func:`ship_reference`)."""
    feedforward_mass_kg: tuple[float, float, float] = (150.0, 150.0, 0.0)
    """Force per m/s² of the station's acceleration (ship frame x, y, z), so that the vehicle moves with the ship:
    horizontally the AUH's mass with its low-frequency added mass at the station (150 kg,
    :func:`hydro.sim.linear.manoeuvring_model`); vertically none (its 405 kg tracked the station's heave better,
    0.36 → 0.23 m/s RMS relative in a beam sea of Hs 0.5 m, but drove the vehicle into the keel in 5 of 8 held
    episodes; docs/agents.md)."""


class PIDPolicy(BatchPolicy):
    """Position PID toward the station in the ship frame, roll and pitch PD relative to the ship, yaw-rate damping.

    Outer loop: a saturated proportional guidance law gives the desired velocity (ship frame) from the
    filtered position error (its vertical part to the station's heave, :func:`ship_reference`); inner loop: force ∝
    velocity error plus the integral of the position error; the horizontal force is turned into the body by the
    compass heading. Roll and pitch: moments ∝ the IMU's attitude and rates relative to the ship's reference.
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
        ref = ship_reference(obs, g.reference_horizon_s)
        err = nav.pos.copy()
        err[:, 2] -= ref.heave
        vel = relative_velocity(nav, obs, ref, self.facts.keel_lever_m)
        # guidance: desired velocity toward the station, saturated
        vd = -g.approach_gain_s * err
        h = np.linalg.norm(vd[:, :2], axis=1, keepdims=True)
        vd[:, :2] *= np.minimum(1.0, g.max_speed_m_s / np.maximum(h, 1e-12))
        vd[:, 2] = np.clip(vd[:, 2], -g.max_vertical_speed_m_s, g.max_vertical_speed_m_s)
        near = np.linalg.norm(err, axis=1) < g.integral_radius_m
        self.integral[near] += err[near] * dt
        lim = g.integral_limit_n / max(g.integral_gain_n_m_s, 1e-12)
        np.clip(self.integral, -lim, lim, out=self.integral)
        force = (g.velocity_gain_n_s_m * (vd - vel) - g.integral_gain_n_m_s * self.integral
                 + np.asarray(g.feedforward_mass_kg) * ref.acceleration)
        yaw = nav.yaw(obs)
        c, s = np.cos(yaw), np.sin(yaw)
        fx_b = c * force[:, 0] + s * force[:, 1]
        fy_b = -s * force[:, 0] + c * force[:, 1]
        moment = (-g.attitude_gain_n_m_rad * (obs[:, O_ROLL:O_PITCH + 1] - ref.attitude)
                  - g.attitude_rate_gain_n_m_s * (obs[:, O_RATES:O_RATES + 2] - ref.rates[:, :2]))
        sc = self.facts.force_scale_n
        act = np.zeros((obs.shape[0], N_WRENCH))
        act[:, 0], act[:, 1], act[:, 2] = fx_b / sc[0], fy_b / sc[1], force[:, 2] / sc[2]
        act[:, 3], act[:, 4] = moment[:, 0] / sc[3], moment[:, 1] / sc[4]
        act[:, 5] = -g.yaw_rate_gain_n_m_s * (obs[:, O_RATES + 2] - ref.rates[:, 2]) / sc[5]
        return act


@dataclass(frozen=True)
class LQRWeights:
    """Weights of :class:`LQRPolicy`'s cost Σ xᵀQx + uᵀRu (SI units)."""

    position: float = 1.0
    """Per m² of position error."""
    velocity: float = 4.0
    """Per (m/s)² of velocity."""
    integral: float = 0.02
    """Per (m·s)² of the integrated position error (removes the offsets of current and buoyancy)."""
    attitude: float = 30.0
    """Per rad² of roll and pitch relative to the ship's."""
    attitude_rate: float = 30.0
    """Per (rad/s)² of roll and pitch rate relative to the ship's (5°/s weighs as 0.25 m/s does)."""
    yaw_rate: float = 1.0
    """Per (rad/s)² of yaw rate (the disc needs no heading)."""
    force: float = 1e-4
    """Per N² of force."""
    moment: float = 5e-4
    """Per (N·m)² of moment (a moment's unit at action 1 is ≈ 0.45 m × a force's)."""
    max_error_m: float = 0.8
    """The position error fed to the regulator is clipped to this length (the approach from far out then
    runs at the regulator's speed for that error instead of saturating the thrusters): about 0.3 m/s, below the
    ≈ 0.42 m/s at which the disc's Munk moment overcomes its pitch restoring under control (env ids -v3; it was
    2.0, ~0.5 m/s, which flipped the disc within 10 s)."""
    drag_speed_m_s: float = 0.2
    """Speed at which the quadratic drag is linearised (8/(3π)·q·v, the describing-function value)."""
    reference_horizon_s: float = 0.6
    """The ship MRU sample's trust falls to 0 at this age (:func:`ship_reference`)."""
    feedforward_axes: tuple[float, float, float] = (1.0, 1.0, 0.0)
    """Share of the model's mass times the station's acceleration fed forward per axis x, y, z (heave: none, as
    :attr:`PIDGains.feedforward_mass_kg`)."""


N_LQR = 20
"""LQR state: ∫e (3), e (3), roll and pitch (2), u v w p q r (6), the wrench the thrusters give (6)."""


def station_model(db_path: str | None = None, station_m: tuple[float, float, float] = (3.0, -2.4, -2.0),
                  sim_config: str = "configs/sim/default.yaml", drag_speed_m_s: float = 0.2) -> LinearModel:
    """The linearised 6-DOF manoeuvring model at the station (:func:`hydro.sim.linear.manoeuvring_model`)."""
    sim = load_sim_config(resolve(sim_config))
    db = HydroDatabase(resolve(db_path or sim.database))
    return manoeuvring_model(db, sim, station_m, speed_m_s=drag_speed_m_s)


def lqr_plant(model: LinearModel, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The regulator's plant, discrete (A_d (:data:`N_LQR`, :data:`N_LQR`), B_d (:data:`N_LQR`, 6)), zero-order hold.

    The manoeuvring model with integral and actuator-lag states. The yaw angle is left out (nothing depends on it:
    the disc has no yaw restoring and its matrices do not turn with the yaw).
    """
    from scipy.linalg import expm

    a12, b12 = model.state_space()
    keep = [0, 1, 2, 3, 4, 6, 7, 8, 9, 10, 11]  # η without ψ, then ν
    a11, b11 = a12[np.ix_(keep, keep)], b12[keep]
    lag = model.wrench_lags()
    n = N_LQR
    a = np.zeros((n, n))
    a[0:3, 3:6] = np.eye(3)       # d∫e/dt = e
    a[3:14, 3:14] = a11           # the manoeuvring model
    a[3:14, 14:20] = b11          # driven by the wrench the thrusters give
    a[14:20, 14:20] = -np.diag(1.0 / lag)
    b = np.zeros((n, 6))
    b[14:20] = np.diag(1.0 / lag)
    big = np.zeros((n + 6, n + 6))
    big[:n, :n], big[:n, n:] = a * dt, b * dt
    ez = expm(big)
    return ez[:n, :n], ez[:n, n:]


def lqr_cost(w: LQRWeights) -> tuple[np.ndarray, np.ndarray]:
    """The stage cost's Q (:data:`N_LQR`, :data:`N_LQR`) and R (6, 6) of ``w``."""
    q = np.diag([w.integral] * 3 + [w.position] * 3 + [w.attitude] * 2 + [w.velocity] * 3
                + [w.attitude_rate] * 2 + [w.yaw_rate] + [0.0] * 6)
    return q, np.diag([w.force] * 3 + [w.moment] * 3)


def lqr_solution(model: LinearModel, dt: float, w: LQRWeights
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Discrete-time LQR on :func:`lqr_plant`: gain K (6, :data:`N_LQR`), (A_d, B_d) and the Riccati solution P."""
    from scipy.linalg import solve_discrete_are
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):  # one thread: the same round-off in every process (Ray workers give local results)
        ad, bd = lqr_plant(model, dt)
        q, r = lqr_cost(w)
        p = solve_discrete_are(ad, bd, q, r)
        return np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad), ad, bd, p


def lqr_design(model: LinearModel, dt: float, w: LQRWeights) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discrete-time LQR gain K (6, :data:`N_LQR`) on :func:`lqr_plant`, and the (A_d, B_d) it was designed on."""
    k, ad, bd, _ = lqr_solution(model, dt, w)
    return k, ad, bd


class LQRPolicy(BatchPolicy):
    """A discrete-time LQR on the linearised 6-DOF manoeuvring model at the station, from the navigation filter.

    State: the integrated and the (clipped) position error relative to the station (its heave from the ship
    MRU), roll and pitch relative to the ship's, the velocities (the filter's, turned into the heading frame)
    and rates (the IMU's, roll and pitch relative to the ship's), and the wrench it commanded through its own
    model of the thrusters' lags. Designed by :func:`lqr_design` on :func:`station_model` (rigid-body mass + the
    database's low-frequency added mass with its couplings, linear + linearised quadratic damping, the roll and
    pitch restoring); the wrench is in the heading frame, which upright is the body's. With ``privileged=True`` the
    state is the env's true one (the privileged block; the whole observation must be given), the station's true
    acceleration fed forward: the regulator with perfect knowledge.
    """

    def __init__(self, facts: EnvFacts, model: LinearModel | None = None, weights: LQRWeights | None = None,
                 nav: NavConfig | None = None, privileged: bool = False) -> None:
        if facts.action_mode != "wrench":
            raise ValueError(f"action_mode = {facts.action_mode!r}; the LQR baseline drives 'wrench' actions")
        self.facts, self.w, self.nav_cfg = facts, weights or LQRWeights(), nav
        self.model = model or station_model(station_m=facts.station_m, drag_speed_m_s=self.w.drag_speed_m_s)
        self.gain, self.ad, self.bd, self.riccati = lqr_solution(self.model, facts.ctrl_dt_s, self.w)
        self.privileged = privileged
        self.alpha = 1.0 - np.exp(-facts.ctrl_dt_s / self.model.wrench_lags())
        self.nav: NavigationFilter | None = None
        self.integral, self.force = np.zeros((0, 3)), np.zeros((0, 6))

    def _state(self, obs: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The regulator's state x (n, :data:`N_LQR`) and the feedforward wrench (n, 6) from the sensors."""
        if self.privileged:
            return self._true_state(obs, start)
        n = obs.shape[0]
        nav = _navigate(self, obs, start, ("integral",))
        ref = ship_reference(obs, self.w.reference_horizon_s)
        e = nav.pos.copy()
        e[:, 2] -= ref.heave
        yaw = nav.yaw(obs)
        x = np.zeros((n, N_LQR))
        x[:, 6:8] = obs[:, O_ROLL:O_PITCH + 1] - ref.attitude
        x[:, 8:11] = relative_velocity(nav, obs, ref, self.facts.keel_lever_m)
        x[:, 11:14] = obs[:, O_RATES:O_RATES + 3] - ref.rates
        return self._assemble(x, e, yaw, ref.acceleration)

    def _true_state(self, obs: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_state` from the privileged block (the true state) instead of the sensors."""
        n = obs.shape[0]
        j = N_BASE_OBS + N_WRENCH
        if obs.shape[1] < j + N_PRIV_OBS:
            raise ValueError(f"observation has {obs.shape[1]} values; the privileged controller needs "
                             f"{j + N_PRIV_OBS} (the env built with privileged: true, the whole observation)")
        if self.integral.shape[0] != n:
            self.integral = np.zeros((n, 3))
            start = np.ones(n, dtype=bool)
        self.integral[start] = 0.0
        pr = obs[:, j:]
        x = np.zeros((n, N_LQR))
        ship = pr[:, P_SHIP:P_SHIP + 8]
        x[:, 6:8] = pr[:, P_ATTITUDE:P_ATTITUDE + 2] - ship[:, 0:2]
        x[:, 8:11] = pr[:, P_VELOCITY:P_VELOCITY + 3]
        x[:, 11:14] = pr[:, P_BODY_VELOCITY + 3:P_BODY_VELOCITY + 6] - ship[:, 2:5]
        return self._assemble(x, pr[:, P_POSITION:P_POSITION + 3].copy(), pr[:, P_ATTITUDE + 2], ship[:, 5:8])

    def _assemble(self, x: np.ndarray, e: np.ndarray, yaw: np.ndarray, acc: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Fill ``x`` with the integral, the clipped error and the lag states; turn the ship-frame parts.

        ``x[:, 8:11]`` holds the relative velocity in the ship frame on entry; ``e`` is the position error and
        ``acc`` the station's acceleration, ship frame.
        """
        length = np.linalg.norm(e, axis=1, keepdims=True)
        e = e * np.minimum(1.0, self.w.max_error_m / np.maximum(length, 1e-12))
        near = length[:, 0] < self.w.max_error_m
        self.integral[near] += e[near] * self.facts.ctrl_dt_s
        c, s = np.cos(yaw), np.sin(yaw)

        def heading_frame(v: np.ndarray) -> np.ndarray:
            return np.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1], v[:, 2]], axis=1)

        x[:, 0:3] = heading_frame(self.integral)
        x[:, 3:6] = heading_frame(e)
        x[:, 8:11] = heading_frame(x[:, 8:11])
        x[:, 14:20] = self.force
        # feedforward: the force that moves the vehicle with the station (the model's mass times its acceleration)
        ff = np.zeros((x.shape[0], 6))
        # (einsum, not BLAS: the same round-off on any thread count, so that Ray workers give the local results)
        ff[:, :3] = np.einsum("ij,nj->ni", self.model.mass[:3, :3],
                              heading_frame(acc * np.asarray(self.w.feedforward_axes)))
        return x, ff

    def _command(self, x: np.ndarray, ff: np.ndarray) -> np.ndarray:
        """The wrench (n, 6), N and N·m: the gain's, plus the feedforward, within each axis's range."""
        sc = np.asarray(self.facts.force_scale_n)
        return np.clip(ff - np.einsum("ij,nj->ni", self.gain, x), -sc, sc)

    def _act(self, obs: np.ndarray, start: np.ndarray) -> np.ndarray:
        n = obs.shape[0]
        if self.force.shape[0] != n:
            self.force = np.zeros((n, 6))
        if start.any():
            self.force[start] = 0.0
        x, ff = self._state(obs, start)
        cmd = self._command(x, ff)
        self.force += self.alpha * (cmd - self.force)  # the wrench the lagging thrusters now give
        act = np.zeros((n, N_WRENCH))
        act[:, :6] = cmd / np.asarray(self.facts.force_scale_n)
        return act
