"""``ascentopt nesc CASE``: fly NASA NESC 6-DOF check-cases and print the comparison table.

Registered by :func:`add_parser` on the main parser's subcommands. Exit status 0 when every case
run is within the NASA tools' spread (and, for case 17, within the end-value limits), 1 otherwise,
2 when the check-case data are not found.
"""

from __future__ import annotations

import argparse
import sys

from ..nesc import ATMOSPHERES, CASES, CONVENTIONS, format_comparison, run_case


def _case(text: str):
    if text == "all":
        return CASES
    try:
        number = int(text)
    except ValueError:
        number = None
    if number not in CASES:
        raise argparse.ArgumentTypeError(
            f"must be one of {', '.join(map(str, CASES))} or all, got {text!r}")
    return (number,)


def _cmd_nesc(args) -> int:
    all_passed = True
    for number in args.case:
        try:
            comparison = run_case(number, data_dir=args.data_dir, conventions=args.conventions,
                                  atmosphere=args.atmosphere)
        except FileNotFoundError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(format_comparison(comparison))
        print()
        all_passed = all_passed and comparison.passed
    return 0 if all_passed else 1


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``nesc CASE [--conventions model|sim_06] [--atmosphere us76|sim_01|sim_02]
    [--data-dir DIR]``."""
    parser = subparsers.add_parser(
        "nesc", help="fly NASA NESC 6-DOF check-cases (NASA/TM-2015-218675) and compare",
        description="Fly NASA NESC atmospheric check-cases with the rigid-body 6-DOF core and "
                    "compare with the NASA simulation tools: largest deviation from their mean "
                    "against their spread.")
    parser.add_argument("case", type=_case, metavar="CASE",
                        help=f"check-case number ({', '.join(map(str, CASES))}) or all")
    parser.add_argument("--conventions", choices=CONVENTIONS, default="model",
                        help="case 17: fly the DAVE-ML models as published (model, default) or "
                             "with the NASA tool's own conventions (sim_06)")
    parser.add_argument("--atmosphere", choices=ATMOSPHERES, default="us76",
                        help="the exact US 1976 standard (us76, default) or the table lookup a "
                             "NASA tool used: five-figure density ratios every 1 km (sim_01) or "
                             "every 500 m (sim_02), interpolated linearly")
    parser.add_argument("--data-dir", default=None,
                        help="folder with the copied check-case data (default: the package data "
                             "ascentopt/data/nesc, or $ASCENTOPT_NESC_DATA)")
    parser.set_defaults(func=_cmd_nesc)
    return parser
