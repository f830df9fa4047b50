"""Linear stability of the delayed feedback (Section 3): characteristic roots and stability charts.

The linearisation of Eq. (5) about y = 0 (F0 = 0) is the retarded DDE
y' = A0 y(t) + A1 y(t − τ), whose characteristic quasi-polynomial is Eq. (9),

    p(μ) = μ² + α μ + 1 − s_fb (b1 + b2 μ) e^{−μτ}.

Everything here evaluates ``generated.stability`` (emitted from
``derive/stability.py``), or a declared model's own stability functions
(``derive.declaration.stability_functions``); no formula is typed twice.

Modules, one per job
--------------------
* ``qcar.stability.characteristic``: p(μ) and p′(μ) of the model, bound by name;
* ``qcar.stability.roots``: the rightmost roots (pseudospectral, Newton);
* ``qcar.stability.counts``: the unstable-root count (argument principle);
* ``qcar.stability.charts``: the D-subdivision curves, charts and stable areas;
* ``qcar.stability.margin``: the delay margin and the stability switches in the delay at fixed gains;
* ``qcar.stability.equilibria``: the equilibria other than y = 0 (a statically unstable car's offset) and the
  roots of their linearisations.

Every public name is importable from ``qcar.stability`` itself.  The BLAS
thread control the root finder runs under is ``qcar.limits.one_blas_thread``.

Methods
-------
* **Rightmost roots** (:func:`rightmost_roots`), the way DDE-BIFTOOL and
  Breda, Maset & Vermiglio do it: the infinitesimal generator of the DDE's
  solution semigroup on C([−τ, 0], R²) is discretised by Chebyshev collocation
  on N + 1 extremal nodes θ_j = τ(cos(jπ/N) − 1)/2 (θ_0 = 0, θ_N = −τ).  The
  derivative rows are the Chebyshev differentiation matrix scaled by 2/τ; the
  first block row imposes the DDE, u'(0) = A0 u(0) + A1 u(−τ).  Its rightmost
  eigenvalues approximate the rightmost characteristic roots spectrally; each
  is refined by Newton's method on p(μ) (generated p and dp/dμ), kept only if
  the eigenvalue was already close to the refined root, and the whole set is
  accepted once two successive discretisations (N, 2N) give the same roots.
  τ = 0 (and b1 = b2 = 0, where the delay term vanishes) is the exact
  quadratic.
* **Unstable-root count by the argument principle**
  (:func:`unstable_root_count`), independent of the spectral method and of
  the D-subdivision curves: for a retarded quasi-polynomial of degree 2 with
  real coefficients the number of roots with Re μ > 0 is
  Z = 1 − Δ arg p(i s)|_{s=0}^{∞} / π; beyond the s where Re p(i s) < 0 for
  good, the remaining change of argument is closed exactly.
* **Stability chart** (:func:`stability_chart`): the D-subdivision curves of
  Eqs. (10) and (12) in a (b1, b2) box, each region of a grid labelled with
  its argument-principle count, the crossing direction of the roots on each
  curve from implicit differentiation (dμ = −(∂p/∂b · db)/p′(μ)), and a
  spot check of the labels against the spectral roots.

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397, Section 3.
D. Breda, S. Maset, R. Vermiglio, "Pseudospectral differencing methods for
characteristic roots of delay differential equations", SIAM J. Sci. Comput. 27 (2005) 482.
K. Engelborghs, T. Luzyanina, D. Roose, "Numerical bifurcation analysis of delay
differential equations using DDE-BIFTOOL", ACM TOMS 28 (2002) 1.
L. N. Trefethen, Spectral Methods in MATLAB, SIAM 2000 (the Chebyshev matrix).
"""

from __future__ import annotations

from qcar.stability.charts import (BoundaryCurve, StabilityChart, StableArea, boundary_curves, crossing_direction,
                                   hopf_curve_step, spectral_check, stability_chart, stable_area)
from qcar.stability.counts import unstable_root_count
from qcar.stability.equilibria import Equilibrium, all_equilibria, equilibria, equilibrium
from qcar.stability.margin import Crossing, DelayMargin, delay_margin
from qcar.stability.roots import (RootsNotConverged, RootsResult, chebyshev_differentiation, generator_matrix,
                                  linear_dde_roots, rightmost_roots, unstable_roots_spectral)

__all__ = ["Crossing", "DelayMargin", "delay_margin", "Equilibrium", "all_equilibria", "equilibria", "equilibrium",
           "linear_dde_roots", "BoundaryCurve", "RootsNotConverged", "RootsResult", "StabilityChart", "StableArea", "boundary_curves",
           "chebyshev_differentiation", "crossing_direction", "generator_matrix", "hopf_curve_step", "rightmost_roots",
           "spectral_check", "stability_chart", "stable_area", "unstable_root_count", "unstable_roots_spectral"]
