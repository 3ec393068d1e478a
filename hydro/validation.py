"""Validation shared by every configuration: a number within its allowed range, a mapping with known keys only.

Errors name the field, the value and the allowed range (or the allowed keys), so that a user's YAML can be mended
from the message alone.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any


def check_range(name: str, value: float, lo: float = -math.inf, hi: float = math.inf,
                *, lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as float or raise ``ValueError`` naming the field, the value and the range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    bad_lo = v <= lo if lo_open else v < lo
    bad_hi = v >= hi if hi_open else v > hi
    if math.isnan(v) or bad_lo or bad_hi:
        lb = "(" if lo_open else "["
        hb = ")" if hi_open else "]"
        raise ValueError(f"{name} = {v:g} is outside the allowed range {lb}{lo:g}, {hi:g}{hb}")
    return v


def from_mapping(cls: type, data: dict[str, Any] | None, where: str) -> Any:
    """Build dataclass ``cls`` from a mapping, rejecting unknown keys by name."""
    data = dict(data or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; allowed keys are {sorted(known)}")
    return cls(**data)
