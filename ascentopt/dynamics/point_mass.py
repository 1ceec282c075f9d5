"""Translational 3-DOF + body-axis attitude, in ECI Cartesian coordinates over the rotating Earth.

State (SI): position r (3, ECI, m), velocity v (3, ECI, m/s), mass m (kg), and the body-axis
attitude as pitch and yaw angles (rad) in the launch-point inertial frame (seed 001, eq. 4-10).
Controls: pitch rate and yaw rate (rad/s) and, where the phase allows it, throttle (-).

Equations (one formula each; the NLP, forward simulators and Newton method all call these):

    dr/dt = v
    dv/dt = g(r) + [T x_b + F_aero] / m
    dm/dt = -throttle * mdot
    d(pitch)/dt = pitch_rate,  d(yaw)/dt = yaw_rate

with T = throttle * T_vac - A_e p(h) (ambient-pressure loss), x_b the body axis, and the aerodynamic
force from the body-axis coefficients C_A, C_N (thesis eqs 2.23-2.25) turned to wind axes:

    C_D = C_A cos(a) + C_N sin(a),   C_L = C_N cos(a) - C_A sin(a)
    F_aero = q S (-C_D v_hat + C_L l_hat)

where v_rel = v - omega x r is the air-relative velocity (omega the Earth's rotation vector),
q = rho |v_rel|^2 / 2, S the reference area, a the total angle of attack between x_b and v_rel, and
l_hat the unit vector perpendicular to v_rel in the plane of x_b and v_rel, toward x_b. A pure drag
(``ConstantDrag``) gives C_L = 0 exactly, so Betts's D = -q S C_D v_hat holds whatever the attitude.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ..frames import body_axis_from_pitch_yaw
from ..models.atmosphere import air_properties
from ..symbolic import Numeric

if TYPE_CHECKING:
    from ..models.aero import AerodynamicModel
    from ..models.atmosphere import Atmosphere
    from ..models.earth import Earth

STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "mass", "pitch", "yaw")
STATE_UNITS = ("m", "m", "m", "m/s", "m/s", "m/s", "kg", "rad", "rad")
CONTROL_NAMES = ("pitch_rate", "yaw_rate", "throttle")
CONTROL_UNITS = ("rad/s", "rad/s", "-")
N_STATES = len(STATE_NAMES)
N_CONTROLS = len(CONTROL_NAMES)

#: smoothing of |v_rel| (m/s): keeps derivatives finite at lift-off, where v_rel = 0
_SPEED_EPSILON = 1e-3
#: smoothing of sin(alpha) in the lift direction (-)
_SIN_ALPHA_EPSILON = 1e-9


@dataclass(frozen=True)
class Propulsion:
    """What is burning in a phase, lumped: totals over every engine lit."""

    vacuum_thrust: float = 0.0    # N at full throttle
    exit_area: float = 0.0        # m^2 (sum over engines): thrust loss = exit_area * p_ambient
    mass_flow: float = 0.0        # kg/s at full throttle

    @property
    def burning(self) -> bool:
        return self.vacuum_thrust > 0

    def thrust(self, ambient_pressure: float = 0.0) -> float:
        """Full-throttle thrust (N) at ``ambient_pressure`` (Pa): vacuum thrust less the exit-area loss."""
        return self.vacuum_thrust - self.exit_area * ambient_pressure


@dataclass(frozen=True)
class FlightConditions:
    """Derived quantities along the trajectory (all CasADi expressions or numbers)."""

    altitude: Numeric
    air_velocity: Numeric
    air_speed: Numeric
    mach: Numeric
    dynamic_pressure: Numeric
    alpha: Numeric
    thrust: Numeric
    aero_force: Numeric
    body_axis: Numeric


class PointMassDynamics:
    """The ascent equations of motion for one vehicle over one Earth and atmosphere.

    ``launch_frame`` is the 3x3 matrix whose columns are the launch frame's axes X_L (up), Y_L and
    Z_L (downrange) in ECI, i.e. the transpose of :func:`ascentopt.frames.launch_frame_matrix`;
    the attitude angles are measured in it (:func:`ascentopt.frames.body_axis_from_pitch_yaw`:
    pitch in the launch plane from downrange toward up, yaw out of the plane). It may be a 3x3
    SX symbol (one NLP point function for every launch azimuth, :mod:`ascentopt.optimal.point`).
    """

    def __init__(self, earth: Earth, atmosphere: Atmosphere, aero: AerodynamicModel, reference_area: float,
                 launch_frame: Numeric) -> None:
        self.earth = earth
        self.atmosphere = atmosphere
        self.aero = aero
        self.reference_area = reference_area
        self.launch_frame = (launch_frame if isinstance(launch_frame, ca.SX)
                             else ca.DM(np.asarray(launch_frame, dtype=float)))
        self._outputs_functions: dict[Propulsion, ca.Function] = {}

    # -- pieces -----------------------------------------------------------------------------
    def body_axis(self, pitch: Numeric, yaw: Numeric) -> Numeric:
        """Unit body axis in ECI from pitch and yaw in the launch-point inertial frame."""
        return ca.mtimes(self.launch_frame, body_axis_from_pitch_yaw(pitch, yaw))

    def flight_conditions(self, state: Numeric, control: Numeric, propulsion: Propulsion) -> FlightConditions:
        r, v = state[0:3], state[3:6]
        x_b = self.body_axis(state[7], state[8])
        altitude = self.earth.altitude(r)
        air_velocity = self.earth.air_relative_velocity(r, v)
        air_speed = ca.sqrt(ca.dot(air_velocity, air_velocity) + _SPEED_EPSILON ** 2)
        v_hat = air_velocity / air_speed
        cos_alpha = ca.dot(x_b, v_hat)
        x_perp = x_b - cos_alpha * v_hat                   # part of x_b normal to the airflow
        sin_alpha = ca.sqrt(ca.dot(x_perp, x_perp) + _SIN_ALPHA_EPSILON ** 2)
        alpha = ca.atan2(sin_alpha, cos_alpha)
        density, pressure, speed_of_sound = air_properties(self.atmosphere, altitude)
        mach = air_speed / speed_of_sound
        q = 0.5 * density * air_speed ** 2
        axial, normal, _ = self.aero.coefficients(mach, alpha, propulsion.burning)
        drag_coefficient = axial * cos_alpha + normal * sin_alpha
        lift_coefficient = normal * cos_alpha - axial * sin_alpha
        aero_force = q * self.reference_area * (-drag_coefficient * v_hat
                                                + lift_coefficient * x_perp / sin_alpha)
        throttle = control[2]
        thrust = (throttle * propulsion.vacuum_thrust
                  - propulsion.exit_area * pressure) if propulsion.burning else 0
        return FlightConditions(altitude, air_velocity, air_speed, mach, q, alpha, thrust, aero_force, x_b)

    def derivatives(self, state: Numeric, control: Numeric, propulsion: Propulsion) -> Numeric:
        """d(state)/dt in SI (CasADi column of length 9)."""
        return self.evaluate(state, control, propulsion)[0]

    def path_outputs(self, state: Numeric, control: Numeric, propulsion: Propulsion) -> dict[str, Numeric]:
        """Quantities that path limits and results need (SI)."""
        return self.evaluate(state, control, propulsion)[1]

    def evaluate(self, state: Numeric, control: Numeric, propulsion: Propulsion) -> tuple[Numeric, dict[str, Numeric]]:
        """(d(state)/dt, path outputs) from one evaluation of the flight conditions."""
        r, v, mass = state[0:3], state[3:6], state[6]
        fc = self.flight_conditions(state, control, propulsion)
        acceleration = self.earth.gravity(r) + (fc.thrust * fc.body_axis + fc.aero_force) / mass
        mass_rate = -control[2] * propulsion.mass_flow
        xdot = ca.vertcat(v, acceleration, mass_rate, control[0], control[1])
        outputs = {
            "altitude": fc.altitude,
            "air_speed": fc.air_speed,
            "mach": fc.mach,
            "dynamic_pressure": fc.dynamic_pressure,
            "alpha": fc.alpha,
            "q_alpha": fc.dynamic_pressure * fc.alpha,
            "axial_acceleration": (fc.thrust + ca.dot(fc.aero_force, fc.body_axis)) / mass,
            "thrust": fc.thrust,
        }
        return xdot, outputs

    # -- compiled functions (built once per propulsion setting) ------------------------------
    def outputs_function(self, propulsion: Propulsion) -> ca.Function:
        """(x, u) -> the path outputs, by name, for ``propulsion`` (built once per setting)."""
        function = self._outputs_functions.get(propulsion)
        if function is None:
            x = ca.SX.sym("x", N_STATES)
            u = ca.SX.sym("u", N_CONTROLS)
            out = self.path_outputs(x, u, propulsion)
            function = ca.Function("outputs", [x, u], list(out.values()), ["x", "u"], list(out.keys()))
            if len(self._outputs_functions) >= 64:      # bounded, as the lru_cache it replaces
                self._outputs_functions.clear()
            self._outputs_functions[propulsion] = function
        return function
