"""Tests of ascentopt.dynamics.rigid_body (the 6-DOF equations of motion).

Checks against closed-form mechanics: torque-free motion of an asymmetric body conserves the
inertial angular momentum and the rotational kinetic energy (Goldstein, Classical Mechanics,
sec. 5.5); a constant body rate turns the attitude about a fixed axis, q(t) = q0 (x) (cos(|w| t/2),
sin(|w| t/2) w/|w|) (thesis eq. 2.20 integrated); with the inertia-rate term, I w about a principal
axis stays constant (d(I w)/dt = M = 0); the translation is the shared gravity plus the rotated
body force.
"""

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ascentopt.dynamics.rigid_body import (
    N_STATES,
    RigidBody,
    angular_momentum_inertial,
    inertia_tensor,
    packed_rigid_body_function,
    rigid_body_derivative,
    rigid_body_function,
    rotational_kinetic_energy,
)
from ascentopt.frames import matrix_from_quaternion, quaternion_multiply, quaternion_normalize
from ascentopt.models.earth import Earth

RTOL = 1e-12
#: an asymmetric body with products of inertia (kg m^2), positive definite
ASYMMETRIC_INERTIA = inertia_tensor(2.0, 3.5, 4.2, ixy=0.3, ixz=-0.2, iyz=0.15)
#: no force, no moment (read-only: it is a shared default)
NO_LOAD = np.zeros(3)
NO_LOAD.setflags(write=False)


def state(position=(7.0e6, 0.0, 0.0), velocity=(0.0, 7.5e3, 0.0), quaternion=(1.0, 0.0, 0.0, 0.0),
          rates=(0.0, 0.0, 0.0)):
    q = np.asarray(quaternion, dtype=float)
    return np.concatenate([position, velocity, q / np.linalg.norm(q), rates])


def fly(body, x0, duration, force=NO_LOAD, moment=NO_LOAD, inertia=ASYMMETRIC_INERTIA,
        inertia_of_time=None, times=None):
    def rhs(t, x):
        if inertia_of_time is None:
            return body.derivative(x, force, moment, 1.0, inertia)
        current, rate = inertia_of_time(t)
        return body.derivative(x, force, moment, 1.0, current, rate)
    return solve_ivp(rhs, (0.0, duration), x0, method="DOP853", rtol=RTOL, atol=1e-13,
                     t_eval=times)


def test_inertia_tensor_carries_negative_products():
    tensor = inertia_tensor(1.0, 2.0, 3.0, ixy=0.1, ixz=0.2, iyz=0.3)
    np.testing.assert_array_equal(tensor, [[1.0, -0.1, -0.2], [-0.1, 2.0, -0.3], [-0.2, -0.3, 3.0]])


def test_torque_free_asymmetric_body_conserves_momentum_and_energy():
    body = RigidBody(Earth("spherical", rotation_rate=0.0))
    x0 = state(quaternion=(0.9, 0.1, -0.3, 0.2), rates=(1.2, -0.7, 2.1))
    result = fly(body, x0, 20.0, times=np.linspace(0, 20, 201))
    assert result.success
    momentum = np.array([angular_momentum_inertial(x, ASYMMETRIC_INERTIA) for x in result.y.T])
    energy = np.array([rotational_kinetic_energy(x, ASYMMETRIC_INERTIA) for x in result.y.T])
    # the body rates change a lot (the motion is not trivial) ...
    assert np.ptp(result.y[10:13], axis=1).max() > 0.5
    # ... but H (inertial) and T are constant to the integrator's tolerance
    np.testing.assert_allclose(momentum, np.broadcast_to(momentum[0], momentum.shape),
                               rtol=0, atol=1e-9 * np.linalg.norm(momentum[0]))
    np.testing.assert_allclose(energy, energy[0], rtol=1e-9)
    # and the quaternion stays a unit quaternion without renormalisation
    np.testing.assert_allclose(np.linalg.norm(result.y[6:10], axis=0), 1.0, atol=1e-10)


@pytest.mark.parametrize("rates", [(0.3, -1.1, 0.8), (0.0, 0.0, 2.5), (5.0, 0.0, 0.0)])
def test_constant_body_rate_gives_the_analytic_quaternion(rates):
    """Isotropic body, no moment: w is constant and q(t) = q0 (x) exp(w t / 2)."""
    body = RigidBody(Earth("spherical", rotation_rate=0.0))
    q0 = np.array([0.8, -0.2, 0.5, 0.1]) / np.linalg.norm([0.8, -0.2, 0.5, 0.1])
    w = np.asarray(rates)
    times = np.linspace(0.0, 10.0, 11)
    result = fly(body, state(quaternion=q0, rates=w), 10.0, inertia=np.eye(3) * 3.0, times=times)
    speed = np.linalg.norm(w)
    for t, x in zip(times, result.y.T):
        half = 0.5 * speed * t
        turn = np.r_[np.cos(half), np.sin(half) * w / speed]
        expected = np.asarray(quaternion_multiply(q0, turn)).ravel()
        np.testing.assert_allclose(x[6:10], expected, atol=1e-10)
        np.testing.assert_allclose(x[10:13], w, atol=1e-12)


