"""Tests of ascentopt.transcription: the collocation algebra on tiny linear systems (opty style).

Every defect here is also written out by hand, from the formulas in the module docstrings, and
compared with what the transcription builds; then the rules are checked for the polynomial degree
they are exact for, for their order of convergence on x' = -x, and for the bookkeeping
(points, owners, slices, meshes, control interpolation, free-point ties).
"""

import itertools

import casadi as ca
import numpy as np
import pytest

from ascentopt.transcription import HermiteSimpson, LegendreGaussRadau, Mesh, Transcription, make_transcription
from ascentopt.transcription.radau import _radau_tables

RNG = np.random.default_rng(20240611)

# a small, deliberately non-uniform mesh used all over
UNEVEN = Mesh((0.0, 0.15, 0.4, 0.45, 1.0))


def numeric_defects(scheme, X, U, F, mesh, duration):
    """The defects as a flat numpy vector (all columns of the returned list, stacked)."""
    out = scheme.defects(ca.DM(X), ca.DM(U), ca.DM(F), mesh, duration)
    return np.array(ca.vertcat(*out)).ravel()


def assert_same_equations(got, by_hand, atol):
    """The same scalar equations, in whatever order the transcription stacks them (the contract
    fixes what must vanish, not the row order)."""
    got, by_hand = np.asarray(got, float).ravel(), np.asarray(by_hand, float).ravel()
    assert got.shape == by_hand.shape
    np.testing.assert_allclose(np.sort(got), np.sort(by_hand), rtol=0, atol=atol)


def all_schemes():
    return [HermiteSimpson()] + [LegendreGaussRadau(d) for d in (1, 2, 3, 4)]


def scheme_id(s):
    return s.name if isinstance(s, HermiteSimpson) else f"radau{s.degree}"


SCHEMES = all_schemes()


# ----------------------------------------------------------------------------------------------
# 1. hand-computed defects of the scalar linear ODE x' = a x + b u
# ----------------------------------------------------------------------------------------------

A_COEF, B_COEF = -0.7, 1.3


def linear_rhs(X, U):
    return A_COEF * X + B_COEF * U


def test_hermite_simpson_defects_one_interval_by_hand():
    mesh = Mesh((0.0, 1.0))
    duration = 2.5
    x0, xm, x1 = 1.0, 0.4, -0.3
    u0, um, u1 = 0.2, -1.1, 0.6
    X = np.array([[x0, xm, x1]])
    U = np.array([[u0, um, u1]])
    F = linear_rhs(X, U)
    f0, fm, f1 = F[0]
    hD = 1.0 * duration
    by_hand = [
        xm - (x0 + x1) / 2 - hD * (f0 - f1) / 8,            # Hermite midpoint
        x1 - x0 - hD * (f0 + 4 * fm + f1) / 6,              # Simpson
    ]
    got = numeric_defects(HermiteSimpson(), X, U, F, mesh, duration)
    assert_same_equations(got, by_hand, atol=1e-14)


def test_hermite_simpson_defects_uneven_mesh_two_states_by_hand():
    """Interval widths and the duration enter as h D, column by column, row by row."""
    mesh = UNEVEN
    duration = 0.8
    scheme = HermiteSimpson()
    n = 2 * mesh.intervals + 1
    X = RNG.normal(size=(2, n))
    U = RNG.normal(size=(1, n))
    Amat = np.array([[0.0, 1.0], [-4.0, -0.3]])
    Bmat = np.array([[0.0], [2.0]])
    F = Amat @ X + Bmat @ U
    by_hand = []
    for k, h in enumerate(np.diff(mesh.boundaries)):
        hD = h * duration
        x0, xm, x1 = X[:, 2 * k], X[:, 2 * k + 1], X[:, 2 * k + 2]
        f0, fm, f1 = F[:, 2 * k], F[:, 2 * k + 1], F[:, 2 * k + 2]
        by_hand.append(xm - (x0 + x1) / 2 - hD * (f0 - f1) / 8)
        by_hand.append(x1 - x0 - hD * (f0 + 4 * fm + f1) / 6)
    got = numeric_defects(scheme, X, U, F, mesh, duration)
    assert_same_equations(got, np.concatenate(by_hand), atol=1e-13)


