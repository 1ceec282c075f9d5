"""Cross-check of the thesis's spherical equations of motion (seed 000, eqs. 2.2-2.13) against the
Cartesian ones.

Two independent routes to d/dt (lambda, tau, R, V, gamma, psi):

(a) ``ascentopt.dynamics.spherical.spherical_derivatives`` (the thesis's formulas, corrected);
(b) the inertial Cartesian acceleration a = g(r) + F/m, with gravity from the project's
    ``Earth`` and F built here from thrust/drag/lift magnitudes and directions, pushed through the
    CasADi Jacobian of the map (r, v, t) -> (lambda, tau, R, V, gamma, psi):
    d/dt spherical = J_r v + J_v a + J_t.

Where the thesis as printed is wrong, a test quotes the printed equation and shows that it fails
the same cross-check that the corrected one passes.
"""

import math

import casadi as ca
import numpy as np
import pytest

from ascentopt.dynamics import spherical as sph
from ascentopt.dynamics.point_mass import PointMassDynamics, Propulsion
from ascentopt.models.aero import ConstantDrag
from ascentopt.models.atmosphere import ExponentialAtmosphere
from ascentopt.models.earth import Earth

ROTATING_EARTH = Earth(model="spherical-rotating", j2=0.0)
STILL_EARTH = Earth(model="spherical", j2=0.0, rotation_rate=0.0)
N_CASES = 300
#: agreement required: |a - b| <= RTOL |b| + ATOL (ATOL for derivatives that are ~0)
RTOL, ATOL = 1e-9, 1e-12


# -- independent numpy geometry (deliberately not the module's helpers) -----------------------

def enu_rows(latitude, inertial_longitude):
    """Rows E, N, U in ECI components at (latitude, longitude + omega t)."""
    sl, cl = math.sin(inertial_longitude), math.cos(inertial_longitude)
    st, ct = math.sin(latitude), math.cos(latitude)
    return np.array([[-sl, cl, 0.0], [-st * cl, -st * sl, ct], [ct * cl, ct * sl, st]])


def unit(vector):
    return vector / np.linalg.norm(vector)


def random_unit_vector(rng):
    return unit(rng.normal(size=3))


def angles_from_body_axis(body_axis, relative_velocity, position):
    """(alpha, mu, n): total angle of attack, the angle mu (from Y_Gamma toward Z_Psi) and the
    unit normal n of the body axis about the velocity, all from ECI vectors."""
    x_v = unit(relative_velocity)
    up = unit(position)
    y_gamma = unit(up - np.dot(up, x_v) * x_v)
    z_psi = np.cross(x_v, y_gamma)
    normal_part = body_axis - np.dot(body_axis, x_v) * x_v
    alpha = math.atan2(np.linalg.norm(normal_part), np.dot(body_axis, x_v))
    mu = math.atan2(np.dot(normal_part, z_psi), np.dot(normal_part, y_gamma))
    return alpha, mu, unit(normal_part)


def random_case(rng, omega):
    """A random state (ECI and spherical) and a random force set."""
    altitude = rng.uniform(0.0, 500e3)
    radius = ROTATING_EARTH.radius + altitude
    latitude = math.asin(rng.uniform(-1, 1) * math.sin(math.radians(85)))   # |tau| < 85 deg
    inertial_longitude = rng.uniform(-math.pi, math.pi)
    t = rng.uniform(0.0, 6000.0)
    speed = rng.uniform(50.0, 8000.0)
    gamma = rng.uniform(-math.radians(85), math.radians(85))
    psi = rng.uniform(-math.pi, math.pi)
    east, north, up = enu_rows(latitude, inertial_longitude)
    position = radius * up
    relative_velocity = speed * (math.cos(gamma) * math.cos(psi) * east
                                 + math.cos(gamma) * math.sin(psi) * north + math.sin(gamma) * up)
    velocity = relative_velocity + np.cross([0.0, 0.0, omega], position)
    mass = rng.uniform(1e3, 3e5)
    thrust = mass * rng.uniform(0.0, 40.0)
    drag = mass * rng.uniform(0.0, 15.0)
    lift = mass * rng.uniform(-8.0, 8.0)
    body_axis = random_unit_vector(rng)
    alpha, mu, normal = angles_from_body_axis(body_axis, relative_velocity, position)
    force = thrust * body_axis - drag * unit(relative_velocity) + lift * normal
    state = (inertial_longitude - omega * t, latitude, radius, speed, gamma, psi)
    return dict(position=position, velocity=velocity, relative_velocity=relative_velocity, t=t,
                state=state, mass=mass, thrust=thrust, drag=drag, lift=lift, alpha=alpha, mu=mu,
                force=force)


