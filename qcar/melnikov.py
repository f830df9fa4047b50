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
                              branch="upper", orbit: NumericOrbit | None = None):
    """M(t0) by quadrature along the numerically integrated orbit (no closed form).

    The perturbation is read off the generated field of Eq. (5):
    g2 = (rhs_full − rhs_unperturbed)/α, the ε-part of Eq. (7) with ε = α.

    Parameters
    ----------
    As :func:`melnikov_function` (scalar ``t0``); ``orbit`` reuses a
    :func:`numeric_heteroclinic_orbit`.

    Returns
    -------
    float
    """
    from scipy.integrate import quad

    lam, alpha, beta = _model_coefficients(lam, alpha, beta)
    if alpha == 0:
        raise ValueError("alpha must be nonzero: the Melnikov function is that of the epsilon = alpha form")
    tau = check.nonnegative("tau", tau)
    Omega = check.positive("Omega", Omega)
    orbit = numeric_heteroclinic_orbit(lam) if orbit is None else orbit
    mirror = 1.0 if branch == "upper" else -1.0
    t0 = float(t0)

    def integrand(t):
        y = mirror * orbit(t)[:, 0]
        yd = mirror * orbit(t - tau)[:, 0]
        full = _model.rhs(y[0], y[1], yd[0], yd[1], t + t0, lam, alpha, beta, b1, b2, F0, Omega,
                          feedback_sign)[1]
        bare = _model.rhs(y[0], y[1], yd[0], yd[1], t + t0, lam, 0.0, 0.0, 0.0, 0.0, 0.0, Omega, 1)[1]
        return y[1] * (full - bare) / alpha

    lo, hi = -orbit.t_left, orbit.t_right + tau
    pts = sorted({lo, 0.0, tau, hi})
    total = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        if b > a:
            total += quad(integrand, a, b, limit=400, epsabs=1e-13, epsrel=1e-12)[0]
    return total


# ------------------------------------------------------------------ Table 1, Fig. 6, the claim

def table1() -> list[dict]:
    """Table 1: D1, D2 at the printed delays, computed, beside the printed values."""
    taus = np.array([r[0] for r in TABLE1_PRINTED])
    d1, d2 = melnikov_integrals(taus)
    return [{"tau": float(t), "D1": float(a), "D2": float(b), "D1_printed": p1, "D2_printed": p2}
            for t, a, b, (_, p1, p2) in zip(taus, d1, d2, TABLE1_PRINTED)]


FIG6_TRIALS = (
    # (label, b1, b2): the gain pairs the paper names anywhere in Section 4, and pure feedbacks
    ("b1=0.3, b2=0.8 (Figs. 8-11)", 0.3, 0.8),
    ("b1=0.3, b2=0 (Fig. 12a)", 0.3, 0.0),
    ("b1=0, b2=0.3 (Fig. 12b)", 0.0, 0.3),
    ("b1=0, b2=0 (Fig. 7)", 0.0, 0.0),
)


def fig6_trials(Omega=0.8, taus=None) -> list[dict]:
    """F0c(τ) on τ ∈ [0, 1] for the named gains, both feedback signs, re-derived and printed formula.

    For each curve: F0c(0), F0c(1), whether it decreases monotonically, and
    whether it lies inside the axis window [0.3, 0.75] of Fig. 6.
    """
    taus = np.linspace(0.0, 1.0, 101) if taus is None else np.asarray(taus, dtype=float)
    rows = []
    for label, b1, b2 in FIG6_TRIALS:
        for sign in (1, -1):
            for formula, fn in (("re-derived", critical_forcing), ("printed Eq. (14)", critical_forcing_printed)):
                y = np.asarray(fn(taus, b1, b2, Omega, feedback_sign=sign))
                rows.append({"gains": label, "b1": b1, "b2": b2, "feedback_sign": sign, "formula": formula,
                             "F0c_tau0": float(y[0]), "F0c_tau1": float(y[-1]),
                             "decreasing": bool(np.all(np.diff(y) < 0)),
                             "in_window": bool(np.all((y >= 0.3) & (y <= 0.75)))})
    return rows


def delay_lowers_threshold(b1, b2, Omega=0.8, feedback_sign=1, taus=None, formula="re-derived") -> bool:
    """Whether F0c(τ) decreases strictly on τ ∈ [0, 1] (the paper's claim 2) for these gains."""
    taus = np.linspace(0.0, 1.0, 201) if taus is None else np.asarray(taus, dtype=float)
    fn = critical_forcing if formula == "re-derived" else critical_forcing_printed
    y = np.asarray(fn(taus, b1, b2, Omega, feedback_sign=feedback_sign))
    return bool(np.all(np.diff(y) < 0))


def claim_sign_map(Omega=0.8, n=41, lim=2.0, feedback_sign=1, formula="re-derived"):
    """On a grid of (b1, b2) ∈ [−lim, lim]², where does delay lower F0c (strictly on τ ∈ [0, 1])?

    Returns
    -------
    (b1, b2, lowers) : 1-D grids and a boolean array [b1 index, b2 index]
    """
    g = np.linspace(-lim, lim, n)
    taus = np.linspace(0.0, 1.0, 51)
    fn = critical_forcing if formula == "re-derived" else critical_forcing_printed
    B1, B2, T = np.meshgrid(g, g, taus, indexing="ij")
    y = fn(T, B1, B2, Omega, feedback_sign=feedback_sign)
    return g, g, np.all(np.diff(y, axis=2) < 0, axis=2)


