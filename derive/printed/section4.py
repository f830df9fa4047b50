"""Section 4 as printed: fixed points, Hamiltonian, heteroclinic orbit, Melnikov function, Eqs. (13)-(14), Table 1."""

import sympy as sp

from derive.printed import Printed
from derive.symbols import (
    D1, D2, Omega, alpha, b1, b2, f, gamma, lam, t, t0, tau, y1, y2,
)

Y1 = sp.Function("y_1")
Y2 = sp.Function("y_2")
Bm = sp.Symbol("B", real=True)   # the printed B of Eq. (13)
Cm = sp.Symbol("C", real=True)   # the printed C of Eq. (13)

_h = sp.sqrt(sp.Rational(1, 2))  # the printed √(1/2)
_LAM = {lam: (-3, -0.2)}
_LAM_ALPHA = {lam: (-3, -0.2), alpha: (0.2, 2)}

_B = f * sp.pi * sp.sqrt(-1 / lam) * Omega * sp.sin(Omega * t0) / sp.sqrt(2)
_C = -sp.sqrt(1 / (2 * lam**2)) * (b1 * D1 / alpha + b2 * D2 / (2 * lam * alpha))
_C_alt = -(sp.sqrt(1 / (2 * lam**2)) * b1 * D1 / alpha + b2 * D2 / (2 * lam * alpha))

_TABLE1 = (
    (0, "0", "1.885"),
    (sp.Rational(1, 5), "-0.266", "1.870"),
    (sp.Rational(2, 5), "-0.527", "1.826"),
    (sp.Rational(3, 5), "-0.781", "1.755"),
    (sp.Rational(4, 5), "-1.023", "1.661"),
    (1, "-1.25", "1.549"),
)

