"""Many trajectories of the delayed-feedback model, Eq. (5), integrated at once.

Method
------
Fixed-step classical Runge–Kutta (RK4) with the constant delay handled
exactly on an aligned grid:

* The step is ``h = tau / m`` with the integer ``m = ceil(tau / step)``, so the
  delayed arguments of the stages, ``t_n - tau``, ``t_n + h/2 - tau`` and
  ``t_n + h - tau``, are a grid point, a grid midpoint and the next grid point.
  Grid values are stored exactly; a midpoint is the cubic Hermite interpolant of
  the two stored states and their stored derivatives (the RK4 first stages),
  ``y(t_k + h/2) = (y_k + y_{k+1})/2 + h (f_k - f_{k+1})/8``, whose
  O(h^4) error keeps the method fourth order.
* The history discontinuity at t = 0 is respected: the breaking points
  0, tau, 2 tau, ... are grid points, a step's delayed arguments never straddle
  t = 0, arguments in [-tau, 0] are taken from the history itself (evaluated
  exactly at the stage times), and if the history does not join the initial
  state continuously the one-sided derivative at t = tau is used on each side.
* tau = 0 is the ODE: the "delayed" arguments are the stage values.
* A trajectory whose |y1| exceeds ``escape_radius`` (or whose state stops being
  finite) is frozen at the first grid time beyond it and leaves the active set:
  the active trajectories are kept contiguous by swapping, so escaped ones cost
  nothing afterwards.
* With ``settle=(period, tol)`` a trajectory is also stopped once it has settled
  on a period-``period`` orbit: its states at t = period, 2 period, ... (dense
  output) changed by at most ``tol`` (in each component) over each of the last
  ``SETTLE_REPEATS`` periods. It counts as not escaped. This is for fates
  (safe basins): a trajectory that has converged onto a stable periodic orbit
  inside the escape radius does not escape later, and stopping it saves most
  of a smooth basin's work; the final state of a settled trajectory is its
  state at the last period checked, not at ``t_end``.

A compiled kernel (numba) does all of it; the right-hand side is
``generated.model.rhs`` compiled by numba, never a copy. Trajectories are
split into blocks of up to 256 (formed without regard to the number of threads;
a trajectory's arithmetic does not depend on its block or place in it, so
results are identical for any thread count); each block runs time-outer /
trajectory-inner, which keeps its ring buffer of past states in cache and lets
the compiler hoist the forcing term out of the inner loop and vectorize it over
trajectories. A step evaluates stages 2-4 and then the first stage at the new
grid point (whose delayed argument is stage 4's), so one pass over the
trajectories reads the ring and writes one slot of it. The kernel is called
repeatedly for a bounded number of trajectory-steps (about 0.15 s of work), the
blocks' state kept between calls, so that Ctrl-C interrupts a long run
promptly; between calls, once escapes have emptied a quarter of the lanes, the
live trajectories are packed into fewer full blocks. Neither where the calls
split the run nor the packing changes a bit of the result.

Default step: ``DEFAULT_STEP = 0.01`` (then reduced to tau/ceil(tau/0.01) so
that tau is a whole number of steps). At the paper's parameters it agrees with
a DOP853 method-of-steps solution at rtol = 1e-13 to about 1e-9 over 50 time
units on bounded trajectories (see tests/qcar/test_dde.py).
"""

from __future__ import annotations

import importlib.util
import math
import sys
from dataclasses import dataclass

import numpy as np

from generated import model as _gen_model
from qcar import _dde_kernels, kernel_cache, limits
from qcar import validation as check
from qcar.conventions import DEFAULT_STEP
from qcar.errors import InputError
from qcar.model import Model, as_model

__all__ = ["DEFAULT_STEP", "DDESolution", "solve", "grid_step"]


