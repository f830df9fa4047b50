"""Figs. 13-18: Section 5's frequency responses, critical forces and amplitude against delay.

Curves are the first-order multiple-scales branches of ``qcar.resonance``
(stable solid, unstable dashed); markers are steady-state amplitudes of the
resonant harmonic measured on Eq. (5) itself (``qcar.resonance_sim``).

Parameters.  The paper states only τ (all figures), σ at Fig. 15 and F0 at
Fig. 18.  Everything else is chosen here, never fitted to the figures:

* λ, α, β: the paper's vehicle, ``qcar.parameters.paper_dimensionless()``
  (λ ≈ −1.875, α ≈ −0.0403, β ≈ 2.690), used as the O(1) coefficients of the
  scaled equations (the paper's Section 5 treats them as ελ, εα, εβ);
* b1 = 0.3, b2 = 0.8: the gains of the paper's Figs. 8-11 (``GAINS``);
* F0 = 0.2624: the only forcing Section 5 names (Fig. 18), also Section 4's;
* the feedback sign −1 (U = −(b1 y(t−τ) + b2 y'(t−τ))): with these gains the
  printed sign +1 makes a_e > 0 (the linear part self-excited) for every
  τ < 1, and Fig. 13 is drawn under both signs to show it;
* the hard resonances (Figs. 16-18) use Ω frozen at the exact resonance inside
  Λ and the Ω factors (``omega="resonant"``): the paper's σ ranges (|σ| up to 4)
  are detunings of the scaled problem, for which "tied" Ω = (1 + σ)/3 would pass
  through Ω = 1.

Simulation markers: Eq. (5) with every small coefficient multiplied by
``MARKER_EPS`` = 0.01 (and σ, and the primary's soft F0), so that the first-order
theory applies; the response equations are homogeneous in those coefficients,
so the amplitudes are comparable with the curves as they are, and are drawn
at σ/ε.  Up-sweeps (▲) and down-sweeps (▼) continue the state across σ.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from qcar import resonance_sim as sim
from qcar.figures import new_figure
from qcar.io import save_figure
from qcar.parameters import ModelParameters, paper_dimensionless

GAINS = (0.3, 0.8)
"""(b1, b2) of the paper's Figs. 8-11, the only gains it states."""
F0_STATED = 0.2624
"""The forcing of Fig. 18 (and of Section 4)."""
FIGURE_SIGN = -1
MARKER_EPS = 0.01
MEASURE_PERIODS = {"primary": 20, "superharmonic": 20, "subharmonic": 40}
"""Measuring windows (in 2π/Ω, or 6π/Ω for the subharmonic): long enough that a motion not locked to
the forcing, whose phase slips at a rate O(ε), shows up in the drift."""
PRIMARY_TAUS = (0.01, 0.4)
FIG15_SIGMAS = (0.425, 0.03)
FIG18_TAU = 1.52
SIGMA_RANGES = {"fig13": (-5.0, 3.0), "fig16": (-4.0, 4.0), "fig18": (0.605, 0.725)}
TAU_RANGES = {"fig14": (0.0, 0.8), "fig15": (0.1, 2.8), "fig17": (0.0, 1.2)}
_COLOURS = ("black", "tab:red", "tab:blue", "tab:green")


def _resonance():
    from qcar import resonance  # the theory (built beside this module); imported late so figures load alone

    return resonance


def figure_params(tau: float, F0: float = F0_STATED, feedback_sign: int = FIGURE_SIGN, beta=None,
                  gains=GAINS) -> ModelParameters:
    """The model of the Section 5 figures (see the module docstring); ``beta`` overrides the paper's β."""
    pd = paper_dimensionless()
    return ModelParameters(lam=pd["lam"], alpha=pd["alpha"], beta=pd["beta"] if beta is None else beta,
                           b1=gains[0], b2=gains[1], tau=tau, F0=F0, feedback_sign=feedback_sign)


def omega_mode(kind: str) -> str:
    """Ω convention of the figures: frozen at the resonance for the hard-forced cases."""
    return "tied" if kind == "primary" else "resonant"


def scaled(p: ModelParameters, kind: str, eps: float) -> dict:
    """Coefficients of Eq. (5) for simulation: the small ones times eps (F0 too for the soft primary)."""
    d = dict(lam=p.lam * eps, alpha=p.alpha * eps, beta=p.beta * eps, b1=p.b1 * eps, b2=p.b2 * eps,
             tau=p.tau, feedback_sign=p.feedback_sign, F0=p.F0 * (eps if kind == "primary" else 1.0))
    return d


