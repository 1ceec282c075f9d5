"""Newton iterative design (seed 001) of the shipped missions: converged to the paper's Table 1
accuracies (inclination 0.01 deg, flight-path angle 0.01 deg, speed 0.01 m/s, radius 0.5 m,
stage-1 cut-off flight-path angle 0.01 deg) within 8 Newton iterations.

The checks below read the achieved numbers from the flight itself (insertion and the recorded
stage-1 cut-off state), not from the design's own residuals. Delta III is entered into Betts's
transfer orbit (2010, Ex. 6.15: a = 24361140 m, e = 0.7308, i = 28.5 deg, argument of perigee
130.5 deg) at the true anomaly the design finds for the argument of perigee; RAAN is not targeted.
The same orbit with a free argument of perigee is entered at perigee.
"""

import functools
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from ascentopt.engineering.newton import TOLERANCES, design_newton, propellant_margin, write_newton_report
from ascentopt.engineering.newton_payload import design_newton_max_payload
from ascentopt.results import Insertion
from tests.conftest import load

MISSIONS = ["thesis_300km", "thesis_400km", "delta_iii"]
DELTA = {"a_m": 24361140.0, "e": 0.7308, "inclination_deg": 28.5, "argp_deg": 130.5}   # Betts 2010 Ex. 6.15


@functools.cache
def designed(name: str):
    return design_newton(load(name))


def stage1_cutoff_fpa_deg(result) -> float:
    """Inertial flight-path angle at the end of the last stage-1 phase of the recorded flight."""
    cut = result.parameters["stage1_cutoff_s"]
    index = max(k for k, p in enumerate(result.flight.phases) if p.end_time <= cut + 1e-9)
    s = result.flight.phases[index].series
    r = np.array([s["x"][-1], s["y"][-1], s["z"][-1]])
    v = np.array([s["vx"][-1], s["vy"][-1], s["vz"][-1]])
    return math.degrees(math.asin(r @ v / (np.linalg.norm(r) * np.linalg.norm(v))))


@pytest.mark.parametrize("name", MISSIONS)
def test_converges_within_eight_iterations(name):
    result = designed(name)
    assert result.converged, result.message
    assert 1 <= result.iterations <= 8
    assert result.history[-1]["max_residual_over_tolerance"] <= 1.0
    assert result.run_seconds < 30


@pytest.mark.parametrize("name", MISSIONS)
def test_meets_the_table_1_accuracies(name):
    result = designed(name)
    problem = load(name)
    ins = result.insertion
    last = result.flight.phases[-1].series
    radius = float(np.linalg.norm([last["x"][-1], last["y"][-1], last["z"][-1]]))
    target = result.targets
    assert abs(radius - target["radius_m"]) < TOLERANCES["radius_m"]
    assert abs(ins.speed - target["speed_m_s"]) < TOLERANCES["speed_m_s"]
    assert abs(math.degrees(ins.flight_path_angle) - target["flight_path_angle_deg"]) \
        < TOLERANCES["flight_path_angle_deg"]
    assert abs(stage1_cutoff_fpa_deg(result) - target["stage1_flight_path_angle_deg"]) \
        < TOLERANCES["stage1_flight_path_angle_deg"]
    if problem.target.inclination is not None:
        assert abs(math.degrees(ins.inclination - problem.target.inclination)) < TOLERANCES["inclination_deg"]
    for key, value in result.residuals.items():
        assert abs(value) <= result.tolerances[key], key


@pytest.mark.parametrize("name, altitude_km", [("thesis_300km", 300.0), ("thesis_400km", 400.0)])
def test_thesis_vehicles_reach_their_circular_orbits_with_propellant_left(name, altitude_km):
    result = designed(name)
    ins = result.insertion
    assert ins.altitude == pytest.approx(altitude_km * 1e3, abs=0.5)
    assert ins.eccentricity < 1e-6
    assert math.degrees(ins.inclination) == pytest.approx(22.4, abs=0.01)     # due east from 22.4 deg
    problem = load(name)
    assert ins.mass > problem.phase_masses()[-1][1]          # stage-3 propellant to spare
    assert result.unknowns == ("alpha_m", "rate_1", "coast")
    assert 0 < result.parameters["coast_s"] < 600


def test_delta_iii_enters_the_transfer_orbit_with_its_argument_of_perigee():
    result = designed("delta_iii")
    ins = result.insertion.to_dict()
    # (r, v, fpa) within Table 1 fix a to ~50 m and e to ~1e-6
    assert ins["a_m"] == pytest.approx(DELTA["a_m"], abs=100.0)
    assert ins["e"] == pytest.approx(DELTA["e"], abs=1e-5)
    assert ins["inclination_deg"] == pytest.approx(DELTA["inclination_deg"], abs=0.01)
    assert ins["argp_deg"] == pytest.approx(DELTA["argp_deg"], abs=TOLERANCES["argument_of_perigee_deg"])
    assert result.unknowns == ("alpha_m", "rate_1", "rate_2", "anomaly")
    # past perigee, as Betts's optimum (which ends 199.3 km up, climbing at 2.86 deg)
    assert 2.0 < result.parameters["insertion_true_anomaly_deg"] == pytest.approx(ins["true_anomaly_deg"], abs=0.01)
    assert result.targets["flight_path_angle_deg"] > 1.0
    # a program, not an optimum: within 5 % of Betts's optimal final mass 7529.7 kg
    assert 0.95 * 7529.712412 < result.insertion.mass < 7529.712412


