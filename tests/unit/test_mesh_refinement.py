"""Mesh refinement rules (ascentopt.optimal.refinement.refine_meshes): which intervals are split,
and into how many pieces. Every expected mesh below is worked out by hand from the rules in the
module's docstring: up to 8 tolerances, shares of the tolerances scaled to the measured miss, n^3
per n pieces, target half the tolerances; beyond, halving the worst local position errors."""

from types import SimpleNamespace

import numpy as np

from ascentopt.optimal.refinement import DEFAULT_RULE, refine_meshes
from ascentopt.optimal.reintegrate import IntervalErrors
from ascentopt.transcription.base import Mesh

SETTINGS = SimpleNamespace(mesh_tolerance=10.0, mesh_velocity_tolerance=0.01)


def pieces(before: Mesh, after: Mesh) -> list[int]:
    """How many intervals of ``after`` each interval of ``before`` became."""
    b = np.asarray(after.boundaries)
    return [int(np.sum((b > lo - 1e-12) & (b < hi - 1e-12)))
            for lo, hi in zip(before.boundaries[:-1], before.boundaries[1:])]


def accuracy(position_m: float, velocity_m_s: float) -> dict:
    return {"max_position_error_m": position_m, "insertion_velocity_error_m_s": velocity_m_s}


def test_an_early_velocity_error_outweighs_a_larger_late_position_error():
    # interval 0 ends 75 s before insertion: its 0.01 m/s grows into 0.75 m there, and it is the
    # whole 0.01 m/s insertion miss; interval 3's 0.5 m is its own and small against 10 m.
    # Shares (position, velocity): interval 0 (0.085, 1.0), interval 3 (0.05, 0); the measured
    # miss (1.35 m, 0.01 m/s) equals their sums, so they are not rescaled. Two pieces bring
    # interval 0 to (0.011, 0.125): the predicted miss (0.061, 0.125) is below half the tolerances.
    mesh = Mesh.uniform(4)
    errors = IntervalErrors(position=np.array([0.1, 0.0, 0.0, 0.5]), velocity=np.array([0.01, 0.0, 0.0, 0.0]),
                            end_times=np.array([25.0, 50.0, 75.0, 100.0]))
    (refined,) = refine_meshes([mesh], [errors], accuracy(1.35, 0.01), SETTINGS)
    assert pieces(mesh, refined) == [2, 1, 1, 1]


def test_a_large_miss_halves_the_worst_and_every_interval_of_metres():
    # Delta III flown directly to 777.8 km at 80.6 deg: a worst local error of 16 m, many of 3 m,
    # 450 m at insertion (45 tolerances): halving, with the threshold min(16 / 4, 2 % of 10 m) =
    # 0.2 m; only the 0.1 m interval stays
    mesh = Mesh.uniform(5)
    errors = IntervalErrors(position=np.array([16.0, 3.0, 0.5, 0.1, 3.2]), velocity=np.zeros(5),
                            end_times=np.full(5, 100.0))
    (refined,) = refine_meshes([mesh], [errors], accuracy(450.0, 0.0), SETTINGS)
    assert pieces(mesh, refined) == [2, 2, 2, 1, 2]
    # local errors all far below 2 % of the tolerance: within a factor 4 of the worst (0.075 m)
    errors = IntervalErrors(position=np.array([0.30, 0.05, 0.10, 0.01, 0.02]), velocity=np.zeros(5),
                            end_times=np.full(5, 100.0))
    (refined,) = refine_meshes([mesh], [errors], accuracy(0.0, 0.09), SETTINGS)
    assert pieces(mesh, refined) == [2, 1, 2, 1, 1]


def test_a_dominant_interval_gets_up_to_three_pieces():
    # one interval holds a 6-tolerance miss (shares scaled to 6.0): two pieces leave 6 / 8 = 0.75,
    # three 6 / 27 = 0.22 < 0.5
    mesh = Mesh.uniform(3)
    errors = IntervalErrors(position=np.array([0.0, 60.0, 0.0]), velocity=np.zeros(3),
                            end_times=np.array([100.0, 200.0, 300.0]))
    (refined,) = refine_meshes([mesh], [errors], accuracy(60.0, 0.0), SETTINGS)
    assert pieces(mesh, refined) == [1, DEFAULT_RULE.max_pieces, 1]


def test_local_errors_are_scaled_to_the_measured_miss():
    # the same local errors with a global miss of 12 m (they mostly cancel): scaled shares
    # (0.84, 0.16, 0.03, 0.01, 0.17), 1.2 tolerances in all; two pieces of interval 0 (0.105)
    # bring the prediction to 0.46
    mesh = Mesh.uniform(5)
    errors = IntervalErrors(position=np.array([16.0, 3.0, 0.5, 0.1, 3.2]), velocity=np.zeros(5),
                            end_times=np.full(5, 100.0))
    (refined,) = refine_meshes([mesh], [errors], accuracy(12.0, 0.0), SETTINGS)
    assert pieces(mesh, refined) == [2, 1, 1, 1, 1]


def test_the_worst_interval_may_lie_in_another_phase():
    # phase 1 (ending at 200 s, the final time) holds the miss: shares 0.02 (phase 0) and 3.0,
    # their sum the measured 3.02 tolerances; two pieces leave 3.0 / 8 + 0.02 = 0.395
    first, second = Mesh.uniform(2), Mesh.uniform(2)
    errors = [IntervalErrors(np.array([0.2, 0.0]), np.zeros(2), np.array([50.0, 100.0])),
              IntervalErrors(np.array([0.0, 30.0]), np.zeros(2), np.array([150.0, 200.0]))]
    refined = refine_meshes([first, second], errors, accuracy(30.2, 0.0), SETTINGS)
    assert refined[0] is first
    assert pieces(second, refined[1]) == [1, 2]


def test_nothing_to_split_keeps_the_mesh():
    mesh = Mesh.uniform(4)
    errors = IntervalErrors(np.zeros(4), np.zeros(4), np.array([1.0, 2.0, 3.0, 4.0]))
    (refined,) = refine_meshes([mesh], [errors], accuracy(20.0, 0.02), SETTINGS)
    assert refined is mesh


def test_subdivide_splits_each_interval_into_its_pieces():
    mesh = Mesh((0.0, 0.5, 1.0))
    assert mesh.subdivide([3, 1]).boundaries == (0.0, 0.5 / 3, 1.0 / 3, 0.5, 1.0)
    assert mesh.split([1], 2).boundaries == (0.0, 0.5, 0.75, 1.0)
