"""Section 5 checked against Eq. (5) itself: steady-state harmonic amplitudes from the DDE.

The multiple-scales analysis of Section 5 predicts the amplitude r of the
resonant harmonic of the steady state.  This module measures that amplitude
directly: it integrates Eq. (5) with ``qcar.dde.solve`` to a steady state at a
sequence of detunings, continuing the state from one detuning to the next (the
final state and the last delay interval of the previous run are the initial
state and history of the next), and projects the last whole number of periods
onto the resonant harmonic.

Resonances and detunings (book-keeping ε = 1, so σ is an unscaled detuning):

==============  ==============  =====================================
resonance       forcing Ω       measured harmonic (frequency near 1)
==============  ==============  =====================================
primary         Ω = 1 + σ       Ω
superharmonic   Ω = (1 + σ)/3   3Ω
subharmonic     Ω = 3 + σ       Ω/3
==============  ==============  =====================================

Sweeping σ up and down with continuation lands on the upper branch on one
side of a bistable interval and on the lower branch on the other, as a
physical experiment would.  Several initial amplitudes can be swept at once
(they share the parameters at each σ, so ``qcar.dde.solve`` integrates them
together).

Amplitude extraction: with samples y_k = y(t0 + kΔ), k = 0..K−1, KΔ a whole
number of periods of both the forcing and the harmonic ω, the coefficient
c = (2/K) Σ y_k e^{−jω t_k} is exact for any trigonometric polynomial of
those periods whose harmonics lie below the Nyquist frequency (the discrete
orthogonality of the Fourier basis over a full period); the amplitude is |c|.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from generated import resonance as _gen
from qcar import dde
from qcar import validation as check
from qcar.conventions import PRINTED_FEEDBACK_SIGN, RESONANCE_TABLE, RESONANCES
from qcar.errors import InputError
from qcar.model import Model, as_model, call
from qcar.resonance import forcing_frequency, resonant_harmonic

__all__ = [
    "RESONANCES", "SweepResult", "measurement_period", "harmonic_coefficient", "simulated_amplitudes",
    "VALIDATION_MODEL", "VALIDATION_FORCING",
]

DEFAULT_SIM_STEP = 0.05
"""Largest RK4 step of the sweeps (the step used divides tau; see ``qcar.dde.grid_step``)."""

SAMPLES_PER_FORCING_PERIOD = 64
"""Uniform samples per forcing period in the measuring window (harmonics up to 31 Ω are exact)."""

ESCAPE_RADIUS = 1e3
"""|y1| beyond which a trajectory is declared unbounded (its amplitudes are nan)."""

VALIDATION_MODEL = Model(lam=-0.0125, alpha=0.005, beta=5e-5, b1=0.0025, b2=-0.00125, tau=0.5,
                         feedback_sign=PRINTED_FEEDBACK_SIGN)
"""Small coefficients of Eq. (5) for simulation against first-order theory.

