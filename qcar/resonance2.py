"""Section 5's resonances to second order in ε (issue 22), beside first order (``qcar.resonance``).

Every formula comes from a generated module emitted by ``derive/multiple_scales2.py``: for the paper's model
``generated.resonance2`` (at the paper's ordering, every small coefficient O(ε)), for a declared model with
smooth terms its own ``resonance2`` part (at its default ordering, a quadratic term at ε and everything else at
ε², or at the model file's ``[ordering]``). This module only chooses roots and classifies stability. The
hard-forced resonances (superharmonic, subharmonic; for a declared model its own ``resonance2_hard`` part, F0 O(1)
and the rest at its ordering) have their slow flow emitted, not their frequency-response polynomial (too large):
their steady states are found by :func:`hard_steady_states`, θ
eliminated by Cramer's rule and the residual scanned in r and refined by Brent's method, and the superharmonic's
cusp by :func:`hard_cusp`.

Conventions
-----------
* As ``qcar.resonance``: unscaled coefficients (book-keeping ε = 1), Ω = 1 + σ, ``model.Omega`` ignored;
  θ = σt − Φ − π/2, the response y ≈ r cos(Ωt + Φ) + its order-ε harmonics (:func:`harmonics`: the mean
  offset of a quadratic term, the second and third harmonics).
* The steady states are the positive real roots of the emitted polynomial in u = r² (degree 7 for the paper's
  model). The truncated expansion adds roots of its own, at amplitudes where its second-order part rivals
  its first-order part; those are dropped (:func:`asymptotic`: kept where the second-order part of (r', rΦ') is
  at most ``ASYMPTOTIC_RATIO`` of the first-order part, all kept where first order is empty), and at most the
  three smallest of the rest are kept
  (the columns of ``qcar.resonance.FrequencyResponse``).
* A steady state is stable iff P = −trace > 0 and Q = det > 0 of the second-order slow flow's Jacobian in
  (r, θ) at it, θ from cos θ = N_c/D, sin θ = N_s/D (emitted).
* ``ordering(model)``: the power of ε of each small coefficient the expansion assumed.

References
----------
A. H. Nayfeh, D. T. Mook, Nonlinear Oscillations, Wiley (1979), Sec. 4.2.
A. H. Nayfeh, Nonlinear Dyn. 40 (2005) 61 (the method of reconstitution).
"""

from __future__ import annotations

import numpy as np

from generated import resonance2 as _gen
from qcar import validation as check
from qcar.conventions import RESONANCE_TABLE as _TABLE
from qcar.errors import InputError
from qcar.model import as_model, call

ORDERS = (1, 2)
"""The orders of the multiple-scales expansion qcar offers."""

_NCOL = 3
ASYMPTOTIC_RATIO = 0.75
"""Largest size of the second-order part of the slow flow, relative to the first-order part, at a steady state
kept as the expansion's (at the paper's coefficients the roots the truncation adds have 0.86-0.99, the
resonance's own at most 0.57 for 0.2 <= Omega <= 2)."""
NOT_SMOOTH = ("the second-order expansion is derived for smooth terms only (polynomials in y and y'): a declared "
              "model with y*|y| or v*|v| has no second-order primary resonance")