@functools.lru_cache(maxsize=64)
def response_curve(kind: str, tau: float, lo: float, hi: float, n: int, feedback_sign: int = FIGURE_SIGN,
                   F0: float = F0_STATED):
    """Frequency response on n detunings in [lo, hi] (cached within a process)."""
    p = figure_params(tau, F0=F0, feedback_sign=feedback_sign)
    return _resonance().frequency_response(kind, np.linspace(lo, hi, n), p, omega=omega_mode(kind))


@functools.lru_cache(maxsize=64)
def marker_sweep(kind: str, tau: float, sigmas: tuple, direction: str, periods: int,
                 initial_amplitude: float = 0.0, feedback_sign: int = FIGURE_SIGN, F0: float = F0_STATED):
    """Simulated amplitudes at the scaled model, detunings given in scaled units (cached)."""
    p = figure_params(tau, F0=F0, feedback_sign=feedback_sign)
    res = sim.simulated_amplitudes(kind, np.array(sigmas) * MARKER_EPS, **scaled(p, kind, MARKER_EPS),
                                   direction=direction, initial_amplitude=initial_amplitude,
                                   periods_transient=periods, periods_measure=MEASURE_PERIODS[kind])
    return res.sigma / MARKER_EPS, res.amplitude[:, 0], res.drift[:, 0]


def _breaks(x, r, stable):
    """Columns of sorted roots as drawable branches: NaN where the root count changes (a fold)."""
    count = np.sum(np.isfinite(r), axis=1)
    change = np.r_[False, count[1:] != count[:-1]]
    r = r.copy()
    r[change] = np.nan
    return x, r, stable


def draw_branches(ax, x, r, stable, colour, label):
    """Stable parts solid, unstable dashed, one line per root column."""
    x, r, stable = _breaks(np.asarray(x), np.asarray(r, dtype=float), np.asarray(stable, dtype=bool))
    first = True
    for j in range(r.shape[1]):
        ys = np.where(stable[:, j], r[:, j], np.nan)
        yu = np.where(~stable[:, j], r[:, j], np.nan)
        ax.plot(x, ys, "-", color=colour, lw=1.6, label=label if first else None)
        ax.plot(x, yu, "--", color=colour, lw=1.1)
        first = False


def _markers(ax, x, amp, drift, colour, up):
    ok = np.isfinite(amp) & (drift < 1e-2 * np.maximum(amp, 1e-12))
    ax.plot(x[ok], amp[ok], "^" if up else "v", mfc="none", mec=colour, ms=6, ls="none")
    if np.any(~ok & np.isfinite(amp)):  # not steady (quasi-periodic or slow): shown, but crossed
        ax.plot(x[~ok], amp[~ok], "x", color=colour, ms=5, ls="none")


def _legend_extra(ax, markers=True):
    from matplotlib.lines import Line2D

    h, _ = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="0.4", ls="--", label="unstable branch")]
    if markers:
        h += [Line2D([], [], marker="^", mfc="none", mec="0.4", ls="none", label=f"DDE, σ up (ε = {MARKER_EPS:g})"),
              Line2D([], [], marker="v", mfc="none", mec="0.4", ls="none", label="DDE, σ down")]
    ax.legend(handles=h, fontsize=7, loc="best", framealpha=0.7)


def _frequency_panel(ax, kind, taus, lo, hi, n, sign, marker_sigmas, periods, F0=F0_STATED, a0=0.0):
    for k, tau in enumerate(taus):
        col = _COLOURS[k]
        fr = response_curve(kind, tau, lo, hi, n, sign, F0)
        draw_branches(ax, fr.sigma, fr.r, fr.stable, col, f"τ = {tau:g}")
        if marker_sigmas is not None:
            for d in ("up", "down"):
                x, a, dr = marker_sweep(kind, tau, tuple(marker_sigmas), d, periods, a0, sign, F0)
                _markers(ax, x, a, dr, col, d == "up")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("σ")
    ax.set_ylabel("r")
    ax.grid(alpha=0.3)
    _legend_extra(ax, marker_sigmas is not None)


def _quality(full):
    return (4001, 13, 4) if full else (801, 7, 2)  # curve points, marker count, transient in 1/eps units