_BLOCK = 256  # trajectories per kernel block: ring buffer of a block stays in L2 cache
_GROUP_BYTES = 1 << 26  # kernel state (mostly ring buffers) of the trajectories integrated together
_CALL_WORK = 1 << 25  # trajectory-steps per compiled call (about 0.15 s): Ctrl-C is seen between calls
_MIN_PACKED_BLOCKS = 8  # blocks are packed only into at least this many (so that all threads keep work)
SETTLE_REPEATS = 2
"""Periods over which a trajectory's stroboscopic state must stay within ``tol`` to count as settled."""

_KERNELS = _dde_kernels
"""The compiled kernels of the paper's model (``qcar._dde_kernels`` on ``generated.model.rhs``)."""
_CACHE = _dde_kernels._CACHE
_start, _advance, _pack, _retire = _KERNELS._start, _KERNELS._advance, _KERNELS._pack, _KERNELS._retire
_VARIANTS: dict = {}


def kernels_for(field):
    """The compiled kernels of a model's field module: the paper's, or an instance of ``qcar._dde_kernels``
    built on a declared model's ``rhs`` (compiled once per process, cached on disk under its own key)."""
    if field is _gen_model:
        return _KERNELS
    # named by the field's source, which is what the on-disk cache is keyed on: a cached kernel names its module,
    # and a field of the same source (another model file's, or the same one derived again) is the same kernel
    key = kernel_cache.sources_sha256(field.rhs)[:20]
    if key not in _VARIANTS:
        name = f"qcar._dde_kernels_{key}"
        spec = importlib.util.spec_from_file_location(name, _dde_kernels.__file__)
        mod = importlib.util.module_from_spec(spec)
        mod.FIELD = field.rhs
        sys.modules[name] = mod        # numba's cache finds a kernel's module by name when it loads the kernel
        spec.loader.exec_module(mod)
        _VARIANTS[key] = mod
    return _VARIANTS[key]



@dataclass(frozen=True)
class DDESolution:
    """Result of :func:`solve`.

    Attributes
    ----------
    t : float
        Final time (``t_end``).
    y1, y2 : ndarray, shape (n,)
        State at ``t_end`` (for an escaped trajectory: the state at its escape time).
    escaped : ndarray of bool, shape (n,)
        Whether |y1| exceeded the escape radius (or the state stopped being finite).
    escape_time : ndarray, shape (n,)
        First grid time with |y1| > escape radius; nan if not escaped.
    samples : ndarray, shape (len(sample_times), n, 2), or None
        (y1, y2) at the requested times (cubic Hermite dense output), nan at
        times after the last grid point before escape.
    step : float
        The step actually used (tau is a whole number of steps).
    steps_taken : ndarray of int64, shape (n,)
        RK4 steps each trajectory was advanced (its cost).
    settle_time : ndarray, shape (n,), or None
        With ``settle``: the time (a multiple of the period) at which a trajectory
        was found settled and stopped, nan for the others; None without ``settle``.
    """

    t: float
    y1: np.ndarray
    y2: np.ndarray
    escaped: np.ndarray
    escape_time: np.ndarray
    samples: np.ndarray | None
    step: float
    steps_taken: np.ndarray
    settle_time: np.ndarray | None = None


def grid_step(tau: float, step: float | None = None) -> tuple[float, int]:
    """The step actually used and the number of steps per delay.

    Parameters
    ----------
    tau : float
        Delay (>= 0).
    step : float, optional
        Largest acceptable step; default ``DEFAULT_STEP``.

    Returns
    -------
    h, m : float, int
        ``h = tau / m`` with ``m = ceil(tau / step)`` (``h = step``, ``m = 0`` for tau = 0).
    """
    step = DEFAULT_STEP if step is None else check.positive("step", step)
    tau = check.nonnegative("tau", tau)
    if tau == 0.0:
        return step, 0
    m = int(math.ceil(tau / step * (1 - 1e-12)))
    return tau / m, m


def _as_states(name, value):
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1:
        raise InputError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    return check.finite_array(name, arr)


def settle_samples(t_end: float, settle) -> int:
    """Stroboscopic samples a run with ``settle=(period, tol)`` keeps per trajectory (the multiples of the period
    before ``t_end``); 0 for ``settle=None``."""
    return 0 if settle is None else max(0, math.ceil(t_end / settle[0] * (1 - 1e-12)) - 1)


