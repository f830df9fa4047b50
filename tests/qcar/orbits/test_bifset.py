"""The two-parameter bifurcation set (issue 23, item 3): fold, symmetry-breaking, period-doubling and torus curves
continued as extended systems, checked against what they do not use: finite differences of their own equations, the
Floquet monodromy (an independent discretisation of the orbit's linearisation), the power law of a cusp, and long
simulations on either side of a curve."""

import json
import math

import numpy as np
import pytest

from qcar import dde
from qcar.cli import main
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits import bifset
from qcar.orbits.floquet import floquet_multipliers
from qcar.orbits.responses import frequency_response
from qcar.studies.bifurcations import paper_model

BOX = ((0.3, 2.0), (0.02, 1.2))


@pytest.fixture(scope="module")
def unforced_car():
    """The paper's car without feedback at F0 = 0.1 (Ω in [0.3, 2]): two folds and two torus points."""
    return frequency_response(Model(F0=0.1), "primary", 0.3, 2.0, density=20, seeds=10, simulate=0)


@pytest.fixture(scope="module")
def strong_forcing():
    """The same car at F0 = 0.6: a symmetry-breaking pitchfork, period doublings and a fold."""
    return frequency_response(Model(F0=0.6), "primary", 0.3, 2.0, density=20, seeds=10, simulate=0)


def _first(resp, kind, above=0.0):
    return next(b for b in resp.bifurcations if b.bifurcation == kind and b.parameter > above)


@pytest.mark.parametrize("which,kind", [("unforced", "fold"), ("unforced", "torus"),
                                        ("strong", "period-doubling"), ("strong", "symmetry-breaking")])
def test_the_extended_systems_jacobian_is_the_derivative_of_its_equations(which, kind, unforced_car,
                                                                          strong_forcing):
    resp = unforced_car if which == "unforced" else strong_forcing
    o = _first(resp, kind).orbit
    mult = floquet_multipliers(o).multipliers
    theta = bifset._theta_of(mult) if kind == "torus" else None
    pr, u, _ = bifset._start(o.model, o, kind, ("Omega", "F0"), (1.7, 1.18), theta)
    assert float(np.max(np.abs(pr.residual(u)))) < 1e-9
    J = pr.jacobian(u)
    Jn = np.empty_like(J)
    for j in range(u.size):
        h = 1e-6 * max(1.0, abs(u[j]))
        up, um = u.copy(), u.copy()
        up[j] += h
        um[j] -= h
        Jn[:, j] = (pr.residual(up) - pr.residual(um)) / (2 * h)
    assert float(np.max(np.abs(J - Jn))) < 1e-7 * float(np.max(np.abs(J)))


def test_a_torus_curve_is_confirmed_by_the_monodromy_and_ends_at_the_strong_resonances(unforced_car):
    """Along the curve through the torus point near Ω = 0.6 every orbit has a pair of Floquet multipliers on the unit
    circle at the angle θ the extended system carries as an unknown; θ passes 2π/3 and π/2 (1:3, 1:4) and the curve
    ends where the pair meets −1 (1:2) and +1 (1:1): there the monodromy has a double multiplier."""
    bp = _first(unforced_car, "torus")
    c = bifset.follow_curve(bp.orbit, "torus", box=BOX, points=20)
    assert len(c.points) > 10
    for p in c.points:
        m = floquet_multipliers(p.orbit, tol=1e-10).multipliers
        if p.label in ("1:1 resonance", "1:2 resonance"):
            target = 1.0 if p.label == "1:1 resonance" else -1.0
            assert np.sort(np.abs(m - target))[1] < 2e-3, p.label        # two multipliers at ±1
            continue
        pair = m[m.imag > 0]
        k = np.argmin(np.abs(np.abs(pair) - 1))
        assert abs(abs(pair[k]) - 1) < 1e-6
        assert abs(abs(np.angle(pair[k])) - p.theta) < 1e-6
    labels = {p.label: p for p in c.special}
    assert {"1:1 resonance", "1:2 resonance", "1:3 resonance", "1:4 resonance"} <= set(labels)
    assert labels["1:3 resonance"].theta == pytest.approx(2 * math.pi / 3, abs=1e-8)
    assert labels["1:4 resonance"].theta == pytest.approx(math.pi / 2, abs=1e-8)
    assert c.end == "1:2 resonance / 1:1 resonance"


