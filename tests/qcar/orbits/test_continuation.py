"""Pseudo-arclength continuation: folds where the number of orbits changes, forward against backward,
bifurcations located to 1e-8 in the parameter, isolas closed, refusals."""

import numpy as np
import pytest

from qcar import resonance as theory
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits import continue_orbit, floquet_multipliers, frequency_response, solve_orbit
from qcar.orbits.continuation import switch_branch
from qcar.orbits.fourier import ConvergenceFailure, _Collocation
from qcar.studies.resonance import figure_model, scaled

EPS = 0.02


@pytest.fixture(scope="module")
def bistable():
    """A primary response with two folds: the figure model with β = 0 scaled by ε = 0.02, F0 = 2 F_c (theory)."""
    base = figure_model(0.4, beta=0.0)
    fc = theory.critical_force("primary", base)
    m = scaled(base, "primary", EPS).replace(F0=2 * EPS * fc.F_critical)
    lo, hi = 1 + EPS * (fc.sigma - 1.6), 1 + EPS * (fc.sigma + 1.0)
    start = solve_orbit(m.replace(Omega=lo))
    branch = continue_orbit(start, "Omega", lo, hi, points=40)
    return m, lo, hi, branch


def _distinct_orbits_near(model, centre, direction, radii):
    """Distinct orbits Newton's method reaches from centre ± r·direction (collocation on centre's grid)."""
    found = []
    for r in radii:
        for sgn in (1, -1):
            try:
                orb = solve_orbit(model, centre.values + sgn * r * direction, tol=1e-8)
            except ConvergenceFailure:
                continue
            if all(np.max(np.abs(orb.resampled(centre.nodes).values - o)) > 1e-7 for o in found):
                found.append(orb.resampled(centre.nodes).values)
    return found


def test_two_folds_and_the_count_of_orbits_changes_at_each(bistable):
    m, lo, hi, branch = bistable
    folds = [bp for bp in branch.bifurcations if bp.bifurcation == "fold"]
    assert len(folds) == 2 and branch.end == "range"
    for fold in folds:
        orbit = fold.orbit
        # a real multiplier at +1 (the fold of a forced orbit), the tangent vertical
        fl = floquet_multipliers(orbit, tol=1e-12)
        assert np.min(np.abs(fl.multipliers - 1)) < 1e-7
        assert abs(fold.tangent_parameter) < 1e-6
        # null vector of the collocation Jacobian: the direction in which the two orbits separate
        J = _Collocation(orbit.model, 1, orbit.nodes).jacobian(orbit.values)
        V = np.linalg.svd(J)[2][-1].reshape(2, -1)
        V /= np.max(np.abs(V))
        # the side on which the branch lies (the sign of the curvature) has two orbits near the fold,
        # the other side none: 1e-7 from the located fold, in units of the range
        i = branch.points.index(fold)
        side = np.sign(branch.points[i - 1].parameter - fold.parameter)
        delta = 1e-7 * (hi - lo)
        radii = np.sqrt(delta) * np.array([0.3, 1.0, 3.0, 10.0])
        two = _distinct_orbits_near(m.replace(Omega=fold.parameter + side * delta), orbit, V, radii)
        none = _distinct_orbits_near(m.replace(Omega=fold.parameter - side * delta), orbit, V, radii)
        near = [o for o in two if np.max(np.abs(o - orbit.values)) < 1e-2]
        assert len(near) == 2
        assert not [o for o in none if np.max(np.abs(o - orbit.values)) < 1e-2]


def test_folds_approach_multiple_scales_at_order_eps(bistable):
    """The folds in σ = (Ω − 1)/ε against the theory's: the difference halves with ε."""
    base = figure_model(0.4, beta=0.0)
    fc = theory.critical_force("primary", base)
    ms = np.array(sorted(d["sigma"] for d in theory.saddle_nodes("primary", base.replace(F0=2 * fc.F_critical),
                                                                     fc.sigma - 1.6, fc.sigma + 1.0)))
    errors = []
    for eps in (EPS, EPS / 2):
        if eps == EPS:
            branch = bistable[3]
        else:
            m = scaled(base, "primary", eps).replace(F0=2 * eps * fc.F_critical)
            lo, hi = 1 + eps * (fc.sigma - 1.6), 1 + eps * (fc.sigma + 1.0)
            branch = continue_orbit(solve_orbit(m.replace(Omega=lo)), "Omega", lo, hi, points=40)
        exact = np.array(sorted((bp.parameter - 1) / eps for bp in branch.bifurcations if bp.bifurcation == "fold"))
        errors.append(np.abs(exact - ms))
    ratio = errors[0] / errors[1]
    assert np.all((1.6 < ratio) & (ratio < 2.5)), ratio


