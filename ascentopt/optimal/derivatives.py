"""Exact first and second derivatives of the ascent NLP, assembled from per-point pieces.

CasADi's own AD differentiates the NLP graph as a whole. It colours the columns of the full
constraint Jacobian (about 30 colours with Hermite-Simpson, where a defect row couples the 12
inputs of three points) and pushes every colour through the mapped point function: each point is
differentiated in 30 directions where 12 are independent, and every B-spline call (atmosphere,
aero table) is differentiated once per direction. Building those derivative graphs is also most
of ``nlpsol``'s set-up time. Here the NLP is split instead into

    g(w) = G(w, phi(w)),    f(w) = F(w, phi(w)),

where phi stacks the outputs of the per-point function (:func:`ascentopt.optimal.nlp.scaled_point_function`:
dynamics and path outputs, the only expensive part) at every collocation point, and G, F are the
cheap rest (collocation defects, path limits, linkage, insertion conditions, objective), expanded
to SX. With z_k = (x_k, u_k) the inputs of point k, P = d(phi)/dw (block-diagonal: one block per
point, dphi_k/dz_k), L = lam_f F + lam_g' G, v = (w, phi) and mu = dL/dphi:

    dg/dw   = G_w + G_phi P
    grad f  = F_w + P' F_phi
    hess L  = E' (d2L/dv2) E + sum_k d2(mu_k' phi_k)/dz_k2,      E = [I; P]

The per-point Jacobian and the Hessian of the weighted outputs are SX functions of one point,
built once per point function and mapped over the points. The result is the same exact Hessian
Ipopt gets from CasADi's AD (tests/unit/test_structured_derivatives.py compares them); see
``benchmarks/solve_times.py`` for what it saves.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..dynamics.point_mass import N_CONTROLS, N_STATES

#: inputs of one point: its states and controls
_POINT_INPUTS = N_STATES + N_CONTROLS


@dataclass
class PointCall:
    """One phase's mapped call of its point function, as :func:`ascentopt.optimal.nlp.build_nlp` made it."""

    function: ca.Function     # (x, u) -> outputs, one point (SX)
    outputs: list             # the mapped call's outputs (MX, each rows x points)
    state_offset: int         # index in the NLP vector of the phase's first state
    control_offset: int       # ... and of its first control
    points: int


class _PointDerivatives:
    """d(outputs)/dz and d2(mu' outputs)/dz2 of one point function, z = (x, u), built once."""

    _cache: dict = {}

    def __init__(self, function: ca.Function):
        x = ca.SX.sym("x", N_STATES)
        u = ca.SX.sym("u", N_CONTROLS)
        z = ca.vertcat(x, u)
        outputs = ca.vertcat(*function(x, u))
        weights = ca.SX.sym("mu", outputs.numel())
        hessian, _ = ca.hessian(ca.dot(weights, outputs), z)
        self.jacobian = ca.Function("point_jacobian", [x, u], [ca.jacobian(outputs, z)])
        self.hessian = ca.Function("point_hessian", [x, u, weights], [hessian])
        self.rows = outputs.numel()

    @classmethod
    def of(cls, function: ca.Function) -> "_PointDerivatives":
        key = id(function)
        entry = cls._cache.get(key)
        if entry is None or entry[0] is not function:
            if len(cls._cache) > 64:
                cls._cache.clear()
            entry = cls._cache[key] = (function, cls(function))   # keeps function (and its id) alive
        return entry[1]


def _point_columns(call: PointCall, k: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Index in the NLP vector of input j (0..11: states, then controls) of point k."""
    return np.where(j < N_STATES, call.state_offset + N_STATES * k + j,
                    call.control_offset + N_CONTROLS * k + (j - N_STATES))


def _blocks(sparsity: ca.Sparsity, points: int):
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


def structured_derivatives(nlp) -> dict[str, ca.Function] | None:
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
    rest = ca.Function("nlp_rest", [w, phi_symbols], [f_rest, g_rest]).expand()
    ws, phis = ca.SX.sym("w", n_w), ca.SX.sym("phi", n_phi)
    fs, gs = rest(ws, phis)
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", gs.numel())
    lagrangian = lam_f * fs + ca.dot(lam_g, gs)
    hess_v, grad_v = ca.hessian(lagrangian, ca.vertcat(ws, phis))
    rest_jac = ca.Function("rest_jac", [ws, phis], [gs, ca.jacobian(gs, ws), ca.jacobian(gs, phis)])
    rest_grad = ca.Function("rest_grad", [ws, phis], [fs, ca.gradient(fs, ws), ca.gradient(fs, phis)])
    rest_hess = ca.Function("rest_hess", [ws, phis, lam_f, lam_g], [hess_v, grad_v[n_w:]])

    # per-point pieces, mapped and scattered into the NLP's index space
    phi = ca.vertcat(*[ca.vec(ca.vertcat(*call.outputs)) for call in calls])
    jac_values, jac_rows, jac_cols = [], [], []
    lam_f_mx, lam_g_mx = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", gs.numel())
    hess_rest, mu = rest_hess(w, phi, lam_f_mx, lam_g_mx)
    hess_values, hess_rows, hess_cols = [], [], []
    for call, offset in zip(calls, offsets):
        pieces = _PointDerivatives.of(call.function)
        states = ca.reshape(w[call.state_offset:call.state_offset + N_STATES * call.points],
                            N_STATES, call.points)
        controls = ca.reshape(w[call.control_offset:call.control_offset + N_CONTROLS * call.points],
                              N_CONTROLS, call.points)
        jacobians = pieces.jacobian.map(call.points)(states, controls)
        k, i, j = _blocks(pieces.jacobian.sparsity_out(0), call.points)
        jac_values.append(_nonzeros(jacobians))
        jac_rows.append(offset + pieces.rows * k + i)
        jac_cols.append(_point_columns(call, k, j))
        weights = ca.reshape(mu[offset:offset + pieces.rows * call.points], pieces.rows, call.points)
        hessians = pieces.hessian.map(call.points)(states, controls, weights)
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
    f_value, f_w, f_phi = rest_grad(w, phi)
    grad_f = ca.Function("nlp_grad_f", [w, parameters],
                         [f_value, f_w + ca.mtimes(point_jacobian.T, f_phi)], ["x", "p"], ["f", "grad_f_x"])
    lift = ca.vertcat(ca.MX.eye(n_w), point_jacobian)
    hessian = ca.mtimes(lift.T, ca.mtimes(hess_rest, lift)) + point_hessians
    hess_lag = ca.Function("nlp_hess_l", [w, parameters, lam_f_mx, lam_g_mx], [ca.triu(hessian)],
                           ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
    return {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}
