"""A navigation filter: where the AUH is relative to the station, from its sensors alone (the env's observation).

The observation (``auh_gym/envs/recovery.py``) carries the last USBL fix as "station − fix" turned into the
vehicle's compass heading frame and that fix's age; depth, compass, the DVL's velocity and its mode, IMU attitude
and rates. The filter estimates, per env, the position relative to the (mean) station and the velocity, in the
ship frame:

- **horizontal** (x, y): a Kalman filter per axis on (position, water velocity b) whose prediction dead-reckons
  with the DVL velocity turned into the ship frame by compass heading and IMU roll/pitch (a held DVL sample
  keeps the attitude it was taken at), plus b where the DVL water-tracks (its velocity is then relative to the
  water: b is the current, which the fixes make observable; bottom and hull track need none: over ground,
  and relative to the hull, which only oscillates about its mean), and whose update is the USBL fix. The fix is
  late (its age is observed): the innovation is taken against the dead-reckoned estimate *at the ping* (a short history
  is kept) and applied to the estimate now, the standard treatment of a delayed measurement when the
  propagation is a pure shift. Its variance is (σ₀ + σ_r·range)², range from the fix itself.
- **vertical**: the depth sensor directly (it is accurate to centimetres); the vertical velocity from the DVL.

Everything is vectorised over envs; ``reset(mask)`` starts the masked envs afresh (at an episode start the
first fix is exact, as the env tells the vehicle where it is at launch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auh_gym.observation import O_AGE, O_COS, O_DEPTH, O_DVL, O_DVL_MODE, O_PITCH, O_RATES, O_ROLL, O_SIN, O_TARGET

HISTORY = 64
"""Control steps of dead-reckoned history kept for late fixes (6.4 s at 0.1 s)."""


@dataclass(frozen=True)
class NavConfig:
    """Noise assumptions of the filter (SI units)."""

    usbl_sigma_m: float = 0.05
    usbl_sigma_rel: float = 0.01
    """USBL fix σ per horizontal axis = usbl_sigma_m + usbl_sigma_rel · slant range."""
    dvl_sigma_m_s: float = 0.05
    """Velocity error the dead reckoning integrates per axis, m/s: sensor noise and, mostly, the DVL sample held
    between updates and turned by a heading read at another time while the AUH turns and accelerates."""
    initial_sigma_m: float = 0.05
    """Position σ just after the launch fix."""
    current_sigma_m_s: float = 0.1
    """σ of the water's velocity (the current) before any fix, per axis, m/s."""
    current_walk_m_s: float = 0.002
    """Its random walk per √s (what the water-track velocity's mean may drift by), m/s/√s."""
    transceiver_distance_m: float = 2.0
    """Rough distance of the USBL transceiver from the station (default config: (3, −2, −0.85) m against the
    station (3, −2.4, −2) m), added to the fix's distance from the station to estimate the slant range."""


