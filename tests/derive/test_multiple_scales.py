"""derive.multiple_scales: the engine's steps checked by independent means.

Fast tests cover the Laurent/conjugation helpers. The engine itself takes tens of seconds (it starts
from Section 2's derived field); what needs the engine's internals is marked slow:

* the secular terms are the e^{±jT0} Fourier coefficients of the order-ε right-hand side, computed
  here by numerical quadrature over a period of the actual y0 substituted into Eq. (18)/(27);
  once the modulation equation holds they vanish, and the e^{−jT0} one is the conjugate;
* the linear limit (λ = β = 0): the frequency response is the first-order expansion of the exact
  steady state of the linear delayed oscillator; τ → 0 gives the undelayed ODE's a_e, σ_e.

The verifier's verdicts on Section 5 are each established by a computation that uses neither the
verifier nor the engine (numpy/scipy on the delayed oscillator: the linear characteristic denominator,
the numerical secularity condition and its slow flow, their steady states, Jacobians, folds and cusps;
see "verification of Section 5"), and the verifier is shown to say "differs" when a printed entry that
agrees is mutated.
"""

import math

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq, fsolve

from derive import multiple_scales as M
from derive.symbols import (
    F0, Fc, Lambda, Omega, T0, T1, ae, alpha, b1, b2, beta, eps, lam, r, r0, rc, sfb, sigma, sigma_e, tau,
)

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
#
# Each verdict asserted below is established first without the verifier and without derive.multiple_scales:
# the truth is computed with numpy/scipy from the delayed oscillator itself and held against both the
# printed and the re-derived forms. The tools:
#
# * the linear delayed oscillator's characteristic denominator D(ω) = det(jωI − A0 − A1 e^{−jωτ}), A0, A1 the
#   linearisation of the simulated field (generated.model.rhs) by central differences, with the gains and
#   damping scaled by ε: its O(ε) part at the resonant harmonic ω = 1 + εσ/n is −2(σ_e + j a_e);
# * the order-ε right-hand side (the simulated field beyond ÿ + y, and −2D0D1y0) with y0 inserted, on a
#   grid of T0, projected on e^{jT0} by the trapezoidal rule (exact for these trigonometric polynomials):
#   its vanishing is the secularity condition, from which the slow flow (r′, θ′) follows by complex
#   arithmetic;
# * steady states, Jacobians (central differences), folds and cusps of that numerical slow flow.

@pytest.fixture(scope="module")
def section5():
    from derive.printed import by_id
    return by_id(), M.rederived()


PT5 = {lam: 0.8, alpha: 0.3, beta: 0.2, b1: 0.25, b2: -0.15, tau: 0.6, F0: 0.8, sigma: 0.37}
FOLD5 = {lam: 1.0, alpha: 0.2, beta: 0.1, b1: 0.1, b2: -0.1, tau: 0.5, F0: 1.0}   # hardening, folds for σ > 0


def _field_args(p, scale=1.0):
    return {"lam": p[lam], "alpha": scale * p[alpha], "beta": p[beta], "b1": scale * p[b1], "b2": scale * p[b2],
            "F0": 0.0, "Omega": 1.0, "feedback_sign": 1}


def _linear_denominator(omega, p, eps_):
    """D(ω) of the linear delayed oscillator with α, b1, b2 scaled by ε, from the simulated field."""
    from generated import model as gm
    par, h = _field_args(p, eps_), 1e-6
    cols = []
    for k in range(4):
        e = np.zeros(4)
        e[k] = h
        cols.append((np.array(gm.rhs(*e, 0.0, **par)) - np.array(gm.rhs(*(-e), 0.0, **par))) / (2 * h))
    J = np.array(cols).T
    return np.linalg.det(1j * omega * np.eye(2) - J[:, :2] - J[:, 2:] * np.exp(-1j * omega * p[tau]))


def _effective(p, n):
    """(a_e, σ_e) from the O(ε) part of D at the resonant harmonic ω = 1 + εσ/n (central difference in ε;
    D(ε = 0) = 0 at ω = 1, and the O(ε²) error of the difference is ~1e-8 at ε = 1e-4)."""
    e_ = 1e-4
    w = e_ * p[sigma] / n
    L = (_linear_denominator(1 + w, p, e_) - _linear_denominator(1 - w, p, -e_)) / (2 * e_)
    return -L.imag / 2, -L.real / 2


