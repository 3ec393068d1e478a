"""The numba step kernel of the environments (:class:`auh_gym.core.Engine` drives it).

One control step of env b: actions → thruster commands → ``substeps`` physics steps of :mod:`hydro.sim.kernel` →
ship motion → sensors → reward terms → termination → observation, batched and parallel over envs
(:func:`step_parallel`). Its arrays are :class:`EnvArrays`; outcome codes and observation sizes are defined here.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from auh_gym import rewards, sensors
from auh_gym.observation import (
    N_BASE_OBS,
    O_AGE,
    O_COS,
    O_DEPTH,
    O_DVL,
    O_ENGINE,
    O_PITCH,
    O_RATES,
    O_ROLL,
    O_SIN,
    O_TARGET,
    P_ATTITUDE,
    P_BODY_VELOCITY,
    P_POSITION,
    P_VELOCITY,
)
from hydro.sim import kernel as V
from hydro.sim.jit import hot
from hydro.sim.kinematics import euler_angles

CHUNK = 128
"""Steps of noise drawn at once per env."""
RUNNING, SUCCESS, HULL, SURFACE, LEFT_AREA, NONFINITE = range(6)
OUTCOMES = ("running", "success", "hull_collision", "surface_breach", "left_area", "non_finite")
"""``info["outcome"]`` by code."""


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
    """(1,) record of :data:`ENV_PARAMS`: the shared scalars."""
    area: np.ndarray
    """(6,) x, y, z bounds, m."""
    sp: np.ndarray
    """(1,) record of :data:`auh_gym.sensors.SENSOR_PARAMS`."""
    shape: np.ndarray
    """(1,) record of :data:`auh_gym.rewards.SHAPING`: the reward's shaping constants."""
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


ENV_PARAMS = np.dtype([
    ("ctrl_dt_s", "f8"), ("substeps", "i8"),            # control step; physics steps per control step
    ("thruster_mode", "?"), ("privileged", "?"),         # action_mode: thrusters (else wrench); the true state
    ("max_thrust_n", "f8"), ("max_vector_rad", "f8"), ("engine_rate_m3_s", "f8"),
    ("action_scale", "f8", (4,)),                         # X, Y, Z (N), N (N·m) at action 1 (wrench mode)
    ("position_tol_m", "f8"), ("speed_tol_m_s", "f8"), ("rate_tol_rad_s", "f8"), ("hold_s", "f8"),
    ("terminate", "?"),                                   # end the episode at success
    ("ship_half_length_m", "f8"), ("ship_half_beam_m", "f8"), ("ship_draft_m", "f8"),
    ("auh_radius_m", "f8"), ("auh_half_height_m", "f8"), ("auh_bg_m", "f8"),
    ("station_m", "f8", (3,)),                            # the recovery station, ship frame
    ("wave_ramp_s", "f8"),
], align=True)
"""The step kernel's shared scalars, by name (SI units, radians): :attr:`EnvArrays.par` is a (1,) record."""


@hot()
def _commands(e, b, a, cmd):
    """Actions in [−1, 1] → thruster thrusts (N), vectoring angles (rad), engine rates (m³/s)."""
    p = e.par[0]
    tmax, vmax, sc = p.max_thrust_n, p.max_vector_rad, p.action_scale
    if not p.thruster_mode:  # wrench: X, Y, Z, N, buoyancy rate
        x, y, z, n = a[0] * sc[0], a[1] * sc[1], a[2] * sc[2], a[3] * sc[3]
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
    cmd[8] = rate * p.engine_rate_m3_s
    cmd[9] = rate * p.engine_rate_m3_s


POST_WORK = 51
"""Length of :func:`_post`'s work array."""


