"""The contract every transcription obeys.

A phase of duration D starting at t0 is mapped to normalised time tau in [0, 1]. Its *mesh* is a
strictly increasing array of interval boundaries ``0 = b_0 < b_1 < ... < b_K = 1``. A transcription
places *points* on that mesh (``points(mesh)``), where both states and controls are NLP variables;
the first point is tau = 0 and the last is tau = 1 in every transcription, so phase linkage and
boundary conditions use columns 0 and -1. It provides (each method below states its part):

- ``defects``: the equations, linear in X and F = f(X, U), that make X a solution of dx/dt = f(x, u);
- ``quadrature_weights``: w with  integral_0^1 g(tau) dtau ~= sum_i w_i g(tau_i);
- ``interpolate_controls``, ``interpolate_states``, ``interval_control_nodes``: the histories the
  transcription implies between its points (results, re-integration, guesses on a refined mesh);
- ``free_point_ties``: control points no defect sees, tied to keep the NLP well posed;
- ``costate_estimates``, ``transfer_defect_multipliers``: the adjoint the defect multipliers
  estimate, and the multipliers moved to a refined mesh (to warm-start Ipopt's duals);
- ``interval_of_point``: the mesh interval each point belongs to, for mesh refinement.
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
    """A direct-collocation scheme for one phase (its contract: the module docstring)."""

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
        """Collocation equations: given X (n_x by n_points), U and F = f(X, U) evaluated at every
        point (n_x by n_points), a list of CasADi column expressions that must vanish, each linear
        in X and F."""

    @abstractmethod
    def quadrature_weights(self, mesh: Mesh) -> np.ndarray:
        """Weights of the points for integrals over normalised time [0, 1]."""

    @abstractmethod
    def interpolate_controls(self, mesh: Mesh, U: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Controls (n_u by len(tau)) implied by the transcription between points, for
        re-integration and results (numpy in, numpy out)."""

    @abstractmethod
    def interpolate_states(self, mesh: Mesh, X: np.ndarray, F: np.ndarray, tau: np.ndarray,
                           duration: float) -> np.ndarray:
        """States (n_x by len(tau)) implied by the transcription between points; F = dx/dt at
        the points (per unit of real time), ``duration`` the phase's length in that time. A solution
        moved to a refined mesh this way meets the new defects up to the local truncation error, so
        Ipopt starts next to the new optimum."""

    @abstractmethod
    def interval_control_nodes(self) -> np.ndarray:
        """Positions (0..1) within one mesh interval of its points, both ends included; the
        control inside the interval is the Lagrange polynomial through the controls there (the
        rule of :meth:`interpolate_controls`, for re-integration in CasADi)."""

    @abstractmethod
    def interval_of_point(self, mesh: Mesh) -> np.ndarray:
        """Mesh interval index of each point (a boundary point shared by two intervals belongs to
        its left one), so mesh refinement can split intervals."""

    def free_point_ties(self, mesh: Mesh) -> list[tuple[int, int]]:
        """Pairs (i, j) of control points that the defects never see and that are tied (u_i = u_j)
        to keep the NLP well posed (Radau's phase-start point); none by default."""
        return []

    @abstractmethod
    def costate_estimates(self, multipliers: np.ndarray, mesh: Mesh, n_states: int) -> tuple[np.ndarray, np.ndarray]:
        """(tau, costates n_states x m) from the multipliers of ``defects`` (flat, in the order
        of ``casadi.vertcat(*defects)``): discrete estimates of the adjoint lambda(t) in the
        NLP's units (objective per scaled state). Hermite-Simpson: the Simpson-defect multipliers
        at interval midpoints; Radau: multiplier / quadrature weight at the collocation points
        (Garg et al. 2010)."""

    @abstractmethod
    def transfer_defect_multipliers(self, old_mesh: Mesh, new_mesh: Mesh, multipliers: np.ndarray,
                                    n_states: int) -> np.ndarray:
        """Multipliers of ``defects`` on ``old_mesh`` (flat, in their order) moved to ``new_mesh``
        as the densities they are, to warm-start Ipopt's duals after a mesh refinement."""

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
