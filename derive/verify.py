"""Judge each printed entry against its re-derivation: symbolically, then numerically.

Two witnesses decide a status:

* **symbolic**: the difference of the two expressions (or the ratio of the two
  equations' residuals ``lhs − rhs``) simplifies to zero (a nonzero factor);
* **numeric**: both sides at random points in 30-digit mpmath arithmetic.

``match`` needs the numeric witness to agree at every point and is marked
``symbolic`` when the symbolic witness also closes; ``differs`` needs a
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

The symbolic witness runs within a deterministic budget, so that a verdict,
its method and its note are the same on every machine and under any load:
it is attempted for sides of at most ``SYMBOLIC_MAX_OPS`` operations, and each
``expand`` / ``cancel`` only when :func:`expansion_bound`, computed from the
expression tree before the step, keeps its result within ``EXPAND_MAX_SIZE`` /
``CANCEL_MAX_SIZE`` leaves; ``simplify`` only below ``SIMPLIFY_MAX_OPS``
operations and ``SIMPLIFY_MAX_GENERATORS`` generators.  No clock, signal or
thread is involved.  SymPy's multivariate factorisation (Wang's algorithm, reached
from ``simplify`` through ``trigsimp`` and ``factor``) draws random evaluation
points from SymPy's own generator, whose state depends on whatever ran before in
the process; every simplification here starts from one fixed seed
(``derive.parallel.fixed_sympy_seed``), so its path, and so its time, depends on the
expression alone — not on the order of tests or entries (an unlucky state once
turned a 2-second simplification into a half-hour one).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field, replace
from math import comb

import mpmath
import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.polys.polyerrors import PolificationFailed
from sympy.polys.polytools import parallel_poly_from_expr

from derive.parallel import fixed_sympy_seed as _fixed_sympy_seed
from derive.printed import Printed, all_entries
from derive.rederived import Rederived, all_rederived
from derive.symbols import sfb

DPS = 30
POINTS = 4          # base points
VARIATIONS = 3      # variations of the scale-free symbols per base point
REL_TOL = mpmath.mpf("1e-18")

# The symbolic witness works within a deterministic budget: sizes and operation counts of the
# expressions, never wall-clock time, so an entry gets the same verdict, method and note on any
# machine under any load. The 30-digit numeric witness decides the status on its own; the budget
# decides only whether a symbolic proof (or a simplified difference) is attempted. The limits come
# from the sizes of every simplification `qcar verify` attempts (SymPy 1.14, 140 of them): each
# limit lies between the largest input that is done in a few seconds and the smallest that takes
# tens of seconds or more.
SYMBOLIC_MAX_OPS = 400
"""The symbolic witness is attempted only for sides of at most this many operations together
(``sympy.count_ops``)."""
EXPAND_MAX_SIZE = 150_000
"""``expand`` is refused when :func:`expansion_bound` puts its result above this size. The largest
bound ``qcar verify`` meets below it is 55 354 (the difference of the two sides of
Fcritical_primary, Eq. (25) with the printed r_c: expand, together and cancel take 2.5 s); the
smallest above it, 1 119 536 (their ratio), takes 17 s and yields no simplified form."""
CANCEL_MAX_SIZE = 1_000_000
"""``cancel`` is refused when the expansions of the numerator and denominator of ``together``'s
result are bounded above by more than this size together. The largest met below it is 303 232
(p_subharmonic, cancelled in 2 s); the smallest above, about 4·10¹⁰ (the ratio of the two sides
of Eq. (32)), runs for more than 40 s, and eq30's (3·10¹⁷) for more than 3 minutes."""
SIMPLIFY_MAX_OPS = 600
"""``simplify`` is skipped, the cancelled form being the answer, above this many operations…"""
SIMPLIFY_MAX_GENERATORS = 13
"""… or above this many polynomial generators (symbols, function values, radicals) of the
cancelled numerator and denominator: with at most 11 it takes up to 3 s, with the 15 of Section
4's eq13/eq14 differences (hyperbolic functions of πΩ, √(−1/λ), |λ|, √2, π) 15–22 s, for a form
that stays nonzero."""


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
                expr = expr.subs(point)
                expr = expr.xreplace({i: _quadrature(i) for i in expr.atoms(sp.Integral)})
                val = sp.N(expr, DPS)
                # all DPS digits (complex() would round to double precision)
                val = mpmath.mpc(*(mpmath.mpf(str(x)) for x in val.as_real_imag())) if val.is_number else None
            else:
                syms = sorted(expr.free_symbols, key=str)
                fn = sp.lambdify(syms, expr, modules="mpmath")
                val = mpmath.mpmathify(fn(*[point[s] for s in syms]))
        except (ZeroDivisionError, ValueError, TypeError, OverflowError):
            return None
        if val is None or not mpmath.isfinite(val):
            return None
        return val


