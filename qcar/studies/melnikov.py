"""Section 4 (Melnikov) studied: Table 1, Figs. 4-6, Eq. (14) against the re-derived threshold, claim 2.

All at the paper's vehicle (λ, α, β from ``qcar.conventions.PAPER_PHYSICAL``)
and Ω = 0.8.  Where the paper states no gains (Fig. 6) every gain pair it
names elsewhere is tried under every convention, and a whole gain window is
searched; nothing is fitted.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from generated import melnikov as _gen
from qcar import melnikov, paper
from qcar.conventions import PRINTED_FEEDBACK_SIGN, SECTION4_OMEGA
from qcar.model import Model, call
from qcar.studies import car

CONVENTIONS = (("re-derived", 1), ("re-derived", -1), ("printed Eq. (14)", 1), ("printed Eq. (14)", -1))
"""(formula, feedback sign) pairs searched. Eq. (14) is printed for U = +(…); with −1 its gains are flipped."""

FIG6_TRIALS = (
    # (label, b1, b2): the gain pairs the paper names anywhere in Section 4, and no feedback
    ("b1=0.3, b2=0.8 (Figs. 8-11)", 0.3, 0.8),
    ("b1=0.3, b2=0 (Fig. 12a)", 0.3, 0.0),
    ("b1=0, b2=0.3 (Fig. 12b)", 0.0, 0.3),
    ("b1=0, b2=0 (Fig. 7)", 0.0, 0.0),
)

SEARCH_GRID = {"b1": (-2.4, 2.1, 46), "b2": (-1.0, 1.0, 41), "tau": (0.0, 1.0, 51)}
"""The Fig. 6 search grid: the gain window of Fig. 5's axes, steps 0.1 in b1 and 0.05 in b2."""

FIG5_WINDOW = {"b1": (-2.4, 2.1), "b2": (-1.0, 1.0)}
"""The gain window of Fig. 5's axes."""

TABLE1_TOLERANCE = 1e-3
"""A printed Table 1 value is reproduced when qcar's lies within this of it (one unit of its third decimal)."""

CLAIM_TAUS = {False: 101, True: 401}
"""Delays on τ ∈ [0, 1] of Fig. 6's named-gain curves and of claim 2 (quick, ``full``)."""

CLAIM_GAINS = FIG6_TRIALS[:3]
"""The named gains claim 2 is checked for (those with feedback: without it F0c does not depend on τ)."""


def paper_model(feedback_sign: int = PRINTED_FEEDBACK_SIGN, **changes) -> Model:
    """The paper's vehicle at Ω = 0.8 with the given sign of U (and any other coefficient changed)."""
    return Model(**car(), Omega=SECTION4_OMEGA, feedback_sign=feedback_sign).replace(**changes)


def threshold(formula: str, model: Model, **over):
    """F0c by the re-derived formula or by Eq. (14) as printed (vectorised over ``tau``, ``b1``, ``b2``, ``Omega``)."""
    if formula not in ("re-derived", "printed", "printed Eq. (14)"):
        raise ValueError(f"formula must be 're-derived' or 'printed', got {formula!r}")
    fn = melnikov.critical_forcing if formula == "re-derived" else melnikov.critical_forcing_printed
    return fn(model, **over)


def _truncated(x, places=3):
    return math.trunc(x * 10**places) / 10**places


def table1() -> list[dict]:
    """Table 1: D1, D2 at the printed delays, computed, beside the printed values.

    Each value also says whether the printed three decimals are the computed
    value truncated (toward zero) and whether they are it rounded.
    """
    taus = np.array([r[0] for r in paper.TABLE1])
    d1, d2 = melnikov.melnikov_integrals(taus)
    rows = []
    for t, a, b, (_, p1, p2) in zip(taus, d1, d2, paper.TABLE1):
        row = {"tau": float(t), "D1": float(a), "D2": float(b), "D1_printed": p1, "D2_printed": p2}
        for key, val, printed in (("D1", float(a), p1), ("D2", float(b), p2)):
            row[f"{key}_truncated"] = _truncated(val) == printed
            row[f"{key}_rounded"] = round(val, 3) == printed
        rows.append(row)
    return rows


def table1_reproduced(row: dict) -> bool:
    """Whether both printed values of a :func:`table1` row are within ``TABLE1_TOLERANCE`` of qcar's."""
    return (abs(row["D1"] - row["D1_printed"]) < TABLE1_TOLERANCE
            and abs(row["D2"] - row["D2_printed"]) < TABLE1_TOLERANCE)


def table1_summary(rows: list[dict]) -> dict:
    """Over the rows of :func:`table1`: ``worst`` (the largest |printed − qcar| of D1 and D2), ``truncated`` and
    ``rounded`` (how many printed values are qcar's truncated, rounded, to three decimals) and ``values`` (how
    many printed values there are)."""
    return {"worst": max(max(abs(r["D1"] - r["D1_printed"]), abs(r["D2"] - r["D2_printed"])) for r in rows),
            "truncated": sum(r[f"{k}_truncated"] for r in rows for k in ("D1", "D2")),
            "rounded": sum(r[f"{k}_rounded"] for r in rows for k in ("D1", "D2")),
            "values": 2 * len(rows)}


