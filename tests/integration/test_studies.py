"""Mission-design studies (``ascentopt.studies``, ``ascentopt study ...``) on the thesis vehicles.

What is checked, and the numbers found (this project's optima; Hermite-Simpson, 10 m / 0.01 m/s
re-integration tolerance, so payloads carry a mesh noise of ~0.1-0.2 kg between meshes):

- split (thesis Table 3.1 / section 3.1, lift-off 28 200 kg, upper stack 600 kg, fraction 0.8,
  Isp 250 s, burn times 60 / 80 / 100 s, thrust from propellant / burn time): payload 91.7 / 100.8 /
  92.4 / 86.0 (Table 3.2's 27.3 %) / 78.0 / 63.0 kg at 15 / 20 / 25 / 27.3 / 30 / 35 %; the Brent
  search puts the best split at ~19.3 % (101.1 kg, +15 kg over the thesis's split).
- fractions (Table 5.2, section 5.3.2): 0.85 and 0.80 reach 400 km with the optimum (69.6 / 65.6 kg
  of propellant left, largest payload 108.1 / 114.8 kg); 0.75 does not -- the most it can carry
  there is 17.0 kg; the thesis's fixes (stage-3 fraction 0.8275, stage-3 Isp 316.6 s) do reach orbit
  with the optimum (35.9 / 39.7 kg left; 75.4 / 85.7 kg largest payload). The critical values by
  optimisation are 0.7672 and 262.8 s.
- payload map: a 2 x 2 grid locally, a re-run that solves nothing, a resumed run on a Dask
  LocalCluster that solves only the missing points.
- sensitivities (thesis_300km, kg of payload): dry mass -0.01343 / -0.1024 / -1 kg/kg, Isp 0.902 /
  1.277 / 1.141 kg/s, thrust 0.0323 / 0.0975 / -0.0984 kg/kN for stages 1 / 2 / 3; central finite
  differences (relative step 1e-3, same mesh) agree within 1 % (stage-3 thrust, the smallest, 0.9 %;
  the rest below 0.2 %).
"""

from __future__ import annotations

import json
import math
import shutil

import pytest

from ascentopt.errors import ProblemError
from tests.conftest import PROBLEMS, load, solved

# -- CLI helper: `ascentopt study ...` as the command line runs it --------------------------------------

def run_cli(argv: list[str]) -> int:
    """``ascentopt ARGV``'s exit status (argparse's for a bad option)."""
    from ascentopt import cli
    try:
        return cli.main(argv)
    except SystemExit as exc:          # argparse: bad option
        return int(exc.code)


# == stage mass split ===============================================================================

def test_split_variant_keeps_the_thesis_design_rules():
    from ascentopt.constants import G0
    from ascentopt.studies.split import share_of, split_problem
    problem = load("thesis_300km")
    assert share_of(problem) == pytest.approx(7700 / 28200)
    same = split_problem(problem, 7700 / 28200)
    for a, b in zip(same.vehicle.stages, problem.vehicle.stages):
        assert a.dry_mass == pytest.approx(b.dry_mass) and a.propellant_mass == pytest.approx(b.propellant_mass)
        assert a.engine.vacuum_thrust == pytest.approx(b.engine.vacuum_thrust)
    twenty = split_problem(problem, 0.20)
    s1, s2, s3 = twenty.vehicle.stages
    assert twenty.vehicle.liftoff_mass == pytest.approx(28200.0)
    assert s1.mass == pytest.approx(0.8 * 28200) and s2.mass == pytest.approx(0.2 * 28200 - 600)
    assert s1.propellant_mass == pytest.approx(0.8 * s1.mass)
    assert s3 == problem.vehicle.stages[2]
    # burn times kept, thrust from propellant / burn time (T = g0 Isp m_prop / t_burn)
    assert (s1.burn_time, s2.burn_time) == pytest.approx((60.0, 80.0))
    assert s1.engine.vacuum_thrust == pytest.approx(G0 * 250 * s1.propellant_mass / 60)
    with pytest.raises(ProblemError, match="--shares"):
        split_problem(problem, 0.01)


