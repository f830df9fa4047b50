"""Equilibria other than y = 0 and their stability (qcar.stability.equilibria), against closed forms, a rescaling of
Eq. (9) and simulation."""

import math
from pathlib import Path

import numpy as np
import pytest

from qcar import dde, models, stability
from qcar.model import Model

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "models"

# a hardening car whose displacement feedback outweighs its spring (s·b1 = 1.5 > 1): y = 0 is statically unstable
OFFSET_CAR = Model(lam=100.0, alpha=0.3, beta=0.1, b1=1.5, b2=0.2, tau=0.3, F0=0.0, Omega=1.0, feedback_sign=1)


@pytest.mark.parametrize("m", [OFFSET_CAR, Model(lam=-1.0, alpha=0.1, beta=0.05, b1=0.3, b2=0.8, tau=0.4, F0=0.0,
                                                 Omega=0.8, feedback_sign=-1),
                               Model(lam=0.5, alpha=0.02, beta=0.0, b1=-0.4, b2=0.6, tau=2.5, F0=0.0, Omega=1.0,
                                     feedback_sign=1)])
def test_the_linearisation_at_zero_has_the_roots_of_eq9(m):
    """The determinant of the generated Jacobian's linearisation has Eq. (9)'s roots (its generated p(μ))."""
    a = stability.equilibrium(m, 0.0).roots.roots
    b = stability.rightmost_roots(m).roots
    assert np.allclose(a[:4], b[:4], atol=1e-9)


def test_offsets_of_eq5_are_the_closed_form():
    """y'' + y + λy³ = s·b1·y at rest: y*² = (s·b1 − 1)/λ, and y = 0."""
    ys = stability.equilibria(OFFSET_CAR)
    y_star = math.sqrt((OFFSET_CAR.feedback_sign * OFFSET_CAR.b1 - 1) / OFFSET_CAR.lam)
    assert np.allclose(ys, [-y_star, 0.0, y_star], atol=1e-12)
    # a weaker feedback leaves y = 0 alone
    assert stability.equilibria(OFFSET_CAR.replace(b1=0.5)) == [0.0]


def test_roots_at_the_offset_are_a_rescaled_eq9():
    """About y*, the stiffness is k = 1 + 3λy*²; with μ = √k·ν, p becomes Eq. (9) with α/√k, b1/k, b2/√k, τ√k."""
    m = OFFSET_CAR
    y = stability.equilibria(m)[-1]
    k = 1 + 3 * m.lam * y**2
    scaled = m.replace(alpha=m.alpha / math.sqrt(k), b1=m.b1 / k, b2=m.b2 / math.sqrt(k), tau=m.tau * math.sqrt(k))
    nu = stability.rightmost_roots(scaled).roots
    mu = stability.equilibrium(m, y).roots.roots
    assert np.allclose(mu[:4], math.sqrt(k) * nu[:4], atol=1e-8)


def test_the_body_settles_at_the_stable_offset_in_simulation():
    """From a small displacement, y = 0 (a real root > 0) is left and the body settles at +y* (stable roots)."""
    m = OFFSET_CAR
    eqs = {round(e.y, 9): e for e in stability.all_equilibria(m)}
    y_star = max(eqs)
    assert not eqs[0.0].stable and eqs[0.0].roots.roots[0].imag == 0 and eqs[y_star].stable
    t_end = 80.0
    sol = dde.solve(m, 1e-3, 0.0, t_end, sample_times=np.linspace(0, t_end, 801))
    assert abs(sol.samples[-1, 0, 0] - y_star) < 1e-4 * y_star


def test_an_unstable_offset_is_left_in_simulation():
    """With a long delay the offset itself is unstable: a simulation started beside it does not stay there."""
    m = OFFSET_CAR.replace(tau=3.0, b2=0.6)
    y_star = stability.equilibria(m)[-1]
    e = stability.equilibrium(m, y_star)
    assert not e.stable
    t_end = 150.0
    sol = dde.solve(m, y_star + 1e-4, 0.0, t_end, sample_times=np.linspace(0, t_end, 1501), escape_radius=10.0)
    y = sol.samples[:, 0, 0]
    assert sol.escaped[0] or np.max(np.abs(y[-300:] - y_star)) > 1e-2 * y_star


def test_a_quadratic_spring_has_its_second_equilibrium():
    """y'' + y + a2 y² + a3 y³ + αy' = 0 rests at y = 0 and at the real roots of 1 + a2 y + a3 y² = 0."""
    spring = models.load(SHIPPED / "asymmetric-spring.toml", a2=0.5, a3=0.05)
    expected = sorted([0.0] + [float(r) for r in np.roots([0.05, 0.5, 1.0]).real])
    assert np.allclose(stability.equilibria(spring), expected, atol=1e-9)
