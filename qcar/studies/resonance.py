"""Section 5 studied: the model of Figs. 13-18, their curves and simulation markers, the validation of the
first-order theory against Eq. (5), and the data behind the paper's claims.

Parameters.  The paper states only τ (all figures), σ at Fig. 15 and F0 at
Fig. 18.  Everything else is chosen here, never fitted to the figures:

* λ, α, β: the paper's vehicle (λ ≈ −1.875, α ≈ −0.0403, β ≈ 2.690), used as
  the O(1) coefficients of the scaled equations (the paper's Section 5 treats
  them as ελ, εα, εβ);
* b1, b2 = ``conventions.FIGURE_GAINS``, the gains of Figs. 8-11;
* F0 = ``conventions.STATED_FORCING``, the only forcing Section 5 names (Fig. 18);
* the feedback sign ``conventions.FIGURE_FEEDBACK_SIGN`` (−1): with these gains the
  printed +1 makes a_e > 0 (self-excited) at small τ (:func:`sign_flip_tau`);
* the hard resonances use Ω frozen at the exact resonance inside Λ and the Ω
  factors (``omega="resonant"``): the paper's σ ranges (|σ| up to 4) are
  detunings of the scaled problem, for which Ω tied to σ would pass through Ω = 1.

Simulation markers: Eq. (5) with every small coefficient multiplied by
``MARKER_EPS`` = 0.01 (and σ, and the primary's soft F0), so that the first-order
theory applies; the response equations are homogeneous in those coefficients,
so the amplitudes compare with the curves as they are, drawn at σ/ε.
"""

from __future__ import annotations

import functools

import numpy as np

from qcar import paper
from qcar import resonance as theory
from qcar import resonance_sim as sim
from qcar.conventions import FIGURE_FEEDBACK_SIGN, FIGURE_GAINS, STATED_FORCING
from qcar.model import Model
from qcar.studies import car

MARKER_EPS = 0.01
MEASURE_PERIODS = {"primary": 20, "superharmonic": 20, "subharmonic": 40}
"""Measuring windows (in 2π/Ω, or 6π/Ω for the subharmonic): long enough that a motion not locked to
the forcing, whose phase slips at a rate O(ε), shows up in the drift."""

PRIMARY_TAUS = paper.RESONANCE_FIGURES["primary_taus"]
FIG15_SIGMAS = paper.RESONANCE_FIGURES["fig15_sigmas"]
FIG18_TAU = paper.RESONANCE_FIGURES["fig18_tau"]
SIGMA_RANGES = paper.RESONANCE_FIGURES["sigma_ranges"]
TAU_RANGES = paper.RESONANCE_FIGURES["tau_ranges"]

# Sweeps of the simulation-against-theory table at sim.VALIDATION_MODEL:
# resonance -> (sigmas, direction, initial amplitude, transient periods)
VALIDATION_SWEEPS = {
    "primary": ((-0.03, -0.02, -0.016, -0.012, -0.008, -0.004, 0.0, 0.005), ("up", "down"), 0.0, 800),
    "superharmonic": ((-0.02, -0.01, -0.005, -0.0025, 0.0, 0.005, 0.01), ("up",), 0.0, 100),
    "subharmonic": ((-0.12, -0.1, -0.08, -0.06, -0.05), ("down",), 1.5, 250),
}
CLAIM_TAUS = (0.01, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8)


def figure_model(tau: float, F0: float = STATED_FORCING, feedback_sign: int = FIGURE_FEEDBACK_SIGN, beta=None,
                 gains=FIGURE_GAINS) -> Model:
    """The model of the Section 5 figures (see the module docstring); ``beta`` overrides the paper's β."""
    m = Model(**car(), b1=gains[0], b2=gains[1], tau=tau, F0=F0, feedback_sign=feedback_sign)
    return m if beta is None else m.replace(beta=beta)


def omega_mode(kind: str) -> str:
    """Ω convention of the figures: frozen at the resonance for the hard-forced cases."""
    return "tied" if kind == "primary" else "resonant"


def quality(full: bool):
    """(curve points, marker count, transient in 1/ε units) of the figures."""
    return (4001, 13, 4) if full else (801, 7, 2)


def scaled(p: Model, kind: str, eps: float) -> Model:
    """Eq. (5) for simulation: the small coefficients times eps (F0 too for the soft primary)."""
    return p.replace(lam=p.lam * eps, alpha=p.alpha * eps, beta=p.beta * eps, b1=p.b1 * eps, b2=p.b2 * eps,
                     F0=p.F0 * (eps if kind == "primary" else 1.0))


