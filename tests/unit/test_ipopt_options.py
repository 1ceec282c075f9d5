"""Ipopt options passed into solve(): what ascentopt owns is refused, the rest reaches Ipopt."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import ascentopt
from ascentopt.optimal.ipopt import (
    CONVERGED_STATUSES,
    OWNED_OPTIONS,
    WARM_START_OPTIONS,
    IpoptOptions,
    IpoptStatus,
    failure_reason,
    is_converged,
    solver_options,
)

PROBLEMS = Path(__file__).resolve().parents[2] / "problems"


@pytest.mark.parametrize("name, source", [("max_iter", "solver.max_iterations"),
                                          ("ipopt.tol", "solver.tolerance"),
                                          ("print_level", "verbose"),
                                          ("hessian_approximation", "structured_derivatives"),
                                          ("print_time", "solve times"),
                                          ("hess_lag", "structured_derivatives")])
def test_an_option_ascentopt_owns_is_refused_with_where_it_comes_from(name, source):
    with pytest.raises(ValueError, match=name) as error:
        IpoptOptions({name: 1})
    assert source in str(error.value)


def test_every_option_ascentopt_sets_itself_is_owned():
    assert set(solver_options(1e-8, 100, verbose=False, start={})) <= set(OWNED_OPTIONS)


def test_foreign_options_are_spelled_for_casadi_and_applied_last():
    options = IpoptOptions({"acceptable_iter": 3, "ipopt.mu_init": 1e-2})
    assert options.as_dict() == {"ipopt.acceptable_iter": 3, "ipopt.mu_init": 1e-2}
    assert IpoptOptions({"acceptable_iter": 3}) == IpoptOptions({"ipopt.acceptable_iter": 3})
    merged = solver_options(1e-8, 100, False, WARM_START_OPTIONS, options)
    assert merged["ipopt.mu_init"] == 1e-2 and merged["ipopt.acceptable_iter"] == 3
    assert merged["ipopt.mu_strategy"] == "monotone"                 # the start options stay
    assert options.updated(IpoptOptions({"mu_init": 1e-3})).as_dict()["ipopt.mu_init"] == 1e-3
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.options = ()


def test_a_foreign_option_reaches_ipopt():
    problem = ascentopt.MissionProblem.from_toml(PROBLEMS / "delta_iii.toml")
    result = ascentopt.solve(problem, intervals=6, refine=False, ipopt=IpoptOptions({"max_cpu_time": 1e-9}))
    assert result.status == "Maximum_CpuTime_Exceeded" and not result.success
    assert "Ipopt stopped (Maximum_CpuTime_Exceeded)" in result.message


def test_solve_takes_its_options_by_keyword():
    problem = ascentopt.MissionProblem.from_toml(PROBLEMS / "delta_iii.toml")
    with pytest.raises(TypeError):
        ascentopt.solve(problem, "radau")


def test_converged_statuses():
    assert CONVERGED_STATUSES == {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
    assert IpoptStatus.of("Solve_Succeeded").converged
    assert IpoptStatus.SOLVED_TO_ACCEPTABLE_LEVEL.converged
    assert not IpoptStatus.INFEASIBLE_PROBLEM_DETECTED.converged
    assert not IpoptStatus.MAXIMUM_ITERATIONS_EXCEEDED.converged
    assert IpoptStatus.of("unknown") is None and not is_converged("unknown")
    assert is_converged("Solved_To_Acceptable_Level") and not is_converged("Restoration_Failed")


def test_failure_reasons():
    assert failure_reason("Infeasible_Problem_Detected") == \
        "Ipopt finds that the targets and limits cannot all be met"
    assert failure_reason("Maximum_Iterations_Exceeded") == \
        "Ipopt ran out of iterations (solver.max_iterations)"
    assert failure_reason("Restoration_Failed") == "Ipopt could not restore feasibility"
    assert failure_reason("Diverging_Iterates") == "Ipopt stopped (Diverging_Iterates)"
    assert failure_reason("unknown") == "Ipopt stopped (unknown)"
