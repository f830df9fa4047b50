"""Safe basins at matched fate accuracy: a coarse step everywhere, finer steps where a cell's fate is in doubt.

What a basin must get right is each cell's fate (safe or escaped), and a
cell's fate depends on the step only where the trajectory passes close to the
escape threshold: near the basin boundary, and on the trajectories that
linger near the chaotic saddle of a fractal basin before they escape. So
(:func:`refined_fates`):

1. every cell is integrated at the coarse step (``BASIN_COARSE_STEP``);
2. the cells in doubt are chosen from that coarse basin (:func:`uncertain_cells`):
   a 4-neighbour has the other fate (both sides of the boundary, widened by
   ``halo`` pixels), or the trajectory escaped only after ``LATE_PERIODS``
   forcing periods (a long transient near the chaotic saddle);
3. the cells in doubt are integrated again at the first refinement level's step,
   their fates replacing the coarse ones; the not yet refined 4-neighbours of
   every cell whose fate changed join them and are integrated too, round after
   round, until a round changes no fate (so the refined region follows a
   boundary the coarse step displaced by more than a pixel);
4. the levels' steps are ``fine_step`` times 4^k (k = K, ..., 1, 0), from the
   largest at most half the coarse step down to ``fine_step``
   (``BASIN_FINE_STEP``); each level integrates all the cells of the previous
   one again. The descent stops early once a level changed the fates of at
   most ``STEP_TOLERANCE`` of the grid's cells: the fates have stopped
   changing with the step (smooth basins stop two levels above ``fine_step``).
   A level is skipped when even changes falling at RK4's order (by 4^4 per
   level, as on a smooth boundary) could not bring it below that tolerance, so
   a fractal basin goes from the first level straight to ``fine_step``.

At every level a safe cell stops early once it has settled on a period-1
orbit (``settle``, ``BASIN_SETTLE_TOL``): its state at successive forcing
periods no longer changes. On a smooth basin that saves about two thirds of
the work; on every panel of Figs. 7-12 the refined basin has as many cells
with another fate than the reference with it as without.

Every refined cell ends at the last level reached, and its fate and escape time
are bitwise those of the fixed-step basin at that level's step: the
integrator's arithmetic for one trajectory does not depend on which other
trajectories share its call (``qcar.dde``), so the result is deterministic and
does not depend on the tiling. Only unrefined cells can differ from that basin,
and they are cells whose coarse fate no refined neighbour contradicted.

The rule for "close to the escape threshold" uses what the integrator returns
(fates and escape times). A safe trajectory that came close to escaping and
turned back, with all four neighbours sharing its fate, is not found: that
would need the largest |y1| each trajectory reached, which ``qcar.dde`` does
not record. benchmarks/results/bench_fate.md measures what the rule misses.

Defaults (measured in benchmarks/bench_fate.py, see docs/basins.md):
``BASIN_COARSE_STEP``, ``BASIN_FINE_STEP``, ``BASIN_SETTLE_TOL`` in ``qcar.conventions``;
``LATE_PERIODS``, ``HALO``, ``LEVEL_RATIO`` and ``STEP_TOLERANCE`` here.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from qcar import dde, limits
from qcar import validation as check
from qcar.conventions import BASIN_COARSE_STEP, BASIN_FINE_STEP, BASIN_SETTLE_TOL
from qcar.errors import InputError
from qcar.model import Model, as_model

__all__ = ["LATE_PERIODS", "HALO", "LEVEL_RATIO", "STEP_TOLERANCE", "ESTIMATED_FRACTION", "ESTIMATED_LEVELS",
           "PILOT_SIDE", "Refinement", "uncertain_cells", "refinement_steps", "refined_fates", "refine", "pilot",
           "Pilot", "CellGrid", "settle_pair"]

LATE_PERIODS = 2.0
"""A trajectory escaping after this many forcing periods 2 pi/Omega is in doubt.

In the smooth basins of Figs. 8-11 nearly every escaping trajectory leaves
within the first forcing period or two (fewer than 0.1 % of their cells escape
later); in the fractal basin of Fig. 12a the trajectories that linger near
the chaotic saddle and escape later are where the coarse step's remaining
errors are: refining them cut the cells that differ from the fine-step
basin from 0.14 % to 0.013 % at 200² (benchmarks/results/bench_fate.md).
"""

HALO = 0
"""Extra pixels around the boundary pixels refined in the first round (0: the boundary pixels only).

