"""The NLP's function of one collocation point: scaled states and controls in, the scaled state
derivative and the path outputs (SI) out, from :class:`ascentopt.dynamics.point_mass.PointMassDynamics`."""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..dynamics.point_mass import N_CONTROLS, N_STATES, PointMassDynamics, Propulsion
from .scaling import CanonicalUnits


def scaled_point_outputs(dynamics: PointMassDynamics, propulsion: Propulsion, time_unit, state_scale,
                         control_scale, x, u) -> list:
    """[d(x~)/d(t~), path outputs in SI] at scaled states ``x`` and controls ``u`` (SX columns):
    SI state = x * state_scale, SI control = u * control_scale, SI time = t~ * time_unit. The
    scales may be numbers or SX expressions (:mod:`ascentopt.optimal.derivatives`)."""
    xs = ca.vertcat(*[ca.SX(v) if isinstance(v, ca.SX) else float(v) for v in state_scale])
    us = ca.vertcat(*[ca.SX(v) if isinstance(v, ca.SX) else float(v) for v in control_scale])
    xdot, outputs = dynamics.evaluate(x * xs, u * us, propulsion)
    return [xdot * time_unit / xs, *outputs.values()]


def scaled_point_function(dynamics: PointMassDynamics, propulsion: Propulsion,
                          units: CanonicalUnits, state_scale: np.ndarray) -> ca.Function:
    """(x~, u~) -> (d(x~)/d(t~), path outputs in SI) with scaled states and controls."""
    x = ca.SX.sym("x", N_STATES)
    u = ca.SX.sym("u", N_CONTROLS)
    outputs = scaled_point_outputs(dynamics, propulsion, units.time, state_scale, units.control_scale, x, u)
    return ca.Function("point_scaled", [x, u], outputs, ["x", "u"], dynamics.point_function(propulsion).name_out())


@functools.lru_cache(maxsize=32)
def point_function(dynamics, propulsion, units, state_scale: tuple) -> ca.Function:
    """scaled_point_function, built once per phase setting and dynamics, not once per mesh round."""
    return scaled_point_function(dynamics, propulsion, units, np.asarray(state_scale))
