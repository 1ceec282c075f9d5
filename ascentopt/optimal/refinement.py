"""Mesh refinement: which intervals to split after a round whose re-integration misses the tolerance.

The mission's tolerances apply to the *global* errors: the whole ascent flown from lift-off with
the optimal controls, against the NLP (``max_position_error_m`` at the mesh boundaries,
``insertion_velocity_error_m_s``). Re-integrating each interval from the NLP state at its start
gives its *local* errors dr_k (m) and dv_k (m/s) at its end. The global miss is what the local
errors grow into: a velocity error made at t_k becomes a position error dv_k (t_f - t_k) by the
end of the flight, and arrives at insertion as a velocity error. So each interval gets two shares
of the tolerances,

    position share  s_r,k = (dr_k + dv_k (t_f - t_k)) / mesh_tolerance
    velocity share  s_v,k = dv_k / mesh_velocity_tolerance

Their sums over-estimate the measured global errors (the local errors point different ways and
partly cancel), so each is scaled by measured / sum. Then, one piece at a time, the interval whose
scaled share is now largest gets one more piece, until the scaled sums predict global errors below
half the tolerances. An interval in n pieces is counted as n^3 times more accurate, and gets at
most 3 pieces per round. Where the trajectory is smooth Hermite-Simpson's local error falls as
n^4; across the corner where a rate or attitude limit starts or ends it falls more slowly
(thesis_300km's pitch-over intervals, split in two, went from 0.022-0.032 m/s to two halves of
0.005-0.006 m/s each: a factor 2-3). Counted as n^2 with up to 4 pieces, thesis_400km's first
refinement went from 167 to 653 nodes where 329 were plenty; as n^4 with 2 pieces, thesis_300km
needed two refinements (``python benchmarks/solve_times.py`` compares them).

Why shares and not local errors alone: on thesis_300km's first round the largest local position
error was 0.35 m and the global miss 10.7 m / 0.026 m/s: four intervals with 0.02-0.03 m/s local
velocity errors, flown 250-500 s more, made most of it. Splitting by local position error took
two more rounds (14 then 36 nodes added); these shares find those intervals in one. And many
intervals of a few metres (Delta III flown directly to 777.8 km at 80.6 deg: a worst local
error of 16 m, many of 3 m) add up to a miss of hundreds of metres which splitting only the worst
few never removes; summing the shares marks all of them.
"""

from __future__ import annotations

import heapq

import numpy as np

from ..transcription import Mesh
from .reintegrate import IntervalErrors

#: the refined mesh must bring the predicted global errors below this share of the tolerances
TARGET_SHARE = 0.5
#: an interval split in n pieces is counted as n^ASSUMED_ORDER times more accurate
ASSUMED_ORDER = 3
#: most pieces an interval is split into in one round
MAX_PIECES = 3


def refine_meshes(meshes: list[Mesh], errors: list[IntervalErrors], accuracy: dict, settings) -> list[Mesh]:
    """The phases' meshes with the intervals that make most of the global miss ``accuracy``
    (:func:`ascentopt.optimal.reintegrate.global_errors`) split; ``errors`` their local errors,
    ``settings`` the mission's ``[solver]`` (tolerances)."""
    final_time = max(float(e.end_times[-1]) for e in errors if e.end_times.size)
    position_shares = [(e.position + e.velocity * (final_time - e.end_times)) / settings.mesh_tolerance
                       for e in errors]
    velocity_shares = [e.velocity / settings.mesh_velocity_tolerance for e in errors]
    scales = (_calibration(accuracy["max_position_error_m"] / settings.mesh_tolerance, position_shares),
              _calibration(accuracy["insertion_velocity_error_m_s"] / settings.mesh_velocity_tolerance,
                           velocity_shares))
    shares = {(p, k): np.array([scales[0] * position_shares[p][k], scales[1] * velocity_shares[p][k]])
              for p, e in enumerate(errors) for k in range(e.position.size)}
    pieces = {interval: 1 for interval in shares}
    predicted = sum(shares.values(), np.zeros(2))

    def now(interval) -> np.ndarray:
        return shares[interval] / pieces[interval] ** ASSUMED_ORDER

    # largest current share first; the heap holds (-share, interval) and is refreshed on each split
    heap = [(-float(max(share)), interval) for interval, share in shares.items() if max(share) > 0.0]
    heapq.heapify(heap)
    while heap and max(predicted) > TARGET_SHARE:
        _, interval = heapq.heappop(heap)
        before = now(interval)
        pieces[interval] += 1
        predicted = predicted - before + now(interval)
        if pieces[interval] < MAX_PIECES:
            heapq.heappush(heap, (-float(max(now(interval))), interval))
    return [mesh.subdivide([pieces[(p, k)] for k in range(mesh.intervals)])
            if any(pieces[(p, k)] > 1 for k in range(mesh.intervals)) else mesh
            for p, mesh in enumerate(meshes)]


def _calibration(measured: float, shares: list[np.ndarray]) -> float:
    """measured / (sum of the shares): what turns the shares into a prediction of the global error."""
    total = float(sum(s.sum() for s in shares))
    return measured / total if total > 0.0 else 0.0
