"""Physical plausibility rules of the mission loader: each refuses an input no physics allows and
says why; each accepts the values just inside its bound.

Sources of the numbers:
- the breakup rotation rate sqrt(mu/R^3) of the Earth is 2 pi / (the Schuler period, 84.4 min):
  Schuler 1923; 84.4 min in any inertial-navigation text (e.g. Titterton & Weston, "Strapdown
  Inertial Navigation Technology", 2nd ed., 2004, sec. 12.2.3);
- on an ellipse the flight-path angle is largest at the ends of the minor axis (r = a), where
  sin(gamma) = e: Bate, Mueller & White, "Fundamentals of Astrodynamics", 1971, sec. 1.8;
- thesis_300km.toml: Hsiao 2010 Table 3.2 (stage 1: 16400 kg of propellant at Isp 250 s for
  60 s); delta_iii.toml: Betts 2010 Example 6.15 (e = 0.7308).
"""

from __future__ import annotations

import math
import re

import pytest

from tests.unit.test_problem_validation import apsides, drop, loads, mission, put, rejects

SCHULER_PERIOD_S = 84.4 * 60.0


# -- Earth rotation ------------------------------------------------------------------------------------

def _breakup_rate_in(message: str) -> float:
    """The breakup rate a message states (``... sqrt(mu/R^3) = 0.00124 rad/s ...``)."""
    return float(re.search(r"sqrt\(mu/R\^3\) = ([0-9.e+-]+) ", message).group(1))


def test_rotation_at_the_breakup_rate_is_refused():
    error = rejects(put(mission(), "environment.rotation_rate_rad_s", 1000.0), "environment.rotation_rate_rad_s",
                    "1000 rad/s is not below the breakup rate sqrt(mu/R^3) = ")
    assert str(error).endswith("rad/s of this body: its equator would move faster than a circular orbit at its "
                               "surface, so gravity could not hold it together")
    assert _breakup_rate_in(str(error)) == pytest.approx(2 * math.pi / SCHULER_PERIOD_S, rel=2e-3)
    # one turn in 84 min spins faster than the Schuler period allows; one in 85 min does not
    rejects(put(mission(), "environment.rotation_rate_rad_s", 2 * math.pi / (84.0 * 60.0)),
            "environment.rotation_rate_rad_s", "0.00124666 rad/s is not below the breakup rate")
    problem = loads(put(mission(), "environment.rotation_rate_rad_s", 2 * math.pi / (85.0 * 60.0)))
    assert problem.earth.rotation_rate == pytest.approx(2 * math.pi / SCHULER_PERIOD_S, rel=0.01)


def test_rotation_in_the_users_unit():
    error = rejects(put(mission(), "environment.rotation_rate_deg_s", 1.0), "environment.rotation_rate_deg_s",
                    "1 deg/s is not below the breakup rate sqrt(mu/R^3) = ")
    assert _breakup_rate_in(str(error)) == pytest.approx(360.0 / SCHULER_PERIOD_S, rel=2e-3)


# -- flight-path angle against the target kind --------------------------------------------------------------

def test_a_circular_target_has_no_flight_path_angle():
    rejects(put(mission(), "target.flight_path_angle_deg", 45.0), "target.flight_path_angle_deg",
            "45 deg on a circular target: a circular orbit is horizontal everywhere (flight-path angle 0); "
            "remove flight_path_angle")
    rejects(put(mission(), "target.flight_path_angle_deg", -0.001), "target.flight_path_angle_deg",
            "-0.001 deg on a circular target")
    assert loads(put(mission(), "target.flight_path_angle_deg", 0.0)).target.flight_path_angle == 0.0


def test_an_ellipse_never_flies_steeper_than_asin_e():
    # 200 x 2000 km: e = 1800 / (2 x 6378.137 + 2200) = 0.1203513
    e = 1800.0 / (2 * 6378.137 + 2200.0)
    steepest = math.degrees(math.asin(e))
    data = apsides(200.0, 2000.0)
    rejects(put(data, "target.flight_path_angle_deg", steepest + 0.01), "target.flight_path_angle_deg",
            f"{steepest + 0.01:g} deg: an orbit of eccentricity 0.120351 never flies steeper than "
            "atan(e/sqrt(1-e^2)) = 6.91235 deg")
    assert loads(put(apsides(200.0, 2000.0), "target.flight_path_angle_deg", -(steepest - 0.01))).target
    # Delta III's GTO, e = 0.7308: at most asin(0.7308) = 46.96 deg
    rejects(put(mission("delta_iii"), "target.flight_path_angle_deg", 47.0), "target.flight_path_angle_deg",
            "47 deg: an orbit of eccentricity 0.7308 never flies steeper than")
    assert loads(put(mission("delta_iii"), "target.flight_path_angle_deg", 46.9)).target.flight_path_angle


