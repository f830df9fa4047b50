"""Section 4 from the other side in the reproduction report: the orbit from the origin continued in F0, its
first local bifurcations beside the Melnikov threshold and the erosion of the basins."""

from __future__ import annotations

import math

from qcar.studies import orbits as study

FIGURES = ("orbits",)
"""The figures this section shows."""


def _f(x, nd=4):
    return "–" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


def _bracket(case, onset):
    if onset is None:
        return "not swept"
    if not math.isfinite(onset):
        return "none in the sweep"
    return "({:.3f}, {:.3f}]".format(*case.bracket(onset))


def section(out_dir, full: bool = False) -> str:
    """Markdown body (``orbits_section_four.png`` assumed in ``out_dir``)."""
    cases = study.section4(full)
    lines = [
        "Figure: `orbits_section_four.png`. The 2π/Ω-periodic orbit the forcing grows out of the origin "
        f"(Ω = 0.8, the paper's car, sign of U −1) continued in F0 over [0, {study.F0_MAX:g}] by "
        "`qcar.orbits` (Fourier collocation, residual of Eq. (5) below 1e-8; Floquet multipliers of the "
        "monodromy operator on the history segment; bifurcations located to 1e-11 of the range). At the "
        "symmetry-breaking pitchfork the asymmetric orbit born there is followed to its first period "
        "doubling. Basin columns: the sweeps of the previous section (the bracket is the sweep step).",
        "",
        "| case | orbit from rest stable for F0 in | torus | symmetry breaking (μ = +1) | first fold | "
        "first period doubling | Melnikov F0c (re-derived) | F0c as printed | erosion onset | fractal onset |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in cases:
        ev = {k: c.first(k) for k in ("torus", "symmetry-breaking", "fold", "period-doubling")}
        lines.append(
            f"| {c.label} | [{_f(c.stable_from, 3)}, {_f(c.stable_to, 3)}] | "
            + " | ".join(_f(e.F0) if e else "–" for e in ev.values())
            + f" | {_f(c.F0c)} | {_f(c.F0c_printed)} | {_bracket(c, c.erosion_onset)} | "
            f"{_bracket(c, c.fractal_onset)} |")
    lines += ["", "Reading, case by case:", ""]
    for c in cases:
        tor, loss = c.first("torus", branch="symmetric"), c.loss
        fold, pd = c.first("fold", branch="asymmetric"), c.first("period-doubling", branch="asymmetric")
        text = f"* **{c.label}.** "
        if tor is not None:
            text += (f"The small orbit is unstable at first (without feedback α < 0 makes the origin "
                     f"self-excited, and the forced response inherits its unstable complex pair); the forcing "
                     f"stabilises it in a torus bifurcation at F0 = {tor.F0:.4f}. ")
        if loss is None:
            lines.append(text + f"No loss of stability up to F0 = {c.F0_max:g}; F0c = {c.F0c:.4f}.")
            continue
        what = ("a symmetry-breaking pitchfork (a real multiplier through +1, no turning point)"
                if loss.label == "symmetry-breaking" else f"a {loss.label}")
        text += (f"The orbit from rest loses stability at F0 = {loss.F0:.4f} in {what}, at max |y| = "
                 f"{loss.max_abs_y1:.3f} ({c.loss_share_of_saddle:.0%} of the saddle distance {c.saddle:.3f}).")
        if c.hysteresis:
            text += (f" The pitchfork is subcritical: the asymmetric orbits exist below it and fold back at "
                     f"F0 = {fold.F0:.4f} (hysteresis).")
        if pd is not None:
            text += f" The asymmetric orbit period-doubles at F0 = {pd.F0:.4f}."
        text += (f" The Melnikov threshold F0c = {c.F0c:.4f} is {c.loss_distance:.1%} "
                 f"{'below' if c.melnikov_first else 'above'} it")
        if c.erosion_onset is not None and math.isfinite(c.erosion_onset):
            text += f"; the safe basin starts to erode at F0 in {_bracket(c, c.erosion_onset)}"
        lines.append(text + ".")
    summary = study.loss_summary(cases)
    if summary:
        order = "comes first" if summary["melnikov_first"] else "does not always come first"
        lag_lo, lag_hi = summary["lag_range"]
        lines += [
            "",
            f"The global event {order}: the manifolds of the saddles intersect at F0c (first order in damping, "
            f"feedback and forcing), and the orbit from rest loses its stability {lag_lo:.0%}–{lag_hi:.0%} "
            "above F0c, by breaking its symmetry and then period-doubling — the classical first steps of the "
            "escape of a softening oscillator."
            + (" In the cases with a basin sweep the safe basin starts to erode at a smaller F0 than both the "
               "Melnikov threshold and the loss of the orbit from rest (the basins are integrated for a finite "
               "run at the paper's finite coefficients; neither local nor first-order global theory marks "
               "where they erode)." if summary["erosion_first"] else ""),
        ]
    return "\n".join(lines) + "\n"
