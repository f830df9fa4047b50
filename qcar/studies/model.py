"""Section 2 studied: the MR damper's hysteresis loop of Fig. 2.

The paper gives only "Ω = 0.8" for Fig. 2.  qcar drives the damper with a
harmonic relative motion y = Y sin(Ω0 T) at Ω0 = 0.8 ω (ω = √(k1/M)) and the
paper's k2, C1, C2, for a few amplitudes Y (qcar's choice), and evaluates the
generated damper force Fh(y, ẏ) of Eq. (1).
"""

from __future__ import annotations

import numpy as np

from generated import model as _gen
from qcar.conventions import PAPER_PHYSICAL, SECTION4_OMEGA
from qcar.model import dimensionless

AMPLITUDES_M = (0.02, 0.04, 0.06)
"""Relative-motion amplitudes Y of Fig. 2, m (the paper states none)."""


def hysteresis_loop(amplitude, omega_ratio=SECTION4_OMEGA, n=721, physical=None):
    """Relative displacement and damper force over one period of y = Y sin(Ω0 T).

    Parameters
    ----------
    amplitude : float
        Y, m.
    omega_ratio : float, default 0.8
        Ω = Ω0/ω.
    n : int
        Samples over one period.
    physical : dict, optional
        M, k1, k2, C1, C2 (default: the paper's).

    Returns
    -------
    (y, Fh) : arrays, m and N.
    """
    from qcar.studies import physical as car_physical

    phys = dict((car_physical() or PAPER_PHYSICAL) if physical is None else physical)
    omega = dimensionless(**phys)["omega"]
    w0 = omega_ratio * omega
    T = np.linspace(0.0, 2 * np.pi / w0, n)
    y = amplitude * np.sin(w0 * T)
    ydot = amplitude * w0 * np.cos(w0 * T)
    return y, _gen.damper_force(y, ydot, phys["k2"], phys["C1"], phys["C2"])


def loop_summary(amplitudes=AMPLITUDES_M, physical=None) -> dict:
    """The loops of :func:`hysteresis_loop` at ``amplitudes``: ``peak`` (the largest |Fh| over them, N) and
    ``areas`` (the area each encloses in the (y, Fh) plane, J, by the trapezoidal rule over one period).

    A loop encloses area when the damper force is not a function of y alone (C1, C2 ≠ 0). ``physical``: as
    :func:`hysteresis_loop`'s (default the paper's car, or the one in use).
    """
    loops = [hysteresis_loop(a, physical=physical) for a in amplitudes]
    peak = max(float(abs(f).max()) for _, f in loops)
    areas = [abs(float(sum((y[1:] - y[:-1]) * (f[1:] + f[:-1]) / 2))) for y, f in loops]
    return {"peak": peak, "areas": areas}


def verdict_summary(verdicts: list[dict]) -> dict:
    """Over rows of the printed-equation verdicts: ``total``, ``matching`` (how many match their
    re-derivation) and ``differ`` (the ids of those that differ)."""
    differ = [v["id"] for v in verdicts if v["status"] == "differs"]
    return {"total": len(verdicts), "matching": len(verdicts) - len(differ), "differ": differ}
