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


def _p(mu, model: Model, **gains):
    return call(_fns(model).quasi_polynomial, model, mu=mu, **gains)


def _dp(mu, model: Model, **gains):
    return call(_fns(model).quasi_polynomial_dmu, model, mu=mu, **gains)
