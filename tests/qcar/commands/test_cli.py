"""CLI conventions: --help, --json on stdout only, one-sentence errors with exit 2."""

import json
import math
import os

import pytest

from qcar.cli import build_parser, main


def _subcommands():
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return sorted(action.choices)


@pytest.mark.parametrize("name", _subcommands())
def test_every_subcommand_has_help(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: qcar" in out


def test_params_json_against_hand_computed_values(qcar_cli):
    res = qcar_cli("params", "--json")
    assert res.returncode == 0
    got = json.loads(res.stdout)
    # Section 2 data: M = 240, k1 = 160000, k2 = -300000, C1 = -250, C2 = 25 (SI).
    assert got["lam"] == pytest.approx(-300000 / 160000, rel=1e-15)
    assert got["alpha"] == pytest.approx(-250 / math.sqrt(160000 * 240), rel=1e-14)
    assert got["beta"] == pytest.approx(25 / 240 * math.sqrt(160000 / 240), rel=1e-14)
    assert got["omega"] == pytest.approx(math.sqrt(160000 / 240), rel=1e-15)
    assert got["gamma"] == pytest.approx(25 * 160000 / (240 * -250), rel=1e-14)
    assert "F0" not in got


def test_params_with_a_road_input(qcar_cli):
    res = qcar_cli("params", "--A", "0.01", "--Omega0", "20", "--json")
    got = json.loads(res.stdout)
    Om = 20 / math.sqrt(160000 / 240)
    assert got["Omega"] == pytest.approx(Om, rel=1e-14)
    assert got["F0"] == pytest.approx(0.01 * Om**2, rel=1e-14)


@pytest.mark.parametrize("args", [("--M", "-1"), ("--k1", "0"), ("--M", "nan"), ("--A", "0.01"),
                                  ("--C1", "0")])
def test_params_refuses_bad_input(qcar_cli, args):
    res = qcar_cli("params", *args, "--json")
    assert res.returncode == 2
    assert res.stdout == ""
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr


def test_figures_fig2(tmp_path, qcar_cli):
    res = qcar_cli("figures", "--only", "fig2", "--out", str(tmp_path), "--json")
    assert res.returncode == 0, res.stderr
    files = json.loads(res.stdout)["files"]
    assert files and all(os.path.getsize(f) > 10_000 for f in files)


def test_figures_refuses_unknown_and_unwritable(tmp_path, qcar_cli):
    res = qcar_cli("figures", "--only", "fig99", "--out", str(tmp_path))
    assert res.returncode == 2 and "unknown figure" in res.stderr
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = qcar_cli("figures", "--only", "fig2", "--out", str(blocker / "sub"))
    assert res.returncode == 2 and "Traceback" not in res.stderr


@pytest.mark.slow  # CI runs `qcar derive --check` as its own step; test_emit checks freshness in-process
def test_derive_check_passes(qcar_cli):
    res = qcar_cli("derive", "--check")
    assert res.returncode == 0, res.stdout[-2000:]


@pytest.mark.slow  # every derivation and every judgement: minutes; tests/derive/test_verify.py covers the parts
def test_verify_json_lists_every_equation(tmp_path, qcar_cli):
    errata = tmp_path / "errata.md"
    res = qcar_cli("verify", "--json", "--errata", str(errata))
    assert res.returncode == 0, res.stderr[-2000:]
    rows = json.loads(res.stdout)["equations"]
    ids = {r["id"] for r in rows}
    assert {f"eq{i}" for i in range(1, 33)} <= ids
    assert {"hamiltonian", "heteroclinic_orbit", "melnikov_D1", "melnikov_D2", "ae_primary",
            "sigma_e_primary", "rc_primary", "P_primary", "Q_primary"} <= ids
    for r in rows:
        assert set(r) >= {"id", "section", "status", "printed", "rederived", "note"}
        assert r["status"] in ("match", "differs", "not-yet-derived", "not-comparable")
    assert all(r["status"] != "not-yet-derived" for r in rows if r["section"] == "2")
    assert "| eq8 " in errata.read_text().replace("[eq8](#eq8)", "eq8 ")


def test_verify_json_for_one_section(qcar_cli):
    res = qcar_cli("verify", "--section", "3", "--json", "--no-errata")
    assert res.returncode == 0, res.stderr[-2000:]
    rows = json.loads(res.stdout)["equations"]
    assert {r["id"] for r in rows} >= {"eq9", "eq10", "eq11", "eq12"}
    assert all(r["section"] == "3" for r in rows)
    assert all(r["status"] in ("match", "differs", "not-comparable") for r in rows)


def test_verify_refuses_unknown_section(qcar_cli):
    res = qcar_cli("verify", "--section", "9", "--no-errata")
    assert res.returncode == 2 and "section" in res.stderr


# ---------------------------------------------------------------- conventions every command shares

@pytest.mark.parametrize("argv", [
    ["melnikov", "integrals", "--tau", "0", "0.4", "1"],
    ["melnikov", "threshold", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4"],
    ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--count", "2"],
    ["params"],
    ["simulate", "--y1", "0.1", "--y2", "0", "--t-end", "1"],
    ["resonance", "primary", "--sigma", "0", "--F0", "0.1", "--alpha", "0.1"],
])
def test_the_human_result_goes_to_stdout(argv, capsys):
    """`qcar ... > file` must capture the result (it used to go to stderr for most commands)."""
    assert main(argv) == 0
    res = capsys.readouterr()
    assert res.out.strip(), "nothing on stdout"


@pytest.mark.parametrize("value", ["-2e-3", "-1E-9", "-.5", "-3"])
def test_negative_numbers_are_option_values(value, capsys):
    assert main(["melnikov", "threshold", "--lam", value, "--json"]) in (0, 2)
    err = capsys.readouterr().err
    assert "expected one argument" not in err


def test_negative_scientific_lambda_is_read_as_a_number(capsys):
    assert main(["melnikov", "threshold", "--lam", "-2e-3", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["lam"] == -2e-3


def test_a_bug_is_not_bad_input(monkeypatch):
    """Only InputError is "bad input" (exit 2); any other exception propagates as the bug it is."""
    import qcar.melnikov

    def broken(model, **kw):
        raise ValueError("an internal bug that happens to be a ValueError")

    monkeypatch.setattr(qcar.melnikov, "critical_forcing", broken)
    with pytest.raises(ValueError, match="internal bug"):
        main(["melnikov", "threshold"])


def test_a_bug_shows_a_traceback_and_exit_1(qcar_cli, tmp_path):
    """From the console: a non-input exception is a traceback and exit code 1, not one sentence and 2."""
    script = tmp_path / "boom.py"
    script.write_text("import qcar.melnikov, sys\n"
                      "def broken(model, **kw):\n    raise ValueError('bug')\n"
                      "qcar.melnikov.critical_forcing = broken\n"
                      "from qcar.cli import main\nsys.exit(main(['melnikov', 'threshold']))\n")
    import subprocess
    import sys

    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True)
    assert r.returncode == 1 and "Traceback" in r.stderr


def test_building_the_parser_imports_no_heavy_library():
    """`qcar --help` and option defaults must not pull in numba, scipy, SymPy, matplotlib or Dask."""
    import subprocess
    import sys

    code = ("import sys\nfrom qcar.cli import build_parser\nbuild_parser()\n"
            "names = ('numba', 'scipy', 'sympy', 'matplotlib', 'dask', 'distributed')\n"
            "heavy = [m for m in names if m in sys.modules]\n"
            "print(','.join(heavy))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == ""
