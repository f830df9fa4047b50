"""The Melnikov threshold against the safe basins, for the paper's car without feedback and with Fig. 10's gains."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from qcar.compare import melnikov_vs_basins
from qcar.conventions import FIGURE_FEEDBACK_SIGN, SECTION4_OMEGA
from qcar.model import Model
from qcar.studies import car

CASES = (("no feedback", 0.0, 0.0, 0.0), ("Fig. 10 gains", 0.3, 0.8, 0.4))
"""(label, b1, b2, tau) of the sweeps (Ω = 0.8, the basin figures' sign of U)."""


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