def report(out_dir: Path, full: bool = False) -> str:
    """Markdown section of the reproduction report for Section 4's Melnikov analysis.

    Assumes ``qcar figures`` already wrote fig4.png, fig5.png, fig6.png into ``out_dir``.
    """
    from derive.verify import verify_all

    lines = []
    paper = paper_dimensionless()
    lines.append(f"Paper coefficients: λ = {paper['lam']:.6g}, α = {paper['alpha']:.6g}, "
                 f"β = {paper['beta']:.6g} (γ = β/α = {paper['gamma']:.6g}).\n")
    lines.append("**Table 1** (D1, D2; paper's three decimals beside the toolkit's):\n")
    lines.append("| τ | D1 (paper) | D1 (qcar) | D2 (paper) | D2 (qcar) | verdict |")
    lines.append("|---|---|---|---|---|---|")
    for r in table1():
        ok = abs(r["D1"] - r["D1_printed"]) < 1e-3 and abs(r["D2"] - r["D2_printed"]) < 1e-3
        lines.append(f"| {r['tau']:g} | {r['D1_printed']:g} | {r['D1']:.16g} | {r['D2_printed']:g} | "
                     f"{r['D2']:.16g} | {'reproduced (printed digits truncated)' if ok else 'differs'} |")
    lines.append("")
    try:
        verdicts = [v for v in verify_all(section="4")]
        lines.append("**Printed analytic entries of Section 4** (`qcar verify --section 4`):\n")
        lines.append("| entry | verdict | note |")
        lines.append("|---|---|---|")
        for v in verdicts:
            note = v.note.replace("|", "\\|").replace("\n", " ")
            lines.append(f"| {v.id} | {v.status} | {note[:400]} |")
        lines.append("")
    except Exception as exc:  # the verifier is another module; report without it
        lines.append(f"(verifier unavailable: {exc})\n")
    f0c0 = critical_forcing(0.0, 0.0, 0.0, 0.8)
    lines.append(f"**Threshold without feedback** (Ω = 0.8): F0c = {f0c0:.6f} (re-derived), "
                 f"{critical_forcing_printed(0.0, 0.0, 0.0, 0.8):.6f} (printed Eq. (14)); the paper's basin "
                 "figures use F0 = 0.2624 and Fig. 5 F0 = 0.255, just above it.\n")
    lines.append("**Fig. 4** (phase portrait): `fig4.png` — reproduced (the centre O, the saddles A, B at "
                 f"±{math.sqrt(-1 / paper['lam']):.6f}, the heteroclinic cycle on H = −1/(4λ)).\n")
    lines.append("**Fig. 5** (region without horseshoes, τ = 0.4, F0 = 0.255, Ω = 0.8): `fig5.png` — the "
                 "re-derived F0c > F0 region is a band between two parallel lines in (b2, b1); Eq. (14) as "
                 "printed gives a band of another slope (the b2 term's sign). Qualitatively reproducible only; "
                 "the paper's boundary coordinates are not legible in the extraction.\n")
    lines.append("**Fig. 6** (F0c against τ, gains not stated; axis [0.3, 0.75], decreasing): `fig6.png`. Tried:\n")
    lines.append("| gains | sign | formula | F0c(0) | F0c(1) | decreasing | inside [0.3, 0.75] |")
    lines.append("|---|---|---|---|---|---|---|")
    for r in fig6_trials():
        lines.append(f"| {r['gains']} | {r['feedback_sign']:+d} | {r['formula']} | {r['F0c_tau0']:.4f} | "
                     f"{r['F0c_tau1']:.4f} | {r['decreasing']} | {r['in_window']} |")
    lines.append("")
    lines.append(_claim_text())
    return "\n".join(lines) + "\n"


def _claim_text() -> str:
    """The paper's claim 2 ('delay lowers the threshold'), checked for the named gains."""
    out = ["**Claim: delay lowers the threshold F0c.** Strict decrease of F0c on τ ∈ [0, 1], Ω = 0.8:\n",
           "| gains | U = +(…) re-derived | U = −(…) re-derived | printed Eq. (14) |", "|---|---|---|---|"]
    for label, b1, b2 in FIG6_TRIALS[:3]:
        out.append(f"| {label} | {delay_lowers_threshold(b1, b2, feedback_sign=1)} | "
                   f"{delay_lowers_threshold(b1, b2, feedback_sign=-1)} | "
                   f"{delay_lowers_threshold(b1, b2, formula='printed')} |")
    g1, g2, low = claim_sign_map()
    out.append("")
    out.append(f"Over the gain square (b1, b2) ∈ [−2, 2]² (41×41 grid, re-derived, U = +(…)), delay lowers "
               f"F0c on {100 * low.mean():.1f}% of the grid points: the claim holds only for some gains and "
               "depends on the convention (see docs/melnikov.md).")
    return "\n".join(out) + "\n"