def _secular(A, Ap, p, kind="primary"):
    """(1/T)∫ rhs1(T0) e^{−jT0} dT0 at T1 = 0, by the trapezoidal rule over a period.

    rhs1 is the order-ε right-hand side of D0²y1 + y1 = rhs1 with y0 inserted: −2D0D1y0 plus the part of
    the simulated field (generated.model.rhs) beyond the oscillator, ÿ + y, which is of order ε (λ, α, β,
    b1, b2 and, for the primary resonance, F0; at T1 = 0 the forcing is F0 sin T0), at y0 and its delayed
    value y0(T0 − τ). y0 = A e^{jT0} + c.c., plus for the superharmonic resonance the particular solution
    F0 sin(ΩT0)/(1 − Ω²) of D0²y0 + y0 = F0 sin ΩT0 at the exact resonance Ω = 1/3 (F0 then of order 1).
    """
    from generated import model as gm
    if kind == "primary":
        T_ = np.arange(64) * 2 * np.pi / 64
        part, Om = 0.0, 1.0
    else:
        Om = 1 / 3
        T_ = np.arange(192) * 6 * np.pi / 192
        part = p[F0] / (1 - Om**2)

    def y0(s_):
        return 2 * np.real(A * np.exp(1j * s_)) + part * np.sin(Om * s_)

    def dy0(s_):
        return 2 * np.real(1j * A * np.exp(1j * s_)) + part * Om * np.cos(Om * s_)
    par = {**_field_args(p), "F0": p[F0] if kind == "primary" else 0.0}
    beyond = gm.rhs(y0(T_), dy0(T_), y0(T_ - p[tau]), dy0(T_ - p[tau]), T_, **par)[1] + y0(T_)
    rhs1 = -2 * 2 * np.real(1j * Ap * np.exp(1j * T_)) + beyond
    return np.mean(rhs1 * np.exp(-1j * T_))


def _slow_flow(r_, th, p):
    """(r′, θ′) of the primary resonance from the secularity condition: A = (r/2)e^{jΦ}, θ = σT1 − Φ − π/2
    (at T1 = 0, Φ = −θ − π/2); the condition is affine in A′ (its only A′ term is −2jA′), so
    A′ = c(A, 0)/(2j), r′ = 2 Re(A′e^{−jΦ}), Φ′ = 2 Im(A′e^{−jΦ})/r, θ′ = σ − Φ′."""
    Phi_ = -th - np.pi / 2
    Ap = _secular(r_ / 2 * np.exp(1j * Phi_), 0.0, p) / 2j
    w = Ap * np.exp(-1j * Phi_)
    return np.array([2 * w.real, p[sigma] - 2 * w.imag / r_])


def _steady_states(p):
    """Distinct zeros (r0 > 0, θ0) of the numerical slow flow, from a grid of starting points."""
    found = []
    for r_start in (0.2, 0.6, 1.0, 1.6, 2.4):
        for th_start in np.linspace(-3, 3, 7):
            z, info, ok, _ = fsolve(lambda z: _slow_flow(z[0], z[1], p), (r_start, th_start), full_output=True,
                                    xtol=1e-13)
            if ok == 1 and z[0] > 1e-3 and np.max(np.abs(_slow_flow(z[0], z[1], p))) < 1e-11:
                z = (z[0], (z[1] + np.pi) % (2 * np.pi) - np.pi)
                if all(abs(z[0] - q[0]) > 1e-6 for q in found):
                    found.append(z)
    assert found
    return found


def _jacobian(r_, th, p, h=1e-6):
    cols = [(_slow_flow(r_ + h * e[0], th + h * e[1], p) - _slow_flow(r_ - h * e[0], th - h * e[1], p)) / (2 * h)
            for e in ((1, 0), (0, 1))]
    return np.array(cols).T


