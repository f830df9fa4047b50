"""Beyond Section 5's first order in the reproduction report: the primary resonance's exact bifurcation set beside
the first-order folds, and the cycles born at Hopf with their fold of cycles.

Numbers from ``qcar.studies.bifurcations``; figures ``bifurcation_set.png`` and ``hopf_cycles.png``
(``qcar.figures.fig_bifurcations``).
"""

from __future__ import annotations

import math

from qcar.studies import bifurcations as study

FIGURES = ("bifurcation_set", "hopf_cycles")
"""The figures this section shows."""


def _f(x, fmt=".4f") -> str:
    return "–" if x is None or not math.isfinite(x) else format(x, fmt)


def section(out_dir, full: bool = False) -> str:
    """Markdown body (the two figures assumed in ``out_dir``)."""
    ps = study.paper_set(full)
    m = ps.model
    res = study.FULL if full else study.QUICK
    lines = [
        "![bifurcation set](bifurcation_set.png)",
        "",
        f"The 2π/Ω-periodic response of Eq. (5) at the coefficients of the paper's resonance figures (the car, b1, "
        f"b2 = {m.b1:g}, {m.b2:g}, τ = {m.tau:g}, sign of U {m.feedback_sign:+d}) in Ω ∈ [{study.BOX[0][0]:g}, "
        f"{study.BOX[0][1]:g}], F0 ∈ [{study.BOX[1][0]:g}, {study.BOX[1][1]:g}] (`qcar.orbits.bifset`): each curve "
        "is continued as an extended system (the orbit, a critical eigenfunction of its linearisation and, on a "
        "torus curve, the multipliers' angle), and every point is an exact orbit (residual of Eq. (5) below 1e-8) "
        "whose critical multiplier the Floquet monodromy, computed independently, puts within 1e-3 of +1 or −1; a "
        "curve stops where that confirmation would need more than 255 nodes. Curves were started from the "
        "bifurcations of frequency responses at F0 = " + ", ".join(f"{v:g}" for v in res["levels"])
        + f" ({ps.set.starts} starts; {ps.set.skipped} further ones lay on a traced curve).",
        "",
        "| curve | kind | points | Ω | F0 | F0 / F0c(Ω) (Melnikov, re-derived) | ends |",
        "|---|---|---|---|---|---|---|",
    ]
    for i, r in enumerate(ps.curve_rows()):
        lines.append(f"| {i} | {r['kind']} | {r['points']} | [{_f(r['omega'][0])}, {_f(r['omega'][1])}] | "
                     f"[{_f(r['F0'][0])}, {_f(r['F0'][1])}] | [{_f(r['melnikov_ratio'][0], '.3f')}, "
                     f"{_f(r['melnikov_ratio'][1], '.3f')}] | {r['end']} |")
    band = ps.melnikov_band()
    if band is not None:
        lo, hi, above = band
        if above:
            lines += ["", f"Every curve lies above the re-derived Melnikov threshold, at {lo:.3f} to {hi:.3f} times "
                          "F0c(Ω) at its own Ω, and runs beside it: the curves of a softening oscillator's loss of "
                          "its period-1 response gather along the heteroclinic tangency that F0c approximates to "
                          "first order in the damping."]
        else:
            lines += ["", f"The curves lie at {lo:.3f} to {hi:.3f} times the re-derived Melnikov threshold F0c(Ω) at "
                          "their own Ω: some below it."]
    special = ps.special()
    lines += ["", "Codimension-two points located on the curves:", ""]
    if special:
        lines += [f"* **{lab}** at Ω = {w:.6f}, F0 = {F:.6f} (resonant-harmonic amplitude {a:.4f})"
                  for lab, w, F, a in special]
    else:
        lines.append("* none in the box at this resolution")
    cusp = ps.exact_cusp()
    th = ps.theory
    lines.append("")
    if th.rows:
        lines.append(f"First order (multiple scales, the same coefficients) has folds at {len(th.rows)} of the F0 "
                     f"values tried; its critical force is {_f(th.critical_force)}.")
    else:
        lines.append(f"First order (multiple scales, the same coefficients) has **no fold anywhere in the box**: "
                     f"{th.reason}. The exact response is multivalued all the same: "
                     + (f"its lowest cusp is at F0 = {cusp[2]:.4f}, Ω = {cusp[1]:.4f}, where two folds meet, "
                        "with symmetry-breaking and period-doubling curves beside it. "
                        if cusp else "folds exist though no cusp was located. ")
                     + "Section 5's first-order picture (a single-valued response, no critical force) is not what "
                       "Eq. (5) does at the paper's β.")
    cs = study.cycles_study(full)
    ex = cs.model
    lines += [
        "",
        "![cycles born at Hopf](hopf_cycles.png)",
        "",
        f"The cycles born at Hopf points (F0 = 0, `qcar.orbits.cycles`) for the hardening example with little cubic "
        f"damping (λ = {ex.lam:g}, α = {ex.alpha:g}, β = {ex.beta:g}, τ = {ex.tau:g}, printed sign, b2 = "
        f"{ex.b2:g}, continued in b1): the unstable cycles of the subcritical point turn at a fold of cycles into "
        f"large stable ones. The fold of cycles, followed from {cs.fold_branches} subcritical Hopf "
        f"frequencies, is found at {len(cs.folds)} of them and drawn on the (b1, b2) chart beside the Hopf curve: "
        "between the two the rest is linearly stable but can be lost to a finite disturbance.",
        "",
    ]
    for b1, b2, w, end, folds, period, birth, loop in cs.paper_ends:
        text = (f"The paper's car on its subcritical Hopf curve (τ = {cs.paper_model.tau:g}, ω = {w:g}, b1, b2 = "
                f"{b1:.4f}, {b2:.4f}): the unstable cycle continued in b1 reaches a period of {_f(period, '.1f')} "
                f"({_f(birth, '.1f')} at birth) when the continuation ends ({end}), with {folds} fold(s) of cycles "
                "on the way")
        if loop:
            text += (": it approaches the heteroclinic loop through the hilltop saddles, so the car's rest is bounded "
                     "by that loop, not by a fold of cycles.")
        else:
            text += "."
        lines.append(text)
    lines.append("")
    return "\n".join(lines)
