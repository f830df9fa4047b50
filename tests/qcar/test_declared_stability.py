"""Section 3 for a declared model: the stability chart (and Hopf criticality) of its own linearisation."""

import json
from pathlib import Path

import numpy as np
import pytest

from qcar import models
from qcar.model import Model

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "examples" / "models"

STIFF = """[model]
name = 'stiffer spring, quadratic damper'
[terms]
k = 'y'
alpha = 'v'
c = 'v*|v|'
a2 = 'y^2'
[values]
k = 0.44
alpha = 0.05
c = 0.3
a2 = 0.2
"""


@pytest.fixture
def stiff(tmp_path):
    p = tmp_path / "stiff.toml"
    p.write_text(STIFF)
    return p


# ------------------------------------------------------------------------------------------ the chart

def test_without_delay_the_chart_is_routh_hurwitz_of_the_declared_linearisation(stiff):
    """τ = 0: p = μ² + (α − s b2) μ + (1 + k − s b1), stable iff both coefficients are positive (Routh–Hurwitz,
    written out here); the chart's argument-principle counts and its static line are that, with k_y = 1.44."""
    from qcar.stability import stability_chart

    for sign in (1, -1):
        m = models.load(stiff, tau=0.0, feedback_sign=sign)
        ch = stability_chart(m, (-3.0, 2.0), (-3.0, 2.0), grid=41, spectral_grid=3)
        B1, B2 = np.meshgrid(ch.b1, ch.b2)
        a1, a0 = 0.05 - sign * B2, 1.44 - sign * B1
        expect = np.where((a1 > 0) & (a0 > 0), 0, np.where(a0 < 0, 1, 2))
        assert np.array_equal(ch.unstable_counts, expect)
        static = [c for c in ch.curves if c.kind == "static"]
        assert len(static) == (1 if -3 <= sign * 1.44 <= 2 else 0)
        if static:
            assert np.allclose(static[0].points[:, 0], sign * 1.44)
        assert ch.spectral_check["agree"] == ch.spectral_check["points"]
        assert ch.declared["stiffness"] == pytest.approx(1.44) and ch.alpha == pytest.approx(0.05)


def test_with_delay_the_curves_are_roots_of_the_declared_p_and_bound_the_counts(stiff):
    """On every Hopf-curve point μ = i s solves the declared p (written out here, k_y = 1.44); the counts change
    by the curve's crossing number across it; the spectral roots agree with the counts."""
    from qcar.stability import stability_chart

    m = models.load(stiff, tau=0.7)
    ch = stability_chart(m, (-3.0, 2.0), (-3.0, 2.0), grid=61, spectral_grid=4)
    hopf = [c for c in ch.curves if c.kind == "hopf"]
    assert hopf
    for cv in hopf:
        b1, b2, sv = cv.points.T
        mu = 1j * sv
        p = mu**2 + 0.05 * mu + 1.44 - (b1 + b2 * mu) * np.exp(-0.7 * mu)
        assert np.max(np.abs(p)) < 1e-9
    assert ch.spectral_check["agree"] == ch.spectral_check["points"] >= 16
    # the counts' own edges are where the curves are: no count changes inside a cell away from every curve
    pts = np.concatenate([c.points[:, :2] for c in ch.curves])
    h = ch.b1[1] - ch.b1[0]
    jump = np.argwhere(np.diff(ch.unstable_counts, axis=1) != 0)
    for i2, i1 in jump:
        mid = np.array([0.5 * (ch.b1[i1] + ch.b1[i1 + 1]), ch.b2[i2]])
        assert np.min(np.linalg.norm(pts - mid, axis=1)) < 1.5 * h


def test_the_paper_declared_as_a_file_has_the_papers_chart():
    """examples/models/paper.toml through the declared derivation (its own p and curves) against Eq. (9)'s."""
    from qcar.stability import stability_chart

    ref = stability_chart(Model(tau=1.2), grid=41, spectral_grid=0)
    got = stability_chart(models.load(SHIPPED / "paper.toml", tau=1.2), grid=41, spectral_grid=0)
    assert np.array_equal(ref.unstable_counts, got.unstable_counts)
    assert [c.kind for c in ref.curves] == [c.kind for c in got.curves]
    for a, b in zip(ref.curves, got.curves):
        assert np.allclose(a.points, b.points, rtol=1e-12, atol=1e-12) and np.array_equal(a.crossing, b.crossing)


