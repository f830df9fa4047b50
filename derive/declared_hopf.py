"""Beyond the paper: the Hopf normal form of any declared model without forcing, at a Hopf point of its chart.

``derive/hopf.py`` derives the amplitude equation of Eq. (5), whose nonlinear terms are cubic.  A declared
model (``derive.declaration``) may have quadratic terms y², yẏ, ẏ² (which act at second order), cubic terms
yⁱẏʲ (i + j = 3) and the odd non-smooth terms y|y|, ẏ|ẏ| (which act at first order).  With p the model's
quasi-polynomial (``derive.declaration.stability_functions``) and ±iω a simple pair of its roots, the steps,
each checked:

1. the smooth field (the non-smooth terms set aside) is y'' = φ(y, ẏ, y(t−τ), ẏ(t−τ)); the gains and the
   linear coefficients are unfolded, q → q + ε²δq, and y = εY1 + ε²Y2 + ε³Y3(T0, T2), T2 = ε²t,
   d/dt = ∂0 + ε²∂2, the delayed state taken at (T0 − τ, T2 − ε²τ): exactly in T0, and in T2 by SymPy's
   series A(T2 − ε²τ) = A − ε²τA′ + O(ε⁴), which is exact to order ε³;
2. order ε: Y1 = A(T2)e^{iωT0} + c.c. leaves p(iω)A e^{iωT0} + c.c. (asserted), zero at the Hopf point;
3. order ε²: Y2 = h2 A² e^{2iωT0} + c.c. + h0 AĀ; the residual's e^{2iωT0} and e^{0} parts are
   p(2iω)h2 A² + Q2 A² and p(0)h0 AĀ + Q0 AĀ (the operator asserted to be p at 2iω and at 0), so
   h2 = −Q2/p(2iω), h0 = −Q0/p(0) (h0 real and the e^{−2iωT0} part conjugate, asserted): the mean and the
   second harmonic the quadratic terms force, the delay exact in both;
4. order ε³: L0Y3 = R (L0 asserted to be p's operator); iω simple, R has no e^{iωT0} term:
   p′(iω)A′ + Σ(∂p/∂q)δq A + G A²Ā = 0 (coefficients of A′ and δq A asserted), where G collects the cubic
   terms and the quadratic terms acting on Y1·Y2;
5. A = (r/2)e^{iφ} (y ≈ r cos(ωt + φ)): r′ + i r φ′ = 2A′e^{−iφ} gives r′ = μ r + c r³, φ′ = ν + d r² with

       c + i d = −G / (4 p′(iω)),

   and the cubic part of G is asserted equal to 8⟨C(cos θ, −ω sin θ) e^{−iθ}⟩ (C the cubic terms; the mean over
   θ by SymPy integration, a second route to the same first harmonic);
6. a non-smooth odd term n(y, ẏ) (homogeneous of degree 2: n(ry, rẏ) = r|r| n(y, ẏ)) acts at first order:
   averaged along the critical cycle y = r cos θ, ẏ = −rω sin θ its first harmonic is r|r| K e^{iφ},
   K = ⟨n(cos θ, −ω sin θ) e^{−iθ}⟩ (quadrant by quadrant, ``derive.declaration._average``), and projected with
   1/p′(iω) exactly like the cubic term, r′ + i r φ′ = −2K r|r| / p′(iω):

       r′ = μ r + κ r|r|,   φ′ = ν + κ_d |r|,   κ + i κ_d = −2K / p′(iω);

   the born cycle's amplitude is −μ/κ.  Without delay and feedback, κ of c ẏ|ẏ| is −4c/(3π): the equivalent
   viscous damping (8/(3π)) c ω r (asserted for the model's own terms where it has ẏ|ẏ|).

For the paper's model G = 3(λ + iβω³) (asserted in ``tests/derive``), derive/hopf.py's c + i d.

References
----------
A. H. Nayfeh, "Order reduction of retarded nonlinear systems — the method of multiple scales versus
center-manifold reduction", Nonlinear Dyn. 51 (2008) 483.
Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Springer (2004), Sect. 3.5.
"""

from __future__ import annotations

from dataclasses import dataclass


import sympy as sp

from derive.checks import require, vanishes_at_random_rationals
from derive.hopf import T0, T2, Abf, Af, Ap, Absym, Asym, I, Y3, _laurent, _plain, w
from derive.symbols import F0, b1, b2, eps, mu, sfb, tau, y1, y1d, y2, y2d