def claim_taus(full: bool = False) -> np.ndarray:
    """The delays of Fig. 6's named-gain curves and of claim 2: ``CLAIM_TAUS[full]`` points on [0, 1]."""
    return np.linspace(0.0, 1.0, CLAIM_TAUS[bool(full)])


def gamma(model: Model) -> float:
    """γ = β/α of the scaled equations (ε = α)."""
    return model.beta / model.alpha


def fig5_origin() -> dict:
    """Where the origin b1 = b2 = 0 of Fig. 5 lies: ``F0c`` there (the threshold without feedback at Fig. 5's
    τ and Ω), ``F0`` (Fig. 5's forcing) and ``area_ii`` (whether F0c < F0: horseshoes possible, area II)."""
    f5 = paper.FIG5
    c = melnikov.critical_forcing(paper_model(tau=f5["tau"], Omega=f5["Omega"]))
    return {"F0c": c, "F0": f5["F0"], "area_ii": bool(c < f5["F0"])}


def fig6_like(rows: list[dict]) -> list[dict]:
    """The rows of :func:`fig6_trials` with feedback (b1, b2 not both 0) whose curve is Fig. 6-like: it
    decreases strictly and stays inside the axis window."""
    return [r for r in rows if r["decreasing"] and r["in_window"] and r["b1"] ** 2 + r["b2"] ** 2]


def claim2_named(taus=None) -> list[tuple]:
    """Claim 2 for the gains of ``CLAIM_GAINS``: [(label, (re-derived U = +, re-derived U = −, printed Eq. (14)))],
    each a :func:`delay_lowers_threshold` verdict on ``taus``."""
    out = []
    for label, b1, b2 in CLAIM_GAINS:
        cells = [delay_lowers_threshold(paper_model(s, b1=b1, b2=b2), taus=taus) for s in (1, -1)]
        cells.append(delay_lowers_threshold(paper_model(1, b1=b1, b2=b2), taus=taus, formula="printed"))
        out.append((label, tuple(cells)))
    return out


def claim2_shares(res: dict) -> dict:
    """Per cent of the gains of a :func:`fig6_search` result for which delay lowers F0c (the re-derived
    threshold): ``plus``, ``minus`` (U = +(…), −(…)) over every gain pair, and ``plus_b1_negative``,
    ``plus_b1_positive`` over the pairs with b1 < 0 and b1 > 0 under U = +(…)."""
    c = {(k["formula"], k["feedback_sign"]): k for k in res["cases"]}
    plus, minus = c["re-derived", 1]["decreasing"], c["re-derived", -1]["decreasing"]
    g1 = res["b1"]

    def share(mask):
        return 100.0 * mask.mean()

    return {"plus": share(plus), "minus": share(minus), "plus_b1_negative": share(plus[g1 < 0]),
            "plus_b1_positive": share(plus[g1 > 0])}


def fig4_check(n: int = 2001) -> dict:
    """The unperturbed phase portrait: saddle distance (generated and numerically integrated) and H on the orbit."""
    model = paper_model()
    orbit = melnikov.numeric_heteroclinic_orbit(model)
    ts = np.linspace(-orbit.t_left, orbit.t_right, n)
    y = orbit(ts)
    level = float(call(_gen.hamiltonian, model, y1=model.saddle_distance, y2=0.0))
    h_err = float(np.max(np.abs(call(_gen.hamiltonian, model, y1=y[0], y2=y[1]) - level)))
    return {"lam": model.lam, "saddle": model.saddle_distance, "saddle_numeric": orbit.saddle, "H_level": level,
            "H_error": h_err}


def fig5_region(n: int):
    """(b1 grid, b2 grid, {convention: F0c array [b1, b2]}) at Fig. 5's τ and Ω (the region F0c > F0 is area I)."""
    b1 = np.linspace(*FIG5_WINDOW["b1"], n)
    b2 = np.linspace(*FIG5_WINDOW["b2"], n)
    B2, B1 = np.meshgrid(b2, b1)
    out = {}
    for formula, sign in CONVENTIONS:
        m = paper_model(sign, tau=paper.FIG5["tau"], Omega=paper.FIG5["Omega"])
        out[formula, sign] = threshold(formula, m, b1=B1, b2=B2)
    return b1, b2, out


def curve(formula: str, sign: int, b1: float, b2: float, taus):
    """F0c(τ) at Ω = 0.8 for one gain pair and convention."""
    return np.asarray(threshold(formula, paper_model(sign, b1=b1, b2=b2), tau=taus))