def rotation_ship_from_body(roll: np.ndarray, pitch: np.ndarray, cos_yaw: np.ndarray, sin_yaw: np.ndarray
                            ) -> np.ndarray:
    """(n, 3, 3) ZYX rotation body → ship frame from roll, pitch (rad) and the heading's cos, sin."""
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    cy, sy = cos_yaw, sin_yaw
    r = np.empty((len(roll), 3, 3))
    r[:, 0, 0], r[:, 0, 1], r[:, 0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    r[:, 1, 0], r[:, 1, 1], r[:, 1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    r[:, 2, 0], r[:, 2, 1], r[:, 2, 2] = -sp, cp * sr, cp * cr
    return r


class NavigationFilter:
    """Per-env estimates of the position relative to the station and the velocity (ship frame)."""

    def __init__(self, n_envs: int, station_z_m: float, ctrl_dt_s: float, cfg: NavConfig | None = None) -> None:
        if n_envs < 1:
            raise ValueError(f"n_envs = {n_envs}; allowed: ≥ 1")
        self.n, self.dt, self.station_z = int(n_envs), float(ctrl_dt_s), float(station_z_m)
        self.cfg = cfg or NavConfig()
        self.pos = np.zeros((self.n, 3))
        """Estimated CG − station, ship frame, m."""
        self.vel = np.zeros((self.n, 3))
        """Estimated velocity over ground, ship frame, m/s."""
        self.cov = np.zeros((self.n, 2, 2))
        """Covariance of (position, water velocity) per horizontal axis (the same for x and y), m², m²/s, m²/s²."""
        self.bias = np.zeros((self.n, 2))
        """Estimated water velocity (the current) over ground, ship frame, m/s."""
        self.hist = np.zeros((self.n, HISTORY, 2))
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.last_age = np.full(self.n, np.inf)
        self.dvl_last = np.full((self.n, 3), np.nan)
        self.vel_last = np.zeros((self.n, 3))
        self.fresh = np.ones(self.n, dtype=bool)

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Start the masked envs (all if None) afresh: their next observation sets the estimate."""
        m = np.ones(self.n, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        self.fresh[m] = True

    def yaw(self, obs: np.ndarray) -> np.ndarray:
        """Compass heading (rad), ship frame."""
        return np.arctan2(obs[:, O_SIN], obs[:, O_COS])

    def _fix(self, obs: np.ndarray) -> np.ndarray:
        """The last fix, CG − station in the ship frame (n, 3)."""
        c, s = obs[:, O_COS], obs[:, O_SIN]
        t = obs[:, O_TARGET:O_TARGET + 3]
        return -np.stack([c * t[:, 0] - s * t[:, 1], s * t[:, 0] + c * t[:, 1], t[:, 2]], axis=1)

    def update(self, obs: np.ndarray) -> None:
        """Take one control step's observations (n, n_obs)."""
        obs = np.asarray(obs, dtype=float)
        if obs.ndim != 2 or obs.shape[0] != self.n or obs.shape[1] < O_RATES + 3:
            raise ValueError(f"observations have shape {obs.shape}; expected ({self.n}, ≥ {O_RATES + 3})")
        cfg = self.cfg
        rot = rotation_ship_from_body(obs[:, O_ROLL], obs[:, O_PITCH], obs[:, O_COS], obs[:, O_SIN])
        dvl = obs[:, O_DVL:O_DVL + 3]
        vel = np.einsum("nij,nj->ni", rot, dvl)
        # a DVL sample held from an earlier step (the DVL is slower than the control step, or lost a ping) is
        # turned with the attitude of when it was taken, not today's: a turning AUH would bias the track
        held = np.all(dvl == self.dvl_last, axis=1) & ~self.fresh
        vel[held] = self.vel_last[held]
        self.dvl_last, self.vel_last = dvl.copy(), vel.copy()
        fix = self._fix(obs)
        age = obs[:, O_AGE]
        f = self.fresh
        if f.any():  # the launch fix is exact and fresh
            self.pos[f, :2] = fix[f, :2]
            self.cov[f] = np.diag([cfg.initial_sigma_m**2, cfg.current_sigma_m_s**2])
            self.bias[f] = 0.0
            self.hist[f] = fix[f, None, :2]
            self.steps[f] = 0
            self.last_age[f] = age[f]
        go = ~f
        # prediction: dead reckoning with the DVL velocity, over ground (+ the water's where it water-tracks)
        water = obs[:, O_DVL_MODE + 1] > 0.5
        vel[water, :2] += self.bias[water]
        self.pos[go, :2] += vel[go, :2] * self.dt
        c, dt = self.cov, self.dt
        w = np.where(water & go, dt, 0.0)  # F = [[1, w], [0, 1]]
        c00 = c[:, 0, 0] + 2.0 * w * c[:, 0, 1] + w * w * c[:, 1, 1] + (cfg.dvl_sigma_m_s * dt) ** 2
        c01 = c[:, 0, 1] + w * c[:, 1, 1]
        c11 = c[:, 1, 1] + cfg.current_walk_m_s**2 * dt
        c[go, 0, 0], c[go, 0, 1], c[go, 1, 0], c[go, 1, 1] = c00[go], c01[go], c01[go], c11[go]
        self.steps[go] += 1
        slot = self.steps % HISTORY
        self.hist[np.arange(self.n), slot] = self.pos[:, :2]
        # a new fix: its age fell since the last step
        new = go & (age < self.last_age + 0.5 * self.dt)
        if new.any():
            idx = np.nonzero(new)[0]
            back = np.minimum(np.rint(age[idx] / self.dt).astype(np.int64), HISTORY - 1)
            then = self.hist[idx, (self.steps[idx] - back) % HISTORY]
            rng = np.linalg.norm(fix[idx], axis=1) + cfg.transceiver_distance_m
            r_var = (cfg.usbl_sigma_m + cfg.usbl_sigma_rel * rng) ** 2
            ci = self.cov[idx]
            k0 = ci[:, 0, 0] / (ci[:, 0, 0] + r_var)
            k1 = ci[:, 1, 0] / (ci[:, 0, 0] + r_var)
            innov = fix[idx, :2] - then
            corr = k0[:, None] * innov
            self.pos[idx, :2] += corr
            self.bias[idx] += k1[:, None] * innov
            self.hist[idx] += corr[:, None, :]  # the whole dead-reckoned track moves with the estimate
            # P ← (I − K H) P
            p00, p01, p11 = ci[:, 0, 0], ci[:, 0, 1], ci[:, 1, 1]
            n00, n01, n11 = (1.0 - k0) * p00, (1.0 - k0) * p01, p11 - k1 * p01
            self.cov[idx, 0, 0], self.cov[idx, 0, 1], self.cov[idx, 1, 0], self.cov[idx, 1, 1] = n00, n01, n01, n11
        self.last_age = age.copy()
        self.pos[:, 2] = -obs[:, O_DEPTH] - self.station_z
        self.vel[:] = vel
        self.fresh[:] = False

    @property
    def var(self) -> np.ndarray:
        """Variance of each horizontal position component, m² (n,)."""
        return self.cov[:, 0, 0]

    def sigma_m(self) -> np.ndarray:
        """The filter's own horizontal position σ per env, m."""
        return np.sqrt(self.var)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles in (−π, π]."""
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi
