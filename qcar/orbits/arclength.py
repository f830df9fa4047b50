"""The generic pseudo-arclength engine of ``qcar.orbits.continuation``: tangent, corrector, bracketing.

A problem is n equations G(u) = 0 in n + 1 unknowns with its Jacobian and the arclength weights
(:class:`_Problem`); the engine knows nothing of orbits.  Keller's predictor–corrector: from a
point u with unit tangent t (the null vector of G_u, oriented as before), the predictor u + h t
is corrected by Newton's method on G(u) = 0, ⟨t, u − (u_prev + h t)⟩_W = 0.  Located points
(folds, multiplier crossings) are bracketed and refined by the Illinois iteration (:func:`_illinois`).
See ``qcar.orbits.continuation`` for the method and its references.
"""

from __future__ import annotations

import math

import numpy as np

from qcar.orbits.fourier import ConvergenceFailure

_NEWTON_TOL = 1e-11      # corrector: weighted step size
_NEWTON_MAXIT = 8
_RESIDUAL_FLOOR = 1e-11  # residual at which a corrector is accepted without its (ill-conditioned) last step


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


def _illinois(f, a, fa, b, fb, done, maxit=60, misses=0):
    """A root of f in [a, b] (fa·fb < 0) by the Illinois method.

    ``f(x) -> (value, extra)``; ``done(extra_old, extra_new)`` stops the iteration (extra_old None
    at the first trial).  Returns (x, extra) of the last trial.  With ``misses`` > 0, a trial whose
    value is not finite (its point could not be computed) is replaced by the bracket's midpoint, up to
    ``misses`` times in a row; then (x, extra) of the last successful trial ((None, None) before any).
    """
    side = 0
    extra_old = None
    missed = 0
    last = (None, None)
    for _ in range(maxit):
        x = (a * fb - b * fa) / (fb - fa) if missed == 0 else 0.5 * (a + b)
        fx, extra = f(x)
        if misses and not np.isfinite(fx):
            missed += 1
            if missed > misses:
                return last
            continue
        missed = 0
        last = (x, extra)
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
