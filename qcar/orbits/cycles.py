"""Cycles born at the Hopf points of the unforced model (F0 = 0): autonomous periodic orbits, period unknown.

On a Hopf curve of Section 3's chart the equilibrium y = 0 has a pair of roots ±iω of Eq. (9); the normal form
(``qcar.hopf``) says a cycle of amplitude √(−μ/c) is born there, stable where c < 0 (supercritical) and unstable
on the stable side of the curve where c > 0 (subcritical).  Here the cycles themselves are computed:

* an autonomous periodic orbit of Eq. (5) with F0 = 0 is the forced collocation of ``qcar.orbits.fourier`` with
  the forcing frequency Ω (which no longer enters the field) taken as the cycle's unknown angular frequency ω;
  one phase condition, y′(0) = 0 (time 0 at a turning point of y), removes the shifts in time;
* it is started a little off a Hopf point from the normal form's amplitude and frequency
  (``qcar.hopf.born_cycle``) and continued in a gain or the delay by the pseudo-arclength engine of
  ``qcar.orbits.arclength``, with the Floquet multipliers of every point (``qcar.orbits.floquet``) of which the
  trivial one (the shift along the cycle, at 1) is left out of its stability;
* folds of cycles (turning points in the continued coefficient, where a stable and an unstable cycle meet) are
  located, and followed across the chart by :func:`fold_of_cycles`: one continuation in b1 from each point of the
  subcritical part of a Hopf curve, at its own b2 and the delay fixed.

Past the fold of cycles towards the linear boundary the equilibrium is stable but no longer globally: a large
enough disturbance reaches the large stable cycle (or escapes). That curve, not the linear boundary, is where the
car's rest can be lost to a finite disturbance.

References: K. Engelborghs, T. Luzyanina, D. Roose, ACM TOMS 28 (2002) (DDE-BIFTOOL: autonomous periodic orbits of
DDEs by collocation with a phase condition, continued from Hopf points); Yu. A. Kuznetsov, Elements of Applied
Bifurcation Theory (2004), Sect. 10.3 (folds of cycles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qcar import hopf
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import as_model
from qcar.orbits.arclength import _correct, _initial_tangent, _Problem, _wdot
from qcar.orbits.branches import _Continuer
from qcar.orbits.floquet import FloquetResult, floquet_multipliers
from qcar.orbits.fourier import (DEFAULT_TOLERANCE, MAX_NODES, ConvergenceFailure, PeriodicOrbit, _Collocation,
                                 _odd_nodes, _resample, off_grid_residual, one_blas_thread)

PARAMETERS = ("b1", "b2", "tau")
"""The coefficients a cycle is continued in."""

PERIOD_GROWTH = 6.0
"""A branch whose period grows past this many times its start's ends there: its cycles approach an orbit of
infinite period (homoclinic or heteroclinic: for a softening spring, the loop through the hilltop saddles)."""

START_DISTANCE = 0.02
"""How far off the Hopf point (in the continued gain) the first cycle is solved, from the normal form's guess."""


@dataclass(frozen=True)
class CyclePoint:
    """One cycle of a branch: the continued coefficient, the orbit (its model's Ω is the cycle's angular frequency,
    F0 = 0), its Floquet multipliers, a bifurcation label ("fold": a fold of cycles) and the tangent's parameter
    component (changing sign at a fold)."""

    parameter: float
    orbit: PeriodicOrbit
    floquet: FloquetResult | None
    bifurcation: str | None
    tangent_parameter: float

    @property
    def frequency(self) -> float:
        """ω, the cycle's angular frequency in model time."""
        return float(self.orbit.model.Omega)

    @property
    def period(self) -> float:
        return 2 * math.pi / self.frequency

    @property
    def amplitude(self) -> float:
        """The first harmonic's amplitude of y (the normal form's r)."""
        return abs(self.orbit.harmonic(1))

    @property
    def nontrivial(self) -> np.ndarray:
        """The multipliers without the trivial one (the one nearest 1: the shift along the cycle)."""
        m = self.floquet.multipliers
        return np.delete(m, int(np.argmin(np.abs(m - 1.0))))

    @property
    def floquet_max_abs(self) -> float | None:
        return None if self.floquet is None else float(np.max(np.abs(self.nontrivial)))

    @property
    def stable(self) -> bool | None:
        return None if self.floquet is None else bool(self.floquet_max_abs < 1.0)