def test_split_coarse_grid_has_an_interior_optimum():
    # three of the thesis's shares: 20 % carries more than 15 % and 25 % (91.7 < 100.8 > 92.4 kg), and
    # more than the thesis's own 27.3 % split (86.0 kg) -- which the thesis chose from gravity-turn
    # flights without steering (Table 3.1), not from what the vehicle can carry
    from ascentopt.studies.split import stage_split_study
    study = stage_split_study(load("thesis_300km"), shares=(0.15, 0.20, 0.25), optimise=False)
    assert study.template.success and study.template.objective == pytest.approx(86.0, abs=0.3)
    assert study.interior_optimum
    best = study.best_grid_point()
    assert best.share == pytest.approx(0.20)
    grid = {round(p.share, 2): p.objective for p in study.points if p.role == "grid"}
    assert grid[0.20] - max(grid[0.15], grid[0.25]) > 5.0
    assert grid[0.20] > study.template.objective + 10.0


@pytest.mark.full_study
def test_split_full_study_finds_the_best_share(tmp_path):
    # the thesis's five shares, then a bounded Brent search between 15 % and 25 %: ~19.3 %, 101.1 kg
    from ascentopt.studies.split import stage_split_study
    study = stage_split_study(load("thesis_300km"))
    assert study.interior_optimum
    best = study.optimum
    assert best.success
    assert 0.185 < best.share < 0.200
    assert best.objective == pytest.approx(101.1, abs=0.3)
    assert best.objective > max(p.objective for p in study.points if p.role == "grid")
    paths = study.write(tmp_path)
    assert [p.name for p in paths] == ["split.json", "split.md", "split.png"]
    assert json.loads(paths[0].read_text())["optimum"]["share"] == pytest.approx(best.share)


@pytest.mark.full_study
def test_cli_split_grid_only(tmp_path):
    assert run_cli(["study", "split", str(PROBLEMS / "thesis_300km.toml"), "--out", str(tmp_path),
                    "--shares", "20,25", "--no-search"]) == 0
    assert (tmp_path / "split.md").read_text().count("| 2") >= 3     # 20, 25 and 27.3 (Table 3.2)


# == propellant fraction and Isp ===================================================================

def test_fraction_vehicles_are_the_shipped_missions():
    from ascentopt.studies.fractions import stage_3_fix, table_5_2_problem
    template = load("thesis_400km")
    for fraction, name in ((0.85, "thesis_fraction_085"), (0.80, "thesis_fraction_080"), (0.75, "thesis_fraction_075")):
        built, shipped = table_5_2_problem(template, fraction), load(name)
        for a, b in zip(built.vehicle.stages, shipped.vehicle.stages):
            assert (a.dry_mass, a.propellant_mass) == pytest.approx((b.dry_mass, b.propellant_mass))
            assert a.engine.vacuum_thrust == pytest.approx(b.engine.vacuum_thrust)
    base = table_5_2_problem(template, 0.75)
    fixed = stage_3_fix(base, fraction=0.8275).vehicle.stages[-1]
    assert fixed.propellant_mass == pytest.approx(0.8275 * 600) and fixed.mass == pytest.approx(570.0)
    assert fixed.burn_time == pytest.approx(100.0)
    isp = stage_3_fix(base, isp=316.6).vehicle.stages[-1]
    assert isp.propellant_mass == pytest.approx(450.0) and isp.engine.vacuum_isp == 316.6
    assert isp.burn_time == pytest.approx(100.0)


def test_fraction_075_is_not_rescued_by_the_optimum():
    # Table 5.2: the 0.75 vehicle misses orbit with the thesis's law; the optimal ascent misses it
    # too (the largest payload it can put there is 17.0 kg, slow test below)
    from ascentopt.studies.fractions import fraction_study
    study = fraction_study(load("thesis_fraction_075"), cases=["0.75"], law=False, max_payload=False,
                           critical=False)
    case = study.case("0.75")
    assert case.optimum_reaches_orbit is False
    assert "no feasible ascent" in case.optimum_message