@functools.lru_cache(maxsize=64)
def response_curve(kind: str, tau: float, lo: float, hi: float, n: int, feedback_sign: int = FIGURE_FEEDBACK_SIGN,
                   F0: float = STATED_FORCING):
    """Frequency response on n detunings in [lo, hi] (cached within a process)."""
    p = figure_model(tau, F0=F0, feedback_sign=feedback_sign)
    return theory.frequency_response(kind, np.linspace(lo, hi, n), p, omega=omega_mode(kind))


@functools.lru_cache(maxsize=64)
def marker_sweep(kind: str, tau: float, sigmas: tuple, direction: str, periods: int,
                 initial_amplitude: float = 0.0, feedback_sign: int = FIGURE_FEEDBACK_SIGN, F0: float = STATED_FORCING):
    """Simulated amplitudes at the scaled model, detunings given in scaled units (cached)."""
    p = figure_model(tau, F0=F0, feedback_sign=feedback_sign)
    res = sim.simulated_amplitudes(scaled(p, kind, MARKER_EPS), kind, np.array(sigmas) * MARKER_EPS,
                                   direction=direction, initial_amplitude=initial_amplitude,
                                   periods_transient=periods, periods_measure=MEASURE_PERIODS[kind])
    return res.sigma / MARKER_EPS, res.amplitude[:, 0], res.drift[:, 0]


@functools.lru_cache(maxsize=16)
def critical_force_curve(kind: str, lo: float, hi: float, n: int, beta=None, feedback_sign=FIGURE_FEEDBACK_SIGN):
    """(taus, derived F_c, printed F_c) for the figure's gains (``beta`` None: the paper's)."""
    taus = np.linspace(lo, hi, n)
    p = figure_model(0.0, beta=beta, feedback_sign=feedback_sign)
    derived = theory.critical_force_vs_tau(kind, taus, p, omega=omega_mode(kind))
    printed = np.array([theory.printed_critical_force(kind, p.replace(tau=float(t)), omega=omega_mode(kind))
                        for t in taus])
    return taus, np.asarray(derived, dtype=float), printed


def critical_force_points(kind: str, full: bool) -> int:
    """Delays of the critical-force figures (the superharmonic cusp takes seconds per τ)."""
    return (161 if full else 41) if kind == "primary" else (21 if full else 9)


@functools.lru_cache(maxsize=16)
def tau_curve(kind: str, sigma: float, lo: float, hi: float, n: int, feedback_sign=FIGURE_FEEDBACK_SIGN):
    p = figure_model(0.0, feedback_sign=feedback_sign)
    return theory.amplitude_vs_tau(kind, sigma, np.linspace(lo, hi, n), p, omega=omega_mode(kind))


@functools.lru_cache(maxsize=16)
def tau_markers(kind: str, sigma: float, taus: tuple, periods: int, starts=(0.0, 1.0),
                feedback_sign=FIGURE_FEEDBACK_SIGN):
    """Simulated amplitude per τ (independent runs from rest and from a large free oscillation)."""
    out = []
    for tau in taus:
        p = figure_model(tau, feedback_sign=feedback_sign)
        res = sim.simulated_amplitudes(scaled(p, kind, MARKER_EPS), kind, [sigma * MARKER_EPS],
                                       initial_amplitude=list(starts), periods_transient=periods,
                                       periods_measure=MEASURE_PERIODS[kind])
        out.append((res.amplitude[0], res.drift[0]))
    return np.array(taus), np.array([a for a, _ in out]), np.array([d for _, d in out])


def fig18_window(full: bool = False) -> tuple[float, float]:
    """σ window of Fig. 18: the paper's, widened to hold every fold of the subharmonic branches found in
    σ ∈ [-5, 5] under the figure's sign (computed, so the isola is shown wherever the theory puts it)."""
    lo, hi = SIGMA_RANGES["fig18"]
    p = figure_model(FIG18_TAU)
    folds = [d["sigma"] for d in theory.saddle_nodes("subharmonic", p, -5.0, 5.0, n=4001 if full else 2001,
                                                     omega=omega_mode("subharmonic"))]
    if folds:
        lo, hi = min(lo, min(folds)), max(hi, max(folds))
    pad = 0.08 * (hi - lo)
    return lo - pad, hi + pad


