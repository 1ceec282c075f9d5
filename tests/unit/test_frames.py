"""Tests of ascentopt.frames and ascentopt.quaternions.

Sources: the thesis (seed 000) eqs. (2.1)-(2.3) and (2.14)-(2.21); the Newton paper (seed 001)
section 1 for the pitch/yaw angles. Where the thesis is internally inconsistent the test says which
equation is wrong and gives the numeric counter-example.
"""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ascentopt import frames as fr
from ascentopt import quaternions as qt

RNG = np.random.default_rng(20240611)


def arr(value):
    return np.asarray(ca.DM(value) if not isinstance(value, np.ndarray) else value, dtype=float)


def vec(value):
    return arr(value).ravel()


def random_euler(count=20):
    """(roll, yaw, pitch) with |yaw| < 80 deg (away from the gimbal lock at 90 deg)."""
    roll = RNG.uniform(-math.pi, math.pi, count)
    yaw = RNG.uniform(-1.4, 1.4, count)
    pitch = RNG.uniform(-math.pi, math.pi, count)
    return list(zip(roll, yaw, pitch))


def assert_rotation(matrix):
    m = arr(matrix)
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(m) == pytest.approx(1.0, abs=1e-14)


# -- elementary rotations ----------------------------------------------------------------

@pytest.mark.parametrize("rotation", [fr.rotation_x, fr.rotation_y, fr.rotation_z])
def test_elementary_rotations_are_proper_orthonormal(rotation):
    for angle in RNG.uniform(-7, 7, 10):
        assert_rotation(rotation(angle))


def test_elementary_rotations_match_thesis_T1_T2_T3():
    # eq. (2.14): T1 = [[1,0,0],[0,c,s],[0,-s,c]] (x), T2 = [[c,s,0],[-s,c,0],[0,0,1]] (z),
    # T3 = [[c,0,-s],[0,1,0],[s,0,c]] (y).
    a = 0.3
    c, s = math.cos(a), math.sin(a)
    np.testing.assert_allclose(arr(fr.rotation_x(a)), [[1, 0, 0], [0, c, s], [0, -s, c]], atol=1e-16)
    np.testing.assert_allclose(arr(fr.rotation_z(a)), [[c, s, 0], [-s, c, 0], [0, 0, 1]], atol=1e-16)
    np.testing.assert_allclose(arr(fr.rotation_y(a)), [[c, 0, -s], [0, 1, 0], [s, 0, c]], atol=1e-16)


def test_rotation_z_maps_eci_to_earth_fixed_per_eq_2_1():
    # eq. (2.1): ECI x = R cos(lambda + w t) cos(tau) ...; rotating by w t about z gives the
    # Earth-fixed position at longitude lambda.
    radius, lon, lat, w, t = 6.4e6, 0.7, -0.4, 7.292115e-5, 5000.0
    eci = radius * np.array([math.cos(lon + w * t) * math.cos(lat), math.sin(lon + w * t) * math.cos(lat),
                             math.sin(lat)])
    ecef = radius * np.array([math.cos(lon) * math.cos(lat), math.sin(lon) * math.cos(lat), math.sin(lat)])
    np.testing.assert_allclose(arr(fr.rotation_z(w * t)) @ eci, ecef, atol=1e-8)


# -- ENU and launch frames ----------------------------------------------------------------

