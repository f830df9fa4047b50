"""The compiled kernel of qcar.road: fixed-step RK4 of Eq. (5) driven by a sampled forcing per trajectory (numba).

The field is ``generated.model.rhs`` called with F0 = 0 (its sine term vanishes), and the sampled forcing g(t) is
added to dy2/dt: the model's base excitation enters Eq. (5) as the additive term F0 sin Ωt, and a road's is
−ẍ0(t) in its place (``qcar.road`` checks that additivity on the generated field before it uses this kernel).
The scheme is ``qcar.dde``'s: the step h = τ/m puts the delayed arguments of the stages on a grid point, a grid
midpoint (the cubic Hermite interpolant of the stored states and first stages) and the next grid point; before
t = τ the delayed state is the constant history, the initial state.  The forcing is given at every half step
t = j h/2, j = 0 … 2·nsteps, which are exactly the RK4 stage times, so no interpolation of it is needed.

The field is ``generated.model.rhs``, or, in an instance of this module built by ``qcar.road.kernels_for``, a
declared model's ``rhs`` set as the module global ``FIELD`` before its body runs.  The on-disk cache is keyed on
this file and on the field's source (``qcar.kernel_cache``), so each field's kernel is cached under its own key.
"""

from __future__ import annotations

import numba
import numpy as np

from qcar import kernel_cache

if "FIELD" not in globals():
    from generated.model import rhs as FIELD

_CACHE = kernel_cache.cache_keyed_on(globals(), FIELD)
"""Whether the kernel uses numba's on-disk cache (keyed on this file and on the source of ``FIELD``)."""

_rhs = numba.njit(cache=_CACHE)(FIELD)


@numba.njit(cache=_CACHE, inline="always")
def _field(y1, y2, d1, d2, t, g, params):
    """Eq. (5)'s field without its sine (F0 = 0 in ``params``) plus the sampled forcing g."""
    a, b = _rhs(y1, y2, d1, d2, t, *params)
    return a, b + g


@numba.njit(cache=_CACHE, inline="always")
def _bounded(y1, y2, radius):
    """The escape rule: |y1| <= radius and the state is finite (nan counts as escaped)."""
    return (abs(y1) <= radius) & (abs(y2) < np.inf)


@numba.njit(cache=_CACHE, inline="always")
def _step(y1, y2, k11, k12, dm1, dm2, db1, db2, t, h, g0, gm, g1, params, ode):
    """One RK4 step from (y1, y2) at t with first stage (k11, k12); the delayed state at t + h/2 and t + h (unused
    for ``ode``), the forcing at t, t + h/2, t + h.  Returns the new state and its first stage."""
    half = 0.5 * h
    s1 = y1 + half * k11
    s2 = y2 + half * k12
    if ode:
        k21, k22 = _field(s1, s2, s1, s2, t + half, gm, params)
    else:
        k21, k22 = _field(s1, s2, dm1, dm2, t + half, gm, params)
    s1 = y1 + half * k21
    s2 = y2 + half * k22
    if ode:
        k31, k32 = _field(s1, s2, s1, s2, t + half, gm, params)
    else:
        k31, k32 = _field(s1, s2, dm1, dm2, t + half, gm, params)
    s1 = y1 + h * k31
    s2 = y2 + h * k32
    if ode:
        k41, k42 = _field(s1, s2, s1, s2, t + h, g1, params)
    else:
        k41, k42 = _field(s1, s2, db1, db2, t + h, g1, params)
    z1 = y1 + h / 6.0 * (k11 + 2.0 * (k21 + k31) + k41)
    z2 = y2 + h / 6.0 * (k12 + 2.0 * (k22 + k32) + k42)
    if ode:
        f1, f2 = _field(z1, z2, z1, z2, t + h, g1, params)
    else:
        f1, f2 = _field(z1, z2, db1, db2, t + h, g1, params)
    return z1, z2, f1, f2


