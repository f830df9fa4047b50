"""The delay margin: the delays at which the equilibrium's stability switches, at fixed gains.

At fixed gains (b1, b2) a root of the quasi-polynomial p(μ; τ) = p0(μ) − Q(μ)e^{−μτ} (Eq. (9): p0(μ) =
μ² + αμ + 1, Q(μ) = s_fb(b1 + b2 μ); a declared model's own p alike) can reach the imaginary axis only at a
frequency ω > 0 where

    |p0(iω)| = |Q(iω)|,                                                         (crossing frequencies)

and then at the delays τ_k = (θ + 2πk)/ω, k = 0, 1, …, with θ = arg(Q(iω)/p0(iω)) ∈ [0, 2π) (so that
p0(iω) = Q(iω)e^{−iωτ}).  The direction of the crossing is the sign of Re dμ/dτ = Re(−iω p0(iω)/p′(iω)) (by
implicit differentiation of p(μ(τ); τ) = 0, with ∂p/∂τ = μQ(μ)e^{−μτ} = μp0(μ) at a root), the same for every
k of one frequency.  Starting from the number of unstable roots at τ = 0, each crossing adds (or removes) a
complex pair, so the stable delay windows and the delay margin (the first delay at which a stable equilibrium
loses stability) follow without any root-finding in μ.  A root at μ = 0 (p0(0) = Q(0), the static boundary)
does not depend on τ at all and is reported, not crossed.

Every evaluation is of the generated p and p′ (``qcar.stability.characteristic``); the crossing frequencies
are the sign changes of |p0(iω)|² − |Q(iω)|² on a grid up to the frequency beyond which |p0| > |Q|, refined by
Brent's method.  The tests check the margin against the spectral roots on either side of it and against the
D-subdivision curve of Eq. (12) at that delay (tests/qcar/test_stability_margin.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from qcar import validation as check
from qcar.model import as_model
from qcar.errors import InputError
from qcar.stability.characteristic import _dp, _linear_part, _p
from qcar.stability.counts import _tail_frequency, unstable_root_count

__all__ = ["DelayMargin", "Crossing", "delay_margin", "CROSSINGS_PER_FREQUENCY"]

CROSSINGS_PER_FREQUENCY = 12
"""Delays τ_0 … τ_11 followed per crossing frequency when no ``tau_max`` is given (beyond the last stable window
every later crossing at the larger frequency destabilises: a retarded quasi-polynomial stays unstable)."""

MAX_CROSSINGS = 100_000
"""Most crossings a delay margin lists (each is a line of its CSV and JSON): a longer ``tau_max`` is refused, before
any is built, with the count it would give."""

_GRID = 4000          # samples of |p0|² − |Q|² on [0, the tail frequency]


@dataclass(frozen=True)
class Crossing:
    """A pair of roots crossing the imaginary axis at μ = ±iω as the delay passes τ."""

    tau: float
    omega: float
    direction: int        # +1: into the right half-plane (destabilising), −1: out of it


@dataclass(frozen=True)
class DelayMargin:
    """The stability switches of the equilibrium in the delay at fixed gains (:func:`delay_margin`).

    Attributes
    ----------
    margin : float or None
        The smallest delay at which the equilibrium, stable at τ = 0, loses stability; 0.0 if it is unstable
        at τ = 0; None if it stays stable up to ``tau_max`` (no crossing frequency destabilises it).
    stable_at_zero : bool
    unstable_at_zero : int
        Roots with Re μ > 0 at τ = 0.
    crossings : tuple of Crossing
        Every crossing up to ``tau_max``, by delay.
    windows : tuple of (float, float)
        The stable delay intervals in [0, tau_max] (the last may end at ``tau_max``).
    tau_max : float
    static_root : bool
        p(0) = 0: a root sits at μ = 0 for every delay (the gains are on the static boundary).
    """

    margin: float | None
    stable_at_zero: bool
    unstable_at_zero: int
    crossings: tuple
    windows: tuple
    tau_max: float
    static_root: bool

    @property
    def switches(self) -> int:
        """How many times stability is gained or lost in [0, tau_max] (the window ends inside it)."""
        return sum(1 for lo, hi in self.windows for x in (lo, hi) if 0 < x < self.tau_max)

    def to_json(self) -> dict:
        return {"margin": self.margin, "stable_at_zero": self.stable_at_zero,
                "unstable_at_zero": self.unstable_at_zero, "tau_max": self.tau_max,
                "static_root": self.static_root, "windows": [list(w) for w in self.windows],
                "crossings": [{"tau": c.tau, "omega": c.omega, "direction": c.direction} for c in self.crossings]}


def _parts(model, mu):
    """(p0(μ), Q(μ)) of the model's quasi-polynomial: its part without the feedback and the feedback's factor."""
    p0 = _p(mu, model, b1=0.0, b2=0.0)
    return p0, p0 - _p(mu, model.replace(tau=0.0))


def crossing_frequencies(model) -> np.ndarray:
    """The ω > 0 at which |p0(iω)| = |Q(iω)|: the only frequencies at which a root can cross the imaginary axis."""
    top = float(_tail_frequency(abs(model.b1), abs(model.b2), _linear_part(model)[0])) + 1.0
    w = np.linspace(0.0, top, _GRID + 1)[1:]

    def gap(x):
        p0, q = _parts(model, 1j * np.asarray(x, dtype=float))
        return np.abs(p0) ** 2 - np.abs(q) ** 2

    g = gap(w)
    out = []
    for i in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0):
        out.append(brentq(lambda x: float(gap(x)), w[i], w[i + 1], xtol=1e-14, rtol=1e-14))
    out += [float(w[i]) for i in np.flatnonzero(g == 0)]     # a sample exactly on a root
    return np.array(sorted(out))


def delay_margin(model, tau_max: float | None = None) -> DelayMargin:
    """The delays at which the equilibrium y = 0 changes stability at the model's gains (see the module docstring).

    Parameters
    ----------
    model : Model or DeclaredModel
        Gains, damping (a declared model: its linear terms) and feedback sign; its own delay is not used.
    tau_max : float, optional
        The longest delay considered (default: ``CROSSINGS_PER_FREQUENCY`` crossings of every crossing frequency).

    Returns
    -------
    DelayMargin
    """
    model = as_model(model, declared=True)
    if tau_max is not None:
        tau_max = check.positive("tau_max", tau_max)
    base = model.replace(tau=0.0)
    z0 = int(unstable_root_count(base))
    p00, q00 = _parts(model, 0j)
    static = bool(abs(p00 - q00) <= 1e-12 * max(1.0, abs(p00), abs(q00)))
    found = []
    for om in crossing_frequencies(model):
        p0, q = _parts(model, 1j * om)
        theta = float(np.angle(q / p0)) % (2 * math.pi)
        at = model.replace(tau=theta / om if theta > 0 else 2 * math.pi / om)
        dmu = -1j * om * p0 / _dp(1j * om, at)
        direction = int(np.sign(np.real(dmu)))
        if direction == 0:
            continue          # a tangency: the root touches the axis and goes back
        found.append((om, theta / om, direction))      # θ = 0: the k = 0 crossing is τ = 0, the count at zero
    if tau_max is None:
        tau_max = max([first + CROSSINGS_PER_FREQUENCY * 2 * math.pi / om for om, first, _ in found], default=1.0)
    # counted before any is built: a tau_max of 1e308 is 1e307 crossings per frequency
    count = sum(max(0.0, (tau_max - first) * om / (2 * math.pi)) + 1 for om, first, _ in found)
    if count > MAX_CROSSINGS:
        raise InputError(f"tau_max = {tau_max:g} gives about {count:.3g} crossings of the imaginary axis, more than "
                         f"the {MAX_CROSSINGS:,} a delay margin lists; give a shorter --tau-max")
    crossings = sorted((Crossing(first + 2 * math.pi * k / om, float(om), d)
                        for om, first, d in found for k in range(int((tau_max - first) * om / (2 * math.pi)) + 1)
                        if 0 < first + 2 * math.pi * k / om <= tau_max), key=lambda c: c.tau)
    count, windows, start, margin = z0, [], (0.0 if z0 == 0 else None), (None if z0 == 0 else 0.0)
    for c in crossings:
        before = count
        count = max(0, count + 2 * c.direction)
        if before == 0 and count > 0:
            windows.append((start, c.tau))
            if margin is None:
                margin = c.tau
        elif before > 0 and count == 0:
            start = c.tau
    if count == 0 and start is not None:
        windows.append((start, tau_max))
    return DelayMargin(margin=margin, stable_at_zero=z0 == 0, unstable_at_zero=z0, crossings=tuple(crossings),
                       windows=tuple(windows), tau_max=float(tau_max), static_root=static)
