"""Rightmost characteristic roots of Eq. (9): Chebyshev pseudospectral collocation refined by Newton.

The infinitesimal generator of the DDE's solution semigroup on C([−τ, 0], R²) is discretised by
Chebyshev collocation (Breda, Maset & Vermiglio 2005; DDE-BIFTOOL's method); its rightmost eigenvalues are
refined by Newton's method on p(μ) and accepted once two successive discretisations (N, 2N) agree.  See the
``qcar.stability`` docstring for the method in full.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qcar import validation as check
from qcar.errors import InputError
from qcar.limits import one_blas_thread
from qcar.model import Model, as_model, call
from qcar.stability.characteristic import _dp, _fns, _p

_NEWTON_MAXIT = 100
_FIRST_NODES = 24
_MAX_NODES = 384


class RootsNotConverged(InputError):
    """:func:`rightmost_roots` found no two successive discretisations that agree (up to ``_MAX_NODES`` nodes).

    An :class:`InputError` like any other; a caller that knows the model's physical origin (a vehicle) catches it
    to say so in its own units. ``model`` and ``count`` are what was asked, ``nodes`` the last discretisation tried.
    """

    def __init__(self, message: str, model: Model, count: int, nodes: int):
        super().__init__(message)
        self.model, self.count, self.nodes = model, count, nodes


@dataclass(frozen=True)
class RootsResult:
    """Rightmost characteristic roots of Eq. (9).

    Attributes
    ----------
    roots : ndarray of complex
        Sorted by decreasing real part; a complex pair is listed as both
        conjugates, the one with positive imaginary part first.
    residuals : ndarray of float
        |p(μ)| at each root (generated quasi-polynomial).
    nodes : int
        Chebyshev intervals N of the accepted discretisation (0: exact quadratic).
    """

    roots: np.ndarray
    residuals: np.ndarray
    nodes: int = 0

    @property
    def spectral_abscissa(self) -> float:
        """Largest real part among the roots."""
        return float(self.roots.real.max())

    @property
    def unstable(self) -> int:
        """How many of the listed roots have Re μ > 0."""
        return int(np.count_nonzero(self.roots.real > 0))


def chebyshev_differentiation(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev differentiation matrix on the n + 1 extremal points x_j = cos(jπ/n).

    Returns
    -------
    D, x : ndarray
        (n+1, n+1) matrix with (D f)(x_j) ≈ f'(x_j), and the nodes (x_0 = 1).

    References
    ----------
    Trefethen, Spectral Methods in MATLAB (2000), program ``cheb``.
    """
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))     # rows of a differentiation matrix annihilate constants
    return D, x


def generator_matrix(model: Model, nodes=_FIRST_NODES) -> np.ndarray:
    """Pseudospectral (Chebyshev collocation) discretisation of the DDE's infinitesimal generator.

    Parameters
    ----------
    model : Model
        Gains b1, b2, delay τ (> 0), damping α and feedback sign (λ, β, F0, Ω do not enter).
    nodes : int
        Number N of Chebyshev intervals; the matrix is 2(N+1) square.

    Returns
    -------
    ndarray
        The matrix whose eigenvalues approximate the roots of Eq. (9).
    """
    model = as_model(model, declared=True)
    if model.tau == 0:
        raise InputError("tau must be > 0 for the pseudospectral generator (tau = 0 is an ODE)")
    m = np.array(call(_fns(model).linearised_matrices, model), dtype=float)
    return _generator(m[:4].reshape(2, 2), m[4:].reshape(2, 2), model.tau, nodes)


def _generator(A0, A1, tau, nodes):
    """The generator's Chebyshev discretisation for y' = A0 y(t) + A1 y(t − τ) (τ > 0), 2×2 blocks."""
    n = check.integer_at_least("nodes", nodes, 2)
    D, _ = chebyshev_differentiation(n)
    # theta = tau (x - 1)/2 maps [-1, 1] onto [-tau, 0], so d/dtheta = (2/tau) d/dx.
    G = np.kron((2.0 / tau) * D, np.eye(2))
    G[:2, :] = 0.0
    G[:2, :2] = A0          # u(0)
    G[:2, -2:] += A1        # u(-tau)
    return G