# -- route (b): chain rule through the Cartesian map -------------------------------------------

def chain_rule_function(omega):
    """(r, v, t, a) -> (spherical state, its time derivative) via CasADi Jacobians."""
    r, v, a = ca.SX.sym("r", 3), ca.SX.sym("v", 3), ca.SX.sym("a", 3)
    t = ca.SX.sym("t")
    s = sph.spherical_from_cartesian(r, v, t, omega)
    rate = (ca.mtimes(ca.jacobian(s, r), v) + ca.mtimes(ca.jacobian(s, v), a)
            + ca.jacobian(s, t))
    return ca.Function("chain", [r, v, t, a], [s, rate])


def cartesian_rates(case, earth, chain):
    gravity = np.asarray(earth.gravity(case["position"]), dtype=float).ravel()
    acceleration = gravity + case["force"] / case["mass"]
    state, rate = chain(case["position"], case["velocity"], case["t"], acceleration)
    return np.asarray(state).ravel(), np.asarray(rate).ravel()


def spherical_rates(case, earth, **replace):
    args = dict(thrust=case["thrust"], alpha=case["alpha"], bank_mu=case["mu"], drag=case["drag"],
                lift=case["lift"], mass=case["mass"], mu_gravity=earth.mu, omega=earth.rotation_rate)
    args.update(replace)
    return np.asarray(sph.spherical_derivatives(case["state"], **args)).ravel()


def relative_disagreement(a, b):
    """Per-component |a - b| / (|b| + ATOL / RTOL): <= RTOL means agreement."""
    return np.abs(a - b) / (np.abs(b) + ATOL / RTOL)


def wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


# -- the cross-check ---------------------------------------------------------------------------

@pytest.mark.parametrize("earth", [ROTATING_EARTH, STILL_EARTH], ids=["rotating", "omega=0"])
def test_spherical_equations_match_cartesian(earth):
    rng = np.random.default_rng(20240612)
    chain = chain_rule_function(earth.rotation_rate)
    worst = 0.0
    for _ in range(N_CASES):
        case = random_case(rng, earth.rotation_rate)
        state, rate_b = cartesian_rates(case, earth, chain)
        # the conversion recovers the sampled state (angles modulo 2 pi)
        difference = state - np.asarray(case["state"])
        difference[[0, 5]] = [wrap(difference[0]), wrap(difference[5])]
        assert np.all(np.abs(difference) <= 1e-9 * np.maximum(1.0, np.abs(case["state"])))
        rate_a = spherical_rates(case, earth)
        disagreement = relative_disagreement(rate_a, rate_b)
        worst = max(worst, disagreement.max())
        assert np.all(disagreement <= RTOL), (case["state"], rate_a, rate_b)
    print(f"\nlargest relative disagreement ({earth.model}): {worst:.2e}")


def test_cartesian_from_spherical_inverts_spherical_from_cartesian():
    rng = np.random.default_rng(7)
    omega = ROTATING_EARTH.rotation_rate
    for _ in range(50):
        case = random_case(rng, omega)
        position, velocity = sph.cartesian_from_spherical(case["state"], case["t"], omega)
        assert np.allclose(np.asarray(position).ravel(), case["position"], rtol=0, atol=1e-6)
        assert np.allclose(np.asarray(velocity).ravel(), case["velocity"], rtol=0, atol=1e-9)


def test_applied_force_enu_is_the_force_of_the_test():
    """The module's definition of how T, D, L, alpha, mu enter equals the force built here."""
    rng = np.random.default_rng(11)
    for _ in range(50):
        case = random_case(rng, ROTATING_EARTH.rotation_rate)
        lam, tau, _, _, gamma, psi = case["state"]
        force_enu = np.asarray(sph.applied_force_enu(gamma, psi, case["thrust"], case["alpha"],
                                                     case["mu"], case["drag"], case["lift"])).ravel()
        expected = enu_rows(tau, lam + ROTATING_EARTH.rotation_rate * case["t"]) @ case["force"]
        assert np.allclose(force_enu, expected, rtol=0, atol=1e-9 * np.linalg.norm(expected))


# -- the thesis as printed ---------------------------------------------------------------------

