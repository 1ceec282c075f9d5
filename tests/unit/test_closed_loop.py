"""Unit tests of the thesis's closed-loop law, its timing prediction and the delta-v budget
(ascentopt.engineering.closed_loop*, loss_budget). Thesis: Hsiao 2010 (seed 000)."""

import functools
import json
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from ascentopt.constants import G0
from ascentopt.engineering.closed_loop import (
    THESIS_TABLE_4_1,
    ClosedLoopResult,
    ThesisClosedLoopLaw,
    desired_climb_rate,
    fly_closed_loop,
    phase_roles,
    predicted_altitude,
    write_closed_loop_report,
)
from ascentopt.engineering.loss_budget import delta_v_budget
from ascentopt.mission.launch import launch_geometry
from ascentopt.simulate.forward import FlightModel, simulate
from tests.conftest import load

#: a turn time inside the window that reaches the 300 km orbit (the calibrated prediction: 115.1 s)
TURN_300KM = 115.1


@functools.cache
def model_300km():
    return FlightModel(load("thesis_300km"))


@functools.cache
def flight_300km():
    """One closed-loop flight of the 300 km mission at a fixed turn time (0.3 s)."""
    return fly_closed_loop(load("thesis_300km"), turn_time=TURN_300KM, model=model_300km())


def state_at(problem, range_angle, altitude, speed, flight_path_angle, mass=600.0):
    """ECI state [r, v, m] in the launch plane, ``range_angle`` downrange of the pad (t = 0)."""
    frame, _ = launch_geometry(problem)
    up0, down0 = frame[:, 0], frame[:, 2]
    up = math.cos(range_angle) * up0 + math.sin(range_angle) * down0
    horizontal = -math.sin(range_angle) * up0 + math.cos(range_angle) * down0
    r = (problem.earth.radius + altitude) * up
    v = speed * (math.cos(flight_path_angle) * horizontal + math.sin(flight_path_angle) * up)
    return np.concatenate([r, v, [mass]]), up, horizontal


# -- Table 4.1 ----------------------------------------------------------------------------------

def test_table_4_1_rows_are_the_thesis_s():
    rows = dict(THESIS_TABLE_4_1)
    assert rows[-20.0] == 400 and rows[-10.0] == 390 and rows[-5.0] == 260 and rows[-0.1] == 20
    assert rows[0.0] == 0
    # the thesis prints the table antisymmetric: error +e wants -h_dot(-e)
    for error, rate in THESIS_TABLE_4_1:
        assert rows[-error] == -rate


def test_desired_climb_rate_interpolates_and_saturates():
    assert desired_climb_rate(0.0) == 0.0
    assert desired_climb_rate(-20e3) == 400.0
    assert desired_climb_rate(-100e3) == 400.0          # beyond the table: its end row
    assert desired_climb_rate(+100e3) == -400.0
    assert desired_climb_rate(-0.2e3) == pytest.approx(40.0)      # between -0.3 (60) and -0.1 (20)
    assert desired_climb_rate(7.5e3) == pytest.approx(-325.0)     # between 5 (-260) and 10 (-390)


# -- angle conventions ------------------------------------------------------------------------

def test_pitch_is_pi_over_2_plus_the_thesis_theta():
    # Sketch in closed_loop_law's docstring. Vertical rise: theta = 0, our pitch = 90 deg; the
    # pitch-over (4.2) at the pad (range 0) is theta = -90 deg, our pitch = 0 (downrange horizontal).
    problem = load("thesis_300km")
    law = ThesisClosedLoopLaw(problem, turn_time=100.0)
    state, _, _ = state_at(problem, 0.0, 0.0, 430.0, 0.0, mass=28200.0)
    assert law.attitude(0, 0.0, state) == (math.pi / 2, 0.0)
    assert law.thesis_pitch(0, 0.0, state) == pytest.approx(0.0)
    assert law.thesis_pitch(2, 100.0, state) == pytest.approx(-math.pi / 2)


def test_pitch_over_points_the_body_along_the_local_horizontal():
    # (4.2) theta_c = -pi/2 - (R_a/R_c) 2 pi: at a range angle phi the body axis is the local
    # horizontal there (checked with the dynamics' own body axis)
    problem = load("thesis_300km")
    model = model_300km()
    law = ThesisClosedLoopLaw(problem, turn_time=100.0)
    phi = math.radians(12.0)
    state, up, horizontal = state_at(problem, phi, 200e3, 3000.0, math.radians(5.0))
    assert law.range_angle(0.0, state) == pytest.approx(phi, abs=1e-12)
    pitch, yaw = law.attitude(3, 200.0, state)
    assert math.degrees(law.thesis_pitch(3, 200.0, state)) == pytest.approx(-90.0 - 12.0)
    axis = np.asarray(model.dynamics.body_axis(pitch, yaw)).ravel()
    assert axis @ up == pytest.approx(0.0, abs=1e-12)
    assert axis @ horizontal == pytest.approx(1.0)


