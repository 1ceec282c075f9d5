"""Objectives: what an ascent optimizes, in the NLP and in the results.

``[objective] kind`` names an entry of :data:`OBJECTIVES`, an :class:`Objective` that measures the
quantity it maximizes or minimizes from an :class:`AscentQuantities`. The NLP passes the quantities
as canonical CasADi expressions, a solved trajectory as numbers in mission units (kg, s), so the
optimized expression and the reported value are one formula. A new objective is one subclass and
one entry of :data:`OBJECTIVES`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar


@dataclass(frozen=True)
class AscentQuantities:
    """What an objective may measure: CasADi expressions (canonical units) or floats (kg, s)."""

    final_mass: Any       # at insertion
    payload: Any
    propellant: Any       # burned over all phases
    flight_time: Any      # lift-off to insertion


class Objective:
    """One ``[objective] kind``: subclasses set the class attributes and :meth:`measure`."""

    name: ClassVar[str] = ""
    #: True: the NLP maximizes :meth:`measure`; False: it minimizes it
    maximize: ClassVar[bool] = True
    #: "mass" (kg) or "time" (s): the canonical unit of :meth:`measure` in the NLP
    dimension: ClassVar[str] = "mass"
    #: what :meth:`measure` is, in words ("payload"), for summaries and reports
    quantity: ClassVar[str] = ""
    #: the payload is an NLP variable (the file's payload is only the first guess)
    payload_free: ClassVar[bool] = False
    #: the target kinds the objective makes sense with; None: all
    target_kinds: ClassVar[tuple[str, ...] | None] = None

    def measure(self, q: AscentQuantities) -> Any:
        """The optimized quantity (canonical in the NLP, mission units from a solution)."""
        raise NotImplementedError

    @property
    def unit(self) -> str:
        """Mission unit of the objective's value."""
        return {"mass": "kg", "time": "s"}[self.dimension]

    def nlp_term(self, q: AscentQuantities, regularization: Any) -> Any:
        """The NLP's objective (minimized): ``regularization`` -/+ the measure."""
        value = self.measure(q)
        return regularization - value if self.maximize else regularization + value

    def canonical_scale(self, mass: float, time: float) -> float:
        """Mission units per canonical unit of the NLP's objective (negative when maximizing):
        d(value)/d(scale) = -this * multiplier of a scale-factor equality."""
        scale = mass if self.dimension == "mass" else time
        return -scale if self.maximize else scale


class MaxFinalMass(Objective):
    name = "max-final-mass"
    quantity = "final mass"

    def measure(self, q: AscentQuantities) -> Any:
        return q.final_mass


class MaxPayload(Objective):
    name = "max-payload"
    quantity = "payload"
    payload_free = True

    def measure(self, q: AscentQuantities) -> Any:
        return q.payload


class MinPropellant(Objective):
    name = "min-propellant"
    maximize = False
    quantity = "propellant"

    def measure(self, q: AscentQuantities) -> Any:
        return q.propellant


class MinTime(Objective):
    name = "min-time"
    maximize = False
    dimension = "time"
    quantity = "flight time"

    def measure(self, q: AscentQuantities) -> Any:
        return q.flight_time


#: name (``[objective] kind``) -> objective
OBJECTIVES: dict[str, Objective] = {objective.name: objective for objective in (
    MaxPayload(), MaxFinalMass(), MinPropellant(), MinTime())}