h2, h2b, h0 = sp.symbols("h_2 hbar_2 h_0")
_Z = sp.Symbol("Z")                        # e^{i w tau}, for the identity tests
_TH = sp.Symbol("psi", real=True)          # the phase θ of the critical cycle (derive.declaration's ψ)


@dataclass(frozen=True)
class DeclaredHopf:
    """The normal form of a declared model at a Hopf point μ = iω (see the module docstring)."""

    dp: sp.Expr              # p'(i w)
    second_order: dict       # {h2: ..., h0: ...}: Y2 = h2 A^2 e^{2 i w T0} + c.c. + h0 |A|^2
    G: sp.Expr               # the coefficient of A^2 Abar in the secular condition
    cubic: sp.Expr           # c + i d = -G/(4 p'(i w)), complex
    K: sp.Expr               # <n(cos, -w sin) e^{-i theta}> of the non-smooth terms (0 if none)
    kappa: sp.Expr           # kappa + i kappa_d = -2 K / p'(i w), complex
    unfolding: tuple         # ((parameter, its delta), ...)


def _vanishes(expr, points: int = 4) -> bool:
    """Whether ``expr`` (rational in its symbols and e^{ikωτ}) vanishes identically.

    e^{ikωτ} is written Z^k with Z a symbol of its own (the monomials τ^m e^{ikωτ} are linearly independent, so
    an identity in ω, τ is one in ω, τ, Z), then the rational function is evaluated in exact arithmetic at
    fixed pseudo-random rational points, each sign of the feedback (Schwartz–Zippel, deterministic).
    """
    def to_z(arg):
        k = sp.simplify(arg / (I * w * tau))
        return _Z**k if k.is_Integer else sp.exp(arg)
    e = sp.sympify(expr).replace(sp.exp, to_z)
    require(not e.has(sp.exp), "an exponential is not of i k omega tau")
    return vanishes_at_random_rationals(e, sfb, points, seed=17)


def _solve_linear(expr, x, amplitude):
    """x from ``expr`` = a·x + b = 0, where a and b carry the factor ``amplitude`` (checked), as −(b/amp)/(a/amp)."""
    a = sp.expand(expr.coeff(x))
    b = sp.expand(expr - a * x)
    require(not b.has(x) and a != 0, "the second-order equation is not linear in its unknown")
    a, b = sp.expand(a / amplitude), sp.expand(b / amplitude)
    require(not (a.has(Asym, Absym) or b.has(Asym, Absym)), "a second-order term is not of the amplitude's order")
    return -b / a


def _conjugate(expr):
    """Complex conjugate of an expression in real parameters, ω, τ and the amplitudes A, Ā, A′ (A ↔ Ā), unexpanded."""
    out = sp.conjugate(expr.xreplace({Asym: Absym, Absym: Asym}))
    return out.xreplace({sp.conjugate(Asym): Asym, sp.conjugate(Absym): Absym})


def characteristic(model) -> sp.Expr:
    """The declared model's quasi-polynomial p(μ), as ``derive.declaration.stability_functions`` emits it."""
    from derive.declaration import stability_functions

    return next(f for f in stability_functions(model) if f.name == "quasi_polynomial").outputs[0]


def _first_harmonic(expr_y_v) -> sp.Expr:
    """⟨f(cos θ, −ω sin θ) e^{−iθ}⟩ over θ ∈ [0, 2π] for a callable f(y, v) (|·| resolved by quadrants)."""
    from derive.declaration import _PSI, _average

    f = sp.sympify(expr_y_v(sp.cos(_PSI), -w * sp.sin(_PSI)))     # |−ω sin θ| = ω |sin θ| (ω > 0)
    re_ = _average(f * sp.cos(_PSI))
    im_ = _average(-f * sp.sin(_PSI))
    require(not re_.has(_PSI) and not im_.has(_PSI), "the average still depends on the phase")
    return sp.expand(re_ + I * im_)