def test_earth_fixed_range_follows_the_turning_launch_site():
    # a point at rest on the pad: inertial range grows with the Earth's rotation, the ground arc
    # from the (rotating) launch site stays zero
    problem = load("thesis_300km")
    inertial = ThesisClosedLoopLaw(problem, 100.0)
    fixed = ThesisClosedLoopLaw(problem, 100.0, range_reference="earth-fixed")
    t = 300.0
    pad_at_t = np.asarray(problem.earth.eci_from_ecef_matrix(t)) @ launch_geometry(problem)[1][0]
    state = np.concatenate([pad_at_t, np.zeros(3), [1.0]])
    assert fixed.range_angle(t, state) == pytest.approx(0.0, abs=1e-7)
    assert inertial.range_angle(t, state) > 0.0
    with pytest.raises(ValueError, match="range_reference"):
        ThesisClosedLoopLaw(problem, 100.0, range_reference="sideways")


def test_kick_then_gravity_turn_command_is_continuous():
    problem = load("thesis_300km")
    law = ThesisClosedLoopLaw(problem, turn_time=100.0, kick_angle_deg=15.0)
    state, up, _ = state_at(problem, 0.0, 1e3, 500.0, 0.0, mass=25000.0)
    rise = problem.launch_site.vertical_rise_time
    assert law.attitude(0, rise, state)[0] == pytest.approx(math.pi / 2)
    assert law.attitude(0, rise + 2.5, state)[0] == pytest.approx(math.radians(90 - 7.5))
    # after the ramp the pitch is held at 75 deg until the air-relative velocity is tilted as far
    omega_r = problem.earth.rotation_rate * np.array([-state[1], state[0], 0.0])
    vertical = state.copy()
    vertical[3:6] = omega_r + 300.0 * up                # air-relative velocity straight up
    assert law.attitude(0, rise + 6.0, vertical)[0] == pytest.approx(math.radians(75.0))
    tilted = vertical.copy()
    _, _, horizontal = state_at(problem, 0.0, 1e3, 500.0, 0.0)
    tilted[3:6] = omega_r + 300.0 * (math.sin(math.radians(60)) * up + math.cos(math.radians(60)) * horizontal)
    assert law.attitude(0, rise + 6.0, tilted)[0] == pytest.approx(math.radians(60.0))


def test_altitude_feedback_sign_and_limit():
    # below the target and level: h_dot_desired > 0, theta_f > 0 (nose up, (4.5)-(4.6))
    problem = load("thesis_300km")
    law = ThesisClosedLoopLaw(problem, 100.0, gain=15.0)
    final = phase_roles(problem).final_burn
    below, _, _ = state_at(problem, 0.2, 299e3, 5000.0, 0.0)
    theta_f = law.feedback_angle(below)
    assert theta_f == pytest.approx(15.0 * desired_climb_rate(-1e3) / 5000.0, rel=1e-9)
    assert law.attitude(final, 350.0, below)[0] == pytest.approx(-0.2 + theta_f)
    far_above, _, _ = state_at(problem, 0.2, 400e3, 4000.0, math.radians(10.0))
    assert law.feedback_angle(far_above) == pytest.approx(-math.radians(60.0))
    no_feedback = ThesisClosedLoopLaw(problem, 100.0, altitude_feedback=False)
    assert no_feedback.attitude(final, 350.0, below)[0] == pytest.approx(-0.2)


def test_ignition_and_cutoff_events():
    problem = load("thesis_300km")
    roles = phase_roles(problem)
    law = ThesisClosedLoopLaw(problem, 100.0)
    law.start_phase(roles.ignition_coast, 160.0, None)
    ignition, falling = law.events(roles.ignition_coast)
    # (3.3): h + 30 V sin(gamma) - 300 km; 290 km climbing at 400 m/s gives +2 km
    climbing, _, _ = state_at(problem, 0.1, 290e3, 4000.0, math.asin(0.1))
    assert law._ignition_prediction_margin(200.0, climbing) == pytest.approx(2e3, abs=1e-6)
    assert ignition(200.0, climbing) > 0
    slow, _, _ = state_at(problem, 0.1, 290e3, 4000.0, math.asin(0.025))     # 290 + 3 km < 300
    assert ignition(200.0, slow) < 0
    assert falling(200.0, climbing) < 0                 # the prediction still rises
    level, _, _ = state_at(problem, 0.1, 290e3, 4000.0, 0.0)
    assert falling(200.0, level) > 0                    # at apogee it falls: ignite now
    # at the very start of the coast every event is held negative, so "already true" fires at once
    assert ignition(160.0, climbing) < 0 and ignition(160.01, climbing) > 0
    (cutoff,) = law.events(roles.final_burn)
    circular = math.sqrt(problem.earth.mu / (problem.earth.radius + 300e3))
    at_speed, _, _ = state_at(problem, 0.1, 300e3, circular, 0.0)
    assert cutoff(400.0, at_speed) == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="nominal ignition_time"):
        ThesisClosedLoopLaw(problem, 100.0, ignition_time_error_s=-1.0)


