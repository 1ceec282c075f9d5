"""Constants of the shipped table, the model protocol and the numeric/symbolic plumbing
every aerodynamic model shares."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Protocol

import casadi
import numpy as np

from ...errors import ModelError
from ...symbolic import Numeric, is_symbolic

GENERIC_TABLE_NAME = "generic_slender_launcher"
#: Geometry the shipped table was computed for (see ``generic_slender_launcher.md``).
GENERIC_DIAMETER = 1.2            # m
GENERIC_LENGTH = 18.0             # m
GENERIC_REFERENCE_AREA = math.pi * GENERIC_DIAMETER ** 2 / 4.0   # m^2, base/cross-section
GENERIC_REFERENCE_LENGTH = GENERIC_DIAMETER                        # m, C_m per diameter
#: The shipped C_m is about the nose tip.
GENERIC_MOMENT_REFERENCE_STATION = 0.0                             # m from the nose

#: Columns of an aerodynamic table CSV, in order.
CSV_COLUMNS = ("mach", "alpha_deg", "axial_power_on", "axial_power_off", "normal",
               "pitching_moment")

#: Largest last angle of attack accepted in a table (the continuation beyond the table
#: needs room below 90 deg).
_MAX_TABLE_ALPHA = math.radians(60.0)
#: Largest padding step beyond the last tabulated angle of attack.
_MAX_ALPHA_PAD_STEP = math.radians(10.0)



class AerodynamicModel(Protocol):
    """What the dynamics needs from an aerodynamic model."""

    reference_area: float
    reference_length: float

    def coefficients(self, mach: Numeric, total_alpha: Numeric,
                     thrusting: Numeric = True) -> tuple[Numeric, Numeric, Numeric]:
        """Return ``(C_A, C_N, C_m)`` (body axes, see the module docstring)."""



def _apply_elementwise(expression: Callable[..., tuple[Numeric, ...]], *args: Numeric) -> tuple[Numeric, ...]:
    """Evaluate ``expression(*args)`` (CasADi operations, returns a tuple) elementwise.

    Symbolic arguments go straight through. Numeric arguments are broadcast with numpy,
    evaluated as DM column vectors and returned as floats (all scalars) or numpy arrays
    of the broadcast shape.
    """
    if is_symbolic(*args):
        return expression(*args)
    arrays = np.broadcast_arrays(*[np.asarray(casadi.DM(a).full() if isinstance(a, casadi.DM)
                                              else a, dtype=float) for a in args])
    shape = arrays[0].shape
    if all(a.size == 1 for a in arrays) and shape in ((), (1,), (1, 1)):
        results = expression(*[float(a.reshape(-1)[0]) for a in arrays])
        return tuple(float(casadi.DM(r)) for r in results) if shape == () else tuple(
            np.full(shape, float(casadi.DM(r))) for r in results)
    columns = [casadi.DM(a.reshape(-1)) for a in arrays]
    results = expression(*columns)
    size = arrays[0].size
    return tuple(np.broadcast_to(np.asarray(casadi.DM(r).full(), dtype=float).reshape(-1), (size,))
                 .reshape(shape).copy() for r in results)


def _call_function_elementwise(function: casadi.Function, *args: Numeric) -> tuple[Numeric, ...]:
    """Call a scalar-in/scalar-out ``casadi.Function`` elementwise (numeric or symbolic)."""
    if is_symbolic(*args):
        matrices = [a if isinstance(a, (casadi.SX, casadi.MX))
                    else casadi.DM(np.asarray(a, dtype=float)) for a in args]
        sizes = [a.numel() for a in matrices]
        count = max(sizes)
        if count == 1:
            return tuple(function(*matrices))
        shape = next(a.shape for a in matrices if a.numel() == count)
        rows = []
        for arg, size in zip(matrices, sizes):
            if size == 1:
                rows.append(casadi.repmat(arg, 1, count))
            elif size == count:
                rows.append(casadi.reshape(arg, 1, count))
            else:
                raise ModelError(f"cannot broadcast arguments of sizes {sizes}")
        results = function.map(count)(*rows)
        return tuple(casadi.reshape(r, shape[0], shape[1]) for r in results)
    arrays = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in args])
    shape = arrays[0].shape
    if arrays[0].size == 1:
        results = function(*[float(a.reshape(-1)[0]) for a in arrays])
        values = [float(r) for r in results]
        return tuple(values) if shape == () else tuple(np.full(shape, v) for v in values)
    count = arrays[0].size
    results = function.map(count)(*[a.reshape(1, -1) for a in arrays])
    return tuple(np.asarray(r.full(), dtype=float).reshape(shape) for r in results)


def _show(value: Any) -> str:
    """A parameter value for an error message (plain numbers without numpy's repr)."""
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        return f"{float(value):g}"
    return repr(value)


def _require_positive(name: str, value: Any, unit: str = "") -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name} = {_show(value)}: must be a number") from None
    if not math.isfinite(number) or number <= 0.0:
        raise ModelError(f"{name} = {_show(value)}{unit}: must be finite and > 0")
    return number


def _require_finite(name: str, value: Any, unit: str = "") -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name} = {_show(value)}: must be a number") from None
    if not math.isfinite(number):
        raise ModelError(f"{name} = {_show(value)}{unit}: must be finite")
    return number


def _select_axial(axial_on: Numeric, axial_off: Numeric, thrusting: Numeric) -> Numeric:
    """Power-on / power-off axial force; a number or symbol in [0, 1] blends linearly."""
    if isinstance(thrusting, (bool, np.bool_)):
        return axial_on if thrusting else axial_off
    if not is_symbolic(thrusting):
        fraction = float(thrusting)
        if not 0.0 <= fraction <= 1.0:
            raise ModelError(f"thrusting = {thrusting!r}: must be a bool or a number in [0, 1]")
    return thrusting * axial_on + (1 - thrusting) * axial_off
