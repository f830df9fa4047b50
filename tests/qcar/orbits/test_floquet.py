"""Floquet multipliers from the monodromy operator on the history segment: against the characteristic roots of
the linear delayed oscillator, under refinement, and against the decay of a perturbation in simulation."""

import numpy as np
import pytest

from qcar import dde
from qcar.model import Model
from qcar.orbits import PeriodicOrbit, floquet_multipliers, solve_orbit
from qcar.stability import rightmost_roots
from qcar.studies.resonance import figure_model, scaled


def _worst_match(got, want):
    """Largest distance from each wanted value to the nearest computed one."""
    return max(float(np.min(np.abs(got - z))) for z in want)


@pytest.mark.parametrize("tau,Omega", [(0.4, 1.0), (0.0, 1.3), (2.8, 3.0), (0.01, 1 / 3), (1.52, 0.8)])
def test_unforced_linear_oscillator_multipliers_are_exp_mu_T(tau, Omega):
    """y ≡ 0 of the unforced linear DDE is an orbit of any period T; its multipliers are e^{μT} for the
    characteristic roots μ of Eq. (9) (qcar.stability, an independent spectral method)."""
    m = Model(lam=0.0, beta=0.0, alpha=0.1, b1=0.3, b2=0.8, tau=tau, feedback_sign=-1, F0=0.0, Omega=Omega)
    orb = PeriodicOrbit(m, 1, np.zeros((2, 21)))
    roots = np.asarray(rightmost_roots(m, 6).roots)
    want = np.exp(roots * orb.period)
    want = want[np.abs(want) > 1e-8 * np.max(np.abs(want))]
    fl = floquet_multipliers(orb)
    assert _worst_match(fl.multipliers, want[:4]) <= 1e-9 * max(1.0, np.max(np.abs(want)))
    # and no spurious multiplier outside: the leading ones are the wanted ones
    assert fl.max_abs == pytest.approx(np.max(np.abs(want)), rel=1e-9)


def test_multipliers_converge_as_the_degree_grows():
    m = Model(lam=0.0, beta=0.0, alpha=0.1, b1=0.3, b2=0.8, tau=2.8, feedback_sign=-1, F0=0.0, Omega=3.0)
    orb = PeriodicOrbit(m, 1, np.zeros((2, 21)))
    want = np.exp(np.asarray(rightmost_roots(m, 6).roots)[:4] * orb.period)
    errs = [_worst_match(floquet_multipliers(orb, degree=d, pieces=2).multipliers, want) for d in (4, 6, 8, 10)]
    assert all(a > 10 * b for a, b in zip(errs[:-1], errs[1:]) if a > 1e-13)
    assert errs[-1] < 1e-10
    # and as the pieces shrink at fixed degree (order ≥ d)
    errs_h = [_worst_match(floquet_multipliers(orb, degree=4, pieces=L).multipliers, want) for L in (2, 4, 8)]
    assert errs_h[0] / errs_h[1] > 2**4 and errs_h[1] / errs_h[2] > 2**4


def test_forced_orbit_has_no_trivial_multiplier():
    """The system is forced: no multiplier is pinned at 1 (an autonomous orbit would have one)."""
    for tau, Om in ((0.4, 1.0), (0.01, 0.5), (1.52, 2.0)):
        orb = solve_orbit(figure_model(tau).replace(Omega=Om))
        fl = floquet_multipliers(orb, tol=1e-12)
        assert np.min(np.abs(fl.multipliers - 1)) > 0.3


def test_linear_forced_orbit_has_the_unforced_multipliers():
    """For λ = β = 0 the variational equation does not depend on the orbit: forcing changes no multiplier."""
    m = Model(lam=0.0, beta=0.0, alpha=0.1, b1=0.3, b2=0.8, tau=0.7, feedback_sign=-1, F0=0.5, Omega=1.3)
    orb = solve_orbit(m)
    want = np.exp(np.asarray(rightmost_roots(m, 4).roots) * orb.period)
    assert _worst_match(floquet_multipliers(orb).multipliers, want) < 1e-9


def test_leading_multiplier_against_the_decay_of_a_perturbation():
    """A perturbation of the history, followed in direct simulation (qcar.dde), is a sum of μ^k terms: its
    samples once per period obey d_{k+2} = 2 Re μ1 d_{k+1} − |μ1|² d_k for the leading pair (Prony's method)."""
    m = scaled(figure_model(0.4), "primary", 0.05).replace(Omega=1.0, F0=0.05 * 0.2624)
    orb = solve_orbit(m)
    mu = floquet_multipliers(orb).multipliers[0]
    assert 0.5 < abs(mu) < 1 and mu.imag != 0     # a complex pair, slow enough to measure, stable
    T = orb.period
    periods = np.arange(3, 30)
    t = np.linspace(-m.tau, 0, 41)
    base = orb.evaluate(t)
    # 1e-6: second-order terms of the (ε = 0.05) cubic field stay below 1e-7 of the perturbation
    hist = (t, np.stack([base[0], base[0] + 1e-6 * np.cos(t)], axis=1), np.stack([base[1], base[1]], axis=1))
    sol = dde.solve(m, hist[1][-1], hist[2][-1], float(periods[-1] * T), step=T / 400, history=hist,
                    sample_times=periods * T)
    d = sol.samples[:, 1, :] - sol.samples[:, 0, :]          # (k, 2): the perturbation once per period
    A = np.stack([d[1:-1].ravel(), d[:-2].ravel()], axis=1)
    a, b = np.linalg.lstsq(A, d[2:].ravel(), rcond=None)[0]
    assert np.sqrt(-b) == pytest.approx(abs(mu), rel=1e-5)
    assert a / 2 == pytest.approx(mu.real, rel=1e-5)


def test_refinement_reports_its_change():
    orb = solve_orbit(figure_model(1.52).replace(Omega=0.8))
    fl = floquet_multipliers(orb, tol=1e-11)
    assert fl.change <= 1e-11
    assert not fl.stable and fl.max_abs > 3      # at τ = 1.52, Ω = 0.8 the figure gains destabilise the orbit