def test_radau_degree_1_is_implicit_euler():
    mesh = Mesh((0.0, 1.0))
    duration = 3.0
    X = np.array([[1.0, 0.25]])
    U = np.array([[0.5, -0.4]])
    F = linear_rhs(X, U)
    x0, x1 = X[0]
    f1 = F[0, 1]
    by_hand = [x1 - x0 - 1.0 * duration * f1]
    got = numeric_defects(LegendreGaussRadau(1), X, U, F, mesh, duration)
    assert_same_equations(got, by_hand, atol=1e-14)


def test_radau_degree_1_implicit_euler_uneven_mesh():
    mesh = UNEVEN
    duration = 1.7
    n = mesh.intervals + 1
    X = RNG.normal(size=(1, n))
    U = RNG.normal(size=(1, n))
    F = linear_rhs(X, U)
    h = np.diff(mesh.boundaries)
    by_hand = X[0, 1:] - X[0, :-1] - h * duration * F[0, 1:]
    got = numeric_defects(LegendreGaussRadau(1), X, U, F, mesh, duration)
    assert_same_equations(got, by_hand, atol=1e-14)


# Radau degree 2: nodes c = (0, 1/3, 1), Lagrange basis
#   l0 = 3 (s - 1/3)(s - 1)      l0' = 6 s - 4
#   l1 = -9/2 s (s - 1)          l1' = -9 s + 9/2
#   l2 = 3/2 s (s - 1/3)         l2' = 3 s - 1/2
# D[i, j] = l_j'(c_i); Radau IIA weights (3/4, 1/4).
RADAU2_NODES = np.array([0.0, 1.0 / 3.0, 1.0])
RADAU2_D = np.array([
    [-4.0, 4.5, -0.5],
    [-2.0, 1.5, 0.5],
    [2.0, -4.5, 2.5],
])
RADAU2_WEIGHTS = np.array([0.75, 0.25])


def test_radau_degree_2_tables_match_hand_derivation():
    c, D, w = _radau_tables(2)
    np.testing.assert_allclose(c, RADAU2_NODES, rtol=0, atol=1e-15)
    np.testing.assert_allclose(D, RADAU2_D, rtol=0, atol=1e-13)
    np.testing.assert_allclose(w, RADAU2_WEIGHTS, rtol=0, atol=1e-15)


def test_radau_degree_1_tables():
    c, D, w = _radau_tables(1)
    np.testing.assert_allclose(c, [0.0, 1.0])
    np.testing.assert_allclose(D, [[-1.0, 1.0], [-1.0, 1.0]])
    np.testing.assert_allclose(w, [1.0])


def test_radau_degree_2_defects_one_interval_by_hand():
    mesh = Mesh((0.0, 1.0))
    duration = 0.6
    x0, x1, x2 = 0.9, 0.5, 0.1
    X = np.array([[x0, x1, x2]])
    U = np.array([[0.3, -0.2, 0.8]])
    F = linear_rhs(X, U)
    hD = 1.0 * duration
    by_hand = [
        -2.0 * x0 + 1.5 * x1 + 0.5 * x2 - hD * F[0, 1],
        2.0 * x0 - 4.5 * x1 + 2.5 * x2 - hD * F[0, 2],
    ]
    got = numeric_defects(LegendreGaussRadau(2), X, U, F, mesh, duration)
    assert_same_equations(got, by_hand, atol=1e-13)


def test_radau_degree_2_defects_uneven_mesh_by_hand():
    mesh = UNEVEN
    duration = 2.2
    n = 2 * mesh.intervals + 1
    X = RNG.normal(size=(1, n))
    U = RNG.normal(size=(1, n))
    F = linear_rhs(X, U)
    by_hand = []
    for k, h in enumerate(np.diff(mesh.boundaries)):
        x = X[0, 2 * k: 2 * k + 3]
        f = F[0, 2 * k: 2 * k + 3]
        for i in (1, 2):
            by_hand.append(RADAU2_D[i] @ x - h * duration * f[i])
    got = numeric_defects(LegendreGaussRadau(2), X, U, F, mesh, duration)
    assert_same_equations(got, by_hand, atol=1e-13)


