"""Beyond the paper: the Hopf normal form of Eq. (5) without forcing, at a Hopf point of the chart.

Section 3 says where the origin loses stability (the D-subdivision curves of
Eq. (12)), not what it loses it to.  On a Hopf curve the quasi-polynomial of
Eq. (9) has the simple pair μ = ±iω (ω > 0 is not 1 in general: the delay
shifts it), and a limit cycle is born.  The steps, each a SymPy operation on
the previous result with its identity asserted:

1. the field of Eq. (5) with F0 = 0 (``derive.model.field``, feedback sign
   ``sfb`` symbolic) is the scalar equation y'' = φ(y, y', y(t−τ), y'(t−τ));
   its linear part is p(d/dt) y with p the quasi-polynomial of Eq. (9)
   (``derive.stability.characteristic``), its nonlinear part N = −λy³ − βy'³
   is not delayed;
2. the gains and the damping are unfolded about the Hopf point,
   b1 → b1 + ε²δb1, b2 → b2 + ε²δb2, α → α + ε²δα, and
   y = εY1(T0, T2) + ε³Y3(T0, T2), T2 = ε²t, d/dt = ∂0 + ε²∂2, the delayed
   state being Y(T0 − τ, T2 − ε²τ) exactly (multiple scales at the Hopf
   frequency ω, not at 1);
3. order ε: Y1 = A(T2)e^{iωT0} + c.c. leaves p(iω)A e^{iωT0} + c.c., which
   vanishes at the Hopf point;
4. order ε³: L0 Y3 = R; iω being a simple root of p, R must have no
   e^{iωT0} term, which is the complex amplitude equation
   p′(iω)A′ + (∂p/∂ν δν)A + 3(λ + iβω³)|A|²A = 0 (the coefficients of A′ and
   A are asserted to be p′(iω) and ∂p/∂ν of Eq. (9): the normalisation by the
   characteristic-equation derivative is the projection onto the critical
   eigenvector of the DDE);
5. A = (r/2)e^{iφ} (y ≈ r cos(ωt + φ)) gives the real amplitude equation
   r′ = μ r + c r³, φ′ = ν + d r², with μ + iν = Σ (dμ/dp_k) δp_k the
   root's derivative by implicit differentiation of Eq. (9) (linear theory,
   asserted) and

       c + i d = −(3/4)(λ + iβω³)/p′(iω),
       c = −(3/4)(λ Re p′(iω) + βω³ Im p′(iω)) / |p′(iω)|²,
       p′(iω) = 2iω + α − s_fb b2 e^{−iωτ} + s_fb τ (b1 + iωb2) e^{−iωτ};

   on the Hopf curve, where s_fb(b1 + iωb2)e^{−iωτ} = 1 − ω² + iαω,
   Re p′ = α + τ(1 − ω²) − s_fb b2 cos ωτ and Im p′ = 2ω + ταω + s_fb b2 sin ωτ
   (asserted).  c < 0: supercritical (a stable cycle of amplitude
   r = √(−μ/c) where μ > 0), c > 0: subcritical;
6. an independent route, harmonic balance on a small cycle y = r cos Ωt with
   real trigonometric projections (no complex amplitudes, no slow time),
   linearised in δb1, δb2, δα, r² and Ω − ω on the Hopf curve, gives the same
   r² and Ω (asserted as an identity in t = tan(ωτ/2));
7. without feedback (b1 = b2 = 0) the Hopf point is α = 0, ω = 1, and the
   result is the Rayleigh oscillator's: c = −3β/8 for every λ, d = 3λ/8,
   r = √(−4α/(3β)) (asserted); with feedback λ enters c through Re p′(iω),
   so the sign of c is set by λ and β together.

``section5_agreement`` checks the linearisation at b1 = b2 = α = 0 against
the primary slow flow of Section 5 (Eq. (22) at F0 = 0), derived by the
multiple-scales engine (run by the opt-in slow tests, ``-m slow``).

References
----------
A. H. Nayfeh, "Order reduction of retarded nonlinear systems — the method of
multiple scales versus center-manifold reduction", Nonlinear Dyn. 51 (2008) 483.
Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Springer (2004), Sect. 3.5.
J. K. Hale, S. M. Verduyn Lunel, Introduction to Functional Differential Equations,
Springer (1993), Ch. 10.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.emit import FunctionSpec
from derive.model import field
from derive.stability import characteristic, derive_section3
from derive.symbols import F0, alpha, b1, b2, beta, eps, lam, mu, r, s, sfb, tau, y1, y1d, y2, y2d
from derive.cache import persistent
from derive.checks import require, vanishes_at_random_rationals

GENERATED_NAME = "hopf"

I = sp.I
w = sp.Symbol("omega_H", positive=True)            # the Hopf frequency (mu = i omega)
T0, T2 = sp.symbols("T_0 T_2", real=True)          # fast time, slow time eps^2 t
db1, db2, dal = sp.symbols("delta_b1 delta_b2 delta_alpha", real=True)
UNFOLDING = ((b1, db1), (b2, db2), (alpha, dal))
"""The unfolding parameters: (parameter, its small change)."""

Af = sp.Function("A")
Abf = sp.Function("Abar")
Y3 = sp.Function("Y_3")
Asym, Absym, Ap = sp.symbols("A Abar Aprime")
E = sp.Symbol("E")                                 # e^{i omega T0} as a Laurent variable
phi = sp.Symbol("phi", real=True)
Om = sp.Symbol("Omega_c", positive=True)          # frequency of the harmonic-balance cycle
u_ = sp.Symbol("u", real=True)                     # u = Omega t
tw = sp.Symbol("t_w", real=True)                   # tan(omega tau / 2)
eta = sp.Symbol("eta", positive=True)             # size of the harmonic-balance perturbation
X, U = sp.symbols("X U", real=True)                # (Omega - omega)/eta, r^2/eta


def _unit_sign(expr):
    """Reduce powers of sfb with sfb² = 1 (sfb = ±1)."""
    return sp.expand(sp.sympify(expr).replace(
        lambda e: e.is_Pow and e.base == sfb and e.exp.is_integer,
        lambda e: sfb ** (int(e.exp) % 2)))


def _re_im(expr):
    """Real and imaginary parts of an expression in real symbols, I and exponentials of imaginary arguments."""
    z = sp.expand(sp.expand_complex(sp.expand(expr)))
    re_, im_ = z.as_real_imag()
    return _unit_sign(sp.expand(re_)), _unit_sign(sp.expand(im_))


def _is_zero(expr, points: int = 3) -> bool:
    """Whether ``expr`` (rational in the symbols, cos(ωτ), sin(ωτ); sfb = ±1) vanishes identically.

    With cos and sin of ωτ written in t_w = tan(ωτ/2), ``expr`` is a rational
    function of independent symbols (τ and t_w may be varied independently: the
    monomials τ^k e^{ijωτ} are linearly independent).  It is evaluated in exact
    rational arithmetic at ``points`` pseudo-random rational points for each sign
    of the feedback; a nonzero rational function vanishes at such a point with
    probability zero (Schwartz–Zippel), and the points are fixed, so the check is
    deterministic.  Expanding the numerator instead takes minutes on the
    harmonic-balance identities.
    """
    c, sn = sp.cos(w * tau), sp.sin(w * tau)
    e = sp.sympify(expr).xreplace({c: (1 - tw**2) / (1 + tw**2), sn: 2 * tw / (1 + tw**2)})
    require(not e.has(sp.sin, sp.cos, sp.exp), "only cos(ωτ) and sin(ωτ) may carry the delay")
    return vanishes_at_random_rationals(e, sfb, points, seed=13)


def _is_zero_on_curve(expr, curve) -> bool:
    """Whether ``expr`` vanishes identically once (b1, b2) are the Hopf curve at ω."""
    return _is_zero(sp.sympify(expr).xreplace(curve))


def _laurent(expr):
    """{k: coefficient} of E^k, E = e^{iωT0}, in ``expr`` (sums of products of exponentials)."""
    def to_e(arg):
        arg = sp.expand(arg)
        k = sp.expand(arg.coeff(T0) / (I * w))
        require(k.is_Integer, arg)
        rest = sp.expand(arg - arg.coeff(T0) * T0)
        require(not rest.has(T0), arg)
        return E ** int(k) * sp.exp(rest)
    e = sp.expand(sp.expand(expr).replace(sp.exp, to_e))
    out: dict = {}
    for term in sp.Add.make_args(e):
        c, k = term.as_coeff_exponent(E)
        require(not c.has(E) and not c.has(T0), term)
        out[int(k)] = out.get(int(k), 0) + c
    return {k: sp.expand(v) for k, v in sorted(out.items()) if sp.expand(v) != 0}


@dataclass(frozen=True)
class HopfNormalForm:
    """The chain of results at a Hopf point (see the module docstring)."""

    order1: sp.Expr          # order-eps residual with Y1 = A e^{i w T0} + c.c.
    secular: sp.Expr         # the e^{i w T0} coefficient at order eps^3 (= 0), in A, Abar, Aprime
    dp: sp.Expr              # p'(i w), complex
    dp_on_curve: tuple       # (Re p', Im p') simplified with p(i w) = 0
    dmu: dict                # {parameter: dmu/dparameter at mu = i w} (complex), implicit differentiation
    rdot: sp.Expr            # r' = mu r + c r^3, in r and the deltas
    phidot: sp.Expr          # phi' = nu + d r^2
    mu_lin: sp.Expr          # mu (real): the coefficient of r in r'
    nu_lin: sp.Expr          # nu (real)
    c: sp.Expr               # cubic coefficient of r', structured form
    d: sp.Expr               # coefficient of r^2 in phi', structured form
    curve: dict              # {b1: b1(w), b2: b2(w)}: the Hopf curve of Eq. (12) at w


def _expansion():
    """Steps 1-2: the residual y'' − φ with the ansatz of step 2, as a function of eps."""
    dy1, dy2 = field(sfb)
    require(dy1 == y2)
    unfold = {p_: p_ + eps**2 * d_ for p_, d_ in UNFOLDING}
    unfold[F0] = 0
    acc = dy2.subs(unfold, simultaneous=True)

    def y_of(a0, a2):
        return eps * (Af(a2) * sp.exp(I * w * a0) + Abf(a2) * sp.exp(-I * w * a0)) + eps**3 * Y3(a0, a2)

    Y = y_of(T0, T2)
    dY = sp.diff(Y, T0) + eps**2 * sp.diff(Y, T2)
    shift = {T0: T0 - tau, T2: T2 - eps**2 * tau}
    Yd = Y.subs(shift, simultaneous=True)
    dYd = dY.subs(shift, simultaneous=True)
    ddY = sp.diff(dY, T0) + eps**2 * sp.diff(dY, T2)
    return ddY - acc.subs({y1: Y, y2: dY, y1d: Yd, y2d: dYd}, simultaneous=True)


def _plain(expr):
    """A(T2), Abar(T2), A'(T2) as the symbols A, Abar, Aprime (no other derivative of A may be left)."""
    out = sp.expand(expr.doit())
    out = out.subs({sp.Derivative(Af(T2), T2): Ap, sp.Derivative(Abf(T2), T2): sp.conjugate(Ap)})
    out = out.subs({Af(T2): Asym, Abf(T2): Absym})
    require(not out.has(Af) and not out.has(Abf), "a slow-time derivative of higher order survived")
    return sp.expand(out)


