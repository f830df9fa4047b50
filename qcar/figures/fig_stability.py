"""Fig. 3: stability boundaries in the (b1, b2) plane for several delays (Section 3).

The paper's Fig. 3 shows "stability boundary ... for various values of
time-delay" with illegible delays; qcar draws τ = 0.1, 0.4, 0.8, 1.2
(``qcar.studies.stability.FIGURE_DELAYS``, which also computes the charts).  Two files:

* ``fig3.png`` — the stable sets for those delays, shaded, under the paper's
  α ≈ −0.0403 (left; the origin b1 = b2 = 0 is then unstable for every τ), and,
  for contrast only, under α = +0.0403 (right, clearly labelled: not the
  paper's value);
* ``fig3_regions.png`` — one panel per delay (paper's α): every D-subdivision
  curve (Eq. (10) dashed, Eq. (12) solid), each region coloured and labelled
  with its number of right-half-plane roots (argument principle), and the grid
  of spectral rightmost-root computations that checks the labels (dots agree,
  red crosses disagree).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar.figures import new_figure
from qcar.figures import save_figure

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def _on_stable_edge(ch, curve):
    """Points of a D-subdivision curve with a stable grid cell on one side (NaN elsewhere).

    The outline drawn is then the exact curve of Eq. (10) or (12), and which
    pieces of it bound the stable set is read off the argument-principle counts.
    """
    h1 = ch.b1[1] - ch.b1[0]
    h2 = ch.b2[1] - ch.b2[0]
    xy = curve.points[:, :2]
    nrm = curve.normals()
    edge = np.zeros(len(xy), dtype=bool)
    for side in (-1.5, 1.5):
        q = xy + side * nrm * np.array([h1, h2])
        i1 = np.rint((q[:, 0] - ch.b1[0]) / h1).astype(int)
        i2 = np.rint((q[:, 1] - ch.b2[0]) / h2).astype(int)
        ok = (i1 >= 0) & (i1 < ch.b1.size) & (i2 >= 0) & (i2 < ch.b2.size)
        edge[ok] |= ch.stable_mask[i2[ok], i1[ok]]
    out = xy.copy()
    out[~edge] = np.nan
    return out


def _overlay(ax, charts):
    """Shade each chart's stable set and outline its edge, one colour per delay."""
    from matplotlib.patches import Patch

    handles = []
    for k, ch in enumerate(charts):
        col = _COLOURS[k % len(_COLOURS)]
        m = ch.stable_mask.astype(float)
        if m.any():
            ax.contourf(ch.b1, ch.b2, m, levels=[0.5, 1.5], colors=[col], alpha=0.25)
            for cv in ch.curves:
                xy = _on_stable_edge(ch, cv)
                ax.plot(xy[:, 0], xy[:, 1], color=col, lw=1.8)
        label = f"τ = {ch.tau:g}: area {ch.stable_area:.2f}" + (" (box-limited)" if ch.stable_touches_box else "")
        handles.append(Patch(facecolor=col, alpha=0.4, edgecolor=col, label=label))
    ax.set_xlim(*charts[0].b1_range)
    ax.set_ylim(*charts[0].b2_range)
    ax.set_xlabel("$b_1$ (delayed displacement gain)")
    ax.set_ylabel("$b_2$ (delayed velocity gain)")
    ax.axhline(0, color="0.8", lw=0.6, zorder=0)
    ax.axvline(0, color="0.8", lw=0.6, zorder=0)
    ax.plot([0], [0], "k+", ms=9)
    ax.legend(handles=handles, loc="lower right", fontsize=8, title="stable (no root with Re μ ≥ 0)",
              title_fontsize=8)