def _response_cubic(p, kind="primary"):
    """Coefficients (u³ … u⁰) of the frequency response G(u) in u = r², from the secularity condition: at
    a steady state A′ = jσA (Φ′ = σ), so c(A, jσA) = A(ℓ(|A|²) + 2σ) + K = 0 with K = c(0, 0) and ℓ from
    c(A, 0) − K = Aℓ, hence G(u) = (u/4)|ℓ + 2σ|² − |K|², a cubic: interpolated exactly at u = 0, 1, 2, 3."""
    K = _secular(0.0, 0.0, p, kind)
    us = np.array([0.0, 1.0, 2.0, 3.0])
    G = []
    for u_ in us:
        A = np.sqrt(u_) / 2
        if u_:
            ell = (_secular(A, 0.0, p, kind) - K) / A
            turned = (_secular(A * np.exp(0.7j), 0.0, p, kind) - K) / (A * np.exp(0.7j))
            assert abs(ell - turned) < 1e-12                  # ℓ depends on |A| only (the phase is free)
        else:
            ell = 0.0
        G.append(u_ / 4 * abs(ell + 2 * p[sigma]) ** 2 - abs(K) ** 2)
    return np.linalg.solve(np.vander(us, 4), G)


def _value5(expr, p, extra=None):
    e = sp.sympify(expr).subs(sfb, 1).subs({**p, **(extra or {})})
    assert not e.free_symbols, e.free_symbols
    return complex(sp.N(e, 20))


def _printed5(entries, key):
    """A printed Section 5 entry with its printed definitions (``where``: a_e, σ_e, Λ) substituted."""
    e = entries[key]
    sub = dict(e.where)
    if isinstance(e.printed, tuple):
        return tuple(sp.Eq(c.lhs.subs(sub, simultaneous=True), c.rhs.subs(sub, simultaneous=True))
                     for c in e.printed)
    if isinstance(e.printed, sp.Eq):
        return sp.Eq(e.printed.lhs.subs(sub, simultaneous=True), e.printed.rhs.subs(sub, simultaneous=True))
    return sp.sympify(e.printed).subs(sub, simultaneous=True)


def _status5(section5, key):
    from derive.verify import judge
    entries, red = section5
    return judge(entries[key], red[key])


@pytest.mark.parametrize("key, n", [("ae_primary", 1), ("sigma_e_primary", 1), ("ae_superharmonic", 1),
                                    ("sigma_e_superharmonic", 1), ("ae_subharmonic", 3), ("sigma_e_subharmonic", 3)])
def test_effective_coefficients_are_the_linear_oscillators_at_the_resonant_harmonic(section5, key, n):
    """a_e, σ_e against −Im, −Re of the O(ε) part of D/2 at the harmonic that resonates, 1 + εσ/n: 3Ω for the
    superharmonic (n = 1), Ω/3 for the subharmonic (n = 3, Ω = 3 + εσ). The printed σ_e of 5.2 and 5.3 lack
    σ (5.2) and σ/3 (5.3), so they differ wherever σ ≠ 0; the printed a_e and the primary σ_e agree."""
    entries, red = section5
    agrees = []
    for p in (PT5, {**PT5, tau: 0.0, sigma: -1.3}, {**PT5, tau: 2.2, b1: -0.4}):
        ae_true, se_true = _effective(p, n)
        truth = ae_true if key.startswith("ae") else se_true
        assert abs(_value5(red[key].expr, p) - truth) < 1e-7
        error = abs(_value5(_printed5(entries, key), p) - truth)
        agrees.append(error < 1e-7)
        assert error < 1e-7 or error > 1e-2                  # agreement or a plain disagreement, nothing between
    printed_right = key not in ("sigma_e_superharmonic", "sigma_e_subharmonic")
    assert agrees == [printed_right] * 3
    v = _status5(section5, key)
    assert v.status == ("match" if printed_right else "differs"), v.note


def _modulation_atoms(A_, Ap_):
    from derive.printed.section5 import Amp
    return {sp.Derivative(Amp(T1), T1): Ap_, Amp(T1): A_}


def test_eq20_is_the_resonant_fourier_coefficient(section5):
    """Printed and re-derived Eq. (20) are, at random A, A′, a constant multiple of the e^{jT0} coefficient of
    the order-ε right-hand side (at T1 = 0), computed by the trapezoidal rule."""
    entries, red = section5
    rng = np.random.default_rng(20)
    for form in (_printed5(entries, "eq20"), red["eq20"].expr):
        ratios = []
        for _ in range(4):
            A_, Ap_ = complex(*rng.normal(size=2)), complex(*rng.normal(size=2))
            got = _value5((form.lhs - form.rhs).xreplace(_modulation_atoms(A_, Ap_)), PT5, {T1: 0})
            ratios.append(got / _secular(A_, Ap_, PT5))
        assert np.allclose(ratios, ratios[0], rtol=1e-12) and abs(ratios[0]) > 0.1
    assert _status5(section5, "eq20").status == "match"


