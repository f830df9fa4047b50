"""What the origin loses stability to on a Hopf curve of the chart: the criticality of the born cycle.

On a Hopf curve of Eq. (12) the quasi-polynomial of Eq. (9) has the pair
μ = ±iω.  The amplitude r of the cycle y ≈ r cos(ωt + φ) born there obeys the
normal form (``derive/hopf.py``, evaluated from ``generated.hopf``)

    r′ = μ r + c r³,      φ′ = ν + d r²,

where μ + iν is the root's displacement when the gains (or α) move off the
curve and c + id = −(3/4)(λ + iβω³)/p′(iω).  The sign of c is the criticality:

* c < 0, **supercritical**: past the curve (μ > 0) the origin gives way to a
  small stable cycle of amplitude √(−μ/c) (the car shakes a little more);
* c > 0, **subcritical**: the cycle √(−μ/c) exists on the stable side and is
  unstable; past the curve nothing small is left and the motion jumps to a
  large cycle or escapes over the saddles;
* c = 0, **degenerate** (a Bautin point, where the criticality changes; also
  where the crossing is not transversal, Re dμ = 0): the cubic normal form
  does not decide.

A declared model (``qcar.models``) has the normal form of its own terms (``derive/declared_hopf.py``): its
quadratic terms act through the mean and second harmonic they force (p(0), p(2iω)), and its odd non-smooth
terms y|y|, ẏ|ẏ| act at first order, r′ = μ r + κ r|r|, whose born cycle has amplitude −μ/κ; where the model has
such a term (with a nonzero coefficient) κ is the coefficient that decides, otherwise c.

``l1`` in qcar is this c (or κ), the first Lyapunov coefficient in the normalisation
of the amplitude of y (Kuznetsov's l1 = Re c1/ω for ż = iωz + c1 z|z|² with
y = z + z̄ is 4c/ω: the same sign).

:func:`hopf_points` labels every point of every Hopf curve of a chart box and
locates the degenerate points between them; :func:`born_cycle` predicts the
amplitude and frequency a little off a Hopf point; :func:`simulated_amplitude`
measures the amplitude the DDE settles to (``qcar.dde``), the independent check.

References
----------
Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., Springer (2004), Sects. 3.5 and 8.3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from generated import hopf as _gen
from qcar import limits, stability
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import Model, as_model, call
from qcar.stability.characteristic import _chart_fns, _fns, _linear_part
from qcar.stability.counts import count_samples
from qcar.stability.charts import _hopf_frequency_limit, gain_box

__all__ = ["CRITICALITIES", "DEGENERATE_TOL", "HopfCurve", "HopfChart", "hopf_points", "criticality",
           "cubic_coefficient", "normal_form_coefficient", "normal_form_order", "hopf_gains", "born_cycle", "no_feedback_cycle", "simulated_amplitude"]

CRITICALITIES = ("supercritical", "subcritical", "degenerate")
"""The labels of a Hopf point."""

MAX_CURVE_POINTS = limits.MAX_CURVE_POINTS

DEGENERATE_TOL = 1e-9
"""|c| (or |Re dμ/dn|) below this fraction of the size of the terms that make it counts as zero."""


def cubic_coefficient(model: Model, omega, b1=None, b2=None):
    """(c, d, scale): the cubic coefficients of the amplitude equation at μ = iω, and the size of c's terms.

    ``scale`` = (3/4)(|λ Re p′| + |β| ω³ |Im p′|)/|p′|², the magnitude of the
    two contributions whose balance is c (a Bautin point is where they cancel).
    """
    model = as_model(model)
    omega = np.asarray(omega, dtype=float)
    gains = {"b1": model.b1 if b1 is None else b1, "b2": model.b2 if b2 is None else b2}
    c, d = call(_gen.cubic_coefficient, model, omega=omega, **gains)
    pr, pi = call(_gen.characteristic_derivative, model, omega=omega, **gains)
    scale = 0.75 * (np.abs(model.lam * pr) + np.abs(model.beta) * omega**3 * np.abs(pi)) / (pr**2 + pi**2)
    return c, d, scale


def normal_form_order(model) -> int:
    """3 if the born cycle's amplitude obeys r′ = μ r + c r³, 2 if r′ = μ r + κ r|r| (a declared model with a
    non-smooth term y|y| or ẏ|ẏ| of nonzero coefficient)."""
    if not model.declared:
        return 3
    rough = [row["coefficient"] for row in model.spec.tables["TERMS"] if not row["smooth"]]
    return 2 if any(getattr(model, name) != 0 for name in rough) else 3


def normal_form_coefficient(model, omega, b1=None, b2=None):
    """(l1, d, scale): the coefficient that decides the criticality at μ = iω, its frequency partner, and a size.

    For Eq. (5), :func:`cubic_coefficient`.  For a declared model, its ``hopf_normal_form`` (derived by
    ``derive/declared_hopf.py`` on first request): c + i d (smooth cubic and quadratic terms), or, where
    :func:`normal_form_order` is 2, κ + i κ_d of r′ = μ r + κ r|r|, φ′ = ν + κ_d r; ``scale`` is then |l1 + i d|.
    A quadratic term's contribution has the poles 1/p(0) and 1/p(2iω): where the Hopf curve meets the static
    line (p(0) = 0, a zero-Hopf point) c changes sign through infinity, and :func:`hopf_points` locates that
    point as degenerate too (the cubic normal form decides neither).
    """
    model = as_model(model, declared=True)
    if not model.declared:
        return cubic_coefficient(model, omega, b1, b2)
    omega = np.asarray(omega, dtype=float)
    gains = {"b1": model.b1 if b1 is None else b1, "b2": model.b2 if b2 is None else b2}
    cid, kid = call(model.spec.part("hopf").hopf_normal_form, model, omega=omega, **gains)
    z = (np.asarray(kid if normal_form_order(model) == 2 else cid, dtype=complex)
         + 0.0 * omega + 0.0 * np.asarray(gains["b1"]) + 0.0 * np.asarray(gains["b2"]))
    return z.real, z.imag, np.abs(z)


def _root_derivatives(model, omega, b1, b2):
    """dμ/db1, dμ/db2 of the root μ = iω (complex), by implicit differentiation of the model's p."""
    if not model.declared:
        re1, im1, re2, im2, _, _ = call(_gen.crossing_speed, model, omega=omega, b1=b1, b2=b2)
        return re1 + 1j * im1, re2 + 1j * im2
    mu = 1j * np.asarray(omega, dtype=float)
    g1, g2 = call(_fns(model).quasi_polynomial_gain_gradient, model, mu=mu, b1=b1, b2=b2)
    dp = call(_fns(model).quasi_polynomial_dmu, model, mu=mu, b1=b1, b2=b2)
    return -g1 / dp, -g2 / dp