def make_fig13(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 13: primary-resonance frequency response, τ = 0.01 and 0.4, both feedback signs."""
    n, nm, per = _quality(full)
    lo, hi = SIGMA_RANGES["fig13"]
    ms = np.round(np.linspace(-4.5, 2.5, nm), 3)
    fig, axs = new_figure(1, 2, figsize=(11.5, 4.6))
    _frequency_panel(axs[0], "primary", PRIMARY_TAUS, lo, hi, n, FIGURE_SIGN, ms, int(per / MARKER_EPS))
    axs[0].set_title(f"sign of U = {FIGURE_SIGN:+d} (used in Figs. 13-18)", fontsize=9)
    _frequency_panel(axs[1], "primary", PRIMARY_TAUS, lo, hi, n, -FIGURE_SIGN, None, 0)
    axs[1].set_title(f"printed sign {-FIGURE_SIGN:+d}: a_e > 0, theory only", fontsize=9)
    fig.suptitle(f"Fig. 13: primary resonance, paper's λ, α, β; b1, b2 = {GAINS}; F0 = {F0_STATED}", fontsize=10)
    path = save_figure(fig, Path(out_dir) / "fig13.png")
    return [path]


@functools.lru_cache(maxsize=16)
def critical_force_curve(kind: str, lo: float, hi: float, n: int, beta=None, feedback_sign=FIGURE_SIGN):
    """(taus, derived F_c, printed F_c) for the figure's gains (``beta`` None: the paper's)."""
    R = _resonance()
    taus = np.linspace(lo, hi, n)
    p = figure_params(0.0, beta=beta, feedback_sign=feedback_sign)
    derived = R.critical_force_vs_tau(kind, taus, p, omega=omega_mode(kind))
    printed = np.array([R.printed_critical_force(kind, figure_params(t, beta=beta, feedback_sign=feedback_sign),
                                                 omega=omega_mode(kind)) for t in taus])
    return taus, np.asarray(derived, dtype=float), printed


def _critical_figure(out_dir, full, kind, fig_no, key):
    lo, hi = TAU_RANGES[key]
    n = (161 if full else 41) if kind == "primary" else (21 if full else 9)  # superharmonic: ~2-3 s per τ
    fig, ax = new_figure(figsize=(6.4, 4.6))
    notes = []
    for beta, col, lab in ((None, "black", "paper's β"), (0.0, "tab:red", "β = 0 (not the paper's)")):
        taus, fd, fp = critical_force_curve(kind, lo, hi, n, beta)
        if np.any(np.isfinite(fd)):
            ax.plot(taus, fd, "-", color=col, lw=1.6, label=f"derived cusp, {lab}")
        else:
            notes.append(f"{lab}: no cusp (response single-valued for every F0)")
        if np.any(np.isfinite(fp)):
            ax.plot(taus, fp, ":", color=col, lw=1.4, label=f"printed Eq. ({25 if kind == 'primary' else 31}), {lab}")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("τ")
    ax.set_ylabel("$F_c$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"Fig. {fig_no}: critical force against delay, {kind} resonance\n"
                 f"paper's λ, α; b1, b2 = {GAINS}, sign of U = {FIGURE_SIGN:+d}"
                 + "".join(f"\n{t}" for t in notes), fontsize=9)
    return [save_figure(fig, Path(out_dir) / f"fig{fig_no}.png")]


def make_fig14(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 14: primary-resonance critical force against τ."""
    return _critical_figure(out_dir, full, "primary", 14, "fig14")


def make_fig17(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 17: superharmonic critical force against τ."""
    return _critical_figure(out_dir, full, "superharmonic", 17, "fig17")


@functools.lru_cache(maxsize=16)
def tau_curve(kind: str, sigma: float, lo: float, hi: float, n: int, feedback_sign=FIGURE_SIGN):
    p = figure_params(0.0, feedback_sign=feedback_sign)
    return _resonance().amplitude_vs_tau(kind, sigma, np.linspace(lo, hi, n), p, omega=omega_mode(kind))


@functools.lru_cache(maxsize=16)
def tau_markers(kind: str, sigma: float, taus: tuple, periods: int, starts=(0.0, 1.0), feedback_sign=FIGURE_SIGN):
    """Simulated amplitude per τ (independent runs from rest and from a large free oscillation)."""
    out = []
    for tau in taus:
        p = figure_params(tau, feedback_sign=feedback_sign)
        res = sim.simulated_amplitudes(kind, [sigma * MARKER_EPS], **scaled(p, kind, MARKER_EPS),
                                       initial_amplitude=list(starts), periods_transient=periods,
                                       periods_measure=MEASURE_PERIODS[kind])
        out.append((res.amplitude[0], res.drift[0]))
    return np.array(taus), np.array([a for a, _ in out]), np.array([d for _, d in out])


def make_fig15(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 15: primary-resonance amplitude against τ at σ = 0.425 and 0.03."""
    n, nm, per = _quality(full)
    lo, hi = TAU_RANGES["fig15"]
    fig, ax = new_figure(figsize=(6.8, 4.8))
    mt = tuple(np.round(np.linspace(0.2, 2.7, nm + 2), 3))
    for k, s in enumerate(FIG15_SIGMAS):
        col = _COLOURS[k]
        tr = tau_curve("primary", s, lo, hi, n // 4)
        draw_branches(ax, tr.tau, tr.r, tr.stable, col, f"σ = {s:g}")
        taus, amp, dr = tau_markers("primary", s, mt, int(per / MARKER_EPS))
        for j in range(amp.shape[1]):
            _markers(ax, taus, amp[:, j], dr[:, j], col, j == 0)
    ax.axvspan(0.0, 0.4, color="0.9", zorder=0, label="paper's optimum 0 < τ < 0.4")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("τ")
    ax.set_ylabel("r")
    ax.grid(alpha=0.3)
    from matplotlib.lines import Line2D

    h, _ = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="0.4", ls="--", label="unstable branch"),
          Line2D([], [], marker="^", mfc="none", mec="0.4", ls="none", label="DDE from rest"),
          Line2D([], [], marker="v", mfc="none", mec="0.4", ls="none", label="DDE from r = 1")]
    ax.legend(handles=h, fontsize=7, loc="upper left")
    ax.set_title(f"Fig. 15: primary resonance, amplitude against delay\n"
                 f"paper's λ, α, β; b1, b2 = {GAINS}; F0 = {F0_STATED}; sign {FIGURE_SIGN:+d}", fontsize=10)
    return [save_figure(fig, Path(out_dir) / "fig15.png")]


