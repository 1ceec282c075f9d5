"""The NLP's vectors as they are built: variables with their bounds, constraints with their bounds
and a label in mission terms per block (what a failed solve's message and the multipliers by
label read). Blocks keep the order they were added in.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np


class Variables:
    """Decision variables stacked into one symbolic vector with bounds."""

    def __init__(self, kind=ca.MX):
        self.kind = kind
        self.blocks: list[tuple[str, Any, np.ndarray, np.ndarray]] = []

    def add(self, name: str, shape: tuple[int, int], lower, upper):
        sym = self.kind.sym(name, shape[0] * shape[1])
        lb = np.broadcast_to(np.asarray(lower, dtype=float), shape).reshape(-1, order="F").copy()
        ub = np.broadcast_to(np.asarray(upper, dtype=float), shape).reshape(-1, order="F").copy()
        self.blocks.append((name, sym, lb, ub))
        return ca.reshape(sym, shape[0], shape[1])

    @property
    def vector(self):
        return ca.vertcat(*[b[1] for b in self.blocks])

    @property
    def lower(self) -> np.ndarray:
        return np.concatenate([b[2] for b in self.blocks])

    @property
    def upper(self) -> np.ndarray:
        return np.concatenate([b[3] for b in self.blocks])

    def offsets(self) -> dict[str, tuple[int, int]]:
        out, start = {}, 0
        for name, sym, _, _ in self.blocks:
            out[name] = (start, start + sym.numel())
            start += sym.numel()
        return out


class Constraints:
    """Constraint expressions with bounds and a mission-terms label per block."""

    def __init__(self, kind=ca.MX):
        self.kind = kind
        self.exprs: list[Any] = []
        self.lower: list[np.ndarray] = []
        self.upper: list[np.ndarray] = []
        self.labels: list[tuple[str, int]] = []

    def add(self, label: str, expr, lower=0.0, upper=0.0):
        expr = ca.vec(expr if isinstance(expr, (ca.SX, ca.MX)) else self.kind(expr))
        n = expr.numel()
        if n == 0:
            return
        self.exprs.append(expr)
        self.lower.append(np.broadcast_to(np.asarray(lower, dtype=float), (n,)).copy())
        self.upper.append(np.broadcast_to(np.asarray(upper, dtype=float), (n,)).copy())
        self.labels.append((label, n))

    def label_of_rows(self) -> list[str]:
        return [label for label, n in self.labels for _ in range(n)]
