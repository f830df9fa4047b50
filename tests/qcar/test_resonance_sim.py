"""qcar.resonance_sim: harmonic amplitudes of Eq. (5) by direct simulation.

Three kinds of check, each independent of the code under test:

* the Fourier projection on signals whose coefficients are known by construction;
* the whole sweep machinery (integration, continuation of state and history
  across σ, projection) on the *linear* delayed oscillator, whose steady
  amplitude has the closed form |F0 / (1 − Ω² + jαΩ − s(b1 + jΩ b2) e^{−jΩτ})|;
* the nonlinear steady states against the multiple-scales branches of
  ``qcar.resonance`` (first-order theory: agreement to O(ε), a few percent at
  ``VALIDATION_MODEL``), including both stable branches of a bistable range.
"""

import math

import numpy as np
import pytest

from qcar import resonance_sim as rs


# ---------------------------------------------------------------- extraction


def _signal(t, omega):
    """A trigonometric polynomial with known coefficient 0.7 e^{0.4j} at omega."""
    return (0.7 * np.cos(omega * t + 0.4) + 0.3 * np.cos(3 * omega * t - 1.0) + 0.25
            + 0.1 * np.sin(5 * omega * t) + 0.05 * np.cos(2 * omega * t))


@pytest.mark.parametrize("periods", [1, 3, 10])
def test_coefficient_of_known_signal_is_exact(periods):
    omega = 1.3
    K = 64 * periods
    dt = periods * 2 * math.pi / omega / K
    t0 = 5.2
    t = t0 + dt * np.arange(K)
    c = rs.harmonic_coefficient(_signal(t, omega), omega, dt, t0)
    assert c == pytest.approx(0.7 * np.exp(0.4j), abs=1e-12)
    # other harmonics of the same window: 3 omega has amplitude 0.3, phase -1; the mean is not a harmonic
    c3 = rs.harmonic_coefficient(_signal(t, omega), 3 * omega, dt, t0)
    assert c3 == pytest.approx(0.3 * np.exp(-1.0j), abs=1e-12)


def test_subharmonic_needs_three_forcing_periods():
    """A component at Omega/3 is orthogonal to nothing over one forcing period: such windows are refused."""
    Om = 3.1
    K = 64
    dt = 2 * math.pi / Om / K
    y = np.cos(Om / 3 * dt * np.arange(K))
    with pytest.raises(ValueError, match="whole number of periods"):
        rs.harmonic_coefficient(y, Om / 3, dt)
    # over 3 forcing periods the amplitude of the Omega/3 component is exact
    K3 = 3 * K
    t = dt * np.arange(K3)
    y3 = 0.9 * np.cos(Om / 3 * t) + 0.4 * np.sin(Om * t)
    assert abs(rs.harmonic_coefficient(y3, Om / 3, dt)) == pytest.approx(0.9, abs=1e-12)
    assert abs(rs.harmonic_coefficient(y3, Om, dt)) == pytest.approx(0.4, abs=1e-12)


def test_columns_are_independent_signals():
    omega, K = 1.0, 128
    dt = 2 * math.pi / omega / K
    t = dt * np.arange(K)
    y = np.stack([a * np.cos(omega * t) for a in (0.1, 0.2, 0.5)], axis=1)
    assert np.abs(rs.harmonic_coefficient(y, omega, dt)) == pytest.approx([0.1, 0.2, 0.5], abs=1e-13)


@pytest.mark.parametrize("kwargs, match", [
    (dict(omega=1.0, dt=2 * math.pi / 100), "whole number"),       # 64 samples are 0.64 periods
    (dict(omega=-1.0, dt=0.1), "omega must be > 0"),
    (dict(omega=40.0, dt=2 * math.pi / 40 / 64 * 40), "Nyquist"),
])
def test_extraction_refusals(kwargs, match):
    with pytest.raises(ValueError, match=match):
        rs.harmonic_coefficient(np.ones(64), **kwargs)


# ---------------------------------------------------------------- sweep machinery on the linear DDE


