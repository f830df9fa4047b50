"""Periodic orbits by Fourier collocation: the residual of Eq. (5) between the nodes, spectral convergence,
a closed form, the generated Jacobians, and long simulation."""

import functools

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings, strategies as st

from derive import model as derived
from derive.symbols import F0, Omega, alpha, b1, b2, beta, lam, sfb, t, y1, y1d, y2, y2d
from generated import model as gen
from qcar import dde
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits import PeriodicOrbit, solve_orbit
from qcar.orbits.fourier import ConvergenceFailure, off_grid_residual
from qcar.studies.resonance import figure_model

_ARGS = (y1, y2, y1d, y2d, t, lam, alpha, beta, b1, b2, F0, Omega, sfb)
# derives with live SymPy: on the worker that holds the other such tests (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("live-sympy")


@functools.lru_cache(maxsize=1)
def _field():
    """The live SymPy field, not generated/, lambdified (derived on first use, not at collection)."""
    return sp.lambdify(_ARGS, list(derived.field()), "numpy")


def _eq5_residual(orbit: PeriodicOrbit, times):
    """ẏ − f of the trigonometric polynomial at arbitrary times, with the live SymPy field (independent of
    the FFT path the solver checks itself with)."""
    m = orbit.model
    Y = orbit.evaluate(times)
    dY = orbit.evaluate(times, derivative=1)
    Yd = orbit.evaluate(times - m.tau)
    f = _field()(Y[0], Y[1], Yd[0], Yd[1], times, m.lam, m.alpha, m.beta, m.b1, m.b2, m.F0, m.Omega,
               m.feedback_sign)
    return np.max(np.abs(dY - np.array([np.broadcast_to(v, times.shape) for v in f])))


@pytest.mark.parametrize("tau,Omega,multiple", [(0.4, 0.5, 1), (0.4, 1.0, 1), (0.01, 2.0, 1), (1.52, 0.8, 1),
                                                (0.4, 0.35, 1), (1.52, 3.7, 3)])
def test_residual_below_1e8_off_the_nodes(tau, Omega, multiple):
    # the paper's car, the figure gains, F0 = 0.2624: nothing small (the point of the exact solver)
    m = figure_model(tau).replace(Omega=Omega)
    def subharmonic(tt):     # near the isola at Omega = 3.7 (found by continuation)
        X = 0.2624 / (1 - Omega**2)
        return np.array([0.4 * np.cos(Omega * tt / 3) + X * np.sin(Omega * tt),
                         -0.4 * Omega / 3 * np.sin(Omega * tt / 3) + X * Omega * np.cos(Omega * tt)])

    guess = subharmonic if multiple == 3 else None
    try:
        orb = solve_orbit(m, guess, multiple=multiple)
    except ConvergenceFailure:
        pytest.fail("no orbit")
    assert orb.residual <= 1e-8
    rng = np.random.default_rng(1)
    times = rng.uniform(0, orb.period, 500)           # random, so (almost surely) no collocation node
    assert _eq5_residual(orb, times) <= 1e-8
    if multiple == 3:
        assert orb.amplitude("subharmonic") > 0.1    # a genuine subharmonic, not the 2π/Ω orbit


def test_spectral_convergence():
    """Error against K = 40 falls geometrically in the number of harmonics K (exponential convergence)."""
    m = figure_model(0.4).replace(Omega=1.0)
    ref = solve_orbit(m, harmonics=40)
    times = np.linspace(0, ref.period, 97)
    Ks = np.arange(3, 16, 2)
    err = []
    for K in Ks:
        orb = solve_orbit(m, ref, harmonics=int(K), tol=1.0)     # tol 1: keep this K
        assert orb.nodes == 2 * K + 1
        err.append(np.max(np.abs(orb.evaluate(times) - ref.evaluate(times))))
    err = np.array(err)
    slope, _ = np.polyfit(Ks, np.log(err), 1)
    rho = np.exp(-slope)
    # every two harmonics buy more than a factor of 10, and the fit is a straight line in log(error)
    assert np.all(err[:-1] / err[1:] > 10)
    assert rho > 3.0
    fit = np.polyval(np.polyfit(Ks, np.log(err), 1), Ks)
    assert np.max(np.abs(fit - np.log(err))) < 1.0
    # the residual between the nodes, the quantity the solver refines on, falls at the same rate
    res = np.array([off_grid_residual(solve_orbit(m, ref, harmonics=int(K), tol=1.0)) for K in Ks])
    assert abs(np.polyfit(Ks, np.log(res), 1)[0] / slope - 1) < 0.3


