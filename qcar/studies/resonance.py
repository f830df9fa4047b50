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


# ------------------------------------------------------------------ the verdicts of the report's Section 5
#
# The thresholds below say how a number of qcar's is held against the paper's figures; the report words them.

FIG13_MARKER_SIGMAS = (-4.5, 2.5)
"""σ range of Fig. 13's simulation markers (scaled units; ``quality`` sets their count)."""

FIG16_MARKER_SIGMAS = (-3.5, 3.5)
"""σ range of Fig. 16's simulation markers."""

PEAK_CLAIM_TAU = 0.4
"""The paper's claim "delay raises the primary peak" is read up to this delay (the end of its 0 < τ < 0.4)."""

TAU_EDGE_TOL = 1e-9
"""A τ within this of the end of Fig. 15's τ range lies at that end (the grid holds the end exactly)."""

SUBHARMONIC_SIGMAS = (-5.0, 5.0)
"""σ range over which the subharmonic claim and its folds are examined."""

LATE_TAU = 2.4
"""A delay beyond the σ = 0.425 branch's loss of stability (Fig. 15), where the DDE is asked whether it stays
locked to the forcing."""

LOCK_DRIFT = 1e-2
"""A motion is locked to the forcing when its drift over the measuring window is below this share of its
amplitude (as :func:`steady`)."""

FIG17_TAUS = (0.0, 0.6, 1.2)
"""The delays of Fig. 17 at which the superharmonic critical force is compared."""

FIG13_AXIS_MARGIN = 1.1
"""Fig. 13's peaks are within the paper's axis if at most this times its largest amplitude (a tenth for reading
a curve's top off a printed axis)."""

FIG14_RANGE_MARGINS = (0.8, 1.1)
"""Fig. 14's F_c range, as read off its axis, widened by these factors below and above before comparing."""

CUSP_EPS = (0.04, 0.02, 0.01)
"""The ε at which the exact cusp is compared with the theory's (halving: an O(ε) difference halves too)."""

EXACT_FC_POINTS = {False: 7, True: 17}
"""Delays of the exact critical-force curve of Fig. 14 at ε = 1 (quick, ``full``)."""


def validation_worst(full: bool = False) -> float:
    """The worst |r_sim/r_theory − 1| of :func:`validation_table`."""
    return max(r[5] for r in validation_table(full))


def figure_marker_errors(full: bool = False) -> dict:
    """:func:`marker_errors` of Figs. 13 and 16 at the figures' marker σ and run lengths: {"fig13", "fig16"}."""
    _, nm, per = quality(full)
    return {"fig13": marker_errors("primary", PRIMARY_TAUS, np.round(np.linspace(*FIG13_MARKER_SIGMAS, nm), 3),
                                   int(per / MARKER_EPS)),
            "fig16": marker_errors("superharmonic", PRIMARY_TAUS,
                                   np.round(np.linspace(*FIG16_MARKER_SIGMAS, nm), 3), int(per / 3 / MARKER_EPS))}


def decreasing(values) -> bool:
    """Whether every value is finite and each is above the next."""
    values = np.asarray(values, dtype=float)
    return bool(np.all(np.isfinite(values)) and np.all(np.diff(values) < 0))


def peak_rises(peaks, up_to: float = PEAK_CLAIM_TAU) -> bool:
    """Whether each peak (τ, r, σ) up to τ = ``up_to`` is above the one before (the peaks in order of τ)."""
    return all(b[1] > a[1] for a, b in zip(peaks, peaks[1:]) if b[0] <= up_to)


def optimum_inside(opt: dict, window=None) -> bool:
    """Whether every smallest amplitude of {σ: :func:`optimal_delay`} lies at a τ in ``window`` = (lo, hi], the
    paper's optimal range by default."""
    lo, hi = paper.RESONANCE_PRINTED["optimal_tau"] if window is None else window
    return all(lo < o["tau_min"] <= hi for o in opt.values())


def optimum_at_edge(opt: dict, edge: float) -> bool:
    """Whether every smallest amplitude of {σ: :func:`optimal_delay`} lies at τ = ``edge`` (within
    ``TAU_EDGE_TOL``)."""
    return all(abs(o["tau_min"] - edge) < TAU_EDGE_TOL for o in opt.values())


