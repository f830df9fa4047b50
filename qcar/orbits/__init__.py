"""Periodic orbits of the forced DDE, Eq. (5): collocation, Floquet stability, continuation, folds and cusps.

Beyond Section 5's first-order multiple scales: the exact periodic responses of Eq. (5), with the
unstable ones, the folds, the isolas and the critical force, as the reference the perturbation
theory is judged by.

* ``qcar.orbits.fourier``: an orbit of period q·2π/Ω by Fourier collocation with exact delays,
  Newton's method with the generated Jacobian, refined until Eq. (5)'s residual between the nodes
  is below 1e-8 (spectral convergence);
* ``qcar.orbits.floquet``: Floquet multipliers from the monodromy operator on the history segment
  C([−τ, 0]), discretised by piecewise collocation;
* ``qcar.orbits.continuation``: pseudo-arclength continuation in Ω, F0, τ, b1, b2; folds, period
  doublings, torus and symmetry-breaking bifurcations located to 1e-11 of the range; fold curves
  in (Ω, F0) and their cusp;
* ``qcar.orbits.responses``: every branch of a frequency or force response (seeded from rest,
  from multiple scales and from simulation), and the exact critical force.

Solvers only: numbers and dataclasses, no drawing, no reports.
"""

from qcar.orbits.continuation import Branch, BranchPoint, FoldCurve, FoldPoint, continue_orbit, fold_curve
from qcar.orbits.floquet import FloquetResult, floquet_multipliers
from qcar.orbits.fourier import PERIOD_MULTIPLE, ConvergenceFailure, PeriodicOrbit, off_grid_residual, solve_orbit
from qcar.orbits.responses import CriticalForce, Response, critical_force, force_response, frequency_response

__all__ = ["PERIOD_MULTIPLE", "ConvergenceFailure", "PeriodicOrbit", "solve_orbit", "off_grid_residual",
           "FloquetResult", "floquet_multipliers", "Branch", "BranchPoint", "continue_orbit", "FoldCurve", "FoldPoint",
           "fold_curve", "Response", "frequency_response", "force_response", "CriticalForce", "critical_force"]
