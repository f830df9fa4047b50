"""Section 4: the Melnikov threshold of horseshoe chaos with delayed feedback, derived from Eq. (5).

The steps, each a SymPy operation on the previous result with its identity
asserted (λ < 0 throughout, where the unperturbed system has saddles):

1. the vector field of Eq. (5) (``derive.model.field``, feedback sign ``sfb``
   symbolic) split as  ẏ = f0(y) + ε g(y, y(t−τ), t)  with ε = α, β = εγ,
   F0 = εf (Eq. (6)-(7)); f0 is the α = β = b1 = b2 = F0 = 0 part;
2. the fixed points of f0 and their type from the Jacobian (O a centre,
   A, B saddles with eigenvalues ±√2);
3. the Hamiltonian H (∂H/∂y2 = ẏ1, −∂H/∂y1 = ẏ2) and its value −1/(4λ) at
   the saddles;
4. the heteroclinic orbits: on H = −1/(4λ) the velocity is a polynomial in y1,
   y2 = ±√(−λ/2)(−1/λ − y1²); separating variables gives
   y1 = ±√(−1/λ) tanh(t/√2), y2 = ±√(−1/(2λ)) sech²(t/√2) (asserted to solve
   the ODE and to lie on the level set);
5. the Melnikov function M(t0) = ∫ y2(t) g2(Y0(t), Y0(t−τ), t + t0) dt, term by
   term: the damping terms through ∫ y2 φ dt = ∫ φ dy1 (closed form by SymPy,
   equal to the sech⁴ and sech⁸ integrals), the forcing by the residue
   theorem on a rectangle of height iπ (sech² has period iπ), the delayed terms
   by the substitution w = tanh(u) (rational integrands, SymPy) which gives
   D1(τ), D2(τ) in closed form, with the identity dD1/dτ = −D2/√2;
6. M(t0) = K + B̂ sin(Ωt0) has a simple zero iff |B̂| > |K|: the critical
   forcing F0c in the F0 of Eq. (5) (F0 = αf).

Every integral is also confirmed by mpmath quadrature to 25 digits in
``confirm_integrals`` (run by the tests, not on import).

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 4.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.emit import FunctionSpec
from derive.model import field
from derive.rederived import Rederived
from derive.symbols import (
    D1, D2, F0, Omega, alpha, b1, b2, beta, f, gamma, lam, sfb, t, t0, tau, y1, y1d, y2, y2d,
)
from derive.cache import persistent
from derive.checks import require

GENERATED_NAME = "melnikov"

Y1 = sp.Function("y_1")
Y2 = sp.Function("y_2")

# local symbols: λ written as −1/a² with a > 0 (the saddle abscissa), so that
# square roots simplify; everything returned is in lam again.
_a = sp.Symbol("a", positive=True)
_u = sp.Symbol("u", real=True)
_w = sp.Symbol("w", real=True)
_z = sp.Symbol("z")
_k = sp.Symbol("k", positive=True)
_s = sp.Symbol("s", positive=True)    # s = τ/√2
_T = sp.Symbol("T", positive=True)    # T = tanh(s), 0 < T < 1
_q = sp.Symbol("q", positive=True)    # q = exp(−2s)

SQRT2 = sp.sqrt(2)
A_OF_LAM = sp.sqrt(-1 / lam)          # saddle abscissa for λ < 0
TO_A = {lam: -1 / _a**2}

SERIES_TERMS = 30
"""Number of terms of the small-τ power series of D1, D2 (radius of convergence |τ| = √2 π)."""


@dataclass(frozen=True)
class Section4:
    """The chain of Section 4 results (λ < 0)."""

    f0: tuple               # unperturbed field (ẏ1, ẏ2)
    g: tuple                # perturbation: field = f0 + α g (β = αγ, F0 = αf)
    fixed_points: tuple     # y1-coordinates of O, A, B
    eigenvalues: tuple      # Jacobian eigenvalues at O, A, B
    types: tuple            # "centre", "saddle", "saddle"
    H: sp.Expr              # Hamiltonian
    H_level: sp.Expr        # H on the heteroclinic cycle
    orbit: tuple            # (y1(t), y2(t)) of the upper heteroclinic orbit, A -> B
    sech4: sp.Expr          # ∫ sech⁴ u du
    sech8: sp.Expr          # ∫ sech⁸ u du
    forcing_integral: sp.Expr   # I(k) = ∫ sech² u cos(k u) du
    D1_closed: sp.Expr      # D1(τ)
    D2_closed: sp.Expr      # D2(τ)
    K_diss: sp.Expr         # the damping part of M, in λ, γ
    B_hat: sp.Expr          # coefficient of sin(Ω t0) in M for the upper orbit
    C_term: sp.Expr         # the delayed-feedback part of M, in D1, D2 symbols
    M_upper: sp.Expr        # M(t0), upper orbit, D1/D2 symbols
    M_lower: sp.Expr        # M(t0), lower orbit
    F0c: sp.Expr            # critical forcing in Eq. (5)'s F0, D1/D2 symbols


def _zero(expr) -> bool:
    """Whether ``expr`` vanishes identically, by the cheapest proof that works: expansion, then the
    exponential form expanded and cancelled (the hyperbolic identities of this section), then ``simplify``.
    Each step that reaches 0 is a proof; only the last may fail to find one."""
    expr = sp.expand(expr)
    if expr == 0:
        return True
    as_exp = sp.expand(expr.rewrite(sp.exp))
    if as_exp == 0 or sp.cancel(sp.together(as_exp)) == 0:
        return True
    expr = sp.simplify(expr)
    if expr == 0:
        return True
    return sp.simplify(expr.rewrite(sp.exp)) == 0


def _split_field():
    """Step 1: f0 and g from the generated model's field, with ε = α."""
    dy = field(feedback_sign=sfb)
    eps0 = {alpha: 0, beta: 0, b1: 0, b2: 0, F0: 0}
    f0 = tuple(sp.expand(e.subs(eps0)) for e in dy)
    eps_form = {beta: alpha * gamma, F0: alpha * f}
    g = tuple(sp.expand(sp.simplify((e.subs(eps_form) - e0) / alpha)) for e, e0 in zip(dy, f0))
    require(g[0] == 0, "the perturbation acts on ẏ2 only")
    # g is free of α except for the printed 1/α of the feedback (Eq. (7))
    require(not g[1].subs({b1: 0, b2: 0}).has(alpha))
    require(_zero(sp.expand(alpha * (g[1] - g[1].subs({b1: 0, b2: 0}))).subs({b1: 1, b2: 0}) - sfb * y1d))
    return f0, g


