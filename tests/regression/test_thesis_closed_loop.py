"""The thesis's closed-loop law (Hsiao 2010, seed 000, chapters 3-5) against the thesis's figures.

What can match and how closely: the vehicles' masses, Isp and burn times are the thesis's
(Tables 3.2, 5.1, 5.2), but the aerodynamics are ascentopt's generic slender-launcher table on a
1.2 m diameter (the thesis gives neither), the dynamics are 3-DOF with the body following the
command (the thesis flies 6-DOF with an attitude controller), and the thesis leaves the kick, the
gain K and the attitude limits open (choices in ascentopt.engineering.closed_loop_law). So:

- what the law's logic fixes is matched tightly: cut-off speed (4.7) exactly, insertion altitude
  and flight-path angle within the thesis's own "< 1 km, < 0.1 deg", the pass/fail pattern of
  Table 5.2 and fig 5.7 exactly;
- what depends on the trajectory (insertion time, the altitude errors without feedback, the loss
  budget) is matched to the tolerance each test states, with its reason.

Thesis inconsistencies found are noted where they bite (search "THESIS ERROR").
"""

import functools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from ascentopt.engineering.closed_loop import (
    THESIS_GAMMA_RATE_BURN,
    THESIS_GAMMA_RATE_COAST,
    fly_closed_loop,
)
from ascentopt.engineering.loss_budget import delta_v_budget
from ascentopt.orbit import elements_from_state
from ascentopt.simulate.forward import FlightModel
from tests.conftest import load, solved


@functools.cache
def model(name):
    return FlightModel(load(name))


@functools.cache
def fly(name, **options):
    """fly_closed_loop, cached: every distinct case is flown once per session."""
    return fly_closed_loop(load(name), model=model(name), **options)


def nominal_300km():
    return fly("thesis_300km")


def altitude_error_km(result):
    return (result.insertion.altitude - result.target_altitude) / 1e3


# -- 5.1.1: the 300 km mission without errors (fig 5.1) -----------------------------------------

def test_300km_reaches_orbit():
    result = nominal_300km()
    assert result.reached_orbit, result.reason
    assert result.cutoff_by_speed and result.propellant_left > 0


def test_300km_insertion_time():
    # thesis: 399.8 s. Ours 398.5 s. Tolerance 5 s (1.3 %): the cut-off time is the stage-3 ignition
    # (3.3) plus the burn to the circular speed, both of which move with the trajectory our
    # generic aero gives (1 s of turn time moves the ignition by 10-20 s, fig 5.4: "~407 s").
    assert nominal_300km().cutoff_time == pytest.approx(399.8, abs=5.0)


def test_300km_insertion_altitude():
    # thesis: 300.02 km. Ours 299.994 km. Tolerance 0.1 km, ten times tighter than the thesis's
    # "< 1 km" claim for the feedback: the altitude loop decides it, not the aero.
    assert nominal_300km().insertion.altitude / 1e3 == pytest.approx(300.02, abs=0.1)


def test_300km_insertion_speed():
    # (4.7) cuts off at the inertial circular speed: 7725.76 m/s at 299.994 km (mu = 3.986004418e14,
    # R = 6378.137 km). THESIS ERROR: fig 5.1 reads 7732 m/s at 300.02 km, but sqrt(GM/R) there is
    # 7725.75 m/s; 7732 m/s is circular at R = 6667.4 km, i.e. a 6367 km Earth, none of the usual
    # radii. Tolerance against the thesis's 7732: 10 m/s (0.13 %); against (4.7): 0.01 m/s.
    result = nominal_300km()
    earth = load("thesis_300km").earth
    circular = math.sqrt(earth.mu / (earth.radius + result.insertion.altitude))
    assert result.insertion.speed == pytest.approx(circular, abs=0.01)
    assert result.insertion.speed == pytest.approx(7732.0, abs=10.0)
    assert math.sqrt(earth.mu / (earth.radius + 300.02e3)) == pytest.approx(7725.75, abs=0.01)


