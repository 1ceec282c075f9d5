"""The NLP's other targets, objectives, Earth models and throttling, on variants of Delta III.

Each variant changes one thing in problems/delta_iii.toml (Betts 2010 Ex. 6.15) and checks what
must then hold: the insertion conditions met, and the objective related to Betts's optimum
(7529.712 kg) as the change implies.
"""

import copy
import math
import tomllib

import pytest

from ascentopt import MissionProblem, solve
from tests.conftest import PROBLEMS

BETTS_FINAL_MASS = 7529.712412


def delta(**changes) -> MissionProblem:
    data = tomllib.loads((PROBLEMS / "delta_iii.toml").read_text())
    for path, value in changes.items():
        node = data
        keys = path.split(".")
        for key in keys[:-1]:
            node = node[int(key)] if key.isdigit() else node[key]
        if value is None:
            node.pop(keys[-1], None)
        else:
            node[keys[-1]] = copy.deepcopy(value)
    return MissionProblem.from_dict(data)


RP, RA = 24361140 * (1 - 0.7308), 24361140 * (1 + 0.7308)     # Betts's GTO apsides (radii, m)


def apsides(**extra):
    return {"kind": "apsides", "perigee_altitude_m": RP - 6378145.0, "apogee_altitude_m": RA - 6378145.0,
            "inclination_deg": 28.5, **extra}


def test_apsides_target_energy_and_angular_momentum_form():
    # thesis_300km vehicle to a 250 x 600 km orbit, insertion point free: the apsides residuals
    # (energy and |h|^2, no arccos, no division by e) are met; a higher apogee costs payload
    # against the 300 km circular optimum (86 kg, tests/regression/test_thesis_optimum.py)
    data = tomllib.loads((PROBLEMS / "thesis_300km.toml").read_text())
    data["target"] = {"kind": "apsides", "perigee_altitude_km": 250.0, "apogee_altitude_km": 600.0}
    result = solve(MissionProblem.from_dict(data))
    assert result.success, result.message
    assert result.insertion.perigee_altitude == pytest.approx(250e3, abs=1.0)
    assert result.insertion.apogee_altitude == pytest.approx(600e3, abs=1.0)
    assert 30.0 < result.payload_mass < 86.0


def test_perigee_injection_costs_mass():
    # forcing the insertion point to perigee: zero flight-path angle there; Betts's optimum
    # inserts 19 km above perigee climbing at 2.9 deg, so the forced one must be lighter
    result = solve(delta(target=apsides(insertion_altitude_m=RP - 6378145.0)))
    assert result.success, result.message
    ins = result.insertion
    assert ins.altitude == pytest.approx(RP - 6378145.0, abs=1.0)
    assert abs(ins.flight_path_angle) < 1e-6
    assert ins.apogee_altitude == pytest.approx(RA - 6378145.0, abs=5.0)
    assert result.final_mass < BETTS_FINAL_MASS


def test_min_propellant_matches_max_final_mass():
    # with fixed boosters and core, the only free propellant is the second stage's: minimum
    # propellant and maximum final mass are the same optimum
    result = solve(delta(**{"objective.kind": "min-propellant"}))
    assert result.success, result.message
    assert result.final_mass == pytest.approx(BETTS_FINAL_MASS, abs=0.02)


def test_min_time_burns_to_the_same_orbit_faster_or_equal():
    result = solve(delta(**{"objective.kind": "min-time"}))
    assert result.success, result.message
    assert result.insertion.time <= 924.139 + 0.01


def test_throttle_range_can_only_improve_the_optimum():
    # A throttleable second stage is a superset of Betts's problem, so the optimum can only be
    # heavier. It is (by 3.4 kg), and it uses the range: full throttle early, throttled down
    # toward the lower bound on the arc before insertion. That arc is nearly singular (the final
    # mass hardly depends on when the engine throttles), and the optimal throttle chatters there
    # between ~0.5 and ~1 with Radau as with Hermite-Simpson. Whether a collocation point lands
    # exactly on the bound is then a matter of the iterate path: with Ipopt's default barrier
    # bound (mu_max 1e5) the lowest point was 0.5003 (7533.113 kg, 364 iterations), with mu_max 1
    # (ascentopt's default) 0.5024 (7533.075 kg, 121 iterations). So the test asks for the range
    # being used, not for a touch of the bound.
    changes = {"vehicle.stages.1.engine.throttle_min": 0.5, "phases.3.throttle": True,
               "solver.transcription": "radau", "solver.max_mesh_refinements": 6,
               "solver.mesh_velocity_tolerance_m_s": 0.05}
    result = solve(delta(**changes))
    assert result.success, result.message
    assert result.final_mass > BETTS_FINAL_MASS + 3.0
    throttle = result.phases[-1].series["throttle"]
    assert throttle.min() >= 0.5 - 1e-6 and throttle.max() <= 1.0 + 1e-6     # the engine's range
    assert throttle.min() < 0.51 and throttle.max() == pytest.approx(1.0, abs=1e-3)


def test_oblate_earth_with_j2_still_reaches_the_orbit():
    result = solve(delta(**{"environment.earth": "oblate", "environment.rotation_rate_rad_s": 7.29211585e-5}))
    assert result.success, result.message
    ins = result.insertion
    assert ins.semi_major_axis == pytest.approx(24361140.0, rel=1e-8)
    assert math.degrees(ins.inclination) == pytest.approx(28.5, abs=1e-6)
    # J2 and the ellipsoid change the optimum by a fraction of a percent, not more
    assert abs(result.final_mass - BETTS_FINAL_MASS) < 0.01 * BETTS_FINAL_MASS