def _newton(mu, char):
    """Newton's method on p(μ) from each start (``char`` = (p, dp/dμ)); returns (roots, converged)."""
    mu = np.array(mu, dtype=complex)
    done = np.zeros(mu.shape, dtype=bool)
    for _ in range(_NEWTON_MAXIT):
        with np.errstate(all="ignore"):
            step = char[0](mu) / char[1](mu)
        step = np.where(done | ~np.isfinite(step), 0.0, step)
        mu = mu - step
        done |= np.abs(step) <= 1e-12 * np.maximum(1.0, np.abs(mu))
        if done.all():
            break
    return mu, done & np.isfinite(mu)


def _real_pairs(roots, char):
    """Make the set closed under conjugation: snap near-real roots to the axis, add partners."""
    out = []
    for r in roots:
        if abs(r.imag) <= 1e-9 * max(1.0, abs(r)):
            rr, ok = _newton(np.array([r.real + 0j]), char)
            out.append(complex(rr[0].real, 0.0))
        elif r.imag > 0:
            out.append(r)
        else:
            out.append(r.conjugate())
    out = _unique(np.array(out, dtype=complex))
    full = np.concatenate([out, out[out.imag > 0].conjugate()])
    return _sort(full)


def _unique(z, tol=1e-8):
    keep = []
    for r in z:
        if all(abs(r - k) > tol * max(1.0, abs(r)) for k in keep):
            keep.append(r)
    return np.array(keep, dtype=complex)


def _sort(z):
    return z[np.lexsort((-z.imag, -z.real))] if z.size else z


def _truncate(z, count):
    """The first ``count`` roots, plus the partner of a pair that the cut would split."""
    if z.size <= count:
        return z
    k = count
    if z[k - 1].imag > 0 and np.isclose(z[k].real, z[k - 1].real) and np.isclose(z[k], z[k - 1].conjugate()):
        k += 1
    return z[:k]


def _spectral_level(G, char, want):
    with one_blas_thread():
        ev = np.linalg.eigvals(G)
    ev = ev[np.isfinite(ev)]
    ev = ev[np.argsort(-ev.real)][: 3 * want + 8]
    refined, ok = _newton(ev, char)
    # An eigenvalue counts only if it already approximated the root Newton found;
    # otherwise a spurious eigenvalue may have wandered onto a root found twice.
    close = np.abs(refined - ev) <= 1e-5 * np.maximum(1.0, np.abs(refined))
    return _real_pairs(refined[ok & close], char)


def _converged(generator, char, count, failed):
    """The rightmost ``count`` roots once two successive discretisations (N, 2N) agree; ``generator(N)`` gives the
    matrix, ``failed(N)`` the exception raised when N reaches ``_MAX_NODES`` without agreement."""
    prev = None
    nodes = _FIRST_NODES
    while True:
        cur = _spectral_level(generator(nodes), char, count)
        cur_k = _truncate(cur, count)
        if prev is not None and cur_k.size >= count and _same_roots(_truncate(prev, count), cur_k):
            return cur_k, nodes
        if nodes >= _MAX_NODES:
            raise failed(nodes)
        prev, nodes = cur, 2 * nodes


def _same_roots(a, b, tol=1e-9):
    return a.size == b.size and all(np.min(np.abs(b - r)) <= tol * max(1.0, abs(r)) for r in a)