def nearest_stable_error(kind, sigma, amp, model, omega):
    """|amp / r − 1| for the nearest stable nontrivial branch at each σ (inf if none)."""
    fr = theory.frequency_response(kind, np.atleast_1d(sigma), model, omega=omega)
    out = []
    for i, a in enumerate(np.atleast_1d(amp)):
        cand = [x for x, s in zip(fr.r[i], fr.stable[i]) if s and np.isfinite(x) and x > 0]
        out.append(min(abs(a / x - 1) for x in cand) if cand and np.isfinite(a) else np.inf)
    return np.array(out)


def steady(amp, drift):
    """Markers of a steady, phase-locked motion: finite amplitude and drift below 1 % of it."""
    return np.isfinite(amp) & (drift < 1e-2 * np.maximum(amp, 1e-12))


def validation_table(full: bool = False):
    """Rows (resonance, direction, σ min, σ max, points, worst |error|, worst drift/r) at VALIDATION_MODEL."""
    rows = []
    for kind, (sig, dirs, a0, per) in VALIDATION_SWEEPS.items():
        p = sim.VALIDATION_MODEL.replace(F0=sim.VALIDATION_FORCING[kind])
        for d in dirs:
            res = sim.simulated_amplitudes(p, kind, sig, direction=d, initial_amplitude=a0,
                                           periods_transient=per * (2 if full else 1), periods_measure=10)
            err = nearest_stable_error(kind, res.sigma, res.amplitude[:, 0], p, "tied")
            rows.append((kind, d, min(sig), max(sig), len(sig), float(np.max(err)),
                         float(np.max(res.drift[:, 0] / res.amplitude[:, 0]))))
    return rows


def marker_errors(kind, taus, sigmas, periods, sign=FIGURE_FEEDBACK_SIGN):
    """Worst error of the steady figure markers against the curves (scaled units): (worst, steady, unsteady)."""
    worst, n, unsteady = 0.0, 0, 0
    for tau in taus:
        p = figure_model(tau, feedback_sign=sign)
        for d in ("up", "down"):
            x, a, dr = marker_sweep(kind, tau, tuple(sigmas), d, periods, 0.0, sign)
            ok = steady(a, dr)
            unsteady += int(np.sum(~ok))
            if np.any(ok):
                e = nearest_stable_error(kind, x[ok], a[ok], p, omega_mode(kind))
                worst = max(worst, float(np.max(e)))
                n += int(np.sum(ok))
    return worst, n, unsteady


def primary_peaks(taus=CLAIM_TAUS, n=4001):
    """Largest stable primary amplitude over Fig. 13's σ range, and where, per τ."""
    lo, hi = SIGMA_RANGES["fig13"]
    out = []
    for tau in taus:
        fr = response_curve("primary", tau, lo, hi, n)
        r = np.where(fr.stable & np.isfinite(fr.r), fr.r, -np.inf)
        i = np.unravel_index(np.argmax(r), r.shape)
        out.append((tau, float(r[i]), float(fr.sigma[i[0]])))
    return out


def critical_forces(taus=CLAIM_TAUS, beta=None, kind="primary"):
    """F_c per τ under the figure's model (NaN where there is no cusp)."""
    p = figure_model(0.0, beta=beta)
    return np.asarray(theory.critical_force_vs_tau(kind, np.array(taus), p, omega=omega_mode(kind)), dtype=float)


def optimal_delay(sigma, n=271):
    """Over Fig. 15's τ range: τ of the smallest stable amplitude, and the τ where stability is lost."""
    lo, hi = TAU_RANGES["fig15"]
    tr = tau_curve("primary", sigma, lo, hi, n)
    r = np.where(tr.stable & np.isfinite(tr.r), tr.r, np.inf)
    rmin = r.min(axis=1)
    i = int(np.argmin(rmin))
    lost = tr.tau[np.isinf(rmin)]
    return dict(tau_min=float(tr.tau[i]), r_min=float(rmin[i]), r_at_0p1=float(rmin[0]),
                r_at_0p4=float(np.interp(0.4, tr.tau, rmin)), r_max=float(np.max(rmin[np.isfinite(rmin)])),
                tau_unstable=float(lost.min()) if lost.size else None)