def test_linear_delayed_oscillator_closed_form():
    """λ = β = 0: y = Im(F0 e^{iΩt}/(1 − Ω² + iαΩ − s(b1 + iΩ b2) e^{−iΩτ})) exactly."""
    m = Model(lam=0.0, beta=0.0, alpha=0.1, b1=0.3, b2=0.8, tau=0.7, F0=0.5, Omega=1.3, feedback_sign=-1)
    orb = solve_orbit(m)
    W, s = m.Omega, m.feedback_sign
    H = m.F0 / (1 - W**2 + 1j * m.alpha * W - s * (m.b1 + 1j * W * m.b2) * np.exp(-1j * W * m.tau))
    tt = np.linspace(0, 10, 41)
    np.testing.assert_allclose(orb.evaluate(tt)[0], np.imag(H * np.exp(1j * W * tt)), atol=1e-13)
    assert orb.amplitude("primary") == pytest.approx(abs(H), rel=1e-12)


def test_stable_orbit_against_long_simulation():
    """The DDE integrated from rest settles on the orbit: the resonant amplitude agrees to 1e-5."""
    m = figure_model(0.4).replace(Omega=1.0)
    orb = solve_orbit(m)
    T = orb.period
    n = 64
    t_end = 60 * T                           # the largest multiplier is 0.026 per period: transients are gone
    times = t_end - T + np.arange(n) * T / n
    sol = dde.solve(m, 0.0, 0.0, t_end, step=0.02, sample_times=times)
    ysim = sol.samples[:, 0, 0]
    c = 2 * np.mean(ysim * np.exp(-1j * m.Omega * np.arange(n) * T / n))   # exact for harmonics < 32
    assert abs(abs(c) - orb.amplitude("primary")) < 1e-5
    assert np.max(np.abs(ysim - orb.evaluate(np.arange(n) * T / n)[0])) < 1e-5


_real = st.floats(-2, 2, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(st.lists(_real, min_size=12, max_size=12), st.sampled_from([-1.0, 1.0]))
def test_generated_jacobians_against_finite_differences(vals, sign):
    vals[10] = abs(vals[10]) + 0.2       # Omega > 0
    args = np.array(vals + [sign])
    J = np.array(gen.rhs_jacobian(*args), dtype=float).reshape(2, 4)
    P = np.array(gen.rhs_parameter_jacobian(*args), dtype=float).reshape(2, 8)
    h = 1e-6
    for j in range(4):
        up, dn = args.copy(), args.copy()
        up[j] += h
        dn[j] -= h
        fd = (np.array(gen.rhs(*up)) - np.array(gen.rhs(*dn))) / (2 * h)
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-6, atol=1e-6)
    for j, k in enumerate(range(4, 12)):     # t, lam, alpha, beta, b1, b2, F0, Omega
        up, dn = args.copy(), args.copy()
        up[k] += h
        dn[k] -= h
        fd = (np.array(gen.rhs(*up)) - np.array(gen.rhs(*dn))) / (2 * h)
        np.testing.assert_allclose(P[:, j], fd, rtol=1e-6, atol=1e-6)


def test_unforced_orbit_is_the_origin_and_symmetric_forcing_keeps_odd_harmonics():
    m = figure_model(0.4, F0=0.0).replace(Omega=1.0)
    assert np.max(np.abs(solve_orbit(m).values)) == 0.0
    orb = solve_orbit(figure_model(0.4).replace(Omega=1.0))
    c = np.abs(orb.coefficients())
    k = np.rint(np.fft.fftfreq(orb.nodes) * orb.nodes).astype(int)
    # Eq. (5) is invariant under y(t) → −y(t + π/Ω): the orbit from rest has only odd harmonics
    assert np.max(c[:, k % 2 == 0]) < 1e-12 * np.max(c)


@pytest.mark.parametrize("kwargs,word", [({"multiple": 0}, "multiple"), ({"tol": -1.0}, "tol"),
                                         ({"tol": float("nan")}, "tol"), ({"harmonics": 0}, "harmonics")])
def test_refusals(kwargs, word):
    with pytest.raises(InputError, match=word):
        solve_orbit(figure_model(0.4), **kwargs)


def test_refuses_a_guess_of_the_wrong_shape_and_a_negative_delay():
    with pytest.raises(InputError, match="shape"):
        solve_orbit(figure_model(0.4), np.zeros((2, 4)))
    with pytest.raises(InputError, match="tau"):
        figure_model(-0.1)
