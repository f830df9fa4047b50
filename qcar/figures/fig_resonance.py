"""Figs. 13-18: Section 5's frequency responses, critical forces and amplitude against delay.

Curves are the first-order multiple-scales branches of ``qcar.resonance``
(stable solid, unstable dashed); markers are steady-state amplitudes of the
resonant harmonic measured on Eq. (5) itself (``qcar.resonance_sim``).  The
exact periodic responses of Eq. (5) by continuation (``qcar.orbits``) are drawn
beside them: wide translucent at the markers' small coefficients (ε = 0.01, where
they should lie under the theory's curves) and, in a panel of their own, at the
paper's coefficients (ε = 1).  The parameters, and why, are in
``qcar.studies.resonance``, which computes all of them.  For the primary resonance
(Figs. 13-15) and the hard-forced ones (Figs. 16 and 18) the second-order multiple
scales (``qcar.resonance``, ``order=2``; issue 22) is drawn too, dotted, beside first
order and the exact orbits at the paper's coefficients, with each order's measured
error against them (``study.orders_against_exact``) written in the panel.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar.conventions import FIGURE_FEEDBACK_SIGN, FIGURE_GAINS, STATED_FORCING
from qcar.figures import new_figure
from qcar.figures import save_figure
from qcar.studies import resonance as study

_COLOURS = ("black", "tab:red", "tab:blue", "tab:green")


def _breaks(x, r, stable):
    """Columns of sorted roots as drawable branches: NaN where the root count changes (a fold)."""
    count = np.sum(np.isfinite(r), axis=1)
    change = np.r_[False, count[1:] != count[:-1]]
    r = r.copy()
    r[change] = np.nan
    return x, r, stable


def draw_branches(ax, x, r, stable, colour, label, lw=1.6):
    """Stable parts solid, unstable dashed, one line per root column."""
    x, r, stable = _breaks(np.asarray(x), np.asarray(r, dtype=float), np.asarray(stable, dtype=bool))
    first = True
    for j in range(r.shape[1]):
        ys = np.where(stable[:, j], r[:, j], np.nan)
        yu = np.where(~stable[:, j], r[:, j], np.nan)
        ax.plot(x, ys, "-", color=colour, lw=lw, label=label if first else None)
        ax.plot(x, yu, "--", color=colour, lw=0.7 * lw)
        first = False


def draw_second_order(ax, x, r, stable, colour, label=None, lw=1.6):
    """The second-order branches: stable dotted, unstable loosely dotted (beside first order's solid/dashed)."""
    x, r, stable = _breaks(np.asarray(x), np.asarray(r, dtype=float), np.asarray(stable, dtype=bool))
    first = True
    for j in range(r.shape[1]):
        ax.plot(x, np.where(stable[:, j], r[:, j], np.nan), ":", color=colour, lw=lw, label=label if first else None)
        ax.plot(x, np.where(~stable[:, j], r[:, j], np.nan), ls=(0, (1, 4)), color=colour, lw=0.7 * lw)
        first = False


def second_order_curve(tau, lo, hi, n, feedback_sign=FIGURE_FEEDBACK_SIGN, F0=STATED_FORCING, kind="primary"):
    """The second-order frequency response of the figures' model on n detunings in [lo, hi]."""
    from qcar.resonance import frequency_response

    return frequency_response(kind, np.linspace(lo, hi, n), study.figure_model(tau, F0=F0,
                                                                                feedback_sign=feedback_sign),
                              order=2)


def _pct(x) -> str:
    return "–" if not np.isfinite(x) else f"{x:+.0%}".replace("-", "−")


def _errors_text(kind, taus, lo, hi, full, F0):
    """The measured errors of both orders against the exact orbits (``study.orders_against_exact``), one line a τ."""
    lines = [f"error r/r_exact − 1, worst where exact r ≥ {study.ORDERS_BAND:g}×peak:"]
    for tau in taus:
        d = study.orders_against_exact(kind, float(tau), float(lo), float(hi), bool(full), float(F0))
        parts = []
        for order, name in ((1, "1st"), (2, "2nd")):
            e = d[order]
            text = f"{name} {_pct(e['worst'])}"
            if e["missing"] > 0:
                text += f" (no stable branch at {e['missing']:.0%} of it)"
            parts.append(text)
        lines.append(f"τ = {tau:g}: " + ", ".join(parts))
    return "\n".join(lines)


def _second_handle():
    from matplotlib.lines import Line2D

    return Line2D([], [], color="0.3", ls=":", lw=1.6, label="second-order multiple scales (dotted)")


def _exact(ax, kind, tau, lo, hi, eps, colour, full, sign=FIGURE_FEEDBACK_SIGN, F0=STATED_FORCING, label=None):
    """The exact branches at ε over detunings [lo, hi]: wide and translucent at small ε (under the theory's
    curve), bold at ε = 1."""
    from qcar.figures.fig_orbits import draw_branches as draw_exact

    resp = study.exact_response(kind, tau, lo, hi, eps, sign, F0, full)
    wide = eps < 1.0
    draw_exact(ax, resp, colour, label, x=lambda p: float(study.exact_sigma(kind, p, eps)),
               lw=5.0 if wide else 2.4, alpha=0.28 if wide else 1.0)
    return resp


def _exact_handles(eps_small=True, kinds=("fold",)):
    from matplotlib.lines import Line2D

    from qcar.figures.fig_orbits import legend_handles

    h = [Line2D([], [], color="0.4", lw=5, alpha=0.28, label=f"exact, Eq. (5) at ε = {study.MARKER_EPS:g}")] \
        if eps_small else []
    return h + [h_ for h_ in legend_handles(kinds, unstable=False)]


def _paper_panel(ax, kind, taus, lo, hi, n, full, title, F0=STATED_FORCING):
    """Multiple scales (thin) against Eq. (5) itself at the paper's coefficients (ε = 1, bold)."""
    from matplotlib.lines import Line2D

    a, b = (float(study.exact_sigma(kind, w, 1.0)) for w in study.exact_window(kind, lo, hi, 1.0))
    for k, tau in enumerate(taus):
        col = _COLOURS[k]
        fr = study.response_curve(kind, tau, lo, hi, n, FIGURE_FEEDBACK_SIGN, F0)
        draw_branches(ax, fr.sigma, fr.r, fr.stable, col, None, lw=0.9)
        f2 = second_order_curve(tau, lo, hi, n, FIGURE_FEEDBACK_SIGN, F0, kind)
        draw_second_order(ax, f2.sigma, f2.r, f2.stable, col)
        _exact(ax, kind, tau, lo, hi, 1.0, col, full, F0=F0, label=f"τ = {tau:g}")
    ax.axvspan(lo, a, color="0.93", zorder=0)
    if b < hi:
        ax.axvspan(b, hi, color="0.93", zorder=0)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("σ (= kΩ − m at ε = 1)")
    ax.set_ylabel("r, amplitude of the resonant harmonic")
    ax.grid(alpha=0.3)
    h, _ = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="0.3", lw=0.9, label="multiple scales (thin)"),
          Line2D([], [], color="0.3", lw=2.4, label="exact, Eq. (5) at ε = 1 (bold)")]
    h.append(_second_handle())
    h += _exact_handles(False, ("fold", "torus", "period-doubling"))
    ax.legend(handles=h, fontsize=6, loc="best", framealpha=0.7)
    ax.text(0.01, 0.01, _errors_text(kind, taus, lo, hi, full, F0), transform=ax.transAxes, fontsize=6,
            va="bottom", ha="left", bbox=dict(facecolor="white", alpha=0.8, lw=0))
    ax.set_title(title, fontsize=9)