def _conj(expr):
    """Complex conjugate for expressions in real parameters and A, Abar, Aprime."""
    swap = {Asym: Absym, Absym: Asym}
    out = sp.conjugate(sp.expand(expr).xreplace(swap))
    return sp.expand(out.xreplace({sp.conjugate(Asym): Asym, sp.conjugate(Absym): Absym}))


@persistent
def derive_hopf() -> HopfNormalForm:
    """Derive the amplitude equation at a Hopf point of Eq. (9) and assert each step.

    Returns
    -------
    HopfNormalForm
    """
    res = _expansion()
    orders = [sp.expand((sp.diff(res, eps, k) / sp.factorial(k)).subs(eps, 0).doit()) for k in range(4)]
    require(orders[0] == 0 and orders[2] == 0, "the expansion has terms of even order")
    p = characteristic(sfb)
    p_iw = p.subs(mu, I * w)

    # step 3: order eps is p(i w) A e^{i w T0} + c.c.
    o1 = _laurent(_plain(orders[1]))
    require(set(o1) == {-1, 1})
    require(sp.expand(o1[1] - p_iw * Asym) == 0, "order eps is not p(i w) A")
    require(sp.expand(o1[-1] - _conj(o1[1])) == 0)

    # step 4: order eps^3 = L0[Y3] + R; L0 is the linear operator of Eq. (9) acting on Y3
    o3 = _plain(orders[3])
    with_y3 = sp.Add(*[tm for tm in sp.Add.make_args(o3) if tm.has(Y3)])
    rest = sp.expand(o3 - with_y3)
    probe = sp.exp(mu * T0)       # L0[e^{mu T0}] = p(mu) e^{mu T0}: the same operator
    l0 = sp.expand(with_y3.replace(Y3, lambda a0, a2: probe.subs(T0, a0)).doit())
    require(sp.simplify(l0 - p * probe) == 0, "the order-eps^3 operator is not that of Eq. (9)")
    lau = _laurent(rest)
    require(set(lau) <= {-3, -1, 1, 3})
    secular = lau[1]
    require(sp.expand(lau[-1] - _conj(secular)) == 0, "the e^{-i w T0} terms are not the conjugate")
    dp = sp.diff(p, mu).subs(mu, I * w)
    require(sp.expand(secular.coeff(Ap) - dp) == 0, "the coefficient of A' is not p'(i w)")
    dmu = {}
    for par, dpar in UNFOLDING:
        require(sp.expand(secular.coeff(dpar).coeff(Asym) - sp.diff(p, par).subs(mu, I * w)) == 0, par)
        # linear theory: the root's derivative by implicit differentiation of p(mu; par) = 0
        dmu[par] = -sp.diff(p, par).subs(mu, I * w) / dp
    cubic = sp.expand(secular - dp * Ap - sum(sp.diff(p, par).subs(mu, I * w) * dpar * Asym
                                               for par, dpar in UNFOLDING))
    require(sp.expand(cubic - 3 * (lam + I * beta * w**3) * Asym**2 * Absym) == 0, cubic)

    # step 5: A = (r/2) e^{i phi}; r' and phi' from A' solved out of the secular equation
    a_dot = sp.solve(secular, Ap)[0]
    polar = {Asym: r / 2 * sp.exp(I * phi), Absym: r / 2 * sp.exp(-I * phi)}
    lhs_over = sp.expand(sp.expand(a_dot.subs(polar, simultaneous=True) * sp.exp(-I * phi)), power_exp=True)
    require(not lhs_over.has(phi))
    re_, im_ = _re_im(sp.expand(2 * lhs_over))      # r' + i r phi' = 2 A' e^{-i phi}
    rdot = sp.expand(re_)
    phidot = sp.expand(sp.cancel(im_ / r))
    mu_lin = sp.expand(rdot.coeff(r, 1))
    nu_lin = sp.expand(phidot.coeff(r, 0))
    c_raw = sp.expand(rdot.coeff(r, 3))
    d_raw = sp.expand(phidot.coeff(r, 2))
    require(sp.expand(rdot - mu_lin * r - c_raw * r**3) == 0 and sp.expand(phidot - nu_lin - d_raw * r**2) == 0)
    # the linear part is the linear theory's root derivative
    re_dmu = [_re_im(dmu[par]) for par, _ in UNFOLDING]
    require(_is_zero(mu_lin - sum(rd[0] * dpar for rd, (_, dpar) in zip(re_dmu, UNFOLDING))))
    require(_is_zero(nu_lin - sum(rd[1] * dpar for rd, (_, dpar) in zip(re_dmu, UNFOLDING))))
    # the structured forms of c and d
    pr, pi = _re_im(dp)
    c = -sp.Rational(3, 4) * (lam * pr + beta * w**3 * pi) / (pr**2 + pi**2)
    d = -sp.Rational(3, 4) * (beta * w**3 * pr - lam * pi) / (pr**2 + pi**2)
    require(_is_zero(c - c_raw) and _is_zero(d - d_raw))
    zc = _re_im(-sp.Rational(3, 4) * (lam + I * beta * w**3) / dp)
    require(_is_zero(zc[0] - c) and _is_zero(zc[1] - d))

    # the Hopf curve of Eq. (12) at s = w, and p'(i w) simplified there with p(i w) = 0
    hb1, hb2 = derive_section3().hopf
    curve = {b1: hb1.subs(s, w), b2: hb2.subs(s, w)}
    require(_is_zero_on_curve(sp.expand_complex(p_iw), curve), "the Hopf curve does not make p(i w) = 0")
    pr_c = alpha + tau * (1 - w**2) - sfb * b2 * sp.cos(w * tau)
    pi_c = 2 * w + tau * alpha * w + sfb * b2 * sp.sin(w * tau)
    require(_is_zero_on_curve(pr - pr_c, curve) and _is_zero_on_curve(pi - pi_c, curve))

    out = HopfNormalForm(order1=orders[1], secular=secular, dp=dp, dp_on_curve=(pr_c, pi_c), dmu=dmu,
                         rdot=rdot, phidot=phidot, mu_lin=mu_lin, nu_lin=nu_lin, c=c, d=d, curve=curve)
    _assert_harmonic_balance(out)
    _assert_rayleigh(out)
    return out


