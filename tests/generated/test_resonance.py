"""generated/resonance.py against the live SymPy expressions of derive/multiple_scales.py.

The slow test lambdifies every FunctionSpec the engine emits and compares it with the generated
function at random points of a parameter box (hypothesis). The fast tests check the module's form
(numpy-only, documented argument order) and identities between emitted functions that hold by
mathematics: G(r) is the polynomial in u = r² evaluated at r², the discriminant's sign counts real roots.
"""

import ast
import inspect
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from generated import resonance as gen

SRC = Path(gen.__file__)
KINDS = ("primary", "superharmonic", "subharmonic")
OMEGA0 = {"primary": 1.0, "superharmonic": 1.0 / 3.0, "subharmonic": 3.0}


def test_module_is_numpy_only_and_documented():
    tree = ast.parse(SRC.read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
    assert imported == {"numpy"}
    for name in gen.__all__:
        fn = getattr(gen, name)
        args = ", ".join(inspect.signature(fn).parameters)
        doc = " ".join(fn.__doc__.split())      # the emitter fills long docstring lines
        assert f"Arguments, in order: {args}." in doc
        assert "Evaluates" in doc


def _point(draw_vals):
    s, F, tau, b1, b2, lam, alpha, beta, sign = draw_vals
    return s, F, tau, b1, b2, lam, alpha, beta, float(sign)


params = st.tuples(
    st.floats(-0.5, 0.5), st.floats(0.05, 2.0), st.floats(0.0, 3.0), st.floats(-0.5, 0.5), st.floats(-0.5, 0.5),
    st.floats(-3.0, 3.0), st.floats(-0.3, 0.3), st.floats(-3.0, 3.0), st.sampled_from([1, -1]))


@settings(max_examples=40, deadline=None)
@given(vals=params, r=st.floats(0.01, 2.0))
def test_residual_is_the_polynomial_in_r_squared(vals, r):
    s, F, tau, b1, b2, lam, alpha, beta, sign = _point(vals)
    for kind in KINDS:
        Om = OMEGA0[kind] + s / (3.0 if kind == "superharmonic" else 1.0)
        args = (s, Om, F, tau, b1, b2, lam, alpha, beta, sign)
        G = getattr(gen, f"{kind}_residual")(r, *args)
        c = [float(x) for x in getattr(gen, f"{kind}_polynomial")(*args)]
        assert G == pytest.approx(np.polyval(c, r * r), rel=1e-11, abs=1e-11 * max(1.0, max(map(abs, c))))
        # dG/du of the same polynomial
        dG = getattr(gen, f"{kind}_vertical_tangent")(r, *args)
        assert dG == pytest.approx(np.polyval(np.polyder(c), r * r), rel=1e-11,
                                   abs=1e-11 * max(1.0, max(map(abs, c))))


@settings(max_examples=60, deadline=None)
@given(roots=st.lists(st.floats(-5, 5), min_size=3, max_size=3), lead=st.floats(0.1, 3.0))
def test_cubic_discriminant_counts_real_roots(roots, lead):
    r1, r2, r3 = roots
    gaps = min(abs(r1 - r2), abs(r1 - r3), abs(r2 - r3))
    c = lead * np.poly([r1, r2, r3])
    d = gen.cubic_discriminant(*c)
    # Δ = a⁴ Π (ri − rj)² for three real roots; Δ's five terms are each up to 27 max|c|⁴, so with equal roots
    # (Δ = 0 by cancellation) rounding leaves about eps·max|c|⁴ (1.5e-8 for a triple root 5, a = 2.8)
    floor = 1e-8 + 1e-14 * max(map(abs, c)) ** 4
    assert d == pytest.approx(lead**4 * ((r1 - r2) * (r1 - r3) * (r2 - r3)) ** 2, rel=1e-8, abs=floor)
    if gaps > 1e-3:
        assert d > 0
    # one real root and a complex pair: Δ < 0
    c2 = lead * np.real(np.poly([r1, complex(r2, 1.0), complex(r2, -1.0)]))
    assert gen.cubic_discriminant(*c2) < 0


RATIO = {"primary": 1.0, "superharmonic": 3.0, "subharmonic": 1.0 / 3.0}   # k/m of k Omega = m + sigma


@settings(max_examples=40, deadline=None)
@given(s=st.floats(-0.9, 0.9), om=st.floats(0.05, 5.0))
def test_detuning_and_forcing_frequency_invert_each_other(s, om):
    for kind in KINDS:
        to_omega, to_sigma = getattr(gen, f"{kind}_forcing_frequency"), getattr(gen, f"{kind}_detuning")
        assert to_sigma(to_omega(s)) == pytest.approx(s, abs=1e-14)
        assert to_omega(to_sigma(om)) == pytest.approx(om, rel=1e-14)
        assert to_omega(0.0) == pytest.approx(OMEGA0[kind], rel=1e-15)        # exact resonance


@settings(max_examples=40, deadline=None)
@given(om=st.floats(0.05, 5.0))
def test_the_resonant_harmonic_is_commensurate_and_natural_at_resonance(om):
    for kind in KINDS:
        harmonic = getattr(gen, f"{kind}_harmonic_frequency")
        assert harmonic(om) == pytest.approx(RATIO[kind] * om, rel=1e-15)
        # at exact resonance the resonant harmonic oscillates at the natural frequency 1
        assert harmonic(OMEGA0[kind]) == pytest.approx(1.0, rel=1e-15)


def test_frequency_relations_against_the_live_resonance_table():
    import sympy as sp

    from derive.multiple_scales import RESONANCES
    from derive.symbols import Omega, sigma

    for kind, res in RESONANCES.items():
        relation = sp.Eq(res.k * Omega, res.m + sigma)
        to_omega = sp.lambdify(sigma, sp.solve(relation, Omega)[0])
        to_sigma = sp.lambdify(Omega, sp.solve(relation, sigma)[0])
        for v in (-0.3, 0.0, 0.7):
            assert getattr(gen, f"{kind}_forcing_frequency")(v) == pytest.approx(to_omega(v), rel=1e-15)
            assert getattr(gen, f"{kind}_detuning")(1 + v) == pytest.approx(to_sigma(1 + v), rel=1e-15, abs=1e-15)


@settings(max_examples=60, deadline=None)
@given(F=st.floats(-2.0, 2.0), om=st.floats(0.05, 5.0).filter(lambda w: abs(w - 1) > 0.05),
       t=st.floats(0.0, 20.0))
def test_twice_lambda_sin_omega_t_solves_the_undamped_forced_oscillator(F, om, t):
    """y = 2 Lambda sin(Omega t) in Eq. (5) with lam = alpha = beta = b1 = b2 = 0: y'' + y = F0 sin(Omega t)."""
    from generated import model

    lam_ = gen.hard_forcing_amplitude(F, om)
    y, dy = 2 * lam_ * np.sin(om * t), 2 * lam_ * om * np.cos(om * t)
    d1, d2 = model.rhs(y, dy, 0.0, 0.0, t, 0.0, 0.0, 0.0, 0.0, 0.0, F, om, 1.0)
    scale = abs(F) + abs(2 * lam_) * (1 + om**2)
    scale += 1e-300                  # a subnormal F0 (5e-324): its products round to 0 or one subnormal step
    assert d1 == pytest.approx(dy, abs=1e-14 * scale)
    assert d2 == pytest.approx(-om**2 * y, abs=1e-13 * scale)               # = d(dy)/dt


@pytest.mark.slow
def test_generated_matches_lambdify_of_the_live_expressions():
    import sympy as sp

    from derive import multiple_scales as M

    rng = np.random.default_rng(5)
    box = {"sigma": (-0.5, 0.5), "Omega": None, "F0": (0.05, 2.0), "tau": (0.0, 3.0), "b1": (-0.5, 0.5),
           "b2": (-0.5, 0.5), "lam": (-3.0, 3.0), "alpha": (-0.3, 0.3), "beta": (-3.0, 3.0),
           "feedback_sign": None, "r": (0.01, 2.0), "theta": (-3.0, 3.0), "u": (0.01, 2.0),
           "a_eff": (-1.0, 1.0), "F_critical": (0.1, 3.0), "c3": (0.1, 2.0), "c2": (-2, 2), "c1": (-2, 2),
           "c0": (-2, 2)}
    specs = M.generated_functions()
    assert [s.name for s in specs] == list(gen.__all__)
    for spec in specs:
        names = [n for _, n in spec.args]
        f_live = sp.lambdify([s for s, _ in spec.args], list(spec.outputs), "numpy")
        f_gen = getattr(gen, spec.name)
        kind = next((k for k in KINDS if k in spec.name), "primary")
        for _ in range(8):
            vals = []
            for n in names:
                if n == "Omega":
                    vals.append(OMEGA0[kind] * (1 + rng.uniform(-0.1, 0.1)))
                elif n == "feedback_sign":
                    vals.append(float(rng.choice([1.0, -1.0])))
                else:
                    vals.append(rng.uniform(*box[n]))
            with np.errstate(all="ignore"):
                live = np.atleast_1d(np.array(f_live(*vals), dtype=float)).ravel()
                got = np.atleast_1d(np.array(f_gen(*vals), dtype=float)).ravel()
            ok = np.isfinite(live)
            assert np.array_equal(ok, np.isfinite(got)), spec.name
            assert np.allclose(got[ok], live[ok], rtol=1e-9, atol=1e-12), spec.name
