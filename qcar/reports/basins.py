"""Section 4 (basins) in the reproduction report: Figs. 7-12, the paper's "fractal dimension", the sign of U,
the sensitivity to unstated choices, and the Fig. 12 claim."""

from __future__ import annotations

import numpy as np

from qcar import paper
from qcar.conventions import (BASIN_COARSE_STEP, BASIN_FINE_STEP, BASIN_SETTLE_TOL, DEFAULT_PERIODS, DEFAULT_WINDOW,
                              ESCAPE_FACTOR, FIGURE_FEEDBACK_SIGN)
from qcar.studies import basins as study

FIGURES = ("fig7", "fig8", "fig9", "fig10", "fig11", "fig12")
"""The figures this section shows."""


def _fmt(m, key="value"):
    v = m[key]
    ci = m["ci"] if key == "value" else m["dimension_ci"]
    if not np.isfinite(v):
        return "–"
    return f"{v:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]"


def dimension_table(grid: int) -> str:
    """Markdown: the paper's dimension beside qcar's measures for each panel, with a verdict per panel."""
    meas = study.panel_measures(grid)
    reading = study.interpretation(grid)["closest"]
    _, meas0 = study.panel_basin("7", grid)

    def fr(m):
        return "–" if m["fit_range"] is None else "{:g}–{:g}".format(*m["fit_range"]["pixels"])

    rows = ["| panel | b1 | b2 | τ | F0 | paper | safe fraction | D set (95% CI) | D boundary (95% CI) "
            "| 2 − α (95% CI) | α | verdict (paper vs " + reading + ") |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for panel, (b1, b2, tau, F0, printed) in paper.BASIN_PANELS.items():
        m = meas[panel]
        ue = m["uncertainty_exponent"]
        rows.append(f"| {panel} | {b1:g} | {b2:g} | {tau:g} | {F0:g} | {printed} | {m['safe_fraction']:.3f} | "
                    f"{_fmt(m['dimension_safe_set'])} | {_fmt(m['dimension_boundary'])} | "
                    f"{_fmt(ue, 'dimension')} | {ue['value']:.3f} | {study.panel_verdict(panel, grid, reading)} |")
    fits = (f"Fit ranges ({grid}×{grid}, pixel = {study.pixel_size(grid):.4g} state units): "
            f"safe set boxes {fr(meas0['dimension_safe_set'])} px, boundary boxes "
            f"{fr(meas0['dimension_boundary'])} px, uncertainty ε {fr(meas0['uncertainty_exponent'])} px; "
            "CIs are the 95% regression intervals of the log-log slope (statistical only, not the fit-range "
            "effect, which the sensitivity table shows).")
    return "\n".join(rows) + "\n\n" + fits


def interpretation_text(grid: int) -> str:
    """Markdown: what the paper's "fractal dimension" is, confirmed or refuted from the numbers."""
    info = study.interpretation(grid)
    lines = ["| measure | mean abs(paper − qcar) over the panels | Spearman ρ with the paper |", "|---|---|---|"]
    for name, d in info["per_measure"].items():
        lines.append(f"| {name} | {d['mean_abs_diff']:.3f} | {d['spearman']:+.2f} |")
    closest = info["closest"]
    sr = study.safe_set_reading(grid)
    verdict = "confirmed" if sr["confirmed"] else "refuted"
    (bd_lo, bd_hi), (ue_lo, ue_hi), (pr_lo, pr_hi) = sr["boundary"], sr["uncertainty"], sr["printed"]
    text = [
        "\n".join(lines), "",
        f"The printed numbers are closest to qcar's **{closest}**. The reading \"box-counting dimension of the "
        f"safe set (≈ 2 for a basin with a smooth boundary)\" is **{verdict}** by the figures' numbers: on the "
        f"panels the paper calls smooth (Figs. 8–11) qcar's boundary dimensions are "
        f"{bd_lo:.3f}–{bd_hi:.3f} and 2 − α is {ue_lo:.3f}–{ue_hi:.3f}, near 1 as a smooth curve's, "
        f"while the printed values there are {pr_lo:.3f}–{pr_hi:.3f}; a boundary "
        "dimension near 2 would mean a boundary filling the plane, the opposite of smooth.",
    ]
    checks = []
    for t in study.forcing_trend(grid):
        f0s = t["F0"]
        checks.append(f"τ = {t['tau']:g}, F0 = {f0s[0]:g} → {f0s[-1]:g}: paper "
                      f"{' → '.join(f'{x:.3f}' for x in t['printed'])} "
                      f"({'decreasing' if t['printed_decreasing'] else 'not monotone'}); qcar D set "
                      f"{' → '.join(f'{x:.3f}' for x in t['qcar'])} "
                      f"({'decreasing' if t['qcar_decreasing'] else 'not monotone'})")
    text += ["", "The paper's trend with the forcing (\"increase in F0 causes the safe basin to erode, the fractal "
             "dimension is reduced\"):", ""] + [f"- {c}" for c in checks]
    return "\n".join(text)


def convention_text(grid: int) -> tuple[str, bool, str]:
    """(Markdown table, whether the figures need redrawing, verdict) of ``qcar.studies.basins.convention_check``."""
    cc = study.convention_check(grid)
    head = " | ".join(f"{lab}: safe fraction / max Re μ" for lab, _, _ in study.U_READINGS)
    rows = [f"| panel | {head} |", "|---" * (len(study.U_READINGS) + 1) + "|"]
    for panel, cells in cc["cells"].items():
        rows.append(f"| {panel} | " + " | ".join(f"{f:.3f} / {a:+.3f}" for f, a in cells) + " |")
    n = cc["n"]
    parts = [f"{lab}: {t['nonempty']} of {n} controlled panels keep a safe basin "
             f"(safe fractions {t['frac_range'][0]:.3f}–{t['frac_range'][1]:.3f}), {t['stable']} of {n} have a "
             "stable origin"
             for lab, t in cc["tally"].items()]
    need = cc["need"]
    if need:
        concl = (f"only U = {'+' if need > 0 else '−'}(b1 y(t−τ) + b2 ẏ(t−τ)) (feedback sign {need:+d}) among "
                 f"the common-sign readings keeps every controlled basin, so that is the convention the figures need")
    elif cc["keep"]:
        concl = "the readings that keep every controlled basin are " + ", ".join(k[0] for k in cc["keep"])
    else:
        concl = "no reading tried keeps every controlled basin"
    f7, a7, alpha = cc["free"]
    text = ("; ".join(parts) + f". Without feedback (Fig. 7, safe fraction {f7:.3f}) the origin "
            f"has max Re μ = {a7:+.4f} (linear damping α = {alpha:.4f}). So " + concl + ".")
    return "\n".join(rows), cc["redraw"], text


def sensitivity_text(grid: int) -> tuple[str, dict]:
    rows, spread = study.sensitivity(grid)
    lines = ["| panel | variant | safe fraction | D set | D boundary | 2 − α |", "|---|---|---|---|---|---|"]
    for panel, name, vals in rows:
        lines.append(f"| {panel} | {name} | " + " | ".join(f"{vals[k]:.3f}" for k in study.SENSITIVITY_KEYS) + " |")
    return "\n".join(lines), spread


def sampled_text(points: int) -> str:
    rows = ["| panel | α (95% CI) | 2 − α | ε range |", "|---|---|---|---|"]
    for panel, r in study.sampled_uncertainty(points).items():
        rows.append(f"| {panel} | {_fmt(r)} | {r['dimension']:.3f} | "
                    f"{r['fit_range']['eps'][0]:g}–{r['fit_range']['eps'][1]:g} |")
    return "\n".join(rows)


def claim_text(grid: int, sign: int = FIGURE_FEEDBACK_SIGN) -> tuple[str, str]:
    c = study.claim_fig12(grid, sign)
    rows = ["| sign of U | τ | safe fraction, state feedback | safe fraction, velocity feedback | "
            "D set, state / velocity | 2 − α, state / velocity |", "|---|---|---|---|---|---|"]
    for s, tau, a, b in c["rows"]:
        rows.append(f"| {s:+d} | {tau:g} | {a['safe_fraction']:.3f} | {b['safe_fraction']:.3f} | "
                    f"{a['dimension_safe_set']['value']:.3f} / {b['dimension_safe_set']['value']:.3f} | "
                    f"{a['uncertainty_exponent']['dimension']:.3f} / "
                    f"{b['uncertainty_exponent']['dimension']:.3f} |")
    keep, held = c["fractions"], c["held"]
    desc = ", ".join(f"τ = {tau:g}: state {keep[(sign, tau)][0]:.3f} vs velocity {keep[(sign, tau)][1]:.3f}"
                     for tau in study.CLAIM_DELAYS)
    if c["held_everywhere"]:
        verdict = f"reproduced under sign {sign:+d} (state feedback keeps the larger safe fraction; {desc})"
    elif held:
        verdict = (f"differs: under sign {sign:+d} state feedback keeps more safe basin only at τ = "
                   f"{', '.join(f'{t:g}' for t in held)} ({desc})")
    else:
        verdict = (f"differs: under sign {sign:+d} velocity feedback keeps more of the safe basin, the opposite of "
                   f"the claim ({desc})")
    return "\n".join(rows), verdict


def section(out_dir, full: bool = False) -> str:
    """Markdown body for Figs. 7-12 (fig7..fig12.png assumed in ``out_dir``)."""
    grid = study.grid_for(full)
    sgrid = study.side_grid(full)
    conv_grid = study.QUICK_GRID  # the finding there is empty against nonempty, which 100² resolves
    conv_table, redraw, conv_text = convention_text(conv_grid)
    sens_table, spread = sensitivity_text(sgrid)
    claim_table, claim_verdict = claim_text(grid)
    spread_printed = study.printed_spread()
    exceeds = study.choices_exceed_printed(spread)
    parts = [
        "Figures 7-12 are shown, each with its verdict, at the end of this section.",
        "",
        f"Choices (the paper states none): window y1, y2 ∈ [{DEFAULT_WINDOW[0]:g}, "
        f"{DEFAULT_WINDOW[1]:g}] × [{DEFAULT_WINDOW[2]:g}, {DEFAULT_WINDOW[3]:g}], "
        f"history = the initial state held for t < 0, escape once |y1| > {ESCAPE_FACTOR:g}√(−1/λ), "
        f"{DEFAULT_PERIODS} forcing periods 2π/Ω, grid {grid}², RK4 at step {BASIN_COARSE_STEP:g} for every cell "
        f"and again at finer steps down to {BASIN_FINE_STEP:g} for the cells whose fate is in doubt (qcar.refine; "
        f"steps divided to fit τ; a cell stops once its state at successive forcing periods changes by at most "
        f"{BASIN_SETTLE_TOL:g}, settled on a period-1 orbit; their fate accuracy is in docs/basins.md), feedback sign "
        f"{FIGURE_FEEDBACK_SIGN:+d} (see the convention check).",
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
        + (f" (the figures above were drawn with sign {FIGURE_FEEDBACK_SIGN:+d}: they should be redrawn)"
           if redraw else ""),
        "",
        f"### Sensitivity to the unstated choices ({sgrid}², one choice changed at a time)",
        "",
        sens_table,
        "",
        "Largest change from the baseline over these variants: "
        + ", ".join(f"{k} {v:.3f}" for k, v in spread.items())
        + f". The printed values of the controlled panels differ from one another by at most {spread_printed:.3f}; "
        + ("the unstated choices move qcar's safe-set dimension by more than that, so the paper's digit-level "
           "trends cannot be checked without its choices." if exceeds else
           "the unstated choices move qcar's safe-set dimension by less than that."),
        "",
        "### Uncertainty exponent from fresh integrations (below the grid spacing)",
        "",
        sampled_text(study.sampled_points(full)),
        "",
        "### Claim: delayed state feedback erodes the safe basin less than delayed velocity feedback (Fig. 12)",
        "",
        claim_table,
        "",
        f"Verdict: {claim_verdict}.",
        "",
        "### Figs. 7-12",
        "",
    ]
    reading = study.interpretation(grid)["closest"]
    for fig, panels in study.FIGURE_PANELS.items():
        verdicts = "; ".join(f"({p[-1] if p[-1] in 'ab' else p}) {study.panel_verdict(p, grid, reading)}"
                             for p in panels)
        what = ", ".join(f"b1 = {paper.BASIN_PANELS[p][0]:g}, b2 = {paper.BASIN_PANELS[p][1]:g}, "
                         f"τ = {paper.BASIN_PANELS[p][2]:g}, F0 = {paper.BASIN_PANELS[p][3]:g}" for p in panels)
        parts += [f"![{fig}]({fig}.png)", "",
                  f"*{fig.replace('fig', 'Fig. ')}: the safe basin of Eq. (5) at {what} (sign of U "
                  f"{FIGURE_FEEDBACK_SIGN:+d}), with qcar's three measures. Verdict, the paper's \"fractal dimension\" "
                  f"against qcar's {reading}: {verdicts}.*", ""]
    return "\n".join(parts) + "\n"
