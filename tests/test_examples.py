"""examples/own_vehicle.py runs for a hardening and a softening car, and its numbers check against physics."""

import math
import os
import re
import subprocess
import sys
import tomllib

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("car", ["hardening", "softening"])
def test_own_vehicle_example_runs_quick(tmp_path, car):
    path = os.path.join(REPO, "examples", "vehicles", f"{car}.toml")
    r = subprocess.run([sys.executable, os.path.join(REPO, "examples", "own_vehicle.py"), "--quick",
                        "--vehicle", path, "--out", str(tmp_path / "out")], capture_output=True, text=True,
                       timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    data = tomllib.loads(open(path).read())
    v, c = data["vehicle"], data["control"]
    # Section 2: omega = sqrt(k1/M), tau = omega * delay, straight from the file's SI values
    omega = float(re.search(r"omega = ([0-9.]+)", out).group(1))
    assert abs(omega - math.sqrt(v["k1"] / v["M"])) < 1e-3
    tau = float(re.search(r"tau = ([0-9.]+)", out).group(1))
    assert abs(tau - c["delay"] * math.sqrt(v["k1"] / v["M"])) < 1e-3
    assert re.search(r"the equilibrium is (stable|unstable)", out)
    if v["k2"] > 0:   # no saddles: the Melnikov analysis does not apply, and the example says so
        assert "Melnikov threshold: not applicable" in out and "hardening" in out
    else:
        assert re.search(r"Melnikov threshold F0c = [0-9.]+", out)
    assert "safe basin on a 32 x 32 grid" in out
    assert (tmp_path / "out" / "own_vehicle_basin.png").stat().st_size > 5000
