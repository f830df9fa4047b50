"""Section 3: linear stability of the delayed feedback, Eqs. (9)-(12), derived from Eq. (5).

The steps, each a SymPy operation on the previous result with its identity
asserted:

1. the vector field of Eq. (5) (``derive.model.field``, feedback sign ``sfb``
   kept symbolic) with F0 = 0 has the equilibrium y = 0;
2. its Jacobians with respect to the current state (A0) and the delayed state
   (A1) at y = 0 give the linear DDE  ẏ = A0 y(t) + A1 y(t−τ); the remainder
   is of third order;
3. the exponential solution y = v e^{μt} gives det(μI − A0 − A1 e^{−μτ}) = 0,
   the characteristic quasi-polynomial of Eq. (9) (the paper's λ is ``mu``);
4. μ = 0 gives the static boundary, Eq. (10);
5. μ = i s split into real and imaginary parts gives the linear system of
   Eq. (11) in (b1, b2);
6. Cramer's rule gives the Hopf (D-subdivision) curves b1(s), b2(s), Eq. (12);
   b2 is rewritten with sinc(sτ) = sin(sτ)/(sτ) so that it is regular at s = 0,
   where the Cramer determinant Δ = −s vanishes.

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.emit import FunctionSpec
from derive.model import field
from derive.rederived import Rederived
from derive.symbols import (
    Delta, Delta1, Delta2, F0, alpha, b1, b2, mu, s, sfb, t, tau, y1, y1d, y2, y2d,
)
from derive.cache import persistent
from derive.checks import require

GENERATED_NAME = "stability"

_STATE = (y1, y2)
_DELAYED = (y1d, y2d)
_ORIGIN = {y1: 0, y2: 0, y1d: 0, y2d: 0}


def _unit_sign(expr):
    """Reduce powers of sfb with sfb² = 1 (sfb = ±1), checking the result at both signs."""
    out = sp.expand(sp.sympify(expr).replace(
        lambda e: e.is_Pow and e.base == sfb and e.exp.is_integer,
        lambda e: sfb ** (int(e.exp) % 2)))
    for sign in (1, -1):
        require(sp.simplify((out - expr).subs(sfb, sign)) == 0)
    return out


@dataclass(frozen=True)
class Section3:
    """The chain of Section 3 results."""

    A0: sp.Matrix            # ∂f/∂y at y = 0
    A1: sp.Matrix            # ∂f/∂y(t−τ) at y = 0
    char: sp.Expr            # det(mu I − A0 − A1 e^{−mu tau}), Eq. (9) as a residual
    eq9: sp.Eq               # polynomial part = exponential part
    eq10: sp.Eq              # b1 on the mu = 0 boundary
    eq11: tuple              # (imaginary part, real part) as linear equations in b1, b2
    system: tuple            # (M, r): M (b1, b2)^T = r, rows (imaginary, real)
    dets: dict               # {Delta, Delta1, Delta2}: Cramer determinants of `system`
    hopf: tuple              # (b1(s), b2(s)), Eq. (12)
    hopf_regular: tuple      # the same, b2 written with sinc (regular at s = 0)


@persistent
def derive_section3() -> Section3:
    """Derive Eqs. (9)-(12) from the model's vector field and assert each step.

    Returns
    -------
    Section3
    """
    f = sp.Matrix(field(feedback_sign=sfb)).subs(F0, 0)
    # 1. y = 0 is an equilibrium of the unforced system (for every t).
    require(sp.simplify(f.subs(_ORIGIN)) == sp.zeros(2, 1))

    # 2. Linear part; what is left over is of order three (cubic stiffness and damping).
    A0 = f.jacobian(_STATE).subs(_ORIGIN)
    A1 = f.jacobian(_DELAYED).subs(_ORIGIN)
    h = sp.Symbol("h")
    scaled = {v: h * v for v in _STATE + _DELAYED}
    vec = sp.Matrix(_STATE)
    vec_d = sp.Matrix(_DELAYED)
    rest = sp.expand((f - A0 * vec - A1 * vec_d).subs(scaled, simultaneous=True))
    for comp in rest:
        require(comp == 0 or sp.Poly(comp, h).monoms() == [(3,)], "the remainder is not of third order")

    # 3. y = v exp(mu t): the linear DDE becomes M(mu) v = 0, so det M(mu) = 0.
    E = sp.exp(-mu * tau)
    Mmu = mu * sp.eye(2) - A0 - A1 * E
    vsym = sp.Matrix(sp.symbols("v_1 v_2"))
    trial = {y1: vsym[0] * sp.exp(mu * t), y2: vsym[1] * sp.exp(mu * t),
             y1d: vsym[0] * sp.exp(mu * (t - tau)), y2d: vsym[1] * sp.exp(mu * (t - tau))}
    lin_rhs = (A0 * vec + A1 * vec_d).subs(trial, simultaneous=True)
    residual = sp.Matrix([mu * trial[y1], mu * trial[y2]]) - lin_rhs
    require(sp.simplify(residual - Mmu * vsym * sp.exp(mu * t)) == sp.zeros(2, 1))
    char = sp.expand(Mmu.det())
    # Split into the part free of the delay term and the part proportional to it.
    Esym = sp.Symbol("E")
    with_e = char.subs(E, Esym)
    require(sp.Poly(with_e, Esym).degree() == 1)
    poly_part = with_e.coeff(Esym, 0)
    delay_part = -with_e.coeff(Esym, 1) * E
    require(sp.expand(poly_part - delay_part - char) == 0)
    eq9 = sp.Eq(poly_part, sp.factor(delay_part))

    # 4. A zero root.
    at0 = char.subs(mu, 0)
    b1_static = sp.solve(at0, b1)
    require(len(b1_static) == 1)
    eq10 = sp.Eq(b1, _unit_sign(b1_static[0]))

    # 5. mu = i s with s real: real and imaginary parts, linear in (b1, b2).
    re_part, im_part = sp.expand_complex(char.subs(mu, sp.I * s)).as_real_imag()
    require(sp.simplify(sp.expand_complex(re_part + sp.I * im_part - char.subs(mu, sp.I * s))) == 0)
    Msys, rsys = sp.linear_eq_to_matrix([im_part, re_part], [b1, b2])
    bvec = sp.Matrix([b1, b2])
    require(sp.expand(Msys * bvec - rsys - sp.Matrix([im_part, re_part])) == sp.zeros(2, 1))
    # Both rows carry the factor −sfb; divide it out (sfb² = 1) so that the
    # matrix is free of the feedback sign, as Eq. (11) prints it.
    Msys = Msys.applyfunc(lambda e: _unit_sign(e / -sfb))
    rsys = rsys.applyfunc(lambda e: _unit_sign(e / -sfb))
    require(not Msys.has(sfb))
    eq11 = tuple(sp.Eq((Msys[i, :] * bvec)[0], rsys[i]) for i in range(2))

    # 6. Cramer's rule.
    dets = {
        Delta: sp.trigsimp(Msys.det()),
        Delta1: sp.trigsimp(sp.Matrix.hstack(rsys, Msys[:, 1]).det()),
        Delta2: sp.trigsimp(sp.Matrix.hstack(Msys[:, 0], rsys).det()),
    }
    require(sp.simplify(dets[Delta] + s) == 0, "the Cramer determinant is not -s")
    hopf_b1 = _unit_sign(sp.trigsimp(sp.cancel(dets[Delta1] / dets[Delta])))
    hopf_b2 = _unit_sign(sp.trigsimp(sp.cancel(dets[Delta2] / dets[Delta])))
    sol = {b1: hopf_b1, b2: hopf_b2}
    for comp in (im_part, re_part):
        for sign in (1, -1):
            require(sp.simplify(comp.subs(sol).subs(sfb, sign)) == 0, "the Cramer solution does not solve Eq. (11)")
    # sin(s tau)/s = tau sinc(s tau): regular at s = 0 (Delta = 0 there).
    sin_st = sp.sin(s * tau)
    hopf_b2_reg = sp.expand(sp.expand(hopf_b2).subs(sin_st, s * tau * sp.sinc(s * tau)))
    require(not any(p.is_Pow and p.base == s and p.exp < 0 for p in sp.preorder_traversal(hopf_b2_reg)))
    back = hopf_b2_reg.subs(sp.sinc(s * tau), sin_st / (s * tau))
    require(sp.simplify(back - hopf_b2) == 0)
    return Section3(A0=A0, A1=A1, char=char, eq9=eq9, eq10=eq10, eq11=eq11, system=(Msys, rsys),
                    dets=dets, hopf=(hopf_b1, hopf_b2), hopf_regular=(hopf_b1, hopf_b2_reg))


def characteristic(feedback_sign=sfb):
    """The characteristic quasi-polynomial of Eq. (9), det(μI − A0 − A1 e^{−μτ})."""
    return derive_section3().char.subs(sfb, feedback_sign)


def rederived() -> dict[str, Rederived]:
    """Section 3's re-derived entries, in the shapes of the printed registry."""
    d = derive_section3()
    eq12 = (sp.Eq(b1, d.hopf[0]), sp.Eq(b2, d.hopf[1]))
    return {
        "eq9": Rederived(
            d.eq9,
            "det(μI − A0 − A1 e^{−μτ}) of the linearised Eq. (5) at y = 0 (F0 = 0); the exponent is −μτ "
            "(the delay), from y(t−τ) = v e^{μ(t−τ)}.",
        ),
        "eq9_literal": Rederived(
            d.eq9,
            "The exponent of the delay term is −μτ: y(t−τ) = v e^{μt} e^{−μτ}; a time-dependent factor "
            "e^{−μt} cannot occur in a characteristic equation.",
            variants={"the delay τ is printed as the time t in the exponent": d.eq9.subs(tau, t)},
        ),
        "eq10": Rederived(d.eq10, "Eq. (9) at μ = 0: 1 − sfb·b1 = 0."),
        "eq11": Rederived(
            d.eq11,
            "Imaginary and real parts of Eq. (9) at μ = i s (s real), linear in (b1, b2).",
        ),
        "eq12": Rederived(
            eq12,
            "Cramer's rule on Eq. (11); the determinant is Δ = −s, so the solution is singular only at "
            "s = 0, where b2 → sfb(τ + α) (the Hopf curve meets the static line b1 = sfb).",
        ),
    }