def test_thesis_fixes_reach_orbit_with_the_optimum():
    # Section 5.3.2 on the 0.75 vehicle: stage-3 fraction 0.8275 (eq. 5.10) or stage-3 Isp 316.6 s
    # (eq. 5.11). The thesis derived them as thresholds from its own loss budget; the optimum
    # reaches the orbit with both and with a wide margin (35.9 / 39.7 kg of propellant left with the
    # 30 kg payload): the thresholds are conservative for the optimal ascent
    from ascentopt.studies.fractions import fraction_study
    study = fraction_study(load("thesis_fraction_075"), cases=["0.75+x3=0.8275", "0.75+isp3=316.6"],
                           law=False, max_payload=False, critical=False)
    for key, margin in (("0.75+x3=0.8275", 35.9), ("0.75+isp3=316.6", 39.7)):
        case = study.case(key)
        assert case.optimum_reaches_orbit, case.optimum_message
        assert case.optimum_propellant_left_kg == pytest.approx(margin, abs=1.0)


@pytest.mark.full_study
def test_fraction_study_table_5_2_and_the_critical_values(tmp_path):
    from ascentopt.studies.fractions import THESIS_STAGE_3_REQUIREMENT, fraction_study
    study = fraction_study(load("thesis_fraction_075"))
    # Table 5.2 with the optimum: 0.85 and 0.80 reach orbit, 0.75 does not
    for key, margin, payload in (("0.85", 69.6, 108.1), ("0.80", 65.6, 114.8)):
        case = study.case(key)
        assert case.optimum_reaches_orbit and case.law_reaches_orbit
        assert case.optimum_propellant_left_kg == pytest.approx(margin, abs=1.0)
        assert case.max_payload_kg == pytest.approx(payload, abs=1.0)
    failed = study.case("0.75")
    assert not failed.optimum_reaches_orbit and not failed.law_reaches_orbit
    # in mission terms: 17.0 kg is the most the 0.75 vehicle puts into the 400 km orbit
    assert failed.max_payload_kg == pytest.approx(17.0, abs=1.0)
    for key in ("0.75+x3=0.8275", "0.75+x3=0.83", "0.75+isp3=316.6", "0.75+isp3=330"):
        assert study.case(key).optimum_reaches_orbit
    # THESIS vs LAW: with the thesis's closed-loop law (ascentopt's implementation: generic aero on a
    # 1.2 m body, 3-DOF) the 0.75 vehicle's stages 1-2 leave stage 3 to give 3398.7 + 1103 = ~4500 m/s,
    # more than the 4205.8 m/s of the thesis's budget (eq. 5.9; 4305.8 in eqs. 5.10-5.11, from which
    # 0.8275 and 316.6 s follow). So on our law's flight the thesis's thresholds fall short (0.8275:
    # 250 g ln(1/0.1725) = 4309 m/s, ~170 m/s short) and even its simulated 0.83 (fig 5.13) misses;
    # only Isp 330 s (fig 5.14) reaches orbit. The thesis's fixes are thresholds of its own estimate.
    assert not study.case("0.75+x3=0.8275").law_reaches_orbit
    assert 100.0 < study.case("0.75+x3=0.8275").law_speed_short_m_s < 250.0
    assert study.case("0.75+isp3=330").law_reaches_orbit
    # the critical stage-3 values by optimisation (the optimum carries exactly 30 kg)
    fraction, isp = study.critical
    assert fraction.value == pytest.approx(0.7672, abs=0.002) and fraction.value < 0.8275
    assert isp.value == pytest.approx(262.8, abs=1.0) and isp.value < 316.6
    # both need the same stage-3 ideal delta-v (~3573 m/s), far below the thesis's 4205.8 m/s
    dv = study.stage_3_ideal_delta_v
    assert dv["critical_fraction"] == pytest.approx(dv["critical_isp"], abs=2.0)
    assert dv["critical_fraction"] < THESIS_STAGE_3_REQUIREMENT[0] - 500.0
    paths = study.write(tmp_path)
    assert "17.0" in paths[1].read_text()


# == payload map ===================================================================================

ALTITUDES, INCLINATIONS = (400.0, 420.0), (30.0, 35.0)


@pytest.fixture(scope="module")
def local_map(tmp_path_factory):
    from ascentopt.studies.payload_map import payload_map
    out = tmp_path_factory.mktemp("payload_map")
    result = payload_map(load("thesis_400km"), ALTITUDES, INCLINATIONS, out, workers=2, progress=False)
    return out, result


