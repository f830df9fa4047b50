"""Branches of periodic orbits in one coefficient and the bifurcations along them.

:func:`continue_orbit` follows the collocation equations of ``qcar.orbits.fourier`` in one
coefficient with the engine of ``qcar.orbits.arclength``, with Floquet multipliers at every point,
and locates folds, symmetry-breaking, period-doubling and torus points between the points that
bracket them; :func:`switch_branch` leaves a symmetry-breaking point along the asymmetric branch.
The method is described in ``qcar.orbits.continuation``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits.arclength import _correct, _illinois, _initial_tangent, _Problem, _tangent, _wdot
from qcar.orbits.floquet import FloquetResult, floquet_multipliers
from qcar.orbits.fourier import (DEFAULT_TOLERANCE, MAX_NODES, ConvergenceFailure,
                                 PeriodicOrbit, _Collocation, _resample, continuation_parameters, more_nodes,
                                 off_grid_residual, one_blas_thread, resolved)

BIFURCATIONS = ("fold", "symmetry-breaking", "period-doubling", "torus")
"""Labels a branch point can carry."""

LOCATE_TOLERANCE = 1e-11
"""Bifurcations are located until the parameter moves by less than this fraction of its range."""

_COS_MIN = 0.97          # successive tangents turn by at most ~14 degrees
_FLOQUET_TOL = 1e-12     # located points: multipliers refined to this


class _OrbitProblem(_Problem):
    """u = (y1 at the nodes, y2 at the nodes, p): the collocation equations in one coefficient p."""

    def __init__(self, model, multiple, parameter, n, scale, span, symmetric=False, road=None):
        self.model, self.multiple, self.parameter_name, self.n = model, multiple, parameter, n
        self.scale, self.span, self.symmetric = scale, span, symmetric
        self.road = road          # None, or A: F0 = A Omega^2 follows Omega (a road input of fixed amplitude)
        self._cache = None

    def subspace(self):
        """For a symmetric branch, the odd harmonics of ω (y(t + T/2) = −y(t)) and the parameter."""
        return _odd_space(self.n) if self.symmetric else None

    def model_at(self, p) -> Model:
        if self.road is not None:
            return self.model.replace(Omega=float(p), F0=self.road * float(p) ** 2)
        return self.model.replace(**{self.parameter_name: float(p)})

    def _col(self, u):
        p = float(u[-1])
        if self._cache is None or self._cache[0] != p:
            self._cache = (p, _Collocation(self.model_at(p), self.multiple, self.n))
        return self._cache[1]

    def split(self, u):
        return u[:-1].reshape(2, self.n), float(u[-1])

    def residual(self, u):
        Y, _ = self.split(u)
        return self._col(u).residual(Y).ravel()

    def jacobian(self, u):
        Y, _ = self.split(u)
        col = self._col(u)
        dp = col.parameter_derivative(Y, self.parameter_name)
        if self.road is not None:   # d/dOmega at fixed A: the chain rule through F0 = A Omega^2
            dp = dp + 2.0 * self.road * float(u[-1]) * col.parameter_derivative(Y, "F0")
        return np.hstack([col.jacobian(Y), dp.reshape(-1, 1)])

    def weights(self, u):
        w = np.full(u.size, 1.0 / (self.n * self.scale**2))
        w[-1] = 1.0 / self.span**2
        return w

    def parameter(self, u):
        return float(u[-1])

    def orbit(self, u) -> PeriodicOrbit:
        Y, p = self.split(u)
        orb = PeriodicOrbit(self.model_at(p), self.multiple, Y.copy())
        return PeriodicOrbit(orb.model, orb.multiple, orb.values, off_grid_residual(orb))

    def vector(self, orbit: PeriodicOrbit):
        return np.concatenate([_resample(orbit.values, self.n).ravel(), [getattr(orbit.model, self.parameter_name)]])

    def resize(self, u, n):
        """u (or a tangent) on n nodes."""
        Y = u[:-1].reshape(2, -1)
        return np.concatenate([_resample(Y, n).ravel(), [u[-1]]])


def _odd_part(Y):
    """The odd-harmonic part of node values (2, N): the part with y(s + π) = −y(s)."""
    n = Y.shape[1]
    k = np.rint(np.fft.fftfreq(n) * n).astype(int)
    c = np.fft.fft(Y, axis=1)
    c[:, k % 2 == 0] = 0.0
    return np.fft.ifft(c, axis=1).real


@lru_cache(maxsize=16)
def _odd_space(n: int):
    """(B, E) for the symmetric orbits on n nodes: cos, sin of the odd harmonics (orthonormal on the grid),
    per component, and the parameter (B only)."""
    s = 2 * np.pi * np.arange(n) / n
    ks = np.arange(1, (n - 1) // 2 + 1, 2)
    Q = np.sqrt(2.0 / n) * np.hstack([np.cos(np.outer(s, ks)), np.sin(np.outer(s, ks))])
    m = Q.shape[1]
    E = np.zeros((2 * n, 2 * m))
    E[:n, :m] = Q
    E[n:, m:] = Q
    B = np.zeros((2 * n + 1, 2 * m + 1))
    B[:2 * n, :2 * m] = E
    B[-1, -1] = 1.0
    for a in (B, E):
        a.setflags(write=False)
    return B, E


def is_symmetric(orbit: PeriodicOrbit, tol: float = 1e-10) -> bool:
    """Whether an orbit has only odd harmonics of its frequency ω: y(t + T/2) = −y(t).

    Eq. (5) is invariant under y(t) → −y(t + π/Ω) (odd field, sin Ω(t + π/Ω) = −sin Ωt); for an odd
    period multiple, a symmetric orbit keeps the symmetry along its branch until a real multiplier
    passes +1 without a turning point (a symmetry-breaking pitchfork).
    """
    if orbit.multiple % 2 == 0:
        return False
    c = np.abs(orbit.coefficients())
    k = np.rint(np.fft.fftfreq(orbit.nodes) * orbit.nodes).astype(int)
    return float(np.max(c[:, k % 2 == 0])) <= tol * max(float(np.max(c)), 1e-300)


@dataclass(frozen=True)
class BranchPoint:
    """One point of a branch of periodic orbits.

    Attributes
    ----------
    parameter : float
        Value of the continued coefficient.
    orbit : PeriodicOrbit
    floquet : FloquetResult or None
        None when the branch was continued without stability.
    bifurcation : str or None
        One of ``BIFURCATIONS`` at a located bifurcation, else None.
    tangent_parameter : float
        Parameter component of the unit tangent (changes sign at a fold).
    arclength : float
        Weighted arclength from the start of the continuation run.
    """

    parameter: float
    orbit: PeriodicOrbit
    floquet: FloquetResult | None
    bifurcation: str | None
    tangent_parameter: float
    arclength: float

    @property
    def stable(self) -> bool | None:
        return None if self.floquet is None else self.floquet.stable


@dataclass
class Branch:
    """A branch of periodic orbits in continuation order.

    Attributes
    ----------
    parameter : str
    points : list of BranchPoint
    closed : bool
        The branch returned to its start (an isola or a closed loop).
    end : str
        Why the continuation stopped ("range", "closed", "max points", "step too small: …").
    symmetric : bool
        The branch was kept in the symmetric orbits y(t + T/2) = −y(t).
    """

    parameter: str
    points: list = field(default_factory=list)
    closed: bool = False
    end: str = ""
    symmetric: bool = False

    @property
    def bifurcations(self) -> list:
        return [p for p in self.points if p.bifurcation is not None]

    def values(self):
        return np.array([p.parameter for p in self.points])


def _test_functions(bp_a: BranchPoint, bp_b: BranchPoint):
    """[(label, which)] of the changes between two neighbouring points (no fold: that is the tangent's)."""
    out = []
    if bp_a.floquet is None or bp_b.floquet is None:
        return out
    pa, na, ca = bp_a.floquet.outside()
    pb, nb, cb = bp_b.floquet.outside()
    if na != nb:
        out.append("period-doubling")
    if ca != cb:
        out.append("torus")
    if pa != pb and np.sign(bp_a.tangent_parameter) == np.sign(bp_b.tangent_parameter):
        out.append("symmetry-breaking")
    return out


def _multiplier_test(kind, floq: FloquetResult):
    m = floq.leading(12)
    # det(M ± I) over the leading multipliers: it changes sign exactly where one real multiplier passes ∓1 (a
    # complex pair contributes |μ ± 1|² > 0), whatever the others do; the multiplier nearest ∓1 would not do, as
    # a multiplier can pass from one side of −1 to further away on the other between two points
    if kind == "period-doubling":
        return float(np.prod(m + 1.0).real)
    if kind == "symmetry-breaking":
        return float(np.prod(m - 1.0).real)
    cplx = m[m.imag != 0.0]
    return float(np.abs(cplx[np.argmin(np.abs(np.abs(cplx) - 1))]) - 1) if cplx.size else float("nan")


class _Continuer:
    """Shared machinery: step, correct, refine the discretisation, locate, for one problem."""

    def __init__(self, problem, *, h, h_max, h_min, tol, max_nodes, stability):
        self.problem, self.h, self.h_max, self.h_min = problem, h, h_max, h_min
        self.tol, self.max_nodes, self.stability = tol, max_nodes, stability

    def point(self, u, t, s, floq=None, label=None, orbit=None):
        orbit = self.problem.orbit(u) if orbit is None else orbit
        if floq is None and self.stability:
            floq = floquet_multipliers(orbit)
        return BranchPoint(self.problem.parameter(u), orbit, floq, label, float(t[-1]), s)

    def refined(self, u, t):
        """(u, t) with enough nodes that the orbit's residual is below tol (re-corrected), and the point."""
        pr = self.problem
        while True:
            orbit = pr.orbit(u)
            if resolved(orbit, self.tol):
                return u, t, orbit
            if pr.n >= self.max_nodes:
                raise ConvergenceFailure(f"the orbit needs more than {self.max_nodes} nodes")
            n = more_nodes(pr.n, self.max_nodes)
            u0, t0 = pr.resize(u, n), pr.resize(t, n)
            pr.n = n
            pr._cache = None
            W = pr.weights(u0)
            t0 /= math.sqrt(_wdot(W, t0, t0))
            u, _, J = _correct(pr, u0, t0, W)
            t = _tangent(J, W, t0, pr.subspace())

    def step(self, u, t):
        """One accepted step from (u, t): (u_new, t_new) with the step used, or ConvergenceFailure."""
        pr = self.problem
        while True:
            W = pr.weights(u)
            try:
                u_new, its, J = _correct(pr, u + self.h * t, t, W)
                t_new = _tangent(J, W, t, pr.subspace())
                cos = _wdot(W, t, t_new)
                moved = math.sqrt(_wdot(W, u_new - u - self.h * t, u_new - u - self.h * t))
                if cos < _COS_MIN or moved > 0.5 * self.h:
                    raise ConvergenceFailure("turned too far")
            except (ConvergenceFailure, np.linalg.LinAlgError, ValueError, InputError) as exc:
                self.h /= 2
                if self.h < self.h_min:
                    raise ConvergenceFailure(f"step too small ({exc})") from None
                continue
            h_used = self.h
            if its <= 3 and cos > 0.99:
                self.h = min(self.h_max, self.h * 1.5)
            elif its >= 5:
                self.h = max(self.h_min, self.h * 0.7)
            return u_new, t_new, h_used

    def along(self, u_a, t_a, sigma):
        """The branch point at weighted arclength sigma along t_a from u_a (corrected)."""
        W = self.problem.weights(u_a)
        u, _, J = _correct(self.problem, u_a + sigma * t_a, t_a, W)
        return u, _tangent(J, W, t_a, self.problem.subspace())

    def locate(self, u_a, t_a, u_b, test, span):
        """Zero of test(u, t) between u_a (σ = 0) and u_b, both on the branch: (u, t)."""
        W = self.problem.weights(u_a)
        s_b = _wdot(W, t_a, u_b - u_a)
        fa = test(u_a, t_a)
        ub, tb = self.along(u_a, t_a, s_b)
        fb = test(ub, tb)
        if not (np.isfinite(fa) and np.isfinite(fb)) or np.sign(fa) == np.sign(fb):
            return None

        def f(s):
            u, t = self.along(u_a, t_a, s)
            return test(u, t), (u, t)

        ptol = LOCATE_TOLERANCE * span
        par = self.problem.parameter

        def done(old, new):
            # the parameter, and the point itself (at a fold p is quadratic in the arclength: both are needed)
            du = new[0] - old[0]
            return abs(par(new[0]) - par(old[0])) <= ptol and math.sqrt(_wdot(W, du, du)) <= 1e-9

        _, (u, t) = _illinois(f, 0.0, fa, s_b, fb, done)
        return u, t


def _signature(bp: BranchPoint, scale, lo, span):
    """Shift-invariant coordinates of a point: the parameter and the harmonic magnitudes of y1, y2."""
    c = np.abs(bp.orbit.coefficients())[:, :9] / scale
    return np.concatenate([[(bp.parameter - lo) / span], c.ravel()])


def _near_segment(x, a, b, rel=0.2, floor=1e-6):
    """x within rel·|b − a| (or floor) of the segment [a, b], its projection inside it."""
    d = b - a
    L2 = float(np.dot(d, d))
    if L2 == 0:
        return float(np.linalg.norm(x - a)) <= floor
    s = float(np.dot(x - a, d)) / L2
    if s < -0.05 or s > 1.05:
        return False
    return float(np.linalg.norm(x - a - min(max(s, 0.0), 1.0) * d)) <= max(rel * math.sqrt(L2), floor)


def continue_orbit(orbit: PeriodicOrbit, parameter: str, lo: float, hi: float, *, direction: int = 1,
                   points: int = 200, max_points: int | None = None, stability: bool = True, scale: float | None = None,
                   tol: float = DEFAULT_TOLERANCE, max_nodes: int = MAX_NODES, symmetric: bool | None = None,
                   stop=(), road: bool = False, progress=None) -> Branch:
    """Continue a periodic orbit in one coefficient until it leaves [lo, hi], closes, or fails.

    Parameters
    ----------
    orbit : PeriodicOrbit
        The start (its residual is refined below ``tol`` first); its coefficient must lie in [lo, hi].
    parameter : {"Omega", "F0", "tau", "b1", "b2"}
    lo, hi : float
        The range (lo < hi); the branch stops at its ends, with the end point on them exactly.
    direction : {+1, −1}
        Initial direction of the parameter.
    points : int
        The largest step is 1/points of the weighted arclength unit (the whole range, or the
        whole amplitude scale): about ``points`` points on a branch that crosses the range once.
    max_points : int, optional
        Stop after this many points (default 20·points).
    stability : bool
        Compute the Floquet multipliers at every point and detect and locate period doublings,
        torus and symmetry-breaking bifurcations (folds are located either way).
    scale : float, optional
        Amplitude scale of the arclength; it is at least 0.05 and the largest |y| of the start, and it
        grows with the largest |y| met along the branch.
    tol : float
        Residual of Eq. (5) between the nodes every point is refined below.
    symmetric : bool, optional
        Keep the branch in the symmetric orbits y(t + T/2) = −y(t) (only odd harmonics; default:
        whether the start is symmetric and the model stays symmetric along the parameter,
        ``Model.symmetric_in``). The corrector then stays regular at a symmetry-breaking
        pitchfork, which is detected from the multipliers of the full problem.
    stop : sequence of str
        Bifurcation labels after whose first occurrence the continuation stops (end "stop: <label>").
    road : bool
        Only with ``parameter="Omega"``: F0 follows Ω as F0 = A Ω², A = F0/Ω² of the start (a road
        input of fixed amplitude A, as ``qcar.vehicle`` maps it), instead of staying fixed.
    progress : callable, optional
        Called with each new BranchPoint.

    Returns
    -------
    Branch
    """
    allowed = continuation_parameters(orbit.model)
    if parameter not in allowed:
        raise InputError(f"parameter must be one of {', '.join(allowed)}, got {parameter!r}")
    lo, hi = check.interval(f"{parameter} range", lo, hi)
    if parameter == "Omega" and lo <= 0:
        raise InputError(f"the Omega range must lie in Omega > 0, got [{lo:g}, {hi:g}]")
    if parameter == "tau" and lo < 0:
        raise InputError(f"the tau range must lie in tau >= 0, got [{lo:g}, {hi:g}]")
    points = check.integer_at_least("points", points, 4)
    max_points = 20 * points if max_points is None else check.integer_at_least("max_points", max_points, 2)
    if direction not in (1, -1):
        raise InputError(f"direction must be +1 or -1, got {direction!r}")
    if road and parameter != "Omega":
        raise InputError(f"road=True ties F0 to Omega, so the parameter must be Omega, got {parameter!r}")
    # a start within rounding of an end is corrected on that end exactly
    p0 = check.within(f"the start's {parameter}", getattr(orbit.model, parameter), lo, hi)
    road_amplitude = orbit.model.F0 / orbit.model.Omega**2 if road else None
    span = hi - lo
    scale = max(0.05, float(np.max(np.abs(orbit.values))), 0.0 if scale is None else check.positive("scale", scale))
    if symmetric is None:   # kept symmetric only where the model is: a term even in y breaks the symmetry
        symmetric = is_symmetric(orbit) and orbit.model.symmetric_in(parameter)
    symmetric = bool(symmetric)
    pr = _OrbitProblem(orbit.model, orbit.multiple, parameter, orbit.nodes, scale, span, symmetric, road_amplitude)
    cont = _Continuer(pr, h=0.25 / points, h_max=1.0 / points, h_min=1e-7 / points, tol=tol, max_nodes=max_nodes,
                      stability=stability)
    branch = Branch(parameter, symmetric=symmetric)
    with one_blas_thread():
        u = pr.project(pr.vector(orbit))
        u[-1] = p0
        W = pr.weights(u)
        e = np.zeros(u.size)
        e[-1] = 1.0 / math.sqrt(W[-1])
        u, _, J = _correct(pr, u, e, W)          # at the start's own coefficient (natural parameter)
        t = _initial_tangent(J, W, -1, direction, pr.subspace())
        u, t, _ = cont.refined(u, t)
        s = 0.0
        here = cont.point(u, t, s)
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
                bound = lo if p_new < lo else hi
                loc = cont.locate(u, t, u_new, lambda uu, tt, b=bound: pr.parameter(uu) - b, span)
                if loc is not None:         # the end point, moved from within 1e-11 of the range onto the bound
                    ub, tb = _on_bound(pr, *loc, bound)
                    for bp in _between(cont, branch.points[-1], u, t, ub, tb, s, _wdot(pr.weights(u), t, ub - u)):
                        branch.points.append(bp)
                        if progress:
                            progress(bp)
                branch.end = "range"
                break
            new = cont.point(u_new, t_new, s + h, orbit=orb_new)
            stopped = None
            for bp in _between(cont, branch.points[-1], u, t, u_new, t_new, s, h, new):
                branch.points.append(bp)
                if progress:
                    progress(bp)
                if bp.bifurcation in stop:
                    stopped = bp.bifurcation
                    break
            if stopped:
                branch.end = f"stop: {stopped}"
                break
            s += h
            # the amplitude scale follows the largest state met, so a branch started small is not over-resolved
            size = float(np.max(np.abs(u_new[:-1])))
            if size > pr.scale:
                pr.scale = size
                t_new = t_new / math.sqrt(_wdot(pr.weights(u_new), t_new, t_new))
            sig = [_signature(bp, pr.scale, lo, span) for bp in (branch.points[0], branch.points[-2], new)]
            if len(branch.points) > 4 and _near_segment(*sig, rel=0.05, floor=1e-9):
                branch.closed = True
                branch.end = "closed"
                break
            u, t = u_new, t_new
    return branch


def _on_bound(pr, u, t, bound):
    """A located end point (u, t) moved onto its bound exactly.

    Located, the end lies within LOCATE_TOLERANCE of the range from the bound; corrected with the
    parameter held at the bound (natural parameter), it lies on it, so that a branch ends on its range's
    end and its last orbit starts another continuation there.  Where that correction fails (a fold on
    the bound), the point as located.
    """
    v = u.copy()
    v[-1] = bound
    W = pr.weights(v)
    e = np.zeros(v.size)
    e[-1] = 1.0 / math.sqrt(W[-1])
    try:
        v, _, J = _correct(pr, v, e, W)
        v[-1] = bound               # the constraint holds it there to rounding: exactly
        return v, _tangent(J, W, t, pr.subspace())
    except (ConvergenceFailure, np.linalg.LinAlgError):
        return u, t


def _between(cont, prev: BranchPoint, u, t, u_new, t_new, s, h, new=None):
    """The located bifurcations between prev (at u, t) and the new point, in order, then the new point.

    A multiplier crossing whose location fails (a trial point between the brackets does not correct onto the
    branch, as near a fold the step straddles) is not reported: a located point or none, never a guess."""
    pr = cont.problem
    new = new if new is not None else cont.point(u_new, t_new, s + h)
    found = []
    W = pr.weights(u)
    span = pr.span
    if np.sign(t[-1]) != np.sign(t_new[-1]) and t[-1] != 0:
        loc = cont.locate(u, t, u_new, lambda uu, tt: float(tt[-1]), span)
        if loc is not None:
            found.append(("fold", loc))
    for kind in _test_functions(prev, new):
        def test(uu, tt, kind=kind):
            return _multiplier_test(kind, floquet_multipliers(pr.orbit(uu), tol=_FLOQUET_TOL))
        try:
            loc = cont.locate(u, t, u_new, test, span)
        except (ConvergenceFailure, np.linalg.LinAlgError):
            loc = None      # a trial between the brackets did not correct onto the branch: left unlocated
        if loc is not None:
            found.append((kind, loc))
    out = []
    for kind, (ub, tb) in sorted(found, key=lambda kv: _wdot(W, t, kv[1][0] - u)):
        orb = pr.orbit(ub)
        fl = floquet_multipliers(orb, tol=_FLOQUET_TOL) if cont.stability else None
        out.append(BranchPoint(pr.parameter(ub), orb, fl, kind, float(tb[-1]), s + _wdot(W, t, ub - u)))
    out.append(new)
    return out


def switch_branch(bp: BranchPoint, parameter: str, lo: float, hi: float, *, offset: float = 1e-3, **kw) -> Branch:
    """The branch of asymmetric orbits born at a symmetry-breaking point, continued away from it.

    At the pitchfork the collocation Jacobian has an antisymmetric null vector φ (even harmonics);
    the first point is corrected from the orbit + offset·scale·φ on the hyperplane that fixes that
    displacement, and continued (without the symmetry) in the direction in which the coefficient
    moves away from the pitchfork.  Its mirror image −y(t + T/2) is the other half, not computed.

    Parameters
    ----------
    bp : BranchPoint
        A point labelled "symmetry-breaking".
    parameter, lo, hi :
        As for :func:`continue_orbit`; ``kw`` are passed on to it.
    offset : float
        Size of the first displacement, relative to the orbit's largest |y|.

    Returns
    -------
    Branch
    """
    def antisymmetric(null):
        phi = null - _odd_part(null)            # the antisymmetric direction (even harmonics)
        if not np.any(phi):
            raise ConvergenceFailure("no antisymmetric null vector at this point")
        return phi

    return _switch(bp.orbit, antisymmetric, parameter, lo, hi, offset, kw)


def _switch(orbit, direction_of, parameter, lo, hi, offset, kw) -> Branch:
    """Leave ``orbit`` along ``direction_of(null vector)`` of its collocation Jacobian (the new branch's direction
    at a branch point): the first point corrected on the hyperplane that fixes that displacement, then continued
    without the symmetry, the way the coefficient moved."""
    n = orbit.nodes
    scale = max(0.05, float(np.max(np.abs(orbit.values))))
    with one_blas_thread():
        col = _Collocation(orbit.model, orbit.multiple, n)
        _, _, vt = np.linalg.svd(col.jacobian(orbit.values))
        phi = direction_of(vt[-1].reshape(2, n))
        phi = phi / np.max(np.abs(phi))
        road = kw.get("road", False)
        pr = _OrbitProblem(orbit.model, orbit.multiple, parameter, n, scale, hi - lo, symmetric=False,
                           road=orbit.model.F0 / orbit.model.Omega**2 if road else None)
        u0 = pr.vector(orbit)
        d = np.concatenate([phi.ravel(), [0.0]])
        W = pr.weights(u0)
        u = _switched(pr, u0 + offset * scale * d, d / math.sqrt(_wdot(W, d, d)), W)
    start = pr.orbit(u)
    p0, p1 = float(getattr(orbit.model, parameter)), float(getattr(start.model, parameter))
    direction = 1 if p1 >= p0 else -1
    return continue_orbit(start, parameter, lo, hi, direction=direction, symmetric=False, **kw)


def _switched(pr, u, d, W):
    """The first point of a switched branch, corrected on the hyperplane through ``u`` normal to ``d``; a corrector
    that wanders out of the model's domain (Ω ≤ 0, τ < 0 on its way) has not converged."""
    try:
        return _correct(pr, u, d, W)[0]
    except InputError as exc:
        raise ConvergenceFailure(f"the corrector left the model's domain ({exc})") from None


def doubled(orbit: PeriodicOrbit) -> PeriodicOrbit:
    """The same orbit seen over two of its periods: period multiple 2m, 2N + 1 nodes (exact trigonometric
    interpolation of the N-node orbit; its harmonics are the even ones of the new base frequency)."""
    n2 = 2 * orbit.nodes + 1
    t = 2 * orbit.period * np.arange(n2) / n2
    return PeriodicOrbit(model=orbit.model, multiple=2 * orbit.multiple, values=orbit.evaluate(t),
                         residual=orbit.residual)


def switch_period_doubling(bp: BranchPoint, parameter: str, lo: float, hi: float, *, offset: float = 1e-3,
                           **kw) -> Branch:
    """The branch of period-2 orbits born at a period-doubling point, continued away from it.

    At the flip the orbit, seen over two periods (:func:`doubled`, period multiple 2m), has a collocation Jacobian
    with a null vector φ that changes sign after one period of the orbit: the Floquet eigenvector of the −1
    multiplier, with only the odd harmonics of the doubled frequency (half the orbit's). The first point is
    corrected from the doubled orbit + offset·scale·φ on the hyperplane that fixes that displacement, then
    continued (period multiple 2m, its own multipliers; the next doubling on it is detected like the first) in
    the direction in which the coefficient moves away from the flip. Its shift by one period, y(t + T), is the
    same orbit at the other phase, not computed.

    Parameters
    ----------
    bp : BranchPoint
        A point labelled "period-doubling".
    parameter, lo, hi :
        As for :func:`continue_orbit`; ``kw`` are passed on to it.
    offset : float
        Size of the first displacement, relative to the orbit's largest |y|.

    Returns
    -------
    Branch
        Its points' orbits have period multiple twice that of ``bp``.
    """
    if bp.bifurcation != "period-doubling":
        raise InputError(f"a period-2 branch starts at a period-doubling point, not at a {bp.bifurcation!r} one")
    def flip(null):
        phi = _odd_part(null)       # the flip direction: anti-periodic, odd harmonics of the doubled frequency
        if float(np.max(np.abs(phi))) < 0.5 * float(np.max(np.abs(null))):
            raise ConvergenceFailure("the null vector at this point is not anti-periodic: not a flip")
        return phi

    return _switch(doubled(bp.orbit), flip, parameter, lo, hi, offset, kw)
