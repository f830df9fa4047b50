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
