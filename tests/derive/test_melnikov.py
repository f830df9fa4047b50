"""Section 4 derivation: the unperturbed structure, the integrals against quadrature, the verifier's verdicts."""

import random

import mpmath
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq, minimize_scalar

from derive.melnikov import derive_section4, integral_forms, rederived
from derive.model import field
from derive.printed import by_id
from derive.symbols import D1, D2, F0, Omega, alpha, b1, b2, beta, f, gamma, lam, sfb, t, t0, tau, y1, y1d, y2, y2d
from derive.verify import judge, mutate
from generated import model as gm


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


# ---------------------------------------------------------------- the verifier's verdicts, each established
# independently: the truth comes from the simulated model (generated.model.rhs) by finite differences and
# scipy quadrature along the heteroclinic orbit, never from derive.melnikov; the printed and the re-derived
# forms are both held against it at the point below (λ < 0: saddles; τ = 0.4, Ω = 0.8 as in Fig. 5).

PT4 = {lam: -1.875, gamma: 0.4, alpha: 0.5, f: 0.7, b1: 0.3, b2: 0.8, tau: 0.4, Omega: 0.8, t0: 1.3}
SADDLE = (-1 / PT4[lam]) ** 0.5
_OFF = {"alpha": 0.0, "beta": 0.0, "b1": 0.0, "b2": 0.0, "F0": 0.0}


def _field(y1_, y2_, y1q=0.0, y2q=0.0, t_=0.0, pt=PT4, **perturbation):
    """The model's field at a state; every perturbation off unless given (in the ε = α form: β = αγ,
    F0 = αf, the feedback b1, b2 as they stand)."""
    par = {"lam": pt[lam], "Omega": pt[Omega], "feedback_sign": 1, **_OFF, **perturbation}
    return np.array(gm.rhs(y1_, y2_, y1q, y2q, t_, **par), dtype=float)


def _g(y1_, y2_, y1q, y2q, t_, pt=PT4, forcing=True, feedback=True):
    """The perturbation g = (field − field at ε = 0)/α of the ε-form, Eqs. (6)-(7)."""
    a = pt[alpha]
    full = _field(y1_, y2_, y1q, y2q, t_, pt, alpha=a, beta=a * pt[gamma], F0=a * pt[f] if forcing else 0.0,
                  b1=pt[b1] if feedback else 0.0, b2=pt[b2] if feedback else 0.0)
    return (full - _field(y1_, y2_, pt=pt)) / a


def _orbit(t_, sign=1):
    """The heteroclinic orbit from (−a, 0) to (a, 0) (sign = −1: the lower one, back), y1 = a tanh(t/√2),
    y2 = ẏ1; written here and shown to be one in test_heteroclinic_orbit_labels_as_printed_are_swapped."""
    h = 2**-0.5
    return sign * SADDLE * np.tanh(h * t_), sign * SADDLE * h / np.cosh(h * t_) ** 2


def _along(fn, pt=PT4):
    """∫ fn(t) dt over the real line: the integrands decay like e^{−√2|t|}, so ±60 is the line to double
    precision; split at the bumps at 0 and τ."""
    pts = sorted({-60.0, 0.0, float(pt[tau]), 60.0})
    return sum(quad(fn, lo, hi, limit=400, epsabs=1e-14, epsrel=1e-13)[0] for lo, hi in zip(pts, pts[1:]))


def _melnikov(t0_, sign=1, pt=PT4, **which):
    """M(t0) = ∫ f0(q(t)) ∧ g(q(t), q(t − τ), t + t0) dt along the orbit q, by quadrature."""
    def wedge(t_):
        q, qd = _orbit(t_, sign), _orbit(t_ - pt[tau], sign)
        f0 = _field(*q, pt=pt)
        g = _g(*q, *qd, t_ + t0_, pt, **which)
        return f0[0] * g[1] - f0[1] * g[0]
    return _along(wedge, pt)


def _num4(expr, extra=None, sign=1):
    """A printed or re-derived Section 4 expression at PT4 (and ``extra``), feedback sign ``sign``."""
    e = sp.sympify(expr).subs(sfb, sign).subs({**PT4, **(extra or {})})
    assert not e.free_symbols, e.free_symbols
    return float(sp.N(e, 20))