def _polar_atoms(r_, th, rp, thp):
    from derive.printed.section5 import rF, thF
    return {sp.Derivative(rF(T1), T1): rp, sp.Derivative(thF(T1), T1): thp, rF(T1): r_, thF(T1): th}


def test_eq22_is_the_slow_flow_of_the_secularity_condition(section5):
    """At random (r, θ) the numerical slow flow (and the generated one, which qcar integrates) satisfies
    both printed equations of Eq. (22) and both re-derived ones; r′ 1 % off does not."""
    from generated import resonance as gr
    entries, red = section5
    rng = np.random.default_rng(22)
    for _ in range(4):
        r_, th = rng.uniform(0.1, 2.0), rng.uniform(-np.pi, np.pi)
        rp, thp = _slow_flow(r_, th, PT5)
        gen = gr.primary_slow_flow(r_, th, PT5[sigma], 1 + PT5[sigma], PT5[F0], PT5[tau], PT5[b1], PT5[b2],
                                   PT5[lam], PT5[alpha], PT5[beta], 1)
        assert np.allclose(gen, (rp, thp), rtol=1e-12, atol=1e-13)
        for form in (_printed5(entries, "eq22"), red["eq22"].expr):
            for eq in form:
                assert abs(_value5((eq.lhs - eq.rhs).xreplace(_polar_atoms(r_, th, rp, thp)), PT5, {T1: 0})) < 1e-12
            off = _polar_atoms(r_, th, 1.01 * rp + 1e-3, thp)
            assert abs(_value5((form[0].lhs - form[0].rhs).xreplace(off), PT5, {T1: 0})) > 1e-6
    assert _status5(section5, "eq22").status == "match"


def _r0_sigma_on(eq, p, r0v):
    """The σ (real) at which amplitude r0 satisfies a frequency-response equation, by numpy roots in σ."""
    e = sp.expand((eq.lhs - eq.rhs).subs(sfb, 1).subs({k: v for k, v in p.items() if k != sigma}).subs(r0, r0v))
    coeffs = [complex(c) for c in sp.Poly(e, sigma).all_coeffs()]
    return [z.real for z in np.roots(coeffs) if abs(z.imag) < 1e-9]


def test_eq23_eq24_are_the_steady_states_of_the_slow_flow(section5):
    """Every steady state of the numerical slow flow lies on the printed and the re-derived Eqs. (23), (24);
    conversely every (r0, σ) on the printed curves is a steady state (some θ zeroes both r′ and θ′)."""
    entries, red = section5
    for p in (PT5, {**PT5, sigma: 1.4}, {**PT5, lam: -0.7, sigma: -0.9}):
        states = _steady_states(p)
        for key in ("eq23", "eq24"):
            for eq in (_printed5(entries, key), red[key].expr):
                for r_, _ in states:
                    assert abs(_value5(eq.lhs - eq.rhs, p, {r0: r_})) < 1e-10
    for key in ("eq23", "eq24"):
        eq = _printed5(entries, key)
        for r0v in (0.3, 0.7, 1.0):       # |a_e r0 − 3βr0³/8| ≤ F0/2: the curve has points there
            sigmas = _r0_sigma_on(eq, PT5, r0v)
            assert sigmas
            for sv in sigmas:
                p = {**PT5, sigma: sv}
                ths = np.linspace(-np.pi, np.pi, 721)
                rps = [_slow_flow(r0v, x, p)[0] for x in ths]
                roots = [brentq(lambda x: _slow_flow(r0v, x, p)[0], a, b, xtol=1e-14)
                         for a, b, ra, rb in zip(ths, ths[1:], rps, rps[1:]) if ra * rb < 0]
                assert min(abs(_slow_flow(r0v, x, p)[1]) for x in roots) < 1e-9
    for key in ("eq23", "eq24"):
        assert _status5(section5, key).status == "match"