@dataclass
class CycleBranch:
    """Cycles continued in ``parameter``, in continuation order, and why the branch ended."""

    parameter: str
    points: list = field(default_factory=list)
    end: str = ""

    @property
    def folds(self) -> list:
        return [p for p in self.points if p.bifurcation == "fold"]


class _CycleProblem(_Problem):
    """u = (Y, ω, p): R(Y; Ω = ω, p) = 0 and y′(0) = 0 (the phase), continued in the coefficient p."""

    def __init__(self, model, parameter, n, scale, span, omega_scale):
        self.model, self.parameter_name, self.n = model, parameter, n
        self.scale, self.span, self.omega_scale = scale, span, omega_scale
        self._cache = None

    def model_at(self, u):
        return self.model.replace(Omega=float(u[-2]), F0=0.0, **{self.parameter_name: float(u[-1])})

    def _col(self, u):
        key = (float(u[-2]), float(u[-1]), self.n)
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, _Collocation(self.model_at(u), 1, self.n))
        return self._cache[1]

    def split(self, u):
        return u[:-2].reshape(2, self.n)

    def residual(self, u):
        Y = self.split(u)
        return np.concatenate([self._col(u).residual(Y).ravel(), [Y[1, 0]]])

    def jacobian(self, u):
        Y = self.split(u)
        col = self._col(u)
        m = 2 * self.n
        J = np.zeros((m + 1, m + 2))
        J[:m, :m] = col.jacobian(Y)
        J[:m, m] = col.parameter_derivative(Y, "Omega").ravel()
        J[:m, m + 1] = col.parameter_derivative(Y, self.parameter_name).ravel()
        J[m, self.n] = 1.0                       # ∂(y2 at node 0)/∂Y
        return J

    def weights(self, u):
        w = np.full(u.size, 1.0 / (self.n * self.scale**2))
        w[-2] = 1.0 / self.omega_scale**2
        w[-1] = 1.0 / self.span**2
        return w

    def parameter(self, u):
        return float(u[-1])

    def orbit(self, u) -> PeriodicOrbit:
        orb = PeriodicOrbit(self.model_at(u), 1, self.split(u).copy())
        return PeriodicOrbit(orb.model, 1, orb.values, off_grid_residual(orb))

    def vector(self, orbit: PeriodicOrbit):
        return np.concatenate([_resample(orbit.values, self.n).ravel(),
                               [orbit.model.Omega, getattr(orbit.model, self.parameter_name)]])

    def resize(self, u, n):
        return np.concatenate([_resample(u[:-2].reshape(2, -1), n).ravel(), u[-2:]])


def _guess(model, r: float, omega: float, n: int) -> PeriodicOrbit:
    """y = r cos(ωt) on n nodes (time 0 at its maximum: y′(0) = 0)."""
    t = 2 * math.pi * np.arange(n) / n / omega
    Y = np.stack([r * np.cos(omega * t), -r * omega * np.sin(omega * t)])
    return PeriodicOrbit(model.replace(Omega=omega, F0=0.0), 1, Y)