@pytest.mark.parametrize("degree", range(1, 10))
def test_radau_tables_are_consistent(degree):
    """Nodes 0 < c_1 < ... < c_d = 1; rows of D kill constants and differentiate s exactly; weights sum to 1."""
    c, D, w = _radau_tables(degree)
    assert c[0] == 0.0 and c[-1] == pytest.approx(1.0, abs=1e-15)
    assert np.all(np.diff(c) > 0)
    assert D.shape == (degree + 1, degree + 1) and w.shape == (degree,)
    tol = 1e-12 if degree <= 5 else 1e-9           # polynomial-coefficient construction loses digits
    np.testing.assert_allclose(D.sum(axis=1), 0.0, atol=tol)
    np.testing.assert_allclose(D @ c, 1.0, atol=tol)
    assert w.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(w > 0)


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_defects_count_shape_and_duration_symbolic(scheme):
    """Columns holding n_x K (2 or d) equations; a symbolic duration gives the same numbers as a float."""
    mesh = UNEVEN
    n = scheme.points(mesh).size
    X = RNG.normal(size=(3, n))
    U = RNG.normal(size=(2, n))
    F = RNG.normal(size=(3, n))
    per_interval = 2 if isinstance(scheme, HermiteSimpson) else scheme.degree
    out = scheme.defects(ca.DM(X), ca.DM(U), ca.DM(F), mesh, 1.9)
    assert all(col.shape[1] == 1 for col in out)
    assert sum(col.shape[0] for col in out) == 3 * mesh.intervals * per_interval
    T = ca.MX.sym("T")
    sym = ca.Function("d", [T], [ca.vertcat(*scheme.defects(ca.DM(X), ca.DM(U), ca.DM(F), mesh, T))])
    np.testing.assert_allclose(np.array(sym(1.9)).ravel(), numeric_defects(scheme, X, U, F, mesh, 1.9),
                               rtol=0, atol=1e-13)


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_defects_are_linear_in_x_and_f_and_free_of_u(scheme):
    """The contract: every defect is linear in X and F (and U only enters through F)."""
    mesh = Mesh((0.0, 0.3, 1.0))
    n = scheme.points(mesh).size
    X, U, F = ca.SX.sym("X", 2, n), ca.SX.sym("U", 1, n), ca.SX.sym("F", 2, n)
    g = ca.vertcat(*scheme.defects(X, U, F, mesh, 1.4))
    z = ca.vertcat(ca.vec(X), ca.vec(F))
    J = ca.jacobian(g, z)
    assert not ca.depends_on(J, z)
    assert not ca.depends_on(g, ca.vec(U))


def test_radau_defects_never_see_the_first_point_rhs():
    """Why Radau ties u_0 to u_1: no defect uses f at the phase-start point (so u_0 is free)."""
    mesh = UNEVEN
    for degree in (1, 2, 3):
        scheme = LegendreGaussRadau(degree)
        n = scheme.points(mesh).size
        X, U, F = ca.SX.sym("X", 1, n), ca.SX.sym("U", 1, n), ca.SX.sym("F", 1, n)
        g = ca.vertcat(*scheme.defects(X, U, F, mesh, 1.0))
        assert not ca.depends_on(g, F[0, 0])
        for j in range(1, n):
            assert ca.depends_on(g, F[0, j])


def test_hermite_simpson_defects_see_every_point():
    mesh = UNEVEN
    scheme = HermiteSimpson()
    n = scheme.points(mesh).size
    X, U, F = ca.SX.sym("X", 1, n), ca.SX.sym("U", 1, n), ca.SX.sym("F", 1, n)
    g = ca.vertcat(*scheme.defects(X, U, F, mesh, 1.0))
    for j in range(n):
        assert ca.depends_on(g, F[0, j]) and ca.depends_on(g, X[0, j])


# ----------------------------------------------------------------------------------------------
# 2. exactness on polynomials
# ----------------------------------------------------------------------------------------------

T0, DURATION = 0.3, 1.7          # the phase is t in [0.3, 2.0]


def monomial_samples(scheme, mesh, k):
    """X = t^(k+1)/(k+1) and F = t^k at the points: the exact solution of x' = t^k."""
    t = T0 + DURATION * scheme.points(mesh)
    X = (t ** (k + 1) / (k + 1))[None, :]
    F = (t ** k)[None, :]
    return X, F


@pytest.mark.parametrize("k", [0, 1, 2])
def test_hermite_simpson_exact_for_quadratic_rhs(k):
    """Cubic Hermite + Simpson: both defects vanish for x' = t^k, k <= 2 (x cubic)."""
    scheme = HermiteSimpson()
    X, F = monomial_samples(scheme, UNEVEN, k)
    got = numeric_defects(scheme, X, np.zeros_like(X), F, UNEVEN, DURATION)
    np.testing.assert_allclose(got, 0.0, atol=1e-13)