def _rational_integral(expr):
    """∫_{−1}^{1} expr dw for a rational expr in w (0 < T < 1), logs of positive arguments."""
    F = sp.integrate(sp.apart(sp.expand(expr), _w), _w)
    # log of a negative argument differs from log of its negative by iπ, a constant
    F = F.replace(sp.log, lambda x: sp.log(-x) if x.subs({_w: 0, _T: sp.Rational(1, 2)}) < 0 else sp.log(x))
    return sp.simplify(F.subs(_w, 1) - F.subs(_w, -1))


def _tanh_substituted(expr):
    """expr(T) with T = tanh(s), using log((1 − T)/(1 + T)) = −2 artanh(T) = −2s."""
    e = sp.expand(sp.expand_log(expr, force=True))
    e = e.subs(sp.log(1 - _T), sp.log(1 + _T) - 2 * _s)
    e = sp.expand(e)
    require(not e.has(sp.log), e)
    return sp.simplify(e.subs(_T, sp.tanh(_s)))


@persistent
def derive_section4() -> Section4:
    """Derive the unperturbed structure and the Melnikov function of Section 4.

    Returns
    -------
    Section4
    """
    f0, g = _split_field()
    f0a = tuple(e.subs(TO_A) for e in f0)

    # Step 2: fixed points and their types.
    sols = sp.solve([f0a[0], f0a[1]], [y1, y2], dict=True)
    xs = sorted({sp.simplify(s_[y1]) for s_ in sols}, key=lambda e: float(e.subs(_a, 1)))
    require(len(xs) == 3 and all(s_[y2] == 0 for s_ in sols))
    xA, xO, xB = xs
    require(xO == 0 and sp.simplify(xB - _a) == 0 and sp.simplify(xA + _a) == 0)
    J = sp.Matrix(f0a).jacobian([y1, y2])
    eig, types = [], []
    for x in (xO, xA, xB):
        ev = tuple(sorted(J.subs({y1: x, y2: 0}).eigenvals(), key=sp.default_sort_key))
        eig.append(ev)
        if all(sp.re(e) == 0 and e != 0 for e in ev):
            types.append("centre")
        elif all(e.is_real for e in ev) and sp.Mul(*ev).is_negative:
            types.append("saddle")
        else:
            types.append("other")
    require(types == ["centre", "saddle", "saddle"])
    require(set(eig[1]) == {-SQRT2, SQRT2})

    # Step 3: Hamiltonian.
    H = sp.integrate(f0[0], y2) - sp.integrate(f0[1], y1)
    require(sp.expand(sp.diff(H, y2) - f0[0]) == 0 and sp.expand(-sp.diff(H, y1) - f0[1]) == 0)
    Ha = H.subs(TO_A)
    # the centre is a minimum of H: a nonlinear centre, not only a linear one
    hess = sp.hessian(Ha, (y1, y2)).subs({y1: 0, y2: 0})
    require(hess.is_positive_definite)
    level_a = sp.simplify(Ha.subs({y1: _a, y2: 0}))
    require(sp.simplify(level_a - Ha.subs({y1: -_a, y2: 0})) == 0)
    H_level = sp.simplify(level_a.subs(_a, A_OF_LAM))

    # Step 4: heteroclinic orbit on H = level, by separation of variables.
    y2sq = sp.factor(2 * (level_a - Ha.subs(y2, 0)))
    speed = (_a**2 - y1**2) / (SQRT2 * _a)          # candidate root, positive on (−a, a)
    require(sp.expand(speed**2 - y2sq) == 0, "the level set is y2 = ±(a² − y1²)/(√2 a)")
    t_of_y1 = sp.integrate(1 / speed, (y1, 0, y1), conds="none")
    t_of_y1 = sp.simplify(t_of_y1.rewrite(sp.atanh))
    y1_of_t = sp.solve(sp.Eq(t, t_of_y1), y1)
    require(len(y1_of_t) == 1)
    o1 = sp.simplify(y1_of_t[0].rewrite(sp.tanh))
    o1 = sp.simplify(o1)
    require(_zero(o1 - _a * sp.tanh(t / SQRT2)))
    o1 = _a * sp.tanh(t / SQRT2)
    o2 = _a / SQRT2 * sp.sech(t / SQRT2) ** 2
    require(_zero(sp.diff(o1, t) - o2))
    require(_zero(sp.diff(o2, t) - f0a[1].subs(y1, o1)), "the orbit solves ẏ2 = −y1 − λy1³")
    require(_zero(Ha.subs({y1: o1, y2: o2}) - level_a), "the orbit lies on H = −1/(4λ)")
    require(sp.limit(o1, t, sp.oo) == _a and sp.limit(o1, t, -sp.oo) == -_a)

    # Step 5a: damping terms, ∫ y2 φ(y2) dt = ∫_{−a}^{a} φ(y2(y1)) dy1 along the orbit.
    g2 = g[1]
    g_damp = g2.subs({f: 0, b1: 0, b2: 0})
    require(sp.expand(g_damp - (-y2 - gamma * y2**3)) == 0)
    K_a = sp.integrate(sp.expand(g_damp.subs(y2, speed)), (y1, -_a, _a))
    # the same as sech⁴ and sech⁸ integrals: y2 = (a/√2) sech²(u), dt = √2 du
    sech4 = sp.integrate(sp.expand((1 - _w**2)), (_w, -1, 1))       # sech⁴ du = (1 − w²) dw
    sech8 = sp.integrate(sp.expand((1 - _w**2) ** 3), (_w, -1, 1))  # sech⁸ du = (1 − w²)³ dw
    direct4 = sp.integrate(sp.sech(_u) ** 4, (_u, -sp.oo, sp.oo))
    if not direct4.has(sp.Integral):
        require(sp.simplify(direct4 - sech4) == 0)
    K_sech = (-(_a**2 / 2) * SQRT2 * sech4 - gamma * (_a**4 / 4) * SQRT2 * sech8)
    require(sp.simplify(K_a - K_sech) == 0)
    K_diss = sp.simplify(K_a.subs(_a, A_OF_LAM))

    # Step 5b: forcing term, ∫ y2(t) sin(Ω(t + t0)) dt = sin(Ωt0) ∫ y2 cos(Ωt) dt (y2 even).
    require(_zero(o2.subs(t, -t) - o2))
    res0 = sp.residue(sp.sech(_z) ** 2 * sp.exp(sp.I * _k * _z), _z, sp.I * sp.pi / 2)
    # rectangle −R..R, R+iπ..−R+iπ: the top edge is e^{−kπ} times the bottom one
    require(_zero(sp.sech(_z + sp.I * sp.pi) ** 2 - sp.sech(_z) ** 2))
    I_k = sp.simplify(2 * sp.pi * sp.I * res0 / (1 - sp.exp(-_k * sp.pi)))
    I_k = sp.simplify(I_k.rewrite(sp.sinh))
    require(_zero(I_k - sp.pi * _k / sp.sinh(sp.pi * _k / 2)))
    I_k = sp.pi * _k / sp.sinh(sp.pi * _k / 2)
    # ∫ (a/√2) sech²(t/√2) cos(Ωt) dt = (a/√2)·√2·I(√2 Ω)
    B_hat_a = _a * I_k.subs(_k, SQRT2 * Omega)

    # Step 5c: delayed terms. ∫ y2(t) y1(t−τ) dt = (a²/√2) D1, ∫ y2(t) y2(t−τ) dt = (a²/2) D2
    # with the paper's D1 = ∫ sech²(t/√2) tanh((t−τ)/√2) dt, D2 = ∫ sech²(t/√2) sech²((t−τ)/√2) dt.
    h = sp.sqrt(sp.Rational(1, 2))
    d1_integrand = sp.sech(h * t) ** 2 * sp.tanh(h * (t - tau))
    d2_integrand = sp.sech(h * t) ** 2 * sp.sech(h * (t - tau)) ** 2
    require(_zero(o2 * o1.subs(t, t - tau) - _a**2 / SQRT2 * d1_integrand))
    require(_zero(o2 * o2.subs(t, t - tau) - _a**2 / 2 * d2_integrand))
    # t = √2 u, w = tanh u, tanh(u − s) = (w − T)/(1 − wT): D = √2 ∫_{−1}^{1} R(w) dw
    th = (_w - _T) / (1 - _w * _T)
    require(_zero(th.subs({_w: sp.tanh(_u), _T: sp.tanh(_s)}) - sp.tanh(_u - _s)))
    I1s = _tanh_substituted(_rational_integral(th))
    I2s = _tanh_substituted(_rational_integral(1 - th**2))
    I1_ref = 2 * _s / sp.sinh(_s) ** 2 - 2 * sp.coth(_s)
    I2_ref = 4 * (_s * sp.coth(_s) - 1) / sp.sinh(_s) ** 2
    require(_zero(I1s - I1_ref) and _zero(I2s - I2_ref))
    # the differential identity: d/dτ of D1 is −D2/√2 (differentiate under the integral)
    require(_zero(sp.diff(d1_integrand, tau) + d2_integrand / SQRT2))
    D1_closed = SQRT2 * I1_ref.subs(_s, tau / SQRT2)
    D2_closed = SQRT2 * I2_ref.subs(_s, tau / SQRT2)
    require(_zero(sp.diff(D1_closed, tau) + D2_closed / SQRT2))
    require(sp.series(D1_closed, tau, 0, 2).removeO().subs(tau, 0) == 0)   # D1(0) = 0

    # Step 5d: assemble M(t0) for the upper orbit (+) and the lower orbit (−).
    fb = sp.expand(g2 - g_damp - f * sp.sin(Omega * t))
    require(_zero(fb - sfb * (b1 * y1d + b2 * y2d) / alpha))
    C_a = sfb / alpha * (b1 * _a**2 / SQRT2 * D1 + b2 * _a**2 / 2 * D2)
    B_hat = sp.simplify(f * B_hat_a.subs(_a, A_OF_LAM))
    C_term = sp.expand(C_a.subs(_a, A_OF_LAM))
    M_upper = K_diss + B_hat * sp.sin(Omega * t0) + C_term
    # the lower orbit (y1, y2) -> (−y1, −y2): even terms stay, the forcing term flips
    M_lower = K_diss - B_hat * sp.sin(Omega * t0) + C_term

    # Step 6: simple zeros iff |B̂| > |K|, K = K_diss + C. At |B̂| = |K| the zero is double.
    Ktot = K_diss + C_term
    t0_star = sp.pi / (2 * Omega)
    fc = sp.solve(sp.Eq(Ktot + B_hat.subs(sp.sin(Omega * t0), 1) * -1, 0), f)
    require(len(fc) == 1)
    at = {f: fc[0]}
    Mm = M_upper.subs(at)
    require(_zero(Mm.subs(t0, -t0_star)) and _zero(sp.diff(Mm, t0).subs(t0, -t0_star)))
    # F0 = α f; |F0c| = |α| f_c with f_c = |K|/B̂(f=1)
    Bcoef = B_hat / f
    F0c = sp.Abs(sp.expand(alpha * Ktot).subs(gamma, beta / alpha)) / Bcoef
    return Section4(
        f0=f0, g=g, fixed_points=tuple(sp.simplify(x.subs(_a, A_OF_LAM)) for x in (xO, xA, xB)),
        eigenvalues=tuple(eig), types=tuple(types), H=H, H_level=H_level,
        orbit=(o1.subs(_a, A_OF_LAM), o2.subs(_a, A_OF_LAM)),
        sech4=sech4, sech8=sech8, forcing_integral=I_k, D1_closed=D1_closed, D2_closed=D2_closed,
        K_diss=K_diss, B_hat=B_hat, C_term=C_term, M_upper=M_upper, M_lower=M_lower, F0c=F0c,
    )


