"""The deviation of a flown check-case from the NASA simulation tools.

Compared (:data:`QUANTITIES`): position (m, Earth-fixed, from each tool's geodetic latitude,
longitude and altitude), altitude (m), geodetic latitude and longitude (deg), Euler angles
yaw/pitch/roll of the body relative to the local NED frame (deg), and body rates relative to
inertial space (deg/s). For each, the largest deviation from the mean of the tools over the run
is set against the tools' own spread ``max_t max_i |tool_i - mean|`` plus a resolution floor.
Case 17 has a single NASA tool (no spread) and adds the altitude and inertial speed at the end,
within :data:`FINAL_VALUE_LIMIT` of the tool's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from ..dynamics.rigid_body import BODY_RATES, N_STATES, POSITION, QUATERNION, VELOCITY
from ..frames import matrix_from_quaternion, ned_matrix, rotation_z, yaw_pitch_roll_from_matrix
from ..models.earth import Earth
from . import us_units
from .reference import SOURCE

__all__ = ["CaseComparison", "FINAL_VALUE_LIMIT", "FinalValueCheck", "QUANTITIES",
           "QuantityComparison", "compare_with_tools", "format_comparison"]


#: (name, unit, floor): the floor is the resolution added to the tools' spread -- the tolerance
#: where the tools agree to the printed digits (1e-6 deg of latitude is 0.11 m).
QUANTITIES = (
    ("position", "m", 0.1),
    ("altitude", "m", 0.1),
    ("latitude", "deg", 1e-6),
    ("longitude", "deg", 1e-6),
    ("yaw", "deg", 1e-6),
    ("pitch", "deg", 1e-6),
    ("roll", "deg", 1e-6),
    ("roll rate", "deg/s", 1e-6),
    ("pitch rate", "deg/s", 1e-6),
    ("yaw rate", "deg/s", 1e-6),
)
_ANGLES = ("longitude", "yaw", "roll")        # compared modulo 360 deg
_COLUMNS = {
    "altitude": "altitudeMsl_ft", "latitude": "latitude_deg", "longitude": "longitude_deg",
    "yaw": "eulerAngle_deg_Yaw", "pitch": "eulerAngle_deg_Pitch", "roll": "eulerAngle_deg_Roll",
    "roll rate": "bodyAngularRateWrtEi_deg_s_Roll", "pitch rate": "bodyAngularRateWrtEi_deg_s_Pitch",
    "yaw rate": "bodyAngularRateWrtEi_deg_s_Yaw",
}


@dataclass(frozen=True)
class QuantityComparison:
    """Largest deviation of ascentopt from the mean of the NASA tools, and the tools' spread."""

    name: str
    unit: str
    deviation: float            # max over time of |ascentopt - tool mean|
    time_of_deviation: float    # s
    spread: float               # max over time of max_i |tool_i - tool mean|
    floor: float
    #: max over time of |ascentopt - tool_i|, one per tool (in the order of CaseComparison.tools)
    deviation_from_tools: tuple[float, ...] = ()

    @property
    def tolerance(self) -> float:
        """The tools' spread plus the resolution floor. Additive, because a simulator that
        reproduces one tool exactly lies on the edge of the spread, where differences at the
        level of the printed digits or of the integrators would otherwise decide."""
        return self.spread + self.floor

    @property
    def within_spread(self) -> bool:
        return bool(self.deviation <= self.tolerance)


@dataclass(frozen=True)
class FinalValueCheck:
    """A value at the end of the run against the NASA value, as a relative error."""

    name: str
    unit: str
    value: float
    reference: float
    limit: float                # allowed relative error

    @property
    def relative_error(self) -> float:
        return abs(self.value - self.reference) / abs(self.reference)

    @property
    def within_limit(self) -> bool:
        return bool(self.relative_error <= self.limit)


