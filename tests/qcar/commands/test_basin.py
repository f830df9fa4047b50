"""qcar simulate / basin / basin-dimension: outputs, files and exit codes."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from qcar import dde
from qcar.cli import main
from qcar.model import Model


def run(args):
    p = subprocess.run([sys.executable, "-c", "import sys; from qcar.cli import main; sys.exit(main(sys.argv[1:]))",
                        *args], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def test_simulate_json_matches_the_api(tmp_path):
    csv = tmp_path / "traj.csv"
    code, out, err = run(["simulate", "--y1", "0.2", "--y2", "0", "--t-end", "5", "--b1", "0.3", "--b2", "0.8",
                          "--tau", "0.4", "--F0", "0.2624", "--feedback-sign", "-1", "--json", "--csv", str(csv)])
    assert code == 0, err
    d = json.loads(out)
    assert set(d) >= {"t", "y1", "y2", "escaped"}
    sol = dde.solve(Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1), 0.2, 0.0, 5.0)
    assert d["y1"] == sol.y1[0] and d["y2"] == sol.y2[0] and d["escaped"] is False
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert rows[0].tolist() == [0.0, 0.2, 0.0] and rows[-1, 0] == 5.0
    assert rows[-1, 1] == pytest.approx(d["y1"], abs=1e-12)


@pytest.mark.parametrize("args", [
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--tau", "-0.1"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "0"],
    ["simulate", "--y1", "nan", "--y2", "0", "--t-end", "1"],
    ["basin", "--grid", "7"],
    ["basin", "--grid", "8", "--window", "1", "1", "0", "1"],
    ["basin", "--grid", "8", "--periods", "0"],
    ["basin", "--grid", "8", "--tau", "-1"],
    ["basin", "--grid", "8", "--npy", "/nonexistent/dir/x.npy"],
])
def test_bad_input_exits_2_with_one_line(args, capsys):
    try:
        code = main(args)
    except SystemExit as e:  # argparse type errors exit from the parser
        code = e.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_basin_json_npy_png_and_dimension_roundtrip(tmp_path):
    npy, png = tmp_path / "b.npy", tmp_path / "b.png"
    code, out, err = run(["basin", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--F0", "0.2624",
                          "--feedback-sign", "-1", "--grid", "32", "--periods", "3", "--json",
                          "--npy", str(npy), "--png", str(png)])
    assert code == 0, err
    d = json.loads(out)  # stdout is exactly one JSON object
    assert "\r" not in err  # the progress bar is off when stderr is not a terminal (qcar.progress)
    for key in ("safe_fraction", "dimension_safe_set", "dimension_boundary", "uncertainty_exponent", "grid",
                "window", "periods", "escape"):
        assert key in d
    safe = np.load(npy)
    assert safe.dtype == bool and safe.shape == (32, 32) and png.stat().st_size > 1000
    assert d["safe_fraction"] == pytest.approx(safe.mean())
    assert d["escape"] == pytest.approx(2 * math.sqrt(-1 / Model().lam))
    code, out2, err = run(["basin-dimension", "--npy", str(npy), "--json"])
    assert code == 0, err
    d2 = json.loads(out2)
    assert d2["dimension_boundary"]["value"] == pytest.approx(d["dimension_boundary"]["value"])
    assert d2["uncertainty_exponent"]["value"] == pytest.approx(d["uncertainty_exponent"]["value"])


def test_basin_dimension_refuses_missing_and_bad_files(tmp_path, capsys):
    assert main(["basin-dimension", "--npy", str(tmp_path / "none.npy")]) == 2
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((4, 4), dtype=bool))
    assert main(["basin-dimension", "--npy", str(bad)]) == 2
    txt = tmp_path / "x.npy"
    txt.write_text("not an array")
    assert main(["basin-dimension", "--npy", str(txt)]) == 2
