"""A declared model studied: every analysis that takes one, its verdicts, and why the others do not apply.

``study(model)`` runs, for a :class:`qcar.model.DeclaredModel`:

* linear stability of y = 0 at its delay and gains: the rightmost roots of its own characteristic
  equation (``qcar.stability.rightmost_roots``), stable or not, and the margin −max Re μ;
* the superharmonic and subharmonic resonances by first-order averaging over the two-frequency motion
  (smooth terms; for a non-smooth one, why not) over ``HARD_SIGMA_RANGE`` at its F0, or at ``order=2`` by
  second-order multiple scales (``qcar.resonance2.hard_steady_states``, F0 at ε⁰ and the rest at the model's
  ordering, each kind's in ``hard_orderings``);
* the primary resonance by first-order averaging (``qcar.resonance.frequency_response``) over
  ``SIGMA_RANGE`` at its F0, and the settled simulation (``qcar.dde``) from rest at ``CHECK_SIGMAS``:
  the simulated amplitude beside the nearest stable averaged one, and whether they agree within
  ``AGREEMENT`` (first-order theory is out of its range where they do not);
* the safe basin at its forcing, when an escape radius is given (a declared model has no saddle rule);
* Section 3's chart of its linearisation in (b1, b2) at its delay, and the criticality of the cycles born on
  its Hopf curves without forcing (``qcar.stability.stability_chart``, ``qcar.hopf.hopf_points``);
* Section 4's Melnikov threshold along the saddle connections of its conservative part, or why there is
  none (``qcar.melnikov.declared_threshold``);
* the largest Lyapunov exponent of the motion from ``LYAPUNOV_START`` at its forcing (``qcar.lyapunov``), and
  whether it is chaotic (the exponent's 95 % interval above 0), regular (below 0) or undecided;
* the analyses that take the paper's model only so far, each with its reason.

Every number comes from the solvers; this module chooses the cases and states the verdicts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qcar import basins, dde, hopf, lyapunov, melnikov, resonance, stability
from qcar.errors import InputError
from qcar.model import as_model

SIGMA_RANGE = (-0.3, 0.3, 121)
"""Detunings of the primary resonance curve (Ω = 1 + σ): low, high, count."""

CHECK_SIGMAS = (-0.05, 0.0, 0.05)
"""Detunings at which the averaged response is checked against a simulation (first-order averaging replaces
1 − Ω² by −2σ, an error of σ/2 relative: 2.5 % at |σ| = 0.05)."""

CHECK_PERIODS = 200
"""Forcing periods simulated from rest before the amplitude is read (over the last two)."""

AGREEMENT = 0.05
"""Relative difference between the simulated and the averaged amplitude called agreement."""

NOT_YET = {}
"""The analyses that take the paper's model only so far, each with its reason."""


HARD_SIGMA_RANGE = (-0.5, 0.5, 101)
"""Detunings of the superharmonic (3Ω = 1 + σ) and subharmonic (Ω = 3 + σ) curves: low, high, count."""

CHART_GRID = 41
"""Points per axis of the stability chart's unstable-root counts (the boundary curves themselves are exact)."""

LYAPUNOV_START = (0.1, 0.0)
"""Initial state (constant history) of the trajectory whose largest Lyapunov exponent is measured."""

LYAPUNOV_T_END = 500.0
"""Its run length (the first fifth discarded as transient)."""


