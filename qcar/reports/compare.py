"""The Melnikov threshold against the safe basins in the reproduction report (the paper's own check of Section 4)."""

from __future__ import annotations

import math

import numpy as np

from qcar.compare import EROSION_DROP, FRACTAL_MARGIN
from qcar.studies.compare import sweeps

FIGURES = ("compare",)
"""The figures this section shows."""


def section(out_dir, full: bool = False) -> str:
    """Markdown body: F0 sweeps of the safe basin beside the Melnikov F0c (``compare_melnikov_basins.png``)."""
    return markdown(sweeps(full), "compare_melnikov_basins.png")


def _bracket(F0, onset):
    """The onset lies between the last F0 swept before it and itself."""
    if not math.isfinite(onset):
        return "none in the sweep"
    k = int(np.flatnonzero(F0 == onset)[0])
    return f"≤ {onset:.3f}" if k == 0 else f"({F0[k - 1]:.3f}, {onset:.3f}]"


def _judge(F0, onset, F0c):
    """Agrees if F0c lies in the bracket of the onset widened by one sweep step each side."""
    if not math.isfinite(onset):
        return "no onset in the sweep"
    k = int(np.flatnonzero(F0 == onset)[0])
    step = float(F0[1] - F0[0])
    lo = F0[k - 1] if k > 0 else -math.inf
    if lo - step <= F0c <= onset + step:
        return f"agrees to the sweep step (onset − F0c = {onset - F0c:+.3f})"
    return f"differs: onset ≈ {onset / F0c:.2f} F0c ({onset - F0c:+.3f})"


def markdown(sweeps, png_name: str) -> str:
    """The Markdown for sweeps already computed: [(label, MelnikovBasinSweep), ...]."""
    s0 = sweeps[0][1]
    dstep = float(s0.F0[1] - s0.F0[0])  # the report's sweeps share one F0 list
    lines = [
        f"Figure: `{png_name}`. Each case sweeps F0 = {s0.F0[0]:g}…{s0.F0[-1]:g} in steps of {dstep:g} "
        f"on a {s0.grid}² grid over the window {s0.window}, {s0.periods:g} forcing periods, constant history, "
        f"sign of U {s0.feedback_sign:+d} (the sign the basin figures need), Ω = {s0.Omega:g}. "
        f"Erosion onset: first F0 with safe fraction below {1 - EROSION_DROP:.0%} of the unforced one; "
        f"fractal onset: first F0 with the lower 95 % bound of 2 − α above {1 + FRACTAL_MARGIN:g}.",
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
    agree = [_judge(s.F0, s.fractal_onset, s.F0c).startswith("agrees") for _, s in sweeps]
    lines += [
        "",
        "Reading: the Melnikov threshold is first order in damping, feedback and forcing, and says when the "
        "manifolds of the saddles first intersect; the basins are integrated at the paper's finite values for a "
        "finite run. "
        + ("In every case swept the boundary turns fractal where the re-derived F0c predicts, to the sweep step"
           if all(agree) else
           f"The fractal onset matches the re-derived F0c in {sum(agree)} of the {len(agree)} cases swept "
           "(table above), so the basins confirm the threshold only that far")
        + ".",
        "",
        f"![Melnikov against the basins]({png_name})",
        "",
        "*The safe fraction and the boundary dimensions against F0, with the Melnikov F0c re-derived (solid) and "
        "as printed in Eq. (14) (dashed). Verdict: "
        + ("the fractal onset agrees with the re-derived F0c in every case swept"
           if all(agree) else f"the fractal onset agrees with the re-derived F0c in {sum(agree)} of {len(agree)} "
                              "cases") + ".*",
    ]
    return "\n".join(lines) + "\n"
