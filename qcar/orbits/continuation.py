"""Pseudo-arclength continuation of the periodic orbits of Eq. (5), their bifurcations and their folds.

A branch is a curve of solutions u = (Y, p) of the collocation equations R(Y; p) = 0 of
``qcar.orbits.fourier`` (2N equations, 2N + 1 unknowns) in one coefficient p ∈ {Ω, F0, τ, b1, b2}.
It is followed by Keller's pseudo-arclength method: from a point u with unit tangent t (the
null vector of [R_Y R_p], oriented as before), the predictor u + h t is corrected by Newton's
method on

    R(u) = 0,   ⟨t, u − (u_prev + h t)⟩_W = 0,

with the analytic Jacobian.  ⟨·,·⟩_W weighs the state by its amplitude scale and the parameter
by its range, so that one unit of arclength is "the whole range" or "the whole amplitude".  The
step h adapts to the Newton iterations and to the turn of the tangent.  Turning points (folds)
are passed like any other point.  After every point the discretisation is checked (the residual
of Eq. (5) between the nodes, ``off_grid_residual``) and the number of nodes doubled if needed.

Bifurcations along a branch, from the Floquet multipliers (``qcar.orbits.floquet``) and the
tangent:

* **fold**: the parameter component of the tangent changes sign (a real multiplier passes +1 at
  the turning point);
* **symmetry-breaking**: a real multiplier passes +1 without a turning point (Eq. (5) is
  invariant under y(t) → −y(t + π/Ω), and its symmetric orbits lose stability this way);
* **period-doubling**: a real multiplier passes −1;
* **torus**: a complex pair crosses the unit circle.

Each is located by the Illinois (modified regula falsi) iteration on a test function of the
arclength between the two points that bracket it — the tangent's parameter component for a
fold, μ − 1, μ + 1 or |μ| − 1 for the multiplier that crossed — every trial point corrected
onto the branch, until the parameter is fixed to 1e-11 of its range (well inside the 1e-8 the
tests ask for).

Two-parameter fold continuation (:func:`fold_curve`, :func:`cusp`): the folds of a frequency
response are solutions of the extended (Moore–Spence) system

    R(Y; Ω, F0) = 0,   R_Y(Y; Ω, F0) V = 0,   ⟨c, V⟩ = 1,

continued by the same method in (Ω, F0).  Its second-derivative block ∂(R_Y V)/∂Y is built
from central differences of the generated Jacobian at the nodes (the field is pointwise, so
this is a diagonal per node and exact for the cubic field up to rounding), and ∂(R_Y V)/∂p by
central differences in p; these enter only Newton's matrix, not the equations.  Along a fold
curve F0 is smallest where the two folds of the frequency response meet: the cusp, at which
the response first becomes multivalued.  The cusp is located as the zero of the F0 component of
the fold curve's tangent.

References
----------
H. B. Keller, Lectures on Numerical Methods in Bifurcation Problems, Springer (1987).
E. L. Allgower, K. Georg, Introduction to Numerical Continuation Methods, SIAM (2003).
W. Govaerts, Numerical Methods for Bifurcations of Dynamical Equilibria, SIAM (2000) (test functions).
K. Engelborghs, T. Luzyanina, D. Roose, ACM TOMS 28 (2002) 1 (DDE-BIFTOOL).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits.floquet import FloquetResult, floquet_multipliers
from qcar.orbits.fourier import (CONTINUATION_PARAMETERS, DEFAULT_TOLERANCE, MAX_NODES, ConvergenceFailure,
                                 PeriodicOrbit, _Collocation, _resample, _state_jacobian, more_nodes,
                                 off_grid_residual, one_blas_thread)

__all__ = ["BranchPoint", "Branch", "continue_orbit", "switch_branch", "is_symmetric", "FoldPoint", "FoldCurve",
           "fold_curve", "follow_cusp", "BIFURCATIONS"]

BIFURCATIONS = ("fold", "symmetry-breaking", "period-doubling", "torus")
"""Labels a branch point can carry."""

LOCATE_TOLERANCE = 1e-11
"""Bifurcations are located until the parameter moves by less than this fraction of its range."""

_COS_MIN = 0.97          # successive tangents turn by at most ~14 degrees
_NEWTON_TOL = 1e-11      # corrector: weighted step size
_NEWTON_MAXIT = 8
_RESIDUAL_FLOOR = 1e-11  # residual at which a corrector is accepted without its (ill-conditioned) last step
_FLOQUET_TOL = 1e-12     # located points: multipliers refined to this


# ------------------------------------------------------------------ generic pseudo-arclength engine

class _Problem:
    """A system G(u) = 0 of n equations in n + 1 unknowns, with its Jacobian and the arclength weights."""

    def residual(self, u):
        raise NotImplementedError

    def jacobian(self, u):
        raise NotImplementedError

    def weights(self, u):
        raise NotImplementedError

    def parameter(self, u) -> float:
        raise NotImplementedError

    def subspace(self):
        """(B, E): orthonormal bases of the invariant subspace of the unknowns and of the equations in which
        the corrector and the tangent are solved, or None (the whole space)."""
        return None

    def project(self, v):
        """v orthogonally projected onto the invariant subspace (identity without one)."""
        sp = self.subspace()
        return v if sp is None else sp[0] @ (sp[0].T @ v)


def _wdot(W, a, b):
    return float(np.sum(W * a * b))


def _tangent(J, W, prev, space=None):
    """Unit (W-norm) null vector of J (n × (n+1)), oriented along ``prev`` (bordered solve, in ``space``)."""
    rhs = np.zeros(J.shape[0] + 1 if space is None else space[1].shape[1] + 1)
    rhs[-1] = 1.0
    if space is None:
        t = np.linalg.solve(np.vstack([J, W * prev]), rhs)
    else:
        B, E = space
        t = B @ np.linalg.solve(np.vstack([E.T @ J @ B, (W * prev) @ B]), rhs)
    t /= math.sqrt(_wdot(W, t, t))
    return t if _wdot(W, t, prev) >= 0 else -t


def _initial_tangent(J, W, index, sign, space=None):
    """Null vector of J whose component ``index`` has the sign ``sign`` (the parameter's direction)."""
    e = np.zeros(J.shape[1])
    e[index] = 1.0
    return _tangent(J, W, e * sign, space)


def _correct(problem, u_pred, t, W):
    """Newton on G(u) = 0, ⟨t, u − u_pred⟩_W = 0. Returns (u, iterations, J at u)."""
    u = u_pred.copy()
    Wt = W * t
    for it in range(1, _NEWTON_MAXIT + 1):
        G = problem.residual(u)
        g = float(np.dot(Wt, u - u_pred))
        J = problem.jacobian(u)
        # at a branch point the bordered matrix is singular and the Newton step cannot shrink below
        # cond·eps: a point whose equations hold to rounding is accepted before taking that step
        if it > 2 and float(np.max(np.abs(G))) <= _RESIDUAL_FLOOR and abs(g) <= _RESIDUAL_FLOOR:
            return u, it, J
        space = problem.subspace()
        try:
            if space is None:
                du = np.linalg.solve(np.vstack([J, Wt]), -np.concatenate([G, [g]]))
            else:
                B, E = space
                du = B @ np.linalg.solve(np.vstack([E.T @ J @ B, Wt @ B]), -np.concatenate([E.T @ G, [g]]))
        except (ValueError, np.linalg.LinAlgError):
            raise ConvergenceFailure("singular corrector matrix") from None
        if not np.all(np.isfinite(du)):
            raise ConvergenceFailure("corrector diverged")
        u = u + du
        if math.sqrt(_wdot(W, du, du)) <= _NEWTON_TOL:
            return u, it, problem.jacobian(u)
    raise ConvergenceFailure("corrector did not converge")


def _illinois(f, a, fa, b, fb, done, maxit=60):
    """A root of f in [a, b] (fa·fb < 0) by the Illinois method.

    ``f(x) -> (value, extra)``; ``done(extra_old, extra_new)`` stops the iteration (extra_old None
    at the first trial).  Returns (x, extra) of the last trial.
    """
    side = 0
    extra_old = None
    for _ in range(maxit):
        x = (a * fb - b * fa) / (fb - fa)
        fx, extra = f(x)
        if fx == 0 or (extra_old is not None and done(extra_old, extra)):
            return x, extra
        extra_old = extra
        if np.sign(fx) == np.sign(fb):
            b, fb = x, fx
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = x, fx
            if side == 1:
                fb /= 2
            side = 1
    return x, extra


# ------------------------------------------------------------------ orbit branches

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
    if kind == "period-doubling":
        real = m[m.imag == 0.0].real
        return float(real[np.argmin(np.abs(real + 1))] + 1) if real.size else float("nan")
    if kind == "symmetry-breaking":
        real = m[m.imag == 0.0].real
        return float(real[np.argmin(np.abs(real - 1))] - 1) if real.size else float("nan")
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
            if orbit.residual <= self.tol:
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
        whether the start is symmetric). The corrector then stays regular at a symmetry-breaking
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
    if parameter not in CONTINUATION_PARAMETERS:
        raise InputError(f"parameter must be one of {', '.join(CONTINUATION_PARAMETERS)}, got {parameter!r}")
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
    symmetric = is_symmetric(orbit) if symmetric is None else bool(symmetric)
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
    """The located bifurcations between prev (at u, t) and the new point, in order, then the new point."""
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
        loc = cont.locate(u, t, u_new, test, span)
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
    orbit = bp.orbit
    n = orbit.nodes
    scale = max(0.05, float(np.max(np.abs(orbit.values))))
    with one_blas_thread():
        col = _Collocation(orbit.model, orbit.multiple, n)
        _, _, vt = np.linalg.svd(col.jacobian(orbit.values))
        phi = vt[-1].reshape(2, n)
        phi = phi - _odd_part(phi)              # the antisymmetric direction (even harmonics)
        if not np.any(phi):
            raise ConvergenceFailure("no antisymmetric null vector at this point")
        phi /= np.max(np.abs(phi))
        road = kw.get("road", False)
        pr = _OrbitProblem(orbit.model, orbit.multiple, parameter, n, scale, hi - lo, symmetric=False,
                           road=orbit.model.F0 / orbit.model.Omega**2 if road else None)
        u0 = pr.vector(orbit)
        d = np.concatenate([phi.ravel(), [0.0]])
        W = pr.weights(u0)
        u, _, _ = _correct(pr, u0 + offset * scale * d, d / math.sqrt(_wdot(W, d, d)), W)
    start = pr.orbit(u)
    p0, p1 = float(getattr(orbit.model, parameter)), float(getattr(start.model, parameter))
    direction = 1 if p1 >= p0 else -1
    return continue_orbit(start, parameter, lo, hi, direction=direction, symmetric=False, **kw)