def _history_values(history, tau, h, m, n):
    """History at the 2m+1 stage times -tau + j h/2, shape (n, 2m+1, 2); None if constant."""
    if history is None or m == 0:
        return None
    times = -tau + 0.5 * h * np.arange(2 * m + 1)
    times[-1] = 0.0
    out = np.empty((n, 2 * m + 1, 2))
    if callable(history):
        for j, tj in enumerate(times):
            try:
                a, b = history(float(tj))
            except (TypeError, ValueError) as exc:
                raise InputError(f"history(t) must return a pair (y1, y2); it failed at t = {tj:g}: {exc}") from None
            out[:, j, 0] = np.broadcast_to(np.asarray(a, dtype=float), (n,))
            out[:, j, 1] = np.broadcast_to(np.asarray(b, dtype=float), (n,))
    else:
        try:
            ts, a, b = history
        except (TypeError, ValueError):
            raise InputError("history must be None, a callable h(t) -> (y1, y2) or a tuple "
                             "(t_samples, y1_samples, y2_samples)") from None
        ts = check.finite_array("history t_samples", ts)
        if ts.ndim != 1 or ts.size < 2 or np.any(np.diff(ts) <= 0):
            raise InputError("history t_samples must be a strictly increasing 1-D array of at least 2 times")
        if ts[0] > -tau * (1 - 1e-12) or ts[-1] < 0:
            raise InputError(f"history t_samples must cover [-tau, 0] = [{-tau:g}, 0], "
                             f"got [{ts[0]:g}, {ts[-1]:g}]")
        for c, ys in enumerate((a, b)):
            ys = check.finite_array("history samples", ys)
            if ys.shape[0] != ts.size or ys.ndim > 2 or (ys.ndim == 2 and ys.shape[1] not in (1, n)):
                raise InputError(f"history samples must have shape ({ts.size},) or ({ts.size}, {n}), "
                                 f"got {ys.shape}")
            if ts.size >= 4:
                from scipy.interpolate import CubicSpline

                vals = CubicSpline(ts, ys, axis=0)(times)
            else:
                vals = np.array([np.interp(times, ts, col) for col in np.atleast_2d(ys.T)]).T
            vals = vals.reshape(times.size, -1)
            out[:, :, c] = np.broadcast_to(vals.T, (n, times.size))
    if not np.all(np.isfinite(out)):
        raise InputError("history must be finite on [-tau, 0]")
    return out


def solve(model: Model, y1_0, y2_0, t_end, *, step=None, history=None, escape_radius=None,
          sample_times=None, settle=None, progress=False, max_memory=None, max_minutes=None,
          quiet=False) -> DDESolution:
    """Integrate Eq. (5) for many initial states at once (fixed-step RK4, exact constant delay).

    Eq. (5): y'' + y + λ y³ + α y' + β y'³ = U + F0 sin(Ω t),
    U = feedback_sign·(b1 y(t − τ) + b2 y'(t − τ)), in the state space
    y1 = y, y2 = y' (right-hand side ``generated.model.rhs``).

    Parameters
    ----------
    model : Model or DeclaredModel
        Coefficients, delay and feedback sign (or a declared model: its own field).
    y1_0, y2_0 : float or array_like, shape (n,)
        Initial states at t = 0 (broadcast together).
    t_end : float
        Final time (> 0).
    step : float, optional
        Largest step; default ``DEFAULT_STEP`` = 0.01. The step used is
        tau/ceil(tau/step) so that tau is a whole number of steps.
    history : None, callable, or tuple, optional
        The state for t <= 0. None: constant, equal to the initial state.
        Callable: ``h(t) -> (y1, y2)`` (scalars or arrays of shape (n,)).
        Tuple ``(t_samples, y1_samples, y2_samples)``: samples covering
        [-tau, 0], shape (K,) or (K, n), interpolated by a cubic spline.
    escape_radius : float, optional
        A trajectory with |y1| > escape_radius is stopped and marked escaped.
        Default: no radius (only a non-finite state counts as escape).
    sample_times : array_like, optional
        Times in [0, t_end] (sorted here) at which to return the state.
    settle : (period, tol), optional
        Stop a trajectory once its states at t = period, 2 period, ... (before
        t_end) have changed by at most ``tol`` in each component over each of
        the last ``SETTLE_REPEATS`` periods, and count it as not escaped (see
        the module docstring; for fates, so not with ``sample_times``).
    progress : bool
        Show a tqdm bar on stderr (over the time steps of each group of trajectories).

    Returns
    -------
    DDESolution
    """
    run = _prepare(model, y1_0, y2_0, t_end, step=step, history=history, escape_radius=escape_radius,
                   sample_times=sample_times, settle=settle, max_memory=max_memory, max_minutes=max_minutes,
                   quiet=quiet)
    return _integrate(run, progress)