def rightmost_roots(model: Model, count=6) -> RootsResult:
    """The rightmost roots of the characteristic quasi-polynomial, Eq. (9).

    Parameters
    ----------
    model : Model
        Gains b1, b2, delay τ ≥ 0, linear damping α and feedback sign
        (U = ±(b1 y(t−τ) + b2 ẏ(t−τ))); λ, β, F0, Ω do not enter the linearisation.
    count : int, default 6
        How many roots to return.  A complex pair is never split, so one more
        root may be returned; at τ = 0, or b1 = b2 = 0, the equation is a
        quadratic and only its 2 roots are returned.

    Returns
    -------
    RootsResult
        ``roots`` (decreasing real part, conjugates both listed) and
        ``residuals`` (|p(μ)| at each root).

    Raises
    ------
    InputError
        For count < 1; :class:`RootsNotConverged` (an InputError) if two successive discretisations do not
        agree up to N = 384.
    """
    model = as_model(model, declared=True)
    count = check.integer_at_least("count", count, 1)
    b1, b2, tau = model.b1, model.b2, model.tau
    char = (lambda mu: _p(mu, model), lambda mu: _dp(mu, model))
    if tau == 0 or (b1 == 0 and b2 == 0):
        c = np.array(call(_fns(model).quadratic_coefficients_no_delay, model), dtype=float)
        roots, _ = _newton(np.roots(c).astype(complex), char)
        roots = _truncate(_real_pairs(roots, char), count)
        nodes = 0
    else:
        def failed(nodes):
            return RootsNotConverged(f"the characteristic roots did not converge with up to {nodes} Chebyshev "
                                     f"nodes (b1={b1:g}, b2={b2:g}, tau={tau:g}); ask for fewer roots",
                                     model, count, nodes)
        roots, nodes = _converged(lambda n: generator_matrix(model, n), char, count, failed)
    res = np.abs(char[0](roots))
    return RootsResult(roots=roots, residuals=np.asarray(res, dtype=float), nodes=nodes)


def linear_dde_roots(A0, A1, tau: float, count=6) -> RootsResult:
    """The rightmost roots of det(μI − A0 − A1 e^{−μτ}) = 0: the characteristic roots of y' = A0 y + A1 y(t − τ).

    The same method as :func:`rightmost_roots` for any 2×2 linearisation (e.g. about an equilibrium other than
    y = 0, :mod:`qcar.stability.equilibria`); p(μ) is the determinant and p′(μ) = tr(adj M(μ) M′(μ)), with
    M(μ) = μI − A0 − A1 e^{−μτ}.  τ = 0 (or A1 = 0) gives the eigenvalues of A0 + A1.
    """
    A0 = np.asarray(A0, dtype=float).reshape(2, 2)
    A1 = np.asarray(A1, dtype=float).reshape(2, 2)
    tau = check.nonnegative("tau", tau)
    count = check.integer_at_least("count", count, 1)
    eye = np.eye(2)

    def M(mu):
        mu = np.asarray(mu, dtype=complex)[..., None, None]
        return mu * eye - A0 - A1 * np.exp(-mu * tau)

    def p(mu):
        m = M(mu)
        return m[..., 0, 0] * m[..., 1, 1] - m[..., 0, 1] * m[..., 1, 0]

    def dp(mu):
        m = M(mu)
        d = eye + tau * A1 * np.exp(-np.asarray(mu, dtype=complex)[..., None, None] * tau)
        return m[..., 1, 1] * d[..., 0, 0] + m[..., 0, 0] * d[..., 1, 1] - m[..., 0, 1] * d[..., 1, 0] - m[..., 1, 0] * d[..., 0, 1]

    char = (p, dp)
    if tau == 0 or not np.any(A1):
        roots, _ = _newton(np.linalg.eigvals(A0 + A1).astype(complex), char)
        roots, nodes = _truncate(_real_pairs(roots, char), count), 0
    else:
        def failed(nodes):
            return RootsNotConverged(f"the characteristic roots did not converge with up to {nodes} Chebyshev "
                                     f"nodes (tau={tau:g}); ask for fewer roots", None, count, nodes)
        roots, nodes = _converged(lambda n: _generator(A0, A1, tau, n), char, count, failed)
    return RootsResult(roots=roots, residuals=np.abs(p(roots)).astype(float), nodes=nodes)


def unstable_roots_spectral(model: Model) -> int:
    """Number of roots of Eq. (9) with Re μ > 0, from the spectral roots.

    Asks :func:`rightmost_roots` for more roots until one with Re μ ≤ 0 is among them.
    """
    count = 6
    while True:
        r = rightmost_roots(model, count=count)
        if r.roots.size < count or r.roots.real[-1] <= 0:
            return r.unstable
        count *= 2