def test_gyroscopic_moment_holds_a_constant_rate_on_an_asymmetric_body():
    """M = w x (I w) cancels the gyroscopic term: w stays constant, q turns about a fixed axis."""
    body = RigidBody(Earth("spherical", rotation_rate=0.0))
    w = np.array([0.4, -0.9, 1.3])
    result = fly(body, state(rates=w), 5.0, moment=np.cross(w, ASYMMETRIC_INERTIA @ w),
                 times=[5.0])
    np.testing.assert_allclose(result.y[10:13, -1], w, atol=1e-11)
    half = 0.5 * np.linalg.norm(w) * 5.0
    expected = np.r_[np.cos(half), np.sin(half) * w / np.linalg.norm(w)]
    np.testing.assert_allclose(result.y[6:10, -1], expected, atol=1e-10)


def test_inertia_rate_term_keeps_the_principal_axis_momentum():
    """I(t) decreasing (a burning stage), no moment: I dw/dt = -dI/dt w, so I(t) w(t) = I(0) w(0)."""
    body = RigidBody(Earth("spherical", rotation_rate=0.0))
    start, rate = np.diag([1.0, 40.0, 40.0]), np.diag([-0.01, -0.6, -0.6])

    def inertia_of_time(t):
        return start + rate * t, rate

    w0 = np.array([0.0, 0.02, 0.0])
    result = fly(body, state(rates=w0), 30.0, inertia_of_time=inertia_of_time, times=[30.0])
    inertia_end = start + rate * 30.0
    np.testing.assert_allclose(inertia_end @ result.y[10:13, -1], start @ w0, rtol=1e-10)
    # without the term the rate would not change at all
    plain = fly(body, state(rates=w0), 30.0, inertia=start, times=[30.0])
    np.testing.assert_allclose(plain.y[10:13, -1], w0, rtol=1e-12)


def test_translation_is_shared_gravity_plus_rotated_body_force():
    earth = Earth.wgs84()
    body = RigidBody(earth)
    q = np.array([0.7, 0.1, -0.5, 0.5]) / np.linalg.norm([0.7, 0.1, -0.5, 0.5])
    x = state(position=(4.0e6, 3.0e6, 3.5e6), velocity=(-100.0, 200.0, 7000.0), quaternion=q)
    force, mass = np.array([1.0e5, -2.0e4, 3.0e4]), 2500.0
    derivative = body.derivative(x, force, np.zeros(3), mass, ASYMMETRIC_INERTIA)
    body_from_eci = np.asarray(matrix_from_quaternion(q))
    gravity = np.asarray(earth.gravity(x[0:3])).ravel()
    np.testing.assert_allclose(derivative[0:3], x[3:6])
    np.testing.assert_allclose(derivative[3:6], gravity + body_from_eci.T @ force / mass, rtol=1e-13)
    np.testing.assert_allclose(derivative[10:13], 0.0, atol=1e-15)


def test_compiled_function_is_cached_and_matches_the_expression():
    earth = Earth.wgs84()
    assert rigid_body_function(earth) is rigid_body_function(earth)
    assert packed_rigid_body_function(earth) is packed_rigid_body_function(earth)
    x = state(quaternion=(0.9, 0.1, -0.3, 0.2), rates=(0.1, 0.2, -0.3))
    force, moment, mass = [10.0, -5.0, 2.0], [0.5, -0.2, 0.1], 80.0
    rate = np.diag([-0.1, -0.2, -0.2])
    expression = rigid_body_derivative(x, force, moment, mass, ASYMMETRIC_INERTIA, rate, earth)
    compiled = rigid_body_function(earth)(x, force, moment, mass, ASYMMETRIC_INERTIA, rate)
    np.testing.assert_allclose(np.asarray(compiled).ravel(), np.asarray(expression).ravel(), rtol=1e-14)
    numeric = RigidBody(earth).derivative(x, force, moment, mass, ASYMMETRIC_INERTIA, rate)
    np.testing.assert_allclose(numeric, np.asarray(expression).ravel(), rtol=1e-14)


def test_equations_accept_casadi_symbols():
    x = ca.SX.sym("x", N_STATES)
    inertia = ca.SX.sym("I", 3, 3)
    expression = rigid_body_derivative(x, ca.SX.zeros(3), ca.SX.zeros(3), ca.SX.sym("m"), inertia)
    assert isinstance(expression, ca.SX) and expression.shape == (N_STATES, 1)
    # MX graphs too (the NLP transcriptions build MX)
    y = ca.MX.sym("y", N_STATES)
    assert rigid_body_derivative(y, [0, 0, 0], [0, 0, 0], 1.0, np.eye(3)).shape == (N_STATES, 1)


def test_quaternion_normalisation_is_not_required_for_the_frame_matrix():
    """matrix_from_quaternion divides by |q|^2, so a drifted q gives the same translation."""
    body = RigidBody(Earth("spherical", rotation_rate=0.0))
    q = np.asarray(quaternion_normalize([0.6, 0.2, 0.3, -0.7])).ravel()
    force = np.array([3.0, -1.0, 2.0])
    unit = body.derivative(state(quaternion=q), force, np.zeros(3), 1.0, np.eye(3))
    drifted_state = state(quaternion=q)
    drifted_state[6:10] *= 1.001
    drifted = body.derivative(drifted_state, force, np.zeros(3), 1.0, np.eye(3))
    np.testing.assert_allclose(drifted[3:6], unit[3:6], rtol=1e-13)
