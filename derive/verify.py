"""Judge each printed entry against its re-derivation: symbolically, then numerically.

Two witnesses decide a status:

* **symbolic**: the difference of the two expressions (or the ratio of the two
  equations' residuals ``lhs − rhs``) simplifies to zero (a nonzero factor);
* **numeric**: both sides at random points in 30-digit mpmath arithmetic.

``match`` needs the numeric witness to agree at every point and is marked
``symbolic`` when the symbolic witness also closes (it is attempted only for
expressions of at most ``SYMBOLIC_MAX_OPS`` operations); ``differs`` needs a
numeric counterexample (a failed simplification alone proves nothing), which
is reported with the point and the two values.  ``not-yet-derived`` means no
section module re-derives the entry yet; ``not-comparable`` means the printed
form cannot be judged (an ansatz, a garbled formula), with the reason.

Equations are judged up to rearrangement and a nonzero factor: residuals p
(printed) and d (re-derived) match when p = c·d with c ≠ 0 free of the
entry's ``scale_free_of`` symbols (a pure number by default).  Systems (tuples)
match when every printed component matches some re-derived component and
every re-derived component is matched.

When an entry differs the verifier tries to name the cause: the other
feedback sign, a variant the derivation offers (another reading), a sign
error, a constant factor, or the terms by which the two differ.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field, replace

import mpmath
import sympy as sp
from sympy.core.function import AppliedUndef

from derive.printed import Printed, all_entries
from derive.rederived import Rederived, all_rederived
from derive.symbols import sfb

DPS = 30
POINTS = 4          # base points
VARIATIONS = 3      # variations of the scale-free symbols per base point
REL_TOL = mpmath.mpf("1e-18")
# The symbolic witness is attempted only when both sides are at most this large
# (sympy.count_ops): expanding and cancelling the long Section 5 polynomials can
# take hours, and the 30-digit numeric witness decides the status on its own.
SYMBOLIC_MAX_OPS = 400
SYMBOLIC_SECONDS = 10.0   # and each simplification gets at most this long


@dataclass
class Verdict:
    """The judgement of one entry."""

    id: str
    section: str
    title: str
    status: str
    printed: str = ""
    rederived: str = ""
    note: str = ""
    reading: str = ""
    method: str = ""
    difference: str = ""
    counterexample: dict | None = None
    components: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return {
            "id": self.id, "section": self.section, "title": self.title, "status": self.status,
            "printed": self.printed, "rederived": self.rederived, "note": self.note,
            "reading": self.reading, "method": self.method, "difference": self.difference,
            "counterexample": self.counterexample,
        }


# --------------------------------------------------------------------------
# preparing the two sides

def _items(obj):
    """A printed/re-derived object as a list of ("eq", residual) / ("expr", expr)."""
    if isinstance(obj, (tuple, list, sp.Tuple)):
        out = []
        for o in obj:
            out.extend(_items(o))
        return out
    if isinstance(obj, sp.Equality):
        return [("eq", obj.lhs - obj.rhs)]
    if isinstance(obj, (sp.Rel,)):
        return [("eq", obj.lhs - obj.rhs)]
    return [("expr", sp.sympify(obj))]


def _atoms_to_symbols(exprs):
    """Replace derivatives, Subs and applied functions by real dummy symbols, consistently."""
    mapping = {}
    for cls in (sp.Subs, sp.Derivative, AppliedUndef):
        found = set()
        for e in exprs:
            found |= {a.xreplace(mapping) for a in e.xreplace(mapping).atoms(cls)}
        for i, a in enumerate(sorted(found, key=sp.srepr)):
            if a not in mapping:
                mapping[a] = sp.Symbol(f"_atom{len(mapping)}_{i}", real=True)
        exprs = [e.xreplace(mapping) for e in exprs]
    return exprs, mapping


def _latex(obj) -> str:
    if obj is None:
        return ""
    if isinstance(obj, (tuple, list)):
        return r",\quad ".join(_latex(o) for o in obj)
    try:
        return sp.latex(obj)
    except Exception:  # pragma: no cover - latex printer gaps
        return str(obj)


# --------------------------------------------------------------------------
# numeric witness

def _sample_value(sym, rng, domain):
    if sym in domain:
        lo, hi = domain[sym]
        return mpmath.mpf(lo) + (mpmath.mpf(hi) - mpmath.mpf(lo)) * mpmath.mpf(rng.random())
    mag = mpmath.mpf("0.25") + mpmath.mpf("1.25") * mpmath.mpf(rng.random())
    if sym.is_positive or sym.is_nonnegative:
        return mag
    if sym.is_real:
        return mag if rng.random() < 0.5 else -mag
    return mpmath.mpc(mag * (1 if rng.random() < 0.5 else -1),
                      mpmath.mpf("0.25") + mpmath.mpf(rng.random()))


def _evaluate(expr, point):
    """Value of ``expr`` at ``point`` ({Symbol: mpf}) in DPS digits, or None if undefined."""
    with mpmath.workdps(DPS):
        try:
            if expr.has(sp.Integral):
                val = sp.N(expr.subs(point), DPS)
                val = mpmath.mpc(complex(val)) if val.is_number else None
            else:
                syms = sorted(expr.free_symbols, key=str)
                fn = sp.lambdify(syms, expr, modules="mpmath")
                val = mpmath.mpmathify(fn(*[point[s] for s in syms]))
        except (ZeroDivisionError, ValueError, TypeError, OverflowError):
            return None
        if val is None or not mpmath.isfinite(val):
            return None
        return val


class _Points:
    """Random points for one entry: POINTS base points × VARIATIONS of the scale-free symbols."""

    def __init__(self, key, symbols, domain, free_of):
        import random

        rng = random.Random(zlib.crc32(key.encode()))
        symbols = sorted(symbols, key=str)
        self.groups = []
        for _ in range(POINTS):
            base = {s: _sample_value(s, rng, domain) for s in symbols}
            group = []
            for _ in range(VARIATIONS):
                pt = dict(base)
                for s in symbols:
                    if free_of is None or s in free_of:
                        pt[s] = _sample_value(s, rng, domain)
                group.append(pt)
            self.groups.append(group)


def _close(a, b, tol=None):
    scale = max(mpmath.mpf(1), abs(a), abs(b))
    if tol is not None:
        return abs(a - b) <= tol
    return abs(a - b) <= REL_TOL * scale


INTEGRAL_POINTS = 2  # a side that is an unevaluated Integral costs a 30-digit quadrature per point


def _numeric_expr(p, d, points, tol):
    """Counterexample dict for two expressions, or None when they agree everywhere."""
    evaluated = 0
    groups = points.groups
    if p.has(sp.Integral) or d.has(sp.Integral):
        groups = [g[:1] for g in groups[:INTEGRAL_POINTS]]
    for group in groups:
        for pt in group:
            a, b = _evaluate(p, pt), _evaluate(d, pt)
            if a is None or b is None:
                continue
            evaluated += 1
            if not _close(a, b, tol):
                return {"point": pt, "printed": a, "rederived": b}
    if evaluated == 0:
        raise ValueError("no sample point where both sides are defined")
    return None


def _numeric_eq(p, d, points, free_of):
    """Counterexample for two residuals (p = c d, c ≠ 0), or None when they agree."""
    evaluated = 0
    ratio_all = None
    for group in points.groups:
        ratio_group = None
        for pt in group:
            a, b = _evaluate(p, pt), _evaluate(d, pt)
            if a is None or b is None:
                continue
            evaluated += 1
            tiny_a = abs(a) <= REL_TOL
            tiny_b = abs(b) <= REL_TOL
            if tiny_a and tiny_b:
                continue
            if tiny_a != tiny_b:
                return {"point": pt, "printed": a, "rederived": b}
            ratio = a / b
            ref = ratio_all if free_of is None else ratio_group
            if ref is None:
                if free_of is None:
                    ratio_all = ratio
                else:
                    ratio_group = ratio
            elif not _close(ratio, ref, mpmath.mpf("1e-15") * max(1, abs(ref))):
                return {"point": pt, "printed": a, "rederived": b, "ratio": ratio, "ratio_expected": ref}
    if evaluated == 0:
        raise ValueError("no sample point where both sides are defined")
    return None


# --------------------------------------------------------------------------
# symbolic witness

class _OutOfTime(Exception):
    pass


def _bounded(fn, *args, default=None):
    """``fn(*args)``, or ``default`` if it takes more than ``SYMBOLIC_SECONDS`` (main thread only).

    SymPy is pure Python, so an interval timer can interrupt a runaway
    ``expand``/``cancel``; off the main thread the call runs unbounded.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        return fn(*args)

    def _alarm(signum, frame):
        raise _OutOfTime

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, SYMBOLIC_SECONDS)
    try:
        return fn(*args)
    except _OutOfTime:
        return default
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _simplify(expr):
    """Simplified ``expr``, or None when that takes longer than ``SYMBOLIC_SECONDS``."""
    return _bounded(_simplify_unbounded, expr)


