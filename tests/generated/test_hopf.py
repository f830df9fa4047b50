"""generated/hopf.py against lambdify of the live derivation, and against the characteristic roots themselves."""

import numpy as np
import pytest
import sympy as sp

from derive import hopf
from derive.symbols import alpha, b1, b2, beta, lam, sfb, tau
from generated import hopf as gen
from generated import stability as gst

RNG = np.random.default_rng(2024)
N = 200


@pytest.fixture(scope="module")
def h():
    return hopf.derive_hopf()


def _points():
    return dict(omega=RNG.uniform(0.1, 3, N), tau=RNG.uniform(0, 2, N), alpha=RNG.uniform(-0.5, 0.5, N),
                lam=RNG.uniform(-3, 3, N), beta=RNG.uniform(-3, 3, N), b1=RNG.uniform(-3, 3, N),
                b2=RNG.uniform(-3, 3, N), sfb=RNG.choice([-1.0, 1.0], N))


def _close(a, b, rel=1e-11):
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    return np.all(np.abs(a - b) <= rel * np.maximum(1.0, np.abs(b)))


def test_cubic_coefficient_matches_the_derivation(h):
    P = _points()
    syms = (hopf.w, tau, alpha, lam, beta, b1, b2, sfb)
    vals = tuple(P[k] for k in ("omega", "tau", "alpha", "lam", "beta", "b1", "b2", "sfb"))
    c, d = gen.cubic_coefficient(*vals)
    assert _close(c, sp.lambdify(syms, h.c, "numpy")(*vals))
    assert _close(d, sp.lambdify(syms, h.d, "numpy")(*vals))


def _root(omega, tau_, alpha_, b1_, b2_, sign):
    """Newton's method on the generated quasi-polynomial from i omega."""
    z = 1j * omega
    for _ in range(50):
        z = z - gst.quasi_polynomial(z, b1_, b2_, tau_, alpha_, sign) / gst.quasi_polynomial_dmu(z, b1_, b2_, tau_,
                                                                                                 alpha_, sign)
    return z


@pytest.mark.parametrize("omega,tau_,sign", [(1.3, 0.4, 1), (0.7, 1.2, -1), (2.1, 0.1, 1)])
def test_crossing_speed_is_the_root_derivative(omega, tau_, sign):
    """Re/Im dmu/db1, dmu/db2, dmu/dalpha against central differences of the roots on the Hopf curve."""
    alpha_ = -0.04
    b1_, b2_ = gst.hopf_curve(omega, tau_, alpha_, sign)
    out = gen.crossing_speed(omega, tau_, alpha_, b1_, b2_, sign)
    e = 1e-6
    for k, (db1_, db2_, da_) in enumerate(((e, 0, 0), (0, e, 0), (0, 0, e))):
        zp = _root(omega, tau_, alpha_ + da_, b1_ + db1_, b2_ + db2_, sign)
        zm = _root(omega, tau_, alpha_ - da_, b1_ - db1_, b2_ - db2_, sign)
        fd = (zp - zm) / (2 * e)
        # central difference of an analytic root: error ~ e^2 (1e-12) plus rounding ~ 1e-16/e (1e-10)
        assert abs(out[2 * k] - fd.real) < 1e-8 and abs(out[2 * k + 1] - fd.imag) < 1e-8


def test_characteristic_derivative_is_dp_dmu():
    P = _points()
    pr, pi = gen.characteristic_derivative(P["omega"], P["tau"], P["alpha"], P["b1"], P["b2"], P["sfb"])
    z = gst.quasi_polynomial_dmu(1j * P["omega"], P["b1"], P["b2"], P["tau"], P["alpha"], P["sfb"])
    assert _close(pr, z.real) and _close(pi, z.imag)


def test_cycle_of_the_rayleigh_oscillator():
    """No feedback, alpha = 0 + delta: r^2 = -4 delta/(3 beta), frequency 1 + (3 lam/8) r^2 (first order)."""
    beta_, lam_, da = 2.7, -1.875, -0.01
    r2, freq = gen.cycle(1.0, 0.4, 0.0, lam_, beta_, 0.0, 0.0, 1.0, 0.0, 0.0, da)
    assert np.isclose(r2, -4 * da / (3 * beta_), rtol=1e-14)
    assert np.isclose(freq, 1 + 3 * lam_ / 8 * r2, rtol=1e-14)
    c, d = gen.cubic_coefficient(1.0, 0.4, 0.0, lam_, beta_, 0.0, 0.0, 1.0)
    assert np.isclose(c, -3 * beta_ / 8, rtol=1e-14) and np.isclose(d, 3 * lam_ / 8, rtol=1e-14)
