"""What the vehicle measures: USBL fixes, depth, compass, DVL, IMU and the ship's MRU, each sampled, noisy and late.

Models (σ scaled per episode by the sensor-quality factor q; all noise Gaussian, drawn from the env's seeded
generator through a per-env buffer of standard normals and uniforms, :data:`N_NOISE` per control step):

- **USBL** (ship-mounted transceiver at ``transceiver_m``): every ``period_s`` a ping; the slant range
  r = |p − p_T| sets the noise (range σ = σ_r0 + σ_rel·r; azimuth and elevation σ_b each, so the cross-range
  error grows ∝ r), the loss probability (dropout_prob + dropout_prob_per_m·r) and the latency
  (r / sound speed + processing latency): the fix — the position at the ping — arrives that much later.
  The fix is taken in the moving ship's axes and corrected for all but ``1 − motion_compensation`` of the
  ship's roll, pitch and yaw, plus the attitude sensor's own error, both turning the fix about the
  transceiver: an error ∝ range from the ship's own motion.
- **Depth**: −z of the CG + noise. **Compass**: yaw (ship frame; the dynamically positioned ship keeps its
  heading, which the vehicle is told) + noise. **IMU**: roll, pitch (σ in deg) and body rates.
- **DVL**: the body-frame velocity relative to what it locks on, + noise (σ = σ0 + σ_rel·speed); a lost sample
  keeps the last, mode included. Its mode follows the geometry (:func:`dvl_mode`): *bottom track* (over
  ground) within ``bottom_range_m`` of the seabed (never in deep water); else *hull track* (relative to the
  ship's hull point above it, which moves with the ship) where an upward-looking head's beams reach the hull;
  else *water track*, relative to the water ``water_layer_m`` below: the current and the incident waves'
  orbital velocity there (linear theory, :func:`orbital_velocity`).
- **Ship MRU** (the ship's motion-reference unit, sent over a link): roll, pitch, rates p, q, r and the
  station point's heave, velocity and acceleration (an MRU's remote-point output), sampled with noise and
  received late: by the *acoustic* link every ``acoustic_period_s`` anywhere (travel time from the USBL
  transceiver + latency, dropouts), by the *optical* link every ``optical_period_s`` within ``optical_range_m``
  of the station. The newest received sample is held, with its age and link.

Every sensor holds its last sample between updates.
"""

from __future__ import annotations

import math

import numpy as np

from auh_gym.config import SensorConfig
from hydro.constants import DEEP_KH
from hydro.sim.jit import hot, record
from hydro.sim.lookup import depth_decay

N_NORMALS = 28
"""Standard normals per env step: USBL 6, depth, compass, DVL 3, IMU 5, ship MRU 12."""
N_NOISE = N_NORMALS + 4
"""Noise draws per env step: :data:`N_NORMALS` standard normals, then 4 uniforms (dropouts)."""
U_USBL, U_DVL, U_ACOUSTIC, U_OPTICAL = N_NORMALS, N_NORMALS + 1, N_NORMALS + 2, N_NORMALS + 3
"""Columns of the uniforms (dropouts) in a step's draws."""
N_MRU_NOISE = 16
"""Column of the ship MRU's first normal."""
N_SENSORS = 7
"""Update clocks: USBL, depth, compass, DVL, IMU, ship MRU acoustic, ship MRU optical."""
N_MEAS = 11
"""Held measurements: depth, yaw, DVL (3), roll, pitch, rates (3), DVL mode."""
N_SHIP = 12
"""Ship MRU values: roll, pitch (rad), p, q, r (rad/s); the station point's heave (m), velocity (3, m/s) and
acceleration (3, m/s²), ship's mean frame."""
DVL_NONE, DVL_BOTTOM, DVL_WATER, DVL_HULL = 0, 1, 2, 3
"""DVL modes (``meas[10]``); none: no sample yet."""


SENSOR_PARAMS = np.dtype([
    ("periods_s", "f8", (7,)),                            # update periods: USBL, depth, compass, DVL, IMU, MRU ×2
    ("sound_speed_m_s", "f8"), ("latency_s", "f8"),       # the USBL's sound speed and processing latency
    ("range_sigma_m", "f8"), ("range_sigma_rel", "f8"), ("bearing_sigma_rad", "f8"),
    ("dropout_prob", "f8"), ("dropout_prob_per_m", "f8"),
    ("ship_attitude_sigma_rad", "f8"), ("motion_compensation", "f8"), ("transceiver_m", "f8", (3,)),
    ("depth_sigma_m", "f8"), ("compass_sigma_rad", "f8"),
    ("dvl_sigma_m_s", "f8"), ("dvl_sigma_rel", "f8"), ("dvl_dropout_prob", "f8"),
    ("dvl_bottom_range_m", "f8"), ("dvl_water_layer_m", "f8"), ("dvl_hull_track", "?"), ("dvl_hull_range_m", "f8"),
    ("dvl_beam_tan", "f8"),                               # tan of the beams' angle from the vertical
    ("imu_attitude_sigma_rad", "f8"), ("imu_rate_sigma_rad_s", "f8"),
    ("mru_enabled", "?"), ("mru_latency_s", "f8", (2,)), ("mru_dropout_prob", "f8", (2,)),  # acoustic, optical
    ("mru_optical_range_m", "f8"),
    ("mru_sigma", "f8", (12,)),                           # per value of the ship sample (rad, rad/s, m, m/s, m/s²)
], align=True)
"""The sensor configuration in the kernels' units (SI, radians), by name."""


