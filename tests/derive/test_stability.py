"""Section 3 derivation: Eqs. (9)-(12) from the model, and how the verifier judges them."""

import random

import mpmath
import numpy as np
import pytest
import sympy as sp

from derive.model import derive_section2
from derive.printed import by_id
from derive.stability import characteristic, derive_section3, rederived
from derive.symbols import Delta, Delta1, Delta2, alpha, b1, b2, mu, s, sfb, t, tau
from derive.verify import judge, mutate
from generated import model as gm


def test_characteristic_equation_from_the_scalar_equation():
    """y = ε e^{μt} in the printed second-order Eq. (5) (not the state space) gives the same p(μ)."""
    d2 = derive_section2()
    y = sp.Function("y")
    e = sp.Symbol("e")
    trial = e * sp.exp(mu * t)
    eq5 = d2.eq5.subs(sp.Symbol("F_0"), 0)
    lin = eq5.subs(y(t - tau), trial.subs(t, t - tau)).subs(y(t), trial).doit()
    lin = sp.diff(lin, e).subs(e, 0)           # first order in the amplitude
    p = sp.simplify(lin / sp.exp(mu * t))
    assert sp.simplify(sp.expand(p - characteristic())) == 0


def test_static_and_hopf_boundaries_are_roots():
    d = derive_section3()
    p = characteristic()
    assert sp.simplify(p.subs({mu: 0, b1: d.eq10.rhs}).subs(sfb, 1)) == 0
    assert sp.simplify(p.subs({mu: 0, b1: d.eq10.rhs}).subs(sfb, -1)) == 0
    on_curve = p.subs(mu, sp.I * s).subs({b1: d.hopf[0], b2: d.hopf[1]})
    rng = random.Random(3)
    for _ in range(6):
        pt = {s: sp.Rational(rng.uniform(0.1, 4)), tau: sp.Rational(rng.uniform(0, 5)),
              alpha: sp.Rational(rng.uniform(-1, 1)), sfb: rng.choice((1, -1))}
        assert abs(complex(on_curve.subs(pt).evalf(30))) < 1e-20


def test_regular_hopf_curve_limit_at_zero_frequency():
    """The sinc form equals the Cramer form, and at s → 0 the curve meets the static line."""
    d = derive_section3()
    b2_cramer = d.hopf[1]
    assert sp.simplify(sp.limit(b2_cramer, s, 0) - sfb * (tau + alpha)) == 0
    assert sp.simplify(d.hopf_regular[1].subs(s, 0) - sfb * (tau + alpha)) == 0
    assert sp.simplify(d.hopf[0].subs(s, 0) - d.eq10.rhs) == 0


def test_cramer_determinant_is_minus_s():
    d = derive_section3()
    assert sp.simplify(d.dets[Delta] + s) == 0


# ------------------------------------------------------------------ the verifier's verdicts, each established
# independently: the truth is computed from the simulated model (generated.model.rhs, emitted from Section 2)
# with numpy, never from derive.stability, and both the printed and the re-derived forms are held against it.

_PROBE = {"t": 0.37, "lam": -0.7, "beta": 0.4, "F0": 0.0, "Omega": 0.8, "feedback_sign": 1}


def _linear_dde(alpha_, b1_, b2_, h=1e-6):
    """(A0, A1) of the linearised field, ẏ = A0 y(t) + A1 y(t − τ), by central differences at y = 0.

    The field is linear plus cubic in the states, so the difference quotient is off by O(h²) = 1e-12.
    """
    par = dict(_PROBE, alpha=alpha_, b1=b1_, b2=b2_)
    cols = []
    for k in range(4):
        e = np.zeros(4)
        e[k] = h
        cols.append((np.array(gm.rhs(*e, **par)) - np.array(gm.rhs(*(-e), **par))) / (2 * h))
    J = np.array(cols).T
    return J[:, :2], J[:, 2:]


def _dde_residual(mu_, v, alpha_, b1_, b2_, tau_):
    """|ẏ − A0 y(t) − A1 y(t − τ)| for y = v e^{μt} at t = 0: zero iff v e^{μt} solves the linear DDE."""
    A0, A1 = _linear_dde(alpha_, b1_, b2_)
    v = np.asarray(v, dtype=complex)
    return np.linalg.norm(mu_ * v - A0 @ v - A1 @ v * np.exp(-mu_ * tau_))


def _chi(mu_, alpha_, b1_, b2_, tau_):
    """det(μI − A0 − A1 e^{−μτ}): y = v e^{μt} solves the linearised DDE for some v ≠ 0 iff it vanishes."""
    A0, A1 = _linear_dde(alpha_, b1_, b2_)
    return np.linalg.det(mu_ * np.eye(2) - A0 - A1 * np.exp(-mu_ * tau_))


