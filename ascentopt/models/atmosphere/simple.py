"""Two stand-ins for the standard atmosphere: an isothermal exponential one, and vacuum.

Both follow :class:`~.base.Atmosphere` (CasADi operations, any altitude type) and have no
altitude limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca

from ...constants import US76_GAMMA, US76_GAS_CONSTANT, US76_SEA_LEVEL_MOLAR_MASS
from ...errors import ModelError
from .base import evaluate_elementwise
from .standard import SEA_LEVEL_SPEED_OF_SOUND, US76_SEA_LEVEL_PRESSURE

__all__ = ["ExponentialAtmosphere", "NoAtmosphere"]


def _isothermal_temperature(speed_of_sound: float) -> float:
    """Temperature of air (gamma = 1.4, M0) whose speed of sound is ``speed_of_sound``."""
    return speed_of_sound ** 2 * US76_SEA_LEVEL_MOLAR_MASS / (US76_GAMMA * US76_GAS_CONSTANT)


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ModelError(message)


@dataclass(frozen=True, init=False)
class ExponentialAtmosphere:
    """Isothermal exponential atmosphere: rho = rho0 exp(-h/H), p = p0 exp(-h/H).

    Constant speed of sound; the temperature returned is the one consistent with that speed of
    sound (gamma = 1.4, M0), 288.15 K for the default 340.294 m/s. No altitude limits.
    """

    sea_level_density: float
    scale_height: float
    sea_level_pressure: float = US76_SEA_LEVEL_PRESSURE
    speed_of_sound_value: float = SEA_LEVEL_SPEED_OF_SOUND

    kind = "exponential"

    def __init__(self, sea_level_density: float, scale_height: float,
                 sea_level_pressure: float = US76_SEA_LEVEL_PRESSURE,
                 speed_of_sound: float = SEA_LEVEL_SPEED_OF_SOUND) -> None:
        values = {}
        for name, value in (("sea_level_density", sea_level_density), ("scale_height", scale_height),
                            ("sea_level_pressure", sea_level_pressure),
                            ("speed_of_sound", speed_of_sound)):
            try:
                values[name] = float(value)
            except (TypeError, ValueError) as exc:
                raise ModelError(
                    f"exponential atmosphere: {name} must be a number, got {value!r}") from exc
            _require(math.isfinite(values[name]),
                     f"exponential atmosphere: {name} must be finite, got {value!r}")
        _require(values["sea_level_density"] >= 0.0,
                 "exponential atmosphere: sea_level_density must be >= 0 kg/m^3, "
                 f"got {sea_level_density!r}")
        _require(values["scale_height"] > 0.0,
                 f"exponential atmosphere: scale_height must be > 0 m, got {scale_height!r}")
        _require(values["sea_level_pressure"] >= 0.0,
                 "exponential atmosphere: sea_level_pressure must be >= 0 Pa, "
                 f"got {sea_level_pressure!r}")
        _require(values["speed_of_sound"] > 0.0,
                 f"exponential atmosphere: speed_of_sound must be > 0 m/s, got {speed_of_sound!r}")
        object.__setattr__(self, "sea_level_density", values["sea_level_density"])
        object.__setattr__(self, "scale_height", values["scale_height"])
        object.__setattr__(self, "sea_level_pressure", values["sea_level_pressure"])
        object.__setattr__(self, "speed_of_sound_value", values["speed_of_sound"])

    def density(self, altitude: Any) -> Any:
        """rho0 exp(-h/H), kg/m^3."""
        return evaluate_elementwise(
            lambda h: self.sea_level_density * ca.exp(-h / self.scale_height), altitude)

    def pressure(self, altitude: Any) -> Any:
        """p0 exp(-h/H), Pa."""
        return evaluate_elementwise(
            lambda h: self.sea_level_pressure * ca.exp(-h / self.scale_height), altitude)

    def speed_of_sound(self, altitude: Any) -> Any:
        """Constant, m/s."""
        return evaluate_elementwise(lambda h: self.speed_of_sound_value + 0.0 * h, altitude)

    def temperature(self, altitude: Any) -> Any:
        """Constant, consistent with the speed of sound, K."""
        temperature = _isothermal_temperature(self.speed_of_sound_value)
        return evaluate_elementwise(lambda h: temperature + 0.0 * h, altitude)


@dataclass(frozen=True)
class NoAtmosphere:
    """Vacuum: zero density and pressure; speed of sound 340.294 m/s and 288.15 K so that a
    Mach number (and anything divided by the speed of sound) stays finite."""

    kind = "none"

    def density(self, altitude: Any) -> Any:
        return evaluate_elementwise(lambda h: 0.0 * h, altitude)

    def pressure(self, altitude: Any) -> Any:
        return evaluate_elementwise(lambda h: 0.0 * h, altitude)

    def speed_of_sound(self, altitude: Any) -> Any:
        return evaluate_elementwise(lambda h: SEA_LEVEL_SPEED_OF_SOUND + 0.0 * h, altitude)

    def temperature(self, altitude: Any) -> Any:
        temperature = _isothermal_temperature(SEA_LEVEL_SPEED_OF_SOUND)
        return evaluate_elementwise(lambda h: temperature + 0.0 * h, altitude)
