"""Exact first and second derivatives of the ascent NLP, assembled from per-point pieces.

CasADi's own AD differentiates the NLP graph as a whole: every colour of the constraint Jacobian
goes through every point function, so each point is differentiated in more directions than its 12
inputs, and each B-spline call (atmosphere, aero table) once per direction. Here the NLP is split
instead into

    g(w) = G(w, phi(w)),    f(w) = F(w, phi(w)),

where phi stacks the outputs of the point function (:func:`ascentopt.optimal.point.point_function`:
dynamics and path outputs, the only expensive part) at every collocation point, and G, F are the
cheap rest (collocation defects, path limits, linkage, insertion conditions, objective). With
z_k = (x_k, u_k) the inputs of point k, P = d(phi)/dw (block-diagonal: one block dphi_k/dz_k per
point), L = lam_f F + lam_g' G, v = (w, phi) and mu = dL/dphi:

    dg/dw   = G_w + G_phi P
    grad f  = F_w + P' F_phi
    hess L  = E' (d2L/dv2) E + sum_k d2(mu_k' phi_k)/dz_k2,      E = [I; P]

The rest's derivatives come from CasADi's MX AD (a small, call-free graph). The per-point
Jacobian and Hessian of the weighted outputs are SX functions of one point, built once per vehicle
(one for its burns, one for its coasts), compiled and cached (:mod:`ascentopt.optimal.compiled`),
and mapped over the points: the same exact Hessian Ipopt gets from CasADi's AD
(tests/unit/test_structured_derivatives.py compares them). What it saves:
docs/design-notes.md#structured-derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

import casadi as ca
import numpy as np

from ..dynamics.point_mass import N_CONTROLS, N_STATES, PointMassDynamics
from ..models import splines
from ..models.splines import SplineProxies
from .compiled import compiled
from .point import N_SETTINGS, point_function, point_outputs

if TYPE_CHECKING:
    from .nlp import AscentNLP


@dataclass
class PointCall:
    """One phase's mapped call of its point function, as :func:`ascentopt.optimal.nlp.build_nlp` made it."""

    dynamics: PointMassDynamics
    burning: bool             # the burn (or the coast) point function
    settings: np.ndarray      # the phase's settings (:func:`point_settings`)
    outputs: list             # the mapped call's outputs (MX, each rows x points)
    state_offset: int         # index in the NLP vector of the phase's first state
    control_offset: int       # ... and of its first control
    points: int


#: the code that derives the per-point derivative functions (part of their cache key)
_DERIVATION_SOURCE = "\n".join(Path(path).read_text() for path in (__file__, splines.__file__))