def test_P_Q_primary_against_the_jacobian_of_the_slow_flow(section5):
    """λ² + Pλ + Q is the characteristic polynomial of the slow flow's Jacobian at a steady state, so P =
    −trace and Q = det of its central-difference Jacobian. The re-derived P, Q agree at every steady state;
    the printed ones do not (the printed Q does with a_e of the opposite sign, the damping convention of
    "a_e > 0", which is the cause the verifier names; the printed P not even then: its β term is 3βr0² for
    the Jacobian's (3/2)βr0²)."""
    entries, red = section5
    ae_flip = {ae: -entries["P_primary"].where[ae]}
    checked = 0
    for p in (PT5, {**FOLD5, sigma: 1.0}, {**PT5, lam: -0.7, sigma: -0.9}):    # three states at σ = 1
        for r_, th in _steady_states(p):
            J = _jacobian(r_, th, p)
            P_true, Q_true = -np.trace(J), np.linalg.det(J)
            at = {r0: r_}
            assert abs(_value5(red["P_primary"].expr, p, at) - P_true) < 1e-7
            assert abs(_value5(red["Q_primary"].expr, p, at) - Q_true) < 1e-7
            assert abs(_value5(_printed5(entries, "P_primary"), p, at) - P_true) > 1e-3
            assert abs(_value5(entries["P_primary"].printed.subs(ae_flip), p, at) - P_true) > 1e-3
            assert abs(_value5(_printed5(entries, "Q_primary"), p, at) - Q_true) > 1e-3
            flipped = entries["Q_primary"].printed.subs({**ae_flip, sigma_e: entries["Q_primary"].where[sigma_e]})
            assert abs(_value5(flipped, p, at) - Q_true) < 1e-7
            checked += 1
    assert checked == 5
    assert _status5(section5, "P_primary").status == "differs"
    v = _status5(section5, "Q_primary")
    assert v.status == "differs" and "opposite sign" in v.note


def _discriminant(c):
    a, b, c_, d = c
    return 18 * a * b * c_ * d - 4 * b**3 * d + b**2 * c_**2 - 4 * a * c_**3 - 27 * a**2 * d**2


def test_vertical_tangent_primary_against_the_folds_of_the_response(section5):
    """The folds of the frequency response (σ where the cubic in u = r² gets a double root, located by
    brentq on its discriminant; u the double root) satisfy the re-derived vertical-tangent condition and not
    the printed one."""
    entries, red = section5
    folds = []
    grid = np.linspace(-1.0, 6.0, 141)
    disc = [_discriminant(_response_cubic({**FOLD5, sigma: sv})) for sv in grid]
    for a, b, da, db in zip(grid, grid[1:], disc, disc[1:]):
        if da * db < 0:
            sv = brentq(lambda x: _discriminant(_response_cubic({**FOLD5, sigma: x})), a, b, xtol=1e-13)
            c = _response_cubic({**FOLD5, sigma: sv})
            u_ = min((z.real for z in np.roots(np.polyder(c)) if abs(z.imag) < 1e-9 and z.real > 0),
                     key=lambda z: abs(np.polyval(c, z)))
            assert abs(np.polyval(c, u_)) < 1e-9
            folds.append((sv, u_))
    assert len(folds) == 2
    printed = _printed5(entries, "vertical_tangent_primary")
    for sv, u_ in folds:
        p, at = {**FOLD5, sigma: sv}, {r: np.sqrt(u_)}
        scale = abs(_value5(sigma_e**2 + ae**2, {}, {sigma_e: _value5(entries["sigma_e_primary"].printed, p),
                                                        ae: _value5(entries["ae_primary"].printed, p)}))
        assert abs(_value5(red["vertical_tangent_primary"].expr.lhs, p, at)) < 1e-9 * scale
        assert abs(_value5(printed.lhs - printed.rhs, p, at)) > 1e-3 * scale
    assert _status5(section5, "vertical_tangent_primary").status == "differs"


