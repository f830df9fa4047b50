"""Conventions: every choice qcar makes about the model, defined once.

Nothing here is a derived formula (those are emitted into ``generated/``);
these are the readings of the paper that the derivations cannot decide, each
with its reason, and the paper's own data that the analyses start from.

Feedback sign
-------------
The control force on the right-hand side of Eq. (5) is
U = s·(b1 y(t−τ) + b2 ẏ(t−τ)).

* ``PRINTED_FEEDBACK_SIGN`` = +1 is Eq. (5) as printed, and the default of
  :class:`qcar.model.Model` and of every command's ``--feedback-sign``.
* ``FIGURE_FEEDBACK_SIGN`` = −1 is the sign the paper's Section 4 and 5
  figures need (reason in ``FIGURE_FEEDBACK_SIGN_REASON``, numbers in
  docs/basins.md and docs/resonance.md).  The figures and the reports that
  reproduce them use it; nothing else does.
"""

from __future__ import annotations

from generated import declaration as _declaration

_DEFAULT = {row["name"]: row["default"] for row in _declaration.COEFFICIENTS}

PRINTED_FEEDBACK_SIGN = int(_DEFAULT["feedback_sign"])
"""The sign of U in Eq. (5) as printed: U = +(b1 y(t−τ) + b2 ẏ(t−τ)) (the declared default, derive/declaration.py)."""

FIGURE_FEEDBACK_SIGN = -1
"""The sign of U the paper's Figs. 7-18 need: U = −(b1 y(t−τ) + b2 ẏ(t−τ))."""

FIGURE_FEEDBACK_SIGN_REASON = (
    "under the printed sign +1 the gains of Figs. 8-11 make the origin linearly unstable, every controlled "
    "safe basin of Figs. 8-12 empty and the multiple-scales damping a_e of Figs. 13-18 positive "
    "(self-excited) at the delays drawn; under -1 the controlled basins are nonempty and a_e < 0, "
    "as the figures show")
"""Why the figures need ``FIGURE_FEEDBACK_SIGN`` (checked, not assumed: ``qcar.studies.basins.convention_check``
and ``qcar.studies.resonance.sign_flip_tau`` recompute the numbers)."""

PAPER_PHYSICAL = {"M": 240.0, "k1": 160_000.0, "k2": -300_000.0, "C1": -250.0, "C2": 25.0}
"""The paper's quarter car (Section 2, from its ref. [1]), SI units: M kg, k1 N/m, k2 N/m³, C1 N s/m, C2 N s³/m³."""

SECTION4_OMEGA = _DEFAULT["Omega"]
"""The forcing frequency Ω = 0.8 of Section 4 (Figs. 5-12), the only one the paper names: the declared default Ω
(derive/declaration.py)."""

FIGURE_GAINS = (0.3, 0.8)
"""(b1, b2) of Figs. 8-11, the only gain pair the paper states; used for the Section 5 figures too."""

STATED_FORCING = 0.2624
"""F0 of Figs. 7, 8a, 10a and 18, the forcing the paper states most often."""

ESCAPE_FACTOR = 2.0
"""Default escape radius of a safe basin, in units of the saddle distance (the hilltops of the potential)."""

DEFAULT_PERIODS = 20
"""Default run length of a safe basin, in forcing periods 2π/Ω."""

DEFAULT_WINDOW = (-1.5, 1.5, -1.5, 1.5)
"""Default window (y1min, y1max, y2min, y2max) of a safe basin, about twice the saddle distance."""

DEFAULT_BASIN_GRID = 200
"""Default grid side of ``qcar basin``."""

DEFAULT_STEP = 0.01
"""Largest RK4 step of the DDE integrator when none is given (the step used divides τ).

A trajectory at this step agrees with DOP853 at rtol = 1e-13 to about 1e-9 over 50 time units
(tests/qcar/test_dde.py). A safe basin needs each cell's fate instead, which a smooth basin gets
right at far coarser steps and a fractal one only at finer ones: at 0.01 the 400² × 20-period basin
of Fig. 12a gives 99.05 % of its cells the fate of a step-0.001 reference, below the 99.9 % basins
are held to, so safe basins use ``BASIN_COARSE_STEP`` and ``BASIN_FINE_STEP`` instead
(benchmarks/results/bench_fate.md).
"""

