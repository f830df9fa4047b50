"""The second-order multiple-scales engine (derive.multiple_scales2) against textbook results."""

import pytest
import sympy as sp

from derive import multiple_scales2 as ms2
from derive.checks import DerivationError
from derive.declaration import PAPER, Coefficient, Declaration, Monomial, Term, default_ordering, user_declaration
from derive.symbols import r

a2, a3 = sp.symbols("a2 a3", real=True)
SPRING = Declaration("quadratic and cubic spring", (
    Term(Coefficient("a2", a2, "$a_2$", "quadratic stiffness"), Monomial(i=2)),
    Term(Coefficient("a3", a3, "$a_3$", "cubic stiffness"), Monomial(i=3))))


def test_default_ordering():
    # the paper's: every small coefficient O(eps) (Section 5); a quadratic term at eps, the rest at eps^2
    assert dict(default_ordering(PAPER)) == {"lam": 1, "alpha": 1, "beta": 1, "b1": 1, "b2": 1, "F0": 1}
    asym = user_declaration("asymmetric spring", {"a2": "y^2", "a3": "y^3", "alpha": "v"})
    assert dict(default_ordering(asym)) == {"a2": 1, "a3": 2, "alpha": 2, "b1": 2, "b2": 2, "F0": 2}
    assert asym.ordering() == default_ordering(asym) and PAPER.ordering() == default_ordering(PAPER)


def test_backbone_is_nayfeh_and_mook():
    # Nayfeh & Mook (1979) Eq. (4.2.32): u'' + u + a2 u^2 + a3 u^3 = 0 oscillates at 1 + (9 a3 - 10 a2^2) a^2/24
    ordering = default_ordering(SPRING)
    assert dict(ordering)["a2"] == 1 and dict(ordering)["a3"] == 2
    phi = ms2.backbone(SPRING, ordering)
    assert sp.expand(phi - (9 * a3 - 10 * a2**2) * r**2 / 24) == 0
    # at this ordering the first-order part is empty (a2's harmonics are not resonant): first order is blind to a2
    so = ms2.derive_second_order(SPRING, ordering)
    assert so.D1A == 0


def test_first_order_harmonics_of_a_quadratic_spring():
    # Nayfeh & Mook (1979) Eq. (4.2.27): u1 = (a2 a^2/6)(cos 2phi - 3): mean -a2 a^2/2, second harmonic a2 a^2/6
    so = ms2.derive_second_order(SPRING, default_ordering(SPRING))
    assert sp.expand(so.mean + a2 * r**2 / 2) == 0
    assert sp.simplify(so.second - sp.Abs(a2) * r**2 / 6) == 0


def test_a_bad_ordering_is_refused():
    with pytest.raises(DerivationError):
        ms2.derive_second_order(SPRING, (("a2", 3), ("a3", 2), ("b1", 2), ("b2", 2), ("F0", 2)))


@pytest.mark.slow
def test_first_order_part_is_section_5():
    # at the paper's ordering D1A is the first-order engine's modulation equation (Eq. (20))
    ms2.check_first_order_part(PAPER, default_ordering(PAPER))


@pytest.mark.slow
def test_linear_part_is_the_characteristic_root_to_second_order():
    # the delay kept exact, y(T0 - tau, T1 - eps tau, T2 - eps^2 tau): the linear part of dA/dt = D1A + D2A must be
    # the root mu = j + eps mu1 + eps^2 mu2 of the characteristic equation mu^2 + 1 + eps alpha mu
    # - eps s (b1 + b2 mu) e^{-mu tau} = 0, expanded here by series (an independent computation)
    decl = user_declaration("damped oscillator", {"alpha": "v"})
    so = ms2.derive_second_order(decl, default_ordering(decl))
    from derive.symbols import alpha, b1, b2, eps, sfb, tau

    m1, m2 = sp.symbols("m1 m2")
    mu = sp.I + eps * m1 + eps**2 * m2
    char = mu**2 + 1 + eps * alpha * mu - eps * sfb * (b1 + b2 * mu) * sp.exp(-mu * tau)
    ser = sp.expand(sp.series(char, eps, 0, 3).removeO())
    s1 = sp.solve(ser.coeff(eps, 1), m1)[0]
    s2 = sp.solve(ser.coeff(eps, 2).subs(m1, s1), m2)[0]
    linear = sp.expand((so.D1A + so.D2A).subs(ms2.S, 0)).coeff(ms2.A).subs(ms2.Ab, 0)
    diff = linear - (s1 + s2)
    for point in ({alpha: 0.3, b1: 0.7, b2: -0.4, tau: 0.9, sfb: 1}, {alpha: -0.2, b1: 1.3, b2: 0.5, tau: 2.1, sfb: -1}):
        assert abs(complex(diff.subs(point))) < 1e-13
