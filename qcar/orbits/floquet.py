"""Floquet multipliers of a periodic orbit of Eq. (5): the monodromy operator on the history segment.

Linearised about a T-periodic orbit ȳ(t), Eq. (5) is the periodic linear DDE

    v'(t) = A(t) v(t) + B(t) v(t − τ),   A = ∂f/∂y,  B = ∂f/∂y(t − τ)  at (ȳ(t), ȳ(t − τ), t),

(entries from the generated ``rhs_jacobian``).  Its state is the history segment
v_t = v(t + ·) ∈ C([−τ, 0], R²), and the monodromy operator U maps v_0 to v_T.  The Floquet
multipliers are the nonzero eigenvalues of U; the orbit is asymptotically stable iff all lie
inside the unit circle.  The system is forced (non-autonomous), so no multiplier is pinned at 1.

Discretisation (collocation in time, as DDE-BIFTOOL's ``psol`` does for the orbit itself, applied
here to the initial-value problem over one period, in the manner of Breda, Maset and Vermiglio):

* [−τ, 0] is cut into L_h pieces and [0, T] into L pieces of length about h; on each piece v is
  a polynomial of degree d given by its values at the d + 1 Chebyshev–Lobatto points of the piece
  (neighbouring pieces share their end point, so v is continuous);
* the history values (on [−τ, 0]) are the discrete state; on [0, T], the DDE is collocated at the
  d Gauss–Legendre points of each piece, the delayed value v(t_c − τ) read from whichever piece
  holds t_c − τ (a history piece or an earlier, or the same, solution piece);
* the discrete U maps the history values to the values at the same nodes shifted by T (read from
  the solution pieces, or from the history when τ > T); its eigenvalues approximate the
  multipliers.  For τ = 0 the history is the single point v(0) and U is the 2 × 2 monodromy
  matrix of the ODE.

The eigenfunctions of U are restrictions of Floquet solutions e^{μt}p(t), smooth, so the
multipliers converge as the degree d grows (spectrally) and as h shrinks (with order ≥ d);
``floquet_multipliers(..., tol=...)`` raises d until the leading multipliers agree to tol.

References
----------
D. Breda, S. Maset, R. Vermiglio, "Approximation of eigenvalues of evolution operators for linear
retarded functional differential equations", SIAM J. Numer. Anal. 50 (2012) 1456.
K. Engelborghs, T. Luzyanina, D. Roose, ACM TOMS 28 (2002) 1 (DDE-BIFTOOL).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from qcar import limits
from qcar import validation as check
from qcar.orbits.fourier import PeriodicOrbit, _state_jacobian, one_blas_thread

__all__ = ["FloquetResult", "floquet_multipliers", "monodromy_matrix", "DEFAULT_DEGREE"]

DEFAULT_DEGREE = 10
"""Polynomial degree d on each piece."""

_MAX_DEGREE = 40


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers of a periodic orbit.

    Attributes
    ----------
    multipliers : ndarray of complex
        Eigenvalues of the discrete monodromy operator, by decreasing modulus.
    degree, pieces : int
        Polynomial degree d and number of pieces L on [0, T] of the discretisation.
    change : float
        Largest change of the leading multipliers from the previous degree (NaN if not refined).
    """

    multipliers: np.ndarray
    degree: int
    pieces: int
    change: float = float("nan")

    @property
    def max_abs(self) -> float:
        """Largest modulus (the orbit is stable iff it is < 1)."""
        return float(np.abs(self.multipliers[0]))

    @property
    def stable(self) -> bool:
        """Every multiplier inside the unit circle."""
        return self.max_abs < 1.0

    def leading(self, count: int = 6) -> np.ndarray:
        """The ``count`` multipliers of largest modulus."""
        return self.multipliers[:count]

    def outside(self) -> tuple[int, int, int]:
        """(real > 1, real < −1, complex with |μ| > 1) counts: the signature bifurcations change."""
        m = self.multipliers
        out = np.abs(m) > 1.0
        real = m.imag == 0.0
        return (int(np.sum(out & real & (m.real > 0))), int(np.sum(out & real & (m.real < 0))),
                int(np.sum(out & ~real)))


@lru_cache(maxsize=64)
def _reference(d: int):
    """Lobatto nodes x (d+1) on [0, 1], Gauss points g (d), and the Lagrange basis / derivative at g."""
    x = (1 - np.cos(np.pi * np.arange(d + 1) / d)) / 2
    g = (np.polynomial.legendre.leggauss(d)[0] + 1) / 2
    return x, g, _lagrange(x, g), _lagrange_derivative(x, g)


