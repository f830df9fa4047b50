"""Section 4's Melnikov analysis for a declared model: its conservative part, potential and perturbation.

A declared model (``derive.declaration``) is

    y'' + y + Σᵢ cᵢ·mᵢ(y, ẏ) = s·(b1 y(t − τ) + b2 ẏ(t − τ)) + F0 sin(Ω t).

Its conservative part is the oscillator of the terms in y alone (y^i, y|y|):

    y'' + g(y) = 0,   g(y) = y + Σ_{mᵢ = mᵢ(y)} cᵢ·mᵢ(y),   V(y) = ∫₀^y g,

with energy ẏ²/2 + V(y); everything else — the terms with a factor ẏ (damping), the delayed feedback and the
forcing — is the perturbation

    ẏ' = −g(y) + P(y, ẏ, y(t − τ), ẏ(t − τ)) + F0 sin(Ω t),

and the Melnikov function along an orbit (y₀, v₀) of the conservative part joining saddles of V is
M(t0) = ∫ v₀(t) [P(y₀(t), v₀(t), y₀(t − τ), v₀(t − τ)) + F0 sin Ω(t + t0)] dt (as in Eq. (13) for Eq. (5)).

What is derived here (and emitted by :func:`melnikov_functions` into the declared model's ``melnikov.py``):
g, g' (the a.e. derivative 2|y| of y|y|), V (each term integrated by its power rule; ∫ y|y| = y²|y|/3),
g on each half line y > 0 and y < 0 as a cubic (|y| = ±y there, so its real roots there are the equilibria:
the saddles are where g' < 0, V's maxima), and P.  Each is checked: V' = g on both half lines, P is
the field's second component plus g less the forcing, P vanishes with ẏ and the delayed state (every term in y
alone is in g), and the branch cubics are g on their half lines.  The orbits and the quadrature are numerical
(``qcar.melnikov``); for the paper's softening cubic they reproduce Eq. (13)'s closed form (the tests).
"""

from __future__ import annotations

import sympy as sp

from derive.checks import require
from derive.symbols import F0, Omega, b1, b2, sfb, t, y1, y1d, y2, y2d

_P = sp.Symbol("_p", positive=True)


def _conservative(term) -> bool:
    """Whether a term is in y alone (no factor ẏ or |ẏ|): part of the conservative oscillator."""
    m = term.monomial
    return m.j == 0 and m.b == 0


def _antiderivative(mono, y) -> sp.Expr:
    """∫₀^y of a monomial in y alone: y^(i+1)/(i+1) for y^i, y²|y|/3 for y|y|."""
    if mono.a == 0:
        return y ** (mono.i + 1) / (mono.i + 1)
    require(mono.i == 1 and mono.a == 1, f"the term {mono.text()} in y alone is neither y^i nor y|y|")
    return y**2 * sp.Abs(y) / 3


def conservative_split(model) -> dict:
    """The conservative part and the perturbation of a declared model (:class:`derive.declaration.Declaration`).

    Returns
    -------
    dict
        ``g`` (restoring force), ``dg`` (its derivative), ``V`` (potential, V(0) = 0), ``branches`` (the
        coefficients, highest power first, of g as a cubic on y > 0 and on y < 0), ``P`` (the perturbation
        without the forcing, in y1, y2, y1d, y2d), all in the symbols of ``derive.symbols``.
    """
    cons = [tm for tm in model.terms if _conservative(tm)]
    g = y1 + sp.Add(*(tm.expr(y1, y2) for tm in cons))
    V = y1**2 / 2 + sp.Add(*(tm.coefficient.symbol * _antiderivative(tm.monomial, y1) for tm in cons))
    dg = sp.diff(g, y1)
    for side in (1, -1):                              # V' = g on each half line, where |y| is ±y
        at = {y1: side * _P}
        require(sp.simplify(sp.diff(V.subs(at), _P) - side * g.subs(at)) == 0, "V' is not g")
        require(sp.simplify(sp.diff(g.subs(at), _P) - side * dg.subs(at)) == 0, "g' is not the derivative of g")
    require(V.subs(y1, 0) == 0 and g.subs(y1, 0) == 0, "y = 0 is not an equilibrium of the conservative part")
    branches = []
    for side in (1, -1):
        cubic = sp.expand(g.replace(sp.Abs, lambda a: side * a))
        poly = sp.Poly(cubic, y1)
        require(poly.degree() <= 3, "g is not a cubic on a half line")
        coeffs = [0] * (3 - poly.degree()) + poly.all_coeffs()
        # the cubic is g on its half line
        require(sp.simplify(sp.Poly(coeffs, y1).as_expr().subs(y1, side * _P) - g.subs(y1, side * _P)) == 0,
                "a branch cubic is not g on its half line")
        branches.append(tuple(coeffs))
    field2 = model.field()[1]
    P = sp.expand(field2 + g - F0 * sp.sin(Omega * t))
    require(not P.has(t) and not P.has(F0), "the perturbation P still has the forcing in it")
    require(sp.simplify(P.subs({y2: 0, y1d: 0, y2d: 0})) == 0,
            "P does not vanish with the velocity and the delayed state: a term in y alone is not in g")
    require(sp.simplify(field2 - (-g + P + F0 * sp.sin(Omega * t))) == 0, "ẏ' is not −g + P + F0 sin Ωt")
    return {"g": g, "dg": dg, "V": V, "branches": tuple(branches), "P": P}


def melnikov_functions(model) -> list:
    """The numeric evaluators of :func:`conservative_split` for a declared model's ``melnikov.py``."""
    from derive.emit import FunctionSpec

    s = conservative_split(model)
    coefs = tuple((c.symbol, c.name) for c in model.term_coefficients)
    eq = ("the conservative part y'' + g(y) = 0 of the declared model (its terms in y alone) and the "
          "perturbation P = the rest less the forcing")
    (p3, p2, p1, p0), (n3, n2, n1, n0) = s["branches"]
    state = ((y1, "y1"), (y2, "y2"), (y1d, "y1_delayed"), (y2d, "y2_delayed"))
    return [
        FunctionSpec(name="restoring_force", args=((y1, "y1"),) + coefs, outputs=(s["g"],),
                     summary="g(y) = y + the declared terms in y alone.", equation=eq, returns=("g",)),
        FunctionSpec(name="restoring_stiffness", args=((y1, "y1"),) + coefs, outputs=(s["dg"],),
                     summary="g'(y) (a.e.: 2|y| for y|y|); negative at a saddle.", equation=eq, returns=("dg/dy",)),
        FunctionSpec(name="potential", args=((y1, "y1"),) + coefs, outputs=(s["V"],),
                     summary="V(y) = integral of g from 0 to y (V' = g checked on both half lines).",
                     equation=eq, returns=("V",)),
        FunctionSpec(name="restoring_branches", args=coefs, outputs=(p3, p2, p1, p0, n3, n2, n1, n0),
                     summary="g as a cubic on y > 0 and on y < 0, each highest power first (|y| = +-y there).",
                     equation=eq, returns=("p3", "p2", "p1", "p0", "n3", "n2", "n1", "n0")),
        FunctionSpec(name="perturbation", args=state + coefs + ((b1, "b1"), (b2, "b2"), (sfb, "feedback_sign")),
                     outputs=(s["P"],),
                     summary="P(y, v, y(t-tau), v(t-tau)): the damping terms (negated) and the delayed feedback.",
                     equation=eq, returns=("P",)),
    ]