def delay_claims() -> dict:
    """The paper's claims "delay raises the primary peak and lowers F_c; 0 < τ < 0.4 is optimal", judged.

    Returns
    -------
    dict
        ``peaks`` (:func:`primary_peaks`), ``a_e`` (effective damping at ``CLAIM_TAUS``), ``fc_paper``,
        ``fc_beta0`` (:func:`critical_forces` with the paper's β and with β = 0), ``rises`` (each peak up to
        ``PEAK_CLAIM_TAU`` above the one before), ``peak_at_claim`` and ``a_e_at_claim`` (at ``PEAK_CLAIM_TAU``),
        ``paper_cusp`` (a finite F_c with the paper's β somewhere), ``fc_falls`` (F_c with β = 0 finite and
        decreasing), ``optimum`` ({σ: :func:`optimal_delay`} at ``FIG15_SIGMAS``), ``optimum_inside`` (every
        smallest amplitude at a τ in the paper's optimal range) and ``optimum_at_edge`` (every one at the left end
        of Fig. 15's τ range, within ``TAU_EDGE_TOL``), ``tau_edge`` (that end).
    """
    peaks = primary_peaks()
    fc_paper = critical_forces()
    fc_b0 = critical_forces(beta=0.0)
    a_e = [float(theory.effective("primary", [0.0], figure_model(t), omega="tied")["a_e"][0]) for t in CLAIM_TAUS]
    opt = {s: optimal_delay(s) for s in FIG15_SIGMAS}
    lo15 = TAU_RANGES["fig15"][0]
    return {"peaks": peaks, "a_e": a_e, "fc_paper": fc_paper, "fc_beta0": fc_b0, "rises": peak_rises(peaks),
            "peak_at_claim": [p for p in peaks if p[0] == PEAK_CLAIM_TAU][0][1],
            "a_e_at_claim": a_e[CLAIM_TAUS.index(PEAK_CLAIM_TAU)],
            "paper_cusp": bool(np.any(np.isfinite(fc_paper))), "fc_falls": decreasing(fc_b0),
            "optimum": opt, "tau_edge": lo15,
            "optimum_inside": optimum_inside(opt), "optimum_at_edge": optimum_at_edge(opt, lo15)}


def subharmonic_folds(n: int = 2001) -> list[dict]:
    """The saddle-node points of the subharmonic branches over ``SUBHARMONIC_SIGMAS`` at Fig. 18's τ."""
    return theory.saddle_nodes("subharmonic", figure_model(FIG18_TAU), *SUBHARMONIC_SIGMAS, n=n, omega="resonant")


def subharmonic_claim(rows) -> dict:
    """The claim "appropriate feedback removes the subharmonic response" over :func:`subharmonic_existence`'s
    rows: ``removed`` (labels with no nontrivial branch and a stable r = 0) and ``isola`` (labels of the sign
    readings whose gains make r = 0 unstable while nontrivial branches exist)."""
    return {"removed": [lab for lab, span, _, _, triv in rows if span is None and triv],
            "isola": [lab for lab, span, _, _, triv in rows if span is not None and not triv and "sign" in lab]}


def late_lock(full: bool = False) -> bool:
    """Whether the DDE at τ = ``LATE_TAU``, σ = 0.425 is locked to the forcing (drift below ``LOCK_DRIFT`` of the
    amplitude for some start)."""
    _, _, per = quality(full)
    _, a_l, d_l = tau_markers("primary", 0.425, (LATE_TAU,), int(per / MARKER_EPS))
    return bool(np.any(d_l[0] < LOCK_DRIFT * a_l[0]))


def superharmonic_peaks(full: bool = False) -> list[tuple]:
    """(τ, largest amplitude, its σ) of the superharmonic response over Fig. 16's σ range, per ``PRIMARY_TAUS``."""
    n, _, _ = quality(full)
    out = []
    for t in PRIMARY_TAUS:
        fr = response_curve("superharmonic", t, *SIGMA_RANGES["fig16"], n)
        r = np.where(np.isfinite(fr.r), fr.r, -np.inf)
        i = np.unravel_index(np.argmax(r), r.shape)
        out.append((t, float(r[i]), float(fr.sigma[i[0]])))
    return out