def test_phase_roles_need_the_thesis_layout():
    roles = phase_roles(load("thesis_300km"))
    assert (roles.turn_burn, roles.ignition_coast, roles.final_burn) == (2, 3, 4)
    with pytest.raises(ValueError, match="burn, a coast and a last burn"):
        phase_roles(load("delta_iii"))


# -- the turn-time prediction (3.2) -------------------------------------------------------------

def test_prediction_needs_fixed_phases_before_the_coast():
    # the end of the turn burn must be a known time; a free stage 2 is a clear mission error
    from dataclasses import replace

    problem = load("thesis_300km")
    phases = list(problem.phases)
    burn = phases[2]
    phases[2] = replace(burn, duration=None, min_duration=0.5 * burn.duration, max_duration=burn.duration)
    state, _, _ = state_at(problem, 0.05, 110e3, 2500.0, math.radians(45.0), mass=5000.0)
    with pytest.raises(ValueError, match=r"^phases: the turn-time prediction needs fixed phases"):
        predicted_altitude(replace(problem, phases=phases), 120.0, state)


def test_prediction_constant_speed_matches_direct_quadrature():
    # (3.2) as printed has "-0.0019 (160 - t2)" in the coast term: a constant of the wrong sign
    # (gamma would grow while coasting). The corrected integrand is gamma_t1 - 0.013 (160 - t1)
    # - 0.0019 (t - 160); check the closed form against a quadrature of that.
    from scipy.integrate import quad

    problem = load("thesis_300km")
    t1, gamma1, speed = 120.0, math.radians(45.0), 2500.0
    state, _, _ = state_at(problem, 0.05, 110e3, speed, gamma1, mass=5000.0)
    h, gamma2, t2 = predicted_altitude(problem, t1, state, ignition_time=300.0, speed_model="constant")
    expected = 110e3 + quad(lambda t: speed * math.sin(gamma1 - 0.013 * (t - t1)), t1, 160)[0] \
        + quad(lambda t: speed * math.sin(gamma1 - 0.013 * 40 - 0.0019 * (t - 160)), 160, 300)[0]
    assert t2 == 300.0
    assert h == pytest.approx(expected, abs=1e-3)
    assert gamma2 == pytest.approx(gamma1 - 0.013 * 40 - 0.0019 * 140)


def test_prediction_to_the_predicted_apogee():
    # ignition_time="apogee": t2 is where the predicted gamma reaches 0; the integrated speed model
    # reduces to the constant one when thrust and gravity are taken away (here: only checked that
    # the integrated climb is larger, the speed growing in the burn)
    problem = load("thesis_300km")
    t1, gamma1 = 120.0, math.radians(45.0)
    state, _, _ = state_at(problem, 0.05, 110e3, 2500.0, gamma1, mass=5000.0)
    h, gamma2, t2 = predicted_altitude(problem, t1, state)
    assert gamma2 == pytest.approx(0.0, abs=1e-12)
    assert t2 == pytest.approx(160 + (gamma1 - 0.013 * 40) / 0.0019)
    h_constant, _, _ = predicted_altitude(problem, t1, state, speed_model="constant")
    assert h > h_constant


# -- flights, results and the report ------------------------------------------------------------

def test_flight_reaches_orbit_and_cuts_off_at_the_circular_speed():
    result = flight_300km()
    assert isinstance(result, ClosedLoopResult)
    assert result.reached_orbit, result.reason
    ins = result.insertion
    circular = math.sqrt(load("thesis_300km").earth.mu / (load("thesis_300km").earth.radius + ins.altitude))
    assert ins.speed == pytest.approx(circular, abs=1e-2)             # (4.7), inertial speed
    assert result.cutoff_by_speed and result.propellant_left > 0
    assert result.turn_time == TURN_300KM
    assert result.flight.phases[-1].start_time == result.ignition_time


def test_flight_attitude_follows_the_law_phase_by_phase():
    result = flight_300km()
    s = result.flight.phases[0].series
    early = s["time"] < load("thesis_300km").launch_site.vertical_rise_time
    assert np.allclose(s["pitch"][early], 90.0)                          # vertical rise
    late = s["time"] > 20.0
    assert np.all(s["alpha"][late] < 0.1)                                # gravity turn: alpha = 0
    law = ThesisClosedLoopLaw(load("thesis_300km"), TURN_300KM)
    coast = result.flight.phases[3].series                                # (4.2): pitch = -range
    for k in range(0, coast["time"].size, 25):
        state = np.array([coast[n][k] for n in ("x", "y", "z", "vx", "vy", "vz", "mass")])
        assert coast["pitch"][k] == pytest.approx(-math.degrees(law.range_angle(coast["time"][k], state)))


