"""Multi-interval Legendre-Gauss-Radau collocation (flipped Radau, Radau IIA nodes).

Each mesh interval of width h carries its left boundary and ``degree`` Radau points
c_1 < ... < c_d = 1 (roots of the flipped Radau polynomial, ``casadi.collocation_points(d, 'radau')``);
interval ends are shared, so K intervals give K d + 1 points. With Lagrange polynomials l_j on
(c_0 = 0, c_1 ... c_d), the state is x(s) = sum_j x_j l_j(s) and the defects are

    sum_j l_j'(c_i) x_j - h D f(x_i, u_i) = 0,   i = 1 .. d

(Garg et al. 2010; Patterson & Rao 2014, GPOPS-II). Degree 1 is implicit Euler, degree 3 is
5th-order accurate at the interval ends. Controls are the Lagrange polynomial through the
interval's points; the phase's first control point is tied to the next one because no defect uses it.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..symbolic import Numeric
from .base import Mesh, Transcription


@functools.lru_cache(maxsize=16)
def _radau_tables(degree: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(nodes c_0..c_d, differentiation matrix D[i, j] = l_j'(c_i), quadrature weights of c_1..c_d)."""
    c = np.concatenate([[0.0], ca.collocation_points(degree, "radau")])
    n = degree + 1
    D = np.zeros((n, n))
    for j in range(n):
        others = np.delete(c, j)
        poly = np.poly1d(others, r=True) / np.prod(c[j] - others)
        D[:, j] = np.polyder(poly)(c)
    # weights: integrals of the Lagrange polynomials of c_1..c_d over [0, 1]
    weights = np.zeros(degree)
    nodes = c[1:]
    for j in range(degree):
        others = np.delete(nodes, j)
        poly = np.poly1d(others, r=True) / np.prod(nodes[j] - others)
        integral = np.polyint(poly)
        weights[j] = integral(1.0) - integral(0.0)
    return c, D, weights


class LegendreGaussRadau(Transcription):
    name = "radau"

    def __init__(self, degree: int = 3) -> None:
        if not 1 <= degree <= 9:       # casadi.collocation_points supports Radau orders 1..9
            raise ValueError(f"Radau degree must be between 1 and 9, got {degree}")
        self.degree = degree

    @classmethod
    def from_settings(cls, degree: int = 3) -> LegendreGaussRadau:
        return cls(degree)

    def points(self, mesh: Mesh) -> np.ndarray:
        c, _, _ = _radau_tables(self.degree)
        b = np.asarray(mesh.boundaries)
        pts = [b[k] + (b[k + 1] - b[k]) * c[1:] for k in range(mesh.intervals)]
        return np.concatenate([[0.0], *pts])

    def defects(self, X: Numeric, U: Numeric, F: Numeric, mesh: Mesh, duration: Numeric) -> list[Numeric]:
        # vectorised: for collocation row i, sum_j D[i, j] X[:, k d + j] over all intervals k at once
        _, D, _ = _radau_tables(self.degree)
        d, K = self.degree, mesh.intervals
        h = ca.repmat(ca.DM(mesh.widths).T * duration, X.shape[0], 1)   # n_x x K
        out = []
        for i in range(1, d + 1):
            combo = 0
            for j in range(d + 1):
                combo = combo + D[i, j] * X[:, j:j + (K - 1) * d + 1:d]
            out.append(ca.vec(combo - h * F[:, i:i + (K - 1) * d + 1:d]))
        return out

    def quadrature_weights(self, mesh: Mesh) -> np.ndarray:
        _, _, w = _radau_tables(self.degree)
        d = self.degree
        out = np.zeros(mesh.intervals * d + 1)
        for k, h in enumerate(mesh.widths):
            out[k * d + 1: k * d + d + 1] += h * w
        return out

    def interpolate_controls(self, mesh: Mesh, U: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return self._lagrange(mesh, U, tau)

    def interpolate_states(self, mesh: Mesh, X: np.ndarray, F: np.ndarray, tau: np.ndarray,
                           duration: float) -> np.ndarray:
        # the state polynomial the defects differentiate (F is not needed)
        return self._lagrange(mesh, X, tau)

    def _lagrange(self, mesh: Mesh, values: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """The Lagrange polynomial through each interval's points, evaluated at ``tau``."""
        c, _, _ = _radau_tables(self.degree)
        d = self.degree
        values = np.atleast_2d(values)
        b = np.asarray(mesh.boundaries)
        tau = np.clip(np.atleast_1d(tau), 0.0, 1.0)
        k = np.clip(np.searchsorted(b, tau, side="right") - 1, 0, mesh.intervals - 1)
        s = (tau - b[k]) / (b[k + 1] - b[k])
        out = np.zeros((values.shape[0], tau.size))
        for j in range(d + 1):
            others = np.delete(c, j)
            basis = np.prod([(s - o) / (c[j] - o) for o in others], axis=0)
            out += values[:, k * d + j] * basis
        return out

    def costate_estimates(self, multipliers: np.ndarray, mesh: Mesh,
                          n_states: int) -> tuple[np.ndarray, np.ndarray]:
        # defects are d blocks (one per collocation row i), each n_x x K column-major;
        # lambda at point (k, i) = multiplier / w_i (Garg et al. 2010, with weights on [0, 1])
        c, _, weights = _radau_tables(self.degree)
        d, K = self.degree, mesh.intervals
        nu = np.stack([np.asarray(multipliers, float)[i * n_states * K:(i + 1) * n_states * K]
                       .reshape((n_states, K), order="F") for i in range(d)])      # d, n_x, K
        lam = nu / weights[:, None, None]
        b = np.asarray(mesh.boundaries)
        tau = (b[:-1][None, :] + np.diff(b)[None, :] * c[1:, None])               # d x K
        order = np.argsort(tau.T.ravel())
        values = lam.transpose(1, 2, 0).reshape(n_states, K * d)                   # by interval, then i
        return tau.T.ravel()[order], values[:, order]

    def transfer_defect_multipliers(self, old_mesh: Mesh, new_mesh: Mesh, multipliers: np.ndarray,
                                    n_states: int) -> np.ndarray:
        # multiplier of row i = lambda(t) w_i with w on [0, 1] of the interval, whatever its width
        # (costate_estimates): moved as lambda, interpolated over the collocation points
        c, _, weights = _radau_tables(self.degree)
        tau_old, lam = self.costate_estimates(multipliers, old_mesh, n_states)
        b = np.asarray(new_mesh.boundaries)
        out = []
        for i in range(self.degree):
            tau_i = b[:-1] + new_mesh.widths * c[i + 1]
            moved = np.vstack([np.interp(tau_i, tau_old, row) for row in lam])       # n_x x K
            out.append((moved * weights[i]).T.ravel())
        return np.concatenate(out)

    def interval_control_nodes(self) -> np.ndarray:
        return _radau_tables(self.degree)[0].copy()

    def interval_of_point(self, mesh: Mesh) -> np.ndarray:
        owner = np.repeat(np.arange(mesh.intervals), self.degree)
        return np.concatenate([[0], owner])

    def free_point_ties(self, mesh: Mesh) -> list[tuple[int, int]]:
        return [(0, 1)]
