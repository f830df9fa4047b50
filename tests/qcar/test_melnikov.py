"""qcar.melnikov and ``qcar melnikov``: integrals vs quadrature, the independent numerical Melnikov
integral, the zero count switching at F0c, Table 1, refusals."""

import json

import numpy as np
import pytest

from qcar import melnikov as m
from qcar.cli import main
from qcar.errors import InputError
from qcar.model import Model
from qcar.studies import melnikov as study


@pytest.mark.parametrize("tv", [0.0, 1e-12, 1e-6, 1e-3, 0.2, 0.4, 1.0, 1.4999, 1.5, 1.5001, 3.0, 10.0, 40.0,
                                150.0])
def test_integrals_to_double_precision_against_quadrature(tv, melnikov_quadrature):
    d1, d2 = m.melnikov_integrals(tv)
    q1, q2 = melnikov_quadrature(repr(tv))
    # a few ulps; beyond τ ~ 1 the condition number of D2 ∝ e^{−√2τ} is √2τ
    cond = max(1.0, np.sqrt(2) * tv)
    assert abs(d1 - float(q1)) <= 4e-16 * max(abs(float(q1)), 1e-300) * cond + 1e-300
    assert abs(d2 - float(q2)) <= 4e-16 * abs(float(q2)) * cond


def test_integrals_accept_arrays_and_refuse_negative_delay():
    d1, d2 = m.melnikov_integrals(np.array([[0.0, 0.5], [2.0, 9.0]]))
    assert d1.shape == d2.shape == (2, 2)
    with pytest.raises(InputError, match="tau"):
        m.melnikov_integrals(-0.1)


def test_table1_against_the_paper():
    # Table 1 prints three decimals, truncated rather than rounded (D2(0) = 4√2/3 = 1.88562 printed 1.885):
    # allow 1e-3
    for row in study.table1():
        assert abs(row["D1"] - row["D1_printed"]) < 1e-3
        assert abs(row["D2"] - row["D2_printed"]) < 1e-3


@pytest.fixture(scope="module")
def orbit():
    return m.numeric_heteroclinic_orbit(Model())


def test_numerical_orbit_reaches_the_saddles_on_the_energy_level(orbit):
    lam = Model().lam
    assert abs(orbit.saddle - np.sqrt(-1 / lam)) < 1e-13
    ts = np.linspace(-orbit.t_left, orbit.t_right, 301)
    y = orbit(ts)
    H = y[1] ** 2 / 2 + y[0] ** 2 / 2 + lam * y[0] ** 4 / 4
    assert np.max(np.abs(H + 1 / (4 * lam))) < 1e-12


@pytest.mark.parametrize("case", [
    dict(tau=0.4, b1=0.3, b2=0.8, F0=0.3, Omega=0.8, feedback_sign=1, branch="upper"),
    dict(tau=0.1, b1=0.3, b2=0.8, F0=0.5, Omega=0.8, feedback_sign=-1, branch="lower"),
    dict(tau=1.3, b1=-0.7, b2=0.2, F0=0.2, Omega=1.7, feedback_sign=1, branch="lower"),
    dict(tau=0.0, b1=0.0, b2=0.0, F0=0.2624, Omega=0.8, feedback_sign=1, branch="upper"),
])
def test_numerical_melnikov_equals_closed_form(orbit, case):
    t0 = np.linspace(-3.0, 9.0, 25)
    case = dict(case)
    branch = case.pop("branch")
    model = Model(**case)
    closed = m.melnikov_function(model, t0, branch=branch)
    num = m.melnikov_function_numeric(model, t0, branch=branch, orbit=orbit)
    # the orbit starts 1e-10 from the saddles: the neglected tails are of that order
    assert np.max(np.abs(num - closed)) < 1e-8 * max(1, np.max(np.abs(closed)))


def _sign_changes(vals):
    s = np.sign(vals)
    return int(np.sum(s[1:] != s[:-1]) + (s[0] != s[-1]))


@pytest.mark.parametrize("gains", [(0.0, 0.0, 1), (0.3, 0.8, -1), (0.3, 0.8, 1), (-1.0, 0.4, 1)])
def test_zero_count_switches_at_the_critical_forcing(orbit, gains):
    b1, b2, sign = gains
    tau, Om = 0.4, 0.8
    model = Model(tau=tau, b1=b1, b2=b2, Omega=Om, feedback_sign=sign)
    F0c = m.critical_forcing(model)
    period = 2 * np.pi / Om
    # closed form, fine sampling just below/above
    t0s = np.linspace(0, period, 20000, endpoint=False)
    for F, want in ((0.999 * F0c, 0), (1.001 * F0c, 2)):
        vals = m.melnikov_function(model.replace(F0=F), t0s)
        assert _sign_changes(vals) == want
    # the independent numerical Melnikov integral (quadrature along the integrated orbit); it agrees with
    # the closed form to ~1e-10 (test above), so 0.1% either side of F0c is far outside its error
    t0s = np.linspace(0, period, 2000, endpoint=False)
    for F, want in ((0.999 * F0c, 0), (1.001 * F0c, 2)):
        vals = m.melnikov_function_numeric(model.replace(F0=F), t0s, orbit=orbit)
        assert _sign_changes(vals) == want
    # and the zeros above F0c are simple: M changes sign with nonzero slope
    vals = m.melnikov_function_numeric(model.replace(F0=1.001 * F0c), t0s, orbit=orbit)
    slope = np.gradient(vals, t0s)
    at_zero = np.nonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))[0]
    assert np.all(np.abs(slope[at_zero]) > 0.01 * np.max(np.abs(slope)))


