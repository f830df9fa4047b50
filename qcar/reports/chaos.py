"""Section 4 in the reproduction report: is the Melnikov region chaotic? Three tests of the same F0 axis.

Numbers from ``qcar.studies.chaos`` (``section4`` for the three tests, ``hopf_validation`` for what the
unforced car is); figures ``chaos_section4.png`` (``qcar.figures.fig_chaos``) and ``fig3_hopf.png``
(``qcar.figures.fig_stability``).
"""

from __future__ import annotations

import math

from qcar.studies import chaos as study
from qcar.studies.compare import EROSION_SHARE, FRACTAL_LEVEL

FIGURES = ("chaos", "fig3_hopf")
"""The figures this section shows."""


def _f(x, fmt=".3f") -> str:
    return "–" if x is None or not math.isfinite(x) else format(x, fmt)


def _onset(x) -> str:
    return "none in the sweep" if not math.isfinite(x) else f"{x:g}"


def _rayleigh_text(v, who: str) -> str:
    """What the car does without feedback: its self-excited cycle, or why it has none (and the checks made instead)."""
    alpha, pred, sim, why = v.rayleigh[-1]
    if not why:
        return (f"Without feedback {who} (α = {alpha:.4f} < 0) is past the Hopf point α = 0 of a Rayleigh oscillator: "
                f"it is not at rest but on a self-excited cycle of amplitude √(−4α/(3β)) = {pred:.4f} (the DDE "
                f"settles at {sim:.4f}); its bounded motions at F0 = 0 have exponent 0.")
    text = f"Without feedback {who} has no self-excited cycle: {why}."
    done = [row for row in v.rayleigh[:-1] if not row[3]]
    if done:
        text += (" The Rayleigh cycle of its β is checked at negative α instead: " + "; ".join(
            f"at α = {a:g}, √(−4α/(3β)) = {p:.4f} and the DDE settles at {s:.4f}" for a, p, s, _ in done) + ".")
    else:
        text += f" Nor is there one at α = {v.rayleigh[0][0]:g}: {v.rayleigh[0][3]}."
    return text


def _criticality_text(charts) -> str:
    """The criticality of the Hopf curves of Fig. 3's charts, from their labelled points."""
    counts = study.criticality_summary(charts)
    total = counts["total"]
    if total == 0:
        return "The charts of Fig. 3 (`fig3_hopf.png`) have no Hopf curve in their box."
    if counts["subcritical"] == 0:
        return "On the charts of Fig. 3 (`fig3_hopf.png`) every Hopf curve is supercritical."
    if counts["supercritical"] == 0:
        return "On the charts of Fig. 3 (`fig3_hopf.png`) every Hopf curve is subcritical."
    located = counts["located"]
    where = ""
    if located:
        where = (", the criticality changing at the degenerate (Bautin) points located at " + ", ".join(
            f"(b1, b2) = ({p[0]:.3f}, {p[1]:.3f}) for τ = {t:g}" for t, p in located))
    return (f"On the charts of Fig. 3 (`fig3_hopf.png`) the Hopf curves are supercritical at {counts['supercritical']} "
            f"of their {total} points and subcritical at {counts['subcritical']}{where}.")


def _hopf_part(full: bool) -> list[str]:
    from qcar.studies import car_label

    v = study.hopf_validation(full)
    who = "this car" if car_label() else "the paper's car"
    sup, sub = v.supercritical, v.subcritical
    if sup["reason"]:
        sup_text = (f"The supercritical check (τ = {sup['tau']:g}, ω = {sup['omega']:g}) does not apply to {who}: "
                    f"{sup['reason']}")
    else:
        d, r, a = sup["rows"][-1]
        sup_text = (f"Checked by simulation: past the supercritical point τ = {sup['tau']:g}, ω = {sup['omega']:g} "
                    f"(c = {sup['c']:.4f}) by {d:g} the DDE settles at amplitude {a:.5f} against √(−μ/c) = {r:.5f} "
                    f"(ratio {v.supercritical_ratio:.4f})")
    if sub["reason"]:
        sub_text = (f"the subcritical check (τ = {sub['tau']:g}, ω = {sub['omega']:g}) does not apply to {who}: "
                    f"{sub['reason']}.")
    else:
        sd, sr, esc, dec = sub["rows"][-1]
        pd, a0, te = sub["past"]
        fate = f"escapes (t = {te:.0f})" if math.isfinite(te) else "does not escape within the run"
        sub_text = (f"before the subcritical point τ = {sub['tau']:g}, ω = {sub['omega']:g} (c = +{sub['c']:.4f}) by "
                    f"{sd:g} starts on the cycle of amplitude ≤ {dec:.5f} decay and ≥ {esc:.5f} escape, against the "
                    f"unstable cycle {sr:.5f}; {pd:g} past it a start of {a0:g} {fate}.")
    feedback = "stable" if v.feedback_stable else "unstable"
    return [
        "**What the unforced car does.** Section 3 draws where the origin loses stability, not what it loses it "
        "to; the Hopf normal form of Eq. (5) (derived in `derive/hopf.py`, `qcar stability hopf`) says. "
        f"{_rayleigh_text(v, who)} With Fig. 10's gains (sign −1) the origin is {feedback}. "
        f"{_criticality_text(study.fig3_criticality(full))} {sup_text}; {sub_text}",
        "",
        "![fig3 hopf](fig3_hopf.png)",
        "",
    ]


