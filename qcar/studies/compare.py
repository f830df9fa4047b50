"""The Melnikov threshold against the safe basins, for the paper's car without feedback and with Fig. 10's gains."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from qcar.compare import EROSION_DROP, FRACTAL_MARGIN, melnikov_vs_basins
from qcar.conventions import FIGURE_FEEDBACK_SIGN, SECTION4_OMEGA
from qcar.model import Model
from qcar.studies import car

CASES = (("no feedback", 0.0, 0.0, 0.0), ("Fig. 10 gains", 0.3, 0.8, 0.4))
"""(label, b1, b2, tau) of the sweeps (Ω = 0.8, the basin figures' sign of U)."""

EROSION_SHARE = 1 - EROSION_DROP
"""The erosion onset is the first F0 whose safe fraction is below this share of the unforced one
(``qcar.compare.EROSION_DROP``)."""

FRACTAL_LEVEL = 1 + FRACTAL_MARGIN
"""The fractal onset is the first F0 whose lower 95 % bound of 2 − α is above this (``qcar.compare.FRACTAL_MARGIN``)."""


@lru_cache(maxsize=2)
def sweeps(full: bool = False) -> tuple:
    """((label, MelnikovBasinSweep), ...) over F0 ∈ [0, 0.8] for each of ``CASES``."""
    f0 = np.round(np.arange(0.0, 0.8 + 1e-9, 0.025 if full else 0.05), 6)
    grid = 100 if full else 64
    out = []
    for label, b1, b2, tau in CASES:
        m = Model(**car(), b1=b1, b2=b2, tau=tau, Omega=SECTION4_OMEGA, feedback_sign=FIGURE_FEEDBACK_SIGN)
        out.append((label, melnikov_vs_basins(m, f0, grid=grid, progress=True)))
    return tuple(out)


def sweep_step(sweep) -> float:
    """The F0 step of a sweep (its F0 are evenly spaced)."""
    return float(sweep.F0[1] - sweep.F0[0])


def onset_bracket(F0, onset) -> tuple:
    """(last F0 swept before a finite onset, or None when the onset is the first F0, the onset): where it lies."""
    k = int(np.flatnonzero(F0 == onset)[0])
    return (None if k == 0 else F0[k - 1]), onset


def judge_onset(F0, onset, F0c):
    """A basin onset against a Melnikov threshold: None without an onset in the sweep, else a dict with
    ``agrees`` (F0c lies in the onset's bracket :func:`onset_bracket` widened by one sweep step each side),
    ``difference`` (onset − F0c) and ``ratio`` (onset/F0c)."""
    if not math.isfinite(onset):
        return None
    k = int(np.flatnonzero(F0 == onset)[0])
    step = float(F0[1] - F0[0])
    lo = F0[k - 1] if k > 0 else -math.inf
    return {"agrees": bool(lo - step <= F0c <= onset + step), "difference": onset - F0c, "ratio": onset / F0c}


def fractal_agreement(sweeps) -> tuple:
    """(cases whose fractal onset agrees with the re-derived F0c, cases swept) over ((label, sweep), ...)."""
    agree = [bool(j and j["agrees"]) for j in (judge_onset(s.F0, s.fractal_onset, s.F0c) for _, s in sweeps)]
    return sum(agree), len(agree)
