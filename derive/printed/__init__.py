"""The printed registry: every equation and named result of the paper as printed.

Each entry transcribes what Naik & Singru (2011) *print*, read from the text
extracted from the paper's PDF (whose glyphs are mangled: ``k`` for λ, ``a`` for
α, ``þ`` for +, …; each entry's ``reading`` says how its glyphs were read),
including what looks wrong.  Deciding what is
right is the job of the re-derivations (``derive.model``, ``derive.stability``,
``derive.melnikov``, ``derive.multiple_scales``); ``derive.verify`` compares
the two.

An entry's ``printed`` is one of

* a SymPy expression (a named quantity, e.g. the Hamiltonian);
* a ``sympy.Eq`` (an equation, judged up to rearrangement and a nonzero factor);
* a tuple of those (a system, judged component by component, in any order).

``reading`` records which reading of the extraction was chosen where it is
ambiguous, and why.  ``scale_free_of`` lists the symbols that a nonzero factor
relating printed and re-derived equations must not depend on (``None``: the
factor must be a pure number).  ``domain`` gives the sampling box of symbols
whose sign matters for the numeric witness (for instance λ < 0 where
√(−1/λ) appears); other symbols are sampled in a default box.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

SECTION_MODULES = (
    "derive.printed.section2",
    "derive.printed.section3",
    "derive.printed.section4",
    "derive.printed.section5",
)


@dataclass(frozen=True)
class Printed:
    """One printed equation or named result.

    Parameters
    ----------
    id : str
        ``eq1`` … ``eq32`` for numbered equations, a descriptive id otherwise
        (``hamiltonian``, ``ae_primary`` …).
    section : str
        Paper section, ``"2"``, ``"3"``, ``"4"``, ``"5.1"``, ``"5.2"``, ``"5.3"``.
    title : str
        A few words saying what it is.
    printed : sympy object or tuple, or None
        The transcription; ``None`` when nothing judgeable is printed (then
        ``comparable`` must be False and ``reading`` says why).
    reading : str
        The reading chosen where the extraction is ambiguous.
    comparable : bool
        False when the printed form cannot be judged (a definition of an
        ansatz, a garbled expression); the verifier reports ``not-comparable``.
    scale_free_of : tuple of sympy.Symbol or None
        See module docstring.
    domain : dict
        ``{symbol: (lo, hi)}`` sampling box for the numeric witness.
    where : dict
        ``{symbol: expression}`` definitions printed beside the statement
        ("where ω² = k1/M, …"); substituted into ``printed`` before judging.
    """

    id: str
    section: str
    title: str
    printed: object
    reading: str = ""
    comparable: bool = True
    scale_free_of: tuple | None = None
    domain: dict = field(default_factory=dict)
    where: dict = field(default_factory=dict)


def all_entries() -> list[Printed]:
    """Every printed entry, in paper order (section, then as listed).

    Returns
    -------
    list of Printed

    Raises
    ------
    ValueError
        If two entries share an id.
    """
    entries: list[Printed] = []
    for name in SECTION_MODULES:
        entries.extend(importlib.import_module(name).ENTRIES)
    ids = [e.id for e in entries]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"printed registry has duplicate ids: {', '.join(dup)}")
    return entries


def by_id() -> dict[str, Printed]:
    """The registry as a mapping from id to entry."""
    return {e.id: e for e in all_entries()}