def _crossing_gains(s_, alpha_, tau_):
    """The gains (b1, b2) for which μ = i s is a root of χ.

    The gains enter the field linearly, so χ(i s) is affine in (b1, b2): three evaluations give the
    two real linear equations, solved with numpy.
    """
    c0 = _chi(1j * s_, alpha_, 0.0, 0.0, tau_)
    c1 = _chi(1j * s_, alpha_, 1.0, 0.0, tau_) - c0
    c2 = _chi(1j * s_, alpha_, 0.0, 1.0, tau_) - c0
    return np.linalg.solve([[c1.real, c2.real], [c1.imag, c2.imag]], [-c0.real, -c0.imag])


def _residual_fn(eq, variables, sign=1):
    """lhs − rhs of a printed or re-derived equation as a numpy function of ``variables`` (sfb = sign)."""
    return sp.lambdify(variables, (eq.lhs - eq.rhs).subs(sfb, sign), "numpy")


_POINTS3 = [  # (α, b1, b2, τ), with complex probes μ; τ = 0 and negative damping included
    (0.3, 0.7, -0.4, 1.3), (-0.2, -1.1, 0.6, 0.25), (0.8, 0.2, 1.4, 0.0), (0.05, 1.6, -0.9, 3.1)]


def test_eq9_is_the_characteristic_function_of_the_simulated_field():
    """Printed and re-derived Eq. (9) equal det(μI − A0 − A1 e^{−μτ}) of the field's linearisation at every
    μ, and a root of the printed equation gives an exponential solution of the linearised DDE."""
    rng = np.random.default_rng(9)
    printed = _residual_fn(by_id()["eq9"].printed, (mu, alpha, b1, b2, tau))
    red = _residual_fn(rederived()["eq9"].expr, (mu, alpha, b1, b2, tau))
    for pars in _POINTS3:
        for _ in range(3):
            m = complex(rng.normal(0, 1.5), rng.normal(0, 1.5))
            truth = _chi(m, *pars)
            # both sides of Eq. (9) are monic in μ², so the factor relating them to χ is 1
            assert abs(printed(m, *pars) - truth) < 1e-8 * max(1, abs(truth))
            assert abs(red(m, *pars) - truth) < 1e-8 * max(1, abs(truth))
        f = sp.lambdify(mu, (by_id()["eq9"].printed.lhs - by_id()["eq9"].printed.rhs).subs(
            dict(zip((alpha, b1, b2, tau), pars))), "mpmath")
        root = complex(mpmath.findroot(f, mpmath.mpc(-0.1, 1.0)))
        assert _dde_residual(root, (1, root), *pars) < 1e-9          # y1 = e^{μt}, y2 = ẏ1
        assert _dde_residual(root + 0.05, (1, root + 0.05), *pars) > 1e-3
    v = judge(by_id()["eq9"], rederived()["eq9"])
    assert v.status == "match", v.note


def test_eq9_literal_exponent_has_roots_that_are_not_roots_of_the_dde():
    """With the time t in the exponent (the literal extraction) the "roots" move with t and are not
    exponential solutions; the literal form is χ with τ replaced by t, which is the cause the verifier names."""
    entry = by_id()["eq9_literal"]
    lit = _residual_fn(entry.printed, (mu, alpha, b1, b2, tau, t))
    red = _residual_fn(rederived()["eq9_literal"].expr, (mu, alpha, b1, b2, tau))
    rng = np.random.default_rng(10)
    for al, g1, g2, tv in _POINTS3:
        for tt in (0.7, 2.0):
            m = complex(rng.normal(), rng.normal())
            swapped, truth = _chi(m, al, g1, g2, tt), _chi(m, al, g1, g2, tv)
            assert abs(lit(m, al, g1, g2, tv, tt) - swapped) < 1e-8 * max(1, abs(swapped))
            assert abs(red(m, al, g1, g2, tv) - truth) < 1e-8 * max(1, abs(truth))
        roots = []
        for tt in (0.7, 2.0):
            f = sp.lambdify(mu, (entry.printed.lhs - entry.printed.rhs).subs(
                {alpha: al, b1: g1, b2: g2, tau: tv, t: tt}), "mpmath")
            roots.append(complex(mpmath.findroot(f, mpmath.mpc(-0.1, 1.0))))
        assert abs(roots[0] - roots[1]) > 1e-3                          # a rate that depends on the time
        for root in roots:                                              # τ is never 0.7 or 2 here
            assert _dde_residual(root, (1, root), al, g1, g2, tv) > 1e-3
    v = judge(entry, rederived()["eq9_literal"])
    assert v.status == "differs", v.note
    assert "time t" in v.note