def earth_relative_acceleration_enu(case, earth):
    """ENU components of the acceleration relative to the rotating Earth, from the Cartesian side:
    g + F/m - 2 w x v_rel - w x (w x r), and of its centrifugal and Coriolis parts."""
    w = np.array([0.0, 0.0, earth.rotation_rate])
    r, v_rel = case["position"], case["relative_velocity"]
    gravity = np.asarray(earth.gravity(r), dtype=float).ravel()
    coriolis = -2 * np.cross(w, v_rel)
    centrifugal = -np.cross(w, np.cross(w, r))
    lam, tau = case["state"][0], case["state"][1]
    rows = enu_rows(tau, lam + earth.rotation_rate * case["t"])
    total = gravity + case["force"] / case["mass"] + coriolis + centrifugal
    return rows @ total, rows @ centrifugal, rows @ coriolis


def test_printed_eq_2_2_latitude_rate_fails():
    # Printed (2.2): \dot{\tau} = \frac{V \cos\gamma \sin\psi}{R \cos\tau}
    # Correct:       \dot{\tau} = V cos(gamma) sin(psi) / R
    rng = np.random.default_rng(3)
    chain = chain_rule_function(ROTATING_EARTH.rotation_rate)
    for _ in range(100):
        case = random_case(rng, ROTATING_EARTH.rotation_rate)
        _, rate_b = cartesian_rates(case, ROTATING_EARTH, chain)
        _, tau, R, V, gamma, psi = case["state"]
        printed = V * math.cos(gamma) * math.sin(psi) / (R * math.cos(tau))
        corrected = float(sph.position_rates(R, tau, V, gamma, psi)[1])
        assert relative_disagreement(np.array([corrected]), rate_b[1:2])[0] <= RTOL
        # the printed one is off by the factor 1/cos(tau)
        assert printed == pytest.approx(rate_b[1] / math.cos(tau), rel=1e-9, abs=1e-15)
        if abs(tau) > math.radians(5) and abs(rate_b[1]) > 1e-6:
            assert relative_disagreement(np.array([printed]), rate_b[1:2])[0] > 1e3 * RTOL
            assert abs(printed / rate_b[1] - 1) > 0.99 * (1 / math.cos(tau) - 1)


def printed_eq_2_3(acceleration_enu, V, gamma, psi):
    # Printed (2.3): first row [cos g cos p, cos g sin p, -sin g]; the other rows as implemented.
    cg, sg, cp, sp = math.cos(gamma), math.sin(gamma), math.cos(psi), math.sin(psi)
    matrix = np.array([[cg * cp, cg * sp, -sg],
                       [-sg * cp / V, -sg * sp / V, cg / V],
                       [-sp / (V * cg), cp / (V * cg), 0.0]])
    return matrix @ acceleration_enu


def test_printed_eq_2_3_first_row_fails():
    # Printed (2.3) row 1: a_V = cos(gamma) cos(psi) a_E + cos(gamma) sin(psi) a_N - sin(gamma) a_U.
    # Correct: + sin(gamma) a_U. Route: (V', gamma', psi') = (2.3) applied to the Earth-relative
    # acceleration from the Cartesian side, plus the frame turning (2.11).
    rng = np.random.default_rng(5)
    chain = chain_rule_function(ROTATING_EARTH.rotation_rate)
    printed_failures = 0
    for _ in range(100):
        case = random_case(rng, ROTATING_EARTH.rotation_rate)
        _, rate_b = cartesian_rates(case, ROTATING_EARTH, chain)
        _, tau, R, V, gamma, psi = case["state"]
        acceleration_enu, _, _ = earth_relative_acceleration_enu(case, ROTATING_EARTH)
        a_gammaV, a_psiV = (float(x) for x in sph.transport_terms(R, tau, V, gamma, psi))
        turning = np.array([0.0, a_gammaV, a_psiV])
        corrected = np.array([float(x) for x in sph.velocity_rates_from_enu_acceleration(
            acceleration_enu, V, gamma, psi)]) + turning
        printed = printed_eq_2_3(acceleration_enu, V, gamma, psi) + turning
        assert np.all(relative_disagreement(corrected, rate_b[3:6]) <= RTOL)
        # printed V' is off by -2 sin(gamma) a_U
        assert printed[0] - rate_b[3] == pytest.approx(-2 * math.sin(gamma) * acceleration_enu[2],
                                                       rel=1e-8, abs=1e-9)
        printed_failures += relative_disagreement(printed[:1], rate_b[3:4])[0] > 1e-3
    assert printed_failures >= 95


