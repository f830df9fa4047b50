"""The verifier: it says match where the paper is right and differs where it is not."""

import dataclasses

import sympy as sp

from derive.printed import by_id
from derive.rederived import Rederived, all_rederived
from derive.symbols import b1, b2, lam, tau, t
from derive.verify import judge, mutate, verify_all


def _status(entry_id, entry=None):
    e = entry or by_id()[entry_id]
    return judge(e, all_rederived().get(e.id))


def test_section2_statuses():
    got = {v.id: v.status for v in verify_all("2")}
    assert got == {"eq1": "match", "Fh": "match", "eq2": "match", "eq3": "match", "eq4": "match",
                   "eq5": "match", "eq6": "match", "eq7": "match", "eq8": "differs"}


def test_eq8_names_the_mislabelled_coefficient():
    v = _status("eq8")
    assert v.status == "differs" and "1/α" in v.note
    assert v.counterexample and "point" in v.counterexample


def test_mutated_coefficient_flips_to_differs():
    e = by_id()["eq3"]
    assert _status("eq3").status == "match"
    bad = mutate(e, e.printed.subs(lam, 2 * lam))
    v = judge(bad, all_rederived()["eq3"])
    assert v.status == "differs" and v.counterexample is not None


def test_flipped_feedback_sign_is_recognised():
    e = by_id()["eq5"]
    flipped = mutate(e, e.printed.subs({b1: -b1, b2: -b2}))
    v = judge(flipped, all_rederived()["eq5"])
    assert v.status == "differs"
    assert "opposite feedback sign" in v.note


def test_a_dropped_term_is_named():
    e = by_id()["eq5"]
    lhs, rhs = e.printed.lhs, e.printed.rhs
    dropped = mutate(e, sp.Eq(lhs, rhs - b1 * sp.Function("y")(t - tau)))
    v = judge(dropped, all_rederived()["eq5"])
    assert v.status == "differs" and "term" in v.note


def test_equations_match_up_to_a_factor():
    e = by_id()["eq3"]
    scaled = mutate(e, sp.Eq(3 * e.printed.lhs, 3 * e.printed.rhs))
    assert judge(scaled, all_rederived()["eq3"]).status == "match"


def test_not_yet_derived_and_not_comparable():
    e = by_id()["eq3"]
    assert judge(e, None).status == "not-yet-derived"
    assert judge(dataclasses.replace(e, comparable=False), all_rederived()["eq3"]).status == "not-comparable"
    assert judge(e, Rederived(e.printed, comparable=False)).status == "not-comparable"


def test_every_numbered_equation_is_in_the_registry():
    ids = set(by_id())
    assert {f"eq{i}" for i in range(1, 33)} <= ids


# --------------------------------------------------------------------------
# the symbolic witness's deterministic budget

