"""Motion records by RAO superposition: the ship and the AUH in a synthesised sea.

Each component n of a :class:`hydro.sea.synthesis.SeaState` has the elevation Re(a_n e^{i(ω_n t + φ_n)}) at the
ship frame's origin; a body's motion is Re(RAO(ω_n, β_n) a_n e^{i(ω_n t + φ_n)}) summed over components,
with the RAO's phase referred to the same origin. This is the reference study's "time domain" (its
Figs. 9–10); the force-driven Cummins model (issue 3) is to reproduce it in linear conditions.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hydro.bem.database import HydroDatabase
from hydro.constants import wavenumber
from hydro.conventions import incident_phase
from hydro.freq.rao import ExtraDamping, auh_rao, ship_rao
from hydro.sea.synthesis import SeaState


def _superpose(raos: np.ndarray, sea: SeaState, t_s: np.ndarray) -> np.ndarray:
    """Σ_n Re(RAO_n a_n e^{i(ω_n t + φ_n)}) for RAOs (n, 6) → (len(t), 6)."""
    c = raos * (sea.amplitude * np.exp(1j * sea.phase))[:, None]  # (n, 6)
    return np.real(np.exp(1j * np.outer(t_s, sea.omega)) @ c)


def ship_motion_record(db: HydroDatabase, sea: SeaState, t_s: np.ndarray) -> np.ndarray:
    """Ship motion (len(t), 6): m for surge, sway, heave; rad for roll, pitch, yaw (about its CG)."""
    db.check_band(sea.omega)
    raos = np.array([ship_rao(db, float(w), float(h)) for w, h in zip(sea.omega, sea.heading, strict=True)])
    return _superpose(raos, sea, np.asarray(t_s, dtype=float))


def auh_motion_record(db: HydroDatabase, sea: SeaState, t_s: np.ndarray, pos_s: Sequence[float], *,
                      alone: bool = False, damping: ExtraDamping | None = None) -> np.ndarray:
    """AUH motion about its mean pose at ``pos_s`` (len(t), 6), m and rad, beside the moving ship."""
    db.check_band(sea.omega)
    out = []
    for w, h in zip(sea.omega, sea.heading, strict=True):
        k = wavenumber(float(w), db.cfg.water.depth_m, db.cfg.water.g_m_s2)
        # auh_rao's phase is relative to the incident wave at the AUH; refer it back to the origin
        r = auh_rao(db, pos_s, float(w), float(h), alone=alone, damping=damping)
        out.append(r * complex(incident_phase(k, float(h), pos_s[0], pos_s[1])))
    return _superpose(np.array(out), sea, np.asarray(t_s, dtype=float))