def criticality(c, scale, crossing=None) -> np.ndarray:
    """The label of each point from its cubic coefficient (and crossing speed): see ``CRITICALITIES``."""
    c = np.asarray(c, dtype=float)
    out = np.where(c < 0, "supercritical", "subcritical").astype(object)
    flat = np.abs(c) <= DEGENERATE_TOL * np.asarray(scale, dtype=float)
    if crossing is not None:
        flat |= np.abs(np.asarray(crossing, dtype=float)) <= DEGENERATE_TOL
    out[flat | ~np.isfinite(c)] = "degenerate"
    return out


@dataclass(frozen=True)
class HopfCurve:
    """A piece of a Hopf curve inside the chart box, every point labelled.

    Attributes
    ----------
    points : ndarray, shape (n, 3)
        (b1, b2, ω), ordered by ω; the degenerate points located between the
        samples are inserted in order.
    l1 : ndarray, shape (n,)
        The cubic coefficient c of r′ = μ r + c r³ (``qcar.hopf`` docstring).
    frequency_coefficient : ndarray, shape (n,)
        d of φ′ = ν + d r²: the born cycle's frequency is ω + ν + d r².
    crossing_speed : ndarray, shape (n,)
        Re dμ along the unit left-hand normal of the curve in the (b1, b2) plane
        (left of increasing ω): > 0 when the pair moves into Re μ > 0 towards the left.
    unstable_roots : ndarray of int, shape (n, 2)
        Roots with Re μ > 0 just left and just right of the curve (argument principle);
        a point with 0 on one side is where the origin itself loses stability.
    criticality : ndarray of str, shape (n,)
    located : ndarray of bool, shape (n,)
        True for the degenerate points located by root finding (not samples).
    """

    points: np.ndarray
    l1: np.ndarray
    frequency_coefficient: np.ndarray
    crossing_speed: np.ndarray
    unstable_roots: np.ndarray
    criticality: np.ndarray
    located: np.ndarray

    @property
    def onset(self) -> np.ndarray:
        """Points where one side of the curve is the stable region (the origin loses stability there)."""
        return np.any(self.unstable_roots == 0, axis=1)