@dataclass
class DeclaredStudy:
    """Results for one declared model (see the module docstring); ``to_json`` is ``qcar report --model``'s."""

    model: object
    roots: object
    response: object = None
    checks: list = field(default_factory=list)
    basin: object = None
    basin_reason: str = ""
    response_reason: str = ""
    hard: dict = field(default_factory=dict)          # {"superharmonic": FrequencyResponse, ...}
    hard_reasons: dict = field(default_factory=dict)  # {"superharmonic": why not, ...}
    chart: object = None
    hopf: object = None
    melnikov: object = None
    melnikov_reason: str = ""
    lyapunov: object = None
    not_applicable: dict = field(default_factory=lambda: dict(NOT_YET))
    order: int = 1                                    # of the resonances (qcar report --order)
    ordering: dict = field(default_factory=dict)      # {coefficient: power of ε} the primary's assumed
    hard_orderings: dict = field(default_factory=dict)  # {"superharmonic": {coefficient: power of ε}, ...} at order 2

    @property
    def method(self) -> str:
        """How the primary resonance was computed: "first-order averaging" or "second-order multiple scales"."""
        return "first-order averaging" if self.order == 1 else "second-order multiple scales"

    @property
    def hopf_counts(self) -> dict:
        """Hopf points of each criticality on the chart's curves (supercritical, subcritical, degenerate)."""
        return {} if self.hopf is None else self.hopf.counts()

    @property
    def hopf_shares(self) -> dict:
        """The fraction of the Hopf curves' points of each criticality (empty without Hopf curves)."""
        total = sum(self.hopf_counts.values())
        return {k: n / total for k, n in self.hopf_counts.items() if n} if total else {}

    @property
    def safe_fraction(self) -> float | None:
        """The fraction of the basin's window that stays within the escape radius (None without a basin)."""
        return None if self.basin is None else float(np.mean(self.basin.safe))

    @property
    def motion(self) -> str:
        """The verdict of the Lyapunov exponent: "escaped", "chaotic" (its 95 % interval above 0), "regular"
        (below 0: the motion settles on a periodic response or the equilibrium) or "undecided"."""
        r = self.lyapunov
        if r is None:
            return "not measured"
        if bool(r.escaped[0]):
            return "escaped"
        lo, hi = (float(v) for v in r.ci[0])
        return "chaotic" if lo > 0 else "regular" if hi < 0 else "undecided"

    @property
    def stable(self) -> bool:
        return bool(self.roots.spectral_abscissa < 0)

    @property
    def margin(self) -> float:
        """−max Re μ: how fast the slowest small motion decays (negative: grows)."""
        return -float(self.roots.spectral_abscissa)

    @property
    def averaging_agrees(self) -> bool | None:
        """Whether every simulated check agrees with averaging within ``AGREEMENT`` (None: no check ran)."""
        if not self.checks:
            return None
        return all(c["agrees"] for c in self.checks)

    def warnings(self) -> list[str]:
        out = []
        if self.averaging_agrees is False:
            bad = [c for c in self.checks if not c["agrees"]]
            out.append(f"{self.method} and the simulation differ by more than {AGREEMENT:.0%} at "
                       + ", ".join(f"σ = {c['sigma']:g}" for c in bad) + ": trust the simulation there")
        if not self.stable:
            out.append("y = 0 is linearly unstable at these gains and delay: small motions grow")
        if self.hopf_counts.get("subcritical"):
            out.append(f"{self.hopf_counts['subcritical']} point(s) of the Hopf curves are subcritical: there the "
                       "equilibrium is lost to a finite disturbance before the linear boundary is reached")
        if self.motion == "chaotic":
            out.append("the largest Lyapunov exponent is positive: the motion at this forcing is chaotic")
        return out

    def to_json(self) -> dict:
        m = self.model
        return {
            "model": {"name": m.spec.name, "coefficients": m.as_dict(),
                      "terms": [dict(r) for r in m.spec.tables["TERMS"]]},
            "stability": {"stable": self.stable, "margin": self.margin,
                          "rightmost": [[z.real, z.imag] for z in self.roots.roots]},
            "resonance": (None if self.response is None else
                          {"kind": "primary", "method": self.method, "order": self.order, "ordering": self.ordering,
                           "points": self.response.points(), "checks": self.checks,
                           "averaging_agrees": self.averaging_agrees}),
            "resonance_reason": self.response_reason,
            "hard_resonances": {k: {"points": fr.points(),
                                    **({"order": 2, "ordering": self.hard_orderings[k]} if self.order == 2 else {})}
                                for k, fr in self.hard.items()},
            "hard_resonance_reasons": dict(self.hard_reasons),
            "basin": None if self.basin is None else {"safe_fraction": self.safe_fraction,
                                                      "escape": self.basin.escape, "window": list(self.basin.window)},
            "basin_reason": self.basin_reason,
            "chart": None if self.chart is None else {"tau": self.chart.tau, "b1_range": list(self.chart.b1_range),
                                                      "b2_range": list(self.chart.b2_range),
                                                      "stable_area": self.chart.stable_area},
            "hopf": None if self.hopf is None else {"counts": self.hopf_counts,
                                                    "normal_form": self.hopf.to_json().get("normal_form")},
            "melnikov": (None if self.melnikov is None else
                         {"F0c": self.melnikov.F0c, "structure": self.melnikov.structure,
                          "horseshoes_possible": bool(abs(m.F0) > self.melnikov.F0c)}),
            "melnikov_reason": self.melnikov_reason,
            "lyapunov": (None if self.lyapunov is None else
                         {"lyapunov_max": float(self.lyapunov.exponent[0]),
                          "ci": [float(v) for v in self.lyapunov.ci[0]], "escaped": bool(self.lyapunov.escaped[0]),
                          "y1": LYAPUNOV_START[0], "y2": LYAPUNOV_START[1], "t_end": LYAPUNOV_T_END,
                          "motion": self.motion}),
            "not_applicable": self.not_applicable,
            "warnings": self.warnings(),
        }


