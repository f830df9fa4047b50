"""Section 5 for the reproduction report: Figs. 13-18, simulation against theory, and the two claims.

``report(out_dir, full)`` returns a Markdown body (no top heading); it assumes
``fig13.png`` … ``fig18.png`` were already written into ``out_dir`` by the
figure registry.  Every number in it is computed here or by the modules it
calls (``qcar.resonance`` for the first-order theory, ``qcar.resonance_sim`` for
Eq. (5) itself); the paper's numbers are those its figures and text state.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from qcar import resonance_sim as sim
from qcar.figures import fig_resonance as figs
from qcar.parameters import ModelParameters

# Sweeps of the simulation-against-theory table at sim.VALIDATION_MODEL:
# resonance -> (sigmas, direction, initial amplitude, transient periods)
VALIDATION_SWEEPS = {
    "primary": ((-0.03, -0.02, -0.016, -0.012, -0.008, -0.004, 0.0, 0.005), ("up", "down"), 0.0, 800),
    "superharmonic": ((-0.02, -0.01, -0.005, -0.0025, 0.0, 0.005, 0.01), ("up",), 0.0, 100),
    "subharmonic": ((-0.12, -0.1, -0.08, -0.06, -0.05), ("down",), 1.5, 250),
}
CLAIM_TAUS = (0.01, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8)

# What the paper's figures show (read off their axes and text; EQUATIONS.md, Section 5)
PAPER = {
    "fig13_rmax": 0.35,            # r axis of Fig. 13 ends at 0.35
    "fig14_Fc": (0.2, 1.0),        # F_c axis of Fig. 14
    "fig16_r": (0.02, 0.12),       # r axis of Fig. 16
    "fig17_Fc": (4.0, 11.0),       # F_c axis of Fig. 17
    "fig18_window": (0.605, 0.725),
    "fig18_fold": 0.620,
    "optimal_tau": (0.0, 0.4),
}


def _R():
    from qcar import resonance

    return resonance


def _fmt(x, nd=4):
    return "–" if x is None or not np.isfinite(x) else f"{x:.{nd}g}"


def _nearest_stable_error(kind, sigma, amp, params, omega):
    """|amp / r − 1| for the nearest stable nontrivial branch at each σ (inf if none)."""
    fr = _R().frequency_response(kind, np.atleast_1d(sigma), params, omega=omega)
    out = []
    for i, a in enumerate(np.atleast_1d(amp)):
        cand = [x for x, s in zip(fr.r[i], fr.stable[i]) if s and np.isfinite(x) and x > 0]
        out.append(min(abs(a / x - 1) for x in cand) if cand and np.isfinite(a) else np.inf)
    return np.array(out)


def validation_table(full: bool = False):
    """Rows (resonance, direction, σ range, points, worst |error|, branches met) at VALIDATION_MODEL."""
    rows = []
    for kind, (sig, dirs, a0, per) in VALIDATION_SWEEPS.items():
        model = dict(sim.VALIDATION_MODEL, F0=sim.VALIDATION_FORCING[kind])
        p = ModelParameters(**model)
        for d in dirs:
            res = sim.simulated_amplitudes(kind, sig, **model, direction=d, initial_amplitude=a0,
                                           periods_transient=per * (2 if full else 1), periods_measure=10)
            err = _nearest_stable_error(kind, res.sigma, res.amplitude[:, 0], p, "tied")
            rows.append((kind, d, min(sig), max(sig), len(sig), float(np.max(err)),
                         float(np.max(res.drift[:, 0] / res.amplitude[:, 0]))))
    return rows


def _marker_errors(kind, taus, sigmas, periods, sign=figs.FIGURE_SIGN):
    """Worst error of the steady figure markers against the curves (scaled units)."""
    worst, n, unsteady = 0.0, 0, 0
    for tau in taus:
        p = figs.figure_params(tau, feedback_sign=sign)
        for d in ("up", "down"):
            x, a, dr = figs.marker_sweep(kind, tau, tuple(sigmas), d, periods, 0.0, sign)
            ok = np.isfinite(a) & (dr < 1e-2 * np.maximum(a, 1e-12))
            unsteady += int(np.sum(~ok))
            if np.any(ok):
                e = _nearest_stable_error(kind, x[ok], a[ok], p, figs.omega_mode(kind))
                worst = max(worst, float(np.max(e)))
                n += int(np.sum(ok))
    return worst, n, unsteady


def primary_peaks(taus=CLAIM_TAUS, n=4001):
    """Largest stable primary amplitude over Fig. 13's σ range, and where, per τ."""
    lo, hi = figs.SIGMA_RANGES["fig13"]
    out = []
    for tau in taus:
        fr = figs.response_curve("primary", tau, lo, hi, n)
        r = np.where(fr.stable & np.isfinite(fr.r), fr.r, -np.inf)
        i = np.unravel_index(np.argmax(r), r.shape)
        out.append((tau, float(r[i]), float(fr.sigma[i[0]])))
    return out


