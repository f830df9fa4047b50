"""Pseudo-arclength continuation of the periodic orbits of Eq. (5), their bifurcations and their folds.

A branch is a curve of solutions u = (Y, p) of the collocation equations R(Y; p) = 0 of
``qcar.orbits.fourier`` (2N equations, 2N + 1 unknowns) in one coefficient p ∈ {Ω, F0, τ, b1, b2}.
It is followed by Keller's pseudo-arclength method: from a point u with unit tangent t (the
null vector of [R_Y R_p], oriented as before), the predictor u + h t is corrected by Newton's
method on

    R(u) = 0,   ⟨t, u − (u_prev + h t)⟩_W = 0,

with the analytic Jacobian.  ⟨·,·⟩_W weighs the state by its amplitude scale and the parameter
by its range, so that one unit of arclength is "the whole range" or "the whole amplitude".  The
step h adapts to the Newton iterations and to the turn of the tangent.  Turning points (folds)
are passed like any other point.  After every point the discretisation is checked (the residual
of Eq. (5) between the nodes, ``off_grid_residual``) and the number of nodes doubled if needed.

Bifurcations along a branch, from the Floquet multipliers (``qcar.orbits.floquet``) and the
tangent:

* **fold**: the parameter component of the tangent changes sign (a real multiplier passes +1 at
  the turning point);
* **symmetry-breaking**: a real multiplier passes +1 without a turning point (Eq. (5) is
  invariant under y(t) → −y(t + π/Ω), and its symmetric orbits lose stability this way);
* **period-doubling**: a real multiplier passes −1;
* **torus**: a complex pair crosses the unit circle.

Each is located by the Illinois (modified regula falsi) iteration on a test function of the
arclength between the two points that bracket it — the tangent's parameter component for a
fold, μ − 1, μ + 1 or |μ| − 1 for the multiplier that crossed — every trial point corrected
onto the branch, until the parameter is fixed to 1e-11 of its range (well inside the 1e-8 the
tests ask for).

Two-parameter fold continuation (:func:`fold_curve`, :func:`cusp`): the folds of a frequency
response are solutions of the extended (Moore–Spence) system

    R(Y; Ω, F0) = 0,   R_Y(Y; Ω, F0) V = 0,   ⟨c, V⟩ = 1,

continued by the same method in (Ω, F0).  Its second-derivative block ∂(R_Y V)/∂Y is built
from central differences of the generated Jacobian at the nodes (the field is pointwise, so
this is a diagonal per node and exact for the cubic field up to rounding), and ∂(R_Y V)/∂p by
central differences in p; these enter only Newton's matrix, not the equations.  Along a fold
curve F0 is smallest where the two folds of the frequency response meet: the cusp, at which
the response first becomes multivalued.  The cusp is located as the zero of the F0 component of
the fold curve's tangent.

The work is split by job: ``qcar.orbits.arclength`` (the generic engine), ``qcar.orbits.branches``
(one-parameter branches and their bifurcations), ``qcar.orbits.folds`` (fold curves and cusps); this
module is their public face.

References
----------
H. B. Keller, Lectures on Numerical Methods in Bifurcation Problems, Springer (1987).
E. L. Allgower, K. Georg, Introduction to Numerical Continuation Methods, SIAM (2003).
W. Govaerts, Numerical Methods for Bifurcations of Dynamical Equilibria, SIAM (2000) (test functions).
K. Engelborghs, T. Luzyanina, D. Roose, ACM TOMS 28 (2002) 1 (DDE-BIFTOOL).
"""

from qcar.orbits.branches import (BIFURCATIONS, LOCATE_TOLERANCE, Branch, BranchPoint, continue_orbit,
                                  doubled, is_symmetric, switch_branch, switch_period_doubling)
from qcar.orbits.folds import FoldCurve, FoldPoint, fold_curve, follow_cusp

__all__ = ["BranchPoint", "Branch", "continue_orbit", "switch_branch", "switch_period_doubling", "doubled", "is_symmetric", "FoldPoint", "FoldCurve",
           "fold_curve", "follow_cusp", "BIFURCATIONS", "LOCATE_TOLERANCE"]