def _window(case, w) -> str:
    """"F0 = a (x F0c)" or "F0 in [a, b] (x–y F0c)"."""
    if w[0] == w[1]:
        return f"F0 = {w[0]:g} ({case.relative(w[0]):.3f} F0c)"
    return f"F0 in [{w[0]:g}, {w[1]:g}] ({case.relative(w[0]):.3f}–{case.relative(w[1]):.3f} F0c)"


def _largest(r) -> str:
    """The largest exponent of a row's bounded motions with its 95 % interval, or "–"."""
    if r.largest is None:
        return "–"
    lam, lo, hi = r.largest
    return f"{lam:+.4f} [{lo:+.4f}, {hi:+.4f}]"


def _row(r, sweep, k) -> str:
    due = sweep.uncertainty_dimension[k]
    lam = _largest(r)
    ex = (f"{r.entropy_exponent:.2f} [{r.entropy_exponent_ci[0]:.2f}, {r.entropy_exponent_ci[1]:.2f}]"
          if math.isfinite(r.entropy_exponent) else "–")
    return (f"| {r.F0:g} | {_f(r.safe_fraction)} | {_f(due)} | {_f(r.S_b, '.4f')} | {_f(r.S_bb)} | {ex} | "
            f"{r.bounded}/{r.starts} | {lam} | {r.motion()} |")


def _verdict(case) -> str:
    s = case.sweep
    lo, hi = case.chaotic_window()
    last = case.first("none")
    frac = case.first("entropy_fractal")
    parts = [f"F0c = {s.F0c:.3f} (Eq. (14) as printed: {_f(s.F0c_printed)})",
             f"the safe basin erodes from F0 = {_onset(s.erosion_onset)}",
             f"its boundary is fractal by the uncertainty exponent from {_onset(s.fractal_onset)}",
             f"by the basin entropy's exponent α_b < 1 from {_onset(frac)}",
             "S_bb never exceeds log 2" if not math.isfinite(case.first("log2"))
             else f"S_bb > log 2 from {case.first('log2'):g}"]
    if math.isfinite(lo):
        parts.append(f"a chaotic attractor (largest exponent above 0) is found only at {_window(case, (lo, hi))}")
    else:
        parts.append("no bounded motion is chaotic at any F0 swept")
    if math.isfinite(last):
        parts.append(f"from F0 = {last:g} nothing stays bounded")
    return f"**{case.label}**: " + "; ".join(parts) + "."


def _route(case) -> str:
    """The route to the case's chaos, as the continuation found it."""
    r = case.route
    if r is None or not r.cascades:
        return f"No period doubling is found along F0 by continuation ({case.label})."
    chains = "; ".join(", ".join(f"{x:.6g}" for x in c) for c in r.cascades)
    ratios = [x for rs in r.ratios for x in rs]
    text = (f"**Route to chaos** ({case.label}, continuation followed {r.levels} level(s) of period doubling, "
            f"`qcar continuation force-response --follow period-doubling`): doublings at F0 = {chains}"
            + (f"; interval ratios {', '.join(f'{x:.4g}' for x in ratios)} (Feigenbaum δ = "
               f"{study.FEIGENBAUM:.4g})" if ratios else ""))
    if math.isfinite(r.accumulation):
        lo, _ = case.chaotic_window()
        text += f"; the cascade accumulates near F0 ≈ {r.accumulation:.5g} (= {case.relative(r.accumulation):.3g} F0c)"
        if math.isfinite(lo):
            text += (", and the bounded chaos the Lyapunov exponents find starts at "
                     f"{lo:g}: " + ("the chaos is the end of this period-doubling cascade, not the Melnikov "
                                    "threshold's horseshoes" if case.cascade_before_chaos else
                                    "the cascade does not reach it, so the chaos comes by another route"))
    return text + "."


