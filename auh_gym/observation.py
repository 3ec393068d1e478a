"""The observation, specified once: each block's name, place, frame, unit and bounds.

This one table drives the step kernel's writes (its index constants), the observation space's bounds
(:func:`bounds`), the table in the environments' documentation (:func:`table`) and the indices the navigation
filter reads (:mod:`agents.navigation`). The vector is the base blocks, then the last action (``n_act`` values),
then, with ``privileged: true``, the true state's blocks.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Block(NamedTuple):
    """A contiguous block of the observation vector."""

    name: str
    size: int
    what: str
    frame: str
    unit: str
    lo: float
    hi: float


AGE_MAX_S = 1e4
"""The bound of a sample's age (s): the age a sensor that has given nothing yet, or is off, reports."""

BASE = (
    Block("target", 3, "station − last USBL fix, turned by the compass heading", "AUH heading (x fwd, y port, z up)",
          "float (m)", -200.0, 200.0),
    Block("fix_age", 1, "age of that fix (time since its ping)", "—", "float (s)", 0.0, AGE_MAX_S),
    Block("depth", 1, "depth of the CG (depth sensor)", "—", "float (m, positive down)", -10.0, 1000.0),
    Block("heading", 2, "cos, sin of the compass heading", "ship frame (yaw from the ship's x axis)", "float (—)",
          -1.0, 1.0),
    Block("dvl", 3, "DVL velocity u, v, w relative to what it locks on (its mode)", "AUH body", "float (m/s)",
          -20.0, 20.0),
    Block("dvl_mode", 3, "DVL mode of that sample, one-hot: bottom, water, hull track (all 0: none yet)", "—",
          "float (0/1)", 0.0, 1.0),
    Block("attitude", 2, "IMU roll, pitch", "ZYX Euler, ship frame", "float (rad)", -math.pi, math.pi),
    Block("rates", 3, "IMU rates p, q, r", "AUH body", "float (rad/s)", -50.0, 50.0),
    Block("engine", 1, "buoyancy-engine volume / its limit (the vehicle's own state)", "—", "float (—)", -1.0, 1.0),
    Block("ship_attitude", 2, "ship MRU: the ship's roll, pitch (last sample received)", "ship's mean frame",
          "float (rad)", -math.pi, math.pi),
    Block("ship_rates", 3, "ship MRU: the ship's rates p, q, r", "ship's mean frame", "float (rad/s)", -50.0, 50.0),
    Block("station_heave", 1, "ship MRU: the station point's heave", "ship's mean frame (z up)", "float (m)",
          -20.0, 20.0),
    Block("station_velocity", 3, "ship MRU: the station point's velocity", "ship's mean frame", "float (m/s)",
          -20.0, 20.0),
    Block("station_acceleration", 3, "ship MRU: the station point's acceleration", "ship's mean frame",
          "float (m/s²)", -100.0, 100.0),
    Block("ship_age", 1, "age of that ship sample (the bound: none, or the sensor is off)", "—", "float (s)",
          0.0, AGE_MAX_S),
    Block("ship_link", 1, "link of that sample: 1 optical, 0 acoustic (or none)", "—", "float (0/1)", 0.0, 1.0),
)
"""What the sensors give (and the engine's own state), in this order."""
LAST_ACTION = Block("last_action", 0, "last action", "—", "float (—)", -1.0, 1.0)
"""The previous action, ``n_act`` values (its size is the action space's)."""
PRIVILEGED = (
    Block("true_position", 3, "*privileged*: true CG − moving station point", "ship frame", "float (m)", -200.0, 200.0),
    Block("true_velocity", 3, "*privileged*: true velocity relative to the station point", "ship frame",
          "float (m/s)", -20.0, 20.0),
    Block("true_attitude", 3, "*privileged*: true roll, pitch, yaw", "ZYX Euler, ship frame", "float (rad)",
          -math.pi, math.pi),
    Block("true_body_velocity", 6, "*privileged*: true body velocities u v w p q r", "AUH body",
          "float (m/s, rad/s)", -50.0, 50.0),
    Block("true_ship_motion", 8, "*privileged*: the ship's true roll, pitch, rates p, q, r, and the station point's "
          "acceleration now", "ship's mean frame", "float (rad, rad/s, m/s²)", -100.0, 100.0),
)
"""The true state, after the last action (research only)."""