def fig6_trials(taus=None) -> list[dict]:
    """F0c(τ) on τ ∈ [0, 1] for the gains the paper names, under every convention of ``CONVENTIONS``.

    For each curve: F0c(0), F0c(1), whether it decreases strictly, whether it
    stays inside the axis window of Fig. 6.
    """
    taus = np.linspace(0.0, 1.0, 101) if taus is None else np.asarray(taus, dtype=float)
    rows = []
    for label, b1, b2 in FIG6_TRIALS:
        for formula, sign in CONVENTIONS:
            y = curve(formula, sign, b1, b2, taus)
            rows.append({"gains": label, "b1": b1, "b2": b2, "feedback_sign": sign, "formula": formula,
                         "F0c_tau0": float(y[0]), "F0c_tau1": float(y[-1]),
                         "F0c_min": float(y.min()), "F0c_max": float(y.max()),
                         "decreasing": bool(np.all(np.diff(y) < 0)),
                         "in_window": bool(np.all((y >= paper.FIG6_AXIS[0]) & (y <= paper.FIG6_AXIS[1])))})
    return rows


def delay_lowers_threshold(model: Model, taus=None, formula="re-derived") -> bool:
    """Whether F0c(τ) decreases strictly on τ ∈ [0, 1] (the paper's claim 2) for the model's gains.

    Parameters
    ----------
    model : Model
        Gains, Ω and sign of U (``model.tau`` is replaced by each delay tested).
    taus : array_like, optional
        The delays tested (default 201 points on [0, 1]).
    formula : {"re-derived", "printed"}
        The re-derived threshold or Eq. (14) as printed.

    Returns
    -------
    bool
    """
    taus = np.linspace(0.0, 1.0, 201) if taus is None else np.asarray(taus, dtype=float)
    y = np.asarray(threshold(formula, model, tau=taus))
    return bool(np.all(np.diff(y) < 0))


@lru_cache(maxsize=4)
def _search(grid_key):
    grid = dict(grid_key)
    g1, g2, gt = (np.linspace(*grid[k]) for k in ("b1", "b2", "tau"))
    B1, B2, T = np.meshgrid(g1, g2, gt, indexing="ij")
    cases = []
    for formula, sign in CONVENTIONS:
        y = threshold(formula, paper_model(sign), tau=T, b1=B1, b2=B2)
        dec = np.all(np.diff(y, axis=2) < 0, axis=2)
        win = np.all((y >= paper.FIG6_AXIS[0]) & (y <= paper.FIG6_AXIS[1]), axis=2)
        both = dec & win
        cases.append({"formula": formula, "feedback_sign": sign, "decreasing": dec, "in_window": win,
                      "n_decreasing": int(dec.sum()), "n_in_window": int(win.sum()), "n_both": int(both.sum()),
                      "F0c_tau0_range": (float(y[..., 0][both].min()), float(y[..., 0][both].max()))
                      if both.any() else None,
                      "F0c_tau1_range": (float(y[..., -1][both].min()), float(y[..., -1][both].max()))
                      if both.any() else None})
    return {"b1": g1, "b2": g2, "tau": gt, "n_gains": g1.size * g2.size, "cases": cases}


def fig6_search(grid=None) -> dict:
    """Which gains, under which convention, give a Fig. 6-like curve F0c(τ) on τ ∈ [0, 1]?

    The paper's Fig. 6 fixes only two things: the curve lies inside the axis
    window ``paper.FIG6_AXIS`` and (its claim 2) it decreases with τ. Every gain
    pair of the grid is classified by these two tests, for each convention
    in ``CONVENTIONS``. Nothing is fitted.

    Parameters
    ----------
    grid : dict, optional
        ``{"b1": (lo, hi, n), "b2": (lo, hi, n), "tau": (lo, hi, n)}``; default ``SEARCH_GRID``.

    Returns
    -------
    dict
        ``b1``, ``b2``, ``tau`` (1-D grids) and ``cases``: a list of dicts with
        ``formula``, ``feedback_sign``, ``decreasing`` and ``in_window``
        (boolean arrays [b1 index, b2 index]) and their counts.
    """
    grid = SEARCH_GRID if grid is None else grid
    return _search(tuple(sorted((k, tuple(v)) for k, v in grid.items())))


def eq14_comparison() -> dict:
    """Eq. (14) as printed against the re-derived threshold on a coarse grid of Fig. 5's window, τ ∈ [0, 1].

    Returns the no-feedback thresholds and the largest differences with b2 as is and with b2 → −b2.
    """
    g = fig6_search(grid={"b1": (-2.4, 2.1, 10), "b2": (-1.0, 1.0, 9), "tau": (0.0, 1.0, 6)})
    B1, B2, T = np.meshgrid(g["b1"], g["b2"], g["tau"], indexing="ij")
    m = paper_model()
    printed = melnikov.critical_forcing_printed(m, tau=T, b1=B1, b2=B2)
    return {"F0c_free": float(melnikov.critical_forcing(m)),
            "F0c_free_printed": float(melnikov.critical_forcing_printed(m)),
            "max_diff_same": float(np.max(np.abs(printed - melnikov.critical_forcing(m, tau=T, b1=B1, b2=B2)))),
            "max_diff_b2_flipped": float(np.max(np.abs(printed - melnikov.critical_forcing(m, tau=T, b1=B1,
                                                                                             b2=-B2)))),
            "grid": (len(g["b1"]), len(g["b2"]), len(g["tau"]))}