def derive_declared_hopf(model) -> DeclaredHopf:
    """Derive the amplitude equation of the declared ``model`` at a Hopf point and check each step.

    Parameters
    ----------
    model : derive.declaration.Declaration

    Returns
    -------
    DeclaredHopf
    """
    from derive.declaration import linear_coefficients

    smooth = [tm for tm in model.terms if tm.monomial.smooth]
    rough = [tm for tm in model.terms if not tm.monomial.smooth]
    for tm in rough:
        require(tm.monomial.degree == 2, "a non-smooth term is not of degree 2")
    unfolding = tuple((q, sp.Symbol(f"delta_{q}", real=True))
                      for q in (b1, b2) + tuple(c.symbol for c in linear_coefficients(model)))

    # step 1: the smooth field, unfolded, with the ansatz
    acc = -y1 - sp.Add(*(tm.expr(y1, y2) for tm in smooth)) + sfb * (b1 * y1d + b2 * y2d)
    acc = acc.subs({q: q + eps**2 * dq for q, dq in unfolding}, simultaneous=True)
    require(not acc.has(F0), "the unforced field has the forcing")

    def y_of(a0, a2):
        first = Af(a2) * sp.exp(I * w * a0) + Abf(a2) * sp.exp(-I * w * a0)
        second = h2 * Af(a2)**2 * sp.exp(2 * I * w * a0) + h2b * Abf(a2)**2 * sp.exp(-2 * I * w * a0) \
            + h0 * Af(a2) * Abf(a2)
        return eps * first + eps**2 * second + eps**3 * Y3(a0, a2)

    Y = y_of(T0, T2)
    dY = sp.diff(Y, T0) + eps**2 * sp.diff(Y, T2)
    # The delayed state at (T0 − τ, T2 − ε²τ): T0 shifted exactly; in slow time the amplitudes are expanded,
    # A(T2 − ε²τ) = A − ε²τA′ + O(ε⁴) (SymPy's series), enough to order ε³ since every A carries a factor ε
    # (the shift of Y2 and Y3 in slow time is O(ε⁴)); the residual is then a polynomial in ε.
    slow = {}
    for f in (Af, Abf):
        slow[f(T2)] = sp.series(f(T2 - eps**2 * tau), eps, 0, 4).removeO().doit()
        require(sp.expand(sp.diff(slow[f(T2)], eps, 2).subs(eps, 0) / 2 + tau * sp.diff(f(T2), T2)) == 0,
                "the slow-time shift of the amplitude is not -eps^2 tau A'")
    Yd = Y.subs(T0, T0 - tau).xreplace(slow).doit()
    dYd = dY.subs(T0, T0 - tau).xreplace(slow).doit()
    ddY = sp.diff(dY, T0) + eps**2 * sp.diff(dY, T2)
    res = sp.expand((ddY - acc.subs({y1: Y, y2: dY, y1d: Yd, y2d: dYd}, simultaneous=True)).doit())
    orders = [sp.expand(res.coeff(eps, k)) for k in range(4)]
    require(orders[0] == 0, "the expansion has a term of order zero")

    p = characteristic(model)
    p_at = lambda z: sp.expand(p.subs(mu, z))          # noqa: E731
    dp = sp.expand(sp.diff(p, mu).subs(mu, I * w))

    # step 2: order eps
    o1 = _laurent(_plain(orders[1]))
    require(set(o1) == {-1, 1} and sp.expand(o1[1] - p_at(I * w) * Asym) == 0, "order eps is not p(i w) A")

    # step 3: order eps^2, the mean and the second harmonic
    o2 = _laurent(_plain(orders[2]))
    require(set(o2) <= {-2, 0, 2}, "order eps^2 has a first harmonic")
    at2, at0 = o2.get(2, 0), o2.get(0, 0)
    require(sp.expand(at2.coeff(h2) - p_at(2 * I * w) * Asym**2) == 0, "the e^{2 i w T0} operator is not p(2 i w)")
    require(sp.expand(at0.coeff(h0) - p_at(0) * Asym * Absym) == 0, "the mean's operator is not p(0)")
    sec = {h2: _solve_linear(at2, h2, Asym**2), h0: _solve_linear(at0, h0, Asym * Absym),
           h2b: _solve_linear(o2.get(-2, 0), h2b, Absym**2)}
    require(_vanishes(sec[h0] - sp.conjugate(sec[h0])), "the mean h0 is not real")
    require(_vanishes(sec[h2b] - sp.conjugate(sec[h2])), "the e^{-2 i w T0} part is not the conjugate")

    # step 4: order eps^3 = L0[Y3] + R (h2, h0 kept as symbols: R is linear in them, substituted in G below)
    o3 = _plain(orders[3])
    with_y3 = sp.Add(*[tm for tm in sp.Add.make_args(o3) if tm.has(Y3)])
    rest = sp.expand(o3 - with_y3)
    probe = sp.exp(mu * T0)
    l0 = sp.expand(with_y3.replace(Y3, lambda a0, a2: probe.subs(T0, a0)).doit())
    require(sp.simplify(l0 - p * probe) == 0, "the order-eps^3 operator is not the model's p")
    lau = _laurent(rest)
    require(set(lau) <= {-3, -1, 1, 3}, "order eps^3 has even harmonics")
    secular = lau[1]
    require(_vanishes(lau[-1].subs(sec) - _conjugate(secular.subs(sec))), "the e^{-i w T0} terms are not the conjugate")
    require(sp.expand(secular.coeff(Ap) - dp) == 0, "the coefficient of A' is not p'(i w)")
    for q, dq in unfolding:
        require(sp.expand(secular.coeff(dq).coeff(Asym) - sp.diff(p, q).subs(mu, I * w)) == 0, q)
    nonlin = sp.expand(secular - dp * Ap - sum(sp.diff(p, q).subs(mu, I * w) * dq * Asym for q, dq in unfolding))
    G = sp.expand(nonlin.coeff(Asym, 2).coeff(Absym, 1))
    require(sp.expand(nonlin - G * Asym**2 * Absym) == 0, "the secular nonlinearity is not G A^2 Abar")
    require(not G.has(Asym, Absym, Ap), "G depends on the amplitude")
    G = G.subs(sec)

    # step 5: the cubic part of G is 8 <C e^{-i theta}> (averaging, a second route)
    cubic_terms = [tm for tm in smooth if tm.monomial.degree == 3]
    quad = [tm.coefficient.symbol for tm in smooth if tm.monomial.degree == 2]
    G_cubic = sp.expand(G.subs({q: 0 for q in quad}))
    avg = _first_harmonic(lambda yy, vv: sp.Add(*(tm.expr(yy, vv) for tm in cubic_terms)))
    require(_vanishes(G_cubic - 8 * avg), "the cubic first harmonic is not the average's")

    # step 6: the non-smooth terms, averaged along the cycle
    K = _first_harmonic(lambda yy, vv: sp.Add(*(tm.expr(yy, vv) for tm in rough))) if rough else sp.Integer(0)
    for tm in rough:
        if tm.monomial.j == 1 and tm.monomial.b == 1:          # c v|v| without feedback: the equivalent damping
            c = tm.coefficient.symbol
            one = _first_harmonic(lambda yy, vv, tm=tm: tm.expr(yy, vv)).subs(w, 1)
            require(sp.simplify(-2 * one / (2 * I) + 4 * c / (3 * sp.pi)) == 0,
                    "v|v| does not give the equivalent damping (8/(3 pi)) c omega r")
    return DeclaredHopf(dp=dp, second_order={h2: sec[h2], h0: sec[h0]}, G=G, cubic=-G / (4 * dp),
                        K=K, kappa=-2 * K / dp, unfolding=unfolding)