def _simulated_amplitude(model, sigma: float) -> float:
    om = 1.0 + sigma
    T = 2 * math.pi / om
    t_end = CHECK_PERIODS * T
    t = np.linspace(t_end - 2 * T, t_end, 801)
    sol = dde.solve(model.replace(Omega=om), 0.0, 0.0, t_end, sample_times=t, quiet=True)
    if sol.escaped[0]:
        return math.nan
    y = sol.samples[:, 0, 0]
    return float((y.max() - y.min()) / 2)


ANALYTIC_SECONDS = 0.05
"""Cost of each closed-form part of the study (an averaged resonance curve, the Melnikov threshold's quadrature), s:
measured 3 ms for the primary curve's 121 detunings and 0.06 s for the threshold of the paper's model file."""


def costs(model, *, escape=None, grid=32, periods=10.0) -> dict:
    """``{part: (phrase, bytes, minutes)}``: the estimated cost of each part of :func:`study`, before any runs.

    Each part is costed by the rule of ``qcar.limits`` its solver checks itself, at the study's own settings:
    the rightmost roots (``limits.spectral_roots_seconds``), the averaged resonances (``ANALYTIC_SECONDS`` a
    curve) with the simulated checks from rest (``limits.dde_cost``), the safe basin with its refinement
    (``qcar.refine.refined_cost``), the stability chart (``qcar.stability.charts.chart_estimate``) and the
    labels of its Hopf curves (``limits.root_count_minutes``, every sample of the curves counted), the Melnikov
    threshold (``ANALYTIC_SECONDS``) and the Lyapunov exponent (``qcar.lyapunov.cost``).  A part the study skips
    (no forcing, no escape radius) costs nothing.
    """
    from qcar import limits, refine
    from qcar.stability.charts import chart_estimate, chart_sizes

    model = as_model(model, declared=True)
    parts = {"rightmost roots": (f"the rightmost roots at tau = {model.tau:g}", 0.0,
                                 limits.spectral_roots_seconds(model.tau) / 60.0)}
    if model.F0 != 0:
        h, m = dde.grid_step(model.tau)
        t_end = CHECK_PERIODS * 2.0 * math.pi / (1.0 + min(CHECK_SIGMAS))
        runs = [limits.dde_cost(1, t_end, h, m, 801) for _ in CHECK_SIGMAS]
        parts["averaged resonances"] = (f"the averaged resonances and {len(CHECK_SIGMAS)} simulated checks of "
                                        f"{CHECK_PERIODS} forcing periods", max(b for b, _ in runs),
                                        3 * ANALYTIC_SECONDS / 60.0 + sum(mi for _, mi in runs))
    if escape is not None:
        req = basins.basin_request(model, grid=grid, periods=periods, escape=escape)
        parts["safe basin"] = (f"the safe basin ({grid} x {grid} cells over {periods:g} periods)",
                               *refine.refined_cost(req.cells, refine.refinement_steps(model.tau)))
    box = (-3.0, 2.0)
    parts["stability chart"] = chart_estimate(model, box, box, CHART_GRID, 9)
    samples, curve_points = chart_sizes(model, box, box)
    parts["Hopf criticality"] = (f"the Hopf criticality along {curve_points:,.0f} samples of the Hopf curves", 0.0,
                                 limits.root_count_minutes(2 * curve_points, samples, limits.HOPF_COUNT_NS))
    parts["Melnikov threshold"] = ("the Melnikov threshold", 0.0, ANALYTIC_SECONDS / 60.0)
    parts["Lyapunov exponent"] = (f"the Lyapunov exponent to t = {LYAPUNOV_T_END:g}",
                                  *lyapunov.cost(1, LYAPUNOV_T_END, model.tau))
    return parts


