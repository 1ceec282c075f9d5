"""Unit tests of the Newton iterative design (seed 001): the program's formulas, the angle
conversion, the finite-difference Jacobian, the layout, the history and the failure paths."""

import functools
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from ascentopt.engineering import newton as nw
from ascentopt.engineering import newton_law as nl
from ascentopt.frames import body_axis_from_pitch_yaw, enu_matrix, launch_frame_matrix
from ascentopt.orbit import OrbitalElements, launch_azimuth, state_from_elements
from tests.conftest import load

deg = math.radians


@functools.cache
def designed(name: str, payload: float | None = None):
    return nw.design_newton(load(name), payload_mass=payload)


# -- eq. (8): the program turn -------------------------------------------------------------

@pytest.mark.parametrize("alpha_m, a, t1", [(deg(3.0), 0.2, 5.0), (deg(18.0), 0.43, 5.0), (deg(1.9), 0.17, 10.0)])
def test_alpha_program_is_eq_8(alpha_m, a, t1):
    t = np.linspace(t1, t1 + 60.0, 601)
    z = np.exp(-a * (t - t1))
    np.testing.assert_allclose(nl.alpha_program(t, t1, a, alpha_m), -4 * alpha_m * z * (1 - z), rtol=0, atol=1e-15)
    assert nl.alpha_program(t1, t1, a, alpha_m) == 0.0
    assert nl.alpha_program(t1 - 3.0, t1, a, alpha_m) == 0.0           # vertical before t1
    assert np.all(nl.alpha_program(t[1:], t1, a, alpha_m) < 0)          # nose below the velocity


@pytest.mark.parametrize("alpha_m, a", [(deg(3.0), 0.2), (deg(18.0), 0.43)])
def test_alpha_program_peaks_at_alpha_m_at_ln2_over_a(alpha_m, a):
    t1 = 5.0
    peak_time = t1 + math.log(2) / a
    assert nl.alpha_program(peak_time, t1, a, alpha_m) == pytest.approx(-alpha_m, rel=1e-14)
    t = np.linspace(t1, t1 + 40.0, 400001)
    values = nl.alpha_program(t, t1, a, alpha_m)
    assert t[np.argmin(values)] == pytest.approx(peak_time, abs=1e-4)
    assert values.min() == pytest.approx(-alpha_m, rel=1e-9)


# -- the angles of the paper in the launch frame ---------------------------------------------

@pytest.mark.parametrize("elevation, azimuth, frame_azimuth", [
    (deg(90), deg(60), deg(90)), (deg(45), deg(90), deg(90)), (deg(30), deg(58.6), deg(90)),
    (deg(-20), deg(120), deg(75)), (deg(10), deg(200), deg(10))])
def test_elevation_azimuth_to_launch_frame(elevation, azimuth, frame_azimuth):
    lat, lon = deg(28.5), deg(-80.6)
    axis_launch = nl.body_axis_from_elevation_azimuth(elevation, azimuth, frame_azimuth)
    # the same axis built in ENU from its definition: elevation above the horizontal, azimuth from north
    enu = np.array([math.cos(elevation) * math.sin(azimuth), math.cos(elevation) * math.cos(azimuth),
                    math.sin(elevation)])
    axis_ecef = np.asarray(enu_matrix(lat, lon)).T @ enu
    launch = np.asarray(launch_frame_matrix(lat, lon, frame_azimuth))
    np.testing.assert_allclose(axis_launch, launch @ axis_ecef, atol=1e-14)
    pitch, yaw = nl.launch_frame_attitude(elevation, azimuth, frame_azimuth)
    np.testing.assert_allclose(np.asarray(body_axis_from_pitch_yaw(pitch, yaw)).ravel(), axis_launch, atol=1e-14)
    fast = nl._fast_attitude(elevation, azimuth - frame_azimuth)
    assert fast == pytest.approx((pitch, yaw), abs=1e-14)


def test_in_plane_axis_has_no_yaw():
    pitch, yaw = nl.launch_frame_attitude(deg(37.0), deg(90.0), deg(90.0))
    assert pitch == pytest.approx(deg(37.0), abs=1e-15)
    assert yaw == pytest.approx(0.0, abs=1e-15)


# -- eq. (15): the starting azimuth ----------------------------------------------------------

def test_eq_15_starting_azimuth():
    problem = load("delta_iii")
    problem = replace(problem, target=replace(problem.target, inclination=deg(51.6)))
    result = nw.design_newton(problem, azimuth_start="eq15", max_iterations=0)
    start = result.history[0]["unknowns"]["azimuth_deg"]
    expected = math.degrees(math.asin(math.cos(deg(51.6)) / math.cos(deg(28.5))))
    assert start == pytest.approx(expected, abs=1e-12)
    assert start == pytest.approx(math.degrees(launch_azimuth(deg(51.6), deg(28.5))), abs=1e-12)
    assert not result.converged and "0 Newton iterations" in result.message


