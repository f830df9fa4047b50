"""Two-parameter continuation of the folds of a frequency response, and the cusp where they meet.

The folds solve the extended (Moore–Spence) system R = 0, R_Y V = 0, ⟨c, V⟩ = 1 of
``qcar.orbits.continuation``'s docstring, continued in (Ω, F0) (or any two coefficients) by the
engine of ``qcar.orbits.arclength``; :func:`follow_cusp` follows the cusp in a third coefficient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits.arclength import _correct, _Problem, _tangent, _wdot
from qcar.orbits.branches import BranchPoint, _Continuer
from qcar.orbits.fourier import (MAX_NODES, ConvergenceFailure, PeriodicOrbit, _Collocation, _state_jacobian,
                                 off_grid_residual, one_blas_thread)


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