def test_hermite_simpson_simpson_exact_for_cubic_rhs_but_midpoint_is_not():
    """For x' = t^3 (x quartic) only the Simpson defect still vanishes: the bound is sharp."""
    scheme = HermiteSimpson()
    X, F = monomial_samples(scheme, UNEVEN, 3)
    got = numeric_defects(scheme, X, np.zeros_like(X), F, UNEVEN, DURATION)
    K = UNEVEN.intervals
    small = np.abs(got) < 1e-13
    assert small.sum() == K                     # the K Simpson defects ...
    assert np.all(np.abs(got[~small]) > 1e-9)   # ... and not the K midpoint ones
    # and the hand value on [0, 1], x = t^4/4: x_m - (x0+x1)/2 - (f0-f1)/8 = 1/64 - 1/8 + 1/8
    mesh = Mesh((0.0, 1.0))
    t = scheme.points(mesh)
    d = numeric_defects(scheme, (t ** 4 / 4)[None], np.zeros((1, 3)), (t ** 3)[None], mesh, 1.0)
    assert_same_equations(d, [1.0 / 64.0, 0.0], atol=1e-15)


def test_hermite_simpson_simpson_not_exact_for_quartic_rhs():
    scheme = HermiteSimpson()
    X, F = monomial_samples(scheme, UNEVEN, 4)
    got = numeric_defects(scheme, X, np.zeros_like(X), F, UNEVEN, DURATION)
    assert np.sum(np.abs(got) > 1e-10) == 2 * UNEVEN.intervals     # Simpson fails too now


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_radau_exact_for_polynomial_states_of_its_degree(degree):
    """X samples a degree-d polynomial and F its derivative: every defect vanishes (any d' <= d)."""
    scheme = LegendreGaussRadau(degree)
    for p in range(degree + 1):
        X, F = monomial_samples(scheme, UNEVEN, p - 1) if p > 0 else (None, None)
        if p == 0:               # constant state, zero rate
            t = scheme.points(UNEVEN)
            X, F = np.full((1, t.size), 2.5), np.zeros((1, t.size))
        got = numeric_defects(scheme, X, np.zeros_like(X), F, UNEVEN, DURATION)
        # D comes from polynomial coefficients, which costs a few digits by degree 5
        np.testing.assert_allclose(got, 0.0, atol=1e-12 * (1 + np.max(np.abs(X))) * 10 ** max(0, degree - 3),
                                   err_msg=f"state degree {p}")
    # one degree more and the collocation polynomial can no longer represent it
    X, F = monomial_samples(scheme, UNEVEN, degree)
    got = numeric_defects(scheme, X, np.zeros_like(X), F, UNEVEN, DURATION)
    assert np.max(np.abs(got)) > 1e-6


def test_hermite_simpson_quadrature_weights():
    scheme = HermiteSimpson()
    for mesh in (Mesh((0.0, 1.0)), UNEVEN):
        w = scheme.quadrature_weights(mesh)
        tau = scheme.points(mesh)
        assert w.shape == tau.shape
        assert w.sum() == pytest.approx(1.0, abs=1e-15)
        for k in range(4):                                    # Simpson: exact to degree 3
            assert w @ tau ** k == pytest.approx(1.0 / (k + 1), abs=1e-14), k
        assert abs(w @ tau ** 4 - 1.0 / 5.0) > 1e-6
    # one interval: (1/6, 4/6, 1/6)
    np.testing.assert_allclose(scheme.quadrature_weights(Mesh((0.0, 1.0))), [1 / 6, 4 / 6, 1 / 6])


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_radau_quadrature_weights_exact_to_degree_2d_minus_2(degree):
    scheme = LegendreGaussRadau(degree)
    for mesh in (Mesh((0.0, 1.0)), UNEVEN):
        w = scheme.quadrature_weights(mesh)
        tau = scheme.points(mesh)
        assert w.shape == tau.shape
        assert w[0] == 0.0                                    # only the Radau points carry weight
        assert np.all(w[1:] > 0)
        assert w.sum() == pytest.approx(1.0, abs=1e-13)
        for k in range(2 * degree - 1):
            assert w @ tau ** k == pytest.approx(1.0 / (k + 1), abs=1e-12), k
        assert abs(w @ tau ** (2 * degree - 1) - 1.0 / (2 * degree)) > 1e-8


