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

from qcar.errors import InputError
from qcar.model import Model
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
    with pytest.raises(InputError, match="whole number of periods"):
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
    with pytest.raises(InputError, match=match):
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
    res = rs.simulated_amplitudes(Model(**lin), "primary", sig, direction=direction, periods_transient=60,
                                  periods_measure=4)
    assert list(res.sigma) == sorted(sig, reverse=(direction == "down"))
    exact = _linear_amplitude(res.Omega, lin["F0"], lin["tau"], lin["b1"], lin["b2"], lin["alpha"], 1)
    # transients decay like exp(-0.03 t) over >= 60 periods: e^-11 of the state change; RK4 error ~1e-7
    np.testing.assert_allclose(res.amplitude[:, 0], exact, rtol=1e-4)
    assert np.all(res.drift[:, 0] < 1e-4 * exact)


def test_linear_superharmonic_has_no_third_harmonic():
    """Without nonlinearity the 3 Omega harmonic is absent and the forced one is F0/|1 - Omega^2 + ...|."""
    lin = dict(F0=0.5, tau=0.3, b1=0.0, b2=0.0, lam=0.0, alpha=0.1, beta=0.0, feedback_sign=1)
    res = rs.simulated_amplitudes(Model(**lin), "superharmonic", [0.0], periods_transient=30, periods_measure=2)
    Om = res.Omega[0]
    assert res.amplitude[0, 0] < 1e-7
    assert res.forced_amplitude[0, 0] == pytest.approx(_linear_amplitude(Om, 0.5, 0.3, 0, 0, 0.1, 1), rel=1e-5)


def test_several_starts_swept_together():
    lin = dict(F0=0.02, tau=0.0, b1=0.0, b2=0.0, lam=0.0, alpha=0.05, beta=0.0, feedback_sign=1)
    res = rs.simulated_amplitudes(Model(**lin), "primary", [0.0, 0.05], initial_amplitude=[0.0, 0.5, 2.0],
                                  periods_transient=100, periods_measure=2)
    assert res.amplitude.shape == (2, 3)
    exact = _linear_amplitude(res.Omega, 0.02, 0.0, 0, 0, 0.05, 1)
    np.testing.assert_allclose(res.amplitude, np.repeat(exact[:, None], 3, axis=1), rtol=1e-4)


def test_frequencies():
    from qcar import resonance

    assert resonance.forcing_frequency("superharmonic", 0.2) == pytest.approx(0.4)
    assert resonance.forcing_frequency("subharmonic", 0.2) == pytest.approx(3.2)
    assert resonance.resonant_harmonic("subharmonic", 3.3) == pytest.approx(1.1)
    assert rs.measurement_period("subharmonic", 3.0) == pytest.approx(2 * math.pi)
    assert rs.measurement_period("superharmonic", 0.5) == pytest.approx(4 * math.pi)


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
    coeffs = dict(F0=0.01, tau=0.1, b1=0.0, b2=0.0, lam=0.0, alpha=0.1, beta=0.0, feedback_sign=1)
    args = dict(resonance="primary", sigmas=[0.0])
    for k, v in kwargs.items():
        (coeffs if k in coeffs else args)[k] = v
    with pytest.raises(InputError, match=match):
        rs.simulated_amplitudes(Model(**coeffs), **args)


# ---------------------------------------------------------------- against the multiple-scales branches

from qcar import resonance  # noqa: E402

# First-order theory at VALIDATION_MODEL (coefficients ~ 0.005-0.01, net damping 0.0073): the
# simulation-theory differences measured while choosing it were 0.1-3 % (they halve when every
# small coefficient is halved, see the slow test), so 5 % is "a few percent" with room for the
# residual transient (drift) and no room for a wrong sign, factor or missing term in the theory.
TOL = 0.05


def _model(kind, scale=1.0):
    m = {k: (v * scale if k not in ("tau", "feedback_sign", "Omega") else v)
         for k, v in rs.VALIDATION_MODEL.as_dict().items()}
    F0 = rs.VALIDATION_FORCING[kind] * (scale if kind == "primary" else 1.0)
    return dict(m, F0=F0)


def _theory(kind, sigma, model):
    p = Model(**model)
    fr = resonance.frequency_response(kind, np.atleast_1d(sigma), p)
    return fr.r, fr.stable


