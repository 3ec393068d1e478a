"""The batched engine behind every environment: N AUHs on one coefficient table, stepped by one numba kernel.

The single env is this engine with N = 1, the vector env with N = num_envs, so the two run the same code and
give the same trajectories for the same seeds. Per env: a scenario drawn at reset from that env's own
generator, the vehicle state of :mod:`hydro.sim.model`, the sensors' clocks and held samples, the USBL fix in
flight, a buffer of noise draws (refilled from the env's generator every :data:`CHUNK` steps) and the hold
timer. One control step: actions → thruster commands → ``substeps`` physics steps → ship motion → sensors
→ reward terms → termination → observation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from auh_gym import observation, rewards, sensors
from auh_gym.allocation import allocation_matrix, wrench_scale
from auh_gym.area import table_axes
from auh_gym.config import HS_ENVELOPE_M, TP_ENVELOPE_S, EnvConfig, resolve
from auh_gym.kernel import (  # noqa: F401  (outcome codes, re-exported for the envs)
    CHUNK,
    ENV_PARAMS,
    HULL,
    LEFT_AREA,
    NONFINITE,
    OUTCOMES,
    RUNNING,
    SUCCESS,
    SURFACE,
    EnvArrays,
    observe_reset,
    step_parallel,
    step_serial,
)
from auh_gym.observation import N_BASE_OBS, N_PRIV_OBS  # noqa: F401  (the sizes, re-exported for the envs)
from hydro.bem.database import HydroDatabase
from hydro.constants import wavenumber
from hydro.freq.rao import ship_rao
from hydro.sea.spectra import spectrum
from hydro.sea.synthesis import SeaState
from hydro.sim import kernel as SK
from hydro.sim import model as SM
from hydro.sim.config import load_sim_config
from hydro.sim.jit import record
from hydro.sim.table import default_cache_dir
from hydro.validation import check_range

N_WRENCH_ACTIONS, N_THRUSTER_ACTIONS = 7, 9
"""Action sizes: ``wrench`` (X, Y, Z, K, M, N, buoyancy rate), ``thrusters`` (4 thrusts, 4 angles, buoyancy rate)."""
OPTION_KEYS = ("hs_m", "tp_s", "heading_deg", "current_speed_m_s", "current_direction_deg", "start_m", "yaw_deg",
               "sensor_quality", "mass_scale", "inertia_scale", "damping_scale", "roll_pitch_damping_ratio")
"""Keys ``reset(options=...)`` accepts: each fixes that part of the scenario for the episode."""


class Scenario(NamedTuple):
    """What one episode drew (reported in ``info["scenario"]`` at reset)."""

    hs_m: float
    tp_s: float
    heading_deg: float
    current_speed_m_s: float
    current_direction_deg: float
    start_m: tuple[float, float, float]
    yaw_deg: float
    sensor_quality: float
    mass_scale: float
    inertia_scale: float
    damping_scale: float
    roll_pitch_damping_ratio: float
    """Roll and pitch linear damping as a fraction of critical (:class:`auh_gym.config.ModelRandomisation`)."""


def obs_bounds(n_act: int, privileged: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the observation (:func:`auh_gym.observation.bounds`)."""
    return observation.bounds(n_act, privileged)


def compiled_entry(fn: Any, *args: Any) -> Any:
    """The machine-code entry of the numba function ``fn`` for the types of ``args``, compiled (or loaded) now.

    A call through numba's dispatcher types every argument first; for the engine's three named tuples of some
    85 arrays that costs more than a single env's whole physics step (about 20 µs against 7 µs). The engine's
    arguments keep their types for its life (the same arrays, updated in place), so it resolves the compiled
    entry once here and calls it directly; :meth:`Engine.step` checks the two arguments that change per call
    (actions and mask) for the dtype, shape and layout the entry was compiled for.
    """
    if not hasattr(fn, "overloads"):  # NUMBA_DISABLE_JIT: the plain Python function
        return fn
    sig = tuple(fn.typeof_pyval(a) for a in args)
    fn.compile(sig)
    return fn.overloads[sig].entry_point


