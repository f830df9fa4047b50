"""The compiled kernels of qcar.dde: fixed-step RK4 of a delayed field on blocks of trajectories (numba).

The field is ``generated.model.rhs`` (the paper's Eq. (5)), or, in an instance of this module built by
``qcar.dde.kernels_for``, a declared model's ``rhs`` set as the module global ``FIELD`` before its body runs.
The on-disk cache of the kernels is keyed on this file and on the field's source (``qcar.kernel_cache``), so
a regenerated or another field is compiled afresh and cached under its own key.  What the kernels do is
described in ``qcar.dde``.
"""

from __future__ import annotations

import numba
import numpy as np

from qcar import kernel_cache

if "FIELD" not in globals():
    from generated.model import rhs as FIELD

_CACHE = kernel_cache.cache_keyed_on(globals(), FIELD)
"""Whether the kernels use numba's on-disk cache (keyed on this file and on the source of ``FIELD``)."""

_rhs = numba.njit(cache=_CACHE)(FIELD)


@numba.njit(cache=_CACHE, inline="always")
def _hermite(ya, fa, yb, fb, h, theta):
    """Cubic Hermite interpolant on [t_a, t_a + h] at t_a + theta h."""
    t2 = theta * theta
    t3 = t2 * theta
    return ((2 * t3 - 3 * t2 + 1) * ya + (t3 - 2 * t2 + theta) * h * fa
            + (-2 * t3 + 3 * t2) * yb + (t3 - t2) * h * fb)


@numba.njit(cache=_CACHE, inline="always")
def _rk4_step(y1, y2, k11, k12, dm1, dm2, db1, db2, t, h, t1, params, ode):
    """One classical RK4 step of Eq. (5) from (y1, y2) at t_n = t, given its first stage (k11, k12).

    (dm1, dm2) is the delayed state at t + h/2 (stages 2 and 3), (db1, db2) at
    t + h (stage 4, and the first stage of the next step); for ``ode`` (tau = 0)
    the delayed state is the stage's own argument and they are unused. Returns
    the state at t_{n+1} and its derivative there (the next first stage), taken
    at t1 = (n + 1) h, which may differ from t + h in the last bit.
    """
    half = 0.5 * h
    s1 = y1 + half * k11
    s2 = y2 + half * k12
    if ode:
        k21, k22 = _rhs(s1, s2, s1, s2, t + half, *params)
    else:
        k21, k22 = _rhs(s1, s2, dm1, dm2, t + half, *params)
    s1 = y1 + half * k21
    s2 = y2 + half * k22
    if ode:
        k31, k32 = _rhs(s1, s2, s1, s2, t + half, *params)
    else:
        k31, k32 = _rhs(s1, s2, dm1, dm2, t + half, *params)
    s1 = y1 + h * k31
    s2 = y2 + h * k32
    if ode:
        k41, k42 = _rhs(s1, s2, s1, s2, t + h, *params)
    else:
        k41, k42 = _rhs(s1, s2, db1, db2, t + h, *params)
    y1 = y1 + h / 6.0 * (k11 + 2.0 * (k21 + k31) + k41)
    y2 = y2 + h / 6.0 * (k12 + 2.0 * (k22 + k32) + k42)
    if ode:
        f1, f2 = _rhs(y1, y2, y1, y2, t1, *params)
    else:
        f1, f2 = _rhs(y1, y2, db1, db2, t1, *params)
    return y1, y2, f1, f2


@numba.njit(cache=_CACHE, inline="always")
def _bounded(y1, y2, radius):
    """The escape rule: |y1| <= radius and the state is finite (nan counts as escaped)."""
    return (abs(y1) <= radius) & (abs(y2) < np.inf)


@numba.njit(cache=_CACHE, inline="always")
def _move_lane(ring, h0, fl, pos, dst, p, src, q):
    """Copy lane q of block src into lane p of block dst: every ring slot, the history at 0, the left derivative,
    the trajectory index (escapes, settling and packing move lanes whole)."""
    for r in range(ring.shape[1]):
        for c in range(4):
            ring[dst, r, c, p] = ring[src, r, c, q]
    for c in range(2):
        h0[dst, c, p] = h0[src, c, q]
        fl[dst, c, p] = fl[src, c, q]
    pos[dst, p] = pos[src, q]