def _barycentric_weights(x):
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    return 1.0 / np.prod(diff, axis=1)


def _lagrange(x, pts):
    """L[i, j] = ℓ_j(pts[i]) for the Lagrange basis on nodes x (barycentric, exact at the nodes)."""
    pts = np.atleast_1d(pts)
    w = _barycentric_weights(x)
    diff = pts[:, None] - x[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    t = w / diff
    L = t / t.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    L[rows] = exact[rows].astype(float)
    return L


def _lagrange_derivative(x, pts):
    """ℓ_j'(pts[i]) on [0, 1] (pts not nodes: Gauss points never are Chebyshev–Lobatto points)."""
    w = _barycentric_weights(x)
    assert not np.any(np.subtract.outer(pts, x) == 0.0)
    out = np.empty((len(pts), len(x)))
    for i, p in enumerate(pts):
        diff = p - x
        ell = np.prod(diff)
        # ℓ_j(p) = ell w_j/(p − x_j); ℓ_j'(p) = ℓ_j(p) (Σ_{m≠j} 1/(p − x_m))
        s = np.sum(1.0 / diff)
        lj = ell * w / diff
        out[i] = lj * (s - 1.0 / diff)
    return out


class _Mesh:
    """Breakpoints on [−τ, T] (history pieces, then solution pieces) and the global node numbering."""

    def __init__(self, tau, T, pieces, hist_pieces, d):
        self.d = d
        self.tau, self.T = tau, T
        hb = np.linspace(-tau, 0.0, hist_pieces + 1) if hist_pieces else np.array([0.0])
        sb = np.linspace(0.0, T, pieces + 1)
        self.breaks = np.concatenate([hb[:-1], sb])
        self.n_hist_nodes = hist_pieces * d + 1
        self.n_nodes = (hist_pieces + pieces) * d + 1
        self.hist_pieces = hist_pieces
        x = _reference(d)[0]
        left, right = self.breaks[:-1], self.breaks[1:]
        self.node_times = np.concatenate([(left[:, None] + (right - left)[:, None] * x[None, :-1]).ravel(),
                                          [self.breaks[-1]]])

    def weights_at(self, times):
        """(rows, cols, vals) of the interpolation rows for ``times`` over the global nodes."""
        times = np.asarray(times, dtype=float)
        j = np.clip(np.searchsorted(self.breaks, times, side="right") - 1, 0, len(self.breaks) - 2)
        left, right = self.breaks[j], self.breaks[j + 1]
        u = (times - left) / (right - left)
        x = _reference(self.d)[0]
        vals = _lagrange(x, u)
        cols = j[:, None] * self.d + np.arange(self.d + 1)[None, :]
        return cols, vals


def monodromy_matrix(orbit: PeriodicOrbit, *, degree: int = DEFAULT_DEGREE, pieces: int | None = None):
    """The discrete monodromy operator (2 n_h × 2 n_h, n_h history nodes) and (d, L) used.

    Parameters
    ----------
    orbit : PeriodicOrbit
    degree : int
        Polynomial degree d per piece (>= 2).
    pieces : int, optional
        L, the pieces on [0, T]; default: pieces of length at most 1 and at most half a period of
        the orbit's highest harmonic above 1e-3 of the largest.
    """
    d = check.integer_at_least("degree", degree, 2)
    T, tau = orbit.period, orbit.model.tau
    if pieces is None:
        h = _default_length(orbit)
        pieces = max(1, int(np.ceil(T / h)))
    L = check.integer_at_least("pieces", pieces, 1)
    h = T / L
    nbytes, minutes = limits.floquet_cost(T, tau, orbit.omega, d, piece=h)
    limits.check(f"the Floquet multipliers of an orbit of period {T:.4g} with the delay {tau:.4g} ({L} pieces of "
                 f"degree {d}, {int(np.ceil(tau / h - 1e-12)) if tau > 0 else 0} more over the delay)",
                 nbytes=nbytes, minutes=minutes, quiet=True)
    Lh = int(np.ceil(tau / h - 1e-12)) if tau > 0 else 0
    mesh = _Mesh(tau, T, L, Lh, d)
    x, g, Lg, dLg = _reference(d)

    # collocation points and their own-piece rows
    left = mesh.breaks[Lh:-1]
    tc = (left[:, None] + h * g[None, :]).ravel()             # (P,)
    P = tc.size
    own_cols = ((np.arange(L) + Lh)[:, None, None] * d + np.arange(d + 1)[None, None, :]).repeat(d, axis=1)
    own_cols = own_cols.reshape(P, d + 1)
    own_val = np.tile(Lg, (L, 1))
    own_der = np.tile(dLg, (L, 1)) / h
    del_cols, del_val = mesh.weights_at(tc - tau)

    # A(t), B(t) along the orbit at the collocation points
    Y = orbit.evaluate(tc)
    Yd = orbit.evaluate(tc - tau)
    A, B = _state_jacobian(orbit.model, Y, Yd, tc)              # (2, 2, P)

    n = mesh.n_nodes
    C = np.zeros((2 * P, 2 * n))
    r = 2 * np.arange(P)[:, None]
    for a in range(2):
        for b in range(2):
            # (row, column) pairs are distinct within each update, so fancy-index += is exact
            own = -A[a, b][:, None] * own_val + (own_der if a == b else 0.0)
            C[r + a, 2 * own_cols + b] += own
            C[r + a, 2 * del_cols + b] += -B[a, b][:, None] * del_val
    nh = mesh.n_hist_nodes
    Ch, Cs = C[:, :2 * nh], C[:, 2 * nh:]
    X = np.linalg.solve(Cs, -Ch)   # solution nodes from history
    out_cols, out_val = mesh.weights_at(mesh.node_times[:nh] + T)
    E = np.zeros((2 * nh, 2 * n))
    for a in range(2):
        E[2 * np.arange(nh)[:, None] + a, 2 * out_cols + a] = out_val
    U = E[:, :2 * nh] + E[:, 2 * nh:] @ X
    return U, d, L


def _default_length(orbit: PeriodicOrbit) -> float:
    """Piece length: at most 1, and at most half a period of the highest harmonic above 1e-3 of the largest.

    With d = 10 this gives the leading multipliers to about 1e-10 relative (measured against d = 20 on
    pieces of 0.3 for the paper's car at τ = 0.4, 1.52 and 2.8 near the primary resonance, and at Ω = 0.3).
    """
    c = np.max(np.abs(orbit.coefficients()), axis=0)
    k = np.abs(np.rint(np.fft.fftfreq(orbit.nodes) * orbit.nodes))
    big = float(np.max(c))
    kmax = float(np.max(k[c > 1e-3 * big])) if big > 0 else 0.0
    return min(1.0, np.pi / (max(kmax, 1.0) * orbit.omega))


def floquet_multipliers(orbit: PeriodicOrbit, *, degree: int = DEFAULT_DEGREE, pieces: int | None = None,
                        tol: float | None = None, count: int = 6) -> FloquetResult:
    """Floquet multipliers of ``orbit``, by decreasing modulus.

    Parameters
    ----------
    orbit : PeriodicOrbit
    degree, pieces : int
        The discretisation (see ``monodromy_matrix``).
    tol : float, optional
        Raise the degree by 4 until the ``count`` leading multipliers change by less than tol.
    count : int
        How many leading multipliers the refinement compares.

    Returns
    -------
    FloquetResult
    """
    with one_blas_thread():
        return _multipliers(orbit, degree, pieces, tol, count)


def _multipliers(orbit, degree, pieces, tol, count):
    U, d, L = monodromy_matrix(orbit, degree=degree, pieces=pieces)
    mult = _sorted(np.linalg.eigvals(U))
    if tol is None:
        return FloquetResult(mult, d, L)
    tol = check.positive("tol", tol)
    while True:
        U2, d2, _ = monodromy_matrix(orbit, degree=d + 4, pieces=L)
        m2 = _sorted(np.linalg.eigvals(U2))
        k = min(count, len(mult), len(m2))
        change = float(np.max(np.abs(_match(mult[:k], m2[:k]) - m2[:k]))) if k else 0.0
        mult, d = m2, d2
        if change <= tol or d + 4 > _MAX_DEGREE:
            return FloquetResult(mult, d, L, change)


def _sorted(m):
    m = np.asarray(m, dtype=complex)
    return m[np.lexsort((-m.imag, -np.abs(m)))]


def _match(a, b):
    """a reordered to be nearest b, element by element (greedy)."""
    a = list(a)
    out = []
    for z in b:
        i = int(np.argmin([abs(z - w) for w in a]))
        out.append(a.pop(i))
    return np.array(out)
