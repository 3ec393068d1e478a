"""Shared by the time-domain tests: reading a free decay, and the roll natural frequency the database implies."""

import math

import numpy as np


def decay_period_and_ratio(t: np.ndarray, r: np.ndarray) -> tuple[float, float]:
    """Mean period (s) between down-crossings and the damping ratio from the first two peaks' log decrement."""
    down = np.nonzero((r[:-1] > 0) & (r[1:] <= 0))[0]
    crossings = t[down] + r[down] / (r[down] - r[down + 1]) * (t[1] - t[0])
    peaks = [r[i] for i in range(1, len(r) - 1) if r[i] > r[i - 1] and r[i] >= r[i + 1] and r[i] > 0]
    delta = math.log(peaks[0] / peaks[1])
    return float(np.mean(np.diff(crossings))), delta / math.sqrt(4 * math.pi**2 + delta**2)


def roll_natural_frequency(db, pos) -> float:  # type: ignore[no-untyped-def]
    """ωn = √(K44 / (I44 + A44(ωn))) of the AUH alone at ``pos``, by fixed point on the stored A44(ω)."""
    a44 = np.array([db.coefficients(pos, w, 0.0, model="alone").added_mass[3, 3] for w in db.omegas])
    inertia = db.ds["auh_mass_matrix"].values[3, 3]
    k44 = db.ds["auh_hydrostatic_stiffness"].values[3, 3]
    wn = math.sqrt(k44 / inertia)
    for _ in range(50):
        wn = math.sqrt(k44 / (inertia + np.interp(wn, db.omegas, a44)))
    return wn