def generated_functions() -> list[FunctionSpec]:
    """The numeric evaluators Section 3 emits into ``generated/stability.py``."""
    d = derive_section3()
    char = d.char
    qp_args = ((mu, "mu"), (b1, "b1"), (b2, "b2"), (tau, "tau"), (alpha, "alpha"), (sfb, "feedback_sign"))
    c2, c1, c0 = sp.Poly(char.subs(tau, 0), mu).all_coeffs()
    lin_args = ((alpha, "alpha"), (b1, "b1"), (b2, "b2"), (sfb, "feedback_sign"))
    return [
        FunctionSpec(
            name="quasi_polynomial",
            args=qp_args,
            outputs=(char,),
            summary="Characteristic quasi-polynomial p(mu) of the linearised delayed feedback (complex).",
            equation="Eq. (9) as a residual: p(mu) = mu^2 + alpha mu + 1 - feedback_sign (b1 + b2 mu) exp(-mu tau)",
            returns=("p",),
        ),
        FunctionSpec(
            name="quasi_polynomial_dmu",
            args=qp_args,
            outputs=(sp.diff(char, mu),),
            summary="Derivative dp/dmu of the characteristic quasi-polynomial (complex), for Newton's method.",
            equation="d/dmu of Eq. (9)",
            returns=("dp/dmu",),
        ),
        FunctionSpec(
            name="quasi_polynomial_gain_gradient",
            args=qp_args,
            outputs=(sp.diff(char, b1), sp.diff(char, b2)),
            summary="Gradient (dp/db1, dp/db2) of the quasi-polynomial (complex), for root-crossing directions.",
            equation="d/db1 and d/db2 of Eq. (9)",
            returns=("dp/db1", "dp/db2"),
        ),
        FunctionSpec(
            name="quadratic_coefficients_no_delay",
            args=lin_args,
            outputs=(c2, c1, c0),
            summary="Coefficients (c2, c1, c0) of p(mu) at tau = 0, a quadratic c2 mu^2 + c1 mu + c0.",
            equation="Eq. (9) with tau = 0",
            returns=("c2", "c1", "c0"),
        ),
        FunctionSpec(
            name="linearised_matrices",
            args=lin_args,
            outputs=tuple(d.A0) + tuple(d.A1),
            summary="Matrices of the linearised DDE y' = A0 y(t) + A1 y(t-tau) at y = 0, row by row.",
            equation="the Jacobians of Eq. (5) (state space of Eq. (7)) at y = 0, F0 = 0, whose "
                     "characteristic equation is Eq. (9)",
            returns=("A0[0,0]", "A0[0,1]", "A0[1,0]", "A0[1,1]", "A1[0,0]", "A1[0,1]", "A1[1,0]", "A1[1,1]"),
        ),
        FunctionSpec(
            name="hopf_curve",
            args=((s, "s"), (tau, "tau"), (alpha, "alpha"), (sfb, "feedback_sign")),
            outputs=d.hopf_regular,
            summary="D-subdivision curve (b1(s), b2(s)) on which mu = +-i s are roots; regular at s = 0.",
            equation="Eq. (12), b1 = Delta1/Delta, b2 = Delta2/Delta, with sin(s tau)/s = tau sinc(s tau)",
            returns=("b1", "b2"),
        ),
        FunctionSpec(
            name="static_boundary",
            args=((b2, "b2"), (sfb, "feedback_sign")),
            outputs=(d.eq10.rhs,),
            summary="b1 on the D-subdivision line where mu = 0 is a root (for every b2).",
            equation="Eq. (10)",
            returns=("b1",),
        ),
    ]
