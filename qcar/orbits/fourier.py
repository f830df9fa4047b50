"""Periodic orbits of the forced DDE, Eq. (5), by Fourier collocation with exact delays.

Eq. (5) in the state space of Eq. (7), ẏ = f(y(t), y(t − τ), t) with y = (y1, y2) and the
field ``generated.model.rhs``, is forced with period 2π/Ω.  A periodic response of period
T = q·2π/Ω (q = 1, or q = 3 for the subharmonic resonance) is sought as a trigonometric
polynomial of the fundamental frequency ω = Ω/q,

    y(t) = Σ_{|k| ≤ K} c_k e^{ikωt},

determined by its values at the N = 2K + 1 equispaced nodes s_j = 2πj/N of the phase
s = ωt (pseudo-spectral, or Fourier, collocation):

    ω (D Y)_j − f(Y_j, (S Y)_j, s_j/ω) = 0,   j = 0 … N − 1,

where D is the spectral differentiation matrix in s and S the exact shift of the
trigonometric interpolant by the delay phase ωτ (multiplication of c_k by e^{−ikωτ}: the
delay costs nothing and is not interpolated).  Both are real circulant matrices for odd N.
The cubic terms are evaluated at the nodes (aliasing is part of the truncation error).

Newton's method solves the 2N equations with the analytic Jacobian
ω(I ⊗ D) − diag(∂f/∂y) − diag(∂f/∂y_τ)(I ⊗ S), its entries from the generated
``rhs_jacobian``; derivatives with respect to Ω, τ, F0 and the gains (for continuation) come
from ``rhs_parameter_jacobian`` and the derivatives of D's and S's dependence on ω and ωτ.

Accuracy.  The residual ẏ − f of the reconstructed orbit is evaluated *between* the nodes
(on a grid four times finer, offset by half a fine step, with the exact derivative and the
exact delayed value of the trigonometric polynomial) and N is raised by half until it is below a
tolerance (default 1e-8).  For an analytic periodic solution the coefficients decay
geometrically, so the error of the discretisation falls like ρ^{−K} (spectral convergence;
measured in tests/qcar/orbits).

A declared model with a non-smooth term (y|y|, v|v|, whose second derivative jumps) is different:
between the nodes its residual is the interpolation error of that term of the smooth trigonometric
polynomial, which falls only as N⁻², while the orbit itself converges much faster (its
coefficients decay algebraically, by several powers of k).  There the accuracy test is the orbit's
Fourier tail (:func:`fourier_tail`: Σ|c_k| of y1 and y2 over the top half of the harmonics, which
bounds the truncation error of a series whose coefficients decay) below the tolerance; the residual is
still computed and reported.  On the quadratic damper at 200 nodes the tail is 3e-8 where the
residual is 7e-7, and the orbit agrees with a DOP853 simulation to 1e-7 (tests/qcar/test_declared_commands.py).

References
----------
J. P. Boyd, Chebyshev and Fourier Spectral Methods, 2nd ed., Dover (2001), Ch. 3-4.
K. Engelborghs, T. Luzyanina, D. Roose, ACM TOMS 28 (2002) 1 (periodic solutions of DDEs).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from types import SimpleNamespace

import numpy as np
from scipy.linalg import circulant

from generated import model as _gen_model
from qcar import validation as check
from qcar.errors import InputError
from qcar.limits import one_blas_thread  # noqa: F401 (continuation, floquet, responses take it from here)
from qcar.model import Model, _argnames, as_model, call
from qcar.conventions import RESONANCE_TABLE
from qcar.resonance import resonant_harmonic

__all__ = ["PERIOD_MULTIPLE", "PeriodicOrbit", "solve_orbit", "off_grid_residual",
           "ConvergenceFailure", "DEFAULT_TOLERANCE", "CONTINUATION_PARAMETERS", "continuation_parameters",
           "fourier_tail", "resolved"]

PERIOD_MULTIPLE = {name: row["period_multiple"] for name, row in RESONANCE_TABLE.items()}
"""Period of the sought response in forcing periods 2π/Ω, per resonance (as declared: derive/declaration.py)."""

DEFAULT_TOLERANCE = 1e-8
"""Largest residual |ẏ − f| of Eq. (5) between the nodes an orbit is accepted with."""

MAX_NODES = 1023
"""Most collocation nodes per component (the Newton matrix is dense, 2N × 2N)."""


def _rhs_parameters(model) -> tuple:
    """Order of the model's ``rhs_parameter_jacobian`` derivatives (per row): t, then the field's coefficients
    in its argument order but the feedback sign (read from the generated signature, never retyped)."""
    return ("t",) + tuple(n for n in _argnames(model.field.rhs)[5:] if n != "feedback_sign")


def continuation_parameters(model) -> tuple:
    """The coefficients a branch of the model's orbits can be continued in: Ω, τ and every other coefficient its
    field takes (its terms', the gains, F0), the feedback sign excepted; read from the generated field."""
    return ("Omega", "tau") + tuple(n for n in _rhs_parameters(model)[1:] if n != "Omega")


CONTINUATION_PARAMETERS = continuation_parameters(SimpleNamespace(field=_gen_model))
"""The coefficients a branch of Eq. (5)'s orbits can be continued in (:func:`continuation_parameters`)."""

_BLOWUP = 1e6




class ConvergenceFailure(RuntimeError):
    """Newton's method did not converge (a numerical outcome, not bad input)."""


# ------------------------------------------------------------------ the grid

@dataclass(frozen=True)
class _Grid:
    n: int
    nodes: np.ndarray
    k: np.ndarray          # wave numbers in numpy's fft order
    D: np.ndarray          # d/ds at the nodes

    def shift(self, phase: float) -> np.ndarray:
        """S with (S y)_j = y(s_j − phase) for the trigonometric interpolant y."""
        col = np.fft.ifft(np.exp(-1j * self.k * phase)).real
        return circulant(col)


@lru_cache(maxsize=32)
def _grid(n: int) -> _Grid:
    if n % 2 == 0 or n < 3:
        raise ValueError("the collocation grid needs an odd number of nodes >= 3")
    k = np.rint(np.fft.fftfreq(n) * n)
    D = circulant(np.fft.ifft(1j * k).real)
    nodes = 2 * np.pi * np.arange(n) / n
    for a in (k, D, nodes):
        a.setflags(write=False)
    return _Grid(n=n, nodes=nodes, k=k, D=D)


def _odd_nodes(harmonics: int) -> int:
    return 2 * int(harmonics) + 1


# ------------------------------------------------------------------ field and Jacobians at the nodes

def _bcast(values, n) -> np.ndarray:
    out = np.empty((len(values), n))
    for i, v in enumerate(values):
        out[i] = v          # broadcasts the constant entries of a generated Jacobian
    return out


def _field(model: Model, Y, Yd, t):
    f = call(model.field.rhs, model, y1=Y[0], y2=Y[1], y1_delayed=Yd[0], y2_delayed=Yd[1], t=t)
    return _bcast(f, Y.shape[1])


def _state_jacobian(model: Model, Y, Yd, t):
    """(Jy, Jyd), each (2, 2, N): ∂f_c/∂y_k and ∂f_c/∂y_k(t − τ) at the nodes."""
    J = _bcast(call(model.field.rhs_jacobian, model, y1=Y[0], y2=Y[1], y1_delayed=Yd[0], y2_delayed=Yd[1], t=t),
               Y.shape[1]).reshape(2, 4, -1)
    return J[:, :2], J[:, 2:]


def _parameter_jacobian(model: Model, Y, Yd, t) -> dict:
    """{name: (2, N) ∂f/∂name} for t and the coefficients of :func:`_rhs_parameters`."""
    names = _rhs_parameters(model)
    J = _bcast(call(model.field.rhs_parameter_jacobian, model, y1=Y[0], y2=Y[1], y1_delayed=Yd[0],
                    y2_delayed=Yd[1], t=t), Y.shape[1]).reshape(2, len(names), -1)
    return {name: J[:, i] for i, name in enumerate(names)}


@dataclass
class _Collocation:
    """The collocation equations of one model on one grid (the pieces Newton and continuation reuse)."""

    model: Model
    multiple: int
    n: int
    grid: _Grid = field(init=False)
    omega: float = field(init=False)
    S: np.ndarray = field(init=False)
    t: np.ndarray = field(init=False)

    def __post_init__(self):
        self.grid = _grid(self.n)
        self.omega = self.model.Omega / self.multiple
        self.S = self.grid.shift(self.omega * self.model.tau)
        self.t = self.grid.nodes / self.omega

    def delayed(self, Y):
        return Y @ self.S.T

    def residual(self, Y) -> np.ndarray:
        return self.omega * (Y @ self.grid.D.T) - _field(self.model, Y, self.delayed(Y), self.t)

    def jacobian(self, Y) -> np.ndarray:
        """∂R/∂Y, (2N, 2N), unknowns ordered (y1 at the nodes, y2 at the nodes)."""
        n = self.n
        Jy, Jyd = _state_jacobian(self.model, Y, self.delayed(Y), self.t)
        J = np.empty((2 * n, 2 * n))
        for c in range(2):
            for k in range(2):
                blk = -Jyd[c, k][:, None] * self.S
                blk[np.diag_indices(n)] -= Jy[c, k]
                if c == k:
                    blk += self.omega * self.grid.D
                J[c * n:(c + 1) * n, k * n:(k + 1) * n] = blk
        return J

    def jacobian_action(self, Y, V) -> np.ndarray:
        """(∂R/∂Y) V for a direction V of shape (2, N), without forming the matrix."""
        Jy, Jyd = _state_jacobian(self.model, Y, self.delayed(Y), self.t)
        Vd = self.delayed(V)
        return (self.omega * (V @ self.grid.D.T) - np.einsum("ckn,kn->cn", Jy, V)
                - np.einsum("ckn,kn->cn", Jyd, Vd))

    def parameter_derivative(self, Y, name: str) -> np.ndarray:
        """∂R/∂name, (2, N), for name in ``continuation_parameters(model)`` (analytic)."""
        Yd = self.delayed(Y)
        if name == "tau":
            _, Jyd = _state_jacobian(self.model, Y, Yd, self.t)
            dYd = -self.omega * (Yd @ self.grid.D.T)           # d/dτ of y(s − ωτ)
            return -np.einsum("ckn,kn->cn", Jyd, dYd)
        P = _parameter_jacobian(self.model, Y, Yd, self.t)
        if name == "Omega":
            _, Jyd = _state_jacobian(self.model, Y, Yd, self.t)
            dom = 1.0 / self.multiple                          # dω/dΩ
            dYd = -dom * self.model.tau * (Yd @ self.grid.D.T)  # via the delay phase ωτ
            dt = -self.t / self.model.Omega                    # the nodes' times s_j/ω
            return (dom * (Y @ self.grid.D.T) - np.einsum("ckn,kn->cn", Jyd, dYd)
                    - P["t"] * dt - P["Omega"])
        if name in P:                                          # a coefficient the field takes as it is
            return -P[name]
        raise ValueError(f"no parameter derivative for {name!r}")


# ------------------------------------------------------------------ the orbit

@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic solution of Eq. (5), as its values at the collocation nodes.

    Attributes
    ----------
    model : qcar.model.Model
        The coefficients (Ω sets the forcing; the period is ``multiple``·2π/Ω).
    multiple : int
        Period in forcing periods (1, or 3 for a subharmonic).
    values : ndarray, shape (2, N)
        y1 and y2 at the nodes t_j = s_j/ω, s_j = 2πj/N, ω = Ω/multiple.
    residual : float
        Largest |ẏ − f| of Eq. (5) between the nodes (``off_grid_residual``).
    iterations : int
        Newton iterations of the last solve.
    """

    model: Model
    multiple: int
    values: np.ndarray
    residual: float = float("nan")
    iterations: int = 0

    @property
    def nodes(self) -> int:
        """N, the number of collocation nodes (2K + 1)."""
        return self.values.shape[1]

    @property
    def omega(self) -> float:
        """Fundamental frequency Ω/multiple."""
        return self.model.Omega / self.multiple

    @property
    def period(self) -> float:
        """T = multiple·2π/Ω."""
        return 2 * np.pi / self.omega

    def coefficients(self) -> np.ndarray:
        """c_k (2, N) of y(t) = Σ c_k e^{ikωt}, numpy fft order of k."""
        return np.fft.fft(self.values, axis=1) / self.nodes

    def evaluate(self, t, derivative: int = 0) -> np.ndarray:
        """y (derivative 0) or its d-th time derivative at times t, shape (2, len(t)), exactly."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = _grid(self.nodes).k
        c = self.coefficients() * (1j * k * self.omega) ** derivative
        E = np.exp(1j * np.outer(t * self.omega, k))
        return (E @ c.T).real.T

    def harmonic(self, k: int) -> complex:
        """2 c_k of y1: y1 contains |2c_k| cos(kωt + arg c_k)."""
        return complex(2 * self.coefficients()[0, int(k)])

    def harmonic_index(self, kind: str) -> float:
        """k = (ω_h/Ω)·multiple: the index of the resonant harmonic ω_h of ``kind`` among the orbit's harmonics
        of ω (not a whole number where the orbit has no such harmonic)."""
        return float(resonant_harmonic(kind, 1.0)) * self.multiple

    def amplitude(self, kind: str) -> float:
        """Amplitude of the resonant harmonic of ``kind`` (Ω, 3Ω, Ω/3), comparable with multiple scales' r.

        The harmonic is k = (ω_h/Ω)·multiple of ω; 0 when that is not a whole number (the Ω/3
        component of a 2π/Ω-periodic orbit).
        """
        k = self.harmonic_index(kind)
        if abs(k - round(k)) > 1e-9:
            return 0.0
        return abs(self.harmonic(int(round(k))))

    def max_abs_y1(self) -> float:
        """max |y1(t)| over one period (trigonometric polynomial on a 16-fold grid)."""
        return float(np.max(np.abs(_on_uniform_grid(self.coefficients()[:1], 16 * self.nodes, 0.0))))

    def resampled(self, n: int) -> "PeriodicOrbit":
        """The same trigonometric polynomial on n (odd) nodes (truncated or zero-padded)."""
        return PeriodicOrbit(self.model, self.multiple, _resample(self.values, n), self.residual, self.iterations)



def _resample(values: np.ndarray, n: int) -> np.ndarray:
    """Trigonometric interpolant of (2, N) node values, evaluated on n odd nodes."""
    N = values.shape[1]
    if n == N:
        return values.copy()
    c = np.fft.fft(values, axis=1) / N
    K, Kn = (N - 1) // 2, (n - 1) // 2
    m = min(K, Kn)
    out = np.zeros((values.shape[0], n), dtype=complex)
    out[:, :m + 1] = c[:, :m + 1]
    if m:
        out[:, -m:] = c[:, -m:]
    return np.fft.ifft(out * n, axis=1).real


def _on_uniform_grid(c: np.ndarray, m: int, offset: float) -> np.ndarray:
    """Σ c_k e^{iks} at s = 2π(j + offset)/m, j < m, for fft-ordered coefficients c (rows), by one FFT."""
    n = c.shape[-1]
    K = (n - 1) // 2
    k = np.rint(np.fft.fftfreq(n) * n)
    c = c * np.exp(2j * np.pi * k * offset / m)
    out = np.zeros(c.shape[:-1] + (m,), dtype=complex)
    out[..., :K + 1] = c[..., :K + 1]
    if K:
        out[..., -K:] = c[..., -K:]
    return np.fft.ifft(out, axis=-1).real * m


def off_grid_residual(orbit: PeriodicOrbit, factor: int = 4) -> float:
    """max |ẏ(t) − f(y(t), y(t − τ), t)| at factor·N points that are not nodes.

    The points are s = 2π(m + 1/2)/(factor N), midway on a grid ``factor`` times finer, so none
    is a collocation node; y, ẏ and y(t − τ) are those of the trigonometric polynomial, exact
    (evaluated by zero-padded FFTs).
    """
    m = factor * orbit.nodes
    c = orbit.coefficients()
    k = _grid(orbit.nodes).k
    w = orbit.omega
    Y = _on_uniform_grid(c, m, 0.5)
    dY = _on_uniform_grid(c * (1j * k * w), m, 0.5)
    Yd = _on_uniform_grid(c * np.exp(-1j * k * w * orbit.model.tau), m, 0.5)
    t = 2 * np.pi * (np.arange(m) + 0.5) / m / w
    f = _field(orbit.model, Y, Yd, t)
    return float(np.max(np.abs(dY - f)))


def fourier_tail(orbit: PeriodicOrbit) -> float:
    """Σ |c_k| of y1 and y2 over the harmonics |k| > N/4 (the top half of those the N nodes resolve)."""
    c = np.abs(orbit.coefficients())
    k = np.abs(np.rint(np.fft.fftfreq(orbit.nodes) * orbit.nodes))
    return float(c[:, k > orbit.nodes // 4].sum())


def resolved(orbit: PeriodicOrbit, tol: float) -> bool:
    """Whether the orbit is accurate to ``tol``: its off-grid residual for a smooth model, its
    :func:`fourier_tail` for a model with a non-smooth term (see the module docstring)."""
    return (orbit.residual if orbit.model.smooth else fourier_tail(orbit)) <= tol


# ------------------------------------------------------------------ Newton

def newton(col: _Collocation, Y, *, maxit: int = 30, tol: float = 1e-13):
    """Newton's method on the collocation equations from Y (2, N); (Y, iterations) or ConvergenceFailure."""
    Y = np.array(Y, dtype=float)
    n = col.n
    for it in range(1, maxit + 1):
        R = col.residual(Y)
        # near a fold the Newton step stalls at cond·eps; equations that hold to rounding are a solution
        if it > 2 and float(np.max(np.abs(R))) <= 1e-13 * max(1.0, float(np.max(np.abs(Y)))):
            return Y, it - 1
        J = col.jacobian(Y)
        try:
            dY = np.linalg.solve(J, -R.ravel()).reshape(2, n)
        except (np.linalg.LinAlgError, ValueError):
            raise ConvergenceFailure("singular Newton matrix") from None
        Y += dY
        size = np.max(np.abs(Y))
        if not np.isfinite(size) or size > _BLOWUP:
            raise ConvergenceFailure("Newton's method diverged")
        if np.max(np.abs(dY)) <= tol * max(size, 1e-3):
            return Y, it
    raise ConvergenceFailure(f"Newton's method did not converge in {maxit} iterations")


def _initial_values(model, guess, multiple, n):
    if guess is None:
        return np.zeros((2, n))
    if isinstance(guess, PeriodicOrbit):
        if guess.multiple != multiple:
            raise InputError(f"the guess has period multiple {guess.multiple}, not {multiple}")
        return _resample(guess.values, n)
    if callable(guess):
        om = model.Omega / multiple
        t = _grid(n).nodes / om
        y = np.asarray(guess(t), dtype=float)
        if y.shape != (2, n):
            raise InputError(f"a guess function must return (y1, y2) at the {n} node times, shape (2, {n})")
        return y
    arr = np.asarray(guess, dtype=float)
    if arr.ndim != 2 or arr.shape[0] != 2 or arr.shape[1] % 2 == 0:
        raise InputError("a guess array must have shape (2, N) with N odd")
    return _resample(arr, n)


def solve_orbit(model: Model, guess=None, *, multiple: int = 1, harmonics: int | None = None,
                tol: float = DEFAULT_TOLERANCE, max_nodes: int = MAX_NODES) -> PeriodicOrbit:
    """A periodic orbit of Eq. (5) of period multiple·2π/Ω, refined until its off-node residual is below tol.

    Parameters
    ----------
    model : qcar.model.Model
    guess : None, PeriodicOrbit, callable or array, optional
        Starting values: None (zero: Newton's first step is the response of the linearisation
        at the origin), an orbit (resampled), ``guess(t) -> (y1, y2)`` at the node times, or
        node values (2, N).
    multiple : {1, 3}
        Period in forcing periods.
    harmonics : int, optional
        K of the first discretisation (N = 2K + 1 nodes); default the guess's, else 12·multiple.
    tol : float
        Largest accepted residual of Eq. (5) between the nodes (default 1e-8).
    max_nodes : int
        Give up (ConvergenceFailure) beyond this many nodes.

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    InputError
        Bad arguments. ``ConvergenceFailure`` (a RuntimeError) when Newton's method fails.
    """
    model = as_model(model, declared=True)
    multiple = check.integer_at_least("multiple", multiple, 1)
    tol = check.positive("tol", tol)
    if harmonics is None:
        n = guess.nodes if isinstance(guess, PeriodicOrbit) else _odd_nodes(12 * multiple)
    else:
        n = _odd_nodes(check.integer_at_least("harmonics", harmonics, 1))
    Y = _initial_values(model, guess, multiple, n)
    with one_blas_thread():
        return _solve_refining(model, Y, multiple, n, tol, max_nodes)


def _solve_refining(model, Y, multiple, n, tol, max_nodes):
    while True:
        col = _Collocation(model, multiple, n)
        Y, its = newton(col, Y)
        orbit = PeriodicOrbit(model, multiple, Y, 0.0, its)
        res = off_grid_residual(orbit)
        orbit = PeriodicOrbit(model, multiple, Y, res, its)
        if resolved(orbit, tol):
            return orbit
        if n >= max_nodes:
            what = f"residual {res:.2g}" if model.smooth else f"Fourier tail {fourier_tail(orbit):.2g}"
            raise ConvergenceFailure(f"{what} above {tol:g} with {n} nodes (limit {max_nodes})")
        n = more_nodes(n, max_nodes)
        Y = _resample(Y, n)


def more_nodes(n: int, max_nodes: int = MAX_NODES) -> int:
    """The next, finer grid: about 1.5 n nodes, odd, at most max_nodes."""
    return min(max_nodes, 2 * int(round(0.75 * n)) + 1)