def test_qcar_stability_chart_takes_a_model_file(qcar_main, stiff, tmp_path):
    res = qcar_main("stability", "chart", "--model", str(stiff), "--coef", "k=0.2", "--tau", "0.7", "--grid", "31",
                    "--spectral-grid", "0", "--json", "--csv", str(tmp_path / "c.csv"))
    assert res.returncode == 0, res.stderr
    chart = json.loads(res.stdout)["charts"][0]
    assert chart["model"]["name"] == "stiffer spring, quadratic damper"
    assert chart["model"]["stiffness"] == pytest.approx(1.2) and chart["model"]["coefficients"]["k"] == 0.2
    assert (tmp_path / "c.csv").read_text().startswith("tau,kind,piece,b1,b2,s,crossing")
    bad = qcar_main("stability", "chart", "--model", str(stiff), "--coef", "zz=1", "--tau", "0.7")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "zz" in bad.stderr


# ------------------------------------------------------------------------------------------ Hopf criticality

QUADRATIC = """[model]
name = 'quadratic spring and damper, cubic damper'
[terms]
a2 = 'y^2'
q = 'y*v'
alpha = 'v'
beta = 'v^3'
[values]
a2 = 0.5
q = 0.3
alpha = 0.05
beta = 0.2
"""


def _settled_amplitude(model, y0, t_end, window):
    """Half the peak-to-peak y of the model's emitted field integrated by scipy (τ = 0: the delayed state is the
    current one), over the last ``window``."""
    from scipy.integrate import solve_ivp

    args, f = model.rhs_args(), model.field.rhs
    sol = solve_ivp(lambda t, y: f(y[0], y[1], y[0], y[1], t, *args), (0.0, t_end), [y0, 0.0], method="DOP853",
                    rtol=1e-9, atol=1e-12, dense_output=True)
    y = sol.sol(np.linspace(t_end - window, t_end, 20001))[0]
    return 0.5 * (y.max() - y.min())


def _born_cycle_errors(at, omega, mus):
    """|simulated/predicted − 1| of the cycle born at the Hopf point ``at`` (frequency ω) a distance μ past it
    along b2 (the normal form's amplitude against qcar.dde's settled one), for each μ."""
    from qcar import hopf

    z1, z2 = hopf._root_derivatives(at, omega, at.b1, at.b2)
    errors = []
    for mu in mus:
        db2 = mu / z2.real
        r, _ = hopf.born_cycle(at, omega, delta_b2=db2)
        amp, escaped = hopf.simulated_amplitude(at.replace(b2=at.b2 + db2), [r], t_end=4.0 / mu, window=30.0)
        assert not escaped.any()
        errors.append(abs(amp[0] / r - 1))
    return errors


def test_quadratic_terms_set_the_born_cycle_as_a_simulation_says(tmp_path):
    """No delay (τ = 0), feedback putting the model on its Hopf curve at ω = 0.9, then b2 moved by δ: the cycle
    scipy settles to on the emitted field has the normal form's amplitude √(−μ/c) to O(μ), and c with the
    second-order terms of a2 y² and q y v is needed (without them, q = 0, the amplitude is 10 % off)."""
    from qcar import hopf

    path = tmp_path / "q.toml"
    path.write_text(QUADRATIC)
    at = hopf.hopf_gains(models.load(path, tau=0.0), 0.9)
    z1, z2 = hopf._root_derivatives(at, 0.9, at.b1, at.b2)
    errors = []
    for mu in (0.002, 0.001):
        db2 = mu / z2.real
        r, _ = hopf.born_cycle(at, 0.9, delta_b2=db2)
        r_without, _ = hopf.born_cycle(at.replace(q=0.0), 0.9, delta_b2=db2)
        assert abs(r_without / r - 1) > 0.1
        amp = _settled_amplitude(at.replace(b2=at.b2 + db2), r, 4.0 / mu, 40.0)
        errors.append(abs(amp / r - 1))
    assert errors[0] < 0.03 and errors[1] < 0.6 * errors[0] + 1e-3, errors


