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
    res0, meas0 = study.panel_basin("7", grid)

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
    info = study.interpretation(grid)
    meas = study.panel_measures(grid)
    lines = ["| measure | mean abs(paper − qcar) over the panels | Spearman ρ with the paper |", "|---|---|---|"]
    for name, d in info["per_measure"].items():
        lines.append(f"| {name} | {d['mean_abs_diff']:.3f} | {d['spearman']:+.2f} |")
    closest = info["closest"]
    smooth = study.smooth_panels()
    bd = [meas[p]["dimension_boundary"]["value"] for p in smooth]
    ue = [meas[p]["uncertainty_exponent"]["dimension"] for p in smooth]
    verdict = "confirmed" if closest == study.SAFE_SET else "refuted"
    printed_smooth = [paper.BASIN_PANELS[p][4] for p in smooth]
    text = [
        "\n".join(lines), "",
        f"The printed numbers are closest to qcar's **{closest}**. The reading \"box-counting dimension of the "
        f"safe set (≈ 2 for a basin with a smooth boundary)\" is **{verdict}** by the figures' numbers: on the "
        f"panels the paper calls smooth (Figs. 8–11) qcar's boundary dimensions are "
        f"{min(bd):.3f}–{max(bd):.3f} and 2 − α is {min(ue):.3f}–{max(ue):.3f}, near 1 as a smooth curve's, "
        f"while the printed values there are {min(printed_smooth):.3f}–{max(printed_smooth):.3f}; a boundary "
        "dimension near 2 would mean a boundary filling the plane, the opposite of smooth.",
    ]
    checks = []
    for tau, panels in ((0.1, ["8a", "8b", "9a", "9b"]), (0.4, ["10a", "10b", "11a", "11b"])):
        printed = [paper.BASIN_PANELS[p][4] for p in panels]
        ours = [meas[p]["dimension_safe_set"]["value"] for p in panels]
        f0s = [paper.BASIN_PANELS[p][3] for p in panels]
        checks.append(f"τ = {tau:g}, F0 = {f0s[0]:g} → {f0s[-1]:g}: paper {' → '.join(f'{x:.3f}' for x in printed)} "
                      f"({'decreasing' if _decreasing(printed) else 'not monotone'}); qcar D set "
                      f"{' → '.join(f'{x:.3f}' for x in ours)} "
                      f"({'decreasing' if _decreasing(ours) else 'not monotone'})")
    text += ["", "The paper's trend with the forcing (\"increase in F0 causes the safe basin to erode, the fractal "
             "dimension is reduced\"):", ""] + [f"- {c}" for c in checks]
    return "\n".join(text)


def convention_text(grid: int) -> tuple[str, int, str]:
    """(Markdown table, the sign the figures need or 0, verdict) of ``qcar.studies.basins.convention_check``."""
    cc = study.convention_check(grid)
    head = " | ".join(f"{lab}: safe fraction / max Re μ" for lab, _, _ in study.U_READINGS)
    rows = [f"| panel | {head} |", "|---" * (len(study.U_READINGS) + 1) + "|"]
    for panel, cells in cc["cells"].items():
        rows.append(f"| {panel} | " + " | ".join(f"{f:.3f} / {a:+.3f}" for f, a in cells) + " |")
    n = cc["n"]
    parts = [f"{lab}: {t['nonempty']} of {n} controlled panels keep a safe basin "
             f"(safe fractions {min(t['frac']):.3f}–{max(t['frac']):.3f}), {t['stable']} of {n} have a stable origin"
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
    return "\n".join(rows), need, text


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
    if len(held) == len(study.CLAIM_DELAYS):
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
    # the side tables run many basins: coarser grids keep the full report within minutes
    sgrid = 128 if full else 64
    conv_grid = study.QUICK_GRID  # the finding there is empty against nonempty, which 100² resolves
    conv_table, need, conv_text = convention_text(conv_grid)
    sens_table, spread = sensitivity_text(sgrid)
    claim_table, claim_verdict = claim_text(grid)
    spread_printed = study.printed_spread()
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
        + ("" if need in (0, FIGURE_FEEDBACK_SIGN) else f" (the figures above were drawn with sign "
                                                        f"{FIGURE_FEEDBACK_SIGN:+d}: they should be redrawn)"),
        "",
        f"### Sensitivity to the unstated choices ({sgrid}², one choice changed at a time)",
        "",
        sens_table,
        "",
        "Largest change from the baseline over these variants: "
        + ", ".join(f"{k} {v:.3f}" for k, v in spread.items())
        + f". The printed values of the controlled panels differ from one another by at most {spread_printed:.3f}; "
        + ("the unstated choices move qcar's safe-set dimension by more than that, so the paper's digit-level "
           "trends cannot be checked without its choices." if spread["D set"] > spread_printed else
           "the unstated choices move qcar's safe-set dimension by less than that."),
        "",
        "### Uncertainty exponent from fresh integrations (below the grid spacing)",
        "",
        sampled_text(4000 if full else 1000),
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