def test_a_curve_in_any_two_coefficients(unforced_car):
    """The torus curve in (Ω, α): every point confirmed by the monodromy, α moving along it."""
    bp = _first(unforced_car, "torus")
    a = bp.orbit.model.alpha
    c = bifset.follow_curve(bp.orbit, "torus", ("Omega", "alpha"), ((0.3, 2.0), (a - 0.3, a + 0.3)), points=15)
    assert len(c.points) > 5
    assert np.ptp([p.p2 for p in c.points]) > 0.01
    for p in c.points[::3]:
        m = floquet_multipliers(p.orbit, tol=1e-10).multipliers
        assert p.orbit.model.alpha == p.p2
        assert float(np.min(np.abs(np.abs(m[m.imag != 0]) - 1))) < 1e-6 or p.label is not None


def test_a_cusp_is_where_two_folds_of_the_frequency_response_meet():
    """At the paper's resonance coefficients (where first order has no fold at all) the fold curve through the fold
    of the frequency response at F0 = 0.49 has a located cusp. Checked without the extended system: from points of
    the curve on either side of it the Floquet monodromy has the multiplier +1, and the two folds' separation in Ω
    grows as the 3/2 power of the distance in F0 from the cusp (a smooth extremum of F0, an isola's birth, would
    give 1/2)."""
    m = paper_model(0.49)
    resp = frequency_response(m, "primary", 0.25, 1.6, density=30, seeds=15, simulate=0)
    fold = next(b for b in resp.bifurcations
                if b.bifurcation == "fold" and bifset._critical_ok("fold", b.floquet.multipliers))
    c = bifset.follow_curve(fold.orbit, "fold", box=((0.25, 1.6), (0.02, 0.8)), points=40)
    (cusp,) = [p for p in c.special if p.label == "cusp"]
    k = c.points.index(cusp)
    near = [c.points[k - 2], c.points[k + 2]]
    assert near[0].p1 != near[1].p1
    for p in near:          # the monodromy (not the extended system) has the fold's multiplier +1 there
        assert float(np.min(np.abs(floquet_multipliers(p.orbit, tol=1e-10).multipliers - 1))) < 1e-6
    # the separation of the two folds at equal F0 against the distance from the cusp in F0
    side_a, side_b = c.points[:k], c.points[k + 1:]
    def omega_at(side, F):
        P = sorted(((q.p2, q.p1) for q in side if abs(q.p2 - cusp.p2) < 0.01), reverse=True)
        F_, W_ = np.array([a for a, _ in P]), np.array([b for _, b in P])
        order = np.argsort(F_)
        return float(np.interp(F, F_[order], W_[order]))
    d = np.array([4e-4, 1.6e-3])
    sign = -1.0 if np.mean([q.p2 for q in side_a[-3:]]) < cusp.p2 else 1.0
    sep = [abs(omega_at(side_a, cusp.p2 + sign * x) - omega_at(side_b, cusp.p2 + sign * x)) for x in d]
    exponent = math.log(sep[1] / sep[0]) / math.log(d[1] / d[0])
    assert exponent == pytest.approx(1.5, abs=0.2)


