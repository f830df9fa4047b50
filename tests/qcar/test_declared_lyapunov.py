"""qcar.lyapunov on a declared model (qcar.models): the tangent kernel compiled for the declared field and its
Jacobian, against the paper's own kernel, a textbook exponent and a limit cycle's zero exponent.

The fast tests share one declared field, examples/models/paper.toml's (a cold first compilation of its kernels is
about 10 s); the van der Pol-Duffing and quadratic-damper fields, each a compilation of its own, are slow."""

import json
from pathlib import Path

import numpy as np
import pytest

from qcar import kernel_cache, lyapunov, models
from qcar.errors import InputError
from qcar.model import Model

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "models"
FIG10 = dict(b1=0.3, b2=0.8, tau=0.4, feedback_sign=-1)

pytestmark = pytest.mark.xdist_group("declared-models")   # one worker compiles a declared model's kernels once


@pytest.fixture(autouse=True)
def _default_limits(monkeypatch):
    from qcar import limits

    monkeypatch.setattr(limits, "_OVERRIDE", {})


@pytest.fixture(scope="module")
def paper_file():
    """examples/models/paper.toml: lam y^3 + alpha v + beta v^3, the paper's Eq. (5) declared as a model file."""
    return models.load(SHIPPED / "paper.toml")


@pytest.fixture(scope="module")
def vdp():
    """The van der Pol-Duffing file: alpha v + c y^2 v + lam y^3 (with c = lam = 0 a linear damped oscillator)."""
    return models.load(SHIPPED / "van-der-pol-duffing.toml")


def test_the_paper_declared_as_a_file_has_the_paper_kernels_exponents():
    # the same field declared twice (generated/model.py and the file's derived module): the same exponents
    paper = Model(**FIG10, F0=0.2624)
    declared = models.load(SHIPPED / "paper.toml", **FIG10, F0=0.2624)
    assert declared.field is not paper.field
    K = lyapunov.kernels_for(declared.field)
    assert K is not lyapunov.kernels_for(paper.field)
    assert kernel_cache.depends(K) == (declared.field.rhs, declared.field.rhs_jacobian)
    one = lyapunov.largest_lyapunov(declared, [0.1, -0.3], 0.0, 150.0)
    ref = lyapunov.largest_lyapunov(paper, [0.1, -0.3], 0.0, 150.0)
    np.testing.assert_allclose(one.exponent, ref.exponent, rtol=1e-12, atol=0)
    np.testing.assert_allclose(one.block_exponents, ref.block_exponents, rtol=1e-10, atol=1e-13)


@pytest.mark.slow      # the lane-by-lane kernel of the declared field: a compilation of its own, about 15 s
def test_a_declared_parameter_batch_runs_lane_by_lane_as_the_paper_kernel():
    # one coefficient set per lane (the coefficients as a tuple of the field's own length, to_fixed_tuple)
    paper = Model(**FIG10, F0=0.2624)
    declared = models.load(SHIPPED / "paper.toml", **FIG10, F0=0.2624)
    two = lyapunov.largest_lyapunov([declared, declared.replace(F0=0.1)], 0.1, 0.0, 150.0)
    ref2 = lyapunov.largest_lyapunov([paper, paper.replace(F0=0.1)], 0.1, 0.0, 150.0)
    np.testing.assert_allclose(two.exponent, ref2.exponent, rtol=1e-12, atol=0)
    assert two.exponent[0] == lyapunov.largest_lyapunov(declared, 0.1, 0.0, 150.0).exponent[0]   # the same lane


def _linear(model, alpha, tau):
    """y'' + alpha y' + y = 0: every other term and the feedback off."""
    off = {k: 0.0 for k in ("lam", "beta", "c") if k in model.as_dict()}
    return model.replace(**off, alpha=alpha, b1=0.0, b2=0.0, F0=0.0, tau=tau)


@pytest.mark.parametrize("which", ["paper_file", pytest.param("vdp", marks=pytest.mark.slow)])
@pytest.mark.parametrize("tau", [0.0, 0.5])
def test_a_linear_damped_oscillator_has_the_textbook_exponent(request, which, tau):
    # every solution decays as exp(-alpha t / 2) times a bounded oscillation, so the largest exponent is -alpha/2
    # (alpha < 2); with tau > 0 the tangent is a segment on [t - tau, t], which must not change it
    alpha = 0.2
    lin = _linear(request.getfixturevalue(which), alpha, tau)
    res = lyapunov.largest_lyapunov(lin, 1.0, 0.0, 1500.0, transient=100.0)
    assert res.exponent[0] == pytest.approx(-alpha / 2, abs=2e-3)
    assert res.ci[0, 0] < -alpha / 2 + 2e-3 and res.ci[0, 1] > -alpha / 2 - 2e-3


def test_a_rayleigh_limit_cycle_has_a_zero_exponent(paper_file):
    # y'' + y - mu (y' - y'^3/3) = 0 (alpha = -mu, beta = mu/3: the paper's terms), whose velocity obeys van der
    # Pol's equation: an attracting limit cycle of amplitude about 2, along which the tangent neither grows nor decays
    mu = 0.1
    m = paper_file.replace(lam=0.0, alpha=-mu, beta=mu / 3, b1=0.0, b2=0.0, F0=0.0, tau=0.0)
    res = lyapunov.largest_lyapunov(m, 2.0, 0.0, 600.0, transient=100.0)
    assert abs(res.exponent[0]) < 2e-3
    assert abs(res.y1[0]) < 2.2 and not res.escaped[0]