# ------------------------------------------------------------------ two-parameter fold continuation

class _FoldProblem(_Problem):
    """u = (Y, V, p1, p2): R = 0, R_Y V = 0, ⟨c, V⟩ = 1, continued in the coefficients (p1, p2)."""

    def __init__(self, model, multiple, names, n, scale, spans, c):
        self.model, self.multiple, self.names, self.n = model, multiple, names, n
        self.scale, self.spans, self.c = scale, spans, c

    def model_at(self, u) -> Model:
        return self.model.replace(**{self.names[0]: float(u[-2]), self.names[1]: float(u[-1])})

    def split(self, u):
        m = 2 * self.n
        return u[:m].reshape(2, self.n), u[m:2 * m].reshape(2, self.n)

    def residual(self, u):
        Y, V = self.split(u)
        col = _Collocation(self.model_at(u), self.multiple, self.n)
        return np.concatenate([col.residual(Y).ravel(), col.jacobian_action(Y, V).ravel(),
                               [float(np.dot(self.c, V.ravel())) - 1.0]])

    def jacobian(self, u):
        Y, V = self.split(u)
        n, m = self.n, 2 * self.n
        model = self.model_at(u)
        col = _Collocation(model, self.multiple, n)
        JY = col.jacobian(Y)
        H = _second_derivative(col, Y, V)
        cols_p = []
        for k, name in enumerate(self.names):
            dR = col.parameter_derivative(Y, name).ravel()
            h = 1e-6 * max(1.0, abs(float(u[-2 + k])))
            up, um = u.copy(), u.copy()
            up[-2 + k] += h
            um[-2 + k] -= h
            cp = _Collocation(self.model_at(up), self.multiple, n)
            cm = _Collocation(self.model_at(um), self.multiple, n)
            dJV = (cp.jacobian_action(Y, V) - cm.jacobian_action(Y, V)).ravel() / (2 * h)
            cols_p.append(np.concatenate([dR, dJV, [0.0]]))
        J = np.zeros((2 * m + 1, 2 * m + 2))
        J[:m, :m] = JY
        J[m:2 * m, :m] = H
        J[m:2 * m, m:2 * m] = JY
        J[2 * m, m:2 * m] = self.c
        J[:, -2] = cols_p[0]
        J[:, -1] = cols_p[1]
        return J

    def weights(self, u):
        m = 2 * self.n
        w = np.empty(u.size)
        w[:m] = 1.0 / (self.n * self.scale**2)
        w[m:2 * m] = 1e-4 / self.n * float(np.dot(self.c, self.c))
        w[-2] = 1.0 / self.spans[0]**2
        w[-1] = 1.0 / self.spans[1]**2
        return w

    def parameter(self, u):
        return float(u[-1])

    def renormalise(self, u, t):
        """V scaled to unit length and c = V: the normalisation ⟨c, V⟩ = 1 follows the null vector as it turns
        (with c fixed, V would grow without bound where it turns away from c, as it does near a cusp)."""
        m = 2 * self.n
        nv = float(np.linalg.norm(u[m:2 * m]))
        u = u.copy()
        u[m:2 * m] /= nv
        self.c = u[m:2 * m].copy()
        t = t.copy()
        t[m:2 * m] /= nv
        W = self.weights(u)
        return u, _tangent(self.jacobian(u), W, t / math.sqrt(_wdot(W, t, t)))

    def orbit(self, u) -> PeriodicOrbit:
        Y, _ = self.split(u)
        orb = PeriodicOrbit(self.model_at(u), self.multiple, Y.copy())
        return PeriodicOrbit(orb.model, orb.multiple, orb.values, off_grid_residual(orb))


