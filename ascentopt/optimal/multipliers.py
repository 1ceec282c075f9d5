"""Carry Ipopt's multipliers from one mesh to a refined one.

A mesh-refinement round starts from the previous optimum interpolated onto the new mesh; given
the multipliers too (Ipopt's ``warm_start_init_point``) and a barrier parameter near the one the
previous solve ended with, it converges in a few iterations instead of re-deriving the duals (the
iteration counts per round are in every result's ``mesh_history``). The multipliers travel as a
:class:`ascentopt.results.SolutionDuals`: the values and the layout of the NLP they index.

The multipliers of a collocated problem are densities times local weights, so they are moved as
densities:

- per-point path constraints and per-point bounds (states, controls): lambda_i ~ mu(tau_i) w_i,
  w the transcription's quadrature weights; the density lambda / w is interpolated in tau and
  multiplied by the new weights (a point of zero weight, Radau's first, keeps its value);
- collocation defects: by the transcription (:meth:`Transcription.transfer_defect_multipliers`);
- everything else (lift-off, linkage, targets, static parameters): the same rows, the same values.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..dynamics.point_mass import N_STATES
from ..results import SolutionDuals
from ..transcription import Mesh, Transcription

if TYPE_CHECKING:
    from .nlp import AscentNLP

#: a phase's points: its mesh and the normalised times of its points
Grid = tuple[Mesh, np.ndarray]


def duals_of(nlp: AscentNLP, lam_x: np.ndarray, lam_g: np.ndarray) -> SolutionDuals:
    """The multipliers ``lam_x``, ``lam_g`` of a solve of ``nlp`` (an :class:`AscentNLP`) with its
    layout."""
    return SolutionDuals(np.asarray(lam_x, float).ravel(), np.asarray(lam_g, float).ravel(),
                         tuple((name, int(a), int(b)) for name, (a, b) in nlp.offsets.items()),
                         tuple((label, int(n)) for label, n in nlp.constraints.labels),
                         tuple(block.mesh for block in nlp.phases),
                         tuple(np.asarray(block.tau, float) for block in nlp.phases))


def transfer_multipliers(old: SolutionDuals, new: AscentNLP) -> tuple[np.ndarray, np.ndarray] | None:
    """(lam_x, lam_g) of the multipliers ``old`` moved onto NLP ``new`` (an :class:`AscentNLP`):
    the same problem on other meshes, or one with more constraint blocks (the warm-up's problem has
    no angle-of-attack limits; the multipliers of blocks ``old`` lacks start at zero). None when
    the variables differ."""
    old_offsets = old.offsets
    if list(old_offsets) != list(new.offsets) or len(old.meshes) != len(new.phases):
        return None
    lam_x, lam_g = old.lam_x, old.lam_g
    scheme = new.transcription
    phase_of = {f"'{block.name}'": k for k, block in enumerate(new.phases)}
    old_blocks: dict[str, list[np.ndarray]] = {}
    start = 0
    for label, n in old.constraints:
        old_blocks.setdefault(label, []).append(np.asarray(lam_g[start:start + n], float))
        start += n
    seen: dict[str, int] = {}
    moved_g = []
    for label, n_new in new.constraints.labels:
        occurrence = seen.get(label, 0)
        seen[label] = occurrence + 1
        if occurrence >= len(old_blocks.get(label, [])):
            moved_g.append(np.zeros(n_new))                        # a block the old NLP lacks
            continue
        values = old_blocks[label][occurrence]
        if values.size == n_new:
            moved_g.append(values)
            continue
        k = next((k for name, k in phase_of.items() if name in label), None)
        if k is None:
            return None
        a, b = (old.meshes[k], old.points[k]), (new.phases[k].mesh, new.phases[k].tau)
        if label.startswith("equations of motion"):
            moved_g.append(scheme.transfer_defect_multipliers(a[0], b[0], values, N_STATES))
        else:                      # one row per point, over the phase's last n points
            moved_g.append(_move_points(scheme, a, b, values, 1, values.size, n_new))
    moved_x = np.zeros(new.n_variables)
    for name, (a_new, b_new) in new.offsets.items():
        a_old, b_old = old_offsets[name]
        values = np.asarray(lam_x[a_old:b_old], float)
        if b_new - a_new == b_old - a_old:
            moved_x[a_new:b_new] = values
            continue
        k = int(name[name.index("[") + 1:name.index("]")])
        a, b = (old.meshes[k], old.points[k]), (new.phases[k].mesh, new.phases[k].tau)
        rows = values.size // len(a[1])
        moved_x[a_new:b_new] = _move_points(scheme, a, b, values, rows, len(a[1]), len(b[1]))
    return moved_x, np.concatenate(moved_g)


def _move_points(scheme: Transcription, old_grid: Grid, new_grid: Grid, values: np.ndarray, rows: int, n_old: int,
                 n_new: int) -> np.ndarray:
    """Per-point multipliers (``rows`` per point, column-major, over the last n points) from the
    (mesh, tau) ``old_grid`` to ``new_grid``."""
    (old_mesh, old_tau), (new_mesh, new_tau) = old_grid, new_grid
    tau_old, tau_new = old_tau[-n_old:], new_tau[-n_new:]
    w_old = scheme.quadrature_weights(old_mesh)[-n_old:]
    w_new = scheme.quadrature_weights(new_mesh)[-n_new:]
    table = values.reshape((n_old, rows)).T                        # rows x points
    weighted = w_old > 0
    out = np.empty((rows, n_new))
    for r in range(rows):
        density = np.interp(tau_new, tau_old[weighted], table[r, weighted] / w_old[weighted])
        out[r] = density * w_new
        same = w_new <= 0                                          # zero-weight points: as they were
        if same.any():
            out[r, same] = np.interp(tau_new[same], tau_old, table[r])
    return out.T.ravel()