def study(model, *, escape=None, grid=32, periods=10.0, progress=False, order=1) -> DeclaredStudy:
    """Every analysis that takes the declared ``model`` (see the module docstring); ``order``: of the primary,
    superharmonic and subharmonic resonances (1, first-order averaging; 2, second-order multiple scales, smooth
    terms only)."""
    from qcar import resonance2

    model = as_model(model, declared=True)
    if not model.declared:
        raise InputError("qcar.studies.declared studies a declared model (qcar.models.load); for Eq. (5) and "
                         "your car use qcar report --vehicle")
    order = resonance2.check_order(order)
    ordering = resonance2.ordering_for("primary", order, model)     # a non-smooth term at order 2: refused here
    res = DeclaredStudy(model=model, roots=stability.rightmost_roots(model, count=6), order=order, ordering=ordering)
    if model.F0 == 0:
        res.response_reason = "no forcing (F0 = 0): give F0 for a resonance curve"
    else:
        lo, hi, n = SIGMA_RANGE
        res.response = resonance.frequency_response("primary", np.linspace(lo, hi, n), model, order=order)
        for s in CHECK_SIGMAS:
            amp = _simulated_amplitude(model, s)
            fr = resonance.frequency_response("primary", [s], model, order=order)
            stable = fr.r[0][fr.stable[0]]
            near = float(stable[np.argmin(np.abs(stable - amp))]) if stable.size and math.isfinite(amp) else math.nan
            agrees = bool(math.isfinite(near) and abs(amp - near) <= AGREEMENT * near)
            res.checks.append({"sigma": s, "simulated": amp, "averaged": near, "agrees": agrees})
    lo, hi, n = HARD_SIGMA_RANGE
    for kind in ("superharmonic", "subharmonic"):
        if model.F0 == 0:
            res.hard_reasons[kind] = "no forcing (F0 = 0): a hard-forced resonance needs F0"
            continue
        try:
            res.hard[kind] = resonance.frequency_response(kind, np.linspace(lo, hi, n), model, order=order)
        except InputError as exc:        # a non-smooth term, or no term that excites it: the sentence says which
            res.hard_reasons[kind] = str(exc)
            continue
        if order == 2:
            res.hard_orderings[kind] = resonance2.ordering_for(kind, 2, model)
    if escape is None:
        res.basin_reason = ("no escape radius given (--escape): a declared model has no saddle rule to set one")
    else:
        res.basin = basins.safe_basin(model, grid=grid, periods=periods, escape=escape, progress=progress)
    res.chart = stability.stability_chart(model, grid=CHART_GRID)
    res.hopf = hopf.hopf_points(model.unforced())
    ok, why = melnikov.declared_applicable(model)
    if ok:
        res.melnikov = melnikov.declared_threshold(model)
    else:
        res.melnikov_reason = why
    res.lyapunov = lyapunov.largest_lyapunov(model, *LYAPUNOV_START, LYAPUNOV_T_END, escape_radius=escape)
    return res
