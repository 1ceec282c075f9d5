"""The NLP's function of one collocation point: scaled states and controls in, the scaled state
derivative and the path outputs (SI) out, from :class:`ascentopt.dynamics.point_mass.PointMassDynamics`.

One function serves every burn of a vehicle (and one every coast): what differs between phases
and missions, the phase's thrust, exit area and mass flow, its mass scale, the length and speed
units and the launch frame, is an input, the phase's *settings* (:func:`point_settings`). The NLP
maps it over each phase's points; :mod:`ascentopt.optimal.derivatives` differentiates (and
compiles) it once per vehicle.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..dynamics.point_mass import N_CONTROLS, N_STATES, PointMassDynamics, Propulsion
from .scaling import CanonicalUnits

#: length of the settings vector: thrust, exit area, mass flow, mass scale, length unit, speed
#: unit, launch frame (3 x 3, column-major)
N_SETTINGS = 15


@dataclass(frozen=True)
class _AnyPropulsion(Propulsion):
    """Propulsion with symbolic totals, burning."""

    @property
    def burning(self) -> bool:
        return True


def point_settings(dynamics: PointMassDynamics, propulsion: Propulsion, units: CanonicalUnits,
                   state_scale: np.ndarray) -> np.ndarray:
    """The settings vector of a phase (see the module docstring)."""
    frame = np.asarray(dynamics.launch_frame, dtype=float).ravel(order="F")
    return np.concatenate([[propulsion.vacuum_thrust, propulsion.exit_area, propulsion.mass_flow,
                            float(state_scale[6]), units.length, units.speed], frame])


def point_outputs(dynamics: PointMassDynamics, burning: bool, x: ca.SX, u: ca.SX,
                  settings: ca.SX) -> dict[str, ca.SX]:
    """{"xdot": d(x~)/d(t~), path outputs in SI} at scaled states ``x``, controls ``u`` and
    ``settings`` (SX): SI state = x * state scale, SI control = u * control scale (canonical units
    with the settings' length, speed and mass scale)."""
    propulsion = _AnyPropulsion(*ca.vertsplit(settings[0:3])) if burning else Propulsion()
    mass_scale, length, speed = settings[3], settings[4], settings[5]
    model = type(dynamics)(dynamics.earth, dynamics.atmosphere, dynamics.aero, dynamics.reference_area,
                           ca.reshape(settings[6:N_SETTINGS], 3, 3))
    time_unit = length / speed
    xs = ca.vertcat(*CanonicalUnits.state_scale_of(length, speed, mass_scale))
    us = ca.vertcat(*CanonicalUnits.control_scale_of(time_unit))
    xdot, outputs = model.evaluate(x * xs, u * us, propulsion)
    return {"xdot": xdot * time_unit / xs, **outputs}


#: point functions by their serialisation: a mission loaded again builds equal models and gets
#: the same Function back, so what is built from it (its derivatives, the re-integrators) is
#: built once per process
_INTERNED: dict[str, ca.Function] = {}


@functools.lru_cache(maxsize=32)
def point_function(dynamics: PointMassDynamics, burning: bool) -> ca.Function:
    """(x~, u~, settings) -> (d(x~)/d(t~), path outputs in SI), for every burn (``burning``) or
    every coast flown with ``dynamics``'s Earth, atmosphere and aero models."""
    x = ca.SX.sym("x", N_STATES)
    u = ca.SX.sym("u", N_CONTROLS)
    settings = ca.SX.sym("settings", N_SETTINGS)
    outputs = point_outputs(dynamics, burning, x, u, settings)
    function = ca.Function(f"point_{'burn' if burning else 'coast'}", [x, u, settings],
                           list(outputs.values()), ["x", "u", "settings"], list(outputs))
    if len(_INTERNED) > 32:
        _INTERNED.clear()
    return _INTERNED.setdefault(function.serialize(), function)
