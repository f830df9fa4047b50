"""Section 3 derivation: Eqs. (9)-(12) from the model, and how the verifier judges them."""

import random

import pytest
import sympy as sp

from derive.model import derive_section2
from derive.printed import by_id
from derive.stability import characteristic, derive_section3, rederived
from derive.symbols import Delta, Delta1, Delta2, alpha, b1, b2, mu, s, sfb, t, tau
from derive.verify import judge, mutate

SECTION3 = ("eq9", "eq9_literal", "eq10", "eq11", "eq12")


def _verdicts():
    entries = by_id()
    red = rederived()
    return {k: judge(entries[k], red.get(k)) for k in SECTION3 if k in entries}


def test_characteristic_equation_from_the_scalar_equation():
    """y = ε e^{μt} in the printed second-order Eq. (5) (not the state space) gives the same p(μ)."""
    d2 = derive_section2()
    y = sp.Function("y")
    e = sp.Symbol("e")
    trial = e * sp.exp(mu * t)
    eq5 = d2.eq5.subs(sp.Symbol("F_0"), 0)
    lin = eq5.subs(y(t - tau), trial.subs(t, t - tau)).subs(y(t), trial).doit()
    lin = sp.diff(lin, e).subs(e, 0)           # first order in the amplitude
    p = sp.simplify(lin / sp.exp(mu * t))
    assert sp.simplify(sp.expand(p - characteristic())) == 0


def test_static_and_hopf_boundaries_are_roots():
    d = derive_section3()
    p = characteristic()
    assert sp.simplify(p.subs({mu: 0, b1: d.eq10.rhs}).subs(sfb, 1)) == 0
    assert sp.simplify(p.subs({mu: 0, b1: d.eq10.rhs}).subs(sfb, -1)) == 0
    on_curve = p.subs(mu, sp.I * s).subs({b1: d.hopf[0], b2: d.hopf[1]})
    rng = random.Random(3)
    for _ in range(6):
        pt = {s: sp.Rational(rng.uniform(0.1, 4)), tau: sp.Rational(rng.uniform(0, 5)),
              alpha: sp.Rational(rng.uniform(-1, 1)), sfb: rng.choice((1, -1))}
        assert abs(complex(on_curve.subs(pt).evalf(30))) < 1e-20


def test_regular_hopf_curve_limit_at_zero_frequency():
    """The sinc form equals the Cramer form, and at s → 0 the curve meets the static line."""
    d = derive_section3()
    b2_cramer = d.hopf[1]
    assert sp.simplify(sp.limit(b2_cramer, s, 0) - sfb * (tau + alpha)) == 0
    assert sp.simplify(d.hopf_regular[1].subs(s, 0) - sfb * (tau + alpha)) == 0
    assert sp.simplify(d.hopf[0].subs(s, 0) - d.eq10.rhs) == 0


def test_cramer_determinant_is_minus_s():
    d = derive_section3()
    assert sp.simplify(d.dets[Delta] + s) == 0


def test_verifier_statuses_for_section3():
    v = _verdicts()
    assert set(v) == set(SECTION3), "the printed registry lacks Section 3 entries"
    for k in ("eq9", "eq10", "eq11", "eq12"):
        assert v[k].status == "match", (k, v[k].note)
    # The literal extraction has the time t in the exponent: wrong, and the verifier names why.
    assert v["eq9_literal"].status == "differs"
    assert "time t" in v["eq9_literal"].note


@pytest.mark.parametrize("entry_id, mutated", [
    # exponent of the wrong sign
    ("eq9", lambda: sp.Eq(mu**2 + alpha * mu + 1, (b1 + b2 * mu) * sp.exp(mu * tau))),
    # damping sign flipped
    ("eq9", lambda: sp.Eq(mu**2 - alpha * mu + 1, (b1 + b2 * mu) * sp.exp(-mu * tau))),
    # real-part equation with +s^2
    ("eq11", lambda: (sp.Eq(-b1 * sp.sin(s * tau) + b2 * s * sp.cos(s * tau), alpha * s),
                      sp.Eq(b1 * sp.cos(s * tau) + b2 * s * sp.sin(s * tau), s**2 + 1))),
    # Delta2 over -Delta
    ("eq12", lambda: (sp.Eq(b1, Delta1 / Delta), sp.Eq(b2, -Delta2 / Delta))),
])
def test_mutated_printed_forms_differ(entry_id, mutated):
    entry = by_id()[entry_id]
    red = rederived()[entry_id]
    assert judge(entry, red).status == "match"
    assert judge(mutate(entry, mutated()), red).status == "differs"


def test_opposite_feedback_sign_is_named():
    """b1 = −1 is the static boundary of U = −(b1 y(t−τ) + b2 ẏ(t−τ)); the verifier says so."""
    entry = mutate(by_id()["eq10"], sp.Eq(b1, -1))
    v = judge(entry, rederived()["eq10"])
    assert v.status == "differs"
    assert "opposite feedback sign" in v.note
