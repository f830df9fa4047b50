"""qcar.model: the one model object, the physical map of Section 2, and calling generated code by name."""

import inspect
import math

import numpy as np
import pytest

import generated.model as gm
import generated.stability as gs
from qcar import conventions
from qcar.errors import InputError
from qcar.model import COEFFICIENTS, Model, call, dimensionless, paper_dimensionless


def test_defaults_are_the_paper_vehicle_unforced_uncontrolled_printed_sign():
    m = Model()
    paper = dimensionless(**conventions.PAPER_PHYSICAL)
    assert (m.lam, m.alpha, m.beta) == (paper["lam"], paper["alpha"], paper["beta"])
    assert (m.b1, m.b2, m.tau, m.F0) == (0.0, 0.0, 0.0, 0.0)
    assert m.Omega == conventions.SECTION4_OMEGA and m.feedback_sign == conventions.PRINTED_FEEDBACK_SIGN


def test_section2_map_by_hand():
    """Eqs. (2), (4), (8) for a made-up car, computed here from their definitions."""
    M, k1, k2, C1, C2, A, W0 = 320.0, 18000.0, -25000.0, 300.0, 20.0, 0.05, 6.0
    d = dimensionless(M, k1, k2, C1, C2, A=A, Omega0=W0)
    w = math.sqrt(k1 / M)
    assert d["omega"] == pytest.approx(w, rel=1e-15)
    assert d["lam"] == pytest.approx(k2 / k1, rel=1e-15)
    assert d["alpha"] == pytest.approx(C1 / math.sqrt(k1 * M), rel=1e-15)
    assert d["beta"] == pytest.approx(C2 / M * w, rel=1e-15)
    assert d["Omega"] == pytest.approx(W0 / w, rel=1e-15)
    assert d["F0"] == pytest.approx(A * (W0 / w) ** 2, rel=1e-15)
    m = Model.from_physical(M, k1, k2, C1, C2, A=A, Omega0=W0, b1=0.2, tau=0.3)
    assert (m.lam, m.F0, m.Omega, m.b1, m.tau) == (d["lam"], d["F0"], d["Omega"], 0.2, 0.3)


@pytest.mark.parametrize("kw", [dict(tau=-1e-9), dict(lam=float("nan")), dict(Omega=0.0), dict(feedback_sign=0),
                                dict(F0=float("inf")), dict(b1="x")])
def test_model_refuses_bad_coefficients(kw):
    with pytest.raises(InputError):
        Model(**kw)


def test_replace_validates_and_refuses_unknown_names():
    m = Model(b1=0.3)
    assert m.replace(tau=0.4).tau == 0.4 and m.replace(tau=0.4).b1 == 0.3
    with pytest.raises(InputError, match="tau"):
        m.replace(tau=-1)
    with pytest.raises(InputError, match="no coefficient"):
        m.replace(gain=1)
    assert m.unforced().F0 == 0.0


def test_model_is_frozen_and_hashable():
    m = Model()
    with pytest.raises(AttributeError):
        m.lam = 1.0
    assert hash(m) == hash(Model())


def test_saddle_distance_is_a_zero_of_the_unperturbed_field():
    m = Model()
    a = m.saddle_distance
    bare = m.replace(alpha=0.0, beta=0.0)
    f = call(gm.rhs, bare, y1=a, y2=0.0, y1_delayed=a, y2_delayed=0.0, t=0.0)
    assert abs(f[1]) < 1e-14 and a == pytest.approx(math.sqrt(-1 / m.lam), rel=1e-15)
    with pytest.raises(InputError, match="no saddles"):
        Model(lam=0.5).saddle_distance
    assert not Model(lam=0.0).has_saddles


def test_rhs_args_follow_the_generated_signature():
    """The generated signature decides the order; the model fills it by name."""
    m = Model(lam=-1.1, alpha=0.02, beta=0.3, b1=0.4, b2=0.5, tau=0.6, F0=0.7, Omega=0.9, feedback_sign=-1)
    names = list(inspect.signature(gm.rhs).parameters)[5:]
    assert m.rhs_args() == tuple(float(getattr(m, n)) for n in names)
    assert set(names) <= set(COEFFICIENTS)


def test_call_binds_by_name_and_overrides_vectorise():
    m = Model(b1=0.3, b2=0.8, tau=0.4)
    mu = np.array([0.1 + 0.2j, -0.3j])
    by_name = call(gs.quasi_polynomial, m, mu=mu)
    by_hand = mu**2 + m.alpha * mu + 1 - m.feedback_sign * (m.b1 + m.b2 * mu) * np.exp(-mu * m.tau)
    np.testing.assert_allclose(by_name, by_hand, rtol=1e-15)
    grid = call(gs.quasi_polynomial, m, mu=0.5j, b1=np.array([0.0, 1.0]))
    assert grid.shape == (2,)


def test_call_refuses_missing_and_unknown_arguments():
    with pytest.raises(TypeError, match="needs 'mu'"):
        call(gs.quasi_polynomial, Model())
    with pytest.raises(TypeError, match="takes no argument"):
        call(gs.quasi_polynomial, Model(), mu=0.0, sigma=1.0)


def test_paper_dimensionless_is_a_fresh_copy():
    d = paper_dimensionless()
    d["lam"] = 99.0
    assert paper_dimensionless()["lam"] != 99.0


def test_the_old_name_still_works():
    from qcar.parameters import ModelParameters

    assert ModelParameters is Model and ModelParameters(b1=0.1) == Model(b1=0.1)