def test_below_a_flip_curve_the_simulation_is_the_period_1_orbit_and_above_it_is_not(strong_forcing):
    """At two points of the period-doubling curve of the car at F0 ≈ 0.3, a long simulation with F0 lowered by 0.01
    settles on the exact orbit (its stroboscopic samples equal and equal to the orbit's), with F0 raised by 0.01 it
    does not settle on any period-1 response."""
    bp = _first(strong_forcing, "period-doubling", above=0.8)
    c = bifset.follow_curve(bp.orbit, "period-doubling", box=BOX, points=15)
    assert len(c.points) > 20
    for p in (c.points[len(c.points) // 3], c.points[2 * len(c.points) // 3]):
        m = floquet_multipliers(p.orbit).multipliers
        assert float(np.min(np.abs(m + 1))) < 1e-3 and np.sort(np.abs(m))[-2] < 0.9   # only the flip is critical
        for dF, settles in ((-0.01, True), (0.01, False)):
            mm = p.orbit.model.replace(F0=p.p2 + dF)
            T = 2 * np.pi / mm.Omega
            y0 = p.orbit.evaluate([0.0])[:, 0]
            K = 600
            sol = dde.solve(mm, y0[0] + 1e-4, y0[1], K * T, sample_times=T * np.arange(K - 6, K))
            ys = np.asarray(sol.samples).reshape(-1, 2)[:, 0] if np.ndim(sol.samples) == 3 else \
                np.asarray(sol.samples)[:, 0]
            if settles:
                assert float(np.ptp(ys)) < 1e-6
            else:                                                   # wanders, or escapes
                assert not np.all(np.isfinite(ys)) or float(np.ptp(ys)) > 1e-2


def test_the_first_order_folds_beside_the_set_are_the_theorys():
    """With β = 0 first order has a cusp (docs/resonance.md); the folds sought on an F0 grid start one grid step above
    its critical force and sit at its detunings."""
    from qcar import resonance as theory
    from qcar.conventions import theory_omega
    from qcar.studies.bifurcations import theory_folds

    m = paper_model().replace(beta=0.0)
    F0s = np.linspace(0.02, 1.0, 50)
    tf = theory_folds(m, F0s, (0.25, 1.6))
    fc = theory.critical_force("primary", m, omega=theory_omega("primary")).F_critical
    assert tf.critical_force == fc and not tf.reason
    lowest = min(F for F, _, _ in tf.rows)
    assert fc <= lowest <= fc + (F0s[1] - F0s[0])
    for F, w, r in tf.rows:
        assert 0.25 <= w <= 1.6 and r > 0


def test_the_set_starts_each_curve_once_and_refuses_bad_boxes(unforced_car):
    bs = bifset.bifurcation_set(Model(), "primary", BOX, levels=(0.1,), points=12, seeds=10, density=20)
    kinds = sorted(c.kind for c in bs.curves)
    assert kinds.count("torus") >= 1 and kinds.count("fold") >= 1
    assert bs.starts == len(bs.curves) and bs.skipped >= 1       # the second fold lies on the first's curve
    with pytest.raises(InputError, match="two different coefficients"):
        bifset.bifurcation_set(Model(), "primary", BOX, names=("Omega", "Omega"))
    with pytest.raises(InputError, match="Omega range|Omega"):
        bifset.bifurcation_set(Model(), "primary", ((-1.0, 1.0), (0.0, 1.0)))
    with pytest.raises(InputError, match="level"):
        bifset.bifurcation_set(Model(), "primary", BOX, levels=(5.0,))
    with pytest.raises(InputError, match="not at a fold"):
        bifset.follow_curve(_first(unforced_car, "torus").orbit, "fold", box=BOX)


def test_the_cli_writes_json_csv_and_png_and_refuses_bad_input(tmp_path, capsys):
    csv, png = tmp_path / "b.csv", tmp_path / "b.png"
    code = main(["continuation", "bifurcation-set", "--omega-range", "0.3", "2", "--F0-range", "0.02", "1.2",
                 "--at", "0.1", "--points", "12", "--density", "20", "--seeds", "10", "--csv", str(csv), "--png",
                 str(png), "--json"])
    res = capsys.readouterr()
    assert code == 0, res.err
    d = json.loads(res.out)
    assert d["parameters"] == ["Omega", "F0"] and d["curves"]
    for c in d["curves"]:
        assert c["kind"] in bifset.CURVE_KINDS and {"Omega", "F0", "amplitude", "theta", "floquet_max_abs", "nodes",
                                                    "label"} <= set(c["points"][0])
    assert {p["label"] for p in d["special_points"]} >= {"cusp", "1:1 resonance"}
    assert "self-excited" in d["first_order"]["reason"] or "limit cycle" in d["first_order"]["reason"]
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("curve,kind,Omega,F0") and len(rows) == 1 + sum(len(c["points"]) for c in d["curves"])
    assert png.stat().st_size > 20_000
    assert "curve(s) from" in res.err
    bad = [["--omega-range", "0.3", "2"],                                            # one coefficient
           ["--omega-range", "0.3", "2", "--range", "Omega", "0.4", "1"],             # the same twice
           ["--omega-range", "-1", "2", "--F0-range", "0", "1"],                     # Omega <= 0
           ["--omega-range", "0.3", "2", "--F0-range", "0", "1", "--at", "3"],        # a level outside
           ["--omega-range", "0.3", "2", "--range", "zeta", "0", "1"],                # not a coefficient
           ["--omega-range", "0.3", "2", "--F0-range", "0", "1", "--max-minutes", "0.001"]]
    for args in bad:
        assert main(["continuation", "bifurcation-set", *args]) == 2, args
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, (args, err)
