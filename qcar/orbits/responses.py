"""Frequency and force responses of Eq. (5) by continuation: every branch, its stability, its bifurcations.

A response is the set of periodic orbits of the resonance's period (2π/Ω, or 3·2π/Ω for the
subharmonic) over a range of Ω (:func:`frequency_response`) or of F0 (:func:`force_response`).
Branches are found from seeds and each is continued across the range by
``qcar.orbits.continuation.continue_orbit``:

1. the orbit of small amplitude at one end of the range, from Newton's method started at rest
   (its first step is the linear response), continued to the other end — for the subharmonic,
   this is the 2π/Ω-periodic ("trivial") orbit, whose Ω/3 amplitude is zero;
2. multiple scales (``qcar.resonance.frequency_response``): wherever it predicts more steady
   states than the branches found so far cross, its amplitudes r are tried as starting orbits
   r cos(ω_h t − φ) (plus the forced response F0/(1 − Ω²) sin Ωt of the hard resonances) at eight
   phases φ;
3. simulation (``qcar.dde.solve``): a few runs per range from rest and from free oscillations,
   whose last period, if it repeats, starts Newton's method;
4. with stability, every symmetry-breaking pitchfork of a symmetric branch: the asymmetric orbits
   born there (``switch_branch``; one of the two mirror images).

A seed whose orbit lies on a branch already found is dropped (compared by the harmonic
magnitudes, which a shift by a forcing period — the three copies of a subharmonic — leaves
alone); a new one is continued in both directions, so an isola is found whole.

The critical force (:func:`critical_force`) is the cusp where the two folds of the frequency
response meet, found by continuing a fold in (Ω, F0) (``qcar.orbits.continuation.fold_curve``)
from a frequency response at a force where it has folds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qcar import resonance as theory
from qcar import validation as check
from qcar.conventions import CUSP_RESONANCES, RESONANCE_TABLE, RESONANCES, theory_omega
from qcar.errors import InputError
from qcar.model import Model, as_model
from qcar.orbits.continuation import (Branch, BranchPoint, FoldPoint, continue_orbit, fold_curve, follow_cusp,
                                      switch_branch, switch_period_doubling)
from qcar.orbits.fourier import (MAX_NODES, PERIOD_MULTIPLE, ConvergenceFailure, PeriodicOrbit,
                                 one_blas_thread, solve_orbit)

__all__ = ["Response", "frequency_response", "force_response", "CriticalForce", "critical_force",
           "critical_force_curve",
           "DEFAULT_DENSITY"]

DEFAULT_DENSITY = 40
"""Points per unit of weighted arclength (the range of the parameter is one unit, and so is the largest state)."""

_PHASES = 8
_SIM_PERIODS = 300
_SIM_STEP = 0.05


@dataclass
class Response:
    """Every branch of periodic orbits over a range of one coefficient.

    Attributes
    ----------
    kind : str
        Resonance: which harmonic ``amplitude`` reports (Ω, 3Ω or Ω/3).
    parameter : {"Omega", "F0"}
    lo, hi : float
    model : Model
        The model at the start (the continued coefficient varies along the branches).
    branches : list of Branch
        In the order found; each in continuation order.
    seeds : dict
        How many branches came from each kind of seed ("rest", "multiple scales", "simulation").
    """

    kind: str
    parameter: str
    lo: float
    hi: float
    model: Model
    branches: list = field(default_factory=list)
    seeds: dict = field(default_factory=dict)
    cascades: list = field(default_factory=list)
    tori: list = field(default_factory=list)

    @property
    def doubling_ratios(self) -> list:
        """Per cascade of period doublings followed (``--follow period-doubling``), the ratios of successive
        doubling intervals, (p_k − p_{k−1})/(p_{k+1} − p_k): Feigenbaum's δ ≈ 4.669 in the limit of a cascade."""
        return [cascade_ratios(c) for c in self.cascades]

    @property
    def key(self) -> str:
        return "omega" if self.parameter == "Omega" else self.parameter

    def points(self) -> list[dict]:
        """One dict per point, branch after branch, in continuation order (the JSON of the CLI)."""
        out = []
        for i, br in enumerate(self.branches):
            for bp in br.points:
                out.append(point_record(bp, self.kind, self.key, i))
        return out

    @property
    def residual_max(self) -> float:
        """Largest residual of Eq. (5) between the nodes over every point."""
        return max((bp.orbit.residual for br in self.branches for bp in br.points), default=float("nan"))

    @property
    def bifurcations(self) -> list:
        return [bp for br in self.branches for bp in br.bifurcations]


