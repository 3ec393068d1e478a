"""Capytaine's conventions, converted to ours in one place.

Capytaine (3.x): time dependence x(t) = Re(X e^{-iωt}), z up, free surface at z = 0, radians, DOF names
``Surge`` … ``Yaw`` (``body__Surge`` in a multibody), the body's coordinates in its own global frame.

Ours: x(t) = Re(X e^{+iωt}) (the seakeeping and WecOptTool convention), the ship frame ``_s`` (origin at
the ship's CG on the waterline, x forward, z up — the same axes as Capytaine's global frame, so no
rotation is needed), DOFs in the order of :data:`hydro.constants.DOF_NAMES`. A regular wave travelling
toward heading β has, at point (x, y), the elevation η = Re(a e^{i(ωt − k(x cos β + y sin β))}).

Added mass and damping are real and convention-free; every complex amplitude (forces, potentials,
wave amplitudes, motions) is conjugated.
"""

from __future__ import annotations

import numpy as np

from hydro.constants import DOF_NAMES

CAPYTAINE_DOF_NAMES: tuple[str, ...] = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


def capytaine_dof_name(dof: str, body: str | None = None) -> str:
    """Capytaine's name for one of our DOFs, prefixed with ``body__`` inside a multibody."""
    try:
        name = CAPYTAINE_DOF_NAMES[DOF_NAMES.index(dof)]
    except ValueError:
        raise ValueError(f"dof = {dof!r} is not a DOF name; allowed: {list(DOF_NAMES)}") from None
    return name if body is None else f"{body}__{name}"


def from_capytaine(amplitude: np.ndarray | complex) -> np.ndarray:
    """Convert complex amplitudes from Capytaine's e^{-iωt} convention to ours (e^{+iωt}).

    The ship is meshed at the ship frame's origin, so Capytaine's global axes are the ship frame's
    (z up in both): only the time convention differs, and x(t) = Re(X e^{-iωt}) = Re(conj(X) e^{+iωt}).

    Parameters
    ----------
    amplitude : array_like of complex
        Complex amplitudes as Capytaine returns them (any shape). Not modified.

    Returns
    -------
    numpy.ndarray of complex
        The same amplitudes in our convention (the complex conjugate), a new array.
    """
    return np.conj(np.asarray(amplitude, dtype=complex))


def to_capytaine(amplitude: np.ndarray | complex) -> np.ndarray:
    """Inverse of :func:`from_capytaine` (conjugation is its own inverse)."""
    return np.conj(np.asarray(amplitude, dtype=complex))


def incident_phase(k: float, heading: np.ndarray | float, x_s: np.ndarray | float, y_s: np.ndarray | float
                   ) -> np.ndarray:
    """Incident-wave phase factor e^{−ik(x cos β + y sin β)} in our convention.

    Parameters
    ----------
    k : float
        Wavenumber k in rad/m.
    heading : float or array_like
        Wave heading(s) β in rad (direction the waves travel toward); broadcast against the positions.
    x_s, y_s : array_like
        Horizontal position(s) in the ship frame in m.
    """
    return np.exp(-1j * k * (np.asarray(x_s) * np.cos(heading) + np.asarray(y_s) * np.sin(heading)))