class _PointDerivatives:
    """d(outputs)/dz and d2(mu' outputs)/dz2 of the point function, z = (x, u), for every burn
    (and for every coast) of a vehicle over its Earth and atmosphere: the phase's thrust, exit
    area, mass flow, the units and the launch frame are inputs
    (:func:`ascentopt.optimal.point.point_settings`), so one function (and one compiled library)
    serves all the missions that fly those models.

    Both are differentiated with the models' B-splines as second-order proxies about anchors
    (:mod:`ascentopt.models.splines`), then evaluated with the anchors at the point: the exact
    derivatives, with the splines' own derivatives computed once per point instead of once per
    direction."""

    #: by the id of the point function, with the function (kept alive so its id stays unique)
    _cache: ClassVar[dict[int, tuple[ca.Function, _PointDerivatives]]] = {}

    def __init__(self, call: PointCall) -> None:
        x = ca.SX.sym("x", N_STATES)
        u = ca.SX.sym("u", N_CONTROLS)
        settings = ca.SX.sym("settings", N_SETTINGS)
        burning = call.burning
        values = point_function(call.dynamics, burning)
        self.rows = sum(values.numel_out(i) for i in range(values.n_out()))

        def outputs() -> ca.SX:
            return ca.vertcat(*point_outputs(call.dynamics, burning, x, u, settings).values())

        kind = "burn" if burning else "coast"
        names = [f"point_jacobian_{kind}", f"point_hessian_{kind}"]

        def build() -> list[ca.Function]:
            z = ca.vertcat(x, u)
            with SplineProxies() as proxies:
                proxied = outputs()
            anchors = ca.vertcat(*[ca.vec(s) for s in proxies.symbols]) if proxies.anchors else ca.SX(0, 1)
            anchor_values = (ca.vertcat(*[ca.vec(v) for v in proxies.anchor_values()]) if proxies.anchors
                             else ca.SX(0, 1))
            weights = ca.SX.sym("mu", proxied.numel())
            hessian, _ = ca.hessian(ca.dot(weights, proxied), z)
            # differentiated with the anchors held fixed, then evaluated with them at the point
            jacobian = ca.Function("proxy_jacobian", [z, settings, anchors], [ca.jacobian(proxied, z)])
            hessian = ca.Function("proxy_hessian", [z, settings, anchors, weights], [hessian])
            return [ca.Function(names[0], [x, u, settings], [jacobian(z, settings, anchor_values)]),
                    ca.Function(names[1], [x, u, settings, weights],
                                [hessian(z, settings, anchor_values, weights)])]

        # what determines the derivative functions: the point function, and the code deriving them
        key = "\n".join([values.serialize(), _DERIVATION_SOURCE])
        # a new library is checked at this phase's settings (units, thrust): typical magnitudes
        self.jacobian, self.hessian = compiled(key, names, build, probe=[None, None, call.settings])

    @classmethod
    def of(cls, call: PointCall) -> _PointDerivatives:
        # point functions are interned by content (ascentopt.optimal.point): one entry per vehicle
        function = point_function(call.dynamics, call.burning)
        entry = cls._cache.get(id(function))
        if entry is None or entry[0] is not function:
            if len(cls._cache) > 32:
                cls._cache.clear()
            # keeps the function (and so its id) alive
            entry = cls._cache[id(function)] = (function, cls(call))
        return entry[1]


