"""Safe basins of Eq. (5) and their fractal measures (Section 4, Figs. 7-12).

The *safe basin* is the set of initial states (y1, y2), with constant history
equal to the initial state, whose trajectory keeps |y1| <= escape radius for
``periods`` forcing periods 2 pi / Omega. The paper states none of grid,
window, history, escape rule or run length; the defaults here are choices
(see docs/basins.md for their effect):

* escape radius ``ESCAPE_FACTOR`` = 2 times the saddle distance sqrt(-1/lam)
  (the hilltops of the softening potential; beyond them the cubic spring drives
  |y1| to infinity in finite time, so the factor matters little); a hardening
  spring (lam >= 0) has no saddles, and its escape radius must be given;
* ``DEFAULT_PERIODS`` = 20 forcing periods;
* the window ``DEFAULT_WINDOW`` = [-1.5, 1.5] x [-1.5, 1.5] (about twice the saddle distance).

These defaults are defined in ``qcar.conventions``.

By default the fates are *refined* (``qcar.refine``): every cell at the coarse
step ``BASIN_COARSE_STEP``, the cells in doubt again at finer steps, down to
``BASIN_FINE_STEP`` until their fates stop changing; an explicit ``step``
integrates every cell at that step. The fate agreement of
both with a step-0.001 reference is in docs/basins.md.

Measures (:func:`basin_measures`): each measure is a dict with ``value``,
``ci`` (95 % confidence interval of the log-log regression slope, which
does not include the systematic effect of the fit range), ``fit_range`` (box
sizes or separations in pixels, and in window units when a window is given),
``points`` (the (scale, count) pairs fitted) and ``r2``.

* ``dimension_safe_set``: box-counting dimension of the safe set (boxes of
  s x s pixels holding at least one safe pixel). A set of positive area has
  dimension 2 (a "fat fractal" too); values below 2 measure how much of the
  set is thin at the fitted scales. This is what the paper's "fractal
  dimension" (1.869-1.986, "≈ 2 ... smooth") most plausibly is.
* ``dimension_boundary``: box-counting dimension of the basin boundary (boxes
  holding a boundary pixel, i.e. one with a 4-neighbour of the other class);
  1 for a smooth boundary.
* ``uncertainty_exponent``: McDonald-Grebogi-Ott-Yorke: the fraction f(eps)
  of grid points whose class differs from that of a point eps away (along
  either axis, either side) scales as eps^alpha; ``value`` is alpha and
  ``dimension`` = 2 - alpha is the boundary dimension measured independently of
  box counting. :func:`uncertainty_exponent_sampled` measures it below the
  grid resolution by integrating perturbed initial states.

Basin entropy (:func:`basin_entropy`, Daza et al. 2016): the mean Gibbs entropy
S_b of the outcome fractions in ε × ε boxes, and S_bb over the boxes on the
boundary (S_bb > log 2 is a sufficient test of a fractal boundary, which needs
three outcomes or more: :func:`escape_outcomes` tells the escapes apart by the
hilltop they cross); :func:`basin_entropy_scaling` gives its resolution
dependence S_b ∝ ε^α, α the uncertainty exponent once more.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.special import stdtrit

from qcar import dde, limits
from qcar import validation as check
from qcar.conventions import BASIN_FINE_STEP, DEFAULT_PERIODS, DEFAULT_WINDOW, ESCAPE_FACTOR, HISTORIES
from qcar.errors import InputError
from qcar.model import Model, as_model

__all__ = ["boundary_pixels", "HISTORIES", "ESCAPE_FACTOR", "DEFAULT_PERIODS", "DEFAULT_WINDOW", "BasinResult",
           "safe_basin", "basin_measures", "box_counts", "default_escape", "uncertainty_exponent_sampled", "summary",
           "ENTROPY_BOX", "OUTCOMES", "basin_entropy", "basin_entropy_scaling", "entropy_summary", "escape_outcomes"]

TILE_TRAJECTORIES = 65_536
"""Trajectories integrated per tile (bounds memory: a few MB per tile)."""


@dataclass(frozen=True)
class BasinResult:
    """A safe basin on a grid.

    Attributes
    ----------
    safe : ndarray of bool, shape (N, N)
        ``safe[i, j]`` for y2 = linspace(y2min, y2max, N)[i], y1 = linspace(y1min, y1max, N)[j].
    window : tuple
        (y1min, y1max, y2min, y2max).
    periods : float
        Forcing periods integrated.
    escape : float
        Escape radius on |y1|.
    model : Model or DeclaredModel
    escape_time : ndarray, shape (N, N)
        Time of escape (nan for safe points).
    step : float
        Integration step.
    seconds : float
        Wall time of the integration.
    trajectory_steps : int
        Total RK4 steps over all trajectories (the work done).
    history : str
        The history choice (see :func:`safe_basin`).
    coarse_step : float or None
        A refined basin's step for the cells not refined (``step`` is then the finest step reached); None if every
        cell was integrated at ``step``.
    refined : ndarray of bool, shape (N, N), or None
        A refined basin's cells integrated again, at ``step`` (``qcar.refine``).
    """

    safe: np.ndarray
    window: tuple
    periods: float
    escape: float
    model: Model
    escape_time: np.ndarray = field(repr=False)
    step: float = dde.DEFAULT_STEP
    seconds: float = 0.0
    trajectory_steps: int = 0
    history: str = "initial"
    coarse_step: float | None = None
    refined: np.ndarray | None = field(default=None, repr=False)

    @property
    def params(self):
        """The model (its older name)."""
        return self.model

    @property
    def grid(self) -> int:
        return self.safe.shape[0]

    @property
    def y1(self) -> np.ndarray:
        return np.linspace(self.window[0], self.window[1], self.grid)

    @property
    def y2(self) -> np.ndarray:
        return np.linspace(self.window[2], self.window[3], self.grid)


def default_escape(model: Model) -> float:
    """``ESCAPE_FACTOR`` times the saddle distance sqrt(-1/lam) (needs lam < 0)."""
    model = as_model(model, declared=True)
    if model.declared:
        raise InputError(f"the declared model {model.spec.name!r} has no default escape radius (the default is "
                         f"{ESCAPE_FACTOR:g} x the saddle distance of Eq. (5)'s softening spring); give it "
                         "explicitly (--escape)")
    if not model.has_saddles:
        raise InputError(f"lam = {model.lam:g} >= 0 (a hardening spring) has no saddles to set the escape radius; "
                         "give the escape radius explicitly")
    return ESCAPE_FACTOR * model.saddle_distance


def _window(window):
    try:
        a, b, c, d = window
    except (TypeError, ValueError):
        raise InputError("window must be four numbers (y1min, y1max, y2min, y2max)") from None
    a, b = check.interval("window y1", a, b)
    c, d = check.interval("window y2", c, d)
    return (a, b, c, d)




def _history(name):
    if name not in HISTORIES:
        raise InputError(f"history must be one of {', '.join(HISTORIES)}, got {name!r}")
    # "rest": the controller saw the car at equilibrium before t = 0, so the state jumps at t = 0
    return None if name == "initial" else (lambda s: (0.0, 0.0))


def safe_basin(model: Model, grid=200, window=DEFAULT_WINDOW, periods=DEFAULT_PERIODS, escape=None,
               progress=False, *, step=None, tile=TILE_TRAJECTORIES, history="initial", max_memory=None,
               max_minutes=None, refine=None, fine_step=None, settle=True) -> BasinResult:
    """The safe basin of Eq. (5) on an N x N grid of initial states (constant history).

    Parameters
    ----------
    model : Model or DeclaredModel
        Coefficients, delay, forcing and feedback sign of Eq. (5) (or of a declared model).
    grid : int
        N >= 8 points per axis.
    window : (y1min, y1max, y2min, y2max)
        The rectangle of initial states (nonempty).
    periods : float
        Run length in forcing periods 2 pi/Omega (> 0).
    escape : float, optional
        Escape radius on |y1|; default ``ESCAPE_FACTOR`` * sqrt(-1/lam).
    progress : bool
        tqdm bar on stderr (per tile).
    step : float, optional
        Integration step of every cell; with ``refine``, of the coarse pass (default
        ``qcar.conventions.BASIN_COARSE_STEP``). Without refinement the default is
        ``qcar.conventions.BASIN_FINE_STEP``, a step whose fates pass the rule of docs/basins.md on every panel.
    tile : int
        Trajectories per tile; tiles are integrated one after the other so that
        memory stays bounded for any N. The result does not depend on it.
    history : {"initial", "rest"}
        The state for t < 0: the initial state held constant (default), or the
        equilibrium (0, 0), so that the delayed feedback starts from rest.
    max_memory, max_minutes : float, optional
        Limits (GB, minutes) of the cost estimate checked before any work (``qcar.limits``).
    refine : bool, optional
        Integrate every cell at the coarse step and the cells in doubt again at finer steps, down to
        ``fine_step`` (``qcar.refine.refined_fates``). Default: refine unless ``step`` is given.
    fine_step : float, optional
        The refinement's finest step (default ``qcar.conventions.BASIN_FINE_STEP``).
    settle : bool
        Stop a cell once its state at successive forcing periods has stopped changing (it has settled on a
        period-1 orbit: safe; ``qcar.conventions.BASIN_SETTLE_TOL``). False integrates every safe cell to the
        end, the plain definition (slower on smooth basins, the same fates on every panel of the paper).

    Returns
    -------
    BasinResult
        With refinement, ``step`` is the finest step reached and ``coarse_step``, ``refined`` are set.
    """
    req = basin_request(model, grid, window, periods, escape, tile=tile, history=history, settle=settle,
                        max_memory=max_memory, max_minutes=max_minutes)
    n, cells = req.grid, req.cells
    if refine is None:
        refine = step is None
    from qcar import refine as refinement

    if refine:
        r = refinement.refine(cells, step=step, fine_step=fine_step, progress=progress)
        return req.result(r.safe, r.escape_time, step=r.fine_step, seconds=r.seconds,
                          trajectory_steps=r.trajectory_steps, coarse_step=r.coarse_step, refined=r.refined)
    if step is None:
        step = BASIN_FINE_STEP
    h = dde.grid_step(req.model.tau, step)[0]
    tile_bytes, minutes = cells.cost(h)
    limits.check(f"a {n} x {n} basin over {req.periods:g} periods at step {h:.3g}", nbytes=9.0 * n * n + tile_bytes,
                 minutes=minutes, max_memory=max_memory, max_time=max_minutes)
    bar = None
    if progress:
        from qcar.progress import progress_bar

        bar = progress_bar(total=n * n, unit="traj", desc="safe basin", leave=False)
    start = time.perf_counter()
    try:
        esc, tesc, work = cells.fates(np.arange(n * n), h, bar)
    finally:
        if bar is not None:
            bar.close()
    return req.result(~esc.reshape(n, n), tesc.reshape(n, n), step=h, seconds=time.perf_counter() - start,
                      trajectory_steps=work)


@dataclass(frozen=True)
class BasinRequest:
    """A basin's model and options, validated once (:func:`basin_request`), as one object.

    ``cells`` is the :class:`qcar.refine.CellGrid` that ``qcar.refine`` and :func:`safe_basin` integrate;
    the rest is what a :class:`BasinResult` reports.
    """

    model: object
    grid: int
    window: tuple
    periods: float
    history: str
    cells: object

    @property
    def escape(self) -> float:
        return self.cells.escape

    def result(self, safe, escape_time, **kw) -> BasinResult:
        return BasinResult(safe=safe, window=self.window, periods=self.periods, escape=self.escape,
                           model=self.model, escape_time=escape_time, history=self.history, **kw)


MAX_BASIN_CELLS = 10**10
"""Most cells of one basin (100,000 per side): beyond the memory of any machine qcar targets, which the basin's
cost (``qcar.limits.check``) refuses long before at the default limit."""


def basin_request(model, grid=200, window=DEFAULT_WINDOW, periods=DEFAULT_PERIODS, escape=None, *,
                  tile=TILE_TRAJECTORIES, history="initial", settle=True, max_memory=None, max_minutes=None,
                  what=None) -> BasinRequest:
    """Validate a basin's model and options (one sentence for the first bad one) into a :class:`BasinRequest`."""
    from qcar.refine import CellGrid

    model = as_model(model, declared=True)
    n = check.integer_at_least("grid", grid, 8)
    win = _window(window)
    periods = check.positive("periods", periods)
    radius = default_escape(model) if escape is None else check.positive("escape", escape)
    hist = _history(history)
    # before its axes exist: a grid of 1e308 per side is refused here, one whose cells fit is costed below
    limits.grid_points(f"a {n:.3g} x {n:.3g} basin" if n > 1e6 else f"a {n} x {n} basin", float(n) * float(n),
                       limit=MAX_BASIN_CELLS)
    y1 = np.linspace(win[0], win[1], n)
    y2 = np.linspace(win[2], win[3], n)
    cells = CellGrid.build(model, y1, y2, periods * 2.0 * math.pi / model.Omega, radius, history=hist, tile=tile,
                           settle=settle, max_memory=max_memory, max_minutes=max_minutes,
                           what=what or f"a {n} x {n} basin over {periods:g} periods")
    return BasinRequest(model=model, grid=n, window=win, periods=periods, history=history, cells=cells)