# --------------------------------------------------------------------------
# D1, D2 in forms that evaluate to full double precision

def _series_coefficients(n_terms=SERIES_TERMS):
    """Power series of I1(s) = D1/√2 and I2(s) = D2/√2 in s = τ/√2, from coth's Bernoulli series.

    coth s = Σ c_n s^{2n−1}, c_n = 2^{2n} B_{2n}/(2n)!; I1 = 2s csch² s − 2 coth s
    = −4 Σ n c_n s^{2n−1}; I2 = −dI1/ds = 4 Σ n(2n−1) c_n s^{2n−2}.
    """
    c = [sp.Integer(2) ** (2 * n) * sp.bernoulli(2 * n) / sp.factorial(2 * n) for n in range(n_terms + 1)]
    I1 = sum(-4 * n * c[n] * _s ** (2 * n - 1) for n in range(1, n_terms + 1))
    I2 = sum(4 * n * (2 * n - 1) * c[n] * _s ** (2 * n - 2) for n in range(1, n_terms + 1))
    return I1, I2


@persistent
def integral_forms():
    """D1(τ), D2(τ) as (closed form in q = e^{−√2 τ}, power series in τ), each asserted.

    The closed form is written with q = exp(−2s) and 1 − q = −expm1(−2s), free of
    overflow for large τ; its cancellation at small τ is avoided by the series.

    Returns
    -------
    dict
        ``closed``: (D1, D2) in the exp form; ``series``: (D1, D2) polynomials in τ
        (Horner form); ``sinh``: (D1, D2) in hyperbolic functions.
    """
    from sympy.codegen.cfunctions import expm1

    d = derive_section4()
    q = sp.exp(-2 * _s)
    omq = -expm1(-2 * _s)                  # 1 − q
    I1q = 8 * _s * q / omq**2 - 2 * (1 + q) / omq
    I2q = 16 * q * (_s * (1 + q) - omq) / omq**3
    I1h = d.D1_closed.subs(tau, SQRT2 * _s) / SQRT2
    I2h = d.D2_closed.subs(tau, SQRT2 * _s) / SQRT2
    plain = {expm1(-2 * _s): sp.exp(-2 * _s) - 1}
    require(_zero(I1q.subs(plain) - I1h) and _zero(I2q.subs(plain) - I2h))
    S1, S2 = _series_coefficients()
    # the Bernoulli series agrees with SymPy's Taylor expansion of the closed forms
    order = 12
    require(sp.expand(sp.series(I1h, _s, 0, order).removeO() - sum(
        S1.coeff(_s, j) * _s**j for j in range(order))) == 0)
    require(sp.expand(sp.series(I2h, _s, 0, order).removeO() - sum(
        S2.coeff(_s, j) * _s**j for j in range(order))) == 0)
    to_tau = {_s: tau / SQRT2}
    closed = (SQRT2 * I1q.subs(to_tau), SQRT2 * I2q.subs(to_tau))
    series = tuple(sp.horner(sp.expand(SQRT2 * S.subs(to_tau)), wrt=tau) for S in (S1, S2))
    return {"closed": closed, "series": series, "sinh": (d.D1_closed, d.D2_closed)}


