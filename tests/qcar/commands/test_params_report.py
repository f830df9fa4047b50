"""qcar params (a vehicle, physical beside dimensionless) and qcar report (every analysis of one car)."""

import json
import math
from pathlib import Path

import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"


def test_params_of_a_vehicle_file(capsys):
    assert main(["params", "--vehicle", str(VEHICLES / "hardening.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    phys, dim = out["physical"], out["dimensionless"]
    assert set(dim) == {"omega", "lam", "alpha", "beta", "gamma", "b1", "b2", "tau", "Omega", "F0"}
    M, k1 = phys["M"]["value"], phys["k1"]["value"]
    assert phys["M"]["unit"] == "kg" and phys["delay"]["unit"] == "s"
    assert dim["tau"] == pytest.approx(phys["delay"]["value"] * math.sqrt(k1 / M), rel=1e-15)
    assert dim["b2"] == pytest.approx(phys["Kd"]["value"] / math.sqrt(k1 * M), rel=1e-15)
    assert dim["Omega"] == pytest.approx(2 * math.pi * phys["f0"]["value"] / math.sqrt(k1 / M), rel=1e-15)


def test_params_options_override_the_file(capsys):
    assert main(["params", "--vehicle", str(VEHICLES / "hardening.toml"), "--delay", "0.06", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["physical"]["delay"]["value"] == 0.06


def test_params_without_a_vehicle_is_the_paper_car_and_says_so(capsys):
    assert main(["params"]) == 0
    res = capsys.readouterr()
    assert "paper" in res.err and "lam" in res.out


def test_params_with_part_of_a_body_names_what_is_missing(capsys):
    assert main(["params", "--M", "400", "--k1", "25000"]) == 2
    err = capsys.readouterr().err
    assert "--k2" in err and "--C1" in err and "--C2" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("car, applicable", [("hardening", False), ("softening", True)])
def test_report_of_a_hardening_and_a_softening_car(tmp_path, capsys, car, applicable):
    out = tmp_path / car
    assert main(["report", "--vehicle", str(VEHICLES / f"{car}.toml"), "--out", str(out), "--grid", "24",
                 "--periods", "5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["melnikov"]["applicable"] is applicable
    if applicable:
        assert data["melnikov"]["road_amplitude_m"] > 0 and data["melnikov"]["reason"] == ""
    else:
        assert data["melnikov"]["F0c"] is None and "hardening" in data["melnikov"]["reason"]
    assert isinstance(data["stability"]["stable"], bool) and len(data["stability"]["rightmost"]) == 2
    assert 0 <= data["basin"]["safe_fraction"] <= 1
    assert data["resonance"]["peak_amplitude_m"] > 0 and isinstance(data["resonance"]["mms_valid"], bool)
    assert data["resonance"]["exact_peak_amplitude_m"] > 0 and data["resonance"]["exact_residual_max"] < 1e-8
    rows = (out / "primary_resonance.csv").read_text().splitlines()
    assert rows[0] == "method,branch,frequency_hz,amplitude_m,stable"
    assert {r.split(",")[0] for r in rows[1:]} == {"multiple scales", "periodic orbits"}
    text = (out / "report.md").read_text()
    assert text.index("## Summary") < text.index("## Linear stability")
    for png in out.glob("*.png"):
        assert f"]({png.name})" in text
    assert json.loads((out / "report.json").read_text()) == data


def test_report_refuses_a_directory_of_someone_elses_files(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["report", "--vehicle", str(VEHICLES / "hardening.toml"), "--out", str(tmp_path)]) == 2
    assert "--force" in capsys.readouterr().err
    assert (tmp_path / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_an_analysis_command_takes_the_vehicle(capsys):
    assert main(["stability", "roots", "--vehicle", str(VEHICLES / "hardening.toml"), "--json"]) == 0
    z = json.loads(capsys.readouterr().out)["roots"][0]
    assert main(["stability", "roots", "--vehicle", str(VEHICLES / "hardening.toml"), "--b1", "0", "--b2", "0",
                 "--json"]) == 0
    z0 = json.loads(capsys.readouterr().out)["roots"][0]
    assert z != z0   # the explicit gains override the file's controller