def subharmonic_existence(tau=FIG18_TAU, F0=STATED_FORCING, lo=-5.0, hi=5.0, n=10001):
    """σ interval with nontrivial subharmonic branches (any, stable) and the trivial solution's stability,
    for no feedback and for the figure gains under both signs."""
    rows = []
    for label, gains, sign in (("no feedback", (0.0, 0.0), 1),
                               (f"b1, b2 = {FIGURE_GAINS}, sign −1", FIGURE_GAINS, -1),
                               (f"b1, b2 = {FIGURE_GAINS}, sign +1 (printed)", FIGURE_GAINS, 1)):
        p = figure_model(tau, F0=F0, feedback_sign=sign, gains=gains)
        fr = theory.frequency_response("subharmonic", np.linspace(lo, hi, n), p, omega="resonant")
        nontriv = np.isfinite(fr.r[:, 1:])
        anyb = nontriv.any(axis=1)
        stab = (nontriv & fr.stable[:, 1:]).any(axis=1)
        span = (float(fr.sigma[anyb].min()), float(fr.sigma[anyb].max())) if anyb.any() else None
        sspan = (float(fr.sigma[stab].min()), float(fr.sigma[stab].max())) if stab.any() else None
        rmax = float(np.nanmax(fr.r[:, 1:])) if anyb.any() else None
        triv = bool(np.all(fr.stable[:, 0]))
        rows.append((label, span, sspan, rmax, triv))
    return rows


def sign_flip_tau() -> float:
    """Smallest τ > 0 at which a_e under the printed sign +1 (figure gains) turns negative."""
    taus = np.linspace(0.0, 3.0, 601)
    p = figure_model(0.0, feedback_sign=-FIGURE_FEEDBACK_SIGN)
    ae = np.array([float(theory.effective("primary", [0.0], p.replace(tau=float(t)))["a_e"][0]) for t in taus])
    neg = np.nonzero(ae < 0)[0]
    return float(taus[neg[0]]) if neg.size else float("nan")


# ------------------------------------------------------------------ the exact responses (qcar.orbits)
#
# Eq. (5) itself by continuation of its periodic orbits, at two sizes of the small coefficients:
# ε = MARKER_EPS (the markers' scaled model, where the first-order theory should hold) and ε = 1 (the
# paper's own coefficients, where nothing is small).  Detunings are in scaled units σ = (kΩ − m)/ε, so
# both compare with the multiple-scales curves as they are drawn.

EXACT_EPS = (MARKER_EPS, 1.0)
"""Sizes of the small coefficients at which the exact responses are computed."""

EXACT_OMEGA_LIMITS = {"primary": (0.2, 4.0), "superharmonic": (0.2, 0.6), "subharmonic": (2.5, 4.5)}
"""Ω limits of the exact responses at ε = 1: Ω > 0.2 (periods up to 31 time units), and the superharmonic
below the primary resonance at Ω = 1 (where its 3Ω component means something else)."""


def exact_density(full: bool) -> int:
    """Points per unit of weighted arclength of the exact responses."""
    return 40 if full else 12


def exact_window(kind: str, lo: float, hi: float, eps: float) -> tuple[float, float]:
    """The Ω range of detunings [lo, hi] (scaled units) at ε, clipped to ``EXACT_OMEGA_LIMITS`` at ε = 1."""
    a, b = (float(theory.forcing_frequency(kind, eps * s)) for s in (lo, hi))
    if eps == 1.0:
        a, b = max(a, EXACT_OMEGA_LIMITS[kind][0]), min(b, EXACT_OMEGA_LIMITS[kind][1])
    return a, b


def exact_sigma(kind: str, Omega, eps: float):
    """Scaled detuning (kΩ − m)/ε of forcing frequencies Ω."""
    return np.asarray(theory.detuning(kind, Omega), dtype=float) / eps


@functools.lru_cache(maxsize=32)
def exact_response(kind: str, tau: float, lo: float, hi: float, eps: float, feedback_sign: int = FIGURE_FEEDBACK_SIGN,
                   F0: float = STATED_FORCING, full: bool = False):
    """Every branch of periodic orbits of Eq. (5) over detunings [lo, hi] (scaled units) at ε (cached)."""
    from qcar.orbits import frequency_response

    p = scaled(figure_model(tau, F0=F0, feedback_sign=feedback_sign), kind, eps)
    a, b = exact_window(kind, lo, hi, eps)
    return frequency_response(p, kind, a, b, density=exact_density(full), simulate=2 if eps == 1.0 else 0,
                              seeds=13 if full else 7)