@numba.njit(cache=_CACHE, parallel=True)
def road_run(forcing, h, m, nsteps, params, radius, travel, first, block, out_acc, out_stats, out_esc, out_tesc):
    """Integrate every trajectory from rest (y = y' = 0, constant history) under its own sampled forcing.

    Trajectories are integrated in blocks of ``block`` lanes (one block per parallel iteration), time outermost
    and the lanes innermost, so that the arithmetic of a step runs vectorised over the lanes.

    Parameters
    ----------
    forcing : (2 nsteps + 1, n) array
        The dimensionless forcing of trajectory i at t = j h/2 (column i).
    h, m, nsteps : the step, the steps per delay (0: no delay) and the number of steps.
    params : tuple
        ``generated.model.rhs``'s coefficients after t, with F0 = 0.
    radius : float
        Escape radius on |y1|: a trajectory beyond it (or not finite) is marked escaped, and its state is held at
        rest from then on (its outputs are not to be used).
    travel : float
        The travel limit of the statistics.
    first : int
        The first grid index analysed (the warm-up is before it).
    out_acc : (nsteps + 1 - first, n) array
        The body's acceleration (the field's dy2/dt minus the forcing: ẍ = ÿ + ẍ0, in model units) at the grid
        times first, first + 1, …
    out_stats : (3, n) array
        Over the analysed grid times: the sum of y1², the count with |y1| > travel, and the count of up-crossings
        of |y1| through travel (from the grid time before to the one after).
    out_esc, out_tesc : (n,) arrays
        Whether each escaped, and the grid time at which it did (nan if not).
    """
    n = forcing.shape[1]
    R = m + 2
    nblocks = (n + block - 1) // block
    ode = m == 0
    for b in numba.prange(nblocks):
        lo = b * block
        w = min(n, lo + block) - lo
        ring = np.zeros((R, 4, w))
        sy = np.zeros(w)
        nover = np.zeros(w)
        nup = np.zeros(w)
        over = np.zeros(w)
        esc = np.zeros(w, dtype=np.bool_)
        tesc = np.full(w, np.nan)
        for p in range(w):
            a0, c0 = _field(0.0, 0.0, 0.0, 0.0, 0.0, forcing[0, lo + p], params)
            ring[0, 2, p] = a0
            ring[0, 3, p] = c0
            if first == 0:
                out_acc[0, lo + p] = c0 - forcing[0, lo + p]
        cur = 0
        for k in range(nsteps):
            t = k * h
            nxt = cur + 1 if cur + 1 < R else 0
            j0 = k - m
            hist = ode or j0 < 0
            sa = 0
            sb = 0
            if not hist:
                sa = cur - m if cur >= m else cur - m + R
                sb = sa + 1 if sa + 1 < R else 0
            row = k + 1 - first
            keep = row >= 0
            wr = row if keep else 0
            later = 1.0 if row > 0 else 0.0
            g0s = forcing[2 * k]
            gms = forcing[2 * k + 1]
            g1s = forcing[2 * k + 2]
            if ode:
                for p in range(w):
                    z1, z2, f1, f2 = _step(ring[cur, 0, p], ring[cur, 1, p], ring[cur, 2, p], ring[cur, 3, p], 0.0,
                                           0.0, 0.0, 0.0, t, h, g0s[lo + p], gms[lo + p], g1s[lo + p], params, True)
                    ring[nxt, 0, p] = z1
                    ring[nxt, 1, p] = z2
                    ring[nxt, 2, p] = f1
                    ring[nxt, 3, p] = f2
            elif hist:
                for p in range(w):
                    z1, z2, f1, f2 = _step(ring[cur, 0, p], ring[cur, 1, p], ring[cur, 2, p], ring[cur, 3, p], 0.0,
                                           0.0, 0.0, 0.0, t, h, g0s[lo + p], gms[lo + p], g1s[lo + p], params, False)
                    ring[nxt, 0, p] = z1
                    ring[nxt, 1, p] = z2
                    ring[nxt, 2, p] = f1
                    ring[nxt, 3, p] = f2
            else:
                for p in range(w):
                    db1 = ring[sb, 0, p]
                    db2 = ring[sb, 1, p]
                    dm1 = 0.5 * (ring[sa, 0, p] + db1) + 0.125 * h * (ring[sa, 2, p] - ring[sb, 2, p])
                    dm2 = 0.5 * (ring[sa, 1, p] + db2) + 0.125 * h * (ring[sa, 3, p] - ring[sb, 3, p])
                    z1, z2, f1, f2 = _step(ring[cur, 0, p], ring[cur, 1, p], ring[cur, 2, p], ring[cur, 3, p], dm1,
                                           dm2, db1, db2, t, h, g0s[lo + p], gms[lo + p], g1s[lo + p], params, False)
                    ring[nxt, 0, p] = z1
                    ring[nxt, 1, p] = z2
                    ring[nxt, 2, p] = f1
                    ring[nxt, 3, p] = f2
            # the statistics and the escape count without branches (the loops stay vectorised); before ``first``
            # nothing counts.  An escaped lane is held at rest, so it is counted once
            nbad = 0
            if keep:
                for p in range(w):
                    z1 = ring[nxt, 0, p]
                    now = 1.0 if abs(z1) > travel else 0.0
                    out_acc[wr, lo + p] = ring[nxt, 3, p] - g1s[lo + p]
                    sy[p] += z1 * z1
                    nover[p] += now
                    nup[p] += now * (1.0 - over[p]) * later
                    over[p] = now
                    nbad += 0 if _bounded(z1, ring[nxt, 1, p], radius) else 1
            else:
                for p in range(w):
                    nbad += 0 if _bounded(ring[nxt, 0, p], ring[nxt, 1, p], radius) else 1
            if nbad > 0:
                for p in range(w):
                    if not _bounded(ring[nxt, 0, p], ring[nxt, 1, p], radius):
                        esc[p] = True
                        tesc[p] = (k + 1) * h
                        for r in range(R):
                            for c in range(4):
                                ring[r, c, p] = 0.0
            cur = nxt
        for p in range(w):
            out_stats[0, lo + p] = sy[p]
            out_stats[1, lo + p] = nover[p]
            out_stats[2, lo + p] = nup[p]
            out_esc[lo + p] = esc[p]
            out_tesc[lo + p] = tesc[p]