def _markers(ax, x, amp, drift, colour, up):
    ok = study.steady(amp, drift)
    ax.plot(x[ok], amp[ok], "^" if up else "v", mfc="none", mec=colour, ms=6, ls="none")
    if np.any(~ok & np.isfinite(amp)):  # not steady (quasi-periodic or slow): shown, but crossed
        ax.plot(x[~ok], amp[~ok], "x", color=colour, ms=5, ls="none")


def _legend_extra(ax, markers=True, exact=False):
    from matplotlib.lines import Line2D

    h, _ = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="0.4", ls="--", label="unstable branch")]
    if markers:
        h += [Line2D([], [], marker="^", mfc="none", mec="0.4", ls="none",
                     label=f"DDE, σ up (ε = {study.MARKER_EPS:g})"),
              Line2D([], [], marker="v", mfc="none", mec="0.4", ls="none", label="DDE, σ down")]
    if exact:
        h += _exact_handles(True)
    ax.legend(handles=h, fontsize=7, loc="best", framealpha=0.7)


def _frequency_panel(ax, kind, taus, lo, hi, n, sign, marker_sigmas, periods, F0=STATED_FORCING, a0=0.0, full=None):
    for k, tau in enumerate(taus):
        col = _COLOURS[k]
        fr = study.response_curve(kind, tau, lo, hi, n, sign, F0)
        draw_branches(ax, fr.sigma, fr.r, fr.stable, col, f"τ = {tau:g}")
        if full is not None:
            _exact(ax, kind, tau, lo, hi, study.MARKER_EPS, col, full, sign, F0)
        if marker_sigmas is not None:
            for d in ("up", "down"):
                x, a, dr = study.marker_sweep(kind, tau, tuple(marker_sigmas), d, periods, a0, sign, F0)
                _markers(ax, x, a, dr, col, d == "up")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("σ")
    ax.set_ylabel("r")
    ax.grid(alpha=0.3)
    _legend_extra(ax, marker_sigmas is not None, exact=full is not None)


