"""Section 4 (basins) studied: Figs. 7-12, what the paper's "fractal dimension" is, the sign of U they need,
their sensitivity to the choices the paper does not state, and the Fig. 12 claim.

Parameters are the paper's (``qcar.paper.BASIN_PANELS``); what the paper does
not state is chosen here and varied in :func:`sensitivity`:

* window [-1.5, 1.5] x [-1.5, 1.5] (``conventions.DEFAULT_WINDOW``);
* constant history equal to the initial state;
* escape once |y1| > 2 sqrt(-1/lam) (``conventions.ESCAPE_FACTOR``);
* 20 forcing periods 2 pi/0.8 (``conventions.DEFAULT_PERIODS``);
* grid 100 x 100 (quick) or 400 x 400 (``full=True``);
* the feedback sign ``conventions.FIGURE_FEEDBACK_SIGN`` = -1, the reading
  :func:`convention_check` finds the figures need.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from qcar import basins, paper
from qcar.conventions import (DEFAULT_PERIODS, DEFAULT_WINDOW, ESCAPE_FACTOR, FIGURE_FEEDBACK_SIGN,
                              SECTION4_OMEGA)
from qcar.model import Model
from qcar.studies import car

QUICK_GRID = 100
FULL_GRID = 400

FIGURE_PANELS = {"fig7": ("7",), "fig8": ("8a", "8b"), "fig9": ("9a", "9b"), "fig10": ("10a", "10b"),
                 "fig11": ("11a", "11b"), "fig12": ("12a", "12b")}
"""The panels of each of Figs. 7-12."""


SIDE_GRID = {False: 64, True: 128}
"""The basin grid of the sensitivity table (quick, ``full``): it runs many basins, so coarser than the figures'."""

SAMPLED_POINTS = {False: 1000, True: 4000}
"""Fresh integrations of the sampled uncertainty exponent (quick, ``full``)."""

TREND_GROUPS = ((0.1, ("8a", "8b", "9a", "9b")), (0.4, ("10a", "10b", "11a", "11b")))
"""(τ, panels in order of growing F0): the panels of Figs. 8-11 over which the paper's trend "increase in F0
causes the safe basin to erode, the fractal dimension is reduced" is checked."""


def grid_for(full: bool) -> int:
    """The basin grid of the figures: ``FULL_GRID`` with ``full``, else ``QUICK_GRID``."""
    return FULL_GRID if full else QUICK_GRID


def side_grid(full: bool) -> int:
    """The basin grid of the sensitivity table: ``SIDE_GRID[full]``."""
    return SIDE_GRID[bool(full)]


def sampled_points(full: bool) -> int:
    """The fresh integrations of :func:`sampled_uncertainty`: ``SAMPLED_POINTS[full]``."""
    return SAMPLED_POINTS[bool(full)]


def pixel_size(grid: int) -> float:
    """The distance between neighbouring cells of a ``grid``² basin over its window, in state units."""
    res, _ = panel_basin("7", grid)
    return (res.window[1] - res.window[0]) / (grid - 1)


def decreasing(values) -> bool:
    """Whether a sequence decreases strictly (each value above the next); True for fewer than two values."""
    values = list(values)
    return all(a > b for a, b in zip(values, values[1:]))


def forcing_trend(grid: int) -> list[dict]:
    """The paper's trend with the forcing, for each group of ``TREND_GROUPS``: ``tau``, ``F0`` (the panels'
    forcings), ``printed`` and ``qcar`` (the paper's dimension and qcar's safe-set dimension along the group) and
    ``printed_decreasing``, ``qcar_decreasing`` (whether each decreases strictly)."""
    meas = panel_measures(grid)
    out = []
    for tau, panels in TREND_GROUPS:
        printed = [paper.BASIN_PANELS[p][4] for p in panels]
        ours = [meas[p]["dimension_safe_set"]["value"] for p in panels]
        out.append({"tau": tau, "F0": [paper.BASIN_PANELS[p][3] for p in panels], "printed": printed,
                    "qcar": ours, "printed_decreasing": decreasing(printed), "qcar_decreasing": decreasing(ours)})
    return out


def panel_model(panel: str, feedback_sign: int = FIGURE_FEEDBACK_SIGN) -> Model:
    """The model of one panel (Fig. 7 has no feedback, so no delay matters: tau = 0)."""
    b1, b2, tau, F0, _ = paper.BASIN_PANELS[panel]
    return Model(**car(), b1=b1, b2=b2, tau=tau, F0=F0, Omega=SECTION4_OMEGA, feedback_sign=feedback_sign)