@pytest.mark.slow
def test_with_delay_the_quadratic_term_makes_the_asymmetric_springs_hopf_supercritical():
    """τ = 1, ω = 1.6 on the asymmetric spring's Hopf curve: its a2 y² (through the mean and second harmonic it
    forces, p(0) and p(2iω) with the delay) turns c from > 0 (a3 alone) to < 0, and qcar.dde settles on the
    small stable cycle √(−μ/c) the normal form predicts, to O(μ).  Slow: it compiles the model's integrator."""
    from qcar import hopf

    at = hopf.hopf_gains(models.load(SHIPPED / "asymmetric-spring.toml", tau=1.0), 1.6)
    assert hopf.normal_form_coefficient(at, 1.6)[0] < 0 < hopf.normal_form_coefficient(at.replace(a2=0.0), 1.6)[0]
    errors = _born_cycle_errors(at, 1.6, (0.004, 0.002))
    assert errors[0] < 0.02 and errors[1] < 0.6 * errors[0] + 1e-3, errors


@pytest.mark.xdist_group("declared-models")    # the quadratic damper's integrator, compiled once with test_models'
def test_a_non_smooth_damper_gives_the_cycle_minus_mu_over_kappa_that_qcar_dde_settles_to():
    """The quadratic damper (c v|v|) at τ = 1 on its Hopf curve at ω = 1.2: r′ = μ r + κ r|r| has the stable
    cycle −μ/κ (κ < 0); qcar.dde's settled amplitude approaches it at first order in μ (the error halves with μ)."""
    from qcar import hopf

    at = hopf.hopf_gains(models.load(SHIPPED / "quadratic-damper.toml", tau=1.0), 1.2)
    assert hopf.normal_form_order(at) == 2 and hopf.normal_form_order(at.replace(c=0.0)) == 3
    errors = _born_cycle_errors(at, 1.2, (0.002, 0.001))
    assert errors[0] < 0.08 and 0.35 < errors[1] / errors[0] < 0.65, errors


def test_the_paper_declared_as_a_file_has_the_papers_criticality():
    """examples/models/paper.toml through derive/declared_hopf.py against Eq. (5)'s generated.hopf, point by point."""
    from qcar import hopf

    ref = hopf.hopf_points(Model(tau=1.0), ds=0.05)
    got = hopf.hopf_points(models.load(SHIPPED / "paper.toml", tau=1.0), ds=0.05)
    assert len(ref.curves) == len(got.curves) > 0
    for a, b in zip(ref.curves, got.curves):
        assert np.allclose(a.points, b.points, rtol=1e-9, atol=1e-12)
        assert np.allclose(a.l1, b.l1, rtol=1e-9, atol=1e-14) and np.array_equal(a.criticality, b.criticality)
        assert np.allclose(a.frequency_coefficient, b.frequency_coefficient, rtol=1e-9, atol=1e-14)
        assert np.allclose(a.crossing_speed, b.crossing_speed, rtol=1e-9, atol=1e-14)


def test_qcar_stability_hopf_takes_a_model_file(qcar_main, tmp_path):
    res = qcar_main("stability", "hopf", "--model", str(SHIPPED / "quadratic-damper.toml"), "--coef", "c=0.1",
                    "--tau", "1", "--ds", "0.05", "--json", "--csv", str(tmp_path / "h.csv"))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["normal_form"] == "r' = mu r + kappa r|r|" and out["model"]["coefficients"]["c"] == 0.1
    assert {p["criticality"] for p in out["points"]} == {"supercritical"}    # a damper: κ < 0 all along
    assert (tmp_path / "h.csv").read_text().startswith("curve,b1,b2,omega,l1,criticality")
    bad = qcar_main("stability", "hopf", "--model", str(SHIPPED / "quadratic-damper.toml"), "--tau", "-1")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_the_stable_area_of_a_declared_model_is_that_of_its_linearisation():
    # the quadratic damper's c v|v| and λ y³ vanish in the linearisation: its stable area in (b1, b2) is that of
    # Eq. (5) with the same α (and any λ, β)
    from qcar import models
    from qcar.model import Model
    from qcar.stability import stable_area

    qd = models.load(SHIPPED / "quadratic-damper.toml", tau=0.5, c=0.3)
    a = stable_area(qd, grid=41)
    b = stable_area(Model(lam=-1.0, alpha=qd.alpha, beta=0.4, tau=0.5), grid=41)
    assert a.area == pytest.approx(b.area, rel=1e-12) and a.bounded
