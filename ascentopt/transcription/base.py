"""The contract every transcription obeys.

A phase of duration D starting at t0 is mapped to normalised time tau in [0, 1]. Its *mesh* is a
strictly increasing array of interval boundaries ``0 = b_0 < b_1 < ... < b_K = 1``. A transcription
places *points* on that mesh (``points(mesh)``), where both states and controls are NLP variables,
and provides:

- ``defects(X, U, F, mesh, duration)``: the equations that make X a solution of dx/dt = f(x, u),
  given X (n_x by n_points), U and F = f(X, U) evaluated at every point (n_x by n_points), as a list
  of column expressions that must vanish. Every expression is linear in X and F.
- ``quadrature_weights(mesh)``: w with  integral_0^1 g(tau) dtau ~= sum_i w_i g(tau_i).
- ``interpolate_controls(mesh, U, tau)``: the control history the transcription implies, for
  re-integration and results (numpy in, numpy out); ``interval_control_nodes()`` gives the same
  rule as Lagrange nodes within one interval, for re-integration in CasADi.
- ``interpolate_states(mesh, X, F, tau, duration)``: the state history the transcription implies
  between its points (numpy), so a solution moved to a refined mesh meets the new defects up to
  the local truncation error and Ipopt starts next to the new optimum.
- ``free_point_ties(mesh)``: pairs (i, j) of control points that the defects never see and that
  should be tied (u_i = u_j) to keep the NLP well posed (Radau's phase-start point).
- ``costate_estimates(multipliers, mesh, n_states)``: the adjoint estimates the defect
  multipliers give (Hermite-Simpson: the Simpson-defect multipliers at interval midpoints;
  Radau: multiplier / quadrature weight at the collocation points, Garg et al. 2010).
- ``transfer_defect_multipliers(old_mesh, new_mesh, multipliers, n_states)``: the defect
  multipliers of a solution on ``old_mesh`` moved to ``new_mesh`` (as the densities they are), to
  warm-start Ipopt's duals after a mesh refinement.
- ``interval_of_point(mesh)``: which mesh interval each point belongs to (its left interval for
  shared boundary points), so mesh refinement can split intervals.

The first point is tau = 0 and the last is tau = 1 in every transcription, so phase linkage and
boundary conditions use columns 0 and -1.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..symbolic import Numeric


@dataclass(frozen=True)
class Mesh:
    """Interval boundaries in normalised time, 0 = b_0 < ... < b_K = 1."""

    boundaries: tuple[float, ...]

    @classmethod
    def uniform(cls, intervals: int, breaks: tuple[float, ...] = ()) -> Mesh:
        """``intervals`` equal intervals, with extra boundaries at ``breaks`` (e.g. end of a vertical rise)."""
        b = [float(x) for x in np.linspace(0.0, 1.0, intervals + 1)]
        for x in breaks:       # a break on (or within rounding of) a boundary adds no interval
            if 0.0 < x < 1.0 and min(abs(x - y) for y in b) > 1e-12:
                b.append(float(x))
        return cls(tuple(sorted(b)))

    @property
    def widths(self) -> np.ndarray:
        return np.diff(np.asarray(self.boundaries))

    @property
    def intervals(self) -> int:
        return len(self.boundaries) - 1

    def split(self, marked: list[int], pieces: int = 2) -> Mesh:
        """Split each marked interval into ``pieces`` equal parts."""
        counts = [1] * self.intervals
        for k in marked:
            counts[k] = pieces
        return self.subdivide(counts)

    def subdivide(self, pieces: Sequence[int]) -> Mesh:
        """Split interval k into ``pieces[k]`` equal parts (1 keeps it)."""
        b = list(self.boundaries)
        new = set(b)
        for k, n in enumerate(pieces):
            if n > 1:
                new.update(float(x) for x in np.linspace(b[k], b[k + 1], int(n) + 1)[1:-1])
        return Mesh(tuple(sorted(new)))


class Transcription(ABC):
    name: str = ""

    @classmethod
    def from_settings(cls, degree: int = 3) -> Transcription:
        """An instance for the mission's ``[solver]`` settings (``radau_degree`` is ``degree``)."""
        return cls()

    @abstractmethod
    def points(self, mesh: Mesh) -> np.ndarray:
        """Normalised times of the state/control points, first 0 and last 1."""

    @abstractmethod
    def defects(self, X: Numeric, U: Numeric, F: Numeric, mesh: Mesh, duration: Numeric) -> list[Numeric]:
        """Collocation equations (list of CasADi column expressions that must be zero)."""

    @abstractmethod
    def quadrature_weights(self, mesh: Mesh) -> np.ndarray:
        """Weights of the points for integrals over normalised time [0, 1]."""

    @abstractmethod
    def interpolate_controls(self, mesh: Mesh, U: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Controls (n_u by len(tau)) implied by the transcription between points."""

    @abstractmethod
    def interpolate_states(self, mesh: Mesh, X: np.ndarray, F: np.ndarray, tau: np.ndarray,
                           duration: float) -> np.ndarray:
        """States (n_x by len(tau)) implied by the transcription between points; F = dx/dt at
        the points (per unit of real time), ``duration`` the phase's length in that time."""

    @abstractmethod
    def interval_control_nodes(self) -> np.ndarray:
        """Positions (0..1) within one mesh interval of its points, both ends included; the
        control inside the interval is the Lagrange polynomial through the controls there."""

    @abstractmethod
    def interval_of_point(self, mesh: Mesh) -> np.ndarray:
        """Mesh interval index of each point."""

    def free_point_ties(self, mesh: Mesh) -> list[tuple[int, int]]:
        """Pairs (i, j) of control points the defects never see, to be tied (u_i = u_j)."""
        return []

    @abstractmethod
    def costate_estimates(self, multipliers: np.ndarray, mesh: Mesh, n_states: int) -> tuple[np.ndarray, np.ndarray]:
        """(tau, costates n_states x m) from the multipliers of ``defects`` (flat, in the order
        of ``casadi.vertcat(*defects)``): discrete estimates of the adjoint lambda(t) in the
        NLP's units (objective per scaled state)."""

    @abstractmethod
    def transfer_defect_multipliers(self, old_mesh: Mesh, new_mesh: Mesh, multipliers: np.ndarray,
                                    n_states: int) -> np.ndarray:
        """Multipliers of ``defects`` on ``old_mesh`` (flat, in their order) moved to ``new_mesh``."""

    def interval_point_slices(self, mesh: Mesh) -> list[slice]:
        """Points of each interval including both ends (shared ends appear twice)."""
        owner = self.interval_of_point(mesh)
        out = []
        for k in range(mesh.intervals):
            idx = np.nonzero(owner == k)[0]
            # interval k > 0 owns its points after its left end, which interval k - 1 owns
            start = 0 if k == 0 else int(idx[0]) - 1
            out.append(slice(start, int(idx[-1]) + 1))
        return out
