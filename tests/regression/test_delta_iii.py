"""Delta III to GTO, the standard launch benchmark.

Source: J. T. Betts, Practical Methods for Optimal Control and Estimation Using Nonlinear
Programming, 2nd ed., SIAM 2010, Example 6.15 (SOCS): final mass 7529.712412 kg, final time
924.139 s; YAPSS's regression test gets 7529.712287 kg. Target elements (same source):
a = 24361140 m, e = 0.7308, i = 28.5 deg, RAAN = 269.8 deg, argument of perigee = 130.5 deg.
"""

import math

import pytest

from tests.conftest import solved

BETTS_FINAL_MASS = 7529.712412   # kg
BETTS_FINAL_TIME = 924.139       # s
TARGET = {"a_m": 24361140.0, "e": 0.7308, "inclination_deg": 28.5, "raan_deg": 269.8, "argp_deg": 130.5}


@pytest.fixture(scope="module", params=["hermite-simpson", "radau"])
def result(request):
    return solved("delta_iii", request.param)


def test_solve_succeeds(result):
    assert result.success, result.message
    assert result.status == "Solve_Succeeded"


def test_final_mass_matches_betts(result):
    # Betts leaves the thrust direction free; the attitude states with free rates (and their tiny
    # rate regularisation) must not move the optimum: both transcriptions agree with SOCS to 0.01 kg.
    assert result.final_mass == pytest.approx(BETTS_FINAL_MASS, abs=0.01)
    assert math.isfinite(result.objective)


def test_final_time_matches_betts(result):
    assert result.insertion.time == pytest.approx(BETTS_FINAL_TIME, abs=0.005)


def test_final_time_and_mass_are_tied_by_the_second_stage_flow(result):
    # Betts: t_f = 261 + (23464 - m_f) / 24.028571 (constant phase-4 mass flow, 16820 kg in 700 s)
    assert result.insertion.time == pytest.approx(261.0 + (23464.0 - result.final_mass) / (16820 / 700), abs=1e-6)


def test_five_target_elements_met_to_1e8_relative(result):
    insertion = result.insertion.to_dict()
    for key, value in TARGET.items():
        assert insertion[key] == pytest.approx(value, rel=1e-8), key


def test_reintegration_agrees_at_insertion(result):
    # issue requirement: re-integrated optimum within 10 m and 0.01 m/s of the NLP at insertion
    assert result.accuracy["insertion_position_error_m"] < 10.0
    assert result.accuracy["insertion_velocity_error_m_s"] < 0.01


def test_transcriptions_agree():
    hs, radau = solved("delta_iii", "hermite-simpson"), solved("delta_iii", "radau")
    assert hs.final_mass == pytest.approx(radau.final_mass, abs=0.01)
    assert hs.insertion.time == pytest.approx(radau.insertion.time, abs=0.005)


def test_costate_estimates_agree_between_transcriptions():
    # Hermite-Simpson's Simpson-defect multipliers and Radau's multiplier/weight (Garg et al.
    # 2010) both estimate the same adjoint lambda(t): interpolated to common times they agree.
    import numpy as np
    hs = solved("delta_iii", "hermite-simpson").multipliers["costate_estimates"]["second stage"]
    lg = solved("delta_iii", "radau").multipliers["costate_estimates"]["second stage"]
    tau = np.linspace(0.1, 0.9, 9)
    for row in range(6):                                   # position and velocity adjoints
        a = np.interp(tau, hs["tau"], hs["costates"][row])
        b = np.interp(tau, lg["tau"], lg["costates"][row])
        scale = np.max(np.abs(b))
        assert np.max(np.abs(a - b)) < 0.03 * scale, row
