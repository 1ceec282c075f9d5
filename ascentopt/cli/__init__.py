"""Command-line interface: a thin layer over the public functions.

Exit status: 0 success, 1 a solve or run that did not succeed, 2 bad input (mission file, options).
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ProblemError
from .design import add_parsers as add_design
from .nesc import add_parser as add_nesc
from .studies import add_parsers as add_studies
from .verify import add_parsers as add_verification


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ascentopt", description="Optimal launch-vehicle ascent design.")
    sub = parser.add_subparsers(dest="command", required=True)
    add_design(sub)
    add_nesc(sub)
    add_verification(sub)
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
