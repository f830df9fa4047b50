"""Period-2 branches (issue 23, item 1): branch switching at a period doubling, the cascade and its ratios, checked
against Feigenbaum's constant, the Floquet multipliers and long simulations."""

import json

import numpy as np
import pytest

from qcar import dde
from qcar.cli import main
from qcar.model import Model
from qcar.orbits import force_response
from qcar.orbits.floquet import floquet_multipliers
from qcar.orbits.responses import harmonics

FEIGENBAUM = 4.669201609


@pytest.fixture(scope="module")
def cascade():
    """Section 4's case (the paper's car without feedback at Ω = 0.8, F0 from rest): on the asymmetric branch a
    period doubling, then the period-2 and period-4 branches it starts."""
    return force_response(Model(Omega=0.8, feedback_sign=-1), "primary", 0.0, 0.35, density=15, simulate=0,
                          doublings=2)


def test_the_cascade_doubles_and_its_ratio_is_feigenbaums(cascade):
    (chain,) = cascade.cascades
    assert len(chain) == 3 and chain[0] < chain[1] < chain[2]
    assert {p["period_multiple"] for p in cascade.points()} == {1, 2, 4}
    (ratio,) = cascade.doubling_ratios[0]
    # the first ratio of a period-doubling cascade is already within a few per cent of its limit δ
    assert abs(ratio - FEIGENBAUM) < 0.03 * FEIGENBAUM
    # every located doubling has a multiplier at −1, on the orbit of the period it doubles
    for br in cascade.branches:
        for bp in br.bifurcations:
            if bp.bifurcation == "period-doubling":
                m = floquet_multipliers(bp.orbit, tol=1e-12).multipliers
                assert np.min(np.abs(m + 1)) < 1e-8


def test_a_period_2_orbit_is_the_attractor_of_a_long_simulation(cascade):
    """Between the first two doublings the stable period-2 orbit is what Eq. (5) settles on from beside the
    unstable period-1 orbit: its state at successive forcing periods alternates between the orbit's two (or its
    mirror image's, −y(t + π/Ω)), and its Ω/2 harmonic is the orbit's."""
    two = [bp for br in cascade.branches for bp in br.points
           if bp.orbit.multiple == 2 and bp.floquet is not None and bp.floquet.stable and bp.bifurcation is None]
    bp = min(two, key=lambda b: b.floquet.max_abs)
    orbit, m = bp.orbit, bp.orbit.model
    T = 2 * np.pi / m.Omega
    y0 = orbit.evaluate([0.0])[:, 0]
    periods = 400
    times = T * np.arange(periods - 8, periods + 1)
    sol = dde.solve(m, y0[0] + 1e-3, y0[1], periods * T, sample_times=times)
    sim = sol.samples[:, 0, 0]
    assert abs(sim[-1] - sim[-2]) > 1e-3 and abs(sim[-1] - sim[-3]) < 1e-6      # period 2 at the section
    own = orbit.evaluate([0.0, T])[0]
    mirror = -orbit.evaluate([T / 2, 3 * T / 2])[0]
    pair = np.sort(sim[-2:])
    assert min(np.max(np.abs(pair - np.sort(own))), np.max(np.abs(pair - np.sort(mirror)))) < 1e-6
    # the Ω/2 content of the simulated last two periods against the orbit's harmonics
    t = periods * T - 2 * T + 2 * T * np.arange(256) / 256
    y = dde.solve(m, y0[0] + 1e-3, y0[1], periods * T, sample_times=t).samples[:, 0, 0]
    half = 2 * abs(np.fft.fft(y)[1]) / y.size
    assert half == pytest.approx(harmonics(orbit, "primary")[0], rel=1e-4)


def test_cascade_figure_draws_the_orbits_beside_a_given_sweep(cascade, tmp_path):
    from qcar.figures import save_figure
    from qcar.figures.fig_cascade import cascade_figure

    c = cascade.cascades[0]
    fake = [(c[0], np.full(4, -0.3)), (c[1], np.array([-0.2, -0.35, -0.2, -0.35]))]
    path = save_figure(cascade_figure(cascade, simulated=fake), tmp_path / "c.png")
    assert path.stat().st_size > 10_000


def test_continuation_follows_period_doubling_from_the_cli(tmp_path, capsys):
    code = main(["continuation", "force-response", "--omega", "0.8", "--F0-range", "0", "0.35", "--feedback-sign",
                 "-1", "--density", "12", "--simulate", "0", "--seeds", "0", "--follow", "period-doubling",
                 "--doublings", "1", "--json"])
    res = capsys.readouterr()
    assert code == 0, res.err
    data = json.loads(res.out)
    (c,) = data["cascades"]
    assert len(c["doublings"]) == 2 and c["ratios"] == []
    two = [p for p in data["points"] if p["period_multiple"] == 2]
    assert two and all(p["amplitude"] == p["harmonics"][0] and p["multiple"] == 2 for p in two)
    assert "period doublings at F0 = " in res.err
    # refused before any work
    for extra, words in ((["--cascade-png", str(tmp_path / "c.png")], "goes with --follow"),
                         (["--follow", "period-doubling", "--doublings", "9"], "at most")):
        assert main(["continuation", "force-response", "--omega", "0.8", "--F0-range", "0", "0.35",
                     *extra]) == 2
        assert words in capsys.readouterr().err


def test_a_switch_whose_corrector_leaves_the_domain_is_a_convergence_failure(cascade, monkeypatch):
    """At the paper's gains with β = 0 and F0 = 4.4 the corrector of a symmetry-breaking switch stepped to Ω < 0 and
    the model's own check (an InputError) escaped the response; a switch that leaves the domain has not converged,
    and the response goes on without that branch."""
    from qcar.errors import InputError
    from qcar.orbits import branches
    from qcar.orbits.fourier import ConvergenceFailure

    def wander(*a, **k):
        raise InputError("Omega must be > 0, got -0.526172")

    monkeypatch.setattr(branches, "_correct", wander)
    pd = next(bp for br in cascade.branches for bp in br.bifurcations if bp.bifurcation == "period-doubling")
    with pytest.raises(ConvergenceFailure, match="left the model's domain"):
        branches.switch_period_doubling(pd, "F0", 0.0, 0.35)
