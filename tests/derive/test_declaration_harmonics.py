"""The hard-forced resonances of a declared model by averaging (derive.declaration.averaged_hard) against the
method of multiple scales of Section 5 (derive.multiple_scales, a different derivation): for the paper's model
the slow flows, the frequency responses and the subharmonic's trivial rate are the same expressions."""

import pytest
import sympy as sp

from derive import declaration as d
from derive import multiple_scales as ms
from derive.checks import DerivationError
from derive.symbols import Lambda, Omega, r, sfb, sigma, tau


def _same(a, b) -> bool:
    """a − b is zero as a rational function, with sfb² = 1 and sin² + cos² = 1 (of θ, τ, Ωτ)."""
    e = sp.expand(sp.numer(sp.together(sp.expand(a - b))))
    e = sp.expand(e.subs(sfb**2, 1))
    for ang in (ms.theta_s, tau, Omega * tau):
        e = sp.expand(e.subs(sp.sin(ang) ** 2, 1 - sp.cos(ang) ** 2))
    return e == 0


@pytest.mark.parametrize("res", [res for res in d.RESONANCES if res.forcing == "hard"], ids=lambda res: res.name)
def test_the_averaged_slow_flow_of_the_papers_model_is_section_5s(res):
    mine = d.averaged_hard(d.PAPER, res)
    theirs = ms.derive_resonance(res.name)
    to_ms = {d._R: r, d._THETA: ms.theta_s, d._SIGMA: sigma}
    lam_ = {Lambda: theirs.Lam}
    f, g = (sp.sympify(e).xreplace(to_ms) for e in mine["flow"])
    assert _same(f, theirs.f.subs(lam_)) and _same(g, theirs.g.subs(lam_))
    # the frequency response: Section 5's |rσ/n + C|² − |K|², divided by r² where r = 0 is a steady state
    G = sp.Add(*(sp.sympify(c).xreplace(to_ms) * r ** (len(mine["G"]) - 1 - i) for i, c in enumerate(mine["G"])))
    ref = ms.derive_response(res.name).G.subs(lam_)
    assert _same(G * (r**2 if res.trivial_branch else 1), ref)
    if res.trivial_branch:
        assert _same(sp.sympify(mine["trivial_rate"]), theirs.trivial_rate.subs(lam_))


def test_the_forced_amplitude_and_a_wrong_declaration_are_checked():
    assert sp.simplify(d.hard_forced_amplitude() - 2 * ms.derive_resonance("superharmonic").Lam) == 0
    wrong = d.Resonance("superharmonic", (3, 1), "hard", 1, False, "Omega = 1 + sigma")   # the primary's detuning
    with pytest.raises(DerivationError, match="detuning"):
        d.averaged_hard(d.PAPER, wrong)
    wrong = d.Resonance("subharmonic", (1, 3), "hard", 3, False, "Omega = 3 + sigma")     # r = 0 is a steady state
    with pytest.raises(DerivationError, match="declared not to be"):
        d.averaged_hard(d.PAPER, wrong)
    damper = d.user_declaration("quadratic damper", {"alpha": "v", "c": "v*|v|"})
    with pytest.raises(d.DeclarationError, match="smooth terms only"):
        d.averaged_hard(damper, d.RESONANCES[1])
    assert d.hard_resonance_functions(damper) == []


def test_a_resonance_no_term_excites_has_no_functions():
    # y² alone makes harmonics 0 and 2Ω of the forced motion: neither 3Ω nor Ω/3 is forced at first order
    quad = d.user_declaration("quadratic spring", {"alpha": "v", "a2": "y^2"})
    for res in d.RESONANCES[1:]:
        with pytest.raises(d.DeclarationError, match="not excited at first order"):
            d.averaged_hard(quad, res)
    assert d.hard_resonance_functions(quad) == []
