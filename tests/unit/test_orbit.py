"""Tests of ascentopt.orbit: elements <-> state, terminal residuals, launch azimuth."""

import math

import casadi as ca
import numpy as np
import pytest

from ascentopt import orbit as ob
from ascentopt.errors import ModelError

MU = 3.986004418e14           # m^3/s^2, WGS-84
RNG = np.random.default_rng(7)
deg = math.radians


def angle_error(a, b):
    """|a - b| modulo 2 pi."""
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def elements(a, e, i, raan, argp, nu):
    return ob.OrbitalElements(a, e, i, raan, argp, nu)


def round_trip(el):
    r, v = ob.state_from_elements(el, MU)
    back = ob.elements_from_state(r, v, MU)
    for name in ("semi_major_axis", "eccentricity", "inclination", "raan", "argument_of_perigee", "true_anomaly"):
        assert np.isfinite(getattr(back, name)), name
    for name in ("raan", "argument_of_perigee", "true_anomaly"):
        assert 0.0 <= getattr(back, name) < 2 * math.pi
    r2, v2 = ob.state_from_elements(back, MU)
    np.testing.assert_allclose(r2, r, rtol=0, atol=1e-6 * np.linalg.norm(r))
    np.testing.assert_allclose(v2, v, rtol=0, atol=1e-6 * np.linalg.norm(v))
    return back


# -- elements_from_state -----------------------------------------------------------------

def test_vallado_example_2_5():
    # Vallado, Fundamentals of Astrodynamics and Applications (4th ed.), Example 2-5 (RV2COE), km and km/s.
    # Printed: p = 11067.790 km, a = 36127.343 km, e = 0.832853, i = 87.870 deg, RAAN = 227.89 deg,
    # argp = 53.38 deg, nu = 92.335 deg. Exact arithmetic on the printed (rounded) r, v gives
    # p = 11067.798, a = 36127.338, i = 87.8691: agreement to ~1e-6 relative / 1e-3 deg.
    el = ob.elements_from_state([6524.834, 6862.875, 6448.296], [4.901327, 5.533756, -1.976341], 398600.4418)
    assert el.semi_latus_rectum == pytest.approx(11067.790, rel=1e-6)
    assert el.semi_major_axis == pytest.approx(36127.343, rel=1e-6)
    assert el.eccentricity == pytest.approx(0.832853, abs=1e-6)
    assert math.degrees(el.inclination) == pytest.approx(87.870, abs=1e-3)
    assert math.degrees(el.raan) == pytest.approx(227.89, abs=0.01)
    assert math.degrees(el.argument_of_perigee) == pytest.approx(53.38, abs=0.01)
    assert math.degrees(el.true_anomaly) == pytest.approx(92.335, abs=1e-3)


def test_random_elliptic_round_trips():
    for _ in range(200):
        el = elements(RNG.uniform(6.6e6, 4.2e7), RNG.uniform(0.001, 0.95), RNG.uniform(0.01, math.pi - 0.01),
                      *RNG.uniform(0, 2 * math.pi, 3))
        back = round_trip(el)
        assert back.semi_major_axis == pytest.approx(el.semi_major_axis, rel=1e-11)
        assert back.eccentricity == pytest.approx(el.eccentricity, abs=1e-11)
        assert back.inclination == pytest.approx(el.inclination, abs=1e-11)
        for name in ("raan", "argument_of_perigee", "true_anomaly"):
            assert angle_error(getattr(back, name), getattr(el, name)) < 1e-9, name


def test_hyperbolic_round_trip():
    el = elements(-2.0e7, 1.5, deg(30), deg(40), deg(50), deg(60))
    back = round_trip(el)
    assert back.semi_major_axis == pytest.approx(-2.0e7, rel=1e-11)
    assert back.apogee_radius == math.inf and back.period(MU) == math.inf


@pytest.mark.parametrize("ecc", [1e-9, 1e-6])
def test_near_circular_round_trip(ecc):
    # argp and nu separately are only as good as the direction of a tiny e_vec (~1e-16 / e rad);
    # their sum (argument of latitude) is exact.
    el = elements(6.9e6, ecc, deg(51.6), deg(100), deg(30), deg(200))
    back = round_trip(el)
    assert back.eccentricity == pytest.approx(ecc, abs=1e-14)
    assert angle_error(back.argument_of_latitude, el.argument_of_latitude) < 1e-12
    assert angle_error(back.argument_of_perigee, el.argument_of_perigee) < 1e-15 / ecc * 1e3
    assert angle_error(back.raan, el.raan) < 1e-12


