"""The verifier: it says match where the paper is right and differs where it is not."""

import dataclasses

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from derive.printed import by_id
from derive.rederived import Rederived, all_rederived
from derive.symbols import (
    A, C1, C2, F0, M, Omega, Omega0, T, alpha, b1, b2, beta, eps, f, gamma, k1, k2, lam, sfb, t, tau,
)
from derive.verify import judge, mutate


def _status(entry_id, entry=None):
    e = entry or by_id()[entry_id]
    return judge(e, all_rederived().get(e.id))


# Section 2's verdicts, each established without the derivation: Newton's law for a made-up car, integrated
# and evaluated with scipy/numpy, against the printed and the re-derived forms.

_x, _y, _Y1, _Y2 = (sp.Function(n) for n in ("x", "y", "y_1", "y_2"))

# a made-up car, nonlinear enough that every coefficient shows in a few seconds of motion: λy³/y and
# βẏ³/ẏ are about 0.1 at the amplitudes reached (the paper's car, with C1 < 0 and k2 < 0, grows and
# escapes, which would swamp a comparison of trajectories)
CAR = {M: 250.0, k1: 1.6e4, k2: 2.0e6, C1: 400.0, C2: 3000.0, A: 0.03, Omega0: 6.0}
W = (CAR[k1] / CAR[M]) ** 0.5                           # ω, rad/s
CONTROL = {"Kp": 2400.0, "Kd": -500.0, "Td": 0.07}      # a delayed force Kp y(T − Td) + Kd ẏ(T − Td), N


def _newton(T_, x_, xd_, u=0.0):
    """ẍ of the body from Newton's second law, M ẍ = −k1 (x − x0) − Fh + u, x0 = A sin(Ω0 T),
    Fh = k2 (x − x0)³ + C1 (ẋ − ẋ0) + C2 (ẋ − ẋ0)³, u an extra force on the body (N)."""
    c = CAR
    rel = x_ - c[A] * np.sin(c[Omega0] * T_)
    rel_d = xd_ - c[A] * c[Omega0] * np.cos(c[Omega0] * T_)
    fh = c[k2] * rel**3 + c[C1] * rel_d + c[C2] * rel_d**3
    return (-c[k1] * rel - fh + u) / c[M]


def _value(expr, atoms, values):
    """A printed or re-derived expression at a state: function atoms, then symbols, replaced by numbers."""
    e = sp.sympify(expr).xreplace(atoms).subs(sfb, 1)
    e = e.subs({k: v for k, v in values.items() if isinstance(k, sp.Symbol)})
    assert not e.free_symbols and not e.atoms(sp.Derivative, sp.Subs), e
    return float(sp.N(e, 20))


def _residual(eq, atoms, values):
    return _value(eq.lhs - eq.rhs, atoms, values)


def _printed2(key):
    """A Section 2 entry as printed, with the definitions printed beside it (``where``) put in."""
    e = by_id()[key]
    if isinstance(e.printed, tuple):
        return tuple(sp.Eq(c.lhs.subs(e.where), c.rhs.subs(e.where)) for c in e.printed)
    return e.printed.subs(e.where) if e.where else e.printed


def _dimensionless(form):
    """{λ, α, β, Ω, F0} of the made-up car from a tuple of Eq(symbol, expression) (printed Eq. (4) or its
    re-derivation): every component evaluated, and the components naming the same symbol must agree."""
    vals = {}
    for c in sorted(form, key=lambda c: c.lhs != Omega):       # Ω first: F0 = AΩ² needs it
        v = _value(c.rhs, {}, {**CAR, **vals})
        assert c.lhs not in vals or abs(vals[c.lhs] - v) < 1e-12 * abs(v), (c, vals[c.lhs], v)
        vals[c.lhs] = v
    assert set(vals) == {lam, alpha, beta, Omega, F0}
    return vals


