"""generated/stability.py against lambdify of the live Section 3 expressions."""

import numpy as np
import pytest
import sympy as sp

from derive.model import field
from derive.stability import characteristic, derive_section3
from derive.symbols import alpha, b1, b2, mu, s, sfb, tau, y1, y1d, y2, y2d
from generated import stability as gen

RNG = np.random.default_rng(20110)
N = 200


def _points():
    mu_v = RNG.uniform(-3, 3, N) + 1j * RNG.uniform(-6, 6, N)
    return dict(mu=mu_v, b1=RNG.uniform(-5, 5, N), b2=RNG.uniform(-5, 5, N), tau=RNG.uniform(0, 5, N),
                alpha=RNG.uniform(-1, 1, N), sfb=RNG.choice([-1.0, 1.0], N))


def _lam(expr):
    return sp.lambdify((mu, b1, b2, tau, alpha, sfb), expr, modules="numpy")


def _close(a, b, rel=1e-12):
    a, b = np.broadcast_arrays(np.asarray(a, dtype=complex), np.asarray(b, dtype=complex))
    return np.all(np.abs(a - b) <= rel * np.maximum(1.0, np.abs(b)))


def test_quasi_polynomial_and_derivatives():
    p = characteristic()
    P = _points()
    args = (P["mu"], P["b1"], P["b2"], P["tau"], P["alpha"], P["sfb"])
    assert _close(gen.quasi_polynomial(*args), _lam(p)(*args))
    assert _close(gen.quasi_polynomial_dmu(*args), _lam(sp.diff(p, mu))(*args))
    g1, g2 = gen.quasi_polynomial_gain_gradient(*args)
    assert _close(g1, _lam(sp.diff(p, b1))(*args))
    assert _close(g2, _lam(sp.diff(p, b2))(*args))


def test_derivative_against_finite_differences():
    """dp/dmu by a central complex difference (the function is analytic)."""
    P = _points()
    rest = (P["b1"], P["b2"], P["tau"], P["alpha"], P["sfb"])
    h = 1e-6
    fd = (gen.quasi_polynomial(P["mu"] + h, *rest) - gen.quasi_polynomial(P["mu"] - h, *rest)) / (2 * h)
    fd_i = (gen.quasi_polynomial(P["mu"] + 1j * h, *rest) - gen.quasi_polynomial(P["mu"] - 1j * h, *rest)) / (2j * h)
    exact = gen.quasi_polynomial_dmu(P["mu"], *rest)
    # central differences: error ~ h^2 |p'''| + eps |p| / h, a few 1e-8 relative here
    assert _close(fd, exact, rel=1e-6) and _close(fd_i, exact, rel=1e-6)


def test_quadratic_coefficients_are_tau_zero():
    P = _points()
    c2, c1, c0 = gen.quadratic_coefficients_no_delay(P["alpha"], P["b1"], P["b2"], P["sfb"])
    quad = c2 * P["mu"] ** 2 + c1 * P["mu"] + c0
    assert _close(quad, _lam(characteristic().subs(tau, 0))(P["mu"], P["b1"], P["b2"], 0.0, P["alpha"], P["sfb"]))


def test_linearised_matrices_are_the_model_jacobians():
    f = sp.Matrix(field(feedback_sign=sfb)).subs(sp.Symbol("F_0"), 0)
    origin = {y1: 0, y2: 0, y1d: 0, y2d: 0}
    J0 = f.jacobian((y1, y2)).subs(origin)
    J1 = f.jacobian((y1d, y2d)).subs(origin)
    P = _points()
    got = gen.linearised_matrices(P["alpha"], P["b1"], P["b2"], P["sfb"])
    for k, expr in enumerate(list(J0) + list(J1)):
        want = sp.lambdify((alpha, b1, b2, sfb), expr)(P["alpha"], P["b1"], P["b2"], P["sfb"])
        assert _close(got[k], want)


def test_hopf_curve_against_cramer_form():
    """The emitted sinc form against the live Cramer solution b = Δ_i/Δ (s ≠ 0)."""
    d = derive_section3()
    sv = RNG.uniform(1e-3, 6, N)
    tv, av, sg = RNG.uniform(0, 5, N), RNG.uniform(-1, 1, N), RNG.choice([-1.0, 1.0], N)
    got = gen.hopf_curve(sv, tv, av, sg)
    for k in range(2):
        want = sp.lambdify((s, tau, alpha, sfb), d.hopf[k])(sv, tv, av, sg)
        assert _close(got[k], want)


def test_hopf_curve_regular_at_zero_frequency():
    d = derive_section3()
    tv, av = 0.7, -0.04
    b1v, b2v = gen.hopf_curve(np.array([0.0]), tv, av, 1.0)
    limit = [float(sp.limit(e.subs({tau: tv, alpha: av, sfb: 1}), s, 0)) for e in d.hopf]
    assert np.allclose([b1v[0], b2v[0]], limit, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_static_boundary(sign):
    d = derive_section3()
    assert float(gen.static_boundary(0.3, sign)) == float(d.eq10.rhs.subs(sfb, sign))
