"""The derivations as a document: every registry entry, printed and re-derived, in LaTeX.

``derivations_markdown()`` renders, section by section, the steps each
section module takes (its docstring) and, for each entry of the printed
registry, the form the paper prints and the form the derivation gives, both
printed by SymPy's LaTeX printer from the objects themselves.  Nothing in the
document is typed: it is emitted with ``generated/`` by ``derive.emit`` and
checked for drift with it.  The verdicts (match / differs, with the
counterexample) are the verifier's, in ``docs/errata.md``.

Pure: returns a string, touches no file.
"""

from __future__ import annotations

import importlib
import re

import sympy as sp

from derive.printed import all_entries
from derive.rederived import SECTION_MODULES

# An expression whose LaTeX is longer than this is summarised, not displayed:
# a page of symbols helps no reader, and generated/ holds the evaluator.
MAX_LATEX = 2500

SECTION_TITLES = {
    "derive.model": ("2", "The model and its nondimensionalisation"),
    "derive.stability": ("3", "Linear stability of the delayed feedback (D-subdivision)"),
    "derive.melnikov": ("4", "Melnikov analysis of the heteroclinic cycle"),
    "derive.multiple_scales": ("5", "Multiple scales: primary, superharmonic and subharmonic resonance"),
    # beyond the paper: no printed entries, so no section number
    "derive.hopf": (None, "Beyond the paper: the Hopf normal form of the unforced delayed feedback"),
    "derive.multiple_scales2": (None, "Beyond the paper: the primary resonance to second order"),
}


def _docstring_markdown(mod) -> str:
    """A module docstring as Markdown: reST literals become code, the References block is kept."""
    doc = (mod.__doc__ or "").strip()
    doc = re.sub(r"``([^`]+)``", r"`\1`", doc)
    lines = doc.splitlines()
    out = []
    for i, line in enumerate(lines):
        if i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip()):
            out.append(f"**{line.strip()}**")
            continue
        if re.fullmatch(r"-{3,}", line.strip()):
            continue
        out.append(line)
    return "\n".join(out)


def _math(obj) -> str:
    """Display math for an expression, an equation or a tuple of them (one per line)."""
    if isinstance(obj, (tuple, list)):
        parts = [sp.latex(o) for o in obj]
        if sum(map(len, parts)) < 400:
            return "$$\n" + r",\qquad ".join(parts) + "\n$$"
        return "\n\n".join(_math(o) for o in obj)
    if obj is None:
        return "(nothing judgeable is printed)"
    text = sp.latex(obj)
    if len(text) > MAX_LATEX:
        n_ops = sp.count_ops(obj)
        return (f"(an expression of {n_ops} operations, {len(text)} characters of LaTeX: too long to "
                "display; evaluate it from `generated/` or inspect it in `derive/`)")
    return f"$$\n{text}\n$$"


def _entry_block(entry, red) -> list[str]:
    lines = [f"### `{entry.id}`: {entry.title}", ""]
    if entry.reading:
        lines += [f"*Reading of the extraction:* {entry.reading}", ""]
    printed = entry.printed
    if entry.where and printed is not None:
        lines += ["Printed, with the definitions printed beside it:", ""]
        lines += [_math(printed), ""]
        lines += ["where", ""]
        lines += [_math(tuple(sp.Eq(k, v) for k, v in sorted(entry.where.items(), key=lambda kv: str(kv[0])))),
                  ""]
    else:
        lines += ["Printed:", "", _math(printed), ""]
    if red is None:
        lines += ["Re-derived: not yet.", ""]
        return lines
    if not red.comparable:
        lines += ["Re-derived: not comparable" + (f" ({red.note})" if red.note else "") + ".", ""]
        return lines
    lines += ["Re-derived" + (f" ({red.note.rstrip('.')})" if red.note else "") + ":", "", _math(red.expr), ""]
    for name, var in sorted(red.variants.items()):
        lines += [f"Variant *{name}* (tried by the verifier to name a cause):", "", _math(var), ""]
    return lines


def derivations_header() -> str:
    """The document's opening paragraphs (before the first section)."""
    return "\n".join([
        "# Derivations, rendered from the SymPy objects",
        "",
        ("Written by `qcar derive` (`python -m derive`) from the modules in `derive/`, with "
         f"SymPy {sp.__version__}; do not edit by hand: `qcar derive --check` fails when this file "
         "is not what the derivations give. For each section: the steps its module takes, then "
         "every equation and named result of the printed registry, first as the paper prints it "
         "(transcribed in `derive/printed/`), then as qcar re-derives it. Whether the two agree, "
         "with a counterexample where they do not, is in [errata.md](errata.md) (`qcar verify`)."),
        "",
        ("The feedback sign is the symbol $s_{fb}$ ($+1$ as printed in Eq. (5)); $\\epsilon$ is "
         "the book-keeping parameter of Eqs. (6) and (15)."),
        "",
    ])


def section_markdown(name: str) -> str:
    """The part of the document for section module ``name`` (derives it)."""
    mod = importlib.import_module(name)
    number, title = SECTION_TITLES.get(name, (None, name))
    red = mod.rederived()
    heading = f"## Section {number}: {title}" if number is not None else f"## {title}"
    parts = [heading, "", f"Module `{name}`.", "", _docstring_markdown(mod), ""]
    if number is not None:
        for entry in all_entries():
            if entry.section == number or entry.section.startswith(number + "."):
                parts += _entry_block(entry, red.get(entry.id))
    return "\n".join(parts)


def assemble(sections) -> str:
    """The whole document from :func:`derivations_header` and the sections' parts, in paper order."""
    return "\n".join([derivations_header(), *sections]).rstrip() + "\n"


def derivations_markdown() -> str:
    """The whole document (Markdown with LaTeX), section by section in paper order."""
    return assemble(section_markdown(name) for name in SECTION_MODULES)