def _physical_states(n=5, seed=2):
    """Random states (T, y, ẏ, y(T − Td), ẏ(T − Td)) of the relative motion y = x − x0, SI units."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(0, 3), *rng.uniform(-0.05, 0.05, 2) * (1, 8), *rng.uniform(-0.05, 0.05, 2) * (1, 8))
            for _ in range(n)]


def test_eq1_Fh_eq2_are_newtons_law_for_the_car():
    """Eq. (1) is the model's definition: the check is that the printed and re-derived forms are Newton's
    law with the forces listed beside it, at random states of a made-up car; Fh and Eq. (2) (with the
    definitions printed beside it) are the same law in y = x − x0."""
    red = all_rederived("2")
    xs = {_x(T): "x", sp.diff(_x(T), T): "xd", sp.diff(_x(T), T, 2): "xdd"}
    ys = {_y(T): "y", sp.diff(_y(T), T): "yd", sp.diff(_y(T), T, 2): "ydd"}
    for T_, y_, yd_, _, _ in _physical_states():
        x_ = y_ + CAR[A] * np.sin(CAR[Omega0] * T_)
        xd_ = yd_ + CAR[A] * CAR[Omega0] * np.cos(CAR[Omega0] * T_)
        xdd_ = _newton(T_, x_, xd_)
        ydd_ = xdd_ + CAR[A] * CAR[Omega0] ** 2 * np.sin(CAR[Omega0] * T_)
        num = {"x": x_, "xd": xd_, "xdd": xdd_, "y": y_, "yd": yd_, "ydd": ydd_}
        xat = {k: num[v] for k, v in xs.items()}
        yat = {k: num[v] for k, v in ys.items()}
        force = CAR[M] * xdd_                                 # the scale of the terms of Eq. (1)
        for eq in (_printed2("eq1"), red["eq1"].expr):
            assert abs(_residual(eq, xat, {**CAR, T: T_})) < 1e-12 * abs(force) + 1e-12
            assert abs(_residual(eq, {**xat, sp.diff(_x(T), T, 2): xdd_ * 1.01}, {**CAR, T: T_})) > 1e-4 * abs(force)
        fh = CAR[k2] * y_**3 + CAR[C1] * yd_ + CAR[C2] * yd_**3
        for e in (_printed2("Fh"), red["Fh"].expr):
            assert abs(_value(e, yat, CAR) - fh) < 1e-12 * abs(fh)
        for eq in (_printed2("eq2"), red["eq2"].expr):
            assert abs(_residual(eq, yat, {**CAR, T: T_})) < 1e-12 * (1 + abs(ydd_))
    for key in ("eq1", "Fh", "eq2"):
        v = judge(by_id()[key], red[key])
        assert v.status == "match", (key, v.note)


def _trajectory(accel, t_end, y0, yd0):
    sol = solve_ivp(lambda t_, z: (z[1], accel(t_, z[0], z[1])), (0, t_end), (y0, yd0),
                    rtol=1e-11, atol=1e-13, dense_output=True)
    assert sol.success
    return sol.sol


def _accel_of(eq, params):
    """ÿ(t, y, ẏ) from an Eq. (3)-like equation in y(t), solved for the second derivative."""
    Y, Yd, Ydd = sp.symbols("Y Yd Ydd")
    atoms = {_y(t): Y, sp.diff(_y(t), t): Yd, sp.diff(_y(t), t, 2): Ydd}
    res = (eq.lhs - eq.rhs).xreplace(atoms).subs(sfb, 1).subs(params)
    sol = sp.solve(res, Ydd)
    assert len(sol) == 1
    return sp.lambdify((t, Y, Yd), sol[0], "numpy")


def test_eq3_eq4_the_dimensionless_motion_is_the_physical_motion_in_scaled_time():
    """Eq. (3) with the coefficients of Eq. (4), integrated in t, is the physical motion of Eq. (1) integrated
    in T, at t = ωT: y(t) = x(T) − x0(T). Each coefficient 5 % off moves the trajectory far beyond the
    integration error, so each is pinned by the comparison (printed and re-derived alike)."""
    red = all_rederived("2")
    y0, yd0, T_end = 0.02, 0.0, 4.0
    x_traj = _trajectory(lambda T_, x_, xd_: _newton(T_, x_, xd_), T_end,
                         y0 + 0.0, yd0 + CAR[A] * CAR[Omega0])          # x(0) = y(0) + x0(0), x0(0) = 0
    Ts = np.linspace(0, T_end, 41)
    truth = x_traj(Ts)[0] - CAR[A] * np.sin(CAR[Omega0] * Ts)           # y = x − x0, metres
    printed_pars = _dimensionless(_printed2("eq4"))
    red_pars = _dimensionless(red["eq4"].expr)
    for eq, pars in ((_printed2("eq3"), printed_pars), (red["eq3"].expr, red_pars)):
        sim = _trajectory(_accel_of(eq, pars), W * T_end, y0, yd0 / W)(W * Ts)[0]
        assert np.max(np.abs(sim - truth)) < 1e-8
    for k in printed_pars:                                              # each coefficient matters
        off = _trajectory(_accel_of(_printed2("eq3"), {**printed_pars, k: printed_pars[k] * 1.05}),
                          W * T_end, y0, yd0 / W)(W * Ts)[0]
        assert np.max(np.abs(off - truth)) > 1e-5, k
    for key in ("eq3", "eq4"):
        v = judge(by_id()[key], red[key])
        assert v.status == "match", (key, v.note)


def _dimensionless_states():
    """(atoms of y(t), atoms of y1(t), y2(t), t, τ, y'') at random states of the car with the delayed force:
    the physical ÿ from Newton's law, the derivatives divided by ω, ω² (d/dT = ω d/dt), t = ωT, τ = ωTd."""
    Td = CONTROL["Td"]
    out = []
    for T_, y_, yd_, yq, ydq in _physical_states(seed=5):
        x_ = y_ + CAR[A] * np.sin(CAR[Omega0] * T_)
        xd_ = yd_ + CAR[A] * CAR[Omega0] * np.cos(CAR[Omega0] * T_)
        u = CONTROL["Kp"] * yq + CONTROL["Kd"] * ydq
        ydd_ = _newton(T_, x_, xd_, u) + CAR[A] * CAR[Omega0] ** 2 * np.sin(CAR[Omega0] * T_)
        v = {"y": y_, "y'": yd_ / W, "y''": ydd_ / W**2, "yq": yq, "y'q": ydq / W}
        yat = {_y(t): v["y"], sp.diff(_y(t), t): v["y'"], sp.diff(_y(t), t, 2): v["y''"],
               _y(t - tau): v["yq"], sp.diff(_y(t), t).subs(t, t - tau): v["y'q"]}
        stat = {_Y1(t): v["y"], _Y2(t): v["y'"], sp.diff(_Y1(t), t): v["y'"], sp.diff(_Y2(t), t): v["y''"],
                _Y1(t - tau): v["yq"], _Y2(t - tau): v["y'q"]}
        out.append((yat, stat, W * T_, W * Td, v["y''"]))
    return out