def check_order(order) -> int:
    """``order`` if it is 1 or 2 (an int), else InputError."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or int(order) not in ORDERS:
        raise InputError(f"order must be 1 or 2, got {order!r}")
    return int(order)


def _module(model):
    """The generated second-order module of ``model`` (the paper's, or the declared model's own part)."""
    if getattr(model, "declared", False):
        if not all(row["smooth"] for row in model.spec.tables["TERMS"]):
            raise InputError(NOT_SMOOTH)
        return model.spec.part("resonance2")
    return _gen


def _model(model):
    return as_model(model, declared=True)


def ordering(model=None) -> dict:
    """{coefficient: power of ε} of the second-order expansion of ``model`` (None: the paper's)."""
    mod = _gen if model is None else _module(_model(model))
    return {k: int(v) for k, v in mod.ORDERING.items()}


def _term_names(model) -> tuple:
    if model is not None and getattr(model, "declared", False):
        return tuple(row["coefficient"] for row in model.spec.tables["TERMS"])
    from generated import declaration as _decl

    return tuple(row["coefficient"] for row in _decl.TERMS)


def ordering_for(kind: str, order: int, model=None) -> dict:
    """{coefficient: power of ε} of the expansion behind ``qcar resonance KIND --order ORDER``.

    First order is Section 5's: every term's coefficient and the gains O(ε), the forcing O(ε) when soft
    (primary) and O(1) when hard (power 0). Second order: the emitted ``ORDERING`` (``ORDERING_HARD`` for the
    hard-forced resonances).
    """
    order = check_order(order)
    model = None if model is None else _model(model)
    if order == 2:
        if kind in HARD_KINDS:
            return {k: int(v) for k, v in _hard_module(kind, model).ORDERING_HARD.items()}
        return ordering(model)
    out = {name: 1 for name in _term_names(model)}
    out.update(b1=1, b2=1, F0=1 if _TABLE[kind]["forcing"] == "soft" else 0)
    return out


def _call(mod, what, model, sigma, **kw):
    fn = getattr(mod, f"primary2_{what}")
    extra = {"Omega": 1.0 + sigma} if "Omega" in fn.__code__.co_varnames[:fn.__code__.co_argcount] else {}
    return call(fn, model, sigma=sigma, **extra, **kw)


def _amplitude(r) -> np.ndarray:
    arr = check.finite_array("r", r)
    if np.any(arr < 0):
        raise InputError("r must be >= 0 (an amplitude)")
    return arr


def stability(r, sigma, model):
    """(P, Q) of μ² + Pμ + Q = 0 at the second-order steady state of amplitude r > 0 (stable iff both > 0)."""
    model = _model(model)
    mod = _module(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), check.finite_array("sigma", sigma))
    r, sigma = r.astype(float), sigma.astype(float)
    Nc, Ns, D = (np.asarray(x, float) + 0.0 * r for x in _call(mod, "phase", model, sigma, r=r))
    theta = np.arctan2(Ns / D, Nc / D)
    J = [np.asarray(x, float) + 0.0 * r for x in _call(mod, "jacobian", model, sigma, r=r, theta=theta)]
    return -(J[0] + J[3]), J[0] * J[3] - J[1] * J[2]


def phase(r, sigma, model):
    """θ of the second-order steady state of amplitude r (from the emitted cos θ, sin θ)."""
    model = _model(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), check.finite_array("sigma", sigma))
    Nc, Ns, D = (np.asarray(x, float) + 0.0 * r for x in _call(_module(model), "phase", model, sigma.astype(float),
                                                                r=r.astype(float)))
    return np.arctan2(Ns / D, Nc / D)


def slow_flow(r, theta, sigma, model):
    """The second-order polar slow flow (dr/dt, dθ/dt)."""
    model = _model(model)
    theta = check.finite_array("theta", theta)
    r, theta, sigma = np.broadcast_arrays(_amplitude(r), theta, check.finite_array("sigma", sigma))
    dr, dth = _call(_module(model), "slow_flow", model, sigma.astype(float), r=r.astype(float),
                    theta=theta.astype(float))
    return np.asarray(dr, float) + 0.0 * r, np.asarray(dth, float) + 0.0 * r


def harmonics(r, sigma, model) -> dict:
    """The order-ε harmonics of the response at amplitude r: ``mean`` (the zeroth harmonic), ``second`` and
    ``third`` (the amplitudes of the 2Ω and 3Ω harmonics) of the particular solution y1."""
    model = _model(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), check.finite_array("sigma", sigma))
    out = _call(_module(model), "harmonics", model, sigma.astype(float), r=r.astype(float))
    return {k: np.asarray(v, float) + 0.0 * r for k, v in zip(("mean", "second", "third"), out)}


def _positive_roots(row) -> np.ndarray:
    """The real positive roots, ascending, of the polynomial with coefficients ``row`` (highest first)."""
    row = np.asarray(row, float)
    nz = np.flatnonzero(row)
    if nz.size < 2:
        return np.empty(0)
    roots = np.roots(row[nz[0]:nz[-1] + 1])
    real = roots[roots.imag == 0.0].real
    return np.sort(real[real > 0.0])