def test_enu_matrix_is_right_handed_and_up_is_radial():
    lat, lon = 0.5, -2.0
    m = arr(fr.enu_matrix(lat, lon))
    assert_rotation(m)
    east, north, up = m
    np.testing.assert_allclose(np.cross(east, north), up, atol=1e-15)
    np.testing.assert_allclose(up, [math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    # east is the direction of the Earth's rotational velocity w x r
    omega_cross_r = np.cross([0, 0, 1.0], up)
    np.testing.assert_allclose(east, omega_cross_r / np.linalg.norm(omega_cross_r), atol=1e-15)
    assert north[2] > 0


def test_enu_basis_from_position_equals_enu_matrix_at_geocentric_coordinates():
    lat, lon, radius = -0.9, 2.5, 7.0e6
    position = radius * np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    np.testing.assert_allclose(arr(fr.enu_basis_from_position(position)), arr(fr.enu_matrix(lat, lon)), atol=1e-15)


def test_launch_frame_due_east_from_equator_and_north():
    m = arr(fr.launch_frame_matrix(0.0, 0.0, math.pi / 2))
    np.testing.assert_allclose(m, [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)   # up, south, east
    lat, lon = 0.5, 1.0
    m = arr(fr.launch_frame_matrix(lat, lon, 0.0))
    east, north, up = arr(fr.enu_matrix(lat, lon))
    np.testing.assert_allclose(m, [up, east, north], atol=1e-15)
    assert_rotation(fr.launch_frame_matrix(0.3, -1.2, 1.1))


# -- Euler angles (2.14) ------------------------------------------------------------------

def test_body_from_launch_matrix_is_T3_T2_T1_and_inverts():
    for roll, yaw, pitch in random_euler():
        c = arr(fr.body_from_launch_matrix(roll, yaw, pitch))
        assert_rotation(c)
        expected = arr(fr.rotation_y(pitch)) @ arr(fr.rotation_z(yaw)) @ arr(fr.rotation_x(roll))
        np.testing.assert_allclose(c, expected, atol=1e-15)
        np.testing.assert_allclose(fr.euler_from_matrix(c), (roll, yaw, pitch), atol=1e-12)


def test_positive_thesis_pitch_tilts_nose_uprange():
    # T3 of (2.14): X_b = cos(theta) X'' - sin(theta) Z'', i.e. toward -Z_L (documented sign).
    x_body = arr(fr.body_from_launch_matrix(0.0, 0.0, 0.2))[0]
    assert x_body[2] < 0 and x_body[0] > 0


# -- quaternions (2.19)-(2.21) ------------------------------------------------------------

def test_eq_2_19_gives_the_rotation_of_eq_2_14():
    for angles in random_euler():
        q = qt.quaternion_from_euler(*angles)
        assert float(ca.norm_2(q)) == pytest.approx(1.0, abs=1e-15)
        np.testing.assert_allclose(arr(qt.matrix_from_quaternion(q)), arr(fr.body_from_launch_matrix(*angles)),
                                   atol=1e-14)
        # ... and (2.19) is the product of the three elementary quaternions in sequence order
        roll, yaw, pitch = angles
        product = qt.quaternion_multiply(
            qt.quaternion_multiply([math.cos(roll / 2), math.sin(roll / 2), 0, 0],
                                   [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]),
            [math.cos(pitch / 2), 0, math.sin(pitch / 2), 0])
        np.testing.assert_allclose(vec(product), vec(q), atol=1e-15)


def test_corrected_eq_2_21_inverts_eq_2_19():
    for angles in random_euler():
        np.testing.assert_allclose(qt.euler_from_quaternion(qt.quaternion_from_euler(*angles)), angles, atol=1e-12)
    # scale invariance (a drifting integrated quaternion)
    angles = (0.4, -0.3, 1.2)
    np.testing.assert_allclose(qt.euler_from_quaternion(1.01 * vec(qt.quaternion_from_euler(*angles))), angles,
                               atol=1e-12)


def test_thesis_eq_2_21_as_printed_is_wrong():
    # Thesis (2.21) prints psi = asin(e0 e3 - e1 e2): a pure yaw of 60 deg has e0 = cos 30, e3 = sin 30,
    # so it returns asin(0.433) = 25.66 deg. The matrix of (2.14) has C[1,0] = -sin(psi) and (2.19)'s
    # C[1,0] = 2 (e1 e2 - e0 e3), so the factor 2 is missing: asin(2 e0 e3) = 60 deg.
    e0, e1, e2, e3 = vec(qt.quaternion_from_euler(0.0, math.radians(60), 0.0))
    assert math.degrees(math.asin(e0 * e3 - e1 * e2)) == pytest.approx(25.66, abs=0.01)
    assert math.degrees(qt.euler_from_quaternion([e0, e1, e2, e3])[1]) == pytest.approx(60.0, abs=1e-12)
    # Thesis (2.21) prints phi = atan(2 (e2 e3 + e0 e1) / (e0^2 - e1^2 - e2^2 + e3^2)). For roll 30 deg,
    # pitch 40 deg, yaw 0 that denominator is C_33 = cos(phi) cos(theta), and the formula returns
    # atan(sin 30 / (cos 30 cos 40)) = 37.0 deg. tan(phi) = C_23 / C_22, C_22 = e0^2 - e1^2 + e2^2 - e3^2.
    e0, e1, e2, e3 = vec(qt.quaternion_from_euler(math.radians(30), 0.0, math.radians(40)))
    printed = math.degrees(math.atan(2 * (e2 * e3 + e0 * e1) / (e0**2 - e1**2 - e2**2 + e3**2)))
    cos30, cos40 = math.cos(math.radians(30)), math.cos(math.radians(40))
    assert printed == pytest.approx(math.degrees(math.atan(0.5 / (cos30 * cos40))))
    assert printed == pytest.approx(37.00, abs=0.01)
    assert math.degrees(qt.euler_from_quaternion([e0, e1, e2, e3])[0]) == pytest.approx(30.0, abs=1e-12)


def test_quaternion_from_matrix_round_trip_all_shepperd_branches():
    cases = [vec(qt.quaternion_from_euler(*a)) for a in random_euler(10)]
    # rotations of ~180 deg about x, y, z exercise the three diagonal branches
    cases += [np.array([1e-3, 1, 0, 0]), np.array([1e-3, 0, 1, 0]), np.array([1e-3, 0, 0, 1]),
              np.array([0, 0.6, 0, 0.8])]
    for q in cases:
        q = q / np.linalg.norm(q)
        q = -q if q[0] < 0 else q
        recovered = qt.quaternion_from_matrix(arr(qt.matrix_from_quaternion(q)))
        np.testing.assert_allclose(recovered, q, atol=1e-14)


def test_quaternion_algebra():
    a = vec(qt.quaternion_from_euler(0.3, 0.2, -1.0))
    b = vec(qt.quaternion_from_euler(-1.1, 0.5, 2.0))
    ab = qt.quaternion_multiply(a, b)
    np.testing.assert_allclose(arr(qt.matrix_from_quaternion(ab)),
                               arr(qt.matrix_from_quaternion(b)) @ arr(qt.matrix_from_quaternion(a)), atol=1e-14)
    np.testing.assert_allclose(vec(qt.quaternion_multiply(a, qt.quaternion_conjugate(a))), [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(vec(qt.quaternion_normalize([2.0, 0, 0, 0])), [1, 0, 0, 0])
    assert fr.quaternion_rate is qt.quaternion_rate      # re-exported from frames


def test_quaternion_rate_matches_analytic_exponential_for_constant_rate():
    omega = np.array([0.3, -0.5, 0.8])                  # rad/s, body axes
    q0 = vec(qt.quaternion_from_euler(0.2, -0.4, 1.0))
    q_sym = ca.SX.sym("q", 4)
    rate = ca.Function("rate", [q_sym], [qt.quaternion_rate(q_sym, omega)])
    t_end = 7.0
    sol = solve_ivp(lambda t, q: np.asarray(rate(q)).ravel(), (0, t_end), q0, rtol=1e-10, atol=1e-12)
    angle = np.linalg.norm(omega) * t_end
    exponential = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * omega / np.linalg.norm(omega)])
    np.testing.assert_allclose(sol.y[:, -1], vec(qt.quaternion_multiply(q0, exponential)), atol=1e-9)


# -- Euler kinematics (2.17), (2.18) vs (2.14), (2.20) -------------------------------------

def _symbolic_angles():
    angles = ca.SX.sym("angles", 3)       # roll, yaw, pitch
    return angles, angles[0], angles[1], angles[2]


def test_eq_2_18_inverts_eq_2_17():
    for roll, yaw, pitch in random_euler():
        rates = RNG.normal(size=3)
        body = fr.body_rates_from_euler_rates(roll, yaw, pitch, *rates)
        back = fr.euler_rates_from_body_rates(roll, yaw, pitch, *vec(body))
        np.testing.assert_allclose(vec(back), rates, atol=1e-12)


def test_eq_2_17_matches_the_rotation_matrix_kinematics():
    # Independent check from (2.14): dC/dt = -[omega x] C with omega in body axes.
    angles, roll, yaw, pitch = _symbolic_angles()
    c = fr.body_from_launch_matrix(roll, yaw, pitch)
    dc = ca.Function("dC", [angles], [ca.jacobian(ca.vec(c), angles)])
    cf = ca.Function("C", [angles], [c])
    for point in random_euler(5):
        rates = RNG.normal(size=3)           # (roll_rate, yaw_rate, pitch_rate)
        c_dot = (np.asarray(dc(point)) @ rates).reshape(3, 3, order="F")
        skew = -c_dot @ np.asarray(cf(point)).T
        omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
        np.testing.assert_allclose(vec(fr.body_rates_from_euler_rates(*point, *rates)), omega, atol=1e-12)
    # The thesis's derivation before (2.17) prints the Z_b component as "-sin(psi_E) cos(theta) + psi_E' cos(theta)";
    # the rate phi' is missing and the sign of the X_L expansion is flipped (X_L has +cos(psi) sin(theta) Z_b,
    # row 3 of T3 T2). Counter-example: phi' = 1, psi = 0, theta = 30 deg, other rates 0: the kinematics give
    # r = cos(0) sin(30 deg) = 0.5, the printed expression gives 0. The (2.17) matrix itself is correct.
    r = vec(fr.body_rates_from_euler_rates(0.0, 0.0, math.radians(30), 1.0, 0.0, 0.0))[2]
    printed = -math.sin(0.0) * math.cos(math.radians(30)) + 0.0
    assert r == pytest.approx(0.5) and printed == 0.0


def test_eq_2_18_agrees_with_eq_2_20():
    # d/dt of euler_from_quaternion(q) with q_dot from (2.20) equals the Euler rates from (2.18).
    q = ca.SX.sym("q", 4)
    euler = ca.vertcat(*qt.euler_from_quaternion(q))             # roll, yaw, pitch
    jac = ca.Function("J", [q], [ca.jacobian(euler, q)])
    for point in random_euler(5):
        w = RNG.normal(size=3)
        q0 = vec(qt.quaternion_from_euler(*point))
        from_quaternion = np.asarray(jac(q0)) @ vec(qt.quaternion_rate(q0, w))
        np.testing.assert_allclose(vec(fr.euler_rates_from_body_rates(*point, *w)), from_quaternion, atol=1e-11)


# -- Newton-paper pitch / yaw -------------------------------------------------------------

def test_body_axis_from_pitch_yaw():
    np.testing.assert_allclose(vec(fr.body_axis_from_pitch_yaw(0.0, 0.0)), [0, 0, 1], atol=1e-16)          # downrange
    np.testing.assert_allclose(vec(fr.body_axis_from_pitch_yaw(math.pi / 2, 0.0)), [1, 0, 0], atol=1e-16)  # vertical
    np.testing.assert_allclose(vec(fr.body_axis_from_pitch_yaw(0.3, math.pi / 2)), [0, 1, 0], atol=1e-16)  # +Y_L
    for pitch, yaw in zip(RNG.uniform(-3.1, 3.1, 10), RNG.uniform(-1.5, 1.5, 10)):
        axis = vec(fr.body_axis_from_pitch_yaw(pitch, yaw))
        assert np.linalg.norm(axis) == pytest.approx(1.0)
        assert math.asin(axis[1]) == pytest.approx(yaw)                 # yaw = angle to the launch plane X_L-Z_L
        np.testing.assert_allclose(fr.pitch_yaw_from_body_axis(3.0 * axis), (pitch, yaw), atol=1e-13)
    # with yaw = 0, pitch is the angle between the axis and the horizontal plane Y_L-Z_L
    assert math.asin(vec(fr.body_axis_from_pitch_yaw(0.7, 0.0))[0]) == pytest.approx(0.7)
    # pitch in the launch plane is the regular angle at lift-off: d(axis)/d(yaw) does not vanish when vertical
    angles = ca.SX.sym("a", 2)
    jac = ca.Function("J", [angles], [ca.jacobian(fr.body_axis_from_pitch_yaw(angles[0], angles[1]), angles)])
    assert np.linalg.matrix_rank(np.asarray(jac([math.pi / 2, 0.0]))) == 2
    # a horizontal axis yawed by psi from a launch frame of azimuth A points at azimuth A + psi
    lat, lon, azimuth, yaw = 0.4, 0.1, 1.0, 0.2
    axis_earth = arr(fr.launch_frame_matrix(lat, lon, azimuth)).T @ vec(fr.body_axis_from_pitch_yaw(0.0, yaw))
    east, north, _ = arr(fr.enu_matrix(lat, lon))
    assert math.atan2(axis_earth @ east, axis_earth @ north) == pytest.approx(azimuth + yaw)


# -- velocity frame -------------------------------------------------------------------------

def test_velocity_frame_angles_heading_from_east():
    speed, gamma, heading = fr.velocity_frame_angles([100.0, 0.0, 0.0])
    assert (speed, gamma, heading) == (100.0, 0.0, 0.0)                  # due east: psi = 0
    assert fr.velocity_frame_angles([0.0, 5.0, 0.0])[2] == pytest.approx(math.pi / 2)   # north
    assert fr.heading_azimuth_from_north(0.0) == pytest.approx(math.pi / 2)            # east = azimuth 90
    assert fr.heading_from_azimuth(fr.heading_azimuth_from_north(0.7)) == pytest.approx(0.7)
    v = np.array([3.0, -4.0, 2.0])
    speed, gamma, heading = fr.velocity_frame_angles(v)
    # eq. (2.2)/(2.7): V_E = V cos(gamma) cos(psi), V_N = V cos(gamma) sin(psi), V_U = V sin(gamma)
    np.testing.assert_allclose(speed * np.array([math.cos(gamma) * math.cos(heading),
                                                 math.cos(gamma) * math.sin(heading), math.sin(gamma)]), v)


def test_velocity_frame_matrix_matches_eq_2_3():
    gamma, heading, speed = 0.3, 1.1, 250.0
    m = arr(fr.velocity_frame_matrix(gamma, heading))
    assert_rotation(m)
    assert m[2, 2] == 0.0                                        # Z_Psi in the E-N plane
    cg, sg, cp, sp = math.cos(gamma), math.sin(gamma), math.cos(heading), math.sin(heading)
    eq_2_3 = np.array([[cg * cp, cg * sp, -sg],       # NB: (2.3) prints -sin(gamma) for a_V's U entry, a typo:
                       [-sg * cp / speed, -sg * sp / speed, cg / speed],     # V_dot = a . X_V needs +sin(gamma)
                       [-sp / (speed * cg), cp / (speed * cg), 0.0]])        # (cf. a_V3 = ... - g sin(gamma) in 2.12)
    np.testing.assert_allclose(m[1] / speed, eq_2_3[1])
    np.testing.assert_allclose(-m[2] / (speed * cg), eq_2_3[2], atol=1e-17)
    np.testing.assert_allclose(m[0][:2], eq_2_3[0][:2])
    assert m[0][2] == pytest.approx(-eq_2_3[0][2])


# -- aerodynamic angles ---------------------------------------------------------------------

def test_angle_of_attack_and_sideslip_values():
    x_b, z_b = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])         # y_b = z_b x x_b = +y
    alpha, beta, speed = 0.1, 0.05, 300.0
    v_rel = speed * np.array([math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)])
    total, a, b = fr.angle_of_attack_and_sideslip(x_b, z_b, v_rel, smoothing_speed=0.0)
    assert a == pytest.approx(alpha, abs=1e-14) and b == pytest.approx(beta, abs=1e-14)
    assert total == pytest.approx(math.acos(v_rel[0] / speed), abs=1e-14)
    total, a, b = fr.angle_of_attack_and_sideslip(x_b, z_b, v_rel)     # default eps = 1e-3 m/s
    assert abs(a - alpha) < 1e-8 and abs(total - math.acos(v_rel[0] / speed)) < 1e-8


