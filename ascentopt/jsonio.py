"""The one JSON sanitiser and writer of every file ascentopt writes.

JSON has no NaN or infinity: a non-finite float is written as ``null`` (what every JSON reader
parses), and a reader that expects a number reads ``null`` back as NaN. Files are written to a
temporary name beside the target and renamed, so a reader never sees half a file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .outputs import replacing


def jsonable(value: Any) -> Any:
    """``value`` in JSON types: numpy arrays and tuples as lists, numpy scalars as Python numbers,
    dict keys as strings, and a non-finite float (NaN, +-inf) as None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def dumps(value: Any, indent: int | None = 2) -> str:
    """Strict JSON text of :func:`jsonable` (``value``)."""
    return json.dumps(jsonable(value), indent=indent, allow_nan=False)


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename
    (:func:`ascentopt.outputs.replacing`)."""
    path = Path(path)
    with replacing(path) as temporary:
        temporary.write_text(text, encoding="utf-8", newline="")
    return path


def write_json(path: str | Path, value: Any, indent: int | None = 2) -> Path:
    """``value`` as strict JSON (:func:`dumps`) in ``path``, written atomically."""
    return write_text_atomic(path, dumps(value, indent) + "\n")
