"""Section 5: primary, superharmonic and subharmonic resonance of the delayed quarter car.

Every formula comes from ``generated.resonance`` (emitted from the multiple-scales engine
``derive/multiple_scales.py``); this module only chooses roots, classifies stability and locates
folds and cusps numerically.

Conventions
-----------
* Parameters are the unscaled coefficients of Eq. (5) (a ``qcar.model.Model``,
  book-keeping ε = 1); ``model.Omega`` is ignored, Ω follows from the detuning σ:
  primary Ω = 1 + σ, superharmonic 3Ω = 1 + σ, subharmonic Ω = 3 + σ (the table
  kΩ = m + σ of ``derive/multiple_scales.py``, emitted as ``generated.resonance``'s
  ``*_forcing_frequency``, ``*_detuning`` and ``*_harmonic_frequency``).
* ``omega="tied"`` (default) uses that Ω wherever the hard-forcing resonances need it
  (Λ = F0/(2(1 − Ω²)), the Ω², Ω³ factors); ``omega="resonant"`` freezes Ω at the exact
  resonance 1/3 or 3 there, the reading consistent at first order (and regular at Ω = 1).
  The primary resonance (soft forcing) does not depend on Ω.
* The response is y ≈ r cos(ω_h t − φ) (+ 2Λ sin Ωt for hard forcing) with the resonant
  harmonic ω_h = Ω, 3Ω, Ω/3 (``resonant_harmonic``).
* A nontrivial steady state is stable iff P > 0 and Q > 0 (P = −trace, Q = det of the polar
  slow-flow Jacobian); the subharmonic's trivial r = 0 is stable iff its growth rate a_eff < 0.
* Branches are the exact roots (``numpy.roots``) of the frequency response as a polynomial in
  u = r², never a root search: a cubic for the primary and superharmonic, a quadratic (after the
  trivial factor u) for the subharmonic.
* The code branches on the declared properties of a resonance (``qcar.conventions.RESONANCE_TABLE``:
  soft or hard forcing, whether r = 0 is a steady state), never on its name.
* A declared model (``qcar.models``) has its own first-order averaging, emitted into its generated module:
  the primary resonance (``derive.declaration.averaged_primary``, any term) and the hard-forced ones
  (``derive.declaration.averaged_hard``, smooth terms only; with y|y| or v|v| the function says why not),
  as the positive roots of a polynomial G(r), classified by the slow flow's Jacobian; its critical force is
  Newton's method on the emitted cusp system from a bracketed start. For Eq. (5) declared in a model file
  the results are this module's to 1e-9 (tests/qcar/test_declared_harmonics.py).

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 5.
A. H. Nayfeh, D. T. Mook, Nonlinear Oscillations, Wiley (1979), Ch. 4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from generated import resonance as _gen
from qcar import validation as check
from qcar.conventions import RESONANCE_TABLE
from qcar.conventions import RESONANCES as KINDS
from qcar.errors import InputError
from qcar.model import Model, as_model, call

OMEGA_MODES = ("tied", "resonant")
"""How Ω enters the hard-forcing resonances (see the module docstring)."""

_NCOL = 3


# ------------------------------------------------------------------ input checks

def _kind(kind, allowed=KINDS) -> str:
    if kind not in allowed:
        raise InputError(f"resonance must be one of {', '.join(allowed)}, got {kind!r}")
    return kind


def _hard(kind) -> bool:
    """Whether the resonance is hard-forced (the forced response X sin Ωt is O(1), Ω enters the slow flow)."""
    return RESONANCE_TABLE[kind]["forcing"] == "hard"


def _trivial(kind) -> bool:
    """Whether r = 0 is a steady state of the resonance's slow flow (then its own column and growth rate)."""
    return bool(RESONANCE_TABLE[kind]["trivial_branch"])


CUSP_KINDS = tuple(k for k in KINDS if not _trivial(k))
"""The resonances with a critical force (a cusp of the response): those whose r = 0 is not a steady state."""


def _order(order, kind) -> int:
    """``order`` checked (1 or 2)."""
    from qcar import resonance2

    order = resonance2.check_order(order)
    _kind(kind)
    return order


def _mode(omega) -> str:
    if omega not in OMEGA_MODES:
        raise InputError(f"omega must be one of {', '.join(OMEGA_MODES)}, got {omega!r}")
    return omega


def _paper_model(model) -> Model:
    return as_model(model)


def _sigma(sigma) -> np.ndarray:
    return check.finite_array("sigma", sigma)


def _amplitude(r) -> np.ndarray:
    arr = check.finite_array("r", r)
    if np.any(arr < 0):
        raise InputError("r must be >= 0 (an amplitude)")
    return arr


# ------------------------------------------------------------------ frequencies

def forcing_frequency(kind, sigma):
    """Ω from the detuning: (m + σ)/k, i.e. 1 + σ, (1 + σ)/3 or 3 + σ."""
    return np.asarray(getattr(_gen, f"{_kind(kind)}_forcing_frequency")(np.asarray(sigma, dtype=float)), float)


def detuning(kind, Omega):
    """σ from the forcing frequency: kΩ − m."""
    return np.asarray(getattr(_gen, f"{_kind(kind)}_detuning")(np.asarray(Omega, dtype=float)), float)


def resonant_harmonic(kind, Omega):
    """Frequency of the resonant harmonic of the response: Ω, 3Ω or Ω/3."""
    return np.asarray(getattr(_gen, f"{_kind(kind)}_harmonic_frequency")(np.asarray(Omega, dtype=float)), float)


def exact_resonance(kind) -> float:
    """The forcing frequency at zero detuning (1, 1/3 or 3)."""
    return float(forcing_frequency(kind, 0.0))