def _simplify_unbounded(expr):
    expr = sp.expand(expr)
    if expr == 0:
        return expr
    expr = sp.cancel(sp.together(expr))
    if expr == 0 or sp.count_ops(expr) > 600:
        return expr
    return sp.simplify(expr)


def _small_enough(p, d) -> bool:
    return sp.count_ops(p) + sp.count_ops(d) <= SYMBOLIC_MAX_OPS


def _symbolic_expr(p, d) -> bool:
    if not _small_enough(p, d):
        return False
    try:
        return _simplify(p - d) == 0
    except Exception:
        return False


def _symbolic_eq(p, d, free_of) -> bool:
    if not _small_enough(p, d):
        return False
    try:
        if _simplify(p - d) == 0 or _simplify(p + d) == 0:
            return True
        ratio = _simplify(p / d)
        forbidden = p.free_symbols | d.free_symbols if free_of is None else set(free_of)
        return ratio != 0 and not (ratio.free_symbols & set(forbidden)) and ratio.is_zero is not True
    except Exception:
        return False


# --------------------------------------------------------------------------
# judging

def _compare(entry: Printed, printed_obj, red_obj, tol):
    """(agrees, symbolic, counterexample, failing index) for two prepared objects."""
    p_items, d_items = _items(printed_obj), _items(red_obj)
    exprs, _ = _atoms_to_symbols([e for _, e in p_items] + [e for _, e in d_items])
    p_exprs, d_exprs = exprs[:len(p_items)], exprs[len(p_items):]
    free_of = entry.scale_free_of
    symbols = set().union(*(e.free_symbols for e in exprs)) if exprs else set()
    points = _Points(entry.id, symbols, dict(entry.domain), None if free_of is None else set(free_of))

    def pair(i, j):
        kind_p, kind_d = p_items[i][0], d_items[j][0]
        if kind_p != kind_d:
            return False, False, {"reason": "one side is an equation, the other an expression"}
        p, d = p_exprs[i], d_exprs[j]
        if kind_p == "eq":
            cx = _numeric_eq(p, d, points, free_of)
            return cx is None, cx is None and _symbolic_eq(p, d, free_of), cx
        cx = _numeric_expr(p, d, points, tol)
        return cx is None, cx is None and tol is None and _symbolic_expr(p, d), cx

    all_symbolic = True
    matched_d = set()
    first_cx, first_bad = None, None
    for i in range(len(p_items)):
        candidates = [i] if len(p_items) == len(d_items) else []
        candidates += [j for j in range(len(d_items)) if j not in candidates]
        found = False
        for j in candidates:
            ok, sym, cx = pair(i, j)
            if ok:
                found = True
                matched_d.add(j)
                all_symbolic &= sym
                break
            if first_cx is None and (j == i or len(d_items) == 1):
                first_cx = cx
        if not found:
            first_bad = i if first_bad is None else first_bad
    if first_bad is None and len(matched_d) < len(d_items):
        missing = [j for j in range(len(d_items)) if j not in matched_d]
        return False, False, {"reason": f"the printed form lacks re-derived component(s) {missing}"}, None
    if first_bad is not None:
        return False, False, first_cx, first_bad
    return True, all_symbolic, None, None


