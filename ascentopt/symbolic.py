"""The one numeric/symbolic dispatch: the physics is written with CasADi operations and called
with floats, numpy arrays, CasADi numbers (DM) or symbols (SX/MX) alike."""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

#: every CasADi matrix type, numeric (DM) or symbolic (SX, MX)
CASADI_TYPES = (ca.SX, ca.MX, ca.DM)

#: what the physics takes and gives: a float, a numpy array or a CasADi DM, SX or MX. Typed
#: ``Any`` on purpose: CasADi ships no type stubs, and which it is is decided by value at run time
Numeric = Any


def is_symbolic(*values: Numeric) -> bool:
    """True when any of ``values`` is a CasADi symbol or expression (SX or MX)."""
    return any(isinstance(value, (ca.SX, ca.MX)) for value in values)


def as_column(value: Numeric, length: int = 3) -> Numeric:
    """``value`` as a ``length`` x 1 CasADi column: a CasADi column or row, a list or tuple (possibly
    of symbols) or a numpy array. Symbols pass through; numbers become a DM."""
    if isinstance(value, CASADI_TYPES):
        if value.shape == (1, length):
            value = value.T
        if value.shape != (length, 1):
            raise ValueError(f"expected a {length}-vector, got shape {value.shape}")
        return value
    if isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.dtype == object):
        items = list(np.ravel(np.asarray(value, dtype=object))) if isinstance(value, np.ndarray) else list(value)
        if any(isinstance(item, CASADI_TYPES) for item in items):
            if len(items) != length:
                raise ValueError(f"expected a {length}-vector, got {len(items)} entries")
            return ca.vertcat(*items)
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.size != length:
        raise ValueError(f"expected a {length}-vector, got {array.size} entries")
    return ca.DM(array)


def as_matrix3(value: Numeric) -> Numeric:
    """A 3x3 matrix as CasADi: symbols pass through, numbers become a DM."""
    if isinstance(value, CASADI_TYPES):
        return value
    return ca.DM(np.asarray(value, dtype=float).reshape(3, 3))


def as_scalar(value: Numeric) -> Numeric:
    """A numeric 1x1 result as a Python float; symbolic expressions unchanged."""
    return float(value) if isinstance(value, ca.DM) else value


def as_casadi(value: Numeric, rows: int, cols: int = 1) -> Numeric:
    """``value`` as CasADi: any CasADi value passes through as it is (a symbolic matrix of several
    columns included); numbers become a ``rows`` x ``cols`` DM."""
    if isinstance(value, CASADI_TYPES):
        return value
    return ca.DM(np.asarray(value, dtype=float).reshape(rows, cols))
