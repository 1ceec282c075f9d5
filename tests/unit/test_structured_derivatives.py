"""The NLP derivatives assembled from per-point pieces (ascentopt.optimal.derivatives) are the
exact derivatives CasADi's AD gives for the whole NLP graph.

No outside source: the reference is CasADi's own algorithmic differentiation of the same NLP
(jacobian / hessian of the Lagrangian), evaluated at the default initial guess with random
multipliers. Both are exact, so they agree to rounding (relative 1e-9 of the largest entry).
"""

import casadi as ca
import numpy as np
import pytest

import ascentopt
from ascentopt.optimal import solve as solve_module
from ascentopt.optimal.derivatives import structured_derivatives
from ascentopt.optimal.guess import default_guess, guess_to_vector
from ascentopt.optimal.nlp import build_nlp
from ascentopt.optimal.scaling import CanonicalUnits
from ascentopt.transcription import make_transcription

from ..conftest import PROBLEMS


def _nlp(name, transcription, sensitivities=False):
    problem = ascentopt.MissionProblem.from_toml(PROBLEMS / name)
    frame, launch_state = solve_module.launch_geometry(problem)
    dynamics = solve_module.make_dynamics(problem, frame)
    scheme = make_transcription(transcription, 3)
    meshes = solve_module.initial_meshes(problem, 4)
    nlp = build_nlp(problem, dynamics, scheme, meshes, CanonicalUnits.for_problem(problem), launch_state,
                    sensitivities=sensitivities)
    return problem, nlp, guess_to_vector(nlp, default_guess(problem, launch_state, frame))


def _dense(matrix):
    return np.asarray(ca.DM(matrix).full())


@pytest.mark.parametrize("name", ["delta_iii.toml", "thesis_300km.toml"])
@pytest.mark.parametrize("transcription", ["hermite-simpson", "radau"])
def test_structured_derivatives_equal_casadi_ad(name, transcription):
    _, nlp, w0 = _nlp(name, transcription)
    functions = structured_derivatives(nlp)
    assert functions is not None
    w = nlp.variables.vector
    f = nlp.objective
    g = ca.vertcat(*nlp.constraints.exprs)
    rng = np.random.default_rng(1)
    lam_g = rng.normal(size=g.numel())
    lam_f = 0.7
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", g.numel())
    reference = ca.Function("reference", [w, lf, lg],
                            [g, ca.jacobian(g, w), ca.gradient(f, w),
                             ca.hessian(lf * f + ca.dot(lg, g), w)[0]])
    g_ref, jac_ref, grad_ref, hess_ref = (_dense(v) for v in reference(w0, lam_f, lam_g))
    g_new, jac_new = (_dense(v) for v in functions["jac_g"](w0, []))
    _, grad_new = (_dense(v) for v in functions["grad_f"](w0, []))
    hess_new = _dense(functions["hess_lag"](w0, [], lam_f, lam_g))
    assert np.allclose(g_new, g_ref, rtol=0, atol=1e-12 * max(1.0, np.abs(g_ref).max()))
    assert np.abs(jac_new - jac_ref).max() <= 1e-9 * np.abs(jac_ref).max()
    assert np.abs(grad_new - grad_ref).max() <= 1e-9 * max(np.abs(grad_ref).max(), 1e-300)
    upper = np.triu(hess_ref)
    assert np.abs(hess_new - upper).max() <= 1e-9 * np.abs(upper).max()
    assert not np.tril(hess_new, -1).any()          # Ipopt reads the upper triangle


def test_sensitivity_parameters_keep_casadi_ad():
    """The scale factors multiply the point function's inputs and outputs; that NLP keeps
    CasADi's AD of the whole graph (structured_derivatives says so with None)."""
    _, nlp, _ = _nlp("thesis_300km.toml", "hermite-simpson", sensitivities=True)
    assert structured_derivatives(nlp) is None


def test_uncompiled_derivatives_equal_casadi_ad(monkeypatch):
    """With ASCENTOPT_COMPILE=0 the per-point functions run in CasADi's SX virtual machine:
    the same exact derivatives (the comparison above, on the thesis vehicle)."""
    monkeypatch.setenv("ASCENTOPT_COMPILE", "0")
    test_structured_derivatives_equal_casadi_ad("thesis_300km.toml", "hermite-simpson")


def test_compiled_libraries_are_cached(monkeypatch, tmp_path):
    """A library is compiled once per key and loaded from the cache afterwards, without building
    the functions again; without a compiler the functions run uncompiled (with a warning), never
    an error."""
    from ascentopt.optimal import compiled as compiled_module
    if compiled_module._compiler() is None:
        pytest.skip("no C compiler on this machine")
    monkeypatch.setenv("ASCENTOPT_CACHE", str(tmp_path))
    x = ca.SX.sym("x", 2)
    builds = []

    def build(name="cached_square"):
        builds.append(name)
        return [ca.Function(name, [x], [x * x])]
    first = compiled_module.compiled("test key", ["cached_square"], build)
    assert builds == ["cached_square"] and len(list(tmp_path.glob("point_*.so"))) == 1
    assert first[0].class_name() == "External" and float(first[0](ca.DM([3.0, 0.0]))[0]) == 9.0
    again = compiled_module.compiled("test key", ["cached_square"], build)
    assert builds == ["cached_square"]                       # loaded, not built
    assert float(again[0](ca.DM([4.0, 0.0]))[0]) == 16.0

    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    monkeypatch.setattr(compiled_module, "_warned", set())
    with pytest.warns(RuntimeWarning, match="uncompiled"):
        plain = compiled_module.compiled("other key", ["other_square"], lambda: build("other_square"))
    assert plain[0].class_name() == "SXFunction" and float(plain[0](ca.DM([3.0, 0.0]))[0]) == 9.0