def make_fig16(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 16: superharmonic frequency response, τ = 0.01 and 0.4."""
    n, nm, per = _quality(full)
    lo, hi = SIGMA_RANGES["fig16"]
    ms = np.round(np.linspace(-3.5, 3.5, nm), 3)
    fig, ax = new_figure(figsize=(6.8, 4.8))
    _frequency_panel(ax, "superharmonic", PRIMARY_TAUS, lo, hi, n, FIGURE_SIGN, ms, int(per / 3 / MARKER_EPS))
    ax.set_title(f"Fig. 16: superharmonic resonance (3Ω = 1 + σ, Ω frozen at 1/3 in Λ)\n"
                 f"paper's λ, α, β; b1, b2 = {GAINS}; F0 = {F0_STATED}; sign {FIGURE_SIGN:+d}", fontsize=10)
    return [save_figure(fig, Path(out_dir) / "fig16.png")]


def fig18_window(full: bool = False) -> tuple[float, float]:
    """σ window of Fig. 18: the paper's, widened to hold every fold of the subharmonic branches found in
    σ ∈ [-5, 5] under the figure's sign (computed, so the isola is shown wherever the theory puts it)."""
    lo, hi = SIGMA_RANGES["fig18"]
    p = figure_params(FIG18_TAU)
    folds = [d["sigma"] for d in _resonance().saddle_nodes("subharmonic", p, -5.0, 5.0, n=4001 if full else 2001,
                                                          omega=omega_mode("subharmonic"))]
    if folds:
        lo, hi = min(lo, min(folds)), max(hi, max(folds))
    pad = 0.08 * (hi - lo)
    return lo - pad, hi + pad


def make_fig18(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 18: subharmonic frequency response at τ = 1.52, F0 = 0.2624 (both feedback signs)."""
    n, nm, per = _quality(full)
    lo, hi = fig18_window(full)
    fig, axs = new_figure(1, 2, figsize=(11.5, 4.6))
    for ax, sign in zip(axs, (FIGURE_SIGN, -FIGURE_SIGN)):
        fr = response_curve("subharmonic", FIG18_TAU, lo, hi, n, sign)
        draw_branches(ax, fr.sigma, fr.r, fr.stable, "black", f"τ = {FIG18_TAU:g}")
        ms = np.round(np.linspace(lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo), 2 * nm), 4)
        for d in ("up", "down"):
            x, a, dr = marker_sweep("subharmonic", FIG18_TAU, tuple(ms), d, int(per / 3 / MARKER_EPS), 0.4, sign)
            _markers(ax, x, a, dr, "black", d == "up")
        ax.axvspan(*SIGMA_RANGES["fig18"], color="0.9", zorder=0, label="paper's Fig. 18 window")
        ax.set_xlim(lo, hi)
        ax.set_xlabel("σ")
        ax.set_ylabel("r")
        ax.grid(alpha=0.3)
        _legend_extra(ax)
        ax.set_title(f"sign of U = {sign:+d}" + ("" if sign == FIGURE_SIGN else " (printed)"), fontsize=9)
    fig.suptitle(f"Fig. 18: subharmonic resonance (Ω = 3 + σ, Ω frozen at 3 in Λ), τ = {FIG18_TAU}, "
                 f"F0 = {F0_STATED}; paper's λ, α, β; b1, b2 = {GAINS}\n"
                 "markers: DDE started from a free oscillation r = 0.4 (x: not steady)", fontsize=10, y=1.04)
    return [save_figure(fig, Path(out_dir) / "fig18.png")]


FIGURES = {
    "fig13": make_fig13,
    "fig14": make_fig14,
    "fig15": make_fig15,
    "fig16": make_fig16,
    "fig17": make_fig17,
    "fig18": make_fig18,
}
