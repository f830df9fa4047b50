"""Past the boundaries: the Hopf criticality of Section 3's chart checked by simulation, and Section 4's chaos claim.

Hopf (:func:`hopf_validation`): the cubic coefficient c of the normal form
(``qcar.hopf``) against the DDE itself (``qcar.dde``), at three points chosen
here (the paper has no Hopf analysis):

* the paper's car without feedback, a Rayleigh oscillator whose Hopf point is
  α = 0; its α ≈ −0.0403 is past it, so the unforced car is not at rest but on
  a self-excited cycle of amplitude √(−4α/(3β));
* a supercritical point of the τ = 0.4 chart (ω = 1, printed sign): a little
  past the curve the DDE settles on a cycle whose amplitude is √(−μ/c);
* a subcritical point of the τ = 1.2 chart (ω = 0.3, near the corner where the
  Hopf curve meets the static line): just before the curve the unstable cycle
  √(−μ/c) is the threshold between decay and escape, and just past it nothing
  small is left (the motion escapes over the saddles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from qcar import hopf
from qcar.model import Model, call
from qcar.studies import car

SUPERCRITICAL = (0.4, 1.0)
"""(τ, ω) of the supercritical check (printed sign +1, Section 3's chart)."""

SUBCRITICAL = (1.2, 0.3)
"""(τ, ω) of the subcritical check."""

SUPER_DISTANCES = (0.04, 0.02, 0.01, 0.005, 0.0025)
"""Distances past the curve (along the gradient of Re μ in the gain plane) of the supercritical check."""

SUB_DISTANCES = (0.004, 0.002, 0.001)
"""Distances before the curve of the subcritical check (where the unstable cycle exists)."""

RAYLEIGH_ALPHAS = (-0.004, -0.01, None)
"""α of the no-feedback (Rayleigh) check; None is the paper's car."""


@dataclass(frozen=True)
class HopfValidation:
    """The normal form against simulation (see the module docstring).

    Attributes
    ----------
    rayleigh : tuple of (alpha, predicted, simulated)
    supercritical : dict
        ``tau``, ``omega``, ``b1``, ``b2``, ``c`` and ``rows``: (distance, predicted, simulated) amplitudes.
    subcritical : dict
        ``tau``, ``omega``, ``b1``, ``b2``, ``c``, ``rows``: (distance, predicted, lowest escaping start,
        highest decaying start) for starts on the predicted cycle's shape, and ``past``:
        (distance, start, escape time) for a small start just past the curve.
    """

    rayleigh: tuple
    supercritical: dict
    subcritical: dict


def _unit_gradient(m: Model, omega: float) -> np.ndarray:
    """The unit direction in (b1, b2) along which Re μ grows fastest at the Hopf point."""
    from generated import hopf as gen

    re1, _, re2, _, _, _ = call(gen.crossing_speed, m, omega=omega)
    g = np.array([re1, re2])
    return g / np.linalg.norm(g)


def _threshold(m: Model, omega: float, r: float, t_end: float):
    """Bracket of the start amplitude that separates decay from escape, starts on a cycle of frequency ω."""
    from qcar import dde

    a = r * np.linspace(0.8, 1.2, 41)
    sol = dde.solve(m, a, 0 * a, t_end, history=lambda t: (a * np.cos(omega * t), -a * omega * np.sin(omega * t)),
                    escape_radius=5.0)
    esc = sol.escaped
    first = int(np.argmax(esc)) if esc.any() else a.size
    decays = a[:first]
    return (float(a[first]) if first < a.size else math.nan), (float(decays[-1]) if decays.size else math.nan)


@lru_cache(maxsize=2)
def hopf_validation(full: bool = False) -> HopfValidation:
    """Run the three checks (a few seconds; ``full`` integrates twice as long)."""
    t_end = 6000.0 if full else 3000.0
    ray = []
    for a in RAYLEIGH_ALPHAS:
        m = Model(**car()) if a is None else Model(**{**car(), "alpha": a})
        pred = math.sqrt(-4 * m.alpha / (3 * m.beta))
        amp, _ = hopf.simulated_amplitude(m, [0.5 * pred], t_end, 50.0)
        ray.append((m.alpha, pred, float(amp[0])))

    tau, om = SUPERCRITICAL
    m = hopf.hopf_gains(Model(**car(), tau=tau), om)
    n = _unit_gradient(m, om)
    c = float(hopf.cubic_coefficient(m, om)[0])
    rows = []
    for d in SUPER_DISTANCES:
        r, _ = hopf.born_cycle(m, om, d * n[0], d * n[1])
        amp, _ = hopf.simulated_amplitude(m.replace(b1=m.b1 + d * n[0], b2=m.b2 + d * n[1]), [0.5 * r], t_end, 50.0)
        rows.append((d, r, float(amp[0])))
    sup = {"tau": tau, "omega": om, "b1": m.b1, "b2": m.b2, "c": c, "rows": tuple(rows)}

    tau, om = SUBCRITICAL
    m = hopf.hopf_gains(Model(**car(), tau=tau), om)
    n = _unit_gradient(m, om)
    c = float(hopf.cubic_coefficient(m, om)[0])
    rows = []
    for d in SUB_DISTANCES:
        r, _ = hopf.born_cycle(m, om, -d * n[0], -d * n[1])
        mm = m.replace(b1=m.b1 - d * n[0], b2=m.b2 - d * n[1])
        esc_lo, dec_hi = _threshold(mm, om, r, 2 * t_end)
        rows.append((d, r, esc_lo, dec_hi))
    from qcar import dde

    d = SUB_DISTANCES[1]
    past = m.replace(b1=m.b1 + d * n[0], b2=m.b2 + d * n[1])
    sol = dde.solve(past, 0.01, 0.0, 2 * t_end, escape_radius=5.0)
    sub = {"tau": tau, "omega": om, "b1": m.b1, "b2": m.b2, "c": c, "rows": tuple(rows),
           "past": (d, 0.01, float(sol.escape_time[0]))}
    return HopfValidation(rayleigh=tuple(ray), supercritical=sup, subcritical=sub)
