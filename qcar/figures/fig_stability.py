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


def draw_charts(charts, title="Stability chart of Eq. (9)", mark=None):
    """One overlay panel of the stable sets of ``charts`` (for ``qcar stability chart --png``).

    ``mark``: a gain pair (b1, b2) to mark, e.g. a car's own controller.
    """
    fig, ax = new_figure(figsize=(6.4, 5.6))
    _overlay(ax, charts)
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


FIGURES = {"fig3": make_fig3}