@pytest.mark.parametrize("inclination", [1e-9, math.pi - 1e-9])
def test_near_equatorial_round_trip(inclination):
    # raan alone is good to ~1e-16 / sin(i); the longitude of perigee raan + argp (raan - argp for a
    # retrograde orbit, which is measured about h ~ -z) is exact.
    el = elements(8.0e6, 0.1, inclination, deg(80), deg(40), deg(10))
    back = round_trip(el)
    assert back.inclination == pytest.approx(inclination, abs=1e-14)
    sign = 1.0 if inclination < 1 else -1.0
    assert angle_error(back.raan + sign * back.argument_of_perigee, el.raan + sign * el.argument_of_perigee) < 1e-12
    assert angle_error(back.raan, el.raan) < 1e-5
    assert angle_error(back.true_anomaly, el.true_anomaly) < 1e-12


def test_exactly_equatorial_and_circular_conventions():
    radius, longitude = 7.0e6, deg(123)
    speed = math.sqrt(MU / radius)
    r = radius * np.array([math.cos(longitude), math.sin(longitude), 0.0])
    v = speed * np.array([-math.sin(longitude), math.cos(longitude), 0.0])
    el = ob.elements_from_state(r, v, MU)                 # circular equatorial prograde: true longitude
    assert (el.inclination, el.raan, el.argument_of_perigee) == (0.0, 0.0, 0.0)
    assert el.eccentricity < 1e-15
    assert el.true_anomaly == pytest.approx(longitude, abs=1e-14)
    retro = ob.elements_from_state(r, -v, MU)             # retrograde: measured about h = -z
    assert retro.inclination == pytest.approx(math.pi) and retro.raan == 0.0
    assert retro.true_anomaly == pytest.approx(2 * math.pi - longitude, abs=1e-13)
    round_trip(elements(7.0e6, 0.0, math.pi, 0.0, 0.0, deg(33)))
    # exactly circular, inclined: argp = 0, nu = argument of latitude
    inclined = round_trip(elements(7.0e6, 0.0, deg(45), deg(10), deg(70), deg(20)))
    assert inclined.argument_of_perigee == 0.0
    assert inclined.true_anomaly == pytest.approx(deg(90), abs=1e-12)
    # exactly equatorial, elliptic: raan = 0, argp = longitude of perigee
    flat = round_trip(elements(9.0e6, 0.2, 0.0, deg(30), deg(50), deg(70)))
    assert flat.raan == 0.0 and flat.argument_of_perigee == pytest.approx(deg(80), abs=1e-12)


def test_vectorised_rows_match_single_calls():
    els = [elements(7e6 + 1e5 * k, 0.01 * k, deg(10 * k + 1), deg(20 * k), deg(30 * k), deg(40 * k)) for k in range(5)]
    states = [ob.state_from_elements(el, MU) for el in els]
    batch = ob.elements_from_state(np.array([s[0] for s in states]), np.array([s[1] for s in states]), MU)
    for k, (r, v) in enumerate(states):
        single = ob.elements_from_state(r, v, MU)
        assert batch.true_anomaly[k] == pytest.approx(single.true_anomaly, abs=1e-15)
        assert batch.semi_major_axis[k] == pytest.approx(single.semi_major_axis, rel=1e-15)
    from_dm = ob.elements_from_state(ca.DM(states[1][0]), ca.DM(states[1][1]), MU)     # CasADi columns accepted
    assert from_dm.true_anomaly == pytest.approx(batch.true_anomaly[1], abs=1e-15)
    r_batch, _ = ob.state_from_elements(batch, MU)
    np.testing.assert_allclose(r_batch, [s[0] for s in states], atol=1e-6)


