"""Helpers of the environment tests (the envs share one cached coefficient table of the default area)."""

from __future__ import annotations

import math

import numpy as np

import auh_gym  # noqa: F401  (registers the ids)
from auh_gym import observation as O

RECOVERY, KEEP, CALM = "auh_gym/AUHRecovery-v6", "auh_gym/AUHStationKeep-v6", "auh_gym/AUHRecoveryCalm-v6"
N_WRENCH = 7


def privileged_pd(obs: np.ndarray, n_act: int = N_WRENCH) -> np.ndarray:
    """A station-keeping PD controller on the privileged (true) state: wrench actions.

    Horizontal force toward a desired velocity −0.15 r, at most 0.25 m/s (ship frame; the disc's Munk moment tips
    it over near 0.42 m/s), saturated and turned into the body by the true yaw; heave PD, yaw-rate damping. Gains
    for a ≈ 250 kg (with added mass) vehicle, ω_n ≈ 0.3 rad/s.
    """
    j = O.N_BASE_OBS + n_act
    r, v, eul, nu = obs[j:j + 3], obs[j + 3:j + 6], obs[j + 6:j + 9], obs[j + 9:j + 15]
    vd = -0.15 * r[:2]
    vd *= min(1.0, 0.25 / max(float(np.linalg.norm(vd)), 1e-12))
    f = np.clip(0.5 * (vd - v[:2]), -0.3, 0.3)
    c, s = math.cos(eul[2]), math.sin(eul[2])
    heave = float(np.clip(-0.1 * r[2] - 0.6 * v[2], -0.5, 0.5))
    return np.array([c * f[0] + s * f[1], -s * f[0] + c * f[1], heave, 0.0, 0.0, -0.5 * nu[5], 0.0], dtype=np.float32)