def test_forward_and_backward_give_the_same_branch(bistable):
    m, lo, hi, branch = bistable
    end = branch.points[-1].orbit
    back = continue_orbit(end, "Omega", lo, hi, direction=-1, points=40)
    assert back.end == "range"
    f_fold = sorted(bp.parameter for bp in branch.bifurcations)
    b_fold = sorted(bp.parameter for bp in back.bifurcations)
    np.testing.assert_allclose(b_fold, f_fold, atol=1e-9 * (hi - lo))
    # every backward point, solved again at its Ω from the nearest forward orbit, is the same orbit
    fwd = [(bp.parameter, bp.orbit.amplitude("primary"), bp.orbit) for bp in branch.points]
    checked = 0
    for bp in back.points[::5]:
        if min(abs(bp.parameter - f) for f in f_fold) < 0.02 * (hi - lo):
            continue                          # natural-parameter Newton is ill-posed at a fold
        a = bp.orbit.amplitude("primary")
        _, _, near = min(fwd, key=lambda x: abs(x[0] - bp.parameter) / (hi - lo) + abs(x[1] - a))
        again = solve_orbit(bp.orbit.model, near.resampled(bp.orbit.nodes))
        assert np.max(np.abs(again.resampled(bp.orbit.nodes).values - bp.orbit.values)) < 1e-9
        checked += 1
    assert checked >= 5


@pytest.fixture(scope="module")
def section4():
    """The paper's car without feedback at Ω = 0.8, continued in F0 from rest: a torus bifurcation (the
    self-excited small orbit is stabilised), a symmetry-breaking pitchfork, and on the asymmetric branch
    born there, a period doubling."""
    m = Model(Omega=0.8, feedback_sign=-1)
    sym = continue_orbit(solve_orbit(m), "F0", 0.0, 0.5, points=30)
    sb = next(bp for bp in sym.bifurcations if bp.bifurcation == "symmetry-breaking")
    asym = switch_branch(sb, "F0", 0.0, 0.5, points=30, stop=("period-doubling",))
    return m, sym, asym


def test_torus_symmetry_breaking_and_period_doubling_are_detected(section4):
    m, sym, asym = section4
    kinds = [bp.bifurcation for bp in sym.bifurcations]
    assert kinds == ["torus", "symmetry-breaking"]
    torus, sb = sym.bifurcations
    m_t = floquet_multipliers(torus.orbit, tol=1e-12).multipliers
    pair = m_t[np.argmin(np.abs(np.abs(m_t) - 1))]
    assert abs(abs(pair) - 1) < 1e-9 and abs(pair.imag) > 0.1      # a complex pair on the unit circle
    m_s = floquet_multipliers(sb.orbit, tol=1e-12).multipliers
    assert np.min(np.abs(m_s - 1)) < 1e-9 and abs(sb.tangent_parameter) > 0.1   # +1, but no turning point
    pd = asym.bifurcations[-1]
    assert pd.bifurcation == "period-doubling" and asym.end == "stop: period-doubling"
    m_p = floquet_multipliers(pd.orbit, tol=1e-12).multipliers
    assert np.min(np.abs(m_p + 1)) < 1e-9
    # stability as the multipliers say: unstable before the torus point, stable between it and the pitchfork
    before = [bp for bp in sym.points if bp.parameter < torus.parameter - 1e-3]
    between = [bp for bp in sym.points if torus.parameter + 1e-3 < bp.parameter < sb.parameter - 1e-3]
    assert before and not any(bp.stable for bp in before)
    assert between and all(bp.stable for bp in between)


def test_bifurcations_are_located_to_1e8_under_refinement(section4):
    """The located parameters do not move by 1e-8 when the orbit is resolved to 1e-11 instead of 1e-8."""
    m, sym, asym = section4
    fine = continue_orbit(solve_orbit(m), "F0", 0.0, 0.5, points=30, tol=1e-11)
    coarse = [bp.parameter for bp in sym.bifurcations]
    np.testing.assert_allclose([bp.parameter for bp in fine.bifurcations], coarse, atol=1e-8)
    sb = next(bp for bp in fine.bifurcations if bp.bifurcation == "symmetry-breaking")
    pd_fine = switch_branch(sb, "F0", 0.0, 0.5, points=30, stop=("period-doubling",), tol=1e-11).bifurcations[-1]
    assert abs(pd_fine.parameter - asym.bifurcations[-1].parameter) < 1e-8


def test_subharmonic_isola_is_found_and_closes():
    """Fig. 18 at ε = 0.01: the subharmonic orbits form an isola, seeded from multiple scales, that closes."""
    eps = 0.01
    m = scaled(figure_model(1.52), "subharmonic", eps)
    resp = frequency_response(m, "subharmonic", 3 + 0.7 * eps, 3 + 1.15 * eps, simulate=0, seeds=9)
    isolas = [b for b in resp.branches if b.closed]
    assert len(isolas) == 1 and isolas[0].points[0].orbit.multiple == 3
    folds = sorted((bp.parameter - 3) / eps for bp in isolas[0].bifurcations if bp.bifurcation == "fold")
    theirs = sorted(d["sigma"] for d in theory.saddle_nodes("subharmonic", figure_model(1.52), 0.7, 1.15,
                                                               omega="resonant"))
    assert len(folds) == 2 and np.max(np.abs(np.array(folds) - theirs)) < 0.05
    # the trivial (2π/Ω-periodic) branch is there too, with zero Ω/3 amplitude
    assert any(b.points[0].orbit.multiple == 1 for b in resp.branches)


