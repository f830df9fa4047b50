"""The Melnikov threshold against the safe basins: the paper's own validation of Section 4.

The paper derives a critical forcing F0c (Eq. (14)) above which the stable and
unstable manifolds of the saddles intersect transversally, and says "the
accuracy of the method is obtained from the fractal basin boundaries". This
module sweeps the forcing amplitude F0 at fixed gains and delay, measures the
safe basin at each F0 (``qcar.basins``) and puts the forcing at which

* the safe fraction starts to fall: the first F0 at which it is more than
  ``EROSION_DROP`` (5 %, relative) below the unforced basin's, and
* the basin boundary turns fractal: the first F0 at which the lower end of the
  95 % interval of 2 − α (MGOY uncertainty exponent α, the dimension of the
  boundary measured without box counting) exceeds 1 + ``FRACTAL_MARGIN``
  (a smooth boundary gives 1; the margin absorbs the finite-grid bias),

beside F0c, re-derived (``qcar.melnikov.critical_forcing``) and as printed
(``qcar.melnikov.critical_forcing_printed``), at the same parameters and under
the same sign of U.

The Melnikov criterion is first order in the perturbation (damping, feedback
and forcing all small), while the paper's forcing and gains are not small, and a
transversal intersection is necessary for fractal boundaries but erosion of a
basin over a finite run is not the same event; a gap between F0c and the
numerical onsets is expected and is reported, not tuned away.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from qcar import basins, melnikov
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model, as_model

__all__ = ["EROSION_DROP", "FRACTAL_MARGIN", "MelnikovBasinSweep", "melnikov_vs_basins", "first_crossing"]

EROSION_DROP = 0.05
"""Relative fall of the safe fraction below the unforced one that counts as erosion."""

FRACTAL_MARGIN = 0.1
"""2 − α must exceed 1 + FRACTAL_MARGIN (lower 95 % bound) for the boundary to count as fractal."""


@dataclass(frozen=True)
class MelnikovBasinSweep:
    """Safe-basin measures along F0 beside the Melnikov threshold.

    Attributes
    ----------
    b1, b2, tau, Omega : float
        Gains, delay and forcing frequency (fixed along the sweep).
    feedback_sign : int
        Sign of U used for both the basins and F0c.
    F0 : ndarray
        Forcing amplitudes swept (increasing).
    safe_fraction, dimension_safe_set, dimension_boundary, uncertainty_dimension : ndarray
        At each F0 (nan where the safe set is empty or has no boundary).
    dimension_boundary_ci, uncertainty_dimension_ci : ndarray, shape (n, 2)
        95 % intervals of the log-log fits.
    unforced_safe_fraction : float
        Safe fraction at F0 = 0 (the reference for erosion).
    F0c, F0c_printed : float
        Melnikov threshold, re-derived and from Eq. (14) as printed.
    erosion_onset, fractal_onset : float
        First F0 of the sweep meeting the erosion / fractal criterion (nan if none).
    grid, periods, window
        The basin choices.
    """

    b1: float
    b2: float
    tau: float
    Omega: float
    feedback_sign: int
    F0: np.ndarray
    safe_fraction: np.ndarray
    dimension_safe_set: np.ndarray
    dimension_boundary: np.ndarray
    dimension_boundary_ci: np.ndarray
    uncertainty_dimension: np.ndarray
    uncertainty_dimension_ci: np.ndarray
    unforced_safe_fraction: float
    F0c: float
    F0c_printed: float
    erosion_onset: float
    fractal_onset: float
    grid: int
    periods: float
    window: tuple


def first_crossing(x, flags) -> float:
    """The first x at which ``flags`` is true (x increasing); nan if it never is."""
    x = np.asarray(x, dtype=float)
    flags = np.asarray(flags, dtype=bool)
    if x.shape != flags.shape:
        raise InputError(f"x and flags must have the same shape, got {x.shape} and {flags.shape}")
    hit = np.flatnonzero(flags)
    return float(x[hit[0]]) if hit.size else math.nan


def _forcings(F0_values):
    f = check.finite_array("F0_values", F0_values)
    if f.ndim != 1 or f.size < 2:
        raise InputError("F0_values must be a 1-D array of at least 2 forcing amplitudes")
    if np.any(f < 0) or np.any(np.diff(f) <= 0):
        raise InputError("F0_values must be nonnegative and strictly increasing")
    return f


def melnikov_vs_basins(model: Model, F0_values, grid=64, periods=basins.DEFAULT_PERIODS,
                       window=basins.DEFAULT_WINDOW, progress=False, step=None) -> MelnikovBasinSweep:
    """Sweep F0 at fixed gains and delay: safe fraction and boundary dimension against the Melnikov F0c.

    Parameters
    ----------
    model : Model
        λ < 0, α, β, gains, delay, Ω and the sign of U, used for the basins and
        for F0c alike (``model.F0`` is replaced by each value swept).
    F0_values : array_like
        Forcing amplitudes, nonnegative, strictly increasing, at least 2.
    grid, periods, window
        As in :func:`qcar.basins.safe_basin` (constant history, default escape radius).
    progress : bool
        One line per F0 on stderr.
    step : float, optional
        Integration step (default ``qcar.dde.DEFAULT_STEP``).

    Returns
    -------
    MelnikovBasinSweep
    """
    model = as_model(model)
    f = _forcings(F0_values)
    params = [model.replace(F0=float(x)) for x in f]
    F0c = float(melnikov.critical_forcing(model))
    F0c_printed = float(melnikov.critical_forcing_printed(model))
    b1, b2, tau, Omega, sign = model.b1, model.b2, model.tau, model.Omega, model.feedback_sign

    def one(p):
        res = basins.safe_basin(p, grid=grid, window=window, periods=periods, step=step)
        return basins.basin_measures(res.safe, res.window)

    ref = one(params[0]) if f[0] == 0 else one(model.unforced())
    rows = []
    for k, p in enumerate(params):
        m = ref if (k == 0 and f[0] == 0) else one(p)
        rows.append(m)
        if progress:
            print(f"F0 = {p.F0:g}: safe fraction {m['safe_fraction']:.3f}, 2 - alpha "
                  f"{m['uncertainty_exponent']['dimension']:.3f}", file=sys.stderr)
    safe = np.array([m["safe_fraction"] for m in rows])
    dset = np.array([m["dimension_safe_set"]["value"] for m in rows])
    dbd = np.array([m["dimension_boundary"]["value"] for m in rows])
    dbd_ci = np.array([m["dimension_boundary"]["ci"] for m in rows], dtype=float)
    due = np.array([m["uncertainty_exponent"]["dimension"] for m in rows])
    due_ci = np.array([m["uncertainty_exponent"]["dimension_ci"] for m in rows], dtype=float)
    ref_safe = ref["safe_fraction"]
    eroded = safe < (1.0 - EROSION_DROP) * ref_safe
    with np.errstate(invalid="ignore"):
        fractal = due_ci[:, 0] > 1.0 + FRACTAL_MARGIN
    return MelnikovBasinSweep(b1=float(b1), b2=float(b2), tau=float(tau), Omega=float(Omega), feedback_sign=sign,
                              F0=f, safe_fraction=safe, dimension_safe_set=dset, dimension_boundary=dbd,
                              dimension_boundary_ci=dbd_ci, uncertainty_dimension=due, uncertainty_dimension_ci=due_ci,
                              unforced_safe_fraction=float(ref_safe), F0c=F0c, F0c_printed=F0c_printed,
                              erosion_onset=first_crossing(f, eroded), fractal_onset=first_crossing(f, fractal),
                              grid=int(grid), periods=float(periods), window=tuple(window))
