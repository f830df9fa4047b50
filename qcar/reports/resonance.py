"""Section 5 in the reproduction report: Figs. 13-18, simulation against theory, and the paper's claims.

Every number in it is computed by ``qcar.studies.resonance`` (the first-order
theory of ``qcar.resonance`` and Eq. (5) itself through ``qcar.resonance_sim``);
the paper's numbers are those its figures and text state (``qcar.paper``).
"""

from __future__ import annotations

import numpy as np

from qcar import resonance_sim as sim
from qcar.conventions import FIGURE_FEEDBACK_SIGN, FIGURE_GAINS, STATED_FORCING
from qcar.paper import RESONANCE_PRINTED as PRINTED
from qcar.studies import resonance as study

FIGURES = ("fig13", "fig14", "fig15", "fig16", "fig17", "fig18")
"""The figures this section shows."""


def _fmt(x, nd=4):
    return "–" if x is None or not np.isfinite(x) else f"{x:.{nd}g}"


def _signed(x) -> str:
    """A number as ``:g`` prints it, with a typographic minus."""
    return f"{x:g}".replace("-", "−")


def section(out_dir, full: bool = False) -> str:
    """Markdown section body for Section 5 (figures fig13..fig18.png assumed in ``out_dir``)."""
    pf = study.figure_model(0.0)
    parts = [
        "Figures: " + ", ".join(f"`fig{k}.png`" for k in range(13, 19)) + ". Curves: first-order multiple "
        "scales (`qcar.resonance`, from `generated/resonance.py`), stable solid, unstable dashed. Markers: "
        "Eq. (5) integrated to a steady state (`qcar.resonance_sim`), amplitude of the resonant harmonic "
        "(Ω, 3Ω, Ω/3) by exact Fourier projection over whole periods, σ swept up (▲) and down (▼) with the "
        "state and delay history carried over; × marks a motion not steady or not locked to the forcing.",
        "",
        "### Parameters (the paper states only τ, σ of Fig. 15 and F0 of Fig. 18)",
        "",
        "| quantity | value | source |",
        "|---|---|---|",
        f"| λ, α, β | {pf.lam:.4g}, {pf.alpha:.4g}, {pf.beta:.4g} | the paper's vehicle (Section 2), as the "
        "O(1) coefficients of the scaled equations |",
        f"| b1, b2 | {FIGURE_GAINS[0]:g}, {FIGURE_GAINS[1]:g} | the paper's Figs. 8-11 "
        "(no gains stated for Section 5) |",
        f"| F0 | {STATED_FORCING:g} | Fig. 18 (the only F0 Section 5 states), used for Figs. 13, 15, 16 too |",
        f"| sign of U | {FIGURE_FEEDBACK_SIGN:+d} | with the printed +1 these gains make a_e > 0 (self-excited) for "
        f"τ < {study.sign_flip_tau():.2f}; Figs. 13 and 18 show both signs |",
        "| Ω in Λ (hard forcing) | frozen at 1/3, 3 | the paper's σ ranges are scaled detunings |",
        f"| markers | every small coefficient × {study.MARKER_EPS:g} | first-order regime; drawn at σ/ε |",
        "",
    ]
    # ---- simulation against theory
    vt = study.validation_table(full)
    parts += ["### Simulation against the multiple-scales branches", "",
              f"At `VALIDATION_MODEL` (λ = {sim.VALIDATION_MODEL.lam:g}, α = {sim.VALIDATION_MODEL.alpha:g}, "
              f"β = {sim.VALIDATION_MODEL.beta:g}, b1 = {sim.VALIDATION_MODEL.b1:g}, "
              f"b2 = {sim.VALIDATION_MODEL.b2:g}, τ = {sim.VALIDATION_MODEL.tau:g}, sign "
              f"{sim.VALIDATION_MODEL.feedback_sign:+d}; F0 = " + ", ".join(
                  f"{v:g} ({k})" for k, v in sim.VALIDATION_FORCING.items()) + "):", "",
              "| resonance | sweep | σ range | points | worst \\|r_sim/r_theory − 1\\| | worst drift/r |",
              "|---|---|---|---|---|---|"]
    for kind, d, a, b, npt, err, dr in vt:
        parts.append(f"| {kind} | {d} | [{a:g}, {b:g}] | {npt} | {err:.3%} | {dr:.1e} |")
    worst = study.validation_worst(full)
    parts += ["", f"Verdict: the first-order theory agrees with Eq. (5) to {worst:.1%} at worst (the theory "
              "is first order: halving every small coefficient shrinks the differences roughly by half, "
              "`pytest -m slow tests/qcar/test_resonance_sim.py`). "
              "In the primary's bistable interval the up-sweep stays on the lower and the down-sweep on the "
              "upper stable branch, both within that tolerance.", ""]
    me = study.figure_marker_errors(full)
    m13, m16 = me["fig13"], me["fig16"]
    parts += [f"Figure markers (ε = {study.MARKER_EPS:g}): Fig. 13 worst {m13[0]:.2%} over {m13[1]} steady markers "
              f"({m13[2]} not steady); Fig. 16 worst {m16[0]:.2%} over {m16[1]} ({m16[2]} not steady).", ""]

    # ---- claims
    claims = study.delay_claims()
    peaks, fc_paper, fc_b0, a_e = claims["peaks"], claims["fc_paper"], claims["fc_beta0"], claims["a_e"]
    rises, fc_ok, cusp = claims["rises"], claims["fc_falls"], claims["paper_cusp"]
    parts += ["### Claim: delay raises the primary peak and lowers F_c; 0 < τ < 0.4 is optimal", "",
              "| τ | a_e | peak r (stable) | at σ | F_c, paper's β | F_c, β = 0 |", "|---|---|---|---|---|---|"]
    for (t, rp, sp), ae, f1, f2 in zip(peaks, a_e, fc_paper, fc_b0):
        parts.append(f"| {t:g} | {ae:.4f} | {rp:.4f} | {sp:.3f} | {_fmt(f1)} | {_fmt(f2)} |")
    opt = claims["optimum"]
    parts += ["", "Amplitude against τ (Fig. 15, τ ∈ [0.1, 2.8], smallest stable amplitude per τ):", "",
              "| σ | r(τ = 0.1) | r(τ = 0.4) | min r | at τ | largest stable r | stability lost at τ |",
              "|---|---|---|---|---|---|---|"]
    for s, o in opt.items():
        parts.append(f"| {s:g} | {o['r_at_0p1']:.4f} | {o['r_at_0p4']:.4f} | {o['r_min']:.4f} | {o['tau_min']:.3f} "
                     f"| {o['r_max']:.4f} | {_fmt(o['tau_unstable'], 3)} |")
    lo15 = claims["tau_edge"]
    r04 = claims["peak_at_claim"]
    if claims["optimum_inside"] and claims["optimum_at_edge"]:
        opt_text = (f"reproduced only weakly: the stable amplitude is smallest at the left end τ = {lo15:g} of "
                    "Fig. 15's range for both σ and larger at τ = 0.4 (table): the shorter the delay the better; "
                    "there is no optimum inside 0 < τ < 0.4, only a preference for small τ")
    elif claims["optimum_inside"]:
        opt_text = "reproduced: the smallest amplitude lies inside 0 < τ < 0.4"
    else:
        opt_text = ("differs: the smallest amplitude lies at τ = "
                    + ", ".join(f"{o['tau_min']:.2f}" for o in opt.values()))
    parts += ["",
              "Verdict: *delay raises the peak* — " + ("reproduced" if rises else "differs") +
              f" (peak {peaks[0][1]:.4f} at τ = {peaks[0][0]:g} to {r04:.4f} at "
              f"τ = {study.PEAK_CLAIM_TAU:g}, with a_e from {a_e[0]:.3f} to {claims['a_e_at_claim']:.3f}: the delay "
              "takes damping "
              "out of the feedback). *Delay lowers F_c* — " +
              ("with the paper's β there is no critical force at all (the response stays single-valued for every F0)"
               if not cusp else "with the paper's β: see the table") +
              "; with β = 0 (not the paper's value) F_c " + ("falls monotonically" if fc_ok else "does not fall "
                                                               "monotonically") +
              f" from {_fmt(fc_b0[0])} to {_fmt(fc_b0[-1])} over "
              f"τ ∈ [{study.CLAIM_TAUS[0]:g}, {study.CLAIM_TAUS[-1]:g}]" +
              (": reproduced only under that other choice" if fc_ok and not cusp else "") +
              ". *0 < τ < 0.4 optimal* — " + opt_text + ".", ""]

    sub = study.subharmonic_existence()
    figs = study.figure_verdicts(full, claims)
    folds = figs["folds"]
    lo_s, hi_s = study.SUBHARMONIC_SIGMAS
    fold_s = ", ".join(f"σ = {d['sigma']:.3f} (r = {d['r']:.3f})" for d in folds) or "none"
    parts += ["### Claim: appropriate feedback removes the subharmonic response", "",
              f"τ = {study.FIG18_TAU}, F0 = {STATED_FORCING}, σ ∈ [{_signed(lo_s)}, {_signed(hi_s)}]:", "",
              "| feedback | nontrivial branches at σ ∈ | stable ones at σ ∈ | largest r | r = 0 stable everywhere |",
              "|---|---|---|---|---|"]
    for label, span, sspan, rmax, triv in sub:
        f = (lambda iv: "none" if iv is None else f"[{iv[0]:.3f}, {iv[1]:.3f}]")
        parts.append(f"| {label} | {f(span)} | {f(sspan)} | {_fmt(rmax)} | {'yes' if triv else 'no'} |")
    sc = study.subharmonic_claim(sub)
    removed, other = sc["removed"], sc["isola"]
    parts += ["", "Verdict: " + ("reproduced — " + "; ".join(removed) + " leaves no subharmonic branch and a stable "
                                 "r = 0" if removed else "differs — no feedback tried removes the subharmonic branches")
              + (". With " + "; ".join(other) + " the same gains make r = 0 unstable (a_e > 0) and the subharmonic "
                 f"appears as an isola bounded by the folds at {fold_s}" if other else "") + ".", ""]

    # ---- figure by figure
    t_late = study.LATE_TAU
    locked = figs["locked"]
    f17, f17b, pr17, p16 = figs["f17"], figs["f17_beta0"], figs["f17_printed"], figs["p16"]
    v13 = "reproduced" if figs["fig13"] else "differs"
    if cusp:
        v14 = "see the claim table"
    elif fc_ok and figs["fig14_in_range"]:
        v14 = "not reproducible with the paper's β (no cusp); trend and range appear with β = 0 only"
    else:
        v14 = "not reproducible with the paper's β (no cusp); with β = 0 the range differs"
    v16 = (("trend reproduced (higher and to the right with τ); " if figs["fig16_right"] else "trend differs; ")
           + (f"amplitudes {figs['fig16_axis_ratio']:.1f}× below the paper's axis "
              "(its F0 for Fig. 16 is not stated)"
              if figs["fig16_below_axis"] else "amplitudes within the paper's axis"))
    v17 = ("differs: no F_c in the paper's range [4, 11] under any form tried" if not figs["fig17_hit"]
           else "partly: some form gives F_c in [4, 11]")
    w = PRINTED["fig18_window"]
    v18 = ("reproduced: a fold inside the paper's window" if figs["fig18_in_window"] else
           ("differs in position: an isola exists but outside the paper's window" if folds else
            "not reproduced: no subharmonic branch"))
    parts += ["### Figures 13-18", "",
              "| figure | paper | qcar | verdict |", "|---|---|---|---|",
              f"| 13 | r up to ≈ {PRINTED['fig13_rmax']:g} over σ ∈ [−5, 3]; peak rises from τ = 0.01 "
              f"to 0.4 | peak {peaks[0][1]:.3f} → {r04:.3f}, stable under sign {FIGURE_FEEDBACK_SIGN:+d} (under the "
              "printed sign these gains make a_e > 0: right panel) | " + v13 + " |",
              f"| 14 | F_c ∈ [{PRINTED['fig14_Fc'][0]:g}, {PRINTED['fig14_Fc'][1]:g}] falling over "
              f"τ ∈ [0, 0.8] | paper's β: " + ("no cusp" if not cusp else "see table") +
              f"; β = 0: {_fmt(fc_b0[0])} → {_fmt(fc_b0[-1])}; printed Eq. (25): "
              + _fmt(figs["fig14_printed"]) + " | " + v14 + " |",
              "| 15 | r ∈ [0, 0.8] over τ ∈ [0.1, 2.8], optimum 0 < τ < 0.4 | smallest r at τ = "
              + ", ".join(f"{o['tau_min']:.2f}" for o in opt.values()) + ", largest stable r "
              + ", ".join(f"{o['r_max']:.2f}" for o in opt.values()) + "; the σ = 0.425 branch loses stability at "
              f"τ ≈ {_fmt(opt[0.425]['tau_unstable'], 3)} (DDE at τ = {t_late:g}: "
              + ("locked" if locked else "not locked")
              + ") | " + opt_text.split(":")[0] + " |",
              f"| 16 | r ∈ [{PRINTED['fig16_r'][0]:g}, {PRINTED['fig16_r'][1]:g}] over σ ∈ [−4, 4]; "
              "peak rises and shifts right with τ | "
              + "; ".join(f"τ = {t:g}: peak {rp:.4f} at σ = {sp:.2f}" for t, rp, sp in p16) + " | " + v16 + " |",
              f"| 17 | F_c ∈ [{PRINTED['fig17_Fc'][0]:g}, {PRINTED['fig17_Fc'][1]:g}] over τ ∈ [0, 1.2] "
              "| at τ = 0, 0.6, 1.2: derived, paper's β " + ", ".join(_fmt(x) for x in f17) + "; derived, β = 0 "
              + ", ".join(_fmt(x) for x in f17b) + "; printed Eq. (31), paper's β " + ", ".join(_fmt(x) for x in pr17)
              + " | " + v17 + " |",
              f"| 18 | isola in σ ∈ [{w[0]:g}, {w[1]:g}], fold near σ = {PRINTED['fig18_fold']:g}, "
              f"r up to 0.5 | folds at {fold_s} (sign {FIGURE_FEEDBACK_SIGN:+d}); none under the printed sign | "
              + v18 + " |",
              ""]
    parts += exact_part(full)
    parts += second_order_part()
    captions = {
        13: ("primary-resonance frequency response at τ = 0.01 and 0.4, both signs of U", v13),
        14: ("primary-resonance critical force against τ", v14),
        15: ("primary-resonance amplitude against τ at σ = 0.425 and 0.03", opt_text.split(":")[0]),
        16: ("superharmonic frequency response at τ = 0.01 and 0.4", v16),
        17: ("superharmonic critical force against τ", v17),
        18: (f"subharmonic frequency response at τ = {study.FIG18_TAU:g}, both signs of U", v18),
    }
    for k, (what, verdict) in captions.items():
        parts += [f"![Fig. {k}](fig{k}.png)", "", f"*Fig. {k}: {what}. Verdict: {verdict}.*", ""]
    return "\n".join(parts)


