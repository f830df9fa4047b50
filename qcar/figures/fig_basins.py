"""Figs. 7-12: safe basins of Eq. (5) and the paper's "fractal dimension" beside qcar's three measures.

Parameters are the paper's (EQUATIONS.md, Section 4 table); what the paper does
not state is chosen here and varied in :func:`sensitivity`:

* window [-1.5, 1.5] x [-1.5, 1.5] (``qcar.basins.DEFAULT_WINDOW``);
* constant history equal to the initial state;
* escape once |y1| > 2 sqrt(-1/lam) (``qcar.basins.ESCAPE_FACTOR``);
* 20 forcing periods 2 pi/0.8 (``qcar.basins.DEFAULT_PERIODS``);
* grid 100 x 100 (quick) or 400 x 400 (``full=True``);
* feedback sign -1 (U = -(b1 y(t - tau) + b2 y'(t - tau))), the reading
  :func:`convention_check` finds the figures need.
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


@functools.lru_cache(maxsize=256)
def basin_at(b1, b2, tau, F0, grid, feedback_sign=FIGURE_SIGN, window=basins.DEFAULT_WINDOW,
             periods=basins.DEFAULT_PERIODS, escape_factor=basins.ESCAPE_FACTOR, history="initial"):
    """Safe basin and measures at Omega = 0.8 and the paper's lam, alpha, beta (cached within a process)."""
    p = ModelParameters(b1=b1, b2=b2, tau=tau, F0=F0, Omega=OMEGA, feedback_sign=feedback_sign)
    esc = escape_factor * math.sqrt(-1.0 / p.lam)
    res = basins.safe_basin(p, grid=grid, window=window, periods=periods, escape=esc, history=history)
    return res, basins.basin_measures(res.safe, res.window)


def panel_basin(panel: str, grid: int, feedback_sign: int = FIGURE_SIGN, window=basins.DEFAULT_WINDOW,
                periods=basins.DEFAULT_PERIODS, escape_factor=basins.ESCAPE_FACTOR, history="initial"):
    """Safe basin and measures of one panel (cached within a process)."""
    p = panel_params(panel, feedback_sign)
    return basin_at(p.b1, p.b2, p.tau, p.F0, grid, feedback_sign, tuple(window), periods, escape_factor, history)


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


# the three measures compared with the paper's number: (label, value, 95 % CI)
MEASURES = {
    "box dimension of the safe set": lambda m: (m["dimension_safe_set"]["value"], m["dimension_safe_set"]["ci"]),
    "box dimension of the boundary": lambda m: (m["dimension_boundary"]["value"], m["dimension_boundary"]["ci"]),
    "2 − α (uncertainty exponent)": lambda m: (m["uncertainty_exponent"]["dimension"],
                                              m["uncertainty_exponent"]["dimension_ci"]),
}


def _panel_measures(grid):
    return {panel: panel_basin(panel, grid)[1] for panel in PANELS}


def interpretation(grid: int) -> dict:
    """Which of qcar's measures the paper's "fractal dimension" behaves like, from the numbers.

    For each measure: the mean |printed − measure| over the eleven panels and the
    Spearman rank correlation across panels. Returns a dict with ``per_measure``
    and ``closest`` (the measure of smallest mean difference).
    """
    from scipy.stats import spearmanr

    meas = _panel_measures(grid)
    printed = np.array([PANELS[p][4] for p in PANELS])
    out = {}
    for name, get in MEASURES.items():
        vals = np.array([get(meas[p])[0] for p in PANELS])
        ok = np.isfinite(vals)
        rho = spearmanr(printed[ok], vals[ok]).statistic if ok.sum() >= 3 else math.nan
        out[name] = {"mean_abs_diff": float(np.mean(np.abs(printed[ok] - vals[ok]))) if ok.any() else math.nan,
                     "spearman": float(rho), "panels": int(ok.sum())}
    closest = min(out, key=lambda k: out[k]["mean_abs_diff"] if np.isfinite(out[k]["mean_abs_diff"]) else np.inf)
    return {"per_measure": out, "closest": closest}


