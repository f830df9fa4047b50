"""Section 2: each derivation step, checked independently of how it was derived."""

import math
import random

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from derive import model
from derive.symbols import (
    A, C1, C2, F0, M, Omega, Omega0, T, alpha, b1, b2, beta, eps, f, gamma, k1, k2, lam,
    sfb, t, tau, y1, y1d, y2, y2d,
)


def test_derivation_runs_its_own_identities():
    # derive_section2 asserts every step; it must complete.
    d = model.derive_section2()
    assert d.rhs[0] == y2


def test_eq2_is_eq1_over_M_for_a_concrete_motion():
    # Any motion x(T): residual of Eq. (1) equals M times the residual of Eq. (2) with y = x - x0.
    d = model.derive_section2()
    x_of_T = sp.exp(-T / 3) * sp.sin(2 * T) + T**2 / 5
    x0 = A * sp.sin(Omega0 * T)
    r1 = d.eq1.subs(model.x(T), x_of_T).doit()
    r2 = d.eq2.subs({k: v for k, v in d.eq2_coeffs.items()}).subs(sp.Symbol("omega", positive=True) ** 2, k1 / M)
    r2 = r2.subs(model.y(T), x_of_T - x0).doit()
    rng = random.Random(2)
    for _ in range(5):
        pt = {T: rng.uniform(-2, 2), A: rng.uniform(-1, 1), Omega0: rng.uniform(0.5, 3), M: rng.uniform(0.5, 3),
              k1: rng.uniform(0.5, 3), k2: rng.uniform(-2, 2), C1: rng.uniform(-2, 2), C2: rng.uniform(-2, 2)}
        assert float(r1.subs(pt)) == pytest.approx(float((M * r2).subs(pt)), rel=1e-12, abs=1e-12)


def _physical_paper():
    return dict(M=240.0, k1=160000.0, k2=-300000.0, C1=-250.0, C2=25.0)


def test_time_rescaling_by_simulation():
    # Integrate Eq. (2) in seconds and Eq. (3) in s = omega*t with the map of Eq. (4);
    # the solutions must coincide: y_dim(T) = y_dimless(omega T).
    p = _physical_paper()
    Apar, W0 = 0.01, 18.0
    w = math.sqrt(p["k1"] / p["M"])
    lam_v, alpha_v = p["k2"] / p["k1"], p["C1"] / math.sqrt(p["k1"] * p["M"])
    beta_v, Om_v, F_v = p["C2"] / p["M"] * math.sqrt(p["k1"] / p["M"]), W0 / w, Apar * (W0 / w) ** 2

    def dim(T_, u):
        y, v = u
        return [v, -(p["k1"] * y + p["k2"] * y**3 + p["C1"] * v + p["C2"] * v**3) / p["M"]
                + Apar * W0**2 * math.sin(W0 * T_)]

    def dimless(s, u):
        y, v = u
        return [v, -y - lam_v * y**3 - alpha_v * v - beta_v * v**3 + F_v * math.sin(Om_v * s)]

    T_end = 1.0
    a = solve_ivp(dim, (0, T_end), [0.02, 0.0], rtol=1e-11, atol=1e-13, dense_output=True)
    b = solve_ivp(dimless, (0, w * T_end), [0.02, 0.0], rtol=1e-11, atol=1e-13, dense_output=True)
    Ts = np.linspace(0, T_end, 50)
    assert np.allclose(a.sol(Ts)[0], b.sol(w * Ts)[0], atol=1e-9)
    # and the generated field is Eq. (3) at zero feedback
    from generated.model import rhs
    u = np.array([0.013, -0.2])
    got = rhs(u[0], u[1], 0.0, 0.0, 0.7, lam_v, alpha_v, beta_v, 0.0, 0.0, F_v, Om_v, 1.0)
    assert np.allclose(got, dimless(0.7, u), rtol=1e-14)


def test_epsilon_form_equals_eq5_at_random_points():
    d = model.derive_section2()
    plain = {sp.diff(model.y(t), t, 2): sp.Symbol("a"), sp.diff(model.y(t), t): y2, model.y(t): y1,
             sp.diff(model.y(t), t).subs(t, t - tau): y2d, model.y(t - tau): y1d}
    e5, e6 = d.eq5.subs(plain), d.eq6.subs(plain)
    assert not (e5.atoms(sp.Derivative, sp.Subs) or e6.atoms(sp.Derivative, sp.Subs))
    rng = random.Random(5)
    for _ in range(10):
        a_ = rng.uniform(0.2, 2) * rng.choice([-1, 1])
        pt = {sp.Symbol("a"): rng.uniform(-1, 1), y1: rng.uniform(-1, 1), y2: rng.uniform(-1, 1),
              y1d: rng.uniform(-1, 1), y2d: rng.uniform(-1, 1), t: rng.uniform(0, 5), lam: rng.uniform(-2, 2),
              alpha: a_, beta: rng.uniform(-2, 2), b1: rng.uniform(-1, 1), b2: rng.uniform(-1, 1),
              F0: rng.uniform(0, 1), Omega: rng.uniform(0.3, 2), sfb: rng.choice([-1, 1])}
        pt6 = {**pt, eps: a_, gamma: pt[beta] / a_, f: pt[F0] / a_}
        assert float(e6.subs(pt6)) == pytest.approx(float(e5.subs(pt)), abs=1e-12)


def test_feedback_sign_enters_as_printed():
    # With sfb = +1 the control force is +b1 y(t - tau) + b2 y'(t - tau) on the right of Eq. (5).
    dy2 = model.field(1)[1]
    assert sp.diff(dy2, y1d) == b1 and sp.diff(dy2, y2d) == b2
    dy2m = model.field(-1)[1]
    assert sp.diff(dy2m, y1d) == -b1 and sp.diff(dy2m, y2d) == -b2


def test_eq8_gamma_in_physical_quantities():
    d = model.derive_section2()
    omega = sp.sqrt(k1 / M)
    assert sp.simplify(d.eq8[gamma] - C2 * omega**2 / C1) == 0
    assert sp.simplify(d.eq8[1 / alpha] - M * omega / C1) == 0


def test_physical_controller_maps_to_the_dimensionless_gains():
    """U = s(Kp y(T - Td) + Kd y'(T - Td)) through Eqs. (1)-(5): the gains and delay of Eq. (5)."""
    import sympy as sp

    from derive.model import derive_control
    from derive.symbols import Kd, Kp, M, Td, b1, b2, k1, tau

    got = derive_control()
    assert sp.simplify(got[b1] - Kp / k1) == 0
    assert sp.simplify(got[b2] - Kd * sp.sqrt(k1 / M) / k1) == 0
    assert sp.simplify(got[tau] - Td * sp.sqrt(k1 / M)) == 0