The rounds that follow grow the refined region wherever a fate changed, so a
wider first band is needed only for coarse errors not adjacent to the
boundary; the late-escape rule catches most of those more cheaply.
"""

LEVEL_RATIO = 4
"""Ratio of the steps of successive refinement levels (RK4's error in a fate's threshold falls 256-fold)."""

STEP_TOLERANCE = 1e-4
"""A level that changes the fates of at most this fraction of the grid's cells ends the descent.

Ten times below the 0.1 % of disagreeing cells that the default basin settings
are held to, so that stopping early costs at most a tenth of that budget.
"""

ESTIMATED_FRACTION = 0.2
"""Fraction of the cells assumed refined when a refined basin is costed before any work.

The largest fraction measured over Figs. 7-12 at 100² is 0.14 (Fig. 12a);
every round is costed again, with its true size, before it runs.
"""

ESTIMATED_LEVELS = 2
"""Refinement levels a sampled basin's estimate counts (:func:`refined_cost`): the descent ends at the first level
that changes at most ``STEP_TOLERANCE`` of the fates, and skips the levels that could not; the default basin at
32²-128² ended at its second level (steps 0.032, 0.008 of 0.15, 0.032, 0.008, 0.002).  A descent that goes on
costs each further round, with its true size, before it runs."""

TILE_TRAJECTORIES = 65_536
"""Trajectories per call of the integrator (bounds memory: a few MB per call)."""


@dataclass(frozen=True)
class Refinement:
    """The fates of a grid of initial states after refinement.

    Attributes
    ----------
    safe : ndarray of bool, shape (ny, nx)
        ``safe[i, j]`` is the fate of (y1[j], y2[i]): at ``fine_step`` where
        ``refined``, at ``coarse_step`` elsewhere.
    escape_time : ndarray, shape (ny, nx)
        Escape time (nan for safe cells), from the same step as ``safe``.
    coarse_safe : ndarray of bool, shape (ny, nx)
        The coarse-step fates of every cell.
    refined : ndarray of bool, shape (ny, nx)
        Cells integrated again, all of them at the last level (``fine_step``).
    steps : tuple of float
        The coarse step and the steps of the levels reached (each divides tau).
    rounds : tuple of (float, int, int)
        (step, cells integrated, fates changed) of each round.
    coarse_steps, fine_steps : int
        Trajectory-steps of the coarse pass and of all refinement rounds.
    seconds : float
        Wall time.
    """

    safe: np.ndarray
    escape_time: np.ndarray
    coarse_safe: np.ndarray
    refined: np.ndarray
    steps: tuple
    rounds: tuple
    coarse_steps: int
    fine_steps: int
    seconds: float

    @property
    def coarse_step(self) -> float:
        return self.steps[0]

    @property
    def fine_step(self) -> float:
        """The step of the last level reached (the coarse step if nothing was in doubt)."""
        return self.steps[-1]

    @property
    def refined_cells(self) -> int:
        return int(self.refined.sum())

    @property
    def changed_cells(self) -> int:
        """Cells whose fate differs from the coarse step's."""
        return int(np.count_nonzero(self.safe != self.coarse_safe))

    @property
    def trajectory_steps(self) -> int:
        return self.coarse_steps + self.fine_steps


def _dilate(mask: np.ndarray) -> np.ndarray:
    """The mask and its 4-neighbours."""
    out = mask.copy()
    out[1:] |= mask[:-1]
    out[:-1] |= mask[1:]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


def uncertain_cells(safe, escape_time=None, late_time=None, halo=HALO) -> np.ndarray:
    """Cells of a basin whose fate a finer step could change.

    Parameters
    ----------
    safe : array_like of bool, shape (ny, nx)
    escape_time : array_like, shape (ny, nx), optional
        Escape times (nan for safe cells); needed with ``late_time``.
    late_time : float, optional
        Escaped cells with escape time > ``late_time`` are in doubt.
    halo : int
        Pixels added around the boundary pixels (>= 0).

    Returns
    -------
    ndarray of bool
        A cell is in doubt if its closed 4-neighbourhood holds both fates (so
        both sides of the boundary; the same pixels as
        ``qcar.basins.boundary_pixels``), widened by ``halo``, or it escaped late.
    """
    safe = np.asarray(safe)
    if safe.ndim != 2 or safe.dtype != bool:
        raise InputError(f"safe must be a 2-D boolean array, got shape {safe.shape} and dtype {safe.dtype}")
    halo = check.integer_at_least("halo", halo, 0)
    doubt = _dilate(safe) & _dilate(~safe)
    for _ in range(halo):
        doubt = _dilate(doubt)
    if late_time is not None:
        if escape_time is None:
            raise InputError("late_time needs escape_time")
        tesc = np.asarray(escape_time, dtype=float)
        if tesc.shape != safe.shape:
            raise InputError(f"escape_time must have the shape of safe {safe.shape}, got {tesc.shape}")
        with np.errstate(invalid="ignore"):
            doubt |= ~safe & (tesc > late_time)
    return doubt