def test_report_files(tmp_path):
    result = flight_300km()
    paths = write_closed_loop_report(result, tmp_path / "out")
    assert [p.name for p in paths] == ["closed_loop.json", "closed_loop.png"]
    data = json.loads(paths[0].read_text())
    assert data["reached_orbit"] is True
    assert set(data["insertion"]) == set(result.insertion.to_dict())
    assert data["payload_kg"] == 30.0
    assert data["parameters"]["gain_K"] == 15.0
    assert data["parameters"]["kick_angle_deg"] == pytest.approx(15.0)
    assert data["turn_time_s"] == TURN_300KM
    assert data["delta_v_budget"]["inertial"]["gravity_loss_m_s"] > 0
    assert paths[1].stat().st_size > 10_000


def test_gravity_turn_only_json_is_strict(tmp_path):
    # no pitch-over (t1 = inf): the JSON carries null, not Infinity
    problem = load("thesis_300km")
    result = fly_closed_loop(problem, turn_time=math.inf, model=model_300km())
    assert not result.reached_orbit
    text = write_closed_loop_report(result, tmp_path)[0].read_text()
    assert "Infinity" not in text
    assert json.loads(text)["turn_time_s"] is None


# -- the delta-v budget ---------------------------------------------------------------------------

def test_budget_ideal_term_is_tsiolkovsky_per_burn():
    problem = load("thesis_300km")
    budget = delta_v_budget(flight_300km().flight)
    for row, phase, flown in zip(budget.phases, problem.phases, flight_300km().flight.phases):
        if phase.is_coast:
            assert row["ideal_m_s"] == 0.0
            continue
        isp = problem.vehicle.element(phase.burning[0]).engine.vacuum_isp
        mass = flown.series["mass"]
        assert row["ideal_m_s"] == pytest.approx(G0 * isp * math.log(mass[0] / mass[-1]), rel=1e-4)


def test_budget_terms_match_the_recorded_series():
    # the budget evaluates the shared dynamics; the recorded series (same dynamics) give the
    # Earth-relative steering loss T (1 - cos alpha)/m from the aerodynamic alpha, and the inertial
    # gravity loss g sin(gamma) from the inertial flight-path angle (spherical Earth: g = mu/r^2)
    problem = load("thesis_300km")
    flight = flight_300km().flight
    relative = delta_v_budget(flight, frame="earth-relative")
    inertial = delta_v_budget(flight, frame="inertial")
    steering = gravity = 0.0
    for k, phase in enumerate(flight.phases):
        s = phase.series
        alpha = np.radians(s["alpha"])
        if k == 0:
            alpha[0] = 0.0     # on the pad alpha is undefined (the series say 90 deg); the limit is 0
        steering += trapezoid(s["thrust"] * (1 - np.cos(alpha)) / s["mass"], s["time"])
        g = problem.earth.mu / (problem.earth.radius + s["altitude"]) ** 2
        gravity += trapezoid(g * np.sin(np.radians(s["flight_path_angle"])), s["time"])
    assert relative.steering == pytest.approx(steering, rel=1e-6)
    assert inertial.gravity == pytest.approx(gravity, rel=1e-9)
    assert inertial.back_pressure == 0.0                 # no nozzle exit area in the mission file
    # inertial: the Earth's rotation is the pad speed; Earth-relative: the centrifugal work
    assert inertial.earth_rotation_contribution == pytest.approx(430.0, abs=0.1)
    assert inertial.initial_speed == pytest.approx(430.0, abs=0.1)
    assert relative.initial_speed == 0.0 and relative.rotation > 0


def test_budget_closes_and_rejects_bad_input():
    flight = flight_300km().flight
    for frame in ("inertial", "earth-relative"):
        budget = delta_v_budget(flight, frame=frame)
        assert abs(budget.relative_closure_error) < 1e-2, budget.to_dict()
    with pytest.raises(ValueError, match="frame"):
        delta_v_budget(flight, frame="galactic")
    with pytest.raises(ValueError, match="problem"):
        delta_v_budget(type("R", (), {"phases": flight.phases})())


def test_simulate_accepts_the_law_directly():
    # the law is an ordinary steering law for simulate(): a given ignition time ends the coast there
    problem = load("thesis_300km")
    law = ThesisClosedLoopLaw(problem, TURN_300KM, ignition_time=290.0, ignition_time_error_s=1.5)
    flight = simulate(problem, law, model=model_300km())
    assert flight.phases[-1].start_time == pytest.approx(291.5, abs=1e-9)