@functools.lru_cache(maxsize=256)
def basin_at(b1, b2, tau, F0, grid, feedback_sign=FIGURE_FEEDBACK_SIGN, window=DEFAULT_WINDOW,
             periods=DEFAULT_PERIODS, escape_factor=ESCAPE_FACTOR, history="initial"):
    """Safe basin and measures at Ω = 0.8 and the paper's λ, α, β (cached within a process)."""
    m = Model(**car(), b1=b1, b2=b2, tau=tau, F0=F0, Omega=SECTION4_OMEGA, feedback_sign=feedback_sign)
    res = basins.safe_basin(m, grid=grid, window=window, periods=periods, escape=escape_factor * m.saddle_distance,
                            history=history)
    return res, basins.basin_measures(res.safe, res.window)


def panel_basin(panel: str, grid: int, feedback_sign: int = FIGURE_FEEDBACK_SIGN, window=DEFAULT_WINDOW,
                periods=DEFAULT_PERIODS, escape_factor=ESCAPE_FACTOR, history="initial"):
    """Safe basin and measures of one panel (cached within a process)."""
    m = panel_model(panel, feedback_sign)
    return basin_at(m.b1, m.b2, m.tau, m.F0, grid, feedback_sign, tuple(window), periods, escape_factor, history)


MEASURES = {
    "box dimension of the safe set": lambda m: (m["dimension_safe_set"]["value"], m["dimension_safe_set"]["ci"]),
    "box dimension of the boundary": lambda m: (m["dimension_boundary"]["value"], m["dimension_boundary"]["ci"]),
    "2 − α (uncertainty exponent)": lambda m: (m["uncertainty_exponent"]["dimension"],
                                              m["uncertainty_exponent"]["dimension_ci"]),
}
"""The three measures compared with the paper's number: name -> (value, 95 % CI) of a measures dict."""

SAFE_SET = "box dimension of the safe set"


def panel_measures(grid: int) -> dict:
    """``{panel: measures}`` for every panel of Figs. 7-12."""
    return {panel: panel_basin(panel, grid)[1] for panel in paper.BASIN_PANELS}


def interpretation(grid: int) -> dict:
    """Which of qcar's measures the paper's "fractal dimension" behaves like, from the numbers.

    For each measure: the mean |printed − measure| over the eleven panels and the
    Spearman rank correlation across panels. Returns a dict with ``per_measure``
    and ``closest`` (the measure of smallest mean difference).
    """
    from scipy.stats import spearmanr

    meas = panel_measures(grid)
    printed = np.array([v[4] for v in paper.BASIN_PANELS.values()])
    out = {}
    for name, get in MEASURES.items():
        vals = np.array([get(meas[p])[0] for p in paper.BASIN_PANELS])
        ok = np.isfinite(vals)
        rho = spearmanr(printed[ok], vals[ok]).statistic if ok.sum() >= 3 else math.nan
        out[name] = {"mean_abs_diff": float(np.mean(np.abs(printed[ok] - vals[ok]))) if ok.any() else math.nan,
                     "spearman": float(rho), "panels": int(ok.sum())}
    closest = min(out, key=lambda k: out[k]["mean_abs_diff"] if np.isfinite(out[k]["mean_abs_diff"]) else np.inf)
    return {"per_measure": out, "closest": closest}


def safe_set_reading(grid: int) -> dict:
    """The reading "the paper's number is the box dimension of the safe set", judged on the smooth panels.

    Returns ``confirmed`` (the printed numbers are closest to that measure, :func:`interpretation`) and, as
    (min, max) over :func:`smooth_panels`, ``boundary`` (qcar's boundary dimension), ``uncertainty`` (2 − α) and
    ``printed`` (the paper's values).
    """
    meas = panel_measures(grid)
    smooth = smooth_panels()
    bd = [meas[p]["dimension_boundary"]["value"] for p in smooth]
    ue = [meas[p]["uncertainty_exponent"]["dimension"] for p in smooth]
    printed = [paper.BASIN_PANELS[p][4] for p in smooth]
    return {"confirmed": interpretation(grid)["closest"] == SAFE_SET, "boundary": (min(bd), max(bd)),
            "uncertainty": (min(ue), max(ue)), "printed": (min(printed), max(printed))}


