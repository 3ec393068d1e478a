"""The linear equation of motion at one frequency, and viscous damping as a fraction of critical.

    [−ω²(M + A) + iω(B + B_eq) + K] ξ = F + B_eq u     (our e^{+iωt} convention)

Shared by the RAOs (:mod:`hydro.freq.rao`), the database build (the ship's motion that radiates onto the AUH in
the drift loads, :mod:`hydro.bem.dbfile`) and the calibration; it knows nothing of the database.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from hydro.constants import LLOYD_EQUIVALENT

LOG = logging.getLogger(__name__)
_EQLIN_ITERATIONS = 50
_EQLIN_RTOL = 1e-8
_EQLIN_RELAXATION = 0.5
"""Under-relaxation of the equivalent-damping fixed point (a full step can oscillate at resonance)."""


def viscous_damping(mass: np.ndarray, stiffness: np.ndarray, omegas: np.ndarray, added_mass: np.ndarray,
                    ratios: dict[int, float]) -> np.ndarray:
    """Damping 2ζ√((I + A(ωn)) K) of the DOFs in ``ratios`` (index → ζ) at their natural frequencies.

    Parameters
    ----------
    mass, stiffness : ndarray, shape (6, 6)
        Mass and restoring matrices.
    omegas : ndarray, shape (n,)
        Frequencies (rad/s) of ``added_mass``.
    added_mass : ndarray, shape (n, 6, 6)
        Frequency-dependent added mass.
    ratios : dict
        Fraction of critical damping per DOF index.

    Returns
    -------
    ndarray, shape (6, 6): diagonal damping matrix (N·m·s/rad for rotations).
    """
    out = np.zeros((6, 6))
    for i, zeta in ratios.items():
        if stiffness[i, i] <= 0.0 or zeta == 0.0:
            continue
        wn = math.sqrt(stiffness[i, i] / mass[i, i])
        for _ in range(30):  # fixed point ωn = √(K / (I + A(ωn)))
            wn = math.sqrt(stiffness[i, i] / (mass[i, i] + float(np.interp(wn, omegas, added_mass[:, i, i]))))
        ai = float(np.interp(wn, omegas, added_mass[:, i, i]))
        out[i, i] = 2.0 * zeta * math.sqrt((mass[i, i] + ai) * stiffness[i, i])
    return out


def solve_motion(omega: float, mass: np.ndarray, stiffness: np.ndarray, added_mass: np.ndarray,
                 damping: np.ndarray, force: np.ndarray, quadratic: np.ndarray | None = None,
                 wave_amplitude_m: float = 1.0, fluid_velocity: np.ndarray | None = None) -> np.ndarray:
    """Solve [−ω²(M + A) + iω(B + B_eq) + K] ξ = F + B_eq u for ξ (per m of wave amplitude), shape (6,).

    Quadratic drag acts on the velocity relative to the water, F = B_q |u − iωξ| (u − iωξ) per DOF, with
    ``fluid_velocity`` u (6,) per m of wave amplitude (zero for rotations: potential flow does not rotate).
    It is linearised as B_eq = (8/3π) B_q a |u − iωξ| at wave amplitude a (m) (Lloyd's energy equivalence)
    and iterated to a relaxed fixed point. One frequency of :func:`solve_motion_batch`.
    """
    u = None if fluid_velocity is None else np.asarray(fluid_velocity, dtype=complex)[None]
    return solve_motion_batch(np.array([omega], dtype=float), mass, stiffness, np.asarray(added_mass)[None],
                              np.asarray(damping)[None], np.asarray(force, dtype=complex)[None], quadratic,
                              np.array([wave_amplitude_m], dtype=float), u)[0]


def solve_motion_batch(omegas: np.ndarray, mass: np.ndarray, stiffness: np.ndarray, added_mass: np.ndarray,
                       damping: np.ndarray, force: np.ndarray, quadratic: np.ndarray | None = None,
                       wave_amplitude_m: np.ndarray | None = None, fluid_velocity: np.ndarray | None = None
                       ) -> np.ndarray:
    """:func:`solve_motion` for n conditions at once (the calibration fits call it thousands of times).

    Parameters
    ----------
    omegas : ndarray, shape (n,)
        Angular frequencies, rad/s.
    mass, stiffness : ndarray, shape (6, 6) or (n, 6, 6)
        Mass and restoring matrices.
    added_mass, damping : ndarray, shape (n, 6, 6)
        Added mass and (all linear) damping at each frequency.
    force : ndarray of complex, shape (n, 6)
        Excitation per m of wave amplitude.
    quadratic : ndarray, shape (6,), optional
        Quadratic damping per DOF, N·s²/m² or N·m·s²/rad².
    wave_amplitude_m : ndarray, shape (n,), optional
        Wave amplitude (m) of each condition, where the quadratic damping is linearised (default 1).
    fluid_velocity : ndarray of complex, shape (n, 6), optional
        The water's velocity per m of wave amplitude that the drag acts against.

    Returns
    -------
    ndarray of complex, shape (n, 6)
    """
    w = np.asarray(omegas, dtype=float)
    n = len(w)
    bq = np.zeros(6) if quadratic is None else np.asarray(quadratic, dtype=float)
    u = np.zeros((n, 6), dtype=complex) if fluid_velocity is None else np.asarray(fluid_velocity, dtype=complex)
    amp = np.ones(n) if wave_amplitude_m is None else np.asarray(wave_amplitude_m, dtype=float)
    base = -(w**2)[:, None, None] * (mass + added_mass) + 1j * w[:, None, None] * damping + stiffness
    force = np.asarray(force, dtype=complex)
    xi = np.linalg.solve(base, force[..., None])[..., 0]
    if not bq.any():
        return xi
    beq = np.zeros((n, 6))
    eye = np.eye(6)
    for _ in range(_EQLIN_ITERATIONS):
        beq_new = LLOYD_EQUIVALENT * bq * np.abs(u - 1j * w[:, None] * xi) * amp[:, None]
        beq = beq + _EQLIN_RELAXATION * (beq_new - beq)
        z = base + 1j * w[:, None, None] * beq[:, :, None] * eye
        xi_new = np.linalg.solve(z, (force + beq * u)[..., None])[..., 0]
        done = np.allclose(xi_new, xi, rtol=_EQLIN_RTOL, atol=1e-14)
        xi = xi_new
        if done:
            return xi
    LOG.warning("equivalent linearisation did not converge in %d iterations (ω = %.3f … %.3f rad/s)",
                _EQLIN_ITERATIONS, w.min(), w.max())
    return xi