def critical_forces(taus=CLAIM_TAUS, beta=None, kind="primary"):
    """F_c per τ under the figure's model (NaN where there is no cusp)."""
    p = figs.figure_params(0.0, beta=beta)
    return np.asarray(_R().critical_force_vs_tau(kind, np.array(taus), p, omega=figs.omega_mode(kind)), dtype=float)


def optimal_delay(sigma, n=271):
    """Over Fig. 15's τ range: τ of the smallest stable amplitude, and the τ where stability is lost."""
    lo, hi = figs.TAU_RANGES["fig15"]
    tr = figs.tau_curve("primary", sigma, lo, hi, n)
    r = np.where(tr.stable & np.isfinite(tr.r), tr.r, np.inf)
    rmin = r.min(axis=1)
    i = int(np.argmin(rmin))
    lost = tr.tau[np.isinf(rmin)]
    return dict(tau_min=float(tr.tau[i]), r_min=float(rmin[i]), r_at_0p1=float(rmin[0]),
                r_at_0p4=float(np.interp(0.4, tr.tau, rmin)), r_max=float(np.max(rmin[np.isfinite(rmin)])),
                tau_unstable=float(lost.min()) if lost.size else None)


def subharmonic_existence(tau=figs.FIG18_TAU, F0=figs.F0_STATED, lo=-5.0, hi=5.0, n=10001):
    """σ interval with nontrivial subharmonic branches (any, stable) and the trivial solution's stability,
    for no feedback and for the figure gains under both signs."""
    R = _R()
    rows = []
    for label, gains, sign in (("no feedback", (0.0, 0.0), 1), (f"b1, b2 = {figs.GAINS}, sign −1", figs.GAINS, -1),
                               (f"b1, b2 = {figs.GAINS}, sign +1 (printed)", figs.GAINS, 1)):
        p = figs.figure_params(tau, F0=F0, feedback_sign=sign, gains=gains)
        fr = R.frequency_response("subharmonic", np.linspace(lo, hi, n), p, omega="resonant")
        nontriv = np.isfinite(fr.r[:, 1:])
        anyb = nontriv.any(axis=1)
        stab = (nontriv & fr.stable[:, 1:]).any(axis=1)
        span = (float(fr.sigma[anyb].min()), float(fr.sigma[anyb].max())) if anyb.any() else None
        sspan = (float(fr.sigma[stab].min()), float(fr.sigma[stab].max())) if stab.any() else None
        rmax = float(np.nanmax(fr.r[:, 1:])) if anyb.any() else None
        triv = bool(np.all(fr.stable[:, 0]))
        rows.append((label, span, sspan, rmax, triv))
    return rows