def test_300km_insertion_flight_path_angle():
    # thesis: -0.04 deg. Ours +0.021 deg. Tolerance: |gamma| < 0.1 deg, the thesis's own claim for
    # the feedback (5.1.2); the sign of a few hundredths of a degree is the loop's residual.
    gamma = math.degrees(nominal_300km().insertion.flight_path_angle)
    assert abs(gamma) < 0.1
    assert abs(gamma - (-0.04)) < 0.1


def test_300km_timing_is_the_thesis_s():
    # t1 falls in the second half of stage 2 (section 3.2: "第二階段中後段"), stage 3 ignites at
    # about the t2 = 300 s the thesis assumes in (3.2) (ours 298.9 s; tolerance 10 s)
    result = nominal_300km()
    assert 120.0 > result.turn_time > 110.0
    assert result.ignition_time == pytest.approx(300.0, abs=10.0)


def test_300km_gamma_rates_calibrated_like_the_thesis_s():
    # The thesis measured its gamma rates on its own simulation (section 3.2): -0.0130 rad/s in the
    # burn after the turn, -0.0019 rad/s in the coast. Measured on our vehicle the same way:
    # -0.0106 and -0.0016 rad/s, 18 % and 13 % lower (tolerance 25 %).
    burn, coast = nominal_300km().gamma_rates
    assert burn == pytest.approx(THESIS_GAMMA_RATE_BURN, rel=0.25)
    assert coast == pytest.approx(THESIS_GAMMA_RATE_COAST, rel=0.25)


def test_300km_with_the_thesis_s_own_gamma_rates_misses_orbit():
    # The thesis's rates are its vehicle's: on ours they predict the turn 9 s late (124.6 s; the
    # turn times that reach orbit are ~112-116.5 s) and the 300 km flight runs out of propellant.
    result = fly("thesis_300km", gamma_rates="thesis")
    assert result.turn_time == pytest.approx(124.6, abs=1.0)
    assert not result.reached_orbit and not result.cutoff_by_speed


def test_300km_orbit_period():
    # THESIS ERROR: section 5.1.1 says one revolution takes about 6000 s (fig 5.2). A 300 km
    # circular orbit takes 2 pi sqrt(a^3/mu) = 5431 s (a = 6678.1 km); 6000 s would need a 749 km
    # orbit. Even the Earth-fixed longitude cycle of fig 5.2 (the sub-point comes back to the same
    # longitude after T / (1 - T / T_sidereal)) is 5797 s, not 6000.
    earth = load("thesis_300km").earth
    period = earth.orbit_period(nominal_300km().insertion.semi_major_axis)
    assert period == pytest.approx(5431.0, abs=3.0)
    assert period / (1 - period / 86164.09) == pytest.approx(5797.0, abs=3.0)
    assert abs(period - 6000.0) > 500.0


def test_table_3_1_gravity_turn_only():
    # Table 3.1 (gravity turn only, stages 2+3 = 25 % / 30 % of the lift-off mass): apogee 1006 /
    # 728 km, h(60 s) 36.8 / 31.0 km, payload energy -1536.9 / -1542.0 MJ (30 kg). Interpolated to
    # the Table 3.2 vehicle (27.3 %): 878 km, 33.9 km, -1539.3 MJ. The 15 deg kick gives 887 km,
    # 34.0 km, -1532.6 MJ; tolerances 5 %, 1.5 km, 1 %. THESIS ERROR (text vs table): "25 %: 60 km
    # after stage 1" contradicts the table's 36.8 km at t = 60 s; 60 km is the altitude at the
    # stage-2 ignition (t = 80 s): ours 59.7 km (tolerance 3 km).
    problem = load("thesis_300km")
    result = fly("thesis_300km", turn_time=math.inf)
    flight, mu = result.flight, problem.earth.mu
    x = flight.trajectories[2].states[:, -1]
    r, v = np.linalg.norm(x[0:3]), np.linalg.norm(x[3:6])
    energy = 30.0 * (v ** 2 / 2 - mu / r) / 1e6
    fraction = 7700.0 / 28200.0
    w = (fraction - 0.25) / 0.05

    def table(a, b):
        return a + w * (b - a)
    apogee = elements_from_state(x[0:3], x[3:6], mu).apogee_radius - problem.earth.radius
    assert apogee / 1e3 == pytest.approx(table(1006, 728), rel=0.05)
    time, altitude = flight.series("time"), flight.series("altitude") / 1e3
    assert np.interp(60.0, time, altitude) == pytest.approx(table(36.8, 31.0), abs=1.5)
    assert energy == pytest.approx(table(-1536.9, -1542.0), rel=0.01)
    assert np.interp(80.0, time, altitude) == pytest.approx(60.0, abs=3.0)