def steady_states(sigma, model) -> tuple:
    """(σ, r, stable, P, Q) of the second-order primary resonance, r of shape (n, 3): at most three steady states
    at each σ, smallest first, NaN where there are fewer (``qcar.resonance.frequency_response(..., order=2)``
    wraps them in its record)."""
    model = _model(model)
    mod = _module(model)
    sigma = np.atleast_1d(check.finite_array("sigma", sigma)).astype(float).ravel()
    cs = _call(mod, "polynomial", model, sigma)
    rows = np.stack([np.broadcast_to(np.asarray(c, float), sigma.shape) for c in cs], axis=-1)
    n = sigma.size
    r = np.full((n, _NCOL), np.nan)
    for i in range(n):
        roots = np.sqrt(_positive_roots(rows[i]))
        roots = roots[asymptotic(roots, sigma[i], model)][:_NCOL]
        r[i, :roots.size] = roots
    P = np.full((n, _NCOL), np.nan)
    Q = np.full((n, _NCOL), np.nan)
    ok = np.isfinite(r)
    if ok.any():
        rows_i = np.nonzero(ok)[0]
        P[ok], Q[ok] = stability(r[ok], sigma[rows_i], model)
    return sigma, r, ok & (P > 0) & (Q > 0), P, Q


def correction_ratio(r, sigma, model):
    """The size of the second-order part of the slow flow against its first-order part, at the steady state of
    amplitude r: each part of 2e^{−jΦ}dA/dt = (r', rΦ') measured as |its θ-free part| + |its forcing part| (the
    halves of its sum and difference at θ and θ + π; at a steady state the two parts nearly cancel, so their
    sums are no measure). NaN where the first-order part vanishes identically (a quadratic term's ordering)."""
    model = _model(model)
    mod = _module(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), check.finite_array("sigma", sigma))
    r, sigma = r.astype(float), sigma.astype(float)
    theta = phase(r, sigma, model)
    parts = []
    for th in (theta, theta + np.pi):
        f1, h1, f, h = (np.asarray(x, float) + 0.0 * r for x in _call(mod, "rates", model, sigma, r=r, theta=th))
        parts.append((f1 + 1j * h1, (f - f1) + 1j * (h - h1)))
    (w1a, w2a), (w1b, w2b) = parts
    first = np.abs(w1a + w1b) / 2 + np.abs(w1a - w1b) / 2
    second = np.abs(w2a + w2b) / 2 + np.abs(w2a - w2b) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(first > 0, second / first, np.nan)


def asymptotic(r, sigma, model) -> np.ndarray:
    """Whether each steady state r (at one σ) is one of the expansion's: its second-order part at most
    ``ASYMPTOTIC_RATIO`` of its first-order part (:func:`correction_ratio`; the roots the truncation adds at large
    amplitude fail this, and so does every root far from resonance, where σ is not small); all are where first
    order is empty."""
    r = np.atleast_1d(np.asarray(r, float))
    if r.size == 0:
        return np.zeros(0, bool)
    ratio = correction_ratio(r, np.full(r.shape, float(sigma)), model)
    return ~(ratio > ASYMPTOTIC_RATIO)


def _cusp_residual(x, model, mod):
    """(G, G_u, u G_uu)/scale at (u, σ, F0) of the second-order frequency response in u."""
    u, s, F = x
    cs = np.array([float(np.asarray(c).ravel()[0]) for c in _call(mod, "polynomial", model.replace(F0=F),
                                                                   np.atleast_1d(s))])
    p = np.poly1d(cs / np.max(np.abs(cs)))
    return np.array([p(u), p.deriv(1)(u), p.deriv(2)(u) * max(u, 1e-300)])


def cusp(model, start) -> tuple:
    """(F_critical, σ, r) of the second-order cusp G = G_u = G_uu = 0 in (u, σ, F0), by Newton's method from
    ``start`` = (u, σ, F0) (the first-order cusp), with finite-difference derivatives in σ and F0 and exact ones
    in u.

    Raises
    ------
    InputError
        Where Newton's method does not converge to u > 0, F0 > 0.
    """
    model = _model(model)
    mod = _module(model)
    x = np.array(start, float)
    for _ in range(60):
        f0 = _cusp_residual(x, model, mod)
        J = _central_jacobian(lambda v: _cusp_residual(v, model, mod), x, 1e-7)
        try:
            dx = np.linalg.solve(J, -f0)
        except np.linalg.LinAlgError:
            break
        step = 1.0
        while step > 1e-3 and (x[0] + step * dx[0] <= 0 or x[2] + step * dx[2] <= 0):
            step /= 2
        x = x + step * dx
        if np.all(np.abs(dx) <= 1e-11 * (1.0 + np.abs(x))):
            return float(x[2]), float(x[1]), float(np.sqrt(x[0]))
    raise InputError("the second-order cusp (critical force) was not found from the first-order one "
                     "(Newton's method did not converge)")


