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
    AGE_MAX_S,
    N_BASE_OBS,
    O_AGE,
    O_COS,
    O_DEPTH,
    O_DVL,
    O_DVL_MODE,
    O_ENGINE,
    O_HEAVE,
    O_PITCH,
    O_RATES,
    O_ROLL,
    O_SHIP_AGE,
    O_SHIP_ATT,
    O_SHIP_LINK,
    O_SHIP_RATES,
    O_SIN,
    O_STATION_ACC,
    O_STATION_VEL,
    O_TARGET,
    P_ATTITUDE,
    P_BODY_VELOCITY,
    P_POSITION,
    P_SHIP,
    P_VELOCITY,
)
from hydro.sim import kernel as V
from hydro.sim.jit import hot
from hydro.sim.kinematics import euler_angles
from hydro.sim.lookup import solve_spd4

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
    """(8, 6) least-norm allocation of the body wrench (X, Y, Z, K, M, N) to the thrusters' horizontal (4) and
    vertical (4) thrust components (:func:`auh_gym.allocation.allocation_matrix`)."""
    qual: np.ndarray
    """(nb,) sensor noise multiplier."""
    clock: np.ndarray
    """(nb, 7) next sample time of USBL, depth, compass, DVL, IMU, ship MRU acoustic and optical, s."""
    pend: np.ndarray
    """(nb, 5) fix in flight: x, y, z (m), ping time, arrival time (s); arrival NaN: none."""
    fix: np.ndarray
    """(nb, 4) last fix received: x, y, z (m), ping time (s)."""
    meas: np.ndarray
    """(nb, 11) held samples: depth, yaw, DVL u v w, roll, pitch, p q r, DVL mode."""
    ship_pend: np.ndarray
    """(nb, 2, 14) ship MRU samples in flight per link (acoustic, optical): the 12 values of
    :data:`auh_gym.sensors.N_SHIP`, sample time, arrival time (s; NaN: none)."""
    ship_held: np.ndarray
    """(nb, 14) the newest ship MRU sample received: 12 values, sample time (s), link."""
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
    ("action_scale", "f8", (6,)),                         # X, Y, Z (N), K, M, N (N·m) at action 1 (wrench mode)
    ("position_tol_m", "f8"), ("speed_tol_m_s", "f8"), ("rate_tol_rad_s", "f8"), ("hold_s", "f8"),
    ("terminate", "?"),                                   # end the episode at success
    ("ship_half_length_m", "f8"), ("ship_half_beam_m", "f8"), ("ship_draft_m", "f8"),
    ("auh_radius_m", "f8"), ("auh_half_height_m", "f8"), ("auh_bg_m", "f8"),
    ("station_m", "f8", (3,)),                            # the recovery station, ship frame
    ("wave_ramp_s", "f8"), ("depth_m", "f8"),           # the water depth (inf: deep)
], align=True)
"""The step kernel's shared scalars, by name (SI units, radians): :attr:`EnvArrays.par` is a (1,) record."""


REVERSAL_LOSS = 0.2
"""A reversed thrust may leave this fraction of a thruster's push across its clipped angle (sin 11.5°)."""
DIRECTION_WEIGHT = 20.0
"""β: the fast thrusts' least squares weighs the wrench error across the command 1 + β times the error along it."""
THRUST_RIDGE = 1e-3
"""Ridge of the fast thrusts' least squares toward each thruster's own components projected on its angle, per
(thrust / max thrust)²: bounds them where the angles span little, and leaves the settled solution exact."""