def test_payload_map_2x2_runs_locally(local_map):
    out, result = local_map
    assert result.complete and not result.failed, result.to_markdown()
    assert len(result.solved_now) == 4 and not result.resumed
    grid = result.grid()
    # a higher or more inclined orbit costs payload (~111 kg at 400 km / 30 deg)
    assert grid[0, 0] == pytest.approx(111.4, abs=0.5)
    assert grid[0, 0] > grid[0, 1] and grid[0, 0] > grid[1, 0] and grid[1, 1] < min(grid[0, 1], grid[1, 0])
    for record in result.points.values():
        assert record["insertion_inclination_deg"] == pytest.approx(record["inclination_deg"], abs=1e-6)
        assert record["insertion_altitude_km"] == pytest.approx(record["altitude_km"], abs=1e-3)
    starts = sorted(r["start"] for r in result.points.values())
    assert sum(s.startswith("planar seed") for s in starts) == 1          # one seed, the rest warm
    assert sum(s.startswith("warm start from") for s in starts) == 3
    lines = (out / "payload_map.jsonl").read_text().splitlines()
    assert len(lines) == 4 and len({json.loads(line)["key"] for line in lines}) == 4


def test_payload_map_rerun_solves_nothing(local_map):
    from ascentopt.studies.payload_map import payload_map
    out, first = local_map
    again = payload_map(load("thesis_400km"), ALTITUDES, INCLINATIONS, out, workers=2, progress=False)
    assert again.solved_now == [] and sorted(again.resumed) == sorted(first.points)
    assert (again.grid() == first.grid()).all()
    assert len((out / "payload_map.jsonl").read_text().splitlines()) == 4


def test_payload_map_resumes_an_interrupted_run_on_a_local_cluster(local_map, tmp_path):
    # an interrupted run: two points in the checkpoint; the re-run on a Dask cluster solves the
    # other two only, warm-started from the two kept
    distributed = pytest.importorskip("distributed")
    from ascentopt.studies.payload_map import payload_map
    out, first = local_map
    resumed_dir = tmp_path / "resumed"
    shutil.copytree(out, resumed_dir)
    checkpoint = resumed_dir / "payload_map.jsonl"
    lines = checkpoint.read_text().splitlines()
    kept = {json.loads(line)["key"] for line in lines[:2]}
    checkpoint.write_text("\n".join(lines[:2]) + "\n")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        result = payload_map(load("thesis_400km"), ALTITUDES, INCLINATIONS, resumed_dir,
                             scheduler=cluster.scheduler_address, progress=False)
    assert sorted(result.resumed) == sorted(kept)
    assert sorted(result.solved_now) == sorted(set(first.points) - kept)     # no point solved twice
    assert result.complete and not result.failed
    assert abs(result.grid() - first.grid()).max() < 0.3      # the same optimum, up to mesh noise
    lines = checkpoint.read_text().splitlines()
    assert len(lines) == 4 and len({json.loads(line)["key"] for line in lines}) == 4


def test_payload_map_refuses_another_missions_checkpoint(local_map):
    from ascentopt.studies.payload_map import payload_map
    out, _ = local_map
    with pytest.raises(ProblemError, match="another mission"):
        payload_map(load("thesis_300km"), ALTITUDES, INCLINATIONS, out, progress=False)


def test_cli_payload_map_writes_the_outputs(local_map, capsys):
    out, _ = local_map
    code = run_cli(["study", "payload-map", str(PROBLEMS / "thesis_400km.toml"), "--out", str(out),
                    "--altitudes", "400,420", "--inclinations", "30,35", "--no-progress"])
    assert code == 0
    for name in ("payload_map.json", "payload_map.md", "payload_map.png"):
        assert (out / name).stat().st_size > 0
    data = json.loads((out / "payload_map.json").read_text())
    assert data["complete"] and data["solved_this_run"] == []
    assert "| 400 km |" in capsys.readouterr().out