def test_derived_quantities():
    el = elements(7.0e6, 0.1, 0.5, 0, 0, 0)
    assert el.perigee_radius == pytest.approx(6.3e6) and el.apogee_radius == pytest.approx(7.7e6)
    assert el.semi_latus_rectum == pytest.approx(7.0e6 * 0.99)
    # Geostationary radius 42164.17 km has a period of one sidereal day, 86164.09 s.
    assert elements(42164.17e3, 0, 0, 0, 0, 0).period(MU) == pytest.approx(86164.09, abs=0.5)


def test_rectilinear_state_raises():
    with pytest.raises(ModelError):
        ob.elements_from_state([7e6, 0, 0], [100.0, 0, 0], MU)


# -- CasADi residuals ---------------------------------------------------------------------

TARGETS = [
    (7.0e6, 0.05, deg(51.6), deg(120), deg(45)),
    (2.4e7, 0.7, deg(28.5), deg(10), deg(180)),
    (6.8e6, 0.0, 0.0, 0.0, 0.0),                        # circular equatorial
    (6.8e6, 0.0, math.pi, 0.0, 0.0),                    # circular equatorial retrograde
    (7.5e6, 1e-7, deg(98), deg(300), deg(10)),          # near-circular sun-synchronous-like
]


def _state_jacobian(function):
    """CasADi Function (r, v) -> jacobian of ``function(r, v)`` w.r.t. the 6-state."""
    x = ca.SX.sym("x", 6)
    expr = function(x[0:3], x[3:6])
    return ca.Function("J", [x], [ca.jacobian(expr, x)]), ca.Function("f", [x], [expr])


@pytest.mark.parametrize("target", TARGETS)
def test_orbit_target_residuals_vanish_along_the_target_orbit(target):
    a, e, i, raan, argp = target
    for nu in np.linspace(0, 2 * math.pi, 7, endpoint=False):
        r, v = ob.state_from_elements(elements(a, e, i, raan, argp, nu), MU)
        res = np.asarray(ob.orbit_target_residuals(r, v, MU, a, e, i, raan, argp)).ravel()
        assert res.shape == (5,)
        np.testing.assert_allclose(res, 0.0, atol=1e-13)
        terms = ob.orbit_target_residual_terms(r, v, MU, a, e, i, raan, argp)
        for key, value in terms.items():
            np.testing.assert_allclose(np.asarray(value, dtype=float).ravel(), 0.0, atol=1e-12, err_msg=key)


@pytest.mark.parametrize("target", TARGETS)
def test_orbit_target_residuals_jacobian_has_full_rank(target):
    a, e, i, raan, argp = target
    jac, _ = _state_jacobian(lambda r, v: ob.orbit_target_residuals(r, v, MU, a, e, i, raan, argp))
    r, v = ob.state_from_elements(elements(a, e, i, raan, argp, 0.4), MU)
    scale = np.diag(np.concatenate([np.full(3, np.linalg.norm(r)), np.full(3, np.linalg.norm(v))]))
    j = np.asarray(jac(np.concatenate([r, v]))) @ scale           # dimensionless state
    assert np.all(np.isfinite(j))
    singular_values = np.linalg.svd(j, compute_uv=False)
    assert singular_values[-1] > 1e-2 * singular_values[0]          # 5 independent, well-conditioned rows
    # the full 7-term set (h, e_vec, energy) has rank 5 only
    full, _ = _state_jacobian(lambda rr, vv: ca.vertcat(*[
        term for key, term in ob.orbit_target_residual_terms(rr, vv, MU, a, e, i, raan, argp).items()
        if key in ("angular_momentum", "eccentricity", "energy")]))
    assert np.linalg.matrix_rank(np.asarray(full(np.concatenate([r, v]))) @ scale, tol=1e-9) == 5


def test_orbit_target_residuals_detect_a_wrong_plane():
    a, e, i, raan, argp = TARGETS[0]
    r, v = ob.state_from_elements(elements(a, e, i, raan + deg(0.1), argp, 1.0), MU)
    assert np.max(np.abs(np.asarray(ob.orbit_target_residuals(r, v, MU, a, e, i, raan, argp)))) > 1e-4