@dataclass(frozen=True)
class CaseComparison:
    """A flown check-case against the NASA tools: per quantity and, for case 17, end values."""

    case: int
    title: str
    tools: tuple[str, ...]
    quantities: tuple[QuantityComparison, ...]
    final_checks: tuple[FinalValueCheck, ...] = ()
    run_time: float = 0.0       # s, wall clock of the flight (not of loading the data)
    events: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)

    @property
    def source(self) -> str:
        return "; ".join(f"{SOURCE}, {tool.replace('_sim', ', sim')}" for tool in self.tools)

    @property
    def within_spread(self) -> bool:
        return all(q.within_spread for q in self.quantities)

    @property
    def final_checks_pass(self) -> bool:
        return all(c.within_limit for c in self.final_checks)

    @property
    def passed(self) -> bool:
        return self.within_spread and self.final_checks_pass

    def quantity(self, name: str) -> QuantityComparison:
        for quantity in self.quantities:
            if quantity.name == name:
                return quantity
        raise KeyError(name)


@lru_cache(maxsize=4)
def _output_function(earth: Earth) -> ca.Function:
    """(state, t) -> (lat, lon, alt, position_ecef[3], yaw, pitch, roll) for the comparison."""
    state = ca.SX.sym("state", N_STATES)
    t = ca.SX.sym("t")
    ecef_from_eci = rotation_z(earth.rotation_rate * t)
    position_ecef = ca.mtimes(ecef_from_eci, state[POSITION])
    latitude, longitude, altitude = earth.geodetic_from_ecef(position_ecef)
    # C_b_ned = C_b_eci C_eci_ecef C_ecef_ned
    body_from_ned = ca.mtimes(ca.mtimes(matrix_from_quaternion(state[QUATERNION]), ecef_from_eci.T),
                              ned_matrix(latitude, longitude).T)
    yaw, pitch, roll = yaw_pitch_roll_from_matrix(body_from_ned)
    return ca.Function("nesc_outputs", [state, t],
                       [latitude, longitude, altitude, position_ecef, yaw, pitch, roll])


def _wrap_degrees(angle):
    return (np.asarray(angle) + 180.0) % 360.0 - 180.0


def _tool_values(references, earth) -> dict[str, list[np.ndarray]]:
    """Per quantity, one array per tool, in the comparison units (m, deg, deg/s)."""
    values = {name: [] for name, _, _ in QUANTITIES}
    for reference in references:
        for name, column in _COLUMNS.items():
            data = reference[column]
            values[name].append(data * us_units.FOOT if name == "altitude" else data)
        position = earth.ecef_from_geodetic(ca.DM(reference["latitude_deg"] * us_units.DEGREE).T,
                                            ca.DM(reference["longitude_deg"] * us_units.DEGREE).T,
                                            ca.DM(reference["altitudeMsl_ft"] * us_units.FOOT).T)
        values["position"].append(np.asarray(position).T)
    return values


def _own_values(states, times, earth) -> dict[str, np.ndarray]:
    outputs = _output_function(earth).map(len(times))(states.T, np.asarray(times)[None, :])
    latitude, longitude, altitude, position, yaw, pitch, roll = (np.asarray(o) for o in outputs)
    degrees = 1.0 / us_units.DEGREE
    rates = states[:, BODY_RATES] * degrees
    return {
        "position": position.T, "altitude": altitude.ravel(),
        "latitude": latitude.ravel() * degrees, "longitude": longitude.ravel() * degrees,
        "yaw": yaw.ravel() * degrees, "pitch": pitch.ravel() * degrees, "roll": roll.ravel() * degrees,
        "roll rate": rates[:, 0], "pitch rate": rates[:, 1], "yaw rate": rates[:, 2],
    }