@dataclass(frozen=True)
class HopfChart:
    """Every Hopf curve of a chart box at one delay, labelled by criticality."""

    model: Model
    b1_range: tuple
    b2_range: tuple
    curves: list

    def to_json(self) -> dict:
        """The schema of ``qcar stability hopf --json``."""
        pts = []
        for k, cv in enumerate(self.curves):
            for i in range(len(cv.l1)):
                b1, b2, om = cv.points[i]
                pts.append({"b1": float(b1), "b2": float(b2), "omega": float(om), "l1": float(cv.l1[i]),
                            "criticality": str(cv.criticality[i]), "curve": k,
                            "frequency_coefficient": float(cv.frequency_coefficient[i]),
                            "crossing_speed": float(cv.crossing_speed[i]),
                            "unstable_roots": [int(v) for v in cv.unstable_roots[i]],
                            "located": bool(cv.located[i])})
        m = self.model
        if m.declared:
            order = normal_form_order(m)
            return {"tau": m.tau, "feedback_sign": m.feedback_sign,
                    "model": {"name": m.spec.name, "coefficients": m.as_dict()},
                    "normal_form": "r' = mu r + kappa r|r|" if order == 2 else "r' = mu r + c r^3",
                    "b1_range": list(self.b1_range), "b2_range": list(self.b2_range), "points": pts}
        return {"tau": m.tau, "alpha": m.alpha, "lam": m.lam, "beta": m.beta, "feedback_sign": m.feedback_sign,
                "b1_range": list(self.b1_range), "b2_range": list(self.b2_range), "points": pts}

    def counts(self) -> dict:
        """How many points of each criticality (the located degenerate points included)."""
        lab = np.concatenate([cv.criticality for cv in self.curves]) if self.curves else np.array([])
        return {c: int(np.count_nonzero(lab == c)) for c in CRITICALITIES}


def _normals(xy):
    tan = np.gradient(xy, axis=0) if len(xy) > 1 else np.zeros_like(xy)
    nrm = np.stack([-tan[:, 1], tan[:, 0]], axis=1)
    length = np.linalg.norm(nrm, axis=1, keepdims=True)
    return nrm / np.where(length == 0, 1.0, length)


def _c_along(model, omega):
    b1, b2 = call(_chart_fns(model).hopf_curve, model, s=omega)
    return float(normal_form_coefficient(model, omega, b1, b2)[0])


def _bautin(model, s0, s1):
    """The ω in (s0, s1) where c changes sign along the curve (Brent's method)."""
    from scipy.optimize import brentq

    return brentq(lambda s: _c_along(model, s), s0, s1, xtol=1e-15, rtol=1e-15, maxiter=200)


