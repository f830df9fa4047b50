"""``qcar continuation``: JSON on stdout only, the points in continuation order, outputs, --vehicle, refusals."""

import json

import numpy as np
import pytest

from qcar.model import Model
from qcar.orbits import solve_orbit

_GAINS = ("--tau", "0.4", "--b1", "0.3", "--b2", "0.8", "--feedback-sign", "-1")
KEYS = {"amplitude", "max_abs_y1", "stable", "floquet_max_abs", "bifurcation"}


def test_frequency_response_json(qcar_cli, tmp_path):
    csv, png = tmp_path / "fr.csv", tmp_path / "fr.png"
    r = qcar_cli("continuation", "frequency-response", "--F0", "0.2624", *_GAINS, "--omega-range", "0.6", "1.6",
                 "--density", "15", "--simulate", "0", "--json", "--csv", str(csv), "--png", str(png))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)                       # exactly one JSON object on stdout
    assert set(d) >= {"points", "residual_max"} and d["residual_max"] < 1e-8
    pts = d["points"]
    assert pts and KEYS | {"omega"} <= set(pts[0])
    om = np.array([p["omega"] for p in pts])
    assert om[0] == pytest.approx(0.6, abs=1e-12) and om[-1] == pytest.approx(1.6, abs=1e-9)
    assert np.all(np.diff(om) > 0)                 # one branch, no fold here: continuation order is Ω order
    # each point is an orbit of Eq. (5): solved again at its Ω, the same resonant amplitude
    p = pts[len(pts) // 2]
    m = Model(tau=0.4, b1=0.3, b2=0.8, feedback_sign=-1, F0=0.2624, Omega=p["omega"])
    assert solve_orbit(m).amplitude("primary") == pytest.approx(p["amplitude"], rel=1e-10)
    assert all(q["stable"] == (q["floquet_max_abs"] < 1) for q in pts)
    assert csv.read_text().splitlines()[0].startswith("omega,amplitude,max_abs_y1,stable,floquet_max_abs")
    assert png.stat().st_size > 1000
    assert "omega-response over" in r.stderr and "\r" not in r.stderr   # the summary on stderr; no bar in a pipe


def test_force_response_finds_the_asymmetric_branch(qcar_cli):
    r = qcar_cli("continuation", "force-response", "--omega", "0.8", "--F0-range", "0", "0.35", "--feedback-sign",
                 "-1", "--density", "15", "--simulate", "0", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    kinds = [p["bifurcation"] for p in d["points"] if p["bifurcation"]]
    assert "torus" in kinds and "symmetry-breaking" in kinds and "period-doubling" in kinds
    assert {"F0"} | KEYS <= set(d["points"][0]) and len(d["branches"]) == 2


def test_critical_force_json(qcar_cli):
    r = qcar_cli("continuation", "critical-force", *_GAINS, "--beta", "0", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert set(d) >= {"F_critical", "omega", "amplitude"}
    assert d["type"] == "cusp" and 0 < d["F_critical"] < d["F_critical_multiple_scales"]


def test_vehicle_file_is_accepted(qcar_cli):
    r = qcar_cli("continuation", "frequency-response", "--vehicle", "examples/vehicles/softening.toml",
                 "--omega-range", "0.5", "1.5", "--density", "10", "--simulate", "0", "--seeds", "0", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["points"]


@pytest.mark.parametrize("args,word", [
    (("frequency-response", "--F0", "0.1", "--omega-range", "2", "1"), "LO < HI"),
    (("frequency-response", "--F0", "0.1", "--omega-range", "-1", "1"), "Omega > 0"),
    (("frequency-response", "--F0", "nan", "--omega-range", "1", "2"), "finite"),
    (("frequency-response", "--F0", "0.1", "--tau", "-0.5", "--omega-range", "1", "2"), "tau"),
    (("frequency-response", "--omega-range", "1", "2"), "--F0"),
    (("frequency-response", "--F0", "0.1", "--omega-range", "1", "2", "--density", "1"), "density"),
    (("force-response", "--omega", "0.8", "--F0-range", "0.5", "0.1"), "LO < HI"),
    (("frequency-response", "--F0", "0.1", "--omega-range", "1", "2", "--csv", "/nonexistent/x.csv"), "csv"),
    (("critical-force", "--tau", "0.4", "--b1", "0.3", "--b2", "0.8", "--feedback-sign", "-1",
      "--omega-range", "0.9", "1.1"), "no cusp"),
])
def test_refusals_are_one_sentence_and_exit_2(qcar_cli, args, word):
    r = qcar_cli("continuation", *args, "--json")
    assert r.returncode == 2
    assert r.stdout == ""
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith(("primary", "superharmonic"))]
    assert len(lines) == 1 and "Traceback" not in r.stderr and word in lines[0]
