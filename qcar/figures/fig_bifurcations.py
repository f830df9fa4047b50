"""Beyond Section 5's first order: the primary resonance's exact bifurcation set in (Ω, F0) beside the first-order
folds, and the cycles born at Hopf points with their fold of cycles (``qcar.studies.bifurcations``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar.figures import new_figure, save_figure

STYLE = {"fold": ("tab:blue", "-"), "symmetry-breaking": ("tab:green", "-"), "period-doubling": ("tab:red", "-"),
         "torus": ("tab:purple", "-")}
"""Colour and line of each kind of curve."""

MARKERS = {"cusp": ("k", "^"), "fold-flip": ("tab:orange", "s"), "1:1 resonance": ("tab:purple", "D"),
           "1:2 resonance": ("tab:purple", "s"), "1:3 resonance": ("tab:purple", "v"),
           "1:4 resonance": ("tab:purple", "<"), "fold-torus": ("tab:brown", "o"), "flip-torus": ("tab:brown", "s")}
"""Marker of each codimension-two point (others: a black star)."""


def bifurcation_set_figure(bset, theory=None, *, labels=("Ω", "$F_0$"), title=None, car=None):
    """The curves of a ``qcar.orbits.bifset.BifurcationSet`` in its two coefficients, codimension-two points marked,
    with ``theory`` (``qcar.studies.bifurcations.TheoryFolds``) drawn beside them (or its absence stated); ``car``
    (a ``qcar.vehicle.Car``) adds the car's units on the secondary axes for (Ω, F0)."""
    fig, (ax, zoom) = new_figure(1, 2, figsize=(13.0, 5.4))
    for a in (ax, zoom):
        _draw_set(a, bset, theory if a is ax else None)
    (x0, x1), (y0, y1) = bset.box
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    pts = np.array([[p.p1, p.p2] for c in bset.curves for p in c.points])
    if pts.size:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.06 * np.maximum(hi - lo, 1e-3 * np.array([x1 - x0, y1 - y0]))
        zoom.set_xlim(max(x0, lo[0] - pad[0]), min(x1, hi[0] + pad[0]))
        zoom.set_ylim(max(y0, lo[1] - pad[1]), min(y1, hi[1] + pad[1]))
        zoom.set_title("the same, zoomed to the curves", fontsize=9)
    else:
        zoom.set_title("no curve in the box", fontsize=9)
    for a in (ax, zoom):
        a.set_xlabel(labels[0])
        a.set_ylabel(labels[1])
        a.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(title or f"bifurcation set of the {bset.kind} response (exact periodic orbits, Floquet-confirmed)",
                 fontsize=9)
    if car is not None and tuple(bset.names) == ("Omega", "F0"):
        for a in (ax, zoom):
            top = a.secondary_xaxis("top", functions=(car.hz, car.model_frequency))
            top.set_xlabel("road frequency (Hz)", fontsize=8)
    return fig


def _draw_set(ax, bset, theory):
    seen = set()
    for c in bset.curves:
        colour, ls = STYLE[c.kind]
        x = np.array([p.p1 for p in c.points])
        y = np.array([p.p2 for p in c.points])
        ax.plot(x, y, ls, color=colour, lw=1.6, label=f"{c.kind} curve" if c.kind not in seen else None)
        seen.add(c.kind)
    marked = set()
    for _, p in bset.special_points():
        colour, mk = MARKERS.get(p.label, ("k", "*"))
        ax.plot([p.p1], [p.p2], mk, color=colour, ms=8, mec="k", mew=0.6,
                label=p.label if p.label not in marked else None, zorder=5)
        marked.add(p.label)
    if theory is not None:
        if theory.rows:
            rows = np.array(theory.rows)
            ax.plot(rows[:, 1], rows[:, 0], "x", color="0.35", ms=4, label="first-order folds (multiple scales)")
        else:
            ax.text(0.02, 0.98, "first order (multiple scales): no fold at any $F_0$ of the box —\n"
                    + (theory.reason or "the response is single-valued"), transform=ax.transAxes, va="top",
                    ha="left", fontsize=7, color="0.3", bbox={"fc": "white", "ec": "0.7", "alpha": 0.9})


def make_bifurcation_set(out_dir: Path, full: bool = False) -> list[Path]:
    """The primary resonance's bifurcation set at the paper's resonance coefficients beside first order."""
    from qcar.studies import bifurcations as study

    ps = study.paper_set(full)
    m = ps.model
    fig = bifurcation_set_figure(
        ps.set, ps.theory,
        title=(f"primary resonance, exact: the paper's car, b1, b2 = {m.b1:g}, {m.b2:g}, τ = {m.tau:g}, sign of U "
               f"{m.feedback_sign:+d}\n(curves of exact orbits whose critical multiplier the Floquet monodromy "
               "confirms; marks: codimension-two points)"))
    return [save_figure(fig, Path(out_dir) / "bifurcation_set.png")]


def make_hopf_cycles(out_dir: Path, full: bool = False) -> list[Path]:
    """The cycles born at the Hopf points of the hardening example in b1, with its fold of cycles on the chart."""
    from qcar.figures.fig_stability import cycles_figure
    from qcar.studies import bifurcations as study

    cs = study.cycles_study(full)
    fig = cycles_figure(list(cs.branches), list(cs.starts), "b1", folds=list(cs.folds), model=cs.model)
    m = cs.model
    fig.suptitle(f"cycles born at Hopf (F0 = 0) and the fold of cycles: λ = {m.lam:g}, α = {m.alpha:g}, "
                 f"β = {m.beta:g}, τ = {m.tau:g}, sign {m.feedback_sign:+d} (docs/stability.md's example)",
                 fontsize=9)
    return [save_figure(fig, Path(out_dir) / "hopf_cycles.png")]


FIGURES = {"bifurcation_set": make_bifurcation_set, "hopf_cycles": make_hopf_cycles}