def _omega_values(kind, sigma, mode):
    """Ω to pass to the generated functions, refusing the pole of Λ and Ω ≤ 0."""
    if not _hard(kind):
        return np.full(np.shape(sigma), 1.0) + 0.0 * sigma
    if mode == "resonant":
        return np.full(np.shape(sigma), exact_resonance(kind))
    Om = forcing_frequency(kind, sigma)
    if np.any(Om <= 0):
        s0 = float(detuning(kind, 0.0))
        raise InputError(f"sigma must be > {s0:g} for the {kind} resonance (Ω > 0); "
                         f"use omega='resonant' to freeze Ω at {exact_resonance(kind):g}")
    if np.any(np.abs(Om - 1.0) < 1e-9):
        raise InputError(f"sigma = {float(detuning(kind, 1.0)):g} puts Ω at 1, where Λ = F0/(2(1 − Ω²)) is "
                         "infinite; use omega='resonant' to freeze Ω at the resonance")
    return Om


def _args(kind, sigma, mode, F0=None) -> dict:
    """The detuning-dependent arguments of the generated functions, by name (the rest come from the model)."""
    out = {"sigma": sigma, "Omega": _omega_values(kind, sigma, mode)}
    if F0 is not None:
        out["F0"] = F0
    return out


def _fn(kind, what):
    return getattr(_gen, f"{kind}_{what}")


# ------------------------------------------------------------------ pointwise evaluators

def residual(kind, r, sigma, model, *, omega="tied"):
    """Frequency-response residual G(r; σ) (zero on a branch; subharmonic: the nontrivial factor).

    Parameters
    ----------
    kind : {"primary", "superharmonic", "subharmonic"}
    r, sigma : array_like
        Amplitude(s) (>= 0) and detuning(s); they broadcast.
    model : Model (or DeclaredModel where the function says so)
    omega : {"tied", "resonant"}

    Returns
    -------
    ndarray
    """
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), _sigma(sigma))
    return np.asarray(call(_fn(kind, "residual"), model, r=r, **_args(kind, sigma, mode)), dtype=float)


def stability(kind, r, sigma, model, *, omega="tied"):
    """(P, Q) of μ² + Pμ + Q = 0 at the steady state of amplitude r (stable iff P > 0 and Q > 0)."""
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), _sigma(sigma))
    P, Q = call(_fn(kind, "stability"), model, r=r, **_args(kind, sigma, mode))
    return np.broadcast_to(np.asarray(P, float), r.shape).copy(), np.asarray(Q, float) + 0.0 * r


def slow_flow(kind, r, theta, sigma, model, *, omega="tied"):
    """The polar slow flow (dr/dT1, dθ/dT1) (θ as in the generated docstring for each resonance)."""
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    theta = check.finite_array("theta", theta)
    r, theta, sigma = np.broadcast_arrays(_amplitude(r), theta, _sigma(sigma))
    dr, dth = call(_fn(kind, "slow_flow"), model, r=r, theta=theta, **_args(kind, sigma, mode))
    return np.asarray(dr, float) + 0.0 * r, np.asarray(dth, float) + 0.0 * r


def effective(kind, sigma, model, *, omega="tied") -> dict:
    """a_e, σ_e (no Λ), a_eff, σ_eff (with the Λ² shifts) and Λ at the detuning(s) σ."""
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    sigma = _sigma(sigma)
    out = call(_fn(kind, "effective"), model, **_args(kind, sigma, mode))
    return {k: np.asarray(v, float) + 0.0 * sigma
            for k, v in zip(("a_e", "sigma_e", "a_eff", "sigma_eff", "Lambda"), out)}


def trivial_rate(sigma, model, *, omega="tied", kind="subharmonic"):
    """Growth rate of the trivial solution r = 0 of a resonance that has one (stable iff < 0)."""
    kind, mode, model = _kind(kind, tuple(k for k in KINDS if _trivial(k))), _mode(omega), _paper_model(model)
    sigma = _sigma(sigma)
    rate = call(_fn(kind, "trivial_rate"), model, **_args(kind, sigma, mode))
    return np.asarray(rate, float) + 0.0 * sigma


# ------------------------------------------------------------------ branches

def _positive_real_roots_rows(rows) -> list:
    """The real positive roots, ascending, of the real polynomial in each row of ``rows`` (n, degree + 1).

    As ``numpy.roots``: exact zeros of the leading and trailing coefficients are dropped, and the roots are
    the eigenvalues of the companion matrix; LAPACK returns real eigenvalues with an imaginary part of
    exactly zero, so no tolerance decides realness. The rows are grouped by where their nonzero coefficients start and end, and each group's companion
    matrices, built exactly as ``numpy.roots`` builds them, go to LAPACK as one stack: the same matrices,
    so the same roots as one ``numpy.roots`` per row, without its per-call overhead.
    """
    rows = np.asarray(rows, dtype=float)
    out = [np.empty(0)] * rows.shape[0]
    nonzero = rows != 0.0
    first = np.where(nonzero.any(axis=1), np.argmax(nonzero, axis=1), rows.shape[1])
    last = rows.shape[1] - 1 - np.argmax(nonzero[:, ::-1], axis=1)
    for a, b in sorted(set(zip(first.tolist(), last.tolist()))):
        if a >= b:                       # no coefficient, or a nonzero constant only: no root
            continue
        idx = np.flatnonzero((first == a) & (last == b))
        p = rows[idx, a:b + 1]
        n = b - a
        A = np.zeros((idx.size, n, n))
        A[:, 0, :] = -p[:, 1:] / p[:, :1]
        A[:, np.arange(1, n), np.arange(n - 1)] = 1.0
        roots = np.linalg.eigvals(A)
        for i, r in zip(idx, roots):
            real = r[r.imag == 0.0].real
            out[i] = np.sort(real[real > 0.0])
    return out


