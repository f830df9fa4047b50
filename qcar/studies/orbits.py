"""Section 4 from the other side: the periodic orbit born from the origin at Ω = 0.8, continued in F0.

For the paper's car without feedback and with the gains of Figs. 8-11 (b1, b2 = 0.3, 0.8 at τ = 0.1 and
0.4, under the sign of U the basin figures need, ``FIGURE_FEEDBACK_SIGN``), the 2π/Ω-periodic orbit that
the forcing grows out of the origin is continued in F0 over [0, ``F0_MAX``] (``qcar.orbits``).  Its
Floquet multipliers say where it changes stability: a torus bifurcation (a complex pair through the
unit circle), a symmetry-breaking pitchfork (Eq. (5) is invariant under y(t) → −y(t + π/Ω); a real
multiplier passes +1 without a turning point), a fold or a period doubling.  At the pitchfork the
asymmetric orbit born there is followed to its first period doubling, the classical first steps of
the escape of a softening oscillator.  These local events stand beside the global Melnikov threshold
F0c (``qcar.melnikov.critical_forcing``) and the forces at which the safe basins start to erode and
turn fractal (``qcar.studies.compare.sweeps``, the same F0 range and Ω).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from qcar import melnikov
from qcar.conventions import FIGURE_FEEDBACK_SIGN, FIGURE_GAINS, SECTION4_OMEGA
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits import continue_orbit, solve_orbit
from qcar.orbits.continuation import switch_branch
from qcar.orbits.fourier import ConvergenceFailure
from qcar.orbits.responses import Response
from qcar.studies import car

F0_MAX = 0.8
"""Largest F0 continued to (the range of the basin sweeps of ``qcar.studies.compare``)."""

CASES = (("no feedback", 0.0, 0.0, 0.0),
         (f"b1, b2 = {FIGURE_GAINS[0]:g}, {FIGURE_GAINS[1]:g}, τ = 0.1 (Figs. 8-9)", *FIGURE_GAINS, 0.1),
         (f"b1, b2 = {FIGURE_GAINS[0]:g}, {FIGURE_GAINS[1]:g}, τ = 0.4 (Figs. 10-11)", *FIGURE_GAINS, 0.4))
"""(label, b1, b2, τ): the paper's car at Ω = 0.8 without feedback and with the gains of Figs. 8-11."""


def density(full: bool) -> int:
    """Points per unit arclength of the continuation (quick / full)."""
    return 40 if full else 20


@dataclass(frozen=True)
class Event:
    """A located bifurcation: its label, F0, max |y| of the orbit there, and the multiplier that crossed."""

    label: str
    F0: float
    max_abs_y1: float
    multiplier: complex
    branch: str


@dataclass(frozen=True)
class Section4Case:
    """One case of :func:`section4`.

    Attributes
    ----------
    label : str
    model : Model
        Ω = 0.8, the case's gains and delay, F0 = 0 (the start).
    symmetric, asymmetric : Response
        The branch from rest (kept symmetric) and, after the first symmetry-breaking pitchfork, the
        asymmetric one up to its first period doubling (None if there is no pitchfork in range).
    events : list of Event
        Every located bifurcation of both branches, by F0.
    stable_from, stable_to : float
        The F0 interval over which the orbit from rest is stable (NaN if never).
    F0c, F0c_printed : float
        The Melnikov threshold, re-derived and as printed (Eq. (14)).
    saddle : float
        Distance of the saddles of the unperturbed oscillator.
    erosion_onset, fractal_onset, sweep_step : float or None
        From the basin sweep of the same case in ``qcar.studies.compare`` (None when it has none).
    F0_max : float
    """

    label: str
    model: Model
    symmetric: Response
    asymmetric: Response | None
    events: list
    stable_from: float
    stable_to: float
    F0c: float
    F0c_printed: float
    saddle: float
    erosion_onset: float | None
    fractal_onset: float | None
    sweep_step: float | None
    F0_max: float

    def first(self, *labels, branch=None):
        """The first event (by F0) with one of ``labels`` (on ``branch``, "symmetric" or "asymmetric"), or None."""
        return next((e for e in self.events if e.label in labels and branch in (None, e.branch)), None)

    @property
    def loss(self):
        """The event at which the orbit from rest loses its stability (the end of its stable interval)."""
        return next((e for e in self.events if e.branch == "symmetric" and e.F0 >= self.stable_to - 1e-12), None)

    def bracket(self, onset):
        """(last F0 swept before a basin onset, the onset): the interval the onset lies in, one sweep step wide."""
        return onset - self.sweep_step, onset

    @property
    def loss_share_of_saddle(self) -> float:
        """max |y| of the orbit where it loses stability, as a share of the saddle distance (nan without a loss)."""
        return math.nan if self.loss is None else self.loss.max_abs_y1 / self.saddle

    @property
    def hysteresis(self):
        """Whether the first fold of the asymmetric orbits lies below the loss of the orbit from rest (the
        pitchfork is subcritical: they exist below it and fold back); None without a loss or a fold."""
        fold = self.first("fold", branch="asymmetric")
        if self.loss is None or fold is None:
            return None
        return fold.F0 < self.loss.F0

    @property
    def loss_lag(self) -> float:
        """How far the loss of the orbit from rest lies above the Melnikov threshold: F0_loss/F0c − 1 (negative
        if below; nan without a loss)."""
        return math.nan if self.loss is None else self.loss.F0 / self.F0c - 1

    @property
    def loss_distance(self) -> float:
        """|:attr:`loss_lag`|: how far F0c lies from the loss of the orbit from rest, as a share of F0c."""
        return abs(self.loss_lag)

    @property
    def melnikov_first(self):
        """Whether F0c lies below the loss of the orbit from rest (the global event comes first); None without
        a loss."""
        return None if self.loss is None else self.loss_lag > 0

    @property
    def erosion_first(self):
        """Whether the safe basin starts to erode below both the loss of the orbit from rest and F0c; None
        without a loss or without an erosion onset in the case's basin sweep."""
        e = self.erosion_onset
        if self.loss is None or e is None or not math.isfinite(e):
            return None
        return e < self.loss.F0 and e < self.F0c