def figure_verdicts(full: bool = False, claims: dict | None = None) -> dict:
    """Figs. 13-18 against what the paper's figures show (``qcar.paper.RESONANCE_PRINTED``).

    Returns
    -------
    dict
        ``fig13`` (the peak rises and stays within ``FIG13_AXIS_MARGIN`` of the paper's axis), ``fig14_in_range``
        (every F_c with β = 0 inside Fig. 14's range widened by ``FIG14_RANGE_MARGINS``), ``fig14_printed``
        (Eq. (25) as printed at τ = 0.01), ``p16`` (:func:`superharmonic_peaks`), ``fig16_right`` (the peak higher
        and at larger σ at the second τ), ``fig16_top`` (the largest peak), ``fig16_below_axis`` (it stays below
        the paper's axis), ``fig16_axis_ratio`` (the paper's axis top over it), ``f17``, ``f17_beta0``, ``f17_printed`` (F_c
        at ``FIG17_TAUS``: derived with the paper's β and β = 0, printed Eq. (31)), ``fig17_hit`` (some F_c inside
        the paper's range), ``folds`` (:func:`subharmonic_folds`), ``fig18_in_window`` (a fold inside the paper's
        window), ``locked`` (:func:`late_lock`).
    """
    c = delay_claims() if claims is None else claims
    P = paper.RESONANCE_PRINTED
    fc_b0 = c["fc_beta0"]
    f17 = critical_forces(taus=FIG17_TAUS, kind="superharmonic")
    f17b = critical_forces(taus=FIG17_TAUS, beta=0.0, kind="superharmonic")
    pr17 = np.array([theory.printed_critical_force("superharmonic", figure_model(t), omega="resonant")
                     for t in FIG17_TAUS])
    p16 = superharmonic_peaks(full)
    top16 = max(rp for _, rp, _ in p16)
    lo14, hi14 = FIG14_RANGE_MARGINS
    in14 = np.isfinite(fc_b0) & (fc_b0 >= P["fig14_Fc"][0] * lo14) & (fc_b0 <= P["fig14_Fc"][1] * hi14)
    allfc = np.concatenate([f17, f17b, pr17])
    hit17 = np.isfinite(allfc) & (allfc >= P["fig17_Fc"][0]) & (allfc <= P["fig17_Fc"][1])
    folds = subharmonic_folds()
    w = P["fig18_window"]
    top13 = P["fig13_rmax"] * FIG13_AXIS_MARGIN
    return {"fig13": bool(c["rises"] and c["peaks"][0][1] <= top13 and c["peak_at_claim"] <= top13),
            "fig14_in_range": bool(np.all(in14)),
            "fig14_printed": theory.printed_critical_force("primary", figure_model(0.01)),
            "p16": p16, "fig16_top": top16, "fig16_right": p16[1][2] > p16[0][2] and p16[1][1] > p16[0][1],
            "fig16_below_axis": bool(top16 < P["fig16_r"][0]), "fig16_axis_ratio": P["fig16_r"][1] / top16,
            "f17": f17, "f17_beta0": f17b, "f17_printed": pr17, "fig17_hit": bool(np.any(hit17)),
            "folds": folds, "fig18_in_window": any(w[0] <= d["sigma"] <= w[1] for d in folds),
            "locked": late_lock(full)}


def fig18_folds(full: bool = False) -> dict:
    """Fig. 18's subharmonic folds (σ): ``theory`` over :func:`fig18_window`, and per ε of ``EXACT_EPS`` the
    exact ones (sorted) and whether the exact branches hold a closed one (an isola): {eps: (folds, closed)}."""
    lo18, hi18 = fig18_window(full)
    ms18 = [d["sigma"] for d in theory.saddle_nodes("subharmonic", figure_model(FIG18_TAU), lo18, hi18,
                                                    omega="resonant")]
    exact = {}
    for eps in EXACT_EPS:
        resp = exact_response("subharmonic", FIG18_TAU, lo18, hi18, eps, full=full)
        exact[eps] = (sorted(float(exact_sigma("subharmonic", bp.parameter, eps)) for bp in resp.bifurcations
                             if bp.bifurcation == "fold" and bp.orbit.multiple == 3),
                      any(b.closed for b in resp.branches))
    return {"theory": ms18, "exact": exact}


def fig15_losses(full: bool = False) -> dict:
    """Where the stable branch of Fig. 15 is lost along τ: {(σ, ε): (τ, bifurcation) or (None, None)} for the
    exact curves, and ``theory`` {σ: τ} (:func:`optimal_delay`)."""
    lo15, hi15 = TAU_RANGES["fig15"]
    loss = {}
    for sg in FIG15_SIGMAS:
        for eps in EXACT_EPS:
            br = exact_tau_curve(sg, eps, lo15, hi15, full).branches[0]
            ev = [bp for bp in br.bifurcations]
            loss[(sg, eps)] = (ev[0].parameter, ev[0].bifurcation) if ev else (None, None)
    return {"exact": loss, "theory": {sg: optimal_delay(sg)["tau_unstable"] for sg in FIG15_SIGMAS}}


