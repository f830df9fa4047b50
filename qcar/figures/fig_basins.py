"""Figs. 7-12: safe basins of Eq. (5) with qcar's three measures beside the paper's "fractal dimension"
(data and the choices the paper leaves open: ``qcar.studies.basins``)."""

from __future__ import annotations

from pathlib import Path

from qcar import paper
from qcar.conventions import DEFAULT_PERIODS, ESCAPE_FACTOR, FIGURE_FEEDBACK_SIGN, SECTION4_OMEGA
from qcar.figures import new_figure
from qcar.figures import save_figure
from qcar.studies import basins as study


def draw_basin(res, meas, title="safe basin", ax=None):
    """Draw a basin (safe black, unsafe white); returns the figure when it creates one."""
    fig = None
    if ax is None:
        fig, ax = new_figure(figsize=(5.2, 4.8))
    ax.imshow(res.safe, origin="lower", extent=res.window, cmap="gray_r", vmin=0, vmax=1,
              interpolation="nearest", aspect="auto")
    ax.set_xlabel(r"$y_1(0)$")
    ax.set_ylabel(r"$y_2(0)$")
    ds, db, ue = meas["dimension_safe_set"], meas["dimension_boundary"], meas["uncertainty_exponent"]
    ax.set_title(f"{title}\nsafe {meas['safe_fraction']:.3f}, $D_{{set}}$ {ds['value']:.3f}, "
                 f"$D_{{bd}}$ {db['value']:.3f}, $2-\\alpha$ {ue['dimension']:.3f}", fontsize=9)
    return fig


def _make(fig_no: str, panels, out_dir: Path, full: bool) -> list[Path]:
    grid = study.grid_for(full)
    fig, axs = new_figure(1, len(panels), figsize=(5.2 * len(panels), 5.0), squeeze=False)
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