def test_printed_eq_2_5_centrifugal_up_component_fails():
    # Printed (2.5): a_{U1} = -R \omega^2 \cos\tau \cos\tau.  Correct: +R omega^2 cos^2(tau).
    rng = np.random.default_rng(9)
    omega = ROTATING_EARTH.rotation_rate
    for _ in range(50):
        case = random_case(rng, omega)
        _, tau, R, V, gamma, psi = case["state"]
        _, centrifugal_enu, _ = earth_relative_acceleration_enu(case, ROTATING_EARTH)
        corrected = np.array([float(x) for x in sph.centrifugal_acceleration_enu(R, tau, omega)])
        printed = corrected * np.array([1.0, 1.0, -1.0])
        scale = R * omega ** 2
        assert np.allclose(corrected, centrifugal_enu, rtol=0, atol=1e-12 * scale)
        assert abs(printed[2] - centrifugal_enu[2]) > 0.5 * scale * math.cos(tau) ** 2
        # The thesis's (2.6) (printed, and right) is the corrected (2.3) applied to the corrected
        # (2.5); the printed (2.3) and (2.5) together reproduce a_V1 (the two sign errors cancel)
        # but not a_gamma1, so the printed (2.5) is wrong under either reading of (2.3).
        eq_2_6 = np.array([float(x) for x in sph.centrifugal_terms(R, tau, V, gamma, psi, omega)])
        via_corrected = np.array([float(x) for x in sph.velocity_rates_from_enu_acceleration(
            corrected, V, gamma, psi)])
        both_printed = printed_eq_2_3(printed, V, gamma, psi)
        assert np.allclose(via_corrected, eq_2_6, rtol=1e-12, atol=1e-18)
        assert both_printed[0] == pytest.approx(eq_2_6[0], rel=1e-12, abs=1e-18)
        assert abs(both_printed[1] - eq_2_6[1]) > 1.5 * scale / V * math.cos(tau) ** 2 * math.cos(gamma)


def test_printed_eq_2_9_coriolis_fails():
    # Printed (2.8)-(2.9): 2\omega \times V = det[e_E e_N e_U; 0 w cos(tau) w sin(tau); V_E V_N V_U],
    #   a_{E2} = \omega V(\cos\tau\sin\gamma - \sin\tau\cos\gamma\sin\psi),
    #   a_{N2} = \omega V(\sin\tau\cos\gamma\cos\psi), a_{U2} = -\omega V(\cos\tau\cos\gamma\cos\psi)
    # i.e. omega x V. Correct: the Coriolis acceleration -2 omega x V.
    rng = np.random.default_rng(13)
    omega = ROTATING_EARTH.rotation_rate
    for _ in range(50):
        case = random_case(rng, omega)
        _, tau, _, V, gamma, psi = case["state"]
        _, _, coriolis_enu = earth_relative_acceleration_enu(case, ROTATING_EARTH)
        ct, st = math.cos(tau), math.sin(tau)
        cg, sg, cp, sp = math.cos(gamma), math.sin(gamma), math.cos(psi), math.sin(psi)
        printed = omega * V * np.array([ct * sg - st * cg * sp, st * cg * cp, -ct * cg * cp])
        corrected = np.array([float(x) for x in sph.coriolis_acceleration_enu(V, gamma, psi, tau, omega)])
        scale = 2 * omega * V
        assert np.allclose(corrected, coriolis_enu, rtol=0, atol=1e-12 * scale)
        assert np.allclose(printed, -coriolis_enu / 2, rtol=0, atol=1e-12 * scale)
        # (2.10) as printed is (2.3) applied to -2 omega x V, not to the printed (2.9)
        eq_2_10 = np.array([float(x) for x in sph.coriolis_terms(tau, gamma, psi, omega)])
        via_corrected = np.array([float(x) for x in sph.velocity_rates_from_enu_acceleration(
            corrected, V, gamma, psi)])
        via_printed = np.array([float(x) for x in sph.velocity_rates_from_enu_acceleration(
            printed, V, gamma, psi)])
        assert np.allclose(via_corrected, eq_2_10, rtol=1e-10, atol=1e-16)
        assert np.allclose(via_printed, -eq_2_10 / 2, rtol=1e-10, atol=1e-16)


