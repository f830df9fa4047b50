"""Section 3 studied: the stability charts of Fig. 3 and the claim that the stable area shrinks with the delay.

The paper's Section 3 works with Eq. (5) as printed (feedback sign +1) and the
paper's α (≈ −0.0403, so the origin is unstable without feedback).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from qcar import stability
from qcar.model import Model
from qcar.studies import car

FIGURE_DELAYS = (0.1, 0.4, 0.8, 1.2)
"""Delays drawn in Fig. 3 (the paper's are illegible; these are a readable set)."""

AREA_DELAYS = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0)
"""Delays of the stable-area table (the claim "the stable area shrinks as the delay grows")."""

BOX_B1 = (-3.0, 2.0)
BOX_B2 = (-3.0, 2.0)
"""The gain box of Fig. 3."""


def paper_model(tau: float = 0.0) -> Model:
    """The linearised model of Section 3: the paper's α, the printed sign, delay ``tau``."""
    return Model(**car(), tau=tau)


def chart_resolution(full: bool) -> tuple[int, int]:
    """(grid, spectral_grid) of the Fig. 3 charts."""
    return (401, 13) if full else (161, 7)


@lru_cache(maxsize=8)
def fig3_charts(full: bool = False, alpha_sign: int = 1) -> tuple:
    """The charts of Fig. 3 at ``FIGURE_DELAYS``; ``alpha_sign = -1`` flips α (a contrast, not the paper's)."""
    grid, sgrid = chart_resolution(full)
    base = paper_model()
    if alpha_sign < 0:
        base = base.replace(alpha=-base.alpha)
        sgrid = 0
    return tuple(stability.stability_chart(base.replace(tau=t), BOX_B1, BOX_B2, grid=grid, spectral_grid=sgrid)
                 for t in FIGURE_DELAYS)


@dataclass(frozen=True)
class AreaClaim:
    """The stable areas against the delay and the verdict on "the area shrinks as the delay grows"."""

    grid: int
    rows: tuple
    increases: tuple      # (tau_a, tau_b) steps where the area grows beyond the grid uncertainty

    @property
    def holds(self) -> bool:
        return not self.increases


@lru_cache(maxsize=4)
def area_claim(full: bool = False) -> AreaClaim:
    """Stable areas at ``AREA_DELAYS`` (argument-principle counts on a grid) and where they grow."""
    grid = 321 if full else 161
    rows = tuple(stability.stable_area(paper_model(t), grid=grid) for t in AREA_DELAYS)
    areas = np.array([r.area for r in rows])
    ups = tuple((rows[i].tau, rows[i + 1].tau) for i in range(len(rows) - 1)
                if areas[i + 1] - rows[i + 1].uncertainty > areas[i] + rows[i].uncertainty)
    return AreaClaim(grid=grid, rows=rows, increases=ups)


def spectral_check_summary(full: bool = False) -> dict:
    """Over the charts of :func:`fig3_charts`: ``points`` (region labels checked against the spectral roots) and
    ``disagreements`` (how many disagree)."""
    charts = fig3_charts(full)
    return {"points": sum(c.spectral_check["points"] for c in charts),
            "disagreements": sum(len(c.spectral_check["disagreements"]) for c in charts)}