# -- 5.1.2: timing errors (figs 5.3-5.6) ----------------------------------------------------------

ERRORS = (-1.0, -0.5, 0.5, 1.0)


def timing_cases(kind, feedback):
    t1 = nominal_300km().turn_time_nominal
    return [fly("thesis_300km", turn_time=t1, altitude_feedback=feedback, **{kind: e}) for e in ERRORS]


def test_turn_time_errors_without_feedback():
    # Fig 5.3: t1 +-1 s without the altitude feedback, "altitude errors may reach ten km".
    # Ours: -17.7, -14.7, +4.1, +9.1 km at -1, -0.5, +0.5, +1 s. Tolerance: worst case 5-25 km
    # (the size depends on the coast the trajectory gives; the thesis reads its figure roughly).
    worst = max(abs(altitude_error_km(r)) for r in timing_cases("turn_time_error_s", False))
    assert 5.0 < worst < 25.0


def test_turn_time_errors_with_feedback():
    # Fig 5.4: with the feedback "the error shrinks to about one km, gamma under 0.1 deg", and all
    # four cases reach the circular speed; the -1 s case cuts off later ("near 407 s"). Ours: errors
    # below 15 m, gamma below 0.06 deg, -1 s cut off at 417 s vs 398 s nominal. Tolerance: 1 km,
    # 0.1 deg (the thesis's claims).
    cases = timing_cases("turn_time_error_s", True)
    for result in cases:
        assert result.reached_orbit, result.reason
        assert abs(altitude_error_km(result)) < 1.0
        assert abs(math.degrees(result.insertion.flight_path_angle)) < 0.1
    assert cases[0].cutoff_time > nominal_300km().cutoff_time


def test_ignition_time_errors_without_feedback():
    # Fig 5.5: t2 +-1 s without the feedback, "errors may reach four or five km". Ours: 2.8-3.4 km
    # (most of it the no-feedback flight's own miss, -3.1 km; the ignition error moves it by
    # 0.3 km per second). Tolerance: worst case 2-8 km. THESIS ERROR (text vs figure): the text of
    # 5.1.2 says "+-5 s" of ignition error, the captions of figs 5.5-5.6 say -1 s ~ +1 s.
    worst = max(abs(altitude_error_km(r)) for r in timing_cases("ignition_time_error_s", False))
    assert 2.0 < worst < 8.0


def test_ignition_time_errors_with_feedback():
    # Fig 5.6: with the feedback "under one km, gamma under 0.1 deg", all reach the speed. Ours: 7 m.
    for result in timing_cases("ignition_time_error_s", True):
        assert result.reached_orbit, result.reason
        assert abs(altitude_error_km(result)) < 1.0
        assert abs(math.degrees(result.insertion.flight_path_angle)) < 0.1
        assert result.ignition_time == pytest.approx(
            result.ignition_time_nominal + result.parameters["ignition_time_error_s"], abs=1e-9)


# -- 5.2: the 400 km vehicle to 300-400 km (Table 5.1, fig 5.7) -------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("altitude_km", [300, 370, 380, 390, 400])
def test_400km_vehicle_at_each_altitude(altitude_km):
    # Fig 5.7: inserted at 400, 390, 380, 370 and 300 km, "each within one km"; the turn time moves
    # earlier for lower orbits (section 5.2). Ours: within 5 m, gamma < 0.05 deg.
    result = fly("thesis_400km", target_altitude=altitude_km * 1e3)
    assert result.reached_orbit, result.reason
    assert abs(altitude_error_km(result)) < 1.0
    assert abs(math.degrees(result.insertion.flight_path_angle)) < 0.1


