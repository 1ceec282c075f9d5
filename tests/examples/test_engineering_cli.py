"""`ascentopt newton` and `ascentopt closed-loop` from the command line (issue: engineering methods)."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
INSERTION_KEYS = {"altitude_km", "speed_m_s", "flight_path_angle_deg", "inclination_deg", "a_m", "e",
                  "raan_deg", "argp_deg"}


def run(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "ascentopt", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)


def test_newton_writes_its_report(tmp_path):
    done = run("newton", "problems/thesis_300km.toml", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads((tmp_path / "newton.json").read_text())
    for key in ("converged", "iterations", "parameters", "history", "payload_kg", "insertion"):
        assert key in data
    assert data["converged"] is True and data["iterations"] <= 8        # issue: at most 8
    assert INSERTION_KEYS <= set(data["insertion"])
    assert (tmp_path / "newton.png").exists()


def test_newton_max_payload_reports_the_program_capability(tmp_path):
    done = run("newton", "problems/thesis_300km_reserve.toml", "--max-payload", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads((tmp_path / "newton.json").read_text())
    assert data["converged"] is True
    # the search starts at the file's 30 kg and ends with the last stage down to its 9.5 kg reserve
    assert data["payload_search"][0]["payload_kg"] == 30.0
    assert data["payload_kg"] > 30.0 and 0.0 <= data["propellant_margin_kg"] <= 0.05
    assert "payload capability" in done.stdout


def test_closed_loop_writes_its_report(tmp_path):
    done = run("closed-loop", "problems/thesis_300km.toml", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads((tmp_path / "closed_loop.json").read_text())
    assert data["reached_orbit"] is True
    assert INSERTION_KEYS <= set(data["insertion"])
    # Hsiao 2010 fig 5.1: inserted at 300.02 km; the altitude loop holds ours within 0.1 km
    assert abs(data["insertion"]["altitude_km"] - 300.0) < 0.1


def test_closed_loop_on_a_mission_it_does_not_fit_is_a_clean_error():
    done = run("closed-loop", "problems/delta_iii.toml")
    assert done.returncode == 2
    assert done.stderr.startswith("error: phases:") and "Traceback" not in done.stderr


def test_solve_with_newton_warm_start(tmp_path):
    done = run("solve", "problems/delta_iii.toml", "--warm-start", "newton", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads((tmp_path / "result.json").read_text())
    assert abs(data["final_mass_kg"] - 7529.712) < 0.01                # Betts 2010 Ex. 6.15


def test_a_failed_engineering_design_is_not_a_warm_start():
    # thesis Table 5.2: the 0.75 vehicle does not reach 400 km, so the Newton design does not
    # converge; its last iterate is no trajectory to start from: the default guess is used, and
    # the note says why
    from ascentopt.cli._args import load_problem
    from ascentopt.engineering.warm_start import warm_start_guess
    guess, note = warm_start_guess(load_problem("problems/thesis_fraction_075.toml"), "newton")
    assert guess is None
    assert note.startswith("the Newton design did not converge (") and "short of the cut-off speed" in note
    assert note.endswith("solving from the default guess")
    guess, note = warm_start_guess(load_problem("problems/thesis_300km.toml"), "closed-loop")
    assert guess is not None and note is None