def _label(model, pts, located, side):
    b1, b2, om = pts[:, 0], pts[:, 1], pts[:, 2]
    c, d, scale = normal_form_coefficient(model, om, b1, b2)
    z1, z2 = _root_derivatives(model, om, b1, b2)
    re1, re2 = np.real(z1), np.real(z2)
    nrm = _normals(pts[:, :2])
    speed = re1 * nrm[:, 0] + re2 * nrm[:, 1]
    left = stability.unstable_root_count(model, b1 + side * nrm[:, 0], b2 + side * nrm[:, 1])
    right = stability.unstable_root_count(model, b1 - side * nrm[:, 0], b2 - side * nrm[:, 1])
    crit = criticality(c, scale, speed / np.maximum(1.0, np.abs(re1) + np.abs(re2)))
    crit[located] = "degenerate"
    return HopfCurve(points=pts, l1=np.asarray(c, float), frequency_coefficient=np.asarray(d, float),
                     crossing_speed=np.asarray(speed, float), unstable_roots=np.stack([left, right], axis=1),
                     criticality=crit, located=located)


def hopf_points(model: Model, b1_range=(-3.0, 2.0), b2_range=(-3.0, 2.0), ds=None) -> HopfChart:
    """Every Hopf curve of the chart at the model's delay, each point labelled by criticality.

    Parameters
    ----------
    model : Model
        λ, α, β, delay τ and feedback sign (the model's own gains and forcing are not used).
    b1_range, b2_range : (float, float)
        The chart box (as ``qcar.stability.stability_chart``).
    ds : float, optional
        Frequency step along the curves (default: the chart's, min(0.002, 0.01/τ)).

    Returns
    -------
    HopfChart
        Only points inside the box; between two samples of opposite sign of c the
        degenerate point is located to rounding and inserted.
    """
    model = as_model(model, declared=True).unforced()
    b1_range = gain_box("b1_range", b1_range)
    b2_range = gain_box("b2_range", b2_range)
    side = 1e-4 * max(b1_range[1] - b1_range[0], b2_range[1] - b2_range[0])
    if ds is None:
        ds = stability.hopf_curve_step(model.tau)  # the chart's own step
    ds = check.positive("ds", ds)
    s_max = _hopf_frequency_limit(b1_range, b2_range, _linear_part(model)[0])
    if ds >= s_max / 4:
        raise InputError(f"ds = {ds:g} is not a step along the Hopf curves of this box, whose frequencies lie in "
                         f"(0, {s_max:.3g}); give a --ds below {s_max / 4:.3g} (the default is the chart's own)")
    limits.grid_points(f"a frequency step ds = {ds:g} along the Hopf curves of this box", s_max / ds,
                       limit=MAX_CURVE_POINTS)
    out = []
    inside_pts = []
    for cv in stability.boundary_curves(model, b1_range, b2_range, ds=ds):
        if cv.kind != "hopf":
            continue
        pts = cv.points
        inside = ((pts[:, 0] >= b1_range[0]) & (pts[:, 0] <= b1_range[1])
                  & (pts[:, 1] >= b2_range[0]) & (pts[:, 1] <= b2_range[1]))
        if inside.any():
            inside_pts.append(pts[inside])
    # the cost is the two unstable-root counts beside every point (the curves themselves are cheap)
    n = sum(len(p) for p in inside_pts)
    if n:
        every = np.concatenate(inside_pts)
        samples = count_samples(model, np.max(np.abs(every[:, 0])) + side, np.max(np.abs(every[:, 1])) + side)
        limits.check(f"labelling {n:,} points of the Hopf curves at tau = {model.tau:g} ({samples:,} frequency "
                     "samples per count)", minutes=limits.root_count_minutes(2 * n, samples, limits.HOPF_COUNT_NS))
    for pts in inside_pts:
        c = normal_form_coefficient(model, pts[:, 2], pts[:, 0], pts[:, 1])[0]
        rows, located = [], []
        for i in range(len(pts)):
            rows.append(pts[i])
            located.append(False)
            if i + 1 < len(pts) and np.sign(c[i]) * np.sign(c[i + 1]) < 0:
                s = _bautin(model, pts[i, 2], pts[i + 1, 2])
                b1, b2 = call(_chart_fns(model).hopf_curve, model, s=s)
                rows.append(np.array([float(b1), float(b2), s]))
                located.append(True)
        out.append(_label(model, np.array(rows), np.array(located), side))
    return HopfChart(model=model, b1_range=b1_range, b2_range=b2_range, curves=out)


