"""The largest Lyapunov exponent of the DDE, Eq. (5), for many trajectories (or parameter sets) at once.

Method
------
The tangent (variational) equation of Eq. (5),

    δ'(t) = J0(t) δ(t) + J1 δ(t − τ),

J0 = ∂f/∂y and J1 = ∂f/∂y(t−τ) along the trajectory (``generated.model.rhs_jacobian``,
derived by SymPy from the same field as ``generated.model.rhs``), is integrated beside
the trajectory by the scheme of ``qcar.dde``: classical RK4 on the grid h = τ/m, the
delayed arguments of the stages a grid point, a grid midpoint (cubic Hermite in the
stored values and first stages) and the next grid point, the history for t ≤ 0
constant.  Trajectory and tangent are one RK4 system, the Jacobian taken at each
stage's state, so the tangent is the exact derivative of the discrete map, and the
trajectory itself is bitwise ``qcar.dde.solve``'s.

The tangent vector is a function on the history interval: its state at t_n is the
ring of (δ_j, δ'_j) for t_j ∈ [t_n − τ, t_n], and the initial segment is the constant
``tangent`` (a perturbation of the initial state, history included).  Benettin's
renormalisation acts on the whole segment: every ``renormalize`` time units the
norm

    N(t_n)² = |δ_n|² + (1/m) Σ_{j=n−m}^{n−1} |δ_j|²

(the current state plus the mean square over the ring: a discrete L2 norm on
[t − τ, t]) is taken, and the whole ring (values and stored derivatives) and the
history constant are divided by the power of two 2^e nearest below N.  Division by
a power of two is exact in floating point and the tangent equation is linear, so
the renormalised tangent is bitwise the unrenormalised one scaled, and the
exponent does not depend on the renormalisation interval (only overflow limits
it).  log N is accumulated as log(m) + k·log 2 with N = m·2^k (m ∈ [1/2, 1)), so
the logarithms too are the same bits for every interval.

The exponent is (log N(t_end) − log N(t_0))/(t_end − t_0) after a transient t_0;
the interval [t_0, t_end] is cut into ``blocks`` equal blocks whose own exponents
give a 95 % confidence interval (Student's t over the block means).

A trajectory's arithmetic does not depend on the batch it is in, so results are
identical one at a time or batched, for any thread count.  Lanes that share one set
of coefficients run in blocks, time outer and lanes inner, so that the forcing
term of a stage time is computed once per block (about 3x faster than one
sin per stage and lane); a batch with one set of coefficients per lane (a
parameter grid; all share τ, the grid) runs lane by lane; both kernels do the same
operations per lane.  The kernel runs in calls of bounded work so that Ctrl-C
interrupts it promptly.

References
----------
G. Benettin, L. Galgani, A. Giorgilli, J.-M. Strelcyn, Meccanica 15 (1980) 9.
J. D. Farmer, "Chaotic attractors of an infinite-dimensional dynamical system", Physica D 4 (1982) 366.
G. Ansmann, "Efficiently and easily integrating differential equations with JiTCODE, JiTCDDE, and
JiTCSDE", Chaos 28 (2018) 043116 (jitcdde_lyap: one trajectory, a different scheme; the benchmark).
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy.special import stdtrit

from generated import model as _gen_model
from qcar import dde, kernel_cache, limits
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model, as_model

__all__ = ["LyapunovResult", "largest_lyapunov", "cost", "measured_steps", "DEFAULT_BLOCKS", "DEFAULT_RENORMALIZE",
           "DEFAULT_TANGENT", "NS_PER_STEP"]

DEFAULT_BLOCKS = 10
"""Blocks of the confidence interval (block means of the exponent)."""

DEFAULT_RENORMALIZE = 1.0
"""Time between renormalisations of the tangent segment."""

DEFAULT_TANGENT = (1.0, 0.0)
"""Initial tangent vector (constant on the history interval): a displacement of the initial state."""

NS_PER_STEP = 100.0
"""Conservative cost of one trajectory-and-tangent RK4 step, ns (measured 42 with shared coefficients, 70 with
one set per lane, on one thread of the 2-CPU machine; benchmarks/bench_lyapunov.py)."""

_BLOCK = 32  # lanes per block of the shared-coefficient kernel (their rings, 8 (m + 2) doubles each, stay in cache)
_CALL_WORK = 1 << 23  # trajectory-steps per compiled call (about 0.1-0.2 s): Ctrl-C is seen between calls
_LN2 = math.log(2.0)
_PARAMS = ("lam", "alpha", "beta", "b1", "b2", "F0", "Omega", "feedback_sign")
"""The coefficient tail of ``rhs`` and ``rhs_jacobian``, in their order (checked below, by name)."""

for _fn in (_gen_model.rhs, _gen_model.rhs_jacobian):
    _names = tuple(inspect.signature(_fn).parameters)
    if _names[5:] != _PARAMS or _names[:5] != ("y1", "y2", "y1_delayed", "y2_delayed", "t"):
        raise RuntimeError(f"generated.model.{_fn.__name__} takes {_names}; qcar.lyapunov binds "
                           f"(y1, y2, y1_delayed, y2_delayed, t) + {_PARAMS}: update it")

_CACHE = kernel_cache.cache_keyed_on(globals(), _gen_model.rhs, _gen_model.rhs_jacobian)
"""As in ``qcar.dde``: the on-disk kernel cache is keyed on this file and on the sources of the generated
field and Jacobian compiled in (``qcar.kernel_cache``)."""

_rhs = numba.njit(cache=_CACHE)(_gen_model.rhs)
_jac = numba.njit(cache=_CACHE)(_gen_model.rhs_jacobian)


@numba.njit(cache=_CACHE, inline="always")
def _field(y1, y2, d1, d2, e1, e2, f1, f2, t, p):
    """The joint field: (dy/dt, dδ/dt) at state y, delayed state d, tangent e = (e1, e2) and delayed tangent f."""
    a, b = _rhs(y1, y2, d1, d2, t, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7])
    j = _jac(y1, y2, d1, d2, t, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7])
    g1 = j[0] * e1 + j[1] * e2 + j[2] * f1 + j[3] * f2
    g2 = j[4] * e1 + j[5] * e2 + j[6] * f1 + j[7] * f2
    return a, b, g1, g2


@numba.njit(cache=_CACHE, inline="always")
def _stage(y1, y2, e1, e2, c, k1, k2, l1, l2, d1, d2, f1, f2, t, ode, p):
    """One RK4 stage of the joint field at (y, e) + c (k, l), time t: delayed state d and tangent f (an ODE,
    m = 0, delays nothing: its delayed arguments are the stage's own)."""
    s1 = y1 + c * k1
    s2 = y2 + c * k2
    u1 = e1 + c * l1
    u2 = e2 + c * l2
    if ode:
        return _field(s1, s2, s1, s2, u1, u2, u1, u2, t, p)
    return _field(s1, s2, d1, d2, u1, u2, f1, f2, t, p)


@numba.njit(cache=_CACHE, inline="always")
def _norm(ring, i, n, m, R, hd):
    """Segment norm of lane i's tangent at grid time t_n (the module docstring's N)."""
    c = n % R
    s = ring[i, c, 4] * ring[i, c, 4] + ring[i, c, 5] * ring[i, c, 5]
    if m > 0:
        acc = 0.0
        for j in range(n - m, n):
            if j < 0:
                acc += hd[i, 0] * hd[i, 0] + hd[i, 1] * hd[i, 1]
            else:
                q = j % R
                acc += ring[i, q, 4] * ring[i, q, 4] + ring[i, q, 5] * ring[i, q, 5]
        s += acc / m
    return math.sqrt(s)


@numba.njit(cache=_CACHE)
def _start(y0, v, params, m, R, ring, h0, hd):
    """t = 0: slot 0 of each ring holds the state, the tangent and their first stages (constant history)."""
    for i in range(y0.shape[0]):
        y1, y2 = y0[i, 0], y0[i, 1]
        h0[i, 0], h0[i, 1] = y1, y2
        hd[i, 0], hd[i, 1] = v[0], v[1]
        a, b, g1, g2 = _field(y1, y2, y1, y2, v[0], v[1], v[0], v[1], 0.0, params[i])
        ring[i, 0, 0], ring[i, 0, 1], ring[i, 0, 2], ring[i, 0, 3] = y1, y2, a, b
        ring[i, 0, 4], ring[i, 0, 5], ring[i, 0, 6], ring[i, 0, 7] = v[0], v[1], g1, g2


@numba.njit(cache=_CACHE, inline="always")
def _lane(i, n, nsteps, h, m, R, renorm, checkpoints, p, radius, ring, h0, hd, kexp, logs, cpos, active, escaped,
          tesc, final):
    """Lane i at grid time t_n: a checkpoint records log N; every ``renorm`` steps the segment is divided by
    2^e; at n = nsteps the lane stops; otherwise one joint RK4 step to t_{n+1} (and the escape test)."""
    if cpos[i] < checkpoints.size and checkpoints[cpos[i]] == n:
        # log(mantissa) + (whole exponent) log 2: the same bits for every renormalisation interval
        fr, ex = math.frexp(_norm(ring, i, n, m, R, hd))
        logs[i, cpos[i]] = math.log(fr) + (kexp[i] + ex) * _LN2
        cpos[i] += 1
    cur = n % R
    if n == nsteps:
        final[i, 0] = ring[i, cur, 0]
        final[i, 1] = ring[i, cur, 1]
        active[i] = False
        return
    if n > 0 and n % renorm == 0:
        e = math.frexp(_norm(ring, i, n, m, R, hd))[1]
        scale = math.ldexp(1.0, -e)
        for j in range(max(0, n - m), n + 1):
            q = j % R
            for k in range(4, 8):
                ring[i, q, k] *= scale
        hd[i, 0] *= scale
        hd[i, 1] *= scale
        kexp[i] += e
    t = n * h
    t1 = (n + 1) * h
    half = 0.5 * h
    y1, y2, k11, k12 = ring[i, cur, 0], ring[i, cur, 1], ring[i, cur, 2], ring[i, cur, 3]
    e1, e2, l11, l12 = ring[i, cur, 4], ring[i, cur, 5], ring[i, cur, 6], ring[i, cur, 7]
    ode = m == 0
    j0 = n - m
    if ode:
        dm1 = dm2 = db1 = db2 = 0.0
        fm1 = fm2 = fb1 = fb2 = 0.0
    elif j0 >= 0:
        sa = j0 % R
        sb = (j0 + 1) % R
        ya1, ya2, fa1, fa2 = ring[i, sa, 0], ring[i, sa, 1], ring[i, sa, 2], ring[i, sa, 3]
        db1, db2, gb1, gb2 = ring[i, sb, 0], ring[i, sb, 1], ring[i, sb, 2], ring[i, sb, 3]
        dm1 = 0.5 * (ya1 + db1) + 0.125 * h * (fa1 - gb1)
        dm2 = 0.5 * (ya2 + db2) + 0.125 * h * (fa2 - gb2)
        ea1, ea2, ga1, ga2 = ring[i, sa, 4], ring[i, sa, 5], ring[i, sa, 6], ring[i, sa, 7]
        fb1, fb2, hb1, hb2 = ring[i, sb, 4], ring[i, sb, 5], ring[i, sb, 6], ring[i, sb, 7]
        fm1 = 0.5 * (ea1 + fb1) + 0.125 * h * (ga1 - hb1)
        fm2 = 0.5 * (ea2 + fb2) + 0.125 * h * (ga2 - hb2)
    else:
        dm1 = db1 = h0[i, 0]
        dm2 = db2 = h0[i, 1]
        fm1 = fb1 = hd[i, 0]
        fm2 = fb2 = hd[i, 1]
    k21, k22, l21, l22 = _stage(y1, y2, e1, e2, half, k11, k12, l11, l12, dm1, dm2, fm1, fm2, t + half, ode, p)
    k31, k32, l31, l32 = _stage(y1, y2, e1, e2, half, k21, k22, l21, l22, dm1, dm2, fm1, fm2, t + half, ode, p)
    k41, k42, l41, l42 = _stage(y1, y2, e1, e2, h, k31, k32, l31, l32, db1, db2, fb1, fb2, t + h, ode, p)
    y1 = y1 + h / 6.0 * (k11 + 2.0 * (k21 + k31) + k41)
    y2 = y2 + h / 6.0 * (k12 + 2.0 * (k22 + k32) + k42)
    e1 = e1 + h / 6.0 * (l11 + 2.0 * (l21 + l31) + l41)
    e2 = e2 + h / 6.0 * (l12 + 2.0 * (l22 + l32) + l42)
    # the first stage at t_{n+1}: its delayed argument is stage 4's
    if ode:
        a, b, g1, g2 = _field(y1, y2, y1, y2, e1, e2, e1, e2, t1, p)
    else:
        a, b, g1, g2 = _field(y1, y2, db1, db2, e1, e2, fb1, fb2, t1, p)
    nxt = (n + 1) % R
    ring[i, nxt, 0], ring[i, nxt, 1], ring[i, nxt, 2], ring[i, nxt, 3] = y1, y2, a, b
    ring[i, nxt, 4], ring[i, nxt, 5], ring[i, nxt, 6], ring[i, nxt, 7] = e1, e2, g1, g2
    if not ((abs(y1) <= radius[i]) & (abs(y2) < np.inf)):
        escaped[i] = True
        tesc[i] = t1
        final[i, 0] = y1
        final[i, 1] = y2
        active[i] = False


@numba.njit(cache=_CACHE, parallel=True)
def _advance_each(n0, n1, nsteps, h, m, R, renorm, checkpoints, params, radius, ring, h0, hd, kexp, logs, cpos,
                  active, escaped, tesc, final):
    """Every active lane through the grid times n0 <= n < n1, each with its own coefficients (params[i])."""
    for i in numba.prange(ring.shape[0]):
        p = params[i]
        for n in range(n0, n1):
            if not active[i]:
                break
            _lane(i, n, nsteps, h, m, R, renorm, checkpoints, p, radius, ring, h0, hd, kexp, logs, cpos, active,
                  escaped, tesc, final)


@numba.njit(cache=_CACHE, parallel=True)
def _advance_shared(n0, n1, nsteps, h, m, R, renorm, checkpoints, p, radius, ring, h0, hd, kexp, logs, cpos,
                    active, escaped, tesc, final, block):
    """As :func:`_advance_each` for lanes that share one coefficient tuple ``p``: blocks of ``block`` lanes,
    time outer and lanes inner, so that the forcing term of a stage time is computed once per block
    (the compiler hoists it out of the lane loop); the arithmetic of each lane is the same."""
    nb = (ring.shape[0] + block - 1) // block
    for b in numba.prange(nb):
        lo = b * block
        hi = min(ring.shape[0], lo + block)
        for n in range(n0, n1):
            for i in range(lo, hi):
                if active[i]:
                    _lane(i, n, nsteps, h, m, R, renorm, checkpoints, p, radius, ring, h0, hd, kexp, logs, cpos,
                          active, escaped, tesc, final)


@dataclass(frozen=True)
class LyapunovResult:
    """Result of :func:`largest_lyapunov`.

    Attributes
    ----------
    exponent : ndarray, shape (n,)
        Largest Lyapunov exponent over [transient, t_end] (nan for an escaped trajectory).
    ci : ndarray, shape (n, 2)
        95 % interval from the spread of the block exponents (Student's t).
    block_exponents : ndarray, shape (n, blocks)
        The exponent over each block.
    escaped : ndarray of bool, shape (n,)
        |y1| exceeded the escape radius (or the state stopped being finite).
    escape_time : ndarray, shape (n,)
        nan if not escaped.
    y1, y2 : ndarray, shape (n,)
        State at t_end (at the escape for an escaped trajectory).
    step, transient, t_end, renormalize : float
        The grid step, the transient discarded, the run length, the renormalisation interval (all actual).
    """

    exponent: np.ndarray
    ci: np.ndarray
    block_exponents: np.ndarray
    escaped: np.ndarray
    escape_time: np.ndarray
    y1: np.ndarray
    y2: np.ndarray
    step: float
    transient: float
    t_end: float
    renormalize: float


def _models(models) -> list:
    if isinstance(models, Model):
        return [models]
    if getattr(models, "declared", False):
        as_model(models, what="qcar.lyapunov (the tangent dynamics of the paper's field)")   # refused by name
    try:
        out = [as_model(m) for m in models]
    except TypeError:
        raise InputError(f"model must be a qcar.model.Model or a sequence of them, got {type(models).__name__}") \
            from None
    if not out:
        raise InputError("model must not be an empty sequence")
    taus = {m.tau for m in out}
    if len(taus) > 1:
        raise InputError(f"every model of one batch must have the same delay (the grid divides it), got "
                         f"{len(taus)} delays; call once per delay")
    return out


def _radius(model: Model, escape_radius) -> float:
    if escape_radius is None:
        from qcar.basins import default_escape

        return default_escape(model) if model.has_saddles else math.inf
    x = float(escape_radius)
    if x == math.inf:
        return x
    return check.positive("escape_radius", x)


def measured_steps(t_end: float, transient, blocks: int, h: float) -> tuple[float, int, int]:
    """(transient, steps to ``t_end``, steps of the transient) of a run at step ``h``, checked before any work.

    ``transient`` None is t_end/5. Raises ``InputError`` if ``t_end`` is not positive, ``transient`` negative,
    ``blocks`` below 2, or fewer than ``blocks`` steps are left to measure.
    """
    t_end = check.positive("t_end", t_end)
    transient = t_end / 5 if transient is None else check.nonnegative("transient", transient)
    blocks = check.integer_at_least("blocks", blocks, 2)
    nsteps = int(math.ceil(t_end / h * (1 - 1e-12)))
    n_tr = int(math.ceil(transient / h * (1 - 1e-12)))
    if nsteps - n_tr < blocks:
        raise InputError(f"transient = {transient:g} leaves fewer than blocks = {blocks} steps before "
                         f"t_end = {t_end:g}; give a shorter transient or a longer run")
    return transient, nsteps, n_tr


def cost(n: int, t_end: float, tau: float, step=None, blocks: int = DEFAULT_BLOCKS) -> tuple[float, float]:
    """(bytes, minutes) of :func:`largest_lyapunov` for ``n`` trajectories (``qcar.limits``' cost model)."""
    h, m = dde.grid_step(tau, step)
    nbytes = 8.0 * n * (8 * (m + 2) + 30 + blocks)
    minutes = n * (t_end / h + 1) * NS_PER_STEP * 1e-9 / 60.0
    return nbytes, minutes


def largest_lyapunov(model, y1_0, y2_0, t_end, *, transient=None, blocks=DEFAULT_BLOCKS,
                     renormalize=DEFAULT_RENORMALIZE, step=None, escape_radius=None, tangent=DEFAULT_TANGENT,
                     progress=False, max_memory=None, max_minutes=None) -> LyapunovResult:
    """Largest Lyapunov exponent of Eq. (5) along trajectories from the initial states given (constant history).

    Parameters
    ----------
    model : Model or sequence of Model
        One model for every trajectory, or one per trajectory (a parameter batch, all with the same τ);
        broadcast with the initial states.
    y1_0, y2_0 : float or array_like, shape (n,)
        Initial states (the history for t < 0 is the initial state).
    t_end : float
        Run length (> 0).
    transient : float, optional
        Time discarded before the exponent is measured (default t_end/5).
    blocks : int
        Blocks of [transient, t_end] for the confidence interval (>= 2).
    renormalize : float
        Time between renormalisations (rounded to whole steps; the result does not depend on it).
    step : float, optional
        Largest RK4 step (default ``qcar.dde.DEFAULT_STEP``; the step used divides τ).
    escape_radius : float, optional
        Escape rule on |y1|: default twice the saddle distance for λ < 0 (as ``qcar basin``), none for λ >= 0;
        ``math.inf`` for none.
    tangent : (float, float)
        Initial tangent vector, held on the history interval (not zero).
    progress : bool
        A tqdm bar on stderr.
    max_memory, max_minutes : float, optional
        Limits (GB, minutes) the cost estimate is checked against (``qcar.limits``).

    Returns
    -------
    LyapunovResult
    """
    models = _models(model)
    t_end = check.positive("t_end", t_end)
    a = dde._as_states("y1_0", y1_0)
    b = dde._as_states("y2_0", y2_0)
    try:
        a, b, idx = np.broadcast_arrays(a, b, np.arange(len(models)))
    except ValueError:
        raise InputError(f"y1_0, y2_0 and the models must broadcast together, got {np.size(y1_0)}, "
                         f"{np.size(y2_0)} and {len(models)}") from None
    a, b, idx = a.ravel(), b.ravel(), idx.ravel()
    n = a.size
    blocks = check.integer_at_least("blocks", blocks, 2)
    renormalize = check.positive("renormalize", renormalize)
    try:
        t0, t1 = tangent
    except (TypeError, ValueError):
        raise InputError(f"tangent must be two numbers (a vector of the state space), got {tangent!r}") from None
    v = np.array([check.finite("tangent[0]", t0), check.finite("tangent[1]", t1)])
    if not np.any(v):
        raise InputError("tangent must not be the zero vector")
    tau = models[0].tau
    h, m = dde.grid_step(tau, step)
    transient, nsteps, n_tr = measured_steps(t_end, transient, blocks, h)
    R = m + 2
    nbytes, minutes = cost(n, t_end, tau, step, blocks)
    limits.check(f"the Lyapunov exponent of {n} trajector{'y' if n == 1 else 'ies'} to t = {t_end:g} at step {h:.3g}",
                 nbytes=nbytes, minutes=minutes, max_memory=max_memory, max_time=max_minutes)
    renorm = max(1, int(round(renormalize / h)))
    checkpoints = np.unique(n_tr + np.rint(np.arange(blocks + 1) * (nsteps - n_tr) / blocks).astype(np.int64))
    params = np.array([[float(getattr(models[k], name)) for name in _PARAMS] for k in idx])
    # one coefficient set for every lane: the blocked kernel that computes the forcing once per block
    shared = tuple(float(x) for x in params[0]) if np.all(params == params[0]) else None
    radius = np.array([_radius(models[k], escape_radius) for k in range(len(models))])[idx]
    y0 = np.ascontiguousarray(np.stack([a, b], axis=1))

    ring = np.zeros((n, R, 8))
    h0 = np.empty((n, 2))
    hd = np.empty((n, 2))
    kexp = np.zeros(n, dtype=np.int64)
    logs = np.full((n, checkpoints.size), np.nan)
    cpos = np.zeros(n, dtype=np.int64)
    active = np.ones(n, dtype=np.bool_)
    escaped = np.zeros(n, dtype=np.bool_)
    tesc = np.full(n, np.nan)
    final = np.full((n, 2), np.nan)
    _start(y0, v, params, m, R, ring, h0, hd)
    bar = None
    if progress:
        from qcar.progress import progress_bar

        bar = progress_bar(total=nsteps + 1, unit="step", desc="Lyapunov exponent", leave=False)
    try:
        k = 0
        while k <= nsteps:
            live = int(active.sum())
            if live == 0:
                break
            k1 = min(nsteps + 1, k + max(1, _CALL_WORK // live))
            if shared is None:
                _advance_each(k, k1, nsteps, h, m, R, renorm, checkpoints, params, radius, ring, h0, hd, kexp, logs,
                              cpos, active, escaped, tesc, final)
            else:
                _advance_shared(k, k1, nsteps, h, m, R, renorm, checkpoints, shared, radius, ring, h0, hd, kexp,
                                logs, cpos, active, escaped, tesc, final, _BLOCK)
            if bar is not None:
                bar.update(k1 - k)
            k = k1
    finally:
        if bar is not None:
            bar.close()
    times = checkpoints * h
    with np.errstate(invalid="ignore"):
        block = np.diff(logs, axis=1) / np.diff(times)
        exponent = (logs[:, -1] - logs[:, 0]) / (times[-1] - times[0])
        spread = np.std(block, axis=1, ddof=1)
    half = float(stdtrit(block.shape[1] - 1, 0.975)) * spread / math.sqrt(block.shape[1])
    exponent = np.where(escaped, np.nan, exponent)
    ci = np.stack([exponent - half, exponent + half], axis=1)
    block = np.where(escaped[:, None], np.nan, block)
    return LyapunovResult(exponent=exponent, ci=ci, block_exponents=block, escaped=escaped, escape_time=tesc,
                          y1=final[:, 0], y2=final[:, 1], step=h, transient=float(times[0]),
                          t_end=float(nsteps * h), renormalize=renorm * h)
