"""The AUH's frequency-domain coefficients at one point (:class:`AUHCoefficients`) and their passivity.

What :meth:`hydro.bem.database.HydroDatabase.coefficients` returns, and the projection that keeps an assembled
damping matrix positive semi-definite (:func:`nearest_passive`), used by the database and the node tables.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class AUHCoefficients(NamedTuple):
    """Frequency-domain coefficients of the AUH at one position, frequency and heading (our convention)."""

    added_mass: np.ndarray
    """(6, 6) added mass, kg / kg·m / kg·m²."""
    damping: np.ndarray
    """(6, 6) radiation damping, kg/s / kg·m/s / kg·m²/s."""
    excitation: np.ndarray
    """(6,) complex wave excitation with the ship fixed, N (or N·m) per m of wave amplitude, phase at the
    ship frame's origin."""
    coupling: np.ndarray
    """(6, 6) complex force on the AUH per unit ship motion (m or rad) in each ship DOF: ω²A_as − iωB_as."""


def nearest_passive(damping: np.ndarray) -> np.ndarray:
    """The damping matrix with negative eigenvalues of its symmetric part clipped to zero.

    The AUH's block of the AUH + ship damping matrix is a principal block of a positive semi-definite
    matrix (radiated power ≥ 0), so it is itself positive semi-definite; the fine-alone-plus-increment
    assembly can leave it slightly indefinite where the ship shelters the AUH (under the bilge the
    increment cancels most of the AUH's own damping, and the two meshes' errors do not).
    """
    sym = 0.5 * (damping + damping.T)
    vals, vecs = np.linalg.eigh(sym)
    if vals.min() >= 0.0:
        return damping
    return damping - sym + (vecs * np.maximum(vals, 0.0)) @ vecs.T
