"""Section 3 as printed: the characteristic equation and the D-subdivision, Eqs. (9)-(12)."""

import sympy as sp

from derive.printed import Printed
from derive.symbols import Delta, Delta1, Delta2, alpha, b1, b2, mu, s, t, tau

_sin = sp.sin(s * tau)
_cos = sp.cos(s * tau)

_DETS = {
    Delta: sp.Matrix([[-_sin, s * _cos], [_cos, s * _sin]]).det(),
    Delta1: sp.Matrix([[alpha * s, s * _cos], [1 - s**2, s * _sin]]).det(),
    Delta2: sp.Matrix([[-_sin, alpha * s], [_cos, 1 - s**2]]).det(),
}

ENTRIES = [
    Printed(
        id="eq9",
        section="3",
        title="Characteristic equation of the linearised DDE (F0 = 0)",
        printed=sp.Eq(
            mu**2 + alpha * mu + 1,
            b1 * sp.exp(-mu * tau) + b2 * mu * sp.exp(-mu * tau),
        ),
        reading="Paper's eigenvalue λ written mu. Exponent read as −μτ (the delay τ of the feedback U = b1 y(t − τ) + b2 y'(t − τ) of "
        "Eq. (5), whose exponential solution e^{μt} gives e^{−μτ}); the extraction literally "
        "shows 'b1e�kt þ b2k�kte' = b1 e^{−λt} + b2 λ e^{−λt} (t, not τ; the 'e' of the second term displaced) — "
        "that literal reading is entry eq9_literal. The factor must not depend on mu (a factor e^{μτ} is not "
        "accepted here).",
        scale_free_of=(mu,),
    ),
    Printed(
        id="eq9_literal",
        section="3",
        title="Characteristic equation, exponent literally −λt as extracted",
        printed=sp.Eq(
            mu**2 + alpha * mu + 1,
            b1 * sp.exp(-mu * t) + b2 * mu * sp.exp(-mu * t),
        ),
        reading="Literal extraction 'k2 þ akþ 1 ¼ ðb1e�kt þ b2k�kte Þ': exponent −λt with t the (dimensionless) "
        "time, not the delay τ ('s' is the glyph for τ, 't' is t). Kept so the verifier can judge this reading.",
        scale_free_of=(mu, t),
    ),
    Printed(
        id="eq10",
        section="3",
        title="D-subdivision boundary for a zero root",
        printed=sp.Eq(b1, 1),
        reading="'b1 ¼ 1' from λ = 0 in Eq. (9).",
        scale_free_of=(b1, b2),
    ),
    Printed(
        id="eq11",
        section="3",
        title="Boundary equations for a pure imaginary pair λ = i s",
        printed=(
            sp.Eq(-b1 * _sin + b2 * s * _cos, alpha * s),
            sp.Eq(b1 * _cos + b2 * s * _sin, -s**2 + 1),
        ),
        reading="'ss' is s·τ (crossing frequency s times delay τ); first line is the imaginary part, second the "
        "real part, as printed.",
        scale_free_of=(b1, b2),
    ),
    Printed(
        id="eq12",
        section="3",
        title="Cramer solution of Eq. (11) for the gains (b1, b2)",
        printed=(sp.Eq(b1, Delta1 / Delta), sp.Eq(b2, Delta2 / Delta)),
        reading="Printed 'b1 = D1/D, b2 = D2/D' with D, D1, D2 the 2x2 determinants printed below it, renamed "
        "Delta, Delta1, Delta2 (not the Melnikov D1, D2): D = |−sin sτ, s cos sτ; cos sτ, s sin sτ|, "
        "D1 = |αs, s cos sτ; 1−s², s sin sτ|, D2 = |−sin sτ, αs; cos sτ, 1−s²| (rows as extracted); "
        "the determinants are expanded in `where`.",
        scale_free_of=(b1, b2),
        where=_DETS,
    ),
]