def panel_verdict(panel: str, grid: int, reading: str) -> str:
    """The printed value against the measure it is read as: reproduced if inside its 95 % interval."""
    printed = paper.BASIN_PANELS[panel][4]
    v, ci = MEASURES[reading](panel_basin(panel, grid)[1])
    if not np.isfinite(v):
        return "not reproducible: empty safe set"
    if ci[0] <= printed <= ci[1]:
        return "reproduced"
    return f"differs: qcar {v:.3f}, {v - printed:+.3f}"


def smooth_panels() -> list[str]:
    """The panels the paper calls smooth (Figs. 8-11)."""
    return [p for p in paper.BASIN_PANELS if p != "7" and not p.startswith("12")]


def controlled_panels() -> list[str]:
    """The panels with feedback on."""
    return [p for p, v in paper.BASIN_PANELS.items() if v[0] or v[1]]


def printed_spread() -> float:
    """How much the printed dimensions of the controlled panels differ from one another."""
    vals = [paper.BASIN_PANELS[p][4] for p in controlled_panels()]
    return max(vals) - min(vals)


def choices_exceed_printed(spread: dict) -> bool:
    """Whether the unstated choices move qcar's safe-set dimension (``spread`` of :func:`sensitivity`) by more than
    the printed dimensions of the controlled panels differ (:func:`printed_spread`): then the paper's digit-level
    trends cannot be checked without its choices."""
    return bool(spread["D set"] > printed_spread())


U_READINGS = (("+(b1 y(t−τ) + b2 ẏ(t−τ)), as printed", 1, 1), ("−(b1 y(t−τ) + b2 ẏ(t−τ))", -1, -1),
              ("+b1 y(t−τ) − b2 ẏ(t−τ)", 1, -1), ("−b1 y(t−τ) + b2 ẏ(t−τ)", -1, 1))
"""Readings of U tried for the figures: (label, sign of the b1 term, sign of the b2 term)."""


def _reading_basin(panel, grid, s1, s2):
    b1, b2, tau, F0, _ = paper.BASIN_PANELS[panel]
    if s1 == s2:  # a common sign: the model's feedback_sign (shares the cache with the figures)
        return panel_basin(panel, grid, s1)
    # mixed signs folded into the gains: b1*(+1)*s1 is bitwise the product the kernel forms
    return basin_at(s1 * b1, s2 * b2, panel_model(panel).tau, F0, grid, 1)


def convention_check(grid: int) -> dict:
    """Which reading of U the figures need: safe fraction and linear stability of the origin for each.

    For every reading in ``U_READINGS`` and every controlled panel: the safe fraction, and the rightmost
    characteristic root (``qcar.stability.rightmost_roots``).

    Returns
    -------
    dict
        ``cells`` {panel: [(safe fraction, rightmost real part) per reading]}, ``tally`` per reading
        (stable, nonempty, fractions), ``need`` (the common sign that keeps every controlled basin, or 0),
        ``keep`` (the readings that keep every basin), ``free`` (Fig. 7's safe fraction, rightmost root and
        linear damping), ``redraw`` (whether the figures' sign ``FIGURE_FEEDBACK_SIGN`` differs from a sign found
        needed). Each tally's ``frac_range`` is the (min, max) of its safe fractions.
    """
    from qcar.stability import rightmost_roots

    controlled = controlled_panels()
    cells = {}
    tally = {lab: {"stable": 0, "nonempty": 0, "frac": []} for lab, _, _ in U_READINGS}
    for panel in controlled:
        b1, b2, tau, F0, _ = paper.BASIN_PANELS[panel]
        row = []
        for lab, s1, s2 in U_READINGS:
            _, m = _reading_basin(panel, grid, s1, s2)
            a = rightmost_roots(Model(**car(), b1=s1 * b1, b2=s2 * b2, tau=tau), count=2).spectral_abscissa
            row.append((m["safe_fraction"], a))
            tally[lab]["stable"] += a < 0
            tally[lab]["nonempty"] += m["safe_fraction"] > 0
            tally[lab]["frac"].append(m["safe_fraction"])
        cells[panel] = row
    _, m7 = panel_basin("7", grid)
    a7 = rightmost_roots(Model(**car()), count=2).spectral_abscissa
    n = len(controlled)
    keep = [(lab, s1, s2) for lab, s1, s2 in U_READINGS if tally[lab]["nonempty"] == n]
    common = [s1 for _, s1, s2 in keep if s1 == s2]
    need = common[0] if len(common) == 1 else 0
    for t in tally.values():
        t["frac_range"] = (min(t["frac"]), max(t["frac"]))
    return {"cells": cells, "tally": tally, "need": need, "keep": keep, "n": n,
            "free": (m7["safe_fraction"], a7, Model(**car()).alpha),
            "redraw": need not in (0, FIGURE_FEEDBACK_SIGN)}