def _assert_harmonic_balance(h: HopfNormalForm) -> None:
    """Step 6: first-harmonic balance of y = r cos(Ωt), real projections, linearised on the Hopf curve."""
    dy1, dy2 = field(sfb)
    unfold = {p_: p_ + eta * d_ for p_, d_ in UNFOLDING}
    unfold[F0] = 0
    acc = dy2.subs(unfold, simultaneous=True)
    # y = r cos u, u = Omega t; the delayed phase is u - Omega tau
    yv, dyv = r * sp.cos(u_), -r * Om * sp.sin(u_)
    yd = r * (sp.cos(u_) * sp.cos(Om * tau) + sp.sin(u_) * sp.sin(Om * tau))
    dyd = -r * Om * (sp.sin(u_) * sp.cos(Om * tau) - sp.cos(u_) * sp.sin(Om * tau))
    resid = sp.expand(-r * Om**2 * sp.cos(u_) - acc.subs({y1: yv, y2: dyv, y1d: yd, y2d: dyd}, simultaneous=True))

    def project(weight):
        total = 0
        for term in sp.Add.make_args(sp.expand(resid * weight)):
            coeff, trig = term.as_independent(u_)
            total += coeff * sp.integrate(trig, (u_, 0, 2 * sp.pi)) / sp.pi
        return sp.expand(total)

    eqs = [sp.expand(project(sp.cos(u_)) / r), sp.expand(project(sp.sin(u_)) / r)]
    # small cycle: Omega = w + eta X, r^2 = eta U, deltas of order eta; first order in eta
    small = {Om: w + eta * X}
    lin = []
    for e in eqs:
        e = sp.expand(e.subs(r, sp.sqrt(eta * U)).subs(small))
        e0 = e.subs(eta, 0)
        e1 = sp.expand(sp.diff(e, eta).subs(eta, 0))
        require(_is_zero_on_curve(e0, h.curve), "harmonic balance at zeroth order is not p(i w) = 0")
        lin.append(e1)
    sol = sp.solve(lin, [X, U], dict=True)
    require(len(sol) == 1)
    U_hb, X_hb = sol[0][U], sol[0][X]
    # multiple scales: r^2 = -mu/c, Omega - w = nu + d r^2
    U_ms = -h.mu_lin / h.c
    X_ms = h.nu_lin + h.d * U_ms
    require(_is_zero_on_curve(sp.together(U_hb - U_ms), h.curve), "harmonic balance gives another r^2")
    require(_is_zero_on_curve(sp.together(X_hb - X_ms), h.curve), "harmonic balance gives another frequency")