def cusp_convergence(kind: str, tau: float = 0.4, epss=CUSP_EPS) -> tuple:
    """(rows, theory F_c): the exact cusp against ε (:func:`exact_cusp_against_eps`, β = 0), each row (ε, exact
    F_c, exact − theory, ratio of that difference to the next ε's; nan for the last or a zero next difference)."""
    rows_c, (fms, _, _) = exact_cusp_against_eps(kind, tau, tuple(epss))
    diffs = [r[1] - fms for r in rows_c]
    out = []
    for i, r in enumerate(rows_c):
        ratio = diffs[i] / diffs[i + 1] if i + 1 < len(diffs) and diffs[i + 1] else np.nan
        out.append((r[0], r[1], diffs[i], ratio))
    return out, fms


def exact_fig14(full: bool = False) -> dict:
    """Fig. 14 at ε = 1, β = 0: ``tau``, ``exact`` and ``theory`` F_c at ``EXACT_FC_POINTS`` delays; with
    ``full`` also ``paper_beta`` (the exact F_c with the paper's β), ``paper_beta_cusp`` (a finite one somewhere)
    and ``paper_beta_range`` (nanmax, nanmin)."""
    lo14, hi14 = TAU_RANGES["fig14"]
    t14, F14, _ = exact_critical_force_curve("primary", lo14, hi14, EXACT_FC_POINTS[bool(full)], 1.0, 0.0)
    out = {"tau": t14, "exact": F14, "theory": np.asarray(critical_forces(taus=tuple(t14), beta=0.0))}
    if full:
        _, Fp, _ = exact_critical_force_curve("primary", lo14, hi14, EXACT_FC_POINTS[True], 1.0, None)
        cusp = bool(np.any(np.isfinite(Fp)))
        out.update(paper_beta=Fp, paper_beta_cusp=cusp,
                   paper_beta_range=(np.nanmax(Fp), np.nanmin(Fp)) if cusp else None)
    return out


def exact_summary(rows: dict) -> dict:
    """Over {(kind, τ, ε): :func:`exact_against_theory`}: ``small`` (the worst finite difference at
    ε = ``MARKER_EPS``), ``paper`` [(kind, τ, dict)] at ε = 1, ``peaks`` {(kind, τ): exact peak at ε = 1} and
    ``rises`` (the exact primary peak at ε = 1 higher at τ = 0.4 than at τ = 0.01)."""
    small = max(d["worst"] for (k, t, e), d in rows.items() if e == MARKER_EPS and np.isfinite(d["worst"]))
    big = [(k, t, d) for (k, t, e), d in rows.items() if e == 1.0]
    peaks = {(k, t): d["peak"] for (k, t, e), d in rows.items() if e == 1.0}
    return {"small": small, "paper": big, "peaks": peaks, "rises": peaks[("primary", 0.4)] > peaks[("primary", 0.01)]}


SECOND_ORDER_OMEGAS = (0.8, 1.2)
"""The forcing frequencies at which the report states each theory's error (issue 22)."""
SECOND_ORDER_BAND = (0.6, 1.4, 17)
"""The band (Ω from, to, points) over which it states the worst error."""


def second_order_errors(tau: float, omegas) -> list[dict]:
    """At each Ω: the exact orbit's first-harmonic amplitude (Fourier collocation seeded from the second-order
    steady state) and the first- and second-order amplitudes of the figures' model (the paper's coefficients,
    ε = 1), the smallest root of each where there are several."""
    from qcar import resonance
    from qcar import resonance2
    from qcar.orbits import solve_orbit

    m = figure_model(tau)
    out = []
    for Om in omegas:
        s = float(Om) - 1.0
        r1 = resonance.frequency_response("primary", [s], m).r[0, 0]
        r2 = resonance.frequency_response("primary", [s], m, order=2).r[0, 0]
        th = float(resonance2.phase(r2, s, m))
        orbit = solve_orbit(m.replace(Omega=float(Om)),
                            lambda t: (r2 * np.sin(Om * t - th), r2 * Om * np.cos(Om * t - th)), tol=1e-10)
        a = orbit.amplitude("primary")
        out.append({"Omega": float(Om), "exact": a, "first": r1, "second": r2,
                    "first_error": r1 / a - 1.0, "second_error": r2 / a - 1.0})
    return out