def _labelled(ax, ch):
    """All D-subdivision curves, regions coloured by root count, spectral check marks."""
    from matplotlib.colors import BoundaryNorm, ListedColormap

    top = int(max(ch.unstable_counts.max(), 1))
    base = ["#d9f2d9"] + [c for c in ("#fde0c5", "#f9c0a0", "#f4a582", "#e7826b", "#d6604d", "#b2182b")]
    cmap = ListedColormap((base * ((top + 1) // len(base) + 1))[: top + 1])
    norm = BoundaryNorm(np.arange(-0.5, top + 1.5), cmap.N)
    ax.pcolormesh(ch.b1, ch.b2, ch.unstable_counts, cmap=cmap, norm=norm, shading="nearest")
    span = min(ch.b1_range[1] - ch.b1_range[0], ch.b2_range[1] - ch.b2_range[0])
    for cv in ch.curves:
        style = dict(color="k", lw=1.0, ls="--") if cv.kind == "static" else dict(color="k", lw=1.2)
        ax.plot(cv.points[:, 0], cv.points[:, 1], **style)
        # arrows towards the side with more unstable roots, from the implicit-derivative crossing sign
        nrm = cv.normals()
        inside = ((cv.points[:, 0] > ch.b1_range[0]) & (cv.points[:, 0] < ch.b1_range[1])
                  & (cv.points[:, 1] > ch.b2_range[0]) & (cv.points[:, 1] < ch.b2_range[1])
                  & (cv.crossing != 0))
        idx = np.flatnonzero(inside)
        for k in idx[np.linspace(0, idx.size - 1, 4).astype(int)[1:-1]] if idx.size > 8 else []:
            d = np.sign(cv.crossing[k]) * nrm[k] * 0.07 * span
            ax.annotate("", xy=cv.points[k, :2] + d, xytext=cv.points[k, :2],
                        arrowprops=dict(arrowstyle="->", color="navy", lw=1.3))
            ax.text(*(cv.points[k, :2] + 1.45 * d), f"+{abs(cv.crossing[k])}", color="navy", fontsize=8,
                    ha="center", va="center")
    for r in ch.regions:
        if r["cells"] >= 0.002 * ch.unstable_counts.size:
            ax.text(*r["point"], str(r["unstable_roots"]), ha="center", va="center", fontsize=11,
                    fontweight="bold" if r["unstable_roots"] == 0 else "normal", zorder=5,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.5", lw=0.5))
    checked = ch.spectral_check
    bad = np.array(checked.get("disagreements", []), dtype=float).reshape(-1, 4)
    pts = np.array(checked.get("checked", []), dtype=float).reshape(-1, 2)
    if pts.size:
        ax.plot(pts[:, 0], pts[:, 1], ".", color="0.25", ms=3)
    if bad.size:
        ax.plot(bad[:, 0], bad[:, 1], "x", color="red", ms=7, mew=2)
    ax.set_xlim(*ch.b1_range)
    ax.set_ylim(*ch.b2_range)
    ax.set_xlabel("$b_1$")
    ax.set_ylabel("$b_2$")
    ax.set_title(f"τ = {ch.tau:g}: spectral check {checked['agree']}/{checked['points']} agree", fontsize=10)


def _controller_axes(ax, vehicle):
    """The gains as a car's controller on the opposite axes: Kp (N/m) on top, Kd (N s/m) on the right (the inverse
    of its control map, ``qcar.vehicle.Vehicle.controller``)."""
    top = ax.secondary_xaxis("top", functions=(lambda b1: vehicle.controller(b1, 0.0)[0],
                                               lambda kp: kp / vehicle.controller(1.0, 0.0)[0]))
    top.set_xlabel("Kp (N/m, the car's units)", fontsize=8)
    right = ax.secondary_yaxis("right", functions=(lambda b2: vehicle.controller(0.0, b2)[1],
                                                   lambda kd: kd / vehicle.controller(0.0, 1.0)[1]))
    right.set_ylabel("Kd (N s/m, the car's units)", fontsize=8)
    for side in (top, right):
        side.tick_params(labelsize=7)
    ax.figure.subplots_adjust(top=0.8)        # the title above the top axis's label


def draw_charts(charts, title="Stability chart of Eq. (9)", mark=None, vehicle=None):
    """One overlay panel of the stable sets of ``charts`` (for ``qcar stability chart --png``).

    ``mark``: a gain pair (b1, b2) to mark, e.g. a car's own controller. ``vehicle``: a
    :class:`qcar.vehicle.Vehicle`, whose controller's units (Kp, Kd) are drawn beside the gains.
    """
    fig, ax = new_figure(figsize=(6.4, 5.6))
    _overlay(ax, charts)
    if vehicle is not None:
        _controller_axes(ax, vehicle)
    if mark is not None:
        star, = ax.plot([mark[0]], [mark[1]], "k*", ms=12)
        old = ax.get_legend()
        handles = list(old.legend_handles) if old is not None else []
        labels = [t.get_text() for t in old.get_texts()] if old is not None else []
        ax.legend(handles + [star], labels + [f"(b1, b2) = ({mark[0]:.3g}, {mark[1]:.3g})"], fontsize=8, loc="best")
    a = charts[0].alpha
    ax.set_title(f"{title}, α = {a:.4g}, feedback sign {charts[0].feedback_sign:+d}", fontsize=10)
    return fig


def make_fig3(out_dir: Path, full: bool = False) -> list[Path]:
    """Draw Fig. 3 (stable sets for several delays) and its region-by-region check.

    Parameters
    ----------
    out_dir : Path
        Output directory.
    full : bool
        Finer grids (401 points per axis, 13² spectral checks) instead of 161 and 7².

    Returns
    -------
    list of Path
        ``fig3.png`` and ``fig3_regions.png``.
    """
    from qcar.studies import stability as study

    paper = study.fig3_charts(full)
    contrast = study.fig3_charts(full, alpha_sign=-1)
    alpha = paper[0].alpha

    fig, axes = new_figure(1, 2, figsize=(12.5, 5.8))
    _overlay(axes[0], paper)
    axes[0].set_title(f"Fig. 3: stability boundaries, paper's α = {alpha:.4f}\n"
                      "(origin unstable without feedback)", fontsize=10)
    _overlay(axes[1], contrast)
    axes[1].set_title(f"contrast only, NOT the paper's value: α = +{-alpha:.4f}\n"
                      "(origin stable without feedback)", fontsize=10)
    fig.suptitle("Fig. 3 (Naik & Singru 2011): stable gains of $\\ddot y + \\alpha\\dot y + y = "
                 "b_1 y(t-\\tau) + b_2\\dot y(t-\\tau)$; delays chosen by qcar (the paper's are illegible)",
                 fontsize=10)
    first = save_figure(fig, Path(out_dir) / "fig3.png")

    fig2, axes2 = new_figure(2, 2, figsize=(11, 10))
    for ax, ch in zip(np.ravel(axes2), paper):
        _labelled(ax, ch)
    fig2.suptitle(f"Fig. 3 check (α = {alpha:.4f}): number of roots with Re μ > 0 in each region "
                  "(argument principle);\ncurves: Eq. (10) dashed, Eq. (12) solid; arrows: side to which roots cross "
                  "(+1 real root, +2 pair, from implicit differentiation); dots: spectral-root check points",
                  fontsize=10)
    second = save_figure(fig2, Path(out_dir) / "fig3_regions.png")
    return [first, second]


_CRIT_STYLE = {"supercritical": dict(color="tab:blue", label="supercritical (c < 0): small stable cycle past it"),
               "subcritical": dict(color="tab:red", label="subcritical (c > 0): no small cycle past it"),
               "degenerate": dict(color="k", label="degenerate (c = 0)")}


def _criticality_panel(ax, hopf_chart, chart):
    """One chart: the stable set shaded, the static line dashed, each Hopf curve coloured by criticality.

    The stretches that bound the stable set (one side with no unstable root) are drawn thick: there the
    origin itself loses stability, to a small cycle (blue) or to large motion (red).
    """
    m = chart.stable_mask.astype(float)
    if m.any():
        ax.contourf(chart.b1, chart.b2, m, levels=[0.5, 1.5], colors=["#d9f2d9"])
    for cv in chart.curves:
        if cv.kind == "static":
            ax.plot(cv.points[:, 0], cv.points[:, 1], color="0.4", lw=1.0, ls="--")
    seen = set()
    for cv in hopf_chart.curves:
        xy = cv.points[:, :2]
        for crit in ("supercritical", "subcritical"):
            sel = cv.criticality == crit
            for thick in (False, True):
                part = np.where((sel & (cv.onset == thick))[:, None], xy, np.nan)
                if np.isfinite(part).any():
                    style = dict(_CRIT_STYLE[crit])
                    label = style.pop("label")
                    ax.plot(part[:, 0], part[:, 1], lw=2.6 if thick else 1.0,
                            label=None if crit in seen else label, **style)
                    seen.add(crit)
        deg = cv.criticality == "degenerate"
        if deg.any():
            lab = None if "degenerate" in seen else _CRIT_STYLE["degenerate"]["label"]
            seen.add("degenerate")
            ax.plot(xy[deg, 0], xy[deg, 1], "k*", ms=10, label=lab, zorder=6)
    ax.set_xlim(*chart.b1_range)
    ax.set_ylim(*chart.b2_range)
    ax.set_xlabel("$b_1$")
    ax.set_ylabel("$b_2$")
    ax.set_title(f"τ = {chart.tau:g}", fontsize=10)


def draw_criticality(hopf_chart, chart, vehicle=None, mark=None):
    """The chart of ``qcar stability hopf --png``: Hopf curves coloured by criticality on the stable set.

    ``vehicle``: a :class:`qcar.vehicle.Vehicle`; its controller's units (Kp in N/m on top, Kd in N s/m on the
    right, by its maps) are drawn beside the gains. ``mark``: the car's own controller (``{"b1", "b2", "Kp_N_per_m",
    "Kd_N_s_per_m", "delay_ms", "stable"}``), marked with a star.
    """
    fig, ax = new_figure(figsize=(6.4, 5.6))
    _criticality_panel(ax, hopf_chart, chart)
    if mark is not None:
        ax.plot([mark["b1"]], [mark["b2"]], "k*", ms=13, zorder=7,
                label=f"the car: Kp = {mark['Kp_N_per_m']:.4g} N/m, Kd = {mark['Kd_N_s_per_m']:.4g} N s/m "
                      f"({'stable' if mark['stable'] else 'unstable'})")
    if vehicle is not None:
        _controller_axes(ax, vehicle)
    ax.legend(fontsize=7, loc="lower right")
    m = hopf_chart.model
    what = (f"{m.spec.name}, τ = {m.tau:g}" if m.declared else
            f"τ = {m.tau:g}, λ = {m.lam:.4g}, α = {m.alpha:.4g}, β = {m.beta:.4g}")
    delay = "" if vehicle is None else f" (delay {1000 * vehicle.seconds(m.tau):.4g} ms)"
    ax.set_title(f"Hopf criticality, {what}{delay}, "
                 f"sign {m.feedback_sign:+d}\n(thick: where the origin itself loses stability; "
                 "green: stable)", fontsize=9)
    return fig


def _not_applicable(ax, kind, check):
    """A bottom panel of ``fig3_hopf.png`` whose check does not apply to the car: why, in words."""
    import textwrap

    ax.set_axis_off()
    ax.set_title(f"{kind}: τ = {check['tau']:g}, ω = {check['omega']:g}, c = {check['c']:.4f}", fontsize=10)
    ax.text(0.5, 0.5, "not checked for this car:\n" + textwrap.fill(check["reason"], 60), ha="center", va="center",
            fontsize=9, transform=ax.transAxes)


def make_fig3_hopf(out_dir: Path, full: bool = False) -> list[Path]:
    """Fig. 3 with the Hopf curves coloured by criticality, and the normal form checked by simulation.

    Top: the charts of Fig. 3 (``qcar.studies.stability.fig3_charts``) with each Hopf curve coloured by
    the sign of the cubic coefficient c (``qcar.hopf``). Bottom: ``qcar.studies.chaos.hopf_validation``:
    past the supercritical point the amplitude the DDE settles to against √(−μ/c); before the subcritical
    point the start amplitudes that decay and escape against the unstable cycle √(−μ/c).

    Returns
    -------
    list of Path
        ``fig3_hopf.png``.
    """
    from qcar.studies import chaos
    from qcar.studies import stability as study

    charts = study.fig3_charts(full)
    hopf_charts = chaos.fig3_criticality(full)
    val = chaos.hopf_validation(full)
    fig = new_figure(figsize=(15, 9.5))[0]
    fig.clf()
    gs = fig.add_gridspec(2, len(charts))
    for k, ch in enumerate(charts):
        ax = fig.add_subplot(gs[0, k])
        hc = hopf_charts[k]
        _criticality_panel(ax, hc, ch)
        located = [cv.points[cv.located] for cv in hc.curves if cv.located.any()]
        if located:
            # the criticality changes close to the corner with the static line: a zoom on it
            b1c, b2c = located[0][0, :2]
            ins = ax.inset_axes([0.12, 0.56, 0.36, 0.4])
            _criticality_panel(ins, hc, ch)
            ins.set_xlim(b1c - 0.3, b1c + 0.3)
            ins.set_ylim(b2c - 0.3, b2c + 0.3)
            ins.set_title("")
            ins.set_xlabel("")
            ins.set_ylabel("")
            ins.tick_params(labelsize=6)
            ax.indicate_inset_zoom(ins, edgecolor="0.5")
        for key, mk in (("supercritical", "bo"), ("subcritical", "ro")):
            v = getattr(val, key)
            if abs(v["tau"] - ch.tau) < 1e-12:
                ax.plot([v["b1"]], [v["b2"]], mk, ms=7, mfc="none", mew=2)
                what = "not checked" if v["reason"] else "checked"
                ax.annotate(f"{what}, ω = {v['omega']:g}", (v["b1"], v["b2"]), xytext=(8, -12),
                            textcoords="offset points", fontsize=7)
        if k == 0:
            ax.legend(fontsize=6, loc="lower left")
    sup, sub = val.supercritical, val.subcritical
    ax = fig.add_subplot(gs[1, :2])
    if sup["reason"]:
        _not_applicable(ax, "supercritical", sup)
    else:
        d = np.array([r[0] for r in sup["rows"]])
        ax.loglog(d, [r[1] for r in sup["rows"]], "b-", label=r"normal form $\sqrt{-\mu/c}$")
        ax.loglog(d, [r[2] for r in sup["rows"]], "ko", mfc="none", label="DDE (qcar.dde), settled amplitude")
        ax.set_xlabel("distance past the curve in the gain plane (along the gradient of Re μ)")
        ax.set_ylabel("cycle amplitude r")
        ax.set_title(f"supercritical: τ = {sup['tau']:g}, ω = {sup['omega']:g}, c = {sup['c']:.4f}", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    ax = fig.add_subplot(gs[1, 2:])
    if sub["reason"]:
        _not_applicable(ax, "subcritical", sub)
    else:
        d = np.array([r[0] for r in sub["rows"]])
        ax.loglog(d, [r[1] for r in sub["rows"]], "r-", label=r"unstable cycle $\sqrt{-\mu/c}$ (normal form)")
        ax.loglog(d, [r[2] for r in sub["rows"]], "kv", label="smallest start that escapes (DDE)")
        ax.loglog(d, [r[3] for r in sub["rows"]], "k^", mfc="none", label="largest start that decays (DDE)")
        ax.set_xlabel("distance before the curve (stable side)")
        ax.set_ylabel("start amplitude (history on the cycle's shape)")
        pd, a0, te = sub["past"]
        fate = f"escapes at t = {te:.0f}" if np.isfinite(te) else "does not escape within the run"
        ax.set_title(f"subcritical: τ = {sub['tau']:g}, ω = {sub['omega']:g}, c = {sub['c']:.4f}\n({pd:g} past the "
                     f"curve a start of {a0:g} {fate})", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    car = study.paper_model()
    fig.suptitle("Fig. 3 beyond the paper: what the origin loses stability to on each Hopf curve "
                 f"(λ = {car.lam:.4g}, α = {charts[0].alpha:.4g}, β = {car.beta:.4g}, printed sign +1)", fontsize=11)
    return [save_figure(fig, Path(out_dir) / "fig3_hopf.png")]


FIGURES = {"fig3": make_fig3, "fig3_hopf": make_fig3_hopf}


def _born_amplitude(at, w, parameter, d):
    """The normal form's amplitude a distance d off the Hopf point in ``parameter`` (NaN where τ + d < 0)."""
    from qcar import hopf

    if parameter == "tau" and at.tau + d < 0:
        return float("nan")
    return hopf.born_cycle(at, w, **{f"delta_{parameter}": d})[0]


def cycles_figure(branches, starts, parameter, folds=(), model=None):
    """The cycles born at Hopf points (``qcar.orbits.cycles``): first-harmonic amplitude against the varied gain,
    stable solid and unstable dashed, folds of cycles marked, beside the normal form's √(−μ/l1) near each Hopf
    point (``qcar.hopf.born_cycle``); with ``folds`` (``fold_of_cycles``) and ``model``, a second panel: the fold
    of cycles in the (b1, b2) plane beside the Hopf curve of Eq. (12) (the linear boundary), by criticality."""
    from qcar import hopf
    from qcar.figures import new_figure

    if folds and model is not None:
        fig, (ax, ax2) = new_figure(1, 2, figsize=(12.0, 4.6))
        ws = np.linspace(0.05, 3.0, 300)
        gains = [hopf.hopf_gains(model, float(w)) for w in ws]
        sub = np.array([hopf.cubic_coefficient(g, float(w))[0] > 0 for g, w in zip(gains, ws)])
        b1s, b2s = np.array([g.b1 for g in gains]), np.array([g.b2 for g in gains])
        ax2.plot(np.where(sub, np.nan, b1s), np.where(sub, np.nan, b2s), "-", color="tab:blue", lw=1.5,
                 label="Hopf curve, supercritical")
        ax2.plot(np.where(sub, b1s, np.nan), np.where(sub, b2s, np.nan), "-", color="tab:orange", lw=1.5,
                 label="Hopf curve, subcritical")
        ax2.plot([f.b1 for f in folds], [f.b2 for f in folds], "o-", color="tab:red", ms=4, label="fold of cycles")
        pad = 0.5
        ax2.set_xlim(min(f.b1 for f in folds) - pad, max(f.b1 for f in folds) + pad)
        ax2.set_ylim(min(f.b2 for f in folds) - pad, max(f.b2 for f in folds) + pad)
        ax2.set_xlabel("b1")
        ax2.set_ylabel("b2")
        ax2.grid(alpha=0.3)
        ax2.legend(fontsize=8)
        ax2.set_title(f"τ = {model.tau:g}: between the subcritical Hopf curve and the fold of cycles the rest is "
                      "stable but not globally", fontsize=8)
    else:
        fig, ax = new_figure(figsize=(6.8, 4.6))
    for k, br in enumerate(branches):
        x = np.array([p.parameter for p in br.points])
        y = np.array([p.amplitude for p in br.points])
        st = np.array([bool(p.stable) for p in br.points])
        for i in range(len(x) - 1):
            solid = st[i] and st[i + 1]
            ax.plot(x[i:i + 2], y[i:i + 2], "-" if solid else "--", color=f"C{k}", lw=2.0 if solid else 1.2)
        for f in br.folds:
            ax.plot([f.parameter], [f.amplitude], "o", color="tab:red", ms=6,
                    label="fold of cycles" if k == 0 else None)
    for k, (at, w) in enumerate(starts):
        p0 = getattr(at, parameter)
        span = max(abs(p0), 1.0) * 0.05
        ds = np.linspace(-span, span, 81)
        r = np.array([_born_amplitude(at, w, parameter, float(d)) for d in ds])
        ax.plot(p0 + ds, r, ":", color="0.3", lw=1.2, label="normal form √(−μ/l1)" if k == 0 else None)
        ax.plot([p0], [0.0], "k^", ms=7, label="Hopf point" if k == 0 else None)
    ax.set_xlabel(parameter)
    ax.set_ylabel("amplitude of y's first harmonic")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("cycles born at Hopf points (F0 = 0): stable solid, unstable dashed", fontsize=9)
    return fig
