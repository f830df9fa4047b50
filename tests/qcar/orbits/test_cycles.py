"""Cycles born at Hopf points (issue 23, item 4): autonomous periodic orbits with the period unknown, against the
normal form near the Hopf point and against simulation (a stable cycle attracts, an unstable one separates decay
from escape)."""

import json
import math

import numpy as np
import pytest

from qcar import dde, hopf
from qcar.cli import main
from qcar.model import Model
from qcar.orbits import cycles


def _at(tau, omega):
    m = Model(tau=tau, feedback_sign=1, F0=0.0)
    return hopf.hopf_gains(m, omega), omega


def test_near_a_supercritical_point_the_cycle_is_the_normal_forms_to_first_order():
    """τ = 0.4, ω = 1 (Section 3's chart, printed sign): the amplitude's relative error against √(−μ/l1) falls
    linearly with the distance from the Hopf point; the cycle is stable, with the trivial multiplier at 1."""
    at, w = _at(0.4, 1.0)
    errs = []
    for d in (0.008, 0.002):
        c = cycles.hopf_start(at, w, "b1", d)
        r, freq = hopf.born_cycle(at, w, delta_b1=c.parameter - at.b1)
        errs.append(abs(c.amplitude - r) / r)
        assert c.frequency == pytest.approx(freq, rel=1e-2)
        assert c.stable and np.min(np.abs(c.floquet.multipliers - 1)) < 1e-6
    assert errs[1] < 0.01 and 2.0 < errs[0] / errs[1] < 8.0        # O(distance): 4 for a quarter of it


def test_a_stable_cycle_is_the_attractor_of_a_long_simulation():
    at, w = _at(0.4, 1.0)
    br = cycles.continue_cycle(cycles.hopf_start(at, w, "b1", 0.005), "b1", at.b1 - 0.1, at.b1 + 0.1, points=20,
                               max_points=12)
    p = br.points[-1]
    assert p.stable
    (sim,), (escaped,) = hopf.simulated_amplitude(p.orbit.model, 0.5 * p.amplitude, 1500.0, 100.0)
    # the simulated half peak-to-peak of y against the continued orbit's (symmetric: its max |y|)
    assert not escaped and sim == pytest.approx(p.orbit.max_abs_y1(), rel=2e-3)


def test_a_subcritical_cycle_separates_decay_from_escape():
    """τ = 1.2, ω = 0.3 (subcritical): on the stable side of the curve the continued cycle is unstable; a
    simulation started from it scaled by 0.9 (history included) returns to rest, scaled by 1.1 it leaves."""
    at, w = _at(1.2, 0.3)
    assert hopf.cubic_coefficient(at, w)[0] > 0
    br = cycles.continue_cycle(cycles.hopf_start(at, w, "b1", 0.004), "b1", at.b1 - 0.2, at.b1 + 0.2, points=20,
                               max_points=6)
    p = br.points[-1]
    assert p.parameter > at.b1 and not p.stable      # the stable side of the curve (larger b1 here), unstable
    m = p.orbit.model
    T = p.period
    for k, fate in ((0.9, "rest"), (1.1, "away")):
        def hist(t, k=k):
            y = p.orbit.evaluate(np.atleast_1d(t))
            return k * y[0], k * y[1]
        y0 = p.orbit.evaluate([0.0])[:, 0]
        sol = dde.solve(m, k * y0[0], k * y0[1], 40 * T, history=hist, escape_radius=1.5,
                        sample_times=np.linspace(38 * T, 40 * T, 200))
        tail = np.nanmax(np.abs(sol.samples[:, 0, 0])) if not sol.escaped[0] else math.inf
        if fate == "rest":      # decaying (slowly: the stable side is close to the curve)
            assert tail < 0.5 * k * p.orbit.max_abs_y1()
        else:
            assert sol.escaped[0] or tail > 2 * k * p.orbit.max_abs_y1()