@hot()
def _commands(m, e, b, a, angle, cmd, wk):
    """Actions in [−1, 1] → thruster thrusts (N), vectoring angles (rad), engine rates (m³/s).

    Wrench mode, on two time scales (:mod:`auh_gym.allocation`): the body wrench τ (X, Y, Z, K, M, N) → each
    thruster's horizontal and vertical components by the least-norm allocation, scaled down together (the wrench's
    direction kept) where one would exceed its thrust limit; each vectoring angle turns toward its components'
    direction (or the reversed thrust's, where that is nearer); the fast thrusts are the least squares of τ on the
    directions the thrusters point in *now* (``angle`` (4,), rad), each axis weighed by its scale, so that a slow
    angle does not push the wrench where it was not asked. ``wk`` (≥ 62,): work space.
    """
    p = e.par[0]
    tmax, vmax, sc = p.max_thrust_n, p.max_vector_rad, p.action_scale
    if not p.thruster_mode:
        big = 0.0
        tau = wk[0:6]
        for j in range(6):
            tau[j] = a[j] * sc[j]
        for i in range(4):
            h, v = 0.0, 0.0
            for j in range(6):
                h += e.alloc[i, j] * tau[j]
                v += e.alloc[4 + i, j] * tau[j]
            cmd[i], cmd[4 + i] = h, v
            big = max(big, math.hypot(h, v))
        f = tmax / big if big > tmax else 1.0
        hv = wk[58:62]  # the vertical components (cmd[4:8] takes the angles)
        for i in range(4):
            h, v = f * cmd[i], f * cmd[4 + i]
            if h != 0.0:
                d1 = math.atan(v / h)
            else:
                d1 = math.copysign(0.5 * math.pi, v) if v != 0.0 else angle[i]
            # the angle to turn to: d1, or the reversed thrust's d1 ± π where the limit costs little of the
            # component across it, whichever is nearest the angle now (a near-vertical push changing sign
            # reverses the thrust rather than swinging the slow vectoring through the horizontal)
            best = min(max(d1, -vmax), vmax)
            for turn in (math.pi, -math.pi):
                d2 = d1 + turn
                c2 = min(max(d2, -vmax), vmax)
                if abs(math.sin(d2 - c2)) <= REVERSAL_LOSS and abs(c2 - angle[i]) < abs(best - angle[i]):
                    best = c2
            hv[i] = cmd[4 + i]
            cmd[4 + i] = best
        # the thrusts: least squares of the (scaled) wrench on the thrusters' present directions, in units of
        # each axis's scale and of the thrust limit
        g = wk[6:30].reshape((6, 4))
        for i in range(4):
            ca, sa = math.cos(angle[i]), math.sin(angle[i])
            f0, f1, f2 = tmax * ca * m.thr_dir[i, 0], tmax * ca * m.thr_dir[i, 1], tmax * sa
            px, py, pz = m.thr_pos[i, 0], m.thr_pos[i, 1], m.thr_pos[i, 2]
            g[0, i], g[1, i], g[2, i] = f0 / sc[0], f1 / sc[1], f2 / sc[2]
            g[3, i] = (py * f2 - pz * f1) / sc[3]
            g[4, i] = (pz * f0 - px * f2) / sc[4]
            g[5, i] = (px * f1 - py * f0) / sc[5]
        # weights W = I + β (I − t tᵀ), t the command's direction: what it did not ask for costs 1 + β times
        # what falls short of it (a slow angle then gives less of the wrench rather than another one)
        nm = wk[30:46].reshape((4, 4))
        rhs, sol, gt = wk[46:50], wk[50:54], wk[54:58]
        norm = 0.0
        for j in range(6):
            norm += a[j] * a[j]
        norm = math.sqrt(norm)
        for i in range(4):
            v = 0.0
            if norm > 0.0:
                for j in range(6):
                    v += g[j, i] * a[j] / norm
            gt[i] = v
        for i in range(4):
            for k in range(4):
                v = 0.0
                for j in range(6):
                    v += g[j, i] * g[j, k]
                nm[i, k] = (1.0 + DIRECTION_WEIGHT) * v - DIRECTION_WEIGHT * gt[i] * gt[k] + (
                    THRUST_RIDGE if i == k else 0.0)
            v = 0.0
            for j in range(6):
                v += g[j, i] * f * a[j]
            # the ridge pulls toward the thruster's own components projected on its angle (exact once settled)
            t0 = f * (cmd[i] * math.cos(angle[i]) + hv[i] * math.sin(angle[i])) / tmax
            rhs[i] = v + THRUST_RIDGE * t0
        solve_spd4(nm, rhs, sol)
        for i in range(4):
            cmd[i] = min(max(sol[i], -1.0), 1.0) * tmax
        rate = a[6]
    else:
        for i in range(4):
            cmd[i] = a[i] * tmax
            cmd[4 + i] = a[4 + i] * vmax
        rate = a[8]
    cmd[8] = rate * p.engine_rate_m3_s
    cmd[9] = rate * p.engine_rate_m3_s