def _D_at(expr, value):
    """D1 or D2 (hyperbolic closed form) at τ = value, its limit at τ = 0."""
    if value == 0:
        return sp.series(expr, tau, 0, 1).removeO().subs(tau, 0)
    return expr.subs(tau, value)


def confirm_integrals(taus=(0, sp.Rational(1, 5), sp.Rational(1, 2), 1, 3, 10, 40),
                      ks=(sp.Rational(1, 10), 1, sp.Rational(8, 5) * SQRT2 / 2, 5), dps=30, digits=25):
    """Check every Melnikov integral against mpmath quadrature to ``digits`` digits.

    Returns
    -------
    list of (name, closed form value, quadrature value)

    Raises
    ------
    AssertionError
        If any closed form differs from quadrature beyond 10^−digits (relative).
    """
    import mpmath

    d = derive_section4()
    out = []
    with mpmath.workdps(dps):
        tol = mpmath.mpf(10) ** (-digits)

        def quad(fn, shift=0):
            pts = sorted({-mpmath.inf, mpmath.mpf(0), mpmath.mpf(shift), mpmath.inf})
            return mpmath.quad(fn, pts)

        def check(name, closed, numeric):
            closed = mpmath.mpf(sp.N(closed, dps)) if not isinstance(closed, mpmath.mpf) else closed
            require(abs(closed - numeric) <= tol * max(1, abs(numeric)), (name, closed, numeric))
            out.append((name, closed, numeric))

        check("sech4", d.sech4, quad(lambda u: mpmath.sech(u) ** 4))
        check("sech8", d.sech8, quad(lambda u: mpmath.sech(u) ** 8))
        for k in ks:
            kv = mpmath.mpf(sp.N(k, dps))
            # oscillatory: integrate between zeros of cos(k u) out to where sech² is negligible
            num = 2 * mpmath.quadosc(lambda u: mpmath.sech(u) ** 2 * mpmath.cos(kv * u), [0, mpmath.inf],
                                     omega=kv)
            check(f"forcing k={k}", d.forcing_integral.subs(_k, k), num)
        h = 1 / mpmath.sqrt(2)
        for tv in taus:
            tvm = mpmath.mpf(sp.N(tv, dps))
            n1 = quad(lambda x: mpmath.sech(h * x) ** 2 * mpmath.tanh(h * (x - tvm)), tvm)
            n2 = quad(lambda x: mpmath.sech(h * x) ** 2 * mpmath.sech(h * (x - tvm)) ** 2, tvm)
            check(f"D1 tau={tv}", _D_at(d.D1_closed, tv), n1)
            check(f"D2 tau={tv}", _D_at(d.D2_closed, tv), n2)
    return out


