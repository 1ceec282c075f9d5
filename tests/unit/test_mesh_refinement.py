"""Mesh refinement rule (ascentopt.optimal.solve._refine): which intervals are split."""

import numpy as np

from ascentopt.optimal.solve import _refine
from ascentopt.transcription.base import Mesh


def split_intervals(before: Mesh, after: Mesh) -> list[int]:
    """Indices of the intervals of ``before`` that ``after`` split in two."""
    new = set(after.boundaries) - set(before.boundaries)
    b = before.boundaries
    return sorted(k for k in range(before.intervals) if any(b[k] < x < b[k + 1] for x in new))


def test_intervals_near_the_worst_are_split():
    mesh = Mesh.uniform(5)
    errors = np.array([0.30, 0.05, 0.10, 0.01, 0.02])       # m; worst 0.3: a quarter is 0.075
    refined = _refine(mesh, errors, 0.30, tolerance=10.0)
    assert split_intervals(mesh, refined) == [0, 2]
    assert refined.intervals == 7


def test_intervals_above_two_percent_of_the_tolerance_are_split_too():
    # many intervals of a few metres add up to a miss far beyond the tolerance at insertion:
    # 2 % of 10 m (0.2 m) marks them although they are far below a quarter of the worst
    mesh = Mesh.uniform(5)
    errors = np.array([16.0, 3.0, 0.5, 0.1, 3.2])
    refined = _refine(mesh, errors, 16.0, tolerance=10.0)
    assert split_intervals(mesh, refined) == [0, 1, 2, 4]
    # the worst of the whole ascent may lie in another phase
    assert split_intervals(mesh, _refine(mesh, errors, 40.0, tolerance=10.0)) == [0, 1, 2, 4]
    assert split_intervals(mesh, _refine(mesh, errors, 40.0, tolerance=1000.0)) == [0]


def test_nothing_to_split_keeps_the_mesh():
    mesh = Mesh.uniform(4)
    assert _refine(mesh, np.zeros(4), 1.0, tolerance=10.0) is mesh