def _coeff_rows(kind, sigma, model, mode, printed=False):
    fn = getattr(_gen, f"printed_{kind}_polynomial_r") if printed else _fn(kind, "polynomial")
    cs = call(fn, model, **_args(kind, sigma, mode))
    return np.stack([np.broadcast_to(np.asarray(c, float), sigma.shape) for c in cs], axis=-1)


@dataclass(frozen=True)
class FrequencyResponse:
    """All steady states at each detuning.

    Attributes
    ----------
    kind : str
    sigma : ndarray, shape (n,)
    r : ndarray, shape (n, 3)
        Amplitudes, ascending per row, NaN where a branch does not exist. Subharmonic: column 0
        is the trivial r = 0, columns 1-2 the nontrivial roots.
    stable : ndarray of bool, shape (n, 3)
        False where r is NaN.
    P, Q : ndarray, shape (n, 3)
        μ² + Pμ + Q = 0 at each steady state (NaN for the subharmonic's trivial column; its
        stability is the sign of ``trivial_rate``).
    """

    kind: str
    sigma: np.ndarray
    r: np.ndarray
    stable: np.ndarray
    P: np.ndarray
    Q: np.ndarray

    def points(self) -> list[dict]:
        """One ``{"sigma", "r", "stable"}`` per existing branch at each σ, in σ then r order."""
        out = []
        for i, s in enumerate(self.sigma):
            for j in range(self.r.shape[1]):
                if np.isfinite(self.r[i, j]):
                    out.append({"sigma": float(s), "r": float(self.r[i, j]), "stable": bool(self.stable[i, j])})
        return out


def _fill(kind, sigma, roots_rows, model, mode, printed=False):
    n = sigma.size
    r = np.full((n, _NCOL), np.nan)
    first = 1 if _trivial(kind) else 0
    for i, rr in enumerate(roots_rows):
        rr = rr[: _NCOL - first]
        r[i, first:first + rr.size] = rr
    P = np.full((n, _NCOL), np.nan)
    Q = np.full((n, _NCOL), np.nan)
    ok = np.isfinite(r)
    ok[:, :first] = False
    if ok.any():
        rows = np.nonzero(ok)[0]
        fn = getattr(_gen, f"printed_{kind}_stability") if printed else _fn(kind, "stability")
        Pv, Qv = call(fn, model, r=r[ok], **_args(kind, sigma[rows], mode))
        P[ok] = np.broadcast_to(np.asarray(Pv, float), rows.shape)
        Q[ok] = np.broadcast_to(np.asarray(Qv, float), rows.shape)
    stable = ok & (P > 0) & (Q > 0)
    if first:
        r[:, 0] = 0.0
        stable[:, 0] = trivial_rate(sigma, model, omega=mode, kind=kind) < 0
    return FrequencyResponse(kind=kind, sigma=sigma, r=r, stable=stable, P=P, Q=Q)


def frequency_response(kind, sigma, model, *, omega="tied", order=1) -> FrequencyResponse:
    """Every steady state r(σ) and its stability, from the exact roots of the polynomial in u = r².

    Parameters
    ----------
    kind : {"primary", "superharmonic", "subharmonic"}
    sigma : array_like
        Detuning(s), finite.
    model : Model (or DeclaredModel where the function says so)
        λ, α, β, b1, b2, τ, F0 and the feedback sign (``model.Omega`` is ignored).
    omega : {"tied", "resonant"}
    order : {1, 2}
        Of the multiple-scales expansion: 1, Section 5's; 2, the primary resonance to second order
        (``qcar.resonance2``).

    Returns
    -------
    FrequencyResponse
    """
    if _order(order, kind) == 2:
        from qcar import resonance2

        if _hard(kind):
            return FrequencyResponse(kind, *resonance2.hard_steady_states(kind, sigma, model))
        return FrequencyResponse("primary", *resonance2.steady_states(sigma, model))
    if getattr(model, "declared", False):      # a declared model: its own first-order averaging
        return _declared_response(_kind(kind), sigma, model, _mode(omega))
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    sigma = np.atleast_1d(_sigma(sigma)).ravel()
    rows = _coeff_rows(kind, sigma, model, mode)
    roots = [np.sqrt(r) for r in _positive_real_roots_rows(rows)]
    return _fill(kind, sigma, roots, model, mode)


# ------------------------------------------------------------------ a declared model

HARD_NOT_SMOOTH = ("the superharmonic and subharmonic resonances of a declared model are derived for smooth terms "
                   "only: with a non-smooth term (y*|y|, v*|v|) the average over the two-frequency motion has every "
                   "harmonic of the slow phase, so its steady states are not the roots of one polynomial in r (its "
                   "slow flow is averaged numerically by qcar.resonance.averaged_slow_flow)")
"""Why a declared model with a non-smooth term has no hard-forced resonance (``derive.declaration.HARD_NOT_SMOOTH``)."""


def _declared_fn(model, kind, what):
    """The declared model's generated ``{kind}_{what}``, or one sentence on why it has none."""
    fn = getattr(model.field, f"{kind}_{what}", None)           # the primary's averages: the field's module
    if fn is None:                                                # the hard-forced ones and cusps: derived on request
        fn = getattr(model.spec.part("resonance"), f"{kind}_{what}", None)
    if fn is None:
        if _hard(kind) and not all(row["smooth"] for row in model.spec.tables["TERMS"]):
            raise InputError(f"{HARD_NOT_SMOOTH} (the model {model.spec.name!r})")
        if _hard(kind):
            raise InputError(f"the {kind} resonance is not excited at first order by the terms of the declared model "
                             f"{model.spec.name!r} (their average has no forcing of its resonant harmonic)")
        raise InputError(f"the {kind} resonance of the declared model {model.spec.name!r} has no {what}")
    return fn