def test_circular_orbit_residuals():
    radius = 6.678e6
    for nu in (0.0, 2.0, 4.0):
        r, v = ob.state_from_elements(elements(radius, 0.0, deg(51.6), deg(30), 0.0, nu), MU)
        residuals = ob.circular_orbit_residuals(r, v, MU, radius, deg(51.6))
        np.testing.assert_allclose(np.asarray(residuals).ravel(), 0, atol=1e-14)
    r, v = ob.state_from_elements(elements(radius, 0.01, deg(51.6), deg(30), 0.0, 1.0), MU)
    assert np.max(np.abs(np.asarray(ob.circular_orbit_residuals(r, v, MU, radius)))) > 1e-3
    # circular equatorial: finite jacobian (with and without the inclination row)
    r, v = ob.state_from_elements(elements(radius, 0.0, 0.0, 0.0, 0.0, 1.0), MU)
    for inclination in (None, 0.0):
        jac, f = _state_jacobian(lambda rr, vv, i=inclination: ob.circular_orbit_residuals(rr, vv, MU, radius, i))
        x = np.concatenate([r, v])
        np.testing.assert_allclose(np.asarray(f(x)).ravel(), 0, atol=1e-14)
        assert np.all(np.isfinite(np.asarray(jac(x))))
    jac, _ = _state_jacobian(lambda rr, vv: ob.circular_orbit_residuals(rr, vv, MU, radius))
    assert np.linalg.matrix_rank(np.asarray(jac(x)), tol=1e-12) == 3
    # documented limitation: the scalar inclination row h_z/|h| - cos(i) has a zero gradient at i = 0
    jac, _ = _state_jacobian(lambda rr, vv: ob.circular_orbit_residuals(rr, vv, MU, radius, 0.0))
    assert np.max(np.abs(np.asarray(jac(x))[3])) < 1e-15


def test_apsides_residuals():
    rp, ra, inc = 6.578e6, 6.978e6, deg(28.5)
    a, e = (rp + ra) / 2, (ra - rp) / (ra + rp)
    for nu in (0.0, 1.5, 3.0, 5.0):
        r, v = ob.state_from_elements(elements(a, e, inc, deg(40), deg(70), nu), MU)
        np.testing.assert_allclose(np.asarray(ob.apsides_residuals(r, v, MU, rp, ra, inc)).ravel(), 0, atol=1e-14)
    r, v = ob.state_from_elements(elements(rp, 0.0, 0.0, 0.0, 0.0, 0.3), MU)   # circular equatorial
    jac, f = _state_jacobian(lambda rr, vv: ob.apsides_residuals(rr, vv, MU, rp, rp, 0.0))
    x = np.concatenate([r, v])
    np.testing.assert_allclose(np.asarray(f(x)).ravel(), 0, atol=1e-14)
    assert np.all(np.isfinite(np.asarray(jac(x))))
    # documented limitation: for r_p = r_a the two rows are parallel (use circular_orbit_residuals)
    jac, _ = _state_jacobian(lambda rr, vv: ob.apsides_residuals(rr, vv, MU, rp, rp))
    assert np.linalg.matrix_rank(np.asarray(jac(x)) * np.r_[[rp] * 3, [7.8e3] * 3], tol=1e-9) == 1
    with pytest.raises(ModelError):
        ob.apsides_residuals(r, v, MU, 7e6, 6.9e6)


def test_basic_vectors():
    r, v = ob.state_from_elements(elements(7e6, 0.2, 0.3, 0.4, 0.5, 0.6), MU)
    np.testing.assert_allclose(np.asarray(ob.angular_momentum(r, v)).ravel(), np.cross(r, v))
    e_vec = np.asarray(ob.eccentricity_vector(r, v, MU)).ravel()
    assert np.linalg.norm(e_vec) == pytest.approx(0.2, abs=1e-13)
    assert float(ob.specific_energy(r, v, MU)) == pytest.approx(-MU / (2 * 7e6), rel=1e-13)
    p_hat, q_hat, w_hat = (np.asarray(x).ravel() for x in ob.perifocal_basis(0.3, 0.4, 0.5))
    np.testing.assert_allclose(e_vec / 0.2, p_hat, atol=1e-12)
    np.testing.assert_allclose(np.cross(p_hat, q_hat), w_hat, atol=1e-15)


# -- launch azimuth -----------------------------------------------------------------------

