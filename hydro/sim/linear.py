"""The AUH's manoeuvring model linearised about rest at a point beside the ship, for control design.

About rest, upright, at CG position ``position_s`` (ship frame), the manoeuvring layer of :mod:`hydro.sim`
is, for small motions η = (x, y, z, φ, θ, ψ) (ship frame, the Euler angles' small-angle form) and ν = η̇:

    (M_RB + A₀) ν̇ + D ν + C η = τ

- M_RB: the rigid-body mass matrix about the CG (the database's), A₀: the added mass at the database's lowest
  frequency at that point (the slow motion's; symmetrised),
- D: the simulation config's linear damping, the roll and pitch damping at its fraction of critical, and its
  quadratic drag linearised by describing function at ``speed_m_s`` (translations) and ``rate_rad_s`` (rotations),
  8/(3π) q v,
- C: the hydrostatic restoring of the submerged vehicle, ρ g V BG in roll and pitch,
- τ: the body wrench (X, Y, Z, K, M, N); at rest, upright, body and ship axes turn only by the yaw, which a body
  of revolution's matrices do not feel (a controller turns its wrench into the body by the heading).

The Coriolis and Munk terms vanish at rest (they are quadratic in ν); the wave-frequency layer is not in it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydro.bem.database import HydroDatabase
from hydro.constants import LLOYD_EQUIVALENT
from hydro.freq.rao import auh_roll_pitch_damping
from hydro.sim.config import SimConfig


class LinearModel(NamedTuple):
    """(M_RB + A₀) ν̇ + D ν + C η = τ about rest at one point (SI units, 6 × 6 each)."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    thrust_lag_s: float
    """The thrusters' thrust time constant (the horizontal wrench follows it)."""
    vector_lag_s: float
    """The vectoring angle's time constant (the vertical wrench: Z, K, M, follows the slower of the two)."""

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """Continuous A (12, 12), B (12, 6) of x = (η, ν), u = τ."""
        minv = np.linalg.inv(self.mass)
        a = np.zeros((12, 12))
        a[:6, 6:] = np.eye(6)
        a[6:, :6] = -minv @ self.stiffness
        a[6:, 6:] = -minv @ self.damping
        b = np.zeros((12, 6))
        b[6:] = minv
        return a, b

    def wrench_lags(self) -> np.ndarray:
        """(6,) the time constant (s) each wrench axis follows its command with.

        X, Y, N follow the thrust's; Z, K, M the slower of the thrust's and the vectoring's.
        """
        t, v = self.thrust_lag_s, self.vector_lag_s
        return np.array([t, t, v, v, v, t])

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies (rad/s) of roll and pitch, √(C / (M_RB + A₀)) on the diagonal."""
        return np.sqrt(np.diag(self.stiffness)[3:5] / np.diag(self.mass)[3:5])


def manoeuvring_model(db: HydroDatabase, sim: SimConfig, position_s: np.ndarray | tuple[float, float, float],
                      speed_m_s: float = 0.2, rate_rad_s: float = 0.2) -> LinearModel:
    """The linearised manoeuvring model at ``position_s`` (ship frame, m) from the database and the sim config."""
    pos = np.asarray(position_s, dtype=float)
    if pos.shape != (3,) or not np.all(np.isfinite(pos)):
        raise ValueError(f"position_s = {position_s!r}; allowed: three finite numbers (x, y, z in m, ship frame)")
    for name, v in (("speed_m_s", speed_m_s), ("rate_rad_s", rate_rad_s)):
        if not (np.isfinite(v) and v >= 0.0):
            raise ValueError(f"{name} = {v}; allowed: a finite number ≥ 0")
    added = np.asarray(db.coefficients(pos, float(db.omegas[0]), 0.0).added_mass, dtype=float)
    mass = np.asarray(db.ds["auh_mass_matrix"].values, dtype=float) + 0.5 * (added + added.T)
    d = sim.damping
    quad = np.asarray(d.quadratic, dtype=float)
    at = np.array([speed_m_s] * 3 + [rate_rad_s] * 3)
    damping = (np.diag(np.asarray(d.linear, dtype=float)) + np.diag(LLOYD_EQUIVALENT * quad * at)
               + auh_roll_pitch_damping(db, float(pos[2]), d.roll_pitch_damping_ratio))
    stiffness = np.asarray(db.auh.hydrostatic_stiffness, dtype=float)
    thr = sim.thrusters
    return LinearModel(mass, damping, stiffness, max(t.time_constant_s for t in thr),
                       max(max(t.time_constant_s, t.vector_time_constant_s) for t in thr))
