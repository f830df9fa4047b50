"""qcar.hopf: the criticality of the cycles born on the Hopf curves, against the DDE itself."""

import json
import math

import numpy as np
import pytest

from generated import hopf as gen
from qcar import dde, hopf
from qcar.cli import main
from qcar.errors import InputError
from qcar.model import Model, call



@pytest.fixture(autouse=True)
def _default_limits(monkeypatch):
    """The limits of qcar.limits as shipped: an earlier in-process test may have configured others."""
    from qcar import limits

    monkeypatch.setattr(limits, "_OVERRIDE", {})

def _gradient(m, omega):
    re1, _, re2, _, _, _ = call(gen.crossing_speed, m, omega=omega)
    g = np.array([re1, re2])
    return g / np.linalg.norm(g)


def test_rayleigh_cycle_without_feedback():
    """No feedback, α slightly negative: the DDE (an ODE here) settles on r = √(−4α/(3β)), the Rayleigh cycle."""
    m = Model(alpha=-0.004)
    pred = math.sqrt(-4 * m.alpha / (3 * m.beta))
    amp, esc = hopf.simulated_amplitude(m, [0.5 * pred], 3000.0, 50.0)
    # the next correction is O(alpha) relative: measured 0.1 % at alpha = -0.004
    assert not esc[0] and abs(amp[0] / pred - 1) < 5e-3


def test_supercritical_amplitude_scales_as_the_square_root_of_the_distance():
    """τ = 0.4, ω = 1 (c ≈ −1.03): the settled amplitude / √(−μ/c) → 1 linearly in the distance past the curve."""
    m = hopf.hopf_gains(Model(tau=0.4), 1.0)
    c = hopf.cubic_coefficient(m, 1.0)[0]
    assert c < 0 and hopf.criticality([c], [1.0])[0] == "supercritical"
    n = _gradient(m, 1.0)
    ratios = []
    for d in (0.01, 0.005):
        r, _ = hopf.born_cycle(m, 1.0, d * n[0], d * n[1])
        past = m.replace(b1=m.b1 + d * n[0], b2=m.b2 + d * n[1])
        amp, esc = hopf.simulated_amplitude(past, [0.5 * r], 3000.0, 50.0)
        assert not esc[0]
        ratios.append(amp[0] / r)
    # measured 1.0029 and 1.0015: the error halves with the distance (first order), a few per mille here
    assert abs(ratios[1] - 1) < 5e-3 and abs(ratios[1] - 1) < abs(ratios[0] - 1)


def test_subcritical_cycle_is_the_threshold_and_past_the_curve_nothing_small_is_left():
    """τ = 1.2, ω = 0.3 (c ≈ +0.078): before the curve the unstable cycle √(−μ/c) separates decay from escape;
    just past it a start of 0.01 escapes instead of settling near the origin."""
    omega = 0.3
    m = hopf.hopf_gains(Model(tau=1.2), omega)
    assert hopf.cubic_coefficient(m, omega)[0] > 0
    n = _gradient(m, omega)
    d = 0.001
    r, _ = hopf.born_cycle(m, omega, -d * n[0], -d * n[1])
    before = m.replace(b1=m.b1 - d * n[0], b2=m.b2 - d * n[1])
    a = np.array([0.96 * r, 1.03 * r])

    def on_cycle(t):
        return a * np.cos(omega * t), -a * omega * np.sin(omega * t)

    sol = dde.solve(before, a, 0 * a, 8000.0, history=on_cycle, escape_radius=5.0)
    # the measured threshold lies in (0.990 r, 1.000 r] at this distance (0.965 r at 0.004: first order);
    # below it the decay is slow (mu = -5e-4)
    assert not sol.escaped[0] and abs(sol.y1[0]) < 0.2 * a[0] and sol.escaped[1]
    past = m.replace(b1=m.b1 + 0.002 * n[0], b2=m.b2 + 0.002 * n[1])
    assert math.isnan(hopf.born_cycle(m, omega, 0.002 * n[0], 0.002 * n[1])[0])
    assert dde.solve(past, 0.01, 0.0, 6000.0, escape_radius=5.0).escaped[0]


def test_chart_labels_and_the_located_bautin_point():
    """τ = 0.4: one Hopf curve bounding the stable set, subcritical below ω ≈ 0.108, supercritical above."""
    res = hopf.hopf_points(Model(tau=0.4))
    assert len(res.curves) == 1
    cv = res.curves[0]
    om = cv.points[:, 2]
    assert np.all(np.diff(om) > 0)
    (k,) = np.flatnonzero(cv.located)
    assert 0.1 < om[k] < 0.12 and cv.criticality[k] == "degenerate"
    c, _, scale = hopf.cubic_coefficient(res.model, om[k], cv.points[k, 0], cv.points[k, 1])
    assert abs(c) <= 1e-12 * scale * 1e3
    sampled = ~cv.located
    assert np.all((cv.l1[sampled] < 0) == (cv.criticality[sampled] == "supercritical"))
    assert np.all(cv.criticality[:k] == "subcritical") and np.all(cv.criticality[k + 1:] == "supercritical")
    # the curve bounds the stable set (0 roots on one side, 2 on the other) except at the corner with the
    # static line (omega -> 0), where the real root crosses too
    away = sampled & (om > 0.02)
    assert np.all(np.sort(cv.unstable_roots[away], axis=1) == [0, 2]) and np.all(cv.onset[away])
    assert res.counts() == {"supercritical": int(np.sum(om > om[k])), "subcritical": k, "degenerate": 1}


def test_born_cycle_needs_a_hopf_point():
    with pytest.raises(InputError, match="not at a Hopf point"):
        hopf.born_cycle(Model(tau=0.4, b1=0.3, b2=0.8), 1.0, 0.01)


def test_command_json(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["stability", "hopf", "--tau", "0.8", "--json", "--b1-range", "0", "1.5", "--b2-range", "0", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"b1", "b2", "omega", "l1", "criticality"} <= set(out["points"][0])
    crit = {p["criticality"] for p in out["points"]}
    assert crit == {"supercritical", "subcritical", "degenerate"}
    assert out["tau"] == 0.8 and not list(tmp_path.iterdir())


def _exit_code(argv) -> int:
    """``qcar ARGV`` in-process; argparse's own usage errors exit through SystemExit."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("argv", [
    ["stability", "hopf"],
    ["stability", "hopf", "--tau", "-1"],
    ["stability", "hopf", "--tau", "0.4", "--ds", "0"],
    ["stability", "hopf", "--tau", "0.4", "--b1-range", "2", "1"],
    ["stability", "hopf", "--tau", "0.4", "--png", "/nonexistent/x.png"],
    ["stability", "hopf", "--tau", "0.4", "--csv", "."],
    ["stability", "hopf", "--tau", "0.4", "--ds", "1e-12"],
    ["stability", "hopf", "--tau", "0.4", "--b1-range", "-1e7", "1e7"],
])
def test_command_refusals(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert _exit_code(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1 and "Traceback" not in captured.err
    assert not list(tmp_path.iterdir())