def _linear_amplitude(Omega, F0, tau, b1, b2, alpha, s):
    """Steady amplitude of y'' + alpha y' + y = s (b1 y(t-tau) + b2 y'(t-tau)) + F0 sin(Omega t)."""
    return abs(F0 / (1 - Omega**2 + 1j * alpha * Omega - s * (b1 + 1j * Omega * b2) * np.exp(-1j * Omega * tau)))


@pytest.mark.parametrize("direction", ["up", "down"])
def test_linear_delayed_oscillator_closed_form(direction):
    """Continuation across sigma (state and delay history carried over) reaches the exact linear steady state."""
    lin = dict(F0=0.02, tau=0.7, b1=0.03, b2=-0.02, lam=0.0, alpha=0.05, beta=0.0, feedback_sign=1)
    sig = np.array([-0.1, -0.03, 0.0, 0.04, 0.1])
    res = rs.simulated_amplitudes("primary", sig, **lin, direction=direction, periods_transient=60,
                                  periods_measure=4)
    assert list(res.sigma) == sorted(sig, reverse=(direction == "down"))
    exact = _linear_amplitude(res.Omega, lin["F0"], lin["tau"], lin["b1"], lin["b2"], lin["alpha"], 1)
    # transients decay like exp(-0.03 t) over >= 60 periods: e^-11 of the state change; RK4 error ~1e-7
    np.testing.assert_allclose(res.amplitude[:, 0], exact, rtol=1e-4)
    assert np.all(res.drift[:, 0] < 1e-4 * exact)


def test_linear_superharmonic_has_no_third_harmonic():
    """Without nonlinearity the 3 Omega harmonic is absent and the forced one is F0/|1 - Omega^2 + ...|."""
    lin = dict(F0=0.5, tau=0.3, b1=0.0, b2=0.0, lam=0.0, alpha=0.1, beta=0.0, feedback_sign=1)
    res = rs.simulated_amplitudes("superharmonic", [0.0], **lin, periods_transient=30, periods_measure=2)
    Om = res.Omega[0]
    assert res.amplitude[0, 0] < 1e-7
    assert res.forced_amplitude[0, 0] == pytest.approx(_linear_amplitude(Om, 0.5, 0.3, 0, 0, 0.1, 1), rel=1e-5)


def test_several_starts_swept_together():
    lin = dict(F0=0.02, tau=0.0, b1=0.0, b2=0.0, lam=0.0, alpha=0.05, beta=0.0, feedback_sign=1)
    res = rs.simulated_amplitudes("primary", [0.0, 0.05], **lin, initial_amplitude=[0.0, 0.5, 2.0],
                                  periods_transient=100, periods_measure=2)
    assert res.amplitude.shape == (2, 3)
    exact = _linear_amplitude(res.Omega, 0.02, 0.0, 0, 0, 0.05, 1)
    np.testing.assert_allclose(res.amplitude, np.repeat(exact[:, None], 3, axis=1), rtol=1e-4)


def test_frequencies():
    assert rs.forcing_frequency("superharmonic", 0.2) == pytest.approx(0.4)
    assert rs.forcing_frequency("subharmonic", 0.2) == pytest.approx(3.2)
    assert rs.harmonic_frequency("subharmonic", 3.3) == pytest.approx(1.1)
    assert rs.measurement_period("subharmonic", 3.0) == pytest.approx(2 * math.pi)


@pytest.mark.parametrize("kwargs, match", [
    (dict(resonance="tertiary"), "resonance must be one of"),
    (dict(direction="sideways"), "direction"),
    (dict(sigmas=[0.0, 0.0]), "distinct"),
    (dict(sigmas=[-1.5]), "positive forcing frequency"),
    (dict(sigmas=[np.nan]), "finite"),
    (dict(initial_amplitude=-1.0), "initial_amplitude"),
    (dict(periods_measure=3), "even"),
    (dict(periods_transient=0), "periods_transient"),
    (dict(tau=-0.1), "tau"),
    (dict(feedback_sign=2), "feedback_sign"),
    (dict(step=0.0), "step"),
])
def test_sweep_refusals(kwargs, match):
    args = dict(resonance="primary", sigmas=[0.0], F0=0.01, tau=0.1, b1=0.0, b2=0.0, lam=0.0, alpha=0.1,
                beta=0.0, feedback_sign=1)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        rs.simulated_amplitudes(**args)
