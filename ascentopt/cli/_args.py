"""Argument types and loaders shared by the subcommand modules (never import ``cli/__init__``)."""

from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem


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


positive_int = integer_at_least(2)


def load_problem(path: str) -> MissionProblem:
    """The mission file at ``path``, validated (a :class:`ProblemError` names the key and the rule)."""
    from ..mission.problem import MissionProblem
    return MissionProblem.from_toml(path)


def with_output_folder(command: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """``command(args)`` run with its ``--out`` folder (``args.out``, when given) checked and
    locked first (:func:`ascentopt.outputs.claim_output_folder`): a folder that cannot be written,
    or one another run is writing into, is a one-line error with exit status 2 before any work;
    the lock is held until the command returns."""
    @functools.wraps(command)
    def run(args: argparse.Namespace) -> int:
        from ..outputs import OutputError, claim_output_folder
        folder = getattr(args, "out", None)
        if folder is None:
            return command(args)
        try:
            lock = claim_output_folder(folder)
        except OutputError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        with lock:
            return command(args)
    return run
