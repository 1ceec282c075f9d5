"""The forward simulator and the NLP share one set of equations: flying the optimum's attitude
history open loop reproduces the optimum. The attitude is sampled between the NLP's points by the
transcription's own polynomials (AttitudeProfile.from_result); what is left is the optimum's own
discretisation error, which the mission's mesh tolerance bounds (10 m, 0.01 m/s at insertion).
Measured: thesis_300km 1.0 m / 0.003 m/s, Delta III 1.4 m / 0.001 m/s."""

import pytest

from ascentopt.simulate.forward import simulate
from ascentopt.simulate.laws import AttitudeProfile
from tests.conftest import load, solved


@pytest.mark.parametrize("name", ["delta_iii", "thesis_300km"])
def test_open_loop_replay_of_the_optimum(name):
    result = solved(name)
    flight = simulate(load(name), AttitudeProfile.from_result(result), payload_mass=result.payload_mass)
    a, b = result.insertion, flight.insertion
    assert b.time == pytest.approx(a.time, abs=1e-4)   # free phases end by root-finding on an event
    assert b.mass == pytest.approx(a.mass, abs=1e-3)
    tolerances = load(name).solver
    assert b.altitude == pytest.approx(a.altitude, abs=tolerances.mesh_tolerance)
    assert b.speed == pytest.approx(a.speed, abs=tolerances.mesh_velocity_tolerance)
    # same series names as the optimizer's results
    assert set(flight.phases[0].series) == set(result.phases[0].series)


def test_flight_converts_to_a_warm_start():
    result = solved("delta_iii")
    flight = simulate(load("delta_iii"), AttitudeProfile.from_result(result))
    guess = flight.to_guess()
    assert len(guess.phases) == 4
    assert guess.phases[-1].duration == pytest.approx(result.insertion.time - 261.0, abs=1e-6)