@dataclass(frozen=True)
class CellGrid:
    """A grid of initial states, the model and how each cell is run to its fate: one validated request.

    Built once by :meth:`build` (which validates every option); ``qcar.basins`` and :func:`refine` pass it
    whole, and :meth:`fates` integrates any subset of its cells with ``qcar.dde``.

    Attributes
    ----------
    model : Model or DeclaredModel
    y1, y2 : ndarray, 1-D
        Grid axes; cell k starts at (y1[k % nx], y2[k // nx]) (cell (i, j) of the 2-D arrays at (y1[j], y2[i])).
    t_end : float
        Run length (> 0).
    escape : float
        Escape radius on |y1| (> 0).
    history : None or callable
        As ``qcar.dde.solve``'s (None: the initial state held for t < 0).
    tile : int
        Trajectories per integrator call (the result does not depend on it).
    settle : (period, tol) or None
        ``qcar.dde.solve``'s ``settle`` (:func:`settle_pair`).
    max_memory, max_minutes : float or None
        The limits (GB, minutes) every cost estimate of the request is checked against.
    what : str
        How the request is named in a refusal.
    """

    model: object
    y1: np.ndarray
    y2: np.ndarray
    t_end: float
    escape: float
    history: object = None
    tile: int = TILE_TRAJECTORIES
    settle: tuple | None = None
    max_memory: float | None = None
    max_minutes: float | None = None
    what: str = "a basin"

    @classmethod
    def build(cls, model, y1, y2, t_end, escape, *, history=None, tile=TILE_TRAJECTORIES, settle=True,
              max_memory=None, max_minutes=None, what="a basin") -> "CellGrid":
        """Validate every option (one sentence for the first bad one) and return the request."""
        model = as_model(model, declared=True)
        y1 = check.finite_array("y1", np.atleast_1d(np.asarray(y1, dtype=float)))
        y2 = check.finite_array("y2", np.atleast_1d(np.asarray(y2, dtype=float)))
        if y1.ndim != 1 or y2.ndim != 1 or y1.size < 2 or y2.size < 2:
            raise InputError("y1 and y2 must be 1-D grid axes of at least 2 points each")
        if history is not None and not callable(history):
            raise InputError("history must be None or a callable h(t) -> (y1, y2)")
        return cls(model=model, y1=y1, y2=y2, t_end=check.positive("t_end", t_end),
                   escape=check.positive("escape", escape), history=history,
                   tile=check.integer_at_least("tile", tile, 1), settle=settle_pair(model, settle),
                   max_memory=max_memory, max_minutes=max_minutes, what=what)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.y2.size, self.y1.size)

    @property
    def cells(self) -> int:
        return self.y1.size * self.y2.size

    def cost(self, step: float, share: float = 1.0) -> tuple[float, float]:
        """(bytes of one tile, minutes of ``share`` of the grid's cells) at ``step`` (``qcar.limits.dde_cost``)."""
        h, m = dde.grid_step(self.model.tau, step)
        tile_bytes, _ = limits.dde_cost(min(self.tile, self.cells), self.t_end, h, m,
                                        dde.settle_samples(self.t_end, self.settle), self.history is not None)
        return tile_bytes, limits.dde_cost(math.ceil(share * self.cells), self.t_end, h, m)[1]

    def fates(self, cells, step: float, bar=None) -> tuple[np.ndarray, np.ndarray, int]:
        """Fates of the flat cell indices ``cells`` at ``step``: escaped, escape time, trajectory-steps."""
        nx = self.y1.size
        cells = np.asarray(cells)
        esc = np.empty(cells.size, dtype=bool)
        tesc = np.empty(cells.size)
        work = 0
        for s in range(0, cells.size, self.tile):
            k = cells[s:s + self.tile]
            sol = dde.solve(self.model, self.y1[k % nx], self.y2[k // nx], self.t_end, step=step,
                            escape_radius=self.escape, history=self.history, settle=self.settle,
                            max_memory=math.inf, max_minutes=math.inf, quiet=True)
            esc[s:s + k.size] = sol.escaped
            tesc[s:s + k.size] = sol.escape_time
            work += int(sol.steps_taken.sum())
            if bar is not None:
                bar.update(k.size)
        return esc, tesc, work


def settle_pair(model: Model, settle=True):
    """``qcar.dde.solve``'s ``settle`` for a basin cell: (forcing period, ``BASIN_SETTLE_TOL``), or None if not."""
    return (2.0 * math.pi / model.Omega, BASIN_SETTLE_TOL) if settle else None


def refinement_steps(tau, step=None, fine_step=None) -> tuple[float, ...]:
    """The coarse step and the refinement levels' steps, each reduced to divide tau.

    Levels: ``fine_step * LEVEL_RATIO**k`` for k = K, ..., 0, the first the
    largest at most half the coarse step (just ``fine_step`` if none is).
    Refuses a fine step not smaller than the coarse one.
    """
    hc = dde.grid_step(tau, BASIN_COARSE_STEP if step is None else step)[0]
    fine = BASIN_FINE_STEP if fine_step is None else check.positive("fine_step", fine_step)
    hf = dde.grid_step(tau, fine)[0]
    if not hf < hc:
        raise InputError(f"fine_step must be smaller than the coarse step {hc:.3g}, got {hf:.3g} "
                         "(after both are reduced to divide tau)")
    levels = [hf]
    while fine * LEVEL_RATIO ** len(levels) <= hc / 2 * (1 + 1e-9):
        levels.append(dde.grid_step(tau, fine * LEVEL_RATIO ** len(levels))[0])
    # distinct steps only (reducing to divide tau can merge two), largest first
    return (hc,) + tuple(sorted(set(levels), reverse=True))


def refined_fates(model: Model, y1, y2, t_end, escape, *, step=None, fine_step=None, halo=HALO,
                  late_periods=LATE_PERIODS, history=None, tile=TILE_TRAJECTORIES, settle=True, progress=False,
                  max_memory=None, max_minutes=None, what="a refined basin") -> Refinement:
    """Fates of the grid y1 x y2 at the coarse step, refined level by level where they are in doubt.

    Parameters
    ----------
    model : Model or DeclaredModel
    y1, y2 : array_like, 1-D
        Grid axes (nx and ny >= 2 points); cell (i, j) starts at (y1[j], y2[i]).
    t_end : float
        Run length (> 0).
    escape : float
        Escape radius on |y1| (> 0).
    step : float, optional
        Coarse step (default ``BASIN_COARSE_STEP``); reduced to divide tau.
    fine_step : float, optional
        The finest level's step (default ``BASIN_FINE_STEP``), smaller than the
        coarse step; the levels are :func:`refinement_steps`.
    halo : int
        Pixels added around the boundary in the first round (default ``HALO``).
    late_periods : float or None
        Escapes after this many forcing periods are in doubt (default
        ``LATE_PERIODS``); None turns the rule off.
    history : None or callable
        As ``qcar.dde.solve``'s (None: the initial state held for t < 0).
    tile : int
        Trajectories per integrator call; the result does not depend on it.
    settle : bool
        Stop a cell once it has settled on a period-1 orbit (``settle_pair``); False runs every safe cell to
        t_end, the plain definition of the basin.
    progress : bool
        tqdm bar on stderr.
    max_memory, max_minutes : float, optional
        Limits (GB, minutes) of the cost estimates checked before the coarse pass and before each round.
    what : str
        How the request is named in a refusal.

    Returns
    -------
    Refinement
    """
    grid = CellGrid.build(model, y1, y2, t_end, escape, history=history, tile=tile, settle=settle,
                          max_memory=max_memory, max_minutes=max_minutes, what=what)
    return refine(grid, step=step, fine_step=fine_step, halo=halo, late_periods=late_periods, progress=progress)


PILOT_SIDE = 16
"""Cells per axis of the sample a refined basin integrates at the coarse step to cost itself (:func:`pilot`)."""


@dataclass(frozen=True)
class Pilot:
    """What a sample of a basin's cells did at the coarse step (:func:`pilot`), the rest of its cost read from it.

    ``steps`` is the fraction of the trajectory-steps to the end its cells took (escaped and settled cells stop
    early); ``boundary`` the fraction of its cells on the sample's own boundary (both fates in a cell's
    4-neighbourhood), ``late`` the fraction that escaped late (:data:`LATE_PERIODS`); ``last`` the time its last
    cell stopped (t_end if one ran to the end or settled); ``call_seconds`` its wall time per integrator call
    (:meth:`calls`), what one call costs on the machine as it is (its few cells' own work is a small part of it),
    at least ``qcar.limits.KERNEL_CALL_SECONDS``."""

    side: int
    steps: float
    boundary: float
    late: float
    last: float
    call_seconds: float = 0.0

    @staticmethod
    def calls(run_time: float, period: float) -> float:
        """Parallel calls of the integrator for cells that run ``run_time``: its start, and one call a forcing
        ``period`` (each settling check ends one), with the last."""
        return 2.0 + run_time / period

    def doubt(self, n: int) -> float:
        """Cells in doubt of an n-per-side grid: a boundary's pixels grow as its side, late escapes as its area."""
        return min(float(n) * n, self.boundary * self.side * n + self.late * float(n) * n)


def pilot(grid: CellGrid, step: float, late=None) -> Pilot:
    """Integrate a ``PILOT_SIDE``² sample of ``grid``'s cells (every k-th row and column) at the coarse ``step``."""
    ny, nx = grid.shape
    side = min(PILOT_SIDE, nx, ny)
    rows = np.unique(np.linspace(0, ny - 1, side).round().astype(int))
    cols = np.unique(np.linspace(0, nx - 1, side).round().astype(int))
    cells = (rows[:, None] * nx + cols[None, :]).ravel()
    start = time.perf_counter()
    esc, tesc, work = grid.fates(cells, step)
    seconds = time.perf_counter() - start
    h = dde.grid_step(grid.model.tau, step)[0]
    safe = ~esc.reshape(rows.size, cols.size)
    edge = uncertain_cells(safe, halo=0)
    late_cells = esc & (tesc > late) if late is not None else np.zeros_like(esc)
    last = grid.t_end if safe.any() else float(np.max(tesc))
    calls = Pilot.calls(last, 2.0 * math.pi / grid.model.Omega)
    return Pilot(side=int(min(rows.size, cols.size)), steps=work / (cells.size * (grid.t_end / h + 1)),
                 boundary=float(np.mean(edge)), late=float(np.mean(late_cells)), last=last,
                 call_seconds=max(limits.KERNEL_CALL_SECONDS, seconds / calls))


def refined_cost(grid: CellGrid, steps, sample: Pilot | None = None) -> tuple[float, float]:
    """(bytes, minutes) of :func:`refine` over ``grid`` at ``steps`` (:func:`refinement_steps`: the coarse step,
    then the levels), with one tile at the finest step and 15 bytes a cell of results.

    Without a ``sample`` (a report's parts, costed before any of them runs) an upper estimate: every cell to the
    end at the coarse step and ``ESTIMATED_FRACTION`` of them at each level.  With one (:func:`pilot`) the
    estimate of the run: every cell at the coarse step and the cells in doubt (``Pilot.doubt``: the sample's
    boundary scaled with the side, its late escapes with the area) at the first ``ESTIMATED_LEVELS`` levels, each
    for the sample's fraction of the steps, a cell's bookkeeping (``qcar.limits.BASIN_CELL_SECONDS``), and each
    integrator call (:meth:`Pilot.calls`, for the coarse pass and each level) at what a call of the sample cost:
    on the shared machine a call waits for a core whenever another user's job holds one, 0.05 ms a call free and
    3.6-10 ms busy, which only a run can tell (``qcar.limits.KERNEL_CALL_SECONDS``).
    """
    hc, levels = steps[0], steps[1:]
    tile_bytes = grid.cost(levels[-1])[0]
    nbytes = 15.0 * grid.cells + tile_bytes
    if sample is None:
        return nbytes, grid.cost(hc)[1] + ESTIMATED_FRACTION * sum(grid.cost(h)[1] for h in levels)
    n = math.sqrt(grid.cells)
    doubt = sample.doubt(n) / grid.cells
    period = 2.0 * math.pi / grid.model.Omega
    descent = levels[:ESTIMATED_LEVELS]
    calls = Pilot.calls(sample.last, period) + (len(descent) * Pilot.calls(grid.t_end, period) if doubt > 0 else 0)
    minutes = (sample.steps * (grid.cost(hc)[1] + sum(grid.cost(h, share=doubt)[1] for h in descent))
               + (calls * max(sample.call_seconds, limits.KERNEL_CALL_SECONDS)
                  + grid.cells * limits.BASIN_CELL_SECONDS) / 60.0)
    return nbytes, minutes


def refine(grid: CellGrid, *, step=None, fine_step=None, halo=HALO, late_periods=LATE_PERIODS,
           progress=False) -> Refinement:
    """:func:`refined_fates` of a validated :class:`CellGrid` (the steps and the doubt rule as there)."""
    model = grid.model
    halo = check.integer_at_least("halo", halo, 0)
    steps = refinement_steps(model.tau, step, fine_step)
    hc, levels = steps[0], steps[1:]
    late = None
    if late_periods is not None:
        late = check.positive("late_periods", late_periods) * 2.0 * math.pi / model.Omega
    ny, nx = grid.shape
    n = grid.cells
    level_min = [grid.cost(h)[1] for h in levels]
    what = grid.what
    phrase = (f"{what} ({nx} x {ny} cells to t = {grid.t_end:g} at step {hc:.3g}, the cells in doubt down to "
              f"{levels[-1]:.3g})")
    # the upper estimate's memory, and the sample's own time, before the sample runs; then the run's estimate,
    # read from the sample, before any other cell
    nbytes, _ = refined_cost(grid, steps)
    side = min(PILOT_SIDE, nx, ny)
    limits.check(f"{phrase}: its sample of {side} x {side} cells", nbytes=nbytes,
                 minutes=grid.cost(hc, share=side * side / n)[1] + 2 * limits.KERNEL_CALL_SECONDS / 60.0,
                 max_memory=grid.max_memory, max_time=grid.max_minutes, quiet=True)
    nbytes, minutes = refined_cost(grid, steps, pilot(grid, hc, late))
    limits.check(phrase, nbytes=nbytes, minutes=minutes, max_memory=grid.max_memory, max_time=grid.max_minutes)
    bar = None
    if progress:
        from qcar.progress import progress_bar

        bar = progress_bar(total=n, unit="traj", desc="safe basin", leave=False)
    start = time.perf_counter()
    try:
        esc, tesc, coarse_work = grid.fates(np.arange(n), hc, bar)
        safe = ~esc.reshape(ny, nx)
        tesc = tesc.reshape(ny, nx)
        coarse_safe = safe.copy()
        level = np.zeros((ny, nx), dtype=np.int8)  # 0: coarse; k: the k-th refinement level
        doubt = uncertain_cells(safe, tesc, late, halo)
        rounds, fine_work, reached = [], 0, [hc]
        tolerance = STEP_TOLERANCE * n
        k = 1  # the level being integrated, 1-based (level[] == 0: coarse)
        while k <= len(levels) and doubt.any():
            h = levels[k - 1]
            reached.append(h)
            todo, changed_here = doubt, 0
            while True:
                cells = np.flatnonzero(todo)
                if cells.size == 0:
                    break
                limits.check(f"{what}: refining {cells.size} cells at step {h:.3g}",
                             minutes=cells.size / n * level_min[k - 1], max_memory=grid.max_memory,
                             max_time=grid.max_minutes, quiet=True)
                if bar is not None:
                    bar.total += cells.size
                    bar.set_description(f"refining at step {h:.3g}")
                    bar.refresh()
                esc_f, tesc_f, work = grid.fates(cells, h, bar)
                fine_work += work
                changed = np.zeros((ny, nx), dtype=bool)
                changed.flat[cells] = safe.flat[cells] == esc_f
                safe.flat[cells] = ~esc_f
                tesc.flat[cells] = tesc_f
                level.flat[cells] = k
                rounds.append((h, int(cells.size), int(changed.sum())))
                changed_here += int(changed.sum())
                # a fate changed: its neighbours not yet at this level may be on the displaced boundary too
                # (a new boundary pixel can only appear next to a changed cell, so this follows the boundary)
                todo = _dilate(changed) & (level < k)
            doubt = level == k
            if changed_here <= tolerance:
                break  # the fates have stopped changing with the step
            # skip the levels that could not end the descent even if the changes fell at RK4's order (a fourth
            # power of the step ratio per level, as on a smooth boundary): only a slower descent is left
            done, k = k, k + 1
            while k < len(levels) and changed_here / float(LEVEL_RATIO) ** (4 * (k - done)) > tolerance:
                k += 1
    finally:
        if bar is not None:
            bar.close()
    return Refinement(safe=safe, escape_time=tesc, coarse_safe=coarse_safe, refined=level > 0, steps=tuple(reached),
                      rounds=tuple(rounds), coarse_steps=coarse_work, fine_steps=fine_work,
                      seconds=time.perf_counter() - start)
