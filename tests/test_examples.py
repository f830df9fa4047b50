"""examples/own_vehicle.py runs and its numbers are consistent with independent checks."""

import os
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_own_vehicle_example_runs_quick(tmp_path):
    r = subprocess.run([sys.executable, os.path.join(REPO, "examples", "own_vehicle.py"), "--quick",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    # Section 2: omega = sqrt(k1/M) for the example's vehicle (M = 320 kg, k1 = 18000 N/m)
    omega = float(re.search(r"omega = ([0-9.]+)", out).group(1))
    assert abs(omega - (18000 / 320) ** 0.5) < 1e-3
    assert re.search(r"the equilibrium is (stable|unstable)", out)
    assert re.search(r"Melnikov threshold F0c = [0-9.]+", out)
    assert "safe basin on a 40 x 40 grid" in out
    assert re.search(r"primary resonance: peak amplitude [0-9.]+", out)
    assert (tmp_path / "own_vehicle_basin.png").stat().st_size > 5000
