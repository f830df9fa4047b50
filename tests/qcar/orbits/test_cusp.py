"""The exact critical force (the cusp of the folds, by fold continuation) against multiple scales as ε halves,
and the change in the number of folds across it."""

import numpy as np
import pytest

from qcar import resonance as theory
from qcar.orbits import frequency_response
from qcar.orbits.continuation import follow_cusp
from qcar.orbits.responses import critical_force
from qcar.studies.resonance import figure_model, scaled


def _exact(kind, base, eps):
    c = critical_force(scaled(base, kind, eps), kind)
    F = c.F_critical / (eps if kind == "primary" else 1.0)     # the primary's F0 is scaled by ε too
    return c, F


@pytest.mark.parametrize("kind,tau", [("primary", 0.4), ("superharmonic", 0.4)])
def test_cusp_meets_multiple_scales_at_order_eps(kind, tau):
    """β = 0 (the theory has a cusp; with the paper's β it has none): |F_c(ε) − F_c^ms| halves with ε."""
    base = figure_model(tau, beta=0.0)
    ms = theory.critical_force(kind, base, omega="tied" if kind == "primary" else "resonant")
    errs, sig = [], []
    for eps in (0.04, 0.02, 0.01):
        c, F = _exact(kind, base, eps)
        assert c.type == "cusp"
        errs.append(abs(F - ms.F_critical))
        sig.append(abs(float(theory.detuning(kind, c.omega)) / eps - ms.sigma))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((1.6 < ratios) & (ratios < 2.4)), ratios          # first order in ε
    assert errs[-1] < 0.05 * ms.F_critical
    assert sig[-1] < sig[0]


def test_the_number_of_folds_changes_at_the_cusp():
    """Just above the exact critical force the response has two folds, just below none."""
    base = figure_model(0.4, beta=0.0)
    eps = 0.02
    c, _ = _exact("primary", base, eps)
    m = scaled(base, "primary", eps)
    lo, hi = c.omega - 0.02, c.omega + 0.02
    counts = []
    for F in (c.F_critical * (1 + 1e-4), c.F_critical * (1 - 1e-4)):
        resp = frequency_response(m.replace(F0=F), "primary", lo, hi, stability=False, simulate=0, seeds=0,
                                  density=80)
        counts.append(sum(bp.bifurcation == "fold" for bp in resp.bifurcations))
    assert counts == [2, 0]


def test_cusp_followed_in_tau_matches_a_fresh_search():
    base = scaled(figure_model(0.0, beta=0.0), "primary", 0.02)
    first = critical_force(base.replace(tau=0.3), "primary")
    followed = follow_cusp(first.fold_point, "tau", [0.35, 0.4])[-1]
    fresh = critical_force(base.replace(tau=0.4), "primary")
    assert followed.F0 == pytest.approx(fresh.F_critical, rel=1e-8)
    assert followed.omega == pytest.approx(fresh.omega, rel=1e-8)


def test_no_cusp_is_refused_in_one_sentence():
    """With the paper's β the theory has no cusp; the exact search finds no folds either (InputError)."""
    from qcar.errors import InputError

    with pytest.raises(InputError, match="no cusp"):
        critical_force(scaled(figure_model(0.4), "primary", 0.02), "primary", start_forces=(0.005, 0.01))
