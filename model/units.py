"""Unit strings used in the parameter files, and their factor to SI.

Only the units the THSA parameter files need; anything else is an error naming the unit.
"""
from __future__ import annotations

import math

TO_SI: dict[str, float] = {
    "-": 1.0,
    "kg": 1.0,
    "kg*m^2": 1.0,
    "m": 1.0,
    "mm": 1e-3,
    "um": 1e-6,
    "s": 1.0,
    "ms": 1e-3,
    "N": 1.0,
    "N*m": 1.0,
    "N/m": 1.0,
    "N*s/m": 1.0,
    "N*m/A": 1.0,
    "V*s/rad": 1.0,
    "N*m/rad": 1.0,
    "N*m/deg": 180.0 / math.pi,
    "N*m*s/rad": 1.0,
    "A": 1.0,
    "V": 1.0,
    "ohm": 1.0,
    "H": 1.0,
    "mH": 1e-3,
    "rad": 1.0,
    "deg": math.pi / 180.0,
    "rad/s": 1.0,
    "m/s": 1.0,
    "mm/s": 1e-3,
    "mm/s^2": 1e-3,
    "r/min": 2.0 * math.pi / 60.0,
    "Hz": 2.0 * math.pi,  # used for bandwidths: converted to rad/s
}


def to_si(value: float, unit: str) -> float:
    """Convert ``value`` expressed in ``unit`` to SI. Raises KeyError for an unknown unit."""
    return float(value) * TO_SI[unit]


def from_si(value: float, unit: str) -> float:
    return float(value) / TO_SI[unit]