def _gains():
    """The dimensionless gains of the delayed force: divided by M ω² = k1, the unit of force of Eq. (3),
    and the velocity ẏ = ω y'; the delay in units of 1/ω."""
    return {b1: CONTROL["Kp"] / CAR[k1], b2: CONTROL["Kd"] * W / CAR[k1]}


def test_eq5_eq6_eq7_are_newtons_law_with_a_delayed_force():
    """With a delayed force on the body, Eq. (5) (and Eq. (6) with ε = α, γ = β/α, f = F0/α, and its state
    space Eq. (7)) hold at random physical states mapped to t = ωT, printed and re-derived alike; the
    acceleration 1 % off does not satisfy them. (U is the paper's definition of the control; what is
    checked is that it is a delayed force with the gains divided by k1.)"""
    red = all_rederived("2")
    pars = {**_dimensionless(_printed2("eq4")), **_gains()}
    pars.update({eps: pars[alpha], gamma: pars[beta] / pars[alpha], f: pars[F0] / pars[alpha]})
    for yat, stat, t_, tau_, ydd in _dimensionless_states():
        vals = {**pars, t: t_, tau: tau_}
        for key, atoms in (("eq5", yat), ("eq6", yat), ("eq7", stat)):
            for form in (_printed2(key), red[key].expr):
                for eq in (form if isinstance(form, tuple) else (form,)):
                    assert abs(_residual(eq, atoms, vals)) < 1e-11 * (1 + abs(ydd)), key
                wrong = {k: (v * 1.01 if v == ydd else v) for k, v in atoms.items()}
                eqs = form if isinstance(form, tuple) else (form,)
                assert max(abs(_residual(eq, wrong, vals)) for eq in eqs) > 1e-4 * abs(ydd), key
    for key in ("eq5", "eq6", "eq7"):
        v = judge(by_id()[key], red[key])
        assert v.status == "match", (key, v.note)


