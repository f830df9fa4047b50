"""derive/hopf.py: the Hopf normal form is what the theory says, and its identity checks can fail."""

import pytest
import sympy as sp

from derive import hopf
from derive.stability import characteristic
from derive.symbols import alpha, b1, b2, beta, lam, mu, r, sfb, tau


@pytest.fixture(scope="module")
def h():
    return hopf.derive_hopf()      # every step asserts its identity; this runs them


def test_cubic_coefficient_is_the_projection_onto_the_critical_eigenvector(h):
    """c + i d = −(3/4)(λ + iβω³)/p′(iω), p′ the derivative of Eq. (9) at the root (evaluated here anew)."""
    w = hopf.w
    dp = sp.diff(characteristic(), mu).subs(mu, sp.I * w)
    point = {w: sp.Rational(13, 10), tau: sp.Rational(2, 5), alpha: sp.Rational(-1, 25), lam: sp.Rational(-15, 8),
             beta: sp.Rational(27, 10), b1: sp.Rational(3, 10), b2: sp.Rational(4, 5), sfb: -1}
    z = complex(sp.N((-sp.Rational(3, 4) * (lam + sp.I * beta * w**3) / dp).subs(point), 30))
    assert abs(complex(sp.N(h.c.subs(point), 30)) - z.real) < 1e-25
    assert abs(complex(sp.N(h.d.subs(point), 30)) - z.imag) < 1e-25


def test_rayleigh_oscillator_without_feedback(h):
    """b1 = b2 = 0: Hopf at α = 0, ω = 1, r′ = −(α/2) r − (3β/8) r³, so r = √(−4α/(3β)); λ drops out of c."""
    at = {b1: 0, b2: 0, alpha: 0, hopf.w: 1}
    assert sp.simplify(h.c.subs(at) + sp.Rational(3, 8) * beta) == 0
    assert not h.c.subs(at).has(lam)
    mu_alpha = h.mu_lin.subs(at).subs({hopf.db1: 0, hopf.db2: 0})
    assert sp.simplify(mu_alpha + hopf.dal / 2) == 0
    assert sp.simplify(-mu_alpha / h.c.subs(at) + 4 * hopf.dal / (3 * beta)) == 0


def test_with_delay_lambda_enters_the_cubic_coefficient(h):
    """With feedback Re p′(iω) ≠ 0 and λ changes c, not only the frequency: λ and β together set the sign."""
    assert h.c.has(lam)
    point = {hopf.w: sp.Rational(6, 5), tau: sp.Rational(2, 5), alpha: 0, b1: sp.Rational(1, 2), b2: sp.Rational(1, 3),
             sfb: 1, beta: 1}
    assert sp.diff(h.c, lam).subs(point) != 0


def test_amplitude_equation_is_odd_in_r_and_linear_part_is_the_root_derivative(h):
    assert sp.expand(h.rdot.subs(r, -r) + h.rdot) == 0
    # the linear part vanishes with the unfolding: a Hopf point is an equilibrium of the amplitude equation
    assert sp.expand(h.mu_lin.subs({hopf.db1: 0, hopf.db2: 0, hopf.dal: 0})) == 0


def test_identity_check_fails_on_a_wrong_formula(h):
    """The verifier must be able to say no: a 1 % error in c, or a cubic term of the wrong sign, is caught."""
    assert hopf._is_zero(h.c - h.c)
    assert not hopf._is_zero(h.c - sp.Rational(101, 100) * h.c)
    assert not hopf._is_zero(h.c - h.c.subs(lam, -lam))
    assert not hopf._is_zero(h.d - h.d.subs(sfb, -sfb))
    # and the Hopf-curve check: p(iω) vanishes on the curve, p(iω) + 1 does not
    p_iw = sp.expand_complex(characteristic().subs(mu, sp.I * hopf.w))
    assert hopf._is_zero_on_curve(p_iw, h.curve)
    assert not hopf._is_zero_on_curve(p_iw + 1, h.curve)


@pytest.mark.slow
def test_agrees_with_section5_slow_flow_at_zero_gains():
    """Eq. (22) at F0 = 0 (the multiple-scales engine of Section 5) is the Hopf form at b1 = b2 = α = 0."""
    hopf.section5_agreement()
