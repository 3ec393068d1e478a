"""The batched engine behind every environment: N AUHs on one coefficient table, stepped by one numba kernel.

The single env is this engine with N = 1, the vector env with N = num_envs, so the two run the same code and
give the same trajectories for the same seeds. Per env: a scenario drawn at reset from that env's own
generator, the vehicle state of :mod:`hydro.vehicle`, the sensors' clocks and held samples, the USBL fix in
flight, a buffer of noise draws (refilled from the env's generator every :data:`CHUNK` steps) and the hold
timer. One control step: actions → thruster commands → ``substeps`` physics steps → ship motion → sensors
→ reward terms → termination → observation.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange

from auh_gym import rewards, sensors
from auh_gym.area import table_axes
from auh_gym.config import EnvConfig, resolve
from hydro import vehicle as V
from hydro.constants import wavenumber
from hydro.database import HydroDatabase
from hydro.rao import ship_rao
from hydro.seastate import SeaState
from hydro.simconfig import load_sim_config
from hydro.tablecache import default_cache_dir
from hydro.waves import spectrum

CHUNK = 128
"""Steps of noise drawn at once per env."""
RUNNING, SUCCESS, HULL, SURFACE, LEFT_AREA, NONFINITE = range(6)
OUTCOMES = ("running", "success", "hull_collision", "surface_breach", "left_area", "non_finite")
"""``info["outcome"]`` by code."""
N_BASE_OBS = 16
N_PRIV_OBS = 15
OPTION_KEYS = ("hs_m", "tp_s", "heading_deg", "current_speed_m_s", "current_direction_deg", "start_m", "yaw_deg",
               "sensor_quality", "mass_scale", "inertia_scale", "damping_scale")
"""Keys ``reset(options=...)`` accepts: each fixes that part of the scenario for the episode."""


class EnvArrays(NamedTuple):
    """Per-env and shared arrays of the step kernel."""

    xi_ship: np.ndarray
    """(nc, 6) complex ship RAO per wave component (phase at the ship frame origin)."""
    phase: np.ndarray
    """(nb, nc) component phases at the origin (the amplitudes are the vehicle state's)."""
    ship_ph: np.ndarray
    """(nb, nc) complex: the incident wave components at the ship frame's origin now."""
    ship_rot: np.ndarray
    """(nc,) complex: e^{iω ctrl_dt}."""
    par: np.ndarray
    """Shared scalars, see :func:`_params`."""
    area: np.ndarray
    """(6,) x, y, z bounds, m."""
    sp: np.ndarray
    """Packed sensor parameters."""
    shape: np.ndarray
    """Reward shaping constants."""
    alloc: np.ndarray
    """(4, 3) least-norm allocation of (X, Y, N) to the thrusters' horizontal thrusts."""
    qual: np.ndarray
    """(nb,) sensor noise multiplier."""
    clock: np.ndarray
    """(nb, 5) next sample time of USBL, depth, compass, DVL, IMU, s."""
    pend: np.ndarray
    """(nb, 5) fix in flight: x, y, z (m), ping time, arrival time (s); arrival NaN: none."""
    fix: np.ndarray
    """(nb, 4) last fix received: x, y, z (m), ping time (s)."""
    meas: np.ndarray
    """(nb, 10) held samples: depth, yaw, DVL u v w, roll, pitch, p q r."""
    noise: np.ndarray
    """(nb, CHUNK, N_NOISE) draws: normals then uniforms."""
    nidx: np.ndarray
    """(nb,) next row of ``noise``."""
    last_act: np.ndarray
    """(nb, n_act) last action."""
    track: np.ndarray
    """(nb, 4): distance at the last step (m), hold time (s), succeeded (0/1), steps taken."""
    cmd: np.ndarray
    """(nb, 10) scratch: commands."""
    rec: np.ndarray
    eta: np.ndarray
    """Unused recording buffers of the vehicle kernel (1, 1, 13) and (1, 1)."""
    weights: np.ndarray
    """Reward weights of :data:`auh_gym.rewards.TERMS`."""
    obs_lo: np.ndarray
    obs_hi: np.ndarray
    """Observation bounds (n_obs,)."""
    obs32: np.ndarray
    """(nb, n_obs) float32: the observations as returned (clipped, a non-finite value → 0)."""
    reward: np.ndarray
    """(nb,) the weighted sum of the terms."""


# indices into EnvArrays.par
P_CTRL_DT, P_SUB, P_MODE, P_PRIV, P_TMAX, P_VMAX, P_RATE = 0, 1, 2, 3, 4, 5, 6
P_SCALE = 7  # 7-10: X, Y, Z (N), N (N m) at action 1
P_TOL = 11  # 11-14: position (m), speed (m/s), rate (rad/s), hold (s)
P_TERM, P_GEOM = 15, 16  # terminate on success; 16-21: half length, half beam, draft, radius, half height, bg
P_STATION = 22  # 22-24
P_RAMP = 25
N_PAR = 26


@njit(cache=True, error_model="numpy")
def _commands(e, b, a, cmd):
    """Actions in [−1, 1] → thruster thrusts (N), vectoring angles (rad), engine rates (m³/s)."""
    p = e.par
    tmax, vmax = p[P_TMAX], p[P_VMAX]
    if p[P_MODE] == 0.0:  # wrench: X, Y, Z, N, buoyancy rate
        x, y, z, n = a[0] * p[P_SCALE], a[1] * p[P_SCALE + 1], a[2] * p[P_SCALE + 2], a[3] * p[P_SCALE + 3]
        big = 0.0
        for i in range(4):
            h = e.alloc[i, 0] * x + e.alloc[i, 1] * y + e.alloc[i, 2] * n
            v = 0.25 * z
            cmd[i] = math.copysign(math.hypot(h, v), h) if h != 0.0 else abs(v)
            if h != 0.0:
                cmd[4 + i] = math.atan(v / h)
            else:
                cmd[4 + i] = math.copysign(0.5 * math.pi, v) if v != 0.0 else 0.0
            big = max(big, abs(cmd[i]))
        if big > tmax:
            for i in range(4):
                cmd[i] *= tmax / big
        rate = a[4]
    else:
        for i in range(4):
            cmd[i] = a[i] * tmax
            cmd[4 + i] = a[4 + i] * vmax
        rate = a[8]
    cmd[8] = rate * p[P_RATE]
    cmd[9] = rate * p[P_RATE]


@njit(cache=True, error_model="numpy")
def _euler(y):
    w, x, yy, z = y[3], y[4], y[5], y[6]
    roll = math.atan2(2 * (w * x + yy * z), 1 - 2 * (x * x + yy * yy))
    pitch = math.asin(min(max(2 * (w * yy - z * x), -1.0), 1.0))
    yaw = math.atan2(2 * (w * z + x * yy), 1 - 2 * (yy * yy + z * z))
    return roll, pitch, yaw


POST_WORK = 38
"""Length of :func:`_post`'s work array."""


@njit(cache=True, inline="always", error_model="numpy")
def _post(m, s, e, b, init, obs, terms, pw, r):
    """Everything after the physics of env b's step (or at its reset, ``init``): returns the outcome code.

    ``pw`` (:data:`POST_WORK`,) and ``r`` (3, 3): private work arrays.
    """
    p = e.par
    y = s.y[b]
    t = s.t[b]
    g = 1.0
    if t < p[P_RAMP]:
        g = 0.5 * (1.0 - math.cos(math.pi * t / p[P_RAMP]))
    # the ship's motion (RAO superposition in the same sea) and the station point riding on it
    ship, shipv = pw[0:6], pw[6:12]
    for d in range(6):
        ship[d] = 0.0
        shipv[d] = 0.0
    sph = e.ship_ph[b]
    resync = init or (int(e.track[b, 3]) + 1) % V.RESYNC_STEPS == 0
    c0, c1 = s.active[b, 0], s.active[b, 1]  # the components of this env's sea (the others are silent)
    for c in range(c0, c1):
        a = s.amp[b, c]
        if a == 0.0:
            continue
        # the incident wave at the origin, a e^{i(ωt + φ)}: turned by e^{iω ctrl_dt} each step, exact now and then
        if resync:
            ph = m.omega[c] * t + e.phase[b, c]
            sph[c] = complex(a * math.cos(ph), a * math.sin(ph))
        elif not init:
            sph[c] *= e.ship_rot[c]
        er, ei = sph[c].real, sph[c].imag
        for d in range(6):
            zr = e.xi_ship[c, d].real * er - e.xi_ship[c, d].imag * ei
            zi = e.xi_ship[c, d].real * ei + e.xi_ship[c, d].imag * er
            ship[d] += g * zr
            shipv[d] -= g * m.omega[c] * zi
    st = p[P_STATION:P_STATION + 3]
    sx = st[0] + ship[0] + ship[4] * st[2] - ship[5] * st[1]
    sy = st[1] + ship[1] + ship[5] * st[0] - ship[3] * st[2]
    sz = st[2] + ship[2] + ship[3] * st[1] - ship[4] * st[0]
    svx = shipv[0] + shipv[4] * st[2] - shipv[5] * st[1]
    svy = shipv[1] + shipv[5] * st[0] - shipv[3] * st[2]
    svz = shipv[2] + shipv[3] * st[1] - shipv[4] * st[0]
    pos = y[0:3]
    roll, pitch, yaw = _euler(y)
    V._rot_at(y, 3, r)
    nu_b = pw[21:27]
    for d in range(3):
        nu_b[d] = r[0, d] * y[7] + r[1, d] * y[8] + r[2, d] * y[9]
        nu_b[3 + d] = r[0, d] * y[10] + r[1, d] * y[11] + r[2, d] * y[12]
    rx, ry, rz = pos[0] - sx, pos[1] - sy, pos[2] - sz
    dist = math.sqrt(rx * rx + ry * ry + rz * rz)
    vx, vy, vz = y[7] - svx, y[8] - svy, y[9] - svz
    rel_speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    rate = math.sqrt(y[10] ** 2 + y[11] ** 2 + y[12] ** 2)
    # clearances: the surface (incident elevation at the AUH) above its top, the hull (box) from its rim
    eta = 0.0
    for c in range(c0, c1):
        eta += s.phasor[b, c].real
    eta *= g
    top = pos[2] + p[P_GEOM + 5] + p[P_GEOM + 4]
    surf_clear = eta - top
    dx = max(abs(pos[0]) - p[P_GEOM], 0.0)
    dy = max(abs(pos[1]) - p[P_GEOM + 1], 0.0)
    hull_clear = max(math.hypot(dx, dy) - p[P_GEOM + 3], -p[P_GEOM + 2] - top)
    code = RUNNING
    finite = math.isfinite(dist) and math.isfinite(rel_speed) and math.isfinite(rate)
    ar = e.area
    if s.status[b] == V.STATUS_NONFINITE or not finite:
        code = NONFINITE
    elif hull_clear < 0.0:
        code = HULL
    elif surf_clear < 0.0:
        code = SURFACE
    elif (s.status[b] == V.STATUS_LEFT_TABLE or not (ar[0] <= pos[0] <= ar[1] and ar[2] <= pos[1] <= ar[3]
                                                     and ar[4] <= pos[2] <= ar[5])):
        code = LEFT_AREA
    # sensors
    n = e.noise[b, e.nidx[b]]
    e.nidx[b] += 1
    q = e.qual[b]
    sp = e.sp
    clk = e.clock[b]
    due = pw[27:32]
    for k in range(5):
        due[k] = 0.0
        if init or t + 1e-9 >= clk[k]:
            due[k] = 1.0
            clk[k] = t + sp[k] if init else clk[k] + sp[k] * max(1.0, math.floor((t + 1e-9 - clk[k]) / sp[k]) + 1.0)
    pend, fix = e.pend[b], e.fix[b]
    if not init and math.isfinite(pend[4]) and pend[4] <= t + 1e-9:
        fix[0], fix[1], fix[2], fix[3] = pend[0], pend[1], pend[2], pend[3]
        pend[4] = np.nan
    if due[0] and finite:
        got = pw[32:35]
        lat = sensors.usbl_ping(sp, q, pos, ship, n, got)
        if init:  # at launch the vehicle is told where it is (a fix without loss or delay)
            if lat < 0.0:
                got[0], got[1], got[2] = pos[0], pos[1], pos[2]
            fix[0], fix[1], fix[2], fix[3] = got[0], got[1], got[2], t
            pend[4] = np.nan
        elif lat >= 0.0:
            pend[0], pend[1], pend[2], pend[3], pend[4] = got[0], got[1], got[2], t, t + lat
    if finite:
        eul = pw[35:38]
        eul[0], eul[1], eul[2] = roll, pitch, yaw
        sensors.sample_onboard(sp, q, due, pos, eul, nu_b, n, e.meas[b])
    # success: held within the tolerances for the hold time
    tr = e.track[b]
    inside = dist < p[P_TOL] and rel_speed < p[P_TOL + 1] and rate < p[P_TOL + 2]
    if init:
        tr[1], tr[2], tr[3] = 0.0, 0.0, 0.0
        tr[0] = dist
    else:
        tr[1] = tr[1] + p[P_CTRL_DT] if inside else 0.0
        tr[3] += 1.0
    succeeded_now = False
    if not init and code == RUNNING and tr[1] >= p[P_TOL + 3] - 1e-9 and tr[2] == 0.0:
        tr[2] = 1.0
        succeeded_now = True
        if p[P_TERM] != 0.0:
            code = SUCCESS
    if init:
        for k in range(terms.shape[0]):
            terms[k] = 0.0
    else:
        frac = 0.0
        for i in range(4):
            frac += (s.act[b, i] / p[P_TMAX]) ** 2
        rewards.reward_terms(e.shape, tr[0], dist if finite else tr[0], rel_speed if finite else 0.0,
                             rate if finite else 0.0, frac, hull_clear if finite else 0.0,
                             surf_clear if finite else 0.0, succeeded_now, code >= HULL, terms)
    if finite:
        tr[0] = dist
    # observation
    mm = e.meas[b]
    cy, sy_ = math.cos(mm[1]), math.sin(mm[1])
    tx, ty, tz = st[0] - fix[0], st[1] - fix[1], st[2] - fix[2]
    obs[0] = cy * tx + sy_ * ty
    obs[1] = -sy_ * tx + cy * ty
    obs[2] = tz
    obs[3] = t - fix[3]
    obs[4] = mm[0]
    obs[5], obs[6] = cy, sy_
    for d in range(3):
        obs[7 + d] = mm[2 + d]
    obs[10], obs[11] = mm[5], mm[6]
    for d in range(3):
        obs[12 + d] = mm[7 + d]
    obs[15] = 0.5 * (s.act[b, 8] + s.act[b, 9]) / m.eng_lim[0, 0]
    na = e.last_act.shape[1]
    for k in range(na):
        obs[N_BASE_OBS + k] = e.last_act[b, k]
    if p[P_PRIV] != 0.0:
        j = N_BASE_OBS + na
        obs[j], obs[j + 1], obs[j + 2] = rx, ry, rz
        obs[j + 3], obs[j + 4], obs[j + 5] = vx, vy, vz
        obs[j + 6], obs[j + 7], obs[j + 8] = roll, pitch, yaw
        for d in range(6):
            obs[j + 9 + d] = nu_b[d]
    return code


@njit(cache=True, error_model="numpy")
def _finish(e, b, obs, terms):
    """The returned observation (float32, clipped, non-finite → 0) and the weighted reward of env b."""
    for k in range(obs.shape[1]):
        v = obs[b, k]
        if not math.isfinite(v):
            v = 0.0
        e.obs32[b, k] = min(max(v, e.obs_lo[k]), e.obs_hi[k])
    r = 0.0
    for k in range(terms.shape[1]):
        r += e.weights[k] * terms[b, k]
    e.reward[b] = r


@njit(cache=True, inline="always", error_model="numpy")
def _step_one(m, s, e, b, actions, obs, terms, codes, wk, pw, r):
    a = actions[b]
    for k in range(a.shape[0]):
        e.last_act[b, k] = min(max(a[k], -1.0), 1.0)
    _commands(e, b, e.last_act[b], e.cmd[b])
    V._advance_one(m, s, b, e.cmd[b], int(e.par[P_SUB]), 0, e.rec, e.eta, 0, wk)
    codes[b] = _post(m, s, e, b, False, obs[b], terms[b], pw, r)
    _finish(e, b, obs, terms)


@njit(cache=True, error_model="numpy")
def _first_bad(mask, actions):
    """1 + the flat index of the first non-finite action of a masked env, or 0."""
    for b in range(mask.shape[0]):
        if mask[b]:
            for k in range(actions.shape[1]):
                if not math.isfinite(actions[b, k]):
                    return 1 + b * actions.shape[1] + k
    return 0


@njit(cache=True, fastmath=V.FASTMATH, error_model="numpy")
def _step_range(m, s, e, mask, actions, obs, terms, codes, lo, hi):
    """Step the envs lo … hi − 1 where ``mask``, one after another, with one set of work arrays.

    The per-env code is inlined here, so the reference counts of the arrays of ``m``, ``s`` and ``e`` are
    taken once per call of this function, not once per env.
    """
    wk, pw, r = V.work_arrays(m), np.empty(POST_WORK), np.empty((3, 3))
    for b in range(lo, hi):
        if mask[b]:
            _step_one(m, s, e, b, actions, obs, terms, codes, wk, pw, r)


@njit(cache=True, parallel=True, error_model="numpy")
def step_parallel(m, s, e, mask, actions, obs, terms, codes):
    """Step the envs where ``mask``, in parallel chunks. Returns :func:`_first_bad` (0: stepped)."""
    bad = _first_bad(mask, actions)
    if bad:
        return bad
    nb = mask.shape[0]
    nchunk = min(nb, V.N_CHUNKS)
    for ch in prange(nchunk):
        _step_range(m, s, e, mask, actions, obs, terms, codes, ch * nb // nchunk, (ch + 1) * nb // nchunk)
    return 0


@njit(cache=True, error_model="numpy")
def observe_reset(m, s, e, b, obs, terms):
    """Sensors, tracking and the first observation of env b just after its reset."""
    code = _post(m, s, e, b, True, obs[b], terms[b], np.empty(POST_WORK), np.empty((3, 3)))
    _finish(e, b, obs, terms)
    return code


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


def obs_bounds(n_act: int, privileged: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the observation (see the table in :mod:`auh_gym.envs.recovery`)."""
    hi = [200.0, 200.0, 200.0, 1e4, 1000.0, 1.0, 1.0, 20.0, 20.0, 20.0, math.pi, math.pi, 50.0, 50.0, 50.0, 1.0]
    lo = [-200.0, -200.0, -200.0, 0.0, -10.0, -1.0, -1.0, -20.0, -20.0, -20.0, -math.pi, -math.pi, -50.0, -50.0,
          -50.0, -1.0]
    hi += [1.0] * n_act
    lo += [-1.0] * n_act
    if privileged:
        priv = [200.0] * 3 + [20.0] * 3 + [math.pi] * 3 + [50.0] * 6
        hi += priv
        lo += [-v for v in priv]
    # float32 bounds, so that a clipped value is inside the float32 Box
    return (np.array(lo, dtype=np.float32).astype(np.float64), np.array(hi, dtype=np.float32).astype(np.float64))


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
        self.sim = dataclasses.replace(sim, sim_dt_s=cfg.sim_dt_s, ctrl_dt_s=cfg.ctrl_dt_s, wave_ramp_s=cfg.wave_ramp_s)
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
        self.model = V.build_vehicle_model(self.db, self.sim, sea, cfg.station_m, axes=self.axes,
                                           cache_dir=default_cache_dir(), progress=progress,
                                           table_headings=list(heads))
        # above the table's top layer (0.6 m deep) its coefficients are held up to the area's top (the surface)
        self.model = self.model._replace(z_hold=float(cfg.area.z_m[1]))
        xi = np.array([ship_rao(self.db, float(w), float(h)) for w, h in zip(omega, head, strict=True)])
        nb, nc = self.n, len(omega)
        start = np.tile(np.asarray(cfg.station_m, dtype=float), (nb, 1))
        self.state = V.initial_state(self.model, np.zeros((nb, nc)), np.zeros((nb, nc)), start)
        self.n_act = 5 if cfg.action_mode == "wrench" else 9
        self.n_obs = N_BASE_OBS + self.n_act + (N_PRIV_OBS if cfg.privileged else 0)
        thr = self.sim.thrusters
        tmax = min(t.max_thrust_n for t in thr)
        pos_b = np.array([t.position_m for t in thr])
        dir_b = np.array([t.direction for t in thr])
        bmat = np.stack([dir_b[:, 0], dir_b[:, 1], pos_b[:, 0] * dir_b[:, 1] - pos_b[:, 1] * dir_b[:, 0]])  # (3, 4)
        alloc = np.linalg.pinv(bmat)  # (4, 3)
        # action 1 on one axis alone drives the most-loaded thruster to its limit
        scale = [tmax / np.abs(alloc[:, i]).max() for i in range(3)]
        auh = self.db.auh
        par = np.zeros(N_PAR)
        par[P_CTRL_DT], par[P_SUB] = cfg.ctrl_dt_s, cfg.substeps
        par[P_MODE], par[P_PRIV] = (0.0 if cfg.action_mode == "wrench" else 1.0), float(cfg.privileged)
        par[P_TMAX], par[P_VMAX] = tmax, min(math.radians(t.max_vector_deg) for t in thr)
        par[P_RATE] = min(eng.max_rate_ml_s for eng in self.sim.buoyancy_engines) * 1e-6
        par[P_SCALE:P_SCALE + 4] = scale[0], scale[1], 4.0 * tmax, scale[2]
        sc = cfg.success
        par[P_TOL:P_TOL + 4] = sc.position_tol_m, sc.speed_tol_m_s, math.radians(sc.rate_tol_deg_s), sc.hold_s
        par[P_TERM] = float(sc.terminate)
        ship = self.db.cfg.ship
        par[P_GEOM:P_GEOM + 6] = (0.5 * ship.length_m, 0.5 * ship.beam_m, ship.draft_m, auh.radius, auh.half_height,
                                  self.db.cfg.auh.bg_m)
        par[P_STATION:P_STATION + 3] = cfg.station_m
        par[P_RAMP] = cfg.wave_ramp_s
        self.action_scale = np.array([*scale[:2], 4.0 * tmax, scale[2]])
        """Wrench at action 1 per axis: X, Y, Z (N), N (N·m)."""
        a = cfg.area
        obs_lo, obs_hi = obs_bounds(self.n_act, cfg.privileged)
        self.arrays = EnvArrays(
            xi_ship=np.ascontiguousarray(xi), phase=np.zeros((nb, nc)), ship_ph=np.zeros((nb, nc), dtype=complex),
            ship_rot=np.exp(1j * omega * cfg.ctrl_dt_s), par=par,
            area=np.array([*a.x_m, *a.y_m, *a.z_m]), sp=sensors.pack_params(cfg.sensors),
            shape=rewards.shaping(cfg.reward), alloc=np.ascontiguousarray(alloc), qual=np.ones(nb),
            clock=np.zeros((nb, 5)), pend=np.full((nb, 5), np.nan), fix=np.zeros((nb, 4)),
            meas=np.zeros((nb, sensors.N_MEAS)), noise=np.zeros((nb, CHUNK, sensors.N_NOISE)),
            nidx=np.full(nb, CHUNK, dtype=np.int64), last_act=np.zeros((nb, self.n_act)),
            track=np.zeros((nb, 4)), cmd=np.zeros((nb, V.N_COMMANDS)), rec=np.zeros((1, 1, 13)), eta=np.zeros((1, 1)),
            weights=rewards.weights(cfg.reward), obs_lo=obs_lo, obs_hi=obs_hi,
            obs32=np.zeros((nb, self.n_obs), dtype=np.float32), reward=np.zeros(nb))
        self.weights = self.arrays.weights
        """The reward weights of :data:`auh_gym.rewards.TERMS` (the kernel's own array)."""
        self.obs = np.zeros((nb, self.n_obs))
        self.terms = np.zeros((nb, len(rewards.TERMS)))
        self.codes = np.zeros(nb, dtype=np.int64)
        self.scenarios: list[Scenario | None] = [None] * nb
        # one compiled path for every batch size: a single env and a vector env give the same trajectories to the bit
        self._step = step_parallel
        self._defaults = V.initial_state(self.model, np.zeros((1, nc)), np.zeros((1, nc)), start[:1])

    # ------------------------------------------------------------------------------------------ reset
    def _refill(self, b: int, rng: np.random.Generator) -> None:
        e = self.arrays
        e.noise[b, :, :16] = rng.standard_normal((CHUNK, 16))
        e.noise[b, :, 16:] = rng.random((CHUNK, 2))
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
        drawn.update(opts)
        try:
            drawn["start_m"] = tuple(float(v) for v in drawn["start_m"])
            drawn = {k: (v if k == "start_m" else float(v)) for k, v in drawn.items()}
        except (TypeError, ValueError) as exc:
            raise ValueError(f"reset options {opts}: every value must be a number (start_m: three) ({exc})") from exc
        sc = Scenario(**drawn)
        self._check(sc)
        return sc

    def _check(self, sc: Scenario) -> None:
        from hydro.config import check_range

        c = self.cfg
        check_range("hs_m", sc.hs_m, 0.0, 5.0)
        check_range("tp_s", sc.tp_s, 1.0, 25.0)
        if not c.sea.calm and not any(abs(sc.heading_deg - h) < 1e-9 for h in c.sea.headings_deg):
            raise ValueError(f"heading_deg = {sc.heading_deg}; allowed: one of {list(c.sea.headings_deg)}")
        if c.sea.calm and sc.hs_m > 0.0:
            raise ValueError(f"hs_m = {sc.hs_m}: this environment is calm; allowed: 0")
        check_range("current_speed_m_s", sc.current_speed_m_s, 0.0, 3.0)
        check_range("sensor_quality", sc.sensor_quality, 0.0, 10.0)
        check_range("mass_scale", sc.mass_scale, 0.9, 1.1)
        check_range("inertia_scale", sc.inertia_scale, 0.2, 5.0)
        check_range("damping_scale", sc.damping_scale, 0.0, 10.0)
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
        one = V.initial_state(m, amp[None], phase[None], start[None], euler0=euler0)
        for name in ("y", "act", "phasor", "theta", "amp", "t", "steps", "status", "pbar", "ref", "xt", "ut",
                     "minv", "ainf", "cr", "active"):
            getattr(s, name)[b] = getattr(one, name)[0]
        cd = math.radians(sc.current_direction_deg)
        s.cur[b] = (sc.current_speed_m_s * math.cos(cd), sc.current_speed_m_s * math.sin(cd), 0.0)
        s.quad[b] = d.quad[0] * sc.damping_scale
        s.lind[b] = d.lind[0] * sc.damping_scale
        mrb = d.mrb[0].copy()
        mrb[:3, :3] *= sc.mass_scale
        mrb[3:, 3:] *= sc.inertia_scale
        s.mrb[b] = mrb
        s.phys[b] = d.phys[0]
        s.phys[b, 1] = d.phys[0, 1] * sc.mass_scale
        e = self.arrays
        e.phase[b] = phase
        e.qual[b] = sc.sensor_quality
        e.last_act[b] = 0.0
        e.pend[b] = np.nan
        self._refill(b, rng)
        self.codes[b] = observe_reset(m, s, e, b, self.obs, self.terms)
        self.scenarios[b] = sc
        return sc

    # ------------------------------------------------------------------------------------------ step
    def step(self, actions: np.ndarray, mask: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Advance the envs where ``mask`` one control step; actions (n, n_act), clipped to [−1, 1].

        A non-finite action raises ``ValueError`` before any env moves.
        """
        e = self.arrays
        if e.nidx.max() >= CHUNK:
            for b in np.nonzero(mask & (e.nidx >= CHUNK))[0]:
                self._refill(int(b), rngs[b])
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
        return np.sum((self.state.act[:, :4] / self.arrays.par[P_TMAX]) ** 2, axis=1)