def test_angle_of_attack_is_differentiable_at_zero_and_axial_flow():
    v = ca.SX.sym("v", 3)
    body_x, body_z = ca.SX.sym("x", 3), ca.SX.sym("z", 3)
    angles = ca.vertcat(*fr.angle_of_attack_and_sideslip(body_x, body_z, v))
    jac = ca.Function("J", [v, body_x, body_z], [ca.jacobian(angles, ca.vertcat(v, body_x, body_z))])
    for v_rel in ([0.0, 0.0, 0.0], [50.0, 0.0, 0.0], [1e-9, 0.0, 0.0]):
        assert np.all(np.isfinite(np.asarray(jac(v_rel, [1, 0, 0], [0, 0, 1]))))


def test_functions_accept_symbols():
    a = ca.SX.sym("a", 3)
    f = ca.Function("f", [a], [ca.vec(fr.body_from_launch_matrix(a[0], a[1], a[2])),
                               qt.quaternion_from_euler(a[0], a[1], a[2])])
    c, q = f([0.1, 0.2, 0.3])
    np.testing.assert_allclose(np.asarray(c).reshape(3, 3, order="F"), arr(fr.body_from_launch_matrix(0.1, 0.2, 0.3)))
    np.testing.assert_allclose(vec(q), vec(qt.quaternion_from_euler(0.1, 0.2, 0.3)), atol=1e-15)
    mx = ca.MX.sym("m", 3)
    assert isinstance(fr.enu_basis_from_position(mx), ca.MX)
