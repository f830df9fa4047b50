"""qcar.studies.resonance: the conventions Figs. 13-18 rely on.

The simulation markers are drawn over the curves at σ/ε after every small
coefficient was multiplied by ε; that is legitimate only because the
first-order response equations are homogeneous in those coefficients (with Ω
frozen at the resonance inside Λ for the hard-forced cases).  Checked here on
the theory itself, for all three resonances.
"""

import numpy as np
import pytest

from qcar import resonance
from qcar.conventions import FIGURE_FEEDBACK_SIGN, FIGURE_GAINS, STATED_FORCING
from qcar.studies import resonance as study


@pytest.mark.parametrize("kind, sigmas, tau", [
    ("primary", [-2.0, 0.1, 1.5], 0.4),
    ("superharmonic", [-1.0, 0.0, 0.5], 0.01),
    ("subharmonic", [0.85, 0.95], 1.52),
])
def test_response_is_homogeneous_in_the_small_coefficients(kind, sigmas, tau):
    p = study.figure_model(tau)
    mode = study.omega_mode(kind)
    ref = resonance.frequency_response(kind, np.array(sigmas), p, omega=mode)
    eps = 1e-3
    small = resonance.frequency_response(kind, eps * np.array(sigmas), study.scaled(p, kind, eps), omega=mode)
    np.testing.assert_allclose(small.r, ref.r, rtol=1e-9, equal_nan=True)
    np.testing.assert_array_equal(small.stable, ref.stable)


def test_scaled_keeps_delay_sign_and_hard_forcing():
    p = study.figure_model(0.4)
    q = study.scaled(p, "superharmonic", 0.01)
    assert q.tau == p.tau and q.feedback_sign == p.feedback_sign and q.F0 == p.F0
    assert q.lam == pytest.approx(0.01 * p.lam)
    assert study.scaled(p, "primary", 0.01).F0 == pytest.approx(0.01 * p.F0)


def test_figure_model_is_the_stated_case():
    p = study.figure_model(0.4)
    assert (p.b1, p.b2) == FIGURE_GAINS and p.F0 == STATED_FORCING and p.feedback_sign == FIGURE_FEEDBACK_SIGN


def test_fig18_window_holds_the_computed_folds():
    lo, hi = study.fig18_window()
    folds = resonance.saddle_nodes("subharmonic", study.figure_model(study.FIG18_TAU), -5.0, 5.0,
                                   omega=study.omega_mode("subharmonic"))
    assert lo <= study.SIGMA_RANGES["fig18"][0] and hi >= study.SIGMA_RANGES["fig18"][1]
    assert all(lo < d["sigma"] < hi for d in folds)


def test_sign_flip_is_where_the_printed_sign_stops_self_exciting():
    """a_e under the printed sign changes sign at the τ found; the figures' sign is damped there."""
    t = study.sign_flip_tau()
    p = study.figure_model(0.0, feedback_sign=-FIGURE_FEEDBACK_SIGN)
    before = resonance.effective("primary", [0.0], p.replace(tau=t - 0.01))["a_e"][0]
    after = resonance.effective("primary", [0.0], p.replace(tau=t))["a_e"][0]
    assert before > 0 > after


def test_orders_against_exact_measures_each_order_against_the_exact_orbit():
    """At the paper's coefficients (ε = 1) the primary resonance's second order lies nearer the exact orbits than
    first order over the half-peak band (issue 22: 19 % against a few per cent at Ω = 0.8 and 1.2), and each
    error is that of a theory amplitude against an exact orbit that solves Eq. (5)."""
    lo, hi = study.SIGMA_RANGES["fig13"]
    for tau in study.PRIMARY_TAUS:
        d = study.orders_against_exact("primary", tau, lo, hi)
        assert d[1]["missing"] == 0.0 and d[2]["missing"] == 0.0
        assert abs(d[2]["worst"]) < 0.5 * abs(d[1]["worst"])
        # the peak amplitudes: second order within 5 % of the exact peak (first order is not held to it)
        assert abs(d[2]["peak"] / d["exact"]["peak"] - 1.0) < 0.05
    from qcar.orbits import off_grid_residual

    resp = study.exact_response("primary", 0.4, lo, hi, 1.0)
    orbit = max((bp.orbit for br in resp.branches for bp in br.points if bp.stable),
                key=lambda o: o.amplitude("primary"))
    assert off_grid_residual(orbit) < 1e-7      # the orbit the errors are measured against solves Eq. (5)
