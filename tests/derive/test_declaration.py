"""The model declaration (derive/declaration.py): its monomial grammar, the paper's model against Eq. (5)
and the emitted right-hand side, and the tables qcar reads."""

import ast
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from derive import declaration as decl
from derive.checks import DerivationError
from derive.declaration import Coefficient, Declaration, DeclarationError, Monomial, Term, parse_monomial

REPO = Path(__file__).resolve().parents[2]

# every term a model may have, written out by hand (the grammar's spec), and its monomial
ALLOWED = {
    "y": Monomial(i=1), "v": Monomial(j=1), "y^2": Monomial(i=2), "y*v": Monomial(i=1, j=1), "v^2": Monomial(j=2),
    "y^3": Monomial(i=3), "y^2*v": Monomial(i=2, j=1), "y*v^2": Monomial(i=1, j=2), "v^3": Monomial(j=3),
    "y*|y|": Monomial(i=1, a=1), "v*|v|": Monomial(j=1, b=1),
}


@pytest.mark.parametrize("text", sorted(ALLOWED))
def test_each_allowed_term_parses_to_its_monomial_and_back(text):
    mono = parse_monomial(text)
    assert mono == ALLOWED[text] and mono.text() == text and parse_monomial(mono.text()) == mono


@pytest.mark.parametrize("text, same", [("v * y", "y*v"), ("y*y*y", "y^3"), (" |v| * v ", "v*|v|"),
                                        ("v*v^2", "v^3"), ("y ^ 2", "y^2")])
def test_spellings_of_one_monomial_agree(text, same):
    assert parse_monomial(text) == parse_monomial(same)


@pytest.mark.parametrize("text, why", [
    ("y^4", "powers are 1, 2 or 3"), ("y^2*v^2", "degree 4"), ("y^0", "powers are 1, 2 or 3"),
    ("|y|", "non-smooth terms are"), ("y*|v|", "non-smooth terms are"), ("v^2*|v|", "non-smooth terms are"),
    ("2*y", "not a product"), ("y+v", "not a product"), ("y**3", "not a product"), ("x", "not a product"),
    ("", "not a product"), ("y*", "ends with"), ("__import__('os').system('true')", "not a product"),
    ("sin(y)", "not a product"), ("y^-1", "not a product"), ("|y", "not a product"),
])
def test_what_is_not_a_term_is_refused_in_a_sentence(text, why):
    with pytest.raises(DeclarationError, match=why):
        parse_monomial(text)


def _factor(text, y, v, ay=None, av=None):
    """One factor of the grammar read independently: ``y``, ``v``, ``|y|``, ``|v|``, each maybe ``^n``."""
    base, _, power = text.partition("^")
    x = {"y": y, "v": v, "|y|": sp.Abs(y), "|v|": sp.Abs(v), "ay": ay, "av": av}[base]
    return x ** int(power or 1)


@given(st.lists(st.sampled_from(["y", "v", "y^2", "v^2", "|y|", "|v|", "y^3"]), min_size=1, max_size=4))
def test_the_grammar_is_the_product_of_its_factors(factors):
    # an independent reading: the product of the factors in SymPy, against the parsed monomial's expression,
    # and the rule of which products are terms (smooth of degree 1-3, or y|y|, or v|v|)
    y, v, ay, av = sp.symbols("y v ay av")                # ay, av stand for |y|, |v|, to count their powers
    counted = sp.Mul(*(_factor(f.replace("|y|", "ay").replace("|v|", "av"), y, v, ay, av) for f in factors))
    i, j, a, b = (sp.degree(counted, x) for x in (y, v, ay, av))
    allowed = (a == b == 0 and 1 <= i + j <= 3) or (i, j, a, b) in ((1, 0, 1, 0), (0, 1, 0, 1))
    text = "*".join(factors)
    if not allowed:
        with pytest.raises(DeclarationError):
            parse_monomial(text)
        return
    mono = parse_monomial(text)
    yr, vr = sp.symbols("yr vr", real=True)
    want = sp.Mul(*(_factor(f, yr, vr) for f in factors))
    assert sp.simplify(mono.expr(yr, vr) - want) == 0, text


