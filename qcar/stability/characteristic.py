"""The characteristic quasi-polynomial of Eq. (9), its μ-derivative and gain gradient, bound by name.

The paper's model evaluates ``generated.stability`` (emitted from ``derive/stability.py``); a declared model
evaluates its own, derived alike from its field by ``derive.declaration.stability_functions`` (the same names
and arguments).  Every other module of ``qcar.stability`` reaches p(μ) through here.
"""

from __future__ import annotations

from generated import stability as _gen
from qcar.model import Model, call


def _fns(model):
    """The generated stability functions of ``model``: generated.stability, or a declared model's own
    (derived alike from its field by derive.declaration.stability_functions)."""
    return model.field if model.declared else _gen


def _chart_fns(model):
    """The generated D-subdivision curves (``hopf_curve``, ``static_boundary``) of ``model``: generated.stability,
    or a declared model's own (``derive/dsubdivision.py``, derived on first request)."""
    return model.spec.part("chart") if model.declared else _gen


def _p(mu, model: Model, **gains):
    return call(_fns(model).quasi_polynomial, model, mu=mu, **gains)


def _dp(mu, model: Model, **gains):
    return call(_fns(model).quasi_polynomial_dmu, model, mu=mu, **gains)


def _linear_part(model) -> tuple[float, float]:
    """(k_y, c_v): the stiffness and damping of the model's linearisation y'' + c_v y' + k_y y = feedback at y = 0,
    read off p(μ) = μ² + c_v μ + k_y at b1 = b2 = 0 (the generated no-delay coefficients; (1, α) for Eq. (9))."""
    c2, c1, c0 = call(_fns(model).quadratic_coefficients_no_delay, model, b1=0.0, b2=0.0)
    return float(c0) / float(c2), float(c1) / float(c2)
