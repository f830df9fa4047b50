"""derive.multiple_scales: the engine's steps checked by independent means.

Fast tests cover the Laurent/conjugation helpers. The engine itself takes tens of seconds (it starts
from Section 2's derived field), so everything that needs it is marked slow:

* the secular terms are the e^{±jT0} Fourier coefficients of the order-ε right-hand side, computed
  here by numerical quadrature over a period of the actual y0 substituted into Eq. (18)/(27);
  once the modulation equation holds they vanish, and the e^{−jT0} one is the conjugate;
* the linear limit (λ = β = 0): the frequency response is the first-order expansion of the exact
  steady state of the linear delayed oscillator; τ → 0 gives the undelayed ODE's a_e, σ_e;
* the verifier judges the re-derived Section 5 and is shown to say "differs" when a printed entry
  that agrees is mutated.
"""

import cmath
import math

import numpy as np
import pytest
import sympy as sp

from derive import multiple_scales as M
from derive.symbols import F0, Lambda, Omega, T0, T1, alpha, b1, b2, beta, eps, lam, r, sfb, sigma, tau

I = sp.I


# ------------------------------------------------------------------ fast: helpers

def test_laurent_collects_exponentials_including_delays():
    e = 3 * sp.exp(I * T0) * sp.exp(-I * tau) + sp.cos(Omega * T0) + 2 * sp.exp(I * (2 * T0 - Omega * T0))
    lau = M._laurent(e)
    assert set(lau) == {(1, 0), (0, 1), (0, -1), (2, -1)}
    assert sp.simplify(lau[(1, 0)] - 3 * sp.exp(-I * tau)) == 0
    assert lau[(0, 1)] == sp.Rational(1, 2) and lau[(0, -1)] == sp.Rational(1, 2)
    assert lau[(2, -1)] == 2


def test_laurent_drops_cancelling_terms_and_refuses_non_integer_frequencies():
    assert M._laurent(sp.exp(I * T0) - sp.exp(I * T0)) == {}
    with pytest.raises(AssertionError):
        M._laurent(sp.exp(I * T0 / 2))


def test_conjugate_swaps_amplitudes_and_conjugates_numbers():
    e = (2 + 3 * I) * M.Asym ** 2 * M.Absym * sp.exp(-I * tau) + M.Ap
    c = M._conj(e)
    assert sp.expand(c - ((2 - 3 * I) * M.Absym ** 2 * M.Asym * sp.exp(I * tau) + M.Abp)) == 0
    assert sp.expand(M._conj(c) - sp.expand(e)) == 0


def test_real_imag_split():
    th = M.theta_s
    e = (1 + 2 * I) * sp.exp(I * th) * r
    re_, im_ = M._real_imag(e)
    assert sp.simplify(re_ - r * (sp.cos(th) - 2 * sp.sin(th))) == 0
    assert sp.simplify(im_ - r * (sp.sin(th) + 2 * sp.cos(th))) == 0


# ------------------------------------------------------------------ slow: the engine

_POINT = {lam: -0.7, alpha: 0.3, beta: 0.4, b1: 0.25, b2: -0.15, tau: 0.6, F0: 0.8, sfb: 1, sigma: 0.37}
_OMEGA_AT = {"primary": None, "superharmonic": sp.Rational(1, 3), "subharmonic": sp.Integer(3)}
_PERIOD = {"primary": 2 * math.pi, "superharmonic": 6 * math.pi, "subharmonic": 2 * math.pi}


def _numeric_projection(name, A_val, Ap_val, harmonic):
    """(1/T)∫ rhs1(T0) e^{−j·harmonic·T0} dT0 over a period, rhs1 the order-ε right-hand side with y0 inserted.

    T1 = 0; for the hard resonances Ω is at the exact resonance, so the e^{jbΩT0} terms are periodic.
    """
    res, order0, rhs1 = M.expansion(name)
    ms = M.derive_resonance(name)
    B = ms.B
    y0fun = M._ansatz(res, B)
    e = M._substitute_y0(rhs1, y0fun)
    sub = dict(_POINT)
    if _OMEGA_AT[name] is not None:
        sub[Omega] = _OMEGA_AT[name]
    sub.update({M.Asym: A_val, M.Absym: A_val.conjugate(), M.Ap: Ap_val, M.Abp: Ap_val.conjugate(), T1: 0})
    f = sp.lambdify(T0, e.subs(sub), "mpmath")
    Tp = _PERIOD[name]
    n = 720
    ts = np.arange(n) * Tp / n                # the trapezoidal rule is exact for trigonometric polynomials
    vals = np.array([complex(f(t)) for t in ts])
    return np.mean(vals * np.exp(-1j * harmonic * ts))


def _secular_value(name, A_val, Ap_val, conj=False):
    ms = M.derive_resonance(name)
    sub = dict(_POINT)
    if _OMEGA_AT[name] is not None:
        sub[Omega] = _OMEGA_AT[name]
        sub[Lambda] = ms.Lam.subs(sub)
    sub.update({M.Asym: A_val, M.Absym: A_val.conjugate(), M.Ap: Ap_val, M.Abp: Ap_val.conjugate(), T1: 0})
    expr = M._conj(ms.secular) if conj else ms.secular
    return complex(sp.N(expr.subs(sub), 20))


