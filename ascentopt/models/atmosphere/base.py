"""The interface every atmosphere model offers, and the CasADi/numpy dispatch they share.

Each model's ``density``, ``pressure``, ``speed_of_sound`` and ``temperature`` take geometric
altitude in metres and are written with CasADi operations, so they accept a float, a numpy
scalar or array, ``casadi.DM``, ``SX`` or ``MX``: floats give floats, numpy arrays give numpy
arrays of the same shape, CasADi types give CasADi expressions.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import casadi as ca
import numpy as np

__all__ = ["Atmosphere", "CASADI_TYPES", "air_properties", "evaluate_elementwise"]


@runtime_checkable
class Atmosphere(Protocol):
    """What the dynamics need from an atmosphere; all take geometric altitude in metres."""

    def density(self, altitude): ...          # kg/m^3

    def pressure(self, altitude): ...         # Pa

    def speed_of_sound(self, altitude): ...   # m/s

    def temperature(self, altitude): ...      # K


#: The CasADi types an altitude may be given as.
CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def air_properties(atmosphere: Atmosphere, altitude: Any) -> tuple[Any, Any, Any]:
    """(density, pressure, speed of sound) of ``atmosphere`` at ``altitude``: what the dynamics
    need at one point, from the model's own ``air_properties`` when it has one (SmoothUS76
    evaluates one spline for all three), else from its three methods."""
    combined = getattr(atmosphere, "air_properties", None)
    if combined is not None:
        return combined(altitude)
    return atmosphere.density(altitude), atmosphere.pressure(altitude), atmosphere.speed_of_sound(altitude)


def evaluate_elementwise(expression: Callable[[Any], Any], altitude: Any) -> Any:
    """Evaluate ``expression(h)`` (CasADi ops, elementwise) on any supported altitude type.

    CasADi input passes straight through; a scalar gives a float; a numpy array is evaluated
    as a DM column and returned as a numpy array of the same shape.
    """
    if isinstance(altitude, CASADI_TYPES):
        return expression(altitude)
    values = np.asarray(altitude, dtype=float)
    if values.ndim == 0:
        return float(expression(float(values)))
    result = expression(ca.DM(values.reshape(-1, 1)))
    return np.asarray(ca.DM(result), dtype=float).reshape(values.shape)