SENSITIVITY_PANELS = ("7", "10a", "12a", "12b")


def sensitivity_variants(grid):
    """(name, changes) of the unstated choices varied one at a time."""
    return [("baseline", {}),
            ("window [−1, 1]²", dict(window=(-1.0, 1.0, -1.0, 1.0))),
            ("window [−2, 2]²", dict(window=(-2.0, 2.0, -2.0, 2.0))),
            ("10 periods", dict(periods=10)),
            ("40 periods", dict(periods=40)),
            ("escape 1.2√(−1/λ)", dict(escape_factor=1.2)),
            ("escape 4√(−1/λ)", dict(escape_factor=4.0)),
            ("history at rest (0, 0)", dict(history="rest")),
            (f"grid {2 * grid}", dict(grid=2 * grid))]


SENSITIVITY_KEYS = ("safe fraction", "D set", "D boundary", "2 − α")


def sensitivity(grid: int) -> tuple[list, dict]:
    """How the measures move with window, run length, escape radius, history and grid.

    Returns ``rows`` [(panel, variant, {measure: value})] and, per measure, the largest change from
    the baseline over all variants and panels.
    """
    base = dict(window=DEFAULT_WINDOW, periods=DEFAULT_PERIODS, escape_factor=ESCAPE_FACTOR, history="initial")
    rows = []
    spread = {k: 0.0 for k in SENSITIVITY_KEYS}
    for panel in SENSITIVITY_PANELS:
        ref = None
        for name, change in sensitivity_variants(grid):
            kw = dict(base)
            kw.update(change)
            g = kw.pop("grid", grid)
            _, m = panel_basin(panel, g, FIGURE_FEEDBACK_SIGN, kw["window"], kw["periods"], kw["escape_factor"],
                               kw["history"])
            vals = dict(zip(SENSITIVITY_KEYS, (m["safe_fraction"], m["dimension_safe_set"]["value"],
                                               m["dimension_boundary"]["value"],
                                               m["uncertainty_exponent"]["dimension"])))
            if ref is None:
                ref = vals
            for k in spread:
                if np.isfinite(vals[k]) and np.isfinite(ref[k]):
                    spread[k] = max(spread[k], abs(vals[k] - ref[k]))
            rows.append((panel, name, vals))
    return rows, spread


def sampled_uncertainty(points: int) -> dict:
    """MGOY exponent from fresh integrations (ε below the grid spacing) for Figs. 7 and 12: {panel: result}."""
    return {panel: basins.uncertainty_exponent_sampled(panel_model(panel), points=points)
            for panel in ("7", "12a", "12b")}


CLAIM_DELAYS = (0.1, 0.4)
"""The paper's Fig. 12 delay, and a smaller one ("at small delay")."""


def claim_fig12(grid: int, sign: int = FIGURE_FEEDBACK_SIGN) -> dict:
    """The claim "delayed state feedback erodes the safe basin less than delayed velocity feedback at small delay".

    State feedback (gain, 0) against velocity feedback (0, gain) at Fig. 12's F0, for each delay in
    ``CLAIM_DELAYS`` and under both signs of U. "Erodes less" is read as "keeps the larger safe fraction".

    Returns
    -------
    dict
        ``rows`` [(sign, tau, state measures, velocity measures)], ``held`` (the delays at which the claim
        holds under ``sign``), ``held_everywhere`` (whether it holds at every delay of ``CLAIM_DELAYS``),
        ``sign``, ``fractions`` {(sign, tau): (state, velocity safe fraction)}.
    """
    F0, g = paper.FIG12_CLAIM["F0"], paper.FIG12_CLAIM["gain"]
    rows, keep = [], {}
    for s in (sign, -sign):
        for tau in CLAIM_DELAYS:
            _, a = basin_at(g, 0.0, tau, F0, grid, s)
            _, b = basin_at(0.0, g, tau, F0, grid, s)
            keep[(s, tau)] = (a["safe_fraction"], b["safe_fraction"])
            rows.append((s, tau, a, b))
    held = [tau for tau in CLAIM_DELAYS if keep[(sign, tau)][0] > keep[(sign, tau)][1]]
    return {"rows": rows, "held": held, "held_everywhere": len(held) == len(CLAIM_DELAYS), "sign": sign,
            "fractions": keep}
