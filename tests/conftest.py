"""Shared fixtures: every mission is solved at most once per test session per transcription."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


@functools.cache
def load(name: str):
    from ascentopt import MissionProblem
    return MissionProblem.from_toml(PROBLEMS / f"{name}.toml")


@functools.cache
def solved(name: str, transcription: str = "hermite-simpson"):
    from ascentopt import solve
    return solve(load(name), transcription=transcription)


@pytest.fixture
def solve_mission():
    return solved


def pytest_addoption(parser):
    parser.addoption("--run-studies", action="store_true",
                     help="also run the tests marked full_study (whole design studies, minutes each)")


def pytest_collection_modifyitems(config, items):
    """Tests marked ``full_study`` (whole design studies, 319 s for the five) are skipped unless
    ``--run-studies`` is given: the default suite has to stay well under 15 minutes on 2 cores."""
    if config.getoption("--run-studies"):
        return
    skip = pytest.mark.skip(reason="whole design study: run with pytest --run-studies")
    for item in items:
        if item.get_closest_marker("full_study") is not None:
            item.add_marker(skip)
