"""Multi-stage launch vehicles: core stages, parallel booster groups, jettisoned items, payload.

Masses are per unit (a booster group of ``count`` identical boosters gives ``count`` times the mass,
thrust and mass flow). Geometry (length, diameter) is needed only by the 6-DOF simulator; the
mass properties there come from :func:`mass_properties`, which models each element as a thin-walled
cylinder (dry mass) holding a solid cylinder of propellant that drains from the top, and the payload
and fairing as a cone-like block at the nose.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .propulsion import Engine


@dataclass(frozen=True)
class PropulsiveElement:
    """A core stage (``kind="stage"``, count 1) or a group of identical parallel boosters."""

    name: str
    kind: str                    # "stage" | "booster"
    dry_mass: float              # kg, per unit
    propellant_mass: float       # kg, per unit
    engine: Engine               # all engines of one unit lumped together
    count: int = 1
    length: float | None = None  # m, per unit (6-DOF only)
    diameter: float | None = None
    #: kg per unit: flight-performance reserve, part of ``propellant_mass`` that the optimizer may
    #: not plan to burn; the flown vehicle (6-DOF, energy cut-off) burns it when it needs it
    propellant_reserve: float = 0.0

    @property
    def mass(self) -> float:
        """Wet mass of all units, kg."""
        return self.count * (self.dry_mass + self.propellant_mass)

    @property
    def total_dry_mass(self) -> float:
        return self.count * self.dry_mass

    @property
    def total_propellant_mass(self) -> float:
        return self.count * self.propellant_mass

    @property
    def total_propellant_reserve(self) -> float:
        return self.count * self.propellant_reserve

    @property
    def vacuum_thrust(self) -> float:
        """Full-throttle vacuum thrust of all units, N."""
        return self.count * self.engine.vacuum_thrust

    @property
    def mass_flow(self) -> float:
        """Full-throttle mass flow of all units, kg/s."""
        return self.count * self.engine.mass_flow

    @property
    def burn_time(self) -> float:
        """Full-throttle burn time that empties the tanks, s."""
        return self.propellant_mass / self.engine.mass_flow


@dataclass(frozen=True)
class Jettisonable:
    """An item dropped in flight without propulsion (payload fairing, interstage)."""

    name: str
    mass: float


@dataclass(frozen=True)
class Vehicle:
    stages: tuple[PropulsiveElement, ...]        # bottom (first) to top
    boosters: tuple[PropulsiveElement, ...] = ()
    jettisonables: tuple[Jettisonable, ...] = ()
    payload_mass: float = 0.0
    reference_area: float = 1.0                  # m^2, aerodynamic reference
    diameter: float | None = None                # m, core diameter (6-DOF)
    aero: Any = None                             # an AerodynamicModel (ascentopt.models.aero); None: mass only

    @property
    def elements(self) -> tuple[PropulsiveElement, ...]:
        return self.boosters + self.stages

    def element(self, name: str) -> PropulsiveElement:
        for e in self.elements:
            if e.name == name:
                return e
        raise KeyError(name)

    def dropped_mass(self, name: str) -> float:
        """Mass that leaves the vehicle when ``name`` is jettisoned (its dry mass; residual
        propellant is accounted by the caller)."""
        for e in self.elements:
            if e.name == name:
                return e.total_dry_mass
        for j in self.jettisonables:
            if j.name == name:
                return j.mass
        raise KeyError(name)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.elements) + tuple(j.name for j in self.jettisonables)

    @property
    def liftoff_mass(self) -> float:
        return (sum(e.mass for e in self.elements) + sum(j.mass for j in self.jettisonables)
                + self.payload_mass)


@dataclass(frozen=True)
class MassProperties:
    mass: float                   # kg
    centre_of_mass: float         # m aft of the nose along the body axis
    roll_inertia: float           # kg m^2 about the body x axis
    pitch_inertia: float          # kg m^2 about a transverse axis through the centre of mass


def mass_properties(vehicle: Vehicle, attached: tuple[str, ...],
                    remaining_propellant: Mapping[str, float],
                    nose_length: float = 0.0) -> MassProperties:
    """Mass, centre of mass and inertia of the attached stack.

    ``attached``: names of elements and jettisonables still on the vehicle.
    ``remaining_propellant``: kg left per element name (all units together).
    Core stages are stacked nose-to-tail from the top stage down, after a nose block of
    ``nose_length`` that carries the payload and fairings; boosters sit beside the lowest
    attached core stage, their axes one core-radius-plus-booster-radius off the centre line.

    Each element: dry mass as a thin cylindrical shell of radius R and length L
    (I_x = m R^2, I_t = m (R^2/2 + L^2/12)); propellant as a solid cylinder of the same radius
    filling the lowest fraction of the element (I_x = m R^2/2, I_t = m (R^2/4 + l^2/12)).
    Transverse inertias are moved to the stack's centre of mass with the parallel-axis theorem.
    """
    core_radius = 0.5 * (vehicle.diameter or 1.0)
    parts: list[tuple[float, float, float, float]] = []   # (mass, x station, I_x, I_t about own cg)

    nose_mass = vehicle.payload_mass + sum(j.mass for j in vehicle.jettisonables if j.name in attached)
    if nose_mass > 0:
        length = max(nose_length, core_radius)
        parts.append((nose_mass, 0.6 * length, 0.3 * nose_mass * core_radius ** 2,
                      nose_mass * (0.15 * core_radius ** 2 + length ** 2 / 18)))
    station = nose_length
    stages = [s for s in reversed(vehicle.stages) if s.name in attached]
    for stage in stages:
        length = stage.length or 2.0 * core_radius
        parts += _element_parts(stage, remaining_propellant.get(stage.name, 0.0),
                                station, length, core_radius)
        station += length
    lowest_end = station
    for booster in vehicle.boosters:
        if booster.name not in attached:
            continue
        length = booster.length or 2.0 * core_radius
        radius = 0.5 * (booster.diameter or core_radius)
        offset = core_radius + radius
        for m, x, ix, it in _element_parts(booster, remaining_propellant.get(booster.name, 0.0),
                                            lowest_end - length, length, radius):
            # a ring of identical boosters: about the roll axis each adds m*offset^2; the ring's
            # transverse inertia is half of that (perpendicular-axis theorem for a symmetric ring)
            parts.append((m, x, ix + m * offset ** 2, it + 0.5 * m * offset ** 2))

    mass = sum(p[0] for p in parts)
    if mass <= 0:
        raise ValueError("no mass attached")
    cg = sum(p[0] * p[1] for p in parts) / mass
    roll = sum(p[2] for p in parts)
    pitch = sum(p[3] + p[0] * (p[1] - cg) ** 2 for p in parts)
    return MassProperties(mass, cg, roll, pitch)


def _element_parts(element: PropulsiveElement, propellant: float, top: float, length: float,
                   radius: float) -> list[tuple[float, float, float, float]]:
    dry = element.total_dry_mass
    parts = [(dry, top + 0.5 * length, dry * radius ** 2, dry * (0.5 * radius ** 2 + length ** 2 / 12))]
    if propellant > 0:
        fill = length * min(1.0, propellant / max(element.total_propellant_mass, 1e-12))
        parts.append((propellant, top + length - 0.5 * fill, 0.5 * propellant * radius ** 2,
                      propellant * (0.25 * radius ** 2 + fill ** 2 / 12)))
    return parts


def ideal_delta_v(isp: float, initial_mass: float, final_mass: float, g0: float) -> float:
    """Tsiolkovsky: dv = Isp g0 ln(m0/mf)."""
    return isp * g0 * math.log(initial_mass / final_mass)
