"""The largest Lyapunov exponent of the DDE, Eq. (5) or a declared model, for many trajectories (or parameter
sets) at once.

Method
------
The tangent (variational) equation of Eq. (5),

    δ'(t) = J0(t) δ(t) + J1 δ(t − τ),

J0 = ∂f/∂y and J1 = ∂f/∂y(t−τ) along the trajectory (``generated.model.rhs_jacobian``,
derived by SymPy from the same field as ``generated.model.rhs``; for a declared model
(``qcar.models``) the ``rhs_jacobian`` of its generated module, whose non-smooth terms
y|y|, ẏ|ẏ| have their a.e. derivative 2|y|, 2|ẏ|), is integrated beside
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

import importlib.util
import math
import sys
from dataclasses import dataclass

import numpy as np
from scipy.special import stdtrit

from generated import model as _gen_model
from qcar import _lyapunov_kernels, dde, kernel_cache, limits
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import DeclaredModel, Model, as_model

__all__ = ["LyapunovResult", "largest_lyapunov", "cost", "measured_steps", "DEFAULT_BLOCKS", "DEFAULT_RENORMALIZE",
           "DEFAULT_TANGENT", "NS_PER_STEP"]

DEFAULT_BLOCKS = 10
"""Blocks of the confidence interval (block means of the exponent)."""

DEFAULT_RENORMALIZE = 1.0
"""Time between renormalisations of the tangent segment."""

DEFAULT_TANGENT = (1.0, 0.0)
"""Initial tangent vector (constant on the history interval): a displacement of the initial state."""

NS_PER_STEP = limits.LYAPUNOV_NS_PER_STEP
"""Conservative cost of one trajectory-and-tangent RK4 step, ns (``qcar.limits.LYAPUNOV_NS_PER_STEP``)."""

_BLOCK = 32  # lanes per block of the shared-coefficient kernel (their rings, 8 (m + 2) doubles each, stay in cache)
_CALL_WORK = 1 << 23  # trajectory-steps per compiled call (about 0.1-0.2 s): Ctrl-C is seen between calls

_KERNELS = _lyapunov_kernels
"""The compiled kernels of the paper's model (``qcar._lyapunov_kernels`` on ``generated.model``)."""
_CACHE = _KERNELS._CACHE
_VARIANTS: dict = {}


def kernels_for(field):
    """The compiled kernels of a model's field module: the paper's, or an instance of ``qcar._lyapunov_kernels``
    built on a declared model's ``rhs`` and ``rhs_jacobian`` (compiled once per process, cached on disk under
    its own key), as ``qcar.dde.kernels_for`` builds the integrator's."""
    if field is _gen_model:
        return _KERNELS
    key = kernel_cache.sources_sha256(field.rhs, field.rhs_jacobian)[:20]
    if key not in _VARIANTS:
        name = f"qcar._lyapunov_kernels_{key}"
        spec = importlib.util.spec_from_file_location(name, _lyapunov_kernels.__file__)
        mod = importlib.util.module_from_spec(spec)
        mod.FIELD = field.rhs
        mod.JACOBIAN = field.rhs_jacobian
        sys.modules[name] = mod        # numba's cache finds a kernel's module by name when it loads the kernel
        spec.loader.exec_module(mod)
        _VARIANTS[key] = mod
    return _VARIANTS[key]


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
    """The models of a call, one or a sequence: the paper's (:class:`Model`) or declared ones
    (:class:`qcar.model.DeclaredModel`), every one of them on one field and one delay."""
    if isinstance(models, (Model, DeclaredModel)):
        return [models]
    try:
        out = [as_model(m, declared=True) for m in models]
    except TypeError:
        raise InputError(f"model must be a qcar.model.Model or DeclaredModel or a sequence of them, got "
                         f"{type(models).__name__}") from None
    if not out:
        raise InputError("model must not be an empty sequence")
    if len({m.field.__name__ for m in out}) > 1:
        raise InputError("every model of one batch must be the same model (one field, compiled once); call once "
                         "per model")
    taus = {m.tau for m in out}
    if len(taus) > 1:
        raise InputError(f"every model of one batch must have the same delay (the grid divides it), got "
                         f"{len(taus)} delays; call once per delay")
    return out