# ----------------------------------------------------------------------------------------------
# 3. convergence on x' = -x, x(0) = 1
# ----------------------------------------------------------------------------------------------

def solve_decay(scheme, intervals, duration=1.0):
    """The defects with F = -X are linear in X: solve [x_0 = 1; defects = 0] directly."""
    mesh = Mesh.uniform(intervals)
    n = scheme.points(mesh).size
    X = ca.SX.sym("X", 1, n)
    g = ca.vertcat(X[0, 0] - 1.0, *scheme.defects(X, ca.SX.zeros(1, n), -X, mesh, duration))
    assert g.shape[0] == n                                     # square system
    linear = ca.Function("g", [ca.vec(X)], [g, ca.jacobian(g, ca.vec(X))])
    r0, J = linear(ca.DM.zeros(n))
    x = np.linalg.solve(np.array(J), -np.array(r0).ravel())
    return x


def observed_orders(scheme, duration=1.0):
    errors = [abs(solve_decay(scheme, K, duration)[-1] - np.exp(-duration)) for K in (4, 8, 16)]
    return errors, [np.log2(errors[i] / errors[i + 1]) for i in range(2)]


@pytest.mark.parametrize("scheme, expected, margin", [
    (HermiteSimpson(), 4.0, 0.5),
    (LegendreGaussRadau(1), 1.0, 0.2),
    (LegendreGaussRadau(2), 3.0, 0.5),
    (LegendreGaussRadau(3), 5.0, 0.5),
], ids=["hermite-simpson", "radau1", "radau2", "radau3"])
def test_endpoint_convergence_order(scheme, expected, margin):
    errors, orders = observed_orders(scheme)
    assert all(e > 0 for e in errors)
    assert errors[0] > errors[1] > errors[2]
    for p in orders:
        assert p > expected - margin, (errors, orders)
        assert p < expected + 1.0, (errors, orders)           # not suspiciously superconvergent


def test_convergence_independent_of_duration_scaling():
    """Solving over [0, 2] on normalised time gives x(2) = exp(-2) at the same order."""
    errors, orders = observed_orders(HermiteSimpson(), duration=2.0)
    assert min(orders) > 3.5
    assert errors[-1] < 1e-5


def test_decay_solution_is_accurate_at_every_point():
    """Not only the end point: the whole collocated trajectory follows exp(-t)."""
    for scheme, tol in ((HermiteSimpson(), 1e-6), (LegendreGaussRadau(3), 1e-7)):
        x = solve_decay(scheme, 16)
        tau = scheme.points(Mesh.uniform(16))
        np.testing.assert_allclose(x, np.exp(-tau), atol=tol)


# ----------------------------------------------------------------------------------------------
# 4. control interpolation, points, owners, meshes
# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_interpolate_controls_reproduces_the_control_points(scheme):
    tau = scheme.points(UNEVEN)
    U = RNG.normal(size=(2, tau.size))
    got = scheme.interpolate_controls(UNEVEN, U, tau)
    assert got.shape == (2, tau.size)
    np.testing.assert_allclose(got, U, atol=1e-12)


def poly(coeffs, tau):
    return sum(c * tau ** i for i, c in enumerate(coeffs))


def test_hermite_simpson_controls_reproduce_a_quadratic():
    scheme = HermiteSimpson()
    tau = scheme.points(UNEVEN)
    coeffs = [[0.5, -2.0, 3.0], [1.0, 0.0, -0.7]]
    U = np.vstack([poly(c, tau) for c in coeffs])
    query = np.concatenate([np.linspace(0.0, 1.0, 101), RNG.uniform(0.0, 1.0, 50)])
    got = scheme.interpolate_controls(UNEVEN, U, query)
    np.testing.assert_allclose(got, np.vstack([poly(c, query) for c in coeffs]), atol=1e-12)
    # a cubic is not reproduced between the points
    U3 = poly([0.0, 0.0, 0.0, 1.0], tau)[None]
    assert np.max(np.abs(scheme.interpolate_controls(UNEVEN, U3, query) - query ** 3)) > 1e-5


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_radau_controls_reproduce_a_polynomial_of_the_degree(degree):
    scheme = LegendreGaussRadau(degree)
    tau = scheme.points(UNEVEN)
    coeffs = RNG.normal(size=degree + 1)
    U = poly(coeffs, tau)[None]
    query = np.concatenate([np.linspace(0.0, 1.0, 101), RNG.uniform(0.0, 1.0, 50)])
    got = scheme.interpolate_controls(UNEVEN, U, query)
    np.testing.assert_allclose(got[0], poly(coeffs, query), atol=1e-11)


