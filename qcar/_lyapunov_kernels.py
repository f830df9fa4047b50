"""The compiled kernels of qcar.lyapunov: a trajectory and its tangent as one RK4 system (numba).

The field and its Jacobian are ``generated.model.rhs`` and ``rhs_jacobian`` (the paper's Eq. (5)), or, in an
instance of this module built by ``qcar.lyapunov.kernels_for``, a declared model's ``rhs`` and ``rhs_jacobian``
set as the module globals ``FIELD`` and ``JACOBIAN`` before its body runs.  Both take the state, the delayed
state and t, then the model's coefficients in their declared order; the kernels pass the coefficients on as
one tuple (``*p``) of ``NPAR`` numbers read from the field's signature, so no name of a coefficient is written
here.  The on-disk cache is keyed on this file and on the sources of the two functions
(``qcar.kernel_cache``).  What the kernels do is described in ``qcar.lyapunov``.
"""

from __future__ import annotations

import inspect
import math

import numba
import numpy as np
from numba.np.unsafe.ndarray import to_fixed_tuple

from qcar import kernel_cache

if "FIELD" not in globals():
    from generated.model import rhs as FIELD
    from generated.model import rhs_jacobian as JACOBIAN

_STATE = ("y1", "y2", "y1_delayed", "y2_delayed", "t")
_ARGS = tuple(inspect.signature(FIELD).parameters)
if _ARGS[:5] != _STATE or tuple(inspect.signature(JACOBIAN).parameters) != _ARGS:
    raise RuntimeError(f"{FIELD.__module__}: rhs takes {_ARGS} and rhs_jacobian "
                       f"{tuple(inspect.signature(JACOBIAN).parameters)}; qcar.lyapunov binds {_STATE} and then "
                       "the same coefficients for both")
NPAR = len(_ARGS) - 5
"""How many coefficients the field takes after (y1, y2, y1_delayed, y2_delayed, t): a compile-time constant."""

_LN2 = math.log(2.0)

_CACHE = kernel_cache.cache_keyed_on(globals(), FIELD, JACOBIAN)
"""As in ``qcar._dde_kernels``: the on-disk kernel cache is keyed on this file and on the sources of the field
and Jacobian compiled in."""

_rhs = numba.njit(cache=_CACHE)(FIELD)
_jac = numba.njit(cache=_CACHE)(JACOBIAN)


@numba.njit(cache=_CACHE, inline="always")
def _field(y1, y2, d1, d2, e1, e2, f1, f2, t, p):
    """The joint field: (dy/dt, dδ/dt) at state y, delayed state d, tangent e = (e1, e2) and delayed tangent f."""
    a, b = _rhs(y1, y2, d1, d2, t, *p)
    j = _jac(y1, y2, d1, d2, t, *p)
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
        a, b, g1, g2 = _field(y1, y2, y1, y2, v[0], v[1], v[0], v[1], 0.0, to_fixed_tuple(params[i], NPAR))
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
        p = to_fixed_tuple(params[i], NPAR)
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
