"""Section 5 as printed: multiple scales, Eqs. (15)-(32), for primary, super- and subharmonic resonance."""

import sympy as sp

from derive.printed import Printed
from derive.symbols import (
    F0, Fc, Lambda, Omega, T0, T1, alpha, ae, b1, b2, beta, eps, lam,
    r, r0, rc, sigma, sigma_e, t, tau,
)

y = sp.Function("y")
Y0 = sp.Function("y_0")
Y1 = sp.Function("y_1")
U = sp.Function("u")                    # generic test function for the operators of Eq. (16)
Amp = sp.Function("A")                  # complex amplitude A(T1)
rF = sp.Function("r", real=True)        # amplitude r(T1)
thF = sp.Function("theta", real=True)   # phase difference θ(T1)
PhiF = sp.Function("Phi", real=True)    # phase Φ(T1)
p_s, q_s = sp.symbols("p q", real=True)  # the printed p, q of Section 5.3

I = sp.I
pi = sp.pi
_y0 = Y0(T0, T1)
_y1 = Y1(T0, T1)
_A = Amp(T1)
_Ac = sp.conjugate(_A)
_Ap = sp.diff(_A, T1)


def _D0(e, n=1):
    """D0^n applied to e (D0 = ∂/∂T0)."""
    return sp.diff(e, T0, n)


# the printed delayed terms b1 y(t − τ) + b2 ẏ(t − τ), literally in the full solution y
_delay = b1 * y(t - tau) + b2 * sp.diff(y(t), t).subs(t, t - tau)
# common part of the right-hand sides of Eqs. (18) and (27)
_rhs_common = -2 * sp.diff(_y0, T0, T1) - lam * _y0**3 - alpha * _D0(_y0) - beta * _D0(_y0) ** 3 + _delay

# printed definitions of a_e, σ_e, Λ
_ae = -alpha / 2 - b1 / 2 * sp.sin(tau) + b2 / 2 * sp.cos(tau)          # same in 5.1, 5.2, 5.3
_sige_primary = sigma + b1 / 2 * sp.cos(tau) + b2 / 2 * sp.sin(tau)
_sige_nosig = b1 / 2 * sp.cos(tau) + b2 / 2 * sp.sin(tau)                # as printed in 5.2 and 5.3 (no σ)
_Lam = F0 / (2 * (1 - Omega**2))

_W1 = {ae: _ae, sigma_e: _sige_primary}
_W2 = {ae: _ae, sigma_e: _sige_nosig, Lambda: _Lam}
_W3 = {ae: _ae, sigma_e: _sige_nosig, Lambda: _Lam}
_DOM2 = {Omega: (0.2, 0.6)}   # superharmonic, Ω ≈ 1/3, away from Λ's pole at Ω = 1
_DOM3 = {Omega: (2.5, 3.5)}   # subharmonic, Ω ≈ 3

_WHERE_NOTE = (" The printed definitions of a_e and σ_e for this resonance (and Λ where it appears) are in `where`, "
               "so the judged form is in the model parameters and a wrong printed σ_e shows up.")

_rc = sp.sqrt(3 * beta / 4 * ae - (9 * lam**2 / 16 + 9 * beta**2 / 16) * ae**2 / 4)
_rc_alt = sp.sqrt(3 * beta / 4 * ae - (9 * lam**2 / 16 + 9 * beta**2 / 16) * ae**2)
_Fc2_rhs = (9 * lam**2 / 16 - 27 * beta**2 / 16) * rc**6 + 3 * beta * ae * rc**4 + 4 * ae**2 * rc**2
_RC_NOTE = ("Extraction 'rc ¼3b4 ae �9k2 16þ 9b2 16 !a2 e 4 !1=2' (identical for Eqs. (25) and (31)) read as "
            "((3β/4) a_e − (9λ²/16 + 9β²/16) a_e²/4)^{1/2}: the '4' after 'a2 e' is taken as the denominator of "
            "a_e²/4. Dropping that '4' gives the other reading, ((3β/4) a_e − (9λ²/16 + 9β²/16) a_e²)^{1/2} "
            "(entry rc_primary_alt for Eq. (25)); the extraction is the same for both equations.")