def test_stability_cycles_cli(capsys, tmp_path):
    at, w = _at(0.4, 1.0)
    png = tmp_path / "c.png"
    code = main(["stability", "cycles", "--b1", "0", "--b2", f"{at.b2!r}", "--tau", "0.4", "--feedback-sign", "1",
                 "--vary", "b1", "--range", "-0.1", "0.1", "--points", "10", "--json", "--png", str(png)])
    res = capsys.readouterr()
    assert code == 0, res.err
    d = json.loads(res.out)
    (h,) = d["hopf"]
    assert h["omega"] == pytest.approx(1.0, rel=1e-9) and h["l1"] < 0
    assert {"b1", "b2", "tau", "period", "amplitude", "stable", "floquet_max_abs", "bifurcation"} <= set(d["points"][0])
    assert d["fold_of_cycles"] == [] and png.stat().st_size > 10_000
    assert main(["stability", "cycles", "--b1", "0", "--b2", "5", "--tau", "0.4", "--vary", "b1", "--range",
                 "-0.1", "0.1"]) == 2
    assert "no Hopf point" in capsys.readouterr().err


# a hardening spring with little cubic damping (λ = 1, α = 0.1, β = 0.02, τ = 1, printed sign): subcritical at the
# Hopf point of ω = 1.3, and its unstable cycles turn back at a fold of cycles into large stable ones
FOLDING = Model(lam=1.0, alpha=0.1, beta=0.02, tau=1.0, feedback_sign=1, F0=0.0)


@pytest.fixture(scope="module")
def folding():
    at = hopf.hopf_gains(FOLDING, 1.3)
    br = cycles.continue_cycle(cycles.hopf_start(at, 1.3, "b1", 0.005), "b1", -0.5, 0.2, points=20, escape=5)
    return at, br


def test_the_fold_of_cycles_has_a_second_multiplier_at_one(folding):
    at, br = folding
    assert hopf.cubic_coefficient(at, 1.3)[0] > 0
    (f,) = br.folds
    assert f.parameter > at.b1                          # on the linearly stable side of the Hopf point
    near_one = np.sort(np.abs(f.floquet.multipliers - 1))[:2]
    assert near_one[1] < 1e-4                            # the trivial multiplier and the fold's, both at +1
    before = [p for p in br.points[:br.points.index(f)]]
    after = [p for p in br.points[br.points.index(f) + 1:]]
    assert not any(p.stable for p in before[1:]) and all(p.stable for p in after[1:])


def test_between_hopf_and_fold_small_states_rest_and_large_ones_reach_the_stable_cycle(folding):
    """Inside the fold-of-cycles region the equilibrium is linearly stable, yet a large disturbance lands on the
    large stable cycle: the simulation's amplitude is the continued cycle's there."""
    at, br = folding
    b1 = 0.5 * (at.b1 + br.folds[0].parameter)
    upper = [p for p in br.points[br.points.index(br.folds[0]) + 1:]]
    a, b = next((p, q) for p, q in zip(upper, upper[1:]) if q.parameter <= b1 <= p.parameter)
    expected = a.orbit.max_abs_y1() + (b1 - a.parameter) / (b.parameter - a.parameter) * (
        b.orbit.max_abs_y1() - a.orbit.max_abs_y1())
    amp, escaped = hopf.simulated_amplitude(FOLDING.replace(b1=b1, b2=at.b2), np.array([0.05, 2.0]), 600.0, 50.0)
    assert not escaped.any() and amp[0] < 1e-6
    assert amp[1] == pytest.approx(expected, rel=0.02)


def test_the_fold_of_cycles_curve_runs_beside_the_hopf_curve():
    """One fold per subcritical Hopf frequency, each at the Hopf point's b2 and on its linearly stable side."""
    folds = cycles.fold_of_cycles(FOLDING, [1.3, 1.4], b1_range=(-1.0, 1.0), points=20)
    assert len(folds) == 2
    for f in folds:
        hb1, hb2, w = f.hopf
        assert f.b2 == hb2 and f.b1 > hb1 and f.period < 2 * math.pi / w     # hardening: faster than at Hopf


FOLDING_CAR = """# the folding example as a car: M = 400 kg, k1 = 25 kN/m (omega = 7.906 rad/s), lambda = 1, alpha = 0.1,
# beta = 0.02, tau = 1, b2 = -0.485 (a negative velocity gain), printed sign
[vehicle]
M = 400.0
k1 = 25000.0
k2 = 25000.0
C1 = 316.2278
C2 = 1.011929
[control]
Kp = 0.0
Kd = -1533.7
delay = 0.1264911
sign = 1
"""