def _pct(x):
    return "–" if x is None or not np.isfinite(x) else f"{x:.1%}"


def exact_part(full: bool) -> list[str]:
    """Markdown lines: Eq. (5) itself by continuation (``qcar.orbits``) against the first-order theory, at the
    markers' small coefficients and at the paper's own."""
    eps_s = study.MARKER_EPS
    out = ["### Eq. (5) itself by continuation: where multiple scales holds", "",
           "The exact periodic responses of Eq. (5) (`qcar.orbits`: Fourier collocation with exact delays, residual "
           "of Eq. (5) below 1e-8 between the nodes; Floquet multipliers of the monodromy operator on the history "
           "segment; pseudo-arclength continuation with its folds, isolas and bifurcations) are drawn in Figs. "
           f"13-18 at ε = {eps_s:g} (the markers' coefficients) and at ε = 1 (the paper's λ, α, β, b1, b2 "
           "themselves). Detunings are in the theory's units σ = (kΩ − m)/ε; at ε = 1 only Ω ≥ 0.2 (and Ω ≤ 0.6 "
           "for the superharmonic) is computed.", "",
           "| curve | ε | exact: peak r (stable) | at σ | theory: peak r | at σ | worst \\|r_exact/r_theory − 1\\| "
           "(stable, same σ) | the same where the theory's r is above half its peak |",
           "|---|---|---|---|---|---|---|---|"]
    rows = {}
    for kind, key, taus in (("primary", "fig13", study.PRIMARY_TAUS), ("superharmonic", "fig16", study.PRIMARY_TAUS)):
        lo, hi = study.SIGMA_RANGES[key]
        for tau in taus:
            for eps in study.EXACT_EPS:
                d = study.exact_against_theory(kind, study.exact_response(kind, tau, lo, hi, eps, full=full), eps)
                rows[(kind, tau, eps)] = d
                out.append(f"| Fig. {key[3:]}, τ = {tau:g} | {eps:g} | {d['peak']:.4f} | {d['peak_sigma']:.3f} | "
                           f"{d['theory_peak']:.4f} | {d['theory_peak_sigma']:.3f} | {_pct(d['worst'])} | "
                           f"{_pct(d['worst_band'])} |")
    folds18 = study.fig18_folds(full)
    ms18, f18 = folds18["theory"], folds18["exact"]
    losses = study.fig15_losses(full)
    loss15, opt = losses["exact"], losses["theory"]
    out += ["", f"Fig. 18: subharmonic folds (σ) — theory {', '.join(f'{x:.3f}' for x in ms18)}; exact at ε = "
            f"{eps_s:g}: {', '.join(f'{x:.3f}' for x in f18[eps_s][0])}"
            f"{' (an isola, closed)' if f18[eps_s][1] else ''}; exact at ε = 1: "
            f"{', '.join(f'{x:.3f}' for x in f18[1.0][0]) or 'none'}{' (an isola, closed)' if f18[1.0][1] else ''}.",
            "", "Fig. 15: where the stable branch is lost along τ — theory "
            + ", ".join(f"σ = {sg:g}: τ ≈ {_fmt(opt[sg], 3)}" for sg in study.FIG15_SIGMAS) + "; exact: "
            + "; ".join(f"σ = {sg:g}, ε = {eps:g}: " + (f"τ = {loss15[(sg, eps)][0]:.3f} ({loss15[(sg, eps)][1]})"
                                                      if loss15[(sg, eps)][0] is not None else "not in range")
                        for sg in study.FIG15_SIGMAS for eps in study.EXACT_EPS) + ".", ""]
    # the critical force: the cusp by fold continuation against the theory as ε halves
    kinds = ("primary", "superharmonic") if full else ("primary",)
    out += ["Critical force (the cusp of the folds, by fold continuation in (Ω, F0)) against the theory's, "
            "β = 0 (with the paper's β the theory has no cusp), τ = 0.4, F_c in the theory's units (the primary's "
            "F0/ε):", "", "| resonance | ε | exact F_c | theory F_c | difference | ratio to the next ε |",
            "|---|---|---|---|---|---|"]
    for kind in kinds:
        rows_c, fms = study.cusp_convergence(kind)
        for e, fc, diff, ratio in rows_c:
            out.append(f"| {kind} | {e:g} | {fc:.5f} | {fms:.5f} | {diff:+.2e} | "
                       + ("–" if not np.isfinite(ratio) else f"{ratio:.3f}") + " |")
    e14 = study.exact_fig14(full)
    t14, F14, ms14 = e14["tau"], e14["exact"], e14["theory"]
    out += ["", "At the paper's coefficients (ε = 1), β = 0, the exact critical force of the primary resonance against "
            "the theory's: " + "; ".join(f"τ = {t:.2f}: {_fmt(a)} (theory {_fmt(b)})" for t, a, b in
                                        zip(t14[::3], F14[::3], ms14[::3])) + "."]
    if full:
        out.append("With the paper's β: " + ("no cusp found (no folds in any frequency response searched, F0 from "
                                            "0.05 to 3)" if not e14["paper_beta_cusp"] else
                                            "F_c from {} to {}".format(*map(_fmt, e14["paper_beta_range"]))) + ".")
    # the verdict, from the numbers above
    ex = study.exact_summary(rows)
    small, big, peaks, rises_exact = ex["small"], ex["paper"], ex["peaks"], ex["rises"]
    out += ["", f"Verdict: at ε = {eps_s:g} the exact stable responses lie on the theory's within {small:.1%} (and "
            "the critical force differs by O(ε): the difference halves with ε). At the paper's coefficients "
            "(ε = 1) the theory is outside its range: "
            + "; ".join(f"{k} τ = {t:g}: peak {d['peak']:.3f} at σ = {d['peak_sigma']:.2f} against "
                        f"{d['theory_peak']:.3f} at σ = {d['theory_peak_sigma']:.2f}, amplitudes off by up to "
                        f"{_pct(d['worst_band'])} in the resonance band" for k, t, d in big)
            + ". The paper's claim that delay raises the primary peak holds for the theory but "
            + ("also" if rises_exact else "not") + f" for Eq. (5) at its own coefficients (exact peak "
            f"{peaks[('primary', 0.01)]:.4f} at τ = 0.01, {peaks[('primary', 0.4)]:.4f} at τ = 0.4).", ""]
    return out