def _sign_flip_tau() -> float:
    """Smallest τ > 0 at which a_e under the printed sign +1 (figure gains) turns negative."""
    taus = np.linspace(0.0, 3.0, 601)
    p = figs.figure_params(0.0, feedback_sign=-figs.FIGURE_SIGN)
    ae = np.array([float(_R().effective("primary", [0.0], dataclasses.replace(p, tau=t))["a_e"][0]) for t in taus])
    neg = np.nonzero(ae < 0)[0]
    return float(taus[neg[0]]) if neg.size else float("nan")


def report(out_dir, full: bool = False) -> str:
    """Markdown section body for Section 5 (figures fig13..fig18.png assumed in ``out_dir``)."""
    R = _R()
    pf = figs.figure_params(0.0)
    n, nm, per = figs._quality(full)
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
        f"| b1, b2 | {figs.GAINS[0]:g}, {figs.GAINS[1]:g} | the paper's Figs. 8-11 (no gains stated for Section 5) |",
        f"| F0 | {figs.F0_STATED:g} | Fig. 18 (the only F0 Section 5 states), used for Figs. 13, 15, 16 too |",
        f"| sign of U | {figs.FIGURE_SIGN:+d} | with the printed +1 these gains make a_e > 0 (self-excited) for "
        f"τ < {_sign_flip_tau():.2f}; Figs. 13 and 18 show both signs |",
        "| Ω in Λ (hard forcing) | frozen at 1/3, 3 | the paper's σ ranges are scaled detunings |",
        f"| markers | every small coefficient × {figs.MARKER_EPS:g} | first-order regime; drawn at σ/ε |",
        "",
    ]
    # ---- simulation against theory
    vt = validation_table(full)
    parts += ["### Simulation against the multiple-scales branches", "",
              f"At `VALIDATION_MODEL` (λ = {sim.VALIDATION_MODEL['lam']:g}, α = {sim.VALIDATION_MODEL['alpha']:g}, "
              f"β = {sim.VALIDATION_MODEL['beta']:g}, b1 = {sim.VALIDATION_MODEL['b1']:g}, "
              f"b2 = {sim.VALIDATION_MODEL['b2']:g}, τ = {sim.VALIDATION_MODEL['tau']:g}, sign "
              f"{sim.VALIDATION_MODEL['feedback_sign']:+d}; F0 = " + ", ".join(
                  f"{v:g} ({k})" for k, v in sim.VALIDATION_FORCING.items()) + "):", "",
              "| resonance | sweep | σ range | points | worst \\|r_sim/r_theory − 1\\| | worst drift/r |",
              "|---|---|---|---|---|---|"]
    for kind, d, a, b, npt, err, dr in vt:
        parts.append(f"| {kind} | {d} | [{a:g}, {b:g}] | {npt} | {err:.3%} | {dr:.1e} |")
    worst = max(r[5] for r in vt)
    parts += ["", f"Verdict: the first-order theory agrees with Eq. (5) to {worst:.1%} at worst (the theory "
              "is first order: halving every small coefficient shrinks the differences roughly by half, "
              "`pytest -m slow tests/qcar/test_resonance_sim.py`). "
              "In the primary's bistable interval the up-sweep stays on the lower and the down-sweep on the "
              "upper stable branch, both within that tolerance.", ""]
    m13 = _marker_errors("primary", figs.PRIMARY_TAUS, np.round(np.linspace(-4.5, 2.5, nm), 3),
                         int(per / figs.MARKER_EPS))
    m16 = _marker_errors("superharmonic", figs.PRIMARY_TAUS, np.round(np.linspace(-3.5, 3.5, nm), 3),
                         int(per / 3 / figs.MARKER_EPS))
    parts += [f"Figure markers (ε = {figs.MARKER_EPS:g}): Fig. 13 worst {m13[0]:.2%} over {m13[1]} steady markers "
              f"({m13[2]} not steady); Fig. 16 worst {m16[0]:.2%} over {m16[1]} ({m16[2]} not steady).", ""]

    # ---- claims
    peaks = primary_peaks()
    fc_paper = critical_forces()
    fc_b0 = critical_forces(beta=0.0)
    a_e = [float(R.effective("primary", [0.0], figs.figure_params(t), omega="tied")["a_e"][0]) for t in CLAIM_TAUS]
    rises = all(b[1] > a[1] for a, b in zip(peaks, peaks[1:]) if b[0] <= 0.4)
    fc_ok = np.all(np.isfinite(fc_b0)) and np.all(np.diff(fc_b0) < 0)
    parts += ["### Claim: delay raises the primary peak and lowers F_c; 0 < τ < 0.4 is optimal", "",
              "| τ | a_e | peak r (stable) | at σ | F_c, paper's β | F_c, β = 0 |", "|---|---|---|---|---|---|"]
    for (t, rp, sp), ae, f1, f2 in zip(peaks, a_e, fc_paper, fc_b0):
        parts.append(f"| {t:g} | {ae:.4f} | {rp:.4f} | {sp:.3f} | {_fmt(f1)} | {_fmt(f2)} |")
    opt = {s: optimal_delay(s) for s in figs.FIG15_SIGMAS}
    parts += ["", "Amplitude against τ (Fig. 15, τ ∈ [0.1, 2.8], smallest stable amplitude per τ):", "",
              "| σ | r(τ = 0.1) | r(τ = 0.4) | min r | at τ | largest stable r | stability lost at τ |",
              "|---|---|---|---|---|---|---|"]
    for s, o in opt.items():
        parts.append(f"| {s:g} | {o['r_at_0p1']:.4f} | {o['r_at_0p4']:.4f} | {o['r_min']:.4f} | {o['tau_min']:.3f} "
                     f"| {o['r_max']:.4f} | {_fmt(o['tau_unstable'], 3)} |")
    lo15 = figs.TAU_RANGES["fig15"][0]
    at_edge = all(abs(o["tau_min"] - lo15) < 1e-9 for o in opt.values())
    inside = [PAPER["optimal_tau"][0] < o["tau_min"] <= PAPER["optimal_tau"][1] for o in opt.values()]
    r04 = [p for p in peaks if p[0] == 0.4][0][1]
    if all(inside) and at_edge:
        opt_text = (f"reproduced only weakly: the stable amplitude is smallest at the left end τ = {lo15:g} of "
                    "Fig. 15's range for both σ and larger at τ = 0.4 (table): the shorter the delay the better; "
                    "there is no optimum inside 0 < τ < 0.4, only a preference for small τ")
    elif all(inside):
        opt_text = "reproduced: the smallest amplitude lies inside 0 < τ < 0.4"
    else:
        opt_text = "differs: the smallest amplitude lies at τ = " + ", ".join(f"{o['tau_min']:.2f}" for o in opt.values())
    parts += ["",
              "Verdict: *delay raises the peak* — " + ("reproduced" if rises else "differs") +
              f" (peak {peaks[0][1]:.4f} at τ = {peaks[0][0]:g} to {r04:.4f} at "
              f"τ = 0.4, with a_e from {a_e[0]:.3f} to {a_e[CLAIM_TAUS.index(0.4)]:.3f}: the delay takes damping "
              "out of the feedback). *Delay lowers F_c* — " +
              ("with the paper's β there is no critical force at all (the response stays single-valued for every F0)"
               if not np.any(np.isfinite(fc_paper)) else "with the paper's β: see the table") +
              "; with β = 0 (not the paper's value) F_c " + ("falls monotonically" if fc_ok else "does not fall "
                                                               "monotonically") +
              f" from {_fmt(fc_b0[0])} to {_fmt(fc_b0[-1])} over τ ∈ [{CLAIM_TAUS[0]:g}, {CLAIM_TAUS[-1]:g}]" +
              (": reproduced only under that other choice" if fc_ok and not np.any(np.isfinite(fc_paper)) else "") +
              ". *0 < τ < 0.4 optimal* — " + opt_text + ".", ""]

    sub = subharmonic_existence()
    folds = R.saddle_nodes("subharmonic", figs.figure_params(figs.FIG18_TAU), -5.0, 5.0, omega="resonant")
    fold_s = ", ".join(f"σ = {d['sigma']:.3f} (r = {d['r']:.3f})" for d in folds) or "none"
    parts += ["### Claim: appropriate feedback removes the subharmonic response", "",
              f"τ = {figs.FIG18_TAU}, F0 = {figs.F0_STATED}, σ ∈ [−5, 5]:", "",
              "| feedback | nontrivial branches at σ ∈ | stable ones at σ ∈ | largest r | r = 0 stable everywhere |",
              "|---|---|---|---|---|"]
    for label, span, sspan, rmax, triv in sub:
        f = (lambda iv: "none" if iv is None else f"[{iv[0]:.3f}, {iv[1]:.3f}]")
        parts.append(f"| {label} | {f(span)} | {f(sspan)} | {_fmt(rmax)} | {'yes' if triv else 'no'} |")
    removed = [lab for lab, span, _, _, triv in sub if span is None and triv]
    other = [lab for lab, span, _, _, triv in sub if span is not None and not triv and "sign" in lab]
    parts += ["", "Verdict: " + ("reproduced — " + "; ".join(removed) + " leaves no subharmonic branch and a stable "
                                 "r = 0" if removed else "differs — no feedback tried removes the subharmonic branches")
              + (". With " + "; ".join(other) + " the same gains make r = 0 unstable (a_e > 0) and the subharmonic "
                 f"appears as an isola bounded by the folds at {fold_s}" if other else "") + ".", ""]

    # ---- figure by figure
    t_late = 2.4  # beyond the σ = 0.425 branch's loss of stability: is the DDE still locked there?
    _, a_l, d_l = figs.tau_markers("primary", 0.425, (t_late,), int(per / figs.MARKER_EPS))
    locked = bool(np.any(d_l[0] < 1e-2 * a_l[0]))
    f17 = critical_forces(taus=(0.0, 0.6, 1.2), kind="superharmonic")
    f17b = critical_forces(taus=(0.0, 0.6, 1.2), beta=0.0, kind="superharmonic")
    p16 = []
    for t in figs.PRIMARY_TAUS:
        fr = figs.response_curve("superharmonic", t, *figs.SIGMA_RANGES["fig16"], n)
        r = np.where(np.isfinite(fr.r), fr.r, -np.inf)
        i = np.unravel_index(np.argmax(r), r.shape)
        p16.append((t, float(r[i]), float(fr.sigma[i[0]])))
    pr17 = np.array([_R().printed_critical_force("superharmonic", figs.figure_params(t), omega="resonant")
                     for t in (0.0, 0.6, 1.2)])
    v13 = ("reproduced" if rises and peaks[0][1] <= PAPER["fig13_rmax"] * 1.1 and r04 <= PAPER["fig13_rmax"] * 1.1
           else "differs")
    in14 = np.isfinite(fc_b0) & (fc_b0 >= PAPER["fig14_Fc"][0] * 0.8) & (fc_b0 <= PAPER["fig14_Fc"][1] * 1.1)
    if np.any(np.isfinite(fc_paper)):
        v14 = "see the claim table"
    elif fc_ok and np.all(in14):
        v14 = "not reproducible with the paper's β (no cusp); trend and range appear with β = 0 only"
    else:
        v14 = "not reproducible with the paper's β (no cusp); with β = 0 the range differs"
    top16 = max(rp for _, rp, _ in p16)
    right16 = p16[1][2] > p16[0][2] and p16[1][1] > p16[0][1]
    v16 = (("trend reproduced (higher and to the right with τ); " if right16 else "trend differs; ")
           + (f"amplitudes {PAPER['fig16_r'][1] / top16:.1f}× below the paper's axis (its F0 for Fig. 16 is not stated)"
              if top16 < PAPER["fig16_r"][0] else "amplitudes within the paper's axis"))
    allfc = np.concatenate([f17, f17b, pr17])
    hit17 = np.isfinite(allfc) & (allfc >= PAPER["fig17_Fc"][0]) & (allfc <= PAPER["fig17_Fc"][1])
    v17 = ("differs: no F_c in the paper's range [4, 11] under any form tried" if not np.any(hit17)
           else "partly: some form gives F_c in [4, 11]")
    w = PAPER["fig18_window"]
    in18 = [d for d in folds if w[0] <= d["sigma"] <= w[1]]
    v18 = ("reproduced: a fold inside the paper's window" if in18 else
           ("differs in position: an isola exists but outside the paper's window" if folds else
            "not reproduced: no subharmonic branch"))
    parts += ["### Figures 13-18", "",
              "| figure | paper | qcar | verdict |", "|---|---|---|---|",
              f"| 13 | r up to ≈ {PAPER['fig13_rmax']:g} over σ ∈ [−5, 3]; peak rises from τ = 0.01 "
              f"to 0.4 | peak {peaks[0][1]:.3f} → {r04:.3f}, stable under sign {figs.FIGURE_SIGN:+d} (under the "
              "printed sign these gains make a_e > 0: right panel) | " + v13 + " |",
              f"| 14 | F_c ∈ [{PAPER['fig14_Fc'][0]:g}, {PAPER['fig14_Fc'][1]:g}] falling over "
              f"τ ∈ [0, 0.8] | paper's β: " + ("no cusp" if not np.any(np.isfinite(fc_paper)) else "see table") +
              f"; β = 0: {_fmt(fc_b0[0])} → {_fmt(fc_b0[-1])}; printed Eq. (25): "
              + _fmt(_R().printed_critical_force("primary", figs.figure_params(0.01))) + " | " + v14 + " |",
              f"| 15 | r ∈ [0, 0.8] over τ ∈ [0.1, 2.8], optimum 0 < τ < 0.4 | smallest r at τ = "
              + ", ".join(f"{o['tau_min']:.2f}" for o in opt.values()) + ", largest stable r "
              + ", ".join(f"{o['r_max']:.2f}" for o in opt.values()) + "; the σ = 0.425 branch loses stability at "
              f"τ ≈ {_fmt(opt[0.425]['tau_unstable'], 3)} (DDE at τ = {t_late:g}: " + ("locked" if locked else "not locked")
              + ") | " + opt_text.split(":")[0] + " |",
              f"| 16 | r ∈ [{PAPER['fig16_r'][0]:g}, {PAPER['fig16_r'][1]:g}] over σ ∈ [−4, 4]; "
              "peak rises and shifts right with τ | "
              + "; ".join(f"τ = {t:g}: peak {rp:.4f} at σ = {sp:.2f}" for t, rp, sp in p16) + " | " + v16 + " |",
              f"| 17 | F_c ∈ [{PAPER['fig17_Fc'][0]:g}, {PAPER['fig17_Fc'][1]:g}] over τ ∈ [0, 1.2] "
              "| at τ = 0, 0.6, 1.2: derived, paper's β " + ", ".join(_fmt(x) for x in f17) + "; derived, β = 0 "
              + ", ".join(_fmt(x) for x in f17b) + "; printed Eq. (31), paper's β " + ", ".join(_fmt(x) for x in pr17)
              + " | " + v17 + " |",
              f"| 18 | isola in σ ∈ [{w[0]:g}, {w[1]:g}], fold near σ = {PAPER['fig18_fold']:g}, "
              f"r up to 0.5 | folds at {fold_s} (sign {figs.FIGURE_SIGN:+d}); none under the printed sign | "
              + v18 + " |",
              ""]
    parts += [f"![Fig. {k}](fig{k}.png)" for k in range(13, 19)] + [""]
    return "\n".join(parts)