@hot(inline="always")
def _post(m, s, e, b, init, obs, terms, pw, r):
    """Everything after the physics of env b's step (or at its reset, ``init``): returns the outcome code.

    ``pw`` (:data:`POST_WORK`,) and ``r`` (3, 3): private work arrays.
    """
    p = e.par[0]
    y = s.y[b]
    t = s.t[b]
    g = 1.0
    if t < p.wave_ramp_s:
        g = 0.5 * (1.0 - math.cos(math.pi * t / p.wave_ramp_s))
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
    st = p.station_m
    sx = st[0] + ship[0] + ship[4] * st[2] - ship[5] * st[1]
    sy = st[1] + ship[1] + ship[5] * st[0] - ship[3] * st[2]
    sz = st[2] + ship[2] + ship[3] * st[1] - ship[4] * st[0]
    svx = shipv[0] + shipv[4] * st[2] - shipv[5] * st[1]
    svy = shipv[1] + shipv[5] * st[0] - shipv[3] * st[2]
    svz = shipv[2] + shipv[3] * st[1] - shipv[4] * st[0]
    # the total motion (slow ⊕ wave-frequency): position, attitude, ship-axes velocity
    pose = pw[38:51]
    V.total_pose(y, pose)
    pos = pose[0:3]
    roll, pitch, yaw = euler_angles(pose[3], pose[4], pose[5], pose[6])
    V.rotation(pose, 3, r)
    nu_b = pw[21:27]
    for d in range(3):
        nu_b[d] = r[0, d] * pose[7] + r[1, d] * pose[8] + r[2, d] * pose[9]
        nu_b[3 + d] = r[0, d] * pose[10] + r[1, d] * pose[11] + r[2, d] * pose[12]
    rx, ry, rz = pos[0] - sx, pos[1] - sy, pos[2] - sz
    dist = math.sqrt(rx * rx + ry * ry + rz * rz)
    vx, vy, vz = pose[7] - svx, pose[8] - svy, pose[9] - svz
    rel_speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    rate = math.sqrt(pose[10] ** 2 + pose[11] ** 2 + pose[12] ** 2)
    # clearances: the surface (incident elevation at the AUH) above its top, the hull (box) from its rim
    eta = 0.0
    for c in range(c0, c1):
        eta += s.phasor[b, c].real
    eta *= g
    top = pos[2] + p.auh_bg_m + p.auh_half_height_m
    surf_clear = eta - top
    dx = max(abs(pos[0]) - p.ship_half_length_m, 0.0)
    dy = max(abs(pos[1]) - p.ship_half_beam_m, 0.0)
    hull_clear = max(math.hypot(dx, dy) - p.auh_radius_m, -p.ship_draft_m - top)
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
            per = sp[0].periods_s[k]
            clk[k] = t + per if init else clk[k] + per * max(1.0, math.floor((t + 1e-9 - clk[k]) / per) + 1.0)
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
    inside = dist < p.position_tol_m and rel_speed < p.speed_tol_m_s and rate < p.rate_tol_rad_s
    if init:
        tr[1], tr[2], tr[3] = 0.0, 0.0, 0.0
        tr[0] = dist
    else:
        tr[1] = tr[1] + p.ctrl_dt_s if inside else 0.0
        tr[3] += 1.0
    succeeded_now = False
    if not init and code == RUNNING and tr[1] >= p.hold_s - 1e-9 and tr[2] == 0.0:
        tr[2] = 1.0
        succeeded_now = True
        if p.terminate:
            code = SUCCESS
    if init:
        for k in range(terms.shape[0]):
            terms[k] = 0.0
    else:
        frac = 0.0
        for i in range(4):
            frac += (s.act[b, i] / p.max_thrust_n) ** 2
        rewards.reward_terms(e.shape, tr[0], dist if finite else tr[0], rel_speed if finite else 0.0,
                             rate if finite else 0.0, frac, hull_clear if finite else 0.0,
                             surf_clear if finite else 0.0, succeeded_now, code >= HULL, terms)
    if finite:
        tr[0] = dist
    # observation
    mm = e.meas[b]
    cy, sy_ = math.cos(mm[1]), math.sin(mm[1])
    tx, ty, tz = st[0] - fix[0], st[1] - fix[1], st[2] - fix[2]
    obs[O_TARGET] = cy * tx + sy_ * ty  # the blocks of auh_gym.observation, in its order
    obs[O_TARGET + 1] = -sy_ * tx + cy * ty
    obs[O_TARGET + 2] = tz
    obs[O_AGE] = t - fix[3]
    obs[O_DEPTH] = mm[0]
    obs[O_COS], obs[O_SIN] = cy, sy_
    for d in range(3):
        obs[O_DVL + d] = mm[2 + d]
    obs[O_ROLL], obs[O_PITCH] = mm[5], mm[6]
    for d in range(3):
        obs[O_RATES + d] = mm[7 + d]
    obs[O_ENGINE] = 0.5 * (s.act[b, 8] + s.act[b, 9]) / m.eng_lim[0, 0]
    na = e.last_act.shape[1]
    for k in range(na):
        obs[N_BASE_OBS + k] = e.last_act[b, k]
    if p.privileged:
        j = N_BASE_OBS + na
        obs[j + P_POSITION], obs[j + P_POSITION + 1], obs[j + P_POSITION + 2] = rx, ry, rz
        obs[j + P_VELOCITY], obs[j + P_VELOCITY + 1], obs[j + P_VELOCITY + 2] = vx, vy, vz
        obs[j + P_ATTITUDE], obs[j + P_ATTITUDE + 1], obs[j + P_ATTITUDE + 2] = roll, pitch, yaw
        for d in range(6):
            obs[j + P_BODY_VELOCITY + d] = nu_b[d]
    return code


