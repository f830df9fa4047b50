"""The Melnikov threshold of a declared model (qcar.melnikov.declared_threshold): its derived conservative part and
perturbation, the numerically integrated saddle connections and the quadrature, against Eq. (13)'s closed form
(the paper's softening cubic), the textbook double well, and a homoclinic orbit in closed form derived here."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from qcar import melnikov, models
from qcar.errors import InputError
from qcar.model import Model

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "models"

pytestmark = pytest.mark.xdist_group("declared-models")


@pytest.mark.parametrize("kw", [dict(b1=0.3, b2=0.8, tau=0.4, feedback_sign=-1),     # Fig. 10's gains
                                dict(b1=0.0, b2=0.0, tau=0.0),                          # no feedback
                                dict(b1=-0.2, b2=0.5, tau=2.5, Omega=1.3, lam=-0.6)])
def test_the_paper_declared_as_a_file_has_eq13s_threshold(kw):
    # the softening cubic's heteroclinic cycle: the quadrature along the numerical orbits against the closed form
    # of D1, D2 (derive/melnikov.py), for both orbits of the cycle and M(t0) itself (ε-form: M / α)
    declared = models.load(SHIPPED / "paper.toml", **kw)
    paper = Model(**kw)
    res = melnikov.declared_threshold(declared)
    assert res.structure == "heteroclinic cycle" and len(res.orbits) == 2
    s = 1 / math.sqrt(-paper.lam)
    np.testing.assert_allclose(res.part.saddles, [-s, s], rtol=1e-14)
    assert res.F0c == pytest.approx(melnikov.critical_forcing(paper), rel=1e-8)
    t0 = np.linspace(0.0, 2 * math.pi / paper.Omega, 7)
    for orbit, branch in zip(res.orbits, ("upper", "lower")):
        assert orbit.connection.direction == (1 if branch == "upper" else -1)
        ref = melnikov.melnikov_function(paper.replace(F0=0.3), t0, branch=branch)
        np.testing.assert_allclose(orbit(t0, 0.3) / paper.alpha, ref, rtol=1e-8, atol=1e-9)


def _quadratic_homoclinic():
    """The homoclinic orbit of y'' + y + a y² = 0 in closed form, derived and checked here: about the saddle
    y = −1/a, u = y + 1/a obeys u'' = u − a u², whose decaying solution is u = (3/(2a)) sech²(t/2); so
    y(t) = −1/a + (3/(2a)) sech²(t/2), turning at y(0) = 1/(2a), at the saddle's energy V(−1/a) = 1/(6a²)."""
    a, t = sp.symbols("a t", positive=True)
    y = -1 / a + sp.Rational(3, 2) / a * sp.sech(t / 2) ** 2
    residual = sp.diff(y, t, 2) + y + a * y**2
    assert sp.simplify(residual.rewrite(sp.exp)) == 0
    V = lambda q: q**2 / 2 + a * q**3 / 3          # noqa: E731
    energy = sp.diff(y, t) ** 2 / 2 + V(y)
    assert sp.simplify((energy - V(-1 / a)).rewrite(sp.exp)) == 0
    return sp.lambdify((t, a), y, "math"), sp.lambdify((t, a), sp.diff(y, t), "math")


def test_the_quadratic_spring_has_its_closed_form_homoclinic_loop():
    # a2 y^2 alone (a3 = 0): one saddle at -1/a2 and one loop to it; the Melnikov integrals with damping and
    # delayed feedback by scipy's quad along the closed-form orbit (not the numerical one)
    a = 0.5
    m = models.load(SHIPPED / "asymmetric-spring.toml", a3=0.0, alpha=0.02, b1=0.1, b2=-0.05, tau=0.7,
                    feedback_sign=-1, Omega=0.9)
    res = melnikov.declared_threshold(m)
    assert res.structure == "homoclinic loop" and len(res.orbits) == 1
    (orbit,) = res.orbits
    assert orbit.connection.source == pytest.approx(-1 / a, rel=1e-14)
    yf, vf = _quadratic_homoclinic()
    y = lambda t: yf(t, a)        # noqa: E731
    v = lambda t: vf(t, a)        # noqa: E731
    s = m.feedback_sign

    def P(t):
        return -m.alpha * v(t) + s * (m.b1 * y(t - m.tau) + m.b2 * v(t - m.tau))

    kw = dict(limit=400, epsabs=1e-13, epsrel=1e-12)
    I0 = quad(lambda t: v(t) * P(t), -60, 60, points=[0.0, m.tau], **kw)[0]
    Ic = quad(lambda t: v(t) * math.cos(m.Omega * t), -60, 60, **kw)[0]
    Is = quad(lambda t: v(t) * math.sin(m.Omega * t), -60, 60, **kw)[0]
    # the time origin of the loop is its turning point, as of the closed form
    assert (orbit.I0, orbit.Ic, orbit.Is) == pytest.approx((I0, Ic, Is), rel=1e-8, abs=1e-11)
    assert res.F0c == pytest.approx(abs(I0) / math.hypot(Ic, Is), rel=1e-8)
    # without feedback, by hand: I0 = -alpha 6/(5 a^2), |Is| = 6 pi Omega^2 / (a sinh(pi Omega))
    bare = melnikov.declared_threshold(m.replace(b1=0.0, b2=0.0))
    om = m.Omega
    assert bare.F0c == pytest.approx(m.alpha * math.sinh(math.pi * om) / (5 * math.pi * a * om**2), rel=1e-8)


