"""Units accepted in mission files, converted to SI in this one place.

A mission-file key carries its unit as a suffix: ``altitude_km``, ``thrust_kN``, ``rate_deg_s``.
For each physical dimension the accepted suffixes and their factors to SI are listed below;
a field may be written in any unit of its dimension (``altitude_km = 300`` or ``altitude_m = 300000``).
"""

import math

from .constants import G0

#: dimension -> {suffix: factor to SI}
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "km": 1e3},
    "mass": {"kg": 1.0, "t": 1e3},
    "time": {"s": 1.0, "min": 60.0},
    "angle": {"deg": math.pi / 180.0, "rad": 1.0},
    "angular_rate": {"deg_s": math.pi / 180.0, "rad_s": 1.0},
    "force": {"N": 1.0, "kN": 1e3},
    "pressure": {"Pa": 1.0, "kPa": 1e3},
    "pressure_angle": {"Pa_rad": 1.0, "kPa_deg": 1e3 * math.pi / 180.0, "Pa_deg": math.pi / 180.0},
    "acceleration": {"m_s2": 1.0, "g": G0},
    "speed": {"m_s": 1.0, "km_s": 1e3},
    "area": {"m2": 1.0},
    "density": {"kg_m3": 1.0},
    "gravitational_parameter": {"m3_s2": 1.0, "km3_s2": 1e9},
    "inertia": {"kg_m2": 1.0},
    "dimensionless": {"": 1.0},
}

#: SI unit names, for messages
SI_NAME = {
    "length": "m", "mass": "kg", "time": "s", "angle": "rad", "angular_rate": "rad/s",
    "force": "N", "pressure": "Pa", "pressure_angle": "Pa rad", "acceleration": "m/s^2",
    "speed": "m/s", "area": "m^2", "density": "kg/m^3", "gravitational_parameter": "m^3/s^2",
    "inertia": "kg m^2", "dimensionless": "",
}


def key_for(name: str, suffix: str) -> str:
    """Mission-file key of a quantity ``name`` written in unit ``suffix`` (``altitude`` + ``km``)."""
    return f"{name}_{suffix}" if suffix else name


def to_si(value: float, dimension: str, suffix: str) -> float:
    return value * UNITS[dimension][suffix]


#: what a quantity of each dimension is, for messages ("max_yaw_rate is an angular rate")
DIMENSION_WORDS = {
    "length": "a length", "mass": "a mass", "time": "a time", "angle": "an angle",
    "angular_rate": "an angular rate", "force": "a force", "pressure": "a pressure",
    "pressure_angle": "a pressure times an angle", "acceleration": "an acceleration",
    "speed": "a speed", "area": "an area", "density": "a density",
    "gravitational_parameter": "a gravitational parameter", "inertia": "a moment of inertia",
    "dimensionless": "dimensionless",
}

#: every unit suffix, longest first (``deg_s`` before ``s``), with the dimensions that use it
_SUFFIXES: list[tuple[str, tuple[str, ...]]] = sorted(
    ((s, tuple(d for d in UNITS if s in UNITS[d])) for s in {s for u in UNITS.values() for s in u if s}),
    key=lambda item: -len(item[0]))


def split_unit(key: str) -> tuple[str, str, tuple[str, ...]]:
    """(name, unit suffix, dimensions of that suffix) of a mission-file key: ``max_yaw_rate_deg``
    gives ``("max_yaw_rate", "deg", ("angle",))``; a key without a unit suffix gives ``(key, "", ())``.
    The longest suffix wins, so ``rate_deg_s`` is a rate in ``deg_s``, not a time in ``s``."""
    for suffix, dimensions in _SUFFIXES:
        if key.endswith("_" + suffix) and len(key) > len(suffix) + 1:
            return key[: -len(suffix) - 1], suffix, dimensions
    return key, "", ()


def spellings(name: str, dimension: str) -> list[str]:
    """Every key that writes quantity ``name`` of ``dimension`` (``altitude_m``, ``altitude_km``)."""
    return [key_for(name, s) for s in UNITS[dimension]]