@hot()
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


@hot(inline="always")
def _step_one(m, s, e, b, actions, obs, terms, codes, wk, pw, r):
    a = actions[b]
    for k in range(a.shape[0]):
        e.last_act[b, k] = min(max(a[k], -1.0), 1.0)
    _commands(e, b, e.last_act[b], e.cmd[b])
    V.advance_one(m, s, b, e.cmd[b], e.par[0].substeps, 0, e.rec, e.eta, 0, wk)
    codes[b] = _post(m, s, e, b, False, obs[b], terms[b], pw, r)
    _finish(e, b, obs, terms)


@hot()
def _first_bad(mask, actions):
    """1 + the flat index of the first non-finite action of a masked env, or 0."""
    for b in range(mask.shape[0]):
        if mask[b]:
            for k in range(actions.shape[1]):
                if not math.isfinite(actions[b, k]):
                    return 1 + b * actions.shape[1] + k
    return 0


@hot(fastmath=True)
def _step_envs(m, s, e, mask, actions, obs, terms, codes, lo, hi, wk, pw, r):
    """Step the envs lo … hi − 1 where ``mask``, one after another, with the work arrays wk, pw, r.

    The per-env code is inlined here and compiled without reference counting (:mod:`hydro.sim.jit`).
    """
    for b in range(lo, hi):
        if mask[b]:
            _step_one(m, s, e, b, actions, obs, terms, codes, wk, pw, r)


@njit(cache=True, error_model="numpy")
def _step_range(m, s, e, mask, actions, obs, terms, codes, lo, hi):
    """Step the envs lo … hi − 1 where ``mask`` with one set of work arrays, made here (:func:`_step_envs`)."""
    _step_envs(m, s, e, mask, actions, obs, terms, codes, lo, hi, V.work_arrays(m), np.empty(POST_WORK),
               np.empty((3, 3)))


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
def step_serial(m, s, e, mask, actions, obs, terms, codes):
    """:func:`step_parallel` on this thread, with the same per-env code (:func:`_step_range`).

    Waking the worker threads would cost a single env more than its step.
    """
    bad = _first_bad(mask, actions)
    if bad:
        return bad
    _step_range(m, s, e, mask, actions, obs, terms, codes, 0, mask.shape[0])
    return 0


@njit(cache=True, error_model="numpy")
def observe_reset(m, s, e, b, obs, terms):
    """Sensors, tracking and the first observation of env b just after its reset."""
    code = _post(m, s, e, b, True, obs[b], terms[b], np.empty(POST_WORK), np.empty((3, 3)))
    _finish(e, b, obs, terms)
    return code
