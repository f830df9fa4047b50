"""Section 4 derivation: the unperturbed structure, the integrals against quadrature, the verifier's verdicts."""

import random

import mpmath
import pytest
import sympy as sp

from derive.melnikov import derive_section4, integral_forms, rederived
from derive.model import field
from derive.printed import by_id
from derive.symbols import F0, Omega, alpha, b1, b2, beta, f, gamma, lam, sfb, t, tau, y1, y1d, y2, y2d
from derive.verify import judge, mutate


@pytest.fixture(scope="module")
def d():
    return derive_section4()


@pytest.fixture(scope="module")
def red():
    return rederived()


def test_fixed_points_and_their_types_from_the_model_jacobian(d):
    # independent of the derivation: linearise the model's field with every perturbation off
    f1, f2 = (e.subs({alpha: 0, beta: 0, b1: 0, b2: 0, F0: 0}) for e in field(1))
    J = sp.Matrix([f1, f2]).jacobian([y1, y2])
    for lv in (-0.5, -1.875, -3):
        pts = [p.subs(lam, lv) for p in d.fixed_points]
        for x in pts:
            assert abs(float((f2.subs({lam: lv, y1: x, y2: 0})))) < 1e-14
        eo = [complex(e) for e in J.subs({lam: lv, y1: pts[0], y2: 0}).eigenvals()]
        assert all(abs(e.real) < 1e-14 and abs(abs(e.imag) - 1) < 1e-14 for e in eo)      # centre
        for x in pts[1:]:
            ev = sorted(float(e) for e in J.subs({lam: lv, y1: x, y2: 0}).eigenvals())
            assert ev[0] < 0 < ev[1]                                                   # saddle
        assert float(pts[1]) < 0 < float(pts[2])


def test_heteroclinic_orbit_residual_and_energy_at_random_points(d):
    o1, o2 = d.orbit
    r1 = sp.diff(o1, t) - o2
    r2 = sp.diff(o2, t) - (-o1 - lam * o1**3)
    energy = d.H.subs({y1: o1, y2: o2}) - (-1 / (4 * lam))
    rng = random.Random(4)
    with mpmath.workdps(30):
        for _ in range(20):
            pt = {lam: -mpmath.mpf(0.2 + 3 * rng.random()), t: mpmath.mpf(-8 + 16 * rng.random())}
            for r in (r1, r2, energy):
                assert abs(sp.N(r.subs(pt), 30)) < 1e-25
    # it connects the saddles
    assert sp.limit(o1.subs(lam, -2), t, sp.oo) == sp.sqrt(sp.Rational(1, 2))


@pytest.mark.parametrize("tv", ["0", "0.001", "0.2", "0.4", "1", "2.5", "7", "20", "60", "150"])
def test_D1_D2_closed_forms_against_quadrature_to_25_digits(d, tv, melnikov_quadrature):
    with mpmath.workdps(35):
        q1, q2 = melnikov_quadrature(tv)
        if tv == "0":   # the closed forms are ∞ − ∞ at τ = 0: the constant term of their series
            # (SymPy 1.14's limit() returns ±oo here, wrongly; the series is right)
            c1 = sp.series(d.D1_closed, tau, 0, 1).removeO()
            c2 = sp.series(d.D2_closed, tau, 0, 1).removeO()
        else:
            c1, c2 = d.D1_closed.subs(tau, sp.Rational(tv)), d.D2_closed.subs(tau, sp.Rational(tv))
        c1, c2 = mpmath.mpf(sp.N(c1, 35)), mpmath.mpf(sp.N(c2, 35))
        tol = mpmath.mpf(10) ** -25
        assert abs(c1 - q1) < tol * max(1, abs(q1))      # D1(0) = 0: absolute there
        assert abs(c2 - q2) < tol * abs(q2)              # D2 > 0 always: relative


def test_D1_D2_limits_at_zero_and_infinity(d):
    # D1(0) = 0 (odd integrand), D2(0) = ∫ sech⁴ = 4√2/3; τ → ∞: D1 → −∫ sech² = −2√2, D2 → 0
    assert sp.series(d.D1_closed, tau, 0, 1).removeO() == 0
    assert sp.simplify(sp.series(d.D2_closed, tau, 0, 1).removeO() - 4 * sp.sqrt(2) / 3) == 0
    assert sp.limit(d.D1_closed, tau, sp.oo) == -2 * sp.sqrt(2)
    assert sp.limit(d.D2_closed, tau, sp.oo) == 0


def test_sech_and_forcing_integrals_against_quadrature(d):
    with mpmath.workdps(35):
        tol = mpmath.mpf(10) ** -25
        assert abs(sp.N(d.sech4, 35) - mpmath.quad(lambda u: mpmath.sech(u) ** 4, [-mpmath.inf, mpmath.inf])) < tol
        assert abs(sp.N(d.sech8, 35) - mpmath.quad(lambda u: mpmath.sech(u) ** 8, [-mpmath.inf, mpmath.inf])) < tol
        k = sp.Symbol("k", positive=True)
        for kv in ("0.3", "1.1313708498984761", "4"):
            kk = mpmath.mpf(kv)
            # sech² u < 4e^{−92} beyond u = 46: a finite range, split at the zeros of cos(ku)
            pts = [mpmath.mpf(0)] + [(j + mpmath.mpf(1) / 2) * mpmath.pi / kk
                                      for j in range(int(46 * kk / mpmath.pi) + 1)] + [mpmath.mpf(46)]
            pts = sorted(p for p in set(pts) if p <= 46)
            num = 2 * mpmath.quad(lambda u: mpmath.sech(u) ** 2 * mpmath.cos(kk * u), pts)
            assert abs(mpmath.mpf(sp.N(d.forcing_integral.subs(k, sp.Float(kv, 35)), 35)) - num) < tol