def pack_params(cfg: SensorConfig) -> np.ndarray:
    """The sensor configuration for the kernels: a (1,) record of :data:`SENSOR_PARAMS`."""
    u, d, c, v, i, s = cfg.usbl, cfg.depth, cfg.compass, cfg.dvl, cfg.imu, cfg.ship_mru
    deg = math.pi / 180.0
    return record(
        SENSOR_PARAMS,
        periods_s=(u.period_s, d.period_s, c.period_s, v.period_s, i.period_s, s.acoustic_period_s,
                   s.optical_period_s),
        sound_speed_m_s=u.sound_speed_m_s, latency_s=u.processing_latency_s, range_sigma_m=u.range_sigma_m,
        range_sigma_rel=u.range_sigma_rel, bearing_sigma_rad=u.bearing_sigma_deg * deg, dropout_prob=u.dropout_prob,
        dropout_prob_per_m=u.dropout_prob_per_m, ship_attitude_sigma_rad=u.attitude_sigma_deg * deg,
        motion_compensation=u.motion_compensation, transceiver_m=u.transceiver_m, depth_sigma_m=d.sigma,
        compass_sigma_rad=c.sigma * deg, dvl_sigma_m_s=v.sigma_m_s, dvl_sigma_rel=v.sigma_rel,
        dvl_dropout_prob=v.dropout_prob, dvl_bottom_range_m=v.bottom_range_m, dvl_water_layer_m=v.water_layer_m,
        dvl_hull_track=v.hull_track, dvl_hull_range_m=v.hull_range_m, dvl_beam_tan=math.tan(v.beam_angle_deg * deg),
        imu_attitude_sigma_rad=i.attitude_sigma_deg * deg, imu_rate_sigma_rad_s=i.rate_sigma_deg_s * deg,
        mru_enabled=s.enabled, mru_latency_s=(s.acoustic_latency_s, s.optical_latency_s),
        mru_dropout_prob=(s.acoustic_dropout_prob, s.optical_dropout_prob), mru_optical_range_m=s.optical_range_m,
        mru_sigma=(s.attitude_sigma_deg * deg, s.attitude_sigma_deg * deg, s.rate_sigma_deg_s * deg,
                   s.rate_sigma_deg_s * deg, s.rate_sigma_deg_s * deg, s.heave_sigma_m, *(3 * (s.velocity_sigma_m_s,)),
                   *(3 * (s.acceleration_sigma_m_s2,))))


@hot()
def _rotate_small(v0, v1, v2, a0, a1, a2):
    """The vector v rotated by the rotation vector (a0, a1, a2) (exact, Rodrigues)."""
    th = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    if th < 1e-15:
        return v0, v1, v2
    k0, k1, k2 = a0 / th, a1 / th, a2 / th
    c, s = math.cos(th), math.sin(th)
    kv = k0 * v0 + k1 * v1 + k2 * v2
    x0 = v0 * c + (k1 * v2 - k2 * v1) * s + k0 * kv * (1.0 - c)
    x1 = v1 * c + (k2 * v0 - k0 * v2) * s + k1 * kv * (1.0 - c)
    x2 = v2 * c + (k0 * v1 - k1 * v0) * s + k2 * kv * (1.0 - c)
    return x0, x1, x2


@hot()
def usbl_ping(sp, q, pos, ship, n, fix):
    """One ping: the noisy fix of CG position ``pos`` (ship frame) into ``fix[0:3]``; its latency (s) or −1 (lost).

    ``ship`` (6,): the ship's motion (m, rad); ``n``: this step's draws (normals 0-5 used, uniform 16).
    """
    tr = sp[0].transceiver_m
    t0, t1, t2 = tr[0], tr[1], tr[2]
    # the AUH relative to the transceiver, in the moving ship's axes (small ship rotations)
    r0, r1, r2 = pos[0] - (t0 + ship[0]), pos[1] - (t1 + ship[1]), pos[2] - (t2 + ship[2])
    r0, r1, r2 = _rotate_small(r0, r1, r2, -ship[3], -ship[4], -ship[5])
    rng = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    p_loss = min(1.0, sp[0].dropout_prob + sp[0].dropout_prob_per_m * rng)
    if n[U_USBL] < p_loss:
        return -1.0
    # range and direction noise
    rn = max(rng + q * (sp[0].range_sigma_m + sp[0].range_sigma_rel * rng) * n[0], 0.0)
    az = math.atan2(r1, r0) + q * sp[0].bearing_sigma_rad * n[1]
    el = math.atan2(r2, math.hypot(r0, r1)) + q * sp[0].bearing_sigma_rad * n[2]
    m0, m1, m2 = rn * math.cos(el) * math.cos(az), rn * math.cos(el) * math.sin(az), rn * math.sin(el)
    # back to the mean ship frame with the ship's attitude, of which (1 − compensation) is missed, plus the
    # attitude sensor's error
    keep = sp[0].motion_compensation
    sa = q * sp[0].ship_attitude_sigma_rad
    m0, m1, m2 = _rotate_small(m0, m1, m2, keep * ship[3] + sa * n[3], keep * ship[4] + sa * n[4],
                               keep * ship[5] + sa * n[5])
    fix[0], fix[1], fix[2] = t0 + ship[0] + m0, t1 + ship[1] + m1, t2 + ship[2] + m2
    return rng / sp[0].sound_speed_m_s + sp[0].latency_s