BASIN_COARSE_STEP = 0.15
"""Largest RK4 step of a refined safe basin's pass over every cell (``qcar.refine``); reduced to divide tau
(0.133 at tau = 0.4, 0.1 at tau = 0.1).

The coarse pass only has to find the boundary; the refinement corrects the cells along it. The limit is the
coarse step at which thin filaments of the safe set are missed entirely (no boundary to refine from). Against
the step-0.001 reference on the 400² basins of Figs. 7-12 (benchmarks/results/bench_fate.md), the refined basin
keeps 28, 96 and 0 cells wrong on Figs. 7, 12a and 12b when it starts at 0.15 (12a: 99.940 %), against 6, 88
and 0 from 0.1, and none on the eight smooth panels either way. Started at 0.2 it keeps 60, 166 and 49, and
Fig. 12a falls below the 99.9 % rule (99.896 %). 0.15 is the coarsest of these steps that passes.
"""

BASIN_SETTLE_TOL = 1e-6
"""A safe basin's cell stops early once its state at successive forcing periods (t = 2 pi/Omega, 4 pi/Omega, ...)
has changed by at most this much in each component over each of the last two periods (``qcar.dde.solve``'s
``settle``): it has settled on a period-1 orbit inside the escape radius and counts as safe.

On the smooth basins of Figs. 8a-9a, 10a, 10b and 11a most safe cells settle within five to seven periods,
which cuts the refined 400² x 20-period basin's work to 0.26-0.31 of what it is without settling; at the
largest forcing (Figs. 9b, 11b) and on the fractal panels few cells settle and little is saved. The tolerance is
far above the dense output's own error at the coarse step (a settled trajectory's stroboscopic states still
differ by 1e-8 to 7e-8 at step 0.133, the cubic interpolant being evaluated at a different phase of the step
each period, so a tolerance below about 1e-7 would never be met there), and small enough that on every panel of
Figs. 7-12 the refined basin has as many cells with another fate than the reference with settling as without
(benchmarks/results/bench_fate.md, part 3; tests/qcar/test_dde.py checks that settling keeps every fate and
escape time of the full run). A larger step makes the interpolation error larger and settling
rarer: then the cell just runs to the end.
"""

BASIN_FINE_STEP = 0.002
"""Finest RK4 step of a refined safe basin (``qcar.refine``), and the step of a basin with ``refine=False``.

Chosen by fate agreement with a step-0.001 reference on the 400² × 20-period basins of Figs. 7-12
(benchmarks/results/bench_fate.md): every panel but Fig. 12a agrees on every cell from step 0.02 down;
Fig. 12a's fractal basin needs 0.0025 (99.917 %; 0.005 gives 99.66 %, 0.01 99.05 %). 0.0025 is the
largest fixed step meeting the rule (>= 99.9 % of the cells on every panel, every dimension estimate inside
the reference's 95 % interval). A refined basin adds its own misses to the fixed step's (at 0.0025 the
refined Fig. 12a basin keeps 144 of 160 000 cells wrong, 16 inside the rule), so the finest level is one
notch finer: at 0.002 the refined Fig. 12a basin agrees on 99.945 % (88 cells).
"""

RESONANCE_TABLE = {row["name"]: row for row in _declaration.RESONANCES}
"""The declared resonances of Section 5 by name (derive/declaration.py): each one's resonant harmonic (p, q) (the
response's harmonic p Ω/q is near 1), soft or hard forcing, period in forcing periods, whether r = 0 is a steady
state, and its detuning."""

RESONANCES = tuple(RESONANCE_TABLE)
"""The names of the resonances of Section 5, in the declared order; their formulas are in generated.resonance."""

CUSP_RESONANCES = tuple(k for k, row in RESONANCE_TABLE.items() if not row["trivial_branch"])
"""The resonances with a critical force (a cusp where the response first becomes multivalued): those whose
r = 0 is not a steady state (where it is, the response is born at a threshold instead)."""


def theory_omega(kind: str) -> str:
    """The ``omega`` mode in which ``qcar.resonance`` draws a resonance beside exact orbits: "tied" (Ω follows
    σ) for soft forcing, where the modes agree, "resonant" (the forced part at the exact resonance) for hard."""
    return "tied" if RESONANCE_TABLE[kind]["forcing"] == "soft" else "resonant"

HISTORIES = ("initial", "rest")
"""History choices of a safe basin: the initial state held for t < 0, or the car at rest (0, 0)."""