def _declared_roots(kind, sig, model, mode):
    """Positive roots r of the declared model's steady-state polynomial G(r) at each σ, and the Ω used."""
    Om = _omega_values(kind, sig, mode)
    if _hard(kind):
        coeffs = call(_declared_fn(model, kind, "response_polynomial"), model, sigma=sig, Omega=Om)
    else:
        coeffs = call(model.field.primary_response_polynomial, model, sigma=sig)
    coeffs = np.broadcast_arrays(*(np.asarray(c, dtype=float) for c in coeffs))
    return _positive_real_roots_rows(np.column_stack(coeffs)), Om


def _declared_response(kind: str, sigma, model, mode="tied"):
    """Every steady amplitude r(σ) of a declared model's resonance ``kind``, with its stability.

    A declared model's generated module carries the first-order averaging of its terms and feedback: at the
    primary resonance (soft forcing, ``derive.declaration.averaged_primary``) and at the hard-forced ones
    (``derive.declaration.averaged_hard``, smooth terms only): the steady-state polynomial G(r) (the phase
    eliminated), the phase of a steady state and the slow flow's Jacobian. Its positive real roots are the
    amplitudes, each classified like Eq. (5)'s (stable iff P = −trace > 0 and Q = det > 0); where r = 0 is a
    steady state (the resonance's trivial branch) it is column 0, stable iff its growth rate is < 0. For Eq. (5)
    declared in a model file they are the multiple-scales amplitudes (a test checks it).

    Parameters
    ----------
    kind : str
        A resonance of ``qcar.conventions.RESONANCES``.
    sigma : array_like
        Detunings (the resonance's own: p Ω = q + σ).
    model : DeclaredModel
        Its terms' coefficients, b1, b2, τ, F0 and the feedback sign (``model.Omega`` is ignored).
    mode : {"tied", "resonant"}
        Ω in the hard-forced slow flow (as for Eq. (5)).

    Returns
    -------
    FrequencyResponse
        ``r`` has as many columns as the most steady states at one σ (at least 3).

    Raises
    ------
    InputError
        For a hard-forced resonance of a model with a non-smooth term (:data:`HARD_NOT_SMOOTH`).
    """
    model = as_model(model, declared=True)
    sig = np.atleast_1d(check.finite_array("sigma", sigma)).ravel()
    hard, first = _hard(kind), (1 if _trivial(kind) else 0)
    if hard:
        phase, jac = _declared_fn(model, kind, "phase"), _declared_fn(model, kind, "slow_flow_jacobian")
    rows, Om = _declared_roots(kind, sig, model, mode)
    k = max(3, first + max((r.size for r in rows), default=0))
    r = np.full((sig.size, k), np.nan)
    P, Q = np.full_like(r, np.nan), np.full_like(r, np.nan)
    for i, (s, rr) in enumerate(zip(sig, rows)):
        for j, amp in enumerate(rr, start=first):
            if hard:
                cth, sth = call(phase, model, r=amp, sigma=float(s), Omega=float(Om[i]))
                J = np.array(call(jac, model, r=amp, theta=float(np.arctan2(sth, cth)), sigma=float(s),
                                  Omega=float(Om[i])), dtype=float)
            else:
                cphi, sphi = call(model.field.primary_phase, model, r=amp, sigma=float(s))
                J = np.array(call(model.field.primary_slow_flow_jacobian, model, r=amp,
                                  phi=float(np.arctan2(sphi, cphi)), sigma=float(s)), dtype=float)
            r[i, j] = amp
            P[i, j] = -(J[0] + J[3])
            Q[i, j] = J[0] * J[3] - J[1] * J[2]
    stable = np.isfinite(r) & (P > 0) & (Q > 0)
    if first:
        rate = np.asarray(call(_declared_fn(model, kind, "trivial_rate"), model, sigma=sig, Omega=Om), float)
        r[:, 0] = 0.0
        stable[:, 0] = rate + 0.0 * sig < 0
    return FrequencyResponse(kind=kind, sigma=sig, r=r, stable=stable, P=P, Q=Q)


AVERAGE_NODES = 512
"""Nodes of the trapezoidal average over the base phase φ in :func:`averaged_slow_flow` (doubled to estimate its
error).  The averaged motion is 2π-periodic in φ: for smooth terms the rule is exact (a trigonometric polynomial of
degree < AVERAGE_NODES), for y|y| and v|v| (a jump in the second derivative where y or v crosses 0) its error falls
like AVERAGE_NODES⁻³."""