λ < 0 and β > 0 as in the paper's vehicle (softening spring, hardening
damper), the printed feedback sign, gains that add damping at τ = 0.5
(net linear damping α + b1 sin τ − b2 cos τ ≈ 0.0073).  β is kept small because
in the hard-forced resonances the forced motion turns it into the extra
damping 6βΩ²Λ², which at Ω ≈ 3 would otherwise suppress the subharmonic.
Halving every coefficient (and σ, and the primary F0) halves the
simulation-theory differences: the first-order error is O(ε).
"""

VALIDATION_FORCING = {"primary": 0.015, "superharmonic": 0.4, "subharmonic": 8.0}
"""F0 per resonance for ``VALIDATION_MODEL``: soft (primary, bistable for
−0.020 < σ < −0.012) and hard (superharmonic, Λ ≈ 0.23; subharmonic, Λ ≈ −0.5)."""


def _resonance(name) -> str:
    if name not in RESONANCES:
        raise InputError(f"resonance must be one of {', '.join(RESONANCES)}, got {name!r}")
    return name


def measurement_period(resonance: str, Omega: float) -> float:
    """Shortest window holding whole periods of the forcing and of the harmonic: 2π/Ω, or 6π/Ω (subharmonic)."""
    T = 2.0 * math.pi / check.positive("Omega", Omega)
    # whole periods of the forcing and of the harmonic: the longer of the two periods
    ratio = float(resonant_harmonic(_resonance(resonance), 1.0))
    return T * max(1.0, 1.0 / ratio)


def harmonic_coefficient(y, omega: float, dt: float, t0: float = 0.0) -> np.ndarray:
    """Complex Fourier coefficient of ``y`` at ``omega`` over a window of whole periods.

    Parameters
    ----------
    y : array_like, shape (K, ...)
        Samples y(t0 + k dt), k = 0..K-1 (extra axes: independent signals).
    omega : float
        Angular frequency (> 0); K dt must be a whole number of periods 2π/omega.
    dt : float
        Sample spacing (> 0).
    t0 : float
        Time of the first sample.

    Returns
    -------
    ndarray, shape y.shape[1:]
        c with y ≈ Re(c e^{jωt}) + (other harmonics): |c| is the amplitude,
        arg c the phase.  Exact for trigonometric polynomials whose
        frequencies are multiples of 2π/(K dt) below the Nyquist frequency π/dt.

    Raises
    ------
    InputError
        If the window K dt is not a whole number of periods of ``omega``
        (then the projection leaks and the amplitude is biased) or ω is above
        the Nyquist frequency.
    """
    omega = check.positive("omega", omega)
    dt = check.positive("dt", dt)
    t0 = check.finite("t0", t0)
    arr = check.finite_array("y", y)
    if arr.ndim == 0 or arr.shape[0] < 2:
        raise InputError("y must hold at least 2 samples along its first axis")
    K = arr.shape[0]
    cycles = omega * K * dt / (2.0 * math.pi)
    if abs(cycles - round(cycles)) > 1e-6 * max(1.0, cycles) or round(cycles) < 1:
        raise InputError(f"the window K*dt = {K * dt:g} must be a whole number of periods 2*pi/omega "
                         f"= {2 * math.pi / omega:g} (it holds {cycles:g})")
    if omega * dt >= math.pi:
        raise InputError(f"omega = {omega:g} is above the Nyquist frequency pi/dt = {math.pi / dt:g}")
    tk = t0 + dt * np.arange(K)
    w = np.exp(-1j * omega * tk).reshape((K,) + (1,) * (arr.ndim - 1))
    return 2.0 / K * np.sum(arr * w, axis=0)


@dataclass(frozen=True)
class SweepResult:
    """Result of :func:`simulated_amplitudes`, in sweep order.

    Attributes
    ----------
    resonance : str
    direction : str
        "up" (σ increasing) or "down".
    sigma, Omega : ndarray, shape (n_sigma,)
        Detunings in sweep order and their forcing frequencies.
    amplitude : ndarray, shape (n_sigma, n_start)
        Amplitude of the resonant harmonic (Ω, 3Ω or Ω/3) over the measuring
        window; nan where the trajectory became unbounded.
    forced_amplitude : ndarray, shape (n_sigma, n_start)
        Amplitude of the harmonic at the forcing frequency Ω (for the hard
        resonances, the forced response 2|Λ| of Eq. (28) to first order).
    drift : ndarray, shape (n_sigma, n_start)
        |c2 − c1|, the change of the complex harmonic coefficient from the first
        half of the window to the second: a measure of how far from a steady,
        phase-locked state the motion still was (a motion not locked to the
        forcing shows up as a rotating phase even when its amplitude is steady).
    initial_amplitude : ndarray, shape (n_start,)
        The amplitude of the free oscillation the first σ was started from.
    params : Model
        The model at the first σ (Omega of that σ).
    step : float
        RK4 step used.
    """

    resonance: str
    direction: str
    sigma: np.ndarray
    Omega: np.ndarray
    amplitude: np.ndarray
    forced_amplitude: np.ndarray
    drift: np.ndarray
    initial_amplitude: np.ndarray
    params: Model
    step: float


def simulated_amplitudes(model: Model, resonance: str, sigmas, *, direction: str = "up", initial_amplitude=0.0,
                         periods_transient: int = 100, periods_initial: int | None = None,
                         periods_measure: int = 20, step: float | None = None) -> SweepResult:
    """Steady-state amplitude of the resonant harmonic of Eq. (5), swept over σ with continuation.

    Parameters
    ----------
    model : Model
        Coefficients of Eq. (5) (unscaled), U = feedback_sign (b1 y(t−τ) + b2 y'(t−τ));
        ``model.Omega`` is replaced by the Ω of each σ.
    resonance : {"primary", "superharmonic", "subharmonic"}
        Ω = 1 + σ, (1 + σ)/3 or 3 + σ; the harmonic measured is Ω, 3Ω or Ω/3.
    sigmas : array_like
        Detunings (at least one, distinct); swept in increasing order for
        ``direction="up"``, decreasing for ``"down"``.
    direction : {"up", "down"}
        Sweep order.
    initial_amplitude : float or array_like, shape (n_start,)
        The first σ starts from y = a cos(ω t) + X sin(Ω t) on [−τ, 0] (ω the
        harmonic's frequency; X = 2Λ = F0/(1 − Ω²), the undamped linear forced
        response, for the hard-forced resonances, X = 0 for the primary), one
        trajectory per value a >= 0; for the primary a = 0 is rest.  Later σ
        continue each trajectory's state.
    periods_transient : int
        Measuring periods (2π/Ω; 6π/Ω for the subharmonic) integrated before
        measuring at each σ after the first (>= 1; default 100).
    periods_initial : int, optional
        The same for the first σ (default 4 periods_transient).
    periods_measure : int
        Measuring periods (>= 2, even; default 20).  The drift compares the two halves.
    step : float, optional
        Largest RK4 step; default ``DEFAULT_SIM_STEP`` = 0.05.

    Returns
    -------
    SweepResult

    Notes
    -----
    The forcing phase is continuous across σ: every run ends after a whole
    number of forcing periods, so sin(Ω t) restarts at phase 0 as the next run
    begins at t = 0.
    """
    model = as_model(model)
    res = _resonance(resonance)
    if direction not in ("up", "down"):
        raise InputError(f"direction must be 'up' or 'down', got {direction!r}")
    s = check.finite_array("sigmas", sigmas).ravel()
    if np.unique(s).size != s.size:
        raise InputError("sigmas must be distinct")
    s = np.sort(s) if direction == "up" else np.sort(s)[::-1]
    Om = forcing_frequency(res, s)
    if np.any(Om <= 0):
        raise InputError(f"every sigma must give a positive forcing frequency Omega; sigma = {s[Om <= 0][0]:g} "
                         f"gives {Om[Om <= 0][0]:g}")
    a0 = np.atleast_1d(check.finite_array("initial_amplitude", initial_amplitude)).astype(float).ravel()
    if np.any(a0 < 0):
        raise InputError("initial_amplitude must be >= 0")
    n_tr = check.integer_at_least("periods_transient", periods_transient, 1)
    n_in = 4 * n_tr if periods_initial is None else check.integer_at_least("periods_initial", periods_initial, 1)
    n_me = check.integer_at_least("periods_measure", periods_measure, 2)
    if n_me % 2:
        raise InputError(f"periods_measure must be even (the drift compares its two halves), got {n_me}")
    step = DEFAULT_SIM_STEP if step is None else check.positive("step", step)
    first = model.replace(Omega=float(Om[0]))
    h, _ = dde.grid_step(first.tau, step)

    n = a0.size
    amp = np.full((s.size, n), np.nan)
    forced = np.full((s.size, n), np.nan)
    drift = np.full((s.size, n), np.nan)
    om_h0 = float(resonant_harmonic(res, Om[0]))
    y1 = a0.copy()

    # hard forcing: start on the undamped linear forced response X sin(Omega t) as well, so that the
    # start's free oscillation is a (from rest the forced motion's transient alone has amplitude ~ |X| Omega)
    X = 0.0 if RESONANCE_TABLE[res]["forcing"] == "soft" else 2.0 * float(call(_gen.hard_forcing_amplitude, first))
    W = float(Om[0])
    y2 = np.full(n, X * W)

    def _start(t, a=a0, w=om_h0):
        return a * np.cos(w * t) + X * np.sin(W * t), -a * w * np.sin(w * t) + X * W * np.cos(W * t)

    history = _start if first.tau > 0 else None
    alive = np.ones(n, dtype=bool)
    for i, Omega in enumerate(Om):
        p = model.replace(Omega=float(Omega))
        Tm = measurement_period(res, float(Omega))
        k = Tm / (2 * math.pi / float(Omega))  # forcing periods per measuring period (1 or 3)
        n_pre = n_in if i == 0 else n_tr
        t_meas0 = n_pre * Tm
        t_end = (n_pre + n_me) * Tm
        K = int(round(n_me * k * SAMPLES_PER_FORCING_PERIOD))
        dt = n_me * Tm / K
        t_samp = t_meas0 + dt * np.arange(K)
        # the last delay interval, for the next run's history (grid spacing: the spline is exact to O(h^4))
        n_hist = max(4, int(math.ceil(p.tau / h)) + 1) if p.tau > 0 else 0
        t_hist = np.linspace(t_end - p.tau, t_end, n_hist) if n_hist else np.empty(0)
        sol = dde.solve(p, y1, y2, t_end, step=step, history=history, escape_radius=ESCAPE_RADIUS,
                        sample_times=np.concatenate([t_samp, t_hist]))
        alive &= ~sol.escaped
        ys = sol.samples[:K, :, 0]
        ok = alive & np.all(np.isfinite(ys), axis=0)
        if np.any(ok):
            yok = ys[:, ok]
            om_h = float(resonant_harmonic(res, Omega))
            amp[i, ok] = np.abs(harmonic_coefficient(yok, om_h, dt, t_meas0))
            forced[i, ok] = np.abs(harmonic_coefficient(yok, float(Omega), dt, t_meas0))
            half = K // 2
            c1 = harmonic_coefficient(yok[:half], om_h, dt, t_meas0)
            c2 = harmonic_coefficient(yok[half:], om_h, dt, t_meas0 + half * dt)
            drift[i, ok] = np.abs(c2 - c1)
        alive = ok
        if not np.any(alive):
            break
        y1 = np.where(alive, sol.y1, 0.0)
        y2 = np.where(alive, sol.y2, 0.0)
        if n_hist:
            hs = np.nan_to_num(sol.samples[K:], nan=0.0)
            history = (t_hist - t_end, hs[:, :, 0], hs[:, :, 1])
        else:
            history = None
    return SweepResult(resonance=res, direction=direction, sigma=s, Omega=Om, amplitude=amp,
                       forced_amplitude=forced, drift=drift, initial_amplitude=a0, params=first, step=h)