def _jittered(cfg: EnvConfig) -> tuple[np.ndarray, np.ndarray]:
    """The fixed component frequencies of one heading (one per bin, jittered) and the bin widths."""
    sc = cfg.sea
    edges = np.linspace(sc.omega_min_rad_s, sc.omega_max_rad_s, sc.n_components + 1)
    rng = np.random.default_rng(sc.component_seed)
    w = edges[:-1] + rng.uniform(0.0, 1.0, sc.n_components) * np.diff(edges)
    return w, np.diff(edges)


class Engine:
    """N environments of one configuration on one coefficient table."""

    def __init__(self, cfg: EnvConfig, n_envs: int, *, progress: bool = True) -> None:
        if not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
            raise ValueError(f"n_envs = {n_envs!r}; allowed: a positive integer")
        self.cfg = cfg
        self.n = int(n_envs)
        sim = load_sim_config(resolve(cfg.sim_config))
        self.sim = sim.with_timing(cfg)
        self.db = HydroDatabase(resolve(self.sim.database))
        water = self.db.cfg.water
        heads = np.radians(np.asarray(cfg.sea.headings_deg))
        for h in heads:
            self.db.check_heading(float(h))
        w1, dw1 = _jittered(cfg)
        self.db.check_band(w1)
        nh = len(heads)
        if cfg.sea.calm:  # one silent component: the kernel's cost does not grow with an unused sea
            omega, dw, head = np.array([1.0]), np.array([0.0]), np.array([heads[0]])
        else:
            omega, dw, head = np.tile(w1, nh), np.tile(dw1, nh), np.repeat(heads, len(w1))
        k = np.array([wavenumber(float(w), water.depth_m, water.g_m_s2) for w in omega])
        sea = SeaState(omega=omega, k=k, amplitude=np.zeros_like(omega), phase=np.zeros_like(omega), heading=head)
        self.omega, self.dw, self.comp_heading = omega, dw, head
        self.heading_index = np.repeat(np.arange(nh), len(w1)) if not cfg.sea.calm else np.zeros(1, dtype=int)
        self.axes = table_axes(self.db, cfg.area)
        self.model = SM.build_model(self.db, self.sim, sea, cfg.station_m, axes=self.axes,
                                    cache_dir=default_cache_dir(), progress=progress, table_headings=list(heads))
        # above the table's top layer (0.6 m deep) its coefficients are held up to the area's top (the surface)
        self.model = self.model._replace(z_hold=float(cfg.area.z_m[1]))
        xi = np.array([ship_rao(self.db, float(w), float(h)) for w, h in zip(omega, head, strict=True)])
        nb, nc = self.n, len(omega)
        start = np.tile(np.asarray(cfg.station_m, dtype=float), (nb, 1))
        self.state = SM.blank_state(self.model, np.zeros((nb, nc)), np.zeros((nb, nc)), start)
        self.n_act = N_WRENCH_ACTIONS if cfg.action_mode == "wrench" else N_THRUSTER_ACTIONS
        self.n_obs = N_BASE_OBS + self.n_act + (N_PRIV_OBS if cfg.privileged else 0)
        thr = self.sim.thrusters
        tmax = min(t.max_thrust_n for t in thr)
        self.effectiveness, alloc = allocation_matrix(thr)
        scale = wrench_scale(alloc, tmax)  # action 1 on one axis alone drives the most-loaded thruster to its limit
        auh = self.db.auh
        sc, ship = cfg.success, self.db.cfg.ship
        par = record(
            ENV_PARAMS,
            ctrl_dt_s=float(cfg.ctrl_dt_s), substeps=int(cfg.substeps), thruster_mode=cfg.action_mode == "thrusters",
            privileged=bool(cfg.privileged), max_thrust_n=float(tmax),
            max_vector_rad=min(math.radians(t.max_vector_deg) for t in thr),
            engine_rate_m3_s=min(eng.max_rate_ml_s for eng in self.sim.buoyancy_engines) * 1e-6,
            action_scale=tuple(float(v) for v in scale),
            position_tol_m=float(sc.position_tol_m), speed_tol_m_s=float(sc.speed_tol_m_s),
            rate_tol_rad_s=math.radians(sc.rate_tol_deg_s), hold_s=float(sc.hold_s), terminate=bool(sc.terminate),
            ship_half_length_m=0.5 * ship.length_m, ship_half_beam_m=0.5 * ship.beam_m,
            ship_draft_m=float(ship.draft_m), auh_radius_m=float(auh.radius), auh_half_height_m=float(auh.half_height),
            auh_bg_m=float(auh.bg), station_m=cfg.station_m,
            wave_ramp_s=float(cfg.wave_ramp_s), depth_m=float(water.depth_m))
        self.action_scale = scale
        """Wrench at action 1 per axis: X, Y, Z (N), K, M, N (N·m)."""
        self.allocation, self.max_thrust_n = alloc, float(tmax)
        """The least-norm allocation B⁺ (8, 6) of the wrench action, and each thruster's thrust limit (N)."""
        a = cfg.area
        obs_lo, obs_hi = obs_bounds(self.n_act, cfg.privileged)
        self.arrays = EnvArrays(
            xi_ship=np.ascontiguousarray(xi), phase=np.zeros((nb, nc)), ship_ph=np.zeros((nb, nc), dtype=complex),
            ship_rot=np.exp(1j * omega * cfg.ctrl_dt_s), par=par,
            area=np.array([*a.x_m, *a.y_m, *a.z_m]), sp=sensors.pack_params(cfg.sensors),
            shape=rewards.shaping(cfg.reward), alloc=np.ascontiguousarray(alloc), qual=np.ones(nb),
            clock=np.zeros((nb, sensors.N_SENSORS)), pend=np.full((nb, 5), np.nan), fix=np.zeros((nb, 4)),
            meas=np.zeros((nb, sensors.N_MEAS)), ship_pend=np.full((nb, 2, sensors.N_SHIP + 2), np.nan),
            ship_held=np.zeros((nb, sensors.N_SHIP + 2)),
            noise=np.zeros((nb, CHUNK, sensors.N_NOISE)),
            nidx=np.full(nb, CHUNK, dtype=np.int64), last_act=np.zeros((nb, self.n_act)),
            track=np.zeros((nb, 4)), cmd=np.zeros((nb, SK.N_COMMANDS)), rec=np.zeros((1, 1, SK.N_POSE)),
            eta=np.zeros((1, 1)),
            weights=rewards.weights(cfg.reward), obs_lo=obs_lo, obs_hi=obs_hi,
            obs32=np.zeros((nb, self.n_obs), dtype=np.float32), reward=np.zeros(nb))
        self.weights = self.arrays.weights
        """The reward weights of :data:`auh_gym.rewards.TERMS` (the kernel's own array)."""
        self.obs = np.zeros((nb, self.n_obs))
        self.terms = np.zeros((nb, len(rewards.TERMS)))
        self.codes = np.zeros(nb, dtype=np.int64)
        self.scenarios: list[Scenario | None] = [None] * nb
        # one compiled per-env path for every batch size (_step_range): a single env and a vector env give the same
        # observations to the bit (the float64 rewards to rounding: the fast-math kernel is compiled into two callers,
        # which may fuse its arithmetic differently); a single env steps on its own thread (waking the workers costs
        # more than its step)
        self._kernel = step_serial if nb == 1 else step_parallel
        self._step: Any = None  # its compiled entry (compiled_entry), resolved at the first step
        self._bound: tuple | None = None  # the objects it was resolved for
        self._defaults = SM.blank_state(self.model, np.zeros((1, nc)), np.zeros((1, nc)), start[:1])

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the compiled entry (a machine-code handle): it is resolved again at the next step."""
        state = self.__dict__.copy()
        state["_step"], state["_bound"] = None, None
        return state

    # ------------------------------------------------------------------------------------------ reset
    def _refill(self, b: int, rng: np.random.Generator) -> None:
        e = self.arrays
        k = sensors.N_NORMALS
        e.noise[b, :, :k] = rng.standard_normal((CHUNK, k))
        e.noise[b, :, k:] = rng.random((CHUNK, sensors.N_NOISE - k))
        e.nidx[b] = 0

    def draw(self, rng: np.random.Generator, options: Mapping[str, Any] | None) -> Scenario:
        """A scenario from ``rng`` (always the same number of draws), with ``options`` fixing parts of it."""
        opts = dict(options or {})
        unknown = sorted(set(opts) - set(OPTION_KEYS))
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; allowed: {list(OPTION_KEYS)}")
        c = self.cfg
        u = rng.uniform
        st = c.start
        rr, bb = u(*st.range_m), math.radians(u(*st.bearing_deg))
        x0 = (c.station_m[0] + rr * math.cos(bb), c.station_m[1] + rr * math.sin(bb), u(*st.z_m))
        drawn: dict[str, Any] = dict(hs_m=u(*c.sea.hs_m), tp_s=u(*c.sea.tp_s),
                     heading_deg=c.sea.headings_deg[int(rng.integers(len(c.sea.headings_deg)))],
                     current_speed_m_s=u(*c.current.speed_m_s), current_direction_deg=u(*c.current.direction_deg),
                     start_m=x0, yaw_deg=u(*st.yaw_deg), sensor_quality=u(*c.sensors.quality),
                     mass_scale=1.0 + c.model.mass_rel * u(-1.0, 1.0),
                     inertia_scale=1.0 + c.model.inertia_rel * u(-1.0, 1.0),
                     damping_scale=1.0 + c.model.damping_rel * u(-1.0, 1.0))
        drawn["roll_pitch_damping_ratio"] = self._damping_ratio(float(rng.random()), drawn["damping_scale"])
        drawn.update(opts)
        try:
            drawn["start_m"] = tuple(float(v) for v in drawn["start_m"])
            drawn = {k: (v if k == "start_m" else float(v)) for k, v in drawn.items()}
        except (TypeError, ValueError) as exc:
            raise ValueError(f"reset options {opts}: every value must be a number (start_m: three) ({exc})") from exc
        sc = Scenario(**drawn)
        self._check(sc)
        return sc

    def _damping_ratio(self, q: float, damping_scale: float) -> float:
        """The episode's roll and pitch damping ratio at quantile ``q`` of its distribution (see ``draw``)."""
        d = self.sim.damping
        iv = d.roll_pitch_damping_ratio_interval
        if not (self.cfg.model.calibrated_damping and iv is not None):
            return d.roll_pitch_damping_ratio * damping_scale
        a, m, b = iv[0], d.roll_pitch_damping_ratio, iv[1]  # triangular (a, m, b): its inverse distribution
        if b <= a:
            return m
        cut = (m - a) / (b - a)
        return a + math.sqrt(q * (b - a) * (m - a)) if q < cut else b - math.sqrt((1.0 - q) * (b - a) * (b - m))

    def _check(self, sc: Scenario) -> None:

        c = self.cfg
        check_range("hs_m", sc.hs_m, *HS_ENVELOPE_M)
        check_range("tp_s", sc.tp_s, *TP_ENVELOPE_S)
        if not c.sea.calm and not any(abs(sc.heading_deg - h) < 1e-9 for h in c.sea.headings_deg):
            raise ValueError(f"heading_deg = {sc.heading_deg}; allowed: one of {list(c.sea.headings_deg)}")
        if c.sea.calm and sc.hs_m > 0.0:
            raise ValueError(f"hs_m = {sc.hs_m}: this environment is calm; allowed: 0")
        check_range("current_speed_m_s", sc.current_speed_m_s, 0.0, 3.0)
        check_range("sensor_quality", sc.sensor_quality, 0.0, 10.0)
        check_range("mass_scale", sc.mass_scale, 0.9, 1.1)
        check_range("inertia_scale", sc.inertia_scale, 0.2, 5.0)
        check_range("damping_scale", sc.damping_scale, 0.0, 10.0)
        check_range("roll_pitch_damping_ratio", sc.roll_pitch_damping_ratio, 0.0, 2.0)
        if sc.roll_pitch_damping_ratio > 0.0 and self.sim.damping.roll_pitch_damping_ratio <= 0.0:
            raise ValueError(f"roll_pitch_damping_ratio = {sc.roll_pitch_damping_ratio}: the simulation config has "
                             "no roll and pitch damping ratio to scale (damping.roll_pitch_damping_ratio = 0); "
                             "allowed: 0")
        p = np.asarray(sc.start_m, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"start_m = {sc.start_m!r}; allowed: three finite numbers (x, y, z in m, ship frame)")
        a = c.area
        for i, (lo, hi) in enumerate((a.x_m, a.y_m, a.z_m)):
            if not lo < p[i] < hi:
                raise ValueError(f"start_m[{i}] = {p[i]} m; allowed: inside the operating area ({lo}, {hi}) m")

    def _touches(self, start_m: tuple[float, float, float]) -> bool:
        surface, hull = self.db.auh.contact(np.asarray(start_m, dtype=float), self.db.ship)
        return bool(surface or hull)

    def reset_one(self, b: int, rng: np.random.Generator, options: Mapping[str, Any] | None = None) -> Scenario:
        """Start env b's next episode with a scenario drawn from ``rng``; its first observation is in ``obs[b]``."""
        for _ in range(100):  # a drawn start touching the hull or the surface is drawn again
            sc = self.draw(rng, options)
            if not self._touches(sc.start_m):
                break
            if options and "start_m" in options:
                raise ValueError(f"start_m = {list(sc.start_m)} m puts the AUH in the ship's hull or above the surface")
        else:
            raise ValueError("could not draw a start clear of the hull and the surface in 100 tries; check start")
        s, d, m = self.state, self._defaults, self.model
        nc = len(self.omega)
        phase = rng.uniform(0.0, 2.0 * math.pi, nc)
        amp = np.zeros(nc)
        if sc.hs_m > 0.0:
            sel = np.isclose(self.comp_heading, math.radians(sc.heading_deg))
            amp[sel] = np.sqrt(2.0 * spectrum(self.cfg.sea.spectrum, self.omega[sel], sc.hs_m, sc.tp_s) * self.dw[sel])
        start = np.asarray(sc.start_m, dtype=float)
        euler0 = np.array([0.0, 0.0, math.radians(sc.yaw_deg)])
        one = SM.blank_state(m, amp[None], phase[None], start[None], euler0=euler0)
        for name in ("y", "act", "phasor", "theta", "amp", "t", "steps", "status", "ref", "ref_rad", "xt", "sd", "dr",
                     "xg", "sdg", "drg", "cell", "fol", "dre", "minv", "ainf", "cr", "active"):
            getattr(s, name)[b] = getattr(one, name)[0]
        cd = math.radians(sc.current_direction_deg)
        s.cur[b] = (sc.current_speed_m_s * math.cos(cd), sc.current_speed_m_s * math.sin(cd), 0.0)
        s.quad[b] = d.quad[0] * sc.damping_scale
        lin = np.diag(np.asarray(self.sim.damping.linear, dtype=float))
        zeta = self.sim.damping.roll_pitch_damping_ratio  # the defaults' roll and pitch part is linear in the ratio
        s.lind[b] = lin * sc.damping_scale + ((d.lind[0] - lin) * (sc.roll_pitch_damping_ratio / zeta) if zeta > 0.0
                                              else 0.0)
        mrb = d.mrb[0].copy()
        mrb[:3, :3] *= sc.mass_scale
        mrb[3:, 3:] *= sc.inertia_scale
        s.mrb[b] = mrb
        s.phys[b] = d.phys[0]
        s.phys[b, 1] = d.phys[0, 1] * sc.mass_scale
        # the episode starts on the steady-state wave response of this vehicle at its start (no ramp needed)
        SM.settle(m, s, [b])
        e = self.arrays
        e.phase[b] = phase
        e.qual[b] = sc.sensor_quality
        e.last_act[b] = 0.0
        e.pend[b] = np.nan
        e.meas[b] = 0.0
        self._refill(b, rng)
        self.codes[b] = observe_reset(m, s, e, b, self.obs, self.terms)
        self.scenarios[b] = sc
        return sc

    # ------------------------------------------------------------------------------------------ step
    def step(self, actions: np.ndarray, mask: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Advance the envs where ``mask`` one control step; actions (n, n_act) float64, clipped to [−1, 1].

        A non-finite action raises ``ValueError`` before any env moves.
        """
        # the compiled entry takes exactly these types (compiled_entry): C-contiguous float64 actions, bool mask;
        # it checks none itself, so a wrong type here would be read as the wrong memory
        if type(actions) is not np.ndarray or not (actions.dtype == np.float64 and actions.flags.c_contiguous):
            actions = np.ascontiguousarray(actions, dtype=np.float64)
        if type(mask) is not np.ndarray or not (mask.dtype == np.bool_ and mask.flags.c_contiguous):
            mask = np.ascontiguousarray(mask, dtype=np.bool_)
        if actions.shape != (self.n, self.n_act) or mask.shape != (self.n,):
            raise ValueError(f"actions {actions.shape}, mask {mask.shape}; expected ({self.n}, {self.n_act}), "
                             f"({self.n},)")
        e = self.arrays
        if (e.nidx[0] if self.n == 1 else e.nidx.max()) >= CHUNK:
            for b in np.nonzero(mask & (e.nidx >= CHUNK))[0]:
                self._refill(int(b), rngs[b])
        bound = (self.model, self.state, e, self.obs, self.terms, self.codes)
        if self._bound is None or any(x is not y for x, y in zip(bound, self._bound, strict=True)):
            # first step, or an argument rebound since (its types may differ): resolve the entry for these
            self._step = compiled_entry(self._kernel, self.model, self.state, e, mask, actions, self.obs, self.terms,
                                        self.codes)
            self._bound = bound
        bad = self._step(self.model, self.state, e, mask, actions, self.obs, self.terms, self.codes)
        if bad:
            b, k = divmod(bad - 1, actions.shape[1])
            raise ValueError(f"action[{b}][{k}] = {actions[b, k]} is not finite; allowed: numbers in [-1, 1]")

    def truncated(self) -> np.ndarray:
        """Envs at the time limit."""
        return self.arrays.track[:, 3] >= self.cfg.max_steps

    def ship_motion(self) -> np.ndarray:
        """(n, 6) the ship's motion now per env: surge, sway, heave (m), roll, pitch, yaw (rad), as the kernel has it.

        The RAO superposition of the kernel's last step (with the wave ramp), for diagnostics and evaluation.
        """
        e, s = self.arrays, self.state
        ramp = self.cfg.wave_ramp_s
        g = np.where(s.t < ramp, 0.5 * (1.0 - np.cos(np.pi * s.t / max(ramp, 1e-12))), 1.0)
        on = s.amp != 0.0
        z = np.einsum("bc,cd->bd", np.where(on, e.ship_ph, 0.0), e.xi_ship)
        return g[:, None] * z.real

    def thrust_fraction_sq(self) -> np.ndarray:
        """(n,) Σ over the thrusters of (thrust / max thrust)² now (the energy term)."""
        return np.sum((self.state.act[:, :4] / self.arrays.par[0]["max_thrust_n"]) ** 2, axis=1)
