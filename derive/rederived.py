"""The re-derived side of the registry: what a derivation says an entry should be."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

# Section modules, in paper order.  Each defines
#   GENERATED_NAME: str                     -> generated/<name>.py
#   generated_functions() -> list[FunctionSpec]
#   rederived() -> dict[str, Rederived]     (ids as in derive.printed)
SECTION_MODULES = (
    "derive.model",
    "derive.stability",
    "derive.melnikov",
    "derive.multiple_scales",
    "derive.hopf",
    "derive.multiple_scales2",
)


@dataclass(frozen=True)
class Rederived:
    """A re-derived entry.

    Parameters
    ----------
    expr : sympy object or tuple
        Same shape as the printed entry (expression, ``Eq``, or tuple). It may
        contain the feedback-sign symbol ``sfb``; the verifier judges it at the
        printed convention (+1) and reports when the other sign matches instead.
    note : str
        How it was obtained, in a sentence.
    variants : dict
        ``{name: expr}``: alternative forms (another reading, another
        convention) that the verifier also tries, to name a cause when the
        printed form differs.
    comparable : bool
        False when the printed form is not of a kind the derivation can judge.
    tolerance : float or None
        Absolute tolerance of the numeric witness for printed *numbers* that
        the paper rounds (e.g. Table 1's three digits); None: exact to 30 digits.
    """

    expr: object
    note: str = ""
    variants: dict = field(default_factory=dict)
    comparable: bool = True
    tolerance: float | None = None


def section_modules():
    """The imported section modules, in paper order."""
    return [importlib.import_module(name) for name in SECTION_MODULES]


# Which section module re-derives the entries of a paper section ("5" covers 5.1-5.3).
MODULE_OF_SECTION = {"2": "derive.model", "3": "derive.stability", "4": "derive.melnikov",
                     "5": "derive.multiple_scales"}


def all_rederived(section: str | None = None) -> dict[str, Rederived]:
    """Every re-derived entry from every section module (or from the one of ``section``)."""
    mods = section_modules()
    if section is not None and section.split(".")[0] in MODULE_OF_SECTION:
        mods = [importlib.import_module(MODULE_OF_SECTION[section.split(".")[0]])]
    return merge_rederived(mod.rederived() for mod in mods)


def merge_rederived(parts) -> dict[str, Rederived]:
    """One ``{id: Rederived}`` from the section modules' dicts (an id re-derived twice is an error)."""
    out: dict[str, Rederived] = {}
    for part in parts:
        for key, val in part.items():
            if key in out:
                raise ValueError(f"entry {key} is re-derived by two section modules")
            out[key] = val
    return out
