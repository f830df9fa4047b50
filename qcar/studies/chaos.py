"""Past the boundaries: the Hopf criticality of Section 3's chart checked by simulation, and Section 4's chaos claim.

Hopf (:func:`hopf_validation`): the cubic coefficient c of the normal form
(``qcar.hopf``) against the DDE itself (``qcar.dde``), at three points chosen
here (the paper has no Hopf analysis):

* the car without feedback, a Rayleigh oscillator whose Hopf point is α = 0
  (``qcar.hopf.no_feedback_cycle``); the paper's α ≈ −0.0403 is past it, so its
  unforced car is not at rest but on a self-excited cycle of amplitude
  √(−4α/(3β)) (a car with positive damping α, β > 0 has none: the check says so);
* a supercritical point of the τ = 0.4 chart (ω = 1, printed sign): a little
  past the curve the DDE settles on a cycle whose amplitude is √(−μ/c);
* a subcritical point of the τ = 1.2 chart (ω = 0.3, near the corner where the
  Hopf curve meets the static line): just before the curve the unstable cycle
  √(−μ/c) is the threshold between decay and escape, and just past it nothing
  small is left (the motion escapes over the saddles).

The last two points are the paper's car's; for another car (``qcar.studies.using``) the point at the same
(τ, ω) may have the other criticality, or lie where the origin is already unstable: the check then says why it
does not apply instead of running.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from qcar import hopf
from qcar.model import Model, call
from qcar.studies import car

SUPERCRITICAL = (0.4, 1.0)
"""(τ, ω) of the supercritical check (printed sign +1, Section 3's chart)."""

SUBCRITICAL = (1.2, 0.3)
"""(τ, ω) of the subcritical check."""

SUPER_DISTANCES = (0.04, 0.02, 0.01, 0.005, 0.0025)
"""Distances past the curve (along the gradient of Re μ in the gain plane) of the supercritical check."""

SUB_DISTANCES = (0.004, 0.002, 0.001)
"""Distances before the curve of the subcritical check (where the unstable cycle exists)."""

RAYLEIGH_ALPHAS = (-0.004, -0.01, None)
"""α of the no-feedback (Rayleigh) check; None is the paper's car."""


@dataclass(frozen=True)
class HopfValidation:
    """The normal form against simulation (see the module docstring), for the car of ``qcar.studies.car``.

    Attributes
    ----------
    rayleigh : tuple of (alpha, predicted, simulated, reason)
        One row per ``RAYLEIGH_ALPHAS`` (the car's own α last): the normal form's cycle without feedback and the
        amplitude the DDE settles to; where the car does not settle on a self-excited cycle, ``simulated`` is nan
        and ``reason`` says why in one clause ("" where it does).
    supercritical : dict
        ``tau``, ``omega``, ``b1``, ``b2``, ``c``, ``criticality``, ``reason`` and ``rows``: (distance, predicted,
        simulated) amplitudes. ``reason`` is "" where the check applies; else it says why not and ``rows`` is empty.
    subcritical : dict
        The same keys, ``rows``: (distance, predicted, lowest escaping start, highest decaying start) for starts on
        the predicted cycle's shape, and ``past``: (distance, start, escape time, nan if it did not escape) for a
        small start just past the curve (None where the check does not apply).
    feedback_stable : bool
        Whether the origin is stable with the gains and delay of ``qcar.studies.compare.CASES``' feedback case
        (Fig. 10's gains, the sign of the basin figures).
    """

    rayleigh: tuple
    supercritical: dict
    subcritical: dict
    feedback_stable: bool = True

    @property
    def supercritical_ratio(self) -> float:
        """Simulated over predicted amplitude at the supercritical check's nearest distance; nan where the check
        does not apply."""
        if not self.supercritical["rows"]:
            return math.nan
        _, r, a = self.supercritical["rows"][-1]
        return a / r


def _unit_gradient(m: Model, omega: float) -> np.ndarray:
    """The unit direction in (b1, b2) along which Re μ grows fastest at the Hopf point."""
    from generated import hopf as gen

    re1, _, re2, _, _, _ = call(gen.crossing_speed, m, omega=omega)
    g = np.array([re1, re2])
    return g / np.linalg.norm(g)


def _threshold(m: Model, omega: float, r: float, t_end: float):
    """Bracket of the start amplitude that separates decay from escape, starts on a cycle of frequency ω."""
    from qcar import dde

    a = r * np.linspace(0.8, 1.2, 41)
    sol = dde.solve(m, a, 0 * a, t_end, history=lambda t: (a * np.cos(omega * t), -a * omega * np.sin(omega * t)),
                    escape_radius=5.0)
    esc = sol.escaped
    first = int(np.argmax(esc)) if esc.any() else a.size
    decays = a[:first]
    return (float(a[first]) if first < a.size else math.nan), (float(decays[-1]) if decays.size else math.nan)


def no_cycle_reason(m: Model, r: float, c: float) -> str:
    """"" where the car without feedback settles on a self-excited cycle (r > 0, c < 0); else why not, one clause."""
    a, b = m.alpha, m.beta
    if r > 0 and c < 0:
        return ""
    if c == 0:
        return "β = 0: without cubic damping the cubic normal form does not decide"
    if a == 0:
        return "α = 0 is the Hopf point itself: no cycle of finite amplitude at this order"
    if a > 0 and c < 0:
        return (f"α = {a:.4g} > 0 and β = {b:.4g} > 0: the damping is positive at every amplitude, so the origin is "
                "stable and no cycle is born")
    if a > 0:
        return (f"α = {a:.4g} > 0 and β = {b:.4g} < 0: the origin is stable and the cycle of amplitude "
                f"{r:.4g} is unstable (the threshold between decay and growth, not a motion the car settles on)")
    return (f"α = {a:.4g} < 0 and β = {b:.4g} < 0: the origin is unstable and no small cycle is born (the motion "
            "grows beyond the cubic theory)")


def _rayleigh(m: Model, t_end: float) -> tuple:
    """(α, predicted, simulated, reason) of the car without feedback (see :class:`HopfValidation`)."""
    r, c = hopf.no_feedback_cycle(m)
    reason = no_cycle_reason(m, r, c)
    if reason:
        return m.alpha, r, math.nan, reason
    amp, esc = hopf.simulated_amplitude(m, [0.5 * r], t_end, 50.0)
    if esc[0]:
        return m.alpha, r, math.nan, "the DDE escapes over the saddles before settling (the cycle lies beyond them)"
    return m.alpha, r, float(amp[0]), ""


def _hopf_point(tau: float, omega: float, kind: str, distance: float):
    """The check's Hopf point for the car: (model on the curve, unit gradient, dict of :class:`HopfValidation`).

    The check applies where the point has the criticality ``kind`` and the origin is stable on the near side
    (``distance`` before the curve), i.e. where the origin itself loses stability; else ``reason`` says why not.
    """
    from qcar import stability

    m = hopf.hopf_gains(Model(**car(), tau=tau), omega)
    c, _, scale = hopf.cubic_coefficient(m, omega)
    c = float(c)
    crit = str(hopf.criticality([c], [scale])[0])
    n = _unit_gradient(m, omega)
    out = {"tau": tau, "omega": omega, "b1": m.b1, "b2": m.b2, "c": c, "criticality": crit, "rows": (),
           "reason": ""}
    where = f"the Hopf point of this car at τ = {tau:g}, ω = {omega:g} (b1 = {m.b1:.4g}, b2 = {m.b2:.4g})"
    if crit != kind:
        out["reason"] = f"{where} is {crit} (c = {c:+.4g}), not {kind}"
    elif not np.all(np.isfinite(n)):
        out["reason"] = f"at {where} the roots do not cross the imaginary axis transversally"
    else:
        near = int(stability.unstable_root_count(m, m.b1 - distance * n[0], m.b2 - distance * n[1]))
        if near:
            out["reason"] = (f"next to {where} the origin already has {near} unstable roots on the near side: it "
                             "does not lose its stability there")
    return m, n, out


@lru_cache(maxsize=2)
def hopf_validation(full: bool = False) -> HopfValidation:
    """Run the three checks (a few seconds; ``full`` integrates twice as long); each says when it does not apply."""
    from qcar import dde, stability
    from qcar.conventions import FIGURE_FEEDBACK_SIGN
    from qcar.studies.compare import CASES

    t_end = 6000.0 if full else 3000.0
    ray = tuple(_rayleigh(Model(**car()) if a is None else Model(**{**car(), "alpha": a}), t_end)
                for a in RAYLEIGH_ALPHAS)

    tau, om = SUPERCRITICAL
    m, n, sup = _hopf_point(tau, om, "supercritical", max(SUPER_DISTANCES))
    if not sup["reason"]:
        rows = []
        for d in SUPER_DISTANCES:
            r, _ = hopf.born_cycle(m, om, d * n[0], d * n[1])
            amp, _ = hopf.simulated_amplitude(m.replace(b1=m.b1 + d * n[0], b2=m.b2 + d * n[1]), [0.5 * r], t_end,
                                              50.0)
            rows.append((d, r, float(amp[0])))
        sup["rows"] = tuple(rows)

    tau, om = SUBCRITICAL
    m, n, sub = _hopf_point(tau, om, "subcritical", max(SUB_DISTANCES))
    sub["past"] = None
    if not sub["reason"]:
        rows = []
        for d in SUB_DISTANCES:
            r, _ = hopf.born_cycle(m, om, -d * n[0], -d * n[1])
            mm = m.replace(b1=m.b1 - d * n[0], b2=m.b2 - d * n[1])
            esc_lo, dec_hi = _threshold(mm, om, r, 2 * t_end)
            rows.append((d, r, esc_lo, dec_hi))
        d = SUB_DISTANCES[1]
        past = m.replace(b1=m.b1 + d * n[0], b2=m.b2 + d * n[1])
        sol = dde.solve(past, 0.01, 0.0, 2 * t_end, escape_radius=5.0)
        sub["rows"], sub["past"] = tuple(rows), (d, 0.01, float(sol.escape_time[0]))

    _, b1, b2, tau = CASES[1]
    fb = Model(**car(), b1=b1, b2=b2, tau=tau, feedback_sign=FIGURE_FEEDBACK_SIGN)
    return HopfValidation(rayleigh=ray, supercritical=sup, subcritical=sub,
                          feedback_stable=bool(stability.rightmost_roots(fb).spectral_abscissa < 0))


def criticality_summary(charts) -> dict:
    """Over the Hopf charts of :func:`fig3_criticality`: how many labelled points are ``supercritical`` and
    ``subcritical``, their ``total``, and ``located``: [(τ, (b1, b2))] of the degenerate (Bautin) points found."""
    counts = {c: sum(ch.counts()[c] for ch in charts) for c in ("supercritical", "subcritical")}
    located = [(ch.model.tau, p) for ch in charts for cv in ch.curves for p in cv.points[cv.located]]
    return {**counts, "total": sum(counts.values()), "located": located}


@lru_cache(maxsize=2)
def fig3_criticality(full: bool = False) -> tuple:
    """(HopfChart, ...): the Hopf curves of the charts of Fig. 3 (``qcar.studies.stability``), labelled by
    criticality (``qcar.hopf.hopf_points``), for the car; shared by ``fig3_hopf.png`` and the report."""
    from qcar.studies import stability as charts

    return tuple(hopf.hopf_points(charts.paper_model(t), charts.BOX_B1, charts.BOX_B2) for t in charts.FIGURE_DELAYS)


# --------------------------------------------------------------------------------------------
# Section 4: is the Melnikov region chaotic?

LOG2 = math.log(2.0)

BASIN_GONE = 0.01
"""A safe fraction below this (1 % of the window's initial states) counts as a safe basin already gone: a
fractal onset there marks no fractal boundary before it."""

LYAPUNOV_ZERO = 2e-3
"""An exponent within this of 0 (its interval widened by it) is neutral: the runs here measure an exponent to
about 1e-3 (5e-5 against the exact answers at t = 4000, benchmarks/results/bench_lyapunov.md; the self-excited
cycle of the unforced car, whose exponent is 0, gives |λ| < 1e-4 at t = 1000)."""

QUICK = {"grid": 80, "starts": 16, "t_end": 1000.0, "transient": 300.0, "fine_step": 0.0025, "fine_starts": 8,
         "doublings": 2, "density": 12}
FULL = {"grid": 200, "starts": 48, "t_end": 3000.0, "transient": 500.0, "fine_step": 0.001, "fine_starts": 12,
        "doublings": 3, "density": 15}
"""Resolutions: basin grid (three outcomes), safe starts whose exponent is measured at each F0, run length and
transient of the exponent, the F0 step of the fine scan where the bounded motions die, and its starts per side
(a square of starts over the basin window); the levels of period doubling followed along F0 by continuation and
its density (the route to the chaos, :class:`RouteToChaos`)."""

FEIGENBAUM = 4.669201609
"""Feigenbaum's δ, the limit of a period-doubling cascade's interval ratios (for the accumulation estimate)."""


@dataclass(frozen=True)
class RouteToChaos:
    """The period-doubling cascade along F0 of one car, from continuation (``qcar.orbits.force_response`` with
    ``doublings``): the doubling forces of every chain, their interval ratios, and the accumulation point each
    chain's last interval predicts with Feigenbaum's δ, p∞ ≈ p_k + (p_k − p_{k−1})/(δ − 1)."""

    cascades: tuple          # tuple of tuples of F0
    ratios: tuple
    levels: int

    @property
    def accumulation(self) -> float:
        """The lowest chain's predicted accumulation point; nan without two doublings in a chain."""
        ends = [c[-1] + (c[-1] - c[-2]) / (FEIGENBAUM - 1.0) for c in self.cascades if len(c) >= 2]
        return min(ends) if ends else math.nan

    @property
    def first(self) -> float:
        """The lowest F0 of a period doubling; nan if none."""
        return min((c[0] for c in self.cascades), default=math.nan)


def route_to_chaos(model: Model, hi: float, res: dict) -> RouteToChaos:
    """The cascade of ``model`` for F0 in [0, hi] (Ω and the gains as the model's), at the resolution ``res``."""
    from qcar.orbits import force_response

    r = force_response(model, "primary", 0.0, hi, density=res["density"], simulate=0, seeds=0,
                       doublings=res["doublings"])
    return RouteToChaos(cascades=tuple(tuple(c) for c in r.cascades), ratios=tuple(tuple(x) for x in r.doubling_ratios),
                        levels=res["doublings"])


@dataclass(frozen=True)
class ChaosRow:
    """One F0 of one case: the basin (three outcomes) and the exponents of the bounded motions.

    ``lyapunov`` holds the exponents of the starts that stayed bounded over the long run (escaped ones are
    dropped and counted in ``late_escapes``), ``ci`` their 95 % intervals; ``chaotic`` counts the bounded
    motions whose interval lies above ``LYAPUNOV_ZERO``, ``neutral`` those whose interval, widened by it,
    contains 0.
    """

    F0: float
    safe_fraction: float
    S_b: float
    S_bb: float
    log2_exceeded: bool
    entropy_exponent: float
    entropy_exponent_ci: tuple
    outcomes: int
    starts: int
    late_escapes: int
    lyapunov: tuple
    ci: tuple
    chaotic: int
    neutral: int

    @property
    def bounded(self) -> int:
        return len(self.lyapunov)

    @property
    def lyapunov_max(self) -> float:
        return max(self.lyapunov) if self.lyapunov else math.nan

    @property
    def largest(self):
        """(exponent, lower, upper 95 % bound) of the bounded motion with the largest exponent (the first such if
        several tie); None if no motion stayed bounded."""
        if not self.lyapunov:
            return None
        i = max(range(len(self.lyapunov)), key=lambda j: self.lyapunov[j])
        return self.lyapunov[i], self.ci[i][0], self.ci[i][1]

    def motion(self) -> str:
        """What the bounded motions are: none, periodic (every exponent below 0), neutral (≈ 0: a torus or a
        bifurcation), chaotic (some exponent above 0 beyond its interval)."""
        if not self.lyapunov:
            return "none bounded"
        if self.chaotic:
            return "chaotic"
        return "neutral (≈ 0)" if self.neutral else "periodic"


@dataclass(frozen=True)
class ChaosCase:
    """The three tests of Section 4's claim for one car, over F0 at Ω = 0.8."""

    label: str
    model: Model
    sweep: object            # qcar.compare.MelnikovBasinSweep (shared with the compare section)
    rows: tuple              # ChaosRow over the sweep's F0
    fine: tuple              # ChaosRow of the fine scan (basin fields nan) where the bounded motions die
    resolution: dict
    route: RouteToChaos | None = None

    @property
    def cascade_before_chaos(self) -> bool:
        """Whether the period-doubling cascade's accumulation lies at or below the lowest chaotic F0 (within the
        fine scan's step): the chaos is the end of the cascade. False without a cascade or a chaotic window."""
        lo, _ = self.chaotic_window()
        acc = self.route.accumulation if self.route is not None else math.nan
        return bool(math.isfinite(lo) and math.isfinite(acc) and acc <= lo + self.resolution["fine_step"])

    def first(self, what: str) -> float:
        """The first F0 (coarse and fine rows together) whose bounded motions are ``what``-like; nan if none.

        ``what``: "chaotic", "log2" (S_bb > log 2), "entropy_fractal" (the exponent of S_b below 1 beyond its
        interval), "none" (no motion stays bounded)."""
        rows = sorted(self.rows + self.fine, key=lambda r: r.F0)
        for r in rows:
            if what == "chaotic" and r.chaotic:
                return r.F0
            if what == "log2" and r.log2_exceeded:
                return r.F0
            if what == "entropy_fractal" and np.isfinite(r.entropy_exponent_ci[1]) and r.entropy_exponent_ci[1] < 1:
                return r.F0
            if what == "none" and r.starts and not r.lyapunov:
                return r.F0
        return math.nan

    def chaotic_window(self) -> tuple:
        """(lowest, highest) F0 with a chaotic bounded motion; (nan, nan) if none."""
        f = [r.F0 for r in self.rows + self.fine if r.chaotic]
        return (min(f), max(f)) if f else (math.nan, math.nan)

    def relative(self, F0: float) -> float:
        """F0 in units of the case's Melnikov threshold: F0/F0c."""
        return F0 / self.sweep.F0c

    def in_chaotic_window(self, F0: float) -> bool:
        """Whether F0 lies in :meth:`chaotic_window` (ends included); False when there is none."""
        lo, hi = self.chaotic_window()
        return bool(math.isfinite(lo) and lo <= F0 <= hi)

    @property
    def chaos_outside_window(self) -> bool:
        """Whether a row (coarse or fine) outside :meth:`chaotic_window` has a chaotic bounded motion.

        By construction of the window no row does; this is the statement the report makes, checked."""
        return any(r.motion() == "chaotic" for r in self.rows + self.fine if not self.in_chaotic_window(r.F0))

    @property
    def fractal_after_basin_gone(self) -> bool:
        """Whether the sweep's fractal onset (2 − α) comes where the safe fraction is already below
        ``BASIN_GONE`` (no fractal boundary before the basin is gone); False without a fractal onset."""
        s = self.sweep
        if not math.isfinite(s.fractal_onset):
            return False
        k = int(np.flatnonzero(s.F0 == s.fractal_onset)[0])
        return bool(s.safe_fraction[k] < BASIN_GONE)


def chaos_confined(cases) -> bool:
    """Whether, in every case, the chaotic bounded motions lie only in its chaotic window (see
    :attr:`ChaosCase.chaos_outside_window`)."""
    return not any(c.chaos_outside_window for c in cases)


def _spread(mask: np.ndarray, k: int) -> np.ndarray:
    """Up to k flat indices of true cells of ``mask``, evenly spaced in raster order (deterministic)."""
    idx = np.flatnonzero(mask.ravel())
    if idx.size <= k:
        return idx
    return idx[np.linspace(0, idx.size - 1, k).round().astype(int)]


def _exponents(model: Model, y1, y2, res: dict):
    from qcar import lyapunov

    if len(y1) == 0:
        return (), (), 0, 0, 0
    out = lyapunov.largest_lyapunov(model, y1, y2, res["t_end"], transient=res["transient"])
    ok = ~out.escaped
    lam = tuple(float(v) for v in out.exponent[ok])
    ci = tuple((float(a), float(b)) for a, b in out.ci[ok])
    chaotic = sum(1 for a, _ in ci if a > LYAPUNOV_ZERO)
    neutral = sum(1 for a, b in ci if a - LYAPUNOV_ZERO <= 0 <= b + LYAPUNOV_ZERO)
    return lam, ci, int(np.count_nonzero(out.escaped)), chaotic, neutral


def _row(model: Model, res: dict) -> ChaosRow:
    from qcar import basins

    labels, basin = basins.escape_outcomes(model, grid=res["grid"])
    ent = basins.basin_entropy(labels)
    ex = basins.basin_entropy_scaling(labels)["exponent"]
    pick = _spread(basin.safe, res["starts"])
    y1 = basin.y1[pick % basin.grid]
    y2 = basin.y2[pick // basin.grid]
    lam, ci, late, chaotic, neutral = _exponents(model, y1, y2, res)
    return ChaosRow(F0=model.F0, safe_fraction=float(basin.safe.mean()), S_b=ent["S_b"], S_bb=ent["S_bb"],
                    log2_exceeded=ent["log2_exceeded"], entropy_exponent=float(ex["value"]),
                    entropy_exponent_ci=tuple(ex["ci"]), outcomes=ent["outcomes"], starts=len(pick),
                    late_escapes=late, lyapunov=lam, ci=ci, chaotic=chaotic, neutral=neutral)


def _fine_row(model: Model, res: dict) -> ChaosRow:
    from qcar.conventions import DEFAULT_WINDOW

    k = res["fine_starts"]
    a, b, c, d = DEFAULT_WINDOW
    Y1, Y2 = np.meshgrid(np.linspace(a, b, k), np.linspace(c, d, k))
    lam, ci, late, chaotic, neutral = _exponents(model, Y1.ravel(), Y2.ravel(), res)
    nan = math.nan
    return ChaosRow(F0=model.F0, safe_fraction=nan, S_b=nan, S_bb=nan, log2_exceeded=False, entropy_exponent=nan,
                    entropy_exponent_ci=(nan, nan), outcomes=0, starts=k * k, late_escapes=late, lyapunov=lam,
                    ci=ci, chaotic=chaotic, neutral=neutral)


@lru_cache(maxsize=2)
def section4(full: bool = False) -> tuple:
    """(ChaosCase, ...) for the two cars of ``qcar.studies.compare.CASES`` over its F0 sweep.

    Three tests of the same F0 axis: the Melnikov threshold and the erosion and fractal onsets of the safe
    basin (``qcar.studies.compare.sweeps``, shared with the compare section); the basin entropy of the basin
    with the escapes told apart by side (three outcomes); the largest Lyapunov exponent of the motions that stay
    bounded, at every F0 of the sweep and on a fine scan between the last F0 with a bounded motion and the next.
    """
    from qcar.studies import compare

    res = FULL if full else QUICK
    out = []
    for (label, sweep), (_, b1, b2, tau) in zip(compare.sweeps(full), compare.CASES):
        base = Model(**car(), b1=b1, b2=b2, tau=tau, Omega=sweep.Omega, feedback_sign=sweep.feedback_sign)
        rows = tuple(_row(base.replace(F0=float(f)), res) for f in sweep.F0)
        alive = [r.F0 for r in rows if r.lyapunov]
        fine = ()
        if alive and alive[-1] < sweep.F0[-1]:
            lo = alive[-1]
            hi = float(sweep.F0[np.searchsorted(sweep.F0, lo) + 1])
            grid = np.round(np.arange(lo + res["fine_step"], hi - 0.5 * res["fine_step"], res["fine_step"]), 6)
            fine = tuple(_fine_row(base.replace(F0=float(f)), res) for f in grid)
        case = ChaosCase(label=label, model=base, sweep=sweep, rows=rows, fine=fine, resolution=dict(res))
        # the cascade is followed up to where nothing stays bounded (past it every orbit is beyond the hilltops)
        top = case.first("none")
        hi = float(top) if math.isfinite(top) else float(sweep.F0[-1])
        out.append(dataclasses.replace(case, route=route_to_chaos(base, hi, res)))
    return tuple(out)
