"""Basin entropy (Daza et al. 2016) in qcar.basins: known values on synthetic sets, and the three-outcome basin."""

import json
import math

import numpy as np
import pytest
from scipy.stats import binom

from qcar import basins
from qcar.cli import main
from qcar.errors import InputError
from qcar.model import Model


@pytest.fixture(autouse=True)
def _default_limits(monkeypatch):
    """The limits of qcar.limits as shipped: an earlier in-process test may have configured others."""
    from qcar import limits

    monkeypatch.setattr(limits, "_OVERRIDE", {})


def _h(p):
    p = np.asarray(p, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((p > 0) & (p < 1), -p * np.log(p) - (1 - p) * np.log(1 - p), 0.0)


@pytest.mark.parametrize("column,eps", [(100, 5), (102, 5), (101, 4), (97, 8)])
def test_straight_boundary(column, eps):
    """A vertical boundary: the boxes it crosses hold a fraction j/ε of one side, so S_bb = H(j/ε) exactly and
    S_b = S_bb / (boxes per row); on a box edge there is no boundary box."""
    n = 200
    lab = np.zeros((n, n), dtype=int)
    lab[:, column:] = 1
    r = basins.basin_entropy(lab, eps)
    j = column % eps
    k = n // eps
    if j == 0:
        assert r["S_b"] == 0 and math.isnan(r["S_bb"]) and r["boundary_boxes"] == 0
    else:
        assert r["S_bb"] == pytest.approx(float(_h(j / eps)), rel=1e-14)
        assert r["S_b"] == pytest.approx(float(_h(j / eps)) / k, rel=1e-14)
        assert r["boundary_boxes"] == k and r["outcomes"] == 2 and not r["log2_exceeded"]


def test_smooth_curved_boundary_scales_with_the_box():
    """A circle: S_bb stays below log 2 and S_b ∝ ε^α with α = 1 (smooth), the uncertainty exponent of a curve."""
    n = 600
    y, x = np.mgrid[:n, :n]
    lab = ((x - 290.3) ** 2 + (y - 310.7) ** 2 < 200.0 ** 2).astype(int)
    sc = basins.basin_entropy_scaling(lab)
    assert all(p[2] < math.log(2) for p in sc["points"])
    assert sc["exponent"]["value"] == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("p", [0.5, 0.3])
def test_random_set_has_the_binomial_entropy(p):
    """Each pixel safe with probability p, independently: a box of n = ε² pixels holds K ~ Binomial(n, p) safe
    ones, so E[S_b] = E[H(K/n)] and E[S_bb] = E[H(K/n) | 0 < K < n]; the resolution exponent is ~0 (α = 0:
    every box is on the boundary, a fully fractal set)."""
    rng = np.random.default_rng(20160831)
    n_px = 1000
    lab = rng.random((n_px, n_px)) < p
    eps = 5
    r = basins.basin_entropy(lab, eps)
    k = np.arange(eps * eps + 1)
    w = binom.pmf(k, eps * eps, p)
    hk = _h(k / (eps * eps))
    mean_b = float(np.sum(w * hk))
    inner = (k > 0) & (k < eps * eps)
    mean_bb = float(np.sum(w[inner] * hk[inner]) / np.sum(w[inner]))
    sd = math.sqrt(float(np.sum(w * (hk - mean_b) ** 2)))
    se = sd / math.sqrt(r["boxes"])
    # 5 standard errors of the mean over 40 000 independent boxes
    assert abs(r["S_b"] - mean_b) < 5 * se
    assert abs(r["S_bb"] - mean_bb) < 5 * se + 1e-4
    assert abs(basins.basin_entropy_scaling(lab)["exponent"]["value"]) < 0.05


def test_the_log2_test_needs_three_outcomes():
    """Three outcomes mixed at random exceed log 2 (S_bb → log 3); three smooth sectors do not."""
    rng = np.random.default_rng(3)
    r = basins.basin_entropy(rng.integers(0, 3, (300, 300)), 5)
    assert r["outcomes"] == 3 and r["log2_exceeded"] and r["S_bb"] > 1.0
    y, x = np.mgrid[:300, :300] - 150.5
    sectors = (np.floor((np.arctan2(y, x) + math.pi) / (2 * math.pi / 3)).astype(int)) % 3
    r = basins.basin_entropy(sectors, 5)
    assert r["outcomes"] == 3 and not r["log2_exceeded"]
    # and two outcomes can never exceed it, whatever the set
    assert basins.basin_entropy(rng.random((300, 300)) < 0.5, 5)["S_bb"] <= math.log(2)


def test_escape_outcomes_split_the_unsafe_set_and_agree_with_the_safe_basin():
    """Fig. 10a's car: the safe cells are safe_basin's at the same fixed step, and both hilltops are crossed."""
    m = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)
    lab, res = basins.escape_outcomes(m, grid=40, periods=5)
    ref = basins.safe_basin(m, grid=40, periods=5, step=res.step)
    np.testing.assert_array_equal(lab == 0, ref.safe)
    np.testing.assert_array_equal(res.safe, ref.safe)
    assert set(np.unique(lab)) == {0, 1, 2}
    # escape over y1 > 0 is the mirror image of escape over y1 < 0 (the field is odd): compare the counts
    assert abs(np.count_nonzero(lab == 1) - np.count_nonzero(lab == 2)) <= 0.1 * np.count_nonzero(lab > 0)


@pytest.mark.parametrize("labels,box,match", [
    (np.zeros((10, 12), int), 2, "square"),
    (np.full((10, 10), 0.5), 2, "integers"),
    (np.zeros((10, 10), int), 6, "at most N/2"),
    (np.zeros((10, 10), int), 1, "box_pixels"),
])
def test_refusals(labels, box, match):
    with pytest.raises(InputError, match=match):
        basins.basin_entropy(labels, box)


def test_qcar_basin_json_has_the_basin_entropy(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["basin", "--grid", "40", "--periods", "2", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4",
            "--feedback-sign", "-1", "--F0", "0.2624", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    be = out["basin_entropy"]
    assert {"S_b", "S_bb", "box_pixels"} <= set(be) and be["outcomes"] == 2 and be["box_pixels"] == 5
    assert 0 < be["S_b"] < be["S_bb"] <= math.log(2)
    assert be["resolution"]["points"][0][0] == 3 and not list(tmp_path.iterdir())
