"""Command-line interface: a thin layer over the public functions.

Exit status: 0 success, 1 a solve or run that did not succeed, 2 bad input (mission file, options).
"""

from __future__ import annotations

import argparse
import sys

from .errors import ProblemError


def integer_at_least(minimum: int):
    """An argparse type: an integer no smaller than ``minimum``, with a one-line error."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be at least {minimum}, got {value}")
        return value
    return parse


_positive_int = integer_at_least(2)


def load_problem(path: str):
    from .problem import MissionProblem
    return MissionProblem.from_toml(path)


_load = load_problem


def _cmd_check(args) -> int:
    from .summary import summarize
    print(summarize(_load(args.problem)).to_text())
    return 0


def warm_start_guess(problem, method: str):
    """``(guess, note)`` for ``ascentopt solve --warm-start METHOD``: the initial guess (None: the
    default guess) and, when the method's own design failed (a Newton design that did not
    converge, a closed-loop flight that did not reach orbit), why the default guess is used
    instead (else None). A failed design's last iterate is no trajectory to start from: the
    Newton program tumbling short of a 1500 km target took Ipopt 420 iterations to a poor point
    where the default guess took 30 (``benchmarks/warm_starts.py --vehicle delta_iii``)."""
    if method == "default":
        return None, None
    if method == "newton":
        from .engineering.newton import design_newton
        from .engineering.newton_payload import design_newton_max_payload
        # a maximum-payload mission starts from the program's own payload capability: its masses
        # are then those of the optimum's neighbourhood, not of the file's payload
        design = (design_newton_max_payload(problem) if problem.objective == "max-payload"
                  else design_newton(problem))
        failed = None if design.converged else f"the Newton design did not converge ({design.message})"
    else:
        from .engineering.closed_loop import fly_closed_loop
        design = fly_closed_loop(problem)
        failed = None if design.reached_orbit else "the thesis's closed-loop law did not reach orbit"
    if design.flight is None and failed is None:
        failed = f"the {method} method produced no trajectory"
    if failed is not None:
        return None, f"{failed}; solving from the default guess"
    return design.flight.to_guess(), None


def _cmd_solve(args) -> int:
    from .optimal.solve import solve
    from .plotting import save_result_plots
    problem = _load(args.problem)
    guess, note = warm_start_guess(problem, args.warm_start)
    if note:
        print(f"warm start: {note}")
    result = solve(problem, transcription=args.transcription, intervals=args.intervals,
                   guess=guess, refine=not args.no_refine, verbose=args.verbose)
    print(result.summary_text())
    if args.out:
        paths = result.write(args.out)
        if result.success:
            paths += save_result_plots(result, args.out)
        print("wrote " + ", ".join(str(p) for p in paths))
    return 0 if result.success else 1


def _cmd_newton(args) -> int:
    from .engineering.newton import design_newton, write_newton_report
    from .engineering.newton_payload import design_newton_max_payload
    problem = _load(args.problem)
    result = design_newton_max_payload(problem) if args.max_payload else design_newton(problem)
    print(result.summary_text() if hasattr(result, "summary_text") else _design_text(result.to_dict()))
    if args.out:
        paths = write_newton_report(result, args.out)
        print("wrote " + ", ".join(str(p) for p in paths))
    return 0 if result.converged else 1


def _cmd_closed_loop(args) -> int:
    from .engineering.closed_loop import fly_closed_loop, write_closed_loop_report
    result = fly_closed_loop(_load(args.problem), altitude_feedback=not args.no_feedback,
                             turn_time_error_s=args.turn_time_error,
                             ignition_time_error_s=args.ignition_time_error)
    print(result.summary_text())
    if args.out:
        paths = write_closed_loop_report(result, args.out)
        print("wrote " + ", ".join(str(p) for p in paths))
    return 0 if result.reached_orbit else 1


def _cmd_compare(args) -> int:
    from .compare import compare
    comparison = compare(_load(args.problem))
    print(comparison.to_markdown())
    paths = comparison.write(args.out)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0 if comparison.methods[0].available else 1


def _design_text(data: dict) -> str:
    lines = [f"{k}: {v}" for k, v in data.items() if k not in ("history", "insertion", "last_iterate")]
    if data.get("insertion"):
        lines.append("insertion: " + ", ".join(f"{k} {v:.6g}" for k, v in data["insertion"].items()))
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ascentopt", description="Optimal launch-vehicle ascent design.")
    sub = parser.add_subparsers(dest="command", required=True)
    check = sub.add_parser("check", help="validate a mission file and print its summary")
    check.add_argument("problem", help="mission file (TOML)")
    check.set_defaults(func=_cmd_check)
    solve = sub.add_parser("solve", help="find the optimal ascent (direct collocation + Ipopt)")
    solve.add_argument("problem", help="mission file (TOML)")
    solve.add_argument("--out", help="directory for result.json, trajectory.csv and plots")
    solve.add_argument("--transcription", choices=("hermite-simpson", "radau"),
                       help="override the mission's [solver] transcription")
    solve.add_argument("--intervals", type=_positive_int, help="mesh intervals per phase (initial mesh)")
    solve.add_argument("--no-refine", action="store_true", help="skip mesh refinement")
    solve.add_argument("--verbose", action="store_true", help="print Ipopt's iteration log")
    solve.add_argument("--warm-start", choices=("default", "newton", "closed-loop"), default="default",
                       help="initial guess: the interpolated default, or a forward flight of the Newton "
                            "iterative design or the thesis's closed-loop law")
    solve.set_defaults(func=_cmd_solve)
    newton = sub.add_parser("newton", help="Newton iterative design of a pitch/azimuth program (Chen)")
    newton.add_argument("problem", help="mission file (TOML)")
    newton.add_argument("--out", help="directory for newton.json and its plot")
    newton.add_argument("--max-payload", action="store_true",
                        help="design for the largest payload the program carries (propellant used "
                             "down to the last burn's reserve); default: the mission's payload")
    newton.set_defaults(func=_cmd_newton)
    closed = sub.add_parser("closed-loop", help="fly the thesis's gravity-turn + altitude-feedback law (Hsiao)")
    closed.add_argument("problem", help="mission file (TOML)")
    closed.add_argument("--out", help="directory for closed_loop.json and its plot")
    closed.add_argument("--no-feedback", action="store_true", help="fly without the altitude feedback")
    closed.add_argument("--turn-time-error", type=float, default=0.0, metavar="S",
                        help="error added to the predicted pitch-over time, s")
    closed.add_argument("--ignition-time-error", type=float, default=0.0, metavar="S",
                        help="error added to the stage-3 ignition time, s")
    closed.set_defaults(func=_cmd_closed_loop)
    comp = sub.add_parser("compare", help="optimal ascent versus the Newton program and the thesis's law")
    comp.add_argument("problem", help="mission file (TOML)")
    comp.add_argument("--out", required=True, help="directory for compare.md, compare.json and compare.png")
    comp.set_defaults(func=_cmd_compare)
    from .cli_nesc import add_parser as add_nesc
    add_nesc(sub)
    from .cli_verify import add_parsers as add_verification
    add_verification(sub)
    from .cli_studies import add_parsers as add_studies
    add_studies(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ProblemError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
