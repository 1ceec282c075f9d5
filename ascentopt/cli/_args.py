"""Argument types and loaders shared by the subcommand modules (never import ``cli/__init__``)."""

from __future__ import annotations

import argparse
import functools
import math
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


# -- bounded argument types: every number finite and in its range, every message one short line --

def _quoted(text: str) -> str:
    from ..mission.limits import excerpt
    return excerpt(text)


def integer_between(minimum: int, maximum: int, why: str = ""):
    """An argparse type: an integer from ``minimum`` to ``maximum`` (``why``: the reason for the
    upper bound, for the message)."""
    def parse(text: str) -> int:
        try:
            value = int(text.strip()) if len(text) <= 30 else None
        except ValueError:
            value = None
        if value is None:
            raise argparse.ArgumentTypeError(f"must be an integer from {minimum} to {maximum}, got {_quoted(text)}")
        if not minimum <= value <= maximum:
            reason = f" ({why})" if why and value > maximum else ""
            raise argparse.ArgumentTypeError(f"must be an integer from {minimum} to {maximum}, got {value}{reason}")
        return value
    return parse


def _finite(text: str) -> float | None:
    try:
        value = float(text) if len(text) <= 40 else math.nan
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def number_between(minimum: float, maximum: float, unit: str = "", *, above: bool = False):
    """An argparse type: a finite number from ``minimum`` (excluded when ``above``) to ``maximum``."""
    unit_text = f" {unit}" if unit else ""
    low, high = ("above", "and at most") if above else ("from", "to")
    rule = f"a number {low} {minimum:g}{unit_text} {high} {maximum:g}{unit_text}"

    def parse(text: str) -> float:
        value = _finite(text)
        if value is None or not (minimum < value if above else minimum <= value) or value > maximum:
            raise argparse.ArgumentTypeError(f"must be {rule}, got {_quoted(text)}")
        return value
    return parse


def number_list(minimum: float, maximum: float, unit: str = "", *, above: bool = False,
                max_items: int = 1000):
    """An argparse type: comma-separated finite numbers, each as :func:`number_between` says."""
    one = number_between(minimum, maximum, unit, above=above)

    def parse(text: str) -> list[float]:
        items = [v for v in text.replace(" ", "").split(",") if v]
        if not items:
            raise argparse.ArgumentTypeError("give at least one number")
        if len(items) > max_items:
            raise argparse.ArgumentTypeError(f"give at most {max_items} numbers, got {len(items)}")
        return [one(v) for v in items]
    return parse


def name_list(text: str) -> list[str]:
    """An argparse type: comma-separated names (stages, booster groups), each following the
    mission files' name rule."""
    from ..mission.limits import NAME_RULE, name_problem
    names = [v.strip() for v in text.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError("give at least one name")
    for name in names:
        problem = name_problem(name)
        if problem:
            raise argparse.ArgumentTypeError(f"{_quoted(name)} {problem}; a name has {NAME_RULE}")
    return names
