"""Rigid-body 6-DOF equations of motion in ECI Cartesian coordinates.

State (13, SI): ECI position r (m), ECI velocity v (m/s), the attitude quaternion q = (e0, e1,
e2, e3) of the body relative to ECI (scalar first; ``matrix_from_quaternion(q)`` is C_b_i, the
ECI-to-body matrix, so ``v_body = C_b_i @ v_eci``, the convention of :mod:`ascentopt.quaternions`),
and the body angular velocity w relative to inertial space in body axes (rad/s).

Inputs: the external force F_b (N) and moment M_b (N m) about the centre of mass in body axes
(aerodynamics, thrust; gravity is added here), the mass m (kg), the inertia tensor I (3x3, kg m^2,
about the centre of mass in body axes, products of inertia allowed: I = [[Ixx, -Ixy, -Ixz], ...])
and optionally its rate dI/dt (3x3, kg m^2/s; zero when omitted).

Equations (one formula each)::

    dr/dt = v
    dv/dt = g(r) + C_b_i^T F_b / m                         g: the shared Earth model's gravity
    dq/dt = quaternion_rate(q, w)                          thesis eq. 2.20
    I dw/dt = M_b - w x (I w) - (dI/dt) w                  thesis eq. 2.22, generalised

The last line is Euler's equation with the inertia-rate term of d(I w)/dt = M_b; it reduces to
the classical rigid body for constant inertia. It treats the vehicle as a closed body whose
inertia changes: no jet-damping or internal-flow terms.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..frames import matrix_from_quaternion, quaternion_rate
from ..models.earth import Earth
from ..symbolic import Numeric, as_column, as_matrix3

__all__ = [
    "STATE_NAMES", "STATE_UNITS", "N_STATES",
    "rigid_body_derivative", "rigid_body_function", "packed_rigid_body_function", "RigidBody",
    "inertia_tensor", "angular_momentum_inertial", "rotational_kinetic_energy",
]

STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "e0", "e1", "e2", "e3", "wx", "wy", "wz")
STATE_UNITS = ("m", "m", "m", "m/s", "m/s", "m/s", "-", "-", "-", "-", "rad/s", "rad/s", "rad/s")
N_STATES = len(STATE_NAMES)

POSITION = slice(0, 3)
VELOCITY = slice(3, 6)
QUATERNION = slice(6, 10)
BODY_RATES = slice(10, 13)


def inertia_tensor(ixx: float, iyy: float, izz: float, ixy: float = 0.0, ixz: float = 0.0,
                   iyz: float = 0.0) -> np.ndarray:
    """3x3 inertia tensor from moments and products of inertia (kg m^2).

    Products with the usual sign convention ``Ixy = integral(x y dm)``, so the tensor carries
    ``-Ixy`` off the diagonal: ``[[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]]``.
    """
    return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]], dtype=float)


def rigid_body_derivative(state: Numeric, force_body: Numeric, moment_body: Numeric, mass: Numeric, inertia: Numeric,
                          inertia_rate: Numeric | None = None, earth: Earth | None = None) -> Numeric:
    """Time derivative (13x1) of the 6-DOF state; CasADi expressions or DM numbers.

    ``earth`` supplies the gravity g(r) (default ``Earth.wgs84()``: J2 on the WGS-84 ellipsoid).
    See the module docstring for the equations and frames.
    """
    earth = Earth.wgs84() if earth is None else earth
    x = as_column(state, N_STATES)
    position, velocity = x[POSITION], x[VELOCITY]
    quaternion, w = x[QUATERNION], x[BODY_RATES]
    force = as_column(force_body, 3)
    moment = as_column(moment_body, 3)
    inertia = as_matrix3(inertia)
    body_from_eci = matrix_from_quaternion(quaternion)

    acceleration = earth.gravity(position) + ca.mtimes(body_from_eci.T, force) / mass
    angular_momentum_body = ca.mtimes(inertia, w)
    net_moment = moment - ca.cross(w, angular_momentum_body)
    if inertia_rate is not None:
        net_moment = net_moment - ca.mtimes(as_matrix3(inertia_rate), w)
    angular_acceleration = ca.solve(inertia, net_moment)
    return ca.vertcat(velocity, acceleration, quaternion_rate(quaternion, w), angular_acceleration)


@functools.lru_cache(maxsize=16)
def rigid_body_function(earth: Earth | None = None) -> ca.Function:
    """Compiled ``casadi.Function`` of :func:`rigid_body_derivative` (built once per Earth, cached).

    ``f(state[13], force_body[3], moment_body[3], mass, inertia[3x3], inertia_rate[3x3]) ->
    state_dot[13]``; pass a zero ``inertia_rate`` for constant inertia.
    """
    earth = Earth.wgs84() if earth is None else earth
    state = ca.SX.sym("state", N_STATES)
    force = ca.SX.sym("force_body", 3)
    moment = ca.SX.sym("moment_body", 3)
    mass = ca.SX.sym("mass")
    inertia = ca.SX.sym("inertia", 3, 3)
    inertia_rate = ca.SX.sym("inertia_rate", 3, 3)
    derivative = rigid_body_derivative(state, force, moment, mass, inertia, inertia_rate, earth)
    return ca.Function("rigid_body", [state, force, moment, mass, inertia, inertia_rate],
                       [derivative],
                       ["state", "force_body", "moment_body", "mass", "inertia", "inertia_rate"],
                       ["state_dot"])


#: Length of the packed input of :func:`packed_rigid_body_function`.
PACKED_INPUT_SIZE = N_STATES + 3 + 3 + 1 + 9 + 9


@functools.lru_cache(maxsize=16)
def packed_rigid_body_function(earth: Earth | None = None) -> ca.Function:
    """:func:`rigid_body_function` with one input vector (38): state, force, moment, mass, inertia
    and inertia rate (both 3x3 column-major) concatenated. About three times cheaper to call from
    Python than the six-input form, which matters for forward simulation."""
    function = rigid_body_function(earth)
    packed = ca.SX.sym("packed", PACKED_INPUT_SIZE)
    split = np.cumsum([0, N_STATES, 3, 3, 1, 9, 9])
    parts = [packed[split[k]:split[k + 1]] for k in range(6)]
    parts[4] = ca.reshape(parts[4], 3, 3)
    parts[5] = ca.reshape(parts[5], 3, 3)
    return ca.Function("rigid_body_packed", [packed], [function(*parts)])


class RigidBody:
    """Numeric front end of the compiled equations for forward simulation (numpy in, numpy out)."""

    def __init__(self, earth: Earth | None = None) -> None:
        self.earth = Earth.wgs84() if earth is None else earth
        self.function = packed_rigid_body_function(self.earth)

    def derivative(self, state: np.ndarray, force_body: np.ndarray, moment_body: np.ndarray, mass: float,
                   inertia: np.ndarray, inertia_rate: np.ndarray | None = None) -> np.ndarray:
        """State derivative as a flat numpy array (13,)."""
        inertia = np.asarray(inertia, dtype=float).reshape(3, 3)
        inertia_rate = (np.zeros(9) if inertia_rate is None
                        else np.asarray(inertia_rate, dtype=float).reshape(3, 3).ravel(order="F"))
        packed = np.concatenate([np.asarray(state, dtype=float).ravel(),
                                 np.asarray(force_body, dtype=float).ravel(),
                                 np.asarray(moment_body, dtype=float).ravel(),
                                 [float(mass)], inertia.ravel(order="F"), inertia_rate])
        return np.asarray(self.function(packed), dtype=float).ravel()


def angular_momentum_inertial(state: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """Angular momentum about the centre of mass in ECI components, C_b_i^T I w (numeric)."""
    x = np.asarray(state, dtype=float).ravel()
    body_from_eci = np.asarray(matrix_from_quaternion(x[QUATERNION]), dtype=float)
    return body_from_eci.T @ (np.asarray(inertia, dtype=float) @ x[BODY_RATES])


def rotational_kinetic_energy(state: np.ndarray, inertia: np.ndarray) -> float:
    """Rotational kinetic energy w^T I w / 2 (J, numeric)."""
    w = np.asarray(state, dtype=float).ravel()[BODY_RATES]
    return 0.5 * float(w @ np.asarray(inertia, dtype=float) @ w)