def averaged_slow_flow(kind, r, theta, sigma, model, *, omega="tied") -> tuple:
    """The first-order slow flow (r', θ') of a declared model's hard-forced resonance, averaged numerically.

    The average of :func:`derive.declaration.averaged_hard` (y = r cos ψ + X sin Ωt, X = F0/(1 − Ω²),
    ψ = (p/q)Ω t − θ/q, r' = ⟨H sin ψ⟩, θ' = σ − q⟨H cos ψ⟩/r) taken by the trapezoidal rule over the base phase
    φ = Ω t/q with :data:`AVERAGE_NODES` nodes, H read off the model's emitted field (``rhs`` at F0 = 0:
    H = −(ẏ2 + y)).  It takes any declared term, the non-smooth y|y| and v|v| included, whose two-frequency
    average has no closed form; for smooth terms it is the emitted symbolic slow flow to rounding (a test checks
    it).  Its steady states are not solved here (see :data:`HARD_NOT_SMOOTH`).

    Parameters
    ----------
    kind : str
        A hard-forced resonance of ``qcar.conventions.RESONANCES``.
    r, theta, sigma : float
        Amplitude (> 0), slow phase and detuning.
    model : DeclaredModel
    omega : {"tied", "resonant"}

    Returns
    -------
    (dr/dt, dtheta/dt, error) : tuple of float
        ``error`` is the largest change of either rate when the nodes are halved, an estimate of the error.
    """
    model = as_model(model, declared=True)
    kind, mode = _kind(kind, tuple(k for k in KINDS if _hard(k))), _mode(omega)
    r = float(_amplitude(r))
    if r <= 0:
        raise InputError("r must be > 0 (the slow flow's θ' divides by r)")
    theta, sigma = check.finite("theta", theta), check.finite("sigma", sigma)
    Om = float(_omega_values(kind, np.atleast_1d(sigma), mode)[0])
    p, q = RESONANCE_TABLE[kind]["harmonic"]
    X = model.F0 / (1.0 - Om**2)
    unforced = model.replace(F0=0.0).rhs_args()            # the field's coefficients, in its argument order

    def rates(n):
        phi = 2.0 * np.pi * np.arange(n) / n
        psi = p * phi - theta / q
        y, v = r * np.cos(psi) + X * np.sin(q * phi), -r * np.sin(psi) + X * Om * np.cos(q * phi)
        yd = r * np.cos(psi - model.tau) + X * np.sin(q * phi - Om * model.tau)
        vd = -r * np.sin(psi - model.tau) + X * Om * np.cos(q * phi - Om * model.tau)
        _, acc = model.field.rhs(y, v, yd, vd, 0.0, *unforced)
        H = -(np.asarray(acc, float) + y)
        return np.mean(H * np.sin(psi)), sigma - q * np.mean(H * np.cos(psi)) / r

    fine, coarse = rates(2 * AVERAGE_NODES), rates(AVERAGE_NODES)
    return float(fine[0]), float(fine[1]), float(max(abs(fine[0] - coarse[0]), abs(fine[1] - coarse[1])))


def _declared_critical_force(kind, model, mode) -> "CriticalForce":
    """The cusp of a declared model's response (G = G_r = G_rr = 0), where it first has three steady states.

    G(r) is quadratic in σ at fixed Ω (σ enters as r σ/q), so at each r its two roots σ±(r) are the branches of
    the response; it is multivalued at F0 iff σ+ or σ− is not monotone in r.  The smallest such F0 is bracketed
    on a geometric grid and bisected (Ω frozen at the exact resonance), and the cusp is then refined by Newton's
    method on the emitted cusp system with Ω as ``mode`` says, as for Eq. (5).
    """
    model = as_model(model, declared=True)
    fn_g = _declared_fn(model, kind, "response_polynomial")
    omega_arg = (lambda Om: {"Omega": Om}) if _hard(kind) else (lambda Om: {})   # soft forcing: G has no Ω
    cusp = _declared_fn(model, kind, "cusp_system")
    Om0 = exact_resonance(kind)
    rs = np.geomspace(1e-4, 1e2, 4001)

    def branches(F):
        """σ±(r) on the r grid (NaN where G has no real σ) at forcing F, Ω frozen."""
        vals = [np.polyval(np.asarray(call(fn_g, model, sigma=s, F0=F, **omega_arg(Om0)), float), rs) for s in (-1.0, 0.0, 1.0)]
        a2 = (vals[0] + vals[2]) / 2 - vals[1]
        a1 = (vals[2] - vals[0]) / 2
        a0 = vals[1]
        disc = a1**2 - 4 * a2 * a0
        with np.errstate(invalid="ignore"):
            root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        return (-a1 + root) / (2 * a2), (-a1 - root) / (2 * a2)

    def multivalued(F):
        """(whether σ±(r) turns somewhere, (r, σ) where it turns most gently) at forcing F."""
        best = None
        for br in branches(F):
            d = np.diff(br)
            ok = np.isfinite(d[:-1]) & np.isfinite(d[1:])
            turn = np.nonzero(ok & (np.sign(d[:-1]) * np.sign(d[1:]) < 0))[0]
            if turn.size:
                j = turn[0] + 1
                best = (rs[j], br[j])
        return best

    # at vanishing forcing the slow flow's r' is the primary resonance's average S(r) (y = r cos ψ alone): a
    # positive root of S is a free oscillation, and the response is multivalued for every F0 > 0
    with np.errstate(all="ignore"):
        S = np.asarray(call(model.field.primary_averages, model, r=rs)[0], float) / rs
    Fs = np.geomspace(1e-6, 1e4, 101)
    if np.any(np.sign(S[:-1]) * np.sign(S[1:]) < 0):
        raise InputError(f"the {kind} response of {model.spec.name!r} is multivalued already at vanishing forcing "
                         "(the unforced slow flow has a free oscillation, r' = 0 at some r > 0), so it has no critical "
                         "force")
    with np.errstate(all="ignore"):
        flags = [multivalued(F) is not None for F in Fs]
    if flags[0]:
        raise InputError(f"the {kind} response of {model.spec.name!r} is multivalued already at vanishing forcing "
                         "(a free oscillation of the slow flow), so it has no critical force")
    if not any(flags):
        raise InputError(f"the {kind} response of {model.spec.name!r} never becomes multivalued for these "
                         "coefficients (no cusp with r > 0 and F0 > 0)")
    j = flags.index(True)
    lo, hi = Fs[j - 1], Fs[j]
    for _ in range(40):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if multivalued(mid) is not None else (mid, hi)
    with np.errstate(all="ignore"):
        r0, s0 = multivalued(hi)
    slope = float(forcing_frequency(kind, 1.0) - forcing_frequency(kind, 0.0))
    x = np.array([r0, s0, hi])
    for _ in range(60):
        rr, s, F = x
        try:
            Om = float(_omega_values(kind, np.atleast_1d(s), mode)[0])
        except InputError:
            break
        out = [float(v) for v in call(cusp, model, r=rr, sigma=s, Omega=Om, F0=F)]
        J4 = np.array(out[3:]).reshape(3, 4)
        J = np.column_stack([J4[:, 0], J4[:, 1] + (slope if mode == "tied" else 0.0) * J4[:, 2], J4[:, 3]])
        try:
            dx = np.linalg.solve(J, -np.array(out[:3]))
        except np.linalg.LinAlgError:
            break
        x = x + dx
        if np.all(np.abs(dx) <= 1e-13 * (1.0 + np.abs(x))):
            return CriticalForce(F_critical=float(x[2]), sigma=float(x[1]), r=float(x[0]))
    raise InputError(f"the cusp of the {kind} response of {model.spec.name!r} was bracketed near F0 = {hi:.6g} "
                     "but Newton's method did not converge on it")