def loss_summary(cases) -> dict | None:
    """Over the cases with a loss of the orbit from rest: ``melnikov_first`` (F0c lies below the loss in every
    one), ``lag_range`` (min, max of :attr:`Section4Case.loss_lag`) and ``erosion_first`` (the basin erodes first
    in every case with an erosion onset, and there is at least one; False otherwise). None if no case loses its
    stability."""
    lost = [c for c in cases if c.loss is not None]
    if not lost:
        return None
    lags = [c.loss_lag for c in lost]
    eroded = [c.erosion_first for c in lost if c.erosion_first is not None]
    return {"melnikov_first": all(c.melnikov_first for c in lost), "lag_range": (min(lags), max(lags)),
            "erosion_first": bool(eroded) and all(eroded)}


def _response(branch, model):
    r = Response("primary", "F0", 0.0, F0_MAX, model)
    r.branches = [branch]
    return r


def _events(branch, name):
    out = []
    for bp in branch.bifurcations:
        m = bp.floquet.multipliers
        target = {"torus": None, "period-doubling": -1.0}.get(bp.bifurcation, 1.0)
        mu = m[np.argmin(np.abs(np.abs(m) - 1))] if target is None else m[np.argmin(np.abs(m - target))]
        out.append(Event(bp.bifurcation, bp.parameter, bp.orbit.max_abs_y1(), complex(mu), name))
    return out


def _stable_interval(branch):
    """The first run of stable points, closed by the bifurcation points that bound it (if any)."""
    pts = branch.points
    idx = [i for i, bp in enumerate(pts) if bp.stable and bp.bifurcation is None]
    if not idx:
        return math.nan, math.nan
    i = j = idx[0]
    while j + 1 < len(pts) and (pts[j + 1].stable or pts[j + 1].bifurcation is not None):
        j += 1
        if pts[j].bifurcation is not None:
            break
    if i > 0 and pts[i - 1].bifurcation is not None:
        i -= 1
    return pts[i].parameter, pts[j].parameter


def _or_nan(fn, model):
    """A Melnikov threshold, NaN for a car without saddles (λ ≥ 0: no heteroclinic cycle)."""
    try:
        return float(fn(model))
    except InputError:
        return math.nan


@lru_cache(maxsize=2)
def section4(full: bool = False, with_basins: bool = True) -> tuple:
    """(Section4Case, ...) for each of ``CASES``.

    ``with_basins``: read the erosion and fractal onsets from ``qcar.studies.compare.sweeps(full)`` (a
    basin computation, cached within a process; the reproduction report has it already).
    """
    sweeps = {}
    if with_basins:
        from qcar.studies.compare import sweeps as basin_sweeps

        for _, s in basin_sweeps(full):
            sweeps[(s.b1, s.b2, s.tau)] = s
    out = []
    for label, b1, b2, tau in CASES:
        model = Model(**car(), b1=b1, b2=b2, tau=tau, Omega=SECTION4_OMEGA, F0=0.0,
                      feedback_sign=FIGURE_FEEDBACK_SIGN)
        sym = continue_orbit(solve_orbit(model), "F0", 0.0, F0_MAX, points=density(full))
        events = _events(sym, "symmetric")
        asym = None
        sb = next((bp for bp in sym.bifurcations if bp.bifurcation == "symmetry-breaking"), None)
        if sb is not None:
            try:
                br = switch_branch(sb, "F0", 0.0, F0_MAX, points=density(full), stop=("period-doubling",))
                br.points.insert(0, sb)
                asym = _response(br, model)
                events += [e for e in _events(br, "asymmetric") if e.label != "symmetry-breaking"]
            except ConvergenceFailure:
                asym = None
        s = sweeps.get((b1, b2, tau))
        lo, hi = _stable_interval(sym)
        out.append(Section4Case(
            label=label, model=model, symmetric=_response(sym, model), asymmetric=asym,
            events=sorted(events, key=lambda e: e.F0), stable_from=lo, stable_to=hi,
            F0c=_or_nan(melnikov.critical_forcing, model),
            F0c_printed=_or_nan(melnikov.critical_forcing_printed, model),
            saddle=model.saddle_distance if model.has_saddles else math.nan,
            erosion_onset=None if s is None else float(s.erosion_onset),
            fractal_onset=None if s is None else float(s.fractal_onset),
            sweep_step=None if s is None else float(s.F0[1] - s.F0[0]), F0_max=F0_MAX))
    return tuple(out)