def test_printed_threshold_equals_rederived_without_feedback():
    # with b1 = b2 = 0 the printed Eq. (14) and the derivation share every term
    free = Model(tau=0.3)
    assert m.critical_forcing_printed(free) == pytest.approx(m.critical_forcing(free), rel=1e-14)


def test_api_refusals():
    base = Model(tau=0.4, b1=0.3, b2=0.8)
    with pytest.raises(InputError, match="heteroclinic"):
        m.critical_forcing(base.replace(lam=0.5))
    with pytest.raises(InputError, match="heteroclinic"):
        m.critical_forcing(base.replace(lam=0.0))
    with pytest.raises(InputError, match="tau"):
        m.critical_forcing(base, tau=-0.4)
    with pytest.raises(InputError, match="Omega"):
        m.critical_forcing(base, Omega=0.0)
    with pytest.raises(InputError, match="Omega"):
        m.critical_forcing_printed(base, Omega=-1.0)
    with pytest.raises(InputError, match="alpha"):
        m.melnikov_function(base.replace(alpha=0.0), 0.0)
    assert m.applicable(base) == (True, "")
    ok, why = m.applicable(base.replace(lam=0.2))
    assert not ok and "heteroclinic" in why


def test_cli_integrals_json(capsys, melnikov_quadrature):
    assert main(["melnikov", "integrals", "--tau", "0", "0.4", "12", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["tau"] for r in out["rows"]] == [0.0, 0.4, 12.0]
    q1, q2 = melnikov_quadrature("0.4")
    assert out["rows"][1]["D1"] == pytest.approx(float(q1), rel=1e-15)
    assert out["rows"][1]["D2"] == pytest.approx(float(q2), rel=1e-15)


def test_cli_threshold_json(capsys):
    assert main(["melnikov", "threshold", "--tau", "0.4", "--b1", "0.3", "--b2", "0.8", "--omega", "0.8",
                 "--feedback-sign", "-1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    model = Model(tau=0.4, b1=0.3, b2=0.8, Omega=0.8, feedback_sign=-1)
    assert out["F0c"] == m.critical_forcing(model)
    assert out["F0c_printed"] == m.critical_forcing_printed(model)


@pytest.mark.parametrize("argv,word", [
    (["melnikov", "threshold", "--lam", "0.5"], "no heteroclinic cycle"),
    (["melnikov", "threshold", "--lam", "0"], "no heteroclinic cycle"),
    (["melnikov", "threshold", "--tau", "-1"], "tau"),
    (["melnikov", "threshold", "--omega", "0"], "Omega"),
    (["melnikov", "threshold", "--omega", "-0.8"], "Omega"),
    (["melnikov", "integrals", "--tau", "0.2", "-2"], "tau"),
])
def test_cli_refusals_exit_2_with_one_sentence(argv, word, capsys):
    assert main(argv + ["--json"]) == 2
    res = capsys.readouterr()
    lines = [ln for ln in res.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and word in lines[0]
    assert res.out == ""


def test_cli_refusal_in_a_subprocess_has_no_traceback(qcar_cli):
    res = qcar_cli("melnikov", "threshold", "--lam", "1.875", "--json")
    assert res.returncode == 2
    assert "no heteroclinic cycle" in res.stderr and "Traceback" not in res.stderr
    assert res.stdout == ""


def _numeric_threshold(orbit, tau, b1, b2, sign, Om=0.8, F=0.3):
    """F0c from the numerical Melnikov integral alone: M(t0) = K + B̂ sin(Ωt0) with B̂ ∝ F0, so
    F0c = F·|mean M| / (half the range of M) over one forcing period."""
    t0s = np.linspace(0, 2 * np.pi / Om, 64, endpoint=False)
    model = Model(tau=tau, b1=b1, b2=b2, F0=F, Omega=Om, feedback_sign=sign)
    vals = m.melnikov_function_numeric(model, t0s, orbit=orbit)
    return F * abs(vals.mean()) / ((vals.max() - vals.min()) / 2)


@pytest.mark.parametrize("b1,b2,sign", [(0.3, 0.8, -1), (0.3, 0.8, 1), (0.3, 0.0, 1), (0.3, 0.0, -1),
                                        (0.0, 0.3, 1), (0.0, 0.3, -1)])
def test_claim_delay_lowers_threshold_against_the_numerical_melnikov_integral(orbit, b1, b2, sign):
    # the claim's verdict for these gains (docs/melnikov.md) must agree with the direction in which the
    # threshold of the independent numerical Melnikov integral moves on τ = 0, 0.1, ..., 1
    taus = np.linspace(0.0, 1.0, 11)
    num = np.array([_numeric_threshold(orbit, tv, b1, b2, sign) for tv in taus])
    model = Model(b1=b1, b2=b2, Omega=0.8, feedback_sign=sign)
    closed = m.critical_forcing(model, tau=taus)
    assert np.allclose(num, closed, rtol=1e-7, atol=1e-9)
    assert study.delay_lowers_threshold(model) == bool(np.all(np.diff(num) < 0))


@pytest.mark.slow
def test_figures_are_written(tmp_path):
    from qcar.figures import fig_melnikov

    for key, make in fig_melnikov.FIGURES.items():
        paths = make(tmp_path)
        assert paths and all(p.exists() and p.stat().st_size > 10_000 for p in paths)