def test_hermite_simpson_states_are_the_cubic_of_the_hermite_defect():
    """x(t) = t^3 - 2 t on a phase of duration 2 s: the cubic Hermite polynomial on each interval's
    end values and slopes is the cubic itself (by construction of the Hermite rule)."""
    scheme = HermiteSimpson()
    duration = 2.0
    tau = scheme.points(UNEVEN)
    t = tau * duration
    X = (t ** 3 - 2 * t)[None]
    F = (3 * t ** 2 - 2)[None]
    query = np.concatenate([np.linspace(0.0, 1.0, 101), RNG.uniform(0.0, 1.0, 50)])
    got = scheme.interpolate_states(UNEVEN, X, F, query, duration)
    tq = query * duration
    np.testing.assert_allclose(got[0], tq ** 3 - 2 * tq, atol=1e-12)
    # the midpoint value of the polynomial is what the Hermite defect asks of x_m
    mid = scheme.interpolate_states(UNEVEN, X, F, tau[1::2], duration)
    np.testing.assert_allclose(mid[0], X[0, 1::2], atol=1e-12)


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_radau_states_are_the_collocation_polynomial(degree):
    """The state polynomial whose derivative the Radau defects take: degree d through the
    interval's points, so a polynomial state of degree d is reproduced everywhere."""
    scheme = LegendreGaussRadau(degree)
    tau = scheme.points(UNEVEN)
    coeffs = RNG.normal(size=degree + 1)
    X = poly(coeffs, tau)[None]
    query = np.concatenate([np.linspace(0.0, 1.0, 101), RNG.uniform(0.0, 1.0, 50)])
    got = scheme.interpolate_states(UNEVEN, X, np.full_like(X, np.nan), query, 3.0)
    np.testing.assert_allclose(got[0], poly(coeffs, query), atol=1e-11)


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_interpolated_controls_are_continuous_at_boundaries_and_clipped(scheme):
    tau = scheme.points(UNEVEN)
    U = RNG.normal(size=(1, tau.size))
    eps = 1e-12     # random points give degree-4 slopes of order 1e3: keep eps * slope << 1e-6
    for b in UNEVEN.boundaries[1:-1]:
        left, right = scheme.interpolate_controls(UNEVEN, U, np.array([b - eps, b + eps]))[0]
        assert left == pytest.approx(right, abs=1e-6)
    outside = scheme.interpolate_controls(UNEVEN, U, np.array([-0.5, 1.5]))[0]
    np.testing.assert_allclose(outside, [U[0, 0], U[0, -1]], atol=1e-12)


def test_point_counts_and_positions():
    for K, mesh in ((1, Mesh((0.0, 1.0))), (4, UNEVEN), (7, Mesh.uniform(7))):
        hs = HermiteSimpson().points(mesh)
        assert hs.size == 2 * K + 1
        np.testing.assert_allclose(hs[0::2], mesh.boundaries)
        np.testing.assert_allclose(hs[1::2], 0.5 * (np.array(mesh.boundaries[:-1]) + mesh.boundaries[1:]))
        for d in (1, 2, 3, 5):
            scheme = LegendreGaussRadau(d)
            p = scheme.points(mesh)
            c, _, _ = _radau_tables(d)
            assert p.size == K * d + 1
            b = np.array(mesh.boundaries)
            for k in range(K):
                np.testing.assert_allclose(p[k * d: k * d + d + 1], b[k] + (b[k + 1] - b[k]) * c, atol=1e-15)


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_points_first_zero_last_one_increasing_with_every_boundary(scheme):
    for mesh in (Mesh((0.0, 1.0)), UNEVEN, Mesh.uniform(9, breaks=(0.07,))):
        p = scheme.points(mesh)
        assert p[0] == 0.0
        assert p[-1] == 1.0
        assert np.all(np.diff(p) > 0)
        for b in mesh.boundaries:
            assert np.min(np.abs(p - b)) < 1e-15


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_interval_of_point(scheme):
    """Each point lies in its interval; shared boundary points belong to their left interval."""
    mesh = UNEVEN
    p = scheme.points(mesh)
    owner = scheme.interval_of_point(mesh)
    b = np.array(mesh.boundaries)
    assert owner.shape == p.shape
    assert owner[0] == 0 and owner[-1] == mesh.intervals - 1
    assert np.all(np.diff(owner) >= 0)
    assert set(owner.tolist()) == set(range(mesh.intervals))
    for i, (t, k) in enumerate(zip(p, owner)):
        assert b[k] - 1e-15 <= t <= b[k + 1] + 1e-15, i
    for k in range(1, mesh.intervals):                   # the point at boundary b_k is owned by k - 1
        i = int(np.argmin(np.abs(p - b[k])))
        assert owner[i] == k - 1