def _central_jacobian(f, x, rel: float) -> np.ndarray:
    """∂f/∂x by central differences, step ``rel``·max(|x_j|, 1e-3) in each unknown (a cusp system's 3 × 3)."""
    J = np.empty((len(x), len(x)))
    for j in range(len(x)):
        h = rel * max(abs(x[j]), 1e-3)
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (f(xp) - f(xm)) / (2 * h)
    return J


def first_order_empty(model) -> bool:
    """Whether the first-order part of ``model``'s second-order primary slow flow vanishes identically (a quadratic
    term at ε and everything else at ε², a declared model's default ordering): then the first-order cusp is no
    start for the second-order one, which :func:`scanned_cusp` finds instead."""
    model = _model(model)
    mod = _module(model)
    r = np.array([0.3, 1.1])
    f1, h1, _, _ = _call(mod, "rates", model.replace(F0=1.0), np.array([0.01, -0.02]), r=r, theta=np.array([0.4, 2.0]))
    return not (np.any(np.asarray(f1, float) + 0.0 * r) or np.any(np.asarray(h1, float) + 0.0 * r))


CUSP_SCAN_SIGMA = (-0.3, 0.3, 2401)
"""Detunings scanned for three steady states (low, high, count): σ small, as the expansion assumes, 2.5e-4 apart."""
CUSP_SCAN_F0 = (1e-6, 10.0)
"""Forces between which :func:`scanned_cusp` looks for the first with three steady states (doubled from the low)."""
CUSP_SCAN_BISECTIONS = 8
"""Bisections in log F0 of the bracket [last force with one steady state, first with three]: 2^(1/256) wide."""


