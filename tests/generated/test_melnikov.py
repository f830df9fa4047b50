"""generated/melnikov.py against sympy.lambdify of the live Section 4 expressions."""

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from derive.melnikov import derive_section4, integral_forms, printed_boundary_forcing
from derive.symbols import D1, D2, F0, Omega, alpha, b1, b2, beta, f, gamma, lam, sfb, t, t0, tau, y1, y2
from generated import melnikov as gen
from generated import model as gen_model

finite = dict(allow_nan=False, allow_infinity=False)
PARS = (lam, alpha, beta, b1, b2)


@pytest.fixture(scope="module")
def live():
    d = derive_section4()
    eps = {f: F0 / alpha, gamma: beta / alpha}
    fns = {
        "M": sp.lambdify((t0, D1, D2) + PARS + (F0, Omega, sfb),
                         (d.M_upper.subs(eps), d.M_lower.subs(eps)), "mpmath"),
        "F0c": sp.lambdify((D1, D2) + PARS + (Omega, sfb), d.F0c, "mpmath"),
        "printed": sp.lambdify((D1, D2) + PARS + (Omega,), printed_boundary_forcing(), "mpmath"),
        "D": sp.lambdify(tau, integral_forms()["sinh"], "mpmath"),
        "orbit": sp.lambdify((t, lam), d.orbit, "mpmath"),
        "H": sp.lambdify((y1, y2, lam), d.H, "mpmath"),
        "saddle": sp.lambdify((lam,), d.fixed_points[2], "mpmath"),
    }
    return {k: _hi(fn) for k, fn in fns.items()}


def _hi(fn):
    """The live expression in 40-digit arithmetic (so that it is the reference, not another double)."""
    def call(*args):
        with mpmath.workdps(40):
            return fn(*[mpmath.mpf(a) for a in args])
    return call


def _close(a, b, rtol=1e-13):
    return abs(float(a) - float(b)) <= rtol * max(1.0, abs(float(b)))


par = st.tuples(st.floats(-3, -0.2, **finite), st.floats(-2, 2, **finite).filter(lambda x: abs(x) > 1e-2),
                st.floats(-3, 3, **finite), st.floats(-2, 2, **finite), st.floats(-2, 2, **finite))


@settings(max_examples=60, deadline=None)
@given(p=par, t0v=st.floats(-5, 5, **finite), d1=st.floats(-3, 0, **finite), d2=st.floats(0, 2, **finite),
       F=st.floats(-1, 1, **finite), om=st.floats(0.1, 3, **finite), s=st.sampled_from([1, -1]))
def test_melnikov_function_and_thresholds(live, p, t0v, d1, d2, F, om, s):
    up, low = gen.melnikov_function(t0v, d1, d2, *p, F, om, s)
    ru, rl = live["M"](t0v, d1, d2, *p, F, om, s)
    assert _close(up, ru) and _close(low, rl)
    assert _close(gen.critical_forcing(d1, d2, *p, om, s), live["F0c"](d1, d2, *p, om, s))
    assert _close(gen.forcing_boundary_printed(d1, d2, *p, om), live["printed"](d1, d2, *p, om))


@settings(max_examples=40, deadline=None)
@given(tv=st.floats(1.5, 200, **finite))
def test_closed_form_integrals(live, tv):
    a, b = gen.melnikov_integrals(tv)
    ra, rb = live["D"](tv)
    # conditioning of D2 ~ e^{−√2τ} in τ is √2τ: allow that many ulps
    assert _close(a, ra, 1e-15 * max(1, tv)) and _close(b, rb, 1e-15 * max(1, tv))


@settings(max_examples=40, deadline=None)
@given(tv=st.floats(1e-6, 1.5, **finite))
def test_series_integrals(live, tv):
    a, b = gen.melnikov_integrals_series(tv)
    ra, rb = live["D"](tv)
    assert _close(a, ra, 4e-16) and _close(b, rb, 4e-16)


@settings(max_examples=40, deadline=None)
@given(tv=st.floats(-20, 20, **finite), lv=st.floats(-3, -0.2, **finite), y=st.floats(-3, 3, **finite))
def test_orbit_and_hamiltonian(live, tv, lv, y):
    o = gen.heteroclinic_orbit(tv, lv)
    r = live["orbit"](tv, lv)
    assert _close(o[0], r[0]) and abs(float(o[1]) - float(r[1])) <= 1e-13 * max(1e-300, abs(float(r[1]))) + 1e-300
    assert _close(gen.hamiltonian(y, -y / 2, lv), live["H"](y, -y / 2, lv))


def test_arrays_broadcast():
    taus = np.linspace(2, 5, 7)
    a, b = gen.melnikov_integrals(taus)
    assert a.shape == b.shape == (7,)
    out = gen.critical_forcing(a, b, -1.875, -0.04, 2.7, np.zeros(7), 0.3, 0.8, 1)
    assert out.shape == (7,)


@settings(max_examples=40, deadline=None)
@given(lv=st.floats(-5, -0.05, **finite))
def test_saddle_distance_is_the_saddle_of_the_unperturbed_field(live, lv):
    a = gen.saddle_distance(lv)
    assert _close(a, live["saddle"](lv), 1e-15)

    def field(y1v, y2v):         # Eq. (5) with no damping, feedback or forcing
        return np.array(gen_model.rhs(y1v, y2v, 0.0, 0.0, 0.0, lv, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0), dtype=float)

    for y1v in (a, -a):
        assert np.all(np.abs(field(y1v, 0.0)) <= 1e-14 * max(1.0, a))
        # Jacobian by central differences: a saddle, eigenvalues ±√2 (Section 4)
        h = 1e-6 * max(1.0, a)
        jac = np.column_stack([(field(y1v + h, 0.0) - field(y1v - h, 0.0)) / (2 * h),
                               (field(y1v, h) - field(y1v, -h)) / (2 * h)])
        ev = np.sort(np.linalg.eigvals(jac).real)
        assert ev[0] < 0 < ev[1]
        assert np.allclose(ev, [-np.sqrt(2), np.sqrt(2)], rtol=1e-5)
    # the heteroclinic cycle joins the saddles and lies on their level of H
    assert _close(gen.heteroclinic_orbit(60.0, lv)[0], a, 1e-14)
    assert _close(gen.hamiltonian(a, 0.0, lv), -1 / (4 * lv), 1e-14)