@numba.njit(cache=_CACHE)
def _start_block(b, y0, hist, hist_const, m, params, sample_t, samples, ring, h0, fl, pos, state):
    """Load block ``b`` at t = 0: its trajectories b, b + nblocks, ... into lanes 0, 1, ...

    Slot 0 of the ring gets the initial state and its first stage; samples at
    times <= 0 are the initial state.
    """
    nblocks = ring.shape[0]
    n = y0.shape[0]
    cnt = (n - b + nblocks - 1) // nblocks
    rb = ring[b]
    for p in range(cnt):
        i = b + p * nblocks
        pos[b, p] = i
        y1 = y0[i, 0]
        y2 = y0[i, 1]
        rb[0, 0, p] = y1
        rb[0, 1, p] = y2
        if hist_const:
            h0[b, 0, p] = y1
            h0[b, 1, p] = y2
        else:
            h0[b, 0, p] = hist[i, 2 * m, 0]
            h0[b, 1, p] = hist[i, 2 * m, 1]
        fl[b, 0, p] = 0.0
        fl[b, 1, p] = 0.0
        # first stage at t = 0: the delayed argument is the history at -tau (the state itself for tau = 0)
        if m == 0 or hist_const:
            a, c = _rhs(y1, y2, y1, y2, 0.0, *params)
        else:
            a, c = _rhs(y1, y2, hist[i, 0, 0], hist[i, 0, 1], 0.0, *params)
        rb[0, 2, p] = a
        rb[0, 3, p] = c
    si = 0
    while si < sample_t.size and sample_t[si] <= 0.0:
        for p in range(cnt):
            samples[si, pos[b, p], 0] = rb[0, 0, p]
            samples[si, pos[b, p], 1] = rb[0, 1, p]
        si += 1
    state[b, 0] = cnt
    state[b, 1] = si


@numba.njit(cache=_CACHE)
def _advance_block(b, n0, n1, hist, hist_const, h, m, nsteps, params, radius, sample_t, out_y, out_esc, out_tesc,
                   out_steps, samples, ring, h0, fl, pos, state):
    """Advance block ``b`` through the grid times n0 <= n < n1 (its state lives in the arrays passed).

    Lane p's ring ``ring[b, n % R, :, p]`` holds (y1, y2, f1, f2) at t_n: the
    state and its first stage, computed at the end of the previous step (the
    delayed argument of the first stage at t_{n+1} is that of stage 4 at t_n).
    ``state[b]`` is (active lanes, next sample).
    """
    rb = ring[b]
    R = rb.shape[0]
    act = state[b, 0]
    si = state[b, 1]
    ns = sample_t.size
    cur = n0 % R  # slot of t_n; the slots of the step are counted on, not divided out, in the loop
    for n in range(n0, n1):
        if act == 0:
            break
        t = n * h
        # dense output on (t_{n-1}, t_n]; on the interval ending at tau the right derivative is the left one
        if n > 0:
            prev = cur - 1 if cur > 0 else R - 1
            while si < ns and sample_t[si] <= t:
                theta = (sample_t[si] - (t - h)) / h
                for p in range(act):
                    fr1 = fl[b, 0, p] if n == m else rb[cur, 2, p]
                    fr2 = fl[b, 1, p] if n == m else rb[cur, 3, p]
                    samples[si, pos[b, p], 0] = _hermite(rb[prev, 0, p], rb[prev, 2, p], rb[cur, 0, p], fr1, h, theta)
                    samples[si, pos[b, p], 1] = _hermite(rb[prev, 1, p], rb[prev, 3, p], rb[cur, 1, p], fr2, h, theta)
                si += 1
        if n == nsteps:
            for p in range(act):
                i = pos[b, p]
                out_y[i, 0] = rb[cur, 0, p]
                out_y[i, 1] = rb[cur, 1, p]
                out_steps[i] = nsteps
            act = 0
            break
        nxt = cur + 1 if cur + 1 < R else 0
        t1 = (n + 1) * h
        j0 = n - m  # the delayed arguments lie in [t_j0, t_j0 + h]
        nesc = 0
        if m == 0:
            for p in range(act):
                y1, y2, a, c = _rk4_step(rb[cur, 0, p], rb[cur, 1, p], rb[cur, 2, p], rb[cur, 3, p], 0.0, 0.0, 0.0,
                                         0.0, t, h, t1, params, True)
                rb[nxt, 0, p] = y1
                rb[nxt, 1, p] = y2
                rb[nxt, 2, p] = a
                rb[nxt, 3, p] = c
                if not _bounded(y1, y2, radius):
                    nesc += 1
        elif j0 >= 0:
            sa = cur - m if cur >= m else cur - m + R  # slot of t_j0 (R > m)
            sb = sa + 1 if sa + 1 < R else 0
            use_left = (j0 + 1) == m  # right end of the delayed interval is t = tau
            for p in range(act):
                ya1 = rb[sa, 0, p]
                ya2 = rb[sa, 1, p]
                yb1 = rb[sb, 0, p]
                yb2 = rb[sb, 1, p]
                fb1 = fl[b, 0, p] if use_left else rb[sb, 2, p]
                fb2 = fl[b, 1, p] if use_left else rb[sb, 3, p]
                dm1 = 0.5 * (ya1 + yb1) + 0.125 * h * (rb[sa, 2, p] - fb1)
                dm2 = 0.5 * (ya2 + yb2) + 0.125 * h * (rb[sa, 3, p] - fb2)
                y1, y2, a, c = _rk4_step(rb[cur, 0, p], rb[cur, 1, p], rb[cur, 2, p], rb[cur, 3, p], dm1, dm2, yb1,
                                         yb2, t, h, t1, params, False)
                rb[nxt, 0, p] = y1
                rb[nxt, 1, p] = y2
                rb[nxt, 2, p] = a
                rb[nxt, 3, p] = c
                if not _bounded(y1, y2, radius):
                    nesc += 1
        elif hist_const:
            for p in range(act):
                d1 = h0[b, 0, p]
                d2 = h0[b, 1, p]
                y1, y2, a, c = _rk4_step(rb[cur, 0, p], rb[cur, 1, p], rb[cur, 2, p], rb[cur, 3, p], d1, d2, d1, d2,
                                         t, h, t1, params, False)
                rb[nxt, 0, p] = y1
                rb[nxt, 1, p] = y2
                rb[nxt, 2, p] = a
                rb[nxt, 3, p] = c
                if not _bounded(y1, y2, radius):
                    nesc += 1
        else:
            jj = 2 * (j0 + m)
            for p in range(act):
                i = pos[b, p]
                y1, y2, a, c = _rk4_step(rb[cur, 0, p], rb[cur, 1, p], rb[cur, 2, p], rb[cur, 3, p],
                                         hist[i, jj + 1, 0], hist[i, jj + 1, 1], hist[i, jj + 2, 0],
                                         hist[i, jj + 2, 1], t, h, t1, params, False)
                rb[nxt, 0, p] = y1
                rb[nxt, 1, p] = y2
                rb[nxt, 2, p] = a
                rb[nxt, 3, p] = c
                if not _bounded(y1, y2, radius):
                    nesc += 1
        if n + 1 == m:
            # t_{n+1} = tau: the derivative just computed used history(0) and is the left one; the steps from
            # tau on start from the right one, whose delayed argument is y(0) (slot 0, not yet overwritten)
            for p in range(act):
                fl[b, 0, p] = rb[nxt, 2, p]
                fl[b, 1, p] = rb[nxt, 3, p]
                a, c = _rhs(rb[nxt, 0, p], rb[nxt, 1, p], rb[0, 0, p], rb[0, 1, p], t1, *params)
                rb[nxt, 2, p] = a
                rb[nxt, 3, p] = c
        # escape: freeze, record, and swap the last active lane into the slot
        if nesc > 0:
            p = 0
            while p < act:
                if _bounded(rb[nxt, 0, p], rb[nxt, 1, p], radius):
                    p += 1
                    continue
                i = pos[b, p]
                out_y[i, 0] = rb[nxt, 0, p]
                out_y[i, 1] = rb[nxt, 1, p]
                out_esc[i] = True
                out_tesc[i] = t1
                out_steps[i] = n + 1
                last = act - 1
                if p != last:
                    _move_lane(ring, h0, fl, pos, b, p, b, last)
                act -= 1
        cur = nxt
    state[b, 0] = act
    state[b, 1] = si