def hopf_functions(model) -> list:
    """The Hopf normal form's coefficients of a declared model (``qcar.hopf`` evaluates them).

    Parameters
    ----------
    model : derive.declaration.Declaration
    """
    from derive.emit import FunctionSpec

    h = derive_declared_hopf(model)
    coefs = tuple((c.symbol, c.name) for c in model.term_coefficients)
    args = ((w, "omega"), (tau, "tau")) + coefs + ((b1, "b1"), (b2, "b2"), (sfb, "feedback_sign"))
    return [
        FunctionSpec(name="hopf_normal_form", args=args, outputs=(h.cubic, h.kappa),
                     summary="Complex coefficients c + i d and kappa + i kappa_d of the amplitude equation "
                             "r' = mu r + kappa r|r| + c r^3, phi' = nu + kappa_d |r| + d r^2 at a Hopf point "
                             "mu = i omega of the declared model (kappa: its non-smooth terms; c: its smooth "
                             "cubic and quadratic terms).",
                     equation="the Hopf normal form without forcing (multiple scales at the Hopf frequency, delays "
                              "exact, second-order terms from p(0) and p(2 i omega); non-smooth terms averaged along "
                              "the cycle): c + i d = -G/(4 p'(i omega)), kappa + i kappa_d = -2 K/p'(i omega)",
                     returns=("c + i d", "kappa + i kappa_d")),
    ]
