"""Section 3 in the reproduction report: the printed equations, Fig. 3 and the stable-area claim."""

from __future__ import annotations

from qcar.reports.errata import section_verdicts
from qcar.studies import stability as study

FIGURES = ("fig3",)
"""The figures this section shows."""


def section(out_dir, full: bool = False) -> str:
    """Markdown body for Section 3 (fig3.png and fig3_regions.png assumed in ``out_dir``)."""
    alpha = study.paper_model().alpha
    lines = ["| entry | printed | qcar | verdict |", "|---|---|---|---|"]
    for v in section_verdicts("3"):
        verdict = "reproduced" if v["status"] == "match" else f"{v['status']}: {v['note']}"
        lines.append(f"| {v['id']} | ${v['printed']}$ | ${v['rederived']}$ | {verdict} |")
    lines.append("")
    claim = study.area_claim(full)
    check = study.spectral_check_summary(full)
    n_checked, n_bad = check["points"], check["disagreements"]
    check_verdict = (f"all {n_checked} labels checked agree with the spectral roots" if not n_bad else
                     f"{n_bad} of {n_checked} labels checked disagree with the spectral roots")
    lines += [
        f"Linearised about y = 0 the model is $\\ddot y + \\alpha\\dot y + y = b_1 y(t-\\tau) + b_2\\dot y(t-\\tau)$ "
        f"with the paper's $\\alpha = {alpha:.5f} < 0$: without feedback the origin is unstable "
        "(roots $-\\alpha/2 \\pm i\\sqrt{1-\\alpha^2/4}$), so the stable set never contains $b_1 = b_2 = 0$; "
        "at $\\tau = 0$ it is the unbounded quadrant $b_1 < 1$, $b_2 < \\alpha$.",
        "",
        "**Fig. 3** (stability boundaries for several delays; the paper's delays are illegible): "
        f"qcar draws τ = {', '.join(f'{t:g}' for t in study.FIGURE_DELAYS)} in `fig3.png`, with every region "
        "labelled by its number of right-half-plane roots (argument principle) and checked against the spectral "
        "roots in `fig3_regions.png`. Verdict: not comparable point by point (the printed figure's delays and "
        "scale cannot be read); the qualitative shape — a bounded stable region that moves and shrinks with τ — "
        "is reproduced.",
        "",
        "![fig3](fig3.png)",
        "",
        "*Fig. 3: the stable gains (b1, b2) for several delays, under the paper's α and, for contrast only, "
        "α → −α. Verdict: not comparable point by point; the shape (a bounded stable region moving and shrinking "
        "with τ) is reproduced.*",
        "",
        "![fig3 regions](fig3_regions.png)",
        "",
        "*Fig. 3 check: every region of each chart labelled with its number of right-half-plane roots; the dots "
        f"are spectral-root checks. Verdict: {check_verdict}.*",
        "",
        "**Claim** \"as the delay grows the stability area shrinks\" (Section 3, Section 7): area of the stable "
        f"set in the $(b_1, b_2)$ plane (grid {claim.grid}² on the box that holds the set — grown until the set "
        "does not touch it, then shrunk to the set's bounding box):",
        "",
        "| τ | stable area | ± (edge cells) | box b1 | box b2 |",
        "|---|---|---|---|---|",
    ]
    for r in claim.rows:
        box1 = f"[{r.b1_range[0]:.3g}, {r.b1_range[1]:.3g}]"
        box2 = f"[{r.b2_range[0]:.3g}, {r.b2_range[1]:.3g}]"
        lines.append(f"| {r.tau:g} | {r.area:.3f}{'' if r.bounded else ' (box-limited)'} | "
                     f"{r.uncertainty:.3f} | {box1} | {box2} |")
    if claim.increases:
        where = ", ".join(f"{a:g} → {b:g}" for a, b in claim.increases)
        verdict = (f"differs: the area shrinks steeply for small τ but not monotonically — it grows again "
                   f"between τ = {where} (beyond the grid uncertainty); the claim holds up to "
                   f"τ = {claim.increases[0][0]:g}")
    else:
        verdict = "reproduced: the area decreases at every step of the table"
    lines += ["", f"Verdict on the claim: {verdict}.", ""]
    return "\n".join(lines)