# --------------------------------------------------------------------------------------------
# fractal measures of a boolean array


def _as_safe(safe) -> np.ndarray:
    arr = np.asarray(safe)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise InputError(f"safe must be a square 2-D array, got shape {arr.shape}")
    if arr.dtype != bool:
        if not np.all(np.isin(arr, (0, 1))):
            raise InputError("safe must be a boolean array (or 0/1)")
        arr = arr.astype(bool)
    check.integer_at_least("grid", arr.shape[0], 8)
    return arr


def _default_sizes(n: int) -> list[int]:
    """1, 2, 4, ... up to max(N/16, 8): larger boxes see the window more than the set."""
    sizes, s = [], 1
    while s <= max(n // 16, 8):
        sizes.append(s)
        s *= 2
    return sizes


def boundary_pixels(safe) -> np.ndarray:
    """Pixels whose class differs from one of their four neighbours (both sides of the boundary)."""
    safe = _as_safe(safe)
    b = np.zeros(safe.shape, dtype=bool)
    dv = safe[1:, :] != safe[:-1, :]
    dh = safe[:, 1:] != safe[:, :-1]
    b[1:, :] |= dv
    b[:-1, :] |= dv
    b[:, 1:] |= dh
    b[:, :-1] |= dh
    return b


def _occupied(mask, s):
    k = mask.shape[0] // s
    return int(mask[: k * s, : k * s].reshape(k, s, k, s).any(axis=(1, 3)).sum())


def box_counts(safe, sizes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boxes of s x s pixels holding a safe pixel, and holding a boundary pixel, for each s.

    Each s uses the floor(N/s)^2 aligned boxes from the corner (a partial edge
    strip is dropped). Boundary pixels (:func:`boundary_pixels`) rather than
    boxes holding both classes are counted, because a pixel staircase that runs
    along box edges would otherwise be missed at small s.
    """
    safe = _as_safe(safe)
    bd = boundary_pixels(safe)
    sizes = [check.integer_at_least("box size", s, 1) for s in sizes]
    occupied = [_occupied(safe, s) for s in sizes]
    boundary = [_occupied(bd, s) for s in sizes]
    return np.asarray(sizes, dtype=float), np.asarray(occupied), np.asarray(boundary)


def _fit(x, y, slope_sign, scale_unit, label):
    """Slope of log(y) against log(x) with a 95 % confidence interval."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = y > 0
    x, y = x[ok], y[ok]
    if x.size < 3:
        return {"value": math.nan, "ci": [math.nan, math.nan], "fit_range": None, "points": [], "r2": math.nan,
                "note": f"{label}: fewer than 3 nonzero scales (empty set or no boundary)"}
    # least squares by hand: scipy.stats costs seconds of import time for every CLI call
    lx, ly = np.log(x), np.log(y)
    dx, dy = lx - lx.mean(), ly - ly.mean()
    sxx, syy = float(dx @ dx), float(dy @ dy)
    b = float(dx @ dy) / sxx
    resid = float(np.sum((dy - b * dx) ** 2))
    stderr = math.sqrt(resid / (x.size - 2) / sxx)
    r2 = 1.0 - resid / syy if syy > 0 else 1.0
    slope = slope_sign * b
    half = float(stdtrit(x.size - 2, 0.975)) * stderr
    fr = {"pixels": [float(x.min()), float(x.max())]}
    if scale_unit is not None:
        fr["window_units"] = [float(x.min() * scale_unit), float(x.max() * scale_unit)]
    return {"value": float(slope), "ci": [float(slope - half), float(slope + half)], "fit_range": fr,
            "points": [[float(u), float(v)] for u, v in zip(x, y)], "r2": float(r2)}


def _uncertain_fraction(safe, k, margin=None):
    """Fraction of pixels whose class differs from a pixel k away along an axis (either side).

    Only pixels at least ``margin`` (>= k) from the edge are tested, the same
    pixels for every k, so that the fractions of different k are comparable.
    """
    n = safe.shape[0]
    g = k if margin is None else margin
    core = safe[g:n - g, g:n - g]
    unc = np.zeros(core.shape, dtype=bool)
    unc |= core != safe[g - k:n - g - k, g:n - g]
    unc |= core != safe[g + k:n - g + k, g:n - g]
    unc |= core != safe[g:n - g, g - k:n - g - k]
    unc |= core != safe[g:n - g, g + k:n - g + k]
    return float(unc.mean())


def basin_measures(safe, window=None, *, box_sizes=None, separations=None) -> dict:
    """Safe fraction and the three fractal measures of a boolean safe-basin array.

    Parameters
    ----------
    safe : array_like of bool, shape (N, N), N >= 8
        ``safe[i, j]`` as in :class:`BasinResult`.
    window : (y1min, y1max, y2min, y2max), optional
        Only to express fit ranges in window units (the pixel spacing).
    box_sizes : sequence of int, optional
        Box sizes in pixels (default 1, 2, 4, ... <= max(N/16, 8); the
        boundary fit drops s = 1, where the boundary-pixel set is two pixels thick).
    separations : sequence of int, optional
        Perturbation distances eps in pixels for the uncertainty exponent
        (default: the default box sizes below N/2).

    Returns
    -------
    dict
        ``safe_fraction`` (float); ``dimension_safe_set``, ``dimension_boundary``:
        dicts ``{value, ci, fit_range, points, r2}``; ``uncertainty_exponent``:
        the same with ``dimension`` = 2 - value and ``dimension_ci``.
        ``points`` are (box size, count) or (eps, uncertain fraction).
    """
    safe = _as_safe(safe)
    n = safe.shape[0]
    unit = None
    if window is not None:
        win = _window(window)
        unit = (win[1] - win[0]) / (n - 1)
    out = {"safe_fraction": float(safe.mean()), "grid": n}
    sizes = list(box_sizes) if box_sizes is not None else _default_sizes(n)
    s_set, occ, bd = box_counts(safe, sizes)
    out["dimension_safe_set"] = _fit(s_set, occ, -1, unit, "safe set")
    # the boundary-pixel set is two pixels thick at s = 1, so its fit starts at s = 2
    keep = s_set >= 2 if np.count_nonzero(s_set >= 2) >= 3 else np.ones(s_set.size, dtype=bool)
    out["dimension_boundary"] = _fit(s_set[keep], bd[keep], -1, unit, "boundary")
    out["uncertainty_exponent"] = _uncertainty_exponent(safe, unit, separations)
    return out


def _uncertainty_exponent(arr, unit, separations=None) -> dict:
    """The MGOY fit of the fraction of pixels whose outcome differs from one ``k`` pixels away (any labels: a
    boolean basin or k outcomes), with ``dimension`` = 2 - value."""
    n = arr.shape[0]
    if separations is None:  # the default box sizes that leave a core of tested pixels
        separations = [k for k in _default_sizes(n) if 2 * k < n]
    seps = [check.integer_at_least("separation", k, 1) for k in separations]
    if 2 * max(seps) >= n:
        raise InputError(f"separations must be < N/2 = {n / 2:g} pixels, got {max(seps)}")
    frac = [_uncertain_fraction(arr, k, max(seps)) for k in seps]
    ue = _fit(seps, frac, +1, unit, "uncertainty exponent")
    ue["dimension"] = 2.0 - ue["value"]
    ue["dimension_ci"] = [2.0 - ue["ci"][1], 2.0 - ue["ci"][0]]
    return ue


MAX_OUTCOMES = 64
"""Most distinct outcomes :func:`outcome_measures` takes (each gets its own basin's measures)."""


def outcome_measures(labels, window=None) -> dict:
    """The measures of a grid of initial states labelled by k outcomes (attractors, escapes by side, ...).

    Each outcome's basin is measured against the others by :func:`basin_measures` (its area fraction, the
    box-counting dimensions of the basin and of its boundary, its uncertainty exponent); the uncertainty
    exponent of the whole labelling counts a pixel uncertain when its outcome differs from one ε away, whichever
    the two outcomes are (MGOY for several basins).

    Parameters
    ----------
    labels : array_like of int, shape (N, N), N >= 8
        One integer outcome per initial state, as :func:`basin_entropy` takes them.
    window : (y1min, y1max, y2min, y2max), optional
        Only to express fit ranges in window units.

    Returns
    -------
    dict
        ``outcomes`` (k), ``labels`` (the distinct values, increasing), ``basins``: one
        ``{label, fraction, dimension_set, dimension_boundary, uncertainty_exponent}`` per label (the flat form
        of :func:`summary`), ``uncertainty_exponent`` (of the labelling), ``grid``.
    """
    lab = _as_labels(labels)
    n = check.integer_at_least("grid", lab.shape[0], 8)
    values = np.unique(lab)
    if values.size > MAX_OUTCOMES:
        raise InputError(f"labels hold {values.size} distinct outcomes, more than {MAX_OUTCOMES}; a basin array "
                         "labels each initial state by its attractor or escape")
    unit = None
    if window is not None:
        win = _window(window)
        unit = (win[1] - win[0]) / (n - 1)
    rows = []
    for v in values:
        one = summary(basin_measures(lab == v, window))
        rows.append({"label": int(v), "fraction": one["safe_fraction"], "dimension_set": one["dimension_safe_set"],
                     "dimension_boundary": one["dimension_boundary"],
                     "uncertainty_exponent": one["uncertainty_exponent"]})
    ue = _uncertainty_exponent(lab, unit)
    flat = {k: ue[k] for k in ("value", "ci", "fit_range", "r2", "dimension", "dimension_ci")}
    return {"outcomes": int(values.size), "labels": [int(v) for v in values], "basins": rows,
            "uncertainty_exponent": flat, "grid": n}


def uncertainty_exponent_sampled(model: Model, window=DEFAULT_WINDOW, periods=DEFAULT_PERIODS,
                                 escape=None, eps=(1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2), points=4000, seed=0,
                                 step=None) -> dict:
    """MGOY uncertainty exponent from fresh integrations, below any grid's resolution.

    For each eps, ``points`` random initial states x in the window are
    integrated with x - eps e and x + eps e (e the unit vector along y1); x is
    uncertain if the three do not all share one fate. The fraction f(eps)
    ~ eps^alpha, and D = 2 - alpha is the basin-boundary dimension.

    Returns
    -------
    dict
        ``value`` (alpha), ``ci``, ``fit_range`` (eps), ``points``, ``r2``,
        ``dimension`` and ``dimension_ci``, ``sampled`` (points per eps).
    """
    model = as_model(model, declared=True)
    win = _window(window)
    points = check.integer_at_least("points", points, 10)
    radius = default_escape(model) if escape is None else check.positive("escape", escape)
    t_end = check.positive("periods", periods) * 2 * math.pi / model.Omega
    rng = np.random.default_rng(seed)
    fr = []
    for e in eps:
        e = check.positive("eps", e)
        x = rng.uniform(win[0], win[1], points)
        y = rng.uniform(win[2], win[3], points)
        xs = np.concatenate([x, x - e, x + e])
        ys = np.concatenate([y, y, y])
        esc = dde.solve(model, xs, ys, t_end, step=step, escape_radius=radius).escaped.reshape(3, points)
        fr.append(float(np.mean(~(esc.all(axis=0) | (~esc).all(axis=0)))))
    res = _fit(list(eps), fr, +1, None, "sampled uncertainty exponent")
    res["fit_range"] = {"eps": [float(min(eps)), float(max(eps))]}
    res["dimension"] = 2.0 - res["value"]
    res["dimension_ci"] = [2.0 - res["ci"][1], 2.0 - res["ci"][0]]
    res["sampled"] = points
    return res


def summary(measures: dict) -> dict:
    """The flat summary printed by ``qcar basin``: value and CI of each measure."""
    def one(m):
        return {"value": m["value"], "ci": m["ci"], "fit_range": m["fit_range"], "r2": m["r2"]}

    ue = one(measures["uncertainty_exponent"])
    ue["dimension"] = measures["uncertainty_exponent"]["dimension"]
    ue["dimension_ci"] = measures["uncertainty_exponent"]["dimension_ci"]
    return {"safe_fraction": measures["safe_fraction"],
            "dimension_safe_set": one(measures["dimension_safe_set"]),
            "dimension_boundary": one(measures["dimension_boundary"]),
            "uncertainty_exponent": ue}


# --------------------------------------------------------------------------------------------
# basin entropy (Daza, Wagemakers, Georgeot, Guéry-Odelin, Sanjuán, Sci. Rep. 6, 31416 (2016))

ENTROPY_BOX = 5
"""Default box side of the basin entropy, in pixels (Daza et al. use boxes of 5 × 5 trajectories)."""

OUTCOMES = ("safe", "escaped over y1 > 0", "escaped over y1 < 0")
"""The labels of :func:`escape_outcomes`: 0, 1, 2."""


def _as_labels(labels) -> np.ndarray:
    arr = np.asarray(labels)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise InputError(f"labels must be a square 2-D array, got shape {arr.shape}")
    if arr.dtype == bool:
        arr = arr.astype(np.int64)
    if not np.issubdtype(arr.dtype, np.integer):
        if not np.all(np.isfinite(arr)) or np.any(arr != np.rint(arr)):
            raise InputError("labels must be integers (one per outcome) or booleans")
        arr = arr.astype(np.int64)
    check.integer_at_least("grid", arr.shape[0], 2)
    return arr


def basin_entropy(labels, box_pixels=ENTROPY_BOX) -> dict:
    """Basin entropy S_b and boundary basin entropy S_bb of a labelled grid of initial states.

    The grid is cut into the floor(N/ε)² aligned boxes of ε × ε pixels from the corner (a partial edge strip
    is dropped, as for the box counts); in box i with outcome fractions p_ij the Gibbs entropy is
    S_i = −Σ_j p_ij log p_ij. S_b is the mean of S_i over all boxes, S_bb over the boxes that hold more than
    one outcome (the boundary boxes). With m outcomes S_i ≤ log m; a smooth boundary between two outcomes gives
    S_bb < log 2 in the limit of small boxes, so S_bb > log 2 is a sufficient condition for a fractal boundary
    (Daza et al.) — which needs at least three outcomes: with two (safe / escaped) S_bb ≤ log 2 always.

    Parameters
    ----------
    labels : array_like, shape (N, N)
        One integer outcome per initial state (a boolean safe basin is two outcomes).
    box_pixels : int
        ε, the box side in pixels (>= 2).

    Returns
    -------
    dict
        ``S_b``, ``S_bb`` (nan without a boundary box), ``box_pixels``, ``outcomes`` (distinct labels on the
        grid), ``boxes``, ``boundary_boxes``, ``log2_exceeded`` (S_bb > log 2: the sufficient test fires).
    """
    lab = _as_labels(labels)
    e = check.integer_at_least("box_pixels", box_pixels, 2)
    n = lab.shape[0]
    if 2 * e > n:
        raise InputError(f"box_pixels must be at most N/2 = {n // 2} (two boxes a side), got {e}")
    k = n // e
    values = np.unique(lab)
    blocks = lab[: k * e, : k * e].reshape(k, e, k, e).transpose(0, 2, 1, 3).reshape(k * k, e * e)
    counts = np.stack([(blocks == v).sum(axis=1) for v in values], axis=1).astype(float)
    p = counts / (e * e)
    with np.errstate(divide="ignore", invalid="ignore"):
        s_box = -np.sum(np.where(p > 0, p * np.log(p), 0.0), axis=1)
    boundary = np.count_nonzero(counts, axis=1) > 1
    s_bb = float(s_box[boundary].mean()) if boundary.any() else math.nan
    return {"S_b": float(s_box.mean()), "S_bb": s_bb, "box_pixels": e, "outcomes": int(values.size),
            "boxes": int(k * k), "boundary_boxes": int(boundary.sum()),
            "log2_exceeded": bool(boundary.any() and s_bb > math.log(2))}


def basin_entropy_scaling(labels, box_sizes=None, window=None) -> dict:
    """The resolution dependence of the basin entropy: S_b, S_bb at several box sizes, and S_b ∝ ε^α.

    The fraction of boxes on the boundary scales as ε^(2−D), D the boundary's box dimension, so
    S_b ≈ S_bb · ε^α with α = 2 − D the uncertainty exponent (Daza et al., Eq. (4)): 1 for a smooth boundary,
    below 1 for a fractal one, an estimate independent of the MGOY fractions of :func:`basin_measures`.

    Parameters
    ----------
    labels : array_like, shape (N, N)
    box_sizes : sequence of int, optional
        Box sides in pixels (default 3, 4, 5, 6, 8, 10, 12, 16, ... up to N/8; boxes of 2 × 2 are left out:
        their fractions are multiples of 1/4, which lifts S_bb of any boundary towards log 2).
    window : (y1min, y1max, y2min, y2max), optional
        Only to give the fit range in window units.

    Returns
    -------
    dict
        ``points``: [[ε, S_b, S_bb], ...]; ``exponent``: the log-log fit of S_b against ε
        ({value, ci, fit_range, points, r2}, as the other measures).
    """
    lab = _as_labels(labels)
    n = lab.shape[0]
    if box_sizes is None:
        box_sizes = [s for s in (3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64) if s <= max(3, n // 8)]
    rows = [basin_entropy(lab, s) for s in box_sizes]
    unit = None
    if window is not None:
        win = _window(window)
        unit = (win[1] - win[0]) / (n - 1)
    fit = _fit([r["box_pixels"] for r in rows], [r["S_b"] for r in rows], +1, unit, "basin entropy")
    return {"points": [[r["box_pixels"], r["S_b"], r["S_bb"]] for r in rows], "exponent": fit}


def entropy_summary(labels, box_pixels=ENTROPY_BOX, window=None) -> dict:
    """``{S_b, S_bb, box_pixels, outcomes, log2_exceeded, resolution}``: the entropy at ``box_pixels`` and its
    resolution dependence (:func:`basin_entropy_scaling`), as ``qcar basin --json`` prints it."""
    out = basin_entropy(labels, box_pixels)
    sc = basin_entropy_scaling(labels, window=window)
    ex = sc["exponent"]
    out["resolution"] = {"points": sc["points"], "exponent": ex["value"], "ci": ex["ci"], "r2": ex["r2"]}
    return out


def escape_outcomes(model: Model, grid=200, window=DEFAULT_WINDOW, periods=DEFAULT_PERIODS, escape=None, *,
                    step=None, history="initial", progress=False, max_memory=None, max_minutes=None):
    """The safe basin with the escapes told apart by side: ``OUTCOMES`` 0 safe, 1 over y1 > 0, 2 over y1 < 0.

    The softening spring has two hilltops (the saddles at y1 = ±√(−1/λ)); a trajectory that leaves does so
    over one of them, so the unsafe set is two basins and the basin entropy has three outcomes to count, which
    its log 2 test needs. Integrated as :func:`safe_basin` with a fixed step (default ``qcar.dde``'s), the side
    read from the sign of y1 when |y1| first exceeds the escape radius.

    Returns
    -------
    (labels, BasinResult)
        ``labels`` int8 (N, N) as ``BasinResult.safe``; the result's ``safe`` is ``labels == 0``.
    """
    req = basin_request(model, grid, window, periods, escape, history=history, settle=False)
    n, cells = req.grid, req.cells
    Y1, Y2 = np.meshgrid(cells.y1, cells.y2)
    start = time.perf_counter()
    sol = dde.solve(req.model, Y1.ravel(), Y2.ravel(), cells.t_end, step=step, escape_radius=cells.escape,
                    history=cells.history, progress=progress, max_memory=max_memory, max_minutes=max_minutes)
    labels = np.where(sol.escaped, np.where(sol.y1 > 0, 1, 2), 0).astype(np.int8).reshape(n, n)
    res = req.result(labels == 0, sol.escape_time.reshape(n, n), step=sol.step,
                     seconds=time.perf_counter() - start, trajectory_steps=int(sol.steps_taken.sum()))
    return labels, res