def test_rotating_start_is_closer_than_eq_15():
    problem = load("delta_iii")
    problem = replace(problem, target=replace(problem.target, inclination=deg(40.0)))
    eq15 = nw.design_newton(problem, azimuth_start="eq15", max_iterations=0).history[0]["residuals"]
    rotating = nw.design_newton(problem, max_iterations=0).history[0]["residuals"]
    assert abs(rotating["inclination_deg"]) < abs(eq15["inclination_deg"])


def test_inclination_equal_to_latitude_fixes_the_azimuth_due_east():
    # Delta III: i = 28.5 deg = latitude, the smallest inclination; di/dpsi0 = 0 at psi0 = 90 deg
    result = designed("delta_iii")
    assert "azimuth_deg" not in result.history[0]["unknowns"]
    assert result.parameters["azimuth_deg"] == pytest.approx(90.0, abs=1e-12)
    assert abs(result.residuals["inclination_deg"]) < nw.TOLERANCES["inclination_deg"]


# -- finite differences ----------------------------------------------------------------------

def test_forward_difference_jacobian_on_a_smooth_function():
    def func(x):
        return np.array([x[0] ** 2 * x[1], math.sin(x[1]) + math.exp(0.5 * x[2]), x[0] * x[2] ** 3])

    def exact(x):
        return np.array([[2 * x[0] * x[1], x[0] ** 2, 0.0],
                         [0.0, math.cos(x[1]), 0.5 * math.exp(0.5 * x[2])],
                         [x[2] ** 3, 0.0, 3 * x[0] * x[2] ** 2]])

    x = np.array([1.3, -0.4, 0.7])
    for h in (1e-3, 1e-5):
        jac = nw.forward_difference_jacobian(func, x, func(x), [h, h, h])
        np.testing.assert_allclose(jac, exact(x), atol=10 * h)       # O(h) truncation error
    jac = nw.forward_difference_jacobian(func, x, func(x), [1e-7] * 3)
    np.testing.assert_allclose(jac, exact(x), atol=1e-6)


def test_forward_difference_jacobian_is_exact_for_linear_maps():
    a = np.array([[2.0, -1.0], [0.5, 3.0], [1.0, 1.0]])
    jac = nw.forward_difference_jacobian(lambda x: a @ x, np.array([0.3, 0.2]), a @ [0.3, 0.2], [0.1, 0.25])
    np.testing.assert_allclose(jac, a, atol=1e-14)


# -- layout, targets, helpers ------------------------------------------------------------------

def test_thesis_layout_iterates_the_stage_2_rate_and_the_coast():
    layout = nl.ProgramLayout.for_problem(load("thesis_300km"))
    assert layout.stage1 == (0,) and layout.stage1_cutoff == 60.0
    assert layout.case == "coast" and layout.ignition_coast == 3
    assert layout.rate_unknowns() == ("rate_1", "coast")
    assert layout.rate_keys == {1: None, 2: "rate_1", 3: None, 4: "final_rate"}


def test_delta_layout_splits_the_second_stage_burn():
    layout = nl.ProgramLayout.for_problem(load("delta_iii"))
    assert layout.stage1 == (0, 1, 2) and layout.stage1_cutoff == pytest.approx(261.0)
    assert layout.case == "split" and layout.split_phase == 3
    assert layout.rate_unknowns() == ("rate_1", "rate_2")


def test_split_problem_keeps_the_physics():
    problem = load("delta_iii")
    layout = nl.ProgramLayout.for_problem(problem)
    settings = nl.ProgramSettings(t1=5.0, t2=34.0, t3=98.0, a=0.17, cutoff_speed=1e4, azimuth=deg(90))
    split, segments = layout.split_problem(problem, settings)
    assert [m for _, m, _ in segments] == ["vertical", "turn", "gravity", "gravity", "hold", "hold", "upper"]
    fixed = [p.duration for p in split.phases if p.fixed]
    assert sum(fixed) == pytest.approx(261.0, abs=1e-12)
    assert [p.jettison for p in split.phases[:6]] == [(), (), problem.phases[0].jettison, (),
                                                      problem.phases[1].jettison, problem.phases[2].jettison]
    assert split.phases[-1] == problem.phases[-1]


def test_injection_targets():
    delta = load("delta_iii")
    r, v, fpa = nl.injection_target(delta)
    a, e, mu = 24361140.0, 0.7308, delta.earth.mu
    assert r == pytest.approx(a * (1 - e), rel=1e-12)
    assert v == pytest.approx(math.sqrt(mu / a * (1 + e) / (1 - e)), rel=1e-12)
    assert fpa == pytest.approx(0.0, abs=1e-7)
    thesis = load("thesis_300km")
    r, v, fpa = nl.injection_target(thesis)
    assert r == pytest.approx(thesis.earth.radius + 300e3)
    assert v == pytest.approx(math.sqrt(thesis.earth.mu / r), rel=1e-12) and fpa == 0.0