@pytest.mark.parametrize("args,word", [(("Omega", 1.2, 1.1), "LO < HI"), (("Omega", -1.0, 2.0), "Omega > 0"),
                                       (("tau", -0.5, 1.0), "tau >= 0"), (("F0", float("nan"), 1.0), "finite"),
                                       (("feedback_sign", -1.0, 1.0), "parameter must be"), (("F0", 0.3, 0.5), "outside")])
def test_refusals(args, word):
    orb = solve_orbit(figure_model(0.4).replace(Omega=1.0))
    with pytest.raises(InputError, match=word):
        continue_orbit(orb, *args)


@pytest.mark.parametrize("parameter,lo,hi", [("Omega", 0.9, 1.3), ("F0", 0.1, 0.4), ("tau", 0.3, 0.9),
                                             ("b1", 0.1, 0.5), ("b2", 0.5, 1.0)])
def test_continuation_in_each_coefficient_stays_on_solutions(parameter, lo, hi):
    """Continued in Ω, F0, τ, b1 or b2 (analytic parameter derivatives in the corrector), every point is an orbit:
    Newton's method at its coefficient, started from the neighbouring point, returns it."""
    start = figure_model(0.4).replace(Omega=1.0, F0=0.2624, b1=0.3, b2=0.8)
    start = start.replace(**{parameter: lo})
    branch = continue_orbit(solve_orbit(start), parameter, lo, hi, points=15)
    assert branch.end == "range"
    assert branch.points[-1].parameter == pytest.approx(hi, abs=1e-10 * (hi - lo))
    for a, b in zip(branch.points[::6], branch.points[3::6]):
        again = solve_orbit(b.orbit.model, a.orbit.resampled(b.orbit.nodes))
        assert np.max(np.abs(again.resampled(b.orbit.nodes).values - b.orbit.values)) < 1e-10
        assert b.orbit.residual < 1e-8


# a start on each coefficient's branch, and a range whose ends come out of arithmetic (not typed): the paper's
# controlled car at Omega = 0.8, each coefficient's range [v - 3·(w/3), v] with v the model's own value
_CAR = Model(Omega=0.8, F0=0.2624, b1=0.3, b2=0.8, tau=0.4, feedback_sign=-1)
_WIDTHS = {"Omega": 0.1, "F0": 0.07, "tau": 0.3, "b1": 0.2, "b2": 0.3}


@pytest.mark.parametrize("parameter", list(_WIDTHS))
def test_a_branch_continued_back_from_its_end_point_retraces_it(parameter):
    """Forward from lo to hi, then backward from the branch's last orbit: the end point is on hi exactly (it
    was located within 1e-11 of the range, then corrected onto it), the backward branch is accepted, ends on
    lo exactly, and its last orbit is the forward branch's first."""
    hi = float(getattr(_CAR, parameter))
    lo = hi - sum([_WIDTHS[parameter] / 3] * 3)
    start = solve_orbit(_CAR.replace(**{parameter: lo}))
    fwd = continue_orbit(start, parameter, lo, hi, points=12, stability=False)
    assert fwd.end == "range" and fwd.points[-1].parameter == hi
    back = continue_orbit(fwd.points[-1].orbit, parameter, lo, hi, direction=-1, points=12, stability=False)
    assert back.end == "range"
    assert back.points[0].parameter == hi and back.points[-1].parameter == lo
    first, last = fwd.points[0].orbit, back.points[-1].orbit
    assert np.max(np.abs(last.resampled(first.nodes).values - first.values)) < 1e-9


def test_a_start_within_rounding_of_an_end_starts_on_it_and_one_beyond_is_refused():
    lo, hi = 0.8 - 0.1, 0.1 * 8          # 0.7000000000000001 and 0.8 computed
    orbit = solve_orbit(_CAR)
    nudged = solve_orbit(_CAR.replace(Omega=hi * (1 + 4e-16)))
    branch = continue_orbit(nudged, "Omega", lo, hi, direction=-1, points=8, max_points=3, stability=False)
    assert branch.points[0].parameter == hi
    assert np.max(np.abs(branch.points[0].orbit.resampled(orbit.nodes).values - orbit.values)) < 1e-9
    beyond = solve_orbit(_CAR.replace(Omega=hi + 1e-6))
    with pytest.raises(InputError, match=r"the start's Omega = 0\.800001 is outside \[0\.7, 0\.8\]"):
        continue_orbit(beyond, "Omega", lo, hi, direction=-1, points=8)