def hopf_start(model, omega: float, parameter: str = "b1", distance: float = START_DISTANCE) -> CyclePoint:
    """The first cycle of a branch born at a Hopf point: ``model`` with its gains on the Hopf curve at frequency
    ``omega`` (``qcar.hopf.hopf_gains``, or a delay :func:`hopf_points_along` found), moved by ``distance`` in b1,
    b2 or τ to the side where the normal form has a cycle, solved from the normal form's amplitude and frequency.

    Raises
    ------
    InputError
        If the model is not at a Hopf point of that frequency, or the normal form is degenerate (no side with a
        cycle).
    """
    model = as_model(model).replace(F0=0.0)
    if parameter not in ("b1", "b2", "tau"):
        raise InputError(f"a cycle is started off its Hopf point in b1, b2 or tau, got {parameter!r}")
    distance = check.positive("distance", distance)
    for d in (distance, -distance):
        if parameter == "tau" and model.tau + d < 0:
            continue
        r, w = hopf.born_cycle(model, omega, **{f"delta_{parameter}": d})
        if math.isfinite(r) and r > 0:
            break
    else:
        raise InputError(f"the normal form has no cycle on either side of this Hopf point (omega = {omega:g})")
    if not w > 0:
        raise InputError(f"the normal form's frequency off this Hopf point is not positive ({w:g}): step closer "
                         "(a smaller distance)")
    start = model.replace(**{parameter: getattr(model, parameter) + d})
    n = _odd_nodes(16)
    orb = _guess(start, r, w, n)
    pr = _CycleProblem(start, parameter, n, max(r, 1e-3), 1.0, max(w, 0.1))
    with one_blas_thread():
        u = pr.vector(orb)
        W = pr.weights(u)
        # corrected on the hyperplane that fixes the guess's own shape (its amplitude), with ω and the gain free:
        # at a fixed gain Newton may fall onto y ≡ 0, which solves the equations for any ω
        shape = np.concatenate([u[:-2], [0.0, 0.0]])
        u, _, _ = _correct(pr, u, shape / math.sqrt(_wdot(W, shape, shape)), W)
    orbit = pr.orbit(u)
    if not abs(orbit.harmonic(1)) > 0.1 * r:
        raise ConvergenceFailure("the first cycle collapsed onto the equilibrium")
    return CyclePoint(float(u[-1]), orbit, floquet_multipliers(orbit), None, 0.0)


def continue_cycle(start: CyclePoint, parameter: str, lo: float, hi: float, *, direction: int | None = None,
                   points: int = 60, max_points: int | None = None, tol: float = DEFAULT_TOLERANCE,
                   max_nodes: int = MAX_NODES, stop=(), escape: float | None = None, progress=None) -> CycleBranch:
    """Continue a cycle in ``parameter`` (b1, b2 or tau) over [lo, hi], locating folds of cycles.

    ``direction`` (+1, −1): the parameter's first direction (default: away from the start's Hopf point, i.e. the
    way the start was offset, +1 if unknown). ``stop``: ("fold",) ends at the first fold. ``escape``: end where the
    cycle's |y| grows past this (e.g. beyond the hilltops).
    """
    if parameter not in PARAMETERS:
        raise InputError(f"a cycle is continued in one of {', '.join(PARAMETERS)}, got {parameter!r}")
    lo, hi = check.interval(f"the {parameter} range", lo, hi)
    if parameter == "tau" and lo <= 0:
        raise InputError(f"the tau range must lie in tau > 0, got [{lo:g}, {hi:g}]")
    points = check.integer_at_least("points", points, 4)
    max_points = 20 * points if max_points is None else check.integer_at_least("max_points", max_points, 2)
    orbit = start.orbit
    p0 = check.within(f"the start's {parameter}", getattr(orbit.model, parameter), lo, hi)
    scale = max(0.05, float(np.max(np.abs(orbit.values))))
    pr = _CycleProblem(orbit.model, parameter, orbit.nodes, scale, hi - lo, max(orbit.model.Omega, 0.1))
    cont = _Continuer(pr, h=0.25 / points, h_max=1.0 / points, h_min=1e-7 / points, tol=tol, max_nodes=max_nodes,
                      stability=False)
    branch = CycleBranch(parameter)
    with one_blas_thread():
        u = pr.vector(orbit)
        u[-1] = p0
        W = pr.weights(u)
        e = np.zeros(u.size)
        e[-1] = 1.0 / math.sqrt(W[-1])
        u, _, J = _correct(pr, u, e, W)
        t = _initial_tangent(J, W, -1, 1 if direction is None else direction)
        if direction is None:             # grow the cycle: the way its amplitude rises
            t_amp = float(np.max(np.abs((u + 1e-3 * t)[:-2]))) - float(np.max(np.abs(u[:-2])))
            if t_amp < 0:
                t = -t
        u, t, orb = cont.refined(u, t)

        def point(uu, tt, orb=None, label=None):
            o = pr.orbit(uu) if orb is None else orb
            return CyclePoint(pr.parameter(uu), o, floquet_multipliers(o), label, float(tt[-1]))

        here = point(u, t, orb)
        branch.points.append(here)
        if progress:
            progress(here)
        while True:
            if len(branch.points) >= max_points:
                branch.end = "max points"
                break
            try:
                u_new, t_new, h = cont.step(u, t)
                u_new, t_new, orb_new = cont.refined(u_new, t_new)
                if u.size != u_new.size:
                    u, t = pr.resize(u, pr.n), pr.resize(t, pr.n)
                    t /= math.sqrt(_wdot(pr.weights(u), t, t))
            except ConvergenceFailure as exc:
                branch.end = str(exc)
                break
            p_new = pr.parameter(u_new)
            if p_new < lo or p_new > hi:
                branch.end = "range"
                break
            stopped = False
            if np.sign(t[-1]) != np.sign(t_new[-1]) and t[-1] != 0:
                loc = cont.locate(u, t, u_new, lambda uu, tt: float(tt[-1]), hi - lo)
                if loc is not None:
                    fold = point(*loc, label="fold")
                    branch.points.append(fold)
                    if progress:
                        progress(fold)
                    stopped = "fold" in stop
            new = point(u_new, t_new, orb_new)
            branch.points.append(new)
            if progress:
                progress(new)
            if stopped:
                branch.end = "stop: fold"
                break
            if escape is not None and orb_new.max_abs_y1() > escape:
                branch.end = "escape"
                break
            if new.period > PERIOD_GROWTH * branch.points[0].period:
                branch.end = ("period unbounded: the cycles approach a homoclinic or heteroclinic orbit (for a "
                              "softening spring, the loop through the saddles)")
                break
            size = float(np.max(np.abs(u_new[:-2])))
            if size > pr.scale:
                pr.scale = size
                t_new = t_new / math.sqrt(_wdot(pr.weights(u_new), t_new, t_new))
            u, t = u_new, t_new
    return branch


