"""The two-parameter bifurcation set of a forced response: fold, symmetry-breaking, period-doubling and torus curves.

Each curve is continued by the pseudo-arclength engine of ``qcar.orbits.arclength`` as the solutions of an
extended system in (Y, z, [θ], p1, p2): the collocation equations R(Y; p1, p2) = 0 of ``qcar.orbits.fourier``,
a linear condition L(Y; θ, p1, p2) z = 0 that makes the orbit critical, and a normalisation of z:

* **fold** and **symmetry-breaking** (a real multiplier at +1): L = R_Y on the orbit's own grid (the Moore–Spence
  system of ``qcar.orbits.folds``; the null vector z is symmetric at a fold of a symmetric orbit, antisymmetric at a
  symmetry-breaking pitchfork);
* **period-doubling** (a real multiplier at −1): the orbit seen over two periods on 2N + 1 nodes (the exact
  trigonometric interpolation P), and L its collocation Jacobian restricted to the anti-periodic functions (the
  odd harmonics of the halved frequency, an orthonormal basis E on the grid): L = Eᵀ R_Y(PY) E;
* **torus** (a complex pair e^{±iθ} on the unit circle): the Floquet solution v(t) = e^{iκt} p(t), κ = θ/T, with p
  T-periodic, so that p' + iκp = A(t) p + e^{−iκτ} B(t) p(t − τ); on the orbit's grid this is the complex matrix
  ω D + iκ − A − e^{−iκτ} B S, written as a real 2 × 2 block operator on (Re p, Im p), with θ an unknown and two
  normalisation equations (c^H z = 1) fixing the size and the phase of p.

The system has one more unknown than equations, so its solutions are curves in (p1, p2). Its Jacobian: R_Y
analytic, the block ∂(Lz)/∂Y from central differences of the generated Jacobian at the nodes (the field is
pointwise, so each node is a 2 × 4 difference), and the θ and parameter columns by central differences of the
equations.

Codimension-two points: along each curve the Floquet multipliers of the orbit (``qcar.orbits.floquet``, with
the critical multiplier or pair left out) show a second crossing: the parity of the real multipliers above +1
changes where one passes +1, of those below −1 where one passes −1, and the number outside the unit circle less
those by two where a complex pair crosses it (a pair meeting on the real axis changes none of the three); the
crossing is then located as the zero of the crossing multiplier's μ ∓ 1 or |μ| − 1; on a torus curve θ itself passes 2π/3 and π/2 (the strong 1:3 and
1:4 resonances) and ends at 0 or π (the 1:1 and 1:2 resonances, where the curve meets a fold or a
period-doubling curve). Along a fold curve the cusp is the point where its projection on (p1, p2) turns back
(located as in ``qcar.orbits.folds``). Each is located by the Illinois iteration between the points that bracket
it, every trial corrected onto the curve.

The curves are started at the bifurcations that one-parameter continuations in p1 at a few values of p2 find
(``qcar.orbits.responses``), each followed both ways until it leaves the box, closes or fails; a start already on a
traced curve is skipped.

References
----------
W. Govaerts, Numerical Methods for Bifurcations of Dynamical Equilibria, SIAM (2000): extended systems and test
functions. Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Springer (2004), ch. 9 (the
codimension-two bifurcations of fixed points of maps). K. Engelborghs, T. Luzyanina, D. Roose, ACM TOMS 28 (2002)
1 (DDE-BIFTOOL); K. Verheyden, K. Lust, SIAM J. Sci. Comput. 27 (2005) 1152 and R. Szalai's Knut/PDDE-CONT for the
continuation of the bifurcations of periodic orbits of DDEs in two parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model, as_model
from qcar.orbits.arclength import _correct, _illinois, _Problem, _tangent, _wdot
from qcar.orbits.branches import _Continuer, _odd_space
from qcar.orbits.floquet import floquet_multipliers
from qcar.orbits.branches import is_symmetric
from qcar.orbits.fourier import (ConvergenceFailure, PeriodicOrbit, _Collocation, _resample, _state_jacobian,
                                 continuation_parameters, more_nodes, off_grid_residual, one_blas_thread)

CURVE_KINDS = ("fold", "symmetry-breaking", "period-doubling", "torus")
"""The curves of a bifurcation set (each continues the one-parameter bifurcation of the same name)."""

CRITICAL_TOLERANCE = 1e-3
"""A start is used only where its critical multiplier is this close to +1, −1 or the unit circle."""

RESOLUTION = 1e-8
"""Where the orbit's residual of Eq. (5) between the nodes exceeds this, the curve is refined to more nodes."""

MAX_CURVE_NODES = 255
"""Most collocation nodes per component on a curve (the extended systems are dense, up to 6N unknowns)."""

_STRONG = {"1:3 resonance": 2 * math.pi / 3, "1:4 resonance": math.pi / 2}
_ENDS = {"1:1 resonance": 0.0, "1:2 resonance": math.pi}     # a torus curve ends where θ reaches these

# the second bifurcation met along a curve of each kind, by the test that saw it
_MEETS = {
    "fold": {"fold": "1:1 resonance", "flip": "fold-flip", "torus": "fold-torus"},
    "symmetry-breaking": {"fold": "symmetry-breaking-fold", "flip": "symmetry-breaking-flip",
                          "torus": "symmetry-breaking-torus"},
    "period-doubling": {"fold": "fold-flip", "flip": "1:2 resonance", "torus": "flip-torus"},
    "torus": {"fold": "fold-torus", "flip": "flip-torus", "torus": "double torus"},
}


