"""Reading nested mission-file tables with validation that names the key path and the rule.

The reader tracks which keys were read, so that :meth:`Table.finish` can reject unknown keys
(with a spelling suggestion). All numbers pass through :meth:`Table.quantity`, which converts the
unit suffix to SI (see :mod:`ascentopt.units`) and checks bounds.
"""

from __future__ import annotations

import difflib
import math
from typing import Any, Iterable

from ..errors import ProblemError
from ..units import SI_NAME, UNITS, key_for, to_si

_MISSING = object()


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return type(value).__name__


def format_quantity(value_si: float, dimension: str, suffix: str) -> str:
    """Value in the unit the user wrote, for messages (``9000 kg``)."""
    shown = value_si / UNITS[dimension][suffix]
    unit = suffix.replace("_", "/") if suffix else ""
    return f"{shown:g} {unit}".strip()


class Table:
    """A mission-file table at ``path`` whose keys are consumed as they are read."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, dict):
            raise ProblemError(path, f"must be a table, got {_type_name(data)}")
        self.data = data
        self.path = path
        self._used: set[str] = set()

    def child_path(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def has_quantity(self, name: str, dimension: str) -> bool:
        return any(key_for(name, s) in self.data for s in UNITS[dimension])

    def _misspelt_hint(self, key: str) -> str:
        close = difflib.get_close_matches(key, [k for k in self.data if k not in self._used], n=1, cutoff=0.7)
        return f'; found unknown key "{close[0]}"' if close else ""

    # -- plain values -------------------------------------------------------------------
    def _get(self, key: str, default: Any) -> Any:
        if key not in self.data:
            if default is _MISSING:
                raise ProblemError(self.child_path(key), "is required" + self._misspelt_hint(key))
            return default
        self._used.add(key)
        return self.data[key]

    def string(self, key: str, default: Any = _MISSING, choices: Iterable[str] | None = None) -> Any:
        value = self._get(key, default)
        if value is default and key not in self.data:
            return value
        if not isinstance(value, str):
            raise ProblemError(self.child_path(key), f"must be a string, got {_type_name(value)}")
        if choices is not None and value not in choices:
            listed = ", ".join(f'"{c}"' for c in choices)
            raise ProblemError(self.child_path(key), f'"{value}" is not one of {listed}')
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> Any:
        value = self._get(key, default)
        if key in self.data and not isinstance(value, bool):
            raise ProblemError(self.child_path(key), f"must be true or false, got {_type_name(value)}")
        return value

    def integer(self, key: str, default: Any = _MISSING, minimum: int | None = None,
                maximum: int | None = None) -> Any:
        value = self._get(key, default)
        if key not in self.data:
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise ProblemError(self.child_path(key), f"must be an integer, got {_type_name(value)}")
        if minimum is not None and value < minimum:
            raise ProblemError(self.child_path(key), f"must be at least {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise ProblemError(self.child_path(key), f"must be at most {maximum}, got {value}")
        return value

    def string_list(self, key: str, default: Any = _MISSING) -> Any:
        value = self._get(key, default)
        if key not in self.data:
            return value
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ProblemError(self.child_path(key), "must be an array of strings")
        return tuple(value)

    # -- quantities with units ----------------------------------------------------------
    def quantity(self, name: str, dimension: str, default: Any = _MISSING, *,
                 minimum: float | None = None, maximum: float | None = None,
                 positive: bool = False, exclusive_minimum: bool = False) -> Any:
        """Read ``name_<unit>`` in any accepted unit of ``dimension`` and return it in SI.

        Bounds are SI values. ``positive`` means > 0. A missing key returns ``default``
        (already SI) or raises "is required".
        """
        present = [s for s in UNITS[dimension] if key_for(name, s) in self.data]
        if len(present) > 1:
            keys = " and ".join(key_for(name, s) for s in present)
            raise ProblemError(self.child_path(name), f"is given twice ({keys}); give one")
        if not present:
            if default is _MISSING:
                spellings = " or ".join(key_for(name, s) for s in UNITS[dimension])
                raise ProblemError(self.child_path(key_for(name, next(iter(UNITS[dimension])))),
                                   f"is required (write {spellings})" + self._misspelt_hint(name))
            return default
        suffix = present[0]
        key = key_for(name, suffix)
        self._used.add(key)
        raw = self.data[key]
        where = self.child_path(key)
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise ProblemError(where, f"must be a number, got {_type_name(raw)}")
        try:
            number = float(raw)
        except OverflowError:   # TOML integers have no size limit
            raise ProblemError(where, "must be a finite number, got an integer too large for a float") from None
        if not math.isfinite(number):
            raise ProblemError(where, f"must be a finite number, got {raw}")
        value = to_si(number, dimension, suffix)
        if not math.isfinite(value):
            raise ProblemError(where, f"must be a finite number, got {raw:g}, which overflows in SI units")
        if positive and not value > 0:
            raise ProblemError(where, f"must be positive, got {raw:g}")
        if minimum is not None and (value < minimum or (exclusive_minimum and value <= minimum)):
            op = "above" if exclusive_minimum else "at least"
            raise ProblemError(where, f"must be {op} {format_quantity(minimum, dimension, suffix)}, got {raw:g}")
        if maximum is not None and value > maximum:
            raise ProblemError(where, f"must be at most {format_quantity(maximum, dimension, suffix)}, got {raw:g}")
        return value

    def quantity_key(self, name: str, dimension: str) -> tuple[str, str]:
        """(key path, unit suffix) of a quantity that is present, for cross-field messages."""
        for s in UNITS[dimension]:
            if key_for(name, s) in self.data:
                return self.child_path(key_for(name, s)), s
        return self.child_path(key_for(name, next(iter(UNITS[dimension])))), next(iter(UNITS[dimension]))

    # -- nested tables ------------------------------------------------------------------
    def table(self, key: str, required: bool = True) -> "Table | None":
        if key not in self.data:
            if required:
                raise ProblemError(self.child_path(key), "is required (a table)" + self._misspelt_hint(key))
            return None
        self._used.add(key)
        return Table(self.data[key], self.child_path(key))

    def tables(self, key: str, required: bool = True, min_count: int = 0) -> list["Table"]:
        if key not in self.data:
            if required:
                raise ProblemError(self.child_path(key), "is required (an array of tables)")
            return []
        self._used.add(key)
        items = self.data[key]
        if not isinstance(items, list):
            raise ProblemError(self.child_path(key), f"must be an array of tables, got {_type_name(items)}")
        if len(items) < min_count:
            raise ProblemError(self.child_path(key), f"needs at least {min_count} {'entry' if min_count == 1 else 'entries'}, got {len(items)}")
        return [Table(item, f"{self.child_path(key)}[{i}]") for i, item in enumerate(items)]

    def finish(self) -> None:
        """Reject keys that were never read."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            key = unknown[0]
            close = difflib.get_close_matches(key, [k for k in self._used], n=1)
            hint = f' (did you mean "{close[0]}"?)' if close else ""
            raise ProblemError(self.child_path(key), f"unknown key{hint}")


def si_unit(dimension: str) -> str:
    return SI_NAME[dimension]
