"""Equilibria of the unforced model other than y = 0, and their linear stability.

Where the static stiffness about y = 0 is negative (1 − s·b1 < 0 in Eq. (5): a displacement feedback stronger than
the spring, pushing the way the body moves), y = 0 loses stability through a real root and the body settles at an
offset, y* ≠ 0 with y' = 0 and the history ≡ y*.  For Eq. (5) with λ > 0 these are y*² = (s·b1 − 1)/λ; here they
are found from the generated field itself, for any model:

* the static force g(y) = f(y, 0, y, 0) (the y'' of the field, F0 = 0, with the delayed state equal to the present
  one) is a polynomial of degree ≤ 3 on each half-line y > 0 and y < 0 (its terms are y^i v^j and y|y|, v|v| of
  degree ≤ 3, and v = 0); four samples on each half-line determine it, two more check it, and its real roots on
  that half-line are the equilibria;
* each one's stability is that of the linearisation y' = A0 y + A1 y(t − τ), A0 and A1 the generated Jacobian
  (``rhs_jacobian``) at the equilibrium, by :func:`qcar.stability.linear_dde_roots`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qcar.model import as_model, call
from qcar.stability.roots import RootsResult, linear_dde_roots

_SAMPLES = np.array([0.5, 1.0, 1.5, 2.0])
_CHECKS = np.array([0.75, 2.5])
_ZERO = 1e-9
"""Roots of the fitted static force closer than this to y = 0 are y = 0 (in the model's length unit)."""


@dataclass(frozen=True)
class Equilibrium:
    """One equilibrium y* of the unforced model: its position, the rightmost roots of its linearisation, its
    stability (every root with Re μ < 0)."""

    y: float
    roots: RootsResult

    @property
    def stable(self) -> bool:
        return bool(self.roots.spectral_abscissa < 0)


def _static_force(model, y):
    y = np.asarray(y, dtype=float)
    zero = np.zeros_like(y)
    return np.asarray(call(model.field.rhs, model, y1=y, y2=zero, y1_delayed=y, y2_delayed=zero, t=zero,
                           F0=0.0)[1], dtype=float)


def _half_line_roots(model, side: float) -> list[float]:
    """The real roots of g on the half-line of sign ``side`` (the cubic through four samples, checked at two more)."""
    x = side * _SAMPLES
    coeffs = np.polyfit(x, _static_force(model, x), 3)
    xc = side * _CHECKS
    scale = max(1.0, float(np.max(np.abs(_static_force(model, x)))))
    if np.max(np.abs(np.polyval(coeffs, xc) - _static_force(model, xc))) > 1e-9 * scale:
        raise RuntimeError("the model's static force is not a polynomial of degree <= 3 on a half-line; its "
                         "equilibria are not found here")
    out = []
    for r in np.roots(coeffs):
        # y = 0 itself appears as a root within rounding of the fit (~1e-12): it is added once, exactly, by the caller
        if abs(r.imag) <= 1e-9 * max(1.0, abs(r)) and side * r.real > _ZERO:
            out.append(float(r.real))
    return out


def equilibria(model) -> list[float]:
    """Every equilibrium y* of the unforced model (y = 0 included), sorted."""
    model = as_model(model, declared=True)
    found = {0.0}
    for side in (1.0, -1.0):
        found.update(_half_line_roots(model, side))
    return sorted(found)


def equilibrium(model, y: float, count: int = 6) -> Equilibrium:
    """The equilibrium at ``y`` with the rightmost roots of its linearisation (the generated Jacobian there)."""
    model = as_model(model, declared=True)
    J = np.array([float(np.asarray(j)) for j in call(model.field.rhs_jacobian, model, y1=y, y2=0.0, y1_delayed=y,
                                                        y2_delayed=0.0, t=0.0, F0=0.0)])
    A0 = J[[0, 1, 4, 5]].reshape(2, 2)
    A1 = J[[2, 3, 6, 7]].reshape(2, 2)
    return Equilibrium(y=float(y), roots=linear_dde_roots(A0, A1, model.tau, count=count))


def all_equilibria(model, count: int = 6) -> list[Equilibrium]:
    """:func:`equilibrium` at each of :func:`equilibria`."""
    return [equilibrium(model, y, count=count) for y in equilibria(model)]