@pytest.mark.slow
def test_400km_vehicle_turns_earlier_for_lower_orbits():
    times = [fly("thesis_400km", target_altitude=h * 1e3).turn_time for h in (300, 370, 380, 390, 400)]
    assert times == sorted(times)


# -- 5.3.1: propellant fractions (Table 5.2, fig 5.8) ---------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("name", ["thesis_fraction_085", "thesis_fraction_080"])
def test_fractions_that_reach_orbit(name):
    result = fly(name)
    assert result.reached_orbit, result.reason
    assert abs(altitude_error_km(result)) < 1.0


@pytest.mark.slow
def test_fraction_075_does_not_reach_orbit():
    # Table 5.2 / fig 5.8: "when the fraction is 0.75 the speed after burn-out is not enough". Ours:
    # propellant gone 1103 m/s short of the circular speed. The thesis's own estimate (5.9)-(5.11):
    # stage 3 must give 4205.8 m/s, it has 250 g ln(4) = 3399.9 m/s, 806 m/s short.
    result = fly("thesis_fraction_075")
    assert not result.reached_orbit
    assert not result.cutoff_by_speed
    earth = load("thesis_fraction_075").earth
    shortfall = math.sqrt(earth.mu / (earth.radius + result.insertion.altitude)) - result.insertion.speed
    assert shortfall > 500.0


# -- 5.3.2: the delta-v budget --------------------------------------------------------------------

def test_budget_closes_on_the_thesis_flight():
    # ideal - losses (+ centrifugal term, Earth-relative) = achieved change of speed. Ours:
    # 0.06 % (inertial, 4.4 m/s of 7296) and 0.08 % (Earth-relative); the 1 s samples straddle the
    # pitch-over jump at t1. Tolerance: 1 %.
    for frame in ("inertial", "earth-relative"):
        budget = delta_v_budget(nominal_300km().flight, frame=frame)
        assert abs(budget.relative_closure_error) < 0.01, budget.to_dict()


def test_budget_gravity_and_drag_of_the_thesis_example():
    # Section 5.3.2 budgets the fraction-0.75 vehicle (the one that misses orbit) with
    # piecewise-linear gamma (fig 5.10, starting at 90 deg: the Earth-relative gamma) and a
    # triangle of drag (fig 5.11): gravity loss 1837.3 m/s, drag loss 32.9 m/s, thrust delta-v of
    # stages 1-2 4934.4 m/s. Integrated from our flight in the thesis's (Earth-relative) frame:
    # gravity 1882.8 m/s (+2.5 %, tolerance 5 %), stages 1-2 thrust (ideal - steering) 4889.6 m/s
    # (-0.9 %, tolerance 2 %).
    # THESIS ERROR in (5.7): its three integrals are 114.5916 + 27.9623 + 56.2920; evaluated, the
    # second is 35.5941 and the third 55.8161, so its approximation is 9.24 x 206.00 = 1903.5 m/s
    # (ours is within 1.1 % of that; tolerance 3 %). Its fig 5.10 gamma is also discontinuous: the
    # second segment ends at 15 deg, the third starts at 30 deg.
    # Drag: 14.3 m/s, 94 % of it in stage 1 (the thesis: "only the first ~60 s matter"). Its 32.9 m/s
    # comes from its unknown aero and size; ours puts the same 1.2 m body on an 80 t vehicle (the
    # 28 t vehicle loses 40.7 m/s). Tolerance: 10-50 m/s, and > 90 % before 80 s.
    budget = delta_v_budget(fly("thesis_fraction_075").flight, frame="earth-relative")
    assert budget.gravity == pytest.approx(1837.3, rel=0.05)
    assert budget.gravity == pytest.approx(1903.5, rel=0.03)
    thrust_12 = sum(p["ideal_m_s"] - p["steering_m_s"] for p in budget.phases[:3])
    assert thrust_12 == pytest.approx(4934.4, rel=0.02)
    assert 10.0 < budget.drag < 50.0
    assert sum(p["drag_m_s"] for p in budget.phases[:2]) > 0.9 * budget.drag
    assert abs(budget.relative_closure_error) < 0.01


