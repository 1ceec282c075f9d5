"""The U.S. Standard Atmosphere 1976 as the NASA tools of the NESC check-cases look it up.

:class:`TabulatedUS76` is the standard as a table lookup: the density ratio rho/rho0 of
:func:`~ascentopt.models.atmosphere.us76` at a set of nodes, rounded to the five significant
figures the standard's Table I prints, interpolated linearly in geometric altitude.
:func:`tool_atmosphere` gives the table each NASA tool used; flying a check-case with it
(``run_case(..., atmosphere="sim_01")``) separates the tools' atmosphere from their dynamics.
Linear interpolation of a near-exponential over-estimates it between the nodes by about
(dh/H)^2/8, H the density scale height.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ModelError
from ..models.atmosphere.base import CASADI_TYPES
from ..models.atmosphere.standard import (
    US76_MAX_ALTITUDE,
    US76_MIN_ALTITUDE,
    AtmosphereState,
    us76,
    validated_altitudes,
)
from . import us_units

__all__ = ["ATMOSPHERES", "TOOLS_SEA_LEVEL_DENSITY", "TabulatedUS76", "US76_SEA_LEVEL_DENSITY",
           "US76_TABLE_DIGITS", "tool_atmosphere", "us76_density", "us76_table_nodes",
           "us76_tabulated"]


#: Sea-level density of the standard, kg/m^3 (Table I: 1.2250), the divisor of the density ratio
#: sigma = rho / rho0 that Table I prints (eq. 42 gives 1.2249991 kg/m^3 with the Table 2
#: constants; the table's ratio is taken against the printed 1.2250).
US76_SEA_LEVEL_DENSITY = 1.2250

#: Significant figures of the ratios printed in Table I of the standard.
US76_TABLE_DIGITS = 5


def us76_table_nodes(spacing_m: float = 1_000.0, bottom_m: float = US76_MIN_ALTITUDE,
                     top_m: float = US76_MAX_ALTITUDE) -> np.ndarray:
    """Geometric altitudes (m) k * spacing_m from ``bottom_m`` to ``top_m`` (both rounded inwards
    to a multiple of the spacing): the nodes of an evenly spaced table."""
    try:
        spacing, bottom, top = float(spacing_m), float(bottom_m), float(top_m)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"us76 table: spacing and bounds must be numbers, got {spacing_m!r}, "
                         f"{bottom_m!r}, {top_m!r}") from exc
    if not (math.isfinite(spacing) and spacing > 0.0):
        raise ModelError(f"us76 table: node spacing must be > 0 m, got {spacing_m!r}")
    first, last = math.ceil(bottom / spacing - 1e-9), math.floor(top / spacing + 1e-9)
    if last <= first:
        raise ModelError(f"us76 table: fewer than two nodes of spacing {spacing:g} m between "
                         f"{bottom:g} m and {top:g} m")
    return spacing * np.arange(first, last + 1, dtype=float)


def _round_significant(values: np.ndarray, digits: int) -> np.ndarray:
    """Each value rounded to ``digits`` significant figures, as printed in decimal."""
    return np.array([float(f"{value:.{digits - 1}e}") for value in values])


class TabulatedUS76:
    """U.S. Standard Atmosphere 1976 as a table lookup (numpy; floats or arrays of altitude).

    ``density(h) = sea_level_density * sigma(h)`` with sigma the density ratio rho/rho0 of
    :func:`us76` (rho0 = 1.2250 kg/m^3) at the nodes ``nodes_m`` (geometric altitude, m), rounded
    to ``digits`` significant figures (5 as in Table I of the standard; ``None`` keeps the exact
    ratio), and interpolated LINEARLY in geometric altitude between the nodes. Temperature and
    speed of sound are those of :func:`us76`; pressure follows from the gas law with the
    tabulated density (p = p_us76 * rho / rho_us76, i.e. the same R* T_M / M0).

    Nodes default to every ``spacing_m`` (1 km) over the standard's range (-5 km .. 1000 km).
    Altitudes outside [nodes[0], nodes[-1]] raise :class:`ModelError`.

    This is how the NASA tools of the NESC check-cases look the density up (see
    :func:`tool_atmosphere`). Not CasADi: it is for verification flights, not for the optimizer
    (linear interpolation has kinks at every node).
    """

    kind = "us76-table"

    def __init__(self, nodes_m: ArrayLike | None = None, *, spacing_m: float = 1_000.0,
                 digits: int | None = US76_TABLE_DIGITS,
                 sea_level_density: float = US76_SEA_LEVEL_DENSITY) -> None:
        if nodes_m is None:
            nodes = us76_table_nodes(spacing_m)
        else:
            try:
                nodes = np.array(nodes_m, dtype=float).reshape(-1)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"us76 table: nodes must be numbers (m), got {nodes_m!r}") from exc
        if nodes.size < 2 or not np.all(np.diff(nodes) > 0.0):
            raise ModelError("us76 table: nodes must be at least two strictly increasing altitudes")
        validated_altitudes(nodes)      # NaN / outside the standard's range
        if digits is not None and (isinstance(digits, bool) or not isinstance(digits, int)
                                   or not 1 <= digits <= 17):
            raise ModelError(f"us76 table: digits must be an integer 1..17 or None, got {digits!r}")
        try:
            rho0 = float(sea_level_density)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"us76 table: sea_level_density must be a number, "
                             f"got {sea_level_density!r}") from exc
        if not (math.isfinite(rho0) and rho0 > 0.0):
            raise ModelError(f"us76 table: sea_level_density must be > 0 kg/m^3, "
                             f"got {sea_level_density!r}")
        ratios = us76(nodes).density / US76_SEA_LEVEL_DENSITY
        if digits is not None:
            ratios = _round_significant(ratios, digits)
        self.nodes = nodes
        self.ratios = ratios
        self.digits = digits
        self.sea_level_density = rho0
        self.nodes.setflags(write=False)
        self.ratios.setflags(write=False)

    def _altitudes(self, altitude: Any) -> np.ndarray:
        if isinstance(altitude, CASADI_TYPES):
            raise ModelError("us76 table: numpy only (floats or arrays), not CasADi expressions")
        altitudes = validated_altitudes(altitude)
        low, high = self.nodes[0], self.nodes[-1]
        outside = (altitudes < low) | (altitudes > high)
        if outside.any():
            raise ModelError(f"us76 table: altitude {altitudes[outside].reshape(-1)[0]:.10g} m is "
                             f"outside the table [{low:.10g} m, {high:.10g} m]")
        return altitudes

    @staticmethod
    def _out(values: np.ndarray) -> Any:
        return float(values) if values.ndim == 0 else values

    def density(self, altitude: ArrayLike) -> Any:
        """Tabulated density, kg/m^3."""
        altitudes = self._altitudes(altitude)
        return self._out(self.sea_level_density * np.interp(altitudes, self.nodes, self.ratios))

    def __call__(self, altitude: ArrayLike) -> AtmosphereState:
        """The full state: us76() temperature and speed of sound, tabulated density, and the
        pressure of that density by the gas law."""
        altitudes = self._altitudes(altitude)
        exact = us76(altitudes)
        density = self.sea_level_density * np.interp(altitudes, self.nodes, self.ratios)
        pressure = np.asarray(exact.pressure) * density / np.asarray(exact.density)
        return AtmosphereState(exact.temperature, self._out(pressure), self._out(density),
                               exact.speed_of_sound)

    def pressure(self, altitude: ArrayLike) -> Any:
        """Pressure of the tabulated density (gas law with the us76 temperature), Pa."""
        return self(altitude).pressure

    def temperature(self, altitude: ArrayLike) -> Any:
        """Kinetic temperature of us76(), K."""
        return self(altitude).temperature

    def speed_of_sound(self, altitude: ArrayLike) -> Any:
        """Speed of sound of us76(), m/s."""
        return self(altitude).speed_of_sound

    def __repr__(self) -> str:
        digits = "exact ratios" if self.digits is None else f"ratios to {self.digits} figures"
        return (f"TabulatedUS76({self.nodes.size} nodes, {self.nodes[0]:g} m to "
                f"{self.nodes[-1]:g} m, {digits}, rho0 = {self.sea_level_density:.8g} kg/m^3)")


def us76_tabulated(altitude_m: ArrayLike, nodes_m: ArrayLike | None = None, *,
                   spacing_m: float = 1_000.0,
                   digits: int | None = US76_TABLE_DIGITS,
                   sea_level_density: float = US76_SEA_LEVEL_DENSITY) -> AtmosphereState:
    """:class:`TabulatedUS76` state at ``altitude_m`` (builds the table on every call; keep a
    ``TabulatedUS76`` for repeated use)."""
    table = TabulatedUS76(nodes_m, spacing_m=spacing_m, digits=digits,
                          sea_level_density=sea_level_density)
    return table(altitude_m)


#: Atmospheres :func:`run_case` flies (``atmosphere=``): the exact standard, or the table of
#: one NASA tool (:func:`tool_atmosphere`).
ATMOSPHERES = ("us76", "sim_01", "sim_02")

#: The tools' sea-level density, 2.3769e-3 slug/ft^3 (the standard's 1.2250 kg/m^3 in US units,
#: to five figures, as both tools print it at 0 ft) = 1.2250039 kg/m^3.
TOOLS_SEA_LEVEL_DENSITY = 0.0023769 * us_units.SLUG / us_units.FOOT ** 3


@cache
def tool_atmosphere(tool: str) -> TabulatedUS76:
    """The air-density table of NASA tool ``tool`` ("sim_01" or "sim_02") of NASA/TM-2015-218675.

    The report does not document the tools' atmosphere; their printed ``airDensity_slug_ft3``
    against ``altitudeMsl_ft`` (Atmos_06 and Atmos_09) shows it, to their print precision:

        rho = 2.3769e-3 slug/ft^3 * sigma(h),

    sigma the US 1976 density ratio rho/1.2250 kg/m^3 rounded to five significant figures (as the
    standard's Table I prints it), interpolated linearly in geometric altitude between nodes
    every 1 km (sim_01), or at 0 and 1 km and then every 500 m (sim_02: no node at 500 m). Both
    tables are extended over the standard's range; only 0-3.3 km and 5.0-9.1 km are confirmed by
    the data. The evidence (residuals of each fit): docs/design-notes.md#nasa-tools-atmosphere,
    ascentopt/data/nesc/README.md and tests/regression/test_nesc.py.
    """
    if tool == "sim_01":
        nodes = us76_table_nodes(1_000.0)
    elif tool == "sim_02":
        nodes = np.concatenate([us76_table_nodes(1_000.0, top_m=1_000.0),
                                us76_table_nodes(500.0, bottom_m=1_500.0)])
    else:
        raise ValueError(f"tool atmosphere must be sim_01 or sim_02, got {tool!r}")
    return TabulatedUS76(nodes, sea_level_density=TOOLS_SEA_LEVEL_DENSITY)


def us76_density(altitude: float) -> float:
    """Air density of the exact standard, kg/m^3: what the check-cases fly by default."""
    return us76(altitude).density