def test_the_fold_of_cycles_of_a_vehicle_file_in_its_units(capsys, tmp_path):
    """A vehicle file whose dimensionless coefficients are the folding example's: ``--fold-curve`` finds its fold of
    cycles, each point in the controller's N/m and N s/m and the cycle's period in s, and the same points as the
    dimensionless command at the file's coefficients."""
    from qcar.vehicle import load

    f = tmp_path / "folding.toml"
    f.write_text(FOLDING_CAR)
    car = load(f)
    m = car.model()
    assert m.lam == pytest.approx(1.0, rel=1e-3) and m.alpha == pytest.approx(0.1, rel=1e-3)
    args = ["stability", "cycles", "--vary", "b1", "--range", "-0.5", "0.2", "--points", "12", "--fold-curve", "8",
            "--json"]
    assert main(args + ["--vehicle", str(f)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["fold_of_cycles"]
    plain = args + ["--lam", repr(m.lam), "--alpha", repr(m.alpha), "--beta", repr(m.beta), "--tau", repr(m.tau),
                    "--b1", repr(m.b1), "--b2", repr(m.b2), "--feedback-sign", "1"]
    assert main(plain) == 0
    ref = json.loads(capsys.readouterr().out)["fold_of_cycles"]
    assert len(ref) == len(d["fold_of_cycles"])
    for a, b in zip(d["fold_of_cycles"], ref):
        assert a["b1"] == pytest.approx(b["b1"], rel=1e-9) and a["b2"] == pytest.approx(b["b2"], rel=1e-9)
        kp, kd = car.controller(a["b1"], a["b2"])
        assert a["Kp_N_per_m"] == kp and a["Kd_N_s_per_m"] == kd
        assert a["period_s"] == pytest.approx(car.seconds(a["period"]), rel=1e-12)


def test_in_the_delay_the_cycle_is_the_normal_forms_and_the_attractor_of_a_simulation(capsys):
    """Cycles continued in τ (``--vary tau``): the Hopf delays at fixed gains are roots of the quasi-polynomial; the
    first cycle's amplitude against the normal form unfolded in τ errs in proportion to the distance; a cycle
    continued further in τ is what a long simulation settles on; the CLI lists the same Hopf delays."""
    at, w = _at(0.4, 1.0)
    from qcar.model import call
    from qcar.stability.characteristic import _fns

    found = cycles.hopf_points_along(at.replace(tau=0.2), "tau", 0.05, 1.0)
    assert any(abs(m.tau - 0.4) < 1e-9 and abs(ww - 1.0) < 1e-9 for m, ww in found)
    for m, ww in found:
        assert abs(complex(call(_fns(m).quasi_polynomial, m, mu=1j * ww))) < 1e-10
    errs = []
    for d in (0.008, 0.002):
        c = cycles.hopf_start(at, w, "tau", d)
        r, freq = hopf.born_cycle(at, w, delta_tau=c.parameter - at.tau)
        errs.append(abs(c.amplitude - r) / r)
        assert c.frequency == pytest.approx(freq, rel=1e-4)
    assert errs[1] < 0.01 and 2.0 < errs[0] / errs[1] < 8.0
    br = cycles.continue_cycle(cycles.hopf_start(at, w, "tau", 0.005), "tau", 0.3, 1.0, points=20)
    p = br.points[-1]
    assert p.stable and p.parameter > 0.95
    (sim,), (escaped,) = hopf.simulated_amplitude(p.orbit.model, 0.5 * p.amplitude, 3000.0, 100.0)
    assert not escaped and sim == pytest.approx(p.orbit.max_abs_y1(), rel=1e-6)
    code = main(["stability", "cycles", "--b1", repr(at.b1), "--b2", repr(at.b2), "--tau", "0.2", "--feedback-sign",
                 "1", "--vary", "tau", "--range", "0.3", "0.6", "--points", "10", "--json"])
    res = capsys.readouterr()
    assert code == 0, res.err
    d = json.loads(res.out)
    assert [round(h["tau"], 9) for h in d["hopf"]] == [round(m.tau, 9) for m, _ in found if 0.3 <= m.tau <= 0.6]
    assert main(["stability", "cycles", "--b1", "0", "--b2", "0", "--tau", "0.2", "--vary", "tau", "--range", "0",
                 "1"]) == 2
    assert "tau > 0" in capsys.readouterr().err