def make_fig13(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 13: primary-resonance frequency response, τ = 0.01 and 0.4, both feedback signs."""
    n, nm, per = study.quality(full)
    lo, hi = study.SIGMA_RANGES["fig13"]
    ms = np.round(np.linspace(*study.FIG13_MARKER_SIGMAS, nm), 3)
    fig, axs = new_figure(1, 3, figsize=(17.0, 4.6))
    _frequency_panel(axs[0], "primary", study.PRIMARY_TAUS, lo, hi, n, FIGURE_FEEDBACK_SIGN, ms,
                     int(per / study.MARKER_EPS), full=full)
    axs[0].set_title(f"sign of U = {FIGURE_FEEDBACK_SIGN:+d} (used in Figs. 13-18)", fontsize=9)
    _frequency_panel(axs[1], "primary", study.PRIMARY_TAUS, lo, hi, n, -FIGURE_FEEDBACK_SIGN, None, 0)
    axs[1].set_title(f"printed sign {-FIGURE_FEEDBACK_SIGN:+d}: a_e > 0, theory only", fontsize=9)
    _paper_panel(axs[2], "primary", study.PRIMARY_TAUS, lo, hi, n, full,
                 f"the paper's coefficients themselves (ε = 1, sign {FIGURE_FEEDBACK_SIGN:+d}); grey: Ω < 0.2")
    fig.suptitle(f"Fig. 13: primary resonance, paper's λ, α, β; b1, b2 = {FIGURE_GAINS}; F0 = {STATED_FORCING}",
                 fontsize=10)
    path = save_figure(fig, Path(out_dir) / "fig13.png")
    return [path]


def exact_critical_points(kind: str, full: bool) -> int:
    """Delays of the exact critical-force curves (each after the first is one cusp followed in τ)."""
    return 17 if full else 7


def _critical_figure(out_dir, full, kind, fig_no, key):
    lo, hi = study.TAU_RANGES[key]
    n = study.critical_force_points(kind, full)
    fig, ax = new_figure(figsize=(6.8, 4.8))
    notes = []
    for beta, col, lab in ((None, "black", "paper's β"), (0.0, "tab:red", "β = 0 (not the paper's)")):
        taus, fd, fp = study.critical_force_curve(kind, lo, hi, n, beta)
        if np.any(np.isfinite(fd)):
            ax.plot(taus, fd, "-", color=col, lw=1.6, label=f"derived cusp, {lab}")
        else:
            notes.append(f"{lab}: no cusp (response single-valued for every F0)")
        if np.any(np.isfinite(fp)):
            ax.plot(taus, fp, ":", color=col, lw=1.4, label=f"printed Eq. ({25 if kind == 'primary' else 31}), {lab}")
        f2 = second_order_critical_force(taus, beta, kind)
        if np.any(np.isfinite(f2)):
            ax.plot(taus, f2, "--", color=col, lw=1.2, label=f"second-order cusp, {lab}")
        elif np.any(np.isfinite(fd)):
            notes.append(f"second order, {lab}: no cusp at the paper's coefficients (it is lost as they grow)")
        if kind != "primary" and np.any(np.isfinite(fd)):
            # hard forcing: F_c is in the same units at every size of the small coefficients; second order is
            # not homogeneous in them, so it is drawn where the exact band is, at the markers' size
            f2s = second_order_critical_force(taus, beta, kind, study.MARKER_EPS)
            if np.any(np.isfinite(f2s)):
                ax.plot(taus, f2s, "--", color="tab:blue", lw=1.4,
                        label=f"second-order cusp at ε = {study.MARKER_EPS:g}, {lab}")
    # Eq. (5) itself: the cusp of the folds by fold continuation, followed in τ
    ne = exact_critical_points(kind, full)
    exact = [(study.MARKER_EPS, 0.0, "tab:red", dict(lw=5.0, alpha=0.28), f"exact at ε = {study.MARKER_EPS:g}, β = 0")]
    if full or kind == "primary":     # the searches that find nothing take tens of seconds: --full only for Fig. 17
        exact.append((1.0, 0.0, "tab:red", dict(lw=2.4, ls="-."), "exact at ε = 1 (paper's λ, α), β = 0"))
    if full:
        exact.append((1.0, None, "black", dict(lw=2.4, ls="-."), "exact at ε = 1, paper's β"))
    for eps, beta, col, style, lab in exact:
        taus, F, _ = study.exact_critical_force_curve(kind, lo, hi, ne, eps, beta)
        if np.any(np.isfinite(F)):
            ax.plot(taus, F, color=col, label=lab, **style)
        else:
            notes.append(f"{lab}: no cusp found (no folds in the frequency responses searched)")
    if not full:
        notes.append("exact at ε = 1 with the paper's β: searched with --full only")
    if kind != "primary":
        notes.append(_cusp_errors_text(kind))
    ax.set_xlim(lo, hi)
    ax.set_xlabel("τ")
    ax.set_ylabel("$F_c$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"Fig. {fig_no}: critical force against delay, {kind} resonance\n"
                 f"paper's λ, α; b1, b2 = {FIGURE_GAINS}, sign of U = {FIGURE_FEEDBACK_SIGN:+d}"
                 + "".join(f"\n{t}" for t in notes), fontsize=8)
    return [save_figure(fig, Path(out_dir) / f"fig{fig_no}.png")]


def _cusp_errors_text(kind) -> str:
    """The measured errors of both orders' cusps against the exact one (``study.cusp_orders``), at two sizes."""
    rows = study.cusp_orders(kind)
    pick = [r for r in rows if r["eps"] == study.MARKER_EPS] + rows[-1:]
    return "β = 0, τ = 0.4, F_c − exact: " + "; ".join(
        f"ε = {r['eps']:g}: 1st {r['first_error']:+.4f}, 2nd {r['second_error']:+.4f}".replace("-", "−") for r in pick)


def second_order_critical_force(taus, beta=None, kind="primary", eps=1.0) -> np.ndarray:
    """The second-order critical force of the resonance ``kind`` at each τ, its small coefficients scaled by ``eps``
    (NaN where it has none)."""
    from qcar.errors import InputError
    from qcar.resonance import critical_force

    out = np.full(len(taus), np.nan)
    for i, tv in enumerate(taus):
        try:
            m = study.scaled(study.figure_model(float(tv), beta=beta), kind, eps)
            out[i] = critical_force(kind, m, order=2).F_critical
        except InputError:
            pass
    return out


def make_fig14(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 14: primary-resonance critical force against τ."""
    return _critical_figure(out_dir, full, "primary", 14, "fig14")


def make_fig17(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 17: superharmonic critical force against τ."""
    return _critical_figure(out_dir, full, "superharmonic", 17, "fig17")


def _second_order_tau_curve(sigma, lo, hi, n):
    from qcar.resonance import amplitude_vs_tau

    return amplitude_vs_tau("primary", sigma, np.linspace(lo, hi, n), study.figure_model(0.0), order=2)


def make_fig15(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 15: primary-resonance amplitude against τ at σ = 0.425 and 0.03 (and Eq. (5) by continuation in τ)."""
    from matplotlib.lines import Line2D

    from qcar.figures.fig_orbits import draw_branches as draw_exact

    n, nm, per = study.quality(full)
    lo, hi = study.TAU_RANGES["fig15"]
    fig, (ax, ax2) = new_figure(1, 2, figsize=(13.0, 4.8))
    mt = tuple(np.round(np.linspace(0.2, 2.7, nm + 2), 3))
    for k, s in enumerate(study.FIG15_SIGMAS):
        col = _COLOURS[k]
        tr = study.tau_curve("primary", s, lo, hi, n // 4)
        draw_branches(ax, tr.tau, tr.r, tr.stable, col, f"σ = {s:g}")
        draw_exact(ax, study.exact_tau_curve(s, study.MARKER_EPS, lo, hi, full), col, lw=5.0, alpha=0.28)
        taus, amp, dr = study.tau_markers("primary", s, mt, int(per / study.MARKER_EPS))
        for j in range(amp.shape[1]):
            _markers(ax, taus, amp[:, j], dr[:, j], col, j == 0)
        draw_branches(ax2, tr.tau, tr.r, tr.stable, col, None, lw=0.9)
        t2 = _second_order_tau_curve(s, lo, hi, n // 4)
        draw_second_order(ax2, t2.tau, t2.r, t2.stable, col)
        draw_exact(ax2, study.exact_tau_curve(s, 1.0, lo, hi, full), col, f"σ = {s:g}", lw=2.4)
    for a in (ax, ax2):
        a.axvspan(0.0, 0.4, color="0.9", zorder=0, label="paper's optimum 0 < τ < 0.4" if a is ax else None)
        a.set_xlim(lo, hi)
        a.set_xlabel("τ")
        a.set_ylabel("r")
        a.grid(alpha=0.3)
    h, _ = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="0.4", ls="--", label="unstable branch"),
          Line2D([], [], marker="^", mfc="none", mec="0.4", ls="none", label="DDE from rest"),
          Line2D([], [], marker="v", mfc="none", mec="0.4", ls="none", label="DDE from r = 1")]
    ax.legend(handles=h + _exact_handles(True, ("torus",)), fontsize=7, loc="upper left")
    ax.set_title(f"Fig. 15: primary resonance, amplitude against delay\n"
                 f"paper's λ, α, β; b1, b2 = {FIGURE_GAINS}; F0 = {STATED_FORCING}; "
                 f"sign {FIGURE_FEEDBACK_SIGN:+d}", fontsize=10)
    h2, _ = ax2.get_legend_handles_labels()
    h2 += [Line2D([], [], color="0.3", lw=0.9, label="multiple scales (thin)"), _second_handle(),
           Line2D([], [], color="0.3", lw=2.4, label="exact, Eq. (5) at ε = 1 (bold), Ω = 1 + σ")]
    ax2.legend(handles=h2 + _exact_handles(False, ("torus",)), fontsize=7, loc="upper left")
    ax2.set_title("the paper's coefficients themselves (ε = 1)", fontsize=9)
    return [save_figure(fig, Path(out_dir) / "fig15.png")]


def make_fig16(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 16: superharmonic frequency response, τ = 0.01 and 0.4."""
    n, nm, per = study.quality(full)
    lo, hi = study.SIGMA_RANGES["fig16"]
    ms = np.round(np.linspace(*study.FIG16_MARKER_SIGMAS, nm), 3)
    fig, (ax, ax2) = new_figure(1, 2, figsize=(12.5, 4.8))
    _frequency_panel(ax, "superharmonic", study.PRIMARY_TAUS, lo, hi, n, FIGURE_FEEDBACK_SIGN, ms,
                     int(per / 3 / study.MARKER_EPS), full=full)
    ax.set_title(f"Fig. 16: superharmonic resonance (3Ω = 1 + σ, Ω frozen at 1/3 in Λ)\n"
                 f"paper's λ, α, β; b1, b2 = {FIGURE_GAINS}; F0 = {STATED_FORCING}; "
                 f"sign {FIGURE_FEEDBACK_SIGN:+d}", fontsize=10)
    w = study.EXACT_OMEGA_LIMITS["superharmonic"]
    _paper_panel(ax2, "superharmonic", study.PRIMARY_TAUS, lo, hi, n, full,
                 f"the paper's coefficients themselves (ε = 1); grey: Ω outside [{w[0]:g}, {w[1]:g}]")
    return [save_figure(fig, Path(out_dir) / "fig16.png")]


def make_fig18(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 18: subharmonic frequency response at τ = 1.52, F0 = 0.2624 (both feedback signs)."""
    n, nm, per = study.quality(full)
    lo, hi = study.fig18_window(full)
    fig, axs = new_figure(1, 3, figsize=(17.0, 4.6))
    for ax, sign in zip(axs, (FIGURE_FEEDBACK_SIGN, -FIGURE_FEEDBACK_SIGN)):
        fr = study.response_curve("subharmonic", study.FIG18_TAU, lo, hi, n, sign)
        draw_branches(ax, fr.sigma, fr.r, fr.stable, "black", f"τ = {study.FIG18_TAU:g}")
        if sign == FIGURE_FEEDBACK_SIGN:
            _exact(ax, "subharmonic", study.FIG18_TAU, lo, hi, study.MARKER_EPS, "black", full, sign)
        ms = np.round(np.linspace(lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo), 2 * nm), 4)
        for d in ("up", "down"):
            x, a, dr = study.marker_sweep("subharmonic", study.FIG18_TAU, tuple(ms), d,
                                          int(per / 3 / study.MARKER_EPS), 0.4, sign)
            _markers(ax, x, a, dr, "black", d == "up")
        ax.axvspan(*study.SIGMA_RANGES["fig18"], color="0.9", zorder=0, label="paper's Fig. 18 window")
        ax.set_xlim(lo, hi)
        ax.set_xlabel("σ")
        ax.set_ylabel("r")
        ax.grid(alpha=0.3)
        _legend_extra(ax, exact=sign == FIGURE_FEEDBACK_SIGN)
        ax.set_title(f"sign of U = {sign:+d}" + ("" if sign == FIGURE_FEEDBACK_SIGN else " (printed)"), fontsize=9)
    axs[2].axvspan(*study.SIGMA_RANGES["fig18"], color="0.9", zorder=0)
    _paper_panel(axs[2], "subharmonic", (study.FIG18_TAU,), lo, hi, n, full,
                 f"the paper's coefficients themselves (ε = 1, sign {FIGURE_FEEDBACK_SIGN:+d}); shaded: the paper's "
                 "window")
    fig.suptitle(f"Fig. 18: subharmonic resonance (Ω = 3 + σ, Ω frozen at 3 in Λ), τ = {study.FIG18_TAU}, "
                 f"F0 = {STATED_FORCING}; paper's λ, α, β; b1, b2 = {FIGURE_GAINS}\n"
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