@lru_cache(maxsize=16)
def _doubling_map(n: int) -> np.ndarray:
    """P (2N+1 × N): the N-node trigonometric interpolant of one period at the 2N+1 nodes of two periods."""
    n2 = 2 * n + 1
    k = np.rint(np.fft.fftfreq(n) * n)
    s = 2 * np.pi * np.arange(n) / n
    s2 = 4 * np.pi * np.arange(n2) / n2
    P = (np.exp(1j * np.outer(s2, k)) @ np.exp(-1j * np.outer(k, s))).real / n
    P.setflags(write=False)
    return P


@lru_cache(maxsize=16)
def _harmonic_basis(n: int, parity: int) -> np.ndarray:
    """(2N × 2m): per component, the cos and sin of the harmonics k ≡ parity (mod 2) below N/2, orthonormal on the
    grid (parity 1: the symmetric functions y(s + π) = −y(s); parity 0: the antisymmetric ones, with the mean)."""
    if parity == 1:
        return _odd_space(n)[1]
    s = 2 * np.pi * np.arange(n) / n
    ks = np.arange(2, (n - 1) // 2 + 1, 2)
    Q = np.hstack([np.full((n, 1), 1.0 / math.sqrt(n)), math.sqrt(2.0 / n) * np.cos(np.outer(s, ks)),
                   math.sqrt(2.0 / n) * np.sin(np.outer(s, ks))])
    m = Q.shape[1]
    E = np.zeros((2 * n, 2 * m))
    E[:n, :m] = Q
    E[n:, m:] = Q
    E.setflags(write=False)
    return E


def _blockdiag(*blocks) -> np.ndarray:
    rows = sum(b.shape[0] for b in blocks)
    cols = sum(b.shape[1] for b in blocks)
    out = np.zeros((rows, cols))
    i = j = 0
    for b in blocks:
        out[i:i + b.shape[0], j:j + b.shape[1]] = b
        i, j = i + b.shape[0], j + b.shape[1]
    return out


def _g_parts(col: _Collocation, Y, V):
    """(Gy, Gyd), each (2, 4, N): ∂/∂z_k of A(t)·V and of B(t)·V(t − τ) at the nodes, z = (y, y(t − τ))."""
    n = col.n
    Yd = col.delayed(Y)
    Vd = col.delayed(V)
    Z = np.concatenate([Y, Yd])
    Gy = np.zeros((2, 4, n))
    Gyd = np.zeros((2, 4, n))
    for k in range(4):
        h = 1e-5 * np.maximum(1.0, np.abs(Z[k]))
        Zp, Zm = Z.copy(), Z.copy()
        Zp[k] += h
        Zm[k] -= h
        Ap, Bp = _state_jacobian(col.model, Zp[:2], Zp[2:], col.t)
        Am, Bm = _state_jacobian(col.model, Zm[:2], Zm[2:], col.t)
        Gy[:, k] = np.einsum("ckn,kn->cn", (Ap - Am) / (2 * h), V)
        Gyd[:, k] = np.einsum("ckn,kn->cn", (Bp - Bm) / (2 * h), Vd)
    return Gy, Gyd


def _assemble(G, S) -> np.ndarray:
    """∂/∂Y (2N × 2N) of −(A V + B V(t − τ)) from its per-node derivatives G (2, 4, N) (direct and through S)."""
    n = S.shape[0]
    H = np.zeros((2 * n, 2 * n))
    for c in range(2):
        for k in range(2):
            blk = -G[c, 2 + k][:, None] * S
            blk[np.diag_indices(n)] -= G[c, k]
            H[c * n:(c + 1) * n, k * n:(k + 1) * n] = blk
    return H


def _blocks(col: _Collocation, Y):
    """(ωD on both components, A at the nodes, B·S) as 2N × 2N matrices."""
    n = col.n
    A, B = _state_jacobian(col.model, Y, col.delayed(Y), col.t)
    Dm = np.zeros((2 * n, 2 * n))
    Am = np.zeros((2 * n, 2 * n))
    Bm = np.zeros((2 * n, 2 * n))
    for c in range(2):
        Dm[c * n:(c + 1) * n, c * n:(c + 1) * n] = col.omega * col.grid.D
        for k in range(2):
            Am[c * n:(c + 1) * n, k * n:(k + 1) * n] = np.diag(A[c, k])
            Bm[c * n:(c + 1) * n, k * n:(k + 1) * n] = B[c, k][:, None] * col.S
    return Dm, Am, Bm


@lru_cache(maxsize=16)
def _subspace(kind, n, has_theta):
    BY = _harmonic_basis(n, 1)
    if kind == "fold":
        Bz = _harmonic_basis(n, 1)
    elif kind == "symmetry-breaking":
        Bz = _harmonic_basis(n, 0)
    else:
        size = {"period-doubling": 2 * (n + 1), "torus": 4 * n}[kind]
        Bz = np.eye(size)
    extra = 1 if has_theta else 0
    B = _blockdiag(BY, Bz, np.eye(extra + 2))
    E = _blockdiag(BY, Bz, np.eye(2 if has_theta else 1))
    for a in (B, E):
        a.setflags(write=False)
    return B, E


class _CurveProblem(_Problem):
    """u = (Y, z, [θ], p1, p2): R = 0, L z = 0 and the normalisation of z, for one kind of curve."""

    def __init__(self, model, multiple, kind, names, n, scale, spans, c, symmetric=False):
        self.model, self.multiple, self.kind, self.names, self.n = model, multiple, kind, names, n
        self.scale, self.spans, self.c = scale, spans, np.asarray(c, dtype=float)
        self.q = self.c.size
        self.has_theta = kind == "torus"
        self.symmetric = symmetric      # Y kept symmetric (odd harmonics), and z in its invariant subspace
        self.harmonic = "primary"       # which harmonic a point's amplitude is

    def _z_size(self, n):
        return {"period-doubling": 2 * (n + 1), "torus": 4 * n}.get(self.kind, 2 * n)

    def subspace(self):
        """Symmetric orbits: Y in the odd harmonics; z in the odd ones at a fold, the even ones (the antisymmetric
        null vector) at a symmetry-breaking point, unrestricted for the other kinds."""
        if not self.symmetric:
            return None
        return _subspace(self.kind, self.n, self.has_theta)

    def resize(self, u, n_new):
        """u (or a tangent) with the orbit and z on n_new nodes (trigonometric interpolation)."""
        n = self.n
        Y = _resample(u[:2 * n].reshape(2, n), n_new).ravel()
        z = u[2 * n:2 * n + self.q]
        if self.kind == "period-doubling":
            vals = (_odd_space(2 * n + 1)[1] @ z).reshape(2, -1)
            z = _odd_space(2 * n_new + 1)[1].T @ _resample(vals, 2 * n_new + 1).ravel()
        elif self.kind == "torus":
            z = np.concatenate([_resample(z[:2 * n].reshape(2, n), n_new).ravel(),
                                _resample(z[2 * n:].reshape(2, n), n_new).ravel()])
        else:
            z = _resample(z.reshape(2, n), n_new).ravel()
        return np.concatenate([Y, z, u[2 * n + self.q:]])

    # ---- layout
    def model_at(self, u) -> Model:
        return self.model.replace(**{self.names[0]: float(u[-2]), self.names[1]: float(u[-1])})

    def split(self, u):
        m = 2 * self.n
        theta = float(u[m + self.q]) if self.has_theta else None
        return u[:m].reshape(2, self.n), u[m:m + self.q], theta

    # ---- the kind's linear operator and its Y-derivative
    def _operator(self, model, Y, theta, z=None):
        """(L, ∂(L z)/∂Y or None)."""
        n = self.n
        col = _Collocation(model, self.multiple, n)
        if self.kind in ("fold", "symmetry-breaking"):
            L = col.jacobian(Y)
            if z is None:
                return L, None
            Gy, Gyd = _g_parts(col, Y, z.reshape(2, n))
            return L, _assemble(Gy + Gyd, col.S)
        if self.kind == "period-doubling":
            return self._flip_operator(model, Y, z)
        kappa = theta * col.omega / (2 * np.pi)
        cs, sn = math.cos(kappa * model.tau), math.sin(kappa * model.tau)
        Dm, Am, Bm = _blocks(col, Y)
        Ar = Dm - Am - cs * Bm
        Ai = kappa * np.eye(2 * n) + sn * Bm
        L = np.block([[Ar, -Ai], [Ai, Ar]])
        if z is None:
            return L, None
        Vr, Vi = z[:2 * n].reshape(2, n), z[2 * n:].reshape(2, n)
        gyr, gdr = _g_parts(col, Y, Vr)
        gyi, gdi = _g_parts(col, Y, Vi)
        return L, np.vstack([_assemble(gyr + cs * gdr + sn * gdi, col.S), _assemble(gyi + cs * gdi - sn * gdr, col.S)])

    def _flip_operator(self, model, Y, z=None):
        """Eᵀ R_Y(PY) E and Eᵀ ∂(R_Y(PY) E z)/∂Y P, block by block (Q the per-component odd basis)."""
        n = self.n
        n2 = 2 * n + 1
        P = _doubling_map(n)
        Q = _odd_space(n2)[1][:n2, :(_odd_space(n2)[1].shape[1] // 2)]
        col2 = _Collocation(model, 2 * self.multiple, n2)
        Y2 = Y @ P.T
        A, B = _state_jacobian(model, Y2, col2.delayed(Y2), col2.t)
        SQ = col2.S @ Q
        DQ = col2.omega * (col2.grid.D @ Q)
        m = Q.shape[1]
        L = np.zeros((2 * m, 2 * m))
        for c in range(2):
            for k in range(2):
                blk = -(Q.T * A[c, k]) @ Q - (Q.T * B[c, k]) @ SQ
                if c == k:
                    blk += Q.T @ DQ
                L[c * m:(c + 1) * m, k * m:(k + 1) * m] = blk
        if z is None:
            return L, None
        Gy, Gyd = _g_parts(col2, Y2, (Q @ z.reshape(2, m).T).T)
        G = Gy + Gyd
        SP = col2.S @ P
        H = np.zeros((2 * m, 2 * n))
        for c in range(2):
            for k in range(2):
                H[c * m:(c + 1) * m, k * n:(k + 1) * n] = -(Q.T * G[c, k]) @ P - (Q.T * G[c, 2 + k]) @ SP
        return L, H

    def _action(self, model, Y, theta, z):
        """L z without forming L."""
        n = self.n
        if self.kind in ("fold", "symmetry-breaking"):
            return _Collocation(model, self.multiple, n).jacobian_action(Y, z.reshape(2, n)).ravel()
        if self.kind == "period-doubling":
            n2 = 2 * n + 1
            E = _odd_space(n2)[1]
            col2 = _Collocation(model, 2 * self.multiple, n2)
            return E.T @ col2.jacobian_action(Y @ _doubling_map(n).T, (E @ z).reshape(2, n2)).ravel()
        col = _Collocation(model, self.multiple, n)
        kappa = theta * col.omega / (2 * np.pi)
        cs, sn = math.cos(kappa * model.tau), math.sin(kappa * model.tau)
        A, B = _state_jacobian(model, Y, col.delayed(Y), col.t)
        Vr, Vi = z[:2 * n].reshape(2, n), z[2 * n:].reshape(2, n)

        def parts(V):
            return (col.omega * (V @ col.grid.D.T) - np.einsum("ckn,kn->cn", A, V),
                    np.einsum("ckn,kn->cn", B, col.delayed(V)))

        dr, br = parts(Vr)
        di, bi = parts(Vi)
        re = dr - cs * br - kappa * Vi - sn * bi
        im = kappa * Vr + sn * br + di - cs * bi
        return np.concatenate([re.ravel(), im.ravel()])

    def _norm(self, z):
        if self.has_theta:
            h = self.q // 2
            cr, ci = self.c[:h], self.c[h:]
            zr, zi = z[:h], z[h:]
            return np.array([cr @ zr + ci @ zi - 1.0, cr @ zi - ci @ zr])
        return np.array([float(self.c @ z) - 1.0])

    def residual(self, u):
        Y, z, theta = self.split(u)
        model = self.model_at(u)
        col = _Collocation(model, self.multiple, self.n)
        return np.concatenate([col.residual(Y).ravel(), self._action(model, Y, theta, z), self._norm(z)])

    def jacobian(self, u):
        Y, z, theta = self.split(u)
        n, q, m = self.n, self.q, 2 * self.n
        model = self.model_at(u)
        col = _Collocation(model, self.multiple, n)
        L, H = self._operator(model, Y, theta, z)
        rows = m + q + (2 if self.has_theta else 1)
        J = np.zeros((rows, u.size))
        J[:m, :m] = col.jacobian(Y)
        J[m:m + q, :m] = H
        J[m:m + q, m:m + q] = L
        if self.has_theta:
            h = q // 2
            J[m + q, m:m + h], J[m + q, m + h:m + q] = self.c[:h], self.c[h:]
            J[m + q + 1, m:m + h], J[m + q + 1, m + h:m + q] = -self.c[h:], self.c[:h]
        else:
            J[m + q, m:m + q] = self.c
        for j in ([m + q] if self.has_theta else []) + [u.size - 2, u.size - 1]:
            step = 1e-6 * max(1.0, abs(float(u[j])))
            up, um = u.copy(), u.copy()
            up[j] += step
            um[j] -= step
            J[:, j] = (self.residual(up) - self.residual(um)) / (2 * step)
        return J

    def weights(self, u):
        m = 2 * self.n
        w = np.empty(u.size)
        w[:m] = 1.0 / (self.n * self.scale**2)
        w[m:m + self.q] = 1e-4 / self.n
        if self.has_theta:
            w[m + self.q] = 0.1 / math.pi**2
        w[-2] = 1.0 / self.spans[0]**2
        w[-1] = 1.0 / self.spans[1]**2
        return w

    def parameter(self, u):
        return float(u[-1])

    def renormalise(self, u, t):
        """z scaled to unit length and c = z (the normalisation follows the null vector as it turns)."""
        m = 2 * self.n
        nz = float(np.linalg.norm(u[m:m + self.q]))
        u, t = u.copy(), t.copy()
        u[m:m + self.q] /= nz
        t[m:m + self.q] /= nz
        self.c = u[m:m + self.q].copy()
        W = self.weights(u)
        return u, _tangent(self.jacobian(u), W, t / math.sqrt(_wdot(W, t, t)), self.subspace())

    def tail(self, u) -> float:
        """Largest coefficient of z's top quarter of harmonics relative to its largest (spectral resolution)."""
        n = self.n
        z = u[2 * n:2 * n + self.q]
        if self.kind == "period-doubling":
            vals = [(_odd_space(2 * n + 1)[1] @ z).reshape(2, -1)]
        elif self.kind == "torus":
            vals = [z[:2 * n].reshape(2, n), z[2 * n:].reshape(2, n)]
        else:
            vals = [z.reshape(2, n)]
        worst = 0.0
        for v in vals:
            N = v.shape[1]
            c = np.abs(np.fft.fft(v, axis=1))
            k = np.abs(np.rint(np.fft.fftfreq(N) * N))
            big = float(np.max(c))
            if big > 0:
                worst = max(worst, float(np.max(c[:, k > 0.75 * (N - 1) / 2])) / big)
        return worst

    def refine(self, u, t, n_new):
        """(u, t) on n_new nodes, corrected there."""
        u0, t0 = self.resize(u, n_new), self.resize(t, n_new)
        self.n = n_new
        self.q = self._z_size(n_new)
        u0 = self.project(u0)
        m = 2 * n_new
        nz = float(np.linalg.norm(u0[m:m + self.q]))
        u0[m:m + self.q] /= nz
        self.c = u0[m:m + self.q].copy()
        W = self.weights(u0)
        t0 = self.project(t0)
        t0 /= math.sqrt(_wdot(W, t0, t0))
        u1, _, J = _correct(self, u0, t0, W)
        return u1, _tangent(J, W, t0, self.subspace())

    def orbit(self, u) -> PeriodicOrbit:
        Y, _, _ = self.split(u)
        orb = PeriodicOrbit(self.model_at(u), self.multiple, Y.copy())
        return PeriodicOrbit(orb.model, orb.multiple, orb.values, off_grid_residual(orb))


# ------------------------------------------------------------------ results

@dataclass(frozen=True)
class CurvePoint:
    """A point of a bifurcation curve: the two coefficients, the orbit, its multipliers and (torus) θ."""

    p1: float
    p2: float
    amplitude: float
    theta: float | None
    multipliers: np.ndarray = field(repr=False, compare=False)
    label: str | None = None
    orbit: PeriodicOrbit | None = field(default=None, repr=False, compare=False)


@dataclass
class Curve:
    """One curve of a bifurcation set in continuation order (both ways from its start, joined)."""

    kind: str
    points: list = field(default_factory=list)
    end: str = ""
    start: tuple = ()

    @property
    def special(self) -> list:
        """The codimension-two points located on the curve (their ``label`` set)."""
        return [p for p in self.points if p.label is not None]


@dataclass
class BifurcationSet:
    """The curves found in a box of two coefficients, with how they were started."""

    kind: str
    names: tuple
    box: tuple
    model: Model
    curves: list = field(default_factory=list)
    levels: tuple = ()
    starts: int = 0
    skipped: int = 0
    failed: list = field(default_factory=list)

    def special_points(self) -> list:
        """[(curve index, CurvePoint)] of every codimension-two point, curve by curve, each once (a curve that
        comes round to a point it passed, or whose two halves both reach it, locates it twice)."""
        out = []
        for i, c in enumerate(self.curves):
            for p in c.special:
                if not any(j == i and q.label == p.label and math.isclose(q.p1, p.p1, rel_tol=1e-7, abs_tol=1e-9)
                           and math.isclose(q.p2, p.p2, rel_tol=1e-7, abs_tol=1e-9) for j, q in out):
                    out.append((i, p))
        return out


# ------------------------------------------------------------------ monitors

def _critical(kind, m):
    """Indices of the critical multipliers of a point of a ``kind`` curve among m."""
    if kind in ("fold", "symmetry-breaking"):
        return [int(np.argmin(np.abs(m - 1.0)))]
    if kind == "period-doubling":
        return [int(np.argmin(np.abs(m + 1.0)))]
    cplx = np.nonzero(m.imag != 0.0)[0]
    if cplx.size == 0:
        return []
    i = int(cplx[np.argmin(np.abs(np.abs(m[cplx]) - 1.0))])
    j = int(np.argmin(np.abs(m - np.conj(m[i])) + (np.arange(m.size) == i)))
    return [i, j]


_CONFIRM_TOL = 1e-9     # a point the default monodromy does not confirm is checked again with multipliers to this
_RELEVANT = 0.5        # multipliers smaller than this in modulus cannot be near a crossing


def _others(kind, mult):
    m = np.asarray(mult)
    keep = np.ones(m.size, bool)
    keep[_critical(kind, m)] = False
    o = m[keep]
    return o[np.abs(o) > _RELEVANT]


def _signature_of(kind, mult) -> dict:
    """What a second crossing changes, the critical multipliers left out: the parity of the real multipliers above
    +1 ('fold') and below −1 ('flip'), and the number outside the unit circle less those two ('torus': a complex
    pair crossing changes it by 2; a pair meeting on the real axis changes none of the three)."""
    o = _others(kind, mult)
    real = o.imag == 0.0
    above = int(np.sum(real & (o.real > 1.0)))
    below = int(np.sum(real & (o.real < -1.0)))
    return {"fold": above % 2, "flip": below % 2, "torus": int(np.sum(np.abs(o) > 1.0)) - above - below}


def _locator(kind, name, mult) -> float:
    """A continuous test whose zero is the crossing ``name`` of the other multipliers (NaN without a candidate)."""
    o = _others(kind, mult)
    if name == "torus":
        c = o[o.imag > 0]
        return float(np.abs(c[np.argmin(np.abs(np.abs(c) - 1.0))]) - 1.0) if c.size else float("nan")
    r = o[o.imag == 0.0].real
    target = 1.0 if name == "fold" else -1.0
    if r.size == 0:
        return float("nan")
    x = r[np.argmin(np.abs(r - target))]
    return float(x - target)


def _multipliers(orbit):
    return floquet_multipliers(orbit).multipliers


def _critical_ok(kind, m) -> bool:
    m = np.asarray(m)
    if kind in ("fold", "symmetry-breaking"):
        return float(np.min(np.abs(m - 1.0))) <= CRITICAL_TOLERANCE
    if kind == "period-doubling":
        return float(np.min(np.abs(m + 1.0))) <= CRITICAL_TOLERANCE
    c = m[m.imag > 0]
    return c.size > 0 and float(np.min(np.abs(np.abs(c) - 1.0))) <= CRITICAL_TOLERANCE


def _theta_of(m) -> float:
    c = np.asarray(m)[np.asarray(m).imag > 0]
    return float(abs(np.angle(c[np.argmin(np.abs(np.abs(c) - 1.0))])))


# ------------------------------------------------------------------ one curve

def _start(model, orbit, kind, names, spans, theta=None):
    """The extended problem and its first point at a one-parameter bifurcation ``orbit``."""
    n = orbit.nodes
    scale = max(0.05, float(np.max(np.abs(orbit.values))))
    symmetric = is_symmetric(orbit) and all(model.symmetric_in(nm) for nm in names)
    probe = _CurveProblem(model, orbit.multiple, kind, names, n, scale, spans, np.zeros(1), symmetric)
    L, _ = probe._operator(model, orbit.values, theta)
    if symmetric and kind in ("fold", "symmetry-breaking"):
        Bz = _harmonic_basis(n, 1 if kind == "fold" else 0)
        _, _, vt = np.linalg.svd(Bz.T @ L @ Bz)
        z = Bz @ vt[-1]
    else:
        _, _, vt = np.linalg.svd(L)
        z = vt[-1]
    z = z / np.linalg.norm(z)
    pr = _CurveProblem(model, orbit.multiple, kind, names, n, scale, spans, z.copy(), symmetric)
    parts = [orbit.values.ravel(), z] + ([[theta]] if kind == "torus" else []) + \
        [[getattr(model, names[0]), getattr(model, names[1])]]
    u = pr.project(np.concatenate(parts))
    W = pr.weights(u)
    e = np.zeros(u.size)
    e[-1] = 1.0
    space = pr.subspace()
    u, _, J = _correct(pr, u, _tangent(pr.jacobian(u), W, e, space), W)
    return pr, u, _tangent(J, W, e, space)


def _inside(u, box):
    (a, b), (c, d) = box
    return a <= u[-2] <= b and c <= u[-1] <= d


def _point(pr, kind, u, mult, label=None):
    Y, _, theta = pr.split(u)
    orbit = pr.orbit(u)
    return CurvePoint(float(u[-2]), float(u[-1]), orbit.amplitude(pr.harmonic), theta, np.asarray(mult), label, orbit)


_LOCATE_TOL = 1e-10      # a codimension-two point is located until its bracket is this share of the step


def _locate(cont, u_a, t_a, u_b, test):
    """The zero of test(u, t) between u_a (σ = 0) and u_b on the curve, by the Illinois iteration on σ, each trial
    corrected onto the curve; a trial whose corrector fails is replaced by the bracket's midpoint (``_illinois``'s
    misses), and None if the ends do not bracket a zero or three trials in a row fail."""
    W = cont.problem.weights(u_a)
    s_b = _wdot(W, t_a, u_b - u_a)

    def f(sig):
        try:
            uu, tt = cont.along(u_a, t_a, sig)
            return float(test(uu, tt)), (uu, tt)
        except (ConvergenceFailure, np.linalg.LinAlgError, InputError):
            return float("nan"), None

    fa, fb = float(test(u_a, t_a)), f(s_b)[0]
    if not (np.isfinite(fa) and np.isfinite(fb)) or np.sign(fa) == np.sign(fb):
        return None
    tol = _LOCATE_TOL * abs(s_b)

    def done(old, new):             # successive trials this close in σ
        return abs(_wdot(W, t_a, new[0] - old[0])) <= tol

    _, extra = _illinois(f, 0.0, fa, s_b, fb, done, maxit=80, misses=3)
    return extra


def _signature(pr, p):
    return np.array([p.p1 / pr.spans[0], p.p2 / pr.spans[1], p.amplitude / pr.scale])


def _run(pr, u, t, box, points, max_nodes, progress=None):
    """Follow one way from (u, t): [CurvePoint], end reason."""
    kind = pr.kind
    cont = _Continuer(pr, h=0.25 / points, h_max=1.0 / points, h_min=1e-6 / points, tol=np.inf,
                      max_nodes=max_nodes, stability=False)
    spans = pr.spans
    mult = _multipliers(pr.orbit(u))
    out = [_point(pr, kind, u, mult)]
    tests = _signature_of(kind, mult)
    farthest = 0.0
    for _ in range(20 * points):
        try:
            u_new, t_new, _ = cont.step(u, t)
            orbit = pr.orbit(u_new)
            while True:
                if not (np.isfinite(orbit.residual) and orbit.residual <= RESOLUTION):
                    why = "the orbit"
                elif pr.tail(u_new) > RESOLUTION:
                    why = "the critical eigenfunction"
                else:
                    mult_new = _multipliers(orbit)
                    if _critical_ok(kind, mult_new):
                        break
                    mult_new = floquet_multipliers(orbit, tol=_CONFIRM_TOL).multipliers    # a finer monodromy
                    if _critical_ok(kind, mult_new):
                        break
                    why = "a point the Floquet multipliers confirm"
                if pr.n >= max_nodes:
                    return out, f"{why} needs more than {max_nodes} nodes"
                n_new = more_nodes(pr.n, max_nodes)
                u = pr.resize(u, n_new)
                t = pr.resize(t, n_new)
                u_new, t_new = pr.refine(u_new, t_new, n_new)
                t = pr.project(t)
                t /= math.sqrt(_wdot(pr.weights(u), t, t))
                orbit = pr.orbit(u_new)
        except (ConvergenceFailure, np.linalg.LinAlgError, InputError) as exc:
            return out, str(exc)
        if not _inside(u_new, box):
            return out, "range"
        tests_new = _signature_of(kind, mult_new)
        found = [(name, label) for name, label in _MEETS[kind].items() if tests[name] != tests_new[name]]
        if kind == "fold" and np.sign(t_new[-1]) != np.sign(t[-1]):
            d0 = np.array([t[-2] / spans[0], t[-1] / spans[1]])
            d1 = np.array([t_new[-2] / spans[0], t_new[-1] / spans[1]])
            if float(np.dot(d0, d1)) < 0:
                found.append(("cusp", "cusp"))
        ended = None
        if kind == "torus":
            th0, th1 = pr.split(u)[2], pr.split(u_new)[2]
            for label, value in list(_STRONG.items()) + list(_ENDS.items()):
                if (th0 - value) * (th1 - value) < 0:
                    found.append((label, label))
                    if label in _ENDS:
                        ended = label
        for name, label in found:
            if name == "cusp":
                test = lambda uu, tt: float(tt[-1])                            # noqa: E731
            elif name in _STRONG or name in _ENDS:
                v = _STRONG.get(name, _ENDS.get(name))
                test = lambda uu, tt, v=v: pr.split(uu)[2] - v                 # noqa: E731
            else:
                test = lambda uu, tt, k=name: _locator(kind, k, _multipliers(pr.orbit(uu)))  # noqa: E731
            loc = _locate(cont, u, t, u_new, test)
            if loc is not None:
                out.append(_point(pr, kind, loc[0], _multipliers(pr.orbit(loc[0])), label))
        if ended is not None:           # the pair has become real: the curve ends on a fold or a flip curve
            return out, ended
        out.append(_point(pr, kind, u_new, mult_new))
        if progress:
            progress(out[-1])
        away = float(np.linalg.norm(_signature(pr, out[-1]) - _signature(pr, out[0])))
        farthest = max(farthest, away)
        if farthest > 5.0 / points and away < 0.5 / points:
            return out, "closed"
        u, t = pr.renormalise(u_new, t_new)
        tests = tests_new
    return out, "max points"


def follow_curve(orbit: PeriodicOrbit, kind: str, names=("Omega", "F0"), box=None, *, points: int = 40,
                 theta: float | None = None, amplitude_kind: str = "primary", max_nodes: int = MAX_CURVE_NODES,
                 progress=None) -> Curve:
    """The ``kind`` curve in (names[0], names[1]) through a one-parameter bifurcation ``orbit``, both ways.

    Parameters
    ----------
    orbit : PeriodicOrbit
        The orbit at a located bifurcation of that kind (its critical multiplier within
        ``CRITICAL_TOLERANCE`` of +1, −1 or the unit circle).
    kind : one of ``CURVE_KINDS``
    names : (str, str)
        The two coefficients (any two of ``continuation_parameters``).
    box : ((lo1, hi1), (lo2, hi2))
        The curve stops where it leaves this box.
    points : int
        About this many points per unit of weighted arclength (the box's side is one unit).
    theta : float, optional
        For a torus curve, the angle of the critical pair (default: from the orbit's multipliers).
    amplitude_kind : str
        Which harmonic the points' ``amplitude`` is (``PeriodicOrbit.amplitude``).
    max_nodes : int
        The orbit is refined up to this many nodes per component; the curve stops where it needs more.

    Returns
    -------
    Curve
    """
    if kind not in CURVE_KINDS:
        raise InputError(f"kind must be one of {', '.join(CURVE_KINDS)}, got {kind!r}")
    model = orbit.model
    allowed = continuation_parameters(model)
    for nm in names:
        if nm not in allowed:
            raise InputError(f"a bifurcation curve's coefficients must be among {', '.join(allowed)}, got {nm!r}")
    if names[0] == names[1]:
        raise InputError(f"a bifurcation curve needs two different coefficients, got {names[0]!r} twice")
    box = tuple(check.interval(f"{nm} range", *b) for nm, b in zip(names, box))
    points = check.integer_at_least("points", points, 4)
    mult = _multipliers(orbit)
    if not _critical_ok(kind, mult):
        raise InputError(f"the orbit is not at a {kind} point: no multiplier within {CRITICAL_TOLERANCE:g} of the "
                         "critical value")
    if kind == "torus" and theta is None:
        theta = _theta_of(mult)
    spans = (box[0][1] - box[0][0], box[1][1] - box[1][0])
    curve = Curve(kind, start=(float(getattr(model, names[0])), float(getattr(model, names[1]))))
    with one_blas_thread():
        try:
            pr, u0, t0 = _start(model, orbit, kind, names, spans, theta)
            pr.harmonic = amplitude_kind
            n0, q0 = pr.n, pr.q
        except (ConvergenceFailure, np.linalg.LinAlgError, InputError) as exc:
            curve.end = f"the start did not converge ({exc})"
            return curve
        ends = []
        halves = []
        for sign in (-1, 1):
            pr.n, pr.q = n0, q0
            pr.c = u0[2 * pr.n:2 * pr.n + pr.q].copy()
            pts, end = _run(pr, u0.copy(), sign * t0, box, points, max(max_nodes, n0), progress)
            halves.append(pts)
            ends.append(end)
            if end == "closed":
                break
    if len(halves) == 1:
        curve.points = halves[0]
    else:
        curve.points = halves[0][::-1] + halves[1][1:]
    curve.end = " / ".join(ends)
    return curve


# ------------------------------------------------------------------ the set

def _near_curve(curves, kind, p, spans, amplitude, scale, tol=0.02) -> bool:
    x = np.array([p[0] / spans[0], p[1] / spans[1], amplitude / scale])
    for c in curves:
        if c.kind != kind or len(c.points) < 1:
            continue
        P = np.array([[q.p1 / spans[0], q.p2 / spans[1], q.amplitude / scale] for q in c.points])
        if float(np.min(np.linalg.norm(P - x, axis=1))) < tol:
            return True
        if len(P) > 1:
            d = P[1:] - P[:-1]
            L2 = np.maximum(np.sum(d * d, axis=1), 1e-300)
            s = np.clip(np.sum((x - P[:-1]) * d, axis=1) / L2, 0.0, 1.0)
            if float(np.min(np.linalg.norm(P[:-1] + s[:, None] * d - x, axis=1))) < tol:
                return True
    return False


def bifurcation_set(model: Model, kind: str = "primary", box=((0.3, 2.0), (0.05, 1.0)), *,
                    names=("Omega", "F0"), levels: int = 4, density: int = 30, points: int = 40, seeds: int = 15,
                    simulate: int = 0, progress=None, curve_progress=None) -> BifurcationSet:
    """The fold, symmetry-breaking, period-doubling and torus curves of a resonance's response in a box.

    The starts are the located bifurcations of one-parameter responses in names[0] over its range at ``levels``
    values of names[1] spread inside its range (``qcar.orbits.responses``); from each start not already on a traced
    curve of its kind the curve is followed both ways (:func:`follow_curve`).

    Parameters
    ----------
    model : Model
        The other coefficients.
    kind : {"primary", "superharmonic", "subharmonic"}
        The resonance: the orbits' period and the harmonic ``amplitude`` reports.
    box : ((lo1, hi1), (lo2, hi2))
        The ranges of names[0] and names[1].
    names : (str, str)
        Default (Ω, F0).
    levels : int or sequence of float
        How many values of names[1] the starting responses are computed at (spread evenly inside its range), or
        those values.
    density, seeds, simulate : int
        As for ``frequency_response`` (the starting responses).
    points : int
        Points per unit of weighted arclength on each curve.
    progress : callable, optional
        Called with a short text as each response and each curve is done.
    curve_progress : callable, optional
        Called with each new point of a curve.

    Returns
    -------
    BifurcationSet
    """
    from qcar.conventions import RESONANCES
    from qcar.orbits.fourier import PERIOD_MULTIPLE
    from qcar.orbits.responses import _response

    model = as_model(model, declared=True)
    if kind not in RESONANCES:
        raise InputError(f"resonance must be one of {', '.join(RESONANCES)}, got {kind!r}")
    allowed = continuation_parameters(model)
    names = tuple(names)
    if len(names) != 2 or names[0] == names[1] or any(nm not in allowed for nm in names):
        raise InputError(f"a bifurcation set needs two different coefficients among {', '.join(allowed)}, "
                         f"got {names!r}")
    box = tuple(check.interval(f"{nm} range", *b) for nm, b in zip(names, box))
    for nm, (lo, hi) in zip(names, box):
        model.replace(**{nm: lo}), model.replace(**{nm: hi})      # both ends are coefficients the model can have
    if np.ndim(levels) == 0:
        levels = check.integer_at_least("levels", levels, 1)
        values = np.linspace(box[1][0], box[1][1], levels + 2)[1:-1]
    else:
        values = np.array([check.within(f"a level of {names[1]}", float(v), *box[1]) for v in levels])
        if values.size == 0:
            raise InputError(f"at least one level of {names[1]} is needed")
    spans = (box[0][1] - box[0][0], box[1][1] - box[1][0])
    out = BifurcationSet(kind, names, box, model, levels=tuple(float(v) for v in values))
    starts = []
    for v in values:
        start = model.replace(**{names[1]: float(v), names[0]: box[0][0]})
        resp = _response(start, kind, names[0], box[0][0], box[0][1], density=density, stability=True,
                         simulate=simulate, seed_values=np.linspace(box[0][0], box[0][1], seeds) if seeds else [],
                         progress=None)
        for bp in resp.bifurcations:
            if bp.bifurcation in CURVE_KINDS and bp.orbit.multiple == PERIOD_MULTIPLE[kind]:
                starts.append(bp)
        if progress:
            progress(f"{names[1]} = {v:.6g}: {len(resp.bifurcations)} bifurcations on {len(resp.branches)} branches")
    scale = max([0.05] + [float(np.max(np.abs(bp.orbit.values))) for bp in starts])
    seen = set()
    for bp in starts:
        key = (bp.bifurcation, round(bp.parameter, 9), round(float(getattr(bp.orbit.model, names[1])), 9))
        if key in seen:
            continue
        seen.add(key)
        p = (float(getattr(bp.orbit.model, names[0])), float(getattr(bp.orbit.model, names[1])))
        amp = bp.orbit.amplitude(kind)
        if _near_curve(out.curves, bp.bifurcation, p, spans, amp, scale):
            out.skipped += 1
            continue
        if bp.floquet is None or not _critical_ok(bp.bifurcation, bp.floquet.multipliers):
            out.failed.append((bp.bifurcation, p, "its critical multiplier is not at the critical value"))
            continue
        out.starts += 1
        curve = follow_curve(bp.orbit, bp.bifurcation, names, box, points=points, amplitude_kind=kind,
                             progress=curve_progress)
        if len(curve.points) < 2:
            out.failed.append((bp.bifurcation, p, curve.end))
            continue
        out.curves.append(curve)
        if progress:
            progress(f"{bp.bifurcation} curve from ({p[0]:.5g}, {p[1]:.5g}): {len(curve.points)} points, "
                     f"{len(curve.special)} codimension-two, ends {curve.end}")
    return out