def _three_states(model, mod, F, sigma):
    """(σ, u) at the middle of the detunings in ``sigma`` where the second-order primary resonance at force F has
    three steady states (the expansion's, as :func:`steady_states` keeps them), u the middle one's r²; None if none."""
    at = model.replace(F0=float(F))
    cs = _call(mod, "polynomial", at, sigma)
    rows = np.stack([np.broadcast_to(np.asarray(c, float), sigma.shape) for c in cs], axis=-1)
    hits = []
    for i in range(sigma.size):
        roots = _positive_roots(rows[i])
        if roots.size >= _NCOL:
            r = np.sqrt(roots)
            r = r[asymptotic(r, sigma[i], at)]
            if r.size >= _NCOL:
                hits.append((i, r[1] ** 2))
    if not hits:
        return None
    i, u = hits[len(hits) // 2]
    return float(sigma[i]), float(u)


def _first_force(three, sigma_max, kind, start=CUSP_SCAN_F0[0]):
    """(F, hit) at the smallest force at which ``three(F)`` (the steady states at F, three at some detuning: hit, else
    None) first holds: F0 doubled from ``start``, the bracket [last force without, first with] then bisected
    ``CUSP_SCAN_BISECTIONS`` times in log F0."""
    lo, F = None, start
    hit = three(F)
    while hit is None:
        lo, F = F, 2.0 * F
        if F > CUSP_SCAN_F0[1]:
            raise InputError(f"the second-order {kind} response has three steady states at no force up to F0 = "
                             f"{CUSP_SCAN_F0[1]:g} with |sigma| <= {sigma_max:g}: it never becomes multivalued, so it "
                             "has no critical force")
        hit = three(F)
    if lo is not None:
        for _ in range(CUSP_SCAN_BISECTIONS):
            mid = np.sqrt(lo * F)
            got = three(mid)
            if got is None:
                lo = mid
            else:
                F, hit = mid, got
    return F, hit


def scanned_cusp(model) -> tuple:
    """(F_critical, σ, r) of the second-order primary cusp from a start second order itself provides: the smallest
    force at which its frequency response has three steady states at some detuning of ``CUSP_SCAN_SIGMA``
    (:func:`_first_force`), the middle of those detunings and the middle steady state there; refined by
    :func:`cusp` (G = G_u = G_uu = 0).

    For a model whose first-order part is empty (:func:`first_order_empty`), whose first-order cusp does not see the
    quadratic term that shapes the second-order one.

    Raises
    ------
    InputError
        Where no force up to ``CUSP_SCAN_F0[1]`` gives three steady states, or Newton's method does not converge.
    """
    model = _model(model)
    mod = _module(model)
    sigma = np.linspace(*CUSP_SCAN_SIGMA)
    F, (s, u) = _first_force(lambda f: _three_states(model, mod, f, sigma), CUSP_SCAN_SIGMA[1], "primary")
    return cusp(model, (u, s, F))

# ------------------------------------------------------------------ the hard-forced resonances

HARD_KINDS = tuple(name for name, row in _TABLE.items() if row["forcing"] == "hard")
"""The hard-forced resonances with a second order (their frequency response is solved numerically from the emitted
slow flow, its polynomial being too large to emit)."""
_M = {name: int(_TABLE[name]["harmonic"][1]) for name in HARD_KINDS}
"""m of kΩ = m + σ: the declared resonant harmonic (k/m)Ω."""
R_MAX = 3.0
"""Largest amplitude searched for a hard-forced second-order steady state."""
R_POINTS = 600
"""Amplitudes of the search grid (sign changes then refined by Brent's method)."""
R_SMALL = (1e-9, 60)
"""Below the grid's first amplitude, for a resonance with no trivial branch (whose response at small forcing is as
small as F0³): the smallest amplitude searched, relative to ``R_MAX``, and the points of a geometric grid up to the
first."""


def _hard_module(kind, model):
    """The generated module of the hard-forced second order of ``model``: the paper's, or the declared model's own
    ``resonance2_hard`` part (derived on first request)."""
    if getattr(model, "declared", False):
        if not all(row["smooth"] for row in model.spec.tables["TERMS"]):
            raise InputError(f"the second-order expansion is derived for smooth terms only (polynomials in y and "
                             f"y'): a declared model with y*|y| or v*|v| has no second-order {kind} resonance; use "
                             "--order 1")
        return model.spec.part("resonance2_hard")
    return _gen


def _hard(mod, kind, what, model, **values):
    """The emitted ``{kind}2_{what}`` of ``mod`` with ``model``'s coefficients bound by name (Ω, an argument of the
    paper's module, at the resonance: the particular solution freezes it there)."""
    fn = getattr(mod, f"{kind}2_{what}")
    extra = {"Omega": 1.0} if "Omega" in fn.__code__.co_varnames[:fn.__code__.co_argcount] else {}
    return call(fn, model, **extra, **values)


def _sizes(mod, kind, r, theta, sigma, model):
    """|first-order part| and |second-order part| of (r', rΦ') at steady states (r, θ), each measured as
    :func:`correction_ratio` measures it (the halves of its sum and difference at θ and θ + π)."""
    parts = []
    for t_ in (theta, theta + np.pi):
        f1, h1, f, h = (np.asarray(x, float) + 0.0 * r for x in _hard(mod, kind, "rates", model, r=r, theta=t_,
                                                                         sigma=sigma))
        parts.append((f1 + 1j * h1, (f - f1) + 1j * (h - h1)))
    (w1a, w2a), (w1b, w2b) = parts
    return np.abs(w1a + w1b) / 2 + np.abs(w1a - w1b) / 2, np.abs(w2a + w2b) / 2 + np.abs(w2a - w2b) / 2


def _expansions(size1, size2):
    """Whether steady states are the expansion's: the second-order part at most ``ASYMPTOTIC_RATIO`` of the
    first-order part, or the first-order part empty (a quadratic term at ε, the rest at ε²: first order is blind)."""
    return (size2 <= ASYMPTOTIC_RATIO * size1) | (size1 == 0)


def _linear_in_theta(mod, kind, r, sigma, model):
    """Coefficients (a0, a1, a2), (b0, b1, b2) of r' = a0 + a1 cos θ + a2 sin θ and r θ'/m ... as r(σ/m − Φ'):
    the second-order slow flow is linear in (cos θ, sin θ) (checked by the derivation for the primary)."""
    m = _M[kind]
    vals = []
    for th in (0.0, 0.5 * np.pi, np.pi):
        f, g = _hard(mod, kind, "slow_flow", model, r=r, theta=th + 0.0 * r, sigma=sigma)
        vals.append((np.asarray(f, float) + 0.0 * r, r * np.asarray(g, float) / m + 0.0 * r))
    (f0, h0), (f1, h1), (f2, h2) = vals
    a0, a1, a2 = (f0 + f2) / 2, (f0 - f2) / 2, f1 - (f0 + f2) / 2
    b0, b1, b2 = (h0 + h2) / 2, (h0 - h2) / 2, h1 - (h0 + h2) / 2
    return (a0, a1, a2), (b0, b1, b2)


def _hard_residual(mod, kind, r, sigma, model):
    """N_c² + N_s² − D² of the steady state at amplitude r (zero on a branch), and (cos θ, sin θ)."""
    (a0, a1, a2), (b0, b1, b2) = _linear_in_theta(mod, kind, r, sigma, model)
    D = a1 * b2 - a2 * b1
    Nc = -a0 * b2 + a2 * b0
    Ns = -a1 * b0 + a0 * b1
    return Nc**2 + Ns**2 - D**2, Nc / D, Ns / D


def hard_steady_states(kind, sigma, model) -> tuple:
    """(σ, r, stable, P, Q) of the second-order hard-forced resonance (the paper's model or a declared one with
    smooth terms), r of shape (n, 3):
    nontrivial steady states by a scan of r in (0, R_MAX] (from ``R_SMALL`` where there is no trivial branch) and
    Brent's method on the θ-eliminated residual,
    those the expansion's (``asymptotic``) kept; the subharmonic's column 0 is the trivial r = 0."""
    from scipy.optimize import brentq

    model = _model(model)
    mod = _hard_module(kind, model)
    m = _M[kind]
    sigma = np.atleast_1d(check.finite_array("sigma", sigma)).astype(float).ravel()
    n = sigma.size
    first = 1 if _TABLE[kind]["trivial_branch"] else 0
    r = np.full((n, _NCOL), np.nan)
    P = np.full((n, _NCOL), np.nan)
    Q = np.full((n, _NCOL), np.nan)
    stable = np.zeros((n, _NCOL), bool)
    grid = np.linspace(R_MAX / R_POINTS, R_MAX, R_POINTS)
    if not first:
        grid = np.concatenate([np.geomspace(R_SMALL[0] * R_MAX, grid[0], R_SMALL[1], endpoint=False), grid])
    for i, s in enumerate(sigma):
        G = _hard_residual(mod, kind, grid, s, model)[0]
        roots = []
        for j in np.flatnonzero(np.sign(G[:-1]) * np.sign(G[1:]) < 0):
            roots.append(brentq(lambda x: float(_hard_residual(mod, kind, np.array([x]), s, model)[0][0]),
                                grid[j], grid[j + 1], xtol=1e-14, rtol=1e-13))
        roots = np.array(roots)
        if roots.size:
            _, c, sn = _hard_residual(mod, kind, roots, s, model)
            th = np.arctan2(sn, c)
            keep = _expansions(*_sizes(mod, kind, roots, th, s, model))
            roots, th = roots[keep][:_NCOL - first], th[keep][:_NCOL - first]
            J = [np.asarray(x, float) + 0.0 * roots for x in _hard(mod, kind, "jacobian", model, r=roots, theta=th,
                                                                      sigma=s)]
            cols = slice(first, first + roots.size)
            r[i, cols] = roots
            P[i, cols] = -(J[0] + J[3])
            Q[i, cols] = J[0] * J[3] - J[1] * J[2]
            stable[i, cols] = (P[i, cols] > 0) & (Q[i, cols] > 0)
        if first:
            eps_r = 1e-7
            rate = float(np.asarray(_hard(mod, kind, "slow_flow", model, r=eps_r, theta=0.0, sigma=s)[0])) / eps_r
            r[i, 0] = 0.0
            stable[i, 0] = rate < 0
    return sigma, r, stable, P, Q


def hard_phase(kind, r, sigma, model):
    """θ of the second-order hard-forced steady state of amplitude r (θ = σt − mΦ)."""
    model = _model(model)
    mod = _hard_module(kind, model)
    r = np.atleast_1d(_amplitude(r)).astype(float)
    _, c, s = _hard_residual(mod, kind, r, float(sigma), model)
    return np.arctan2(s, c)


CUSP_DEGREE = 24
"""Degree of the Chebyshev interpolant in r of the θ-eliminated residual of a hard-forced resonance, on which its
cusp is sought: the residual is a polynomial in r (of degree 14 for the paper's model, from the emitted slow flow),
so the interpolant is the polynomial itself to rounding (tests/qcar/test_resonance2.py checks it)."""


def hard_residual_polynomial(kind, sigma, model, r_max=R_MAX):
    """The θ-eliminated residual N_c² + N_s² − D² of the hard-forced resonance ``kind`` at σ as a function of r on
    [0, r_max]: a ``numpy.polynomial.Chebyshev`` (its roots r > 0 are the steady states, a double root a fold)."""
    from numpy.polynomial import Chebyshev

    model = _model(model)
    mod = _hard_module(kind, model)
    return Chebyshev.interpolate(lambda x: _hard_residual(mod, kind, np.asarray(x, float), float(sigma), model)[0],
                                 CUSP_DEGREE, domain=[0.0, float(r_max)])


def _hard_cusp_residual(kind, x, model, r_max):
    """(G, r G_r, r² G_rr) / max|coefficient of G| at (r, σ, F0)."""
    r, s, F = x
    p = hard_residual_polynomial(kind, s, model.replace(F0=float(F)), r_max)
    scale = np.max(np.abs(p.coef))
    return np.array([p(r), r * p.deriv(1)(r), r * r * p.deriv(2)(r)]) / scale


def _hard_newton(kind, x, model, r_max):
    """Newton's method on :func:`_hard_cusp_residual` from x = (r, σ, F0): the root, or None."""
    for _ in range(40):
        f0 = _hard_cusp_residual(kind, x, model, r_max)
        J = _central_jacobian(lambda v: _hard_cusp_residual(kind, v, model, r_max), x, 1e-6)
        try:
            dx = np.linalg.solve(J, -f0)
        except np.linalg.LinAlgError:
            return None
        if x[0] + dx[0] <= 0 or x[2] + dx[2] <= 0:
            return None
        x = x + dx
        if np.all(np.abs(dx) <= 1e-10 * (1.0 + np.abs(x))):
            return x
    return None


CUSP_START = 0.02
"""Size of the small coefficients (each scaled by this to its power in ε) at which the second-order cusp of a
hard-forced resonance is first sought from the first-order one, then followed to the model's own."""


def _scaled_small(model, mod, size):
    """``model`` with each small coefficient of the hard-forced ordering (``mod.ORDERING_HARD``) scaled by
    size^power (F0, at power 0, kept)."""
    return model.replace(**{name: getattr(model, name) * size ** p for name, p in mod.ORDERING_HARD.items()
                            if p > 0})


def hard_cusp(kind, model, start) -> tuple:
    """(F_critical, σ, r) of the second-order cusp of a hard-forced resonance: a triple root in r of its
    θ-eliminated residual (G = G_r = G_rr = 0 in (r, σ, F0)), by Newton's method, derivatives in r exact (of the
    interpolant) and in σ and F0 by central differences.

    Newton's method starts from ``start`` = (r, σ, F0), the first-order cusp (Ω frozen at the resonance), with the
    small coefficients scaled down to ``CUSP_START`` of their size (where the two cusps are close: first order's
    is the limit of second order's as they vanish, with σ scaled alike), and the cusp is followed as they grow back
    to the model's own, the step halved where Newton's method fails. The cusp must be the expansion's (its
    second-order part at most ``ASYMPTOTIC_RATIO`` of the first-order part, as the steady states are kept).

    Raises
    ------
    InputError
        Where the cusp is lost on the way (no r > 0, F0 > 0), or lies where the expansion does not hold.
    """
    model = _model(model)
    mod = _hard_module(kind, model)
    q = max(mod.ORDERING_HARD.values())             # the detuning's order: σ scales as size^q
    size, step = CUSP_START, 1.35
    r0, s0, F0_ = (float(v) for v in start)
    x = np.array([r0, s0 * size**q, F0_])
    r_max = max(R_MAX, 2.0 * r0)
    found = None
    while True:
        got = _hard_newton(kind, x.copy(), _scaled_small(model, mod, size), r_max)
        if got is None:
            if found is None:
                raise InputError(f"the second-order {kind} cusp (critical force) was not found from the first-order "
                                 "one (Newton's method did not converge)")
            if step < 1.01:
                raise InputError(f"the second-order {kind} cusp, followed from the first-order one as the small "
                                 f"coefficients grow, is lost at {found[0]:.2f} of their size here: no second-order "
                                 "critical force for these coefficients; use --order 1")
            prev_size, x = found
            step = np.sqrt(step)
            size = min(1.0, prev_size * step)
            x = np.array([x[0], x[1] * (size / prev_size) ** q, x[2]])
            continue
        if size >= 1.0:
            x = got
            break
        found = (size, got)
        nxt = min(1.0, size * step)
        x = np.array([got[0], got[1] * (nxt / size) ** q, got[2]])
        size = nxt
    return _hard_expansions_cusp(kind, model, mod, x)


def _hard_expansions_cusp(kind, model, mod, x) -> tuple:
    """(F, σ, r) of the hard-forced cusp x = (r, σ, F0) if it is the expansion's (:func:`_expansions`), else
    InputError."""
    r, s, F = (float(v) for v in x)
    at = model.replace(F0=F)
    th = float(hard_phase(kind, r, s, at)[0])
    size1, size2 = (float(v[0]) for v in _sizes(mod, kind, np.array([r]), np.array([th]), s, at))
    if not _expansions(size1, size2):
        raise InputError(f"the second-order {kind} cusp lies where the expansion does not hold (its second-order part "
                         f"{size2 / size1:.2f} of its first-order part at r = {r:.3g}), so it has no second-order "
                         "critical force here; use --order 1")
    return F, s, r


CUSP_SCAN_HARD_SIGMA = (-0.3, 0.3, 241)
"""Detunings scanned for three hard-forced steady states by :func:`scanned_hard_cusp` (low, high, count): coarser
than ``CUSP_SCAN_SIGMA``, as each is a scan in r of its own."""
CUSP_SCAN_HARD_F0 = 1e-3
"""The force the hard-forced scan starts from: F0 is O(1) there, and below this the response (as small as F0³)
and its residual (as F0¹²) underflow the search."""


def hard_first_order_empty(kind, model) -> bool:
    """Whether the first-order part of ``model``'s second-order ``kind`` slow flow vanishes identically (as
    :func:`first_order_empty` for the primary)."""
    model = _model(model)
    mod = _hard_module(kind, model)
    r = np.array([0.3, 1.1])
    f1, h1, _, _ = _hard(mod, kind, "rates", model.replace(F0=1.0), r=r, theta=np.array([0.4, 2.0]),
                         sigma=np.array([0.01, -0.02]))
    return not (np.any(np.asarray(f1, float) + 0.0 * r) or np.any(np.asarray(h1, float) + 0.0 * r))


def scanned_hard_cusp(kind, model) -> tuple:
    """(F_critical, σ, r) of the second-order cusp of a hard-forced resonance from a start second order itself
    provides, as :func:`scanned_cusp` for the primary: the smallest force at which :func:`hard_steady_states` has
    three at some detuning of ``CUSP_SCAN_HARD_SIGMA`` (:func:`_first_force`), the middle of those detunings and the
    middle steady state there, refined by Newton's method on G = G_r = G_rr = 0 (:func:`hard_cusp`'s system).

    For a model whose first-order part is empty (:func:`hard_first_order_empty`).

    Raises
    ------
    InputError
        Where no force up to ``CUSP_SCAN_F0[1]`` gives three steady states, Newton's method does not converge, or
        the cusp lies where the expansion does not hold.
    """
    model = _model(model)
    mod = _hard_module(kind, model)
    sigma = np.linspace(*CUSP_SCAN_HARD_SIGMA)

    def three(F):
        _, r, _, _, _ = hard_steady_states(kind, sigma, model.replace(F0=float(F)))
        rows = np.flatnonzero(np.isfinite(r).sum(axis=1) >= _NCOL)
        if rows.size == 0:
            return None
        i = rows[rows.size // 2]
        return float(sigma[i]), float(r[i, 1])

    F, (s, r) = _first_force(three, CUSP_SCAN_HARD_SIGMA[1], kind, CUSP_SCAN_HARD_F0)
    got = _hard_newton(kind, np.array([r, s, F]), model, max(R_MAX, 2.0 * r))
    if got is None:
        raise InputError(f"the second-order {kind} cusp (critical force) was not found from the force at which its "
                         "steady states are first three (Newton's method did not converge)")
    return _hard_expansions_cusp(kind, model, mod, got)
