"""SmoothUS76: a C2 form of the U.S. Standard Atmosphere 1976 for the optimizer.

Cubic B-splines (``casadi.interpolant``) of log density, log pressure, kinetic temperature and
speed of sound of :func:`~.standard.us76`, with a knot on every kink of the standard, so the NLP,
the forward simulators and the 6-DOF see one differentiable atmosphere.
"""

from __future__ import annotations

import functools
import itertools
import math
from typing import Any

import casadi as ca
import numpy as np

from ..splines import call_spline
from .base import CASADI_TYPES, evaluate_elementwise
from .standard import US76_MAX_ALTITUDE, kink_altitudes, us76

__all__ = ["SmoothUS76", "smooth_us76_grid"]


def _grid_breakpoints() -> np.ndarray:
    """Geometric altitudes (m) where the fitting grid must have a knot: the kinks of us76() and
    the ends of the grid-spacing bands."""
    return np.unique(np.concatenate((kink_altitudes(), [150_000.0, 300_000.0])))


#: Target knot spacing between breakpoints, m, by altitude band: fine where the temperature
#: profile has kinks (below 150 km), coarse in the smooth thermosphere.
_GRID_SPACING = ((150_000.0, 250.0), (300_000.0, 1_000.0), (US76_MAX_ALTITUDE, 5_000.0))


def smooth_us76_grid() -> np.ndarray:
    """The geometric altitudes (m) SmoothUS76 is fitted on: -5 km to 1000 km, with a knot on
    every layer boundary; 250 m spacing to 150 km, 1 km to 300 km, 5 km to 1000 km."""
    return _smooth_us76_model()["grid"].copy()


def _build_grid() -> np.ndarray:
    breakpoints = _grid_breakpoints()
    pieces = []
    for start, stop in itertools.pairwise(breakpoints):
        spacing = next(step for top, step in _GRID_SPACING if stop <= top)
        intervals = max(1, math.ceil((stop - start) / spacing - 1e-9))
        pieces.append(np.linspace(start, stop, intervals + 1)[:-1])
    pieces.append([breakpoints[-1]])
    return np.concatenate(pieces)


#: the quantities SmoothUS76 interpolates, in the order of its one spline's outputs
_SMOOTH_US76_QUANTITIES = ("log_density", "log_pressure", "temperature", "speed_of_sound")


@functools.lru_cache(maxsize=1)
def _smooth_us76_model():
    """Build the CasADi functions of SmoothUS76 once (module-level cache): *one* four-output
    B-spline of all four quantities (``"spline"``, continued beyond the grid by
    :func:`_continued` with ``"ends"``), and a function per quantity. One spline gives all three
    air properties in one call (:meth:`SmoothUS76.air_properties`): CasADi differentiates a call
    direction by direction, so every call costs again in each Jacobian and Hessian evaluation."""
    grid = _build_grid()
    state = us76(grid)
    fitted = {
        "log_density": np.log(state.density),
        "log_pressure": np.log(state.pressure),
        "temperature": state.temperature,
        "speed_of_sound": state.speed_of_sound,
    }
    # CasADi layout: for each grid point the outputs in a row
    data = np.column_stack([fitted[name] for name in _SMOOTH_US76_QUANTITIES]).reshape(-1)
    spline = ca.interpolant("us76_bspline", "bspline", [grid], data)
    h = ca.SX.sym("altitude")
    slopes = ca.Function("slopes", [h], [ca.jacobian(spline(h), h)])
    inside = 1e-6   # m: evaluate the end slopes just inside the grid
    low, high = grid[0], grid[-1]
    high_slopes = np.asarray(slopes(high - inside), float).ravel()
    # Must keep decreasing above 1000 km whatever the end slope of the fit.
    high_slopes[0] = min(high_slopes[0], -1e-6)
    ends = {"low": low, "high": high,
            "low_values": np.asarray(spline(low), float).ravel(),
            "high_values": np.asarray(spline(high), float).ravel(),
            "low_slopes": np.asarray(slopes(low + inside), float).ravel(), "high_slopes": high_slopes}
    expressions = _continued(spline(h), h, ends)
    functions = {name: ca.Function(f"us76_{name}", [h], [expression])
                 for name, expression in zip(_SMOOTH_US76_QUANTITIES, expressions)}
    functions["spline"] = spline
    functions["ends"] = ends
    functions["grid"] = grid
    return functions


