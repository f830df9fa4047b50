"""Figs. 13-18: the conventions the figures rely on.

The simulation markers are drawn over the curves at σ/ε after every small
coefficient was multiplied by ε; that is legitimate only because the
first-order response equations are homogeneous in those coefficients (with Ω
frozen at the resonance inside Λ for the hard-forced cases).  Checked here on
the theory itself, for all three resonances.
"""

import numpy as np
import pytest

from qcar.figures import fig_resonance as figs

resonance = pytest.importorskip("qcar.resonance")


@pytest.mark.parametrize("kind, sigmas, tau", [
    ("primary", [-2.0, 0.1, 1.5], 0.4),
    ("superharmonic", [-1.0, 0.0, 0.5], 0.01),
    ("subharmonic", [0.85, 0.95], 1.52),
])
def test_response_is_homogeneous_in_the_small_coefficients(kind, sigmas, tau):
    p = figs.figure_params(tau)
    mode = figs.omega_mode(kind)
    ref = resonance.frequency_response(kind, np.array(sigmas), p, omega=mode)
    eps = 1e-3
    q = figs.ModelParameters(**figs.scaled(p, kind, eps))
    small = resonance.frequency_response(kind, eps * np.array(sigmas), q, omega=mode)
    np.testing.assert_allclose(small.r, ref.r, rtol=1e-9, equal_nan=True)
    np.testing.assert_array_equal(small.stable, ref.stable)


def test_scaled_keeps_delay_sign_and_hard_forcing():
    p = figs.figure_params(0.4)
    d = figs.scaled(p, "superharmonic", 0.01)
    assert d["tau"] == p.tau and d["feedback_sign"] == p.feedback_sign and d["F0"] == p.F0
    assert d["lam"] == pytest.approx(0.01 * p.lam)
    assert figs.scaled(p, "primary", 0.01)["F0"] == pytest.approx(0.01 * p.F0)


def test_branch_columns_break_at_folds():
    """Sorted roots change identity where their count changes: no line may join them there."""
    r = np.array([[0.1, np.nan, np.nan], [0.2, 0.5, 0.9], [0.25, 0.45, 0.95], [1.0, np.nan, np.nan]])
    _, out, _ = figs._breaks(np.arange(4.0), r, np.ones_like(r, dtype=bool))
    assert np.all(np.isnan(out[1])) and np.all(np.isnan(out[3]))
    assert out[2, 0] == 0.25 and out[0, 0] == 0.1


def test_fig18_window_holds_the_computed_folds():
    lo, hi = figs.fig18_window()
    folds = resonance.saddle_nodes("subharmonic", figs.figure_params(figs.FIG18_TAU), -5.0, 5.0,
                                   omega=figs.omega_mode("subharmonic"))
    assert lo <= figs.SIGMA_RANGES["fig18"][0] and hi >= figs.SIGMA_RANGES["fig18"][1]
    assert all(lo < d["sigma"] < hi for d in folds)


@pytest.mark.slow
def test_report_covers_every_figure_and_claim(tmp_path):
    from qcar import resonance_report

    md = resonance_report.report(tmp_path, full=False)
    assert not md.lstrip().startswith("#")  # a section body, no top heading
    for k in range(13, 19):
        assert f"(fig{k}.png)" in md
    assert md.count("Verdict:") >= 3
    assert "appropriate feedback removes the subharmonic" in md
