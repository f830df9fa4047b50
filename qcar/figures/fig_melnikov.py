"""Figs. 4-6 of Section 4: the phase portrait, the region without horseshoes, F0c against τ."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar.figures import new_figure
from qcar.figures import save_figure
from qcar.io import writable_dir


def fig4(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 4: phase portrait of the unperturbed system, separatrices and saddles on [−3, 3]²."""
    from generated import melnikov as gen
    from qcar.model import call
    from qcar.studies.melnikov import paper_model

    out_dir = writable_dir(out_dir)
    model = paper_model()
    lam, a = model.lam, model.saddle_distance
    n = 601 if full else 241
    g = np.linspace(-3, 3, n)
    Y1, Y2 = np.meshgrid(g, g)
    H = call(gen.hamiltonian, model, y1=Y1, y2=Y2)
    level = float(call(gen.hamiltonian, model, y1=a, y2=0.0))
    fig, ax = new_figure(figsize=(6, 6))
    levels = np.concatenate([np.linspace(0.02, level, 7)[:-1], level + np.array([0.05, 0.15, 0.4, 1.0, 2.5])])
    ax.contour(Y1, Y2, H, levels=np.sort(np.concatenate([levels, -np.array([0.5, 2, 5, 10])])),
               colors="0.55", linewidths=0.7)
    t = np.linspace(-12, 12, 801)
    y1, y2 = call(gen.heteroclinic_orbit, model, t=t)
    for sgn in (1, -1):
        ax.plot(sgn * y1, sgn * y2, color="C3", lw=1.8,
                label="heteroclinic orbits, $H=-1/(4\\lambda)$" if sgn == 1 else None)
    ax.contour(Y1, Y2, H, levels=[level], colors="C3", linewidths=1.0, linestyles="--")
    ax.plot([-a, a], [0, 0], "o", color="C0", ms=7, label="saddles A, B")
    ax.plot([0], [0], "s", color="C2", ms=6, label="centre O")
    ax.set_xlim(-3, 3)
    ax.set_ylim(-3, 3)
    ax.set_xlabel("$y_1$")
    ax.set_ylabel("$y_2$")
    ax.set_title(f"Fig. 4: phase portrait, $\\varepsilon=0$, $\\lambda={lam:g}$")
    ax.legend(loc="upper right", fontsize=8)
    path = save_figure(fig, out_dir / "fig4.png")
    return [path]


def _convention_label(formula, sign):
    u = "U=+(b_1y_\\tau+b_2\\dot y_\\tau)" if sign == 1 else "U=-(b_1y_\\tau+b_2\\dot y_\\tau)"
    if formula == "re-derived":
        return f"re-derived, ${u}$" + (" (Eq. (5))" if sign == 1 else "")
    return "Eq. (14) as printed" + ("" if sign == 1 else ", gains flipped")