def test_time_to_apogee_is_keplerian():
    mu, a, e = 3.986e14, 7.0e6, 0.1
    r, v = state_from_elements(OrbitalElements(a, e, deg(30), 0.0, 0.0, deg(90)), mu)
    ecc_anomaly = 2 * math.atan(math.sqrt((1 - e) / (1 + e)) * math.tan(deg(45)))
    mean = ecc_anomaly - e * math.sin(ecc_anomaly)
    expected = (math.pi - mean) * math.sqrt(a ** 3 / mu)
    assert nl.time_to_apogee(np.concatenate([r, v]), mu) == pytest.approx(expected, rel=1e-10)
    r, v = state_from_elements(OrbitalElements(a, e, deg(30), 0.0, 0.0, deg(200)), mu)
    assert nl.time_to_apogee(np.concatenate([r, v]), mu) == 0.0        # past apogee


def test_default_stage1_cutoff_angles():
    # theta_1k* = 4 + 1350 / t_1k deg within [5, 35] deg (the program's documented fit), worked by hand
    # from the stage-1 cut-off times t_1k of the sources:
    #   thesis Table 3.2, stage-1 burn time 60 s:          4 + 1350 / 60  = 4 + 22.5        = 26.5 deg
    #   Betts 2010 Ex. 6.15, stage 1 burns to t = 261 s:   4 + 1350 / 261 = 4 + 5.172414    = 9.172414 deg
    #   a 30 s stage-1 burn:                               4 + 1350 / 30  = 49 deg  -> the 35 deg cap
    #   a 1500 s stage-1 burn:                             4 + 1350 / 1500 = 4.9 deg -> the 5 deg floor
    thesis = load("thesis_300km")
    assert nw.default_stage1_cutoff_fpa(thesis) == pytest.approx(26.5, abs=1e-9)
    assert nw.default_stage1_cutoff_fpa(load("delta_iii")) == pytest.approx(9.172414, abs=1e-6)
    for burn, expected in [(30.0, 35.0), (1500.0, 5.0)]:
        stage1 = replace(thesis.phases[0], duration=burn)
        problem = replace(thesis, phases=(stage1, *thesis.phases[1:]))
        assert nw.default_stage1_cutoff_fpa(problem) == pytest.approx(expected, abs=1e-9), burn


# -- the iteration and its records --------------------------------------------------------------

def test_history_is_recorded():
    result = designed("delta_iii")
    assert result.converged, result.message
    history = result.history
    assert [h["iteration"] for h in history] == list(range(result.iterations + 1))
    sims = [h["simulations"] for h in history]
    assert sims == sorted(sims) and sims[-1] < result.simulations        # + the final recorded flight
    for h in history:
        # Betts's orbit fixes the argument of perigee: the insertion point's true anomaly is iterated
        assert set(h["unknowns"]) == {"alpha_m_deg", "pitch_rate_1_deg_s", "pitch_rate_2_deg_s",
                                      "insertion_true_anomaly_deg"}
        assert set(h["residuals"]) == {"inclination_deg", "stage1_flight_path_angle_deg",
                                       "flight_path_angle_deg", "radius_m", "speed_m_s",
                                       "argument_of_perigee_deg"}
    assert history[0]["step_fraction"] is None and history[0]["updated"] == []
    assert history[0]["max_residual_over_tolerance"] > 1 >= history[-1]["max_residual_over_tolerance"]
    assert history[-1]["unknowns"] == {k: result.parameters[k] for k in history[-1]["unknowns"]}
    json.dumps(result.to_dict())                                          # JSON-ready


def test_given_starting_values_are_used():
    converged = designed("delta_iii").history[-1]["unknowns"]
    again = nw.design_newton(load("delta_iii"), initial=converged, max_iterations=0)
    assert again.history[0]["unknowns"] == pytest.approx(converged, rel=1e-12)
    assert again.converged, again.message                      # already a solution: 0 iterations
    assert again.iterations == 0


def test_unreachable_target_returns_not_converged():
    result = designed("thesis_300km", 600.0)                   # 600 kg on a vehicle built for 30 kg
    assert not result.converged
    assert "short of the cut-off speed" in result.message and "out of reach" in result.message
    assert result.iterations <= 8
    out = result.to_dict()
    assert out["converged"] is False and out["insertion"] is None
    assert out["last_iterate"]["insertion"]["mass_kg"] > 0
    json.dumps(out)


def test_unsupported_mission_returns_not_converged(tmp_path):
    problem = load("thesis_300km")
    last = problem.phases[-1]
    fixed_end = replace(problem, phases=problem.phases[:-1] + (replace(last, duration=90.0, min_duration=90.0,
                                                                        max_duration=90.0),))
    result = nw.design_newton(fixed_end)
    assert not result.converged and "free burn" in result.message
    assert result.flight is None and result.insertion is None
    paths = nw.write_newton_report(result, tmp_path)
    assert [p.name for p in paths] == ["newton.json"]
    assert json.loads(paths[0].read_text())["converged"] is False


def test_bad_program_times_return_not_converged():
    result = nw.design_newton(load("thesis_300km"), t1_s=20.0, t2_s=10.0)
    assert not result.converged and "program times" in result.message