_Q1 = ((ae + 9 * beta / 8 * r0**2) * (ae + 3 * beta / 8 * r0**2)
       + (sigma_e - 3 * lam / 8 * r0**2) * (sigma_e - 9 * lam / 8 * r0**2))
_Q2m = ((ae + 9 * beta / 8 * r0**2) * (ae + 3 * beta / 8 * r0**2)
        - (sigma_e - 3 * lam / 8 * r0**2) * (sigma_e - 9 * lam / 8 * r0**2))

ENTRIES = [
    # ---------------------------------------------------------------- 5
    Printed(
        id="eq15",
        section="5",
        title="Multiple-scales expansion ansatz",
        printed=sp.Eq(y(t, eps), _y0 + eps * _y1),
        reading="y(t; ε) = y0(T0, T1) + ε y1(T0, T1) + …, T0 = t, T1 = εt, truncated at O(ε). Not comparable: an "
        "ansatz (a definition), nothing is derived. λ = ελ, α = εα, β = εβ are printed in the text that follows.",
        comparable=False,
    ),
    Printed(
        id="eq16",
        section="5",
        title="Time derivatives in the two time scales",
        printed=(
            sp.Eq(sp.diff(U(T0, T1), T0) + eps * sp.diff(U(T0, T1), T1),
                  sp.Symbol("D_{0}") * U(T0, T1) + eps * sp.Symbol("D_{1}") * U(T0, T1)),
            sp.Eq(sp.Symbol("d^2/dt^2") * U(T0, T1),
                  sp.Symbol("D_{0}") ** 2 * U(T0, T1) + 2 * eps * sp.Symbol("D_{0}") * sp.Symbol("D_{1}") * U(T0, T1)),
        ),
        reading="Printed d/dt = D0 + εD1 + …, d²/dt² = D0² + 2εD0D1 + …, D_n = ∂/∂T_n; written as applied to a test "
        "function u(T0, T1) with operator symbols D_{0}, D_{1} (not the Melnikov D_1). The printed 'Tn ¼ en' "
        "(T_n = εⁿ t) is a typo-like fragment. Not comparable: operator definitions.",
        comparable=False,
    ),
    # ---------------------------------------------------------------- 5.1
    Printed(
        id="eq17",
        section="5.1",
        title="Order-ε⁰ equation, primary resonance",
        printed=sp.Eq(_D0(_y0, 2) + _y0, 0),
        reading="'D20y0 þ y0 ¼ 0' = D0² y0 + y0 = 0, D0 = ∂/∂T0.",
    ),
    Printed(
        id="eq18",
        section="5.1",
        title="Order-ε¹ equation, primary resonance (F0 = εF0, Ω = 1 + εσ)",
        printed=sp.Eq(_D0(_y1, 2) + _y1, _rhs_common + F0 * sp.sin(T0 + sigma * T1)),
        reading="As printed: the delayed terms are written 'b1 y(t − τ) + b2 ẏ(t − τ)' in the full y, not "
        "y0(T0 − τ, T1) and D0 y0(T0 − τ, T1); kept literally (a verifier has to identify y with y0 at this order). "
        "T0 = t (printed with Eq. (15)) is substituted via `where`. '−ky3 0' = −λ y0³.",
        where={t: T0},
    ),
    Printed(
        id="eq19",
        section="5.1",
        title="General solution of Eq. (17)",
        printed=sp.Eq(_y0, _A * sp.exp(I * T0) + _Ac * sp.exp(-I * T0)),
        reading="y0 = A(T1) exp(jT0) + c.c., j the imaginary unit; c.c. written out.",
    ),
    Printed(
        id="eq20",
        section="5.1",
        title="Secularity (complex modulation) condition for A(T1)",
        printed=sp.Eq(
            -2 * I * _Ap - I * alpha * _A - 3 * beta * I * _A**2 * _Ac - 3 * lam * _A**2 * _Ac
            + b1 * _A * sp.exp(-I * tau) + b2 * _A * I * sp.exp(-I * tau)
            + F0 / 2 * sp.exp(I * (sigma * T1 - pi / 2)),
            0,
        ),
        reading="'�2j _A� jaA� 3bj Aj j2A� 3kjAj2A þ b1A expð�jsÞ þ b2Aj expð�jsÞ þ 12 F0 exp j rT1 �p2 � �¼ 0': "
        "|A|²A written A²Ā; the forcing factor read as (1/2) F0 exp(j(σT1 − π/2)).",
    ),
    Printed(
        id="eq21",
        section="5.1",
        title="Polar form of A(T1)",
        printed=sp.Eq(_A, rF(T1) * sp.exp(I * PhiF(T1)) / 2),
        reading="A(T1) = (1/2) r(T1) exp(jΦ(T1)) ('U' = Φ); the text then calls the phase θ(T1).",
    ),
    Printed(
        id="eq22",
        section="5.1",
        title="Slow-flow (modulation) equations for r and θ",
        printed=(
            sp.Eq(sp.diff(rF(T1), T1),
                  -alpha / 2 * rF(T1) - 3 * beta / 8 * rF(T1) ** 3 - b1 / 2 * rF(T1) * sp.sin(tau)
                  + b2 / 2 * rF(T1) * sp.cos(tau) + F0 / 2 * sp.sin(thF(T1))),
            sp.Eq(rF(T1) * sp.diff(thF(T1), T1),
                  sigma * rF(T1) - 3 * lam / 8 * rF(T1) ** 3 + b1 / 2 * rF(T1) * sp.cos(tau)
                  + b2 / 2 * rF(T1) * sp.sin(tau) + F0 / 2 * sp.cos(thF(T1))),
        ),
        reading="'_r' = r′, 'r _h ¼ rr' = r θ′ = σ r (first 'r' of 'rr' is σ); θ(T1) = σT1 − Φ − π/2 printed beside "
        "it is the separate entry theta_def_primary (θ is kept as the unknown here).",
    ),
    Printed(
        id="theta_def_primary",
        section="5.1",
        title="Phase difference θ of Eq. (22)",
        printed=sp.Eq(thF(T1), sigma * T1 - PhiF(T1) - pi / 2),
        reading="'hðT1Þ ¼ rT1 �U� p2' = θ(T1) = σT1 − Φ − π/2.",
    ),
    Printed(
        id="eq23",
        section="5.1",
        title="Steady-state frequency-response equation, primary resonance",
        printed=sp.Eq(
            (r0 * sigma - 3 * lam / 8 * r0**3 + b1 / 2 * r0 * sp.cos(tau) + b2 / 2 * r0 * sp.sin(tau)) ** 2
            + (-alpha / 2 * r0 - 3 * beta / 8 * r0**3 - b1 / 2 * r0 * sp.sin(tau) + b2 / 2 * r0 * sp.cos(tau)) ** 2,
            F0**2 / 4,
        ),
        reading="'r0r' = r0 σ; brackets closed by '� �2'.",
        scale_free_of=(r0, sigma),
    ),
    Printed(
        id="ae_primary",
        section="5.1",
        title="Effective damping a_e, primary resonance",
        printed=_ae,
        reading="'ae ¼ � a2� b12 sinðsÞ þ b2 2 cosðsÞ' = −α/2 − (b1/2) sin τ + (b2/2) cos τ.",
    ),
    Printed(
        id="sigma_e_primary",
        section="5.1",
        title="Effective detuning σ_e, primary resonance",
        printed=_sige_primary,
        reading="'re ¼ rþ b12 cosðsÞ þ b2 2 sinðsÞ' = σ + (b1/2) cos τ + (b2/2) sin τ.",
    ),
    Printed(
        id="eq24",
        section="5.1",
        title="Frequency-response equation in a_e, σ_e",
        printed=sp.Eq((r0 * sigma_e - 3 * lam / 8 * r0**3) ** 2 + (ae * r0 - 3 * beta / 8 * r0**3) ** 2, F0**2 / 4),
        reading="As printed." + _WHERE_NOTE,
        scale_free_of=(r0, sigma),
        where=_W1,
    ),
    Printed(
        id="vertical_tangent_primary",
        section="5.1",
        title="Vertical-tangent (saddle-node) condition, primary resonance",
        printed=sp.Eq(
            sigma_e**2 - 3 * lam / 2 * r**2 * sigma_e + ae**2 + 3 * beta / 8 * ae * r**2
            + (27 * beta**2 / 64 + 27 * lam**2 / 64) * r**4,
            0,
        ),
        reading="Extraction 'r2e � 3k2 r2re þ a2e þ 3b8 aer2 þ 27b2 64þ 27k2 64 !r4 ¼ 0': the big paren closed by "
        "'!' has no extracted opening; read as opening before 27β²/64, i.e. σe² − (3λ/2) r² σe + a_e² + "
        "(3β/8) a_e r² + (27β²/64 + 27λ²/64) r⁴ = 0 — the only placement giving a condition homogeneous in "
        "(σe, a_e, r²) like Eq. (24); the other placement, opening before 3β/8, ((3β/8) a_e r² + …) r⁴ (an r⁶ "
        "term), is vertical_tangent_primary_alt. r is the amplitude (r0)." + _WHERE_NOTE,
        scale_free_of=(r, sigma),
        where=_W1,
    ),
    Printed(
        id="vertical_tangent_primary_alt",
        section="5.1",
        title="Vertical-tangent condition, primary resonance, paren opening before 3β/8",
        printed=sp.Eq(
            sigma_e**2 - 3 * lam / 2 * r**2 * sigma_e + ae**2
            + (3 * beta / 8 * ae * r**2 + 27 * beta**2 / 64 + 27 * lam**2 / 64) * r**4,
            0,
        ),
        reading="Alternative grouping of the same glyphs, the paren opening before 3β/8: σe² − (3λ/2) r² σe + a_e² + "
        "((3β/8) a_e r² + 27β²/64 + 27λ²/64) r⁴ = 0, which puts (3β/8) a_e r⁶ into the condition." + _WHERE_NOTE,
        scale_free_of=(r, sigma),
        where=_W1,
    ),
    Printed(
        id="sigma_e_pm_primary",
        section="5.1",
        title="Solutions σ_e± of the vertical-tangent condition",
        printed=tuple(
            3 * lam / 4 * r**2 + sgn * sp.sqrt(
                (9 * lam**2 / 64 - 27 * beta**2 / 64) * r**4 - 3 * beta / 2 * ae * r**2 - ae**2)
            for sgn in (1, -1)
        ),
        reading="'r�e ¼3k4 r2 � 9k2 64� 27b2 64 !r4 � 3b 2aer2 � a2 e !1=2' = σe± = (3λ/4) r² ± "
        "((9λ²/64 − 27β²/64) r⁴ − (3β/2) a_e r² − a_e²)^{1/2}: the '�' after r² is ± (σe±), the others −. "
        "Two values of σ_e (expressions), (+, −). a_e's printed definition is in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="rc_primary",
        section="5.1",
        title="Critical amplitude r_c, primary resonance",
        printed=_rc,
        reading=_RC_NOTE + " a_e's printed definition is in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="rc_primary_alt",
        section="5.1",
        title="Critical amplitude r_c, primary resonance, without the /4",
        printed=_rc_alt,
        reading="The other reading of Eq. (25)'s r_c (extraction 'rc ¼3b4 ae �9k2 16þ 9b2 16 !a2 e 4 !1=2'): the '4' "
        "after 'a2 e' dropped as a stray glyph, ((3β/4) a_e − (9λ²/16 + 9β²/16) a_e²)^{1/2}. a_e in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="eq25",
        section="5.1",
        title="Critical forcing F²critical in terms of r_c, primary resonance",
        printed=sp.Eq(Fc**2, _Fc2_rhs),
        reading="'F2critical ¼ 9k2 16� 27b2 16 !r6 c þ 3baer4c þ 4a2 e r2c' = (9λ²/16 − 27β²/16) rc⁶ + 3β a_e rc⁴ + "
        "4 a_e² rc². r_c is kept as the unknown (its printed value is rc_primary; both combined is "
        "Fcritical_primary). a_e in `where`.",
        scale_free_of=(Fc, rc),
        where={ae: _ae},
    ),
    Printed(
        id="Fcritical_primary",
        section="5.1",
        title="F²critical, primary resonance, with the printed r_c substituted",
        printed=_Fc2_rhs,
        reading="The squared critical forcing Fcritical² (as printed, Eq. (25)) with r_c = rc_primary and a_e "
        "substituted from `where` (r_c's value already has a_e substituted), a closed form in the parameters.",
        where={rc: _rc.subs(ae, _ae), ae: _ae},
    ),
    Printed(
        id="P_primary",
        section="5.1",
        title="P of λ² + Pλ + Q = 0, primary resonance",
        printed=2 * ae + 3 * beta * r0**2,
        reading="'P ¼ 2ae þ 3br20 �' = 2a_e + 3β r0² (the trailing '�' is a paren glyph); the eigenvalue λ of "
        "λ² + Pλ + Q is the symbol mu elsewhere. a_e in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="Q_primary",
        section="5.1",
        title="Q of λ² + Pλ + Q = 0, primary resonance",
        printed=_Q1,
        reading="'Q ¼ ae þ 9b8 r20 � ae þ 3b8 r20 � þ re � 3k8 r20 � re � 9k8 r20': opening parens are not "
        "extracted, the '�' after each r20 is a closing paren; the sign between the products is '+' (þ)."
        + _WHERE_NOTE,
        where=_W1,
    ),
    # ---------------------------------------------------------------- 5.2
    Printed(
        id="eq26",
        section="5.2",
        title="Order-ε⁰ equation, superharmonic resonance (F0 not scaled)",
        printed=sp.Eq(_D0(_y0, 2) + _y0, F0 * sp.sin(Omega * t)),
        reading="'D20y0 þ y0 ¼ F0 sin Xt' — printed with t, not T0; T0 = t (Eq. (15)) substituted via `where`.",
        where={t: T0},
        domain=_DOM2,
    ),
    Printed(
        id="eq27",
        section="5.2",
        title="Order-ε¹ equation, superharmonic resonance",
        printed=sp.Eq(_D0(_y1, 2) + _y1, _rhs_common),
        reading="As Eq. (18) without the forcing; delayed terms printed in the full y (see eq18); T0 = t via "
        "`where`.",
        where={t: T0},
    ),
    Printed(
        id="eq28",
        section="5.2",
        title="General solution of Eq. (26) with the particular term Λ",
        printed=sp.Eq(
            _y0,
            _A * sp.exp(I * T0) + Lambda * sp.exp(I * (Omega * T0 - pi / 2))
            + _Ac * sp.exp(-I * T0) + Lambda * sp.exp(-I * (Omega * T0 - pi / 2)),
        ),
        reading="'y0 ¼ AðT1Þ expðJT0Þ þK exp j XT0 �p2 � �þ c:c:' ('J' = j, 'K' = Λ), c.c. written out (Λ real); "
        "Λ = F0/(2(1 − Ω²)) printed beside it is in `where` (also entry Lambda_superharmonic).",
        where={Lambda: _Lam},
        domain=_DOM2,
    ),
    Printed(
        id="eq29",
        section="5.2",
        title="Right-hand side of Eq. (27) with Eq. (28) substituted",
        printed=None,
        reading="Not comparable: the extraction is badly garbled (e.g. the secular bracket "
        "'(−2jA′ − jαA − 3λj|A|²A)' is attached to exp(jΩT0), 'ð6kAK2 þ 3jbjAj2AÞ exp jT0' mixes λ and β terms, "
        "'3A2ðjk� bXÞ exp jð1þXÞT0' has inconsistent powers of A and Λ, and the delayed terms appear as "
        "'b1A expð�jsÞ þ b2Aj expð�jsÞ' with no exponential in T0); no term-by-term reading is reliable.",
        comparable=False,
    ),
    Printed(
        id="Lambda_superharmonic",
        section="5.2",
        title="Particular-solution amplitude Λ",
        printed=_Lam,
        reading="'K ¼ F0 2ð1�X2Þ' = F0/(2(1 − Ω²)).",
        domain=_DOM2,
    ),
    Printed(
        id="ae_superharmonic",
        section="5.2",
        title="Effective damping a_e, superharmonic resonance",
        printed=_ae,
        reading="'ae ¼ �a2� b1 2sinðsÞ þ b2 2cosðsÞ' = −α/2 − (b1/2) sin τ + (b2/2) cos τ (as in 5.1).",
    ),
    Printed(
        id="sigma_e_superharmonic",
        section="5.2",
        title="Effective detuning σ_e, superharmonic resonance (printed without σ)",
        printed=_sige_nosig,
        reading="'re ¼ b1 2cosðsÞ þ b2 2sinðsÞ' = (b1/2) cos τ + (b2/2) sin τ: printed without the detuning σ "
        "(unlike 5.1); transcribed as printed.",
    ),
    Printed(
        id="eq30",
        section="5.2",
        title="Steady-state frequency-response equation, superharmonic resonance",
        printed=sp.Eq(
            (r0 * sigma_e - 3 * lam / 8 * r0**3 - 3 * lam * Lambda**2 * r0) ** 2
            + (ae * r0 + 3 * beta / 8 * r0**3 + 3 * beta * Omega**2 * Lambda**2 * r0) ** 2,
            (Lambda**3 * beta * Omega**3) + (Lambda**3 * lam),
        ),
        reading="'… ¼ K3bX3� � þ ðK3kÞ' = (Λ³βΩ³) + (Λ³λ): right-hand side printed unsquared, kept so; note "
        "'þ aer0 þ3b8 r30' (+ signs, unlike Eq. (24))." + _WHERE_NOTE + " Here σ_e has no σ, as printed.",
        scale_free_of=(r0, sigma),
        where=_W2,
        domain=_DOM2,
    ),
    Printed(
        id="rc_superharmonic",
        section="5.2",
        title="Critical amplitude r_c, superharmonic resonance",
        printed=_rc,
        reading=_RC_NOTE + " a_e's printed definition (5.2) is in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="eq31",
        section="5.2",
        title="Critical forcing, superharmonic resonance",
        printed=sp.Eq(Fc**2 * (Lambda**3 * beta * Omega**3 + Lambda**3 * lam), _Fc2_rhs),
        reading="'F2critical½K 3bX3 þK3k� ¼ …' = F²critical [Λ³βΩ³ + Λ³λ] = (9λ²/16 − 27β²/16) rc⁶ + 3β a_e rc⁴ + "
        "4 a_e² rc² (right side identical to Eq. (25)); r_c kept as unknown (value rc_superharmonic); a_e and Λ "
        "in `where`. Note Λ itself contains F0.",
        scale_free_of=(Fc, rc),
        where={ae: _ae, Lambda: _Lam},
        domain=_DOM2,
    ),
    Printed(
        id="P_superharmonic",
        section="5.2",
        title="P of λ² + Pλ + Q = 0, superharmonic resonance",
        printed=2 * ae + 3 * beta / 2 * r0**2,
        reading="'P ¼ 2ae þ3b2 r20 � �' = 2a_e + (3β/2) r0². a_e in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="Q_superharmonic",
        section="5.2",
        title="Q of λ² + Pλ + Q = 0, superharmonic resonance (sign '−' between products)",
        printed=_Q2m,
        reading="'Q ¼ ae þ 9b8 r20 � ae þ 3b8 r20 � � re � 3k8 r20 � re � 9k8 r20': after the closing paren "
        "'�' comes a second '�' where 5.1 has 'þ'; read as '−' (the glyph table's '�'), although '�' is also "
        "used for ± and the sign is not certain; the '+' reading is Q_superharmonic_alt." + _WHERE_NOTE
        + " σ_e has no σ, as printed.",
        where={ae: _ae, sigma_e: _sige_nosig},
    ),
    Printed(
        id="Q_superharmonic_alt",
        section="5.2",
        title="Q, superharmonic resonance, with '+' between the products",
        printed=_Q1,
        reading="Alternative reading of the unreadable sign: '+', as in 5.1." + _WHERE_NOTE
        + " σ_e has no σ, as printed.",
        where={ae: _ae, sigma_e: _sige_nosig},
    ),
    # ---------------------------------------------------------------- 5.3
    Printed(
        id="ae_subharmonic",
        section="5.3",
        title="Effective damping a_e, subharmonic resonance",
        printed=_ae,
        reading="'ae ¼ �a2� b1 2sinðsÞ þ b2 2cosðsÞ' = −α/2 − (b1/2) sin τ + (b2/2) cos τ (as in 5.1).",
    ),
    Printed(
        id="sigma_e_subharmonic",
        section="5.3",
        title="Effective detuning σ_e, subharmonic resonance (printed without σ)",
        printed=_sige_nosig,
        reading="'re ¼ b1 2cosðsÞ þ b2 2sinðsÞ' = (b1/2) cos τ + (b2/2) sin τ, printed without σ; as printed.",
    ),
    Printed(
        id="eq32",
        section="5.3",
        title="Steady-state frequency-response equation, subharmonic resonance",
        printed=sp.Eq(
            (r0 * sigma_e - 3 * lam / 8 * r0**2 - 3 * lam * Lambda**2) ** 2
            + (ae * r0 + 3 * beta / 8 * r0**2 + 3 * beta * Omega**2 * Lambda**2) ** 2,
            (3 * beta * Lambda * Omega / 4 * r0) ** 2 + (3 * Lambda * lam / 4 * r0) ** 2,
        ),
        reading="Powers of r0 as printed ('r20', no r0 on the Λ² terms); right side from '3bKX4 r0 � �2' and "
        "'3Kk4 r0 � �2' = ((3βΛΩ/4) r0)² + ((3Λλ/4) r0)²." + _WHERE_NOTE
        + " Λ = F0/(2(1 − Ω²)) of Eq. (28) is reused; σ_e has no σ, as printed.",
        scale_free_of=(r0, sigma),
        where=_W3,
        domain=_DOM3,
    ),
    Printed(
        id="p_subharmonic",
        section="5.3",
        title="p of r0² = p ± (p² − q)^{1/2}, subharmonic resonance",
        printed=(-3 * beta / 8 * (ae + 3 * beta * Omega**2 * Lambda**2) + 3 * lam / 8 * (sigma_e - 3 * lam * Lambda**2)
                 + (3 * beta * Lambda * Omega / 16 * r0) ** 2 + (3 * Lambda * lam / 16 * r0) ** 2),
        reading="'p ¼ �3b8 ae þ 3bX2K2� � þ 3k8ðre � 3kK2Þ þ 3bKX 16r0 � �2 þ 3Kk 16 r0 � �2'; '16r0' read as "
        "(3βΛΩ/16)·r0 (not /(16 r0)), matching the separated '3Kk 16 r0' of the next term; p contains r0 as "
        "printed." + _WHERE_NOTE,
        where=_W3,
        domain=_DOM3,
    ),
    Printed(
        id="q_subharmonic",
        section="5.3",
        title="q of r0² = p ± (p² − q)^{1/2}, subharmonic resonance (garbled)",
        printed=(p_s**2 / 4 - (9 * beta / 64 + 9 * lam / 64)
                 * sp.sqrt((sigma_e - 3 * lam * Lambda**2) ** 2 + (ae - 3 * beta * Omega**2 * Lambda**2) ** 2)),
        reading="Not comparable: 'q ¼ p2 4� 9b 64þ 9k 64 � �re � 3kK2� �2 þ ae � 3bX2K2� �2 � 1=2' is garbled "
        "(no powers on 9β/64, 9λ/64; the opening of the bracket raised to 1/2 is lost). Best reading transcribed: "
        "q = p²/4 − (9β/64 + 9λ/64)((σe − 3λΛ²)² + (a_e − 3βΩ²Λ²)²)^{1/2}, p the printed p (p_subharmonic).",
        comparable=False,
    ),
    Printed(
        id="P_subharmonic",
        section="5.3",
        title="P of λ² + Pλ + Q = 0, subharmonic resonance",
        printed=2 * ae,
        reading="'P ¼ 2ae'. a_e in `where`.",
        where={ae: _ae},
    ),
    Printed(
        id="Q_subharmonic",
        section="5.3",
        title="Q of λ² + Pλ + Q = 0, subharmonic resonance",
        printed=((ae - 3 * beta / 8 * r0**2) * (ae + 3 * beta / 8 * r0**2)
                 + (sigma_e - 3 * lam / 8 * r0**2) * (sigma_e - 3 * lam / 8 * r0**2)),
        reading="'Q ¼ ae �3b8 r20 � ae þ 3b8 r20 � þ re � 3k8 r20 � re � 3k8 r20' = (a_e − (3β/8) r0²)(a_e + "
        "(3β/8) r0²) + (σe − (3λ/8) r0²)²; sign between products '+' (þ)." + _WHERE_NOTE
        + " σ_e has no σ, as printed.",
        where={ae: _ae, sigma_e: _sige_nosig},
    ),
]