# --------------------------------------------------------------------------
# the printed registry's side

def _h():
    return sp.sqrt(sp.Rational(1, 2))


def rederived() -> dict[str, Rederived]:
    """Section 4's re-derived entries, in the shapes of ``derive.printed.section4``."""
    d = derive_section4()
    o1, o2 = d.orbit
    h = _h()
    u1 = A_OF_LAM * sp.tanh(h * t)                      # the orbit written with the printed √(1/2)
    u2 = sp.sqrt(-1 / (2 * lam)) * sp.sech(h * t) ** 2
    require(_zero((o1 - u1).subs(lam, -1 / _a**2)) and _zero((o2 - u2).subs(lam, -1 / _a**2)))
    g2 = d.g[1]
    integrand = Y2(t) * g2.subs(t, t + t0).subs(
        {y1: Y1(t), y2: Y2(t), y1d: Y1(t - tau), y2d: Y2(t - tau)})
    # B̂ in the printed functions: sinh(2x) = 2/(csch(x) sech(x)), x = πΩ/(2√2) (also keeps the
    # verifier's simplifications short)
    x = sp.pi * Omega / (2 * SQRT2)
    B_hat = d.B_hat.replace(sp.sinh, lambda arg: 2 / (sp.csch(arg / 2) * sp.sech(arg / 2)))
    require(B_hat != d.B_hat and _zero(B_hat - d.B_hat))
    B_full = B_hat * sp.sin(Omega * t0)
    # the printed B without its csch·sech factor: 2/sinh(πΩ/√2) = csch(πΩ/(2√2)) sech(πΩ/(2√2))
    B_bare = B_hat / (sp.csch(x) * sp.sech(x)) * sp.sin(Omega * t0)
    C = d.C_term
    C_b1_flipped = C.subs(b1, -b1)
    C_b2_flipped = C.subs(b2, -b2)
    table = sp.Tuple(*(sp.Tuple(sp.sympify(tv), _D_at(d.D1_closed, tv), _D_at(d.D2_closed, tv))
                       for tv in (0, sp.Rational(1, 5), sp.Rational(2, 5), sp.Rational(3, 5),
                                  sp.Rational(4, 5), 1)))
    return {
        "fixed_points": Rederived(
            d.fixed_points,
            f"Roots of the ε = 0 field; Jacobian eigenvalues {d.eigenvalues[0]} at O (a centre, a minimum "
            f"of H), ±√2 at A and B (saddles)."),
        "hamiltonian": Rederived(d.H, "∂H/∂y2 = ẏ1 and −∂H/∂y1 = ẏ2 for the ε = 0 field."),
        "hamiltonian_level": Rederived(d.H_level, "H at the saddles (±√(−1/λ), 0)."),
        "heteroclinic_orbit": Rederived(
            (sp.Eq(y1, u1), sp.Eq(y2, u2)),
            "Separation of variables on H = −1/(4λ); asserted to solve ẏ1 = y2, ẏ2 = −y1 − λy1³. "
            "y1 is the tanh component, y2 = ẏ1 the sech² one.",
            variants={"the labels y1, y2 are swapped (as printed, Y0 = (y2, y1)ᵀ)":
                      (sp.Eq(y2, u1), sp.Eq(y1, u2))}),
        "melnikov_function": Rederived(
            integrand,
            "y2(t)·g2 along the orbit, g the ε-part of the generated field with ε = α, delayed "
            "states at t − τ, forcing at t + t0."),
        "eq13": Rederived(
            d.K_diss - B_full + C,
            "M(t0) for the lower orbit (y2 < 0), whose forcing term is −B sin(Ωt0); the upper orbit "
            "has +B. B carries the factor 2/sinh(πΩ/√2) = csch(πΩ/(2√2))sech(πΩ/(2√2)) from the "
            "residue theorem, and C = −(sfb/α)(b1 D1/(√2λ) + b2 D2/(2λ))."),
        "melnikov_B": Rederived(
            B_full,
            "Forcing term: ∫ y2 sin(Ω(t + t0)) dt = (a/√2)·√2·πk/sinh(πk/2)·sin(Ωt0), k = √2 Ω.",
            variants={"the csch(πΩ/(2√2))·sech(πΩ/(2√2)) factor is dropped": B_bare}),
        "melnikov_C": Rederived(
            C,
            "C = (sfb/α)(b1 ∫y2 y1(t−τ) dt + b2 ∫y2 y2(t−τ) dt) = −(sfb/α)(b1 D1/(√2λ) + b2 D2/(2λ)).",
            variants={"the b1 term has the sign √(1/(2λ²)) = 1/(√2λ) gives (true only for λ > 0)":
                      C_b1_flipped}),
        "melnikov_C_alt": Rederived(
            C,
            "As melnikov_C; this grouping has the right b2 term.",
            variants={"the b1 term has the sign √(1/(2λ²)) = 1/(√2λ) gives (true only for λ > 0)":
                      C_b1_flipped}),
        # the verifier evaluates the printed Integral through complex(), i.e. to double precision:
        # judged to 1e-13 absolute (confirm_integrals checks the closed forms to 25 digits)
        "melnikov_D1": Rederived(d.D1_closed, "w = tanh(u) turns the integral into a rational one; "
                                 "confirmed by mpmath quadrature to 25 digits.", tolerance=1e-13),
        "melnikov_D2": Rederived(d.D2_closed, "As D1; also −√2 dD1/dτ.", tolerance=1e-13),
        "eq14": Rederived(
            sp.Eq(C - B_hat, -d.K_diss),
            "Tangency of M(t0) = K + C ∓ B̂ sin(Ωt0): K + C = B̂ (chaos needs B̂ ≥ |K + C|).",
            variants={"the velocity-feedback (b2) term has the opposite sign (Eq. (13)'s printed C, "
                      "alternative grouping, entered with the wrong sign)":
                      sp.Eq(C_b2_flipped - B_hat, -d.K_diss)}),
        "table1": Rederived(
            table,
            "Closed forms of D1, D2 at the printed τ; judged to 1e-3 (the printed digits are truncated).",
            tolerance=1e-3),
    }