def _quadrature(integral):
    """A definite integral over one variable, its other symbols given numbers, by mpmath's tanh-sinh
    quadrature of the lambdified integrand in DPS digits (``sympy.N`` substitutes into the integrand
    symbolically at every node: ten times slower, to the same digits); others are left to ``sympy.N``."""
    if len(integral.limits) != 1 or len(integral.limits[0]) != 3 or integral.free_symbols:
        return integral
    var, lo, hi = integral.limits[0]
    f = sp.lambdify(var, integral.function, modules="mpmath")
    a, b = (mpmath.inf if x == sp.oo else -mpmath.inf if x == -sp.oo else mpmath.mpf(str(sp.N(x, DPS)))
            for x in (lo, hi))
    val = mpmath.quad(f, [a, b])
    return sp.Float(val.real, DPS) if mpmath.im(val) == 0 else sp.Float(val.real, DPS) + sp.I * sp.Float(val.imag, DPS)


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

def expansion_bound(expr) -> tuple[int, int]:
    """Upper bounds on the size of ``sympy.expand(expr)``, from the tree, without expanding.

    Parameters
    ----------
    expr : sympy.Basic

    Returns
    -------
    (terms, size) : (int, int)
        ``terms`` bounds the number of top-level terms of the expansion; ``size`` bounds its
        number of factors counted with multiplicity (x**3 is three, numerical coefficients are
        not counted), including those inside denominators, radicals and function arguments,
        which ``expand`` expands too.

    Notes
    -----
    Terms multiply in a product and add in a sum; a positive integer power n of a k-term base
    has at most C(k + n − 1, n) terms (the multisets of n of its terms); a negative power is one
    term whose denominator is such an expansion; a rational power p/q > 1 expands its integer
    part and keeps the radical in every term; an integral is split over the terms of its
    integrand; other functions and powers are one term with their arguments expanded (and
    b**(x + y) split into b**x b**y). Like terms are never merged, so neither bound is below
    the truth. Computing the bound costs one pass over the tree (shared subtrees once).
    """
    memo: dict = {}

    def bound(e):
        if e in memo:
            return memo[e]
        if not isinstance(e, sp.Basic) or e.is_Atom or not e.args:
            out = (1, 1)
        elif e.is_Add:
            parts = [bound(a) for a in e.args]
            out = (sum(t for t, _ in parts), sum(s for _, s in parts))
        elif e.is_Mul:
            parts = [bound(a) for a in e.args]
            terms = 1
            for t, _ in parts:
                terms *= t
            # each product term takes one term of every factor, so the factors of factor i's
            # terms occur terms / t_i times in all
            out = (terms, sum(s * (terms // t) for t, s in parts))
        elif e.is_Pow:
            out = _pow_bound(bound(e.base), e.exp, bound)
        elif isinstance(e, (sp.Integral, sp.Sum)):
            t, s = bound(e.function)
            limits = sum(bound(x)[1] for lim in e.limits for x in lim)
            out = (t, s + t * (1 + limits))
        elif isinstance(e, sp.exp):             # exp(x + y) -> exp(x) exp(y)
            t, s = bound(e.args[0])
            out = (1, t + s)
        elif isinstance(e, sp.log):             # log(x y**2) -> log(x) + 2 log(y)
            s = bound(e.args[0])[1]
            out = (s, 2 * s)
        else:
            out = (1, 1 + sum(bound(a)[1] for a in e.args))
        memo[e] = out
        return out

    return bound(sp.sympify(expr))


def _pow_bound(base, exp, bound):
    """``expansion_bound`` of base**exp from the bound of the base."""
    tb, sb = base
    if exp.is_Rational and abs(exp.p) >= exp.q:
        n = abs(exp.p) // exp.q
        terms = comb(tb + n - 1, n)
        # by symmetry each base term occurs n·terms/tb times among the multisets
        size = -(-sb * n * terms // tb)
        if exp.q != 1:                          # the radical base**(r/q) rides on every term
            size += terms * (sb + 2)
        if exp.p > 0:
            return terms, size
        return 1, size + 1                      # 1/(expanded base**n)
    # b**(x1 + … + xk) -> Π b**xj, and (f1 … fm)**x -> Π fi**x: at most sb·k + k·sb + m·se
    # factors for k ≤ te exponent terms and m ≤ sb base factors
    te, se = bound(exp)
    return 1, (sb + 1) * (2 * te + se + 1)


def _generators(expr) -> int:
    """Number of polynomial generators of a rational function's numerator and denominator."""
    num, den = sp.fraction(expr)
    try:
        _, opt = parallel_poly_from_expr([num, den])
    except PolificationFailed:
        return len(expr.free_symbols)
    return len(opt.gens)


def _simplify(expr):
    """``expr`` expanded, cancelled and simplified, each step within its budget, from a fixed random seed.

    Returns
    -------
    sympy.Expr or None
        None when ``expand`` or ``cancel`` is over budget (``EXPAND_MAX_SIZE``,
        ``CANCEL_MAX_SIZE``); the cancelled form when only ``simplify`` is
        (``SIMPLIFY_MAX_OPS``, ``SIMPLIFY_MAX_GENERATORS``).
    """
    with _fixed_sympy_seed():
        return _simplify_steps(expr)


def _simplify_steps(expr):
    if expansion_bound(expr)[1] > EXPAND_MAX_SIZE:
        return None
    expr = sp.expand(expr)
    if expr == 0:
        return expr
    expr = sp.together(expr)
    num, den = sp.fraction(expr)
    if expansion_bound(num)[1] + expansion_bound(den)[1] > CANCEL_MAX_SIZE:
        return None
    expr = sp.cancel(expr)
    if expr == 0 or sp.count_ops(expr) > SIMPLIFY_MAX_OPS or _generators(expr) > SIMPLIFY_MAX_GENERATORS:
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
                 f"over {SYMBOLIC_MAX_OPS} operations, or its expansion bounded above by more than "
                 f"{EXPAND_MAX_SIZE} leaves, or its cancellation by more than {CANCEL_MAX_SIZE})", "")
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
        few_terms = (expansion_bound(diff)[1] <= EXPAND_MAX_SIZE
                     and len(sp.Add.make_args(sp.expand(diff))) <= 3)
        label = f"component {bad_index + 1}: " if len(p_items) > 1 else ""
        if few_terms:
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


_JOBS: tuple = ()   # (entries, rederived) for forked workers, set just before the pool starts


def _judge_index(i: int) -> Verdict:
    entries, rederived = _JOBS
    return judge(entries[i], rederived.get(entries[i].id))


def verify_all(section: str | None = None, entries=None, rederived=None, *, workers: int = 1,
               progress=None) -> list[Verdict]:
    """Judge every printed entry (or those of one section, e.g. "4" or "5.1").

    ``section`` "5" selects 5, 5.1, 5.2 and 5.3.  With ``workers`` > 1 the entries
    are judged in that many forked worker processes (each verdict depends only on
    its entry, so the list is the same in any order of completion); ``progress``
    is called with each entry's id as its verdict arrives.
    """
    global _JOBS
    entries = all_entries() if entries is None else entries
    rederived = all_rederived(section) if rederived is None else rederived
    chosen = [e for e in entries
              if section is None or e.section == section or e.section.startswith(section + ".")]
    workers = max(1, min(int(workers), len(chosen)))
    if workers == 1:
        out = []
        for e in chosen:
            out.append(judge(e, rederived.get(e.id)))
            if progress is not None:
                progress(e.id)
        return out
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    _JOBS = (chosen, rederived)
    # Section 5's entries first: they are nine tenths of the judging time (p_subharmonic alone 11 s of 56
    # on this machine), so started last they would leave one worker finishing alone
    order = sorted(range(len(chosen)), key=lambda i: not chosen[i].section.startswith("5"))
    try:
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork")) as pool:
            futures = {pool.submit(_judge_index, i): i for i in order}
            results = [None] * len(chosen)
            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                if progress is not None:
                    progress(chosen[i].id)
    finally:
        _JOBS = ()
    return results


def mutate(entry: Printed, printed) -> Printed:
    """A copy of ``entry`` with another printed form (for tests that the verifier can say differs)."""
    return replace(entry, printed=printed)
