"""The fingerprint of a mission: a SHA-256 of what a mission file says, not how it is written.

A result records the fingerprint of the mission it was solved for, and ``ascentopt verify`` refuses
to judge it against another mission. The hash is taken over the parsed TOML data in a canonical
form: tables with sorted keys, every number as a float in SI (``altitude_km = 300`` and
``altitude_m = 300000.0`` hash alike; the unit suffixes are those of :mod:`ascentopt.units`), and
the content of an aerodynamic table file the mission names. Comments, whitespace, key order and
the spelling of a number do not change it; any value does (a default written out, e.g.
``max_iterations = 3000``, counts as a value).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from ..units import UNITS

#: unit suffixes, longest first (``deg_s`` before ``s``), with their factors to SI
_SUFFIXES = sorted(((suffix, factor) for units in UNITS.values() for suffix, factor in units.items() if suffix),
                   key=lambda item: -len(item[0]))


def mission_fingerprint(data: dict, source_file: str | None = None) -> str:
    """SHA-256 (hex) of the canonical form of a mission's parsed TOML ``data`` (see the module
    docstring); ``source_file`` locates an aerodynamic table given as a relative ``.csv`` path."""
    canonical = _canonical(data)
    table = _aero_table_file(data, source_file)
    if table is not None:
        canonical = {"mission": canonical, "aerodynamic table file": _file_digest(table)}
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), allow_nan=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _canonical(value: Any) -> Any:
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            name, factor = _quantity_key(str(key), item)
            if factor is None:
                out[name] = _canonical(item)
            elif isinstance(item, list):
                out[name] = [_number(v, factor) for v in item]
            else:
                out[name] = _number(item, factor)
        return out
    if isinstance(value, list):
        return [_canonical(item) for item in value]
    return _number(value, 1.0) if _is_number(value) else value


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _quantity_key(key: str, value: Any) -> tuple[str, float | None]:
    """(key without its unit suffix + " [SI]", factor) for a number under a unit-suffixed key,
    else (key, None)."""
    if isinstance(value, list) and value and all(_is_number(v) for v in value):
        name, factor = _quantity_key(key, value[0])
        return (name, None) if factor is None else (name, factor)
    if not _is_number(value):
        return key, None
    for suffix, factor in _SUFFIXES:
        if key.endswith("_" + suffix) and len(key) > len(suffix) + 1:
            return key[: -len(suffix) - 1] + " [SI]", factor
    return key, None


def _number(value: int | float, factor: float) -> Any:
    try:
        number = float(value) * factor
    except OverflowError:             # an integer beyond the range of floats: its digits
        return str(value)
    return number if math.isfinite(number) else repr(number)


def _aero_table_file(data: dict, source_file: str | None) -> Path | None:
    vehicle = data.get("vehicle")
    aero = vehicle.get("aerodynamics") if isinstance(vehicle, dict) else None
    name = aero.get("table") if isinstance(aero, dict) else None
    if not isinstance(name, str) or not name.endswith(".csv"):
        return None
    path = Path(name)
    if not path.is_absolute() and source_file:
        path = Path(source_file).parent / path
    return path


def _file_digest(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return f"unreadable: {path}"
