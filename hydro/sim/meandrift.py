"""The ship's share of the AUH's mean wave-drift loads on the coefficient table's nodes (the slow layer's drift).

What the slow layer needs from the database's second-order data is what the ship adds: the mean load on the free
AUH beside the hull (its near model, the AUH moving on its own RAO there) minus the mean load on the free AUH alone
at the same depth, frequency and heading (:func:`hydro.freq.drift.auh_drift`). The AUH alone's own mean transport
is the Stokes drift, which the slow layer already gets kinematically (its drag acts on the velocity relative to the
water's slowly varying drift); its free-body mean load is a small residue of large cancelling terms (a few per cent
of the held body's), the size of the mesh's error, and is left out rather than counted twice.

The ship's share is taken where the database's multibody grid holds it (its blend weight, tapering to zero a few
metres from the hull), on that grid's depth layers with the waves' decay f(z)² divided out (the kernel multiplies it
back in at the AUH's depth), at the multibody's own frequencies. Farther out the ship's reflected wave still makes
a mean-load pattern that alternates over a quarter wavelength; it is left out (docs/physics.md, "Mean drift").
The moment about the AUH's own vertical axis is zero: a body of revolution has none (the database's is mesh noise).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from hydro.bem.database import HydroDatabase
from hydro.bem.farfield import depth_factor
from hydro.constants import wavenumber
from hydro.freq.drift import DriftModel, auh_drift
from hydro.freq.rao import ExtraDamping


class DriftTable(NamedTuple):
    """The ship's share of the free AUH's mean drift load per m² of wave amplitude, on the table's x, y nodes."""

    z: np.ndarray
    """Depth layers (m, ship frame): the multibody grid's."""
    omega: np.ndarray
    """Frequencies (rad/s): the multibody's."""
    load: dict[float, np.ndarray]
    """heading → (nx, ny, nz, nω, 6) ship axes, about the CG, N/m² and N·m/m², divided by f(z)² of each ω."""


def drift_omegas(db: HydroDatabase) -> np.ndarray:
    """The frequencies at which the database holds the ship's mean-drift data (its multibody's)."""
    return np.asarray(db.ds["near_omega"].values, dtype=float)


def node_drift(db: HydroDatabase, dm: DriftModel, p: np.ndarray, heads: Sequence[float], damping: ExtraDamping,
               alone: dict[tuple[float, float], np.ndarray]) -> np.ndarray:
    """The ship's share (len(heads), nω, 6) at ``p`` (m, ship frame), zero where the multibody grid does not reach.

    ``alone`` caches the AUH alone's load per (depth, heading).
    """
    w_near = db.blend_weight(float(p[0]), float(p[1]))
    omegas = drift_omegas(db)
    out = np.zeros((len(heads), len(omegas), 6))
    if w_near <= 0.0:
        return out
    for ih, h in enumerate(heads):
        key = (round(float(p[2]), 9), float(h))
        if key not in alone:
            alone[key] = auh_drift(db, tuple(p), omegas, float(h), damping=damping, model="alone", drift=dm).earth
        near = auh_drift(db, tuple(p), omegas, float(h), damping=damping, model="near", drift=dm).earth
        out[ih] = w_near * (near - alone[key])
    out[..., 5] = 0.0  # a body of revolution has no moment about its own axis
    return out


def decay_squared(db: HydroDatabase, omegas: np.ndarray, z: float) -> np.ndarray:
    """f(z)² of each frequency's wave (deep or finite water)."""
    w = db.cfg.water
    return np.array([float(depth_factor(wavenumber(float(om), w.depth_m, w.g_m_s2), z, w.depth_m)) ** 2
                     for om in omegas])
