"""The number of roots of Eq. (9) in the right half-plane, by the argument principle on the imaginary axis.

Independent of the spectral roots (``qcar.stability.roots``) and of the D-subdivision curves
(``qcar.stability.charts``): the three are checked against each other.
"""

from __future__ import annotations

import math

import numpy as np

from qcar import validation as check
from qcar.model import Model, as_model
from qcar.stability.characteristic import _linear_part, _p

def _tail_frequency(b1, b2, stiffness=1.0):
    """An s beyond which Re p(i s) < 0 for every s: s² − |b2| s − (|k_y| + |b1|) > 0.

    Re p(i s) = k_y − s² − s_fb Re((b1 + i s b2) e^{−i s τ}) ≤ |k_y| + |b1| + s |b2| − s² (k_y = 1 in Eq. (9))."""
    a1, a2 = np.abs(b1), np.abs(b2)
    return 0.5 * (a2 + np.sqrt(a2**2 + 4.0 * (abs(stiffness) + a1))) + 0.5


def count_step(tau: float) -> float:
    """The argument principle's default frequency step: min(0.01, 0.05/τ) (0.01 without delay)."""
    return min(0.01, 0.05 / tau) if tau > 0 else 0.01


def count_samples(model, b1, b2, step=None) -> float:
    """How many frequency samples :func:`unstable_root_count` takes for the gains ``b1``, ``b2`` (its cost)."""
    S = float(np.max(_tail_frequency(np.abs(np.asarray(b1)), np.abs(np.asarray(b2)), _linear_part(model)[0])))
    return math.ceil(S / (count_step(model.tau) if step is None else step))


def unstable_root_count(model: Model, b1=None, b2=None, step=None):
    """Number of roots of Eq. (9) with Re μ > 0, by the argument principle (vectorised over gains).

    For p(μ) = μ² + … − s_fb(b1 + b2 μ)e^{−μτ} (retarded, real coefficients; Eq. (9), or a declared
    model's own p, whose linearisation is y'' + c_v y' + k_y y = s_fb(b1 y(t−τ) + b2 y'(t−τ))) the
    contour made of the imaginary axis and a large right half-circle gives
    Z = 1 − Δ_{s=0}^{∞} arg p(i s) / π.  The argument is followed on s ∈ [0, S]
    with steps of at most ``step``; for s ≥ S, Re p(i s) < 0, so the rest of the
    change (to arg = π, the sign of −s²) is closed exactly.

    Parameters
    ----------
    model : Model
        Delay, damping α and feedback sign (and the gains, unless given here).
    b1, b2 : float or ndarray, optional
        Gains to count at (broadcast together); default the model's.
    step : float, optional
        Largest frequency step; default min(0.01, 0.05/τ).

    Returns
    -------
    ndarray of int
        The count for each gain pair (a root on the imaginary axis is not
        resolved: such points lie on a D-subdivision curve).
    """
    model = as_model(model, declared=True)
    b1a = check.finite_array("b1", model.b1 if b1 is None else b1)
    b2a = check.finite_array("b2", model.b2 if b2 is None else b2)
    tau = model.tau
    b1a, b2a = np.broadcast_arrays(b1a, b2a)
    shape = b1a.shape
    x1, x2 = b1a.ravel(), b2a.ravel()
    step = count_step(tau) if step is None else check.positive("step", step)
    S = float(np.max(_tail_frequency(x1, x2, _linear_part(model)[0])))
    n = int(np.ceil(S / step))
    svals = np.linspace(0.0, S, n + 1)
    total = np.zeros(x1.shape)
    prev = _p(0j + 0 * x1, model, b1=x1, b2=x2)
    chunk = max(1, 2_000_000 // max(1, x1.size))
    for k in range(1, n + 1, chunk):
        sv = svals[k:k + chunk]
        vals = _p(1j * sv[:, None], model, b1=x1[None, :], b2=x2[None, :])
        # arg(p_k / p_{k-1}) as arg(p_k · conj p_{k-1}): no division, and p = 0 exactly (a point on a
        # curve) gives 0 rather than NaN
        total += np.angle(vals[0] * prev.conj())
        if len(sv) > 1:
            total += np.angle(vals[1:] * vals[:-1].conj()).sum(axis=0)
        prev = vals[-1]
    total += -np.angle(-prev)
    z = 1.0 - total / np.pi
    return np.rint(z).astype(int).reshape(shape)