def _continued(values, h, ends) -> list:
    """The spline outputs ``values`` at altitude ``h``, continued linearly beyond the grid.
    casadi's B-spline is zero outside its grid, so continue it with the end values and slopes:
    C1 at the grid ends, finite and monotone for optimizer iterates beyond them."""
    low, high = ends["low"], ends["high"]
    return [ca.if_else(h > high, ends["high_values"][i] + ends["high_slopes"][i] * (h - high),
                       ca.if_else(h < low, ends["low_values"][i] + ends["low_slopes"][i] * (h - low),
                                  values[i]))
            for i in range(len(_SMOOTH_US76_QUANTITIES))]


def _call(function: ca.Function, altitude):
    """Call a scalar CasADi function elementwise on any altitude type (see
    :func:`~.base.evaluate_elementwise`)."""
    def elementwise(h):
        if h.numel() == 1:
            return function(h)
        # A function of a scalar maps over the columns of a row argument.
        row = function(ca.reshape(h, 1, h.numel()))
        return ca.reshape(row, h.shape[0], h.shape[1])
    if isinstance(altitude, CASADI_TYPES):
        return elementwise(altitude)
    # evaluate_elementwise hands over a float or a DM column; both become DM.
    return evaluate_elementwise(lambda h: elementwise(ca.DM(h)), altitude)


def _exp(value):
    """exp() that keeps the type: CasADi, numpy array or float."""
    if isinstance(value, CASADI_TYPES):
        return ca.exp(value)
    if isinstance(value, np.ndarray):
        return np.exp(value)
    return math.exp(value)


class SmoothUS76:
    """C2 approximation of :func:`us76` for the optimizer (cubic B-splines, ``casadi.interpolant``).

    Interpolates log density, log pressure, kinetic temperature and speed of sound of us76() on
    :func:`smooth_us76_grid` (a knot on every layer boundary); the worst relative error, where
    the spline rounds the tropopause kink, is below 0.1 % (the tests hold it to 1 %).

    Outside the grid (-5 km .. 1000 km) each quantity continues linearly from the end value and
    slope (log density keeps decreasing above 1000 km), so optimizer iterates beyond it stay
    finite and C1. The splines are built once per process and shared by all instances.
    Error figures: docs/design-notes.md#smooth-us76.
    """

    kind = "us76"

    def __init__(self) -> None:
        self._functions = _smooth_us76_model()

    @property
    def grid(self) -> np.ndarray:
        """Geometric altitudes (m) the splines interpolate us76() at."""
        return self._functions["grid"].copy()

    def density(self, altitude: Any) -> Any:
        """Mass density, kg/m^3."""
        return _exp(_call(self._functions["log_density"], altitude))

    def pressure(self, altitude: Any) -> Any:
        """Pressure, Pa."""
        return _exp(_call(self._functions["log_pressure"], altitude))

    def speed_of_sound(self, altitude: Any) -> Any:
        """Speed of sound, m/s (above 86 km: from kinetic temperature, gamma = 1.4, M0)."""
        return _call(self._functions["speed_of_sound"], altitude)

    def air_properties(self, altitude: Any) -> tuple[Any, Any, Any]:
        """(density, pressure, speed of sound) from one spline evaluation (see :func:`~.base.air_properties`)."""
        if not isinstance(altitude, (ca.SX, ca.MX)) or altitude.numel() != 1:
            return self.density(altitude), self.pressure(altitude), self.speed_of_sound(altitude)
        values = call_spline(self._functions["spline"], altitude)
        log_density, log_pressure, _, speed_of_sound = _continued(values, altitude, self._functions["ends"])
        return ca.exp(log_density), ca.exp(log_pressure), speed_of_sound

    def temperature(self, altitude: Any) -> Any:
        """Kinetic temperature, K."""
        return _call(self._functions["temperature"], altitude)

    def __repr__(self) -> str:
        return f"SmoothUS76(grid of {self._functions['grid'].size} altitudes, -5 km to 1000 km)"
