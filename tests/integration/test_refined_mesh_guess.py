"""A solution moved to a refined mesh starts Ipopt next to the new optimum.

The refined-mesh guess samples the previous solution with its transcription's own polynomials
(Hermite-Simpson: the cubic of the Hermite defect; Radau: the collocation polynomial), so the new
collocation defects are of the order of the local truncation error. Cubic splines through the
points (the fallback for simulated trajectories) ring at the corners of the attitude-rate history
and leave defects far larger. Measured on Delta III (Betts 2010, Ex. 6.15), 10 -> 20 intervals:
Hermite-Simpson 9e-6 (own) against 2e-3 (spline) in canonical units; Radau 3.5e-3 against 4.2e-3.

Radau is limited by its control rule: its interpolant is the degree-d polynomial through the
interval's d + 1 points, the first of which is the previous interval's last collocation point,
while the state polynomial's slope is fixed by the d collocation points only (degree d - 1); the
attitude states, whose rates are the controls, then miss the new defects by the difference.
"""

import casadi as ca
import numpy as np
import pytest

import ascentopt
from ascentopt.optimal import solve as solve_module
from ascentopt.optimal.guess import guess_to_vector
from ascentopt.optimal.nlp import build_nlp
from ascentopt.optimal.scaling import CanonicalUnits
from ascentopt.transcription import make_transcription

from ..conftest import PROBLEMS


def largest_defect(problem, scheme, meshes, guess) -> float:
    frame, launch_state = solve_module.launch_geometry(problem)
    dynamics = solve_module.make_dynamics(problem, frame)
    nlp = build_nlp(problem, dynamics, scheme, meshes, CanonicalUnits.for_problem(problem), launch_state)
    g = ca.Function("g", [nlp.variables.vector], [ca.vertcat(*nlp.constraints.exprs)])
    values = np.asarray(g(guess_to_vector(nlp, guess))).ravel()
    rows = np.array([label.startswith("equations of motion") for label in nlp.constraints.label_of_rows()])
    return float(np.max(np.abs(values[rows])))


@pytest.mark.parametrize("name, own_limit, ratio", [("hermite-simpson", 1e-4, 0.1), ("radau", 1e-2, 1.0)])
def test_refined_mesh_guess_meets_the_new_defects(name, own_limit, ratio):
    problem = ascentopt.MissionProblem.from_toml(PROBLEMS / "delta_iii.toml")
    coarse = ascentopt.solve(problem, transcription=name, intervals=10, refine=False)
    assert coarse.success or coarse.status == "Solve_Succeeded"
    scheme = make_transcription(name, problem.solver.radau_degree)
    phases = coarse.phase_solutions
    fine = [phase.mesh.split(list(range(phase.mesh.intervals))) for phase in phases]
    own = largest_defect(problem, scheme, fine, solve_module.trajectory_guess(phases, coarse.payload_mass, scheme))
    spline = largest_defect(problem, scheme, fine, solve_module.trajectory_guess(phases, coarse.payload_mass))
    assert own < own_limit                 # canonical units
    assert own < ratio * spline
