"""Reports lay out results; studies judge them (issue 21 item 6), read from the source of qcar/reports/.

A report module may format numbers, choose words for a verdict a study states, test a value for being finite
(to print "–"), and measure strings and tables (to fold text, to size a Markdown table). It may not decide a
verdict or compute a result itself. Three rules, each checked over the syntax tree of every module of
qcar/reports/:

1. **No numeric threshold in a comparison.** A ``Compare`` node may contain no int/float/complex literal other
   than 0 and 1 (anywhere inside it: ``x < 1e-3``, ``a <= b * 1.1``, ``t == 0.4`` all fail). 0 and 1 stay
   allowed because they are what formatting compares against: a sign (``need > 0`` for "+" or "−",
   ``sign == 1``), the first row of a table (``k == 0``). Literals that are subscript positions (``p[2]``) are
   positions, not thresholds, and do not count; nor does a comparison of sizes (one with a ``len(...)`` in it:
   folding text to a width, a pair of two). A threshold that happens to be 0 or 1 is not caught by this rule
   (``mean < 1`` would pass); rule 3 catches the reductions such a test is usually made on.
2. **numpy and math only to test finiteness.** From a module bound to ``numpy`` or ``math`` a report uses only
   ``isfinite`` and ``isnan`` (whether to print "–"); every other function of theirs is arithmetic a study does.
3. **No reductions of results.** No call of ``abs``, ``round`` or ``sum``, no ``max``/``min`` over a
   comprehension (``max(r[5] for r in rows)``) and no ``all``/``any`` at all (``all(a > b for a, b in …)``, a
   monotonicity verdict): the worst, the total, the range of a set of results and a verdict over them are what
   a study names. ``max``/``min`` of a few named values (``max(len(a), len(b))`` for a table's height) stay.

What the rules cannot see: a comparison of two computed values (``spread > printed``) outside ``all``/``any``
looks like a choice of words between two cases; review catches that, as it caught the ones moved in issue 21.
"""

import ast
from pathlib import Path

import pytest

REPORTS = Path(__file__).resolve().parents[2] / "qcar" / "reports"

FORMATTING_CONSTANTS = (0, 1)
"""Numeric literals a report may compare against (signs, first rows; see the module docstring)."""

FINITENESS = ("isfinite", "isnan")
"""What a report may use of numpy and math."""

REDUCTIONS = ("abs", "round", "sum", "all", "any")
"""Builtins a report may not call."""


def _is_number(node) -> bool:
    return (isinstance(node, ast.Constant) and type(node.value) in (int, float, complex)
            and node.value not in FORMATTING_CONSTANTS)


def _positions(tree) -> set[int]:
    """ids of every node inside a subscript's index (a position, not a threshold)."""
    return {id(c) for n in ast.walk(tree) if isinstance(n, ast.Subscript) for c in ast.walk(n.slice)}


def _has_len(node) -> bool:
    return any(isinstance(c, ast.Call) and isinstance(c.func, ast.Name) and c.func.id == "len" for c in ast.walk(node))


def threshold_comparisons(source: str) -> list[str]:
    """Rule 1: the comparisons of ``source`` against a numeric literal other than 0 and 1, as source text."""
    tree = ast.parse(source)
    pos = _positions(tree)
    return [ast.unparse(n) for n in ast.walk(tree) if isinstance(n, ast.Compare) and not _has_len(n)
            and any(_is_number(c) and id(c) not in pos for c in ast.walk(n))]


def _module_aliases(tree, modules=("numpy", "math")) -> tuple[set[str], list[str]]:
    """(names bound to numpy or math, the names imported from them other than ``FINITENESS``)."""
    names, bad = set(), []
    for n in ast.walk(tree):
        if isinstance(n, ast.Import):
            names |= {a.asname or a.name for a in n.names if a.name.split(".")[0] in modules}
        elif isinstance(n, ast.ImportFrom) and n.module and n.module.split(".")[0] in modules:
            bad += [a.name for a in n.names if a.name not in FINITENESS]
    return names, bad


def arithmetic_uses(source: str) -> list[str]:
    """Rule 2: the uses of numpy or math in ``source`` other than a finiteness test."""
    tree = ast.parse(source)
    names, bad = _module_aliases(tree)
    bad += [ast.unparse(n) for n in ast.walk(tree) if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)
            and n.value.id in names and n.attr not in FINITENESS]
    return bad


def reductions(source: str) -> list[str]:
    """Rule 3: the calls of ``REDUCTIONS``, and ``max``/``min`` over a comprehension, in ``source``."""
    out = []
    for n in ast.walk(ast.parse(source)):
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name):
            if n.func.id in REDUCTIONS or (n.func.id in ("max", "min") and any(
                    isinstance(a, (ast.GeneratorExp, ast.ListComp, ast.SetComp)) for a in n.args)):
                out.append(ast.unparse(n))
    return out


MODULES = sorted(REPORTS.glob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=[p.stem for p in MODULES])
def test_a_report_states_no_verdict_of_its_own(path):
    source = path.read_text(encoding="utf-8")
    found = {"threshold comparisons": threshold_comparisons(source), "numpy/math arithmetic": arithmetic_uses(source),
             "reductions of results": reductions(source)}
    found = {k: v for k, v in found.items() if v}
    assert not found, (f"{path.name} decides or computes what its study should state (move it into "
                       f"qcar/studies/ as a named property or function): {found}")


@pytest.mark.parametrize("code, rule", [
    ("ok = abs(d) < 1e-3", threshold_comparisons),
    ("ok = peak <= axis * 1.1", threshold_comparisons),
    ("r = [p for p in peaks if p[0] == 0.4]", threshold_comparisons),
    ("gone = s.safe_fraction[k] < 0.01", threshold_comparisons),
    ("import numpy as np\nw = np.max(x)", arithmetic_uses),
    ("import math\nw = math.log(x)", arithmetic_uses),
    ("from numpy import diff", arithmetic_uses),
    ("w = max(r[5] for r in rows)", reductions),
    ("n = sum(r['ok'] for r in rows)", reductions),
    ("g = abs(lag)", reductions),
    ("up = all(a > b for a, b in zip(v, v[1:]))", reductions),
])
def test_the_rules_catch_what_a_report_used_to_decide(code, rule):
    """Each rule fires on a line a report held before the verdicts moved into the studies."""
    assert rule(code), code


@pytest.mark.parametrize("code", [
    "s = '+' if sign == 1 else '−'",
    "lo = 'first' if k == 0 else F0[k - 1]",
    "x = p16[1][2] > p16[0][2]",
    "fits = used + len(piece) > limit - 2",
    "import numpy as np\ncell = '–' if not np.isfinite(x) else f'{x:.3f}'",
    "n = max(len(rows), len(dims))",
])
def test_the_rules_let_formatting_through(code):
    """Signs, first rows, subscript positions, string widths, finiteness tests and table sizes are formatting."""
    assert not (threshold_comparisons(code) or arithmetic_uses(code) or reductions(code)), code
