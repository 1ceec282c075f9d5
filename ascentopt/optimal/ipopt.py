"""Ipopt for the ascent NLP: the options ascentopt sets, the ones a caller may add, and the statuses.

:func:`solver_options` is the one place the options of a solve round are assembled: ascentopt's own
(tolerances and iteration limit from the mission's ``[solver]``, printing from ``verbose``, the
barrier strategy), then the start options of the round (:data:`WARM_START_OPTIONS` and its kin),
then a caller's :class:`IpoptOptions`. An :class:`IpoptOptions` may not set what ascentopt owns
(:data:`OWNED_OPTIONS`): those come from the mission or from :func:`ascentopt.solve`'s arguments,
and overriding them would quietly contradict either. It may replace a round's starting values
(``mu_init``, ``bound_push``, ...): that is what the studies' neighbour start does.

:class:`IpoptStatus` names Ipopt's return statuses, which of them count as converged, and the
words a failure message uses for them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum

#: Ipopt options for a start from a converged solution (a refined mesh, the warm-up's answer, a
#: user's warm start): a small barrier parameter and bound push keep Ipopt near that point, which
#: the default barrier (adaptive from 0.1) pushes it away from
WARM_START_OPTIONS = {"ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-5,
                      "ipopt.bound_push": 1e-8, "ipopt.bound_frac": 1e-8}

#: ... and with the previous round's multipliers moved to the new mesh: the barrier parameter
#: starts near where the previous solve ended
DUAL_WARM_START_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-9,
                           "ipopt.warm_start_bound_push": 1e-8, "ipopt.warm_start_mult_bound_push": 1e-8,
                           "ipopt.warm_start_slack_bound_push": 1e-8}

#: ... for the round after the warm-up, whose angle-of-attack limits are new (their multipliers
#: start at zero) and may be violated: a barrier parameter that lets Ipopt move
NEW_BLOCKS_DUAL_OPTIONS = {"ipopt.mu_init": 1e-7}

#: upper bound of the adaptive barrier parameter (Ipopt's default 1e5): in canonical units the
#: objective and constraints are O(1), and a larger barrier only pushes iterates away
ADAPTIVE_MU_MAX = 1.0

#: ... but the bounded barrier can settle in a locally infeasible region from a poor guess: a
#: warm-up that fails is retried once with Ipopt's own bound
WARM_UP_RETRY_OPTIONS = {"ipopt.mu_max": 1e5}

#: options ascentopt sets itself, and where their value comes from
OWNED_OPTIONS: dict[str, str] = {
    "ipopt.tol": "the mission's solver.tolerance sets it",
    "ipopt.constr_viol_tol": "the mission's solver.tolerance sets it",
    "ipopt.max_iter": "the mission's solver.max_iterations sets it",
    "ipopt.print_level": "solve(verbose=...) sets it",
    "ipopt.sb": "ascentopt silences Ipopt's banner",
    "print_time": "ascentopt measures the solve times itself",
    "ipopt.mu_strategy": "the warm-up and warm starts choose the barrier strategy",
    "ipopt.mu_max": "the warm-up and its retry choose the barrier's bound",
    "ipopt.warm_start_init_point": "it is set when multipliers are carried over from a previous solve",
    "ipopt.hessian_approximation": "the NLP supplies its exact Hessian (solve(structured_derivatives=...))",
    "grad_f": "solve(structured_derivatives=...) sets the NLP's derivatives",
    "jac_g": "solve(structured_derivatives=...) sets the NLP's derivatives",
    "hess_lag": "solve(structured_derivatives=...) sets the NLP's derivatives",
}


def _option_name(name: str) -> str:
    """CasADi's spelling: Ipopt options as ``ipopt.<name>``; CasADi's own ones as they are."""
    if name.startswith("ipopt.") or name in OWNED_OPTIONS:
        return name
    return f"ipopt.{name}"


@dataclass(frozen=True, init=False)
class IpoptOptions:
    """Extra Ipopt options for a solve (``solve(problem, ipopt=IpoptOptions({...}))``): names with
    or without the ``ipopt.`` prefix, values as Ipopt takes them. They are applied after ascentopt's
    own, in every NLP round of the solve. Raises ValueError for an option ascentopt owns
    (:data:`OWNED_OPTIONS`), naming it and where its value comes from."""

    options: tuple[tuple[str, object], ...] = ()

    def __init__(self, options: Mapping[str, object] | None = None):
        items = []
        for name, value in dict(options or {}).items():
            if not isinstance(name, str):
                raise ValueError(f"Ipopt option names are strings, got {name!r}")
            key = _option_name(name)
            if key in OWNED_OPTIONS:
                raise ValueError(f"Ipopt option {name!r} is set by ascentopt: {OWNED_OPTIONS[key]}")
            items.append((key, value))
        object.__setattr__(self, "options", tuple(items))

    def as_dict(self) -> dict[str, object]:
        """The options in CasADi's spelling (``ipopt.<name>``), for :func:`casadi.nlpsol`."""
        return dict(self.options)

    def updated(self, other: IpoptOptions | None) -> IpoptOptions:
        """These options with ``other``'s added (``other`` wins where both set one)."""
        if other is None:
            return self
        return IpoptOptions({**self.as_dict(), **other.as_dict()})

    def __bool__(self) -> bool:
        return bool(self.options)