def test_fixed_points_are_the_zeros_of_the_unperturbed_field(red):
    """The zeros of the ε = 0 field on y2 = 0 (a cubic in y1, its coefficients fitted from four values,
    roots by numpy) are the printed O, A, B and the re-derived ones."""
    for lv in (-0.5, -1.875, -3.0):
        pt = {**PT4, lam: lv}
        ys = np.array([-1.0, 0.0, 0.5, 2.0])
        coeffs = np.linalg.solve(np.vander(ys, 4), [_field(y, 0.0, pt=pt)[1] for y in ys])
        roots = np.sort(np.roots(coeffs).real)
        for form in (by_id()["fixed_points"].printed, red["fixed_points"].expr):
            got = np.sort([_num4(e, {lam: lv}) for e in form])
            assert np.allclose(got, roots, atol=1e-12)
    v = judge(by_id()["fixed_points"], red["fixed_points"])
    assert v.status == "match", v.note


def _potential(y):
    """V(y1) = −∫_0^{y1} ẏ2(s, 0) ds of the ε = 0 field by quadrature: H = y2²/2 + V(y1) as ÿ = −V′(y)."""
    return -quad(lambda s_: _field(s_, 0.0)[1], 0.0, y, epsabs=1e-14, epsrel=1e-12)[0]


def test_hamiltonian_is_the_energy_of_the_unperturbed_field(red):
    """The printed and re-derived H satisfy Hamilton's equations for the ε = 0 field (central differences),
    are 0 at the origin, equal y2²/2 + V(y1) with V by quadrature, and stay constant along a trajectory
    integrated with solve_ivp."""
    rng = np.random.default_rng(4)
    forms = [sp.lambdify((y1, y2), e.subs(lam, PT4[lam])) for e in (by_id()["hamiltonian"].printed,
                                                                     red["hamiltonian"].expr)]
    traj = solve_ivp(lambda t_, z: _field(*z), (0, 12), (0.3, 0.2), rtol=1e-12, atol=1e-14, dense_output=True)
    for H in forms:
        assert H(0.0, 0.0) == 0
        for _ in range(5):
            p, q = rng.uniform(-0.8, 0.8, 2)
            h = 1e-5
            dH1 = (H(p + h, q) - H(p - h, q)) / (2 * h)
            dH2 = (H(p, q + h) - H(p, q - h)) / (2 * h)
            fp = _field(p, q)
            assert abs(dH2 - fp[0]) < 1e-8 and abs(-dH1 - fp[1]) < 1e-8
            assert abs(H(p, q) - (q**2 / 2 + _potential(p))) < 1e-12
        energies = [H(*traj.sol(tt)) for tt in np.linspace(0, 12, 25)]
        assert max(energies) - min(energies) < 1e-9
    v = judge(by_id()["hamiltonian"], red["hamiltonian"])
    assert v.status == "match", v.note


def test_hamiltonian_level_is_the_energy_at_the_saddles(red):
    """The energy of the saddles (±a, 0), a the zero of the field found by brentq, is V(a) by quadrature."""
    for lv in (-0.5, -1.875, -3.0):
        pt = {**PT4, lam: lv}
        a = brentq(lambda y: _field(y, 0.0, pt=pt)[1], 0.1, 10.0, xtol=1e-15)
        level = -quad(lambda s_: _field(s_, 0.0, pt=pt)[1], 0.0, a, epsabs=1e-14, epsrel=1e-12)[0]
        for e in (by_id()["hamiltonian_level"].printed, red["hamiltonian_level"].expr):
            assert abs(_num4(e, {lam: lv}) - level) < 1e-12
    v = judge(by_id()["hamiltonian_level"], red["hamiltonian_level"])
    assert v.status == "match", v.note


def _ode_defect(y1fn, y2fn, ts, h=1e-5):
    """max |ẏ − field(y)| over ``ts``, ẏ of the candidate components by central differences (error ~h²)."""
    out = 0.0
    for tt in ts:
        d1, d2 = ((float(fn(tt + h)) - float(fn(tt - h))) / (2 * h) for fn in (y1fn, y2fn))
        fv = _field(float(y1fn(tt)), float(y2fn(tt)))
        out = max(out, abs(d1 - fv[0]), abs(d2 - fv[1]))
    return out


