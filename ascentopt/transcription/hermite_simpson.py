"""Separated Hermite-Simpson collocation (Betts 2010, section 4.6.6).

Points: every mesh boundary and every interval midpoint (2K + 1 points for K intervals).
For interval k with width h (normalised) and phase duration D, points k0 = 2k, km = 2k + 1, k1 = 2k + 2:

    x_m - (x_k0 + x_k1)/2 - h D (f_k0 - f_k1)/8 = 0      (Hermite interpolation at the midpoint)
    x_k1 - x_k0 - h D (f_k0 + 4 f_m + f_k1)/6 = 0        (Simpson quadrature)

Controls are piecewise quadratic through (u_k0, u_m, u_k1).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..symbolic import Numeric
from .base import Mesh, Transcription


class HermiteSimpson(Transcription):
    name = "hermite-simpson"

    def points(self, mesh: Mesh) -> np.ndarray:
        b = np.asarray(mesh.boundaries)
        out = np.empty(2 * mesh.intervals + 1)
        out[0::2] = b
        out[1::2] = 0.5 * (b[:-1] + b[1:])
        return out

    def defects(self, X: Numeric, U: Numeric, F: Numeric, mesh: Mesh, duration: Numeric) -> list[Numeric]:
        # vectorised over intervals (one expression per rule): cheap to build for SX and MX alike
        n = X.shape[1]
        h = ca.DM(mesh.widths).T * duration                      # 1 x K
        hx = ca.repmat(h, X.shape[0], 1)
        xa, xm, xb = X[:, 0:n - 1:2], X[:, 1:n:2], X[:, 2:n:2]
        fa, fm, fb = F[:, 0:n - 1:2], F[:, 1:n:2], F[:, 2:n:2]
        return [ca.vec(xm - 0.5 * (xa + xb) - hx / 8.0 * (fa - fb)),
                ca.vec(xb - xa - hx / 6.0 * (fa + 4.0 * fm + fb))]

    def quadrature_weights(self, mesh: Mesh) -> np.ndarray:
        w = np.zeros(2 * mesh.intervals + 1)
        for k, h in enumerate(mesh.widths):
            w[2 * k] += h / 6.0
            w[2 * k + 1] += 4.0 * h / 6.0
            w[2 * k + 2] += h / 6.0
        return w

    def interpolate_controls(self, mesh: Mesh, U: np.ndarray, tau: np.ndarray) -> np.ndarray:
        U = np.atleast_2d(U)
        b = np.asarray(mesh.boundaries)
        tau = np.clip(np.atleast_1d(tau), 0.0, 1.0)
        k = np.clip(np.searchsorted(b, tau, side="right") - 1, 0, mesh.intervals - 1)
        s = (tau - b[k]) / (b[k + 1] - b[k])           # 0..1 within the interval
        u0, um, u1 = U[:, 2 * k], U[:, 2 * k + 1], U[:, 2 * k + 2]
        # Lagrange basis on s = 0, 1/2, 1
        l0 = 2.0 * (s - 0.5) * (s - 1.0)
        lm = -4.0 * s * (s - 1.0)
        l1 = 2.0 * s * (s - 0.5)
        return u0 * l0 + um * lm + u1 * l1

    def interpolate_states(self, mesh: Mesh, X: np.ndarray, F: np.ndarray, tau: np.ndarray,
                           duration: float) -> np.ndarray:
        # the cubic Hermite polynomial on the interval's ends and slopes that the Hermite defect
        # evaluates at the midpoint
        b = np.asarray(mesh.boundaries)
        tau = np.clip(np.atleast_1d(tau), 0.0, 1.0)
        k = np.clip(np.searchsorted(b, tau, side="right") - 1, 0, mesh.intervals - 1)
        width = (b[k + 1] - b[k]) * duration
        s = (tau - b[k]) / (b[k + 1] - b[k])
        h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
        h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
        return (X[:, 2 * k] * h00 + F[:, 2 * k] * (h10 * width)
                + X[:, 2 * k + 2] * h01 + F[:, 2 * k + 2] * (h11 * width))

    def costate_estimates(self, multipliers: np.ndarray, mesh: Mesh,
                          n_states: int) -> tuple[np.ndarray, np.ndarray]:
        # defects are [Hermite (n_x K), Simpson (n_x K)]; the Simpson multipliers approximate
        # the adjoint at the interval midpoints (their differences obey the discrete adjoint ODE)
        K = mesh.intervals
        simpson = np.asarray(multipliers, float)[n_states * K: 2 * n_states * K]
        b = np.asarray(mesh.boundaries)
        return 0.5 * (b[:-1] + b[1:]), simpson.reshape((n_states, K), order="F")

    def transfer_defect_multipliers(self, old_mesh: Mesh, new_mesh: Mesh, multipliers: np.ndarray,
                                    n_states: int) -> np.ndarray:
        # Simpson multipliers approximate the adjoint itself (see costate_estimates): interpolated
        # at the new midpoints; Hermite multipliers scale with the interval width: moved as
        # multiplier / width
        K0 = old_mesh.intervals
        values = np.asarray(multipliers, float)
        hermite = values[:n_states * K0].reshape((K0, n_states)).T
        simpson = values[n_states * K0:].reshape((K0, n_states)).T
        b0, b1 = np.asarray(old_mesh.boundaries), np.asarray(new_mesh.boundaries)
        m0, m1 = 0.5 * (b0[:-1] + b0[1:]), 0.5 * (b1[:-1] + b1[1:])
        hermite_new = np.vstack([np.interp(m1, m0, row) for row in hermite / old_mesh.widths]) * new_mesh.widths
        simpson_new = np.vstack([np.interp(m1, m0, row) for row in simpson])
        return np.concatenate([hermite_new.T.ravel(), simpson_new.T.ravel()])

    def interval_control_nodes(self) -> np.ndarray:
        return np.array([0.0, 0.5, 1.0])

    def interval_of_point(self, mesh: Mesh) -> np.ndarray:
        # shared boundary points belong to their left interval (the one they end), as in Radau
        owner = np.repeat(np.arange(mesh.intervals), 2)
        return np.concatenate([[0], owner])