def _point_columns(call: PointCall, k: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Index in the NLP vector of input j (0..11: states, then controls) of point k."""
    return np.where(j < N_STATES, call.state_offset + N_STATES * k + j,
                    call.control_offset + N_CONTROLS * k + (j - N_STATES))


def _blocks(sparsity: ca.Sparsity, points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point, row, column) of every nonzero of ``points`` copies of a block side by side, in
    the order of the mapped output's nonzeros."""
    rows, cols = (np.asarray(a, dtype=np.int64) for a in sparsity.get_triplet())
    k = np.repeat(np.arange(points), rows.size)
    return k, np.tile(rows, points), np.tile(cols, points)


def _scatter(values: ca.MX, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> ca.MX:
    """A sparse MX of ``shape`` whose entry (rows[i], cols[i]) is the i-th element of the column
    ``values`` (positions distinct)."""
    order = np.lexsort((rows, cols))                    # column-major, as CasADi stores nonzeros
    sparsity = ca.Sparsity.triplet(shape[0], shape[1], rows[order].tolist(), cols[order].tolist())
    return ca.sparsity_cast(values[order.tolist()], sparsity)


def _nonzeros(matrix: ca.MX) -> ca.MX:
    return matrix.nz[:] if matrix.nnz() else ca.MX(0, 1)


def structured_derivatives(nlp: AscentNLP) -> dict[str, ca.Function] | None:
    """``{"grad_f", "jac_g", "hess_lag"}`` for :func:`casadi.nlpsol`'s options, or None when the
    NLP was not built from plain point calls (an SX graph, or the sensitivity parameters, which
    scale the point function's inputs and outputs)."""
    calls = nlp.point_calls
    if not calls or nlp.variables.kind is not ca.MX:
        return None
    w = nlp.variables.vector
    n_w = int(w.numel())
    f = nlp.objective
    g = ca.vertcat(*nlp.constraints.exprs)

    # the rest of the NLP as a function of w and placeholder point outputs
    olds, news, placeholders, offsets = [], [], [], []
    n_phi = 0
    for p, call in enumerate(calls):
        heights = [int(o.shape[0]) for o in call.outputs]
        placeholder = ca.MX.sym(f"phi_{p}", sum(heights), call.points)
        start = 0
        for output, height in zip(call.outputs, heights):
            olds.append(output)
            news.append(placeholder[start:start + height, :])
            start += height
        placeholders.append(placeholder)
        offsets.append(n_phi)
        n_phi += int(placeholder.numel())
    f_rest, g_rest = ca.graph_substitute([f, g], olds, news)
    phi_symbols = ca.vertcat(*[ca.vec(s) for s in placeholders])
    # the rest stays MX: its graph is vectorised (a few nodes per constraint block), so MX AD
    # builds its derivatives three times faster than SX AD of the expanded graph, and they
    # evaluate about as fast
    v = ca.vertcat(w, phi_symbols)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
    jac_v = ca.jacobian(g_rest, v)
    grad_f = ca.gradient(f_rest, v)
    hess_v, grad_v = ca.hessian(lam_f * f_rest + ca.dot(lam_g, g_rest), v)
    rest_jac = ca.Function("rest_jac", [w, phi_symbols], [g_rest, jac_v[:, :n_w], jac_v[:, n_w:]])
    rest_grad = ca.Function("rest_grad", [w, phi_symbols], [f_rest, grad_f[:n_w], grad_f[n_w:]])
    rest_hess = ca.Function("rest_hess", [w, phi_symbols, lam_f, lam_g], [hess_v, grad_v[n_w:]])

    # per-point pieces, mapped and scattered into the NLP's index space
    phi = ca.vertcat(*[ca.vec(ca.vertcat(*call.outputs)) for call in calls])
    jac_values, jac_rows, jac_cols = [], [], []
    lam_f_mx, lam_g_mx = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
    hess_rest, mu = rest_hess(w, phi, lam_f_mx, lam_g_mx)
    hess_values, hess_rows, hess_cols = [], [], []
    for call, offset in zip(calls, offsets):
        pieces = _PointDerivatives.of(call)
        states = ca.reshape(w[call.state_offset:call.state_offset + N_STATES * call.points],
                            N_STATES, call.points)
        controls = ca.reshape(w[call.control_offset:call.control_offset + N_CONTROLS * call.points],
                              N_CONTROLS, call.points)
        jacobians = pieces.jacobian.map(call.points)(states, controls, call.settings)
        k, i, j = _blocks(pieces.jacobian.sparsity_out(0), call.points)
        jac_values.append(_nonzeros(jacobians))
        jac_rows.append(offset + pieces.rows * k + i)
        jac_cols.append(_point_columns(call, k, j))
        weights = ca.reshape(mu[offset:offset + pieces.rows * call.points], pieces.rows, call.points)
        hessians = pieces.hessian.map(call.points)(states, controls, call.settings, weights)
        k, i, j = _blocks(pieces.hessian.sparsity_out(0), call.points)
        hess_values.append(_nonzeros(hessians))
        hess_rows.append(_point_columns(call, k, i))
        hess_cols.append(_point_columns(call, k, j))
    point_jacobian = _scatter(ca.vertcat(*jac_values), np.concatenate(jac_rows),
                              np.concatenate(jac_cols), (n_phi, n_w))
    point_hessians = _scatter(ca.vertcat(*hess_values), np.concatenate(hess_rows),
                              np.concatenate(hess_cols), (n_w, n_w))

    parameters = ca.MX.sym("p", 0, 1)
    g_value, g_w, g_phi = rest_jac(w, phi)
    jac_g = ca.Function("nlp_jac_g", [w, parameters], [g_value, g_w + ca.mtimes(g_phi, point_jacobian)],
                        ["x", "p"], ["g", "jac_g_x"])
    if ca.depends_on(f_rest, phi_symbols):
        f_value, f_w, f_phi = rest_grad(w, phi)
        gradient = f_w + ca.mtimes(point_jacobian.T, f_phi)
    else:       # the objective of the shipped problems: no point function evaluated at all
        f_value, gradient, _ = rest_grad(w, ca.DM.zeros(n_phi, 1))
    grad_f = ca.Function("nlp_grad_f", [w, parameters], [f_value, gradient], ["x", "p"], ["f", "grad_f_x"])
    lift = ca.vertcat(ca.MX.eye(n_w), point_jacobian)
    hessian = ca.mtimes(lift.T, ca.mtimes(hess_rest, lift)) + point_hessians
    hess_lag = ca.Function("nlp_hess_l", [w, parameters, lam_f_mx, lam_g_mx], [ca.triu(hessian)],
                           ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    return {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}
