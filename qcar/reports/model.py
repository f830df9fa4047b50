"""Section 2 in the reproduction report: the model, its nondimensionalisation, and Fig. 2 (the damper loop)."""

from __future__ import annotations

from qcar.conventions import PAPER_PHYSICAL
from qcar.model import paper_dimensionless
from qcar.reports.errata import section_verdicts
from qcar.studies.model import AMPLITUDES_M, loop_summary, verdict_summary

FIGURES = ("fig2",)
"""The figures this section shows."""


def section(out_dir, full: bool = False) -> str:
    """Markdown body for Section 2 (fig2.png assumed in ``out_dir``)."""
    d = paper_dimensionless()
    phys = ", ".join(f"{k} = {v:g}" for k, v in PAPER_PHYSICAL.items())
    loops = loop_summary(AMPLITUDES_M)
    peak, areas = loops["peak"], loops["areas"]
    v = verdict_summary(section_verdicts("2"))
    judged = (f"all {v['total']} match their re-derivation" if not v["differ"] else
              f"{v['matching']} of {v['total']} match their re-derivation; "
              + ", ".join(f"[{i}](errata.md#{i.lower()})" for i in v["differ"]) + " differ")
    return "\n".join([
        f"The paper's car (SI units): {phys}. The generated map of Eqs. (2), (4), (8) gives "
        f"ω = {d['omega']:.6g} rad/s, λ = {d['lam']:.6g}, α = {d['alpha']:.6g}, β = {d['beta']:.6g}, "
        f"γ = {d['gamma']:.6g}. Of the printed equations and results of Section 2, {judged}.",
        "",
        "![fig2](fig2.png)",
        "",
        f"*Fig. 2: the MR damper's force Fh(y, ẏ) of Eq. (1) over one period of y = Y sin(0.8 ω T), "
        f"Y = {', '.join(f'{1e3 * a:g}' for a in AMPLITUDES_M)} mm (the paper states only Ω = 0.8; the "
        f"amplitudes are qcar's choice), peak force {peak:.4g} N, loop areas "
        f"{', '.join(f'{x:.3g}' for x in areas)} J. Verdict: qualitatively reproduced (a closed hysteresis loop "
        "whose area grows with the amplitude); not comparable point by point, the paper's amplitude being "
        "unstated.*",
        "",
    ])