def dimension_table(grid: int) -> str:
    """Markdown: the paper's dimension beside qcar's measures for each panel, with a verdict per panel.

    The verdict compares the printed value with the measure it is read as (the
    closest one, :func:`interpretation`): reproduced if it lies in that
    measure's 95 % interval, else "differs" by how much.
    """
    meas = _panel_measures(grid)
    reading = interpretation(grid)["closest"]
    res0, meas0 = panel_basin("7", grid)
    fr = lambda m: "–" if m["fit_range"] is None else "{:g}–{:g}".format(*m["fit_range"]["pixels"])  # noqa: E731
    rows = ["| panel | b1 | b2 | τ | F0 | paper | safe fraction | D set (95% CI) | D boundary (95% CI) "
            "| 2 − α (95% CI) | α | verdict (paper vs " + reading + ") |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for panel, (b1, b2, tau, F0, printed) in PANELS.items():
        m = meas[panel]
        ue = m["uncertainty_exponent"]
        v, ci = MEASURES[reading](m)
        if not np.isfinite(v):
            verdict = "not reproducible: empty safe set"
        elif ci[0] <= printed <= ci[1]:
            verdict = "reproduced"
        else:
            verdict = f"differs: qcar {v:.3f}, {v - printed:+.3f}"
        rows.append(f"| {panel} | {b1:g} | {b2:g} | {tau:g} | {F0:g} | {printed} | {m['safe_fraction']:.3f} | "
                    f"{_fmt(m['dimension_safe_set'])} | {_fmt(m['dimension_boundary'])} | "
                    f"{_fmt(ue, 'dimension')} | {ue['value']:.3f} | {verdict} |")
    fits = (f"Fit ranges ({grid}×{grid}, pixel = {(res0.window[1] - res0.window[0]) / (grid - 1):.4g} state units): "
            f"safe set boxes {fr(meas0['dimension_safe_set'])} px, boundary boxes "
            f"{fr(meas0['dimension_boundary'])} px, uncertainty ε {fr(meas0['uncertainty_exponent'])} px; "
            "CIs are the 95% regression intervals of the log-log slope (statistical only, not the fit-range "
            "effect, which the sensitivity table shows).")
    return "\n".join(rows) + "\n\n" + fits


def _decreasing(values):
    return all(a > b for a, b in zip(values, values[1:]))


def interpretation_text(grid: int) -> str:
    """Markdown: what the paper's "fractal dimension" is, confirmed or refuted from the numbers."""
    info = interpretation(grid)
    meas = _panel_measures(grid)
    lines = ["| measure | mean abs(paper − qcar) over the panels | Spearman ρ with the paper |", "|---|---|---|"]
    for name, d in info["per_measure"].items():
        lines.append(f"| {name} | {d['mean_abs_diff']:.3f} | {d['spearman']:+.2f} |")
    closest = info["closest"]
    set_name = "box dimension of the safe set"
    smooth = [p for p in PANELS if p != "7" and not p.startswith("12")]
    bd = [meas[p]["dimension_boundary"]["value"] for p in smooth]
    ue = [meas[p]["uncertainty_exponent"]["dimension"] for p in smooth]
    verdict = ("confirmed" if closest == set_name else "refuted")
    text = [
        "\n".join(lines), "",
        f"The printed numbers are closest to qcar's **{closest}**. The reading \"box-counting dimension of the "
        f"safe set (≈ 2 for a basin with a smooth boundary)\" is **{verdict}** by the figures' numbers: on the "
        f"panels the paper calls smooth (Figs. 8–11) qcar's boundary dimensions are "
        f"{min(bd):.3f}–{max(bd):.3f} and 2 − α is {min(ue):.3f}–{max(ue):.3f}, near 1 as a smooth curve's, "
        f"while the printed values there are {min(PANELS[p][4] for p in smooth):.3f}–"
        f"{max(PANELS[p][4] for p in smooth):.3f}; a boundary dimension near 2 would mean a boundary filling "
        "the plane, the opposite of smooth.",
    ]
    checks = []
    for tau, panels in ((0.1, ["8a", "8b", "9a", "9b"]), (0.4, ["10a", "10b", "11a", "11b"])):
        paper = [PANELS[p][4] for p in panels]
        ours = [meas[p]["dimension_safe_set"]["value"] for p in panels]
        checks.append(f"τ = {tau:g}, F0 = 0.2624 → 0.66: paper {' → '.join(f'{x:.3f}' for x in paper)} "
                      f"({'decreasing' if _decreasing(paper) else 'not monotone'}); qcar D set "
                      f"{' → '.join(f'{x:.3f}' for x in ours)} "
                      f"({'decreasing' if _decreasing(ours) else 'not monotone'})")
    text += ["", "The paper's trend with the forcing (\"increase in F0 causes the safe basin to erode, the fractal "
             "dimension is reduced\"):", ""] + [f"- {c}" for c in checks]
    return "\n".join(text)


CONVENTIONS = (("+(b1 y(t−τ) + b2 ẏ(t−τ)), as printed", 1, 1), ("−(b1 y(t−τ) + b2 ẏ(t−τ))", -1, -1),
               ("+b1 y(t−τ) − b2 ẏ(t−τ)", 1, -1), ("−b1 y(t−τ) + b2 ẏ(t−τ)", -1, 1))
"""Readings of U tried for the figures: (label, sign of the b1 term, sign of the b2 term)."""


def _convention_basin(panel, grid, s1, s2):
    b1, b2, tau, F0, _ = PANELS[panel]
    if s1 == s2:  # a common sign: the model's feedback_sign (shares the cache with the figures)
        return panel_basin(panel, grid, s1)
    # mixed signs folded into the gains: b1*(+1)*s1 is bitwise the product the kernel forms
    return basin_at(s1 * b1, s2 * b2, panel_params(panel).tau, F0, grid, 1)


def convention_check(grid: int) -> tuple[str, int, str]:
    """Which reading of U the figures need: safe fraction and linear stability of the origin for each.

    For every reading in ``CONVENTIONS`` and every controlled panel (feedback on): the safe
    fraction, and the rightmost characteristic root (``qcar.stability.rightmost_roots``).
    Returns (Markdown table, the common sign the figures need, or 0 if no common sign keeps every
    controlled basin nonempty, sentence with the numbers).
    """
    from qcar.stability import rightmost_roots

    controlled = [p for p, v in PANELS.items() if v[0] or v[1]]
    head = " | ".join(f"{lab}: safe fraction / max Re μ" for lab, _, _ in CONVENTIONS)
    rows = [f"| panel | {head} |", "|---" * (len(CONVENTIONS) + 1) + "|"]
    tally = {lab: {"stable": 0, "nonempty": 0, "frac": []} for lab, _, _ in CONVENTIONS}
    for panel in controlled:
        b1, b2, tau, F0, _ = PANELS[panel]
        cells = []
        for lab, s1, s2 in CONVENTIONS:
            _, m = _convention_basin(panel, grid, s1, s2)
            a = rightmost_roots(s1 * b1, s2 * b2, tau, feedback_sign=1, count=2).spectral_abscissa
            cells.append(f"{m['safe_fraction']:.3f} / {a:+.3f}")
            tally[lab]["stable"] += a < 0
            tally[lab]["nonempty"] += m["safe_fraction"] > 0
            tally[lab]["frac"].append(m["safe_fraction"])
        rows.append(f"| {panel} | " + " | ".join(cells) + " |")
    _, m7 = panel_basin("7", grid)
    a7 = rightmost_roots(0.0, 0.0, 0.0, count=2).spectral_abscissa
    n = len(controlled)
    parts = [f"{lab}: {t['nonempty']} of {n} controlled panels keep a safe basin "
             f"(safe fractions {min(t['frac']):.3f}–{max(t['frac']):.3f}), {t['stable']} of {n} have a stable origin"
             for lab, t in tally.items()]
    keep = [(lab, s1, s2) for lab, s1, s2 in CONVENTIONS if tally[lab]["nonempty"] == n]
    common = [s1 for _, s1, s2 in keep if s1 == s2]
    need = common[0] if len(common) == 1 else 0
    if need:
        concl = (f"only U = {'+' if need > 0 else '−'}(b1 y(t−τ) + b2 ẏ(t−τ)) (feedback sign {need:+d}) among "
                 f"the common-sign readings keeps every controlled basin, so that is the convention the figures need")
    elif keep:
        concl = "the readings that keep every controlled basin are " + ", ".join(k[0] for k in keep)
    else:
        concl = "no reading tried keeps every controlled basin"
    text = ("; ".join(parts) + f". Without feedback (Fig. 7, safe fraction {m7['safe_fraction']:.3f}) the origin "
            f"has max Re μ = {a7:+.4f} (linear damping α = {ModelParameters().alpha:.4f}). So " + concl + ".")
    return "\n".join(rows), need, text


SENSITIVITY_PANELS = ("7", "10a", "12a", "12b")


def sensitivity_variants(grid):
    """(name, changes) of the unstated choices varied one at a time."""
    return [("baseline", {}),
            ("window [−1, 1]²", dict(window=(-1.0, 1.0, -1.0, 1.0))),
            ("window [−2, 2]²", dict(window=(-2.0, 2.0, -2.0, 2.0))),
            ("10 periods", dict(periods=10)),
            ("40 periods", dict(periods=40)),
            ("escape 1.2√(−1/λ)", dict(escape_factor=1.2)),
            ("escape 4√(−1/λ)", dict(escape_factor=4.0)),
            ("history at rest (0, 0)", dict(history="rest")),
            (f"grid {2 * grid}", dict(grid=2 * grid))]


def sensitivity(grid: int) -> tuple[str, dict]:
    """Markdown: how the measures move with window, run length, escape radius, history and grid.

    Returns the table and, per measure, the largest change from the baseline over all variants and panels.
    """
    base = dict(window=basins.DEFAULT_WINDOW, periods=basins.DEFAULT_PERIODS, escape_factor=basins.ESCAPE_FACTOR,
                history="initial")
    rows = ["| panel | variant | safe fraction | D set | D boundary | 2 − α |", "|---|---|---|---|---|---|"]
    spread = {"safe fraction": 0.0, "D set": 0.0, "D boundary": 0.0, "2 − α": 0.0}
    for panel in SENSITIVITY_PANELS:
        ref = None
        for name, change in sensitivity_variants(grid):
            kw = dict(base)
            kw.update(change)
            g = kw.pop("grid", grid)
            _, m = panel_basin(panel, g, FIGURE_SIGN, kw["window"], kw["periods"], kw["escape_factor"],
                               kw["history"])
            vals = {"safe fraction": m["safe_fraction"], "D set": m["dimension_safe_set"]["value"],
                    "D boundary": m["dimension_boundary"]["value"], "2 − α": m["uncertainty_exponent"]["dimension"]}
            if ref is None:
                ref = vals
            for k in spread:
                if np.isfinite(vals[k]) and np.isfinite(ref[k]):
                    spread[k] = max(spread[k], abs(vals[k] - ref[k]))
            rows.append(f"| {panel} | {name} | " + " | ".join(f"{vals[k]:.3f}" for k in spread) + " |")
    return "\n".join(rows), spread


def sampled_uncertainty(points: int) -> str:
    """Markdown: MGOY exponent from fresh integrations (eps below the grid spacing) for Figs. 7 and 12."""
    rows = ["| panel | α (95% CI) | 2 − α | ε range |", "|---|---|---|---|"]
    for panel in ("7", "12a", "12b"):
        r = basins.uncertainty_exponent_sampled(panel_params(panel), points=points)
        rows.append(f"| {panel} | {_fmt(r)} | {r['dimension']:.3f} | "
                    f"{r['fit_range']['eps'][0]:g}–{r['fit_range']['eps'][1]:g} |")
    return "\n".join(rows)


CLAIM_F0 = 0.364
CLAIM_GAIN = 0.3
CLAIM_DELAYS = (0.1, 0.4)  # the paper's Fig. 12 delay, and a smaller one ("at small delay")


def claim_fig12(grid: int, sign: int = FIGURE_SIGN) -> tuple[str, str]:
    """The claim "delayed state feedback erodes the safe basin less than delayed velocity feedback at small delay".

    State feedback (b1, b2) = (0.3, 0) against velocity feedback (0, 0.3) at F0 = 0.364, for each delay in
    ``CLAIM_DELAYS`` and under both signs of U. "Erodes less" is read as "keeps the larger safe fraction".
    Returns (Markdown table, verdict sentence); the verdict is judged under ``sign``.
    """
    rows = ["| sign of U | τ | safe fraction, state feedback | safe fraction, velocity feedback | "
            "D set, state / velocity | 2 − α, state / velocity |", "|---|---|---|---|---|---|"]
    keep = {}
    for s in (sign, -sign):
        for tau in CLAIM_DELAYS:
            _, a = basin_at(CLAIM_GAIN, 0.0, tau, CLAIM_F0, grid, s)
            _, b = basin_at(0.0, CLAIM_GAIN, tau, CLAIM_F0, grid, s)
            keep[(s, tau)] = (a["safe_fraction"], b["safe_fraction"])
            rows.append(f"| {s:+d} | {tau:g} | {a['safe_fraction']:.3f} | {b['safe_fraction']:.3f} | "
                        f"{a['dimension_safe_set']['value']:.3f} / {b['dimension_safe_set']['value']:.3f} | "
                        f"{a['uncertainty_exponent']['dimension']:.3f} / "
                        f"{b['uncertainty_exponent']['dimension']:.3f} |")
    held = [tau for tau in CLAIM_DELAYS if keep[(sign, tau)][0] > keep[(sign, tau)][1]]
    desc = ", ".join(f"τ = {tau:g}: state {keep[(sign, tau)][0]:.3f} vs velocity {keep[(sign, tau)][1]:.3f}"
                     for tau in CLAIM_DELAYS)
    if len(held) == len(CLAIM_DELAYS):
        verdict = f"reproduced under sign {sign:+d} (state feedback keeps the larger safe fraction; {desc})"
    elif held:
        verdict = (f"differs: under sign {sign:+d} state feedback keeps more safe basin only at τ = "
                   f"{', '.join(f'{t:g}' for t in held)} ({desc})")
    else:
        verdict = (f"differs: under sign {sign:+d} velocity feedback keeps more of the safe basin, the opposite of "
                   f"the claim ({desc})")
    return "\n".join(rows), verdict


def _printed_spread():
    vals = [v[4] for v in PANELS.values() if v[0] or v[1]]
    return max(vals) - min(vals)


def report_markdown(out_dir, full: bool = False) -> str:
    """Markdown section body for the reproduction report (assumes fig7..fig12.png are in out_dir)."""
    grid = FULL_GRID if full else QUICK_GRID
    # the side tables run many basins: coarser grids keep the full report within minutes
    sgrid = 128 if full else 64
    conv_grid = QUICK_GRID  # the finding there is empty against nonempty, which 100² resolves
    conv_table, need, conv_text = convention_check(conv_grid)
    sens_table, spread = sensitivity(sgrid)
    claim_table, claim_verdict = claim_fig12(grid)
    parts = [
        "Figures: " + ", ".join(f"`fig{n}.png`" for n in range(7, 13)) + f" (in {Path(out_dir).name}/).",
        "",
        f"Choices (the paper states none): window y1, y2 ∈ [{basins.DEFAULT_WINDOW[0]:g}, "
        f"{basins.DEFAULT_WINDOW[1]:g}] × [{basins.DEFAULT_WINDOW[2]:g}, {basins.DEFAULT_WINDOW[3]:g}], "
        f"history = the initial state held for t < 0, escape once |y1| > {basins.ESCAPE_FACTOR:g}√(−1/λ), "
        f"{basins.DEFAULT_PERIODS} forcing periods 2π/Ω, grid {grid}², RK4 step {basins.dde.DEFAULT_STEP:g} "
        f"(divided to fit τ), feedback sign {FIGURE_SIGN:+d} (see the convention check).",
        "",
        "### The paper's dimension beside qcar's three measures",
        "",
        dimension_table(grid),
        "",
        "### What the paper's \"fractal dimension\" is",
        "",
        interpretation_text(grid),
        "",
        f"### Which sign of U the figures need ({conv_grid}², each cell: safe fraction / rightmost root of the "
        "linearisation at the origin)",
        "",
        conv_table,
        "",
        f"Verdict: {conv_text}"
        + ("" if need in (0, FIGURE_SIGN) else f" (the figures above were drawn with sign {FIGURE_SIGN:+d}: "
                                               "they should be redrawn)"),
        "",
        f"### Sensitivity to the unstated choices ({sgrid}², one choice changed at a time)",
        "",
        sens_table,
        "",
        "Largest change from the baseline over these variants: "
        + ", ".join(f"{k} {v:.3f}" for k, v in spread.items())
        + f". The printed values of the controlled panels differ from one another by at most {_printed_spread():.3f}; "
        + ("the unstated choices move qcar's safe-set dimension by more than that, so the paper's digit-level "
           "trends cannot be checked without its choices." if spread["D set"] > _printed_spread() else
           "the unstated choices move qcar's safe-set dimension by less than that."),
        "",
        "### Uncertainty exponent from fresh integrations (below the grid spacing)",
        "",
        sampled_uncertainty(4000 if full else 1000),
        "",
        "### Claim: delayed state feedback erodes the safe basin less than delayed velocity feedback (Fig. 12)",
        "",
        claim_table,
        "",
        f"Verdict: {claim_verdict}.",
    ]
    return "\n".join(parts) + "\n"