def saddle_nodes(kind, model, sigma_min, sigma_max, *, n=2001, omega="tied") -> list[dict]:
    """Folds of the frequency response in [sigma_min, sigma_max], sorted by σ.

    A fold is where two positive roots u = r² of the polynomial merge: a sign change of the
    cubic's discriminant (primary, superharmonic) or of the quadratic's value at its vertex
    (subharmonic), refined by Brent's method. For the subharmonic the points where a nontrivial
    branch leaves r = 0 (the constant coefficient changes sign) are listed too.

    Returns
    -------
    list of dict
        ``{"sigma", "r", "type"}`` with type "fold" or "trivial" (r = 0).
    """
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    lo, hi = check.interval("sigma range", sigma_min, sigma_max)
    n = check.integer_at_least("n", n, 3)
    grid = np.linspace(lo, hi, n)
    _omega_values(kind, grid, mode)          # refuse Ω ≤ 0 or the pole anywhere on the interval

    def coeffs(s):
        return _coeff_rows(kind, np.atleast_1d(float(s)), model, mode)[0]

    def fold_fn(s):
        c = coeffs(s)
        if _trivial(kind):                  # a quadratic in u once the trivial factor is divided out
            uv = -c[1] / (2 * c[0])
            return np.polyval(c, uv)
        return float(call(_gen.cubic_discriminant, c3=c[0], c2=c[1], c1=c[2], c0=c[3]))

    def fold_u(s):
        c = coeffs(s)
        crit = np.roots(np.polyder(c))
        crit = crit[np.abs(crit.imag) <= 1e-9 * max(1.0, np.max(np.abs(crit)))].real
        if crit.size == 0:
            return np.nan
        return crit[np.argmin(np.abs(np.polyval(c, crit)))]

    out = []
    vals = np.array([fold_fn(s) for s in grid])
    for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
        s = brentq(fold_fn, grid[i], grid[i + 1], xtol=1e-13, rtol=1e-13)
        u = fold_u(s)
        if np.isfinite(u) and u > 0:
            out.append({"sigma": float(s), "r": float(np.sqrt(u)), "type": "fold"})
    if _trivial(kind):
        c0 = np.array([coeffs(s)[-1] for s in grid])
        for i in np.nonzero(np.sign(c0[:-1]) * np.sign(c0[1:]) < 0)[0]:
            s = brentq(lambda x: coeffs(x)[-1], grid[i], grid[i + 1], xtol=1e-13, rtol=1e-13)
            c = coeffs(s)
            if -c[1] / c[0] > 0:            # the other root u = −c1/c2 exists, so a branch leaves u = 0
                out.append({"sigma": float(s), "r": 0.0, "type": "trivial"})
    return sorted(out, key=lambda d: d["sigma"])


# ------------------------------------------------------------------ critical force (cusp)

@dataclass(frozen=True)
class CriticalForce:
    """The cusp of the frequency response: the smallest F0 with three steady states at some σ.

    Attributes
    ----------
    F_critical : float
    sigma : float
        Detuning at the cusp.
    r : float
        Amplitude at the cusp (the triple root).
    """

    F_critical: float
    sigma: float
    r: float


def _cusp_fixed_omega(kind, model, Om):
    """Cusp candidates (u, σ, F) with Ω frozen at ``Om``, from the closed-form cusp in a_eff.

    For Ω fixed, K² and a_eff depend on F0 only (not on σ), and σ_eff = σ + const, so the cusp
    is a root in F of K²(F) − K²_c(a_eff(F)).
    """
    s0 = np.atleast_1d(0.0)
    mode = "resonant"

    def pieces(F):
        args = _args(kind, s0, mode, F0=F)
        args["Omega"] = np.atleast_1d(Om)
        eff = call(_fn(kind, "effective"), model, **args)
        K2 = -float(np.asarray(call(_fn(kind, "polynomial"), model, **args)[-1]).ravel()[0])
        a = float(np.asarray(eff[2]).ravel()[0])
        shift = float(np.asarray(eff[3]).ravel()[0])     # σ_eff at σ = 0
        cand = call(_gen.cusp_effective, model, a_eff=a)
        return K2, shift, [(float(cand[3 * i]), float(cand[3 * i + 1]), float(cand[3 * i + 2])) for i in range(2)]

    found = []
    if not _hard(kind):                     # soft forcing: K² = F0²/4, a_eff free of F0
        _, shift, cands = pieces(0.0)
        for uc, sc, K2c in cands:
            if np.isfinite(uc) and uc > 0 and np.isfinite(K2c) and K2c > 0:
                found.append((uc, sc - shift, 2.0 * np.sqrt(K2c)))
        return found
    Fs = np.geomspace(1e-4, 1e4, 801)
    for i in range(2):
        def h(F, i=i):
            K2, _, cands = pieces(F)
            return K2 - cands[i][2]
        hv = np.array([h(F) for F in Fs])
        for j in np.nonzero(np.sign(hv[:-1]) * np.sign(hv[1:]) < 0)[0]:
            F = brentq(h, Fs[j], Fs[j + 1], xtol=1e-14, rtol=1e-13)
            K2, shift, cands = pieces(F)
            uc, sc, _ = cands[i]
            if np.isfinite(uc) and uc > 0:
                found.append((uc, sc - shift, F))
    return found