def solver_options(tolerance: float, max_iterations: int, verbose: bool, start: Mapping[str, object],
                   extra: IpoptOptions | None = None) -> dict[str, object]:
    """The options of one NLP round: ascentopt's own, then the round's ``start`` options
    (:data:`WARM_START_OPTIONS` and its kin, which may change the barrier strategy), then ``extra``."""
    options: dict[str, object] = {
        "ipopt.tol": tolerance,
        "ipopt.constr_viol_tol": tolerance,
        "ipopt.max_iter": max_iterations,
        "ipopt.print_level": 5 if verbose else 0,
        "ipopt.sb": "yes",
        "print_time": False,
        "ipopt.mu_strategy": "adaptive",
        "ipopt.mu_max": ADAPTIVE_MU_MAX,
    }
    options.update(start)
    if extra is not None:
        options.update(extra.as_dict())
    return options


class IpoptStatus(StrEnum):
    """Ipopt's return statuses as CasADi reports them (``solver.stats()["return_status"]``)."""

    SOLVE_SUCCEEDED = "Solve_Succeeded"
    SOLVED_TO_ACCEPTABLE_LEVEL = "Solved_To_Acceptable_Level"
    INFEASIBLE_PROBLEM_DETECTED = "Infeasible_Problem_Detected"
    SEARCH_DIRECTION_BECOMES_TOO_SMALL = "Search_Direction_Becomes_Too_Small"
    DIVERGING_ITERATES = "Diverging_Iterates"
    USER_REQUESTED_STOP = "User_Requested_Stop"
    FEASIBLE_POINT_FOUND = "Feasible_Point_Found"
    MAXIMUM_ITERATIONS_EXCEEDED = "Maximum_Iterations_Exceeded"
    RESTORATION_FAILED = "Restoration_Failed"
    ERROR_IN_STEP_COMPUTATION = "Error_In_Step_Computation"
    MAXIMUM_CPUTIME_EXCEEDED = "Maximum_CpuTime_Exceeded"
    MAXIMUM_WALLTIME_EXCEEDED = "Maximum_WallTime_Exceeded"
    NOT_ENOUGH_DEGREES_OF_FREEDOM = "Not_Enough_Degrees_Of_Freedom"
    INVALID_PROBLEM_DEFINITION = "Invalid_Problem_Definition"
    INVALID_OPTION = "Invalid_Option"
    INVALID_NUMBER_DETECTED = "Invalid_Number_Detected"
    UNRECOVERABLE_EXCEPTION = "Unrecoverable_Exception"
    NONIPOPT_EXCEPTION_THROWN = "NonIpopt_Exception_Thrown"
    INSUFFICIENT_MEMORY = "Insufficient_Memory"
    INTERNAL_ERROR = "Internal_Error"

    @classmethod
    def of(cls, status: str) -> IpoptStatus | None:
        """The member of a status text; None for one Ipopt does not define (e.g. "unknown")."""
        try:
            return cls(status)
        except ValueError:
            return None

    @property
    def converged(self) -> bool:
        """An optimum on the mesh (whatever its re-integration says)."""
        return self in (IpoptStatus.SOLVE_SUCCEEDED, IpoptStatus.SOLVED_TO_ACCEPTABLE_LEVEL)


#: status texts of a converged NLP
CONVERGED_STATUSES = frozenset(s.value for s in IpoptStatus if s.converged)

#: what a failure message says for a status (others: "Ipopt stopped (<status>)")
_FAILURE_REASONS = {
    IpoptStatus.INFEASIBLE_PROBLEM_DETECTED: "Ipopt finds that the targets and limits cannot all be met",
    IpoptStatus.MAXIMUM_ITERATIONS_EXCEEDED: "Ipopt ran out of iterations (solver.max_iterations)",
    IpoptStatus.RESTORATION_FAILED: "Ipopt could not restore feasibility",
}


def is_converged(status: str) -> bool:
    """Whether a status text (an :class:`ascentopt.AscentResult`'s ``status``) is a converged NLP."""
    return status in CONVERGED_STATUSES


def failure_reason(status: str) -> str:
    """Why Ipopt stopped, in words, for a failure message."""
    member = IpoptStatus.of(status)
    return _FAILURE_REASONS.get(member, f"Ipopt stopped ({status})")   # type: ignore[arg-type]
