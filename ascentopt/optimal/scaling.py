"""Canonical units, applied automatically: length R_E, speed sqrt(mu/R_E), mass = lift-off mass.

In these units mu = 1, the orbit radius and speed are O(1), and so are mass and time
(time unit sqrt(R_E^3/mu), about 806 s for the Earth); nobody has to tune defect scales.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..symbolic import Numeric

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem


@dataclass(frozen=True)
class CanonicalUnits:
    length: float     # m
    speed: float      # m/s
    mass: float       # kg

    @property
    def time(self) -> float:
        return self.length / self.speed

    @property
    def acceleration(self) -> float:
        return self.speed / self.time

    @property
    def force(self) -> float:
        return self.mass * self.acceleration

    @classmethod
    def for_problem(cls, problem: MissionProblem) -> CanonicalUnits:
        radius = problem.earth.radius
        return cls(radius, math.sqrt(problem.earth.mu / radius), problem.vehicle.liftoff_mass)

    @property
    def state_scale(self) -> np.ndarray:
        """SI value = canonical value * scale, per state (r, v, m, pitch, yaw)."""
        return np.array(self.state_scale_of(self.length, self.speed, self.mass), dtype=float)

    @property
    def control_scale(self) -> np.ndarray:
        """SI value = canonical value * scale, per control (pitch rate, yaw rate, throttle)."""
        return np.array(self.control_scale_of(self.length / self.speed), dtype=float)

    @staticmethod
    def state_scale_of(length: Numeric, speed: Numeric, mass: Numeric) -> list[Numeric]:
        """The state scales for these units (numbers or CasADi symbols)."""
        return [length] * 3 + [speed] * 3 + [mass, 1.0, 1.0]

    @staticmethod
    def control_scale_of(time: Numeric) -> list[Numeric]:
        """The control scales for time unit ``time`` (a number or a CasADi symbol)."""
        return [1.0 / time, 1.0 / time, 1.0]