def _newton_cusp(kind, model, mode, x0, iters=50):
    """Refine (u, σ, F0) on G = G_u = G_uu = 0 with Ω = Ω(σ) (tied) or fixed (resonant)."""
    # dΩ/dσ of the (linear) resonance table, for the chain rule when Ω is tied to σ
    slope = float(forcing_frequency(kind, 1.0) - forcing_frequency(kind, 0.0))
    dOm = slope if (mode == "tied" and _hard(kind)) else 0.0
    x = np.array(x0, dtype=float)
    for _ in range(iters):
        u, s, F = x
        sa = np.atleast_1d(s)
        try:
            args = _args(kind, sa, mode, F0=F)
        except InputError:          # Newton left the admissible σ range (Ω ≤ 0 or at the pole of Λ)
            return None
        out = [float(np.asarray(v).ravel()[0]) for v in call(_fn(kind, "cusp_system"), model, u=u, **args)]
        res = np.array(out[:3])
        J4 = np.array(out[3:]).reshape(3, 4)
        J = np.column_stack([J4[:, 0], J4[:, 1] + dOm * J4[:, 2], J4[:, 3]])
        try:
            dx = np.linalg.solve(J, -res)
        except np.linalg.LinAlgError:
            return None
        x = x + dx
        if np.all(np.abs(dx) <= 1e-13 * (1.0 + np.abs(x))):
            break
    else:
        return None
    return x if x[0] > 0 and x[2] > 0 else None


def critical_force(kind, model, *, omega="tied", order=1) -> CriticalForce:
    """The critical forcing at which the response first becomes multivalued (the cusp).

    Parameters
    ----------
    kind : {"primary", "superharmonic"}
    model : Model (or DeclaredModel where the function says so)
        ``model.F0`` is ignored.
    omega : {"tied", "resonant"}
    order : {1, 2}
        2: the second-order cusp (``qcar.resonance2.cusp`` from the first-order one, ``scanned_cusp`` for a
        declared model whose first-order part is empty; ``hard_cusp`` and ``scanned_hard_cusp`` for the
        superharmonic).

    Returns
    -------
    CriticalForce

    Raises
    ------
    InputError
        If the response is already multivalued at vanishing forcing (a_e and β of the same sign:
        the amplitude bracket a_e − 3βr²/8 vanishes at r² = 8a_e/(3β), a free limit cycle, so there
        is no threshold), or if it has no cusp with r > 0 and F0 > 0 (it never becomes multivalued).

    Notes
    -----
    With the paper's α < 0 and no feedback, a_e = −α/2 > 0 and β > 0: the first case. A critical
    force in the paper's sense ("one solution below, three above") needs feedback that makes a_e < 0.
    """
    kind = _kind(kind, CUSP_KINDS)
    if _order(order, kind) == 2:
        from qcar import resonance2

        if _hard(kind):     # seeded by the first-order cusp with Ω frozen at the resonance, as second order has it
            resonance2.ordering_for(kind, 2, model)         # a non-smooth declared model refused before any work
            if getattr(model, "declared", False) and resonance2.hard_first_order_empty(kind, model):
                F, s, r = resonance2.scanned_hard_cusp(kind, model)     # first order is blind to what shapes it
            else:
                c1 = critical_force(kind, model, omega="resonant")
                F, s, r = resonance2.hard_cusp(kind, model, (c1.r, c1.sigma, c1.F_critical))
        elif getattr(model, "declared", False) and resonance2.first_order_empty(model):
            F, s, r = resonance2.scanned_cusp(model)    # first order is blind to what shapes this cusp
        else:
            c1 = critical_force(kind, model, omega=omega)
            F, s, r = resonance2.cusp(model, (c1.r**2, c1.sigma, c1.F_critical))
        return CriticalForce(F_critical=F, sigma=s, r=r)
    if getattr(model, "declared", False):
        return _declared_critical_force(kind, model, _mode(omega))
    mode, model = _mode(omega), _paper_model(model)
    a0 = float(effective(kind, [0.0], model.replace(F0=0.0), omega="resonant")["a_e"][0])
    if a0 * model.beta > 0 or (a0 > 0 and model.beta == 0):
        raise InputError(f"the {kind} response is multivalued already at vanishing forcing (a_e = {a0:.6g} and "
                         f"beta = {model.beta:.6g} make a free limit cycle at r^2 = 8 a_e/(3 beta)), so it has no "
                         "critical force; feedback that makes a_e < 0 is needed")
    found = []
    for uc, sc, F in _cusp_fixed_omega(kind, model, exact_resonance(kind)):
        x = _newton_cusp(kind, model, mode, (uc, sc, F))
        if x is not None:
            found.append(x)
    if not found:
        raise InputError(f"the {kind} response never becomes multivalued for these parameters "
                         "(no cusp with r > 0 and F0 > 0)")
    u, s, F = min(found, key=lambda x: x[2])
    return CriticalForce(F_critical=float(F), sigma=float(s), r=float(np.sqrt(u)))


