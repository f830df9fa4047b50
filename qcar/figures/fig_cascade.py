"""The period-doubling cascade of a response (``qcar continuation … --follow period-doubling --cascade-png``), and
the section past its torus points (``--follow torus --torus-png``).

The stroboscopic bifurcation diagram: y at every forcing period of each continued orbit (one value on a period-1
orbit, P on a period-P one, and those of its mirror image for a symmetric model) against the continued coefficient,
stable orbits dark and unstable ones faint, beside
the same section of long simulations swept through the range (``qcar.orbits.responses.stroboscopic_sweep``).
"""

from __future__ import annotations

import numpy as np

from qcar.figures import new_figure

FIGURES: dict = {}

SWEEP_VALUES = 60
"""Parameter values of the simulated sweep drawn beside the continued orbits."""


def _sections(orbit, mirror: bool):
    """y of the orbit at each forcing period within its own period, t = j·2π/Ω (j = 0 … multiple − 1), and with
    ``mirror`` those of its mirror image −y(t + π/Ω) too (Eq. (5)'s symmetry: the other of an asymmetric pair)."""
    T = 2 * np.pi / orbit.model.Omega
    t = T * np.arange(orbit.multiple)
    y = orbit.evaluate(t)[0]
    return np.concatenate([y, -orbit.evaluate(t + T / 2)[0]]) if mirror else y


def cascade_figure(response, simulated=None):
    """The stroboscopic diagram of ``response`` (a :class:`qcar.orbits.Response` with cascades), and ``simulated``
    (a :func:`stroboscopic_sweep` result; computed over the cascades' window when None)."""
    from qcar.orbits.responses import stroboscopic_sweep

    fig, ax = new_figure(figsize=(7.2, 4.8))
    lows, highs = [], []
    for c in response.cascades:
        lows.append(min(c))
        highs.append(max(c))
    colours = {1: "black", 2: "C0", 4: "C1", 8: "C2", 16: "C3", 32: "C4"}
    labelled = set()
    mirror = response.model.symmetric_in(response.parameter)
    for br in response.branches:
        for bp in br.points:
            P = max(1, bp.orbit.multiple)
            ys = _sections(bp.orbit, mirror)
            stable = bool(bp.floquet is not None and bp.floquet.stable)
            label = f"period {P} (continuation)" if stable and P not in labelled else None
            if label:
                labelled.add(P)
            ax.plot(np.full(ys.size, bp.parameter), ys, ".", ms=3 if stable else 1.5,
                    color=colours.get(P, "C5"), alpha=1.0 if stable else 0.25, label=label)
    if response.cascades:
        lo, hi = min(lows), max(highs)
        pad = 0.6 * (hi - lo) if hi > lo else 0.01 * max(abs(lo), 1.0)
        lo, hi = max(response.lo, lo - pad), min(response.hi, hi + pad)
        if simulated is None:
            simulated = stroboscopic_sweep(response.model, response.parameter, np.linspace(lo, hi, SWEEP_VALUES))
        first = True
        for p, ys in simulated:
            ax.plot(np.full(ys.size, p), ys, "x", ms=3, color="tab:red", alpha=0.6,
                    label="simulation (last 32 forcing periods)" if first else None)
            first = False
        ax.set_xlim(lo, hi)
        for c in response.cascades:
            for x in c:
                ax.axvline(x, color="0.6", lw=0.6, ls=":")
    ratios = [r for rs in response.doubling_ratios for r in rs]
    ax.set_xlabel(response.parameter)
    ax.set_ylabel("y at every forcing period")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title("period-doubling cascade: stroboscopic section of the orbits"
                 + (f"; interval ratios {', '.join(f'{r:.4g}' for r in ratios)} (Feigenbaum 4.669)" if ratios else ""),
                 fontsize=9)
    return fig


def torus_figure(response):
    """The stroboscopic section (y, y′ at every forcing period) of the response simulated past each torus point of
    ``response`` (``Response.tori``), beside the unstable periodic orbit's own point."""
    tori = [t for t in response.tori if t.get("simulated_at") is not None and not t.get("escaped")]
    n = max(1, len(tori))
    fig, axes = new_figure(1, n, figsize=(5.0 * n, 4.6), squeeze=False)
    for ax, t in zip(axes[0], tori):
        sec = t["section"]
        ax.plot(sec[:, 0], sec[:, 1], ".", ms=2.5, color="C0", label=f"simulated at {response.parameter} = "
                                                                     f"{t['simulated_at']:.5g}")
        ax.set_xlabel("y at t = kT")
        ax.set_ylabel("y' at t = kT")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        verdict = "quasi-periodic" if t["quasi_periodic"] else "not quasi-periodic"
        ax.set_title(f"past the torus point at {t['at']:.5g}: rotation number {t['rotation_number']:.4f}\n"
                     f"ω₂/Ω = {t['frequency_ratio']:.5f} ({verdict}; {t['section_distinct_points']} distinct "
                     "points)", fontsize=8)
    if not tori:
        axes[0][0].set_title("no torus point with a simulated response past it", fontsize=9)
    return fig
