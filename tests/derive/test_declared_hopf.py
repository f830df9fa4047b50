"""derive/declared_hopf.py: the Hopf normal form of any declared model, against independent results."""

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from derive import declaration, declared_hopf
from derive.hopf import _is_zero, _re_im, derive_hopf, w
from derive.symbols import b1, b2, beta, lam, sfb, tau


@pytest.fixture(scope="module")
def planar():
    """Every quadratic and cubic smooth term, with linear damping (a model of 10 terms)."""
    terms = {"a2": "y^2", "q11": "y*v", "q02": "v^2", "a3": "y^3", "e21": "y^2*v", "e12": "y*v^2", "e03": "v^3",
             "alpha": "v"}
    decl = declaration.user_declaration("every smooth term", terms)
    return decl, terms, declared_hopf.derive_declared_hopf(decl)


def test_for_the_papers_model_it_is_derive_hopfs_c_and_d():
    """Eq. (5)'s cubic terms only: G = 3(λ + iβω³) and c + i d is derive/hopf.py's, exactly (rational points)."""
    h = declared_hopf.derive_declared_hopf(declaration.PAPER)
    ref = derive_hopf()
    assert sp.expand(h.G - 3 * (lam + sp.I * beta * w**3)) == 0
    assert sp.expand(h.dp - ref.dp) == 0 and h.K == 0 and h.kappa == 0
    re_, im_ = _re_im(h.cubic)
    assert _is_zero(re_ - ref.c) and _is_zero(im_ - ref.d)
    assert not _is_zero(re_ - ref.c + lam / 100)         # the comparison can fail


def test_without_delay_c_is_the_planar_hopf_coefficient_of_guckenheimer_holmes(planar):
    """y'' + y + N(y, v) = 0 at α = 0 is Ẋ = −Y, Ẏ = X + N(X, −Y) with X = y, Y = −v, whose first Lyapunov
    coefficient (Guckenheimer & Holmes 1983, Sect. 3.4, with f = 0, ω = 1) is
    a = (g_XXY + g_YYY)/16 − g_XY (g_XX + g_YY)/16; the radius in (X, Y) is y's amplitude, so c = a."""
    decl, terms, h = planar
    coef = {c.name: c.symbol for c in decl.term_coefficients}
    X, Y = sp.symbols("X Y", real=True)
    g = sum(coef[k] * declaration.parse_monomial(m).expr(X, -Y) for k, m in terms.items() if k != "alpha")

    def at0(*v):
        return sp.diff(g, *v).subs({X: 0, Y: 0})

    a = (at0(X, X, Y) + at0(Y, Y, Y)) / 16 - at0(X, Y) * (at0(X, X) + at0(Y, Y)) / 16
    at = {b1: 0, b2: 0, coef["alpha"]: 0, w: 1}
    cid = sp.expand(sp.expand_complex(h.cubic.subs(at)))
    assert sp.simplify(sp.re(cid) - a) == 0
    assert a.has(coef["q11"]) and a.has(coef["a2"])              # the quadratic terms are in it


def test_without_delay_d_is_the_lindstedt_backbone_of_the_asymmetric_spring(planar):
    """y'' + y + a2 y² + a3 y³ = 0: ω = 1 + (3a3/8 − 5a2²/12) r² (Lindstedt–Poincaré, the backbone tests/qcar/test_models.py
    checks by simulation),
    so d = 3a3/8 − 5a2²/12 and c = 0 (a conservative oscillator)."""
    decl, _, h = planar
    coef = {c.name: c.symbol for c in decl.term_coefficients}
    at = {b1: 0, b2: 0, w: 1, **{coef[k]: 0 for k in ("alpha", "q11", "q02", "e21", "e12", "e03")}}
    cid = sp.expand(sp.expand_complex(h.cubic.subs(at)))
    a2, a3 = coef["a2"], coef["a3"]
    assert sp.simplify(sp.im(cid) - (sp.Rational(3, 8) * a3 - sp.Rational(5, 12) * a2**2)) == 0
    assert sp.simplify(sp.re(cid)) == 0


def test_the_non_smooth_coefficient_is_the_quadrature_of_the_first_harmonic():
    """κ + iκ_d = −2K/p′(iω), K = (1/2π)∫ n(cos θ, −ω sin θ) e^{−iθ} dθ by scipy's quadrature (not SymPy's
    quadrant integrals), at a point with delay; and without feedback c v|v| is the equivalent damping −4c/(3π)."""
    decl = declaration.user_declaration("rough", {"k": "y*|y|", "c": "v*|v|", "alpha": "v", "a3": "y^3"})
    h = declared_hopf.derive_declared_hopf(decl)
    coef = {cf.name: cf.symbol for cf in decl.term_coefficients}
    vals = {"k": 0.3, "c": 0.7, "alpha": 0.02, "a3": 0.1}
    om, tv, g1, g2, sign = 1.3, 0.8, 0.4, -0.2, -1
    n = lambda y, v: vals["k"] * y * abs(y) + vals["c"] * v * abs(v)          # noqa: E731
    K = complex(quad(lambda t: n(math.cos(t), -om * math.sin(t)) * math.cos(t), 0, 2 * math.pi, limit=200)[0],
                quad(lambda t: -n(math.cos(t), -om * math.sin(t)) * math.sin(t), 0, 2 * math.pi, limit=200)[0])
    K /= 2 * math.pi
    mu = 1j * om
    dp = 2 * mu + vals["alpha"] - sign * g2 * np.exp(-mu * tv) + sign * tv * (g1 + g2 * mu) * np.exp(-mu * tv)
    at = {w: om, tau: tv, b1: g1, b2: g2, sfb: sign, **{coef[k]: v for k, v in vals.items()}}
    assert complex(h.kappa.subs(at).evalf()) == pytest.approx(-2 * K / dp, rel=1e-9)
    free = {w: 1, tau: 0, b1: 0, b2: 0, coef["alpha"]: 0, coef["k"]: 0}
    assert sp.simplify(h.kappa.subs(free) + 4 * coef["c"] / (3 * sp.pi)) == 0


def test_the_identity_test_can_fail():
    """_vanishes, which every identity of the derivation with delays rests on, says no to a nonzero expression."""
    z = sp.exp(sp.I * w * tau)
    assert declared_hopf._vanishes(z * sp.conjugate(z) - 1)
    assert not declared_hopf._vanishes(z - sp.conjugate(z))
    assert not declared_hopf._vanishes(b1 * z**2 + sp.Rational(1, 10**12))