def test_the_double_well_has_the_textbook_threshold(tmp_path):
    # y'' - y + y^3 = -alpha y' + F0 sin(Omega t) (k = -2 makes the origin a saddle): two homoclinic loops
    # x = ±√2 sech t, and the threshold F0c = 4 alpha cosh(pi Omega/2) / (3 √2 pi Omega) of Guckenheimer & Holmes,
    # Nonlinear Oscillations (1983), Sec. 4.5 (gamma = F0, delta = alpha)
    f = tmp_path / "double-well.toml"
    f.write_text('[model]\nname = "double well"\n[terms]\nk = "y"\nlam = "y^3"\nalpha = "v"\n'
                 '[values]\nk = -2.0\nlam = 1.0\nalpha = 0.05\n')
    m = models.load(f, Omega=1.1)
    res = melnikov.declared_threshold(m)
    assert res.structure == "homoclinic loop" and len(res.orbits) == 2
    assert {o.connection.source for o in res.orbits} == {0.0}
    om = m.Omega
    want = 4 * m.alpha * math.cosh(math.pi * om / 2) / (3 * math.sqrt(2) * math.pi * om)
    for o in res.orbits:
        assert o.I0 == pytest.approx(-4 * m.alpha / 3, rel=1e-9)
        assert o.F0c == pytest.approx(want, rel=1e-8)
    assert res.F0c == pytest.approx(want, rel=1e-8)


def test_saddles_on_no_bounded_orbit_and_a_lower_saddle_loop():
    # a2 = 0.5, a3 = -0.05: saddles at -1.708 and 11.708; the higher one's level runs off to infinity both ways,
    # the lower one has a loop (its turning point between 0 and the higher saddle)
    m = models.load(SHIPPED / "asymmetric-spring.toml", a3=-0.05)
    part = melnikov.conservative_part(m)
    roots = np.roots([-0.05, 0.5, 1.0])                 # g = y (1 + a2 y + a3 y^2)
    np.testing.assert_allclose(part.saddles, np.sort(roots), rtol=1e-12)
    res = melnikov.declared_threshold(m)
    assert [o.connection.source for o in res.orbits] == [pytest.approx(min(roots), rel=1e-12)]


@pytest.mark.parametrize("name, coefs", [("asymmetric-spring", {}),            # a2^2 < 4 a3: g = 0 at y = 0 only
                                         ("quadratic-damper", {}),             # hardening lam > 0
                                         ("van-der-pol-duffing", {})])         # a linear spring (lam = 0)
def test_no_saddle_connection_is_not_applicable(name, coefs):
    m = models.load(SHIPPED / f"{name}.toml", **coefs)
    ok, why = melnikov.declared_applicable(m)
    assert not ok and "no saddle" in why and why.count(". ") == 0
    with pytest.raises(InputError, match="not applicable"):
        melnikov.declared_threshold(m)


def test_the_paper_model_is_refused_by_name():
    with pytest.raises(InputError, match="critical_forcing"):
        melnikov.declared_threshold(Model())


def test_qcar_melnikov_threshold_takes_a_model_file(qcar_main):
    gains = ["--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--feedback-sign", "-1", "--F0", "0.7", "--json"]
    res = qcar_main("melnikov", "threshold", "--model", str(SHIPPED / "paper.toml"), *gains)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    ref = json.loads(qcar_main("melnikov", "threshold", *gains).stdout)
    for key in ("tau", "b1", "b2", "Omega", "lam", "alpha", "beta", "feedback_sign", "F0", "horseshoes_possible"):
        assert out[key] == ref[key]
    assert out["F0c"] == pytest.approx(ref["F0c"], rel=1e-8)
    assert out["structure"] == "heteroclinic cycle" and len(out["orbits"]) == 2
    bad = qcar_main("melnikov", "threshold", "--model", str(SHIPPED / "quadratic-damper.toml"))
    assert bad.returncode == 2 and bad.stdout == ""
    assert "not applicable" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