def _assert_rayleigh(h: HopfNormalForm) -> None:
    """Step 7: no feedback, the Rayleigh oscillator y'' + y + λy³ + αy' + βy'³ = 0 at its Hopf point α = 0."""
    at = {b1: 0, b2: 0, alpha: 0, w: 1}
    require(sp.expand_complex(characteristic(sfb).subs({b1: 0, b2: 0, alpha: 0}).subs(mu, I)) == 0)
    require(sp.simplify(h.c.subs(at) + sp.Rational(3, 8) * beta) == 0)
    require(sp.simplify(h.d.subs(at) - sp.Rational(3, 8) * lam) == 0)
    require(sp.simplify(h.mu_lin.subs(at).subs({db1: 0, db2: 0}) + dal / 2) == 0)
    amp2 = sp.simplify((-h.mu_lin / h.c).subs(at).subs({db1: 0, db2: 0}))
    require(sp.simplify(amp2 - (-4 * dal / (3 * beta))) == 0)


def section5_agreement() -> None:
    """The linearisation at b1 = b2 = α = 0 (ω = 1) is Section 5's primary slow flow at F0 = 0 (Eq. (22)).

    The engine scales the gains and α by ε about the undamped oscillator, whose
    Hopf point is exactly b1 = b2 = α = 0, ω = 1; the two reductions must agree
    there to first order in the gains and in α, and in the cubic term.
    """
    from derive.multiple_scales import derive_resonance

    h = derive_hopf()
    ms = derive_resonance("primary")
    f = sp.expand(ms.f.subs(F0, 0))
    at = {b1: 0, b2: 0, alpha: 0, w: 1}
    lin = sp.expand(h.mu_lin.subs(at).subs({db1: b1, db2: b2, dal: alpha}))
    require(sp.simplify(f.coeff(r, 1) - lin) == 0, "the Hopf linear part is not Eq. (22)'s")
    require(sp.simplify(f.coeff(r, 3) - h.c.subs(at)) == 0, "the Hopf cubic coefficient is not Eq. (22)'s")


