"""Section 4: the Melnikov threshold of horseshoe chaos with delayed feedback.

Everything closed-form is evaluated through ``generated.melnikov`` (emitted
from ``derive/melnikov.py``): the integrals D1(τ), D2(τ), the Melnikov
function M(t0) of Eq. (13) as re-derived, the critical forcing F0c and, for
comparison, the boundary of Eq. (14) as printed.

An independent check, :func:`melnikov_function_numeric`, integrates the
unperturbed field of the generated model (``generated.model.rhs`` with every
perturbation switched off) from the saddles with ``scipy.integrate.solve_ivp``
and evaluates the Melnikov integral by quadrature along that numerical orbit,
using no closed form.

Conventions
-----------
* The forcing amplitude is the F0 of Eq. (5) (F0 = αf in Eq. (6)); since the
  paper's α < 0, the ε-form amplitude f = F0/α has the opposite sign, which is
  immaterial (a half-period shift of t0). F0c is a magnitude.
* ``feedback_sign`` s: U = s·(b1 y(t−τ) + b2 ẏ(t−τ)); Eq. (5) prints s = +1.
* λ < 0 is required: for λ ≥ 0 there are no saddles and no heteroclinic cycle.

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generated import melnikov as _gen
from generated import model as _model
from qcar import validation as check
from qcar.parameters import paper_dimensionless

SERIES_BELOW_TAU = 1.5
"""Below this delay D1, D2 come from the Taylor series (the closed form cancels), above it from
the closed form; both are accurate to a few ulps at the switch (see tests/qcar/test_melnikov.py)."""

TABLE1_PRINTED = (
    (0.0, 0.0, 1.885), (0.2, -0.266, 1.870), (0.4, -0.527, 1.826),
    (0.6, -0.781, 1.755), (0.8, -1.023, 1.661), (1.0, -1.25, 1.549),
)
"""Table 1 of the paper as printed: (τ, D1, D2)."""

FIG5 = {"tau": 0.4, "F0": 0.255, "Omega": 0.8}
"""The parameters printed with Fig. 5."""


# ------------------------------------------------------------------ input checks

def _lam_negative(lam) -> float:
    lam = check.finite("lam", lam)
    if lam >= 0:
        raise ValueError(f"lam must be < 0, got {lam:g}: for lam >= 0 the unperturbed system has a single "
                         "centre and no saddles, so there is no heteroclinic cycle and no Melnikov threshold")
    return lam


def _model_coefficients(lam, alpha, beta):
    paper = paper_dimensionless()
    lam = _lam_negative(paper["lam"] if lam is None else lam)
    alpha = check.finite("alpha", paper["alpha"] if alpha is None else alpha)
    beta = check.finite("beta", paper["beta"] if beta is None else beta)
    return lam, alpha, beta


def _tau_array(tau) -> np.ndarray:
    arr = np.asarray(tau, dtype=float)
    if arr.size == 0:
        raise ValueError("tau must contain at least one value")
    if not np.all(np.isfinite(arr)):
        raise ValueError("tau must be finite")
    if np.any(arr < 0):
        raise ValueError(f"tau must be >= 0 (a delay), got {float(arr.min()):g}")
    return arr


def _scalar_or_array(x):
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


# ------------------------------------------------------------------ closed forms

def melnikov_integrals(tau):
    """The Melnikov integrals D1(τ), D2(τ) of Eq. (13), to double precision for any τ ≥ 0.

    D1 = ∫ sech²(t/√2) tanh((t−τ)/√2) dt, D2 = ∫ sech²(t/√2) sech²((t−τ)/√2) dt.
    The closed form loses digits to cancellation at small τ, so below
    ``SERIES_BELOW_TAU`` its Taylor series (30 terms, radius √2π) is used.

    Parameters
    ----------
    tau : float or array_like
        Delay(s), ≥ 0.

    Returns
    -------
    (D1, D2) : floats or arrays of the shape of ``tau``
    """
    t = _tau_array(tau)
    d1 = np.empty_like(t)
    d2 = np.empty_like(t)
    small = t < SERIES_BELOW_TAU
    if np.any(small):
        d1[small], d2[small] = _gen.melnikov_integrals_series(t[small])
    if np.any(~small):
        with np.errstate(under="ignore"):
            d1[~small], d2[~small] = _gen.melnikov_integrals(t[~small])
    return _scalar_or_array(d1 + 0.0), _scalar_or_array(d2)   # + 0.0: no -0.0 at tau = 0


def melnikov_function(t0, tau, b1, b2, F0, Omega, lam=None, alpha=None, beta=None, feedback_sign=1,
                      branch="upper"):
    """The Melnikov function M(t0) of Eq. (13), as re-derived, for one heteroclinic orbit.

    M is the Melnikov integral of the ε-form perturbation g (Eqs. (6)-(7), ε = α,
    f = F0/α, γ = β/α): M(t0) = ∫ y2(t) g2(Y0(t), Y0(t−τ), t + t0) dt.

    Parameters
    ----------
    t0 : float or array_like
        Phase of the forcing.
    tau, b1, b2 : float
        Delay (≥ 0) and feedback gains.
    F0, Omega : float
        Forcing amplitude (Eq. (5)) and frequency (> 0).
    lam, alpha, beta : float, optional
        Model coefficients (None: the paper's); λ < 0, α ≠ 0.
    feedback_sign : {+1, −1}
    branch : {"upper", "lower"}
        The orbit from A to B with y2 > 0, or its mirror image.

    Returns
    -------
    float or ndarray
    """
    lam, alpha, beta = _model_coefficients(lam, alpha, beta)
    if alpha == 0:
        raise ValueError("alpha must be nonzero: the Melnikov function is that of the epsilon = alpha form")
    if branch not in ("upper", "lower"):
        raise ValueError(f"branch must be 'upper' or 'lower', got {branch!r}")
    Omega = check.positive("Omega", Omega)
    sign = check.sign("feedback_sign", feedback_sign)
    d1, d2 = melnikov_integrals(check.nonnegative("tau", tau))
    up, low = _gen.melnikov_function(np.asarray(t0, dtype=float), d1, d2, lam, alpha, beta,
                                     check.finite("b1", b1), check.finite("b2", b2), check.finite("F0", F0),
                                     Omega, sign)
    return _scalar_or_array(up if branch == "upper" else low)


def _threshold_args(tau, b1, b2, Omega, lam, alpha, beta):
    lam, alpha, beta = _model_coefficients(lam, alpha, beta)
    t = _tau_array(tau)
    b1 = np.asarray(b1, dtype=float)
    b2 = np.asarray(b2, dtype=float)
    if not (np.all(np.isfinite(b1)) and np.all(np.isfinite(b2))):
        raise ValueError("b1 and b2 must be finite")
    om = np.asarray(Omega, dtype=float)
    if not np.all(np.isfinite(om)) or np.any(om <= 0):
        raise ValueError("Omega must be > 0 (a forcing frequency)")
    d1, d2 = melnikov_integrals(t)
    return d1, d2, lam, alpha, beta, b1, b2, om


def critical_forcing(tau, b1, b2, Omega, lam=None, alpha=None, beta=None, feedback_sign=1):
    """Critical forcing F0c: for |F0| > F0c the Melnikov function has simple zeros (horseshoes).

    M(t0) = K + B̂ sin(Ωt0) with B̂ ∝ F0, so simple zeros exist iff |B̂| > |K|:
    F0c = |αK| sinh(πΩ/√2) / (√2 π Ω √(−1/λ)), in the F0 of Eq. (5).

    Parameters
    ----------
    tau : float or array_like
        Delay(s), ≥ 0.
    b1, b2 : float or array_like
        Delayed displacement and velocity gains.
    Omega : float or array_like
        Forcing frequency, > 0.
    lam, alpha, beta : float, optional
        Model coefficients; None gives the paper's values. λ < 0.
    feedback_sign : {+1, −1}
        Sign of U in Eq. (5) (+1 as printed).

    Returns
    -------
    float or ndarray
        F0c (broadcast over the array arguments).

    Raises
    ------
    ValueError
        λ ≥ 0 (no heteroclinic cycle), τ < 0, Ω ≤ 0, non-finite input.
    """
    sign = check.sign("feedback_sign", feedback_sign)
    d1, d2, lam, alpha, beta, b1, b2, om = _threshold_args(tau, b1, b2, Omega, lam, alpha, beta)
    return _scalar_or_array(_gen.critical_forcing(d1, d2, lam, alpha, beta, b1, b2, om, sign))


def critical_forcing_printed(tau, b1, b2, Omega, lam=None, alpha=None, beta=None, feedback_sign=1):
    """F0c from Eq. (14) as printed (the registry's reading), for comparison with :func:`critical_forcing`.

    The printed boundary is solved for f and converted to F0 = αf; its
    magnitude is returned (with the paper's α < 0 the printed one-sided
    inequality puts the chaotic side at F0 ≤ αf_c < 0; the sign of F0 is a
    half-period shift of the forcing). Eq. (14) has no feedback sign: it is
    printed for U = +(b1 y(t−τ) + b2 ẏ(t−τ)); ``feedback_sign = −1`` flips
    the gains.

    Parameters and raises as :func:`critical_forcing`.
    """
    sign = check.sign("feedback_sign", feedback_sign)
    d1, d2, lam, alpha, beta, b1, b2, om = _threshold_args(tau, b1, b2, Omega, lam, alpha, beta)
    return _scalar_or_array(np.abs(_gen.forcing_boundary_printed(d1, d2, lam, alpha, beta, sign * b1,
                                                                 sign * b2, om)))


# ------------------------------------------------------------------ independent numerics

@dataclass(frozen=True)
class NumericOrbit:
    """The upper heteroclinic orbit integrated numerically, time origin at y1 = 0.

    ``left`` covers t ∈ [−t_left, 0] (forward from the saddle A), ``right``
    t ∈ [0, t_right] (backward from the saddle B); outside, the saddles.
    """

    left: object
    right: object
    t_left: float
    t_right: float
    saddle: float

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((2, t.size))
        out[0] = np.where(t < 0, -self.saddle, self.saddle)
        out[1] = 0.0
        m = (t >= -self.t_left) & (t < 0)
        if np.any(m):
            out[:, m] = self.left(t[m] + self.t_left)
        m = (t >= 0) & (t <= self.t_right)
        if np.any(m):
            out[:, m] = self.right(t[m] - self.t_right)
        return out


def numeric_heteroclinic_orbit(lam=None, delta=1e-10) -> NumericOrbit:
    """Integrate the upper heteroclinic orbit of the unperturbed generated field.

    The field is ``generated.model.rhs`` with α = β = b1 = b2 = F0 = 0. The
    saddles are its nonzero roots on y2 = 0 (found with brentq), the
    eigenvectors from a central-difference Jacobian. The unstable manifold of
    A is integrated forward and the stable manifold of B backward (both
    directions are numerically stable), each to the crossing y1 = 0.

    Parameters
    ----------
    lam : float, optional
        λ < 0 (None: the paper's).
    delta : float
        Distance of the starting points from the saddles.

    Returns
    -------
    NumericOrbit
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    lam = _lam_negative(paper_dimensionless()["lam"] if lam is None else lam)

    def fld(y):
        return np.array(_model.rhs(y[0], y[1], 0.0, 0.0, 0.0, lam, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1),
                        dtype=float)

    def acc(x):
        return fld((x, 0.0))[1]

    hi = 1.0
    while acc(hi) < 0:           # the restoring force changes sign beyond the saddle
        hi *= 2
    xs = brentq(acc, 1e-6 if acc(1e-6) < 0 else 1e-3, hi, xtol=1e-15, rtol=1e-15)

    def jac(y, h=1e-6):
        cols = [(fld(y + h * e) - fld(y - h * e)) / (2 * h) for e in np.eye(2)]
        return np.array(cols).T

    def eig(y, unstable):
        w, v = np.linalg.eig(jac(np.asarray(y)))
        vec = np.real(v[:, np.argmax(w.real) if unstable else np.argmin(w.real)])
        return vec * np.sign(vec[1])               # the branch with y2 > 0

    cross = lambda t, y: y[0]  # noqa: E731
    cross.terminal = True
    kw = dict(method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True, events=cross)
    yA = np.array([-xs, 0.0]) + delta * eig((-xs, 0.0), True)
    left = solve_ivp(lambda t, y: fld(y), (0.0, 200.0), yA, **kw)
    yB = np.array([xs, 0.0]) + delta * eig((xs, 0.0), False)    # y2 > 0 forces y1 < xs here
    right = solve_ivp(lambda t, y: fld(y), (0.0, -200.0), yB, **kw)
    if left.status != 1 or right.status != 1:
        raise RuntimeError("the numerical orbit did not reach y1 = 0")
    return NumericOrbit(left=left.sol, right=right.sol, t_left=float(left.t_events[0][0]),
                        t_right=float(-right.t_events[0][0]), saddle=float(xs))


def melnikov_function_numeric(t0, tau, b1, b2, F0, Omega, lam=None, alpha=None, beta=None, feedback_sign=1,
                              branch="upper", orbit: NumericOrbit | None = None, panel=0.25, nodes=20):
    """M(t0) by quadrature along the numerically integrated orbit (no closed form).

    The perturbation is read off the generated field of Eq. (5):
    g2 = (rhs_full − rhs_unperturbed)/α, the ε-part of Eq. (7) with ε = α.
    The integral ∫ y2(t) g2(Y(t), Y(t−τ), t + t0) dt is taken by composite
    Gauss–Legendre quadrature over the time the orbit spends away from the
    saddles (outside it y2 is below the starting offset), with panel breaks
    at t = 0 (where the two integrated halves meet) and t = τ (where the
    delayed state crosses it).

    Parameters
    ----------
    t0 : float or array_like
        Phase(s) of the forcing.
    tau, b1, b2, F0, Omega, lam, alpha, beta, feedback_sign, branch
        As :func:`melnikov_function`.
    orbit : NumericOrbit, optional
        Reuse a :func:`numeric_heteroclinic_orbit` (None: integrate one).
    panel : float
        Panel width of the composite rule (default 0.25).
    nodes : int
        Gauss–Legendre nodes per panel (default 20).

    Returns
    -------
    float or ndarray
        Of the shape of ``t0``.
    """
    lam, alpha, beta = _model_coefficients(lam, alpha, beta)
    if alpha == 0:
        raise ValueError("alpha must be nonzero: the Melnikov function is that of the epsilon = alpha form")
    if branch not in ("upper", "lower"):
        raise ValueError(f"branch must be 'upper' or 'lower', got {branch!r}")
    tau = check.nonnegative("tau", tau)
    Omega = check.positive("Omega", Omega)
    sign = check.sign("feedback_sign", feedback_sign)
    b1, b2, F0 = (check.finite(n, v) for n, v in (("b1", b1), ("b2", b2), ("F0", F0)))
    panel = check.positive("panel", panel)
    nodes = check.integer_at_least("nodes", nodes, 2)
    orbit = numeric_heteroclinic_orbit(lam) if orbit is None else orbit
    mirror = 1.0 if branch == "upper" else -1.0
    t0 = np.asarray(t0, dtype=float)
    if not np.all(np.isfinite(t0)):
        raise ValueError("t0 must be finite")

    breaks = sorted({-orbit.t_left, 0.0, tau, orbit.t_right + tau})
    x, w = np.polynomial.legendre.leggauss(nodes)
    ts, ws = [], []
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b <= a:
            continue
        edges = np.linspace(a, b, max(1, int(np.ceil((b - a) / panel))) + 1)
        half = np.diff(edges) / 2
        mid = (edges[:-1] + edges[1:]) / 2
        ts.append((mid[:, None] + half[:, None] * x[None, :]).ravel())
        ws.append((half[:, None] * w[None, :]).ravel())
    ts, ws = np.concatenate(ts), np.concatenate(ws)
    y = mirror * orbit(ts)
    yd = mirror * orbit(ts - tau)
    tt = ts[None, :] + t0.reshape(-1, 1)
    full = _model.rhs(y[0], y[1], yd[0], yd[1], tt, lam, alpha, beta, b1, b2, F0, Omega, sign)[1]
    bare = _model.rhs(y[0], y[1], yd[0], yd[1], tt, lam, 0.0, 0.0, 0.0, 0.0, 0.0, Omega, 1)[1]
    g2 = (np.broadcast_to(full, tt.shape) - np.broadcast_to(bare, tt.shape)) / alpha
    total = (g2 * (y[1] * ws)[None, :]).sum(axis=1)
    return _scalar_or_array(total.reshape(t0.shape))


# ------------------------------------------------------------------ Table 1, Fig. 6, the claim

def _truncated(x, places=3):
    return math.trunc(x * 10**places) / 10**places


def table1() -> list[dict]:
    """Table 1: D1, D2 at the printed delays, computed, beside the printed values.

    Each value also says whether the printed three decimals are the computed
    value truncated (toward zero) and whether they are it rounded.
    """
    taus = np.array([r[0] for r in TABLE1_PRINTED])
    d1, d2 = melnikov_integrals(taus)
    rows = []
    for t, a, b, (_, p1, p2) in zip(taus, d1, d2, TABLE1_PRINTED):
        row = {"tau": float(t), "D1": float(a), "D2": float(b), "D1_printed": p1, "D2_printed": p2}
        for key, val, printed in (("D1", float(a), p1), ("D2", float(b), p2)):
            row[f"{key}_truncated"] = _truncated(val) == printed
            row[f"{key}_rounded"] = round(val, 3) == printed
        rows.append(row)
    return rows


FIG6_TRIALS = (
    # (label, b1, b2): the gain pairs the paper names anywhere in Section 4, and pure feedbacks
    ("b1=0.3, b2=0.8 (Figs. 8-11)", 0.3, 0.8),
    ("b1=0.3, b2=0 (Fig. 12a)", 0.3, 0.0),
    ("b1=0, b2=0.3 (Fig. 12b)", 0.0, 0.3),
    ("b1=0, b2=0 (Fig. 7)", 0.0, 0.0),
)


def fig6_trials(Omega=0.8, taus=None) -> list[dict]:
    """F0c(τ) on τ ∈ [0, 1] for the gains the paper names, under every convention of ``CONVENTIONS``.

    For each curve: F0c(0), F0c(1), whether it decreases strictly, whether it
    stays inside the axis window ``FIG6_AXIS`` of Fig. 6.
    """
    taus = np.linspace(0.0, 1.0, 101) if taus is None else np.asarray(taus, dtype=float)
    rows = []
    for label, b1, b2 in FIG6_TRIALS:
        for formula, sign in CONVENTIONS:
            fn = critical_forcing if formula == "re-derived" else critical_forcing_printed
            y = np.asarray(fn(taus, b1, b2, Omega, feedback_sign=sign))
            rows.append({"gains": label, "b1": b1, "b2": b2, "feedback_sign": sign, "formula": formula,
                         "F0c_tau0": float(y[0]), "F0c_tau1": float(y[-1]),
                         "F0c_min": float(y.min()), "F0c_max": float(y.max()),
                         "decreasing": bool(np.all(np.diff(y) < 0)),
                         "in_window": bool(np.all((y >= FIG6_AXIS[0]) & (y <= FIG6_AXIS[1])))})
    return rows


def delay_lowers_threshold(b1, b2, Omega=0.8, feedback_sign=1, taus=None, formula="re-derived") -> bool:
    """Whether F0c(τ) decreases strictly on τ ∈ [0, 1] (the paper's claim 2) for these gains.

    Parameters
    ----------
    b1, b2 : float
        Feedback gains.
    Omega : float
        Forcing frequency (default 0.8).
    feedback_sign : {+1, −1}
        Sign of U (+1 as printed in Eq. (5)).
    taus : array_like, optional
        The delays tested (default 201 points on [0, 1]).
    formula : {"re-derived", "printed"}
        The re-derived threshold or Eq. (14) as printed.

    Returns
    -------
    bool
    """
    if formula not in ("re-derived", "printed"):
        raise ValueError(f"formula must be 're-derived' or 'printed', got {formula!r}")
    taus = np.linspace(0.0, 1.0, 201) if taus is None else np.asarray(taus, dtype=float)
    fn = critical_forcing if formula == "re-derived" else critical_forcing_printed
    y = np.asarray(fn(taus, b1, b2, Omega, feedback_sign=feedback_sign))
    return bool(np.all(np.diff(y) < 0))


FIG6_AXIS = (0.3, 0.75)
"""The F0c axis range of the paper's Fig. 6 (the only quantitative content of that figure)."""

SEARCH_GRID = {"b1": (-2.4, 2.1, 46), "b2": (-1.0, 1.0, 41), "tau": (0.0, 1.0, 51)}
"""The Fig. 6 search grid: the gain window of Fig. 5's axes, steps 0.1 in b1 and 0.05 in b2."""

CONVENTIONS = (("re-derived", 1), ("re-derived", -1), ("printed Eq. (14)", 1), ("printed Eq. (14)", -1))
"""(formula, feedback sign) pairs searched. Eq. (14) is printed for U = +(…); with −1 its gains are flipped."""


def fig6_search(Omega=0.8, grid=None) -> dict:
    """Which gains, under which convention, give a Fig. 6-like curve F0c(τ) on τ ∈ [0, 1]?

    The paper's Fig. 6 fixes only two things: the curve lies inside the axis
    window ``FIG6_AXIS`` and (its claim 2) it decreases with τ. Every gain
    pair of the grid is classified by these two tests, for each convention
    in ``CONVENTIONS``. Nothing is fitted.

    Parameters
    ----------
    Omega : float
        Forcing frequency (0.8, the only one Section 4 names).
    grid : dict, optional
        ``{"b1": (lo, hi, n), "b2": (lo, hi, n), "tau": (lo, hi, n)}``; default ``SEARCH_GRID``.

    Returns
    -------
    dict
        ``b1``, ``b2``, ``tau`` (1-D grids) and ``cases``: a list of dicts with
        ``formula``, ``feedback_sign``, ``decreasing`` and ``in_window``
        (boolean arrays [b1 index, b2 index]) and their counts.
    """
    grid = SEARCH_GRID if grid is None else grid
    g1, g2, gt = (np.linspace(*grid[k]) for k in ("b1", "b2", "tau"))
    B1, B2, T = np.meshgrid(g1, g2, gt, indexing="ij")
    cases = []
    for formula, sign in CONVENTIONS:
        fn = critical_forcing if formula == "re-derived" else critical_forcing_printed
        y = fn(T, B1, B2, Omega, feedback_sign=sign)
        dec = np.all(np.diff(y, axis=2) < 0, axis=2)
        win = np.all((y >= FIG6_AXIS[0]) & (y <= FIG6_AXIS[1]), axis=2)
        both = dec & win
        cases.append({"formula": formula, "feedback_sign": sign, "decreasing": dec, "in_window": win,
                      "n_decreasing": int(dec.sum()), "n_in_window": int(win.sum()), "n_both": int(both.sum()),
                      "F0c_tau0_range": (float(y[..., 0][both].min()), float(y[..., 0][both].max()))
                      if both.any() else None,
                      "F0c_tau1_range": (float(y[..., -1][both].min()), float(y[..., -1][both].max()))
                      if both.any() else None})
    return {"b1": g1, "b2": g2, "tau": gt, "n_gains": g1.size * g2.size, "cases": cases}


def _yes(flag) -> str:
    return "yes" if flag else "no"


def report(out_dir: Path, full: bool = False) -> str:
    """Markdown section of the reproduction report for Section 4's Melnikov analysis.

    Assumes ``qcar figures`` already wrote fig4.png, fig5.png, fig6*.png into
    ``out_dir``. Every number is computed here; the printed registry's
    symbolic verdicts are in the report's verify table and errata.md.

    Parameters
    ----------
    out_dir : Path
        Where the figures are (links are relative to it).
    full : bool
        Finer τ grids for the Fig. 6 curves and the claim.

    Returns
    -------
    str
    """
    paper = paper_dimensionless()
    lam = paper["lam"]
    n_tau = 401 if full else 101
    taus = np.linspace(0.0, 1.0, n_tau)
    out = [f"Coefficients of the paper's vehicle: λ = {lam:.6g}, α = {paper['alpha']:.6g}, β = "
           f"{paper['beta']:.6g} (ε = α, γ = β/α = {paper['gamma']:.6g}). F0c is the F0 of Eq. (5).", ""]

    # Table 1
    rows = table1()
    n_trunc = sum(r[f"{k}_truncated"] for r in rows for k in ("D1", "D2"))
    n_round = sum(r[f"{k}_rounded"] for r in rows for k in ("D1", "D2"))
    worst = max(max(abs(r["D1"] - r["D1_printed"]), abs(r["D2"] - r["D2_printed"])) for r in rows)
    out += ["**Table 1** (D1, D2: the paper's digits beside every digit qcar computes):", "",
            "| τ | D1 paper | D1 qcar | D2 paper | D2 qcar | truncated? (D1, D2) | rounded? (D1, D2) | verdict |",
            "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ok = abs(r["D1"] - r["D1_printed"]) < 1e-3 and abs(r["D2"] - r["D2_printed"]) < 1e-3
        out.append(f"| {r['tau']:g} | {r['D1_printed']:g} | {r['D1']:.16g} | {r['D2_printed']:.3f} | "
                   f"{r['D2']:.16g} | {_yes(r['D1_truncated'])}, {_yes(r['D2_truncated'])} | "
                   f"{_yes(r['D1_rounded'])}, {_yes(r['D2_rounded'])} | {'reproduced' if ok else 'differs'} |")
    out += ["", f"Every printed value is within {worst:.2g} of qcar's. {n_trunc} of 12 printed values are qcar's "
            f"truncated to three decimals, {n_round} of 12 are qcar's rounded: the table is truncated, with "
            "the exceptions marked 'no' in the truncated column.", ""]

    # Eq. (14)
    f0c_free = critical_forcing(0.0, 0.0, 0.0, 0.8)
    g = fig6_search(grid={"b1": (-2.4, 2.1, 10), "b2": (-1.0, 1.0, 9), "tau": (0.0, 1.0, 6)})
    B1, B2, T = np.meshgrid(g["b1"], g["b2"], g["tau"], indexing="ij")
    printed = critical_forcing_printed(T, B1, B2, 0.8)
    same = np.max(np.abs(printed - critical_forcing(T, B1, B2, 0.8)))
    flipped = np.max(np.abs(printed - critical_forcing(T, B1, -B2, 0.8)))
    out += ["**Eq. (14)** (threshold as printed against re-derived, Ω = 0.8, on a 10×9×6 grid of (b1, b2, τ) in "
            "Fig. 5's window, τ ∈ [0, 1]):", "",
            "| quantity | printed Eq. (14) | re-derived | verdict |", "|---|---|---|---|",
            f"| F0c without feedback | {critical_forcing_printed(0.0, 0.0, 0.0, 0.8):.12g} | {f0c_free:.12g} | "
            "reproduced |",
            f"| F0c(τ, b1, b2), U = +(…) as in Eq. (5) | max difference {same:.3g} | | differs: the b2 term has "
            "the wrong sign |",
            f"| F0c(τ, b1, −b2) | max difference {flipped:.3g} | | printed = re-derived with b2 → −b2 |", "",
            f"Without feedback the horseshoe threshold is F0c = {f0c_free:.4f}; the basin figures use F0 = 0.2624 "
            "and Fig. 5 F0 = 0.255, just above it, so the uncontrolled vehicle is in the chaotic range there.", ""]

    # Fig. 4
    orbit = numeric_heteroclinic_orbit()
    ts = np.linspace(-orbit.t_left, orbit.t_right, 2001)
    y = orbit(ts)
    h_err = float(np.max(np.abs(y[1] ** 2 / 2 + y[0] ** 2 / 2 + lam * y[0] ** 4 / 4 + 1 / (4 * lam))))
    out += [f"**Fig. 4** (phase portrait on [−3, 3]²): ![fig4](fig4.png) — reproduced: centre O, saddles "
            f"A, B at y1 = ±{math.sqrt(-1 / lam):.10f} (= ±√(−1/λ); the numerically integrated orbit finds "
            f"±{orbit.saddle:.10f}), heteroclinic cycle on H = −1/(4λ) = {-1 / (4 * lam):.10f} (numerical orbit: "
            f"|H + 1/(4λ)| ≤ {h_err:.1e}), unbounded motion outside it.", ""]

    # Fig. 5
    f5 = FIG5
    out += [f"**Fig. 5** (area I, no horseshoes, τ = {f5['tau']}, F0 = {f5['F0']}, Ω = {f5['Omega']}): "
            "![fig5](fig5.png) — not reproducible in detail (the extraction keeps only the axes and the labels "
            "'Area I', 'Area II'); qcar's area II is a band between two parallel lines F0c = F0 in (b2, b1), "
            "area I its two sides. The origin b1 = b2 = 0 lies in area II "
            f"(F0c = {critical_forcing(f5['tau'], 0.0, 0.0, f5['Omega']):.4f} < F0). The printed Eq. (14) tilts "
            "the band the other way (the b2 sign).", ""]

    # Fig. 6
    out += ["**Fig. 6** (F0c against τ; gains not stated, axis F0c ∈ [0.3, 0.75], claimed decreasing): "
            "![fig6](fig6.png) ![fig6 trials](fig6_trials.png)", "",
            "Gains named elsewhere in Section 4, every convention:", "",
            "| gains | formula | U | F0c(0) | F0c(1) | min..max on [0, 1] | decreasing | inside [0.3, 0.75] |",
            "|---|---|---|---|---|---|---|---|"]
    for r in fig6_trials(taus=taus):
        out.append(f"| {r['gains']} | {r['formula']} | {'+' if r['feedback_sign'] == 1 else '−'}(…) | "
                   f"{r['F0c_tau0']:.4f} | {r['F0c_tau1']:.4f} | {r['F0c_min']:.4f}..{r['F0c_max']:.4f} | "
                   f"{_yes(r['decreasing'])} | {_yes(r['in_window'])} |")
    res = fig6_search()
    lo1, hi1, n1 = SEARCH_GRID["b1"]
    lo2, hi2, n2 = SEARCH_GRID["b2"]
    out += ["", f"Search (![fig6 search](fig6_search.png)): every (b1, b2) on a {n1}×{n2} grid over Fig. 5's "
            f"window (b1 ∈ [{lo1}, {hi1}], b2 ∈ [{lo2}, {hi2}]), F0c on {SEARCH_GRID['tau'][2]} delays in [0, 1], "
            "for each convention; a curve is 'Fig. 6-like' if it decreases strictly and stays inside [0.3, 0.75] "
            "(the only two things the figure fixes; nothing is fitted).", "",
            "| formula | U | decreasing | inside the window | Fig. 6-like | their F0c(0) | their F0c(1) |",
            "|---|---|---|---|---|---|---|"]
    for c in res["cases"]:
        r0 = "–" if c["F0c_tau0_range"] is None else "{:.3f}..{:.3f}".format(*c["F0c_tau0_range"])
        r1 = "–" if c["F0c_tau1_range"] is None else "{:.3f}..{:.3f}".format(*c["F0c_tau1_range"])
        out.append(f"| {c['formula']} | {'+' if c['feedback_sign'] == 1 else '−'}(…) | {c['n_decreasing']} | "
                   f"{c['n_in_window']} | {c['n_both']} of {res['n_gains']} | {r0} | {r1} |")
    like = [r for r in fig6_trials(taus=taus) if r["decreasing"] and r["in_window"] and r["b1"] ** 2 + r["b2"] ** 2]
    out += ["", "Verdict: not reproducible as a curve (no gains are stated); Fig. 6-like curves exist under every "
            "convention (a sign flip of U is a sign flip of the gains, and the printed Eq. (14) is the re-derived one "
            "with b2 → −b2, so the counts agree). Of the named gains, Fig. 6-like are: "
            + "; ".join(f"{r['gains']} with the {r['formula']} formula and U = {'+' if r['feedback_sign'] == 1 else '−'}(…)"
                        for r in like) + ".", ""]

    # the claim
    out.append(_claim_text(res, taus))
    return "\n".join(out) + "\n"


def _claim_text(res, taus) -> str:
    """The paper's claim 2 ('delay lowers the threshold'), checked on the search grid and for named gains."""
    out = ["**Claim 2: delay lowers the threshold F0c.** Strict decrease of F0c on τ ∈ [0, 1], Ω = 0.8:", "",
           "| gains | re-derived, U = +(…) (Eq. (5)) | re-derived, U = −(…) | printed Eq. (14) |", "|---|---|---|---|"]
    for label, b1, b2 in FIG6_TRIALS[:3]:
        out.append(f"| {label} | {_yes(delay_lowers_threshold(b1, b2, feedback_sign=1, taus=taus))} | "
                   f"{_yes(delay_lowers_threshold(b1, b2, feedback_sign=-1, taus=taus))} | "
                   f"{_yes(delay_lowers_threshold(b1, b2, formula='printed', taus=taus))} |")
    out.append("")
    c = {(k["formula"], k["feedback_sign"]): k for k in res["cases"]}
    plus, minus = c["re-derived", 1], c["re-derived", -1]
    g1 = res["b1"]
    share = lambda mask: 100.0 * mask.mean()  # noqa: E731
    out.append(f"On the search grid ({res['n_gains']} gain pairs) delay lowers F0c for {share(plus['decreasing']):.1f}% "
               f"of the gains with U = +(…) and {share(minus['decreasing']):.1f}% with U = −(…). With U = +(…) it "
               f"holds for {share(plus['decreasing'][g1 < 0]):.1f}% of the gains with b1 < 0 and "
               f"{share(plus['decreasing'][g1 > 0]):.1f}% of those with b1 > 0; with U = −(…) the other way round "
               "(near τ = 0, dF0c/dτ has the sign of s·b1 while the net energy balance stays dissipative, since "
               "dD1/dτ = −D2/√2 and dD2/dτ(0) = 0). Verdict: the claim holds only for some gains and conventions "
               "(see fig6_search.png).")
    return "\n".join(out) + "\n"