def period_multiple(orbit: PeriodicOrbit, kind: str) -> int:
    """How many of the resonance's own periods the orbit's period is: 1, or 2, 4, … after period doublings."""
    return max(1, orbit.multiple // PERIOD_MULTIPLE[kind])


def harmonics(orbit: PeriodicOrbit, kind: str) -> list:
    """[the amplitude at the resonant harmonic's frequency / P, at the resonant harmonic's] for an orbit of period
    multiple P (:func:`period_multiple`): for the primary resonance's period-2 orbits, at Ω/2 and at Ω."""
    P = period_multiple(orbit, kind)
    k = orbit.harmonic_index(kind)
    if abs(k - round(k)) > 1e-9:
        return [0.0, 0.0]
    k = int(round(k))
    return [abs(orbit.harmonic(k // P)) if k % P == 0 else 0.0, abs(orbit.harmonic(k))]


def point_record(bp: BranchPoint, kind: str, key: str, branch: int) -> dict:
    """The JSON record of one point; for a period-P orbit (P > 1) ``amplitude`` is that of the resonant harmonic's
    frequency / P (Ω/2 for the primary resonance's period-2 orbits) and ``harmonics`` gives it beside the
    resonant harmonic's own."""
    fl = bp.floquet
    P = period_multiple(bp.orbit, kind)
    h = harmonics(bp.orbit, kind)
    return {key: bp.parameter, "amplitude": h[0] if P > 1 else bp.orbit.amplitude(kind),
            "max_abs_y1": bp.orbit.max_abs_y1(),
            "stable": None if fl is None else bool(fl.stable), "floquet_max_abs": None if fl is None else fl.max_abs,
            "bifurcation": bp.bifurcation, "branch": branch, "multiple": bp.orbit.multiple,
            "period_multiple": P, "harmonics": h, "residual": bp.orbit.residual}


def cascade_ratios(doublings) -> list:
    """(p_k − p_{k−1})/(p_{k+1} − p_k) over successive doubling parameters p_1, p_2, …"""
    d = np.diff(np.asarray(doublings, dtype=float))
    return [float(d[i] / d[i + 1]) for i in range(len(d) - 1) if d[i + 1] != 0]


# ------------------------------------------------------------------ seeds

def _signature(orbit: PeriodicOrbit, p, lo, span, scale):
    c = np.abs(orbit.coefficients())[:, :9] / scale
    return np.concatenate([[(p - lo) / span], c.ravel()])


def _on_branches(orbit, p, branches, lo, span, scale):
    """Whether ``orbit`` (coefficient value p) lies on one of ``branches`` (same period multiple)."""
    x = _signature(orbit, p, lo, span, scale)
    for br in branches:
        pts = br.points
        if not pts or pts[0].orbit.multiple != orbit.multiple:
            continue
        sig = [_signature(bp.orbit, bp.parameter, lo, span, scale) for bp in pts]
        for a, b in zip(sig[:-1], sig[1:]):
            d = b - a
            L2 = float(np.dot(d, d))
            s = float(np.dot(x - a, d)) / L2 if L2 > 0 else 0.0
            if -0.05 <= s <= 1.05:
                dist = float(np.linalg.norm(x - a - min(max(s, 0.0), 1.0) * d))
                if dist <= max(0.25 * np.sqrt(L2), 1e-6):
                    return True
    return False


def _crossings(branches, p, multiple):
    """How many times the branches of this period multiple cross the coefficient value p."""
    n = 0
    for br in branches:
        v = br.values()
        if not br.points or br.points[0].orbit.multiple != multiple or v.size < 2:
            continue
        n += int(np.sum((v[:-1] - p) * (v[1:] - p) <= 0))
    return n


def _ms_guess(model: Model, kind, r, phase):
    Om = model.Omega
    wh = float(theory.resonant_harmonic(kind, Om))
    X = 0.0
    if RESONANCE_TABLE[kind]["forcing"] == "hard" and abs(1 - Om**2) > 0.05:
        X = model.F0 / (1 - Om**2)

    def g(t):
        return np.array([r * np.cos(wh * t - phase) + X * np.sin(Om * t),
                         -r * wh * np.sin(wh * t - phase) + X * Om * np.cos(Om * t)])
    return g


def _ms_roots(kind, model: Model):
    """Nontrivial multiple-scales amplitudes at the model's Ω (empty if the theory refuses it)."""
    sigma = float(theory.detuning(kind, model.Omega))
    for mode in ("tied", "resonant"):
        try:
            fr = theory.frequency_response(kind, [sigma], model, omega=mode)
        except InputError:
            continue
        r = fr.r[0]
        if RESONANCE_TABLE[kind]["trivial_branch"]:     # r = 0 is listed first: not a seed
            r = r[1:]
        return [float(x) for x in r if np.isfinite(x) and x > 0]
    return []


def _newton_seeds(model, kind, guesses, multiple):
    """The orbits Newton's method reaches from the guesses (a 2π/Ω-periodic one dropped when multiple > 1)."""
    out = []
    for g in guesses:
        try:
            orb = solve_orbit(model, g, multiple=multiple)
        except (ConvergenceFailure, InputError):
            continue
        if multiple > 1 and _forcing_periodic(orb):
            continue                      # the 2π/Ω-periodic orbit, not a subharmonic
        out.append(orb)
    return out


def _forcing_periodic(orbit: PeriodicOrbit) -> bool:
    """Whether a multiple-period orbit is in fact 2π/Ω-periodic (only harmonics k·multiple of Ω/multiple)."""
    c = np.abs(orbit.coefficients())
    k = np.rint(np.fft.fftfreq(orbit.nodes) * orbit.nodes).astype(int)
    other = c[:, k % orbit.multiple != 0]
    return float(np.max(other, initial=0.0)) <= 1e-6 * max(1e-12, float(np.max(c)))


def _simulated_seeds(model: Model, kind, multiple, amplitudes):
    """Orbits from long runs of the DDE: rest and free oscillations of the given amplitudes."""
    from qcar import dde

    Om = model.Omega
    wh = float(theory.resonant_harmonic(kind, Om))
    T = multiple * 2 * np.pi / Om
    X = model.F0 / (1 - Om**2) if RESONANCE_TABLE[kind]["forcing"] == "hard" and abs(1 - Om**2) > 0.05 else 0.0
    a = np.asarray(amplitudes, dtype=float)

    def history(t):
        return (a * np.cos(wh * t) + X * np.sin(Om * t), -a * wh * np.sin(wh * t) + X * Om * np.cos(Om * t))

    n = 24 * multiple + 1
    t_end = _SIM_PERIODS * 2 * np.pi / Om
    t_end = np.ceil(t_end / T) * T
    times = np.concatenate([t_end - 2 * T + np.arange(n) * T / n, t_end - T + np.arange(n) * T / n])
    y0 = history(0.0)
    try:
        sol = dde.solve(model, y0[0], y0[1], t_end, step=_SIM_STEP, history=history, sample_times=times,
                        escape_radius=1e3)
    except (InputError, ValueError):
        return []
    out = []
    for j in range(a.size):
        if sol.escaped[j]:
            continue
        s = sol.samples[:, j, :]
        first, last = s[:n].T, s[n:].T
        size = max(1e-12, float(np.max(np.abs(last))))
        if np.max(np.abs(first - last)) <= 1e-3 * size:
            out.append(last)
    return out


# ------------------------------------------------------------------ responses

def _continue_both(orbit, parameter, lo, hi, density, stability, scale, progress, **kw):
    """A branch through ``orbit`` from one end to the other (backward part reversed, then forward)."""
    back = continue_orbit(orbit, parameter, lo, hi, direction=-1, points=density, stability=stability, scale=scale,
                          progress=progress, **kw)
    if back.closed:
        return back
    fwd = continue_orbit(orbit, parameter, lo, hi, direction=1, points=density, stability=stability, scale=scale,
                         progress=progress, **kw)
    pts = back.points[::-1] + fwd.points[1:]
    return Branch(parameter, pts, closed=False, end=f"{back.end} / {fwd.end}")


def _response(model, kind, parameter, lo, hi, *, density, stability, simulate, seed_values, progress, scale=None,
              max_nodes=MAX_NODES, max_points=None, switch=True, road=False, doublings=0, tori=False):
    model = as_model(model, declared=True)
    if kind not in RESONANCES:
        raise InputError(f"resonance must be one of {', '.join(RESONANCES)}, got {kind!r}")
    density = check.integer_at_least("density", density, 4)
    q = PERIOD_MULTIPLE[kind]
    span = hi - lo
    resp = Response(kind, parameter, lo, hi, model)
    counts = {"rest": 0, "multiple scales": 0, "simulation": 0, "symmetry breaking": 0}

    road_amplitude = model.F0 / model.Omega**2 if road else None

    def at(p):
        if road:
            return model.replace(Omega=float(p), F0=road_amplitude * float(p) ** 2)
        return model.replace(**{parameter: float(p)})

    if scale is None:
        scale = 0.05
        for p in seed_values:
            for r in _ms_roots(kind, at(p)):
                scale = max(scale, r)
    with one_blas_thread():
        # 1. from rest at the low end (the 2π/Ω-periodic orbit, also for the subharmonic)
        for p0 in (lo, hi):
            try:
                start = solve_orbit(at(p0), multiple=1)
            except ConvergenceFailure:
                continue
            br = continue_orbit(start, parameter, lo, hi, direction=1 if p0 == lo else -1, points=density,
                                stability=stability, scale=scale, progress=progress, max_nodes=max_nodes,
                                max_points=max_points, road=road)
            if p0 == hi:
                br.points.reverse()
            resp.branches.append(br)
            counts["rest"] += 1
            break

        def try_seeds(p, guesses, label, multiple):
            for orb in _newton_seeds(at(p), kind, guesses, multiple):
                if _on_branches(orb, p, resp.branches, lo, span, scale):
                    continue
                resp.branches.append(_continue_both(orb, parameter, lo, hi, density, stability, scale, progress,
                                                    max_nodes=max_nodes, max_points=max_points, road=road))
                counts[label] += 1

        # 2. multiple scales, where it predicts more steady states than found
        for p in seed_values:
            roots = _ms_roots(kind, at(p))
            if len(roots) <= _crossings(resp.branches, p, q):
                continue
            guesses = [_ms_guess(at(p), kind, r, ph) for r in roots
                       for ph in 2 * np.pi * np.arange(_PHASES) / _PHASES]
            try_seeds(p, guesses, "multiple scales", q)
        # 3. simulation
        if simulate:
            for p in np.linspace(lo, hi, simulate + 2)[1:-1]:
                guesses = _simulated_seeds(at(p), kind, q, (0.0, 0.5 * scale, 1.5 * scale))
                try_seeds(p, [np.asarray(g) for g in guesses], "simulation", q)
        # 4. the asymmetric orbits born at each symmetry-breaking pitchfork of a symmetric branch
        if stability and switch:
            for br in list(resp.branches):
                if not br.symmetric:
                    continue
                for bp in br.bifurcations:
                    if bp.bifurcation != "symmetry-breaking":
                        continue
                    try:
                        new = switch_branch(bp, parameter, lo, hi, points=density, scale=scale, progress=progress,
                                            max_nodes=max_nodes, max_points=max_points, road=road)
                    except ConvergenceFailure:
                        continue
                    if len(new.points) > 1 and not _on_branches(new.points[1].orbit, new.points[1].parameter,
                                                                resp.branches, lo, span, scale):
                        new.points.insert(0, bp)          # it starts at the pitchfork
                        resp.branches.append(new)
                        counts["symmetry breaking"] += 1
        # 5. the period-2 orbits born at each period doubling, and theirs, ``doublings`` levels deep
        if stability and doublings:
            counts["period doubling"] = 0
            for br in list(resp.branches):
                for bp in br.bifurcations:
                    if bp.bifurcation == "period-doubling":
                        chain = _cascade(resp, bp, parameter, lo, hi, doublings, density, scale, progress, max_nodes,
                                         max_points, road, counts)
                        resp.cascades.append(chain)
        # 6. past each torus point, the response measured by simulation
        if stability and tori:
            for br in list(resp.branches):
                for bp in br.bifurcations:
                    if bp.bifurcation == "torus":
                        resp.tori.append(_past_torus(br, bp, parameter, road))
    resp.seeds = counts
    return resp


def _past_torus(branch, bp, parameter, road) -> dict:
    """The torus point ``bp``: its rotation number, and the response simulated past it (``qcar.orbits.torus``)."""
    from qcar.orbits import torus

    rho = torus.rotation_number(bp.floquet)
    out = {"at": bp.parameter, "rotation_number": rho, "multiplier": [float(torus.critical_pair(bp.floquet).real),
                                                                        float(torus.critical_pair(bp.floquet).imag)],
           "simulated_at": None}
    p = torus.past(branch, bp)
    if p is None:
        return out
    m = bp.orbit.model
    m = m.replace(Omega=p, F0=m.F0 / m.Omega**2 * p**2) if road else m.replace(**{parameter: p})
    y0 = bp.orbit.evaluate([0.0])[:, 0]
    q = torus.measure(m, start=(float(y0[0]) + 1e-3, float(y0[1])))
    out.update({"simulated_at": p, "quasi_periodic": q.quasi_periodic, "escaped": q.escaped,
                "secondary_frequency": q.secondary, "frequency_ratio": q.ratio,
                "nearest_fraction": q.nearest_fraction, "section_distinct_points": q.distinct,
                "section_coverage": q.coverage, "rotation_mismatch": (q.matches_rotation(rho) if not q.escaped
                                                                      else None),
                "section": q.section})
    return out


def _cascade(resp, bp, parameter, lo, hi, levels, density, scale, progress, max_nodes, max_points, road, counts):
    """From the doubling ``bp``: the period-2 branch, from its first doubling the period-4 one, …, ``levels`` deep
    (the deepest stops at its first doubling). Each branch is added to ``resp``; returns the doubling parameters
    met along the chain, in order."""
    chain = [bp.parameter]
    for level in range(levels):
        last = level == levels - 1
        try:
            new = switch_period_doubling(bp, parameter, lo, hi, points=density, scale=scale, progress=progress,
                                         max_nodes=max_nodes, max_points=max_points, road=road,
                                         stop=("period-doubling",) if last else ())
        except ConvergenceFailure:
            break
        flips = [b for b in new.bifurcations if b.bifurcation == "period-doubling"]
        new.points.insert(0, bp)            # it starts at the flip
        resp.branches.append(new)
        counts["period doubling"] += 1
        if not flips:
            break
        bp = flips[0]
        chain.append(bp.parameter)
    return chain


def frequency_response(model: Model, kind: str, omega_lo: float, omega_hi: float, *, density: int = DEFAULT_DENSITY,
                       stability: bool = True, simulate: int = 3, seeds: int = 25, road_amplitude: float | None = None,
                       progress=None, doublings: int = 0, tori: bool = False) -> Response:
    """Every branch of periodic orbits of ``kind``'s period for Ω in [omega_lo, omega_hi].

    Parameters
    ----------
    model : Model
        F0, τ, the gains, … (its Ω is ignored).
    kind : {"primary", "superharmonic", "subharmonic"}
        Sets the period (2π/Ω, or 3·2π/Ω for the subharmonic) and the harmonic reported.
    omega_lo, omega_hi : float
        The range of Ω (0 < lo < hi).
    density : int
        Points per unit of weighted arclength.
    stability : bool
        Floquet multipliers at every point, and the bifurcations they show.
    simulate : int
        Forcing frequencies at which simulation seeds are tried (0: none).
    seeds : int
        Forcing frequencies at which multiple-scales seeds are tried.
    road_amplitude : float, optional
        A road input of this amplitude: F0 = road_amplitude·Ω² at every Ω (the model's F0 is then
        ignored), as ``qcar.vehicle`` maps a road profile; default: F0 fixed at the model's.
    progress : callable, optional
        Called with each new point.
    doublings : int
        At each period doubling found, follow the period-2 branch born there, and from its first doubling the
        period-4 branch, …, this many levels deep (0: none); ``Response.cascades`` holds the doubling
        parameters of each chain and ``Response.doubling_ratios`` their interval ratios.
    tori : bool
        At each torus point, its rotation number and the response simulated past it (``qcar.orbits.torus``):
        ``Response.tori``.

    Returns
    -------
    Response
    """
    model = as_model(model, declared=True)
    lo, hi = check.interval("omega range", omega_lo, omega_hi)
    road = road_amplitude is not None
    if road:
        road_amplitude = check.finite("road_amplitude", road_amplitude)
    if lo <= 0:
        raise InputError(f"the omega range must lie in Omega > 0, got [{lo:g}, {hi:g}]")
    seeds = check.integer_at_least("seeds", seeds, 0)
    simulate = check.integer_at_least("simulate", simulate, 0)
    start = model.replace(Omega=lo, F0=road_amplitude * lo**2) if road else model.replace(Omega=lo)
    doublings = check.integer_at_least("doublings", doublings, 0)
    return _response(start, kind, "Omega", lo, hi, density=density, stability=stability, simulate=simulate,
                     seed_values=np.linspace(lo, hi, seeds) if seeds else [], progress=progress, road=road,
                     doublings=doublings, tori=tori)


def force_response(model: Model, kind: str, F0_lo: float, F0_hi: float, *, density: int = DEFAULT_DENSITY,
                   stability: bool = True, simulate: int = 3, seeds: int = 25, progress=None,
                   doublings: int = 0, tori: bool = False) -> Response:
    """Every branch of periodic orbits of ``kind``'s period for F0 in [F0_lo, F0_hi] at the model's Ω.

    Parameters as :func:`frequency_response`, with the range in F0 (lo < hi).
    """
    model = as_model(model, declared=True)
    lo, hi = check.interval("F0 range", F0_lo, F0_hi)
    seeds = check.integer_at_least("seeds", seeds, 0)
    simulate = check.integer_at_least("simulate", simulate, 0)
    doublings = check.integer_at_least("doublings", doublings, 0)
    return _response(model.replace(F0=lo), kind, "F0", lo, hi, density=density, stability=stability,
                     simulate=simulate, seed_values=np.linspace(lo, hi, seeds) if seeds else [], progress=progress,
                     doublings=doublings, tori=tori)


# ------------------------------------------------------------------ the critical force

@dataclass(frozen=True)
class CriticalForce:
    """The cusp of the frequency response: the smallest F0 with three orbits at some Ω.

    Attributes
    ----------
    F_critical, omega : float
        F0 and Ω at the cusp.
    amplitude : float
        Amplitude of the resonant harmonic of the orbit at the cusp.
    orbit : PeriodicOrbit
    start_F0 : float
        The force of the frequency response whose fold the fold curve was started from.
    type : {"cusp", "isola"}
        "cusp": two folds of the response meet (the curve's projection turns back); "isola": the
        smallest F0 of the fold curve is a smooth extremum, where a pair of folds is born apart from
        the response from rest.
    fold_point : FoldPoint
        The located extremum (for ``follow_cusp``).
    """

    F_critical: float
    omega: float
    amplitude: float
    orbit: PeriodicOrbit
    start_F0: float
    type: str = "cusp"
    fold_point: FoldPoint | None = field(default=None, repr=False, compare=False)


DEFAULT_WINDOWS = {"primary": (0.3, 2.5), "superharmonic": (0.15, 0.6)}
"""Ω windows searched for folds by default (the superharmonic's stays below the primary resonance)."""


_SEARCH_NODES = 255
"""Finest grid of the fold search (beyond it the orbits are near escape, not near a cusp)."""


def _folds(model, kind, lo, hi, density):
    """The folds of the branch from rest of the frequency response over [lo, hi], where the cusp is born."""
    resp = _response(model.replace(Omega=lo), kind, "Omega", lo, hi, density=density, stability=False, simulate=0,
                     seed_values=[], progress=None, max_nodes=_SEARCH_NODES, max_points=20 * density)
    return [bp for bp in resp.bifurcations if bp.bifurcation == "fold"]


def _critical(c: FoldPoint, kind, F) -> CriticalForce:
    return CriticalForce(c.F0, c.omega, c.orbit.amplitude(kind), c.orbit, F, c.extremum, c)


def critical_force_curve(model: Model, kind: str, parameter: str, values, **kw) -> list:
    """The critical force at each value of ``parameter`` (e.g. τ): found at the first value by
    :func:`critical_force`, then followed (``qcar.orbits.continuation.follow_cusp``); None where lost."""
    values = [float(v) for v in check.finite_array(parameter, values).ravel()]
    first = critical_force(model.replace(**{parameter: values[0]}), kind, **kw)
    out = [first]
    for fp in follow_cusp(first.fold_point, parameter, values[1:]):
        out.append(None if fp is None else _critical(fp, kind, first.start_F0))
    return out


def _ms_window(model, kind, F, cusp):
    """Ω window around the multiple-scales folds at force F (None where the theory has no two folds)."""
    mode = theory_omega(kind)
    width = 20 * max(1.0, abs(cusp.sigma))
    try:
        folds = theory.saddle_nodes(kind, model.replace(F0=float(F)), cusp.sigma - width, cusp.sigma + width, n=801,
                                    omega=mode)
    except InputError:
        return None
    sig = [d["sigma"] for d in folds if d["type"] == "fold"]
    if len(sig) < 2:
        return None
    a, b = min(sig), max(sig)
    pad = 0.5 * (b - a) + 0.1 * max(1.0, abs(cusp.sigma))
    lo, hi = (float(theory.forcing_frequency(kind, x)) for x in (a - pad, b + pad))
    return (lo, hi) if lo > 0 else None


def critical_force(model: Model, kind: str = "primary", *, omega_range=None, start_forces=None,
                   density: int = 30) -> CriticalForce:
    """The exact critical force: the cusp of the folds of the frequency response, by fold continuation.

    Parameters
    ----------
    model : Model or DeclaredModel
        τ, gains and the terms' coefficients (F0 and Ω are ignored). For a declared model the starting
        forces are the geometric progression (its multiple-scales critical force is Eq. (5)'s theory's).
    kind : one of ``qcar.conventions.CUSP_RESONANCES`` (primary, superharmonic)
    omega_range : (float, float), optional
        Where to look for folds. Default: around the multiple-scales folds at each starting force
        (where the theory has a cusp), then ``DEFAULT_WINDOWS[kind]``.
    start_forces : sequence of float, optional
        Forces tried for a frequency response with folds, in order (default: 0.6, 0.8, 1.05, 1.2, 1.5
        and 2.5 times the multiple-scales critical force where it has one, then 20 forces in geometric
        progression from 0.05 to 3, a ratio of 1.24). The first fold whose fold curve reaches an
        extremum of F0 inside the Ω window gives the result.
    density : int
        Points per unit arclength of the search.

    Returns
    -------
    CriticalForce

    Raises
    ------
    InputError
        If no fold is found at any starting force, or the fold curve never turns (no cusp).
    """
    model = as_model(model, declared=True)
    if kind not in CUSP_RESONANCES:
        raise InputError(f"resonance must be {' or '.join(CUSP_RESONANCES)} for a critical force, got {kind!r}")
    if omega_range is not None:
        lo, hi = check.interval("omega range", *omega_range)
        if lo <= 0:
            raise InputError(f"the omega range must lie in Omega > 0, got [{lo:g}, {hi:g}]")
    mode = theory_omega(kind)
    try:
        ms = theory.critical_force(kind, model, omega=mode)
    except InputError:
        ms = None
    if start_forces is None:
        # below the theory's value first: at the paper's coefficients the exact cusp lies lower
        start_forces = tuple(f * ms.F_critical for f in ((0.6, 0.8, 1.05, 1.2, 1.5, 2.5) if ms is not None else ())) \
            + tuple(np.geomspace(0.05, 3.0, 20))
    start_forces = tuple(float(check.positive("start force", F)) for F in start_forces)

    def tries():
        if omega_range is not None:
            yield from ((F, (lo, hi)) for F in start_forces)
            return
        if ms is not None:
            for F in start_forces:
                w = _ms_window(model, kind, F, ms)
                if w is not None:
                    yield F, w
        yield from ((F, DEFAULT_WINDOWS[kind]) for F in start_forces)

    for F, (a, b) in tries():
        for fold in _folds(model.replace(F0=F), kind, a, b, density):
            curve = fold_curve(fold, lo=0.0, hi=4 * F, direction=-1, omega_span=b - a)
            # the fold curves of neighbouring resonances can join: only a cusp inside the window counts
            if curve.cusp is not None and a <= curve.cusp.omega <= b:
                return _critical(curve.cusp, kind, F)
    raise InputError(f"no cusp found for the {kind} resonance: no frequency response tried (F0 from "
                     f"{min(start_forces):.3g} to {max(start_forces):.3g}) has folds that meet")


# ------------------------------------------------------------------ a brute-force bifurcation diagram

STROBOSCOPIC_PERIODS = 300
"""Forcing periods each value of a stroboscopic sweep is integrated for (the last ``STROBOSCOPIC_KEEP`` kept)."""

STROBOSCOPIC_KEEP = 32


def stroboscopic_sweep(model: Model, parameter: str, values, *, periods: int = STROBOSCOPIC_PERIODS,
                       keep: int = STROBOSCOPIC_KEEP, start=(0.0, 0.0)) -> list:
    """y at the last ``keep`` forcing periods of a long simulation of Eq. (5) at each value of ``parameter``, the
    values taken in order and each run started from the state the previous one ended in (constant history): the
    attractor followed through the sweep, independent of the continuation. A period-P response shows P values.

    Returns
    -------
    list of (value, ndarray of shape (keep,)): nan where the run escaped.
    """
    from qcar import dde

    model = as_model(model, declared=True)
    y1, y2 = (float(x) for x in start)
    out = []
    for p in values:
        m = model.replace(**{parameter: float(p)})
        T = 2 * np.pi / m.Omega
        t_end = periods * T
        times = t_end - T * np.arange(keep)[::-1]
        sol = dde.solve(m, y1, y2, t_end, sample_times=times, escape_radius=1e3, quiet=True)
        ys = sol.samples[:, 0, 0]
        out.append((float(p), ys))
        if not sol.escaped[0]:
            y1, y2 = float(sol.y1[0]), float(sol.y2[0])
    return out