def _fmt_point(cx):
    if not cx:
        return None
    out = {}
    for k, v in cx.items():
        if k == "point":
            out[k] = {str(s): _num(x) for s, x in sorted(v.items(), key=lambda kv: str(kv[0]))}
        elif isinstance(v, (mpmath.mpf, mpmath.mpc)):
            out[k] = _num(v)
        else:
            out[k] = v
    return out


def _num(x):
    x = mpmath.mpmathify(x)
    if isinstance(x, mpmath.mpc) and abs(x.imag) > 0:
        return [float(x.real), float(x.imag)]
    return float(x.real) if isinstance(x, mpmath.mpc) else float(x)


def _difference_note(printed_obj, red_obj, bad_index):
    """Plain words for how two single items differ, and the simplified difference."""
    p_items, d_items = _items(printed_obj), _items(red_obj)
    if bad_index is None or bad_index >= len(p_items) or len(p_items) != len(d_items):
        return "", ""
    (kp, p), (_, d) = p_items[bad_index], d_items[bad_index]
    too_large = ("the two sides differ at the counterexample point (too large for a symbolic difference: "
                 f"over {SYMBOLIC_MAX_OPS} operations or {SYMBOLIC_SECONDS:g} s)", "")
    if not _small_enough(p, d):
        return too_large
    try:
        if kp == "eq":
            for c in (1, -1):
                diff = _simplify(p - c * d)
                if diff != 0:
                    break
        else:
            diff = _simplify(p - d)
        if diff is None:
            return too_large
        if diff == 0:
            return "", ""
        if kp == "expr" and _simplify(p + d) == 0:
            return "sign error: the printed form is the negative of the re-derived one", sp.latex(diff)
        ratio = _simplify(p / d) if d != 0 else None
        if ratio is not None and ratio.is_number and ratio != 1:
            return f"differs by a constant factor {sp.latex(ratio)}", sp.latex(diff)
        terms = sp.Add.make_args(sp.expand(diff))
        label = f"component {bad_index + 1}: " if len(p_items) > 1 else ""
        if len(terms) <= 3:
            return (f"{label}missing or extra term(s): printed − re-derived = ${sp.latex(diff)}$",
                    sp.latex(diff))
        return f"{label}printed − re-derived does not vanish", sp.latex(diff)
    except Exception:
        return "", ""