def hopf_gains(model: Model, omega: float) -> Model:
    """The model with its gains on the Hopf curve of Eq. (12) (a declared model's: its own) at frequency ω."""
    model = as_model(model, declared=True)
    omega = check.positive("omega", omega)
    b1, b2 = call(_chart_fns(model).hopf_curve, model, s=omega)
    return model.replace(b1=float(b1), b2=float(b2))


def root_shift_in_delay(model, omega: float, delta_tau: float) -> complex:
    """μ − iω of the characteristic root that is iω at the model's τ, at τ + ``delta_tau``: Newton's method on the
    model's quasi-polynomial p(μ; τ + δτ) (generated with p_μ) from iω. Linear in δτ for small δτ, so it unfolds the
    Hopf point in the delay as ``_root_derivatives`` does in the gains."""
    at = model.replace(tau=model.tau + delta_tau)
    fns = _fns(model)
    mu = 1j * omega
    for _ in range(50):
        step = complex(call(fns.quasi_polynomial, at, mu=mu)) / complex(call(fns.quasi_polynomial_dmu, at, mu=mu))
        mu -= step
        if abs(step) <= 1e-15 * (1.0 + abs(mu)):
            break
    else:
        raise InputError(f"the root iω = {omega:g}i did not follow the delay to tau = {at.tau:g} (Newton)")
    return mu - 1j * omega


def _unfolded(model, omega: float, shift: complex) -> tuple[float, float]:
    """(amplitude, frequency) of the cycle born where the Hopf root has moved by ``shift``: r = −Re shift/l1 (order 2)
    or r² = −Re shift/l1 (order 3), the frequency ω + Im shift + d·r^order−1 (NaN amplitude on the side without one)."""
    l1, d, _ = (float(v) for v in normal_form_coefficient(model, omega))
    if normal_form_order(model) == 2:
        r = -shift.real / l1
        return (r if r >= 0 else math.nan), omega + shift.imag + d * abs(r)
    r2 = -shift.real / l1
    return (math.sqrt(r2) if r2 >= 0 else math.nan), omega + shift.imag + d * r2


def born_cycle(model: Model, omega: float, delta_b1=0.0, delta_b2=0.0, delta_alpha=0.0,
               delta_tau=0.0) -> tuple[float, float]:
    """Amplitude and frequency of the cycle the normal form predicts a little off a Hopf point.

    Parameters
    ----------
    model : Model
        At a Hopf point: its gains and α make μ = iω a root of Eq. (9) (e.g. from :func:`hopf_gains`).
    omega : float
        The Hopf frequency.
    delta_b1, delta_b2, delta_alpha : float
        How far the gains and α move off the point.
    delta_tau : float
        How far the delay moves off the point (alone: the others 0); the root's shift is followed by Newton's
        method (:func:`root_shift_in_delay`) and the amplitude is r² = −Re(shift)/c, c the cubic coefficient.

    Returns
    -------
    (amplitude, frequency) : (float, float)
        r = √(−μ/c) and ω + ν + d r²; amplitude nan when −μ/c < 0 (no cycle on that side).  For a declared
        model whose :func:`normal_form_order` is 2: r = −μ/κ and ω + ν + κ_d r (nan when −μ/κ < 0).

    Raises
    ------
    InputError
        If iω is not a root of Eq. (9) at the model's gains (|p(iω)| > 1e-8 (1 + ω²)); for a declared model,
        a nonzero ``delta_alpha`` (its cycle is unfolded in the gains).
    """
    model = as_model(model, declared=True)
    omega = check.positive("omega", omega)
    p = call(_fns(model).quasi_polynomial, model, mu=1j * omega)
    if not abs(p) <= 1e-8 * (1 + omega**2):
        raise InputError(f"the model is not at a Hopf point of frequency {omega:g}: |p(i omega)| = {abs(p):.3g} "
                         "(put its gains on the curve with qcar.hopf.hopf_gains)")
    if check.finite("delta_tau", delta_tau) != 0:
        if delta_b1 != 0 or delta_b2 != 0 or delta_alpha != 0:
            raise InputError("a born cycle is unfolded in the delay alone: give delta_tau with the other deltas 0")
        if model.tau + delta_tau < 0:
            raise InputError(f"tau + delta_tau must be >= 0, got {model.tau + delta_tau:g}")
        return _unfolded(model, omega, root_shift_in_delay(model, omega, delta_tau))
    if model.declared:
        if check.finite("delta_alpha", delta_alpha) != 0:
            raise InputError("delta_alpha must be 0 for a declared model: its born cycle is unfolded in the gains "
                             "(delta_b1, delta_b2)")
        z1, z2 = _root_derivatives(model, omega, model.b1, model.b2)
        return _unfolded(model, omega, complex(z1 * check.finite("delta_b1", delta_b1)
                                               + z2 * check.finite("delta_b2", delta_b2)))
    r2, freq = call(_gen.cycle, model, omega=omega, delta_b1=check.finite("delta_b1", delta_b1),
                    delta_b2=check.finite("delta_b2", delta_b2), delta_alpha=check.finite("delta_alpha", delta_alpha))
    r2, freq = float(r2), float(freq)
    return (math.sqrt(r2) if r2 >= 0 else math.nan), freq


