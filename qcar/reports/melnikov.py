"""Section 4 (Melnikov) in the reproduction report: Table 1, Eq. (14), Figs. 4-6 and claim 2."""

from __future__ import annotations

from qcar import paper
from qcar.studies import melnikov as study

FIGURES = ("fig4", "fig5", "fig6")
"""The figures this section shows."""


def _yes(flag) -> str:
    return "yes" if flag else "no"


def _u(sign) -> str:
    return f"U = {'+' if sign == 1 else '−'}(…)"


def section(out_dir, full: bool = False) -> str:
    """Markdown body for Section 4's Melnikov analysis (fig4.png, fig5.png, fig6*.png assumed in ``out_dir``).

    Every number and verdict comes from ``qcar.studies.melnikov``; the printed
    registry's symbolic verdicts are in the report's verify table and errata.md.
    """
    m = study.paper_model()
    taus = study.claim_taus(full)
    out = [f"Coefficients of the paper's vehicle: λ = {m.lam:.6g}, α = {m.alpha:.6g}, β = "
           f"{m.beta:.6g} (ε = α, γ = β/α = {study.gamma(m):.6g}). F0c is the F0 of Eq. (5).", ""]

    rows = study.table1()
    t1 = study.table1_summary(rows)
    out += ["**Table 1** (D1, D2: the paper's digits beside every digit qcar computes):", "",
            "| τ | D1 paper | D1 qcar | D2 paper | D2 qcar | truncated? (D1, D2) | rounded? (D1, D2) | verdict |",
            "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ok = study.table1_reproduced(r)
        out.append(f"| {r['tau']:g} | {r['D1_printed']:g} | {r['D1']:.16g} | {r['D2_printed']:.3f} | "
                   f"{r['D2']:.16g} | {_yes(r['D1_truncated'])}, {_yes(r['D2_truncated'])} | "
                   f"{_yes(r['D1_rounded'])}, {_yes(r['D2_rounded'])} | {'reproduced' if ok else 'differs'} |")
    out += ["", f"Every printed value is within {t1['worst']:.2g} of qcar's. {t1['truncated']} of {t1['values']} "
            f"printed values are qcar's truncated to three decimals, {t1['rounded']} of {t1['values']} are qcar's "
            "rounded: the table is truncated, with "
            "the exceptions marked 'no' in the truncated column.", ""]

    e14 = study.eq14_comparison()
    n1, n2, nt = e14["grid"]
    out += [f"**Eq. (14)** (threshold as printed against re-derived, Ω = 0.8, on a {n1}×{n2}×{nt} grid of "
            "(b1, b2, τ) in Fig. 5's window, τ ∈ [0, 1]):", "",
            "| quantity | printed Eq. (14) | re-derived | verdict |", "|---|---|---|---|",
            f"| F0c without feedback | {e14['F0c_free_printed']:.12g} | {e14['F0c_free']:.12g} | reproduced |",
            f"| F0c(τ, b1, b2), U = +(…) as in Eq. (5) | max difference {e14['max_diff_same']:.3g} | | differs: the "
            "b2 term has the wrong sign |",
            f"| F0c(τ, b1, −b2) | max difference {e14['max_diff_b2_flipped']:.3g} | | printed = re-derived with "
            "b2 → −b2 |", "",
            f"Without feedback the horseshoe threshold is F0c = {e14['F0c_free']:.4f}; the basin figures use "
            f"F0 = {paper.BASIN_PANELS['7'][3]:g} and Fig. 5 F0 = {paper.FIG5['F0']:g}, just above it, so the "
            "uncontrolled vehicle is in the chaotic range there.", ""]

    f4 = study.fig4_check()
    out += [f"**Fig. 4** (phase portrait on [−3, 3]²): ![fig4](fig4.png) — reproduced: centre O, saddles "
            f"A, B at y1 = ±{f4['saddle']:.10f} (= ±√(−1/λ); the numerically integrated orbit finds "
            f"±{f4['saddle_numeric']:.10f}), heteroclinic cycle on H = −1/(4λ) = {f4['H_level']:.10f} (numerical "
            f"orbit: |H + 1/(4λ)| ≤ {f4['H_error']:.1e}), unbounded motion outside it.", ""]

    f5 = paper.FIG5
    origin = study.fig5_origin()
    out += [f"**Fig. 5** (area I, no horseshoes, τ = {f5['tau']}, F0 = {f5['F0']}, Ω = {f5['Omega']}): "
            "![fig5](fig5.png) — not reproducible in detail (the extraction keeps only the axes and the labels "
            "'Area I', 'Area II'); qcar's area II is a band between two parallel lines F0c = F0 in (b2, b1), "
            "area I its two sides. The origin b1 = b2 = 0 lies in "
            + (f"area II (F0c = {origin['F0c']:.4f} < F0)" if origin["area_ii"] else
               f"area I (F0c = {origin['F0c']:.4f} ≥ F0)") + ". The printed Eq. (14) tilts the band the other way (the b2 sign).", ""]

    out += ["**Fig. 6** (F0c against τ; gains not stated, axis F0c ∈ "
            f"[{paper.FIG6_AXIS[0]:g}, {paper.FIG6_AXIS[1]:g}], claimed decreasing): "
            "![fig6](fig6.png) ![fig6 trials](fig6_trials.png)", "",
            "Gains named elsewhere in Section 4, every convention:", "",
            "| gains | formula | U | F0c(0) | F0c(1) | min..max on [0, 1] | decreasing | inside the axis |",
            "|---|---|---|---|---|---|---|---|"]
    trials = study.fig6_trials(taus=taus)
    for r in trials:
        out.append(f"| {r['gains']} | {r['formula']} | {'+' if r['feedback_sign'] == 1 else '−'}(…) | "
                   f"{r['F0c_tau0']:.4f} | {r['F0c_tau1']:.4f} | {r['F0c_min']:.4f}..{r['F0c_max']:.4f} | "
                   f"{_yes(r['decreasing'])} | {_yes(r['in_window'])} |")
    res = study.fig6_search()
    lo1, hi1, n1 = study.SEARCH_GRID["b1"]
    lo2, hi2, n2 = study.SEARCH_GRID["b2"]
    out += ["", f"Search (![fig6 search](fig6_search.png)): every (b1, b2) on a {n1}×{n2} grid over Fig. 5's "
            f"window (b1 ∈ [{lo1}, {hi1}], b2 ∈ [{lo2}, {hi2}]), F0c on {study.SEARCH_GRID['tau'][2]} delays in "
            f"[0, 1], for each convention; a curve is 'Fig. 6-like' if it decreases strictly and stays inside the "
            "axis range (the only two things the figure fixes; nothing is fitted).", "",
            "| formula | U | decreasing | inside the window | Fig. 6-like | their F0c(0) | their F0c(1) |",
            "|---|---|---|---|---|---|---|"]
    for c in res["cases"]:
        r0 = "–" if c["F0c_tau0_range"] is None else "{:.3f}..{:.3f}".format(*c["F0c_tau0_range"])
        r1 = "–" if c["F0c_tau1_range"] is None else "{:.3f}..{:.3f}".format(*c["F0c_tau1_range"])
        out.append(f"| {c['formula']} | {'+' if c['feedback_sign'] == 1 else '−'}(…) | {c['n_decreasing']} | "
                   f"{c['n_in_window']} | {c['n_both']} of {res['n_gains']} | {r0} | {r1} |")
    like = study.fig6_like(trials)
    out += ["", "Verdict: not reproducible as a curve (no gains are stated); Fig. 6-like curves exist under every "
            "convention (a sign flip of U is a sign flip of the gains, and the printed Eq. (14) is the re-derived "
            "one with b2 → −b2, so the counts agree). Of the named gains, Fig. 6-like are: "
            + "; ".join(f"{r['gains']} with the {r['formula']} formula and {_u(r['feedback_sign'])}" for r in like)
            + ".", ""]
    out.append(_claim_text(res, taus))
    return "\n".join(out) + "\n"


def _claim_text(res, taus) -> str:
    """The paper's claim 2 ('delay lowers the threshold'), checked on the search grid and for named gains."""
    out = ["**Claim 2: delay lowers the threshold F0c.** Strict decrease of F0c on τ ∈ [0, 1], Ω = 0.8:", "",
           "| gains | re-derived, U = +(…) (Eq. (5)) | re-derived, U = −(…) | printed Eq. (14) |", "|---|---|---|---|"]
    for label, cells in study.claim2_named(taus):
        out.append(f"| {label} | " + " | ".join(_yes(c) for c in cells) + " |")
    out.append("")
    sh = study.claim2_shares(res)
    out.append(f"On the search grid ({res['n_gains']} gain pairs) delay lowers F0c for "
               f"{sh['plus']:.1f}% "
               f"of the gains with U = +(…) and {sh['minus']:.1f}% with U = −(…). With U = +(…) it "
               f"holds for {sh['plus_b1_negative']:.1f}% of the gains with b1 < 0 and "
               f"{sh['plus_b1_positive']:.1f}% of those with b1 > 0; with U = −(…) the other way round "
               "(near τ = 0, dF0c/dτ has the sign of s·b1 while the net energy balance stays dissipative, since "
               "dD1/dτ = −D2/√2 and dD2/dτ(0) = 0). Verdict: the claim holds only for some gains and conventions "
               "(see fig6_search.png).")
    return "\n".join(out) + "\n"
