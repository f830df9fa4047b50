"""Exact periodic responses (``qcar.orbits``): branches drawn stable solid, unstable dashed, bifurcations marked;
and the Section 4 figure, the orbit from the origin at Ω = 0.8 continued in F0 beside the Melnikov threshold and
the basins' erosion (numbers from ``qcar.studies.orbits``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar.conventions import RESONANCE_TABLE, theory_omega
from qcar.figures import new_figure, save_figure

MARKERS = {"fold": ("o", "fold"), "period-doubling": ("s", "period doubling"), "torus": ("D", "torus"),
           "symmetry-breaking": ("^", "symmetry breaking")}
"""Marker and legend text of each bifurcation."""


def draw_branches(ax, response, colour, label=None, x=None, y="amplitude", lw=1.5, alpha=1.0, markers=True):
    """Every branch of a ``qcar.orbits.responses.Response``: stable solid, unstable dashed, bifurcations marked.

    Parameters
    ----------
    x : callable, optional
        Maps the continued coefficient to the horizontal axis (default: itself).
    y : {"amplitude", "max_abs_y1"}
    alpha : float
        Opacity of the lines (a wide translucent line under another curve shows where both agree).
    markers : bool
        Mark the bifurcations.
    """
    x = (lambda p: p) if x is None else x
    first = True
    for br in response.branches:
        pts = br.points
        xs = np.array([x(bp.parameter) for bp in pts])
        ys = np.array([bp.orbit.amplitude(response.kind) if y == "amplitude" else bp.orbit.max_abs_y1()
                       for bp in pts])
        st = np.array([bool(bp.stable) if bp.stable is not None else True for bp in pts])
        seg = st[:-1] & st[1:]                  # a segment is solid when both its ends are stable
        start = 0
        for i in range(1, len(seg) + 1):        # runs of equal style, each drawn as one line
            if i == len(seg) or seg[i] != seg[start]:
                solid = bool(seg[start])
                ax.plot(xs[start:i + 1], ys[start:i + 1], "-" if solid else "--", color=colour, alpha=alpha,
                        lw=lw if solid else 0.9 * lw, label=label if first and solid else None)
                first = first and not solid
                start = i
        for bp, xv, yv in zip(pts, xs, ys):
            if bp.bifurcation and markers:
                ax.plot([xv], [yv], MARKERS[bp.bifurcation][0], color=colour, mfc="white", ms=5, zorder=5)
    if first and label:            # no stable part: label the dashed line
        ax.plot([], [], "--", color=colour, alpha=alpha, label=label)


def legend_handles(kinds=("fold",), unstable=True):
    """Legend entries for the line styles and bifurcation markers."""
    from matplotlib.lines import Line2D

    h = [Line2D([], [], color="0.4", ls="--", label="unstable orbit (exact)")] if unstable else []
    h += [Line2D([], [], marker=MARKERS[k][0], mfc="white", mec="0.3", color="0.3", ls="none", label=MARKERS[k][1])
          for k in kinds]
    return h


def _draw_theory(ax, x, r, stable, colour, label):
    """Multiple-scales roots (columns of r, NaN where absent): stable solid, unstable dashed, broken where the
    number of roots changes (there the sorted columns change identity)."""
    r = np.asarray(r, dtype=float).copy()
    count = np.sum(np.isfinite(r), axis=1)
    r[np.r_[False, count[1:] != count[:-1]]] = np.nan
    for j in range(r.shape[1]):
        ax.plot(x, np.where(stable[:, j], r[:, j], np.nan), "-", color=colour, lw=1.2, label=label if j == 0 else None)
        ax.plot(x, np.where(~stable[:, j], r[:, j], np.nan), "--", color=colour, lw=0.9)


def response_figure(response, vehicle=None, road_amplitude=None):
    """The ``--png`` of ``qcar continuation``: every branch, and the multiple-scales ones for a frequency response.

    ``vehicle``: a :class:`qcar.vehicle.Vehicle`; the car's units (Hz or the road amplitude in mm on top, mm on the
    right, by its maps) are then drawn beside the model's. ``road_amplitude``: the road (m) a frequency response
    followed (F0 = A Ω² along it; the multiple-scales overlay, which holds F0, is then left out).
    """
    from qcar import resonance as theory

    fig, ax = new_figure(figsize=(7.0, 4.8))
    kind = response.kind
    draw_branches(ax, response, "black", "exact (continuation)")
    if response.parameter == "Omega" and road_amplitude is None:
        Om = np.linspace(response.lo, response.hi, 801)
        try:
            fr = theory.frequency_response(kind, theory.detuning(kind, Om), response.model,
                                           omega=theory_omega(kind))
            _draw_theory(ax, Om, fr.r, fr.stable, "tab:red", "multiple scales")
        except Exception:          # noqa: BLE001 - the overlay is optional (e.g. Ω = 1 inside a hard resonance)
            pass
        ax.set_xlabel("Ω")
    elif response.parameter == "Omega":
        ax.set_xlabel("Ω")
    else:
        ax.set_xlabel("$F_0$")
    p, q = RESONANCE_TABLE[kind]["harmonic"]          # the resonant harmonic p Ω / q, as declared
    harmonic = ("" if p == 1 else str(p)) + "Ω" + ("" if q == 1 else f"/{q}")
    ax.set_ylabel(f"amplitude of the {harmonic} harmonic")
    ax.grid(alpha=0.3)
    h, _ = ax.get_legend_handles_labels()
    kinds = sorted({bp.bifurcation for bp in response.bifurcations}, key=list(MARKERS).index)
    ax.legend(handles=h + legend_handles(kinds), fontsize=7, loc="best")
    m = response.model
    varied = "Ω" if response.parameter == "Omega" else "F0"
    fixed = f"F0 = {m.F0:.4g}" if varied == "Ω" else f"Ω = {m.Omega:.4g}"
    if road_amplitude is not None:
        fixed = f"a road of {1000 * road_amplitude:.4g} mm: F0 = A Ω²"
    if vehicle is not None:
        _car_axes(ax, response, vehicle)
    if m.declared:
        terms = ", ".join(f"{row['coefficient']} = {getattr(m, row['coefficient']):.4g}"
                          for row in m.spec.tables["TERMS"])
        ax.set_title(f"{kind} response of {m.spec.name} by continuation (stable solid, unstable dashed)\n"
                     f"{terms}, b1 = {m.b1:.4g}, b2 = {m.b2:.4g}, τ = {m.tau:.4g}, {fixed}, "
                     f"sign {m.feedback_sign:+d}", fontsize=8)
        return fig
    ax.set_title(f"{kind} response of Eq. (5) by continuation (stable solid, unstable dashed)\n"
                 f"λ = {m.lam:.4g}, α = {m.alpha:.4g}, β = {m.beta:.4g}, b1 = {m.b1:.4g}, b2 = {m.b2:.4g}, "
                 f"τ = {m.tau:.4g}, {fixed}, sign {m.feedback_sign:+d}", fontsize=8)
    return fig


def _car_axes(ax, response, car):
    """The car's units on the opposite axes: the road frequency in Hz (or, along F0 at fixed Ω, the road amplitude
    A = F0/Ω² in mm) on top, the amplitude in mm on the right (y is metres in the model too)."""
    if response.parameter == "Omega":
        top = ax.secondary_xaxis("top", functions=(car.hz, car.model_frequency))
        top.set_xlabel("road frequency (Hz, the car's units)", fontsize=8)
    else:
        omega = response.model.Omega
        top = ax.secondary_xaxis("top", functions=(lambda F0: car.mm(car.road_amplitude(F0, omega)),
                                                   lambda a: car.forcing(a / 1000.0, omega)))
        top.set_xlabel(f"road amplitude A = F0/Ω² (mm, the car's units) at {car.hz(omega):.3g} Hz", fontsize=8)
    ax.set_xlabel(ax.get_xlabel() + " (model units)")
    ax.set_ylabel(ax.get_ylabel() + " (m, model units)")
    right = ax.secondary_yaxis("right", functions=(car.mm, lambda mm: mm / 1000.0))
    right.set_ylabel("amplitude (mm)", fontsize=8)
    ax.figure.subplots_adjust(top=0.8)        # the title above the top axis's label


def make_orbits(out_dir: Path, full: bool = False) -> list[Path]:
    """Section 4 from the other side: max |y| of the orbits from the origin at Ω = 0.8 against F0."""
    from qcar.studies import orbits as study

    cases = study.section4(full)
    fig, axs = new_figure(1, len(cases), figsize=(5.0 * len(cases), 4.4), squeeze=False)
    for ax, case in zip(axs[0], cases):
        for resp, colour, label in ((case.symmetric, "black", "symmetric orbit (from rest)"),
                                    (case.asymmetric, "tab:blue", "asymmetric orbit (after the pitchfork)")):
            if resp is not None:
                draw_branches(ax, resp, colour, label, y="max_abs_y1")
        ax.axvline(case.F0c, color="tab:red", lw=1.2, label=f"Melnikov $F_{{0c}}$ = {case.F0c:.3f}")
        if case.erosion_onset is not None and np.isfinite(case.erosion_onset):
            ax.axvline(case.erosion_onset, color="tab:green", ls=":", lw=1.4,
                       label=f"basin erosion onset ≤ {case.erosion_onset:.3f}")
        ax.axhline(case.saddle, color="0.6", lw=0.8, ls="-.", label="saddle distance")
        ax.set_xlim(0, case.F0_max)
        ax.set_ylim(0, 1.3 * case.saddle)
        ax.set_xlabel("$F_0$")
        ax.set_ylabel("max |y| over a period")
        ax.grid(alpha=0.3)
        h, _ = ax.get_legend_handles_labels()
        ax.legend(handles=h + legend_handles(("torus", "symmetry-breaking", "period-doubling", "fold")), fontsize=6,
                  loc="lower right")
        ax.set_title(case.label, fontsize=9)
    fig.suptitle("Section 4 by continuation: the orbit born from the origin at Ω = 0.8, the paper's car "
                 "(sign of U −1)", fontsize=10)
    return [save_figure(fig, Path(out_dir) / "orbits_section_four.png")]


FIGURES = {"orbits": make_orbits}