ENTRIES = [
    Printed(
        id="fixed_points",
        section="4",
        title="y1-coordinates of the fixed points O, A, B of the unperturbed system (λ < 0)",
        printed=(sp.Integer(0), -sp.sqrt(-1 / lam), sp.sqrt(-1 / lam)),
        reading="Printed O(0,0), A(−√(1/−λ), 0), B(√(1/−λ), 0) ('ffiffi1=� k p' = √(1/−λ)); every point has y2 = 0, "
        "so the judgeable content is the tuple of y1-coordinates (O, A, B), each a root of y1 + λ y1³ = 0.",
        domain=_LAM,
    ),
    Printed(
        id="hamiltonian",
        section="4",
        title="Hamiltonian of the unperturbed system (ε = 0)",
        printed=y2**2 / 2 + y1**2 / 2 + lam * y1**4 / 4,
        reading="'H ¼ y22 2þ y2 1 2þ ky4 1 4' = y2²/2 + y1²/2 + λ y1⁴/4 (subscripts after superscripts in the "
        "extraction).",
    ),
    Printed(
        id="hamiltonian_level",
        section="4",
        title="Value of H on the heteroclinic cycle",
        printed=-1 / (4 * lam),
        reading="'¼ � 1 4k' and 'H = �1/4k' read as −1/(4λ) (the 4 and λ both in the denominator).",
        domain=_LAM,
    ),
    Printed(
        id="heteroclinic_orbit",
        section="4",
        title="Heteroclinic orbits Y0 = (y2(t), y1(t))ᵀ, labels as printed",
        printed=(
            sp.Eq(y2, sp.sqrt(-1 / lam) * sp.tanh(_h * t)),
            sp.Eq(y1, sp.sqrt(-1 / (2 * lam)) * sp.sech(_h * t) ** 2),
        ),
        reading="Printed Y0 = (y2(t), y1(t))ᵀ = (±√(1/−λ) tanh(√(1/2) t), ±√(1/−2λ) sech²(√(1/2) t))ᵀ, transcribed "
        "with the printed label order, so the tanh component is labelled y2 and the sech² component y1: the labels "
        "appear swapped against the components (y1 = tanh-part, y2 = ẏ1 = sech²-part would be the usual order). "
        "The '+' branch of both ± is taken (the '�' glyph is ±/− ambiguous). √(1/−2λ) read as √(1/(−2λ)).",
        scale_free_of=(y1, y2),
        domain=_LAM,
    ),
    Printed(
        id="melnikov_function",
        section="4",
        title="Integrand of the Melnikov function M±(t0)",
        printed=Y2(t) * (
            -Y2(t) - gamma * Y2(t) ** 3 + f * sp.sin(Omega * (t + t0))
            + (b1 * Y1(t - tau) + b2 * Y2(t - tau)) / alpha
        ),
        reading="Second line of the printed M±(t0) = ∫_{−∞}^{∞} y2(t)[−y2(t) − γ y2³(t) + f sin Ω(t + t0) + "
        "(1/α)(b1 y1(t − τ) + b2 y2(t − τ))] dt, i.e. f ∧ g = y2·g2 with the orbit shifted; the integrand is "
        "transcribed (in y_1(t), y_2(t) as functions), integration over t ∈ (−∞, ∞) is implied. 'sin Xðt þ t0Þ' "
        "read as sin(Ω(t + t0)). Comparable: it is a definite expression in the orbit functions.",
        domain={alpha: (0.2, 2)},
    ),
    Printed(
        id="eq13",
        section="4",
        title="Melnikov function M±(t0) after integration",
        printed=2 * sp.sqrt(2) / (3 * lam) - 8 * sp.sqrt(2) * gamma / (35 * lam**2) - Bm + Cm,
        reading="'2√2/(3λ) − 8√2γ/(35λ²) − B + C' with the printed B and C substituted from `where` (C in the "
        "grouping of melnikov_C); D1, D2 are kept as the symbols of the Melnikov integrals (their printed "
        "integrals are the entries melnikov_D1/melnikov_D2). Note B as printed carries no csch/sech factor.",
        domain=_LAM_ALPHA,
        where={Bm: _B, Cm: _C},
    ),
    Printed(
        id="melnikov_B",
        section="4",
        title="Forcing term B of Eq. (13)",
        printed=_B,
        reading="'B ¼fp ffiffi1�k q X sin Xt0ffiffi 2p' = f π √(1/−λ) Ω sin(Ω t0)/√2 — printed without the "
        "csch(πΩ/(2√2)) sech(πΩ/(2√2)) factor that Eq. (14) carries.",
        domain=_LAM,
    ),
    Printed(
        id="melnikov_C",
        section="4",
        title="Delayed-feedback term C of Eq. (13)",
        printed=_C,
        reading="'C ¼ � ffiffi1 2k2 s 1a b1D1 þ1 2k1a b2D2 !': the big closing paren '!' has no extracted opening "
        "paren; read with the paren opening after the root (so that the root multiplies both gain terms): C = −√(1/(2λ²))((1/α) b1 D1 + "
        "(1/(2λ))(1/α) b2 D2). The other placement (paren before the root, so √ multiplies only the b1 term, "
        "matching the ungrouped LHS of Eq. (14)) is melnikov_C_alt.",
        domain=_LAM_ALPHA,
    ),
    Printed(
        id="melnikov_C_alt",
        section="4",
        title="Delayed-feedback term C of Eq. (13), alternative grouping",
        printed=_C_alt,
        reading="Alternative reading of the same glyphs: C = −(√(1/(2λ²))(1/α) b1 D1 + (1/(2λ))(1/α) b2 D2), the "
        "opening paren placed before the root; this is the grouping that makes −C equal the first two terms of "
        "Eq. (14) as printed.",
        domain=_LAM_ALPHA,
    ),
    Printed(
        id="melnikov_D1",
        section="4",
        title="Melnikov integral D1(τ)",
        printed=sp.Integral(sp.sech(_h * t) ** 2 * sp.tanh(_h * (t - tau)), (t, -sp.oo, sp.oo)),
        reading="'D1 ¼Z 1 �1 sec2 h ffiffi12 r t ! tanh ffiffi12 r ðt � sÞ !dt' = ∫_{−∞}^{∞} sech²(√(1/2) t) "
        "tanh(√(1/2)(t − τ)) dt ('sec2 h' = sech², 's' = τ, '1'/'�1' the limits ±∞).",
        domain={tau: (0, 1)},
    ),
    Printed(
        id="melnikov_D2",
        section="4",
        title="Melnikov integral D2(τ)",
        printed=sp.Integral(sp.sech(_h * t) ** 2 * sp.sech(_h * (t - tau)) ** 2, (t, -sp.oo, sp.oo)),
        reading="∫_{−∞}^{∞} sech²(√(1/2) t) sech²(√(1/2)(t − τ)) dt, read as for D1.",
        domain={tau: (0, 1)},
    ),
    Printed(
        id="eq14",
        section="4",
        title="Melnikov chaos region, boundary of the printed '≤'",
        printed=sp.Eq(
            sp.sqrt(1 / (2 * lam**2)) * b1 * D1 / alpha + b2 * D2 / (2 * lam * alpha)
            - f * sp.pi * sp.sqrt(-1 / lam) * Omega / sp.sqrt(2)
            * sp.csch(sp.pi * Omega / (2 * sp.sqrt(2))) * sp.sech(sp.pi * Omega / (2 * sp.sqrt(2))),
            8 * sp.sqrt(2) * gamma / (35 * lam**2) - 2 * sp.sqrt(2) / (3 * lam),
        ),
        reading="Printed inequality LHS ≤ RHS ('6' = ≤); the boundary Eq(LHS, RHS) is what is judged, the "
        "direction is '≤'. LHS read ungrouped as extracted: √(1/(2λ²))(1/α) b1 D1 + (1/(2λ))(1/α) b2 D2 − "
        "(fπ√(1/−λ)Ω/√2) csch(πΩ/(2√2)) sech(πΩ/(2√2)); the '!' before (14) closes the RHS group "
        "(8√2γ/(35λ²) − 2√2/(3λ)). 'csc h' = csch, 'sec h' = sech. D1, D2 kept as symbols. The factor relating "
        "printed and re-derived boundaries must not depend on b1, b2, f (the quantities solved for in Figs. 5-6).",
        scale_free_of=(b1, b2, f),
        domain=_LAM_ALPHA,
    ),
    Printed(
        id="table1",
        section="4",
        title="Table 1: D1, D2 at τ = 0, 0.2, 0.4, 0.6, 0.8, 1",
        printed=sp.Tuple(*(sp.Tuple(sp.sympify(tv), sp.Float(d1v), sp.Float(d2v)) for tv, d1v, d2v in _TABLE1)),
        reading="Rows (τ, D1, D2) as printed ('�' = −; '1.8850.2' split as 1.885 | 0.2). The values are to be "
        "compared with melnikov_D1/melnikov_D2 at those τ to 3 decimals (the printed digits look truncated rather "
        "than rounded, e.g. D2(0) = 4√2/3 = 1.8856 printed 1.885, so allow 1e-3).",
    ),
]