def no_feedback_cycle(model: Model) -> tuple[float, float]:
    """The cycle of the car without feedback, by the normal form: (amplitude, c).

    Without feedback (b1 = b2 = 0) Eq. (5) is a Rayleigh-type oscillator whose Hopf point is α = 0, at
    frequency ω = 1; moving α from 0 to the model's α gives the cycle of :func:`born_cycle`
    (``generated.hopf.cycle``, r² = −μ/c, which here is the van der Pol/Rayleigh amplitude).

    Parameters
    ----------
    model : Model
        Its λ, α, β (gains, delay and forcing are not used).

    Returns
    -------
    (amplitude, c) : (float, float)
        Amplitude nan where the normal form has no cycle (α and β of one sign) or does not decide (c = 0,
        i.e. β = 0); c < 0: the cycle, where there is one, is stable (the car settles on it, self-excited);
        c > 0: it is unstable (the threshold between decay and growth).
    """
    model = as_model(model)
    at = model.replace(alpha=0.0, b1=0.0, b2=0.0, tau=0.0, F0=0.0)
    c, _, scale = cubic_coefficient(at, 1.0)
    c = float(c)
    if criticality([c], [scale])[0] == "degenerate":
        return math.nan, c
    r, _ = born_cycle(at, 1.0, delta_alpha=model.alpha)
    return r, c


def simulated_amplitude(model: Model, y1_0, t_end: float, window: float, *, step=None, escape_radius=None):
    """Half the peak-to-peak y1 of the DDE over its last ``window`` time units, from y = (y1_0, 0) held constant.

    Parameters
    ----------
    model : Model
        Unforced (F0 = 0 is imposed).
    y1_0 : float or array_like
        Initial displacements (one trajectory each; history constant).
    t_end, window : float
        Run length and the final window the amplitude is read over (sampled at 200 points per time unit).
    step, escape_radius
        As for ``qcar.dde.solve``.

    Returns
    -------
    (amplitude, escaped) : (ndarray, ndarray of bool)
        nan amplitude for an escaped trajectory.
    """
    from qcar import dde

    model = as_model(model, declared=True).unforced()
    t_end = check.positive("t_end", t_end)
    window = check.positive("window", window)
    if window >= t_end:
        raise InputError(f"window must be shorter than t_end = {t_end:g}, got {window:g}")
    y1 = np.atleast_1d(check.finite_array("y1_0", y1_0))
    times = np.linspace(t_end - window, t_end, int(200 * window) + 1)
    sol = dde.solve(model, y1, 0.0 * y1, t_end, step=step, sample_times=times, escape_radius=escape_radius)
    ys = sol.samples[:, :, 0]
    with np.errstate(invalid="ignore"):
        amp = 0.5 * (np.max(ys, axis=0) - np.min(ys, axis=0))
    amp = np.where(sol.escaped, np.nan, amp)
    return amp, sol.escaped
