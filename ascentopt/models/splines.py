"""B-spline calls that the optimizer's per-point derivatives can differentiate cheaply.

The models evaluate their CasADi B-splines (SmoothUS76, the aero table) through
:func:`call_spline`, which is just ``function(argument)``, except inside a
:class:`SplineProxies` context. There each call returns instead the second-order Taylor
polynomial of the spline about an anchor y0,

    s(y) ~ s0 + J0 (y - y0) + 1/2 (y - y0)' H0_o (y - y0)        (per output o)

with the anchor (y0, s0, J0, H0) as new SX symbols. Differentiated with the anchor held fixed and
then evaluated at y0 = y, s0 = s(y), J0 = s'(y), H0 = s''(y), the polynomial has exactly the
spline's value, first and second derivatives, so derivatives of any expression built on it are
the exact ones. Why: CasADi differentiates a call node direction by direction, so without the
anchors the Hessian of one collocation point holds several times as many spline calls
(:mod:`ascentopt.optimal.derivatives`; the counts: docs/design-notes.md#spline-proxies).
"""

from __future__ import annotations

from contextvars import ContextVar
from dataclasses import dataclass

import casadi as ca

from ..symbolic import Numeric

#: the :class:`SplineProxies` context recording proxies, set only by its ``with`` block
_active: ContextVar[SplineProxies | None] = ContextVar("ascentopt_spline_proxies", default=None)


def call_spline(function: ca.Function, argument: Numeric) -> Numeric:
    """``function(argument)``, or its second-order proxy inside :class:`SplineProxies`."""
    proxies = _active.get()
    if proxies is not None and isinstance(argument, ca.SX):
        return proxies.proxy(function, argument)
    return function(argument)


@dataclass
class _Anchor:
    function: ca.Function
    argument: ca.SX          # the spline's input, an expression of the point's inputs and earlier anchors
    symbols: list[ca.SX]     # y0 (n_in), s0 (n_out), J0 (n_out x n_in), H0 (n_out * n_in x n_in)

    def values(self, argument: ca.SX) -> list[ca.SX]:
        """The anchor's values at ``argument``: y, s(y), s'(y), s''(y) (first and second
        derivatives by CasADi's AD of the spline alone, a few calls)."""
        y = ca.SX.sym("y", argument.numel())
        s = self.function(y)
        jacobian = ca.jacobian(s, y)
        hessian = ca.jacobian(ca.vec(jacobian.T), y)      # rows: output-major, then input
        derivatives = ca.Function("spline_anchor", [y], [s, jacobian, hessian])
        return [argument, *derivatives(argument)]


class SplineProxies:
    """Context: :func:`call_spline` records second-order proxies; :meth:`anchor_values` then
    gives the expressions the anchor symbols stand for."""

    def __init__(self) -> None:
        self.anchors: list[_Anchor] = []

    def __enter__(self) -> SplineProxies:
        if _active.get() is not None:
            raise RuntimeError("SplineProxies contexts do not nest")
        _active.set(self)
        return self

    def __exit__(self, *exc: object) -> None:
        _active.set(None)

    def proxy(self, function: ca.Function, argument: ca.SX) -> ca.SX:
        n_in, n_out = argument.numel(), function.numel_out(0)
        k = len(self.anchors)
        y0 = ca.SX.sym(f"y0_{k}", n_in)
        s0 = ca.SX.sym(f"s0_{k}", n_out)
        j0 = ca.SX.sym(f"j0_{k}", n_out, n_in)
        h0 = ca.SX.sym(f"h0_{k}", n_out * n_in, n_in)
        self.anchors.append(_Anchor(function, argument, [y0, s0, j0, h0]))
        d = argument - y0
        out = []
        for o in range(n_out):
            curvature = h0[o * n_in:(o + 1) * n_in, :]
            out.append(s0[o] + ca.dot(j0[o, :].T, d) + 0.5 * ca.dot(d, ca.mtimes(curvature, d)))
        return ca.vertcat(*out)

    @property
    def symbols(self) -> list[ca.SX]:
        return [symbol for anchor in self.anchors for symbol in anchor.symbols]

    def anchor_values(self) -> list[ca.SX]:
        """Per symbol of :attr:`symbols`, its value as an expression of the point's inputs
        (anchors in call order: a later spline's argument may use an earlier spline's value)."""
        known_symbols: list[ca.SX] = []
        known_values: list[ca.SX] = []
        for anchor in self.anchors:
            argument = anchor.argument
            if known_symbols:
                argument = ca.substitute([argument], known_symbols, known_values)[0]
            known_symbols += anchor.symbols
            known_values += anchor.values(argument)
        return known_values