def _radius(model, escape_radius) -> float:
    if escape_radius is None:
        from qcar.basins import default_escape

        if model.declared:           # no saddle distance of Eq. (5): only a non-finite state escapes
            return math.inf

        return default_escape(model) if model.has_saddles else math.inf
    x = float(escape_radius)
    if x == math.inf:
        return x
    return check.positive("escape_radius", x)


MAX_STEPS = 1e15
"""Most steps of one run: below 2^53, where a double still counts steps exactly."""


def measured_steps(t_end: float, transient, blocks: int, h: float) -> tuple[float, int, int]:
    """(transient, steps to ``t_end``, steps of the transient) of a run at step ``h``, checked before any work.

    ``transient`` None is t_end/5. Raises ``InputError`` if ``t_end`` is not positive, ``transient`` negative,
    ``blocks`` below 2, or fewer than ``blocks`` steps are left to measure.
    """
    t_end = check.positive("t_end", t_end)
    transient = t_end / 5 if transient is None else check.nonnegative("transient", transient)
    blocks = check.integer_at_least("blocks", blocks, 2)
    if t_end / h > MAX_STEPS:
        raise InputError(f"t_end = {t_end:g} is {t_end / h:.3g} steps of {h:.3g}, more than the {MAX_STEPS:.0e} "
                         "steps a run can count; give a shorter run")
    if transient >= t_end:
        raise InputError(f"transient = {transient:g} must be shorter than the run (t_end = {t_end:g})")
    nsteps = int(math.ceil(t_end / h * (1 - 1e-12)))
    n_tr = int(math.ceil(transient / h * (1 - 1e-12)))
    if nsteps - n_tr < blocks:
        raise InputError(f"transient = {transient:g} leaves fewer than blocks = {blocks} steps before "
                         f"t_end = {t_end:g}; give a shorter transient or a longer run")
    return transient, nsteps, n_tr


def cost(n: int, t_end: float, tau: float, step=None, blocks: int = DEFAULT_BLOCKS) -> tuple[float, float]:
    """(bytes, minutes) of :func:`largest_lyapunov` for ``n`` trajectories (``qcar.limits``' cost model)."""
    h, m = dde.grid_step(tau, step)
    return limits.lyapunov_cost(n, t_end, h, m, blocks)


def largest_lyapunov(model, y1_0, y2_0, t_end, *, transient=None, blocks=DEFAULT_BLOCKS,
                     renormalize=DEFAULT_RENORMALIZE, step=None, escape_radius=None, tangent=DEFAULT_TANGENT,
                     progress=False, max_memory=None, max_minutes=None) -> LyapunovResult:
    """Largest Lyapunov exponent of Eq. (5), or of a declared model, along trajectories from the initial states
    given (constant history).

    Parameters
    ----------
    model : Model or DeclaredModel, or a sequence of them
        One model for every trajectory, or one per trajectory (a parameter batch, all of one model and with the
        same τ); broadcast with the initial states.  The field, its Jacobian and the order of the coefficients
        are the model's generated module's (``model.field``).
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
        Escape rule on |y1|: default twice the saddle distance for λ < 0 (as ``qcar basin``), none for λ >= 0
        and for a declared model (only a non-finite state escapes); ``math.inf`` for none.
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
    renorm = max(1, int(round(min(renormalize, t_end) / h)))      # an interval past the run: none within it
    checkpoints = np.unique(n_tr + np.rint(np.arange(blocks + 1) * (nsteps - n_tr) / blocks).astype(np.int64))
    radius = np.array([_radius(models[k], escape_radius) for k in range(len(models))])[idx]   # checked first
    K = kernels_for(models[0].field)
    # each model's coefficients in its field's argument order (read from the generated signature)
    params = np.array([models[k].rhs_args() for k in idx], dtype=float)
    # one coefficient set for every lane: the blocked kernel that computes the forcing once per block
    shared = tuple(float(x) for x in params[0]) if np.all(params == params[0]) else None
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
    K._start(y0, v, params, m, R, ring, h0, hd)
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
                K._advance_each(k, k1, nsteps, h, m, R, renorm, checkpoints, params, radius, ring, h0, hd, kexp,
                                logs, cpos, active, escaped, tesc, final)
            else:
                K._advance_shared(k, k1, nsteps, h, m, R, renorm, checkpoints, shared, radius, ring, h0, hd,
                                  kexp, logs, cpos, active, escaped, tesc, final, _BLOCK)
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