def test_verifier_uses_no_clock_signal_or_thread():
    """The budget is sizes and counts only, so verdicts cannot depend on machine speed or load."""
    import ast
    import inspect

    from derive import verify

    tree = ast.parse(inspect.getsource(verify))
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert not imported & {"signal", "time", "threading", "multiprocessing", "concurrent", "resource"}
    names = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    names |= {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not names & {"setitimer", "alarm", "SIGALRM", "perf_counter", "monotonic", "SYMBOLIC_SECONDS"}


def _random_expressions(n=60, seed=3):
    """Small random trees of sums, products, powers, radicals, exp, sin and quotients."""
    import random

    rng = random.Random(seed)
    xs = sp.symbols("x0:5")

    def tree(depth):
        if depth == 0 or rng.random() < 0.25:
            return rng.choice(xs + (sp.Integer(rng.randint(1, 3)),))
        kind = rng.choice(["add", "add", "mul", "pow", "neg", "rad", "exp", "sin", "div"])
        if kind == "add":
            return sp.Add(*[tree(depth - 1) for _ in range(rng.randint(2, 3))])
        if kind == "mul":
            return sp.Mul(*[tree(depth - 1) for _ in range(rng.randint(2, 3))])
        if kind == "pow":
            return tree(depth - 1) ** rng.randint(2, 4)
        if kind == "neg":
            return tree(depth - 1) ** -rng.randint(1, 2)
        if kind == "rad":
            return tree(depth - 1) ** sp.Rational(rng.choice([1, 3, 5]), 2)
        if kind == "exp":
            return sp.exp(tree(depth - 1))
        if kind == "sin":
            return sp.sin(tree(depth - 1))
        return tree(depth - 1) / tree(depth - 1)

    return [tree(4) for _ in range(n)]


def test_expansion_bound_is_pure_and_bounds_the_expansion():
    from derive.verify import expansion_bound

    for e in _random_expressions():
        terms, size = expansion_bound(e)
        assert expansion_bound(e) == (terms, size)          # the same answer twice
        assert expansion_bound(sp.sympify(sp.srepr(e))) == (terms, size)   # and for a rebuilt copy
        x = sp.expand(e)
        assert len(sp.Add.make_args(x)) <= terms, e
        # every symbol occurrence of the expansion is one of the factors the size counts
        assert sum(1 for a in sp.preorder_traversal(x) if a.is_Symbol) <= size, e


def test_known_expansion_bounds():
    from math import comb

    from derive.verify import expansion_bound

    a, b, c, d = sp.symbols("a b c d")
    assert expansion_bound((a + b) * (c + d))[0] == 4
    assert expansion_bound((a + b + c) ** 4)[0] == comb(6, 4)            # C(k + n − 1, n)
    assert expansion_bound(1 / (a + b) ** 3 + c)[0] == 2                  # a denominator is one term
    assert expansion_bound(sp.sin((a + b) ** 9))[0] == 1                  # arguments are bounded inside
    assert expansion_bound(sp.sin((a + b) ** 9))[1] > expansion_bound(sp.sin(a + b))[1]


def test_a_huge_power_is_refused_by_the_bound_without_being_expanded(monkeypatch):
    from derive import verify

    s = sum(sp.symbols("a0:10"))
    huge = s**50                                        # C(59, 50) ≈ 1.3e10 terms if expanded
    terms, size = verify.expansion_bound(huge)
    assert terms == 12565671261 and size > verify.EXPAND_MAX_SIZE

    def no_expand(*args, **kwargs):
        raise AssertionError("expand was called on an expression over budget")

    other = (2 * s) ** 50 / 2**50 + 1                  # huge − other does not cancel on construction
    monkeypatch.setattr(verify.sp, "expand", no_expand)
    assert verify._simplify(huge - other) is None        # over budget: no symbolic answer
    assert verify._symbolic_expr(huge, other) is False
    words, diff = verify._difference_note(huge, other, 0)
    assert "too large for a symbolic difference" in words and str(verify.EXPAND_MAX_SIZE) in words
    assert " s)" not in words and diff == ""


def test_a_cancellation_over_budget_is_refused_without_cancelling(monkeypatch):
    """Few small terms, but together's common denominator would be enormous."""
    from derive import verify

    xs, ys = sp.symbols("x0:9"), sp.symbols("y0:9")
    e = sum(1 / (x + y + 1) ** 4 for x, y in zip(xs, ys))
    assert verify.expansion_bound(e)[1] <= verify.EXPAND_MAX_SIZE

    def no_cancel(*args, **kwargs):
        raise AssertionError("cancel was called over budget")

    monkeypatch.setattr(verify.sp, "cancel", no_cancel)
    assert verify._simplify(e) is None


def test_simplify_is_skipped_with_too_many_generators(monkeypatch):
    from derive import verify

    xs = sp.symbols(f"x0:{verify.SIMPLIFY_MAX_GENERATORS + 1}")
    e = sum(sp.sin(x) ** 2 for x in xs) + sum(sp.cos(x) ** 2 for x in xs[:2])

    def no_simplify(*args, **kwargs):
        raise AssertionError("simplify was called over budget")

    monkeypatch.setattr(verify.sp, "simplify", no_simplify)
    out = verify._simplify(e)
    assert out is not None and sp.expand(out - e) == 0    # the cancelled form, not simplified


def test_the_budgeted_simplification_is_deterministic():
    from derive import verify

    a, b, t = sp.symbols("a b t", real=True)
    e = (a + b) ** 3 / (a**2 - b**2) - (a + b) ** 2 / (a - b) + sp.sin(t) ** 2 + sp.cos(t) ** 2
    first = verify._simplify(e)
    assert first == 1 and verify._simplify(e) == first


def _synthetic(printed, rederived):
    from derive.printed import Printed

    entry = Printed(id="synthetic", section="2", title="a power too large to expand", printed=printed)
    return entry, Rederived(rederived)


def test_over_budget_entries_are_judged_by_the_numeric_witness_and_a_mutation_differs():
    s = sum(sp.symbols("a0:8"))
    big = s**12                                         # expands to 50 388 terms: over budget
    entry, red = _synthetic(big, (2 * s) ** 12 / 4096)
    v = judge(entry, red)
    assert v.status == "match" and v.method.startswith("numeric")
    bad = judge(mutate(entry, big * sp.Rational(4097, 4096)), red)
    assert bad.status == "differs" and bad.counterexample is not None
    assert "too large for a symbolic difference" in bad.note
