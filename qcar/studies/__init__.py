"""The paper's figures and claims as numbers, one module per section.

Solvers (``qcar.stability``, ``qcar.melnikov``, ``qcar.basins``, ...) work for
any model; a study fixes the paper's cases (its vehicle, gains, delays,
forcings, and the choices qcar makes where the paper states none), runs the
solvers and returns numbers and dataclasses.  ``qcar.reports`` turns them
into Markdown and ``qcar.figures`` draws them; a study does neither.
Expensive results are cached within a process, so a figure and the report
that discusses it share one computation.
"""

from __future__ import annotations

import contextlib

_CAR: dict = {}
_PHYSICAL: dict = {}


def car() -> dict:
    """The λ, α, β the studies use: the paper's vehicle unless :func:`using` set another car."""
    return dict(_CAR)


def physical() -> dict:
    """The car's physical data (M, k1, k2, C1, C2) when :func:`using` was given them; else empty (the paper's)."""
    return dict(_PHYSICAL)


def car_label() -> str:
    """"" for the paper's car, else a line naming the coefficients the studies were run with."""
    if not _CAR:
        return ""
    return ("drawn for λ = {lam:.4g}, α = {alpha:.4g}, β = {beta:.4g} (not the paper's vehicle; each figure keeps "
            "its own gains, delays and forcings)").format(**_CAR)


def _clear_caches() -> None:
    import sys

    for name, mod in list(sys.modules.items()):
        if name.startswith("qcar.studies.") and mod is not None:
            for obj in vars(mod).values():
                if callable(getattr(obj, "cache_clear", None)):
                    obj.cache_clear()


@contextlib.contextmanager
def using(model=None, physical_data=None):
    """Run the studies (and so the paper's figures) for another car: ``model``'s λ, α, β replace the paper's.

    ``physical_data`` (M, k1, k2, C1, C2 in SI units) replaces the paper's in Fig. 2's damper loop.
    ``model=None`` keeps the paper's vehicle.  Cached results of the studies are dropped on the way in
    and out, so no number of one car is served for another.
    """
    global _CAR, _PHYSICAL
    old = _CAR, _PHYSICAL
    _CAR = {} if model is None else {"lam": model.lam, "alpha": model.alpha, "beta": model.beta}
    _PHYSICAL = dict(physical_data or {})
    _clear_caches()
    try:
        yield
    finally:
        _CAR, _PHYSICAL = old
        _clear_caches()