@dataclass(frozen=True)
class _Run:
    """A validated and costed integration (:func:`_prepare`), what :func:`_integrate` needs and nothing else."""

    K: object             # the compiled kernels of the model's field
    y0: np.ndarray        # (n, 2) initial states
    t_end: float
    h: float              # the step (divides tau)
    m: int                # steps per delay
    nsteps: int
    radius: float
    args: tuple           # the field's coefficients, in its argument order
    hist_all: object      # (n, m + 1, 2) history values, or None for a constant history
    st: np.ndarray        # the sample times asked for (unsorted), or the settle times
    order: np.ndarray     # argsort of st
    st_all: np.ndarray    # sorted sample times and the final time, clipped to the grid
    n_settle: int
    tol: float | None
    sampled: bool         # sample_times was given
    settling: bool        # settle was given


def _prepare(model, y1_0, y2_0, t_end, *, step, history, escape_radius, sample_times, settle, max_memory,
             max_minutes, quiet) -> _Run:
    """Every check of :func:`solve`'s arguments and its cost estimate, before any array of the run exists."""
    model = as_model(model, declared=True, what="qcar.dde.solve")
    K = kernels_for(model.field)
    t_end = check.positive("t_end", t_end)
    a = _as_states("y1_0", y1_0)
    b = _as_states("y2_0", y2_0)
    try:
        a, b = np.broadcast_arrays(a, b)
    except ValueError:
        raise InputError(f"y1_0 and y2_0 must have the same length, got {a.size} and {b.size}") from None
    n = a.size
    h, m = grid_step(model.tau, step)
    n_settle, period, tol = 0, None, None
    if settle is not None:
        if sample_times is not None:
            raise InputError("settle stops trajectories before t_end, so it cannot be combined with sample_times")
        try:
            period, tol = settle
        except (TypeError, ValueError):
            raise InputError(f"settle must be a pair (period, tol), got {settle!r}") from None
        period = check.positive("the settle period", period)
        tol = check.positive("the settle tolerance", tol)
        n_settle = settle_samples(t_end, (period, tol))
    n_samples = n_settle if settle is not None else 0 if sample_times is None else int(np.size(sample_times))
    nbytes, minutes = limits.dde_cost(n, t_end, h, m, n_samples, history is not None)
    limits.check(f"integrating {n} trajector{'y' if n == 1 else 'ies'} to t = {t_end:g} at step {h:.3g}"
                 + (f" (the delay tau = {model.tau:g} is shorter than the step asked for, so the step is tau)"
                    if m == 1 and h < 0.5 * (DEFAULT_STEP if step is None else step) else "")
                 + (f" (the delay holds {m:.3g} steps, each kept in memory)" if m > 1e6 else ""),
                 nbytes=nbytes, minutes=minutes, max_memory=max_memory, max_time=max_minutes, quiet=quiet)
    y0 = np.ascontiguousarray(np.stack([a, b], axis=1))
    nsteps = int(math.ceil(t_end / h * (1 - 1e-12)))
    radius = np.inf if escape_radius is None else check.positive("escape_radius", escape_radius)
    if settle is not None:
        st = period * np.arange(1, n_settle + 1)
    elif sample_times is None:
        st = np.empty(0)
    else:
        st = np.atleast_1d(np.asarray(sample_times, dtype=float))
        if st.ndim != 1 or not np.all(np.isfinite(st)):
            raise InputError("sample_times must be a 1-D array of finite times")
        if st.size and (st.min() < 0 or st.max() > t_end * (1 + check.END_ROUNDING)):
            raise InputError(f"sample_times must lie in [0, t_end] = [0, {t_end:g}]")
    order = np.argsort(st, kind="stable")
    st_all = np.concatenate([st[order], [t_end]])  # the final state is the last sample
    # t_end may lie a rounding error (at most END_ROUNDING relative) beyond the last grid time nsteps*h: those
    # times are the last grid time, else the final state and a sample at t_end would never be filled
    st_all = np.minimum(st_all, nsteps * h)
    return _Run(K=K, y0=y0, t_end=t_end, h=h, m=m, nsteps=nsteps, radius=radius,
                args=tuple(float(x) for x in model.rhs_args()), hist_all=_history_values(history, model.tau, h, m, n),
                st=st, order=order, st_all=st_all, n_settle=n_settle, tol=tol, sampled=sample_times is not None,
                settling=settle is not None)


