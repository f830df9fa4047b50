"""Resource limits: every request is costed before any work, and refused with one sentence above a limit.

A request is costed in memory (bytes it would allocate) and in work
(trajectory-steps of the integrator, or points of a grid), converted to an
estimated run time on this kind of machine.  Above ``WARN_MINUTES`` a note
says how long it will take; above the limit it is refused, naming the option
that caused it and the one that raises the limit:

* memory: ``--max-memory GB`` (default ``MAX_MEMORY_GB``, or ``$QCAR_MAX_MEMORY_GB``);
* time: ``--max-minutes M`` (default ``MAX_MINUTES``, or ``$QCAR_MAX_MINUTES``).

The threads a solver may use live here too: :func:`one_blas_thread` runs a block with one BLAS thread
(the dense eigen- and linear solves of qcar are small, and a threaded LAPACK on a shared 2-core machine
is several times slower than one thread).

Each cost model counts the work from the inputs (trajectory-steps, continuation points, argument-principle
samples, the sides of dense matrices) and prices it at a per-unit cost measured on the 2-core machine with
its cores free, taken 1-2 times (the integrator's measured ≈ 2.3 ns per trajectory-step on 2 threads, see
benchmarks/results/bench_kernel.md, is ``NS_PER_STEP`` = 3.5); each constant says where it was measured.
The one count that only a run can tell, how many steps a basin's cells take before they escape or settle,
is read from a sample of its cells (``qcar.refine.pilot``).  benchmarks/bench_costing.py holds every estimate
to a factor of 3 of its measured run.

Every command's estimate is made of the rules here (docs/guide.md, "Costing", is the user's table of them;
benchmarks/bench_costing.py compares them with measured runs):

* the DDE integrator (simulate, basin, sweep basin, the report's basin and ride): :func:`dde_cost`, a refined
  basin's coarse pass and levels, from a sample of its cells, by ``qcar.refine.refined_cost``;
* the Lyapunov exponent (lyapunov, lyapunov-map, sweep lyapunov): :func:`lyapunov_cost`;
* stability chart: :func:`chart_cost` (``qcar.stability.charts.chart_estimate`` counts its samples), from
  :func:`root_count_minutes` and :func:`spectral_check_seconds`; Hopf labels: :func:`root_count_minutes`;
  the delay margin's figure: :func:`margin_figure_minutes`;
* continuation responses: :func:`response_cost` (:func:`continuation_cost`, :func:`floquet_cost`); the exact
  critical force: :func:`critical_force_cost`; a single orbit's Floquet multipliers: :func:`floquet_cost`;
* grids of points (sweeps, charts, curves, basins): :func:`grid_points`; a local sweep's workers:
  ``WORKER_PROCESS_BYTES``;
* the vehicle report and a declared model's: their parts by the rules above, summed by :func:`total`
  (``qcar.studies.vehicle.costs``, ``qcar.studies.declared.costs``);
* the reproduction: :func:`reproduce_cost`, a table of its artefacts.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import math
import os
import sys
from functools import lru_cache

from qcar.errors import InputError

MAX_MEMORY_GB = 8.0
"""Largest estimated allocation of one request, GB (the machines qcar targets have 24 GB)."""

MAX_MINUTES = 120.0
"""Longest estimated run time of one request, minutes."""

WARN_MINUTES = 2.0
"""Above this estimate a note on stderr says how long the request will take."""

NS_PER_STEP = 3.5
"""Cost of one RK4 trajectory-step of the DDE integrator, ns (all threads together): measured 2.3 ns on the idle
2-core machine (benchmarks/results/bench_kernel.md; the 128² default basin's 14 million steps took 0.035 s in all),
taken 1.5 times."""

MAX_GRID_POINTS = 10_000_000
"""Most points of a two-parameter sweep or a stability chart grid."""


_OVERRIDE: dict = {}


def configure(max_memory: float | None = None, max_minutes_: float | None = None) -> None:
    """Set the limits of this process (the command line's ``--max-memory``, ``--max-minutes``)."""
    for key, val in (("memory", max_memory), ("minutes", max_minutes_)):
        if val is not None:
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"--max-{key} must be a positive number, got {val:g}")
            _OVERRIDE[key] = float(val)


@contextlib.contextmanager
def configured(max_memory: float | None = None, max_minutes_: float | None = None):
    """The limits of :func:`configure` for the duration of a ``with`` block (one command run in process)."""
    saved = dict(_OVERRIDE)
    try:
        configure(max_memory, max_minutes_)
        yield
    finally:
        _OVERRIDE.clear()
        _OVERRIDE.update(saved)


def _env_float(name: str, default: float) -> float:
    try:
        v = float(os.environ.get(name, default))
        return v if math.isfinite(v) and v > 0 else default
    except ValueError:
        return default


def max_memory_gb() -> float:
    """The memory limit in force, GB."""
    return _OVERRIDE.get("memory", _env_float("QCAR_MAX_MEMORY_GB", MAX_MEMORY_GB))


def max_minutes() -> float:
    """The time limit in force, minutes."""
    return _OVERRIDE.get("minutes", _env_float("QCAR_MAX_MINUTES", MAX_MINUTES))


def _size(nbytes: float) -> str:
    for unit, k in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if nbytes >= k:
            return f"{nbytes / k:.3g} {unit}"
    return f"{nbytes / 1e3:.3g} kB"


def _duration(minutes: float) -> str:
    if minutes >= 60 * 24 * 365:
        return f"{minutes / (60 * 24 * 365):.3g} years"
    if minutes >= 60 * 24:
        return f"{minutes / (60 * 24):.3g} days"
    if minutes >= 60:
        return f"{minutes / 60:.3g} hours"
    if minutes >= 1:
        return f"{minutes:.3g} minutes"
    return f"{60 * minutes:.3g} s"


def _float(x) -> float:
    """``x`` as a float, an integer beyond a double's range as infinity (a grid of 10^308 points)."""
    try:
        return float(x)
    except OverflowError:
        return math.inf


def check(what: str, *, nbytes: float = 0.0, minutes: float = 0.0, max_memory: float | None = None,
          max_time: float | None = None, quiet: bool = False) -> None:
    """Refuse ``what`` (a phrase naming the request, e.g. "--grid 30000") if it exceeds a limit.

    Parameters
    ----------
    nbytes, minutes : float
        The request's estimated memory and run time.
    max_memory, max_time : float, optional
        Limits in GB and minutes (default: ``max_memory_gb()``, ``max_minutes()``).
    quiet : bool
        No note for a long but allowed request.
    """
    mem_limit = max_memory_gb() if max_memory is None else max_memory
    time_limit = max_minutes() if max_time is None else max_time
    nbytes, minutes = _float(nbytes), _float(minutes)
    if not (math.isfinite(nbytes) and math.isfinite(minutes)):
        raise InputError(f"{what} asks for an unbounded amount of work or memory")
    if nbytes > mem_limit * 1e9:
        raise InputError(f"{what} needs about {_size(nbytes)} of memory, more than the limit of {mem_limit:g} GB; "
                         "ask for less, or raise the limit with --max-memory GB")
    if minutes > time_limit:
        raise InputError(f"{what} would take about {_duration(minutes)}, more than the limit of {time_limit:g} "
                         "minutes; ask for less, or raise the limit with --max-minutes M")
    if minutes > WARN_MINUTES and not quiet:
        print(f"qcar: {what} will take about {_duration(minutes)}", file=sys.stderr)


def dde_cost(n: int, t_end: float, h: float, m: int, samples: int = 0, history_given: bool = False):
    """(bytes, minutes) of integrating ``n`` trajectories to ``t_end`` at step ``h`` with ``m`` steps per delay."""
    steps = t_end / h + 1
    ring_slots = m + 2
    group = min(n, max(2048, (64 << 20) // (8 * (4 * ring_slots + 5))))
    nbytes = (8.0 * n * 7                       # outputs: state, escape flag and time, steps taken
              + 16.0 * n * (samples + 1)        # dense output (and the final state)
              + 8.0 * group * (4 * ring_slots + 5)
              + (16.0 * n * (2 * m + 1) if history_given else 0.0))
    groups = math.ceil(n / group) if n > 0 else 0
    minutes = steps * (n * NS_PER_STEP + groups * GROUP_STEP_NS) * 1e-9 / 60.0
    return nbytes, minutes


GROUP_STEP_NS = 120.0
"""Cost of one RK4 step of a group of trajectories beyond its trajectories' own (``NS_PER_STEP`` each), ns: what
one trajectory alone costs (measured 128 ns of CPU a step for ``qcar simulate``'s one trajectory under load, where
256 trajectories cost 12 ns each; 70 ns on the idle machine, benchmarks/results/bench_costing.md)."""

KERNEL_CALL_SECONDS = 0.0001
"""Overhead of one parallel call of the compiled integrator, s: about 0.05 ms a call on the idle 2-core machine
(the 64² default basin's 76 calls and 4 million steps in 0.012 s), 3.6-10 ms when the other users' jobs hold both
cores (its threads wait for one).  A basin's integration ends a call at every forcing period to check which cells
have settled, so on the busy machine the calls are most of a small basin's time (one took 0.16 s and 1.1 s within
a minute).  A refined basin's estimate (``qcar.refine.refined_cost``) prices its calls at what the calls of its
sample of cells cost (the machine as it is), at least this."""

BASIN_CELL_SECONDS = 5e-7
"""Cost of a basin's cell beyond its integration, s: its start, fate and escape time through the tiles, the
refinement's masks and the basin's measures (measured 0.5-0.8 µs a cell on the idle machine where every cell escapes
in the first period: 2 ms at 64², 10 ms at 128²).  Counted by a refined basin's estimate."""

LYAPUNOV_NS_PER_STEP = 100.0
"""Conservative cost of one trajectory-and-tangent RK4 step of the Lyapunov integrator, ns (measured 42 with shared
coefficients, 70 with one set per lane, on one thread of the 2-CPU machine; benchmarks/bench_lyapunov.py)."""


def lyapunov_cost(n: int, t_end: float, h: float, m: int, blocks: int):
    """(bytes, minutes) of the largest Lyapunov exponent of ``n`` trajectories to ``t_end`` at step ``h`` with ``m``
    steps per delay (``qcar.lyapunov.largest_lyapunov``): each lane's ring of states and tangents and its block
    means, and ``LYAPUNOV_NS_PER_STEP`` a lane and step."""
    nbytes = 8.0 * n * (8 * (m + 2) + 30 + blocks)
    return nbytes, n * (t_end / h + 1) * LYAPUNOV_NS_PER_STEP * 1e-9 / 60.0


CONTINUATION_POINTS_PER_DENSITY = 3.0
"""Points of a response per unit of ``--density``, all its branches together: a branch that crosses the range
once takes about ``density`` points per unit of its weighted arclength (the range, and the amplitude met in units of
the largest), so one across the range up to a resonance peak and down again takes up to 3 × density.  Calibrated
against the responses measured on the 2-core machine (benchmarks/results/bench_costing.md and the two wider ranges
of its notes): 1.6, 2.2, 3.6, 4.6, 4.4 and 5.9 points per unit of density, so the estimate is within a factor of 2
of the count (over on a narrow range off resonance, under where seeds or a pitchfork add branches)."""

CONTINUATION_SECONDS_PER_POINT = 0.0013
"""Cost of one continuation point without its Floquet multipliers (predictor, Newton corrector, node refinement), s:
measured 1.2-1.5 ms a point on the idle 2-core machine across the delays 0.4-20 (bench_costing.md's responses); the
multipliers are costed on top (:func:`floquet_cost`).  At 1.5 ms, with the 5 ms of ``SIMULATED_SEED_SECONDS``, the
narrow range at τ = 0.4 (1.6 points per unit of density where 3 are counted) was estimated at 3.02 × its time."""

CONTINUATION_SECONDS_PER_SEED = 0.0005
"""Cost of trying one multiple-scales seed value, s: measured 0.3 ms a value where it finds no new branch (75 values
added 0.02 s on the idle machine; a branch it finds is in the points of ``CONTINUATION_POINTS_PER_DENSITY``)."""

SIMULATED_SEED_SECONDS = 0.002
"""Cost of the Newton solves from one simulated seed value's three end states, s, on top of its three DDE runs
(:func:`dde_cost`, 6 ms at Ω = 0.8): one simulated value measured 5.5 ms in all at τ = 0.4 and 30 ms at τ = 20 on the
idle machine."""

RESPONSE_SECONDS = 0.01
"""Fixed cost of a response: the orbit from rest at one end and its start-up, s (measured about 10 ms)."""


def continuation_cost(density: int, seeds: int, simulate: int, Omega_lo: float, multiple: int = 1) -> float:
    """Estimated minutes of a frequency or force response (``qcar.orbits.responses``) without its Floquet multipliers.

    ``CONTINUATION_POINTS_PER_DENSITY`` × ``density`` points at ``CONTINUATION_SECONDS_PER_POINT`` each, the seed
    values, and each simulated value's three DDE runs of 300 forcing periods at step 0.05 at the lowest Ω
    (``qcar.orbits.responses._simulated_seeds``) with their Newton solves.
    """
    points = CONTINUATION_POINTS_PER_DENSITY * density
    t_end = 300.0 * 2.0 * math.pi / Omega_lo * multiple
    _, sim_minutes = dde_cost(3, t_end, 0.05, 1)
    return (RESPONSE_SECONDS + points * CONTINUATION_SECONDS_PER_POINT + seeds * CONTINUATION_SECONDS_PER_SEED) / 60.0 \
        + simulate * (sim_minutes + SIMULATED_SEED_SECONDS / 60.0)


MAX_DOUBLINGS = 5
"""Deepest period-doubling cascade followed (period 32 of the resonance's own: its orbits have 32 × the nodes)."""


def doubling_factor(levels: int) -> float:
    """How many times a response's cost its period-doubling cascades add, ``levels`` deep: each level doubles the
    orbit's nodes, so its points and their Floquet multipliers cost about six times the previous level's
    (measured on the Section 4 force response at Ω = 0.8, density 15: 1.9 s bare, 2.4× with two levels, 17×
    with three; this estimate gives 1.25×, 2.75×, 11.75×)."""
    return 1.0 + sum(0.25 * 6.0 ** (k - 1) for k in range(1, levels + 1))


CRITICAL_FORCE_POINTS = 250
"""Continuation points of a typical exact critical force at --density 30: a fold search across its Ω window and a
fold curve to the cusp (``CONTINUATION_SECONDS_PER_POINT_BARE`` each)."""

CONTINUATION_SECONDS_PER_POINT_BARE = 0.004
"""Cost of one continuation point without Floquet multipliers (the critical force's searches), s: the paper's
primary and superharmonic critical forces took 0.56-0.57 s on the idle machine (2.3 ms a point of
``CRITICAL_FORCE_POINTS``) and 2.4-2.5 s under a load of 3."""


def critical_force_cost(density: int) -> float:
    """Minutes of an exact critical force (``qcar.orbits.responses.critical_force``, no Floquet multipliers): its
    points, scaled from ``CRITICAL_FORCE_POINTS`` at density 30."""
    return CRITICAL_FORCE_POINTS * density / 30.0 * CONTINUATION_SECONDS_PER_POINT_BARE / 60.0


WORKER_PROCESS_BYTES = 0.2e9
"""Memory of one worker process of a local sweep before its first point: Python, numpy, numba and qcar with a
compiled integrator (measured 163 MB of resident memory)."""

MAX_CURVE_POINTS = 1_000_000
"""Most samples of the D-subdivision curves of one chart (a fine frequency step over a long delay)."""

ROOT_COUNT_NS = 35.0
"""Cost of one sample of the argument principle (one gain pair at one frequency: p(is) and its angle), ns
(measured on the 2-core machine: 46-117 ns in a chart's grid over τ = 0.4-100 on a busy day, 23 ns beside the Hopf
curves; at 50 ns the idle machine's Hopf labels at τ = 20 were estimated at 3.2 × their time)."""


def spectral_roots_seconds(tau: float) -> float:
    """Cost of one spectral rightmost-roots computation, s: its Chebyshev nodes double with the delay (48 at τ = 10,
    384 from τ ≈ 200 on) and each doubling costs about 4 times the last; measured on the idle 2-core machine (``qcar
    stability margin``'s gains 0.3, 0.8, ``rightmost_roots(count=2)``, one BLAS thread) 3.7 ms up to τ = 25, 14-15 ms
    at 50-75, 56 ms at 100-150 and 0.24-0.29 s from 175 on: 4 × 4^k ms with k = ⌈log2(τ/40)⌉ doublings, at most
    3 (1.0-1.2 × those times; the former 0.008 + 1e-6 τ^2.5 s, fitted on a busy day, was 2-5 × them at
    τ = 100-150)."""
    doublings = 0 if tau <= 40.0 else min(3, math.ceil(math.log2(tau / 40.0)))
    return 0.004 * 4.0**doublings


HOPF_COUNT_NS = 15.0
"""Cost of one sample of the argument principle beside the Hopf curves (``qcar.hopf.hopf_points``' labels: two
counts at each point of the curves), ns: the Hopf labels at τ = 0.4, 5 and 20 took 0.02, 0.01 and 0.16 s under a
load of 2.3, 2.5-3.2 × their estimate at ``ROOT_COUNT_NS``: 11 ns a sample (the old 23 ns, on a busy day)."""


def root_count_minutes(pairs: float, samples: float, ns: float = ROOT_COUNT_NS) -> float:
    """Minutes of argument-principle counts at ``pairs`` gain pairs of ``samples`` frequency samples each, ``ns``
    each sample (a chart's grid ``ROOT_COUNT_NS``, the Hopf labels ``HOPF_COUNT_NS``)."""
    return pairs * samples * ns * 1e-9 / 60.0


FLOPS_PER_SECOND = 1e10
"""Rate of one BLAS thread on qcar's dense solves (LU and eigenvalues), floating-point operations/s, with
``EIGENVALUE_FLOPS`` the eigenvalues' count: fitted to the measured Floquet multipliers of 20 orbits of the paper's
model (τ = 0.4-80, Ω = 0.3-1.5, 6-21 pieces over the period and 1-115 over the delay) on the idle 2-core machine,
the fit is 2e10 and 1.3 (every orbit within 0.55-1.3 of it); half the fitted rate keeps the estimate an upper one
(1.1-2.6 × the measured time).  Its memory is tested: tests/qcar/commands/test_costing.py."""

EIGENVALUE_FLOPS = 1.5
"""Operations of the monodromy matrix's eigenvalues per n³ (n its side): fitted 1.3 (``FLOPS_PER_SECOND``), far below
a general dense matrix's 10 n³, because most of its rows only shift the history (LAPACK deflates them early)."""

FLOQUET_SECONDS = 0.00045
"""Fixed cost of one orbit's Floquet multipliers (building the collocation matrix), s: fitted 0.44 ms."""

FLOQUET_HARMONIC = 5
"""The harmonic whose half period bounds a piece of the Floquet mesh when the orbit is not yet known: the highest
above 1e-3 of the largest (``qcar.orbits.floquet._default_length``) was the 4th-6th along the benchmark's responses
(pieces of 0.5-1.0 at Ω = 0.8-1.2)."""


def floquet_cost(period: float, tau: float, omega: float, degree: int = 10, piece: float | None = None):
    """(bytes, minutes) of the Floquet multipliers of one orbit (``qcar.orbits.floquet.monodromy_matrix``).

    [0, T] and [−τ, 0] are cut into pieces of length h (at most 1, at most half a period of the
    ``FLOQUET_HARMONIC``-th harmonic of the orbit's frequency ω: ``piece`` if known), each with ``degree``
    collocation points, and the dense collocation matrix (2Ld × 2(L + L_h)d), its LU and the eigenvalues of the
    2L_h d square monodromy matrix are the cost (``FLOPS_PER_SECOND``, ``EIGENVALUE_FLOPS``, ``FLOQUET_SECONDS``).
    """
    h = min(1.0, math.pi / (FLOQUET_HARMONIC * omega)) if piece is None else piece
    L = max(1.0, math.ceil(period / h))
    Lh = math.ceil(tau / h - 1e-12) if tau > 0 else 0
    rows, cols, nh = 2.0 * L * degree, 2.0 * ((L + Lh) * degree + 1), 2.0 * max(Lh * degree, 1)
    nbytes = 8.0 * (rows * cols + 3 * nh * nh + rows * nh)
    flops = (2.0 / 3.0) * rows**3 + 2.0 * rows**2 * nh + EIGENVALUE_FLOPS * nh**3
    return nbytes, (FLOQUET_SECONDS + flops / FLOPS_PER_SECOND) / 60.0


RESPONSE_FREQUENCIES = 9
"""Frequencies at which a frequency response's Floquet cost is sampled (evenly spaced across its range)."""


def response_cost(density: int, seeds: int, simulate: int, Omega_lo: float, tau: float, multiple: int = 1,
                  Omega_hi: float | None = None):
    """(bytes, minutes) of a frequency or force response with every orbit's Floquet multipliers: the continuation
    (:func:`continuation_cost`) and, at each of its points, the multipliers of an orbit at the delay τ
    (:func:`floquet_cost`).  A force response's points share one Ω; a frequency response's (``Omega_hi`` given)
    are spread across [Ω_lo, Ω_hi], so a point costs the mean of ``RESPONSE_FREQUENCIES`` frequencies evenly spaced
    across it (a range from 0.2 to 4 would cost 3 × its measured time at the lowest Ω's period alone).  Its memory
    is the longest period's (the lowest Ω)."""
    fl_bytes, fl_minutes = floquet_cost(multiple * 2.0 * math.pi / Omega_lo, tau, Omega_lo / multiple)
    if Omega_hi is not None and Omega_hi > Omega_lo:
        span = Omega_hi - Omega_lo
        omegas = [Omega_lo + span * k / (RESPONSE_FREQUENCIES - 1) for k in range(RESPONSE_FREQUENCIES)]
        fl_minutes = sum(floquet_cost(multiple * 2.0 * math.pi / om, tau, om / multiple)[1]
                         for om in omegas) / RESPONSE_FREQUENCIES
    return fl_bytes, continuation_cost(density, seeds, simulate, Omega_lo, multiple) \
        + CONTINUATION_POINTS_PER_DENSITY * density * fl_minutes


BIFSET_CURVES_PER_LEVEL = 3
BIFSET_SECONDS_PER_POINT = 0.08
BIFSET_BYTES = 0.3e9
"""A bifurcation set (``qcar.orbits.bifset``): curves started per starting response (the paper's primary set: 7
curves from 2), seconds per curve point (the extended system's dense Newton matrix, up to 6 x 255 unknowns, and the
Floquet confirmation; 340 points in 24 s, benchmarks/results/bench_bifset.md) and the memory of a few such matrices
and their factorisations."""


def bifurcation_set_cost(levels: int, points: int, density: int, seeds: int, simulate: int, Omega_lo: float,
                         tau: float, multiple: int = 1, Omega_hi: float | None = None):
    """(bytes, minutes) of a bifurcation set: ``levels`` starting responses (:func:`response_cost` over
    [Omega_lo, Omega_hi]), then about ``BIFSET_CURVES_PER_LEVEL`` curves per response, each of some 3 x ``points``
    points (both ways across the box)."""
    rb, rm = response_cost(density, seeds, simulate, Omega_lo, tau, multiple, Omega_hi)
    curve_minutes = levels * BIFSET_CURVES_PER_LEVEL * 3.0 * points * BIFSET_SECONDS_PER_POINT / 60.0
    return max(rb, BIFSET_BYTES), levels * rm + curve_minutes


def spectral_check_seconds(tau: float) -> float:
    """Cost of one spectral check of a chart's label (``qcar.stability.roots.unstable_roots_spectral``: rightmost
    roots asked for more until one is stable), s: measured over the default box's checks, 0.010 s at τ = 0.4,
    0.017 s at 5, 0.052 s at 20 and 0.21 s at 50 on one day, and over 25 gain pairs of the box (one BLAS thread,
    load 3) a median of 0.003 s at τ = 0.4 and 5 and 0.028 s at 20 on another; 0.005 (1 + τ/8)^1.6 s, between
    them (0.0054, 0.011 and 0.037 s): at 0.01 s the chart of grid 121 at τ = 0.4, mostly its 91 checks, was
    estimated at 3-3.7 × its CPU time."""
    return 0.005 * (1.0 + tau / 8.0) ** 1.6


def chart_checks(spectral_grid: int, tau: float) -> float:
    """How many spectral checks a chart makes: its ``spectral_grid``² points and one per region, the regions growing
    with the delay (measured 3, 10, 51 and 242 at τ = 0.4, 5, 20, 50 in the default box): 10 + τ²/10 of them."""
    return spectral_grid**2 + 10.0 + 0.1 * tau**2 if spectral_grid > 0 else 0.0


def chart_cost(grid: int, samples: int, curve_points: float, spectral_grid: int, tau: float):
    """(bytes, minutes) of a stability chart (``qcar.stability.stability_chart``): the argument-principle count at
    each of ``grid``² gain pairs over ``samples`` frequencies, and :func:`chart_checks` spectral checks at the delay
    τ (:func:`spectral_check_seconds` each; none when ``spectral_grid`` is 0); its memory is the grid's labels, the
    Hopf curves' ``curve_points`` and one block of counts."""
    nbytes = 48.0 * grid * grid + 96.0 * curve_points + 48.0 * min(grid * grid * samples, 2_000_000)
    minutes = root_count_minutes(grid * grid, samples) + chart_checks(spectral_grid, tau) * spectral_check_seconds(
        tau) / 60.0
    return nbytes, minutes


MARGIN_FIGURE_DELAYS = 160
"""Delays at which ``qcar stability margin --png`` computes the rightmost roots (evenly spaced on [0, τ_max])."""


FIGURE_SECONDS = 0.5
"""Drawing and saving one matplotlib figure as PNG, s."""


def margin_figure_minutes(tau_max: float, delays: int = MARGIN_FIGURE_DELAYS) -> float:
    """Minutes of the delay margin's figure: one spectral rightmost-roots computation at each of ``delays`` delays
    evenly spaced on [0, ``tau_max``] (:func:`spectral_roots_seconds`), and the drawing (``FIGURE_SECONDS``)."""
    step = tau_max / max(delays - 1, 1)
    return (sum(spectral_roots_seconds(k * step) for k in range(delays)) + FIGURE_SECONDS) / 60.0


def total(parts) -> tuple[float, float]:
    """(bytes, minutes) of a request made of ``parts`` run one after another: (largest bytes, summed minutes)."""
    parts = list(parts)
    return max((b for b, _ in parts), default=0.0), sum(m for _, m in parts)


REPRODUCE_SECONDS = {
    "derivations": (30.0, 1.0), "verify": (45.0, 1.0),
    "fig2": (1.0, 4.0), "fig3": (13.0, 6.0), "fig3_hopf": (18.5, 4.0), "fig4": (0.5, 2.5), "fig5": (1.25, 6.0),
    "fig6": (1.5, 4.0), "fig7": (1.25, 16.0), "fig8": (1.25, 16.0), "fig9": (1.25, 16.0), "fig10": (1.25, 16.0),
    "fig11": (1.25, 16.0), "fig12": (1.5, 16.0), "fig13": (3.0, 5.0), "fig14": (9.5, 4.0), "fig15": (4.0, 5.0),
    "fig16": (7.0, 5.0), "fig17": (18.0, 6.0), "fig18": (7.0, 5.0), "chaos": (30.0, 12.0), "compare": (1.25, 5.0),
    "orbits": (4.5, 2.0),
    "section model": (2.0, 4.0), "section stability": (13.0, 6.0), "section melnikov": (0.25, 2.5),
    "section basins": (10.0, 16.0), "section compare": (0.25, 5.0), "section chaos": (0.25, 12.0),
    "section resonance": (15.5, 10.0), "section orbits": (0.25, 2.0),
    "bifurcation_set": (40.0, 4.0), "hopf_cycles": (20.0, 2.0), "section bifurcations": (0.5, 4.0),
}
"""Cost of each artefact of ``qcar reproduce``, (seconds at the quick defaults, factor for ``--full``).

The seconds are one quick reproduction's per-artefact times on the shared 2-core machine with an empty
derivation cache, under the load of other work (its 326 s were 2.7 times the idle machine's 122 s cold,
benchmarks/results/bench_cli.md), halved: with a warm derivation cache the quick reproduction is estimated at
2.4 minutes, where the idle machine took 83 s (bench_cli.md) and the loaded one 4-5 minutes.  The factors are
the ratio of each artefact's work at ``--full`` to its quick work, read from its resolutions (a basin's 400²
against 100² cells is 16, a chart's 401² against 161² points 6, a curve's points 4001 against 801 with twice the
periods 5), not measured.  Fig. 6's 1.5 s is its own time in a fresh process on the shared machine (1.1 s
under a load of 3, benchmarks/results/bench_costing.md; the halved table had 3 s).  A figure or section not
listed costs
``REPRODUCE_UNKNOWN_SECONDS``."""

REPRODUCE_WARM_SECONDS = {"derivations": 1.0, "verify": 1.5}
"""The drift check and ``verify`` when the derivation cache holds their results (bench_cli.md: 0.5 s and 1 s)."""

REPRODUCE_UNKNOWN_SECONDS = 60.0

REPRODUCE_BYTES = 0.5e9
"""The largest memory of one artefact (each runs after the other): the quick run's largest estimate was 98 MB (the
stability chart), a --full basin of 400² cells some 300 MB."""


def reproduce_cost(artefacts, full: bool = False, warm=()):
    """(bytes, minutes) of ``qcar reproduce`` making ``artefacts`` (keys of :data:`REPRODUCE_SECONDS`) one after
    another; those in ``warm`` (``derivations``, ``verify``) cost what a filled derivation cache leaves."""
    seconds = 0.0
    for name in artefacts:
        if name in warm and name in REPRODUCE_WARM_SECONDS:
            seconds += REPRODUCE_WARM_SECONDS[name]
            continue
        quick, factor = REPRODUCE_SECONDS.get(name, (REPRODUCE_UNKNOWN_SECONDS, 1.0))
        seconds += quick * (factor if full else 1.0)
    return REPRODUCE_BYTES, seconds / 60.0


def grid_points(what: str, count: float, limit: int = MAX_GRID_POINTS) -> None:
    """Refuse a grid of more than ``limit`` points before it is built."""
    count = _float(count)
    if not math.isfinite(count) or count > limit:
        raise InputError(f"{what} asks for {count:.3g} points, more than the limit of {limit:,}")


# --------------------------------------------------------------------------
# BLAS threads: qcar's dense matrices are small (~100-500 square: pseudospectral generators, collocation
# Newton matrices), and a threaded eigensolver on a shared 2-core machine is 5-30x slower than one thread.

@lru_cache(maxsize=1)
def _openblas_threads():
    """(get, set) of numpy's bundled OpenBLAS thread count, or None if not found."""
    import numpy as np

    libdir = os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs")
    for path in sorted(glob.glob(os.path.join(libdir, "*openblas*"))):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for get, set_ in (("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
                          ("openblas_get_num_threads", "openblas_set_num_threads")):
            if hasattr(lib, get) and hasattr(lib, set_):
                return getattr(lib, get), getattr(lib, set_)
    return None


@contextlib.contextmanager
def one_blas_thread():
    """Run the block with one BLAS thread (best effort: numpy's bundled OpenBLAS), restoring the previous count."""
    fns = _openblas_threads()
    if fns is None:
        yield
        return
    get, set_ = fns
    before = int(get())
    set_(1)
    try:
        yield
    finally:
        set_(before)
