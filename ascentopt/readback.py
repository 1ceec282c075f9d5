"""Reading back the files ascentopt wrote (result.json, attitude_history.json, trajectory.csv) with
the same care as a mission file: every field is checked for its type, finiteness and range, and a
bad one raises :class:`ResultFileError` naming the key path and the rule, e.g.
``payload_kg: must be a number, got a string 'abc'``. A file edited by hand, cut short or written
by another program is refused in one line, never flown.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np

_MISSING = object()

#: longest excerpt of a bad value quoted in a message
EXCERPT = 40


class ResultFileError(ValueError):
    """A result file breaks a rule: ``path`` is the key path (``phases[2].time_s``, ``row 41``) or
    ``""`` for the whole file, ``rule`` the rule in words."""

    def __init__(self, path: str, rule: str):
        self.path = path
        self.rule = rule
        super().__init__(f"{path}: {rule}" if path else rule)


def excerpt(value: Any) -> str:
    """``repr(value)`` cut to :data:`EXCERPT` characters."""
    text = repr(value)
    return text if len(text) <= EXCERPT else text[: EXCERPT - 3] + "..."


def describe(value: Any) -> str:
    """What ``value`` is, for messages: ``a string 'abc'``, ``an array``, ``null``, ``NaN``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return "NaN" if isinstance(value, float) and math.isnan(value) else f"the number {excerpt(value)}"
    if isinstance(value, str):
        return f"a string {excerpt(value)}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return type(value).__name__


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def load_json(path: str | Path) -> Any:
    """The JSON value in ``path``; :class:`ResultFileError` for a file that is not readable JSON."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ResultFileError("", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ResultFileError("", f"cannot be read ({exc.strerror or exc})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ResultFileError("", f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno}; "
                                  f"cut short?)") from None
    except RecursionError:
        raise ResultFileError("", "nested too deep to be a file of ascentopt") from None


def number(value: Any, path: str, *, minimum: float | None = None, maximum: float | None = None,
           positive: bool = False, null: bool = False) -> float:
    """``value`` as a finite float within the bounds; ``null``: a JSON null reads as NaN (what a
    non-finite number is written as)."""
    if value is None and null:
        return math.nan
    if not is_number(value):
        raise ResultFileError(path, f"must be a number, got {describe(value)}")
    try:
        x = float(value)
    except OverflowError:
        raise ResultFileError(path, f"must be a finite number, got an integer of {len(str(value))} digits") from None
    if not math.isfinite(x):
        raise ResultFileError(path, f"must be a finite number, got {x}")
    if positive and not x > 0:
        raise ResultFileError(path, f"must be positive, got {x:g}")
    if minimum is not None and x < minimum:
        raise ResultFileError(path, f"must be at least {minimum:g}, got {x:g}")
    if maximum is not None and x > maximum:
        raise ResultFileError(path, f"must be at most {maximum:g}, got {x:g}")
    return x


def array(value: Any, path: str, *, ndim: int | None = None, rows: int | None = None,
          null: bool = False, min_length: int = 0) -> np.ndarray:
    """``value`` (nested JSON arrays of numbers) as a float array: rectangular, of ``ndim``
    dimensions (and ``rows`` rows when 2-D), every entry a finite number, or null read as NaN
    when ``null``."""
    if not isinstance(value, list):
        raise ResultFileError(path, f"must be an array of numbers, got {describe(value)}")
    flat: list = []
    try:
        shape = _shape(value, path, flat)
    except RecursionError:
        raise ResultFileError(path, "is nested too deep to be an array of ascentopt") from None
    if ndim is not None and len(shape) != ndim:
        raise ResultFileError(path, f"must be a {ndim}-dimensional array, got {len(shape)} dimensions")
    if rows is not None and shape[0] != rows:
        raise ResultFileError(path, f"must have {rows} rows, got {shape[0]}")
    if shape[-1] < min_length:
        raise ResultFileError(path, f"must have at least {min_length} entries, got {shape[-1]}")
    for k, item in enumerate(flat):
        if item is None and null:
            continue
        if not is_number(item) or not math.isfinite(float(item)):
            raise ResultFileError(f"{path}{_index(shape, k)}", f"must be a {'' if null else 'finite '}number, "
                                                             f"got {describe(item)}")
    return np.asarray([math.nan if v is None else float(v) for v in flat], dtype=float).reshape(shape)


def _shape(value: list, path: str, flat: list) -> tuple[int, ...]:
    """Shape of a rectangular nest of lists (its leaves appended to ``flat``)."""
    if not value or not isinstance(value[0], list):
        for k, item in enumerate(value):
            if isinstance(item, (list, dict)):
                raise ResultFileError(f"{path}[{k}]", f"must be a number, got {describe(item)}")
        flat.extend(value)
        return (len(value),)
    inner = None
    for k, item in enumerate(value):
        if not isinstance(item, list):
            raise ResultFileError(f"{path}[{k}]", f"must be an array (the array is not rectangular), "
                                                 f"got {describe(item)}")
        shape = _shape(item, f"{path}[{k}]", flat)
        if inner is not None and shape != inner:
            raise ResultFileError(f"{path}[{k}]", f"has shape {shape}, the rows before it {inner} "
                                                 "(not rectangular)")
        inner = shape
    assert inner is not None
    return (len(value), *inner)


def _index(shape: tuple[int, ...], flat_index: int) -> str:
    return "".join(f"[{i}]" for i in np.unravel_index(flat_index, shape))


class Fields:
    """A JSON object at key path ``path`` whose fields are read with validation."""

    def __init__(self, data: Any, path: str = ""):
        if not isinstance(data, dict):
            raise ResultFileError(path, f"must be a table (JSON object), got {describe(data)}")
        self.data = data
        self.path = path

    def child(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def get(self, key: str, default: Any = _MISSING) -> Any:
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise ResultFileError(self.child(key), "is missing")
        return default

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.get(key, default)
        if not isinstance(value, bool):
            raise ResultFileError(self.child(key), f"must be true or false, got {describe(value)}")
        return value

    def string(self, key: str, default: Any = _MISSING, *, null: bool = False, max_length: int = 100_000) -> Any:
        value = self.get(key, default)
        if value is None and null:
            return None
        if not isinstance(value, str):
            raise ResultFileError(self.child(key), f"must be a string, got {describe(value)}")
        if len(value) > max_length:
            raise ResultFileError(self.child(key), f"is {len(value)} characters long, more than {max_length}")
        return value

    def number(self, key: str, default: Any = _MISSING, *, optional: bool = False, **rules) -> Any:
        """A finite number (see :func:`number`); ``optional``: a null (or a missing key with
        ``default=None``) reads as None."""
        value = self.get(key, default)
        if value is None and optional:
            return None
        return number(value, self.child(key), **rules)

    def integer(self, key: str, default: Any = _MISSING, *, minimum: int | None = None, optional: bool = False) -> Any:
        value = self.get(key, default)
        if value is None and optional:
            return None
        if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
            value = int(value)
        if not isinstance(value, int) or isinstance(value, bool):
            raise ResultFileError(self.child(key), f"must be an integer, got {describe(value)}")
        if minimum is not None and value < minimum:
            raise ResultFileError(self.child(key), f"must be at least {minimum}, got {value}")
        return value

    def array(self, key: str, default: Any = _MISSING, *, optional: bool = False, **rules) -> Any:
        value = self.get(key, default)
        if value is None and optional:
            return None
        return array(value, self.child(key), **rules)

    @overload
    def table(self, key: str, *, optional: Literal[False] = False) -> Fields: ...

    @overload
    def table(self, key: str, *, optional: Literal[True]) -> Fields | None: ...

    def table(self, key: str, *, optional: bool = False) -> Fields | None:
        value = self.get(key, None if optional else _MISSING)
        if value is None and optional:
            return None
        return Fields(value, self.child(key))

    def tables(self, key: str, *, min_count: int = 0) -> list[Fields]:
        value = self.get(key)
        if not isinstance(value, list):
            raise ResultFileError(self.child(key), f"must be an array of tables, got {describe(value)}")
        if len(value) < min_count:
            raise ResultFileError(self.child(key), f"must hold at least {min_count}, got {len(value)}")
        return [Fields(item, f"{self.child(key)}[{k}]") for k, item in enumerate(value)]

    def items(self) -> Iterable[tuple[str, Any]]:
        return self.data.items()