def second_order_band_worst() -> dict:
    """{τ: (worst |first-order error|, worst |second-order error|)} over ``SECOND_ORDER_BAND`` for each of
    ``PRIMARY_TAUS``: :func:`second_order_errors` at every frequency of the band."""
    lo, hi, n = SECOND_ORDER_BAND
    out = {}
    for tau in PRIMARY_TAUS:
        band = second_order_errors(tau, np.linspace(lo, hi, n))
        out[tau] = (max(abs(b["first_error"]) for b in band), max(abs(b["second_error"]) for b in band))
    return out


def worst_of(worst: dict) -> tuple:
    """(the worst first-order error, the worst second-order error) over :func:`second_order_band_worst`'s delays."""
    return max(w[0] for w in worst.values()), max(w[1] for w in worst.values())


ORDERS_BAND = 0.5
"""The resonance band of :func:`orders_against_exact`: where the exact stable amplitude is at least this fraction
of its peak (a band of the exact response's own, the same for first and second order)."""

ORDERS_GRID = 241
"""Detunings at which each theory's peak and the extent of its stable branch are read
(:func:`orders_against_exact`)."""


@functools.lru_cache(maxsize=16)
def orders_against_exact(kind: str, tau: float, lo: float, hi: float, full: bool = False, F0: float = STATED_FORCING):
    """First and second order against the stable exact orbits of Eq. (5) at the paper's coefficients (ε = 1) over
    detunings [lo, hi] (the paper panels of Figs. 13, 16 and 18; issue 22).

    Returns a dict: ``exact`` {"peak", "peak_sigma", "extent"} of the stable nontrivial exact branch (extent: its
    smallest and largest σ), and for each order 1 and 2 {"worst": the error r/r_exact − 1 of largest size over
    the exact points of the resonance band (exact r >= ``ORDERS_BAND`` × its peak) where the theory has a stable
    nontrivial steady state (r the nearest one), "missing": the fraction of the band's exact points where it
    has none, "peak", "peak_sigma", "extent": the same of the theory's stable nontrivial branches on
    ``ORDERS_GRID`` detunings over the exact branch's window}.
    """
    resp = exact_response(kind, tau, lo, hi, 1.0, full=full, F0=F0)
    p = figure_model(tau, F0=F0)
    pts = [bp for br in resp.branches for bp in br.points if bp.stable]
    sig = np.array([float(exact_sigma(kind, bp.parameter, 1.0)) for bp in pts])
    amp = np.array([bp.orbit.amplitude(kind) for bp in pts])
    keep = amp > 1e-9
    sig, amp = sig[keep], amp[keep]
    nan3 = {"peak": np.nan, "peak_sigma": np.nan, "extent": (np.nan, np.nan)}
    if not sig.size:
        return {"exact": nan3, 1: {"worst": np.nan, "missing": np.nan, **nan3},
                2: {"worst": np.nan, "missing": np.nan, **nan3}}
    i = int(np.argmax(amp))
    out = {"exact": {"peak": float(amp[i]), "peak_sigma": float(sig[i]), "extent": (float(sig.min()),
                                                                                  float(sig.max()))}}
    band = amp >= ORDERS_BAND * amp[i]
    a, b = (float(exact_sigma(kind, w, 1.0)) for w in exact_window(kind, lo, hi, 1.0))
    grid = np.linspace(a, b, ORDERS_GRID)
    for order in (1, 2):
        err = _theory_error(kind, sig[band], amp[band], p, order)
        ok = np.isfinite(err)
        fr = theory.frequency_response(kind, grid, p, omega=omega_mode(kind), order=order)
        r = np.where(fr.stable & np.isfinite(fr.r) & (fr.r > 1e-9), fr.r, -np.inf)
        top = np.max(r, axis=1)
        has = np.isfinite(top)
        row = {"worst": float(err[ok][np.argmax(np.abs(err[ok]))]) if ok.any() else np.nan,
               "missing": float(np.mean(~ok))}
        if has.any():
            j = int(np.argmax(top))
            row.update(peak=float(top[j]), peak_sigma=float(grid[j]),
                       extent=(float(grid[has].min()), float(grid[has].max())))
        else:
            row.update(nan3)
        out[order] = row
    return out