def judge(entry: Printed, red: Rederived | None) -> Verdict:
    """Judge one printed entry against its re-derivation.

    Parameters
    ----------
    entry : Printed
    red : Rederived or None
        None when no section module re-derives the entry yet.

    Returns
    -------
    Verdict
    """
    v = Verdict(id=entry.id, section=entry.section, title=entry.title, status="",
                printed=_latex(entry.printed), reading=entry.reading)
    if not entry.comparable or entry.printed is None:
        v.status = "not-comparable"
        v.note = entry.reading or "the printed form cannot be judged"
        if red is not None:
            v.rederived = _latex(red.expr)
        return v
    if red is None:
        v.status = "not-yet-derived"
        return v
    v.rederived = _latex(red.expr)
    if not red.comparable:
        v.status = "not-comparable"
        v.note = red.note
        return v
    printed_obj = _substitute(entry.printed, entry.where)
    tol = getattr(red, "tolerance", None)
    default = _substitute(red.expr, {sfb: 1})
    try:
        ok, symbolic, cx, bad = _compare(entry, printed_obj, default, tol)
    except ValueError as exc:
        v.status = "not-comparable"
        v.note = f"numeric witness failed: {exc}"
        return v
    if ok:
        v.status = "match"
        v.method = "symbolic and numeric" if symbolic else "numeric (30 digits, random points)"
        v.note = red.note
        return v
    v.status = "differs"
    v.counterexample = _fmt_point(cx)
    causes = []
    if red.expr is not None and _has(red.expr, sfb):
        other = _substitute(red.expr, {sfb: -1})
        if _compare(entry, printed_obj, other, tol)[0]:
            causes.append("consistent with the opposite feedback sign, U = −(b1 y(t−τ) + b2 ẏ(t−τ)), "
                          "not with Eq. (5) as printed")
    for name, alt in red.variants.items():
        if _compare(entry, printed_obj, _substitute(alt, {sfb: 1}), tol)[0]:
            causes.append(f"matches when {name}")
    words, diff = _difference_note(printed_obj, default, bad)
    if words and not causes:
        causes.append(words)
    v.difference = diff
    v.note = "; ".join(causes + ([red.note] if red.note else []))
    return v


def _has(obj, sym):
    return any(sp.sympify(e).has(sym) for _, e in _items(obj))


def _substitute(obj, mapping):
    if not mapping:
        return obj
    if isinstance(obj, (tuple, list)):
        return tuple(_substitute(o, mapping) for o in obj)
    return sp.sympify(obj).subs(mapping)


def verify_all(section: str | None = None, entries=None, rederived=None) -> list[Verdict]:
    """Judge every printed entry (or those of one section, e.g. "4" or "5.1").

    ``section`` "5" selects 5, 5.1, 5.2 and 5.3.
    """
    entries = all_entries() if entries is None else entries
    rederived = all_rederived(section) if rederived is None else rederived
    out = []
    for e in entries:
        if section is not None and not (e.section == section or e.section.startswith(section + ".")):
            continue
        out.append(judge(e, rederived.get(e.id)))
    return out


def mutate(entry: Printed, printed) -> Printed:
    """A copy of ``entry`` with another printed form (for tests that the verifier can say differs)."""
    return replace(entry, printed=printed)