@hot()
def dvl_mode(sp, pos, depth_m, ship_half_length_m, ship_half_beam_m, ship_draft_m):
    """The DVL's mode at CG position ``pos`` (ship frame, z up) from the geometry: bottom, hull or water track."""
    if math.isfinite(depth_m) and depth_m + pos[2] <= sp[0].dvl_bottom_range_m:
        return DVL_BOTTOM
    if sp[0].dvl_hull_track:
        up = -ship_draft_m - pos[2]  # the keel above the CG
        if 0.0 < up <= sp[0].dvl_hull_range_m:
            reach = up * sp[0].dvl_beam_tan
            if abs(pos[0]) <= ship_half_length_m + reach and abs(pos[1]) <= ship_half_beam_m + reach:
                return DVL_HULL
    return DVL_WATER


@hot()
def orbital_velocity(m, s, b, c0, c1, g, z, out):
    """The incident waves' orbital velocity (ship frame, m/s) at depth ``z`` (m, z up) below the slow position.

    Linear theory per component of phasor P = a e^{iθ} (elevation Re P): horizontal ω f_h(z) Re P along the
    heading, vertical −ω f_v(z) Im P, with f_h = f_v = e^{kz} in deep water, cosh k(z+h) / sinh kh and
    sinh k(z+h) / sinh kh at depth h: the potential's depth factor f = cosh k(z+h) / cosh kh
    (:func:`hydro.sim.lookup.depth_decay`) over tanh kh, and f'/(k tanh kh) for the vertical; ``g``: the wave ramp.
    """
    out[0], out[1], out[2] = 0.0, 0.0, 0.0
    h = m.depth
    zz = max(z, -h)
    for c in range(c0, c1):
        if s.amp[b, c] == 0.0:
            continue
        k, w = m.k[c], m.omega[c]
        f, dlog = depth_decay(k, zz, h)
        if math.isinf(h) or k * h > DEEP_KH:  # deep: both e^{kz}
            fh, fv = f, f
        else:
            th = math.tanh(k * h)
            fh, fv = f / th, f * dlog / (k * th)
        pr, pi = s.phasor[b, c].real, s.phasor[b, c].imag
        out[0] += g * w * fh * pr * m.cos_b[c]
        out[1] += g * w * fh * pr * m.sin_b[c]
        out[2] -= g * w * fv * pi


@hot()
def sample_onboard(sp, q, which, pos, euler, nu_b, dvl_b, mode, n, meas):
    """Update the on-board sensors whose clock is due (``which``: depth, compass, DVL, IMU flags) into ``meas``.

    ``dvl_b``: the body-frame velocity relative to what the DVL locks on in its ``mode`` (:func:`dvl_mode`).
    """
    if which[1]:
        meas[0] = -pos[2] + q * sp[0].depth_sigma_m * n[6]
    if which[2]:
        meas[1] = euler[2] + q * sp[0].compass_sigma_rad * n[7]
    if which[3] and n[U_DVL] >= sp[0].dvl_dropout_prob:
        sp_ = math.sqrt(dvl_b[0] ** 2 + dvl_b[1] ** 2 + dvl_b[2] ** 2)
        sig = q * (sp[0].dvl_sigma_m_s + sp[0].dvl_sigma_rel * sp_)
        for d in range(3):
            meas[2 + d] = dvl_b[d] + sig * n[8 + d]
        meas[10] = mode
    if which[4]:
        meas[5] = euler[0] + q * sp[0].imu_attitude_sigma_rad * n[11]
        meas[6] = euler[1] + q * sp[0].imu_attitude_sigma_rad * n[12]
        for d in range(3):
            meas[7 + d] = nu_b[3 + d] + q * sp[0].imu_rate_sigma_rad_s * n[13 + d]


@hot()
def ship_sample(sp, q, truth, n, out):
    """A noisy ship MRU sample of the true values ``truth`` (:data:`N_SHIP`,) into ``out``."""
    for d in range(N_SHIP):
        out[d] = truth[d] + q * sp[0].mru_sigma[d] * n[N_MRU_NOISE + d]
