"""Multiple scales to second order: the primary resonance with any ordering of the coefficients, delay exact.

Beyond the paper's Section 5 (first order, every coefficient O(ε)): each coefficient of a declared model
carries its order in ε (``ordering``: 1 or 2; the paper's default puts all at 1, a model with a quadratic
term puts the quadratic terms at 1 and everything else at 2, :func:`derive.declaration.default_ordering`),
and the expansion is carried one order further.  Every step is a SymPy operation on the previous one and
is checked with ``require``:

1. y = y0 + ε y1 + ε² y2 with three times T0 = t, T1 = εt, T2 = ε²t, d/dt = D0 + εD1 + ε²D2; the
   coefficients scaled by ε^p as the ordering says; the forcing F0 sin Ωt with Ω = 1 + ε^q σ (q the
   forcing's order: the detuning is as small as the forcing), Ωt = T0 + σT_q;
2. the delayed state is y(T0 − τ, T1 − ετ, T2 − ε²τ), exactly: the fast phase is shifted exactly
   (e^{jT0} → e^{j(T0−τ)}) and the slow arguments by the Taylor series exp(−τ(εD1 + ε²D2)) to ε²;
3. order ε⁰: y0 = A(T1, T2) e^{jT0} + c.c.;
4. order ε¹: the coefficient of e^{jT0} (secular) gives D1A; the other harmonics give y1 (its mean and
   second harmonic from quadratic terms, its third from cubic ones), which is checked to solve the order-ε¹
   equation;
5. order ε²: D1²A by the chain rule from D1A, the secular terms give D2A;
6. reconstitution: dA/dt = εD1A + ε²D2A at ε = 1 (Nayfeh 1985, 2005);
7. A = (r/2) e^{jΦ}, θ = σt − Φ − π/2 (as the first-order engine): the polar slow flow r' = f, θ' = g,
   checked free of Φ; the forcing enters linearly, so a steady state is linear in (cos θ, sin θ), solved
   by Cramer's rule, and cos²θ + sin²θ = 1 is the frequency response, a polynomial in u = r²;
8. stability from the Jacobian of (f, g) in (r, θ) at the steady state.

The hard-forced resonances (superharmonic, subharmonic: kΩ = m + σ, F0 at ε⁰) follow steps 1-7 with the order-ε⁰
particular solution B e^{jmT0/k} S + c.c. in y0, their slow flow emitted without the frequency response (qcar
solves its steady states): for the paper's model into generated/resonance2.py (:func:`hard_functions`), for a
declared model with smooth terms into its own ``resonance2_hard`` part (:func:`declared_hard_functions`), at
:func:`hard_ordering`, the primary's ordering with F0 at power 0.

Checks against independent results: at the paper's ordering the first-order part D1A is the first-order
engine's (``derive.multiple_scales``); for y'' + y + α2 y² + α3 y³ = 0 (α2 at ε, α3 at ε²) the free
backbone is Φ' = (9α3 − 10α2²) a²/24 (Nayfeh & Mook 1979, Eq. (4.2.32)), required in :func:`generated_functions`.

References
----------
A. H. Nayfeh, D. T. Mook, Nonlinear Oscillations, Wiley (1979), Sec. 4.2 (second order, quadratic and
cubic springs). A. H. Nayfeh, Resolving controversies in the application of the method of multiple scales
and the generalized method of averaging, Nonlinear Dyn. 40 (2005) 61 (reconstitution).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive import cache
from derive.checks import require
from derive.emit import FunctionSpec
from derive.symbols import F0, Omega, alpha, b1, b2, beta, lam, r, sfb, sigma, t, tau, y1, y1d, y2, y2d

GENERATED_NAME = "resonance2"

I = sp.I
E = sp.Symbol("E")                                  # e^{jT0}
S = sp.Symbol("S")                                  # e^{jσT_q}: the forcing's slow phase
A, Ab = sp.symbols("A Abar")                        # A(T1, T2) and its conjugate
A1, Ab1 = sp.symbols("A_1 Abar_1")                  # D1 A
A11, Ab11 = sp.symbols("A_11 Abar_11")              # D1² A
A2, Ab2 = sp.symbols("A_2 Abar_2")                  # D2 A
Phi_s = sp.Symbol("Phi", real=True)
theta = sp.Symbol("theta", real=True)
u = sp.Symbol("u", real=True)
_Y, _V, _Yd, _Vd, _Fs = sp.symbols("_Y _V _Yd _Vd _Fs")
Bs, Bbs = sp.symbols("B Bbar")                      # the particular amplitude of hard forcing
def _hard_table() -> dict:
    from derive.declaration import RESONANCES

    return {res.name: tuple(res.harmonic) for res in RESONANCES if res.forcing == "hard"}


HARD = _hard_table()
"""{name: (k, m)} of kΩ = m + σ for the hard-forced resonances, read from the declared resonances
(``derive.declaration.RESONANCES``: their resonant harmonic (k/m)Ω; the primary is k = m = 1, soft)."""
_CONJ = {Bs: Bbs, Bbs: Bs, A: Ab, Ab: A, A1: Ab1, Ab1: A1, A11: Ab11, Ab11: A11, A2: Ab2, Ab2: A2}
ORDER = 2
THETA_OFFSET = -sp.pi / 2


def conj(expr):
    """Complex conjugate for expressions in real parameters, E, S (unimodular) and A, Ā and their derivatives."""
    swapped = sp.sympify(expr).xreplace({**_CONJ, E: 1 / E, S: 1 / S})
    return sp.expand(swapped.xreplace({I: -I}))


def laurent(expr, var=E) -> dict:
    """{k: coefficient} of a Laurent polynomial in ``var``."""
    out: dict = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        c, k = term.as_coeff_exponent(var)
        require(not c.has(var) and k.is_Integer, f"not a Laurent polynomial in {var}: {term}")
        out[int(k)] = out.get(int(k), 0) + c
    return {k: sp.expand(v) for k, v in sorted(out.items()) if sp.expand(v) != 0}


# ------------------------------------------------------------------------------ truncated series in ε

def _mul(a, b):
    return [sp.expand(sum(a[i] * b[k - i] for i in range(k + 1))) for k in range(ORDER + 1)]


def _pow(a, n):
    out = [sp.Integer(1)] + [sp.Integer(0)] * ORDER
    for _ in range(n):
        out = _mul(out, a)
    return out


def _scale(a, p):
    """ε^p · a, truncated."""
    return [a[k - p] if k >= p else sp.Integer(0) for k in range(ORDER + 1)]


@dataclass(frozen=True)
class Operators:
    """D0, D1, D2 on expressions in E = e^{jT0/k}, S = e^{jσT_q/k}, A, Ā, A_1, … (S depends on T_q only)."""

    q: int
    k: int = 1

    def D0(self, f):
        return sp.expand(I * E * sp.diff(f, E) / self.k)

    def D1(self, f):
        require(not f.has(A11) and not f.has(Ab11) and not f.has(A2) and not f.has(Ab2),
                "D1 of a second derivative: beyond second order")
        out = sp.diff(f, A) * A1 + sp.diff(f, Ab) * Ab1 + sp.diff(f, A1) * A11 + sp.diff(f, Ab1) * Ab11
        if self.q == 1:
            out += sp.diff(f, S) * I * sigma * S / self.k
        return sp.expand(out)

    def D2(self, f):
        require(not f.has(A1, Ab1, A11, Ab11, A2, Ab2), "D2 of a slow derivative: beyond second order")
        out = sp.diff(f, A) * A2 + sp.diff(f, Ab) * Ab2
        if self.q == 2:
            out += sp.diff(f, S) * I * sigma * S / self.k
        return sp.expand(out)

    def d(self, ser):
        """d/dt = D0 + εD1 + ε²D2 on a truncated series."""
        out = [self.D0(c) for c in ser]
        for k in range(1, ORDER + 1):
            out[k] = sp.expand(out[k] + self.D1(ser[k - 1]))
        out[2] = sp.expand(out[2] + self.D2(ser[0]))
        return out

    def delayed(self, ser):
        """The series at (T0 − τ, T1 − ετ, T2 − ε²τ): exp(−τ(εD1 + ε²D2)) to ε², then e^{jT0} → e^{j(T0−τ)}."""
        out = list(ser)
        out[1] = sp.expand(out[1] - tau * self.D1(ser[0]))
        out[2] = sp.expand(out[2] - tau * self.D1(ser[1]) + tau**2 / 2 * self.D1(self.D1(ser[0]))
                           - tau * self.D2(ser[0]))
        return [sp.expand(c.xreplace({E: E * sp.exp(-I * tau / self.k)})) for c in out]


# ------------------------------------------------------------------------------ the expansion

@dataclass(frozen=True)
class SecondOrder:
    """The chain of results of the second-order primary resonance of one declared model and ordering."""

    ordering: tuple          # ((coefficient name, power), …)
    q: int                   # the forcing's (and detuning's) order
    D1A: sp.Expr             # in A, Ā, S
    D2A: sp.Expr             # in A, Ā, S
    y1: sp.Expr              # Laurent polynomial in E with coefficients in A, Ā
    W: sp.Expr               # 2 e^{−jΦ} dA/dt in r, θ (complex): r' = Re W, rΦ' = Im W
    f: sp.Expr               # r' = f(r, θ)
    g: sp.Expr               # θ' = g(r, θ)
    phase: tuple             # (N_c, N_s, D): cos θ = N_c/D, sin θ = N_s/D at a steady state
    G: sp.Expr               # frequency response N_c² + N_s² − D² in r (even)
    poly_u: tuple            # its coefficients in u = r², highest first
    jacobian: tuple          # ∂(f, g)/∂(r, θ), row by row
    mean: sp.Expr            # the zeroth harmonic of y1 in r
    second: sp.Expr          # |2 c_2| of y1 (amplitude of the second harmonic) in r
    third: sp.Expr           # |2 c_3| of y1 in r
    kind: str = "primary"    # the resonance kΩ = m + σ
    k: int = 1
    m: int = 1
    theta0: object = THETA_OFFSET   # θ = σt − mΦ + θ0


def _field_series(decl, powers: dict, ops: Operators, y_ser, m: int = 1):
    """The acceleration of the declared field on the series y (coefficients scaled by ε^p), truncated."""
    from derive.symbols import eps

    acc = decl.field()[1]
    scale = {c.symbol: eps ** powers[c.name] * c.symbol for c in decl.coefficients if c.name in powers}
    acc = sp.expand(acc.subs(scale, simultaneous=True))
    require(not acc.has(sp.Abs), "second order is derived for smooth terms only")
    acc = acc.xreplace({sp.sin(Omega * t): _Fs})
    require(not acc.has(t), "the forcing is not F0 sin(Omega t)")
    acc = acc.xreplace({y1: _Y, y2: _V, y1d: _Yd, y2d: _Vd})
    v_ser = ops.d(y_ser)
    series = {_Y: y_ser, _V: v_ser, _Yd: ops.delayed(y_ser), _Vd: ops.delayed(v_ser),
              _Fs: [sp.expand((E**m * S - 1 / (E**m * S)) / (2 * I))] + [sp.Integer(0)] * ORDER}
    gens = (eps, _Y, _V, _Yd, _Vd, _Fs)
    poly = sp.Poly(acc, *gens)
    total = [sp.Integer(0)] * (ORDER + 1)
    for monom, coeff in poly.terms():
        p = monom[0]
        if p > ORDER:
            continue
        term = [sp.expand(coeff)] + [sp.Integer(0)] * ORDER
        for g_, n in zip(gens[1:], monom[1:]):
            if n:
                term = _mul(term, _pow(series[g_], n))
        total = [sp.expand(a + b) for a, b in zip(total, _scale(term, p))]
    return total


def _solve_secular(expr, unknown):
    """The E¹ coefficient of a right-hand side set to zero, solved for ``unknown`` (coefficient −2j)."""
    c = sp.expand(expr)
    require(sp.expand(c.coeff(unknown) + 2 * I) == 0, "the secular terms are not −2j D A + …")
    rest = sp.expand(c - c.coeff(unknown) * unknown)
    require(not rest.has(unknown))
    return sp.expand(rest / (2 * I))


_MEMO: dict = {}


def derive_second_order(decl, ordering: tuple, kind: str = "primary") -> SecondOrder:
    """Steps 1-8 of the module docstring for the declared model ``decl`` and ``ordering`` ((name, power), …).

    Cached in this process and, under a digest of the terms and the ordering, in ``derive.cache``.
    """
    import hashlib

    what = (tuple((tm.coefficient.name, tm.monomial.text()) for tm in decl.terms), tuple(ordering), kind)
    if what not in _MEMO:
        digest = hashlib.sha256(repr(what).encode()).hexdigest()[:20]
        _MEMO[what] = cache.cached(f"derivation-multiple_scales2-{digest}", lambda: _derive(decl, tuple(ordering), kind))
    return _MEMO[what]


def slow_flow_only(decl, ordering: tuple, kind: str) -> tuple:
    """(f, g, D1A, D2A) of the second-order slow flow r' = f, θ' = g (θ = σt − mΦ + θ0), steps 1-7 only: no
    frequency response (whose polynomial is too large to emit for the hard-forced resonances of the paper's
    model; qcar solves their steady states numerically from (f, g)). Cached as :func:`derive_second_order`."""
    import hashlib

    what = (tuple((tm.coefficient.name, tm.monomial.text()) for tm in decl.terms), tuple(ordering), kind, "flow")
    if what not in _MEMO:
        digest = hashlib.sha256(repr(what).encode()).hexdigest()[:20]
        _MEMO[what] = cache.cached(f"derivation-multiple_scales2-{digest}",
                                   lambda: _derive(decl, tuple(ordering), kind, response=False))
    return _MEMO[what]


def hard_ordering(decl, overrides=None) -> tuple:
    """The ordering of the hard-forced resonances: the primary's (its default, or with a model file's
    ``overrides`` {name: power}, ``derive.declaration.ordering_with``), with F0 O(1) (power 0)."""
    from derive.declaration import ordering_with

    return tuple((n, 0 if n == "F0" else p) for n, p in ordering_with(decl, overrides))


def _polar_W(D, k, m, theta0):
    """(Re, Im) of 2 e^{−jΦ} D at A = (r/2)e^{jΦ}, S = e^{j(θ − θ0 + mΦ)/k}, checked free of Φ."""
    polar = {A: r / 2 * sp.exp(I * Phi_s), Ab: r / 2 * sp.exp(-I * Phi_s),
             S: sp.exp(I * (theta - theta0 + m * Phi_s) / k)}
    W = sp.expand(sp.expand(2 * sp.exp(-I * Phi_s) * D.xreplace(polar)), power_exp=True)
    require(not W.has(Phi_s), "the phase Φ does not drop out")
    re_, im_ = _re_im(_trig(W, k))
    return _back(re_, k), _back(im_, k)


def check_first_order_hard(decl, ordering, kind) -> None:
    """D1A of a hard-forced resonance is the first-order engine's modulation equation with Ω at the exact
    resonance m/k (the consistent reading: the detuning enters through the slow phase S, not through Λ)."""
    from derive import multiple_scales as ms1

    k, m = HARD[kind]
    _, _, D1A, _ = slow_flow_only(decl, ordering, kind)
    one = ms1.derive_resonance(kind)
    sec = sp.expand(one.secular.subs(ms1.Lambda, one.Lam).subs(Omega, sp.Rational(m, k)))

    def to_S(x):
        b = sp.expand(x / (I * sigma * ms1.T1 / k))
        return S ** int(b) if b.is_Integer else sp.exp(x)
    sec = sec.replace(sp.exp, to_S)
    D1A_1 = sp.solve(sec, ms1.Ap)[0].xreplace({ms1.Asym: A, ms1.Absym: Ab})
    require(sp.expand(D1A_1 - D1A) == 0, f"the first-order part of the {kind} resonance differs from "
                                         "derive.multiple_scales")


def hard_functions(decl, args, kind, overrides=None) -> list:
    """The emitted second-order slow flow of a hard-forced resonance: (f, g), its Jacobian and its first- and
    second-order rates (for the steady states, solved numerically by qcar), at :func:`hard_ordering` (``overrides``:
    a model file's ``[ordering]``)."""
    k, m = HARD[kind]
    ordering = hard_ordering(decl, overrides)
    f, g, D1A, D2A = slow_flow_only(decl, ordering, kind)
    rt = ((r, "r"), (theta, "theta"))
    jac = tuple(sp.expand(x) for x in (sp.diff(f, r), sp.diff(f, theta), sp.diff(g, r), sp.diff(g, theta)))
    w1 = _polar_W(D1A, k, m, 0)
    rates = w1 + (f, sp.expand(r * (sigma - g) / m))
    order_text = ", ".join(f"{n}: eps^{p}" for n, p in ordering)
    eq = (f"second-order multiple scales with reconstitution, {kind} resonance {k} Omega = {m} + sigma, Omega at "
          f"{m}/{k} in the particular solution, delay exact (ordering {order_text})")
    theta_text = f"theta = sigma t - {m} Phi" if m != 1 else "theta = sigma t - Phi"
    return [
        FunctionSpec(name=f"{kind}2_slow_flow", args=rt + args, outputs=(f, g),
                     summary=f"Second-order polar slow flow (r', theta') of the {kind} resonance, {theta_text}.",
                     equation=eq, returns=("dr/dt", "dtheta/dt")),
        FunctionSpec(name=f"{kind}2_jacobian", args=rt + args, outputs=jac,
                     summary=f"Jacobian of the second-order {kind} slow flow in (r, theta), row by row.",
                     equation=eq, returns=("dr'/dr", "dr'/dtheta", "dtheta'/dr", "dtheta'/dtheta")),
        FunctionSpec(name=f"{kind}2_rates", args=rt + args, outputs=rates,
                     summary="(Re, Im) of 2 exp(-j Phi) dA/dt from D1A alone and from D1A + D2A (r' and r Phi' of "
                             "first and of second order).",
                     equation=eq, returns=("dr/dt first", "r dPhi/dt first", "dr/dt", "r dPhi/dt")),
    ]


def _derive(decl, ordering: tuple, kind: str = "primary", response: bool = True):
    powers = dict(ordering)
    for name, p in powers.items():
        require(p in (1, 2) or (name == "F0" and p == 0 and kind in HARD),
                f"the order of {name} in ε is {p}: second order takes 1 or 2 (and F0 0 for hard forcing)")
    k, m = HARD.get(kind, (1, 1))
    hard = kind in HARD
    require(hard == (powers["F0"] == 0), "hard forcing is F0 at power 0, soft at 1 or 2")
    q = powers["F0"] if not hard else max(p for n, p in powers.items() if n != "F0")
    ops = Operators(q, k)
    zero = sp.Integer(0)
    y0 = A * E**k + Ab / E**k
    if hard:
        # the particular solution of order ε⁰, B e^{jmT0/k} S + c.c., B from the coefficient of E^m
        trial = y0 + Bs * E**m * S + Bbs / (E**m * S)
        res0 = sp.expand(ops.d(ops.d([trial, zero, zero]))[0] - _field_series(decl, powers, ops,
                                                                                 [trial, zero, zero], m)[0])
        L0 = laurent(res0)
        B = sp.solve(L0[m].coeff(S), Bs)[0]
        require(sp.expand(conj(B) - sp.solve(L0[-m].coeff(1 / S), Bbs)[0]) == 0, "B̄ is not B's conjugate")
        y0 = sp.expand(trial.xreplace({Bs: B, Bbs: conj(B)}))
    ser0 = [y0, zero, zero]
    require(not laurent(sp.expand(ops.d(ops.d(ser0))[0] - _field_series(decl, powers, ops, ser0, m)[0])),
            "y0 does not solve the order-ε⁰ equation")
    # orders ε⁰ and ε¹ with y = y0
    y_ser = [y0, zero, zero]
    acc = _field_series(decl, powers, ops, y_ser, m)
    d2 = ops.d(ops.d(y_ser))
    res = [sp.expand(a - b) for a, b in zip(d2, acc)]         # D²y − acc: order n is (D0² + 1) y_n − R_n
    require(sp.expand(res[0]) == 0, "y0 does not solve the order-ε⁰ equation")
    R1 = laurent(-res[1])
    D1A = _solve_secular(R1.get(k, zero), A1)
    require(sp.expand(conj(R1.get(k, zero)) - R1.get(-k, zero)) == 0, "the e^{−jT0} terms are not the conjugate")
    require(not D1A.has(A1, Ab1, E), "D1A is not a function of A, Ā, S")
    y1 = zero
    for j, c in R1.items():
        if abs(j) != k:
            require(not c.has(A1, Ab1) and (hard or not c.has(S)),
                    "a non-resonant harmonic of order ε¹ depends on D1A (or on the soft forcing)")
            y1 += c / (1 - sp.Rational(j, k) ** 2) * E**j
    y1 = sp.expand(y1)
    require(sp.expand(conj(y1) - y1) == 0, "y1 is not real")
    # y1 solves (D0² + 1) y1 = R1 with the secular terms removed
    chk = laurent(sp.expand(ops.D0(ops.D0(y1)) + y1 - sum(c * E**j for j, c in R1.items() if abs(j) != k)))
    require(not chk, "y1 does not solve the order-ε¹ equation")
    # order ε² with y = y0 + ε y1
    y_ser = [y0, y1, zero]
    acc = _field_series(decl, powers, ops, y_ser, m)
    d2 = ops.d(ops.d(y_ser))
    res = [sp.expand(a - b) for a, b in zip(d2, acc)]
    require(sp.expand(res[0]) == 0)
    first = {A1: D1A, Ab1: conj(D1A)}
    require(sp.expand(res[1].xreplace(first)) == 0, "order ε¹ is not solved by y1 and D1A")
    D11A = sp.expand(ops.D1(D1A).xreplace(first))
    second = {A11: D11A, Ab11: conj(D11A), **first}
    R2 = laurent(sp.expand(-res[2]).xreplace(second))
    D2A = _solve_secular(R2.get(k, zero), A2)
    require(sp.expand(conj(R2.get(k, zero)) - R2.get(-k, zero)) == 0, "order ε²: e^{−jT0} terms not conjugate")
    require(not D2A.has(A1, Ab1, A11, Ab11, A2, Ab2, E), "D2A is not a function of A, Ā, S")
    # reconstitution and polar form
    dA = sp.expand(D1A + D2A)
    theta0 = sp.Integer(0) if hard else THETA_OFFSET
    polar = {A: r / 2 * sp.exp(I * Phi_s), Ab: r / 2 * sp.exp(-I * Phi_s),
             S: sp.exp(I * (theta - theta0 + m * Phi_s) / k)}
    W = sp.expand(sp.expand(2 * sp.exp(-I * Phi_s) * dA.xreplace(polar)), power_exp=True)
    require(not W.has(Phi_s), "the phase Φ does not drop out of the slow flow")
    Wp = _trig(W, k)
    re_, im_ = _re_im(Wp)
    if not response:
        return (_back(re_, k), _back(sp.expand(sigma - m * im_ / r), k), D1A, D2A)
    f = re_
    g = sp.expand(sigma - m * im_ / r)             # θ = σt − mΦ + θ0
    # steady state: W = P0 + P1 e^{jθ} + P₋₁ e^{−jθ}, linear in c = cos θ, s = sin θ
    Z = sp.Symbol("Z")
    WZ = laurent(Wp.xreplace({sp.cos(theta): (Z + 1 / Z) / 2, sp.sin(theta): (Z - 1 / Z) / (2 * I)}), Z)
    require(set(WZ) <= {-1, 0, 1} and not any(v.has(theta) for v in WZ.values()),
            "the slow flow is not linear in the forcing phase e^{±jθ}")
    cth, sth = sp.symbols("c_theta s_theta", real=True)
    lin = sp.expand(WZ.get(0, 0) + WZ.get(1, 0) * (cth + I * sth) + WZ.get(-1, 0) * (cth - I * sth))
    require(sp.expand(lin.xreplace({cth: sp.cos(theta), sth: sp.sin(theta)}) - Wp) == 0,
            "the linear form in (cos θ, sin θ) is not the slow flow")
    lr, li = _re_im(lin)
    eqs = [lr, sp.expand(li - r * sigma / m)]
    M = sp.Matrix([[sp.diff(e, v) for v in (cth, sth)] for e in eqs])
    require(all(sp.diff(M[i, j], v) == 0 for i in range(2) for j in range(2) for v in (cth, sth)))
    rhs = sp.Matrix([-e.subs({cth: 0, sth: 0}) for e in eqs])
    Dm = _reduce(sp.expand(M.det()))
    Nc = _reduce(sp.expand(sp.Matrix([[rhs[0], M[0, 1]], [rhs[1], M[1, 1]]]).det()))
    Ns = _reduce(sp.expand(sp.Matrix([[M[0, 0], rhs[0]], [M[1, 0], rhs[1]]]).det()))
    for e in eqs:   # Cramer: D·e(N_c/D, N_s/D) = 0 identically
        require(_reduce(sp.expand(sp.diff(e, cth) * Nc + sp.diff(e, sth) * Ns + Dm * e.subs({cth: 0, sth: 0})))
                == 0, "Cramer's rule does not solve the steady state")
    gens = _gens(decl)
    Pn, Ps, Pd = (sp.Poly(x, *gens) for x in (Nc, Ns, Dm))
    PG = _reduce_poly(Pn**2 + Ps**2 - Pd**2)
    by_r: dict = {}
    for monom, c in PG.terms():
        require(monom[0] % 2 == 0, "the frequency response is not even in r")
        by_r.setdefault(monom[0] // 2, []).append((monom[1:], c))
    deg = max(by_r)
    poly_u = tuple(_back(sp.Poly.from_dict(dict(by_r[j]), *gens[1:]).as_expr(), k) if j in by_r else sp.Integer(0)
                   for j in range(deg, -1, -1))
    G = _back(PG.as_expr(), k)
    at = {x: sp.Rational(7 + 3 * i, 5 + 2 * i) for i, x in enumerate(sorted(G.free_symbols - {tau, sfb},
                                                                          key=sp.default_sort_key))}
    for sgn in (1, -1):
        at.update({sfb: sgn, tau: sp.Rational(2, 5)})
        require(sp.N(G.xreplace(at) - sum(c.xreplace(at) * (at[r] ** 2) ** (deg - i) for i, c in enumerate(poly_u)),
                     30) == 0 or abs(sp.N(G.xreplace(at) - sum(c.xreplace(at) * (at[r] ** 2) ** (deg - i)
                                                              for i, c in enumerate(poly_u)), 30)) < 1e-20,
                "the polynomial in u does not reproduce G")
    f, g = _back(_reduce(f), k), sp.expand(_back(_reduce(sp.expand(r * g)), k) / r)
    jac = (sp.diff(f, r), sp.diff(f, theta), sp.diff(g, r), sp.diff(g, theta))
    # harmonics of y1 at A = (r/2) e^{jΦ}
    L1 = laurent(y1)
    amp = {A: r / 2, Ab: r / 2}
    if hard:        # the harmonics of y1 beside the resonant one also carry the forcing's phase: not emitted
        mean = second = third = sp.Integer(0)
    else:
        mean = _back(_reduce(_trig(L1.get(0, zero).xreplace(amp))))
        second = _modulus(L1.get(2, zero).xreplace(amp))
        third = _modulus(L1.get(3, zero).xreplace(amp))
    return SecondOrder(ordering=tuple(ordering), q=q, D1A=D1A, D2A=D2A, y1=y1, W=W, f=f, g=g,
                       phase=tuple(_back(x, k) for x in (Nc, Ns, Dm)), G=G, poly_u=poly_u,
                       jacobian=tuple(sp.expand(j) for j in jac), mean=mean, second=second, third=third,
                       kind=kind, k=k, m=m, theta0=theta0)


ct, st = sp.symbols("c_tau s_tau", real=True)       # cos τ, sin τ as polynomial variables


def _trig(expr, k=1):
    """e^{±jnτ/k} → (c ± j s)^n with c = cos(τ/k), s = sin(τ/k), e^{±jnθ} → (cos θ ± j sin θ)^n: a polynomial in
    I, c, s, cos θ, sin θ."""
    def rep(x):
        n = sp.expand(x * k / (I * tau))
        if n.is_Integer:
            return (ct + sp.sign(n) * I * st) ** abs(int(n))
        n = sp.expand(x / (I * theta))
        require(n.is_Integer, f"an exponential e^{{{x}}} the slow flow should not have")
        return (sp.cos(theta) + sp.sign(n) * I * sp.sin(theta)) ** abs(int(n))
    out = sp.expand(sp.expand(expr).replace(sp.exp, rep))
    require(not out.has(sp.exp))
    return out


def _gens(decl) -> tuple:
    return (r, sigma, F0, ct, st, sfb, b1, b2, sp.cos(theta), sp.sin(theta)) + tuple(
        c.symbol for c in decl.term_coefficients)


def _reduce_poly(P):
    """sin²τ = 1 − cos²τ and sfb² = 1 on a Poly whose generators include st, ct, sfb."""
    gens = P.gens
    i_st, i_ct, i_sf = gens.index(st), gens.index(ct), gens.index(sfb)
    groups: dict = {}
    for monom, c in P.terms():
        m = list(monom)
        k = m[i_st] // 2
        m[i_st] %= 2
        m[i_sf] %= 2
        groups.setdefault(k, {})
        groups[k][tuple(m)] = groups[k].get(tuple(m), 0) + c
    out = sp.Poly(0, *gens)
    one_minus = sp.Poly(1 - ct**2, *gens)
    for k, d in groups.items():
        out += sp.Poly.from_dict(d, *gens) * one_minus**k
    return out


def _reduce(expr):
    """:func:`_reduce_poly` on an expression polynomial in c_τ, s_τ, sfb (and anything else)."""
    expr = sp.expand(expr)
    if expr == 0:
        return sp.Integer(0)
    extra = sorted(expr.free_symbols - {st, ct, sfb}, key=sp.default_sort_key)
    trig = sorted({a for a in expr.atoms(sp.cos, sp.sin)}, key=sp.default_sort_key)
    return _reduce_poly(sp.Poly(expr, st, ct, sfb, *extra, *trig)).as_expr()


def _back(expr, k=1):
    return sp.expand(sp.sympify(expr).xreplace({ct: sp.cos(tau / k), st: sp.sin(tau / k)}))


def first_order_part(so: SecondOrder) -> tuple:
    """(Re, Im) of 2 e^{−jΦ} D1A in r, θ: the order-ε part of (r', rΦ')."""
    polar = {A: r / 2 * sp.exp(I * Phi_s), Ab: r / 2 * sp.exp(-I * Phi_s),
             S: sp.exp(I * (theta - so.theta0 + so.m * Phi_s) / so.k)}
    W1 = sp.expand(sp.expand(2 * sp.exp(-I * Phi_s) * so.D1A.xreplace(polar)), power_exp=True)
    require(not W1.has(Phi_s), "the phase Φ does not drop out of the first-order part")
    re_, im_ = _re_im(_trig(W1, so.k))
    return _back(_reduce(re_), so.k), _back(_reduce(im_), so.k)


def _rates(so: SecondOrder) -> tuple:
    """(r', rΦ') of the whole second-order flow: (f, r(σ − g))."""
    return so.f, sp.expand(r * (sigma - so.g) / so.m)


def _modulus(c):
    """2|c| for a coefficient c in real symbols and e^{±jτ} (the amplitude of a harmonic 2|c| cos(…))."""
    re_, im_ = _re_im(_trig(c))
    return sp.sqrt(_back(_reduce(sp.expand(4 * (re_**2 + im_**2)))))


def _re_im(expr):
    """Real and imaginary parts of a polynomial in I, e^{±jx} with real symbols."""
    expr = sp.expand(sp.expand(expr).replace(sp.exp, lambda x: sp.cos(x / I) + I * sp.sin(x / I)))
    im_ = expr.coeff(I)
    re_ = sp.expand(expr - im_ * I)
    require(not re_.has(I) and not im_.has(I), "not a polynomial in I with real coefficients")
    return re_, sp.expand(im_)


# ------------------------------------------------------------------------------ checks and emission

def backbone(decl, ordering) -> sp.Expr:
    """The free backbone: Φ' of the unforced, undamped, feedback-free slow flow, as a function of r."""
    so = derive_second_order(decl, tuple(ordering))
    free = {F0: 0, b1: 0, b2: 0}
    free.update({c.symbol: 0 for c in decl.term_coefficients if any(
        tm.coefficient is c and tm.monomial.j % 2 == 1 for tm in decl.terms)})   # odd in v: damping
    return _free_phi(so, free)


def _free_phi(so: SecondOrder, free: dict) -> sp.Expr:
    W = _trig(sp.expand(so.W.xreplace(free)))
    re_, im_ = _re_im(W)
    require(sp.expand(re_) == 0, "the free conservative oscillation changes its amplitude")
    return sp.expand(im_ / r)


def check_nayfeh_mook() -> None:
    """Require the free backbone of y'' + y + α2 y² + α3 y³ = 0 to be Ω = 1 + (9α3 − 10α2²) a²/24."""
    from derive.declaration import Coefficient, Declaration, Monomial, Term

    a2, a3 = sp.symbols("a2 a3", real=True)
    decl = Declaration("quadratic and cubic spring", (
        Term(Coefficient("a2", a2, "$a_2$", "quadratic stiffness"), Monomial(i=2)),
        Term(Coefficient("a3", a3, "$a_3$", "cubic stiffness"), Monomial(i=3))))
    ordering = (("a2", 1), ("a3", 2), ("b1", 2), ("b2", 2), ("F0", 2))
    phi = backbone(decl, ordering)
    # Nayfeh & Mook (1979) Eq. (4.2.32): ω = 1 + (9α3 − 10α2²) a²/24 — a textbook result, the check
    require(sp.expand(phi - (9 * a3 - 10 * a2**2) * r**2 / 24) == 0,
            "the second-order backbone is not Nayfeh & Mook's 1 + (9α3 − 10α2²)a²/24")


def paper_ordering():
    from derive.declaration import PAPER, default_ordering

    return default_ordering(PAPER)


def check_first_order_part(decl, ordering) -> None:
    """At the paper's ordering, D1A is the first-order engine's modulation equation (derive.multiple_scales)."""
    from derive import multiple_scales as ms1

    so = derive_second_order(decl, tuple(ordering))
    sec = ms1.derive_resonance("primary").secular
    D1A_1 = sp.solve(sec, ms1.Ap)[0].subs(sp.exp(I * sigma * ms1.T1), S).xreplace({ms1.Asym: A, ms1.Absym: Ab})
    require(sp.expand(D1A_1 - so.D1A) == 0, "the first-order part differs from derive.multiple_scales")


def _nested(expr):
    """``expr`` as a sum over the powers of F0, then σ, then each other variable, recursively: no sum of more than
    some dozens of terms (the emitted statements stay shallow enough for Python's own tools, whose recursion
    follows a sum's length)."""
    expr = sp.expand(expr)
    atoms = sorted(expr.atoms(sp.cos, sp.sin), key=sp.default_sort_key)
    rest = sorted(expr.free_symbols - {F0, sigma, tau}, key=sp.default_sort_key)
    out = _nest(expr, [v for v in (F0, sigma) if expr.has(v)] + rest + atoms)
    require(sp.expand(out - expr) == 0, "nesting changed the expression")
    return out


def _nest(expr, gens):
    if not gens or not expr.has(gens[0]):
        return _nest(expr, gens[1:]) if gens else expr
    v = gens[0]
    groups = sp.collect(expr, v, evaluate=False)
    return sp.Add(*(k * _nest(sp.expand(c), gens[1:]) for k, c in groups.items()))


def second_order_functions(decl, ordering, args, prefix: str = "primary2") -> list:
    """The emitted evaluators of the second-order primary resonance (``args``: ((symbol, name), …) after r, θ)."""
    so = derive_second_order(decl, tuple(ordering))
    order_text = ", ".join(f"{n}: eps^{p}" for n, p in ordering)
    eq = (f"second-order multiple scales with reconstitution, primary resonance Omega = 1 + sigma, delay exact "
          f"(ordering {order_text})")
    deg = len(so.poly_u) - 1
    rt = ((r, "r"), (theta, "theta"))
    return [
        FunctionSpec(name=f"{prefix}_polynomial", args=args, outputs=tuple(_nested(c) for c in so.poly_u),
                     summary="Coefficients, highest power first, of the second-order frequency response as a "
                             "polynomial in u = r^2 (cos^2 theta + sin^2 theta = 1 at a steady state, times D^2).",
                     equation=eq, returns=tuple(f"c{deg - k}" for k in range(deg + 1))),
        FunctionSpec(name=f"{prefix}_phase", args=((r, "r"),) + args, outputs=tuple(_nested(c) for c in so.phase),
                     summary="(N_c, N_s, D) of a steady state of amplitude r: cos theta = N_c/D, sin theta = N_s/D.",
                     equation=eq + "; the steady state is linear in (cos theta, sin theta), Cramer's rule",
                     returns=("N_c", "N_s", "D")),
        FunctionSpec(name=f"{prefix}_slow_flow", args=rt + args, outputs=(so.f, so.g),
                     summary="Second-order polar slow flow (r', theta'), theta = sigma t - Phi - pi/2.",
                     equation=eq, returns=("dr/dt", "dtheta/dt")),
        FunctionSpec(name=f"{prefix}_jacobian", args=rt + args, outputs=so.jacobian,
                     summary="Jacobian of the second-order slow flow in (r, theta), row by row.",
                     equation=eq, returns=("dr'/dr", "dr'/dtheta", "dtheta'/dr", "dtheta'/dtheta")),
        FunctionSpec(name=f"{prefix}_rates", args=rt + args, outputs=first_order_part(so) + _rates(so),
                     summary="(Re, Im) of 2 exp(-j Phi) dA/dt from D1A alone (the order-epsilon part) and from "
                             "D1A + D2A: r' and r Phi' of first and of second order, to judge where the second-order "
                             "part is small.",
                     equation=eq, returns=("dr/dt first", "r dPhi/dt first", "dr/dt", "r dPhi/dt")),
        FunctionSpec(name=f"{prefix}_harmonics", args=((r, "r"),) + args, outputs=(so.mean, so.second, so.third),
                     summary="The order-epsilon harmonics of the response at amplitude r: its mean (zeroth "
                             "harmonic), the amplitudes of its second and third harmonics.",
                     equation=eq + "; y1, the particular solution of the order-epsilon equation",
                     returns=("mean", "second", "third")),
    ]


_PAPER_ARGS = ((sigma, "sigma"), (Omega, "Omega"), (F0, "F0"), (tau, "tau"), (b1, "b1"), (b2, "b2"),
               (lam, "lam"), (alpha, "alpha"), (beta, "beta"), (sfb, "feedback_sign"))


def declared_args(decl) -> tuple:
    """((symbol, name), …) of a declared model's second-order evaluators after r (and θ)."""
    coefs = tuple((c.symbol, c.name) for c in decl.term_coefficients)
    return ((sigma, "sigma"), (F0, "F0")) + coefs + ((b1, "b1"), (b2, "b2"), (tau, "tau"), (sfb, "feedback_sign"))


def generated_functions() -> list[FunctionSpec]:
    """generated/resonance2.py: the paper's primary resonance to second order at the paper's ordering."""
    from derive.declaration import PAPER

    check_nayfeh_mook()
    ordering = paper_ordering()
    check_first_order_part(PAPER, ordering)
    specs = second_order_functions(PAPER, ordering, _PAPER_ARGS)
    for kind in HARD:
        check_first_order_hard(PAPER, hard_ordering(PAPER), kind)
        specs += hard_functions(PAPER, _PAPER_ARGS, kind)
    return specs


def generated_tables(decl=None, ordering=None) -> dict:
    """The constants beside the evaluators: ORDER (2) and ORDERING {coefficient: power of ε} (default: the paper's;
    ``ordering``: a model file's overrides of the declared model's default, ``derive.declaration.ordering_with``)."""
    from derive.declaration import PAPER, ordering_with

    decl = decl if decl is not None else PAPER
    out = {"ORDER": ORDER, "ORDERING": dict(ordering_with(decl, ordering))}
    if decl is PAPER:
        out["ORDERING_HARD"] = dict(hard_ordering(decl))
    return out


def declared_hard_tables(decl, ordering=None) -> dict:
    """The constants beside a declared model's hard-forced evaluators: ORDER (2) and ORDERING_HARD {coefficient:
    power of ε} (:func:`hard_ordering`, with a model file's overrides ``ordering``)."""
    return {"ORDER": ORDER, "ORDERING_HARD": dict(hard_ordering(decl, ordering))}


def declared_hard_functions(decl, ordering=None) -> list:
    """The second-order evaluators of a declared model's hard-forced resonances (superharmonic, subharmonic; smooth
    terms only) at :func:`hard_ordering`, the arguments those of :func:`declared_args`.

    Derived apart from the primary's (:func:`declared_functions`): for the paper's terms both take 16 s cold
    (benchmarks/results/bench_declared_hard.md), which the primary's analyses need not wait for."""
    specs = []
    for kind in HARD:
        specs += hard_functions(decl, declared_args(decl), kind, ordering)
    return specs


def declared_functions(decl, ordering=None) -> list:
    """The second-order evaluators of a declared model (smooth terms only) at its default ordering, or with a model
    file's overrides ``ordering`` {name: power} (``derive.declaration.ordering_with``)."""
    from derive.declaration import ordering_with

    return second_order_functions(decl, ordering_with(decl, ordering), declared_args(decl))


def rederived() -> dict:
    """No printed entries: second order is beyond the paper."""
    return {}