def test_heteroclinic_orbit_labels_as_printed_are_swapped(red):
    """The orbit solves the ε = 0 field, lies on the saddles' energy level and runs from (−a, 0) to (a, 0)
    when the tanh component is y1 (as re-derived, and as _orbit has it); with the labels as printed
    (tanh = y2, sech² = y1) it solves nothing, and with the two labels exchanged it is the orbit: the cause
    the verifier names."""
    ts = np.linspace(-6, 6, 13)
    level = _potential(SADDLE)
    assert _ode_defect(lambda s_: _orbit(s_)[0], lambda s_: _orbit(s_)[1], ts) < 1e-8
    for tt in ts:
        q = _orbit(tt)
        assert abs(q[1] ** 2 / 2 + _potential(q[0]) - level) < 1e-12
    assert np.allclose(_orbit(-40.0), (-SADDLE, 0), atol=1e-12) and np.allclose(_orbit(40.0), (SADDLE, 0), atol=1e-12)

    def components(form):
        return {c.lhs: sp.lambdify(t, c.rhs.subs(lam, PT4[lam]), "mpmath") for c in form}
    printed = components(by_id()["heteroclinic_orbit"].printed)
    rederived_ = components(red["heteroclinic_orbit"].expr)
    assert _ode_defect(rederived_[y1], rederived_[y2], ts) < 1e-8
    assert _ode_defect(printed[y1], printed[y2], ts) > 0.1
    assert _ode_defect(printed[y2], printed[y1], ts) < 1e-8
    for tt in ts:
        assert abs(float(printed[y2](tt)) - _orbit(tt)[0]) < 1e-12
    v = judge(by_id()["heteroclinic_orbit"], red["heteroclinic_orbit"])
    assert v.status == "differs" and "swapped" in v.note


def test_melnikov_integrand_is_the_wedge_of_the_field_and_its_perturbation(red):
    """f0 ∧ g at random states and times, with g from the model's field (ε = α form), equals the printed
    integrand y2(t)[−y2 − γy2³ + f sin Ω(t + t0) + (b1 y1(t − τ) + b2 y2(t − τ))/α] and the re-derived
    one."""
    Y1, Y2 = sp.Function("y_1"), sp.Function("y_2")
    rng = np.random.default_rng(7)
    for _ in range(6):
        s1, s2, q1, q2, tt, t0v = rng.uniform(-1.5, 1.5, 6)
        f0 = _field(s1, s2)
        g = _g(s1, s2, q1, q2, tt + t0v)
        truth = f0[0] * g[1] - f0[1] * g[0]
        atoms = {Y1(t): s1, Y2(t): s2, Y1(t - tau): q1, Y2(t - tau): q2}
        for e in (by_id()["melnikov_function"].printed, red["melnikov_function"].expr):
            assert abs(_num4(e.xreplace(atoms), {t: tt, t0: t0v}) - truth) < 1e-12 * max(1, abs(truth))
    v = judge(by_id()["melnikov_function"], red["melnikov_function"])
    assert v.status == "match", v.note


def _sech_csch():
    x = np.pi * PT4[Omega] / (2 * np.sqrt(2))
    return 1 / (np.sinh(x) * np.cosh(x))


def test_melnikov_B_is_the_forcing_part_by_quadrature(red):
    """B(t0) = M(t0) − M(t0)|_{f=0} along the upper orbit (the lower one has −B), by quadrature: the
    re-derived B agrees; the printed one does not, for either orbit, and it does once multiplied by
    csch(πΩ/(2√2)) sech(πΩ/(2√2)) — the factor the verifier says is missing."""
    for t0v in (1.3, -0.4):
        up = _melnikov(t0v) - _melnikov(t0v, forcing=False)
        down = _melnikov(t0v, sign=-1) - _melnikov(t0v, sign=-1, forcing=False)
        assert abs(up + down) < 1e-11
        printed = _num4(by_id()["melnikov_B"].printed, {t0: t0v})
        assert abs(_num4(red["melnikov_B"].expr, {t0: t0v}) - up) < 1e-10
        assert min(abs(printed - up), abs(printed + up)) > 0.1 * abs(up)
        assert abs(printed * _sech_csch() - up) < 1e-10
    v = judge(by_id()["melnikov_B"], red["melnikov_B"])
    assert v.status == "differs" and "csch" in v.note