def _second_derivative(col: _Collocation, Y, V):
    """∂(R_Y V)/∂Y (2N × 2N) from central differences of the generated Jacobian at each node."""
    n = col.n
    Yd = col.delayed(Y)
    Vd = col.delayed(V)
    Z = np.concatenate([Y, Yd])                 # (4, N): y1, y2, y1(t−τ), y2(t−τ) at the nodes
    G = np.zeros((2, 4, n))                     # G[c, k] = ∂/∂z_k (Jy[c]·V + Jyd[c]·Vd)
    for k in range(4):
        h = 1e-5 * np.maximum(1.0, np.abs(Z[k]))
        Zp, Zm = Z.copy(), Z.copy()
        Zp[k] += h
        Zm[k] -= h
        Jyp, Jydp = _state_jacobian(col.model, Zp[:2], Zp[2:], col.t)
        Jym, Jydm = _state_jacobian(col.model, Zm[:2], Zm[2:], col.t)
        dJy, dJyd = (Jyp - Jym) / (2 * h), (Jydp - Jydm) / (2 * h)
        G[:, k] = np.einsum("ckn,kn->cn", dJy, V) + np.einsum("ckn,kn->cn", dJyd, Vd)
    H = np.zeros((2 * n, 2 * n))
    for c in range(2):
        for k in range(2):
            blk = -G[c, 2 + k][:, None] * col.S
            blk[np.diag_indices(n)] -= G[c, k]
            H[c * n:(c + 1) * n, k * n:(k + 1) * n] = blk
    return H