def test_cli_bad_input_exits_2_with_one_line(tmp_path, capsys):
    # 10 deg cannot be reached from the 22.4 deg site: refused before any solve
    code = run_cli(["study", "payload-map", str(PROBLEMS / "thesis_400km.toml"), "--out", str(tmp_path),
                    "--altitudes", "400", "--inclinations", "10"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "cannot be reached" in err
    assert run_cli(["study", "split", str(PROBLEMS / "thesis_300km.toml"), "--out", str(tmp_path),
                    "--shares", "abc"]) == 2
    assert run_cli(["study", "sensitivities", str(tmp_path / "missing.toml"), "--out", str(tmp_path)]) == 2
    assert run_cli(["study", "fractions", str(PROBLEMS / "thesis_fraction_075.toml"), "--out",
                    str(tmp_path), "--cases", "0.70"]) == 2


# == sensitivities =================================================================================

@pytest.fixture(scope="module")
def sensitivity_base():
    from ascentopt import solve
    return solve(load("thesis_300km"), sensitivities=True)


def test_sensitivity_parameters_are_opt_in(sensitivity_base):
    from ascentopt.mission.launch import launch_geometry, make_dynamics
    from ascentopt.optimal.nlp import build_nlp
    from ascentopt.optimal.scaling import CanonicalUnits
    from ascentopt.optimal.solve import initial_meshes
    from ascentopt.transcription import make_transcription
    problem = load("thesis_300km")
    frame, state = launch_geometry(problem)
    args = (problem, make_dynamics(problem, frame), make_transcription("hermite-simpson", 3),
            initial_meshes(problem, 10), CanonicalUnits.for_problem(problem), state)
    plain, with_parameters = build_nlp(*args), build_nlp(*args, sensitivities=True)
    assert plain.parameters == {} and not any("sensitivity" in label for label, _ in plain.constraints.labels)
    assert with_parameters.n_variables == plain.n_variables + 9          # 3 stages x dry mass, Isp, thrust
    assert with_parameters.constraints.labels[:-9] == plain.constraints.labels
    # the parameters fixed at 1 change nothing: the same optimum as the plain NLP (85.99 kg)
    assert sensitivity_base.success
    assert sensitivity_base.payload_mass == pytest.approx(solved("thesis_300km").payload_mass, abs=2e-3)


def test_sensitivities_match_finite_differences(sensitivity_base):
    from ascentopt.studies.sensitivities import TOLERANCE, sensitivity_study
    problem = load("thesis_300km")
    study = sensitivity_study(problem, elements=["stage 1", "stage 2"], kinds=["dry_mass", "isp"],
                              base=sensitivity_base)
    study.items += sensitivity_study(problem, elements=["stage 2"], kinds=["thrust"], base=sensitivity_base).items
    assert study.passed
    for item in study.items:
        assert item.relative_difference < TOLERANCE, item.to_dict()
    # in mission units (kg of payload per kg / s / kN)
    assert study.get("dry_mass", "stage 1").value == pytest.approx(-0.01343, rel=0.01)
    assert study.get("dry_mass", "stage 2").value == pytest.approx(-0.1024, rel=0.01)
    assert study.get("isp", "stage 1").value == pytest.approx(0.902, rel=0.01)
    assert study.get("isp", "stage 2").value == pytest.approx(1.277, rel=0.01)
    assert study.get("thrust", "stage 2").value == pytest.approx(0.0975, rel=0.02)


def test_top_stage_dry_mass_trades_one_for_one_with_payload(sensitivity_base):
    # stage 3 is never dropped: a kg of its shell is a kg of payload, exactly
    from ascentopt.studies.sensitivities import sensitivity_study
    study = sensitivity_study(load("thesis_300km"), elements=["stage 3"], kinds=["dry_mass"], check=False,
                              base=sensitivity_base)
    assert study.get("dry_mass", "stage 3").value == pytest.approx(-1.0, abs=1e-6)


@pytest.mark.full_study
def test_every_sensitivity_within_two_percent_of_its_finite_difference(tmp_path):
    from ascentopt.studies.sensitivities import sensitivity_study
    study = sensitivity_study(load("thesis_300km"))
    assert len(study.items) == 9 and study.passed, study.to_markdown()
    assert study.worst_relative_difference < 0.02
    paths = study.write(tmp_path)
    assert json.loads(paths[0].read_text())["passed"]


@pytest.mark.full_study
def test_cli_sensitivities(tmp_path):
    assert run_cli(["study", "sensitivities", str(PROBLEMS / "thesis_300km.toml"), "--out", str(tmp_path),
                    "--elements", "stage 2", "--kinds", "isp"]) == 0
    data = json.loads((tmp_path / "sensitivities.json").read_text())
    (item,) = data["sensitivities"]
    assert item["value"] == pytest.approx(1.277, rel=0.01) and item["relative_difference"] < 0.02
    assert math.isfinite(item["finite_difference"])