@numba.njit(cache=_CACHE)
def _pack(ring, h0, fl, pos, state, keep):
    """Move the live lanes of blocks keep, keep + 1, ... into the free lanes of blocks 0 ... keep - 1.

    Every slot of a lane's ring, its history at 0, left derivative and index
    move with it. Blocks with live lanes are all at the same sample index; an
    emptied block's may lag, so every block gets the largest.
    """
    nb, _, _, B = ring.shape
    si = 0
    for b in range(nb):
        si = max(si, state[b, 1])
    src = nb - 1
    for dst in range(keep):
        while state[dst, 0] < B:
            while src >= keep and state[src, 0] == 0:
                src -= 1
            if src < keep:
                break
            _move_lane(ring, h0, fl, pos, dst, state[dst, 0], src, state[src, 0] - 1)
            state[dst, 0] += 1
            state[src, 0] -= 1
    for b in range(nb):
        state[b, 1] = si


@numba.njit(cache=_CACHE)
def _retire(ring, h0, fl, pos, state, done):
    """Remove the live lanes whose trajectory index i has ``done[i]``, keeping each block's live lanes contiguous."""
    for b in range(ring.shape[0]):
        act = state[b, 0]
        p = 0
        while p < act:
            if not done[pos[b, p]]:
                p += 1
                continue
            last = act - 1
            if p != last:
                _move_lane(ring, h0, fl, pos, b, p, b, last)
            act -= 1
        state[b, 0] = act


@numba.njit(cache=_CACHE, parallel=True)
def _start(y0, hist, hist_const, m, params, sample_t, samples, ring, h0, fl, pos, state):
    """All blocks at t = 0 (block b holds trajectories b, b + nblocks, ...)."""
    for b in numba.prange(ring.shape[0]):
        _start_block(b, y0, hist, hist_const, m, params, sample_t, samples, ring, h0, fl, pos, state)


@numba.njit(cache=_CACHE, parallel=True)
def _advance(n0, n1, hist, hist_const, h, m, nsteps, params, radius, sample_t, out_y, out_esc, out_tesc, out_steps,
             samples, ring, h0, fl, pos, state):
    """All blocks through the grid times n0 <= n < n1, one block per parallel iteration."""
    for b in numba.prange(ring.shape[0]):
        _advance_block(b, n0, n1, hist, hist_const, h, m, nsteps, params, radius, sample_t, out_y, out_esc,
                       out_tesc, out_steps, samples, ring, h0, fl, pos, state)