def test_a_flight_path_angle_and_an_insertion_altitude_must_agree():
    e = 1800.0 / (2 * 6378.137 + 2200.0)
    at_minor_axis = math.degrees(math.asin(e))           # r = a: 1100 km up
    data = put(apsides(200.0, 2000.0), "target.insertion_altitude_km", 1100.0)
    assert loads(put(data, "target.flight_path_angle_deg", at_minor_axis)).target.flight_path_angle
    rejects(put(data, "target.flight_path_angle_deg", 3.0), "target.flight_path_angle_deg",
            "3 deg contradicts insertion_altitude, where this orbit flies at +-6.91235 deg; give one of the two")
    # at an apsis every orbit is horizontal
    data = put(apsides(200.0, 2000.0), "target.insertion_altitude_km", 200.0)
    rejects(put(data, "target.flight_path_angle_deg", 3.0), "target.flight_path_angle_deg",
            "3 deg contradicts an insertion at an apsis, where every orbit is horizontal")
    assert loads(put(data, "target.flight_path_angle_deg", 0.0)).target.insertion_radius


# -- burn times and specific impulse ---------------------------------------------------------------------

ENGINE = "vehicle.stages[2].engine"


def test_a_burn_time_of_9_2e18_s_is_refused():
    rejects(put(mission(), ENGINE + ".burn_time_s", 9.2e18), ENGINE + ".burn_time_s",
            "must be at most 100000 s, got 9.2e+18 (27.8 h: no ascent burns that long)")
    rejects(put(drop(mission(), ENGINE + ".burn_time_s"), ENGINE + ".burn_time_min", 1700.0), ENGINE + ".burn_time_min",
            "must be at most 1666.67 min, got 1700")


def test_a_derived_burn_time_is_bounded_too():
    # stage 3: 480 kg at Isp 250 s; 1 mN of thrust empties it in g0 Isp m / T = 1.18e9 s
    rejects(put(mission(), ENGINE, {"isp_s": 250.0, "vacuum_thrust_N": 1e-3}), ENGINE,
            "g0 x Isp x propellant mass / vacuum thrust gives a burn time of 1.1768e+09 s, longer than "
            "100000 s (27.8 h): the thrust is too small for the propellant")


def test_a_derived_isp_is_bounded_like_a_given_one():
    # stage 1: T = 670.121 kN for 60 s burns 16400 kg at Isp 250 s; 1000 times the thrust is 250000 s
    rejects(put(mission(), "vehicle.stages[0].engine", {"vacuum_thrust_kN": 670121.083, "burn_time_s": 60.0}),
            "vehicle.stages[0].engine", "vacuum thrust x burn time / (g0 x propellant mass) gives Isp = 250000 s, "
            "above the 10000 s of any rocket engine (electric propulsion included)")
    rejects(put(mission(), "vehicle.stages[0].engine.isp_s", 20000.0), "vehicle.stages[0].engine.isp_s",
            "must be at most 10000 s, got 20000 (above every rocket engine, electric propulsion included)")


# -- the launch azimuth at a pole ----------------------------------------------------------------------------

def test_a_fixed_azimuth_at_a_pole_is_refused():
    rejects(put(mission(), "launch_site.latitude_deg", 90.0), "launch_site.azimuth_deg",
            "a launch azimuth is undefined at a pole (|latitude| above 89.99 deg: every direction points south); "
            "remove it and give the target's inclination_deg (90 deg from a pole)")
    rejects(put(mission(), "launch_site.latitude_deg", -89.995), "launch_site.azimuth_deg",
            "a launch azimuth is undefined at a pole (|latitude| above 89.99 deg: every direction points north)")
    assert loads(put(mission(), "launch_site.latitude_deg", 89.99)).launch_site.azimuth == pytest.approx(math.pi / 2)


def test_from_a_pole_the_inclination_sets_the_plane():
    data = put(drop(mission(), "launch_site.azimuth_deg"), "launch_site.latitude_deg", 90.0)
    rejects(data, "target.inclination_deg", "is required for a launch from a pole (the launch plane must come "
                                            "from the inclination: an azimuth is undefined there)")
    problem = loads(put(data, "target.inclination_deg", 90.0))
    assert problem.launch_site.azimuth is None and problem.target.inclination == pytest.approx(math.pi / 2)


# -- the atmosphere ---------------------------------------------------------------------------------------------

def test_an_atmosphere_denser_than_water_is_refused():
    rejects(put(mission("delta_iii"), "environment.sea_level_density_kg_m3", 1500.0),
            "environment.sea_level_density_kg_m3",
            "must be at most 1000 kg/m3, got 1500 (denser than liquid water)")
    assert loads(put(mission("delta_iii"), "environment.sea_level_density_kg_m3", 65.0)).atmosphere
