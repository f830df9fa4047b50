"""Figs. 7-12: safe basins of Eq. (5) with qcar's three measures beside the paper's "fractal dimension"
(data and the choices the paper leaves open: ``qcar.studies.basins``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar import paper
from qcar.conventions import DEFAULT_PERIODS, ESCAPE_FACTOR, FIGURE_FEEDBACK_SIGN, SECTION4_OMEGA
from qcar.figures import new_figure
from qcar.figures import save_figure
from qcar.studies import basins as study


SAFE_COLOURS = ("black", "white")
"""The colours of a safe basin: safe, escaped."""


def draw_outcomes(labels, window, names, colours, ax, legend_title=None):
    """A grid of initial states coloured by outcome, with a legend naming what each colour is.

    Parameters
    ----------
    labels : array_like of int, shape (N, N)
        ``labels[i, j]`` the outcome (0, 1, ..., k - 1) of the initial state (y1_j, y2_i) (rows follow y2).
    window : (y1min, y1max, y2min, y2max)
    names, colours : sequences of length k
        What outcome ``j`` is (safe, escaped, an attractor, ...) and its colour.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    k = len(names)
    if len(colours) != k:
        raise ValueError(f"{k} outcome names but {len(colours)} colours")
    ax.imshow(np.asarray(labels), origin="lower", extent=window, cmap=ListedColormap(list(colours)), vmin=-0.5,
              vmax=k - 0.5, interpolation="nearest", aspect="auto")
    handles = [Patch(facecolor=c, edgecolor="0.3", label=n) for n, c in zip(names, colours)]
    # below the axes: a legend inside would hide part of the basin it explains
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=min(k, 3), fontsize=7,
              frameon=False, title=legend_title, title_fontsize=7)


def safe_names(res) -> tuple:
    """The legend of a safe basin: what black and white are, with its escape radius and run length."""
    return (f"safe: |y1| ≤ {res.escape:.3g} for {res.periods:g} forcing periods",
            f"escaped: |y1| > {res.escape:.3g} within them")


def draw_basin(res, meas, title="safe basin", ax=None):
    """Draw a basin (safe black, unsafe white, a legend saying so); returns the figure when it creates one."""
    fig = None
    if ax is None:
        fig, ax = new_figure(figsize=(5.2, 5.3))
    draw_outcomes(np.where(res.safe, 0, 1), res.window, safe_names(res), SAFE_COLOURS, ax)
    ax.set_xlabel(r"$y_1(0)$")
    ax.set_ylabel(r"$y_2(0)$")
    ds, db, ue = meas["dimension_safe_set"], meas["dimension_boundary"], meas["uncertainty_exponent"]
    ax.set_title(f"{title}\nsafe {meas['safe_fraction']:.3f}, $D_{{set}}$ {ds['value']:.3f}, "
                 f"$D_{{bd}}$ {db['value']:.3f}, $2-\\alpha$ {ue['dimension']:.3f}", fontsize=9)
    return fig


def _make(fig_no: str, panels, out_dir: Path, full: bool) -> list[Path]:
    grid = study.grid_for(full)
    fig, axs = new_figure(1, len(panels), figsize=(5.2 * len(panels), 5.5), squeeze=False)
    for ax, panel in zip(axs[0], panels):
        b1, b2, tau, F0, printed = paper.BASIN_PANELS[panel]
        res, meas = study.panel_basin(panel, grid)
        label = f"({panel[-1]}) " if panel[-1] in "ab" else ""
        draw_basin(res, meas, ax=ax,
                   title=f"Fig. {fig_no} {label}b1 = {b1:g}, b2 = {b2:g}, τ = {tau:g}, F0 = {F0:g} "
                         f"(paper: {printed})")
    fig.suptitle(f"Fig. {fig_no}: safe basin of Eq. (5), Ω = {SECTION4_OMEGA}, sign of U = "
                 f"{FIGURE_FEEDBACK_SIGN:+d}, {grid}×{grid}, {DEFAULT_PERIODS} periods, escape |y1| > "
                 f"{ESCAPE_FACTOR:g}√(−1/λ)", fontsize=10)
    path = Path(out_dir) / f"fig{fig_no}.png"
    save_figure(fig, path)
    return [path]


def _maker(name, panels):
    def make(out_dir, full=False):
        return _make(name[3:], list(panels), out_dir, full)
    return make


FIGURES = {name: _maker(name, panels) for name, panels in study.FIGURE_PANELS.items()}