@pytest.mark.slow
@pytest.mark.parametrize("name", list(M.RESONANCES))
def test_secular_terms_are_the_resonant_fourier_coefficients_and_vanish(name):
    A_val = 0.31 - 0.22j
    Ap_val = 0.05 + 0.07j
    proj = _numeric_projection(name, A_val, Ap_val, 1)
    assert abs(proj - _secular_value(name, A_val, Ap_val)) < 1e-10
    # the e^{−jT0} coefficient is the conjugate (the right-hand side is real)
    proj_m = _numeric_projection(name, A_val, Ap_val, -1)
    assert abs(proj_m - _secular_value(name, A_val, Ap_val, conj=True)) < 1e-10
    # with A' from the modulation equation the resonant terms vanish
    ms = M.derive_resonance(name)
    sol = sp.solve(ms.secular, M.Ap)[0]
    sub = dict(_POINT)
    if _OMEGA_AT[name] is not None:
        sub[Omega] = _OMEGA_AT[name]
        sub[Lambda] = ms.Lam.subs(sub)
    sub.update({M.Asym: A_val, M.Absym: A_val.conjugate(), T1: 0})
    Ap_mod = complex(sp.N(sol.subs(sub), 20))
    assert abs(_numeric_projection(name, A_val, Ap_mod, 1)) < 1e-10


@pytest.mark.slow
def test_linear_limit_is_the_first_order_exact_linear_response():
    """λ = β = 0: G = 0 gives r² = F0²/(4(σ_e² + a_e²)); the exact linear delayed oscillator gives
    |Y|⁻² = |1 − Ω² + jεαΩ − εs(b1 + jΩb2)e^{−jΩτ}|²/(εF0)², Ω = 1 + εσ, whose O(1) part must agree."""
    ms = M.derive_resonance("primary")
    G = M.derive_response("primary").G.subs({lam: 0, beta: 0})
    r2 = sp.solve(G, r)
    r_ms = [x for x in r2 if sp.N(x.subs(_POINT)) > 0][0]
    Om = 1 + eps * sigma
    D = 1 - Om**2 + I * eps * alpha * Om - eps * sfb * (b1 + I * Om * b2) * sp.exp(-I * Om * tau)
    lead = sp.expand(sp.series(D / eps, eps, 0, 1).removeO())
    exact0 = F0 / sp.Abs(lead)
    for pt in (_POINT, {**_POINT, tau: 0, sfb: -1}, {**_POINT, sigma: -1.3, tau: 2.2}):
        assert abs(complex(sp.N(r_ms.subs(pt))) - complex(sp.N(exact0.subs(pt)))) < 1e-12
    # the effective coefficients are the O(ε) part of the exact denominator: D/ε → −2(σ_e + j a_e),
    # so a_e is a growth rate (a_e < 0: damped), the sign Eq. (24) uses
    for s_ in (1, -1):
        assert sp.simplify(sp.expand((lead + 2 * (ms.sige + I * ms.ae)).subs(sfb, s_).rewrite(sp.exp))) == 0


@pytest.mark.slow
def test_tau_zero_gives_the_undelayed_ode():
    """At τ = 0 the feedback is ÿ + (α − s b2)ẏ + (1 − s b1)y: damping (α − s b2)/2, natural frequency
    ≈ 1 − s b1/2, so a_e = −(α − s b2)/2 and σ_e = σ + s b1/2 (the undelayed ODE's primary resonance)."""
    ms = M.derive_resonance("primary")
    assert sp.expand(ms.ae.subs(tau, 0) + (alpha - sfb * b2) / 2) == 0
    assert sp.expand(ms.sige.subs(tau, 0) - (sigma + sfb * b1 / 2)) == 0
    # the slow flow at τ = 0 does not involve a delay at all
    assert not ms.f.subs(tau, 0).has(tau) and not ms.g.subs(tau, 0).has(tau)


@pytest.mark.slow
def test_jacobian_determinant_is_proportional_to_the_vertical_tangent():
    """Q = 0 exactly at a vertical tangent: det J = (dG/du)·(something nonzero) on the branch (primary)."""
    R = M.derive_response("primary")
    ms = R.ms
    u = M.u
    vert = sp.expand(sp.diff(sp.expand(R.G.subs(r, sp.sqrt(u))), u).subs(u, r**2))
    assert sp.simplify(M._tidy(ms.det) - M._tidy(vert)) == 0


# ------------------------------------------------------------------ verification of Section 5

@pytest.fixture(scope="module")
def section5():
    from derive.printed import by_id
    return by_id(), M.rederived()


def test_every_section5_entry_is_rederived_and_judged(section5):
    from derive.verify import judge
    entries, red = section5
    ids = [i for i, e in entries.items() if e.section.startswith("5")]
    missing = [i for i in ids if i not in red]
    assert not missing
    # a selection that takes seconds; `qcar verify --section 5` (docs/errata.md) judges them all
    expect = {"eq23": "match", "eq24": "match", "ae_primary": "match", "sigma_e_primary": "match",
              "eq20": "match", "eq22": "match", "P_primary": "differs", "vertical_tangent_primary": "differs",
              "sigma_e_superharmonic": "differs", "Q_primary": "differs", "sigma_e_subharmonic": "differs",
              "eq31": "differs"}
    for i, want in expect.items():
        assert judge(entries[i], red[i]).status == want, i


@pytest.mark.parametrize("entry_id, mutate_fn", [
    ("eq23", lambda e: sp.Eq(e.lhs.subs(sp.Rational(3, 8), sp.Rational(3, 4)), e.rhs)),
    ("eq24", lambda e: sp.Eq(e.lhs, e.rhs * 2)),
    ("ae_primary", lambda e: e.subs(alpha, 2 * alpha)),
    ("sigma_e_primary", lambda e: e - sigma / 2),
    ("eq20", lambda e: sp.Eq(e.lhs.subs(beta, -beta), e.rhs)),
])
def test_mutated_section5_entries_differ(section5, entry_id, mutate_fn):
    from derive.verify import judge, mutate
    entries, red = section5
    entry = entries[entry_id]
    assert judge(entry, red[entry_id]).status == "match"
    assert judge(mutate(entry, mutate_fn(entry.printed)), red[entry_id]).status == "differs"
