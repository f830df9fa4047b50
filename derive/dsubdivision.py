"""The D-subdivision curves of any declared model's characteristic quasi-polynomial (Section 3, generalised).

Section 3 derives, for Eq. (9), the line where μ = 0 is a root (Eq. (10)) and the curve where μ = ±i s are
roots (Eqs. (11), (12)).  A declared model linearised at y = 0 is y'' + c_v y' + k_y y =
s(b1 y(t−τ) + b2 y'(t−τ)), with k_y = 1 + (its linear y coefficients) and c_v = (its linear v
coefficients), and its quasi-polynomial p(μ) (``derive.declaration.stability_functions``) is again affine
in (b1, b2).  The same steps, on that p:

1. p is affine in (b1, b2), and p(0) does not involve b2 (asserted): the real-root line is the root b1 of
   p(0) = 0 (one root, asserted);
2. at μ = i s (s real) the imaginary and real parts of p are linear in (b1, b2); Cramer's rule gives
   b1(s), b2(s), which are asserted to solve both parts for either feedback sign;
3. the determinant is −s (asserted: the delay term is every model's), so b2 carries sin(sτ)/s, written
   τ sinc(sτ) to be regular at s = 0 (asserted to be the same function).

For the paper's model the results are Section 3's (``derive.stability.derive_section3``; tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.checks import require
from derive.symbols import b1, b2, mu, s, sfb, tau


def _unit_sign(expr):
    """Reduce powers of sfb with sfb² = 1 (sfb = ±1)."""
    return sp.expand(sp.sympify(expr).replace(
        lambda e: e.is_Pow and e.base == sfb and e.exp.is_integer,
        lambda e: sfb ** (int(e.exp) % 2)))


@dataclass(frozen=True)
class DSubdivision:
    """The real-root line and the Hopf curve of a quasi-polynomial affine in (b1, b2)."""

    static_b1: sp.Expr          # b1 on the line where mu = 0 is a root (any b2)
    hopf: tuple                 # (b1(s), b2(s)) where mu = +-i s are roots
    hopf_regular: tuple         # the same, sin(s tau)/s written tau sinc(s tau)


def d_subdivision(char: sp.Expr) -> DSubdivision:
    """The D-subdivision curves of the quasi-polynomial ``char`` (in μ, b1, b2, τ, the sign and its coefficients).

    Raises
    ------
    derive.checks.DerivationError
        If ``char`` is not affine in (b1, b2), or a step's identity fails.
    """
    char = sp.expand(char)
    for g1 in (b1, b2):
        for g2 in (b1, b2):
            require(sp.diff(char, g1, g2) == 0, "the quasi-polynomial is not affine in the gains")
    # 1. a zero root
    at0 = sp.expand(char.subs(mu, 0))
    require(not at0.has(b2), "p(0) depends on b2")
    static = sp.solve(at0, b1)
    require(len(static) == 1, "p(0) = 0 has not exactly one root b1")
    static_b1 = _unit_sign(static[0])
    require(sp.expand(at0.subs(b1, static_b1).subs(sfb, 1)) == 0 and sp.expand(at0.subs(b1, static_b1).subs(sfb, -1))
            == 0, "the static line does not make p(0) = 0")
    # 2. mu = i s: real and imaginary parts, linear in (b1, b2)
    re_part, im_part = sp.expand_complex(char.subs(mu, sp.I * s)).as_real_imag()
    require(sp.simplify(sp.expand_complex(re_part + sp.I * im_part - char.subs(mu, sp.I * s))) == 0,
            "the real and imaginary parts do not add up to p(i s)")
    Msys, rsys = sp.linear_eq_to_matrix([im_part, re_part], [b1, b2])
    bvec = sp.Matrix([b1, b2])
    require(sp.expand(Msys * bvec - rsys - sp.Matrix([im_part, re_part])) == sp.zeros(2, 1),
            "the parts are not linear in the gains")
    det = sp.trigsimp(Msys.det())
    require(sp.simplify(_unit_sign(det) + s) == 0, "the Cramer determinant is not -s")
    hb1 = _unit_sign(sp.trigsimp(sp.cancel(sp.Matrix.hstack(rsys, Msys[:, 1]).det() / det)))
    hb2 = _unit_sign(sp.trigsimp(sp.cancel(sp.Matrix.hstack(Msys[:, 0], rsys).det() / det)))
    sol = {b1: hb1, b2: hb2}
    for comp in (im_part, re_part):
        for sign in (1, -1):
            require(sp.simplify(comp.subs(sol).subs(sfb, sign)) == 0, "the Cramer solution does not solve p(i s) = 0")
    # 3. sin(s tau)/s = tau sinc(s tau), regular at s = 0
    sin_st = sp.sin(s * tau)
    hb2_reg = sp.expand(sp.expand(hb2).subs(sin_st, s * tau * sp.sinc(s * tau)))
    require(not any(p.is_Pow and p.base == s and p.exp < 0 for p in sp.preorder_traversal(hb2_reg)),
            "b2(s) is not regular at s = 0")
    require(sp.simplify(hb2_reg.subs(sp.sinc(s * tau), sin_st / (s * tau)) - hb2) == 0,
            "the regular form of b2(s) is another function")
    return DSubdivision(static_b1=static_b1, hopf=(hb1, hb2), hopf_regular=(hb1, hb2_reg))


def chart_functions(model) -> list:
    """``hopf_curve`` and ``static_boundary`` of a declared model (the names and outputs of generated/stability.py's).

    Parameters
    ----------
    model : derive.declaration.Declaration
    """
    from derive.declaration import linear_coefficients, stability_functions
    from derive.emit import FunctionSpec

    char = next(f for f in stability_functions(model) if f.name == "quasi_polynomial").outputs[0]
    d = d_subdivision(char)
    lin = tuple((c.symbol, c.name) for c in linear_coefficients(model))
    return [
        FunctionSpec(name="hopf_curve", args=((s, "s"), (tau, "tau")) + lin + ((sfb, "feedback_sign"),),
                     outputs=d.hopf_regular,
                     summary="D-subdivision curve (b1(s), b2(s)) on which mu = +-i s are roots; regular at s = 0.",
                     equation="the real and imaginary parts of the declared model's p(i s) = 0 solved for (b1, b2) "
                              "by Cramer's rule (as Eq. (12)), sin(s tau)/s = tau sinc(s tau)",
                     returns=("b1", "b2")),
        FunctionSpec(name="static_boundary", args=((b2, "b2"),) + lin + ((sfb, "feedback_sign"),),
                     outputs=(d.static_b1,),
                     summary="b1 on the D-subdivision line where mu = 0 is a root (for every b2).",
                     equation="p(0) = 0 of the declared model's quasi-polynomial (as Eq. (10))",
                     returns=("b1",)),
    ]