def test_melnikov_function_terms_against_quadrature_along_the_closed_orbit(d):
    """M(t0) against direct 30-digit quadrature of y2·g2 along the orbit at a random point."""
    o1, o2 = d.orbit
    vals = {lam: sp.Rational(-15, 8), gamma: sp.Rational(-2, 3), f: sp.Rational(7, 10), b1: sp.Rational(3, 10),
            b2: sp.Rational(4, 5), alpha: sp.Rational(-1, 25), tau: sp.Rational(2, 5), Omega: sp.Rational(4, 5),
            sfb: -1}
    t0v = sp.Rational(13, 10)
    g2 = d.g[1]
    integrand = (o2 * g2.subs({y1: o1, y2: o2, y1d: o1.subs(t, t - tau), y2d: o2.subs(t, t - tau)})
                 .subs(t, t)).subs(sp.sin(Omega * t), sp.sin(Omega * (t + t0v)))
    fn = sp.lambdify(t, integrand.subs(vals), "mpmath")
    D1v, D2v = (e.subs(tau, vals[tau]) for e in (d.D1_closed, d.D2_closed))
    closed = d.M_upper.subs({sp.Symbol("D_1", real=True): D1v, sp.Symbol("D_2", real=True): D2v}).subs(vals)
    closed = closed.subs(sp.Symbol("t_0", real=True), t0v)
    with mpmath.workdps(30):
        num = mpmath.quad(fn, [-mpmath.inf, 0, 0.4, mpmath.inf])
        assert abs(num - mpmath.mpf(sp.N(closed, 30))) < 1e-20


def test_series_and_exp_forms_agree_with_hyperbolic_closed_form():
    forms = integral_forms()
    with mpmath.workdps(40):
        for ser, hyp, exp_form in zip(forms["series"], forms["sinh"], forms["closed"]):
            ser, hyp, exp_form = (sp.lambdify(tau, e, "mpmath") for e in (ser, hyp, exp_form))
            for tv in ("0.05", "0.9", "1.4", "2"):
                b = hyp(mpmath.mpf(tv))
                # 30 terms: the remainder ~ (τ/(√2π))^60 is below 1e-18 at τ = 2
                assert abs(ser(mpmath.mpf(tv)) - b) < 1e-17 * max(1, abs(b))
            for tv in ("0.05", "3", "30"):
                b = hyp(mpmath.mpf(tv))
                assert abs(exp_form(mpmath.mpf(tv)) - b) < 1e-30 * abs(b)


# ---------------------------------------------------------------- the verifier's verdicts

FAST_EXPECTED = {   # entry: (status, a word the verdict's note must contain to name the cause)
    "fixed_points": ("match", ""),
    "hamiltonian": ("match", ""),
    "hamiltonian_level": ("match", ""),
    "heteroclinic_orbit": ("differs", "swapped"),     # printed Y0 = (y2, y1)ᵀ: the labels swapped
    "melnikov_function": ("match", ""),
    "melnikov_B": ("differs", "csch"),                # the csch·sech factor of the residue is missing
    "melnikov_C": ("differs", ""),
    "melnikov_C_alt": ("differs", "λ > 0"),           # b1 sign: √(1/(2λ²)) read as 1/(√2λ)
    "table1": ("match", ""),
}


@pytest.mark.parametrize("key", sorted(FAST_EXPECTED))
def test_verify_statuses_and_causes_fast_entries(key, red):
    v = judge(by_id()[key], red[key])
    status, cause = FAST_EXPECTED[key]
    assert v.status == status, v.note
    assert cause in v.note


@pytest.mark.slow
@pytest.mark.parametrize("key,status", [("eq13", "differs"), ("eq14", "differs"), ("melnikov_D1", "match"),
                                        ("melnikov_D2", "match")])
def test_verify_statuses_slow_entries(key, status, red):
    # eq13/eq14 spend minutes in the verifier's simplify of the difference; D1/D2 in sympy's evalf of
    # the printed improper integrals
    v = judge(by_id()[key], red[key])
    assert v.status == status, v.note
    if key == "eq14":
        assert "b2" in v.note


def test_mutations_flip_to_differs(red):
    P = by_id()
    H = P["hamiltonian"]
    bad = mutate(H, y2**2 / 2 + y1**2 / 2 + lam * y1**4 / 2)
    assert judge(H, red["hamiltonian"]).status == "match"
    assert judge(bad, red["hamiltonian"]).status == "differs"
    T = P["table1"]
    rows = list(T.printed)
    rows[0] = sp.Tuple(0, sp.Float("0"), sp.Float("1.895"))   # D2(0) off by 0.01
    assert judge(mutate(T, sp.Tuple(*rows)), red["table1"]).status == "differs"
    B = P["melnikov_B"]
    x = sp.pi * Omega / (2 * sp.sqrt(2))
    fixed = B.printed * sp.csch(x) * sp.sech(x)
    assert judge(mutate(B, fixed), red["melnikov_B"]).status == "match"