@dataclass(frozen=True)
class FoldPoint:
    """A point of a fold curve: the orbit at the fold, and the two coefficients.

    Attributes
    ----------
    omega, F0 : float
        The coefficients (F0 stands for the second one, whichever it is).
    orbit : PeriodicOrbit
    tangent_F0 : float
        Second-coefficient component of the fold curve's unit tangent.
    extremum : str or None
        At a located extremum of the second coefficient along the fold curve: "cusp" (the curve's
        projection on the (Ω, F0) plane turns back on itself: two folds meet) or "isola" (a smooth
        extremum: a pair of folds is born away from the others, an isola or a new loop).
    """

    omega: float
    F0: float
    orbit: PeriodicOrbit
    tangent_F0: float
    extremum: str | None = None
    state: np.ndarray = field(default=None, repr=False, compare=False)
    tangent: np.ndarray = field(default=None, repr=False, compare=False)
    problem: object = field(default=None, repr=False, compare=False)


@dataclass
class FoldCurve:
    """A fold curve in (p1, p2) in continuation order (``points``), with the cusp if one was met."""

    names: tuple
    points: list = field(default_factory=list)
    cusp: FoldPoint | None = None
    end: str = ""


def _null_vector(J_Y):
    """Unit right null vector of a (numerically) singular square matrix (smallest singular vector)."""
    _, _, vt = np.linalg.svd(J_Y)
    return vt[-1]


def _projected_direction(pr, t):
    d = np.array([t[-2] / pr.spans[0], t[-1] / pr.spans[1]])
    n = float(np.linalg.norm(d))
    return d / n if n > 0 else d


def _run_fold_curve(pr, u, t, lo, hi, points, stop_at_cusp):
    cont = _Continuer(pr, h=0.25 / points, h_max=1.0 / points, h_min=1e-7 / points, tol=np.inf,
                      max_nodes=MAX_NODES, stability=False)
    curve = FoldCurve(pr.names)

    def fp(uu, tt, extremum=None):
        return FoldPoint(float(uu[-2]), float(uu[-1]), pr.orbit(uu), float(tt[-1]), extremum, uu.copy(), tt.copy(),
                         pr)

    curve.points.append(fp(u, t))
    for _ in range(10 * points):
        try:
            u_new, t_new, _ = cont.step(u, t)
        except ConvergenceFailure as exc:
            curve.end = str(exc)
            break
        if not lo <= u_new[-1] <= hi:
            curve.end = "range"
            break
        if np.sign(t_new[-1]) != np.sign(t[-1]):
            loc = cont.locate(u, t, u_new, lambda uu, tt: float(tt[-1]), hi - lo)
            if loc is not None:
                turn = float(np.dot(_projected_direction(pr, t), _projected_direction(pr, t_new)))
                curve.cusp = fp(*loc, extremum="cusp" if turn < 0 else "isola")
                curve.points.append(curve.cusp)
                if stop_at_cusp:
                    curve.end = "cusp"
                    break
        curve.points.append(fp(u_new, t_new))
        u, t = pr.renormalise(u_new, t_new)
    else:
        curve.end = "max points"
    return curve