def test_eq10_is_where_zero_is_a_root():
    """χ(0) is affine in b1 and vanishes at b1 = 1 whatever b2, α, τ: the printed and re-derived boundary."""
    on_line = []
    for eq in (by_id()["eq10"].printed, rederived()["eq10"].expr):
        sol = sp.solve((eq.lhs - eq.rhs).subs(sfb, 1), b1)
        assert len(sol) == 1
        on_line.append(float(sol[0]))
    for al, _, g2, tv in _POINTS3:
        c0, c1 = _chi(0.0, al, 0.0, g2, tv), _chi(0.0, al, 1.0, g2, tv)
        root = -c0.real / (c1.real - c0.real)
        assert all(abs(b - root) < 1e-8 for b in on_line)
        assert abs(_chi(0.0, al, root, g2, tv)) < 1e-8 and abs(_chi(0.0, al, root + 0.1, g2, tv)) > 0.05
    v = judge(by_id()["eq10"], rederived()["eq10"])
    assert v.status == "match", v.note


_CROSSINGS = [(0.4, 0.3, 1.3), (1.7, -0.2, 0.25), (0.9, 0.8, 2.2), (2.6, 0.05, 0.6)]   # (s, α, τ)


def test_eq11_holds_exactly_on_the_gains_of_a_crossing():
    """At the gains where μ = i s is a root of χ both printed equations hold; off them they do not. The
    system has a unique solution (its determinant is −s), so it is the crossing condition."""
    entry = by_id()["eq11"]
    printed = [_residual_fn(e, (b1, b2, s, alpha, tau)) for e in entry.printed]
    red = [_residual_fn(e, (b1, b2, s, alpha, tau)) for e in rederived()["eq11"].expr]
    for sv, al, tv in _CROSSINGS:
        g1, g2 = _crossing_gains(sv, al, tv)
        assert abs(_chi(1j * sv, al, g1, g2, tv)) < 1e-9
        for fn in printed + red:
            assert abs(fn(g1, g2, sv, al, tv)) < 1e-9
        assert max(abs(fn(g1 + 0.1, g2, sv, al, tv)) for fn in printed) > 1e-3
    v = judge(entry, rederived()["eq11"])
    assert v.status == "match", v.note


def test_eq12_gives_the_gains_of_a_crossing():
    """The printed Cramer formulas (determinants expanded as printed) give the gains at which μ = i s is a
    root of the field's characteristic function, and so do the re-derived ones."""
    entry = by_id()["eq12"]
    printed = [sp.lambdify((s, alpha, tau), e.rhs.subs(entry.where)) for e in entry.printed]
    red = [sp.lambdify((s, alpha, tau), e.rhs.subs(sfb, 1)) for e in rederived()["eq12"].expr]
    for sv, al, tv in _CROSSINGS:
        truth = _crossing_gains(sv, al, tv)
        assert np.allclose([fn(sv, al, tv) for fn in printed], truth, rtol=1e-9, atol=1e-9)
        assert np.allclose([fn(sv, al, tv) for fn in red], truth, rtol=1e-9, atol=1e-9)
    v = judge(entry, rederived()["eq12"])
    assert v.status == "match", v.note


@pytest.mark.parametrize("entry_id, mutated", [
    # exponent of the wrong sign
    ("eq9", lambda: sp.Eq(mu**2 + alpha * mu + 1, (b1 + b2 * mu) * sp.exp(mu * tau))),
    # damping sign flipped
    ("eq9", lambda: sp.Eq(mu**2 - alpha * mu + 1, (b1 + b2 * mu) * sp.exp(-mu * tau))),
    # real-part equation with +s^2
    ("eq11", lambda: (sp.Eq(-b1 * sp.sin(s * tau) + b2 * s * sp.cos(s * tau), alpha * s),
                      sp.Eq(b1 * sp.cos(s * tau) + b2 * s * sp.sin(s * tau), s**2 + 1))),
    # Delta2 over -Delta
    ("eq12", lambda: (sp.Eq(b1, Delta1 / Delta), sp.Eq(b2, -Delta2 / Delta))),
])
def test_mutated_printed_forms_differ(entry_id, mutated):
    entry = by_id()[entry_id]
    red = rederived()[entry_id]
    assert judge(entry, red).status == "match"
    assert judge(mutate(entry, mutated()), red).status == "differs"


def test_opposite_feedback_sign_is_named():
    """b1 = −1 is the static boundary of U = −(b1 y(t−τ) + b2 ẏ(t−τ)); the verifier says so."""
    entry = mutate(by_id()["eq10"], sp.Eq(b1, -1))
    v = judge(entry, rederived()["eq10"])
    assert v.status == "differs"
    assert "opposite feedback sign" in v.note
