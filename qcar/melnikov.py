"""Section 4: the Melnikov threshold of horseshoe chaos with delayed feedback.

Everything closed-form is evaluated through ``generated.melnikov`` (emitted
from ``derive/melnikov.py``): the integrals D1(τ), D2(τ), the Melnikov
function M(t0) of Eq. (13) as re-derived, the critical forcing F0c and, for
comparison, the boundary of Eq. (14) as printed.

An independent check, :func:`melnikov_function_numeric`, integrates the
unperturbed field of the generated model (``generated.model.rhs`` with every
perturbation switched off) from the saddles with ``scipy.integrate.solve_ivp``
and evaluates the Melnikov integral by quadrature along that numerical orbit,
using no closed form.

Conventions
-----------
* The forcing amplitude is the F0 of Eq. (5) (F0 = αf in Eq. (6)); since the
  paper's α < 0, the ε-form amplitude f = F0/α has the opposite sign, which is
  immaterial (a half-period shift of t0). F0c is a magnitude.
* The model's ``feedback_sign`` s: U = s·(b1 y(t−τ) + b2 ẏ(t−τ)); Eq. (5) prints s = +1.
* λ < 0 is required: for λ ≥ 0 there are no saddles and no heteroclinic cycle
  (an ``InputError`` saying so; :func:`applicable` asks without raising).

The paper's Table 1, Fig. 6 and its claims are studied in ``qcar.studies.melnikov``.

A declared model (``qcar.models``): :func:`declared_threshold` takes the Melnikov function along every saddle
connection of its conservative part (the terms in y alone), by quadrature along the numerically integrated
orbits, the conservative part and the perturbation derived by ``derive.declared_melnikov`` into the model's own
``melnikov.py``; :func:`declared_applicable` says, in one sentence, why a model has no threshold (a hardening or
linear spring has no saddle connection).

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from generated import melnikov as _gen
from generated import model as _model
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model, as_model, call

SERIES_BELOW_TAU = 1.5
"""Below this delay D1, D2 come from the Taylor series (the closed form cancels), above it from
the closed form; both are accurate to a few ulps at the switch (see tests/qcar/test_melnikov.py)."""


# ------------------------------------------------------------------ input checks

NO_HETEROCLINIC_CYCLE = ("for lam >= 0 (a hardening spring) the unperturbed system has a single centre and no "
                         "saddles, so there is no heteroclinic cycle and no Melnikov threshold")


def applicable(model: Model) -> tuple[bool, str]:
    """Whether the Melnikov analysis applies to ``model`` (λ < 0 and α ≠ 0), and why not if it does not."""
    model = as_model(model)
    if model.lam >= 0:
        return False, f"lam = {model.lam:g}: {NO_HETEROCLINIC_CYCLE}"
    if model.alpha == 0:
        return False, "alpha = 0: the Melnikov function is that of the epsilon = alpha form, which needs alpha != 0"
    return True, ""


def _heteroclinic(model) -> Model:
    model = as_model(model)
    if model.lam >= 0:
        raise InputError(f"lam must be < 0, got {model.lam:g}: {NO_HETEROCLINIC_CYCLE}")
    return model


def _epsilon_form(model) -> Model:
    model = _heteroclinic(model)
    if model.alpha == 0:
        raise InputError("alpha must be nonzero: the Melnikov function is that of the epsilon = alpha form")
    return model


def _tau_array(tau) -> np.ndarray:
    arr = np.asarray(tau, dtype=float)
    if arr.size == 0:
        raise InputError("tau must contain at least one value")
    if not np.all(np.isfinite(arr)):
        raise InputError("tau must be finite")
    if np.any(arr < 0):
        raise InputError(f"tau must be >= 0 (a delay), got {float(arr.min()):g}")
    return arr


def _scalar_or_array(x):
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


# ------------------------------------------------------------------ closed forms

def melnikov_integrals(tau):
    """The Melnikov integrals D1(τ), D2(τ) of Eq. (13), to double precision for any τ ≥ 0.

    D1 = ∫ sech²(t/√2) tanh((t−τ)/√2) dt, D2 = ∫ sech²(t/√2) sech²((t−τ)/√2) dt.
    The closed form loses digits to cancellation at small τ, so below
    ``SERIES_BELOW_TAU`` its Taylor series (30 terms, radius √2π) is used.

    Parameters
    ----------
    tau : float or array_like
        Delay(s), ≥ 0.

    Returns
    -------
    (D1, D2) : floats or arrays of the shape of ``tau``
    """
    t = _tau_array(tau)
    d1 = np.empty_like(t)
    d2 = np.empty_like(t)
    small = t < SERIES_BELOW_TAU
    if np.any(small):
        d1[small], d2[small] = _gen.melnikov_integrals_series(t[small])
    if np.any(~small):
        with np.errstate(under="ignore"):
            d1[~small], d2[~small] = _gen.melnikov_integrals(t[~small])
    return _scalar_or_array(d1 + 0.0), _scalar_or_array(d2)   # + 0.0: no -0.0 at tau = 0


def melnikov_function(model: Model, t0, branch="upper"):
    """The Melnikov function M(t0) of Eq. (13), as re-derived, for one heteroclinic orbit.

    M is the Melnikov integral of the ε-form perturbation g (Eqs. (6)-(7), ε = α,
    f = F0/α, γ = β/α): M(t0) = ∫ y2(t) g2(Y0(t), Y0(t−τ), t + t0) dt.

    Parameters
    ----------
    model : Model
        λ < 0, α ≠ 0, β, gains, delay, F0, Ω and feedback sign.
    t0 : float or array_like
        Phase of the forcing.
    branch : {"upper", "lower"}
        The orbit from A to B with y2 > 0, or its mirror image.

    Returns
    -------
    float or ndarray
    """
    model = _epsilon_form(model)
    if branch not in ("upper", "lower"):
        raise InputError(f"branch must be 'upper' or 'lower', got {branch!r}")
    d1, d2 = melnikov_integrals(model.tau)
    up, low = call(_gen.melnikov_function, model, t0=np.asarray(t0, dtype=float), D1=d1, D2=d2)
    return _scalar_or_array(up if branch == "upper" else low)


def _threshold_args(model, tau, b1, b2, Omega) -> dict:
    """The vectorised arguments of the threshold: D1, D2 at τ, gains and Ω (the model's unless given)."""
    t = _tau_array(model.tau if tau is None else tau)
    out = {}
    for name, val in (("b1", b1), ("b2", b2)):
        arr = np.asarray(getattr(model, name) if val is None else val, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{name} must be finite")
        out[name] = arr
    om = np.asarray(model.Omega if Omega is None else Omega, dtype=float)
    if not np.all(np.isfinite(om)) or np.any(om <= 0):
        raise InputError("Omega must be > 0 (a forcing frequency)")
    d1, d2 = melnikov_integrals(t)
    out.update(D1=d1, D2=d2, Omega=om)
    return out


def critical_forcing(model: Model, *, tau=None, b1=None, b2=None, Omega=None):
    """Critical forcing F0c: for |F0| > F0c the Melnikov function has simple zeros (horseshoes).

    M(t0) = K + B̂ sin(Ωt0) with B̂ ∝ F0, so simple zeros exist iff |B̂| > |K|:
    F0c = |αK| sinh(πΩ/√2) / (√2 π Ω √(−1/λ)), in the F0 of Eq. (5).

    Parameters
    ----------
    model : Model
        λ < 0, α, β, gains, delay, Ω and feedback sign (``model.F0`` is not used).
    tau, b1, b2, Omega : float or array_like, optional
        Values to evaluate at instead of the model's (broadcast together): the
        threshold is vectorised over them for sweeps and charts.

    Returns
    -------
    float or ndarray
        F0c (broadcast over the array arguments).

    Raises
    ------
    InputError
        λ ≥ 0 (no heteroclinic cycle), τ < 0, Ω ≤ 0, non-finite input.
    """
    model = _epsilon_form(model)
    with np.errstate(over="ignore"):
        out = call(_gen.critical_forcing, model, **_threshold_args(model, tau, b1, b2, Omega))
    return _scalar_or_array(_finite_threshold(out))


def critical_forcing_printed(model: Model, *, tau=None, b1=None, b2=None, Omega=None):
    """F0c from Eq. (14) as printed (the registry's reading), for comparison with :func:`critical_forcing`.

    The printed boundary is solved for f and converted to F0 = αf; its
    magnitude is returned (with the paper's α < 0 the printed one-sided
    inequality puts the chaotic side at F0 ≤ αf_c < 0; the sign of F0 is a
    half-period shift of the forcing). Eq. (14) has no feedback sign: it is
    printed for U = +(b1 y(t−τ) + b2 ẏ(t−τ)); a model with feedback sign −1
    has its gains flipped.

    Parameters, returns and raises as :func:`critical_forcing`.
    """
    model = _epsilon_form(model)
    args = _threshold_args(model, tau, b1, b2, Omega)
    args["b1"] = model.feedback_sign * args["b1"]
    args["b2"] = model.feedback_sign * args["b2"]
    with np.errstate(over="ignore"):
        out = np.abs(call(_gen.forcing_boundary_printed, model, **args))
    return _scalar_or_array(_finite_threshold(out))


def _finite_threshold(values):
    """The threshold, or one sentence where it overflows (it grows like sinh(πΩ/√2)/Ω)."""
    v = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(v)):
        raise InputError("the threshold F0c overflows at this forcing frequency (it grows like "
                         "sinh(pi Omega/sqrt 2)/Omega, beyond what floating point holds); use a smaller Omega")
    return v


# ------------------------------------------------------------------ independent numerics

@dataclass(frozen=True)
class NumericOrbit:
    """The upper heteroclinic orbit integrated numerically, time origin at y1 = 0.

    ``left`` covers t ∈ [−t_left, 0] (forward from the saddle A), ``right``
    t ∈ [0, t_right] (backward from the saddle B); outside, the saddles.
    """

    left: object
    right: object
    t_left: float
    t_right: float
    saddle: float

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((2, t.size))
        out[0] = np.where(t < 0, -self.saddle, self.saddle)
        out[1] = 0.0
        m = (t >= -self.t_left) & (t < 0)
        if np.any(m):
            out[:, m] = self.left(t[m] + self.t_left)
        m = (t >= 0) & (t <= self.t_right)
        if np.any(m):
            out[:, m] = self.right(t[m] - self.t_right)
        return out


def numeric_heteroclinic_orbit(model: Model, delta=1e-10) -> NumericOrbit:
    """Integrate the upper heteroclinic orbit of the unperturbed generated field.

    The field is ``generated.model.rhs`` with α = β = b1 = b2 = F0 = 0. The
    saddles are its nonzero roots on y2 = 0 (found with brentq), the
    eigenvectors from a central-difference Jacobian. The unstable manifold of
    A is integrated forward and the stable manifold of B backward (both
    directions are numerically stable), each to the crossing y1 = 0.

    Parameters
    ----------
    model : Model
        λ < 0 (nothing else of the model enters the unperturbed field).
    delta : float
        Distance of the starting points from the saddles.

    Returns
    -------
    NumericOrbit
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    bare = _heteroclinic(model).replace(alpha=0.0, beta=0.0, b1=0.0, b2=0.0, F0=0.0)

    def fld(y):
        return np.array(call(_model.rhs, bare, y1=y[0], y2=y[1], y1_delayed=0.0, y2_delayed=0.0, t=0.0),
                        dtype=float)

    def acc(x):
        return fld((x, 0.0))[1]

    hi = 1.0
    while acc(hi) < 0:           # the restoring force changes sign beyond the saddle
        hi *= 2
    xs = brentq(acc, 1e-6 if acc(1e-6) < 0 else 1e-3, hi, xtol=1e-15, rtol=1e-15)

    def jac(y, h=1e-6):
        cols = [(fld(y + h * e) - fld(y - h * e)) / (2 * h) for e in np.eye(2)]
        return np.array(cols).T

    def eig(y, unstable):
        w, v = np.linalg.eig(jac(np.asarray(y)))
        vec = np.real(v[:, np.argmax(w.real) if unstable else np.argmin(w.real)])
        return vec * np.sign(vec[1])               # the branch with y2 > 0

    cross = lambda t, y: y[0]  # noqa: E731
    cross.terminal = True
    kw = dict(method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True, events=cross)
    yA = np.array([-xs, 0.0]) + delta * eig((-xs, 0.0), True)
    left = solve_ivp(lambda t, y: fld(y), (0.0, 200.0), yA, **kw)
    yB = np.array([xs, 0.0]) + delta * eig((xs, 0.0), False)    # y2 > 0 forces y1 < xs here
    right = solve_ivp(lambda t, y: fld(y), (0.0, -200.0), yB, **kw)
    if left.status != 1 or right.status != 1:
        raise RuntimeError("the numerical orbit did not reach y1 = 0")  # a bug, not bad input
    return NumericOrbit(left=left.sol, right=right.sol, t_left=float(left.t_events[0][0]),
                        t_right=float(-right.t_events[0][0]), saddle=float(xs))


def _gauss_panels(breaks, panel: float, nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of composite Gauss–Legendre quadrature between successive ``breaks`` (where the integrand
    is not smooth: the ends of the orbit's pieces and their delayed copies), panels of at most ``panel``."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    breaks = sorted(breaks)
    ts, ws = [], []
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b <= a:
            continue
        edges = np.linspace(a, b, max(1, int(np.ceil((b - a) / panel))) + 1)
        half = np.diff(edges) / 2
        mid = (edges[:-1] + edges[1:]) / 2
        ts.append((mid[:, None] + half[:, None] * x[None, :]).ravel())
        ws.append((half[:, None] * w[None, :]).ravel())
    return np.concatenate(ts), np.concatenate(ws)


def melnikov_function_numeric(model: Model, t0, branch="upper", orbit: NumericOrbit | None = None, panel=0.25,
                              nodes=20):
    """M(t0) by quadrature along the numerically integrated orbit (no closed form).

    The perturbation is read off the generated field of Eq. (5):
    g2 = (rhs_full − rhs_unperturbed)/α, the ε-part of Eq. (7) with ε = α.
    The integral ∫ y2(t) g2(Y(t), Y(t−τ), t + t0) dt is taken by composite
    Gauss–Legendre quadrature over the time the orbit spends away from the
    saddles (outside it y2 is below the starting offset), with panel breaks
    at t = 0 (where the two integrated halves meet) and t = τ (where the
    delayed state crosses it).

    Parameters
    ----------
    model : Model
        As :func:`melnikov_function`.
    t0 : float or array_like
        Phase(s) of the forcing.
    branch : {"upper", "lower"}
    orbit : NumericOrbit, optional
        Reuse a :func:`numeric_heteroclinic_orbit` (None: integrate one).
    panel : float
        Panel width of the composite rule (default 0.25).
    nodes : int
        Gauss–Legendre nodes per panel (default 20).

    Returns
    -------
    float or ndarray
        Of the shape of ``t0``.
    """
    model = _epsilon_form(model)
    if branch not in ("upper", "lower"):
        raise InputError(f"branch must be 'upper' or 'lower', got {branch!r}")
    tau = model.tau
    panel = check.positive("panel", panel)
    nodes = check.integer_at_least("nodes", nodes, 2)
    orbit = numeric_heteroclinic_orbit(model) if orbit is None else orbit
    mirror = 1.0 if branch == "upper" else -1.0
    t0 = np.asarray(t0, dtype=float)
    if not np.all(np.isfinite(t0)):
        raise InputError("t0 must be finite")

    ts, ws = _gauss_panels({-orbit.t_left, 0.0, tau, orbit.t_right + tau}, panel, nodes)
    y = mirror * orbit(ts)
    yd = mirror * orbit(ts - tau)
    tt = ts[None, :] + t0.reshape(-1, 1)
    state = dict(y1=y[0], y2=y[1], y1_delayed=yd[0], y2_delayed=yd[1], t=tt)
    full = call(_model.rhs, model, **state)[1]
    bare = call(_model.rhs, model.replace(alpha=0.0, beta=0.0, b1=0.0, b2=0.0, F0=0.0), **state)[1]
    g2 = (np.broadcast_to(full, tt.shape) - np.broadcast_to(bare, tt.shape)) / model.alpha
    total = (g2 * (y[1] * ws)[None, :]).sum(axis=1)
    return _scalar_or_array(total.reshape(t0.shape))


# ------------------------------------------------------------------ a declared model

NO_SADDLE_CONNECTION = ("so there is no homoclinic or heteroclinic orbit for the Melnikov function to be taken "
                        "along and no Melnikov threshold")


@dataclass(frozen=True)
class ConservativePart:
    """The conservative part y'' + g(y) = 0 of a declared model (its terms in y alone), from its ``melnikov.py``.

    Attributes
    ----------
    equilibria : tuple of float
        The real roots of g, sorted (y = 0 among them).
    stiffness : tuple of float
        g' at each (negative: a saddle, a maximum of V; positive: a centre).
    energy : tuple of float
        V at each.
    """

    equilibria: tuple
    stiffness: tuple
    energy: tuple

    @property
    def saddles(self) -> tuple:
        return tuple(y for y, k in zip(self.equilibria, self.stiffness) if k < 0)


@dataclass(frozen=True)
class SaddleConnection:
    """One orbit of the conservative part that leaves a saddle and arrives at one (the same: homoclinic).

    Attributes
    ----------
    kind : {"heteroclinic", "homoclinic"}
    source, target : float
        The saddle it leaves (t → −∞) and the one it arrives at (t → +∞).
    direction : int
        +1 if it leaves ``source`` towards larger y (v > 0 there), −1 otherwise.
    energy : float
        v²/2 + V on it (V at its saddles).
    """

    kind: str
    source: float
    target: float
    direction: int
    energy: float


@dataclass(frozen=True)
class ConnectionMelnikov:
    """The Melnikov function along one :class:`SaddleConnection`: M(t0) = I0 + F0 (Is cos Ωt0 + Ic sin Ωt0).

    I0 = ∫ v P dt (damping and delayed feedback), Is = ∫ v sin Ωt dt, Ic = ∫ v cos Ωt dt along the orbit, its time
    origin at the crossing of the centre between its saddles (heteroclinic) or at its turning point (homoclinic).
    ``F0c`` = |I0| / hypot(Ic, Is): for |F0| > F0c, M has simple zeros.
    """

    connection: SaddleConnection
    I0: float
    Ic: float
    Is: float
    Omega: float
    t_span: tuple

    @property
    def F0c(self) -> float:
        amp = float(np.hypot(self.Ic, self.Is))
        return abs(self.I0) / amp if amp > 0 else float("inf")

    def __call__(self, t0, F0):
        """M(t0) at forcing amplitude F0 (and the Ω the integrals were taken at)."""
        t0 = np.asarray(t0, dtype=float)
        om = self.Omega
        return _scalar_or_array(self.I0 + F0 * (self.Is * np.cos(om * t0) + self.Ic * np.sin(om * t0)))


@dataclass(frozen=True)
class DeclaredMelnikov:
    """Result of :func:`declared_threshold`.

    Attributes
    ----------
    part : ConservativePart
    orbits : tuple of ConnectionMelnikov
        Every saddle connection of the conservative part.
    structure : str
        "heteroclinic cycle" (saddles of equal energy joined both ways), "homoclinic loop" (one, or several) or
        both.
    F0c : float
        The least forcing at which some structure has simple zeros of M on every orbit it is made of (a
        heteroclinic cycle needs both of its orbits broken transversally for horseshoes: the larger of theirs; a
        homoclinic loop its own); the least over the structures.
    Omega : float
    """

    part: ConservativePart
    orbits: tuple
    structure: str
    F0c: float
    Omega: float


def _declared(model):
    model = as_model(model, declared=True, what="qcar.melnikov's declared-model analysis")
    if not model.declared:
        raise InputError("declared_threshold takes a declared model (qcar.models.load); the paper's Model has "
                         "critical_forcing (Eq. (14))")
    return model


def _generated(model):
    from qcar.models import generated_module

    return generated_module(model, "melnikov")


def conservative_part(model) -> ConservativePart:
    """The equilibria of a declared model's conservative part: the real roots of the branch cubics of g on y > 0
    and y < 0 (``derive.declared_melnikov``), each polished by Newton's method on g, and y = 0."""
    model = _declared(model)
    gen = _generated(model)
    coefs = np.asarray(call(gen.restoring_branches, model), dtype=float)

    def g(y):
        return float(call(gen.restoring_force, model, y1=y))

    def dg(y):
        return float(call(gen.restoring_stiffness, model, y1=y))

    roots = [0.0]
    for side, cubic in ((1.0, coefs[:4]), (-1.0, coefs[4:])):
        nz = np.flatnonzero(cubic)
        if nz.size == 0 or nz[0] == 3:
            continue
        for r in np.roots(cubic[nz[0]:]):
            if abs(r.imag) > 1e-9 * max(1.0, abs(r)) or side * r.real <= 0:
                continue
            y = float(r.real)
            for _ in range(4):                          # Newton on g itself (the branch is g on its side)
                d = dg(y)
                if d == 0:
                    break
                y -= g(y) / d
            if side * y > 0:
                roots.append(y)
    roots = sorted(roots)
    eq = [y for k, y in enumerate(roots) if k == 0 or abs(y - roots[k - 1]) > 1e-9 * max(1.0, abs(y))]
    return ConservativePart(equilibria=tuple(eq), stiffness=tuple(dg(y) for y in eq),
                            energy=tuple(float(call(gen.potential, model, y1=y)) for y in eq))


def _connections(model, part: ConservativePart) -> list:
    """The saddle connections: from each saddle s (energy E = V(s)) each way along y, the level set stays below E
    (V is monotone between equilibria) until an equilibrium of energy E (a saddle: heteroclinic) or a point where
    V = E (a turning point: the orbit comes back, homoclinic); if V stays below E to infinity the branch is
    unbounded."""
    gen = _generated(model)

    def V(y):
        return float(call(gen.potential, model, y1=y))

    out = []
    eq, en, k = part.equilibria, part.energy, part.stiffness
    for i, s in enumerate(eq):
        if not k[i] < 0:
            continue
        E = en[i]
        tol = 1e-10 * max(1.0, abs(E))
        for d in (1, -1):
            beyond = list(range(i + 1, len(eq))) if d > 0 else list(range(i - 1, -1, -1))
            found = None
            for j in beyond:
                if en[j] >= E - tol:
                    if abs(en[j] - E) <= tol and k[j] < 0:
                        found = SaddleConnection("heteroclinic", s, eq[j], d, E)
                    else:
                        found = SaddleConnection("homoclinic", s, s, d, E)
                    break
            else:
                last = eq[beyond[-1]] if beyond else s
                step = max(1.0, abs(last))
                y = last + d * step
                while V(y) < E and abs(y) < 1e8:
                    step *= 2
                    y = last + d * step
                if V(y) >= E:
                    found = SaddleConnection("homoclinic", s, s, d, E)
            if found is not None:
                out.append(found)
    return out


def _why_not(model, part: ConservativePart, conns: list) -> str:
    """One sentence on why the Melnikov analysis does not apply ("" if it does)."""
    if not part.saddles:
        return (f"the conservative part of {model.spec.name!r} (y'' + y plus its terms in y alone) has no saddle, "
                f"only a centre at y = 0 (a hardening or linear spring), {NO_SADDLE_CONNECTION}")
    if not conns:
        where = ", ".join(f"{s:.6g}" for s in part.saddles)
        return (f"the saddles of the conservative part of {model.spec.name!r} at y = {where} lie on no bounded "
                f"orbit (their energy levels run off to infinity), {NO_SADDLE_CONNECTION}")
    return ""


def declared_applicable(model) -> tuple[bool, str]:
    """Whether a declared model's conservative part has a saddle connection (homoclinic or heteroclinic), and why
    not (one sentence) if it has none."""
    model = _declared(model)
    part = conservative_part(model)
    why = _why_not(model, part, _connections(model, part) if part.saddles else [])
    return not why, why


def _orbit_pieces(model, conn: SaddleConnection, part: ConservativePart, delta: float):
    """The connection integrated numerically on manifolds followed in their stable direction: the unstable
    manifold of the source forward and the stable manifold of the target backward (heteroclinic), each to the
    centre between; or the unstable manifold forward to the turning point, the rest by time reversal
    (homoclinic).  Returns (callable t -> (y, v), t_left, t_right)."""
    from scipy.integrate import solve_ivp

    gen = _generated(model)

    def fld(t, y):
        return [y[1], -call(gen.restoring_force, model, y1=y[0])]

    def rate(s):
        return float(np.sqrt(-call(gen.restoring_stiffness, model, y1=s)))

    kw = dict(method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True)
    s, d = conn.source, conn.direction
    ks = rate(s)
    start = [s + d * delta, d * ks * delta]                # along the unstable eigenvector (1, k)
    if conn.kind == "heteroclinic":
        between = [y for y in part.equilibria if min(s, conn.target) < y < max(s, conn.target)]
        ym = min(between, key=lambda y: part.energy[part.equilibria.index(y)]) if between else 0.5 * (s + conn.target)
        cross = lambda t, y: y[0] - ym  # noqa: E731
        cross.terminal = True
        left = solve_ivp(fld, (0.0, 1e3), start, events=cross, **kw)
        b = conn.target
        kb = rate(b)
        arrive = [b - d * delta, d * kb * delta]            # on the stable eigenvector (1, -k), approached from -d
        right = solve_ivp(fld, (0.0, -1e3), arrive, events=cross, **kw)
        if left.status != 1 or right.status != 1:
            raise RuntimeError("the numerical heteroclinic orbit did not reach the centre between its saddles")
        tl, tr = float(left.t_events[0][0]), float(-right.t_events[0][0])

        def orbit(t):
            t = np.atleast_1d(np.asarray(t, dtype=float))
            out = np.empty((2, t.size))
            out[0] = np.where(t < 0, s, b)
            out[1] = 0.0
            m = (t >= -tl) & (t < 0)
            if np.any(m):
                out[:, m] = left.sol(t[m] + tl)
            m = (t >= 0) & (t <= tr)
            if np.any(m):
                out[:, m] = right.sol(t[m] - tr)
            return out
        return orbit, tl, tr
    turn = lambda t, y: y[1]  # noqa: E731
    turn.terminal = True
    turn.direction = -d                                     # v passes through 0 from the side it left with
    half = solve_ivp(fld, (0.0, 1e3), start, events=turn, **kw)
    if half.status != 1:
        raise RuntimeError("the numerical homoclinic orbit did not reach its turning point")
    tu = float(half.t_events[0][0])

    def orbit(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((2, t.size))
        out[0] = s
        out[1] = 0.0
        m = (t >= -tu) & (t <= 0)
        if np.any(m):
            out[:, m] = half.sol(t[m] + tu)
        m = (t > 0) & (t <= tu)
        if np.any(m):
            back = half.sol(tu - t[m])                      # time reversal: y(t) = y(-t), v(t) = -v(-t)
            out[0, m] = back[0]
            out[1, m] = -back[1]
        return out
    return orbit, tu, tu


def _quadrature(model, conn, part, delta, panel, nodes) -> ConnectionMelnikov:
    gen = _generated(model)
    orbit, tl, tr = _orbit_pieces(model, conn, part, delta)
    tau = model.tau
    ts, ws = _gauss_panels({-tl, -tl + tau, 0.0, tau, tr, tr + tau}, panel, nodes)
    y = orbit(ts)
    yd = orbit(ts - tau)
    P = np.broadcast_to(call(gen.perturbation, model, y1=y[0], y2=y[1], y1_delayed=yd[0], y2_delayed=yd[1]),
                        ts.shape)
    vw = y[1] * ws
    om = model.Omega
    return ConnectionMelnikov(connection=conn, I0=float(vw @ P), Ic=float(vw @ np.cos(om * ts)),
                              Is=float(vw @ np.sin(om * ts)), Omega=float(om), t_span=(-tl, tr + tau))


def declared_threshold(model, *, delta=1e-10, panel=0.25, nodes=20) -> DeclaredMelnikov:
    """The Melnikov threshold of a declared model: M(t0) along every saddle connection of its conservative part.

    The conservative part y'' + g(y) = 0 (the terms in y alone), its potential and its perturbation P (the damping
    terms, the terms in v, the delayed feedback) are the model's derived ``melnikov.py``
    (``derive.declared_melnikov``); the connections are integrated numerically (:func:`_orbit_pieces`), and

        M(t0) = ∫ v(t) [P(y(t), v(t), y(t − τ), v(t − τ)) + F0 sin Ω(t + t0)] dt

    is taken by composite Gauss–Legendre quadrature along each (panels of ``panel``, ``nodes`` nodes, breaks
    where the orbit's pieces and their delayed copies meet).

    Parameters
    ----------
    model : DeclaredModel
        Its coefficients, gains, delay, Ω and feedback sign (``model.F0`` is not used).
    delta : float
        Distance from the saddles at which the manifolds are started.
    panel, nodes : float, int
        The quadrature.

    Returns
    -------
    DeclaredMelnikov

    Raises
    ------
    InputError
        If the conservative part has no saddle connection (a hardening or linear spring): one sentence saying so.
    """
    model = _declared(model)
    delta = check.positive("delta", delta)
    panel = check.positive("panel", panel)
    nodes = check.integer_at_least("nodes", nodes, 2)
    part = conservative_part(model)
    conns = _connections(model, part)
    why = _why_not(model, part, conns)
    if why:
        raise InputError(f"not applicable: {why}")
    orbits = tuple(_quadrature(model, c, part, delta, panel, nodes) for c in conns)
    het = [o for o in orbits if o.connection.kind == "heteroclinic"]
    hom = [o for o in orbits if o.connection.kind == "homoclinic"]
    candidates = []
    if het:
        # the cycles: saddles joined both ways; each cycle's threshold is the larger of its orbits'
        cycles: dict = {}
        for o in het:
            key = tuple(sorted((o.connection.source, o.connection.target)))
            cycles.setdefault(key, []).append(o.F0c)
        candidates += [max(v) for v in cycles.values()]
    candidates += [o.F0c for o in hom]
    structure = " and ".join(n for n, group in (("heteroclinic cycle", het), ("homoclinic loop", hom)) if group)
    return DeclaredMelnikov(part=part, orbits=orbits, structure=structure, F0c=float(min(candidates)),
                            Omega=float(model.Omega))
