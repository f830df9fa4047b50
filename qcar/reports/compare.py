"""The Melnikov threshold against the safe basins in the reproduction report (the paper's own check of Section 4)."""

from __future__ import annotations

import math

from qcar.studies import compare as study

FIGURES = ("compare",)
"""The figures this section shows."""


def section(out_dir, full: bool = False) -> str:
    """Markdown body: F0 sweeps of the safe basin beside the Melnikov F0c (``compare_melnikov_basins.png``)."""
    return markdown(study.sweeps(full), "compare_melnikov_basins.png")


def _bracket(F0, onset):
    """The onset lies between the last F0 swept before it and itself."""
    if not math.isfinite(onset):
        return "none in the sweep"
    lo, hi = study.onset_bracket(F0, onset)
    return f"≤ {hi:.3f}" if lo is None else f"({lo:.3f}, {hi:.3f}]"


def _judge(F0, onset, F0c):
    """``qcar.studies.compare.judge_onset`` in words."""
    j = study.judge_onset(F0, onset, F0c)
    if j is None:
        return "no onset in the sweep"
    if j["agrees"]:
        return f"agrees to the sweep step (onset − F0c = {j['difference']:+.3f})"
    return f"differs: onset ≈ {j['ratio']:.2f} F0c ({j['difference']:+.3f})"


def markdown(sweeps, png_name: str) -> str:
    """The Markdown for sweeps already computed: [(label, MelnikovBasinSweep), ...]."""
    s0 = sweeps[0][1]
    dstep = study.sweep_step(s0)  # the report's sweeps share one F0 list
    lines = [
        f"Figure: `{png_name}`. Each case sweeps F0 = {s0.F0[0]:g}…{s0.F0[-1]:g} in steps of {dstep:g} "
        f"on a {s0.grid}² grid over the window {s0.window}, {s0.periods:g} forcing periods, constant history, "
        f"sign of U {s0.feedback_sign:+d} (the sign the basin figures need), Ω = {s0.Omega:g}. "
        f"Erosion onset: first F0 with safe fraction below {study.EROSION_SHARE:.0%} of the unforced one; "
        f"fractal onset: first F0 with the lower 95 % bound of 2 − α above {study.FRACTAL_LEVEL:g}.",
        "",
        "| case | F0c re-derived | F0c Eq. (14) printed | erosion onset | fractal onset | erosion vs re-derived F0c "
        "| fractal vs re-derived F0c | fractal vs printed F0c |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, s in sweeps:
        lines.append(f"| {label} (b1 = {s.b1:g}, b2 = {s.b2:g}, τ = {s.tau:g}) | {s.F0c:.4f} | {s.F0c_printed:.4f} "
                     f"| {_bracket(s.F0, s.erosion_onset)} | {_bracket(s.F0, s.fractal_onset)} | "
                     f"{_judge(s.F0, s.erosion_onset, s.F0c)} | {_judge(s.F0, s.fractal_onset, s.F0c)} | "
                     f"{_judge(s.F0, s.fractal_onset, s.F0c_printed)} |")
    lines += ["", "Sweep values (safe fraction; 2 − α; box dimension of the boundary):", ""]
    head = "| F0 | " + " | ".join(label for label, _ in sweeps) + " |"
    lines += [head, "|---" * (len(sweeps) + 1) + "|"]
    for k, f0 in enumerate(s0.F0):
        cells = [f"{s.safe_fraction[k]:.3f}; {s.uncertainty_dimension[k]:.3f}; {s.dimension_boundary[k]:.3f}"
                 for _, s in sweeps]
        lines.append(f"| {f0:g} | " + " | ".join(cells) + " |")
    n_agree, n_cases = study.fractal_agreement(sweeps)
    lines += [
        "",
        "Reading: the Melnikov threshold is first order in damping, feedback and forcing, and says when the "
        "manifolds of the saddles first intersect; the basins are integrated at the paper's finite values for a "
        "finite run. "
        + ("In every case swept the boundary turns fractal where the re-derived F0c predicts, to the sweep step"
           if n_agree == n_cases else
           f"The fractal onset matches the re-derived F0c in {n_agree} of the {n_cases} cases swept "
           "(table above), so the basins confirm the threshold only that far")
        + ".",
        "",
        f"![Melnikov against the basins]({png_name})",
        "",
        "*The safe fraction and the boundary dimensions against F0, with the Melnikov F0c re-derived (solid) and "
        "as printed in Eq. (14) (dashed). Verdict: "
        + ("the fractal onset agrees with the re-derived F0c in every case swept"
           if n_agree == n_cases else f"the fractal onset agrees with the re-derived F0c in {n_agree} of {n_cases} "
                              "cases") + ".*",
    ]
    return "\n".join(lines) + "\n"
