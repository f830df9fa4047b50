"""Stability charts of Eq. (9) in the (b1, b2) plane: the D-subdivision curves, regions and stable areas.

The curves are Eqs. (10) (a real root μ = 0) and (12) (a pair μ = ±i s); every region of a grid is
labelled with its argument-principle count (``qcar.stability.counts``) and spot-checked against the
spectral roots (``qcar.stability.roots``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qcar import limits
from qcar import validation as check
from qcar.errors import InputError
from qcar.model import MAX_COEFFICIENT, Model, as_model, call
from qcar.stability.characteristic import _chart_fns, _dp, _fns, _linear_part
from qcar.stability.counts import count_samples, unstable_root_count
from qcar.stability.roots import unstable_roots_spectral

@dataclass(frozen=True)
class BoundaryCurve:
    """A piece of a D-subdivision curve inside the chart box.

    Attributes
    ----------
    kind : str
        ``"static"`` (μ = 0 is a root, Eq. (10)) or ``"hopf"`` (μ = ±i s, Eq. (12)).
    points : ndarray, shape (n, 3)
        Rows (b1, b2, s); s = 0 on the static line.
    crossing : ndarray of int, shape (n,)
        Change of the number of roots with Re μ > 0 when the curve is crossed
        towards its left-hand normal (left of the direction of increasing s,
        or of increasing b2 on the static line): ±2 for a pair, ±1 for a real
        root, from the sign of Re dμ along that normal (implicit differentiation
        of Eq. (9)); 0 where the crossing is degenerate.
    """

    kind: str
    points: np.ndarray
    crossing: np.ndarray

    def normals(self) -> np.ndarray:
        """Unit left-hand normals at the points, shape (n, 2)."""
        xy = self.points[:, :2]
        if len(xy) < 2:
            return np.zeros((len(xy), 2))
        tan = np.gradient(xy, axis=0)
        nrm = np.stack([-tan[:, 1], tan[:, 0]], axis=1)
        length = np.linalg.norm(nrm, axis=1, keepdims=True)
        return nrm / np.where(length == 0, 1.0, length)


@dataclass
class StabilityChart:
    """A stability chart in the (b1, b2) plane for one delay.

    Attributes
    ----------
    tau, alpha, feedback_sign : float, float, int
        α is the damping c_v of the linearisation (for a declared model, the sum of its v coefficients).
    b1_range, b2_range : (float, float)
    curves : list of BoundaryCurve
    b1, b2 : ndarray
        Grid axes (cell centres) of ``unstable_counts``.
    unstable_counts : ndarray of int, shape (len(b2), len(b1))
        Number of roots with Re μ > 0 at each grid point (argument principle).
    regions : list of dict
        Connected regions of equal count: ``unstable_roots``, ``cells``,
        ``area`` and a ``point`` inside.
    spectral_check : dict
        Grid points where the count was recomputed from the spectral roots:
        ``points``, ``agree``, ``disagreements`` (list of [b1, b2, count, spectral]),
        ``checked`` (the [b1, b2] points).
    declared : dict or None
        For a declared model: its ``name``, ``coefficients`` and the linearisation's ``stiffness`` k_y and
        ``damping`` c_v (y'' + c_v y' + k_y y = feedback); None for Eq. (5).
    """

    tau: float
    alpha: float
    feedback_sign: int
    b1_range: tuple
    b2_range: tuple
    curves: list
    b1: np.ndarray
    b2: np.ndarray
    unstable_counts: np.ndarray
    regions: list = field(default_factory=list)
    spectral_check: dict = field(default_factory=dict)
    declared: dict | None = None

    @property
    def cell_area(self) -> float:
        """Area represented by one grid point."""
        return float((self.b1_range[1] - self.b1_range[0]) / self.b1.size
                     * (self.b2_range[1] - self.b2_range[0]) / self.b2.size)

    @property
    def stable_mask(self) -> np.ndarray:
        """Grid points with no root in the closed right half-plane (count 0)."""
        return self.unstable_counts == 0

    @property
    def stable_area(self) -> float:
        """Area of the stable set inside the box (number of stable cells × cell area)."""
        return float(np.count_nonzero(self.stable_mask) * self.cell_area)

    @property
    def stable_area_uncertainty(self) -> float:
        """Half the area of the cells on the edge of the stable set (a bound on the grid error)."""
        m = self.stable_mask
        edge = np.zeros_like(m)
        for ax in (0, 1):
            d = np.diff(m.astype(int), axis=ax) != 0
            if ax == 0:
                edge[1:, :] |= d
                edge[:-1, :] |= d
            else:
                edge[:, 1:] |= d
                edge[:, :-1] |= d
        return float(0.5 * np.count_nonzero(edge) * self.cell_area)

    @property
    def stable_touches_box(self) -> bool:
        """Whether the stable set reaches the edge of the box (then its area is box-limited)."""
        m = self.stable_mask
        return bool(m[0, :].any() or m[-1, :].any() or m[:, 0].any() or m[:, -1].any())

    def to_json(self) -> dict:
        """The chart as plain data (the schema of ``qcar stability chart --json``; a declared model's adds ``model``)."""
        out = {
            "tau": self.tau,
            "alpha": self.alpha,
            "feedback_sign": self.feedback_sign,
            "b1_range": list(self.b1_range),
            "b2_range": list(self.b2_range),
            "curves": [{"kind": c.kind, "points": c.points.tolist(), "crossing": c.crossing.tolist()}
                       for c in self.curves],
            "stable_region": {
                "b1": self.b1.tolist(),
                "b2": self.b2.tolist(),
                "mask": self.stable_mask.astype(int).tolist(),
                "area": self.stable_area,
                "area_uncertainty": self.stable_area_uncertainty,
                "cell_area": self.cell_area,
                "touches_box": self.stable_touches_box,
            },
            "unstable_counts": self.unstable_counts.tolist(),
            "regions": self.regions,
            "spectral_check": self.spectral_check,
        }
        if self.declared is not None:
            out["model"] = self.declared
        return out


def crossing_direction(model: Model, b1, b2, s, normal):
    """Re dμ/dn of the root μ = i s when the gains move along ``normal``.

    Implicit differentiation of p(μ; b1, b2) = 0: dμ = −(∂p/∂b1 n1 + ∂p/∂b2 n2) / p′(μ).

    Parameters
    ----------
    model : Model
        Delay, damping α and feedback sign.
    b1, b2, s : ndarray
        Points on a D-subdivision curve and their crossing frequencies.
    normal : ndarray, shape (..., 2)
        Direction of motion in the gain plane.

    Returns
    -------
    ndarray of float
    """
    mu = 1j * np.asarray(s, dtype=float)
    g1, g2 = call(_fns(model).quasi_polynomial_gain_gradient, model, mu=mu, b1=b1, b2=b2)
    dp = _dp(mu, model, b1=b1, b2=b2)
    normal = np.asarray(normal, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):   # p'(μ) = 0: a double root, no crossing direction
        d = np.real(-(g1 * normal[..., 0] + g2 * normal[..., 1]) / dp)
    return np.where(np.isfinite(d), d, 0.0)


def _hopf_frequency_limit(b1_range, b2_range, stiffness=1.0):
    """An s beyond which the Hopf curve is outside the box.

    On the curve |b1 + i s b2| = |k_y − s² + i c_v s| ≥ s² − |k_y| (k_y = 1 in Eq. (9)), so
    max(|b1|, s|b2|) ≥ (s² − |k_y|)/√2.
    """
    B1 = max(abs(b1_range[0]), abs(b1_range[1]))
    B2 = max(abs(b2_range[0]), abs(b2_range[1]))
    k = abs(stiffness)
    r2 = np.sqrt(2.0)
    return float(max(np.sqrt(k + r2 * B1), 0.5 * (r2 * B2 + np.sqrt(2 * B2**2 + 4 * k))) + 0.5)


def _inside(pts, b1_range, b2_range):
    return ((pts[:, 0] >= b1_range[0]) & (pts[:, 0] <= b1_range[1])
            & (pts[:, 1] >= b2_range[0]) & (pts[:, 1] <= b2_range[1]))


def _pieces(pts, inside):
    """Runs of consecutive inside points, each extended by one outside neighbour (to reach the edge)."""
    out = []
    idx = np.flatnonzero(inside)
    if idx.size == 0:
        return out
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    for a, b in zip(starts, ends):
        a0, b0 = max(a - 1, 0), min(b + 1, len(pts) - 1)
        if b0 - a0 >= 1:
            out.append(pts[a0:b0 + 1])
    return out


def hopf_curve_step(tau: float) -> float:
    """The default frequency step along the Hopf curve of Eq. (12): min(0.002, 0.01/τ) (0.002 without delay)."""
    return min(0.002, 0.01 / tau) if tau > 0 else 0.002


def boundary_curves(model: Model, b1_range=(-3.0, 2.0), b2_range=(-3.0, 2.0), ds=None) -> list[BoundaryCurve]:
    """The D-subdivision curves of Eqs. (10) and (12) inside a (b1, b2) box.

    Parameters
    ----------
    model : Model
        Delay, damping α and feedback sign (the model's gains are not used).
    b1_range, b2_range : (float, float)
        The box.
    ds : float, optional
        Frequency step on the Hopf curve; default :func:`hopf_curve_step`, min(0.002, 0.01/τ).

    Returns
    -------
    list of BoundaryCurve
    """
    model = as_model(model, declared=True)
    tau = model.tau
    b1_range = check.interval("b1_range", *b1_range)
    b2_range = check.interval("b2_range", *b2_range)
    curves = []
    # Static line b1 = b1*(b2), Eq. (10).
    b2s = np.linspace(b2_range[0], b2_range[1], 401)
    b1s = call(_chart_fns(model).static_boundary, model, b2=b2s) + 0.0 * b2s
    pts = np.stack([b1s, b2s, np.zeros_like(b2s)], axis=1)
    if b1_range[0] <= b1s[0] <= b1_range[1]:
        curves.append(_with_crossing("static", pts, model))
    # Hopf curve, Eq. (12), s > 0 (s = 0 is the corner where it meets the static line).
    if ds is None:
        ds = hopf_curve_step(tau)
    smax = _hopf_frequency_limit(b1_range, b2_range, _linear_part(model)[0])
    sv = np.linspace(0.0, smax, int(np.ceil(smax / ds)) + 1)[1:]
    hb1, hb2 = call(_chart_fns(model).hopf_curve, model, s=sv)
    hpts = np.stack([hb1 + 0.0 * sv, hb2 + 0.0 * sv, sv], axis=1)
    for piece in _pieces(hpts, _inside(hpts, b1_range, b2_range)):
        curves.append(_with_crossing("hopf", piece, model))
    return curves


def _with_crossing(kind, pts, model):
    c = BoundaryCurve(kind=kind, points=pts, crossing=np.zeros(len(pts), dtype=int))
    d = crossing_direction(model, pts[:, 0], pts[:, 1], pts[:, 2], c.normals())
    mult = 1 if kind == "static" else 2
    scale = np.max(np.abs(d)) if d.size else 0.0
    sign = np.where(np.abs(d) > 1e-9 * max(1.0, scale), np.sign(d), 0).astype(int)
    return BoundaryCurve(kind=kind, points=pts, crossing=mult * sign)


def _regions(counts, b1, b2, cell_area):
    from scipy import ndimage

    out = []
    for k in np.unique(counts):
        lab, n = ndimage.label(counts == k)
        for j in range(1, n + 1):
            cells = np.argwhere(lab == j)
            # a representative point: the cell farthest from the region's edge
            dist = ndimage.distance_transform_cdt(np.pad(lab == j, 1))[1:-1, 1:-1]
            i2, i1 = np.unravel_index(np.argmax(np.where(lab == j, dist, -1)), lab.shape)
            out.append({"unstable_roots": int(k), "cells": int(len(cells)),
                        "area": float(len(cells) * cell_area), "point": [float(b1[i1]), float(b2[i2])]})
    out.sort(key=lambda r: -r["area"])
    return out


def gain_box(name: str, bounds) -> tuple[float, float]:
    """A chart's range of one gain: LO < HI, both within the ±``MAX_COEFFICIENT`` a coefficient of Eq. (5) can be
    (beyond it the curves' frequencies overflow)."""
    lo, hi = check.interval(name, *bounds)
    if max(abs(lo), abs(hi)) > MAX_COEFFICIENT:
        raise InputError(f"{name} = [{lo:g}, {hi:g}] reaches beyond the {MAX_COEFFICIENT:g} a gain of the "
                         "dimensionless Eq. (5) can be")
    return lo, hi


def chart_estimate(model, b1_range, b2_range, grid: int, spectral_grid: int) -> tuple[str, float, float]:
    """(phrase, bytes, minutes) of :func:`stability_chart` with validated options (``qcar.limits.chart_cost``),
    before any array exists; a grid or Hopf curves too fine to build are refused here."""
    limits.grid_points(f"a {grid} x {grid} chart", grid * grid)
    n_freq, curve_points = chart_sizes(model, b1_range, b2_range)
    nbytes, minutes = limits.chart_cost(grid, n_freq, curve_points, spectral_grid, model.tau)
    return f"a {grid} x {grid} chart at tau = {model.tau:g} ({n_freq:,} frequency samples per count)", nbytes, minutes


def chart_sizes(model, b1_range, b2_range) -> tuple[float, float]:
    """(frequency samples of one unstable-root count in the box, samples of its Hopf curves), before any array
    exists; Hopf curves too fine to build are refused here."""
    corners = (max(map(abs, b1_range)), max(map(abs, b2_range)))
    n_freq = count_samples(model, *corners)
    curve_points = 401 + _hopf_frequency_limit(b1_range, b2_range, _linear_part(model)[0]) / hopf_curve_step(model.tau)
    limits.grid_points(f"the Hopf curves of this box at tau = {model.tau:g}", curve_points,
                       limit=limits.MAX_CURVE_POINTS)
    return n_freq, curve_points


def stability_chart(model: Model, b1_range=(-3.0, 2.0), b2_range=(-3.0, 2.0), grid=201,
                    spectral_grid=9) -> StabilityChart:
    """Stability chart of Eq. (9) in the (b1, b2) plane for one delay.

    Parameters
    ----------
    model : Model or DeclaredModel
        Delay τ ≥ 0, linear damping α (the paper's ≈ −0.0403 makes b1 = b2 = 0
        unstable) and feedback sign; the model's own gains are not used.  A declared model's chart is that
        of its own quasi-polynomial and D-subdivision curves (``derive/dsubdivision.py``), its linear terms
        setting k_y and c_v.
    b1_range, b2_range : (float, float), default (−3, 2) each
        The box, LO < HI.
    grid : int, default 201
        Grid points per axis for the region labels (argument principle).
    spectral_grid : int, default 9
        Points per axis of a coarser grid at which the labels are recomputed
        from the spectral roots (0: no check); every region's representative
        point is checked as well.

    Returns
    -------
    StabilityChart
    """
    model = as_model(model, declared=True)
    b1_range = gain_box("b1_range", b1_range)
    b2_range = gain_box("b2_range", b2_range)
    grid = check.integer_at_least("grid", grid, 3)
    spectral_grid = check.integer_at_least("spectral_grid", spectral_grid, 0)
    if spectral_grid > 64:
        raise InputError(f"spectral_grid must be at most 64 (each point is a spectral root computation), "
                         f"got {spectral_grid}")
    what, nbytes, minutes = chart_estimate(model, b1_range, b2_range, grid, spectral_grid)
    limits.check(what, nbytes=nbytes, minutes=minutes)
    curves = boundary_curves(model, b1_range, b2_range)
    h1 = (b1_range[1] - b1_range[0]) / grid
    h2 = (b2_range[1] - b2_range[0]) / grid
    g1 = b1_range[0] + h1 * (np.arange(grid) + 0.5)
    g2 = b2_range[0] + h2 * (np.arange(grid) + 0.5)
    B1, B2 = np.meshgrid(g1, g2)
    counts = unstable_root_count(model, B1, B2)
    stiffness, damping = _linear_part(model)
    declared = ({"name": model.spec.name, "coefficients": model.as_dict(), "stiffness": stiffness,
                 "damping": damping} if model.declared else None)
    chart = StabilityChart(tau=model.tau, alpha=damping if model.declared else model.alpha,
                           feedback_sign=model.feedback_sign, b1_range=b1_range, b2_range=b2_range, curves=curves,
                           b1=g1, b2=g2, unstable_counts=counts, declared=declared)
    chart.regions = _regions(counts, g1, g2, chart.cell_area)
    pts = [tuple(r["point"]) for r in chart.regions]
    if spectral_grid:
        i = np.unique(np.rint(np.linspace(0, grid - 1, spectral_grid)).astype(int))
        pts += [(float(g1[a]), float(g2[b])) for b in i for a in i]
    chart.spectral_check = spectral_check(model, pts, g1, g2, counts)
    return chart


def spectral_check(model: Model, points, g1, g2, counts) -> dict:
    """Recompute the count at grid points from the spectral roots and compare."""
    bad, checked = [], []
    for p1, p2 in points:
        a, b = int(np.argmin(np.abs(g1 - p1))), int(np.argmin(np.abs(g2 - p2)))
        spec = unstable_roots_spectral(model.replace(b1=float(g1[a]), b2=float(g2[b])))
        checked.append([float(g1[a]), float(g2[b])])
        if spec != counts[b, a]:
            bad.append([float(g1[a]), float(g2[b]), int(counts[b, a]), int(spec)])
    return {"points": len(points), "agree": len(points) - len(bad), "disagreements": bad, "checked": checked}


@dataclass(frozen=True)
class StableArea:
    """Area of the stable gain set for one delay, in a box grown until it contains the set."""

    tau: float
    area: float
    uncertainty: float
    b1_range: tuple
    b2_range: tuple
    bounded: bool
    components: int


def stable_area(model: Model, grid=241, max_extent=200.0) -> StableArea:
    """Area of {(b1, b2): no root of Eq. (9) with Re μ ≥ 0}, by argument-principle counts on a grid.

    The box starts as [−3, 2]² and each side the stable set touches is moved
    out (doubled) until the set lies inside or a side passes ``max_extent``.

    Parameters
    ----------
    model : Model or DeclaredModel
        Delay τ ≥ 0 (at τ = 0 the stable set b1 < s_fb, b2 < s_fb α is
        unbounded), damping α and feedback sign (a declared model: its own linearisation).
    grid : int
        Grid points per axis.
    max_extent : float
        Largest |b| a side of the box may reach.

    Returns
    -------
    StableArea
        ``bounded`` is False when the set still touches the box at ``max_extent``.
    """
    model = as_model(model, declared=True)
    lo1, hi1, lo2, hi2 = -3.0, 2.0, -3.0, 2.0
    max_extent = check.positive("max_extent", max_extent)
    while True:
        c = stability_chart(model, (lo1, hi1), (lo2, hi2), grid=grid, spectral_grid=0)
        m = c.stable_mask
        grow = [m[:, 0].any(), m[:, -1].any(), m[0, :].any(), m[-1, :].any()]
        if not any(grow) or max(-lo1, hi1, -lo2, hi2) >= max_extent:
            break
        lo1, hi1, lo2, hi2 = (2 * v if g else v for v, g in zip((lo1, hi1, lo2, hi2), grow))
    bounded = not any(grow)
    if bounded and m.any():
        # Second pass on the stable set's bounding box (plus three cells) for a finer grid.
        iy, ix = np.nonzero(m)
        h1 = (hi1 - lo1) / grid
        h2 = (hi2 - lo2) / grid
        box1 = (max(lo1, c.b1[ix.min()] - 3 * h1), min(hi1, c.b1[ix.max()] + 3 * h1))
        box2 = (max(lo2, c.b2[iy.min()] - 3 * h2), min(hi2, c.b2[iy.max()] + 3 * h2))
        c = stability_chart(model, box1, box2, grid=grid, spectral_grid=0)
    comps = sum(1 for r in c.regions if r["unstable_roots"] == 0)
    return StableArea(tau=c.tau, area=c.stable_area, uncertainty=c.stable_area_uncertainty,
                      b1_range=c.b1_range, b2_range=c.b2_range, bounded=bounded and not c.stable_touches_box,
                      components=comps)
