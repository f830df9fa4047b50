"""Beyond Section 5's first order: the exact bifurcation set of the primary resonance, and the cycles born at Hopf.

* **The bifurcation set** (``qcar.orbits.bifset``): at the coefficients of the paper's resonance figures (the car,
  b1, b2 = ``FIGURE_GAINS``, τ = 0.4, the sign of U the figures need), the fold, symmetry-breaking,
  period-doubling and torus curves of the 2π/Ω-periodic response in (Ω, F0), each point an exact orbit of Eq. (5)
  whose critical multiplier the Floquet monodromy confirms; beside them the first-order theory's folds
  (``qcar.resonance.saddle_nodes`` over the same Ω range at each F0 of a grid), which with the paper's β has none.
* **Cycles born at Hopf** (``qcar.orbits.cycles``): where the equilibrium can be lost to a finite disturbance
  before the linear boundary, the fold of cycles, for the hardening example of docs/stability.md (λ = 1,
  α = 0.1, β = 0.02, τ = 1, printed sign), and the paper's car's subcritical cycles, which end at the heteroclinic
  loop instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from qcar.conventions import PRINTED_FEEDBACK_SIGN, theory_omega
from qcar.errors import InputError
from qcar.model import Model

BOX = ((0.25, 1.6), (0.02, 0.8))
"""(Ω range, F0 range) of the paper's bifurcation set: the band of Figs. 13-15 and F0 up to the basin sweeps'."""

QUICK = {"levels": (0.49, 0.645), "points": 15, "density": 30, "seeds": 15, "theory_levels": 40, "cycle_points": 20,
         "fold_branches": 8, "paper_reach": 0.5}
FULL = {"levels": (0.35, 0.49, 0.645, 0.75), "points": 40, "density": 40, "seeds": 25, "theory_levels": 160,
        "cycle_points": 40, "fold_branches": 16, "paper_reach": 0.5}
"""Resolution: the F0 values the starting frequency responses are computed at, the points per unit arclength of
each curve, the F0 values the first-order folds are sought at; the cycles' points per unit arclength and how many
subcritical Hopf frequencies the fold of cycles is followed from; the starting responses' density and seeds; how far
in b1 the paper's car's cycles are continued from their Hopf point."""

TAU = 0.4
"""The delay of the set (Figs. 10-11's and the primary resonance's figures' largest)."""

CYCLES_EXAMPLE = {"lam": 1.0, "alpha": 0.1, "beta": 0.02, "tau": 1.0, "feedback_sign": PRINTED_FEEDBACK_SIGN,
                  "b1": 0.0, "b2": -0.485}
CYCLES_RANGE = (-0.5, 0.2)
"""The hardening example whose subcritical cycles turn at a fold of cycles (docs/stability.md), and the b1 range
its cycles are continued over."""

PAPER_CYCLES = {"tau": 1.2, "omega": 0.3}
"""The paper's car on a subcritical Hopf curve (τ = 1.2, ω = 0.3, printed sign, docs/stability.md): its cycles
continued in b1 (up to the resolution's ``paper_reach`` either side of the Hopf point)."""

LOOP_PERIOD_FACTOR = 4.0
"""A cycle branch whose period has grown past this many times its period at birth is taken to approach a
homoclinic or heteroclinic loop (whose period is infinite) rather than a fold of cycles."""


def paper_model(F0: float = 0.5) -> Model:
    from qcar.studies.resonance import figure_model

    return figure_model(TAU, F0)


@dataclass(frozen=True)
class TheoryFolds:
    """The first-order folds over the set's Ω range: (F0, Ω, r) rows, and the theory's critical force or why none."""

    rows: tuple
    critical_force: float | None
    reason: str


def theory_folds(model: Model, F0s, omega_range) -> TheoryFolds:
    """The first-order theory's folds at each F0 of ``F0s`` whose Ω lies in ``omega_range``."""
    from qcar import resonance as theory

    mode = theory_omega("primary")
    lo, hi = omega_range
    s_lo, s_hi = float(theory.detuning("primary", lo)), float(theory.detuning("primary", hi))
    rows = []
    for F in F0s:
        for d in theory.saddle_nodes("primary", model.replace(F0=float(F)), min(s_lo, s_hi), max(s_lo, s_hi),
                                     omega=mode):
            if d["type"] == "fold":
                rows.append((float(F), float(theory.forcing_frequency("primary", d["sigma"])), float(d["r"])))
    try:
        fc = theory.critical_force("primary", model, omega=mode).F_critical
        reason = ""
    except InputError as exc:
        fc, reason = None, str(exc)
    return TheoryFolds(tuple(rows), fc, reason)


@dataclass(frozen=True)
class PaperSet:
    """The exact bifurcation set at the paper's coefficients beside the first-order folds."""

    set: object                  # qcar.orbits.bifset.BifurcationSet
    theory: TheoryFolds
    model: Model

    def special(self) -> list:
        """[(label, Ω, F0, amplitude)] of the codimension-two points, without repeats (a point met from two
        curves, as the cusp is from both of its folds, once)."""
        seen, out = [], []
        for _, p in self.set.special_points():
            key = (p.label, round(p.p1, 5), round(p.p2, 5))
            if key in seen:
                continue
            seen.append(key)
            out.append((p.label, p.p1, p.p2, p.amplitude))
        return sorted(out, key=lambda r: (r[2], r[1]))

    def exact_cusp(self):
        """The lowest located cusp (label, Ω, F0, amplitude), or None."""
        cusps = [r for r in self.special() if r[0] == "cusp"]
        return min(cusps, key=lambda r: r[2]) if cusps else None

    def curve_rows(self) -> list:
        """One dict per curve: kind, point count, Ω and F0 ranges, the range of F0 / F0c(Ω) over its points (the
        re-derived Melnikov threshold at each point's Ω, ``qcar.melnikov.critical_forcing``; NaN where it has
        none), why it ended."""
        from qcar import melnikov

        rows = []
        for c in self.set.curves:
            om = np.array([p.p1 for p in c.points])
            F = np.array([p.p2 for p in c.points])
            try:
                fc = np.asarray(melnikov.critical_forcing(self.model, Omega=om), dtype=float)
                ratio = F / fc
            except InputError:
                ratio = np.full(F.shape, np.nan)
            ok = np.isfinite(ratio)
            rows.append({"kind": c.kind, "points": len(c.points), "omega": (float(om.min()), float(om.max())),
                         "F0": (float(F.min()), float(F.max())),
                         "melnikov_ratio": (float(ratio[ok].min()), float(ratio[ok].max())) if ok.any()
                         else (float("nan"), float("nan")),
                         "end": c.end})
        return rows

    def melnikov_band(self):
        """(smallest, largest, all above) of F0 / F0c(Ω) over every point of every curve, "all above" whether every
        point lies above the threshold (None without a finite ratio)."""
        vals = [v for r in self.curve_rows() for v in r["melnikov_ratio"] if math.isfinite(v)]
        return (min(vals), max(vals), min(vals) > 1.0) if vals else None


@lru_cache(maxsize=2)
def paper_set(full: bool = False) -> PaperSet:
    """The primary resonance's bifurcation set in ``BOX`` at the paper's resonance coefficients (cached)."""
    from qcar.orbits.bifset import bifurcation_set

    res = FULL if full else QUICK
    model = paper_model()
    bs = bifurcation_set(model, "primary", BOX, levels=res["levels"], points=res["points"], density=res["density"],
                         seeds=res["seeds"])
    F0s = np.linspace(BOX[1][0], BOX[1][1], res["theory_levels"])
    return PaperSet(bs, theory_folds(model, F0s, BOX[0]), model)


@dataclass(frozen=True)
class CyclesStudy:
    """The example's cycles (branches, their Hopf starts) and fold-of-cycles points, and the paper's car's branch."""

    model: Model
    branches: tuple
    starts: tuple
    folds: tuple
    paper_model: Model
    paper_ends: tuple       # (b1, b2, ω, end, folds on the way, last period, period at birth, approaches a loop)
    fold_branches: int      # subcritical Hopf frequencies the fold of cycles was followed from


@lru_cache(maxsize=2)
def cycles_study(full: bool = False) -> CyclesStudy:
    """The fold of cycles of the hardening example, and how the paper's car's subcritical cycles end (cached)."""
    from qcar.orbits import cycles

    res = FULL if full else QUICK
    points = res["cycle_points"]
    model = Model(**CYCLES_EXAMPLE, F0=0.0)
    lo, hi = CYCLES_RANGE
    starts, branches = [], []
    for at, w in cycles.hopf_points_along(model, "b1", lo, hi):
        starts.append((at, w))
        st = cycles.hopf_start(at, w, "b1", min(cycles.START_DISTANCE, 0.02 * (hi - lo)))
        branches.append(cycles.continue_cycle(st, "b1", lo, hi, points=points, escape=10.0))
    box1, box2 = (lo, hi), (model.b2 - 1.0, model.b2 + 1.0)
    omegas = cycles.subcritical_frequencies(model, res["fold_branches"], box1, box2)
    folds = cycles.fold_of_cycles(model, omegas, b1_range=(lo - 1.0, hi + 1.0), points=points)
    from qcar import hopf
    from qcar.studies import car

    paper = Model(**car(), tau=PAPER_CYCLES["tau"], feedback_sign=PRINTED_FEEDBACK_SIGN, F0=0.0)
    ends = []
    at, w = hopf.hopf_gains(paper, PAPER_CYCLES["omega"]), PAPER_CYCLES["omega"]
    if hopf.cubic_coefficient(at, w)[0] > 0:
        plo, phi = at.b1 - res["paper_reach"], at.b1 + res["paper_reach"]
        try:
            st = cycles.hopf_start(at, w, "b1", min(cycles.START_DISTANCE, 0.02 * (phi - plo)))
            br = cycles.continue_cycle(st, "b1", plo, phi, points=points, escape=10.0)
            birth = 2 * math.pi / w
            last = br.points[-1].period
            ends.append((at.b1, at.b2, w, br.end, len(br.folds), last, birth, last > LOOP_PERIOD_FACTOR * birth))
        except (cycles.ConvergenceFailure, InputError) as exc:
            ends.append((at.b1, at.b2, w, f"not started: {exc}", 0, float("nan"), 2 * math.pi / w, False))
    car_model = paper
    return CyclesStudy(model, tuple(branches), tuple(starts), tuple(folds), car_model, tuple(ends),
                       res["fold_branches"])