def _integrate(run: _Run, progress: bool) -> DDESolution:
    """Run a prepared integration: groups of trajectories, each advanced by compiled calls of bounded work."""
    K, y0, t_end, h, m, nsteps, radius = run.K, run.y0, run.t_end, run.h, run.m, run.nsteps, run.radius
    params_t, hist_all, st, order, st_all, n_settle, tol = (run.args, run.hist_all, run.st, run.order, run.st_all,
                                                            run.n_settle, run.tol)
    n = y0.shape[0]
    hist_const = hist_all is None

    out_y = np.empty((n, 2))
    esc = np.zeros(n, dtype=np.bool_)
    tesc = np.full(n, np.nan)
    steps = np.zeros(n, dtype=np.int64)
    samp = np.full((st_all.size, n, 2), np.nan) if run.sampled else None
    final = np.full((n, 2), np.nan)
    settled_at = np.full(n, np.nan) if run.settling else None
    # the grid index at which each settle time's dense output is written (the kernel samples t at the top of the
    # iteration for the first grid time n h >= t)
    settle_n = np.ceil(st_all[:n_settle] / h * (1 - 1e-12)).astype(np.int64)
    # ring slots for t_{n-m} ... t_{n+1}: the slot a step writes is never one it reads, so the compiler's
    # run-time overlap check passes and the loop over trajectories runs vectorized
    R = max(m + 2, 3)
    group = max(8 * _BLOCK, _GROUP_BYTES // (8 * (4 * R + 5)) // _BLOCK * _BLOCK)
    groups = range(0, n, group)
    bar = None
    if progress:
        from qcar.progress import progress_bar

        bar = progress_bar(total=len(groups) * (nsteps + 1), unit="step", desc="integrating", leave=False)
    try:
        for s in groups:
            e = min(n, s + group)
            nblocks = -(-(e - s) // _BLOCK)
            hist = np.ascontiguousarray(hist_all[s:e]) if not hist_const else np.empty((1, 1, 2))
            sub_samp = np.full((st_all.size, e - s, 2), np.nan)
            sub_y = np.empty((e - s, 2))
            sub_esc = np.zeros(e - s, dtype=np.bool_)
            sub_t = np.full(e - s, np.nan)
            sub_steps = np.zeros(e - s, dtype=np.int64)
            ring = np.empty((nblocks, R, 4, _BLOCK))
            h0 = np.empty((nblocks, 2, _BLOCK))
            fl = np.empty((nblocks, 2, _BLOCK))
            pos = np.empty((nblocks, _BLOCK), dtype=np.int64)
            state = np.zeros((nblocks, 2), dtype=np.int64)
            K._start(y0[s:e].copy(), hist, hist_const, m, params_t, st_all, sub_samp, ring, h0, fl, pos, state)
            sub_settled = np.full(e - s, np.nan) if run.settling else None
            checked = SETTLE_REPEATS  # the next settle time to check (it needs the SETTLE_REPEATS before it)
            k = 0
            while k <= nsteps:
                # one compiled call advances every block by at most _CALL_WORK trajectory-steps in all, so
                # that a KeyboardInterrupt (seen only between calls) is raised within a fraction of a second
                live = int(state[:nblocks, 0].sum())
                if live == 0:
                    break
                need = -(-live // _BLOCK)
                if 4 * need <= 3 * nblocks and need >= _MIN_PACKED_BLOCKS:
                    # escapes have thinned the blocks: pack the live trajectories into fewer, full blocks
                    # (each lane's state moves whole; the arithmetic of a trajectory does not depend on its lane)
                    K._pack(ring[:nblocks], h0[:nblocks], fl[:nblocks], pos[:nblocks], state[:nblocks], need)
                    nblocks = need
                k1 = min(nsteps + 1, k + max(1, _CALL_WORK // live))
                if checked < n_settle:
                    k1 = min(k1, max(k + 1, int(settle_n[checked]) + 1))  # end the call just after that sample
                K._advance(k, k1, hist, hist_const, h, m, nsteps, params_t, radius, st_all, sub_y, sub_esc, sub_t,
                         sub_steps, sub_samp, ring[:nblocks], h0[:nblocks], fl[:nblocks], pos[:nblocks],
                         state[:nblocks])
                if bar is not None:
                    bar.update(k1 - k)
                k = k1
                if checked < n_settle:
                    checked = _retire_settled(K, checked, n_settle, k, tol, st_all, sub_samp, sub_esc,
                                              sub_settled, sub_y, sub_steps, ring[:nblocks], h0[:nblocks],
                                              fl[:nblocks], pos[:nblocks], state[:nblocks])
            if bar is not None:
                bar.update(nsteps + 1 - k)
            out_y[s:e], esc[s:e], tesc[s:e], steps[s:e], final[s:e] = sub_y, sub_esc, sub_t, sub_steps, sub_samp[-1]
            if samp is not None:
                samp[:, s:e] = sub_samp
            if settled_at is not None:
                settled_at[s:e] = sub_settled
    finally:
        if bar is not None:
            bar.close()
    stopped = esc if settled_at is None else esc | np.isfinite(settled_at)
    y1 = np.where(stopped, out_y[:, 0], final[:, 0])
    y2 = np.where(stopped, out_y[:, 1], final[:, 1])
    samples = None
    if run.sampled:
        samples = np.empty((st.size, n, 2))
        samples[order] = samp[:-1]
    return DDESolution(t=t_end, y1=y1, y2=y2, escaped=esc, escape_time=tesc, samples=samples, step=h,
                       steps_taken=steps, settle_time=settled_at)


def _retire_settled(K, checked, n_settle, k, tol, st_all, samp, esc, settled, out_y, out_steps, ring, h0, fl,
                    pos, state):
    """Stop the live trajectories settled at the settle times ``checked`` ... whose dense output is written.

    Returns the next settle time to check. The trajectories are at grid time k.
    """
    live = state[:, 0] > 0
    if not live.any():
        return n_settle
    written = int(state[live, 1].max())  # blocks with live lanes share their next sample index
    while checked < min(written, n_settle):
        j = checked
        ok = ~esc & np.isnan(settled)
        for r in range(SETTLE_REPEATS):
            ok &= np.all(np.abs(samp[j - r] - samp[j - r - 1]) <= tol, axis=1)  # nan (not reached) fails
        if ok.any():
            settled[ok] = st_all[j]
            out_y[ok] = samp[j, ok]
            out_steps[ok] = k
            K._retire(ring, h0, fl, pos, state, ok)
        checked += 1
    return checked