def critical_force_vs_tau(kind, taus, model, *, omega="tied") -> np.ndarray:
    """F_critical at each delay (NaN where there is none, see ``critical_force``)."""
    taus = check.finite_array("tau", taus)
    if np.any(taus < 0):
        raise InputError("tau must be >= 0")
    model = _paper_model(model)
    out = np.full(taus.shape, np.nan)
    for i, t in np.ndenumerate(taus):
        try:
            out[i] = critical_force(kind, model.replace(tau=float(t)), omega=omega).F_critical
        except InputError as exc:
            if "never becomes multivalued" not in str(exc) and "already at vanishing" not in str(exc):
                raise
    return out


# ------------------------------------------------------------------ amplitude against the delay

@dataclass(frozen=True)
class TauResponse:
    """Steady states against the delay at one detuning (Fig. 15).

    Attributes: kind, sigma (float), tau (n,), r (n, 3), stable (n, 3), as in FrequencyResponse.
    """

    kind: str
    sigma: float
    tau: np.ndarray
    r: np.ndarray
    stable: np.ndarray

    def rows(self) -> list[dict]:
        """One ``{"tau", "r", "stable"}`` per existing branch at each τ."""
        out = []
        for i, t in enumerate(self.tau):
            for j in range(self.r.shape[1]):
                if np.isfinite(self.r[i, j]):
                    out.append({"tau": float(t), "r": float(self.r[i, j]), "stable": bool(self.stable[i, j])})
        return out


def amplitude_vs_tau(kind, sigma, taus, model, *, omega="tied", order=1) -> TauResponse:
    """All steady states at fixed σ for each delay τ in ``taus`` (>= 0); ``order`` as for frequency_response."""
    order = _order(order, kind)
    kind, mode = _kind(kind), _mode(omega)
    model = as_model(model, "model", declared=True)
    sigma = check.finite("sigma", sigma)
    taus = np.atleast_1d(check.finite_array("tau", taus)).ravel()
    if np.any(taus < 0):
        raise InputError("tau must be >= 0")
    frs = [frequency_response(kind, [sigma], model.replace(tau=float(t)), omega=mode, order=order) for t in taus]
    width = max([_NCOL] + [fr.r.shape[1] for fr in frs])   # a declared model may have more steady states
    r = np.full((taus.size, width), np.nan)
    st = np.zeros((taus.size, width), dtype=bool)
    for i, fr in enumerate(frs):
        r[i, :fr.r.shape[1]], st[i, :fr.r.shape[1]] = fr.r[0], fr.stable[0]
    return TauResponse(kind=kind, sigma=sigma, tau=taus, r=r, stable=st)


# ------------------------------------------------------------------ the printed forms (overlays)

def printed_stability(kind, r, sigma, model, *, omega="tied"):
    """(P, Q) as printed (printed a_e, σ_e; feedback sign +1 as printed)."""
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    r, sigma = np.broadcast_arrays(_amplitude(r), _sigma(sigma))
    P, Q = call(getattr(_gen, f"printed_{kind}_stability"), model, r=r, **_args(kind, sigma, mode))
    return np.asarray(P, float) + 0.0 * r, np.asarray(Q, float) + 0.0 * r


def printed_frequency_response(kind, sigma, model, *, omega="tied") -> FrequencyResponse:
    """Steady states of the frequency response as printed, classified with the printed P, Q.

    Primary: Eq. (24) as printed is the derived equation, so r is the derived r (stability from
    the printed P, Q). Superharmonic, subharmonic: the positive real roots r of Eq. (30), (32) as
    printed (a polynomial in r; the printed σ_e has no σ).
    """
    kind, mode, model = _kind(kind), _mode(omega), _paper_model(model)
    sigma = np.atleast_1d(_sigma(sigma)).ravel()
    if not _hard(kind):                     # Eq. (24) as printed is the derived equation
        rows = _coeff_rows(kind, sigma, model, mode)
        roots = [np.sqrt(r) for r in _positive_real_roots_rows(rows)]
    else:
        rows = _coeff_rows(kind, sigma, model, mode, printed=True)
        roots = _positive_real_roots_rows(rows)
    return _fill(kind, sigma, roots, model, mode, printed=True)


def printed_critical_force(kind, model, *, omega="tied") -> float:
    """F_critical as printed: Eq. (25) (primary) or the root of Eq. (31) (superharmonic); NaN if none."""
    kind = _kind(kind, CUSP_KINDS)
    mode, model = _mode(omega), _paper_model(model)
    s0 = np.atleast_1d(0.0)
    if not _hard(kind):
        with np.errstate(invalid="ignore"):
            F2 = float(np.asarray(call(_gen.printed_primary_critical_force_squared, model,
                                       **_args(kind, s0, mode))).ravel()[0])
        return float(np.sqrt(F2)) if np.isfinite(F2) and F2 >= 0 else float("nan")

    def h(F):
        with np.errstate(invalid="ignore"):
            v = call(_gen.printed_superharmonic_critical_force_residual, model, F_critical=F,
                     **_args(kind, s0, "resonant"))
        return np.asarray(v, dtype=float).ravel()

    Fs = np.geomspace(1e-4, 1e4, 801)
    hv = h(Fs)                                   # the bracketing scan in one vectorised call
    good = np.isfinite(hv)
    for j in range(len(Fs) - 1):
        if good[j] and good[j + 1] and np.sign(hv[j]) * np.sign(hv[j + 1]) < 0:
            return float(brentq(lambda F: float(h(F)[0]), Fs[j], Fs[j + 1], xtol=1e-14, rtol=1e-13))
    return float("nan")