# --------------------------------------------------------------------------
# numeric evaluators

def printed_boundary_forcing():
    """F0 on the boundary of Eq. (14) as printed (reading of the registry), F0 = α f, γ = β/α."""
    from derive.printed.section4 import ENTRIES

    eq14 = next(e for e in ENTRIES if e.id == "eq14").printed
    sol = sp.solve(eq14.lhs - eq14.rhs, f)
    require(len(sol) == 1)
    return sp.expand(alpha * sol[0]).subs(gamma, beta / alpha)


def generated_functions() -> list[FunctionSpec]:
    """The numeric evaluators Section 4 emits into ``generated/melnikov.py``."""
    d = derive_section4()
    forms = integral_forms()
    eps_names = {f: F0 / alpha, gamma: beta / alpha}
    saddle_y1 = d.fixed_points[2]            # (O, A, B) sorted by y1: B = +sqrt(-1/lam)
    require(saddle_y1 == -d.fixed_points[1] and d.types[2] == "saddle")
    par = ((lam, "lam"), (alpha, "alpha"), (beta, "beta"), (b1, "b1"), (b2, "b2"))
    return [
        FunctionSpec(
            name="melnikov_integrals",
            args=((tau, "tau"),),
            outputs=forms["closed"],
            summary="Melnikov integrals D1(tau), D2(tau), closed form (accurate for tau >~ 2; see series).",
            equation="the D1, D2 of Eq. (13): D1 = int sech^2(t/sqrt2) tanh((t-tau)/sqrt2) dt, "
                     "D2 = int sech^2(t/sqrt2) sech^2((t-tau)/sqrt2) dt, written in q = exp(-sqrt2 tau)",
            returns=("D1", "D2"),
        ),
        FunctionSpec(
            name="melnikov_integrals_series",
            args=((tau, "tau"),),
            outputs=forms["series"],
            summary=f"Melnikov integrals D1(tau), D2(tau), Taylor series ({SERIES_TERMS} terms) for small tau.",
            equation="the D1, D2 of Eq. (13), power series in tau (radius sqrt2*pi)",
            returns=("D1", "D2"),
        ),
        FunctionSpec(
            name="hamiltonian",
            args=((y1, "y1"), (y2, "y2"), (lam, "lam")),
            outputs=(d.H,),
            summary="Hamiltonian of the unperturbed (epsilon = 0) system.",
            equation="Section 4: H = y2^2/2 + y1^2/2 + lam y1^4/4",
            returns=("H",),
        ),
        FunctionSpec(
            name="heteroclinic_orbit",
            args=((t, "t"), (lam, "lam")),
            outputs=d.orbit,
            summary="Upper heteroclinic orbit (from the saddle A to B), lam < 0; the lower is its negative.",
            equation="Section 4: y1 = sqrt(-1/lam) tanh(t/sqrt2), y2 = sqrt(-1/(2 lam)) sech^2(t/sqrt2)",
            returns=("y1", "y2"),
        ),
        FunctionSpec(
            name="melnikov_function",
            args=((t0, "t0"), (D1, "D1"), (D2, "D2")) + par + ((F0, "F0"), (Omega, "Omega"),
                                                               (sfb, "feedback_sign")),
            outputs=(d.M_upper.subs(eps_names), d.M_lower.subs(eps_names)),
            summary="Melnikov function M(t0) of the upper and lower heteroclinic orbits (f = F0/alpha, "
                    "gamma = beta/alpha), given D1(tau), D2(tau).",
            equation="Eq. (13) as re-derived: M = 2sqrt2/(3lam) - 8sqrt2 gamma/(35 lam^2) +- B + C, "
                     "B = sqrt2 pi f sqrt(-1/lam) Omega sin(Omega t0)/sinh(pi Omega/sqrt2), "
                     "C = -(s/alpha)(b1 D1/(sqrt2 lam) + b2 D2/(2 lam))",
            returns=("M_upper", "M_lower"),
        ),
        FunctionSpec(
            name="critical_forcing",
            args=((D1, "D1"), (D2, "D2")) + par + ((Omega, "Omega"), (sfb, "feedback_sign")),
            outputs=(d.F0c,),
            summary="Critical forcing F0c (the F0 of Eq. (5)) above which M(t0) has simple zeros.",
            equation="the threshold of Eqs. (13)-(14) as re-derived: F0c = |alpha K| sinh(pi Omega/sqrt2)"
                     "/(sqrt2 pi Omega sqrt(-1/lam)), K = M - B",
            returns=("F0c",),
        ),
        FunctionSpec(
            name="saddle_distance",
            args=((lam, "lam"),),
            outputs=(saddle_y1,),
            summary="Distance of the saddles A, B from the centre O: their y1 = +-sqrt(-1/lam), y2 = 0 (lam < 0).",
            equation="Section 4: the fixed points O = (0, 0), A, B = (-+sqrt(-1/lam), 0) of the unperturbed "
                     "(epsilon = 0) field of Eq. (7), solved for; this is the y1 of B, A is at minus it",
            returns=("y1_saddle",),
        ),
        FunctionSpec(
            name="forcing_boundary_printed",
            args=((D1, "D1"), (D2, "D2")) + par + ((Omega, "Omega"),),
            outputs=(printed_boundary_forcing(),),
            summary="F0 = alpha f on the boundary of Eq. (14) as printed (registry reading; signed).",
            equation="Eq. (14) as printed, solved for f, F0 = alpha f, gamma = beta/alpha",
            returns=("F0_boundary",),
        ),
    ]
