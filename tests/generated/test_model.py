"""generated/model.py against lambdify of the live SymPy expressions."""

import functools

import numpy as np
import sympy as sp
from hypothesis import given, settings, strategies as st

from derive import model
from derive.symbols import C1, C2, F0, M, Omega, alpha, b1, b2, beta, k1, k2, lam, sfb, t, y1, y1d, y2, y2d
from generated import model as gen

_ARGS = (y1, y2, y1d, y2d, t, lam, alpha, beta, b1, b2, F0, Omega, sfb)
real = st.floats(-3, 3, allow_nan=False)


@functools.lru_cache(maxsize=1)
def _live():
    """The live field, lambdified (derived on first use, not when the module is collected)."""
    return sp.lambdify(_ARGS, list(model.field()), "numpy")


@settings(max_examples=60, deadline=None)
@given(st.lists(real, min_size=12, max_size=12), st.sampled_from([-1.0, 1.0]))
def test_rhs_matches_live_expression(vals, sign):
    vals[10] = abs(vals[10]) + 0.1   # Omega > 0
    args = (*vals, sign)
    np.testing.assert_allclose(gen.rhs(*args), _live()(*args), rtol=1e-13, atol=1e-13)


def test_rhs_vectorises_over_states():
    rng = np.random.default_rng(0)
    Y = rng.normal(size=(4, 1000))
    out = gen.rhs(Y[0], Y[1], Y[2], Y[3], 0.3, -1.875, -0.04, 2.7, 0.3, 0.8, 0.26, 0.8, 1.0)
    assert out[0].shape == out[1].shape == (1000,)
    single = gen.rhs(Y[0, 7], Y[1, 7], Y[2, 7], Y[3, 7], 0.3, -1.875, -0.04, 2.7, 0.3, 0.8, 0.26, 0.8, 1.0)
    np.testing.assert_allclose([out[0][7], out[1][7]], single, rtol=1e-15)


@settings(max_examples=40, deadline=None)
@given(st.lists(real, min_size=5, max_size=5))
def test_damper_force_matches_live_expression(vals):
    u, ud = sp.symbols("u u_dot")
    live = sp.lambdify((u, ud, k2, C1, C2), model.damper_force(u, ud))
    assert np.isclose(gen.damper_force(*vals), live(*vals), rtol=1e-13, atol=1e-12)


def test_parameter_map_matches_live_expression():
    d = model.derive_section2()
    live = sp.lambdify((M, k1, k2, C1, C2), [d.eq4[lam], d.eq4[alpha], d.eq4[beta]])
    got = gen.dimensionless_parameters(240.0, 160000.0, -300000.0, -250.0, 25.0)
    np.testing.assert_allclose(got[1:4], live(240.0, 160000.0, -300000.0, -250.0, 25.0), rtol=1e-14)
