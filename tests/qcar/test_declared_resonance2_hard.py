"""The hard-forced resonances of a declared model to second order (qcar.resonance2 on a model file's own
``resonance2_hard`` part): the paper's model declared in a file against the paper's own second order (a separate
emission, generated/resonance2.py), and a quadratic spring against the exact periodic orbits (qcar.orbits)."""

import json
from pathlib import Path

import numpy as np
import pytest

from qcar import models, resonance, resonance2 as R2
from qcar.model import Model
from qcar.orbits import solve_orbit
from qcar.studies import resonance as study

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "models"
PAPER_FIELDS = ("lam", "alpha", "beta", "b1", "b2", "tau", "F0", "feedback_sign")

pytestmark = pytest.mark.xdist_group("declared-models")   # one worker derives a declared model's parts once


def _declared(model: Model):
    """The paper's model file with every coefficient of ``model``."""
    return models.load(SHIPPED / "paper.toml", **{k: getattr(model, k) for k in PAPER_FIELDS})


# the scaled cases of tests/qcar/test_resonance2.py, where both hard-forced resonances have nontrivial branches
CASES = (
    ("superharmonic", Model(feedback_sign=-1, tau=0.4, F0=1.0, lam=0.02 * Model().lam, alpha=0.02 * Model().alpha,
                            beta=0.02 * Model().beta, b1=0.006, b2=0.016), np.array([-0.01, 0.002, 0.01, 0.04])),
    ("subharmonic", Model(feedback_sign=1, tau=0.4, F0=8.0, lam=0.02, alpha=0.001, beta=0.0, b1=0.002, b2=0.0),
     np.array([0.02, 0.044, 0.08])),
)


@pytest.mark.parametrize("kind, model, sigma", CASES, ids=[c[0] for c in CASES])
def test_the_paper_declared_in_a_file_is_the_papers_own_second_order(kind, model, sigma):
    # two emissions of one derivation, through different argument lists (the declared one has no Omega): equal
    # to rounding, the branches, their stability and their phase
    mine, ours = R2.hard_steady_states(kind, sigma, _declared(model)), R2.hard_steady_states(kind, sigma, model)
    assert (np.nan_to_num(ours[1]) > 0).sum() >= sigma.size      # a case with nontrivial branches
    for a, b in zip(mine[1:], ours[1:]):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14, equal_nan=True)
    r = ours[1][np.isfinite(ours[1]) & (ours[1] > 0)]
    np.testing.assert_allclose(R2.hard_phase(kind, r, sigma[-1], _declared(model)),
                               R2.hard_phase(kind, r, sigma[-1], model), rtol=1e-12)
    assert R2.ordering_for(kind, 2, _declared(model)) == R2.ordering_for(kind, 2, model)


def _exact_superharmonic(model, sigma, r2):
    """The 3 Omega harmonic's amplitude of the exact orbit at 3 Omega = 1 + sigma, seeded with second order's
    steady state r2 (its phase theta = sigma t - Phi) beside the forced response 2 Lambda sin(Omega t)."""
    th = R2.hard_phase("superharmonic", r2, sigma, model)[0]
    Om, lam_ = (1 + sigma) / 3, model.F0 / (2 * (1 - (1 / 3) ** 2))
    orbit = solve_orbit(model.replace(Omega=Om), lambda t: (
        r2 * np.cos(3 * Om * t - th) + 2 * lam_ * np.sin(Om * t),
        -3 * Om * r2 * np.sin(3 * Om * t - th) + 2 * lam_ * Om * np.cos(Om * t)), tol=1e-11)
    return orbit.amplitude("superharmonic")


def test_the_paper_declared_in_a_file_has_the_papers_second_order_cusp():
    m = study.scaled(study.figure_model(0.4, beta=0.0), "superharmonic", 0.02)
    mine = resonance.critical_force("superharmonic", _declared(m), order=2)
    ours = resonance.critical_force("superharmonic", m, order=2)
    assert (mine.F_critical, mine.sigma, mine.r) == pytest.approx((ours.F_critical, ours.sigma, ours.r), rel=1e-9)


def test_a_quadratic_springs_superharmonic_error_falls_as_eps_squared_at_second_order():
    # y'' + y + a2 y^2 + a3 y^3 + alpha y' = -(b1 y(t - tau) + b2 y'(t - tau)) + F0 sin(Omega t), its default
    # ordering: a2 = eps, a3, alpha, the gains and sigma = 0.1 eps^2 at eps^2, F0 = 0.5 O(1). The 3 Omega
    # harmonic arises from a2^2 F0^3 as much as from a3 F0^3, which first order (every coefficient at eps) cannot
    # see: its error stays at 65-68 %; second order's falls as eps^2 (11 %, 2.6 %, 0.64 %)
    epss = np.array([0.2, 0.1, 0.05])
    err1, err2 = [], []
    for eps in epss:
        m = models.load(SHIPPED / "asymmetric-spring.toml", a2=eps, a3=eps**2, alpha=0.5 * eps**2, b1=0.1 * eps**2,
                        b2=0.2 * eps**2, tau=0.4, feedback_sign=-1, F0=0.5)
        s = 0.1 * eps**2
        r1 = resonance.frequency_response("superharmonic", s, m, omega="resonant").r[0, 0]
        fr2 = resonance.frequency_response("superharmonic", s, m, order=2)
        r2 = fr2.r[0, 0]
        assert fr2.stable[0, 0] and np.isnan(fr2.r[0, 1])          # one stable branch
        a = _exact_superharmonic(m, s, r2)
        err1.append(abs(r1 - a) / a)
        err2.append(abs(r2 - a) / a)
    slope1 = np.polyfit(np.log(epss), np.log(err1), 1)[0]
    slope2 = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert abs(slope1) < 0.2 and min(err1) > 0.5, err1           # blind to the quadratic term: no convergence
    assert 1.8 < slope2 < 2.3, (slope2, err2)
    assert err2[-1] < 0.01