def _compare(name, unit, floor, own, tools, times) -> QuantityComparison:
    angle = name in _ANGLES
    base = tools[0]
    offsets = [(_wrap_degrees(t - base) if angle else t - base) for t in tools]
    mean = base + np.mean(offsets, axis=0)

    def distance(values):
        difference = values - mean
        if angle:
            difference = _wrap_degrees(difference)
        return np.linalg.norm(difference, axis=1) if difference.ndim == 2 else np.abs(difference)

    def distance_from(values, tool):
        difference = values - tool
        if angle:
            difference = _wrap_degrees(difference)
        return np.linalg.norm(difference, axis=1) if difference.ndim == 2 else np.abs(difference)

    spread = max(float(np.max(distance(t))) for t in tools)
    deviation = distance(own)
    worst = int(np.argmax(deviation))
    from_tools = tuple(float(np.max(distance_from(own, t))) for t in tools)
    return QuantityComparison(name, unit, float(deviation[worst]), float(times[worst]), spread, floor,
                              from_tools)


#: Relative tolerance of the case-17 end values (altitude, inertial speed at 200 s).
FINAL_VALUE_LIMIT = 0.005


def _final_checks(reference, own, states) -> tuple[FinalValueCheck, ...]:
    reference_speed = math.sqrt(sum(reference[f"eiVelocity_ft_s_{axis}"][-1] ** 2
                                    for axis in "XYZ")) * us_units.FOOT
    return (
        FinalValueCheck("altitude at end", "m", float(own["altitude"][-1]),
                        float(reference["altitudeMsl_ft"][-1] * us_units.FOOT), FINAL_VALUE_LIMIT),
        FinalValueCheck("inertial speed at end", "m/s", float(np.linalg.norm(states[-1, VELOCITY])),
                        reference_speed, FINAL_VALUE_LIMIT),
    )


def compare_with_tools(states: np.ndarray, times: np.ndarray, references: list[dict[str, np.ndarray]],
                       earth: Earth, *, final_values: bool = False
                       ) -> tuple[tuple[QuantityComparison, ...], tuple[FinalValueCheck, ...]]:
    """Per quantity of :data:`QUANTITIES`, the flown ``states`` at ``times`` against the tools'
    ``references``; with ``final_values``, the end values against the (single) tool's too."""
    own = _own_values(states, times, earth)
    tool_values = _tool_values(references, earth)
    quantities = tuple(_compare(name, unit, floor, own[name], tool_values[name], times)
                       for name, unit, floor in QUANTITIES)
    final_checks = _final_checks(references[0], own, states) if final_values else ()
    return quantities, final_checks


def format_comparison(comparison: CaseComparison) -> str:
    """A plain-text table: per quantity, deviation from the NASA mean vs the tools' spread."""
    lines = [f"NESC case {comparison.case}: {comparison.title}",
             f"  reference: {comparison.source}",
             f"  flight: {comparison.run_time:.2f} s wall clock"
             + "".join(f", {key} {value}" for key, value in comparison.options.items())]
    if comparison.events:
        lines.append("  events: " + ", ".join(f"{k} {v:.3f} s" for k, v in comparison.events.items()))
    lines.append(f"  {'quantity':<12}{'unit':<7}{'max deviation':>15}{'at t (s)':>10}"
                 f"{'tool spread':>14}{'tolerance':>12}  result")
    for q in comparison.quantities:
        lines.append(f"  {q.name:<12}{q.unit:<7}{q.deviation:>15.4g}{q.time_of_deviation:>10.1f}"
                     f"{q.spread:>14.4g}{q.tolerance:>12.4g}  {'within' if q.within_spread else 'OUTSIDE'}")
    for c in comparison.final_checks:
        lines.append(f"  {c.name}: {c.value:.6g} {c.unit} vs NASA {c.reference:.6g} {c.unit} "
                     f"({100 * c.relative_error:.3f} %, limit {100 * c.limit:.1f} %)  "
                     f"{'within' if c.within_limit else 'OUTSIDE'}")
    verdict = "within the NASA tools' spread" if comparison.within_spread else "NOT within the spread"
    lines.append(f"  => {verdict}")
    return "\n".join(lines)