def second_order_part() -> list[str]:
    """Markdown lines: first order, second order and the exact orbits of the primary resonance at the paper's
    coefficients (ε = 1), with each theory's error at Ω = 0.8 and 1.2 and over the band."""
    from qcar import resonance2

    order = resonance2.ordering_for("primary", 2)
    lo, hi, n = study.SECOND_ORDER_BAND
    out = ["### The primary resonance to second order (issue 22)", "",
           "Second-order multiple scales (`qcar.resonance`, `order=2`, from `generated/resonance2.py`, derived by "
           "`derive/multiple_scales2.py` with the delay exact and reconstitution; ordering "
           + ", ".join(f"{k} ε^{v}" for k, v in order.items()) + ") is drawn dotted in Figs. 13-15 beside first "
           "order and the exact orbits. Against the exact orbit (its first-harmonic amplitude, Fourier collocation "
           "to 1e-10) at the paper's coefficients (ε = 1, sign of U "
           f"{_signed(FIGURE_FEEDBACK_SIGN)}, b1, b2 = {FIGURE_GAINS[0]:g}, {FIGURE_GAINS[1]:g}, F0 = "
           f"{STATED_FORCING:g}):", "",
           "| τ | Ω | exact r | first order r | error | second order r | error |", "|---|---|---|---|---|---|---|"]
    for tau in study.PRIMARY_TAUS:
        for row in study.second_order_errors(tau, study.SECOND_ORDER_OMEGAS):
            out.append(f"| {tau:g} | {row['Omega']:g} | {row['exact']:.4f} | {row['first']:.4f} | "
                       f"{row['first_error']:+.1%} | {row['second']:.4f} | {row['second_error']:+.1%} |"
                       .replace("-", "−"))
    worst = study.second_order_band_worst()
    overall = study.worst_of(worst)
    out += ["", f"Band-wide (Ω from {lo:g} to {hi:g}, {n} frequencies), the worst error of first order and of "
            "second order: " + "; ".join(f"τ = {t:g}: {w1:.1%} and {w2:.1%}" for t, (w1, w2) in worst.items())
            + f". In the primary resonance's band second order cuts the worst error from "
            f"{overall[0]:.0%} to {overall[1]:.0%}.", ""]
    out += orders_part()
    return out