@functools.lru_cache(maxsize=16)
def exact_tau_curve(sigma: float, eps: float, lo: float, hi: float, full: bool = False):
    """The primary response against τ at fixed σ by continuation in τ (Fig. 15), at ε: a Response in "tau"."""
    from qcar.orbits import continue_orbit, solve_orbit
    from qcar.orbits.responses import Response

    p = scaled(figure_model(lo), "primary", eps).replace(Omega=1.0 + eps * sigma)
    branch = continue_orbit(solve_orbit(p), "tau", lo, hi, points=exact_density(full))
    resp = Response("primary", "tau", lo, hi, p)
    resp.branches = [branch]
    return resp


@functools.lru_cache(maxsize=16)
def exact_critical_force_curve(kind: str, lo: float, hi: float, n: int, eps: float, beta=None,
                               feedback_sign=FIGURE_FEEDBACK_SIGN):
    """(taus, F_c in the theory's units, types) by fold continuation at ε; NaN where none is found.

    The critical force at the first τ is searched (``qcar.orbits.responses.critical_force``), then the cusp
    is followed in τ; the primary's F0 is scaled by ε, so F_c/ε is returned for it.
    """
    from qcar.errors import InputError
    from qcar.orbits.responses import critical_force_curve as follow

    taus = np.linspace(lo, hi, n)
    p = scaled(figure_model(lo, beta=beta, feedback_sign=feedback_sign), kind, eps)
    unit = eps if kind == "primary" else 1.0
    try:
        found = follow(p, kind, "tau", taus)
    except InputError:
        return taus, np.full(n, np.nan), [None] * n
    F = np.array([np.nan if c is None else c.F_critical / unit for c in found])
    return taus, F, [None if c is None else c.type for c in found]


@functools.lru_cache(maxsize=8)
def exact_cusp_against_eps(kind: str, tau: float, epss: tuple, beta=0.0):
    """[(ε, exact F_c in the theory's units, σ of the cusp, its amplitude)] and the theory's (F_c, σ, r)."""
    from qcar.errors import InputError
    from qcar.orbits.responses import critical_force

    base = figure_model(tau, beta=beta)
    ms = theory.critical_force(kind, base, omega=omega_mode(kind))
    rows = []
    for eps in epss:
        unit = eps if kind == "primary" else 1.0
        try:
            c = critical_force(scaled(base, kind, eps), kind)
            rows.append((eps, c.F_critical / unit, float(exact_sigma(kind, c.omega, eps)), c.amplitude, c.type))
        except InputError:
            rows.append((eps, np.nan, np.nan, np.nan, None))
    return rows, (ms.F_critical, ms.sigma, ms.r)


def exact_against_theory(kind: str, resp, eps: float, feedback_sign: int = FIGURE_FEEDBACK_SIGN):
    """Peak of the stable exact branches and of the theory over the response's range, and the largest relative
    difference of the exact stable amplitudes from the nearest stable theory branch, over the whole range
    ("worst") and where the theory is above half its peak ("worst_band"): a dict."""
    p = figure_model(resp.model.tau, feedback_sign=feedback_sign)
    pts = [bp for br in resp.branches for bp in br.points if bp.stable]
    if not pts:
        return {"peak": np.nan, "peak_sigma": np.nan, "theory_peak": np.nan, "theory_peak_sigma": np.nan,
                "worst": np.nan}
    sig = exact_sigma(kind, np.array([bp.parameter for bp in pts]), eps)
    amp = np.array([bp.orbit.amplitude(kind) for bp in pts])
    i = int(np.argmax(amp))
    keep = amp > 1e-9
    err = nearest_stable_error(kind, sig[keep], amp[keep], p, omega_mode(kind)) if kind != "subharmonic" else None
    grid = np.linspace(sig.min(), sig.max(), 801)
    fr = theory.frequency_response(kind, grid, p, omega=omega_mode(kind))
    r = np.where(fr.stable & np.isfinite(fr.r), fr.r, -np.inf)
    j = np.unravel_index(np.argmax(r), r.shape)
    out = {"peak": float(amp[i]), "peak_sigma": float(sig[i]), "theory_peak": float(r[j]),
           "theory_peak_sigma": float(grid[j[0]]), "worst": np.nan, "worst_band": np.nan}
    if err is not None and np.any(np.isfinite(err)):
        out["worst"] = float(np.max(err[np.isfinite(err)]))
        # the resonance band: where the theory's largest stable amplitude is above half its peak
        band = np.interp(sig[keep], grid, np.max(r, axis=1)) >= 0.5 * r[j]
        if np.any(band & np.isfinite(err)):
            out["worst_band"] = float(np.max(err[band & np.isfinite(err)]))
    return out