def test_transport_terms_sign_is_checked_by_the_crosscheck():
    # (2.11) is not legible in the text; flipping the sign of a_psiV must break the cross-check.
    rng = np.random.default_rng(17)
    chain = chain_rule_function(ROTATING_EARTH.rotation_rate)
    failures = 0
    for _ in range(50):
        case = random_case(rng, ROTATING_EARTH.rotation_rate)
        _, rate_b = cartesian_rates(case, ROTATING_EARTH, chain)
        _, tau, R, V, gamma, psi = case["state"]
        rate_a = spherical_rates(case, ROTATING_EARTH)
        a_psiV = float(sph.transport_terms(R, tau, V, gamma, psi)[1])
        flipped = rate_a[5] - 2 * a_psiV
        failures += relative_disagreement(np.array([flipped]), rate_b[5:6])[0] > 1e-6
    assert failures >= 45


# -- the production equations against the spherical form ---------------------------------------

class ConstantCoefficients:
    """Fake aero: constant body-axis C_A, C_N (so there is lift as well as drag)."""

    def __init__(self, axial, normal):
        self.axial, self.normal = axial, normal

    def coefficients(self, mach, alpha, thrusting=True):
        return self.axial + 0 * alpha, self.normal + 0 * alpha, 0 * alpha


@pytest.mark.parametrize("aero", [ConstantCoefficients(0.4, 1.3), ConstantDrag(0.6, 10.0)],
                         ids=["C_A,C_N constant", "ConstantDrag"])
def test_point_mass_dynamics_match_spherical_form(aero):
    rng = np.random.default_rng(23)
    earth = ROTATING_EARTH
    omega = earth.rotation_rate
    atmosphere = ExponentialAtmosphere(1.225, 7200.0)
    reference_area = 10.0
    launch_frame, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    dynamics = PointMassDynamics(earth, atmosphere, aero, reference_area, launch_frame)
    propulsion = Propulsion(vacuum_thrust=2.0e6, exit_area=1.5, mass_flow=700.0)
    chain = chain_rule_function(omega)
    if isinstance(aero, ConstantDrag):
        axial_of, normal_of = (lambda a: 0.6 * math.cos(a)), (lambda a: 0.6 * math.sin(a))
    else:
        axial_of, normal_of = (lambda a: aero.axial), (lambda a: aero.normal)
    worst = 0.0
    for _ in range(100):
        case = random_case(rng, omega)
        pitch, yaw = rng.uniform(-math.pi, math.pi), rng.uniform(-1.2, 1.2)
        throttle = rng.uniform(0.3, 1.0)
        mass = rng.uniform(2e4, 2e5)
        x = np.concatenate([case["position"], case["velocity"], [mass, pitch, yaw]])
        u = np.array([0.01, -0.02, throttle])
        acceleration = np.asarray(dynamics.derivatives(ca.DM(x), ca.DM(u), propulsion)).ravel()[3:6]
        _, rate_b = (np.asarray(z).ravel() for z in chain(case["position"], case["velocity"],
                                                            case["t"], acceleration))
        # the same forces as magnitudes and angles, computed here from the definitions
        altitude = np.linalg.norm(case["position"]) - earth.radius
        body_axis = launch_frame @ np.array([math.cos(yaw) * math.sin(pitch), math.sin(yaw),
                                             math.cos(yaw) * math.cos(pitch)])
        alpha, mu, _ = angles_from_body_axis(body_axis, case["relative_velocity"], case["position"])
        q = 0.5 * float(atmosphere.density(altitude)) * np.dot(case["relative_velocity"],
                                                               case["relative_velocity"])
        c_a, c_n = axial_of(alpha), normal_of(alpha)
        drag = q * reference_area * (c_a * math.cos(alpha) + c_n * math.sin(alpha))
        lift = q * reference_area * (c_n * math.cos(alpha) - c_a * math.sin(alpha))
        thrust = throttle * propulsion.vacuum_thrust - propulsion.exit_area * float(
            atmosphere.pressure(altitude))
        rate_a = np.asarray(sph.spherical_derivatives(
            case["state"], thrust, alpha, mu, drag, lift, mass, earth.mu, omega)).ravel()
        disagreement = relative_disagreement(rate_a, rate_b)
        worst = max(worst, disagreement.max())
        assert np.all(disagreement <= RTOL), (case["state"], rate_a, rate_b)
    print(f"\nlargest relative disagreement (PointMassDynamics): {worst:.2e}")