POST_WORK = 97
"""Length of :func:`_post`'s work array."""


@hot(inline="always")
def _at_point(six, x, y, z):
    """The ship's small motion at a point: translation + rotation × r.

    ``six``: its 3 translations and 3 rotations (or their rates, or accelerations); (x, y, z): the point, ship
    frame, m.
    """
    return six[0] + six[4] * z - six[5] * y, six[1] + six[5] * x - six[3] * z, six[2] + six[3] * y - six[4] * x


@hot(inline="always")
def _ship_link(e, b, t, init, code_ok, pos, dist, truth, n, q, due, out):
    """The ship MRU's links of env b this step: deliveries, then new samples sent (``truth``: the true values)."""
    sp = e.sp
    held, pend = e.ship_held[b], e.ship_pend[b]
    ns = sensors.N_SHIP
    if init:
        for d in range(ns):
            held[d] = 0.0
        held[ns], held[ns + 1] = t - AGE_MAX_S, 0.0  # none yet: the age's bound
        pend[0, ns + 1], pend[1, ns + 1] = np.nan, np.nan
    if not sp[0].mru_enabled:
        return
    for k in range(2):  # deliveries: the newest sample received is held
        if not init and math.isfinite(pend[k, ns + 1]) and pend[k, ns + 1] <= t + 1e-9:
            if pend[k, ns] > held[ns]:
                for d in range(ns + 1):
                    held[d] = pend[k, d]
                held[ns + 1] = float(k)
            pend[k, ns + 1] = np.nan
    if not code_ok:
        return
    tr = sp[0].transceiver_m
    for k in range(2):
        if not due[5 + k] or n[sensors.U_ACOUSTIC + k] < sp[0].mru_dropout_prob[k]:  # the links' uniforms
            continue
        lat = sp[0].mru_latency_s[k]
        if k == 0:
            r0, r1, r2 = pos[0] - tr[0], pos[1] - tr[1], pos[2] - tr[2]
            lat += math.sqrt(r0 * r0 + r1 * r1 + r2 * r2) / sp[0].sound_speed_m_s
        elif dist > sp[0].mru_optical_range_m:
            continue
        sensors.ship_sample(sp, q, truth, n, out)
        for d in range(ns):
            pend[k, d] = out[d]
        pend[k, ns], pend[k, ns + 1] = t, t + lat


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
    ship, shipv, shipa = pw[0:6], pw[6:12], pw[67:73]
    for d in range(6):
        ship[d] = 0.0
        shipv[d] = 0.0
        shipa[d] = 0.0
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
            shipa[d] -= g * m.omega[c] * m.omega[c] * zr
    st = p.station_m
    sx = st[0] + ship[0] + ship[4] * st[2] - ship[5] * st[1]
    sy = st[1] + ship[1] + ship[5] * st[0] - ship[3] * st[2]
    sz = st[2] + ship[2] + ship[3] * st[1] - ship[4] * st[0]
    svx, svy, svz = _at_point(shipv, st[0], st[1], st[2])
    # the total motion (slow ⊕ wave-frequency): position, attitude, ship-axes velocity
    pose = pw[44:57]
    V.total_pose(y, pose)
    pos = pose[0:3]
    roll, pitch, yaw = euler_angles(pose[3], pose[4], pose[5], pose[6])
    V.rotation(pose, 3, r)
    nu_b = pw[25:31]
    for d in range(3):
        nu_b[d] = r[0, d] * pose[7] + r[1, d] * pose[8] + r[2, d] * pose[9]
        nu_b[3 + d] = r[0, d] * pose[10] + r[1, d] * pose[11] + r[2, d] * pose[12]
    rx, ry, rz = pos[0] - sx, pos[1] - sy, pos[2] - sz
    dist = math.sqrt(rx * rx + ry * ry + rz * rz)
    vx, vy, vz = pose[7] - svx, pose[8] - svy, pose[9] - svz
    rel_speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    # the angular rate relative to the ship's (what a capture device on the ship meets)
    wx, wy, wz = pose[10] - shipv[3], pose[11] - shipv[4], pose[12] - shipv[5]
    rate = math.sqrt(wx * wx + wy * wy + wz * wz)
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
    due = pw[31:38]
    for k in range(sensors.N_SENSORS):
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
        got = pw[38:41]
        lat = sensors.usbl_ping(sp, q, pos, ship, n, got)
        if init:  # at launch the vehicle is told where it is (a fix without loss or delay)
            if lat < 0.0:
                got[0], got[1], got[2] = pos[0], pos[1], pos[2]
            fix[0], fix[1], fix[2], fix[3] = got[0], got[1], got[2], t
            pend[4] = np.nan
        elif lat >= 0.0:
            pend[0], pend[1], pend[2], pend[3], pend[4] = got[0], got[1], got[2], t, t + lat
    truth = pw[73:85]  # the ship MRU's values (sensors.N_SHIP): the station point's acceleration without the
    # centripetal part (second order in the ship's small rates)
    truth[0], truth[1], truth[2], truth[3], truth[4] = ship[3], ship[4], shipv[3], shipv[4], shipv[5]
    truth[5], truth[6], truth[7], truth[8] = sz - st[2], svx, svy, svz
    truth[9], truth[10], truth[11] = _at_point(shipa, st[0], st[1], st[2])
    _ship_link(e, b, t, init, finite, pos, dist, truth, n, q, due, pw[85:97])
    if finite:
        eul = pw[41:44]
        eul[0], eul[1], eul[2] = roll, pitch, yaw
        # the DVL: the velocity relative to what it locks on (ship frame), turned into the body
        mode = sensors.dvl_mode(sp, pos, p.depth_m, p.ship_half_length_m, p.ship_half_beam_m, p.ship_draft_m)
        vref = pw[12:15]
        if mode == sensors.DVL_BOTTOM:
            vref[0], vref[1], vref[2] = 0.0, 0.0, 0.0
        elif mode == sensors.DVL_HULL:  # the hull point above the CG, moving with the ship
            vref[0], vref[1], vref[2] = _at_point(shipv, pos[0], pos[1], -p.ship_draft_m)
        else:
            sensors.orbital_velocity(m, s, b, c0, c1, g, pos[2] - sp[0].dvl_water_layer_m, vref)
            for d in range(3):
                vref[d] += s.cur[b, d]
        dvl_b = pw[15:18]
        for d in range(3):
            dvl_b[d] = nu_b[d] - (r[0, d] * vref[0] + r[1, d] * vref[1] + r[2, d] * vref[2])
        sensors.sample_onboard(sp, q, due, pos, eul, nu_b, dvl_b, float(mode), n, e.meas[b])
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
        obs[O_DVL_MODE + d] = 1.0 if int(mm[10]) == d + 1 else 0.0
    obs[O_ROLL], obs[O_PITCH] = mm[5], mm[6]
    for d in range(3):
        obs[O_RATES + d] = mm[7 + d]
    obs[O_ENGINE] = 0.5 * (s.act[b, 8] + s.act[b, 9]) / m.eng_lim[0, 0]
    sh = e.ship_held[b]
    obs[O_SHIP_ATT], obs[O_SHIP_ATT + 1] = sh[0], sh[1]
    for d in range(3):
        obs[O_SHIP_RATES + d] = sh[2 + d]
    obs[O_HEAVE] = sh[5]
    for d in range(3):
        obs[O_STATION_VEL + d] = sh[6 + d]
        obs[O_STATION_ACC + d] = sh[9 + d]
    obs[O_SHIP_AGE] = t - sh[sensors.N_SHIP]
    obs[O_SHIP_LINK] = sh[sensors.N_SHIP + 1]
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
        for d in range(5):
            obs[j + P_SHIP + d] = truth[d]
        for d in range(3):
            obs[j + P_SHIP + 5 + d] = truth[9 + d]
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
    # pw serves _commands first (its work space), then _post
    a = actions[b]
    for k in range(a.shape[0]):
        e.last_act[b, k] = min(max(a[k], -1.0), 1.0)
    _commands(m, e, b, e.last_act[b], s.act[b, 4:8], e.cmd[b], pw)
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