@dataclass(frozen=True)
class FoldOfCycles:
    """A point of the fold-of-cycles curve: the gains and delay, the cycle there (period, amplitude), and the Hopf
    point its branch was started from (b1, b2, ω)."""

    b1: float
    b2: float
    tau: float
    period: float
    amplitude: float
    hopf: tuple


def fold_of_cycles(model, omegas, *, b1_range, points: int = 40, escape: float | None = None,
                   progress=None) -> list[FoldOfCycles]:
    """The fold-of-cycles curve in (b1, b2) at the model's delay: from the Hopf point of each frequency in
    ``omegas`` (on the curve of Eq. (12), ``qcar.hopf.hopf_gains``) the cycle is continued in b1 at that point's
    b2 until its first fold. Subcritical points (c > 0) give a fold; the others none and are left out."""
    model = as_model(model).replace(F0=0.0)
    out = []
    for w in omegas:
        at = hopf.hopf_gains(model, float(w))
        c = float(hopf.cubic_coefficient(at, float(w))[0])
        if not c > 0:
            continue
        try:
            start = hopf_start(at, float(w), "b1")
            br = continue_cycle(start, "b1", *b1_range, points=points, stop=("fold",), escape=escape)
        except (ConvergenceFailure, InputError):
            continue
        if progress:
            progress(w)
        for f in br.folds[:1]:
            out.append(FoldOfCycles(b1=f.parameter, b2=float(at.b2), tau=float(at.tau), period=f.period,
                                    amplitude=f.amplitude, hopf=(float(at.b1), float(at.b2), float(w))))
    return out