def test_eq8_the_mangled_b_is_one_over_alpha_not_beta():
    """Eq. (8) for the made-up car: γ and f are the β/α and F0/α that make Eq. (6) Eq. (5) (shown above);
    the component printed 'b' = Mω/C1 is not the car's β of Eq. (4) (which the simulation pins), it is 1/α,
    the factor of the feedback in Eqs. (6)-(7). So the literal reading differs, for the reason named."""
    red = all_rederived("2")
    pars = _dimensionless(_printed2("eq4"))
    truth = {gamma: pars[beta] / pars[alpha], beta: pars[beta], f: pars[F0] / pars[alpha]}
    vals = {**CAR, Omega: pars[Omega], F0: pars[F0]}
    printed = _printed2("eq8")
    got = [(c.lhs, _value(c.rhs, {}, vals)) for c in printed]
    assert [s for s, _ in got] == [gamma, beta, f, f]
    for s, v in got:
        if s != beta:
            assert abs(v - truth[s]) < 1e-12 * abs(v), s
    b_printed = got[1][1]
    assert abs(b_printed - truth[beta]) > 0.5 * truth[beta]             # 5 against 96
    assert abs(b_printed - 1 / pars[alpha]) < 1e-12 * b_printed
    for c in red["eq8"].expr:
        assert abs(_value(c.rhs, {}, vals) - truth[c.lhs]) < 1e-12 * abs(truth[c.lhs])
    v = judge(by_id()["eq8"], red["eq8"])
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
    """The budget is sizes and counts only, so verdicts cannot depend on machine speed or load.

    Worker processes (``multiprocessing``, ``concurrent.futures``) are allowed: each judges whole
    entries with the same code, and the test below checks that they give the serial verdicts.
    """
    import ast
    import inspect

    from derive import verify

    tree = ast.parse(inspect.getsource(verify))
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert not imported & {"signal", "time", "threading", "resource"}
    names = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    names |= {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not names & {"setitimer", "alarm", "SIGALRM", "perf_counter", "monotonic", "SYMBOLIC_SECONDS"}


def test_verdicts_from_worker_processes_are_the_serial_verdicts():
    from derive.verify import verify_all

    red = all_rederived("2")
    serial = [v.as_dict() for v in verify_all("2", rederived=red, workers=1)]
    forked = [v.as_dict() for v in verify_all("2", rederived=red, workers=2)]
    assert forked == serial and len(serial) > 5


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


def test_simplify_starts_from_the_same_random_state_whatever_ran_before(monkeypatch):
    """SymPy's factorisation draws random points; each simplification starts from one seed, and leaves the
    caller's generator as it found it (a half-hour simplification once came from an unlucky prior state)."""
    from sympy.core import random as sympy_random

    from derive import verify

    seen = []
    real = sp.simplify

    def spy(expr, *args, **kwargs):
        seen.append(sympy_random.rng.getstate())
        return real(expr, *args, **kwargs)

    monkeypatch.setattr(verify.sp, "simplify", spy)
    x, y = sp.symbols("x y")
    e = (sp.sin(x) ** 2 * y + sp.cos(x) ** 2 * y - y) / (x + y) + x * y
    results = []
    for prior in (0, 1, 12345):
        sympy_random.rng.seed(prior)
        before = sympy_random.rng.getstate()
        results.append(verify._simplify(e))
        assert sympy_random.rng.getstate() == before
    assert len(seen) == 3 and seen[0] == seen[1] == seen[2]
    assert results[0] == results[1] == results[2] == x * y
