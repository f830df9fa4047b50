"""The rendered derivations: complete, and printed by SymPy from the objects."""

import sympy as sp

from derive import render
from derive.printed import all_entries


def test_every_registry_entry_has_a_block_in_paper_order():
    text = render.derivations_markdown()
    ids = [e.id for e in all_entries()]
    positions = [text.index(f"### `{i}`:") for i in ids]
    assert positions == sorted(positions)
    assert text.count("\n### `") == len(ids)


def test_math_is_sympys_latex_of_the_object_and_long_forms_are_summarised():
    x = sp.Symbol("x")
    assert render._math(sp.Eq(x ** 2, 1)) == "$$\n" + sp.latex(sp.Eq(x ** 2, 1)) + "\n$$"
    long = sum(sp.Symbol(f"x{i}") ** i for i in range(400))
    assert "too long to display" in render._math(long)
    assert render._math(None).startswith("(nothing judgeable")
