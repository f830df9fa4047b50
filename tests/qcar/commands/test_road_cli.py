"""``qcar road`` (issue 24): the JSON keys the issue lists, the same seed giving the same bytes, the paper's car and
both example cars, ``--compare-control``; bad input is one sentence and exit 2 (the hostile suite has more).

Each run is a few realisations of a few seconds (about a second each on one core)."""

import json
from pathlib import Path

import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"
SMALL = ["--speed", "10", "30", "2", "--realisations", "3", "--duration", "4"]

SPEED_KEYS = {"speed_m_s", "a_w_rms_m_s2", "a_w_rms_ci", "comfort_band", "accel_rms_m_s2", "travel_rms_m",
              "travel_rms_ci", "exceedance_fraction", "escaped_fraction", "linear"}


def _json(argv, capsys):
    assert main(argv + ["--json"]) == 0
    out = capsys.readouterr().out
    return json.loads(out), out


@pytest.mark.parametrize("car", ["hardening", "softening", None], ids=["hardening", "softening", "paper"])
def test_json_has_the_issues_keys(car, capsys):
    argv = ["road", "--class", "C", *SMALL] + ([] if car is None else ["--vehicle", str(VEHICLES / f"{car}.toml")])
    data, _ = _json(argv, capsys)
    assert set(data["road"]) >= {"class", "Gd_n0_m3", "waviness"} and data["road"]["class"] == "C"
    assert data["road"]["Gd_n0_m3"] == pytest.approx(256e-6)
    assert data["realisations"] == 3 and data["duration_s"] == 4.0
    assert [s["speed_m_s"] for s in data["speeds"]] == [10.0, 30.0]
    for s in data["speeds"]:
        assert SPEED_KEYS <= set(s)
        assert set(s["linear"]) >= {"accel_rms_m_s2", "travel_rms_m"}
        assert s["a_w_rms_ci"][0] <= s["a_w_rms_m_s2"] <= s["a_w_rms_ci"][1]
        assert s["escaped_fraction"] == 0.0
    # comfort gets worse with speed on the same road
    assert data["speeds"][1]["a_w_rms_m_s2"] > data["speeds"][0]["a_w_rms_m_s2"]
    if car is None:
        assert data["car"]["source"].startswith("the paper's car")


def test_same_seed_same_bytes(capsys):
    argv = ["road", "--vehicle", str(VEHICLES / "hardening.toml"), *SMALL, "--seed", "4"]
    _, a = _json(argv, capsys)
    _, b = _json(argv, capsys)
    assert a == b
    _, c = _json(argv[:-1] + ["5"], capsys)
    assert c != a


def test_compare_control_and_files(tmp_path, capsys):
    csv, png = tmp_path / "r.csv", tmp_path / "r.png"
    data, _ = _json(["road", "--vehicle", str(VEHICLES / "softening.toml"), *SMALL, "--compare-control",
                     "--delays", "2", "--csv", str(csv), "--png", str(png)], capsys)
    assert data["car"]["controlled"] and len(data["passive"]["speeds"]) == 2
    d = data["delay"]
    assert d["margin_ms"] is not None and d["margin_ms"] > data["car"]["delay_ms"]
    assert [p["delay_ms"] for p in d["points"]][0] == 0.0
    assert csv.read_text().count("\n") == 1 + 4 and png.stat().st_size > 1000
    # --no-control is the passive car
    passive, _ = _json(["road", "--vehicle", str(VEHICLES / "softening.toml"), *SMALL, "--no-control"], capsys)
    assert not passive["car"]["controlled"]
    assert passive["speeds"] == data["passive"]["speeds"]


def test_text_output(capsys):
    assert main(["road", "--vehicle", str(VEHICLES / "hardening.toml"), *SMALL]) == 0
    out = capsys.readouterr().out
    assert "ISO 8608 class C road" in out and "comfort (ISO 2631-1)" in out


@pytest.mark.parametrize("argv, says", [
    (["--class", "Q"], "road class"),
    (["--speed", "30", "10", "3"], "LO < HI"),
    (["--realisations", "1"], "--realisations"),
    (["--no-control", "--compare-control"], "contradict"),
    (["--max-minutes", "1e-6"], "--max-minutes"),
])
def test_bad_input_is_one_sentence(argv, says, capsys):
    assert main(["road", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0]


def test_compare_control_needs_a_controller(tmp_path, capsys):
    car = tmp_path / "car.toml"
    car.write_text("[vehicle]\nM = 400.0\nk1 = 25000.0\nk2 = 5.0e5\nC1 = 1500.0\nC2 = 100.0\n")
    assert main(["road", "--vehicle", str(car), "--compare-control"]) == 2
    assert "no [control]" in capsys.readouterr().err


def test_sweep_road_is_qcar_road_at_each_point(tmp_path, capsys):
    """``qcar sweep road`` (tiles, here serial) gives at a grid point what ``qcar road`` gives for the same car, given
    by its vehicle file or by its dimensionless coefficients and natural frequency."""
    import numpy as np

    from qcar.vehicle import load

    v = load(VEHICLES / "hardening.toml")
    d = v.dimensionless()
    coef = ["--omega-n", repr(v.omega), "--lam", repr(d["lam"]), "--alpha", repr(d["alpha"]), "--beta",
            repr(d["beta"]), "--b1", repr(d["b1"]), "--b2", repr(d["b2"]), "--feedback-sign", str(v.sign)]
    grid = ["--x", "speed", "10", "30", "2", "--y", "tau", "0", repr(d["tau"]), "2", "--realisations", "3",
            "--duration", "4", "--scheduler", "serial", "--quiet"]
    direct, _ = _json(["road", "--vehicle", str(VEHICLES / "hardening.toml"), *SMALL], capsys)
    for i, given in enumerate((coef, ["--vehicle", str(VEHICLES / "hardening.toml")])):
        assert main(["sweep", "road", *grid, *given, "--out", str(tmp_path / f"s{i}")]) == 0
        capsys.readouterr()
        values = np.load(tmp_path / f"s{i}" / "result-a_w_rms_m_s2.npy")
        assert values[1, 0] == pytest.approx(direct["speeds"][0]["a_w_rms_m_s2"], rel=1e-12)
        assert values[1, 1] == pytest.approx(direct["speeds"][1]["a_w_rms_m_s2"], rel=1e-12)


@pytest.mark.slow
def test_a_declared_model(capsys):
    """(slow: it compiles the road kernel for a declared field, about 9 s with an empty numba cache.)"""
    models = VEHICLES.parent / "models"
    data, _ = _json(["road", "--model", str(models / "asymmetric-spring.toml"), "--omega-n", "7.9", "--coef",
                     "alpha=0.3", *SMALL], capsys)
    assert data["car"]["source"].startswith("the declared model") and not data["car"]["controlled"]
    assert data["speeds"][0]["linear"] is not None


def test_a_declared_model_needs_its_time_unit(capsys):
    assert main(["road", "--model", str(VEHICLES.parent / "models" / "asymmetric-spring.toml")]) == 2
    assert "--omega-n" in capsys.readouterr().err