def test_a_free_argument_of_perigee_is_entered_at_perigee():
    problem = load("delta_iii")
    target = replace(problem.target, kind="apsides", raan=None, argument_of_perigee=None)
    result = design_newton(replace(problem, target=target))
    assert result.converged, result.message
    assert result.unknowns == ("alpha_m", "rate_1", "rate_2")
    ins = result.insertion.to_dict()
    assert ins["a_m"] == pytest.approx(DELTA["a_m"], abs=100.0)
    nu = ins["true_anomaly_deg"] % 360.0
    assert min(nu, 360.0 - nu) < 0.03          # at perigee (|fpa| < 0.01 deg: |nu| < 0.024 deg)


def test_payload_capability_of_the_program():
    # thesis 300 km mission with its 9.5 kg reserve: the largest payload whose Newton design
    # still converges, with the last stage's propellant used down to the reserve
    problem = load("thesis_300km_reserve")
    result = design_newton_max_payload(problem)
    assert result.converged, result.message
    assert abs(result.propellant_margin_kg) <= 0.05
    assert propellant_margin(problem, result.flight) == pytest.approx(result.propellant_margin_kg)
    assert result.payload_kg > problem.vehicle.payload_mass          # the file's 30 kg leaves propellant
    assert result.payload_search[0]["payload_kg"] == problem.vehicle.payload_mass
    assert len(result.payload_search) <= 8
    assert "payload capability" in result.message
    # the program ignores the mission's q and pitch-rate limits, which the optimum (74.30 kg,
    # tests/integration/test_propellant_reserve.py) obeys: it can carry slightly more
    loads = result.loads
    assert loads["max_dynamic_pressure_kPa"]["value"] > loads["max_dynamic_pressure_kPa"]["mission_limit"]
    assert 60.0 < result.payload_kg < 80.0


def test_azimuth_is_iterated_for_an_inclined_target():
    problem = load("delta_iii")
    # Betts's argument of perigee belongs to his 28.5 deg orbit: the inclined one leaves it free
    problem = replace(problem, target=replace(problem.target, kind="apsides", raan=None, argument_of_perigee=None,
                                              inclination=math.radians(51.6)))
    result = design_newton(problem)
    assert result.converged, result.message
    assert result.iterations <= 8
    assert result.unknowns[0] == "azimuth"
    assert math.degrees(result.insertion.inclination) == pytest.approx(51.6, abs=0.01)
    assert result.parameters["azimuth_deg"] == pytest.approx(42.38, abs=0.05)


def test_fraction_075_does_not_reach_400_km():
    # thesis Table 5.2: a propellant fraction of 0.75 does not reach the 400 km orbit
    result = design_newton(load("thesis_fraction_075"))
    assert not result.converged
    assert "short of the cut-off speed" in result.message


@pytest.mark.parametrize("name", MISSIONS)
def test_flight_is_a_warm_start_for_the_nlp(name):
    result = designed(name)
    problem = load(name)
    assert [p.name for p in result.flight.phases] == [p.name for p in problem.phases]
    guess = result.flight.to_guess()
    assert len(guess.phases) == len(problem.phases)
    for phase in guess.phases:
        assert np.all(np.diff(phase.time) > 0)
        assert phase.states.shape[0] == 9 and phase.controls.shape[0] == 3
    assert guess.payload_mass == result.payload_kg
    assert result.flight.phases[-1].end_time == pytest.approx(result.insertion.time)


def test_report_files(tmp_path):
    result = designed("thesis_300km")
    paths = write_newton_report(result, tmp_path)
    assert [p.name for p in paths] == ["newton.json", "newton.png"]
    data = json.loads((tmp_path / "newton.json").read_text())
    assert data["converged"] is True and data["iterations"] == result.iterations
    assert set(data["insertion"]) == set(Insertion.to_dict(result.insertion))
    assert data["insertion"]["altitude_km"] == pytest.approx(300.0, abs=1e-3)
    assert len(data["history"]) == result.iterations + 1
    assert data["parameters"]["stage1_cutoff_fpa_target_deg"] == pytest.approx(26.5)
    assert (tmp_path / "newton.png").stat().st_size > 10_000


def test_a_steeper_stage_1_is_tried_when_the_default_does_not_converge():
    # Delta III flown directly to a 633.3 km circular orbit at 45.9 deg: with the default
    # theta_1k* (9.2 deg, fitted to low insertions) the cut-off radius stays 6.4 km low after 8
    # iterations; 5 deg steeper converges (the Table-1 accuracies, checked on the flight)
    from ascentopt.studies.common import circular_target
    problem = circular_target(load("delta_iii"), 633.3e3, math.radians(45.9))
    result = design_newton(problem)
    assert result.converged, result.message
    scan = result.stage1_fpa_scan
    assert [s["converged"] for s in scan] == [False, True]
    assert scan[1]["stage1_cutoff_fpa_deg"] == pytest.approx(scan[0]["stage1_cutoff_fpa_deg"] + 5.0)
    assert result.targets["stage1_flight_path_angle_deg"] == pytest.approx(scan[1]["stage1_cutoff_fpa_deg"])
    assert "did not converge" in result.message
    ins = result.insertion
    assert ins.altitude == pytest.approx(633.3e3, abs=TOLERANCES["radius_m"])
    assert math.degrees(ins.inclination) == pytest.approx(45.9, abs=TOLERANCES["inclination_deg"])
    assert abs(math.degrees(ins.flight_path_angle)) < TOLERANCES["flight_path_angle_deg"]
    # a given theta_1k* is flown as given: no scan
    fixed = design_newton(problem, stage1_cutoff_fpa_deg=scan[0]["stage1_cutoff_fpa_deg"])
    assert not fixed.converged and fixed.stage1_fpa_scan == []
