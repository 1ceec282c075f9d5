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


def memoise_generic_aero(monkeypatch):
    """Building the generic aero table (a CasADi interpolant, ~15 ms) dominates a mission load;
    memoise successful builds by their (hashable) arguments, so that thousands of loads in the fuzz
    tests stay fast. Failures are not cached: every invalid aero description still reaches the
    real ``make_aero``."""
    from ascentopt.mission import vehicle_reader as vehicle_reader_module
    real = vehicle_reader_module.make_aero

    @functools.cache
    def cached(kind, items):
        return real(kind, **dict(items))

    def make_aero(kind, **params):
        try:
            key = tuple(sorted(params.items()))
            hash(key)
        except TypeError:
            return real(kind, **params)
        return cached(kind, key)

    monkeypatch.setattr(vehicle_reader_module, "make_aero", make_aero)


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