def _delay_crossings(model, lo: float, hi: float, omega_max: float, samples: int) -> list:
    """[(model at the crossing delay, ω)] for τ in [lo, hi] at the model's gains: the characteristic quasi-polynomial
    is P(μ) + Q(μ) e^{−μτ} (one delay), so P = (p(iω; 0) + p(iω; π/ω))/2 and Q = (p(iω; 0) − p(iω; π/ω))/2 from the
    generated p; a root iω needs |P| = |Q| (independent of τ: sign changes in ω, refined by bisection), and then
    e^{−iωτ} = −P/Q fixes τ modulo 2π/ω."""
    from scipy.optimize import brentq

    from qcar.model import call
    from qcar.stability.characteristic import _fns

    fns = _fns(model)

    def PQ(w):
        p0 = complex(call(fns.quasi_polynomial, model.replace(tau=0.0), mu=1j * w))
        pp = complex(call(fns.quasi_polynomial, model.replace(tau=math.pi / w), mu=1j * w))
        return 0.5 * (p0 + pp), 0.5 * (p0 - pp)

    def gap(w):
        P, Q = PQ(w)
        return abs(P) ** 2 - abs(Q) ** 2

    ws = np.linspace(omega_max / samples, omega_max, samples)
    g = np.array([gap(w) for w in ws])
    roots = [float(ws[i]) for i in np.flatnonzero(g == 0.0)]
    roots += [brentq(gap, ws[i], ws[i + 1], xtol=1e-14) for i in np.flatnonzero(g[:-1] * g[1:] < 0)]
    out = []
    for w in sorted(roots):
        P, Q = PQ(w)
        if Q == 0:
            continue
        base = (-np.angle(-P / Q)) % (2 * math.pi) / w
        k = max(0, math.ceil((lo - base) * w / (2 * math.pi)))
        while True:
            tau = base + 2 * math.pi * k / w
            if tau > hi:
                break
            out.append((model.replace(tau=float(tau)), float(w)))
            k += 1
    return sorted(out, key=lambda aw: aw[0].tau)


def hopf_points_along(model, parameter: str, lo: float, hi: float, *, omega_max: float = 6.0,
                      samples: int = 600) -> list:
    """The Hopf points of the model's Hopf curve (Eq. (12)) crossed when ``parameter`` (b1 or b2) runs over
    [lo, hi] at the other gain fixed: [(model with its gains on the curve, ω)], by the sign changes of the other
    gain's distance along ω ∈ (0, ``omega_max``], refined by bisection; for ``parameter`` = "tau", the delays in
    [lo, hi] at which a root crosses the imaginary axis at the model's gains (:func:`_delay_crossings`)."""
    from scipy.optimize import brentq

    model = as_model(model).replace(F0=0.0)
    if parameter == "tau":
        return _delay_crossings(model, lo, hi, omega_max, samples)
    other = "b2" if parameter == "b1" else "b1"
    fixed = getattr(model, other)

    def gap(w):
        return getattr(hopf.hopf_gains(model, w), other) - fixed

    ws = np.linspace(omega_max / samples, omega_max, samples)
    g = np.array([gap(w) for w in ws])
    out = []
    roots = [float(ws[i]) for i in np.flatnonzero(g == 0.0)]
    roots += [brentq(gap, ws[i], ws[i + 1], xtol=1e-14) for i in np.flatnonzero(g[:-1] * g[1:] < 0)]
    for w in sorted(roots):
        at = hopf.hopf_gains(model, w)
        at = at.replace(**{other: fixed})
        if lo <= getattr(at, parameter) <= hi:
            out.append((at, float(w)))
    return out


def subcritical_frequencies(model, count: int, b1_range, b2_range, *, omega_max: float = 6.0,
                            samples: int = 600) -> np.ndarray:
    """``count`` Hopf frequencies spread over the subcritical part (l1 > 0) of the model's Hopf curve inside the
    box ``b1_range`` × ``b2_range`` (where :func:`fold_of_cycles` starts its branches); empty if it has none."""
    model = as_model(model).replace(F0=0.0)
    ws = np.linspace(omega_max / samples, omega_max, samples)
    keep = []
    for w in ws:
        at = hopf.hopf_gains(model, float(w))
        if b1_range[0] <= at.b1 <= b1_range[1] and b2_range[0] <= at.b2 <= b2_range[1] \
                and float(hopf.cubic_coefficient(at, float(w))[0]) > 0:
            keep.append(float(w))
    if not keep:
        return np.array([])
    idx = np.unique(np.round(np.linspace(0, len(keep) - 1, count)).astype(int))
    return np.array(keep)[idx]
