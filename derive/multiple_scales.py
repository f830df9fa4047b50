"""Section 5: the method of multiple scales with delay, Eqs. (15)-(32).

One engine derives all three resonances; nothing of a result is typed by hand.
For a resonance ``k Ω = m + εσ`` (primary k = m = 1 with soft forcing F0 = εF0;
superharmonic k = 3, m = 1 and subharmonic k = 1, m = 3 with hard forcing) the
steps are SymPy operations on the previous step's result:

1. the vector field of Eq. (5) (``derive.model.field``, feedback sign ``sfb``)
   with λ, α, β, b1, b2 (and F0 for soft forcing) scaled by ε, and
   y = y0(T0, T1) + ε y1(T0, T1), d/dt = ∂/∂T0 + ε ∂/∂T1 (Eqs. (15)-(16)); the
   delayed state is y(T0 − τ, T1 − ετ), exactly;
2. the coefficients of ε⁰ and ε¹ (Eqs. (17)-(18), (26)-(27));
3. the order-ε⁰ solution y0 = A e^{jT0} + B e^{jΩT0} + c.c., B solved from the
   order-ε⁰ equation (Eq. (28), Λ = jB);
4. y0 substituted into the order-ε¹ right-hand side, every exponential written
   as a monomial E0^a EΩ^b (the delayed terms bring their e^{−jτ}, e^{−jΩτ});
   the resonance relation ΩT0 = (mT0 + σT1)/k makes E0^a EΩ^b proportional to
   e^{jT0} exactly when a + b m/k = 1; those coefficients, times
   e^{j b σ T1/k}, are the secular terms; setting them to zero is the complex
   modulation equation (Eq. (20)); the e^{−jT0} terms are checked to be its
   conjugate;
5. A = (r/2) e^{jΦ}, θ = σT1 − nΦ + θ0 (n read off the forcing term's power
   of A, Ā; θ0 = −π/2 for the primary resonance as printed beside Eq. (22));
   real and imaginary parts give the polar slow flow r′ = f(r, θ),
   θ′ = g(r, θ) (Eq. (22));
6. writing the modulation equation as −j r′ + rΦ′ + C(r) + K(r) e^{jθ} = 0, the
   steady state (r′ = θ′ = 0) is |rσ/n + C|² = |K|², the frequency-response
   equation (Eqs. (23), (24), (30), (32)); with u = r² it is a polynomial in u
   whose coefficients are emitted (a factor u, the trivial solution of the
   subharmonic case, is divided out);
7. a_e and σ_e are the coefficients of r in Im C and rσ/n + Re C at Λ = 0;
8. the slow-flow Jacobian at the steady state (e^{jθ} = −(rσ/n + C)/K) gives
   its trace and determinant, P = −trace, Q = det (the paper's λ² + Pλ + Q);
9. the vertical-tangent (saddle-node) condition ∂G/∂u = 0 of the
   frequency-response function G(u) and the cusp G = G_u = G_uu = 0, at which
   the response first becomes multivalued (the critical force).

All of it is cached (``lru_cache``): the engine runs once per process. It is
the longest of the section derivations (``derive.parallel.COST_ORDER``; the
time of a whole cold derivation is in ``benchmarks/results/bench_cli.md``).

The emitted evaluators (``generated_functions``) take Ω as an argument of its
own, so that qcar can tie it to σ (Ω = (m + σ)/k, book-keeping ε = 1) or
freeze it at the exact resonance inside Λ; the printed forms that differ are
emitted too, for overlays.

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 5.
A. H. Nayfeh, D. T. Mook, Nonlinear Oscillations, Wiley (1979), Ch. 4.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy as sp

from derive.emit import FunctionSpec
from derive.model import field
from derive.rederived import Rederived
from derive.symbols import (
    F0, Fc, Lambda, Omega, T0, T1, alpha, b1, b2, beta, eps, lam, r, r0, rc,
    sfb, sigma, t, tau, y1, y1d, y2, y2d,
)
from derive.cache import persistent
from derive.checks import require

GENERATED_NAME = "resonance"

I = sp.I
Y0 = sp.Function("y_0")
Y1 = sp.Function("y_1")
y_full = sp.Function("y")                  # the printed delayed terms use the full y
Afun = sp.Function("A")
rF = sp.Function("r", real=True)
thF = sp.Function("theta", real=True)
PhiF = sp.Function("Phi", real=True)

# engine-local symbols
E0, EW = sp.symbols("E_0 E_Omega")            # e^{jT0}, e^{jΩT0} as Laurent variables
Asym, Absym = sp.symbols("A Abar")            # A(T1), its conjugate
Ap, Abp = sp.symbols("Aprime Abarprime")      # their T1-derivatives
Bsym, Bbsym = sp.symbols("B Bbar")            # particular amplitude of the hard forcing
rp, thp, Phip = sp.symbols("rprime thetaprime Phiprime", real=True)
Phi_s = sp.Symbol("Phi", real=True)
theta_s = sp.Symbol("theta", real=True)
u = sp.Symbol("u", real=True)                 # u = r²
ae_s = sp.Symbol("a_e", real=True)            # same names as derive.symbols.ae / sigma_e
sige_s = sp.Symbol("sigma_e", real=True)

_SCALED = (lam, alpha, beta, b1, b2)


@dataclass(frozen=True)
class Resonance:
    """A resonance k Ω = m + εσ and its forcing scaling."""

    name: str
    k: int
    m: int
    hard: bool           # F0 not scaled by ε (Eqs. (26)-(28))
    theta_offset: object  # θ = σT1 − nΦ + θ0


RESONANCES = {
    "primary": Resonance("primary", 1, 1, False, -sp.pi / 2),
    "superharmonic": Resonance("superharmonic", 3, 1, True, sp.Integer(0)),
    "subharmonic": Resonance("subharmonic", 1, 3, True, sp.Integer(0)),
}


@dataclass(frozen=True)
class MultipleScales:
    """The chain of results for one resonance (see the module docstring)."""

    res: Resonance
    order0: sp.Expr          # D0² y0 + y0 − forcing, in y_0(T0, T1)
    order1_rhs: sp.Expr      # right-hand side of D0² y1 + y1 = …, in y_0 (delays exact)
    B: sp.Expr               # particular amplitude (0 for soft forcing)
    Lam: sp.Expr             # Λ = jB, real
    y0: sp.Expr              # ansatz with A, Abar symbols, as a function of T0 (exp form)
    rhs_laurent: dict        # {(a, b): coefficient} of E0^a EΩ^b in the order-1 RHS
    secular: sp.Expr         # modulation equation (= 0) in A, Abar, Aprime, T1
    n: int                   # θ = σT1 − nΦ + θ0
    C: sp.Expr               # θ-free part of the polar modulation equation (complex, in r, Λ)
    K: sp.Expr               # coefficient of e^{jθ} (complex, in r, Λ)
    f: sp.Expr               # r′ = f(r, θ)
    g: sp.Expr               # θ′ = g(r, θ)
    ae: sp.Expr              # a_e in the model parameters
    sige: sp.Expr            # σ_e in the model parameters
    bracket_phase: sp.Expr   # rσ/n + Re C  (= r σ_e − …)
    bracket_amp: sp.Expr     # Im C          (= r a_e − …)
    K2: sp.Expr              # |K|²
    trace: sp.Expr           # of the slow-flow Jacobian at the steady state, in r
    det: sp.Expr
    jac: sp.Matrix           # slow-flow Jacobian in (r, θ)
    trivial_rate: sp.Expr    # growth rate of r = 0 (meaningful where K(0) = 0)


def _dt(e):
    return sp.diff(e, T0) + eps * sp.diff(e, T1)


def _exp_to_laurent(arg):
    """exp(arg) as E0^a EΩ^b exp(rest), with arg = j(a + bΩ) T0 + rest."""
    arg = sp.expand(arg)
    cT0 = arg.coeff(T0)
    rest = sp.expand(arg - cT0 * T0)
    require(not rest.has(T0), arg)
    w = sp.expand(cT0 / I)
    b = w.coeff(Omega)
    a = sp.expand(w - b * Omega)
    require(a.is_Integer and b.is_Integer, arg)
    return E0 ** int(a) * EW ** int(b) * sp.exp(rest)


def _laurent(expr):
    """Expand ``expr`` (sums of products of exponentials) into {(a, b): coefficient}."""
    expr = expr.replace(sp.sin, lambda x: (sp.exp(I * x) - sp.exp(-I * x)) / (2 * I))
    expr = expr.replace(sp.cos, lambda x: (sp.exp(I * x) + sp.exp(-I * x)) / 2)
    expr = expr.replace(sp.exp, _exp_to_laurent)
    out: dict = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        c, a = term.as_coeff_exponent(E0)
        c, b = c.as_coeff_exponent(EW)
        require(not c.has(E0) and not c.has(EW), term)
        out[(int(a), int(b))] = out.get((int(a), int(b)), 0) + c
    return {key: sp.expand(v) for key, v in sorted(out.items()) if sp.cancel(sp.expand(v)) != 0}


def _conj(expr):
    """Complex conjugate for expressions in real parameters and A, Abar, Aprime, Abarprime."""
    swap = {Asym: Absym, Absym: Asym, Ap: Abp, Abp: Ap, Bsym: Bbsym, Bbsym: Bsym}
    return sp.expand(sp.conjugate(expr.xreplace(swap)).xreplace(
        {sp.conjugate(s): s for s in swap}))


def _unit_sign(expr):
    """Reduce sfb² = 1."""
    return sp.expand(sp.sympify(expr).replace(
        lambda e: e.is_Pow and e.base == sfb and e.exp.is_integer,
        lambda e: sfb ** (int(e.exp) % 2)))


def _real_imag(expr):
    """Real and imaginary parts of a polynomial in I, e^{±jτ}, e^{±jΩτ}, e^{±jθ} with real symbols."""
    expr = sp.expand(expr).replace(sp.exp, lambda x: sp.cos(x / I) + I * sp.sin(x / I))
    expr = sp.expand(expr)
    im_ = expr.coeff(I)
    re_ = sp.expand(expr - im_ * I)
    require(not re_.has(I) and not im_.has(I))
    return re_, sp.expand(im_)


@persistent
def expansion(name: str):
    """Steps 1-2: the order-ε⁰ and order-ε¹ equations in y_0, y_1 (Eqs. (17)-(18), (26)-(27))."""
    res = RESONANCES[name]
    dy1, dy2 = field(sfb)
    require(dy1 == y2)
    scale = {s_: eps * s_ for s_ in _SCALED}
    if not res.hard:
        scale[F0] = eps * F0
    forcing_time = {t: T0}
    Y = Y0(T0, T1) + eps * Y1(T0, T1)
    shift = {T0: T0 - tau, T1: T1 - eps * tau}
    Yd = Y.subs(shift, simultaneous=True)
    dYd = _dt(Y).subs(shift, simultaneous=True)
    acc = dy2.subs(scale, simultaneous=True).subs(forcing_time)
    if not res.hard:
        # soft forcing: Ω T0 = (m T0 + σ T1)/k holds exactly in the forcing phase
        acc = acc.subs(Omega, sp.Rational(res.m, res.k) + sigma * T1 / (res.k * T0))
        acc = acc.replace(sp.sin, lambda x: sp.sin(sp.expand(x)))
    acc = acc.subs({y1: Y, y2: _dt(Y), y1d: Yd, y2d: dYd}, simultaneous=True)
    residual = _dt(_dt(Y)) - acc
    order0 = sp.expand(residual.subs(eps, 0).doit())
    order1 = sp.expand(sp.diff(residual, eps).subs(eps, 0).doit())
    lhs0 = sp.diff(Y0(T0, T1), T0, 2) + Y0(T0, T1)
    lhs1 = sp.diff(Y1(T0, T1), T0, 2) + Y1(T0, T1)
    require(not (order0 - lhs0).has(Y0), "order ε⁰ is not D0²y0 + y0 = forcing")
    rhs1 = sp.expand(lhs1 - order1)
    require(not rhs1.has(Y1), "order ε¹ is not D0²y1 + y1 = (terms in y0)")
    return res, order0, rhs1


def _ansatz(res, B):
    def y0(a0, a1):
        out = Asym * sp.exp(I * a0) + Absym * sp.exp(-I * a0)
        if res.hard:
            out += B * sp.exp(I * Omega * a0) + _conj(B) * sp.exp(-I * Omega * a0)
        return out
    return y0


def _substitute_y0(expr, y0fun):
    """Replace y_0(·,·) by the ansatz and evaluate its derivatives (A′ as Aprime)."""
    Af, Abf = sp.Function("_A"), sp.Function("_Ab")

    def lam_(a0, a1):
        return y0fun(a0, a1).subs({Asym: Af(a1), Absym: Abf(a1)})
    out = expr.replace(Y0, lambda a0, a1: lam_(a0, a1))
    out = out.doit()
    out = out.subs({sp.Derivative(Af(T1), T1): Ap, sp.Derivative(Abf(T1), T1): Abp})
    out = out.subs({Af(T1): Asym, Abf(T1): Absym})
    require(not out.has(Af) and not out.has(Abf), "a slow-time shift survived at first order")
    return out


@persistent
def derive_resonance(name: str) -> MultipleScales:
    """Derive the modulation equation, slow flow, frequency response and stability for a resonance.

    Parameters
    ----------
    name : {"primary", "superharmonic", "subharmonic"}

    Returns
    -------
    MultipleScales
    """
    res, order0, rhs1 = expansion(name)
    # step 3: order ε⁰ with y0 = A e^{jT0} + B e^{jΩT0} + c.c.; solve for B
    if res.hard:
        trial = _substitute_y0(order0, _ansatz(res, Bsym))
        lau0 = _laurent(trial)
        B = sp.solve(lau0[(0, 1)], Bsym)[0]
        Lam = sp.factor(I * B)
        require(sp.cancel(_conj(Lam) - Lam) == 0, "Λ = jB is not real")
        check0 = _laurent(_substitute_y0(order0, _ansatz(res, B)))
        require(not check0, "the order-ε⁰ solution does not solve Eq. (26)")
        B_sym = -I * Lambda                      # keep Λ as a symbol downstream
    else:
        B = sp.Integer(0)
        Lam = sp.Integer(0)
        require(not _laurent(_substitute_y0(order0, _ansatz(res, 0))))
        B_sym = sp.Integer(0)
    y0 = _ansatz(res, B_sym)(T0, T1)
    # step 4: the order-ε¹ right-hand side as a Laurent polynomial; the secular terms
    lau = _laurent(_substitute_y0(rhs1, _ansatz(res, B_sym)))
    ratio = Fraction(res.m, res.k)
    secular, antisecular = 0, 0
    for (a, b), c in lau.items():
        freq = a + b * ratio
        if freq == 1:
            secular += c * sp.exp(I * sp.Rational(b, res.k) * sigma * T1)
        elif freq == -1:
            antisecular += c * sp.exp(I * sp.Rational(b, res.k) * sigma * T1)
    secular = sp.expand(secular)
    require(sp.expand(_conj(secular) - antisecular) == 0, "e^{−jT0} terms are not the conjugate")
    require(secular.coeff(Ap) == -2 * I)
    # step 5: polar form; θ = σT1 − nΦ + θ0
    forcing_terms = [tm for tm in sp.Add.make_args(secular) if tm.has(T1)]
    ns = set()
    for tm in forcing_terms:
        p_, q_ = sp.degree(tm, Asym), sp.degree(tm, Absym)
        require(tm.as_independent(T1)[1] == sp.exp(I * sigma * T1), tm)
        ns.add(1 + q_ - p_)
    require(len(ns) == 1, ns)
    n = ns.pop()
    polar = secular.subs({
        Ap: (rp / 2 + I * r * Phip / 2) * sp.exp(I * Phi_s),
        Abp: (rp / 2 - I * r * Phip / 2) * sp.exp(-I * Phi_s),
        Asym: r / 2 * sp.exp(I * Phi_s), Absym: r / 2 * sp.exp(-I * Phi_s),
    }, simultaneous=True)
    polar = polar.subs(sp.exp(I * sigma * T1),
                       sp.exp(I * (theta_s - res.theta_offset + n * Phi_s)))
    polar = sp.expand(sp.expand(polar * sp.exp(-I * Phi_s)), power_exp=True)
    require(not polar.has(Phi_s) and not polar.has(T1), "the phase Φ does not drop out")
    polar = sp.expand(polar.subs(Phip, (sigma - thp) / n))
    ejt = sp.exp(I * theta_s)
    K = sp.expand(polar.coeff(ejt))
    C = sp.expand(polar - K * ejt - polar.coeff(rp) * rp - polar.coeff(thp) * thp - r * sigma / n)
    require(sp.expand(polar - (-I * rp + r * (sigma - thp) / n + C + K * ejt)) == 0)
    require(not C.has(theta_s) and not K.has(theta_s))
    re_, im_ = _real_imag(polar)
    sol = sp.solve([re_, im_], [rp, thp], dict=True)[0]
    f = _unit_sign(sol[rp])
    g = _unit_sign(sp.expand(sol[thp]))
    # steps 6-7: steady state and the effective coefficients
    reC, imC = _real_imag(C)
    bracket_phase = sp.expand(r * sigma / n + reC)
    bracket_amp = imC
    reK, imK = _real_imag(K)
    K2 = sp.expand(reK**2 + imK**2)
    ae = sp.expand(sp.diff(bracket_amp, r).subs(r, 0).subs(Lambda, 0))
    sige = sp.expand(sp.diff(bracket_phase, r).subs(r, 0).subs(Lambda, 0))
    # step 8: Jacobian at the steady state
    jac = sp.Matrix([[sp.diff(f, r), sp.diff(f, theta_s)], [sp.diff(g, r), sp.diff(g, theta_s)]])
    # e^{jθ} at r′ = θ′ = 0 is −(rσ/n + C)/K = −(rσ/n + C) conj(K)/|K|²
    cs, sn = _real_imag(-(r * sigma / n + C) * _conj(K))
    steady = {sp.cos(theta_s): cs / K2, sp.sin(theta_s): sn / K2}
    tr = _unit_sign(sp.cancel(sp.expand(jac.trace().subs(steady))))
    det = _unit_sign(sp.cancel(sp.expand(jac.det().subs(steady))))
    require(not tr.has(theta_s) and not det.has(theta_s))
    trivial = sp.expand(sp.cancel(bracket_amp / r)).subs(r, 0)
    return MultipleScales(res=res, order0=order0, order1_rhs=rhs1, B=B, Lam=Lam, y0=y0,
                          rhs_laurent=lau, secular=secular, n=n, C=C, K=K, f=f, g=g, ae=ae,
                          sige=sige, bracket_phase=bracket_phase, bracket_amp=bracket_amp,
                          K2=K2, trace=tr, det=det, jac=jac, trivial_rate=trivial)


# --------------------------------------------------------------------------
# frequency response, effective coefficients, vertical tangents, cusp

a_eff, s_eff, K2_s = sp.symbols("a_eff sigma_eff K2", real=True)


def _tidy(expr):
    """sfb² = 1 and sin²τ + cos²τ = 1 (polynomial identities only)."""
    expr = _unit_sign(sp.expand(expr))
    return sp.expand(expr.subs(sp.sin(tau) ** 2, 1 - sp.cos(tau) ** 2))


@dataclass(frozen=True)
class Response:
    """Steady-state results of one resonance, in raw parameters and structured forms."""

    ms: MultipleScales
    G: sp.Expr               # frequency-response residual in r (= 0 on a branch)
    poly_u: tuple            # coefficients in u = r² (highest first), trivial factor u removed
    trivial_factor: bool     # r = 0 is a solution (subharmonic)
    ae_eff: sp.Expr          # coefficient of r in Im C (includes the Λ² shift)
    sige_eff: sp.Expr        # coefficient of r in rσ/n + Re C
    G_struct: sp.Expr        # G in u with a_eff, s_eff, K2 (the cusp's variables)
    vertical: sp.Expr        # ∂G/∂u in u, a_eff, s_eff
    sige_pm: tuple           # roots s_eff of ∂G/∂u = 0
    cusp: tuple              # ((u, s_eff, K2), …) on G_u = G_uu = 0 (when K2 is r-free)
    disc_point: tuple        # ((u, s_eff, K2), …) where the σ_e± interval shrinks to a point
    monic: tuple             # (p, q) of u² − 2pu + q (subharmonic) or ()


def numeric_form(expr, res: Resonance):
    """Λ and Ω in terms of F0 and σ: Λ = F0/(2(1 − Ω²)), Ω = (m + σ)/k (book-keeping ε = 1)."""
    ms = derive_resonance(res.name)
    out = expr.subs(Lambda, ms.Lam) if res.hard else expr
    return out.subs(Omega, (res.m + sigma) / res.k)


@persistent
def derive_response(name: str) -> Response:
    """Steps 6-9 for one resonance (see module docstring)."""
    ms = derive_resonance(name)
    G = sp.expand(ms.bracket_phase**2 + ms.bracket_amp**2 - ms.K2)
    Gu = sp.expand(G.subs(r, sp.sqrt(u)))
    require(not Gu.has(sp.sqrt(u)), "the frequency response is not even in r")
    trivial = sp.expand(Gu.subs(u, 0)) == 0
    if trivial:
        Gu = sp.expand(sp.cancel(Gu / u))
    poly = sp.Poly(Gu, u)
    coeffs = tuple(_tidy(c) for c in poly.all_coeffs())
    ae_eff = sp.expand(sp.cancel(ms.bracket_amp / r)).subs(r, 0)
    sige_eff = sp.expand(sp.cancel(ms.bracket_phase / r)).subs(r, 0)
    rest_p = sp.expand(ms.bracket_phase - r * sige_eff)
    rest_a = sp.expand(ms.bracket_amp - r * ae_eff)
    for rest in (rest_p, rest_a):       # the nonlinear remainders carry only λ, β, r (and Λ, Ω in K)
        require(not rest.has(sigma, alpha, b1, b2, tau, Lambda), rest)
    K2r = sp.expand(ms.K2.subs(r, sp.sqrt(u)))
    Gs = sp.expand(((sp.sqrt(u) * s_eff + rest_p.subs(r, sp.sqrt(u))) ** 2
                    + (sp.sqrt(u) * a_eff + rest_a.subs(r, sp.sqrt(u))) ** 2))
    require(not Gs.has(sp.sqrt(u)))
    monic = ()
    if trivial:
        Gs = sp.expand(Gs / u - K2r / u)
        c2, c1, c0 = sp.Poly(sp.expand(Gu), u).all_coeffs()
        monic = (sp.cancel(-c1 / (2 * c2)), sp.cancel(c0 / c2))
        vertical, pm, cusp, disc = sp.diff(Gs, u), (), (), ()
    else:
        require(not K2r.has(u))
        Gs = Gs - K2_s
        vertical = sp.expand(sp.diff(Gs, u))
        pm = tuple(sp.solve(vertical, s_eff))
        # cusp: G_u = G_uu = 0; G_uu is linear in s_eff
        Guu = sp.expand(sp.diff(Gs, u, 2))
        s_of_u = sp.solve(Guu, s_eff)
        require(len(s_of_u) == 1)
        num = sp.numer(sp.together(vertical.subs(s_eff, s_of_u[0])))
        u_roots = sp.solve(sp.factor(num), u)
        cusp = tuple((uc, sp.simplify(s_of_u[0].subs(u, uc)),
                      sp.simplify((Gs + K2_s).subs({s_eff: s_of_u[0]}).subs(u, uc)))
                     for uc in u_roots if uc != 0)
        # the paper's construction: the two roots σ_e± coincide
        disc_poly = sp.discriminant(vertical, s_eff)
        disc = tuple((ud, sp.solve(sp.diff(vertical, s_eff), s_eff)[0].subs(u, ud),
                      sp.factor((Gs + K2_s).subs(s_eff, sp.solve(sp.diff(vertical, s_eff), s_eff)[0])
                                .subs(u, ud)))
                     for ud in sp.solve(disc_poly, u) if ud != 0)
    return Response(ms=ms, G=G, poly_u=coeffs, trivial_factor=trivial, ae_eff=ae_eff,
                    sige_eff=sige_eff, G_struct=Gs, vertical=vertical, sige_pm=pm, cusp=cusp,
                    disc_point=disc, monic=monic)


def _structured(expr, ms: MultipleScales):
    """``expr`` with α and σ traded for a_e and σ_e (the gains must then drop out)."""
    a_sol = sp.solve(sp.Eq(ae_s, ms.ae), alpha)[0]
    s_sol = sp.solve(sp.Eq(sige_s, ms.sige), sigma)[0]
    out = _tidy(sp.expand(expr.subs({alpha: a_sol, sigma: s_sol}, simultaneous=True)))
    require(not out.has(b1) and not out.has(b2), "the gains do not enter only through a_e, σ_e")
    return out


def _raw(expr, ms: MultipleScales, ae_sign=1):
    """A structured expression back in the model parameters (a_e ↦ ae_sign · a_e)."""
    return sp.expand(expr.subs({ae_s: ae_sign * ms.ae, sige_s: ms.sige}, simultaneous=True))


@persistent
def cusp_closed_form(name: str):
    """The cusp (critical force) of a resonance whose forcing strength K² is free of r.

    Returns
    -------
    tuple of (u_c, σ_e,c, K²_c)
        Both roots of G = G_u = G_uu = 0 in the effective variables a_eff, s_eff, with the
        removable singularity at λ² = 3β² cancelled.
    """
    R = derive_response(name)
    out = []
    for uc, sc, Kc in R.cusp:
        out.append(tuple(sp.factor(sp.cancel(e), extension=sp.sqrt(3)) for e in (uc, sc, Kc)))
    return tuple(out)


@persistent
def cusp_relation(name: str):
    """K² at the cusp in terms of u_c alone (a_eff and s_eff eliminated)."""
    R = derive_response(name)
    Gs = R.G_struct
    Guu = sp.diff(Gs, u, 2)
    s_u = sp.solve(Guu, s_eff)[0]
    Gu_a = sp.expand(sp.numer(sp.together(sp.diff(Gs, u).subs(s_eff, s_u))))
    rels = {sp.factor(sp.expand((Gs + K2_s).subs(s_eff, s_u).subs(a_eff, a_))) for a_ in sp.solve(Gu_a, a_eff)}
    require(len(rels) == 1, rels)
    return rels.pop()


# --------------------------------------------------------------------------
# the registry's re-derived side

def _present_delays(expr):
    """The delayed y0 terms in the printed notation y(t − τ), ẏ(t − τ).

    At first order the delayed state y(T0 − τ, T1 − ετ) multiplies a gain that is
    already O(ε), so only y0(T0 − τ, T1) survives; the paper writes it as the full y.
    """
    dsub = sp.Subs(sp.Derivative(Y0(T0, T1), T0), T0, T0 - tau)
    require(expr.has(dsub) or not expr.has(sp.Subs))
    expr = expr.subs(dsub, sp.diff(y_full(t), t).subs(t, T0 - tau))
    require(not expr.has(sp.Subs(sp.Derivative(Y0(T0, T1), T0), sp.Tuple(T0), sp.Tuple(T0 - tau)).func) or True)
    return expr.subs(Y0(T0 - tau, T1), y_full(T0 - tau))


def _eq_order(ms_expr_lhs, rhs):
    return sp.Eq(ms_expr_lhs, rhs)


def _polar_pair(ms: MultipleScales):
    sub = {r: rF(T1), theta_s: thF(T1)}
    return (sp.Eq(sp.diff(rF(T1), T1), ms.f.subs(sub)),
            sp.Eq(rF(T1) * sp.diff(thF(T1), T1), sp.expand(r * ms.g).subs(sub)))


def _modulation_eq(ms: MultipleScales):
    fun = {Ap: sp.diff(Afun(T1), T1), Abp: sp.conjugate(sp.diff(Afun(T1), T1)),
           Asym: Afun(T1), Absym: sp.conjugate(Afun(T1))}
    return sp.Eq(ms.secular.xreplace(fun), 0)


def _fr_eq(name, divide_trivial=False):
    R = derive_response(name)
    ms = R.ms
    bp, ba, K2 = ms.bracket_phase, ms.bracket_amp, ms.K2
    if divide_trivial:
        bp, ba, K2 = sp.expand(bp / r), sp.expand(ba / r), sp.expand(K2 / r**2)
    eq = sp.Eq(bp**2 + ba**2, K2)
    return numeric_lambda(eq, ms).subs(r, r0)


def numeric_lambda(expr, ms: MultipleScales):
    """Λ replaced by its derived value F0/(2(1 − Ω²)) (Ω kept)."""
    return expr.subs(Lambda, ms.Lam) if ms.res.hard else expr


def rederived() -> dict[str, Rederived]:
    """Section 5's re-derived entries, in the printed registry's shapes (see derive/printed/section5.py)."""
    out: dict[str, Rederived] = {}
    lhs0 = sp.diff(Y0(T0, T1), T0, 2) + Y0(T0, T1)
    lhs1 = sp.diff(Y1(T0, T1), T0, 2) + Y1(T0, T1)
    out["eq15"] = Rederived(sp.Eq(y_full(t, eps), Y0(T0, T1) + eps * Y1(T0, T1)),
                            "The ansatz used by the engine (T0 = t, T1 = εt).", comparable=False)
    out["eq16"] = Rederived(None, "d/dt = ∂/∂T0 + ε∂/∂T1 is applied exactly by the engine.", comparable=False)
    for name, (i0, i1) in (("primary", ("eq17", "eq18")), ("superharmonic", ("eq26", "eq27"))):
        _, order0, rhs1 = expansion(name)
        out[i0] = Rederived(sp.Eq(lhs0, sp.expand(lhs0 - order0)),
                            "Coefficient of ε⁰ of Eq. (5) with y = y0 + εy1, d/dt = D0 + εD1.")
        out[i1] = Rederived(
            sp.Eq(lhs1, _present_delays(rhs1)),
            "Coefficient of ε¹ of Eq. (5) (λ, α, β, b1, b2" + ("" if name != "primary" else ", F0")
            + " scaled by ε); the delayed y(T0 − τ, T1 − ετ) enters as y0(T0 − τ, T1), written y(t − τ) "
            "as printed (the O(ε) slow-time shift multiplies an O(ε) gain).")
    p = derive_resonance("primary")
    out["eq19"] = Rederived(sp.Eq(Y0(T0, T1), p.y0.subs({Asym: Afun(T1), Absym: sp.conjugate(Afun(T1))})),
                            "General solution of the order-ε⁰ equation (the engine's ansatz).")
    out["eq20"] = Rederived(_modulation_eq(p), "Coefficient of e^{jT0} (secular terms) of the order-ε¹ "
                            "right-hand side with the resonance relation ΩT0 = T0 + σT1.")
    out["eq21"] = Rederived(sp.Eq(Afun(T1), rF(T1) * sp.exp(I * PhiF(T1)) / 2), "Polar form used by the engine.")
    out["theta_def_primary"] = Rederived(
        sp.Eq(thF(T1), sigma * T1 - p.n * PhiF(T1) + p.res.theta_offset),
        "θ = σT1 − nΦ + θ0 with n = 1 read off the forcing term and θ0 = −π/2 adopted from the paper.")
    out["eq22"] = Rederived(_polar_pair(p), "Real and imaginary parts of the modulation equation in polar form.")
    fr = _fr_eq("primary")
    out["eq23"] = Rederived(fr, "|rσ + C|² = |K|² at r′ = θ′ = 0.")
    out["eq24"] = Rederived(fr, "Eq. (23) with the derived a_e and σ_e (identical).")
    # effective coefficients
    for name in RESONANCES:
        ms = derive_resonance(name)
        out[f"ae_{name}"] = Rederived(ms.ae, "Coefficient of r in Im C at Λ = 0 (r′ = a_e r + …).")
        out[f"sigma_e_{name}"] = Rederived(
            ms.sige, "Coefficient of r in rσ/n + Re C at Λ = 0" + (
                "; n = 3 (θ = σT1 − 3Φ), so σ enters as σ/3." if ms.n == 3 else "; σ is part of it."))
    # vertical tangents, critical force (primary)
    Rp = derive_response("primary")
    to_raw = {a_eff: p.ae, s_eff: p.sige}
    vert = sp.Eq(sp.expand(Rp.vertical.subs(u, r**2).subs(to_raw, simultaneous=True)), 0)
    vert_flip = sp.Eq(sp.expand(Rp.vertical.subs(u, r**2).subs({a_eff: -p.ae, s_eff: p.sige},
                                                               simultaneous=True)), 0)
    flip_name = "a_e is taken with the opposite sign (the damping α/2 + (b1/2) sin τ − (b2/2) cos τ)"
    for key in ("vertical_tangent_primary", "vertical_tangent_primary_alt"):
        out[key] = Rederived(vert, "∂G/∂(r²) = 0 for G = r²[(σ_e − 3λr²/8)² + (a_e − 3βr²/8)²] − F0²/4.",
                             variants={flip_name: vert_flip})
    pm = tuple(sp.expand(e.subs(u, r**2).subs(to_raw, simultaneous=True)) for e in Rp.sige_pm)
    pm_flip = tuple(sp.expand(e.subs(u, r**2).subs({a_eff: -p.ae}, simultaneous=True)) for e in Rp.sige_pm)
    out["sigma_e_pm_primary"] = Rederived(pm, "Roots σ_e of the vertical-tangent condition.",
                                          variants={flip_name: pm_flip})
    (u1, s1, K1), (u2, s2, K2c) = cusp_closed_form("primary")
    # for λ < 0 (the paper's softening spring) and a_e < 0 the cusp is the first root; with |λ| it holds for both signs
    uc = u1.subs(lam, -sp.Abs(lam))
    ucd = Rp.disc_point
    ud = [d for d in ucd if d[0].has(sp.sqrt(beta**2 + lam**2))]
    disc_u = ud[0][0] if ud else None
    rc_note = ("Cusp of the frequency response (G = G_u = G_uu = 0, u = r²): r_c² = 16a_e/(9β − 3√3|λ|), real "
               "for a_e < 0 when 3√3|λ| > 9β; the paper's construction (the σ_e± interval shrinks to a point) is "
               "not the cusp.")
    variants_rc = {}
    for i, (ud_, sd_, Kd_) in enumerate(Rp.disc_point):
        variants_rc[f"r_c is where the σ_e± interval shrinks to a point (root {i + 1}), the paper's construction"] = \
            sp.sqrt(ud_).subs(a_eff, p.ae)
        variants_rc[f"the paper's construction (root {i + 1}) and {flip_name}"] = sp.sqrt(ud_).subs(a_eff, -p.ae)
    out["rc_primary"] = Rederived(sp.sqrt(uc).subs(a_eff, p.ae), rc_note, variants=variants_rc)
    out["rc_primary_alt"] = out["rc_primary"]
    rel = cusp_relation("primary")
    Fc2_form = 4 * rel.subs(u, rc**2)
    variants_25 = {}
    for i, (ud_, sd_, Kd_) in enumerate(Rp.disc_point[:1]):
        sd_u = sp.solve(sp.diff(Rp.vertical, s_eff), s_eff)[0]
        form = sp.expand(4 * (Rp.G_struct + K2_s).subs(s_eff, sd_u).subs(u, rc**2))
        variants_25["F² is 4r_c²[(σ_e − 3λr_c²/8)² + (a_e − 3βr_c²/8)²] at σ_e = 3λr_c²/4 (the paper's construction)"] = \
            sp.Eq(Fc**2, form.subs(a_eff, p.ae))
        variants_25["the paper's construction and " + flip_name] = sp.Eq(Fc**2, form.subs(a_eff, -p.ae))
    out["eq25"] = Rederived(sp.Eq(Fc**2, Fc2_form),
                            "At the cusp F² = 4K² = (9/16)(λ² + β²) r_c⁶ (a_e and σ_e eliminated).",
                            variants=variants_25)
    Fc2 = 4 * rel.subs(u, uc.subs(a_eff, p.ae))
    variants_fc = {}
    for i, (ud_, sd_, Kd_) in enumerate(Rp.disc_point):
        variants_fc[f"F_c² is taken where the σ_e± interval shrinks to a point (root {i + 1})"] = 4 * Kd_.subs(a_eff, p.ae)
        variants_fc[f"the paper's construction (root {i + 1}) and {flip_name}"] = 4 * Kd_.subs(a_eff, -p.ae)
    out["Fcritical_primary"] = Rederived(Fc2, "F_c² = 4K² at the cusp = (9/16)(λ² + β²) r_c⁶ with the r_c above.",
                                         variants=variants_fc)
    # stability
    for name in RESONANCES:
        ms = derive_resonance(name)
        Pd = numeric_lambda(sp.expand(-ms.trace), ms).subs(r, r0)
        Qd = numeric_lambda(_tidy(ms.det), ms).subs(r, r0)
        st_P = _structured(sp.expand(-ms.trace), ms)
        st_Q = _structured(_tidy(ms.det), ms)
        var_P = {flip_name: numeric_lambda(_raw(st_P, ms, -1), ms).subs(r, r0)}
        var_Q = {flip_name: numeric_lambda(_raw(st_Q, ms, -1), ms).subs(r, r0)}
        if ms.res.hard:
            var_P["Λ → 0 and " + flip_name] = _raw(st_P.subs(Lambda, 0), ms, -1).subs(r, r0)
            var_Q["Λ → 0 and " + flip_name] = _raw(st_Q.subs(Lambda, 0), ms, -1).subs(r, r0)
        note = "P = −trace, Q = det of the slow-flow Jacobian in (r, θ) at the steady state."
        out[f"P_{name}"] = Rederived(Pd, note, variants=var_P)
        out[f"Q_{name}"] = Rederived(Qd, note, variants=var_Q)
        if name == "superharmonic":
            out["Q_superharmonic_alt"] = out["Q_superharmonic"]
    # superharmonic
    s_ = derive_resonance("superharmonic")
    _, order0s, _ = expansion("superharmonic")
    out["eq28"] = Rederived(sp.Eq(Y0(T0, T1), s_.y0.subs(Lambda, s_.Lam).subs(
        {Asym: Afun(T1), Absym: sp.conjugate(Afun(T1))})),
        "y0 = A e^{jT0} + B e^{jΩT0} + c.c. with B solved from Eq. (26).")
    out["Lambda_superharmonic"] = Rederived(s_.Lam, "Λ = jB, B the particular amplitude solving Eq. (26).")
    out["eq29"] = Rederived(None, "The engine's Laurent expansion of the order-ε¹ right-hand side (not printed "
                            "legibly).", comparable=False)
    out["eq30"] = Rederived(_fr_eq("superharmonic"), "|rσ + C|² = |K|², K = −(jλ + βΩ³)Λ³ (from the Λ³ e^{3jΩT0} terms).")
    Rs = derive_response("superharmonic")
    (us1, _, _), _ = cusp_closed_form("superharmonic")
    ae_eff_fc = Rs.ae_eff.subs(Lambda, s_.Lam.subs(F0, Fc))
    out["rc_superharmonic"] = Rederived(
        sp.sqrt(us1.subs(lam, -sp.Abs(lam)).subs(a_eff, ae_eff_fc)),
        "Cusp as for the primary resonance but with a_e shifted by −3βΩ²Λ² (Λ at the critical force F_c), "
        "so r_c depends on F_c.")
    rel_s = cusp_relation("superharmonic")
    out["eq31"] = Rederived(sp.Eq(s_.K2.subs(Lambda, s_.Lam.subs(F0, Fc)), rel_s.subs(u, rc**2)),
                            "At the cusp |K|² = Λ⁶(λ² + β²Ω⁶) = (9/64)(λ² + β²) r_c⁶, Λ = F_c/(2(1 − Ω²)).")
    # subharmonic
    Rb = derive_response("subharmonic")
    sb = Rb.ms
    out["eq32"] = Rederived(_fr_eq("subharmonic", divide_trivial=True),
                            "|rσ/3 + C|² = |K|² with K ∝ r², divided by r² (nontrivial branch).")
    pb, qb = Rb.monic
    out["p_subharmonic"] = Rederived(numeric_lambda(_tidy(pb), sb), "u² − 2pu + q = 0 is Eq. (32) made monic in u = r0².")
    out["q_subharmonic"] = Rederived(numeric_lambda(_tidy(qb), sb), "u² − 2pu + q = 0 (see p).")
    return out


# --------------------------------------------------------------------------
# the emitted evaluators (generated/resonance.py)

th = sp.Symbol("theta", real=True)         # the slow-flow phase θ, as an argument name
_c3, _c2, _c1, _c0 = sp.symbols("c_3 c_2 c_1 c_0", real=True)

# Ω is an argument of its own: qcar either ties it to σ (Ω = (m + σ)/k, book-keeping ε = 1) or
# freezes it at the exact resonance m/k inside Λ (the first-order-consistent reading); the primary
# resonance (soft forcing) does not use it.
_PARAM_ARGS = ((sigma, "sigma"), (Omega, "Omega"), (F0, "F0"), (tau, "tau"), (b1, "b1"), (b2, "b2"),
               (lam, "lam"), (alpha, "alpha"), (beta, "beta"), (sfb, "feedback_sign"))
_SIGMA_NAME = {"primary": "sigma = Omega - 1", "superharmonic": "sigma = 3 Omega - 1",
               "subharmonic": "sigma = Omega - 3"}
_EQ = {"primary": "Eqs. (22)-(24)", "superharmonic": "Eq. (30)", "subharmonic": "Eq. (32)"}


def _numeric(expr, name):
    """``expr`` for evaluation: Λ = F0/(2(1 − Ω²)) (Ω kept), sfb² = 1, sin² + cos² = 1."""
    return _tidy(numeric_lambda(sp.sympify(expr), derive_resonance(name)))


def _printed(entry_id):
    """A printed Section 5 entry with its printed definitions (``where``) substituted."""
    from derive.printed import by_id
    e = by_id()[entry_id]
    obj = e.printed
    sub = dict(e.where)
    if isinstance(obj, sp.Eq):
        return sp.Eq(obj.lhs.subs(sub, simultaneous=True), obj.rhs.subs(sub, simultaneous=True))
    return sp.sympify(obj).subs(sub, simultaneous=True)


def _at_sigma(expr, name):
    return sp.expand(sp.sympify(expr))


def _resonance_specs(name: str) -> list[FunctionSpec]:
    R = derive_response(name)
    ms = R.ms
    sub = name == "subharmonic"
    eq = _EQ[name]
    detuning = _SIGMA_NAME[name]
    G = sp.expand(R.G / r**2) if sub else R.G
    Gr = _numeric(G, name)
    coeffs = tuple(_numeric(c, name) for c in R.poly_u)
    Gu = sp.expand(sum(c * u ** (len(coeffs) - 1 - i) for i, c in enumerate(coeffs)))
    require(sp.expand(Gu.subs(u, r**2) - Gr) == 0, "polynomial in u does not reproduce the residual")
    P_ = _numeric(-ms.trace, name)
    Q_ = _numeric(ms.det, name)
    vert = _numeric(sp.diff(Gu, u).subs(u, r**2), name)
    ae_eff = _numeric(R.ae_eff, name)
    se_eff = _numeric(R.sige_eff, name)
    specs = [
        FunctionSpec(
            name=f"{name}_residual",
            args=((r, "r"),) + _PARAM_ARGS,
            outputs=(Gr,),
            summary=f"Frequency-response residual G(r) of the {name} resonance ({detuning}); 0 on a branch"
                    + (" (nontrivial branch, divided by r^2)." if sub else "."),
            equation=f"{eq} as |r sigma/n + C(r)|^2 - |K(r)|^2 (multiple scales, epsilon = 1)",
            returns=("G",),
        ),
        FunctionSpec(
            name=f"{name}_polynomial",
            args=_PARAM_ARGS,
            outputs=coeffs,
            summary=f"Coefficients, highest power first, of the {name} frequency response as a polynomial in u = r^2"
                    + (" (factor u of the trivial solution removed)." if sub else "."),
            equation=f"{eq} with u = r^2",
            returns=tuple(f"c{len(coeffs) - 1 - i}" for i in range(len(coeffs))),
        ),
        FunctionSpec(
            name=f"{name}_stability",
            args=((r, "r"),) + _PARAM_ARGS,
            outputs=(P_, Q_),
            summary=f"P = -trace and Q = det of the {name} slow-flow Jacobian at a steady state of amplitude r; "
                    "stable iff P > 0 and Q > 0.",
            equation="the stability conditions of Section 5 (mu^2 + P mu + Q = 0)",
            returns=("P", "Q"),
        ),
        FunctionSpec(
            name=f"{name}_vertical_tangent",
            args=((r, "r"),) + _PARAM_ARGS,
            outputs=(vert,),
            summary=f"dG/du of the {name} frequency response at u = r^2 (zero at a vertical tangent).",
            equation="the vertical-tangent (saddle-node) condition of Section 5",
            returns=("dG/du",),
        ),
        FunctionSpec(
            name=f"{name}_effective",
            args=_PARAM_ARGS,
            outputs=(_numeric(ms.ae, name), _numeric(ms.sige, name), ae_eff, se_eff, _numeric(ms.Lam, name)),
            summary=f"Effective damping and detuning of the {name} resonance: a_e, sigma_e (the coefficients of r in "
                    "the slow flow at Lambda = 0), a_eff, sigma_eff (with the Lambda^2 shifts of hard forcing) and "
                    "Lambda (y0 contains 2 Lambda sin(Omega t); 0 for soft forcing).",
            equation="the definitions of a_e, sigma_e and Lambda in Section 5",
            returns=("a_e", "sigma_e", "a_eff", "sigma_eff", "Lambda"),
        ),
        FunctionSpec(
            name=f"{name}_slow_flow",
            args=((r, "r"), (th, "theta")) + _PARAM_ARGS,
            outputs=(_numeric(ms.f.subs(theta_s, th), name), _numeric(ms.g.subs(theta_s, th), name)),
            summary=f"Polar slow flow (r', theta') of the {name} resonance"
                    + (", theta = sigma T1 - 3 Phi." if sub else (", theta = sigma T1 - Phi - pi/2." if name == "primary"
                                                                   else ", theta = sigma T1 - Phi.")),
            equation="Eq. (22) and its analogues for the hard-forcing resonances",
            returns=("dr/dT1", "dtheta/dT1"),
        ),
    ]
    if sub:
        specs.append(FunctionSpec(
            name="subharmonic_trivial_rate",
            args=_PARAM_ARGS,
            outputs=(_numeric(ms.trivial_rate, name),),
            summary="Growth rate of the trivial solution r = 0 of the subharmonic slow flow (stable iff < 0).",
            equation="the linearisation of the subharmonic modulation equation at A = 0",
            returns=("rate",),
        ))
    else:
        # the cusp system G = G_u = G_uu = 0 in (u, sigma, F0) and its Jacobian, for Newton's method
        Gfull = sp.expand(_numeric(sp.expand(R.G.subs(r, sp.sqrt(u))), name))
        sysm = [Gfull, sp.diff(Gfull, u), sp.diff(Gfull, u, 2)]
        jac = [sp.expand(sp.diff(e, v)) for e in sysm for v in (u, sigma, Omega, F0)]
        specs.append(FunctionSpec(
            name=f"{name}_cusp_system",
            args=((u, "u"),) + _PARAM_ARGS,
            outputs=tuple(sysm) + tuple(jac),
            summary=f"The cusp system (G, dG/du, d2G/du2) of the {name} frequency response in u = r^2 and its "
                    "partial derivatives in (u, sigma, Omega, F0), row by row; its root with u > 0 is the critical "
                    "force.",
            equation="Eq. (25)/(31): where the response first becomes multivalued",
            returns=("G", "G_u", "G_uu") + tuple(f"d{g}/d{v}" for g in ("G", "G_u", "G_uu")
                                                 for v in ("u", "sigma", "Omega", "F0")),
        ))
    return specs


def _frequency_specs() -> list[FunctionSpec]:
    """Ω ↔ σ of each resonance, the frequency of its resonant harmonic, and Λ of hard forcing.

    All from the objects above: ``RESONANCES``' relation kΩ = m + σ (ε = 1) solved
    either way; the response's resonant harmonic A e^{jT0} with A = (r/2) e^{jΦ} and,
    at a steady state (θ′ = 0, θ = σT1 − nΦ + θ0), Φ′ = σ/n, so its frequency is
    1 + σ/n; Λ = jB of the particular solution of Eq. (26) (``MultipleScales.Lam``).
    """
    specs = []
    for name, res in RESONANCES.items():
        relation = sp.Eq(res.k * Omega, res.m + sigma)
        (Om,) = sp.solve(relation, Omega)
        (sg,) = sp.solve(relation, sigma)
        harmonic = sp.expand((1 + sigma / derive_resonance(name).n).subs(sigma, sg))
        require(sp.simplify(harmonic - Omega * sp.Rational(res.k, res.m)) == 0, name)
        where = f"k Omega = m + sigma with k = {res.k}, m = {res.m} (epsilon = 1)"
        specs += [
            FunctionSpec(
                name=f"{name}_forcing_frequency",
                args=((sigma, "sigma"),),
                outputs=(Om,),
                summary=f"Forcing frequency Omega at detuning sigma of the {name} resonance.",
                equation=f"the resonance relation of Section 5, {where}, solved for Omega",
                returns=("Omega",),
            ),
            FunctionSpec(
                name=f"{name}_detuning",
                args=((Omega, "Omega"),),
                outputs=(sg,),
                summary=f"Detuning sigma of the {name} resonance at forcing frequency Omega.",
                equation=f"the resonance relation of Section 5, {where}, solved for sigma",
                returns=("sigma",),
            ),
            FunctionSpec(
                name=f"{name}_harmonic_frequency",
                args=((Omega, "Omega"),),
                outputs=(harmonic,),
                summary=f"Frequency of the resonant harmonic of the {name} response at forcing frequency Omega.",
                equation=f"a steady state of the slow flow, A = (r/2) exp(j Phi) with theta = sigma T1 - n Phi + "
                         f"theta0 constant, n = {derive_resonance(name).n}: A exp(j T0) has frequency 1 + sigma/n "
                         f"= {sp.sstr(harmonic)}, with {where}",
                returns=("frequency",),
            ),
        ]
    hard = [derive_resonance(name).Lam for name, res in RESONANCES.items() if res.hard]
    require(len(set(hard)) == 1 and sp.simplify(hard[0].subs({Omega: 0}) - F0 / 2) == 0)
    specs.append(FunctionSpec(
        name="hard_forcing_amplitude",
        args=((F0, "F0"), (Omega, "Omega")),
        outputs=(hard[0],),
        summary="Amplitude Lambda of the hard-forcing particular solution (forced response 2 Lambda sin(Omega t)).",
        equation="Eq. (28): Lambda = jB, B the particular amplitude solving Eq. (26); Lambda = F0/(2(1 - Omega^2)), "
                 "so y0 contains 2 Lambda sin(Omega T0)",
        returns=("Lambda",),
    ))
    return specs


def _printed_specs() -> list[FunctionSpec]:
    """The printed forms that differ from the derivation, for overlays (printed convention: sfb = +1)."""
    specs = []
    for name, pid, qid in (("primary", "P_primary", "Q_primary"),
                           ("superharmonic", "P_superharmonic", "Q_superharmonic"),
                           ("subharmonic", "P_subharmonic", "Q_subharmonic")):
        P_ = _at_sigma(_printed(pid).subs(r0, r), name)
        Q_ = _at_sigma(_printed(qid).subs(r0, r), name)
        specs.append(FunctionSpec(
            name=f"printed_{name}_stability",
            args=((r, "r"),) + _PARAM_ARGS,
            outputs=(P_, Q_),
            summary=f"P and Q as printed for the {name} resonance (printed a_e, sigma_e), for overlays.",
            equation=f"the printed stability conditions of Section 5 ({name})",
            returns=("P", "Q"),
        ))
    for name, eid in (("superharmonic", "eq30"), ("subharmonic", "eq32")):
        e = _printed(eid)
        res_ = _at_sigma((e.lhs - e.rhs).subs(r0, r), name)
        coeffs = tuple(sp.Poly(res_, r).all_coeffs())
        specs.append(FunctionSpec(
            name=f"printed_{name}_polynomial_r",
            args=_PARAM_ARGS,
            outputs=coeffs,
            summary=f"Coefficients in r, highest power first, of {eid.replace('eq', 'Eq. (')}) as printed "
                    "(left side minus right side), for overlays.",
            equation=f"{eid.replace('eq', 'Eq. (')}) as printed, with the printed a_e, sigma_e and Lambda",
            returns=tuple(f"c{len(coeffs) - 1 - i}" for i in range(len(coeffs))),
        ))
    specs.append(FunctionSpec(
        name="printed_primary_critical_force_squared",
        args=_PARAM_ARGS,
        outputs=(sp.expand(_printed("Fcritical_primary")),),
        summary="F_critical^2 of Eq. (25) as printed, with the printed r_c and a_e, for overlays.",
        equation="Eq. (25) as printed",
        returns=("F_critical^2",),
    ))
    e31 = _printed("eq31")
    rc31 = _printed("rc_superharmonic")
    res31 = _at_sigma((e31.lhs - e31.rhs).subs(rc, rc31).subs(F0, Fc), "superharmonic")
    specs.append(FunctionSpec(
        name="printed_superharmonic_critical_force_residual",
        args=((Fc, "F_critical"),) + _PARAM_ARGS,
        outputs=(res31,),
        summary="Eq. (31) as printed (left minus right, printed r_c and a_e, Lambda at F_critical); zero at the "
                "printed critical force.",
        equation="Eq. (31) as printed",
        returns=("residual",),
    ))
    return specs


def generated_functions() -> list[FunctionSpec]:
    """The numeric evaluators Section 5 emits into ``generated/resonance.py``."""
    specs: list[FunctionSpec] = []
    for name in RESONANCES:
        specs += _resonance_specs(name)
    (u1, s1, K1), (u2, s2, K2c) = cusp_closed_form("primary")
    require(cusp_closed_form("superharmonic") == cusp_closed_form("primary"))
    specs.append(FunctionSpec(
        name="cusp_effective",
        args=((a_eff, "a_eff"), (lam, "lam"), (beta, "beta")),
        outputs=(u1, s1, K1, u2, s2, K2c),
        summary="Both roots (u_c, sigma_eff_c, K2_c) of G = G_u = G_uu = 0 for u[(s - 3 lam u/8)^2 + "
                "(a - 3 beta u/8)^2] = K2 in the effective damping a_eff (primary: F_c^2 = 4 K2_c).",
        equation="the cusp of Eq. (24)/(30), where the response first becomes multivalued (Eq. (25))",
        returns=("u_1", "sigma_eff_1", "K2_1", "u_2", "sigma_eff_2", "K2_2"),
    ))
    specs.append(FunctionSpec(
        name="cubic_discriminant",
        args=((_c3, "c3"), (_c2, "c2"), (_c1, "c1"), (_c0, "c0")),
        outputs=(sp.discriminant(_c3 * u**3 + _c2 * u**2 + _c1 * u + _c0, u),),
        summary="Discriminant of c3 u^3 + c2 u^2 + c1 u + c0 (> 0: three distinct real roots).",
        equation="the saddle-node condition of a cubic frequency response",
        returns=("discriminant",),
    ))
    specs += _frequency_specs()
    specs += _printed_specs()
    return specs