def _overall(cases) -> list[str]:
    """The verdict over both cars, each clause read off the numbers."""
    windows = [(c, c.chaotic_window()) for c in cases]
    chaotic = [(c, w) for c, w in windows if math.isfinite(w[0])]
    if chaotic:
        spans = "; ".join(f"{c.label}: {_window(c, w)}, and nothing stays bounded from F0 = {_onset(c.first('none'))}"
                          for c, w in chaotic)
        chaos = (f"Bounded chaos (a largest exponent above 0) is found in {len(chaotic)} of the {len(cases)} cars, "
                 f"each time only in a thin window at the top of the bounded range, just before every motion "
                 f"escapes over a hilltop ({spans}).")
    else:
        chaos = "No bounded motion is chaotic at any F0 swept, in either car."
    below = ("Everywhere else the bounded motions are periodic: exponents below 0, or within "
             f"{study.LYAPUNOV_ZERO:g} of 0 for the self-excited cycle of the unforced car and next to "
             "bifurcations." if study.chaos_confined(cases) else
             "Chaotic motions also appear away from the top of the bounded range (table).")
    tangle = []
    for c in cases:
        s = c.sweep
        marks = [f"erosion from {_onset(s.erosion_onset)}"]
        if math.isfinite(s.fractal_onset):
            late = (" (where the safe basin is already gone: no fractal boundary before it)"
                    if c.fractal_after_basin_gone else "")
            marks.append(f"2 − α fractal from {s.fractal_onset:g}{late}")
        if math.isfinite(c.first("entropy_fractal")):
            marks.append(f"α_b < 1 from {c.first('entropy_fractal'):g}")
        tangle.append(f"{c.label} (F0c = {s.F0c:.3f}): " + ", ".join(marks))
    log2 = [c for c in cases if math.isfinite(c.first("log2"))]
    log2_text = ("S_bb exceeds log 2 in no basin: the boundaries are at most weakly fractal, too weakly for that "
                 "sufficient test" if not log2 else
                 "S_bb exceeds log 2 for " + ", ".join(f"{c.label} from F0 = {c.first('log2'):g}" for c in log2))
    return [
        "**Verdict.** " + chaos + " " + below + " What the Melnikov criterion marks here is therefore not a region "
        "of chaotic vibration but the onset of the homoclinic tangle of the hilltop saddles, seen in the safe "
        "basin as erosion and a fractal boundary — transient chaos, trajectories that wander near a chaotic saddle "
        "and then escape — at forcings around F0c: " + "; ".join(tangle) + ". " + log2_text + ". For the "
        "suspension the Melnikov region is one of lost safety (the motion may leave over a hilltop), with bounded "
        "chaos confined to its upper edge.",
        "",
    ]


def section(out_dir, full: bool = False) -> str:
    """Markdown body: the Hopf preamble, the three tests over F0, the table and the verdict."""
    cases = study.section4(full)
    res = cases[0].resolution
    s0 = cases[0].sweep
    lines = _hopf_part(full)
    lines += [
        "The Melnikov criterion (Eq. (14), re-derived in the Melnikov section) says when the stable and unstable "
        "manifolds of the hilltop saddles first intersect transversally. That gives a horseshoe: a chaotic "
        "invariant set, which may be a chaotic *saddle* (transient chaos: fractal basin boundaries, erosion, "
        "escape after a chaotic transient) rather than a chaotic *attractor*. Three tests of the same F0 axis "
        f"(Ω = {s0.Omega:g}, sign of U {s0.feedback_sign:+d}, the two cars of the compare section):",
        "",
        f"1. the Melnikov threshold F0c beside the erosion and fractal onsets of the safe basin (compare section: "
        f"erosion below {EROSION_SHARE:.0%} of the unforced safe fraction, fractal when the lower 95 % bound of "
        f"2 − α exceeds {FRACTAL_LEVEL:g});",
        f"2. the basin entropy (Daza et al., Sci. Rep. 6, 31416, 2016) of the {res['grid']}² basin with the escapes "
        "told apart by side (safe, over y1 > 0, over y1 < 0: three outcomes, so that S_bb > log 2, the sufficient "
        "test of a fractal boundary, can fire; with safe/escaped alone S_bb ≤ log 2 always), in 5 × 5 boxes, and "
        "the exponent α_b of its resolution dependence S_b ∝ ε^α_b (1 for a smooth boundary, < 1 fractal);",
        f"3. the largest Lyapunov exponent (`qcar.lyapunov`, t = {res['t_end']:g} after {res['transient']:g}) of up "
        f"to {res['starts']} motions that stay bounded (starts spread over the safe set), at every F0 of the sweep "
        f"and on a fine scan (step {res['fine_step']:g}, {res['fine_starts']}² starts over the window) between the "
        "last F0 with a bounded motion and the next; a motion is chaotic when its 95 % interval lies above "
        f"{study.LYAPUNOV_ZERO:g}.",
        "",
        "![chaos, three ways](chaos_section4.png)",
        "",
    ]
    for case in cases:
        s = case.sweep
        lines += [f"#### {case.label} (b1 = {case.model.b1:g}, b2 = {case.model.b2:g}, τ = {case.model.tau:g})", "",
                  "| F0 | safe fraction | 2 − α | S_b | S_bb | α_b (95 %) | bounded | largest exponent (95 %) | "
                  "bounded motions |", "|---|---|---|---|---|---|---|---|---|"]
        lines += [_row(r, s, k) for k, r in enumerate(case.rows)]
        if case.fine:
            lines += ["", "Fine scan (Lyapunov exponents only):", "", "| F0 | bounded | largest exponent (95 %) | "
                      "bounded motions |", "|---|---|---|---|"]
            for r in case.fine:
                lines.append(f"| {r.F0:g} | {r.bounded}/{r.starts} | {_largest(r)} | {r.motion()} |")
        lines += ["", _verdict(case), "", _route(case), ""]
    lines += _overall(cases)
    return "\n".join(lines) + "\n"
