"""Deprecated: the parameters module of qcar 0.1, kept so old imports work.

Use :mod:`qcar.model` (``Model``, ``dimensionless``, ``paper_dimensionless``)
and :mod:`qcar.conventions` (``PAPER_PHYSICAL``, ``PRINTED_FEEDBACK_SIGN``).
``ModelParameters`` is :class:`qcar.model.Model` under its old name.
"""

from qcar.conventions import PAPER_PHYSICAL, PRINTED_FEEDBACK_SIGN
from qcar.model import Model, dimensionless, paper_dimensionless

ModelParameters = Model
"""The old name of :class:`qcar.model.Model`."""

__all__ = ["PAPER_PHYSICAL", "PRINTED_FEEDBACK_SIGN", "ModelParameters", "dimensionless", "paper_dimensionless"]