def rederived() -> dict:
    """Nothing of the paper's printed registry: the paper has no Hopf analysis."""
    return {}


_ARGS = ((w, "omega"), (tau, "tau"), (alpha, "alpha"), (lam, "lam"), (beta, "beta"), (b1, "b1"), (b2, "b2"),
         (sfb, "feedback_sign"))
_LIN_ARGS = ((w, "omega"), (tau, "tau"), (alpha, "alpha"), (b1, "b1"), (b2, "b2"), (sfb, "feedback_sign"))


def generated_functions() -> list[FunctionSpec]:
    """The numeric evaluators emitted into ``generated/hopf.py``."""
    h = derive_hopf()
    pr, pi = _re_im(h.dp)
    crossing, mu_, nu_ = [], 0, 0
    for par, dpar in UNFOLDING:
        # dmu/dq = -p_q/p' = -p_q conj(p')/|p'|^2, written with the small real and imaginary parts
        qr, qi = _re_im(sp.diff(characteristic(sfb), par).subs(mu, I * w))
        re_d = -(qr * pr + qi * pi) / (pr**2 + pi**2)
        im_d = -(qi * pr - qr * pi) / (pr**2 + pi**2)
        full = _re_im(h.dmu[par])
        require(_is_zero(re_d - full[0]) and _is_zero(im_d - full[1]), par)
        crossing += [re_d, im_d]
        mu_ += re_d * dpar
        nu_ += im_d * dpar
    require(_is_zero(mu_ - h.mu_lin) and _is_zero(nu_ - h.nu_lin))
    u2 = -mu_ / h.c
    freq = w + nu_ + h.d * u2
    deltas = ((db1, "delta_b1"), (db2, "delta_b2"), (dal, "delta_alpha"))
    return [
        FunctionSpec(
            name="cubic_coefficient",
            args=_ARGS,
            outputs=(h.c, h.d),
            summary="Cubic coefficients (c, d) of the amplitude equation r' = mu r + c r^3, phi' = nu + d r^2 "
                    "at a Hopf point mu = i omega of Eq. (9); c < 0 supercritical, c > 0 subcritical.",
            equation="the Hopf normal form of Eq. (5) without forcing (multiple scales at the Hopf frequency, "
                     "delays exact): c + i d = -(3/4)(lam + i beta omega^3)/p'(i omega), for y = r cos(omega t + phi)",
            returns=("c", "d"),
        ),
        FunctionSpec(
            name="characteristic_derivative",
            args=_LIN_ARGS,
            outputs=(pr, pi),
            summary="Real and imaginary parts of p'(i omega), the derivative of the quasi-polynomial at mu = i omega.",
            equation="d/dmu of Eq. (9) at mu = i omega: 2 i omega + alpha - sign b2 exp(-i omega tau) "
                     "+ sign tau (b1 + i omega b2) exp(-i omega tau)",
            returns=("Re p'", "Im p'"),
        ),
        FunctionSpec(
            name="crossing_speed",
            args=_LIN_ARGS,
            outputs=tuple(crossing),
            summary="Derivatives of the root mu = i omega of Eq. (9) with respect to b1, b2 and alpha "
                    "(real and imaginary parts): the transversality of the Hopf point.",
            equation="implicit differentiation of Eq. (9), dmu/dq = -(dp/dq)/p'(i omega), q = b1, b2, alpha",
            returns=("Re dmu/db1", "Im dmu/db1", "Re dmu/db2", "Im dmu/db2", "Re dmu/dalpha", "Im dmu/dalpha"),
        ),
        FunctionSpec(
            name="cycle",
            args=_ARGS + deltas,
            outputs=(u2, freq),
            summary="Squared amplitude r^2 = -mu/c and frequency of the cycle born at a Hopf point when "
                    "(b1, b2, alpha) move by (delta_b1, delta_b2, delta_alpha); r^2 < 0: no cycle on that side.",
            equation="the stationary amplitude of the Hopf normal form r' = mu r + c r^3, mu + i nu the root's "
                     "derivative along the deltas; frequency omega + nu + d r^2",
            returns=("r^2", "frequency"),
        ),
    ]
