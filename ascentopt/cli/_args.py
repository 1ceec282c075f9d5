"""Argument types and loaders shared by the subcommand modules (never import ``cli/__init__``)."""

from __future__ import annotations

import argparse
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