def _feedback_parts(melnikov_quadrature):
    """{(b1, b2): C by quadrature} for the gains on alone, and the D1, D2 the printed C is written in."""
    D1v, D2v = (float(x) for x in melnikov_quadrature(str(PT4[tau])))
    out = {}
    for gains in ((1.0, 0.0), (0.0, 1.0), (PT4[b1], PT4[b2])):
        pt = {**PT4, b1: gains[0], b2: gains[1]}
        out[gains] = _melnikov(0.0, pt=pt) - _melnikov(0.0, pt=pt, feedback=False)
    return out, {D1: D1v, D2: D2v}


def test_melnikov_C_is_the_feedback_part_by_quadrature(red, melnikov_quadrature):
    """C = M − M|_{b1=b2=0} by quadrature (both orbits alike), with D1, D2 by quadrature in the printed and
    re-derived forms: the re-derived C agrees for each gain alone; the printed one has both coefficients
    wrong (the b1 term the wrong sign, the b2 term an extra factor −1/(√2λ))."""
    parts, Ds = _feedback_parts(melnikov_quadrature)
    lower = _melnikov(0.7, sign=-1) - _melnikov(0.7, sign=-1, feedback=False)      # any t0, either orbit
    assert abs(lower - parts[(PT4[b1], PT4[b2])]) < 1e-11
    for (g1, g2), truth in parts.items():
        gains = {b1: g1, b2: g2, **Ds}
        assert abs(_num4(red["melnikov_C"].expr, gains) - truth) < 1e-10
        printed = _num4(by_id()["melnikov_C"].printed, gains)
        if (g1, g2) == (1.0, 0.0):
            assert abs(printed + truth) < 1e-10                              # the b1 term: sign
        else:
            assert abs(printed - truth) > 0.1 * abs(truth)
    v = judge(by_id()["melnikov_C"], red["melnikov_C"])
    assert v.status == "differs", v.note


def test_melnikov_C_alt_has_the_b1_term_of_lambda_positive(red, melnikov_quadrature):
    """The other grouping has the b2 term right and the b1 term the wrong sign: its √(1/(2λ²)) = 1/(√2|λ|)
    stands where the quadrature needs −1/(√2λ), equal only for λ > 0 — the cause the verifier names."""
    parts, Ds = _feedback_parts(melnikov_quadrature)
    entry = by_id()["melnikov_C_alt"]
    for (g1, g2), truth in parts.items():
        gains = {b1: g1, b2: g2, **Ds}
        assert abs(_num4(red["melnikov_C_alt"].expr, gains) - truth) < 1e-10
        printed = _num4(entry.printed, gains)
        flipped = _num4(entry.printed.subs(b1, -b1), gains)
        assert abs(flipped - truth) < 1e-10
        if g1:
            assert abs(printed - truth) > 0.1 * abs(truth)
    b1_coefficient = parts[(1.0, 0.0)] * PT4[alpha] / Ds[D1]
    assert abs(b1_coefficient - (-1 / (np.sqrt(2) * PT4[lam]))) < 1e-10       # −1/(√2λ) > 0 for λ < 0
    v = judge(entry, red["melnikov_C_alt"])
    assert v.status == "differs" and "λ > 0" in v.note


def test_table1_against_quadrature(red, melnikov_quadrature):
    """Table 1 within 1e-3 of D1, D2 by 40-digit quadrature (its digits are truncated: D2(0) = 4√2/3 =
    1.8856 is printed 1.885), the re-derived table to 1e-12."""
    printed, rederived_ = by_id()["table1"].printed, red["table1"].expr
    for row_p, row_r in zip(printed, rederived_):
        q = [float(x) for x in melnikov_quadrature(str(row_p[0]))]         # "0", "1/5", …: exact
        assert row_r[0] == row_p[0]
        for j in (1, 2):
            assert abs(float(row_p[j]) - q[j - 1]) < 1e-3
            assert abs(float(row_r[j]) - q[j - 1]) < 1e-12
    v = judge(by_id()["table1"], red["table1"])
    assert v.status == "match", v.note