def test_the_paper_declaration_is_eq5_and_the_emitted_rhs():
    from derive.model import derive_section2
    from generated import model as gen

    d = derive_section2()
    assert all(sp.expand(a - b) == 0 for a, b in zip(decl.PAPER.field(), d.rhs))
    # the emitted evaluator, at random points, is the declared field
    rng = np.random.default_rng(5)
    names = [c.name for c in decl.PAPER.field_coefficients]
    syms = [c.symbol for c in decl.PAPER.field_coefficients]
    state = sp.symbols("y_1 y_2 y_1tau y_2tau t", real=True)
    f = sp.lambdify(list(state) + syms, decl.PAPER.field()[1], "numpy")
    for _ in range(20):
        x = rng.uniform(-2, 2, 5)
        p = dict(zip(names, rng.uniform(-2, 2, len(names))))
        p["feedback_sign"] = rng.choice([-1.0, 1.0])
        p["Omega"] = abs(p["Omega"]) + 0.1
        got = gen.rhs(*x, **p)[1]
        assert got == pytest.approx(f(*x, *p.values()), rel=1e-13, abs=1e-13)


def test_a_mutated_declaration_is_caught_by_the_derivation(monkeypatch):
    # β ẏ³ declared as β ẏ²: Section 2's chain from Eq. (1) must say the declaration is not Eq. (5)
    from derive import model

    terms = tuple(Term(t.coefficient, Monomial(j=2)) if t.coefficient.name == "beta" else t for t in decl.PAPER.terms)
    monkeypatch.setattr(decl, "PAPER", Declaration(decl.PAPER.name, terms))
    with pytest.raises(DerivationError, match="not Eq. \\(5\\)"):
        model.derive_section2.__wrapped__()


def test_ill_formed_declarations_are_refused():
    lam = decl.PAPER.terms[0].coefficient
    with pytest.raises(DeclarationError, match="twice"):
        Declaration("x", (Term(lam, Monomial(i=3)), Term(lam, Monomial(i=1))))
    with pytest.raises(DeclarationError, match="monomial y\\^3 twice"):
        Declaration("x", (Term(lam, Monomial(i=3)), Term(Coefficient("k", sp.Symbol("k"), "k", "k"), Monomial(i=3))))
    with pytest.raises(DeclarationError, match="taken"):
        Declaration("x", (Term(Coefficient("tau", sp.Symbol("tau"), "", ""), Monomial(i=3)),))
    with pytest.raises(DeclarationError, match="no terms"):
        Declaration("x", ())
    with pytest.raises(DeclarationError, match="name"):
        Coefficient("1x", sp.Symbol("x"), "", "")
    with pytest.raises(DeclarationError, match="domain"):
        Coefficient("k", sp.Symbol("k"), "", "", domain="complex")


def test_the_emitted_tables_are_the_declaration():
    from generated import declaration as gen

    tables = decl.PAPER.tables()
    assert tables == {k: getattr(gen, k) for k in gen.__all__}


def test_the_model_its_options_and_the_sweeps_read_the_declared_coefficients():
    from qcar.commands import _common
    from qcar.model import COEFFICIENTS, Model
    import qcar.sweep.kinds  # noqa: F401  (registers the kinds)
    from qcar.sweep import spec

    rows = decl.PAPER.tables()["COEFFICIENTS"]
    assert COEFFICIENTS == tuple(r["name"] for r in rows)
    assert {k: v for k, v in _common._HELP.items()} == {r["option"].replace("-", "_"): r["help"] for r in rows}
    # a domain is enforced where it is declared
    for r in rows:
        bad = {"nonnegative": -1.0, "positive": 0.0, "sign": 0.5}.get(r["domain"])
        if bad is not None:
            with pytest.raises(ValueError, match=r["name"]):
                Model(**{r["name"]: bad})
    # every sweep parameter named like a coefficient has the coefficient's help and axis label
    for kind in spec.KINDS.values():
        for p in kind.params:
            row = next((r for r in rows if r["name"] == p.name), None)
            if row is not None:
                assert p.symbol == row["latex"], (kind.name, p.name)
                assert p.help.startswith(row["help"]) or p.name == "F0", (kind.name, p.name)


def test_derivation_checks_survive_python_O():
    # no bare assert is left in derive/ (python -O removes them), and require() raises under -O
    for path in sorted((REPO / "derive").rglob("*.py")):
        tree = ast.parse(path.read_text())
        assert not [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Assert)], path.name
    out = subprocess.run([sys.executable, "-O", "-c", "from derive.checks import require; require(1 == 2, 'no')"],
                         cwd=REPO, capture_output=True, text=True, timeout=60)
    assert out.returncode == 1 and "DerivationError: no" in out.stderr