def test_a_quadratic_springs_subharmonic_is_found_where_first_order_has_none():
    # the same spring, softened by a2 = eps (a3 = eps^2, alpha = 0.05 eps^2, b1 = 0.1 eps^2 at sign +1, tau = 0.4),
    # F0 = 2, Omega = 3 + sigma with sigma = -eps^2: second order has a nontrivial (unstable) branch, first order,
    # which sees only the hardening a3, none; against the exact 3-periodic orbit's Omega/3 harmonic second order's
    # error falls as eps^2 (10 %, 2.1 %, 0.50 %)
    epss = np.array([0.1, 0.05, 0.025])
    err2 = []
    for eps in epss:
        m = models.load(SHIPPED / "asymmetric-spring.toml", a2=eps, a3=eps**2, alpha=0.05 * eps**2,
                        b1=0.1 * eps**2, b2=0.0, tau=0.4, feedback_sign=1, F0=2.0)
        s = -eps**2
        r1 = resonance.frequency_response("subharmonic", s, m, omega="resonant").r[0]
        assert r1[0] == 0.0 and np.isnan(r1[1:]).all()
        fr2 = resonance.frequency_response("subharmonic", s, m, order=2)
        r2 = fr2.r[0, 1]
        assert fr2.r[0, 0] == 0.0 and np.isfinite(r2) and np.isnan(fr2.r[0, 2])
        th = R2.hard_phase("subharmonic", r2, s, m)[0]
        Om, lam_ = 3 + s, m.F0 / (2 * (1 - 9))                    # the forced response 2 Lambda sin, a seed only
        orbit = solve_orbit(m.replace(Omega=Om), lambda t: (
            r2 * np.cos(Om * t / 3 - th / 3) + 2 * lam_ * np.sin(Om * t),
            -Om / 3 * r2 * np.sin(Om * t / 3 - th / 3) + 2 * lam_ * Om * np.cos(Om * t)), multiple=3, tol=1e-10)
        a = orbit.amplitude("subharmonic")
        err2.append(abs(r2 - a) / a)
    slope2 = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert 1.8 < slope2 < 2.4 and err2[-1] < 0.01, (slope2, err2)


@pytest.mark.slow
def test_a_model_files_ordering_is_the_hard_forced_ones(tmp_path):
    # the asymmetric spring with every coefficient at eps (its [ordering]), F0 = 1 O(1) as hard forcing has it:
    # first order's error falls as eps (15 %, 7.8 %, 4.0 %), second order's as eps^2 (6.2 %, 1.5 %, 0.36 %);
    # the derivation at this ordering takes 9.7 s cold (benchmarks/results/bench_declared_hard.md)
    text = (SHIPPED / "asymmetric-spring.toml").read_text()
    spring = tmp_path / "spring.toml"
    spring.write_text(text + "\n[ordering]\na3 = 1\nalpha = 1\nb1 = 1\nb2 = 1\nF0 = 1\n")
    epss = np.array([0.04, 0.02, 0.01])
    err1, err2 = [], []
    for eps in epss:
        m = models.load(spring, a2=eps, a3=eps, alpha=0.5 * eps, b1=0.1 * eps, b2=0.2 * eps, tau=0.4,
                        feedback_sign=-1, F0=1.0)
        assert R2.ordering_for("superharmonic", 2, m) == {"a2": 1, "a3": 1, "alpha": 1, "b1": 1, "b2": 1, "F0": 0}
        s = 0.1 * eps
        r1 = resonance.frequency_response("superharmonic", s, m, omega="resonant").r[0, 0]
        r2 = resonance.frequency_response("superharmonic", s, m, order=2).r[0, 0]
        a = _exact_superharmonic(m, s, r2)
        err1.append(abs(r1 - a) / a)
        err2.append(abs(r2 - a) / a)
    slope1 = np.polyfit(np.log(epss), np.log(err1), 1)[0]
    slope2 = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert 0.9 < slope1 < 1.1 and 1.9 < slope2 < 2.2, (slope1, slope2)


def test_cli_order_two_for_a_declared_model(qcar_main):
    spring = str(SHIPPED / "asymmetric-spring.toml")
    args = ("--model", spring, "--coef", "a2=0.1", "--coef", "a3=0.01", "--coef", "alpha=0.005", "--b1", "0.001",
            "--b2", "0.002", "--tau", "0.4", "--feedback-sign", "-1", "--F0", "0.5", "--sigma", "0.001", "--json")
    res = qcar_main("resonance", "superharmonic", *args, "--order", "2")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["order"] == 2
    assert data["ordering"] == {"a2": 1, "a3": 2, "alpha": 2, "b1": 2, "b2": 2, "F0": 0}
    m = models.load(spring, a2=0.1, a3=0.01, alpha=0.005, b1=0.001, b2=0.002, tau=0.4, feedback_sign=-1, F0=0.5)
    fr = resonance.frequency_response("superharmonic", [0.001], m, order=2)
    assert [p["r"] for p in data["points"]] == pytest.approx(list(fr.r[0][np.isfinite(fr.r[0])]), rel=1e-12)
    res = qcar_main("resonance", "subharmonic", *args[:-3], "--F0", "3", "--sigma", "0.01", "--json", "--order", "2")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["ordering"]["F0"] == 0
    damper = qcar_main("resonance", "superharmonic", "--model", str(SHIPPED / "quadratic-damper.toml"), "--F0", "1",
                       "--sigma", "0", "--order", "2")
    assert damper.returncode == 2 and "smooth terms only" in damper.stderr and damper.stderr.count("\n") == 1