def _relative_error_to_stable(kind, res, model):
    """Per swept sigma: |r_sim / r_stable - 1| for the nearest stable nontrivial branch (inf if none)."""
    r, st = _theory(kind, res.sigma, model)
    out = []
    for i, a in enumerate(res.amplitude[:, 0]):
        cand = [x for x, s in zip(r[i], st[i]) if s and np.isfinite(x) and x > 0]
        out.append(min(abs(a / x - 1) for x in cand) if cand else np.inf)
    return np.array(out)


CASES = {
    # resonance: (sigmas, direction, initial amplitude, transient periods)
    "primary": ([-0.03, -0.025, -0.008, -0.004, 0.0, 0.005], "down", 0.0, 800),
    "superharmonic": ([-0.01, -0.005, -0.0025, 0.0, 0.005], "up", 0.0, 100),
    "subharmonic": ([-0.1, -0.08, -0.06, -0.05], "down", 1.5, 250),
}


@pytest.mark.parametrize("kind", list(CASES))
def test_simulation_agrees_with_stable_branch(kind):
    sig, direction, a0, periods = CASES[kind]
    model = _model(kind)
    res = rs.simulated_amplitudes(Model(**model), kind, sig, direction=direction, initial_amplitude=a0,
                                  periods_transient=periods, periods_measure=10)
    assert np.all(res.drift[:, 0] < 1e-3 * res.amplitude[:, 0])  # steady to 0.1 %
    err = _relative_error_to_stable(kind, res, model)
    assert np.all(err < TOL), dict(zip(res.sigma, err))
    # the comparison can say "differs": theory under the other sign of U misses the simulation
    wrong = _relative_error_to_stable(kind, res, dict(model, feedback_sign=-model["feedback_sign"]))
    assert np.max(wrong) > 2 * TOL


def test_subharmonic_trivial_solution_coexists_with_the_nontrivial_one():
    """Continued from a detuning without subharmonic branches, the state stays on r = 0, which is stable.

    (Started from rest instead, the large free transient of the hard forcing falls into the
    subharmonic's basin; CASES reaches the nontrivial branch at the same sigma.)
    """
    model = _model("subharmonic")
    r, st = _theory("subharmonic", np.array([0.02, -0.08]), model)
    assert not np.any(np.isfinite(r[0, 1:])) and np.sum(np.isfinite(r[1, 1:])) == 2
    res = rs.simulated_amplitudes(Model(**model), "subharmonic", [0.02, -0.02, -0.05, -0.08], direction="down",
                                  initial_amplitude=0.0, periods_transient=250, periods_measure=2)
    assert np.all(res.amplitude[1:, 0] < 1e-3)  # vs r ~ 1.2-2.4 on the nontrivial branches
    assert np.all(resonance.trivial_rate(res.sigma, Model(**model)) < 0)
    assert st[1, 0]


def test_bistable_range_shows_both_stable_branches():
    """Inside the fold interval the upward sweep stays low and the downward sweep stays high, as predicted."""
    kind, model = "primary", _model("primary")
    target = -0.016
    r, st = _theory(kind, target, model)
    stable = np.sort(r[0][st[0] & np.isfinite(r[0])])
    assert stable.size == 2, "the chosen sigma must lie in the predicted bistable interval"
    up = rs.simulated_amplitudes(Model(**model), kind, [-0.03, -0.024, -0.02, target], direction="up",
                                 periods_transient=300, periods_measure=10)
    down = rs.simulated_amplitudes(Model(**model), kind, [0.0, -0.006, -0.012, target], direction="down",
                                   periods_transient=300, periods_measure=10)
    low, high = up.amplitude[-1, 0], down.amplitude[-1, 0]
    assert low == pytest.approx(stable[0], rel=TOL)
    assert high == pytest.approx(stable[1], rel=TOL)
    assert high > 2 * low


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(CASES))
def test_first_order_error_shrinks_with_epsilon(kind):
    """Halving every small coefficient (and sigma; the primary F0) roughly halves the error: O(eps) theory."""
    sig, direction, a0, periods = CASES[kind]
    worst = []
    for scale in (1.0, 0.5):
        model = _model(kind, scale)
        res = rs.simulated_amplitudes(Model(**model), kind, np.array(sig) * scale, direction=direction,
                                      initial_amplitude=a0, periods_transient=int(periods / scale),
                                      periods_measure=10)
        worst.append(np.max(_relative_error_to_stable(kind, res, model)))
    assert worst[0] < TOL
    assert worst[1] < 0.7 * worst[0]