def _theory_error(kind, sigma, amp, model, order):
    """r/amp − 1 of the stable nontrivial steady state of the theory of ``order`` nearest to each exact amplitude
    ``amp`` at the same σ (the error relative to the exact orbit, signed; NaN where the theory has none)."""
    fr = theory.frequency_response(kind, np.atleast_1d(sigma), model, omega=omega_mode(kind), order=order)
    out = np.full(len(amp), np.nan)
    for i, a in enumerate(amp):
        cand = np.array([x for x, s in zip(fr.r[i], fr.stable[i]) if s and np.isfinite(x) and x > 1e-9])
        if cand.size:
            out[i] = (cand[np.argmin(np.abs(cand / a - 1.0))] / a - 1.0)
    return out


def orders_worst(rows) -> tuple:
    """(the worst |first-order error|, the worst |second-order error|) over several :func:`orders_against_exact` results
    (NaN where none has one)."""
    out = []
    for order in (1, 2):
        w = [abs(d[order]["worst"]) for d in rows if np.isfinite(d[order]["worst"])]
        out.append(max(w) if w else np.nan)
    return tuple(out)


HARD_CUSP_EPS = (0.04, 0.02, 0.01, 0.0025)
"""Sizes of the small coefficients at which the superharmonic cusp of both orders is held against the exact one
(:func:`cusp_orders`; the exact cusp search at ε = 0.005 finds a far one, σ ≈ −85, and is not used)."""


@functools.lru_cache(maxsize=4)
def cusp_orders(kind: str = "superharmonic", tau: float = 0.4, epss=HARD_CUSP_EPS) -> list[dict]:
    """[{"eps", "exact", "first", "second", "first_error", "second_error"}]: the critical force of Eq. (5) itself
    (the cusp of the folds by fold continuation, :func:`exact_cusp_against_eps`) at each size ε of the small
    coefficients, β = 0, against the first-order (Ω frozen at the resonance) and second-order cusps of the same
    scaled model (NaN where one has none)."""
    from qcar.errors import InputError

    rows, _ = exact_cusp_against_eps(kind, tau, tuple(epss))
    base = figure_model(tau, beta=0.0)
    out = []
    for eps, F, *_ in rows:
        m = scaled(base, kind, eps)
        got = {}
        for order in (1, 2):
            try:
                got[order] = theory.critical_force(kind, m, omega=omega_mode(kind), order=order).F_critical
            except InputError:
                got[order] = np.nan
        out.append({"eps": eps, "exact": F, "first": got[1], "second": got[2], "first_error": got[1] - F,
                    "second_error": got[2] - F})
    return out


def cusp_order_slopes(rows) -> tuple:
    """(first-order slope, second-order slope) of log|error| against log ε between the first and the last row of
    :func:`cusp_orders` (1 and 2 where the orders are what they claim)."""
    a, b = rows[0], rows[-1]
    d = np.log(a["eps"] / b["eps"])
    return tuple(float(np.log(abs(a[k] / b[k])) / d) for k in ("first_error", "second_error"))


ORDERS_TRUSTED = 0.1
"""Largest worst band error against the exact orbits (:func:`orders_against_exact`) at which an order's curve is
read for its amplitudes, not only for its shape."""


def orders_figures(full: bool = False) -> dict:
    """The paper panels of Figs. 13, 16 and 18 (ε = 1): {kind: {"rows": {τ: :func:`orders_against_exact`}, "worst":
    :func:`orders_worst`, "trusted": {order: its worst error at most ``ORDERS_TRUSTED`` with a stable branch at
    every exact point of the band}, "nearer": second order's worst error below first order's, "misses": {order: it
    has no stable branch at any exact point of the band at some τ}}}."""
    out = {}
    for kind, key, taus in (("primary", "fig13", PRIMARY_TAUS), ("superharmonic", "fig16", PRIMARY_TAUS),
                            ("subharmonic", "fig18", (FIG18_TAU,))):
        lo, hi = fig18_window(full) if kind == "subharmonic" else SIGMA_RANGES[key]
        rows = {tau: orders_against_exact(kind, tau, lo, hi, full) for tau in taus}
        w = orders_worst(rows.values())
        out[kind] = {
            "rows": rows, "worst": w,
            "trusted": {o: bool(np.isfinite(w[o - 1]) and w[o - 1] <= ORDERS_TRUSTED
                                and all(d[o]["missing"] == 0.0 for d in rows.values())) for o in (1, 2)},
            "nearer": bool(np.isfinite(w[1]) and np.isfinite(w[0]) and w[1] < w[0]),
            "misses": {o: any(d[o]["missing"] == 1.0 for d in rows.values()) for o in (1, 2)},
        }
    return out
