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


def test_a_runaway_simplification_is_cut_off_and_the_numeric_witness_decides(monkeypatch):
    import time

    from derive import verify

    monkeypatch.setattr(verify, "SYMBOLIC_SECONDS", 0.2)

    def spin():
        end = time.monotonic() + 30
        while time.monotonic() < end:
            pass
        return "finished"

    t = time.monotonic()
    assert verify._bounded(spin, default="cut") == "cut"
    assert time.monotonic() - t < 5
    assert verify._bounded(lambda: 42) == 42
    # too large for the symbolic witness: False (not attempted), never an exception
    big = sum(sp.Symbol(f"x{i}") ** 2 for i in range(300))
    assert verify._symbolic_expr(big, big + 1) is False