def fig5(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 5: where F0 < F0c in (b1, b2) for τ = 0.4, F0 = 0.255, Ω = 0.8 (no horseshoes: area I)."""
    from qcar.paper import FIG5
    from qcar.studies.melnikov import CONVENTIONS, fig5_region

    out_dir = writable_dir(out_dir)
    b1, b2, f0cs = fig5_region(451 if full else 181)
    B2, B1 = np.meshgrid(b2, b1)
    tau, F0, Om = FIG5["tau"], FIG5["F0"], FIG5["Omega"]
    fig, axes = new_figure(1, len(CONVENTIONS), figsize=(4.2 * len(CONVENTIONS), 5), sharey=True)
    for ax, (formula, sign) in zip(axes, CONVENTIONS):
        f0c = f0cs[formula, sign]
        ax.contourf(B2, B1, (f0c > F0).astype(float), levels=[-0.5, 0.5, 1.5], colors=["#f4c7c3", "#c9e4c5"])
        ax.contour(B2, B1, f0c, levels=[F0], colors="k", linewidths=1.2)
        ax.set_title(_convention_label(formula, sign), fontsize=9)
        ax.set_xlabel("$b_2$ ($\\beta_2$ in the paper)")
        ax.set_xlim(-1, 1)
        ax.set_ylim(-2.4, 2.1)
        ax.set_yticks(np.arange(-2.4, 2.11, 0.5))
    axes[0].set_ylabel("$b_1$ ($\\beta_1$ in the paper)")
    axes[0].text(0.03, 0.97, "green: $F_{0c}>F_0$, no horseshoes (area I)\nred: horseshoes possible (area II)",
                 transform=axes[0].transAxes, fontsize=7, va="top")
    fig.suptitle(f"Fig. 5: region without horseshoes, $\\tau={tau}$, $F_0={F0}$, $\\Omega={Om}$ "
                 "(black: $F_{0c}=F_0$)")
    fig.tight_layout()
    return [save_figure(fig, out_dir / "fig5.png")]


def fig6(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 6: F0c against τ ∈ [0, 1] (the paper states no gains), the trials and the search map."""
    from qcar.paper import FIG6_AXIS
    from qcar.studies.melnikov import CONVENTIONS, FIG6_TRIALS, fig6_search
    from qcar.studies.melnikov import curve as threshold_curve

    out_dir = writable_dir(out_dir)
    taus = np.linspace(0, 1, 401 if full else 101)
    styles = {("re-derived", 1): "C1-", ("re-derived", -1): "C0-", ("printed Eq. (14)", 1): "C3--",
              ("printed Eq. (14)", -1): "C2--"}

    def curve(formula, sign, b1, b2):
        return threshold_curve(formula, sign, b1, b2, taus)

    paths = []
    # the gains of Figs. 8-11, the pair the paper uses most, under every convention
    fig, ax = new_figure(figsize=(7, 4.8))
    b1, b2 = FIG6_TRIALS[0][1:]
    for formula, sign in CONVENTIONS:
        ax.plot(taus, curve(formula, sign, b1, b2), styles[formula, sign], lw=1.8,
                label=_convention_label(formula, sign))
    ax.plot(taus, curve("re-derived", 1, 0.0, 0.0), "k:", lw=1, label="no feedback ($b_1=b_2=0$)")
    ax.axhspan(*FIG6_AXIS, color="0.92", zorder=0, label="the paper's $F_{0c}$ axis range")
    ax.set_xlabel("$\\tau$")
    ax.set_ylabel("$F_{0c}$")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 0.85)
    ax.set_title(f"Fig. 6: $F_{{0c}}$ against $\\tau$, $b_1={b1}$, $b_2={b2}$ (assumed), $\\Omega=0.8$")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    paths.append(save_figure(fig, out_dir / "fig6.png"))

    # every gain pair the paper names
    trials = FIG6_TRIALS[:-1]
    fig, axes = new_figure(1, len(trials), figsize=(5 * len(trials), 4.2), sharey=True)
    for ax, (label, b1, b2) in zip(axes, trials):
        for formula, sign in CONVENTIONS:
            ax.plot(taus, curve(formula, sign, b1, b2), styles[formula, sign], label=_convention_label(formula, sign))
        ax.axhspan(*FIG6_AXIS, color="0.92", zorder=0)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("$\\tau$")
        ax.set_xlim(0, 1)
    axes[0].set_ylabel("$F_{0c}$")
    axes[0].legend(fontsize=7)
    fig.suptitle("Fig. 6 trials: the gains named in Section 4, every convention ($\\Omega=0.8$; grey: Fig. 6's axis)")
    fig.tight_layout()
    paths.append(save_figure(fig, out_dir / "fig6_trials.png"))

    # the search over the gain window of Fig. 5, which is also the sign map of the claim
    res = fig6_search()
    fig, axes = new_figure(1, len(res["cases"]), figsize=(4.2 * len(res["cases"]), 5), sharey=True)
    colors = ["#eeeeee", "#f6d28b", "#9ecae1", "#3182bd"]
    for ax, case in zip(axes, res["cases"]):
        code = case["decreasing"].astype(int) * 2 + case["in_window"].astype(int)
        ax.pcolormesh(res["b2"], res["b1"], code, cmap=_listed(colors), vmin=-0.5, vmax=3.5, shading="nearest")
        for label, b1, b2 in trials:
            ax.plot(b2, b1, "k+", ms=9)
            ax.annotate(label.split(" (")[1].rstrip(")"), (b2, b1), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
        ax.set_title(_convention_label(case["formula"], case["feedback_sign"]) +
                     f"\n{case['n_both']} of {res['n_gains']} gains Fig. 6-like", fontsize=8)
        ax.set_xlabel("$b_2$")
    axes[0].set_ylabel("$b_1$")
    import matplotlib.patches as mpatches

    fig.legend(handles=[mpatches.Patch(color=c, label=t) for c, t in zip(colors, (
        "not decreasing, leaves [0.3,0.75]", "inside [0.3,0.75], not decreasing",
        "decreasing (delay lowers F0c), leaves [0.3,0.75]", "decreasing and inside [0.3,0.75] (Fig. 6-like)"))],
        loc="lower center", ncol=4, fontsize=8)
    fig.suptitle("Fig. 6 search and claim 2: does $F_{0c}(\\tau)$ decrease on $\\tau\\in[0,1]$ "
                 "and stay in Fig. 6's axis range? ($\\Omega=0.8$)")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    paths.append(save_figure(fig, out_dir / "fig6_search.png"))
    return paths


def _listed(colors):
    from matplotlib.colors import ListedColormap

    return ListedColormap(colors)


FIGURES = {"fig4": fig4, "fig5": fig5, "fig6": fig6}
