"""The superharmonic and subharmonic resonances, the critical force and the delay sweep of a declared model
(qcar.resonance on a qcar.models model file): the paper's model declared in a file against the multiple-scales
path of Eq. (5) (generated.resonance, a different derivation), and an asymmetric spring against qcar.dde."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from qcar import dde, models
from qcar import resonance as R
from qcar.errors import InputError
from qcar.model import Model
from qcar.resonance_sim import harmonic_coefficient

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "models"
PAPER_FIELDS = ("lam", "alpha", "beta", "b1", "b2", "tau", "F0", "feedback_sign")

pytestmark = pytest.mark.xdist_group("declared-models")   # one worker derives and compiles a declared model once


def _pair(**values):
    declared = models.load(SHIPPED / "paper.toml", **values)
    return declared, Model(**{k: getattr(declared, k) for k in PAPER_FIELDS})


# detunings that avoid Ω = 1 (the pole of F0/(1 − Ω²)) and Ω <= 0 when Ω is tied to σ
# (the paper's softening λ: three steady states at negative σ, and the subharmonic's two nontrivial ones)
CASES = [("superharmonic", np.linspace(-0.9, 0.3, 61), dict(alpha=0.1, beta=0.01, b1=0.01, b2=0.005, tau=0.7, F0=0.45)),
         ("subharmonic", np.linspace(-1.9, 2.5, 61), dict(alpha=0.05, beta=0.01, b1=0.05, b2=-0.03, tau=0.4, F0=1.0))]


@pytest.mark.parametrize("kind, sigma, values", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("omega", ["tied", "resonant"])
def test_the_papers_model_file_has_the_multiple_scales_responses(kind, sigma, values, omega):
    declared, paper = _pair(**values)
    a = R.frequency_response(kind, sigma, declared, omega=omega)
    b = R.frequency_response(kind, sigma, paper, omega=omega)
    assert np.array_equal(np.isnan(a.r), np.isnan(b.r))
    assert np.isfinite(b.r).sum(axis=1).max() >= 3, "the case should have three steady states somewhere"
    np.testing.assert_allclose(a.r, b.r, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(a.stable, b.stable)
    ok = np.isfinite(b.P)
    np.testing.assert_allclose(a.P[ok], b.P[ok], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.Q[ok], b.Q[ok], rtol=1e-9, atol=1e-12)


def test_the_papers_model_file_has_the_multiple_scales_critical_force_and_sweep():
    declared, paper = _pair(alpha=0.1, beta=0.0, b1=0.0, b2=0.0, tau=0.5, F0=1.0)
    for omega in ("tied", "resonant"):
        a, b = R.critical_force("superharmonic", declared, omega=omega), R.critical_force("superharmonic", paper,
                                                                                            omega=omega)
        assert (a.F_critical, a.sigma, a.r) == pytest.approx((b.F_critical, b.sigma, b.r), rel=1e-9)
    a, b = R.critical_force("primary", declared), R.critical_force("primary", paper)   # Eq. (25)'s cusp
    assert (a.F_critical, a.sigma, a.r) == pytest.approx((b.F_critical, b.sigma, b.r), rel=1e-9)
    for kind in ("primary", "superharmonic"):
        with pytest.raises(InputError, match="already at vanishing forcing"):  # a free oscillation (a_e β > 0)
            R.critical_force(kind, declared.replace(alpha=-0.1, beta=0.5))


@pytest.mark.parametrize("file, kind", [("asymmetric-spring.toml", "primary"), ("asymmetric-spring.toml", "superharmonic"),
                                        ("quadratic-damper.toml", "primary")])
def test_a_declared_critical_force_is_where_three_steady_states_appear(file, kind):
    # the cusp from Newton's method on G = G_r = G_rr = 0, against the count of the roots of G on a σ grid
    m = models.load(SHIPPED / file, alpha=0.05, F0=1.0)
    cf = R.critical_force(kind, m, omega="resonant")
    sig = np.linspace(cf.sigma - 0.2, cf.sigma + 0.3, 5001)       # spacing 1e-4, the three-state interval at
    counts = [np.isfinite(R.frequency_response(kind, sig, m.replace(F0=cf.F_critical * f), omega="resonant").r)
              .sum(axis=1).max() for f in (0.98, 1.05)]               # 1.05 F_c is wider than 1e-3
    assert counts == [1, 3]
    declared, paper = _pair(alpha=0.05, beta=0.02, b1=0.05, b2=-0.03, F0=3.0)
    taus = np.linspace(0.0, 2.0, 5)
    a, b = (R.amplitude_vs_tau("subharmonic", 0.8, taus, m) for m in (declared, paper))
    np.testing.assert_allclose(a.r, b.r, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(a.stable, b.stable)


def _simulated_superharmonic(model, sigma):
    """|c| of the 3Ω harmonic of the settled response from rest (qcar.dde), over 40 forcing periods."""
    Om = (1.0 + sigma) / 3.0
    T = 2.0 * math.pi / Om
    dt = T / 400
    t_end = 200 * T                       # the slowest decay rate is >= alpha/2 = 0.0125: e^{-47} of the start
    ts = t_end - 40 * T + dt * np.arange(400 * 40)
    sol = dde.solve(model.replace(Omega=Om), 0.0, 0.0, t_end, step=0.01, sample_times=ts)
    return abs(complex(harmonic_coefficient(sol.samples[:, 0, 0], 3.0 * Om, dt, ts[0])))


def test_the_asymmetric_springs_superharmonic_is_the_simulated_one_to_first_order():
    # ε: a2 = a3 = 0.03ε·..., α = 0.05ε, b2 = 0.02ε; at ε = 1/2 the averaged amplitude is within 10 % of the
    # simulation, and halving ε again roughly halves the error (first order: the error is O(ε) relative)
    errors = {}
    for eps in (1.0, 0.5):
        m = models.load(SHIPPED / "asymmetric-spring.toml", a2=0.03 * eps, a3=0.03 * eps, alpha=0.05 * eps,
                        b1=0.0, b2=0.02 * eps, tau=0.5, F0=1.0)
        for sigma in (-0.1 * eps, 0.0):
            fr = R.frequency_response("superharmonic", [sigma], m)
            (r,) = fr.r[0][np.isfinite(fr.r[0])]            # one steady state, stable
            assert fr.stable[0][0]
            errors[eps, sigma] = abs(r - _simulated_superharmonic(m, sigma)) / r
    assert max(e for (eps, _), e in errors.items() if eps == 0.5) < 0.10, errors
    for sigma in (-0.1, 0.0):
        assert errors[0.5, 0.5 * sigma if sigma else 0.0] < 0.75 * errors[1.0, sigma], errors


def test_a_non_smooth_term_gets_a_reason_and_the_cli_runs(qcar_main, tmp_path):
    damper = models.load(SHIPPED / "quadratic-damper.toml", F0=1.0)
    for kind in ("superharmonic", "subharmonic"):
        with pytest.raises(InputError, match="smooth terms only"):
            R.frequency_response(kind, [0.0], damper)
    res = qcar_main("resonance", "superharmonic", "--model", str(SHIPPED / "quadratic-damper.toml"), "--F0", "1",
                    "--sigma", "0")
    assert res.returncode == 2 and "smooth terms only" in res.stderr and res.stderr.count("\n") == 1
    spring = SHIPPED / "asymmetric-spring.toml"
    res = qcar_main("resonance", "subharmonic", "--model", str(spring), "--coef", "a3=0.3", "--F0", "3", "--sigma",
                    "0.5", "--json", "--csv", str(tmp_path / "s.csv"))
    assert res.returncode == 0, res.stderr
    pts = json.loads(res.stdout)["points"]
    fr = R.frequency_response("subharmonic", [0.5], models.load(spring, a3=0.3, F0=3.0))
    assert [p["r"] for p in pts] == pytest.approx(list(fr.r[0][np.isfinite(fr.r[0])]), rel=1e-12)
    assert (tmp_path / "s.csv").read_text().count("\n") == len(pts) + 1
    res = qcar_main("resonance", "critical-force", "superharmonic", "--model", str(SHIPPED / "paper.toml"),
                    "--alpha", "0.1", "--beta", "0", "--b1", "0", "--b2", "0", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    ref = R.critical_force("superharmonic", _pair(alpha=0.1, beta=0.0, b1=0.0, b2=0.0, tau=0.0, F0=1.0)[1])
    assert out["F_critical"] == pytest.approx(ref.F_critical, rel=1e-9) and "F_critical_printed" not in out
    res = qcar_main("resonance", "sweep", "subharmonic", "--model", str(spring), "--F0", "3", "--sigma", "0.2",
                    "--tau-max", "1", "--tau-count", "3", "--json")
    assert res.returncode == 0 and len(json.loads(res.stdout)["rows"]) >= 3, res.stderr


def test_the_numeric_average_is_the_symbolic_one_and_takes_a_non_smooth_term():
    from qcar.model import call

    spring = models.load(SHIPPED / "asymmetric-spring.toml", b1=0.1, b2=0.05, tau=0.6, F0=1.0)
    for kind, sigma in (("superharmonic", 0.05), ("subharmonic", -0.4)):
        Om = float(R.forcing_frequency(kind, sigma))
        exact = call(getattr(spring.spec.part("resonance"), f"{kind}_slow_flow"), spring, r=0.3, theta=0.7, sigma=sigma,
                     Omega=Om)
        dr, dth, err = R.averaged_slow_flow(kind, 0.3, 0.7, sigma, spring)
        assert (dr, dth) == pytest.approx(tuple(float(e) for e in exact), abs=1e-13) and err < 1e-13
    # v|v| without forcing (X = 0): the average is the primary's, which SymPy integrates exactly quarter by quarter
    damper = models.load(SHIPPED / "quadratic-damper.toml", b1=0.1, b2=0.05, tau=0.6, F0=0.0)
    S, C = (float(v) for v in call(damper.field.primary_averages, damper, r=0.4))
    for kind in ("superharmonic", "subharmonic"):
        q = 3 if kind == "subharmonic" else 1
        dr, dth, err = R.averaged_slow_flow(kind, 0.4, 1.1, 0.02, damper)
        assert abs(dr - S) < 1e-8 and abs(dth - (0.02 - q * C / 0.4)) < 1e-8 and err < 1e-8
    dr, dth, err = R.averaged_slow_flow("superharmonic", 0.4, 1.1, 0.02, damper.replace(F0=1.0))
    assert 0 < err < 1e-7                 # the kinks of v|v| now cut the forced motion: the rule is not exact