@pytest.mark.slow      # a declared field of its own (y^2 v): its kernels' first compilation is about 10 s
def test_a_van_der_pol_limit_cycle_has_a_zero_exponent(vdp):
    # the autonomous limit cycle (mu = 0.1, amplitude about 2): the tangent along the flow neither grows nor decays
    res = lyapunov.largest_lyapunov(vdp, 2.0, 0.0, 600.0, transient=100.0)
    assert abs(res.exponent[0]) < 2e-3
    assert abs(res.y1[0]) < 2.2 and not res.escaped[0]


@pytest.mark.slow      # a declared field of its own: its kernels' first compilation is about 15 s
def test_a_declared_non_smooth_damper_takes_the_declared_jacobian():
    # v|v| has the a.e. derivative 2|v|: the exponent of the damped origin's approach is -alpha/2 as |v| -> 0, and
    # the tangent kernel runs on the model's own field module (compiled under its own key)
    m = models.load(SHIPPED / "quadratic-damper.toml", lam=0.0)
    res = lyapunov.largest_lyapunov(m, 0.05, 0.0, 1500.0, transient=300.0)
    assert res.exponent[0] == pytest.approx(-m.alpha / 2, abs=2e-3)


def test_one_batch_is_one_model(paper_file):
    with pytest.raises(InputError, match="same model"):
        lyapunov.largest_lyapunov([Model(**FIG10), paper_file.replace(**FIG10)], 0.1, 0.0, 10.0)
    with pytest.raises(InputError, match="same delay"):
        lyapunov.largest_lyapunov([paper_file, paper_file.replace(tau=0.3)], 0.1, 0.0, 10.0)


def test_qcar_lyapunov_takes_a_model_file(qcar_main, paper_file):
    res = qcar_main("lyapunov", "--model", str(SHIPPED / "paper.toml"), "--lam", "0", "--coef", "beta=0",
                    "--alpha", "0.2", "--y1", "1", "--y2", "0", "--t-end", "300", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    lin = _linear(paper_file, 0.2, 0.0)
    assert out["lyapunov_max"] == lyapunov.largest_lyapunov(lin, 1.0, 0.0, 300.0).exponent[0]
    assert out["lyapunov_max"] == pytest.approx(-0.1, abs=1e-2)
    bad = qcar_main("lyapunov", "--model", str(SHIPPED / "paper.toml"), "--coef", "nope=1",
                    "--y1", "1", "--y2", "0", "--t-end", "300")
    assert bad.returncode == 2 and "no coefficient 'nope'" in bad.stderr and bad.stdout == ""


@pytest.mark.parametrize("which, file, coef", [
    ("paper_file", "paper.toml", ["--coef", "lam=0", "--coef", "beta=0"]),
    pytest.param("vdp", "van-der-pol-duffing.toml", ["--coef", "c=0", "--coef", "lam=0"], marks=pytest.mark.slow)])
def test_lyapunov_map_takes_a_model_file(qcar_main, tmp_path, request, which, file, coef):
    # the sweep of a declared model: at each point the exponent of qcar.lyapunov for the model file's model with
    # the point's values; a linear damped oscillator, so also -alpha/2 (to the accuracy of a run of 300)
    model = request.getfixturevalue(which)
    out = tmp_path / "map"
    res = qcar_main("lyapunov-map", "--model", str(SHIPPED / file), *coef,
                    "--x", "alpha", "0.1", "0.3", "3", "--y", "tau", "0", "0.5", "2", "--t-end", "300",
                    "--out", str(out), "--scheduler", "serial", "--quiet", "--json")
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    # the declaration is recorded, and the model's own coefficients are the sweep's parameters
    assert got["model"]["terms"] == {t["coefficient"]: t["monomial"] for t in model.spec.tables["TERMS"]}
    assert all(got["fixed"][k] == 0.0 for k in ("c",) if k in model.as_dict())
    for i, tau in enumerate(got["y"]):
        for j, alpha in enumerate(got["x"]):
            m = _linear(model, alpha, tau)
            assert got["values"][i][j] == lyapunov.largest_lyapunov(m, 0.1, 0.0, 300.0).exponent[0]
            assert got["values"][i][j] == pytest.approx(-alpha / 2, abs=2e-3)


def test_lyapunov_map_without_a_model_file_keeps_the_paper_manifest(qcar_main, tmp_path):
    paper = qcar_main("lyapunov-map", "--x", "F0", "0.1", "0.2", "2", "--y", "b1", "0", "0.1", "1", "--t-end", "20",
                      "--out", str(tmp_path / "paper"), "--scheduler", "serial", "--quiet", "--json")
    assert paper.returncode == 0 and "model" not in json.loads(paper.stdout)
    for argv, says in (
            (["--model", str(SHIPPED / "asymmetric-spring.toml"), "--x", "lam", "0", "1", "2"], "cannot be swept"),
            (["--coef", "c=1", "--x", "F0", "0", "1", "2"], "give --model FILE")):
        bad = qcar_main("lyapunov-map", *argv, "--y", "tau", "0", "1", "2", "--out", str(tmp_path / "bad"),
                        "--scheduler", "serial")
        assert bad.returncode == 2 and says in bad.stderr and not (tmp_path / "bad").exists()