def fold_curve(fold: BranchPoint, *, second: str = "F0", lo: float = 0.0, hi: float | None = None,
               direction: int = -1, points: int = 100, stop_at_cusp: bool = True,
               omega_span: float = 1.0, scale: float | None = None) -> FoldCurve:
    """Continue a fold of a frequency response (a BranchPoint labelled "fold") in (Ω, ``second``).

    Parameters
    ----------
    fold : BranchPoint
        A located fold of a branch continued in Ω.
    second : str
        The second coefficient (default F0).
    lo, hi : float
        Range of the second coefficient (default [0, 4·its value at the fold]).
    direction : {−1, +1}
        Initial direction of the second coefficient (−1: towards smaller F0, where the cusp is).
    points : int
        About this many points per unit of weighted arclength (at most 10·points are taken).
    stop_at_cusp : bool
        Stop at the first extremum of the second coefficient (the cusp), located.
    omega_span : float
        Arclength scale of Ω.

    Returns
    -------
    FoldCurve
    """
    orbit = fold.orbit
    model = orbit.model
    p2 = float(getattr(model, second))
    hi = 4 * max(abs(p2), 1e-3) if hi is None else hi
    lo, hi = check.interval(f"{second} range", lo, hi)
    p2 = check.within(f"the fold's {second}", p2, lo, hi)
    n = orbit.nodes
    scale = max(0.05, float(np.max(np.abs(orbit.values)))) if scale is None else scale
    with one_blas_thread():
        col = _Collocation(model, orbit.multiple, n)
        V = _null_vector(col.jacobian(orbit.values))
        pr = _FoldProblem(model, orbit.multiple, ("Omega", second), n, scale, (omega_span, hi - lo), V.copy())
        u = np.concatenate([orbit.values.ravel(), V, [model.Omega, p2]])
        W = pr.weights(u)
        e = np.zeros(u.size)
        e[-1] = direction
        u, _, J = _correct(pr, u, _tangent(pr.jacobian(u), W, e), W)
        t = _tangent(J, W, e)
        return _run_fold_curve(pr, u, t, lo, hi, points, stop_at_cusp)


def follow_cusp(cusp: FoldPoint, parameter: str, values, *, points: int = 100) -> list:
    """The cusp (or isola birth) of ``cusp``'s fold curve at each value of a third coefficient, in order.

    From the previous one, each is corrected onto the fold curve of the next value on the hyperplane
    through it normal to its tangent, then the fold curve is followed towards smaller F0 to its
    extremum, located (a continuation of the codimension-two point by its fold curves).

    Parameters
    ----------
    cusp : FoldPoint
        A located extremum (``extremum`` not None) of a fold curve.
    parameter : {"tau", "b1", "b2", "lam", "alpha", "beta"}
        The third coefficient.
    values : sequence of float
        Its values, in the order to follow them (start near the cusp's own).

    Returns
    -------
    list of FoldPoint or None
        None where the cusp was lost (the correction or the fold curve failed).
    """
    out = []
    prev = cusp
    for v in values:
        pr0 = prev.problem
        pr = _FoldProblem(pr0.model.replace(**{parameter: float(v)}), pr0.multiple, pr0.names, pr0.n, pr0.scale,
                          pr0.spans, pr0.c.copy())
        lo, hi = 0.0, prev.F0 + pr0.spans[1]
        try:
            with one_blas_thread():
                W = pr.weights(prev.state)
                u, _, J = _correct(pr, prev.state, prev.tangent, W)
                t = _tangent(J, W, prev.tangent)
                if t[-1] > 0:           # head for smaller F0
                    t = -t
                curve = _run_fold_curve(pr, u, t, lo, hi, points, True)
        except (ConvergenceFailure, InputError, np.linalg.LinAlgError):
            out.append(None)
            continue
        if curve.cusp is None:
            out.append(None)
            continue
        out.append(curve.cusp)
        prev = curve.cusp
    return out
