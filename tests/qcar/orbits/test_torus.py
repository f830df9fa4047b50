"""Torus points (issue 23, item 2): the rotation number of the critical multipliers against the second frequency
of the simulated response past the point, which must be quasi-periodic there and periodic where the orbit is
stable."""

import json

import numpy as np
import pytest

from qcar.cli import main
from qcar.model import Model
from qcar.orbits import force_response, torus
from qcar.orbits.floquet import floquet_multipliers


@pytest.fixture(scope="module")
def section4():
    """Section 4's case without feedback at Ω = 0.8: from rest, the symmetric orbit is unstable (the self-excited
    cycle) until a torus point, where the forcing stabilises it."""
    return force_response(Model(Omega=0.8, feedback_sign=-1), "primary", 0.0, 0.35, density=15, simulate=0,
                          tori=True)


def test_past_the_torus_point_the_response_is_quasi_periodic_at_the_predicted_frequency(section4):
    (t,) = section4.tori
    bp = next(b for br in section4.branches for b in br.bifurcations if b.bifurcation == "torus")
    mu = floquet_multipliers(bp.orbit, tol=1e-12).multipliers
    pair = mu[np.argmin(np.abs(np.abs(mu) - 1))]
    assert abs(abs(pair) - 1) < 1e-9 and t["rotation_number"] == pytest.approx(abs(np.angle(pair)) / (2 * np.pi))
    assert t["simulated_at"] < t["at"]                       # the orbit is unstable below the point
    assert t["quasi_periodic"] and t["section_coverage"] > 0.95
    # the multipliers' angle predicts the second frequency modulo Ω: ω₂ = Ω(n ± ρ), here to 0.1 % of Ω
    assert t["rotation_mismatch"] < 1e-3
    assert abs(t["frequency_ratio"] - round(t["frequency_ratio"])) > 0.05      # not a harmonic of Ω


def test_where_the_orbit_is_stable_the_response_is_periodic(section4):
    """Between the torus point and the pitchfork the period-1 orbit is stable: the same measurement finds a
    section of one point and no quasi-periodicity."""
    (t,) = section4.tori
    q = torus.measure(Model(Omega=0.8, feedback_sign=-1, F0=0.1), transient=200)
    assert not q.quasi_periodic and q.distinct == 1


def test_continuation_follows_torus_points_from_the_cli(tmp_path, capsys):
    png = tmp_path / "t.png"
    code = main(["continuation", "force-response", "--omega", "0.8", "--F0-range", "0", "0.2", "--feedback-sign",
                 "-1", "--density", "12", "--simulate", "0", "--seeds", "0", "--follow", "torus", "--torus-png",
                 str(png), "--json"])
    res = capsys.readouterr()
    assert code == 0, res.err
    (t,) = json.loads(res.out)["tori"]
    assert t["quasi_periodic"] and "section" not in t and png.stat().st_size > 10_000
    assert "torus point at F0 = " in res.err
    assert main(["continuation", "force-response", "--omega", "0.8", "--F0-range", "0", "0.2",
                 "--torus-png", str(tmp_path / "u.png")]) == 2
    assert "goes with --follow torus" in capsys.readouterr().err