def test_eq31_against_the_cusp_of_the_superharmonic_response(section5):
    """The cusp of the superharmonic response (a triple root of the cubic in u = r², Ω frozen at 1/3 in the
    particular solution: c2² = 3c1c3 and c1² = 3c0c2, solved for (σ, F0) by fsolve) gives (F_c, r_c) = (F0,
    √u): the re-derived Eq. (31) holds there, the printed one (F0 = F_c in its Λ) does not."""
    entries, red = section5

    def triple(z):
        c = _response_cubic({**FOLD5, sigma: z[0], F0: z[1]}, "superharmonic")
        return [(c[1] ** 2 - 3 * c[0] * c[2]) / c[0] ** 2, (c[2] ** 2 - 3 * c[1] * c[3]) / c[0] ** 2]
    # from a scan of σ, F0: the response first becomes three-valued near F0 = 1.05, σ = 1.4
    z, info, ok, msg = fsolve(triple, (1.5, 1.0), full_output=True, xtol=1e-13)
    assert ok == 1, msg
    c = _response_cubic({**FOLD5, sigma: z[0], F0: z[1]}, "superharmonic")
    u_ = -c[1] / (3 * c[0])
    assert u_ > 0 and np.allclose(np.roots(c), u_, atol=1e-4)
    p = {**FOLD5, Omega: sp.Rational(1, 3), sigma: z[0], F0: z[1]}
    at = {Fc: z[1], rc: np.sqrt(u_)}
    red_eq, printed = red["eq31"].expr, _printed5(entries, "eq31")
    assert abs(_value5(red_eq.lhs - red_eq.rhs, p, at)) < 1e-8 * abs(_value5(red_eq.rhs, p, at))
    assert abs(_value5(printed.lhs - printed.rhs, p, at)) > 1e-2 * abs(_value5(printed.rhs, p, at))
    assert _status5(section5, "eq31").status == "differs"


def _primary_cusps(p):
    """Cusps (σ, u = r_c², F_c²) of the primary response: the forcing enters only c0 = −F0²/4, so the triple
    root needs c2² = 3c1c3 in σ (brentq on a scan) and then c1² = 3c0c2 fixes F0²; each is checked to be a
    triple root of the cubic at that force."""
    def h(sv):
        c = _response_cubic({**p, sigma: sv})
        return c[1] ** 2 - 3 * c[0] * c[2]
    grid = np.linspace(-6, 6, 121)
    hs = [h(x) for x in grid]
    out = []
    for a, b, ha, hb in zip(grid, grid[1:], hs, hs[1:]):
        if ha * hb < 0:
            sv = brentq(h, a, b, xtol=1e-14)
            c = _response_cubic({**p, sigma: sv})
            u_, F2 = -c[1] / (3 * c[0]), -4 * c[2] ** 2 / (3 * c[1])
            if u_ > 0 and F2 > 0:
                assert np.allclose(np.roots(_response_cubic({**p, sigma: sv, F0: np.sqrt(F2)})), u_, atol=1e-4)
                out.append((sv, u_, F2))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("key", ["rc_primary", "rc_primary_alt", "eq25", "Fcritical_primary"])
def test_critical_force_primary_against_the_cusp_of_the_response(section5, key):
    """The cusp where the primary response first becomes three-valued, located numerically (for a hardening
    and two softening springs): the re-derived r_c, F_c² and the relation of Eq. (25) hold there; the
    printed ones do not (both readings of the printed r_c are imaginary at these points). (The verifier
    spends 10-16 s on rc_primary and Fcritical_primary.)"""
    entries, red = section5
    points = [FOLD5, {**FOLD5, lam: -1.0, tau: 1.1, b1: -0.2}, {**FOLD5, lam: -0.5, beta: 0.05}]
    found = 0
    for p0 in points:
        for sv, u_, F2 in _primary_cusps(p0):
            p = {**p0, sigma: sv}
            truth = {"rc_primary": np.sqrt(u_), "rc_primary_alt": np.sqrt(u_), "Fcritical_primary": F2}
            printed = _printed5(entries, key) if key == "eq25" else (
                sp.sympify(entries[key].printed).subs(entries[key].where))
            if key == "eq25":
                at = {Fc: np.sqrt(F2), rc: np.sqrt(u_)}
                red_eq = red[key].expr
                assert abs(_value5(red_eq.lhs - red_eq.rhs, p, at)) < 1e-10 * F2
                assert abs(_value5(printed.lhs - printed.rhs, p, at)) > 1e-2 * F2
            else:
                assert abs(_value5(red[key].expr, p) - truth[key]) < 1e-8 * truth[key]
                assert abs(_value5(printed, p) - truth[key]) > 1e-2 * truth[key]
            found += 1
    assert found >= 3
    assert _status5(section5, key).status == "differs"


def test_every_section5_entry_is_rederived(section5):
    entries, red = section5
    missing = [i for i, e in entries.items() if e.section.startswith("5") and i not in red]
    assert not missing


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