def _printed4(key):
    e = by_id()[key]
    return e.printed.subs(e.where) if e.where else e.printed


def test_eq13_against_quadrature_of_the_melnikov_function(red, melnikov_quadrature):
    """M(t0) along the lower orbit (whose forcing term is −B, the printed form's sign) by quadrature of the
    field's wedge: the re-derived Eq. (13) agrees; the printed one (B and C as printed) agrees with
    neither orbit. (Formerly slow: the verifier's symbolic budget now skips the 15-generator simplify.)"""
    _, Ds = _feedback_parts(melnikov_quadrature)
    for t0v in (1.3, -0.4):
        lower, upper = _melnikov(t0v, sign=-1), _melnikov(t0v)
        assert abs(_num4(red["eq13"].expr, {t0: t0v, **Ds}) - lower) < 1e-10
        printed = _num4(_printed4("eq13"), {t0: t0v, **Ds})
        assert min(abs(printed - lower), abs(printed - upper)) > 0.1
    v = judge(by_id()["eq13"], red["eq13"])
    assert v.status == "differs", v.note


def _threshold_by_quadrature(pt):
    """The f at which M(t0) along the orbit first has a zero: M_f(t0) = M_0 + f·S(t0) (M is affine in f),
    S by quadrature and maximised over t0 with scipy; a zero appears when f max|S| reaches |M_0|."""
    m0 = _melnikov(0.0, pt={**pt, f: 0.0})

    def S(t0v):
        return _melnikov(t0v, pt={**pt, f: 1.0}) - m0
    best = minimize_scalar(lambda t0v: -abs(S(t0v)), bounds=(0, 2 * np.pi / pt[Omega]), method="bounded",
                           options={"xatol": 1e-10})
    return abs(m0) / abs(S(best.x))


def test_eq14_against_the_threshold_where_the_melnikov_function_first_has_a_zero(red, melnikov_quadrature):
    """The critical f (F0c = αf) where M(t0), by quadrature, first has a zero: the re-derived boundary gives
    it, the printed one does not unless the sign of its b2 term is flipped (the cause the verifier names)."""
    _, Ds = _feedback_parts(melnikov_quadrature)
    def boundary_f(eq, pt):
        """|f| on a boundary equation (linear in f) at pt, D1 and D2 by quadrature."""
        e = (eq.lhs - eq.rhs).subs(sfb, 1).subs({k: v for k, v in pt.items() if k != f}).subs(Ds)
        sol = sp.solve(e, f)
        assert len(sol) == 1
        return abs(float(sol[0]))
    printed = by_id()["eq14"].printed
    flipped = sp.Eq(printed.lhs.subs(b2, -b2), printed.rhs)
    for gains in ((PT4[b1], PT4[b2]), (-0.6, 0.3)):
        pt = {**PT4, b1: gains[0], b2: gains[1]}
        fc = _threshold_by_quadrature(pt)
        assert abs(boundary_f(red["eq14"].expr, pt) - fc) < 1e-9 * fc
        assert abs(boundary_f(printed, pt) - fc) > 0.05 * fc
        assert abs(boundary_f(flipped, pt) - fc) < 1e-9 * fc
    v = judge(by_id()["eq14"], red["eq14"])
    assert v.status == "differs" and "b2" in v.note


@pytest.mark.slow
@pytest.mark.parametrize("key", ["melnikov_D1", "melnikov_D2"])
def test_melnikov_integrals_printed_as_integrals_are_the_closed_forms(key, red):
    """The printed D1, D2 are integrals; their mpmath quadrature equals the re-derived closed forms.
    (The verifier evaluates the printed improper integrals with sympy's evalf, which is slow.)"""
    integral = by_id()[key].printed
    for tv in ("0.3", "0.9"):
        fn = sp.lambdify(t, integral.function.subs(tau, sp.Rational(tv)), "mpmath")
        with mpmath.workdps(25):
            q = mpmath.quad(fn, [-mpmath.inf, 0, mpmath.mpf(tv), mpmath.inf])
            closed = sp.N(red[key].expr.subs(tau, sp.Rational(tv)), 25)
            assert abs(q - mpmath.mpf(closed)) < 1e-20
    v = judge(by_id()[key], red[key])
    assert v.status == "match", v.note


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
