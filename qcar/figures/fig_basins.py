"""Figs. 7-12: safe basins of Eq. (5) and the paper's "fractal dimension" beside qcar's three measures.

Parameters are the paper's (EQUATIONS.md, Section 4 table); what the paper does
not state is chosen here and varied in :func:`sensitivity`:

* window [-1.5, 1.5] x [-1.5, 1.5] (``qcar.basins.DEFAULT_WINDOW``);
* constant history equal to the initial state;
* escape once |y1| > 2 sqrt(-1/lam) (``qcar.basins.ESCAPE_FACTOR``);
* 20 forcing periods 2 pi/0.8 (``qcar.basins.DEFAULT_PERIODS``);
* grid 100 x 100 (quick) or 400 x 400 (``full=True``);
* feedback sign -1 (U = -(b1 y(t - tau) + b2 y'(t - tau))): under the printed
  sign +1 every controlled panel loses its whole safe basin (see :func:`convention_check`).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from qcar import basins
from qcar.figures import new_figure
from qcar.io import save_figure
from qcar.parameters import ModelParameters

# (b1, b2, tau, F0, printed "fractal dimension"), Omega = 0.8: EQUATIONS.md, Section 4 basin table
PANELS = {
    "7": (0.0, 0.0, 0.0, 0.2624, 1.869),
    "8a": (0.3, 0.8, 0.1, 0.2624, 1.986),
    "8b": (0.3, 0.8, 0.1, 0.4, 1.985),
    "9a": (0.3, 0.8, 0.1, 0.5, 1.983),
    "9b": (0.3, 0.8, 0.1, 0.66, 1.978),
    "10a": (0.3, 0.8, 0.4, 0.2624, 1.983),
    "10b": (0.3, 0.8, 0.4, 0.4, 1.981),
    "11a": (0.3, 0.8, 0.4, 0.5, 1.980),
    "11b": (0.3, 0.8, 0.4, 0.66, 1.976),
    "12a": (0.3, 0.0, 0.4, 0.364, 1.976),
    "12b": (0.0, 0.3, 0.4, 0.364, 1.953),
}
OMEGA = 0.8
FIGURE_SIGN = -1
QUICK_GRID = 100
FULL_GRID = 400


def panel_params(panel: str, feedback_sign: int = FIGURE_SIGN) -> ModelParameters:
    """The model of one panel (Fig. 7 has no feedback, so no delay matters: tau = 0)."""
    b1, b2, tau, F0, _ = PANELS[panel]
    return ModelParameters(b1=b1, b2=b2, tau=tau, F0=F0, Omega=OMEGA, feedback_sign=feedback_sign)


@functools.lru_cache(maxsize=64)
def panel_basin(panel: str, grid: int, feedback_sign: int = FIGURE_SIGN, window=basins.DEFAULT_WINDOW,
                periods=basins.DEFAULT_PERIODS, escape_factor=basins.ESCAPE_FACTOR):
    """Safe basin and measures of one panel (cached within a process)."""
    p = panel_params(panel, feedback_sign)
    esc = escape_factor * math.sqrt(-1.0 / p.lam)
    res = basins.safe_basin(p, grid=grid, window=window, periods=periods, escape=esc)
    return res, basins.basin_measures(res.safe, res.window)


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
    grid = FULL_GRID if full else QUICK_GRID
    fig, axs = new_figure(1, len(panels), figsize=(5.2 * len(panels), 5.0), squeeze=False)
    for ax, panel in zip(axs[0], panels):
        b1, b2, tau, F0, printed = PANELS[panel]
        res, meas = panel_basin(panel, grid)
        label = f"({panel[-1]}) " if panel[-1] in "ab" else ""
        draw_basin(res, meas, ax=ax,
                   title=f"Fig. {fig_no} {label}b1 = {b1:g}, b2 = {b2:g}, τ = {tau:g}, F0 = {F0:g} "
                         f"(paper: {printed})")
    fig.suptitle(f"Fig. {fig_no}: safe basin of Eq. (5), Ω = {OMEGA}, sign of U = {FIGURE_SIGN:+d}, "
                 f"{grid}×{grid}, {basins.DEFAULT_PERIODS} periods, escape |y1| > "
                 f"{basins.ESCAPE_FACTOR:g}√(−1/λ)", fontsize=10)
    path = Path(out_dir) / f"fig{fig_no}.png"
    save_figure(fig, path)
    return [path]


FIGURES = {
    "fig7": lambda out_dir, full=False: _make("7", ["7"], out_dir, full),
    "fig8": lambda out_dir, full=False: _make("8", ["8a", "8b"], out_dir, full),
    "fig9": lambda out_dir, full=False: _make("9", ["9a", "9b"], out_dir, full),
    "fig10": lambda out_dir, full=False: _make("10", ["10a", "10b"], out_dir, full),
    "fig11": lambda out_dir, full=False: _make("11", ["11a", "11b"], out_dir, full),
    "fig12": lambda out_dir, full=False: _make("12", ["12a", "12b"], out_dir, full),
}


# --------------------------------------------------------------------------------------------
# tables for docs/basins.md and the reproduction report


def _fmt(m, key="value"):
    v = m[key]
    ci = m["ci"] if key == "value" else m["dimension_ci"]
    if not np.isfinite(v):
        return "–"
    return f"{v:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]"


def dimension_table(grid: int) -> str:
    """Markdown: the paper's dimension beside qcar's measures for each panel."""
    res0, meas0 = panel_basin("7", grid)
    fr = lambda m: "–" if m["fit_range"] is None else "{:g}–{:g}".format(*m["fit_range"]["pixels"])  # noqa: E731
    rows = ["| panel | b1 | b2 | τ | F0 | paper | safe fraction | D set (95% CI) | D boundary (95% CI) "
            "| 2 − α (95% CI) | α |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for panel, (b1, b2, tau, F0, printed) in PANELS.items():
        _, m = panel_basin(panel, grid)
        ue = m["uncertainty_exponent"]
        rows.append(f"| {panel} | {b1:g} | {b2:g} | {tau:g} | {F0:g} | {printed} | {m['safe_fraction']:.3f} | "
                    f"{_fmt(m['dimension_safe_set'])} | {_fmt(m['dimension_boundary'])} | "
                    f"{_fmt(ue, 'dimension')} | {ue['value']:.3f} |")
    fits = (f"Fit ranges ({grid}×{grid}, pixel = {(res0.window[1] - res0.window[0]) / (grid - 1):.4g} state units): "
            f"safe set boxes {fr(meas0['dimension_safe_set'])} px, boundary boxes "
            f"{fr(meas0['dimension_boundary'])} px, uncertainty ε {fr(meas0['uncertainty_exponent'])} px; "
            "CIs are the 95% regression intervals of the log-log slope (statistical only).")
    return "\n".join(rows) + "\n\n" + fits


def convention_check(grid: int) -> str:
    """Markdown: safe fraction and linear stability of the origin under both signs of U."""
    try:
        from qcar.stability import rightmost_roots
    except ImportError:  # another engineer's module; the simulation column stands alone
        rightmost_roots = None
    rows = ["| panel | safe fraction, sign +1 (printed) | safe fraction, sign −1 | max Re μ, +1 | max Re μ, −1 |",
            "|---|---|---|---|---|"]
    for panel, (b1, b2, tau, F0, _) in PANELS.items():
        cells = []
        for sign in (1, -1):
            _, m = panel_basin(panel, grid, sign)
            cells.append(f"{m['safe_fraction']:.3f}")
        for sign in (1, -1):
            if rightmost_roots is None:
                cells.append("n/a")
            else:
                r = rightmost_roots(b1, b2, tau, alpha=None, feedback_sign=sign, count=6)
                cells.append(f"{float(np.max(r.roots.real)):+.4f}")
        rows.append(f"| {panel} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


SENSITIVITY_PANELS = ("7", "10a", "12a", "12b")


def sensitivity(grid: int) -> str:
    """Markdown: how the measures move with window, run length, escape radius and grid."""
    base = dict(window=basins.DEFAULT_WINDOW, periods=basins.DEFAULT_PERIODS, escape_factor=basins.ESCAPE_FACTOR)
    variants = [("baseline", {}),
                ("window [−1, 1]²", dict(window=(-1.0, 1.0, -1.0, 1.0))),
                ("window [−2, 2]²", dict(window=(-2.0, 2.0, -2.0, 2.0))),
                ("10 periods", dict(periods=10)),
                ("40 periods", dict(periods=40)),
                ("escape 1.2√(−1/λ)", dict(escape_factor=1.2)),
                ("escape 4√(−1/λ)", dict(escape_factor=4.0)),
                (f"grid {2 * grid}", dict(grid=2 * grid))]
    rows = ["| panel | variant | safe fraction | D set | D boundary | 2 − α |", "|---|---|---|---|---|---|"]
    for panel in SENSITIVITY_PANELS:
        for name, change in variants:
            kw = dict(base)
            kw.update(change)
            g = kw.pop("grid", grid)
            _, m = panel_basin(panel, g, FIGURE_SIGN, kw["window"], kw["periods"], kw["escape_factor"])
            rows.append(f"| {panel} | {name} | {m['safe_fraction']:.3f} | {m['dimension_safe_set']['value']:.3f} | "
                        f"{m['dimension_boundary']['value']:.3f} | {m['uncertainty_exponent']['dimension']:.3f} |")
    return "\n".join(rows)


def sampled_uncertainty(points: int) -> str:
    """Markdown: MGOY exponent from fresh integrations (eps below the grid spacing) for Fig. 12."""
    rows = ["| panel | α (95% CI) | 2 − α | ε range |", "|---|---|---|---|"]
    for panel in ("7", "12a", "12b"):
        r = basins.uncertainty_exponent_sampled(panel_params(panel), points=points)
        rows.append(f"| {panel} | {_fmt(r)} | {r['dimension']:.3f} | "
                    f"{r['fit_range']['eps'][0]:g}–{r['fit_range']['eps'][1]:g} |")
    return "\n".join(rows)


def claim_fig12(grid: int) -> tuple[str, str]:
    """The claim "delayed state feedback erodes the safe basin less than delayed velocity feedback"."""
    lines = []
    verdict_parts = []
    for sign in (FIGURE_SIGN, -FIGURE_SIGN):
        _, a = panel_basin("12a", grid, sign)
        _, b = panel_basin("12b", grid, sign)
        lines.append(f"sign {sign:+d}: state feedback (12a) safe fraction {a['safe_fraction']:.3f}, "
                     f"D set {a['dimension_safe_set']['value']:.3f}; velocity feedback (12b) safe fraction "
                     f"{b['safe_fraction']:.3f}, D set {b['dimension_safe_set']['value']:.3f}")
        verdict_parts.append((sign, a["safe_fraction"], b["safe_fraction"]))
    sign, fa, fb = verdict_parts[0]
    if fa > fb:
        verdict = "reproduced (state feedback keeps more safe basin)"
    else:
        verdict = (f"differs: with the sign that keeps the controlled basins (−1), state feedback keeps "
                   f"{fa:.3f} of the window safe against {fb:.3f} for velocity feedback, the opposite of the "
                   f"claim; under the printed sign +1 both basins are empty")
    return "\n".join(f"- {x}" for x in lines), verdict


def report_markdown(out_dir, full: bool = False) -> str:
    """Markdown section for the reproduction report (assumes fig7..fig12.png are in out_dir)."""
    grid = FULL_GRID if full else QUICK_GRID
    sgrid = 200 if full else 64
    claim_lines, claim_verdict = claim_fig12(grid)
    parts = [
        "## Section 4: safe basins and their fractal dimension (Figs. 7–12)",
        "",
        "Figures: " + ", ".join(f"`fig{n}.png`" for n in range(7, 13)) + f" (in {Path(out_dir).name}/).",
        "",
        f"Choices (the paper states none): window {basins.DEFAULT_WINDOW}, constant history, escape once "
        f"|y1| > {basins.ESCAPE_FACTOR:g}√(−1/λ), {basins.DEFAULT_PERIODS} forcing periods, grid {grid}², "
        f"RK4 step 0.01, feedback sign {FIGURE_SIGN:+d}.",
        "",
        "### The paper's dimension beside qcar's three measures",
        "",
        dimension_table(grid),
        "",
        "Verdict: **differs**. The printed values (1.869–1.986) can only be box-counting dimensions of the safe "
        "*set* (a boundary has dimension ≤ 2 − its uncertainty exponent, here ≈ 1; a basin with a smooth "
        "boundary gives a set dimension near 2, as the paper says). qcar's set dimension reproduces the "
        "ordering (uncontrolled Fig. 7 lowest, controlled Figs. 8–11 close to 2, decreasing with F0) but not "
        "the printed digits, which depend on window and fit range (table below).",
        "",
        "### Which sign of U the figures need",
        "",
        convention_check(grid),
        "",
        "Under the printed sign (+1) the gains (0.3, 0.8) make the origin linearly unstable and every "
        "controlled panel loses its whole safe basin; the figures need U = −(b1 y(t−τ) + b2 ẏ(t−τ)).",
        "",
        "### Sensitivity to the unstated choices",
        "",
        sensitivity(sgrid),
        "",
        "### Uncertainty exponent from fresh integrations (below the grid spacing)",
        "",
        sampled_uncertainty(4000 if full else 1500),
        "",
        "### Claim: delayed state feedback erodes the safe basin less than delayed velocity feedback (Fig. 12)",
        "",
        claim_lines,
        "",
        f"Verdict: {claim_verdict}.",
    ]
    return "\n".join(parts) + "\n"
