"""Frames: the ship frame ``_s`` and the earth frame ``_n``.

Ship frame: x forward, y to port, z up, origin at the ship's CG on the waterline. Earth frame: NED
(x north, y east, z down).

The ship sits at (north0, east0) with its bow toward the compass heading ψ (rad, clockwise from north).
Its frame's axes in NED are x_s → (cos ψ, sin ψ, 0), y_s → (sin ψ, −cos ψ, 0), z_s → (0, 0, −1).
"""

from __future__ import annotations

import math

import numpy as np


def ship_to_earth(pos_s: np.ndarray, ship_heading: float, ship_origin_n: tuple[float, float] = (0.0, 0.0)
                  ) -> np.ndarray:
    """Points (…, 3) from the ship frame to NED (m)."""
    p = np.asarray(pos_s, dtype=float)
    c, s = math.cos(ship_heading), math.sin(ship_heading)
    north = ship_origin_n[0] + c * p[..., 0] + s * p[..., 1]
    east = ship_origin_n[1] + s * p[..., 0] - c * p[..., 1]
    return np.stack([north, east, -p[..., 2]], axis=-1)


def earth_to_ship(pos_n: np.ndarray, ship_heading: float, ship_origin_n: tuple[float, float] = (0.0, 0.0)
                  ) -> np.ndarray:
    """Points (…, 3) from NED to the ship frame (m); the inverse of :func:`ship_to_earth`."""
    p = np.asarray(pos_n, dtype=float)
    dn, de = p[..., 0] - ship_origin_n[0], p[..., 1] - ship_origin_n[1]
    c, s = math.cos(ship_heading), math.sin(ship_heading)
    return np.stack([c * dn + s * de, s * dn - c * de, -p[..., 2]], axis=-1)


def wave_heading_to_compass(heading_s: float, ship_heading: float) -> float:
    """Compass direction (rad, clockwise from north) the waves travel toward, from the ship-frame heading.

    A ship-frame direction (cos β, sin β) is (cos(ψ − β), sin(ψ − β)) in NED: χ = ψ − β.
    """
    return float(np.mod(ship_heading - heading_s, 2 * math.pi))


def compass_to_wave_heading(direction_n: float, ship_heading: float) -> float:
    """Ship-frame wave heading β (rad, from x toward port) of waves travelling toward compass direction χ."""
    return float(np.mod(ship_heading - direction_n, 2 * math.pi))