def _starts(blocks: tuple[Block, ...]) -> dict[str, int]:
    out, i = {}, 0
    for b in blocks:
        out[b.name] = i
        i += b.size
    return out


START = _starts(BASE)
"""Index of each base block's first value."""
PRIVILEGED_START = _starts(PRIVILEGED)
"""Offset of each privileged block from the privileged part's start (``N_BASE_OBS + n_act``)."""
N_BASE_OBS = sum(b.size for b in BASE)
N_PRIV_OBS = sum(b.size for b in PRIVILEGED)

# the indices the kernel writes and the navigation filter reads (numba takes them as constants)
O_TARGET, O_AGE, O_DEPTH, O_HEADING = START["target"], START["fix_age"], START["depth"], START["heading"]
O_COS, O_SIN = O_HEADING, O_HEADING + 1
O_DVL, O_ROLL, O_RATES, O_ENGINE = START["dvl"], START["attitude"], START["rates"], START["engine"]
O_DVL_MODE = START["dvl_mode"]
O_PITCH = O_ROLL + 1
O_SHIP_ATT, O_SHIP_RATES, O_HEAVE = START["ship_attitude"], START["ship_rates"], START["station_heave"]
O_STATION_VEL, O_STATION_ACC = START["station_velocity"], START["station_acceleration"]
O_SHIP_AGE, O_SHIP_LINK = START["ship_age"], START["ship_link"]
P_POSITION, P_VELOCITY = PRIVILEGED_START["true_position"], PRIVILEGED_START["true_velocity"]
P_ATTITUDE, P_BODY_VELOCITY = PRIVILEGED_START["true_attitude"], PRIVILEGED_START["true_body_velocity"]
P_SHIP = PRIVILEGED_START["true_ship_motion"]

def bounds(n_act: int, privileged: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the observation, float32-exact (a clipped value lies inside the float32 Box)."""
    blocks = [*BASE, LAST_ACTION._replace(size=n_act), *(PRIVILEGED if privileged else ())]
    lo = np.concatenate([np.full(b.size, b.lo) for b in blocks])
    hi = np.concatenate([np.full(b.size, b.hi) for b in blocks])
    return lo.astype(np.float32).astype(np.float64), hi.astype(np.float32).astype(np.float64)


def _num(v: float) -> str:
    if v == math.pi:
        return "π"
    if abs(v) >= 1e4:
        mantissa, exponent = f"{v:.0e}".split("e")
        return f"{mantissa}e{int(exponent)}".replace("-", "−")
    return f"{v:g}".replace("-", "−")


def _span(b: Block) -> str:
    return f"±{_num(b.hi)}" if b.lo == -b.hi else f"{_num(b.lo)} … {_num(b.hi)}"


def _rows(blocks: tuple[Block, ...], prefix: str) -> list[str]:
    out, i = [], 0
    for b in blocks:
        num = f"{prefix}{i}" if b.size == 1 else f"{prefix}{i}-{i + b.size - 1}"
        out.append(f"| {num} | {b.what} | {b.frame} | {b.unit} | {_span(b)} |")
        i += b.size
    return out


def table() -> str:
    """The observation as the Markdown table of the environments' documentation."""
    last = f"| {N_BASE_OBS}… | {LAST_ACTION.what} | {LAST_ACTION.frame} | {LAST_ACTION.unit} | {_span(LAST_ACTION)} |"
    return "\n".join(["| Num | Observation | Frame | Type (Unit) | Bounds |",
                      "|-----|-------------|-------|-------------|--------|",
                      *_rows(BASE, ""), last, *_rows(PRIVILEGED, "+")])
