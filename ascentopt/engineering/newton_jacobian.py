"""Jacobians of the Newton design by finite differences (seed 001, eqs 14, 18 and 23)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["forward_difference_jacobian", "one_sided_jacobian"]


def forward_difference_jacobian(func: Callable[[np.ndarray], ArrayLike], x: ArrayLike, f0: ArrayLike,
                                steps: ArrayLike) -> np.ndarray:
    """Eqs (14), (18), (23): ``J[:, j] = (func(x + steps[j] e_j) - f0) / steps[j]`` (numpy arrays).

    (Eq. 23 perturbs the unknowns cumulatively; one at a time is the same to first order.)
    """
    x, f0 = np.asarray(x, dtype=float), np.asarray(f0, dtype=float)
    jac = np.empty((f0.size, x.size))
    for j, h in enumerate(steps):
        xj = x.copy()
        xj[j] += h
        jac[:, j] = (np.asarray(func(xj), dtype=float) - f0) / h
    return jac


def one_sided_jacobian(func: Callable[[np.ndarray], np.ndarray | None], x: np.ndarray, f0: np.ndarray,
                       active: np.ndarray, steps: np.ndarray, upper: np.ndarray) -> np.ndarray | None:
    """The columns of the ``active`` unknowns of the Jacobian of ``func`` at ``x``: a forward
    difference, or a backward one where the forward step would pass ``upper`` or ``func`` returns
    None (an aborted flight). None when both directions fail for an unknown."""
    columns = []
    for j in np.nonzero(active)[0]:
        sign = -1.0 if x[j] + steps[j] > upper[j] else 1.0
        for h in (sign * steps[j], -sign * steps[j]):
            xj = x.copy()
            xj[j] += h
            f = func(xj)
            if f is not None:
                columns.append((f - f0) / h)
                break
        else:
            return None
    return np.array(columns).T
