"""Atmosphere models: the U.S. Standard Atmosphere 1976, its smooth form, and two stand-ins.

- :mod:`.standard`: ``us76(altitude_m)``, the 1976 standard evaluated exactly with numpy from
  its defining equations (-5 km to 1000 km). Piecewise, for reference and tests.
- :mod:`.smooth`: :class:`SmoothUS76`, a C2 B-spline fit of us76() for the optimizer.
- :mod:`.simple`: :class:`ExponentialAtmosphere` and :class:`NoAtmosphere`.
- :mod:`.base`: the :class:`Atmosphere` interface the dynamics call (``density``, ``pressure``,
  ``speed_of_sound``, ``temperature`` of geometric altitude in metres, CasADi or numpy).

:func:`make_atmosphere` builds a model by the name a mission file gives.
"""

from __future__ import annotations

from typing import Any

from ...errors import ModelError
from .base import Atmosphere, air_properties
from .simple import ExponentialAtmosphere, NoAtmosphere
from .smooth import SmoothUS76, smooth_us76_grid
from .standard import (
    US76_MAX_ALTITUDE,
    US76_MIN_ALTITUDE,
    US76_SEA_LEVEL_PRESSURE,
    AtmosphereState,
    geometric_to_geopotential,
    upper_number_densities,
    us76,
)

__all__ = [
    "ATMOSPHERE_KINDS",
    "Atmosphere",
    "AtmosphereState",
    "ExponentialAtmosphere",
    "NoAtmosphere",
    "SmoothUS76",
    "US76_MAX_ALTITUDE",
    "US76_MIN_ALTITUDE",
    "US76_SEA_LEVEL_PRESSURE",
    "air_properties",
    "geometric_to_geopotential",
    "make_atmosphere",
    "smooth_us76_grid",
    "upper_number_densities",
    "us76",
]

#: The names a mission file may give its atmosphere.
ATMOSPHERE_KINDS = ("us76", "exponential", "none")


def make_atmosphere(kind: str, **params: Any) -> Atmosphere:
    """An atmosphere model by name: ``"us76"`` (SmoothUS76, no parameters), ``"exponential"``
    (ExponentialAtmosphere: sea_level_density, scale_height, optional sea_level_pressure,
    speed_of_sound) or ``"none"`` (NoAtmosphere). ModelError for anything else."""
    if kind not in ATMOSPHERE_KINDS:
        raise ModelError(f"atmosphere kind {kind!r} is not one of {', '.join(ATMOSPHERE_KINDS)}")
    if kind == "exponential":
        allowed = ("sea_level_density", "scale_height", "sea_level_pressure", "speed_of_sound")
        unknown = sorted(set(params) - set(allowed))
        if unknown:
            raise ModelError(f"exponential atmosphere: unknown parameter(s) {', '.join(unknown)}; "
                             f"allowed: {', '.join(allowed)}")
        missing = [name for name in allowed[:2] if name not in params]
        if missing:
            raise ModelError(f"exponential atmosphere: missing parameter(s) {', '.join(missing)}")
        return ExponentialAtmosphere(**params)
    if params:
        raise ModelError(
            f"atmosphere kind {kind!r} takes no parameters, got {', '.join(sorted(params))}")
    return SmoothUS76() if kind == "us76" else NoAtmosphere()