def _signed_pct(x) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{x:+.1%}".replace("-", "−")


def _extent(e) -> str:
    a, b = e
    return "none" if not np.isfinite(a) else f"{a:.2f} to {b:.2f}"


def orders_part() -> list[str]:
    """Markdown lines: the paper panels of Figs. 13, 16 and 18 and the cusp of Fig. 17, first and second order
    against the exact orbits (``study.orders_figures``, ``study.cusp_orders``), and the verdict on each figure."""
    judged = study.orders_figures()
    names = {"primary": "Fig. 13 (primary)", "superharmonic": "Fig. 16 (superharmonic)",
             "subharmonic": "Fig. 18 (subharmonic)"}
    out = ["Figs. 13, 16 and 18 draw both orders (dotted: second) beside the exact orbits in their panel at the "
           "paper's coefficients (ε = 1), and write each order's measured error there: r/r_exact − 1 at the exact "
           f"stable orbits where their amplitude is at least {study.ORDERS_BAND:g} of its peak (the nearest stable "
           "steady state of the theory at the same σ; missing: the share of those orbits where the theory has "
           "none), and the σ over which each has a stable nontrivial branch:", "",
           "| figure | τ | exact peak r (σ) | exact σ range | first order: worst error, missing | peak r (σ) | "
           "σ range | second order: worst error, missing | peak r (σ) | σ range |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for kind, j in judged.items():
        for tau, d in j["rows"].items():
            e = d["exact"]
            cells = [names[kind], f"{tau:g}", f"{e['peak']:.4f} ({e['peak_sigma']:.2f})", _extent(e["extent"])]
            for order in (1, 2):
                t = d[order]
                cells += [f"{_signed_pct(t['worst'])}, {t['missing']:.0%}",
                          "–" if not np.isfinite(t["peak"]) else f"{t['peak']:.4f} ({t['peak_sigma']:.2f})",
                          _extent(t["extent"])]
            out.append(("| " + " | ".join(cells) + " |").replace("-", "−"))
    rows = study.cusp_orders("superharmonic")
    s1, s2 = study.cusp_order_slopes(rows)
    out += ["", "Fig. 17 (the superharmonic's critical force, β = 0, τ = 0.4): the exact cusp of Eq. (5) (fold "
            "continuation) against both orders' at each size ε of the small coefficients (at the paper's own, ε = 1, "
            "the second-order cusp followed from the first-order one is lost as they grow, and Fig. 17 draws it at "
            f"ε = {study.MARKER_EPS:g}, beside the exact band):", "",
            "| ε | exact F_c | first order | error | second order | error |", "|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['eps']:g} | {r['exact']:.4f} | {r['first']:.4f} | {r['first_error']:+.2e} | "
                   f"{r['second']:.4f} | {r['second_error']:+.2e} |".replace("-", "−"))
    out += ["", f"The first-order error falls as ε^{s1:.2f}, the second-order error as ε^{s2:.2f} from ε = "
            f"{rows[0]['eps']:g} to {rows[-1]['eps']:g}.", ""]
    words = []
    for kind, j in judged.items():
        w1, w2 = j["worst"]
        if j["trusted"][2]:
            text = f"second order is good for its amplitudes (worst {_pct(w2)})"
        elif j["misses"][2]:
            text = "second order has no stable branch where the exact one is"
        elif j["nearer"]:
            text = (f"second order is nearer than first (worst {_pct(w2)} against {_pct(w1)}) but not good for "
                    "amplitudes")
        else:
            text = f"second order is no nearer than first (worst {_pct(w2)} against {_pct(w1)})"
        first = ("first order is good for its amplitudes" if j["trusted"][1] else
                 "first order shows the shape and trends only" if not j["misses"][1] else
                 "first order misses the exact branch")
        words.append(f"{names[kind]}: {first}; {text}")
    out += ["Verdict, at the paper's coefficients: " + "; ".join(words) + ". Where neither order is good, the "
            "paper's figure can be trusted for the shape of the response (a peak, its lean, a fold), not for its "
            "amplitudes or detunings.", ""]
    return out