def test_interval_of_point_hand_values():
    mesh = Mesh.uniform(2)
    np.testing.assert_array_equal(HermiteSimpson().interval_of_point(mesh), [0, 0, 0, 1, 1])
    np.testing.assert_array_equal(LegendreGaussRadau(3).interval_of_point(mesh), [0, 0, 0, 0, 1, 1, 1])


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_interval_point_slices_cover_each_interval_end_to_end(scheme):
    mesh = UNEVEN
    p = scheme.points(mesh)
    per_interval = 3 if isinstance(scheme, HermiteSimpson) else scheme.degree + 1
    slices = scheme.interval_point_slices(mesh)
    assert len(slices) == mesh.intervals
    for k, s in enumerate(slices):
        pts = p[s]
        assert pts.size == per_interval, (k, s)
        assert pts[0] == pytest.approx(mesh.boundaries[k], abs=1e-15)
        assert pts[-1] == pytest.approx(mesh.boundaries[k + 1], abs=1e-15)
        assert s.stop <= p.size
    for a, b in itertools.pairwise(slices):                # shared ends appear twice
        assert a.stop - 1 == b.start


def test_mesh_uniform():
    m = Mesh.uniform(4)
    assert m.intervals == 4
    np.testing.assert_allclose(m.boundaries, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(m.widths, 0.25)
    with_break = Mesh.uniform(4, breaks=(0.1,))
    assert with_break.intervals == 5
    np.testing.assert_allclose(with_break.boundaries, [0.0, 0.1, 0.25, 0.5, 0.75, 1.0])
    # breaks outside (0, 1) and on existing boundaries add nothing
    assert Mesh.uniform(4, breaks=(0.0, 1.0, -0.2, 1.3, 0.5)).boundaries == m.boundaries
    two = Mesh.uniform(2, breaks=(0.3, 0.8))
    np.testing.assert_allclose(two.boundaries, [0.0, 0.3, 0.5, 0.8, 1.0])


@pytest.mark.parametrize("intervals, brk", [(3, 1 / 3), (3, 2 / 3), (30, 10 / 150), (6, 2 / 3), (10, 0.3)])
def test_mesh_uniform_break_on_a_boundary_makes_no_sliver_interval(intervals, brk):
    """Regression: boundaries were rounded to 15 decimals, so a break at 1/3 sat 3e-16 away from
    the boundary 0.333333333333333 and produced a zero-width interval."""
    m = Mesh.uniform(intervals, breaks=(brk,))
    assert m.intervals == intervals
    assert np.min(m.widths) > 0.5 / intervals
    assert np.min(np.abs(np.array(m.boundaries) - brk)) < 1e-12


def test_mesh_split():
    m = Mesh.uniform(4)
    s = m.split([1])
    np.testing.assert_allclose(s.boundaries, [0.0, 0.25, 0.375, 0.5, 0.75, 1.0])
    s3 = m.split([0, 3], pieces=3)
    np.testing.assert_allclose(s3.boundaries, [0.0, 0.25 / 3, 0.5 / 3, 0.25, 0.5, 0.75,
                                               0.75 + 0.25 / 3, 0.75 + 0.5 / 3, 1.0])
    assert s3.intervals == 8
    assert m.split([]).boundaries == m.boundaries
    # splitting keeps the old boundaries and the widths add up
    u = UNEVEN.split([0, 2, 3], pieces=4)
    assert set(UNEVEN.boundaries) <= set(u.boundaries)
    assert u.intervals == UNEVEN.intervals + 3 * 3
    assert u.widths.sum() == pytest.approx(1.0)
    assert np.all(u.widths > 0)


# ----------------------------------------------------------------------------------------------
# 5. free-point ties and the factory
# ----------------------------------------------------------------------------------------------

def test_free_point_ties():
    for mesh in (Mesh((0.0, 1.0)), UNEVEN):
        assert HermiteSimpson().free_point_ties(mesh) == []
        for d in (1, 2, 3):
            assert LegendreGaussRadau(d).free_point_ties(mesh) == [(0, 1)]


def test_make_transcription():
    hs = make_transcription("hermite-simpson")
    assert isinstance(hs, HermiteSimpson) and isinstance(hs, Transcription)
    r = make_transcription("radau", 4)
    assert isinstance(r, LegendreGaussRadau) and r.degree == 4
    assert make_transcription("radau").degree == 3
    with pytest.raises(ValueError, match="hermite-simpson"):
        make_transcription("trapezoid")


@pytest.mark.parametrize("degree", [0, 10, 12, -1])
def test_radau_degree_out_of_range(degree):
    """Degrees casadi.collocation_points cannot make are refused up front (was 1..12; casadi stops at 9)."""
    with pytest.raises(ValueError, match="degree"):
        LegendreGaussRadau(degree)


def test_radau_highest_supported_degree_works():
    scheme = LegendreGaussRadau(9)
    mesh = Mesh.uniform(2)
    assert scheme.points(mesh).size == 19
    X, F = monomial_samples(scheme, mesh, 8)
    got = numeric_defects(scheme, X, np.zeros_like(X), F, mesh, DURATION)
    assert np.max(np.abs(got)) < 1e-8 * np.max(np.abs(X))


# ----------------------------------------------------------------------------------------------
# 5. moving defect multipliers to a refined mesh
# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_defect_multipliers_on_the_same_mesh_are_unchanged(scheme):
    n_x = 2
    count = len(ca.vertcat(*scheme.defects(ca.DM.zeros(n_x, len(scheme.points(UNEVEN))),
                                           None, ca.DM.zeros(n_x, len(scheme.points(UNEVEN))), UNEVEN, 1.0)).nz)
    values = RNG.normal(size=count)
    tau, _ = scheme.costate_estimates(values, UNEVEN, n_x)
    # smooth multipliers (a sampled costate) come back exactly when the mesh does not change
    smooth_lam = np.vstack([np.cos(tau), tau ** 2])
    smooth = _multipliers_of_costates(scheme, UNEVEN, smooth_lam, n_x, values)
    np.testing.assert_allclose(scheme.transfer_defect_multipliers(UNEVEN, UNEVEN, smooth, n_x), smooth,
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("scheme", SCHEMES, ids=scheme_id)
def test_moved_defect_multipliers_give_the_same_costates(scheme):
    """A costate lambda(t) = (cos t, t^2) sampled as the scheme's multipliers on UNEVEN, moved to a
    mesh with every interval split, reads back as that costate interpolated piecewise-linearly
    (held at the ends) to the new points: the move rescales by the weights and widths exactly."""
    n_x = 2
    fine = UNEVEN.split(list(range(UNEVEN.intervals)))
    count = len(ca.vertcat(*scheme.defects(ca.DM.zeros(n_x, len(scheme.points(UNEVEN))),
                                           None, ca.DM.zeros(n_x, len(scheme.points(UNEVEN))), UNEVEN, 1.0)).nz)
    tau, _ = scheme.costate_estimates(np.zeros(count), UNEVEN, n_x)
    values = _multipliers_of_costates(scheme, UNEVEN, np.vstack([np.cos(tau), tau ** 2]), n_x, np.zeros(count))
    moved = scheme.transfer_defect_multipliers(UNEVEN, fine, values, n_x)
    tau_new, lam_new = scheme.costate_estimates(moved, fine, n_x)
    expected = np.vstack([np.interp(tau_new, tau, row) for row in np.vstack([np.cos(tau), tau ** 2])])
    np.testing.assert_allclose(lam_new, expected, rtol=1e-12, atol=1e-12)


def _multipliers_of_costates(scheme, mesh, lam, n_x, template):
    """Multipliers whose costate estimates are ``lam`` (the estimates are linear in them, and for
    both schemes a pure rescaling of some of the entries: solve entry by entry)."""
    out = np.zeros_like(template)
    for j in range(out.size):
        unit = np.zeros_like(template)
        unit[j] = 1.0
        _, est = scheme.costate_estimates(unit, mesh, n_x)
        nz = np.argwhere(np.abs(est) > 0)
        if nz.size:
            r, c = nz[0]
            out[j] = lam[r, c] / est[r, c]
    return out
