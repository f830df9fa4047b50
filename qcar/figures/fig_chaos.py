"""Section 4's chaos claim tested three ways (``chaos_section4.png``), drawn from ``qcar.studies.chaos``.

One column per car (no feedback; Fig. 10's gains), F0 on the horizontal axis of every panel, the Melnikov
threshold F0c (re-derived, and Eq. (14) as printed) as vertical lines:

* top: the safe basin — its fraction, the boundary dimension 2 − α from the uncertainty exponent, and the
  exponent α_b of the basin entropy's resolution dependence S_b ∝ ε^α_b (1 smooth, < 1 fractal);
* middle: the boundary basin entropy S_bb of the three-outcome basin, with log 2 (above it: fractal);
* bottom: the largest Lyapunov exponent of every bounded motion (dots: the sweep; small dots: the fine
  scan where the bounded motions die), 0 marked, the F0 with a chaotic attractor shaded.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from qcar.figures import new_figure, save_figure


def _vlines(ax, case):
    s = case.sweep
    ax.axvline(s.F0c, color="C3", lw=1.2, label=f"$F_{{0c}}$ re-derived = {s.F0c:.3f}")
    if np.isfinite(s.F0c_printed):
        ax.axvline(s.F0c_printed, color="C3", lw=1.0, ls="--", label=f"$F_{{0c}}$ Eq. (14) printed = "
                                                                     f"{s.F0c_printed:.3f}")


def figure(cases, path: Path) -> Path:
    from qcar.studies.chaos import LOG2

    fig, axs = new_figure(3, len(cases), figsize=(6.2 * len(cases), 10.5), squeeze=False, sharex="col")
    for col, case in enumerate(cases):
        s = case.sweep
        rows = case.rows
        F0 = np.array([r.F0 for r in rows])
        top, mid, bot = axs[:, col]
        top.plot(s.F0, s.safe_fraction, "o-", color="k", ms=3, label="safe fraction")
        top.plot(s.F0, s.uncertainty_dimension - 1, "s-", color="C0", ms=3,
                 label=r"$2-\alpha-1$ (uncertainty exponent; 0: smooth)")
        top.plot(F0, [1 - r.entropy_exponent for r in rows], "^-", color="C2", ms=3,
                 label=r"$1-\alpha_b$ (basin entropy $S_b \propto \varepsilon^{\alpha_b}$; 0: smooth)")
        top.axhline(0, color="0.7", lw=0.8)
        top.set_ylabel("safe basin")
        m = case.model
        top.set_title(f"{case.label}: $b_1$ = {m.b1:g}, $b_2$ = {m.b2:g}, τ = {m.tau:g}, Ω = {m.Omega:g}, "
                      f"sign {m.feedback_sign:+d}", fontsize=9)
        mid.plot(F0, [r.S_bb for r in rows], "o-", color="C4", ms=3, label=r"$S_{bb}$ (three outcomes)")
        mid.plot(F0, [r.S_b for r in rows], "v-", color="C5", ms=3, label=r"$S_b$")
        mid.axhline(LOG2, color="0.4", lw=1.0, ls=":", label="log 2 (above: fractal, Daza et al.)")
        mid.set_ylabel("basin entropy")
        for group, colour, size in ((rows, "k", 5), (case.fine, "C1", 3)):
            for r in group:
                if r.lyapunov:
                    bot.plot(np.full(len(r.lyapunov), r.F0), r.lyapunov, ".", color=colour, ms=size)
        lo, hi = case.chaotic_window()
        if math.isfinite(lo):
            bot.axvspan(lo - 0.002, hi + 0.002, color="C3", alpha=0.2, label=f"chaotic attractor, F0 {lo:g}–{hi:g}")
        last = case.first("none")
        if math.isfinite(last):
            bot.axvline(last, color="0.3", lw=1.0, ls="-.", label=f"nothing stays bounded from F0 = {last:g}")
        bot.axhline(0, color="0.5", lw=0.8)
        bot.plot([], [], "k.", label="bounded motions (sweep)")
        bot.plot([], [], ".", color="C1", label="bounded motions (fine scan)")
        bot.set_ylabel("largest Lyapunov exponent")
        bot.set_xlabel(r"forcing amplitude $F_0$ (Ω = 0.8)")
        for ax in (top, mid, bot):
            _vlines(ax, case)
            ax.grid(alpha=0.3)
        right = bool(case.fine) and case.fine[0].F0 > 0.5 * (s.F0[0] + s.F0[-1])
        if case.fine:
            # the fine scan, where the bounded motions die, is a few hundredths of F0 wide: a zoom on it
            ins = bot.inset_axes([0.08 if right else 0.58, 0.1, 0.36, 0.42])
            for r in case.fine:
                if r.lyapunov:
                    ins.plot(np.full(len(r.lyapunov), r.F0), r.lyapunov, ".", color="C1", ms=3)
            if math.isfinite(lo):
                ins.axvspan(lo - 0.0005, hi + 0.0005, color="C3", alpha=0.2)
            ins.axhline(0, color="0.5", lw=0.8)
            ins.set_xlim(case.fine[0].F0 - 0.002, case.fine[-1].F0 + 0.002)
            ins.tick_params(labelsize=6)
            ins.set_title("fine scan", fontsize=7)
        for ax in (top, mid):
            ax.legend(fontsize=6.5, loc="best")
        bot.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    res = cases[0].resolution
    fig.suptitle("Section 4: is the Melnikov region chaotic? Basin erosion and fractality, basin entropy, and the "
                 f"Lyapunov exponents of the bounded motions\n(basins {res['grid']}², exponents to t = "
                 f"{res['t_end']:g} after {res['transient']:g})", fontsize=10)
    save_figure(fig, path)
    return path


def make(out_dir: Path, full: bool = False) -> list[Path]:
    """Draw ``chaos_section4.png`` from ``qcar.studies.chaos.section4`` (shared with the report)."""
    from qcar.studies.chaos import section4

    return [figure(section4(full), Path(out_dir) / "chaos_section4.png")]


FIGURES = {"chaos": make}