def test_launch_azimuth_due_east_when_inclination_equals_latitude():
    # seed 001 eq. (15): psi_0 = arcsin(cos i / cos phi_0) = arcsin(1) = 90 deg
    assert math.degrees(ob.launch_azimuth(deg(28.5), deg(28.5))) == pytest.approx(90.0, abs=1e-6)


def test_launch_azimuth_baikonur_iss():
    # i = 51.6 deg from phi_0 = 45.6 deg: arcsin(cos 51.6 / cos 45.6) = arcsin(0.88779) = 62.60 deg (inertial).
    azimuth = math.degrees(ob.launch_azimuth(deg(51.6), deg(45.6)))
    assert azimuth == pytest.approx(62.596, abs=1e-3)
    assert math.degrees(ob.launch_azimuth(deg(51.6), deg(45.6), descending=True)) == pytest.approx(180 - azimuth)


def test_launch_azimuth_unreachable_inclination_raises():
    with pytest.raises(ModelError, match=r"inclination 10 deg .* latitude 28\.5 deg"):
        ob.launch_azimuth(deg(10), deg(28.5))
    with pytest.raises(ModelError):
        ob.launch_azimuth(deg(175), deg(28.5))


def test_launch_azimuth_retrograde_wraps():
    azimuth = math.degrees(ob.launch_azimuth(deg(98), deg(34.6)))     # sun-synchronous, north-west
    assert 270 < azimuth < 360
    assert math.degrees(ob.launch_azimuth(deg(98), deg(34.6), descending=True)) == pytest.approx(540 - azimuth)


@pytest.mark.parametrize("inclination, latitude, descending", [
    (deg(51.6), deg(45.6), False), (deg(28.5), deg(28.5), False), (deg(98), deg(34.6), True), (deg(60), deg(5), True)])
def test_launch_azimuth_rotating_adds_up_to_the_inertial_velocity(inclination, latitude, descending):
    omega, radius, v_orbit = 7.292115e-5, 6378137.0, 7784.0
    inertial = ob.launch_azimuth(inclination, latitude, descending)
    relative = ob.launch_azimuth_rotating(inclination, latitude, v_orbit, omega, radius, descending)
    # Earth-relative velocity along `relative` plus the site's eastward speed must point along `inertial`.
    site = omega * radius * math.cos(latitude)
    rel_dir = np.array([math.sin(relative), math.cos(relative)])          # (east, north)
    target = np.array([math.sin(inertial), math.cos(inertial)])
    # solve |v_rel| rel_dir + (site, 0) = v_orbit target in least squares and check the residual
    speed, *_ = np.linalg.lstsq(rel_dir[:, None], v_orbit * target - [site, 0.0], rcond=None)
    assert np.allclose(speed[0] * rel_dir + [site, 0.0], v_orbit * target, atol=1e-6)
    assert speed[0] > 0


def test_launch_azimuth_rotating_baikonur_value():
    # 62.60 deg inertial -> 61.45 deg Earth-relative for v_orb = 7784 m/s (the site adds 325 m/s eastward).
    value = math.degrees(ob.launch_azimuth_rotating(deg(51.6), deg(45.6), 7784.0))
    assert value == pytest.approx(61.45, abs=0.01)


def test_flight_path_angle_from_geometry():
    # velocity 30 deg above the local horizontal, by construction: v = 1 km/s (sin 30, cos 30, 0)
    # at r = (7000 km, 0, 0); a radial velocity is 90 deg, a horizontal one 0
    r = np.array([7.0e6, 0.0, 0.0])
    v = 1e3 * np.array([0.5, math.sqrt(3.0) / 2.0, 0.0])
    assert math.degrees(ob.flight_path_angle(r, v)) == pytest.approx(30.0, abs=1e-12)
    columns = ob.flight_path_angle(np.column_stack([r, r, r]),
                                   np.column_stack([v, [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]))
    assert np.degrees(columns) == pytest.approx([30.0, 90.0, 0.0], abs=1e-12)
    rs, vs = ca.SX.sym("r", 3), ca.SX.sym("v", 3)
    f = ca.Function("f", [rs, vs], [ob.flight_path_angle(rs, vs)])
    assert math.degrees(float(f(r, v))) == pytest.approx(30.0, abs=1e-12)