def test_thesis_gravity_loss_integrals():
    # the arithmetic behind the THESIS ERROR above, eq. (5.7)
    first = quad(lambda t: math.sin(math.pi / 2 - math.pi * t / 720), 0, 120)[0]
    second = quad(lambda t: math.sin(math.pi / 3 - math.pi * t / 240), 0, 60)[0]
    third = quad(lambda t: math.sin(math.pi / 6 - math.pi * t / 1320), 0, 240)[0]
    assert first == pytest.approx(114.5916, abs=1e-4)              # as printed
    assert second == pytest.approx(35.5941, abs=1e-4)              # printed: 27.9623
    assert third == pytest.approx(55.8161, abs=1e-4)               # printed: 56.2920
    assert 9.24 * (114.5916 + 27.9623 + 56.2920) == pytest.approx(1837.3, abs=0.1)
    assert 9.24 * (first + second + third) == pytest.approx(1903.5, abs=0.1)


def test_thesis_stage_3_requirement_arithmetic():
    # THESIS ERROR in (5.9)-(5.11): (5.9) gives 9140.2 - 4934.4 = 4205.8 m/s, the text then uses
    # 4305.8 m/s, and (5.10) writes -ln(1 - X) = 1.8128, which is neither 4205.8 / (250 x 9.81) =
    # 1.7149 nor 4305.8 / 2452.5 = 1.7557. X = 0.8275 follows from 4305.8 (1.7557 -> 0.8272); with
    # (5.9)'s own 4205.8 the fraction is 0.8200 and the Isp of (5.11) 309.3 s instead of 316.6 s.
    c = 250 * 9.81
    assert 7700 - 430 + 1837.3 + 32.9 == pytest.approx(9140.2, abs=0.05)     # (5.8) consistent
    assert 9140.2 - 4934.4 == pytest.approx(4205.8, abs=1e-9)                 # (5.9)
    assert 4205.8 / c == pytest.approx(1.7149, abs=1e-4)
    assert 4305.8 / c == pytest.approx(1.7557, abs=1e-4)
    assert 1 - math.exp(-4305.8 / c) == pytest.approx(0.8275, abs=5e-4)        # the thesis's X
    assert 1 - math.exp(-1.8128) == pytest.approx(0.8368, abs=1e-4)           # not its X
    assert 1 - math.exp(-4205.8 / c) == pytest.approx(0.8200, abs=1e-4)
    assert 4305.8 / (math.log(4) * 9.81) == pytest.approx(316.6135, abs=1e-3)  # (5.11) as printed
    assert 4205.8 / (math.log(4) * 9.81) == pytest.approx(309.26, abs=1e-2)


def test_thesis_turn_prediction_sign():
    # THESIS ERROR in (3.2): the coast integrand is printed sin(gamma_t1 - 0.013 (160 - t1)
    # - 0.0019 (160 - t2)); with t2 > 160 that last term is a positive constant, so gamma would be
    # constant and larger in the coast than at its start. The coast rate -0.0019 rad/s (fig 3.6)
    # means -0.0019 (t - 160); ascentopt uses that (tests/unit/test_closed_loop.py checks it).
    gamma_160 = math.radians(15.0)
    printed = gamma_160 - 0.0019 * (160 - 300)
    assert printed > gamma_160


@pytest.mark.slow
def test_budget_of_the_optimizer_result():
    # the same budget from an optimizer result (its series, the mission passed along); the optimum
    # loses ~340 m/s less to gravity than the thesis's law (Earth-relative 1225 vs 1567 m/s)
    result = solved("thesis_300km")
    assert result.success, result.message
    law = delta_v_budget(nominal_300km().flight, frame="earth-relative")
    for frame in ("inertial", "earth-relative"):
        budget = delta_v_budget(result, load("thesis_300km"), frame=frame)
        assert abs(budget.relative_closure_error) < 0.01
    budget = delta_v_budget(result, load("thesis_300km"), frame="earth-relative")
    assert budget.gravity < law.gravity - 200.0
