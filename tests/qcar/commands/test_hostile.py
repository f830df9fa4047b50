"""Hostile input, across every command: refused with exit code 2 and one sentence, before any work.

500 test cases: 494 invocations (``ALL_CASES``: the model options' bad values, a subnormal and an underflow
among them, on every command that takes them, and ``SPECIFIC``), and 6 more (their count, this count, hostile sweep
directories, a user's files, a killed writer's temporaries, a limit that does not outlive its command).  They take
about 6 s on one core (pytest -n 0).

Each invocation of the table runs in-process (``qcar.cli.main``) from an empty working directory, with the
integrator's kernel replaced by one that fails the test if it is ever called.  Each must:

* exit with code 2 (an ``InputError``, or argparse's own usage error);
* print exactly one line on stderr, with no traceback, and nothing on stdout;
* leave the working directory as it was (nothing written, not even an empty directory).

Read-back files (basin arrays, sweep manifests, tile receipts) are crafted to be hostile, and the
cases where a command could overwrite a user's file are checked too.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"
LONG = "x" * 300 + ".csv"

BAD_MODEL_VALUES = [
    ("--tau", "-1"), ("--tau", "nan"), ("--tau", "inf"), ("--tau", "-1e-9"), ("--lam", "nan"), ("--alpha", "inf"),
    ("--beta", "abc"), ("--b1", "1e309"), ("--b2", "1e300"), ("--feedback-sign", "0"), ("--feedback-sign", "2"),
    ("--feedback-sign", "x"), ("--vehicle", "/nonexistent/car.toml"), ("--vehicle", "."),
    # a subnormal or an underflow: refused as a model file's or --coef's value is (qcar.validation.exact_number)
    ("--lam", "-1e-320"), ("--b1", "5e-324"), ("--tau", "1e-400"),
]
BAD_FORCING = [("--F0", "1e308"), ("--F0", "nan"), ("--omega", "0"), ("--omega", "-0.8"), ("--omega", "1e300")]

COMMANDS_WITH_MODEL = {
    "stability roots": ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4"],
    "melnikov threshold": ["melnikov", "threshold"],
    "simulate": ["simulate", "--y1", "0.1", "--y2", "0", "--t-end", "1"],
    "basin": ["basin", "--grid", "16", "--periods", "1"],
    "resonance primary": ["resonance", "primary", "--sigma", "0", "--F0", "0.1"],
    "resonance superharmonic": ["resonance", "superharmonic", "--sigma", "0", "--F0", "0.1"],
    "resonance subharmonic": ["resonance", "subharmonic", "--sigma", "0", "--F0", "0.1"],
    "resonance critical-force": ["resonance", "critical-force", "primary", "--alpha", "0.2", "--lam", "-6"],
    "resonance sweep": ["resonance", "sweep", "primary", "--sigma", "0", "--F0", "0.1", "--tau-max", "1"],
    "continuation frequency-response": ["continuation", "frequency-response", "--omega-range", "0.8", "1.2",
                                        "--F0", "0.1"],
    "continuation force-response": ["continuation", "force-response", "--omega", "0.9", "--F0-range", "0", "0.2"],
    "continuation critical-force": ["continuation", "critical-force"],
    "lyapunov": ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10"],
}
FORCED = {"melnikov threshold", "simulate", "basin", "lyapunov"}


def _model_cases():
    out = []
    for name, argv in COMMANDS_WITH_MODEL.items():
        values = BAD_MODEL_VALUES + (BAD_FORCING if name in FORCED else BAD_FORCING[:2])
        if name == "continuation critical-force":
            values = BAD_MODEL_VALUES                  # no forcing options: it searches F0 and Omega
        elif name == "continuation force-response":
            values = BAD_MODEL_VALUES + BAD_FORCING[2:]  # F0 is the range
        for flag, value in values:
            if name == "resonance sweep" and flag == "--tau":
                continue                           # the sweep has --tau-min/--tau-max, not --tau
            if (name.startswith("resonance") or name == "continuation frequency-response") and flag == "--omega":
                continue
            out.append(pytest.param(argv + [flag, value], id=f"{name} {flag} {value}"))
    return out


SPECIFIC = [
    # lyapunov
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "0"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "-5"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "1e12"],
    ["lyapunov", "--y1", "nan", "--y2", "0", "--t-end", "10"],
    ["lyapunov", "--y1", "0.1", "--y2", "inf", "--t-end", "10"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--transient", "20"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--transient", "-1"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--blocks", "1"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--renormalize", "0"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--step", "0"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--step", "1e-300"],
    ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10", "--escape", "-1"],
    ["lyapunov", "--y2", "0", "--t-end", "10"],
    # lyapunov-map
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "bogus", "0", "1", "3", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "F0", "0", "1", "3", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0.5", "0", "3", "--y", "b1", "0", "1", "3", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "0", "--y", "b1", "0", "1", "3", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "100000", "--y", "b1", "0", "1", "100000", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "nan", "3", "--y", "b1", "0", "1", "3", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3", "--out", "foreign"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3", "--out", "blocker/m"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3", "--out", "m", "--t-end", "1e12"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3", "--out", "m", "--scheduler",
     "tls://127.0.0.1:1"],
    ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3", "--out", "m", "--csv", LONG],
    # continuation
    ["continuation", "frequency-response", "--omega-range", "1.2", "0.8", "--F0", "0.1"],
    ["continuation", "frequency-response", "--omega-range", "0", "1", "--F0", "0.1"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "nan", "--F0", "0.1"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1e300", "--F0", "0.1"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2", "--F0", "0.1", "--density", "0"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2", "--F0", "0.1", "--seeds", "-1"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2", "--F0", "0.1", "--simulate", "1e9"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2", "--F0", "0.1", "--csv", "blocker/x.csv"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2", "--F0", "0.1", "--png", "blocker/x.png"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2", "--F0", "0.1", "--density", "1e12"],
    ["continuation", "force-response", "--omega", "1e-9", "--F0-range", "0", "0.2"],
    ["continuation", "frequency-response", "--omega-range", "0.8", "1.2"],
    ["continuation", "force-response", "--omega", "0.9", "--F0-range", "0.2", "0.1"],
    ["continuation", "force-response", "--omega", "0.9", "--F0-range", "0", "inf"],
    ["continuation", "force-response", "--F0-range", "0", "0.2"],
    ["continuation", "critical-force", "--resonance", "subharmonic"],
    ["continuation", "critical-force", "--omega-range", "1", "0.5"],
    ["continuation", "critical-force", "--csv", LONG],
    ["continuation"],
    # simulate
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "0"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "-1"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1e12"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1e9", "--csv", "f.csv"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--step", "0"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--step", "-1"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--step", "1e-300"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--tau", "1e8", "--b1", "0.1"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--csv", ""],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--csv", "/nonexistent/x.csv"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--csv", LONG],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--csv", "/proc/qcar.csv"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--png", "."],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--escape", "0"],
    ["simulate", "--y1", "0", "--y2", "0", "--t-end", "1", "--escape", "-1"],
    ["simulate", "--y1", "nan", "--y2", "0", "--t-end", "1"],
    ["simulate", "--y1", "0", "--t-end", "1"],
    # basin
    ["basin", "--grid", "7"], ["basin", "--grid", "30000"], ["basin", "--grid", "1.5"], ["basin", "--grid", "abc"],
    ["basin", "--grid", "-5"], ["basin", "--periods", "0"], ["basin", "--periods", "1e9"],
    ["basin", "--periods", "-1"], ["basin", "--window", "1", "0", "0", "1"],
    ["basin", "--window", "0", "1", "nan", "1"], ["basin", "--window", "0", "1"],
    ["basin", "--escape", "-1"], ["basin", "--escape", "0"], ["basin", "--history", "zero"],
    ["basin", "--step", "1e-300"], ["basin", "--tau", "1e-300", "--b1", "0.1"], ["basin", "--omega", "1e-300"],
    ["basin", "--png", "/nonexistent/a.png"], ["basin", "--npy", LONG], ["basin", "--lam", "0.5"],
    ["basin", "--max-memory", "0"], ["basin", "--max-minutes", "-1"], ["basin", "--grid", "200", "--max-minutes",
                                                                         "1e-6"],
    # basin-dimension (the crafted files are made by the fixture)
    ["basin-dimension", "--npy", "missing.npy"], ["basin-dimension", "--npy", "empty.npy"],
    ["basin-dimension", "--npy", "structured.npy"], ["basin-dimension", "--npy", "huge_header.npy"],
    ["basin-dimension", "--npy", "big_claim.npy"], ["basin-dimension", "--npy", "vector.npy"],
    ["basin-dimension", "--npy", "rect.npy"], ["basin-dimension", "--npy", "tiny.npy"],
    ["basin-dimension", "--npy", "objects.npy"], ["basin-dimension", "--npy", "text.npy"],
    ["basin-dimension", "--npy", "halves.npy"], ["basin-dimension", "--npy", "ok.npy", "--window", "1", "0", "0", "1"],
    ["basin-dimension", "--npy", "."], ["basin-dimension"],
    # stability
    ["stability", "roots", "--b1", "0.3", "--tau", "0.4"],
    ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--count", "0"],
    ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--count", "-1"],
    ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--count", "abc"],
    ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--csv", "/nonexistent/r.csv"],
    ["stability", "chart"], ["stability", "chart", "--tau", "0.4", "--grid", "2"],
    ["stability", "chart", "--tau", "0.4", "--grid", "100000"],
    ["stability", "chart", "--tau", "0.4", "--b1-range", "2", "1"],
    ["stability", "chart", "--tau", "0.4", "--b2-range", "0", "nan"],
    ["stability", "chart", "--tau", "0.4", "--spectral-grid", "-1"],
    ["stability", "chart", "--tau", "0.4", "--spectral-grid", "1000"],
    ["stability", "chart", "--tau", "-0.4"], ["stability", "chart", "--tau", "0.4", "nan"],
    ["stability", "chart", "--tau", "0.4", "--png", "/nonexistent/x.png"],
    ["stability", "chart", "--tau", "0.4", "--csv", "."], ["stability"], ["stability", "eigen"],
    # melnikov
    ["melnikov", "integrals", "--tau", "-1"], ["melnikov", "integrals", "--tau", "nan"],
    ["melnikov", "integrals", "--tau", "1", "-2"], ["melnikov", "integrals"],
    ["melnikov", "integrals", "--tau", "1", "--csv", "/nonexistent/t.csv"],
    ["melnikov", "threshold", "--lam", "0.5"], ["melnikov", "threshold", "--lam", "0"],
    ["melnikov", "threshold", "--alpha", "0"], ["melnikov", "threshold", "--omega", "500"],
    ["melnikov", "threshold", "--vehicle", str(VEHICLES / "hardening.toml")], ["melnikov"],
    # resonance
    ["resonance", "primary", "--sigma", "0"], ["resonance", "primary", "--F0", "0.1"],
    ["resonance", "primary", "--sigma", "nan", "--F0", "0.1"],
    ["resonance", "primary", "--sigma-range", "0", "1", "1", "--F0", "0.1"],
    ["resonance", "primary", "--sigma-range", "1", "0", "5", "--F0", "0.1"],
    ["resonance", "primary", "--sigma-range", "0", "1", "1e9", "--F0", "0.1"],
    ["resonance", "primary", "--sigma-range", "0", "1", "2.5", "--F0", "0.1"],
    ["resonance", "primary", "--sigma", "0", "--sigma-range", "0", "1", "5", "--F0", "0.1"],
    ["resonance", "superharmonic", "--sigma", "2", "--F0", "1"],
    ["resonance", "subharmonic", "--sigma", "-3.5", "--F0", "1"],
    ["resonance", "primary", "--sigma", "0", "--F0", "0.1", "--omega-in-lambda", "bogus"],
    ["resonance", "critical-force", "primary", "--tau", "0.01"], ["resonance", "critical-force", "subharmonic"],
    ["resonance", "sweep", "primary", "--sigma", "0", "--F0", "0.1", "--tau-max", "1", "--tau-count", "1"],
    ["resonance", "sweep", "primary", "--sigma", "0", "--F0", "0.1", "--tau-max", "1", "--tau-count", "1e8"],
    ["resonance", "sweep", "primary", "--sigma", "0", "--F0", "0.1", "--tau-min", "2", "--tau-max", "1"],
    ["resonance", "sweep", "primary", "--sigma", "0", "--F0", "0.1", "--tau-min", "-1", "--tau-max", "1"],
    ["resonance", "quartic", "--sigma", "0", "--F0", "0.1"], ["resonance"],
    ["resonance", "primary", "--sigma", "0", "--F0", "0.1", "--png", "/nonexistent/r.png"],
    # params
    ["params", "--M", "-1"], ["params", "--k1", "0"], ["params", "--M", "nan"], ["params", "--A", "0.01"],
    ["params", "--C1", "0"], ["params", "--M", "400", "--k1", "25000"], ["params", "--Kp", "1"],
    ["params", "--M", "1", "--k1", "1e-320", "--k2", "1", "--C1", "1", "--C2", "1"],
    ["params", "--vehicle", "missing.toml"], ["params", "--vehicle", "bad.toml"], ["params", "--sign", "2"],
    ["params", "--vehicle", str(VEHICLES / "hardening.toml"), "--delay", "-1"],
    ["params", "--A", "0.01", "--Omega0", "-5"], ["params", "--A", "0.01", "--f0", "1", "--Omega0", "2"],
    # figures, reproduce, report, verify, derive
    ["figures", "--only", "fig99"], ["figures", "--out", "blocker/sub"], ["figures", "--out", "foreign"],
    ["reproduce", "--only", "bogus", "--out", "new-out"], ["reproduce", "--out", "blocker/sub"],
    ["reproduce", "--out", "new-out", "--publish", "blocker/docs"], ["reproduce", "--out", "foreign"],
    ["report", "--vehicle", "missing.toml", "--out", "new-out"], ["report", "--vehicle", "bad.toml", "--out", "o"],
    ["report", "--vehicle", str(VEHICLES / "hardening.toml"), "--out", "new-out", "--grid", "7"],
    ["report", "--vehicle", str(VEHICLES / "hardening.toml"), "--out", "new-out", "--periods", "0"],
    ["report", "--vehicle", str(VEHICLES / "hardening.toml"), "--out", "foreign"],
    ["report", "--vehicle", str(VEHICLES / "hardening.toml"), "--out", "blocker/sub"],
    ["report", "--vehicle", str(VEHICLES / "hardening.toml")],
    ["verify", "--section", "9"], ["verify", "--section", "2", "--errata", "/nonexistent/e.md"],
    ["verify", "--section", "2", "--errata", "."], ["verify", "--section", "2", "--errata", LONG],
    ["derive", "--out", "blocker/sub"],
    # sweep
    ["sweep", "melnikov", "--x", "gain", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "tau", "0", "1", "3", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "0", "--y", "b1", "0", "1", "3", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "1", "0", "3", "--y", "b1", "0", "1", "3", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "100000", "--y", "b1", "0", "1", "100000", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "1e12", "--y", "b1", "0", "1", "3", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "-1", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--lam", "0.5", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--tile", "0", "--out", "s"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--scheduler",
     "bogus"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--scheduler",
     "tls://127.0.0.1:1"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--scheduler",
     "inproc://x"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--scheduler",
     "tcp://127.0.0.1:99999"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--scheduler",
     "tcp://:8786"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--workers", "0"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "blocker/sub"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "foreign"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3", "--out", "s", "--png",
     "s/map.png"],
    ["sweep", "basin", "--x", "tau", "0", "1", "3", "--y", "F0", "0", "1", "3", "--grid", "100000", "--out", "s"],
    ["sweep", "basin", "--x", "tau", "0", "1", "3", "--y", "F0", "0", "1", "3", "--grid", "7", "--out", "s"],
    ["sweep", "basin", "--x", "tau", "0", "1", "3", "--y", "F0", "0", "1", "3", "--periods", "1e9", "--out", "s"],
    ["sweep", "stability", "--x", "b1", "0", "1", "3", "--y", "b2", "0", "1", "3", "--feedback-sign", "3",
     "--out", "s"],
    ["sweep", "stability", "--x", "b1", "0", "1", "3", "--out", "s"], ["sweep", "bogus-kind"],
    # road (issue 24)
    ["road", "--class", "Z"], ["road", "--class", "B", "--gd-n0", "1e-4"], ["road", "--gd-n0", "-1"],
    ["road", "--gd-n0", "0"], ["road", "--waviness", "nan"], ["road", "--waviness", "-1"],
    ["road", "--speed", "40", "10", "3"], ["road", "--speed", "0", "10", "3"], ["road", "--speed", "10", "40", "0"],
    ["road", "--speed", "10", "40", "2.5"], ["road", "--speed", "10", "40", "1e9"], ["road", "--speed", "10", "40"],
    ["road", "--realisations", "1"], ["road", "--realisations", "1e9"], ["road", "--duration", "0"],
    ["road", "--duration", "1e9"], ["road", "--seed", "-1"], ["road", "--no-control", "--compare-control"],
    ["road", "--compare-control", "--delays", "1"], ["road", "--travel", "0"], ["road", "--max-minutes", "1e-6"],
    ["road", "--max-memory", "1e-6"], ["road", "--csv", LONG], ["road", "--png", "blocker/x.png"],
    ["road", "--vehicle", "bad.toml"], ["road", "--csv", "same.csv", "--png", "same.csv"],
    ["road", "--coef", "a=1"], ["road", "--omega-n", "7.9"], ["road", "--model", "bad.toml"],
    ["road", "--model", "bad.toml", "--vehicle", "bad.toml"],
    ["sweep", "road", "--x", "speed", "10", "30", "2", "--y", "tau", "0", "0.2", "2", "--vehicle", "bad.toml",
     "--out", "s"],
    ["sweep", "road", "--x", "speed", "0", "30", "2", "--y", "tau", "0", "0.2", "2", "--out", "s"],
    ["sweep", "road", "--x", "speed", "10", "30", "2", "--y", "tau", "0", "0.2", "2", "--realisations", "1",
     "--out", "s"],
    ["sweep", "road", "--x", "speed", "10", "30", "2", "--y", "tau", "0", "0.2", "2", "--duration", "1e9",
     "--out", "s"],
    # the top level
    ["bogus"], ["--bogus"], [],
]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """An empty working directory with the crafted files; the kernel fails the test if it ever runs."""
    import numpy.lib.format as npf

    import qcar.dde

    def no_work(*args, **kwargs):
        raise AssertionError("the integrator ran: the request was not refused before any work")

    monkeypatch.setattr(qcar.dde, "_advance", no_work)
    import qcar._road_kernels

    monkeypatch.setattr(qcar._road_kernels, "road_run", no_work)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty.npy").write_bytes(b"")
    np.save(tmp_path / "structured.npy", np.zeros((16, 16), [("a", "f8")]))
    with open(tmp_path / "huge_header.npy", "wb") as fh:
        npf.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (10**6, 10**6)})
    with open(tmp_path / "big_claim.npy", "wb") as fh:
        npf.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (20000, 20000)})
        fh.write(b"\0" * 4096)
    np.save(tmp_path / "vector.npy", np.zeros(64, bool))
    np.save(tmp_path / "rect.npy", np.zeros((16, 32), bool))
    np.save(tmp_path / "tiny.npy", np.zeros((4, 4), bool))
    np.save(tmp_path / "objects.npy", np.array([[object()] * 16] * 16, dtype=object), allow_pickle=True)
    (tmp_path / "text.npy").write_text("not an array")
    np.save(tmp_path / "halves.npy", np.full((16, 16), 0.5))
    np.save(tmp_path / "ok.npy", np.random.default_rng(0).random((32, 32)) < 0.5)
    (tmp_path / "bad.toml").write_text("[vehicle\nM = 1")
    (tmp_path / "blocker").write_text("a file, not a directory")
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "mine.txt").write_text("a user's file")
    return tmp_path


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(root.rglob("*"))}


def _run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:       # argparse's usage errors
        code = exc.code
    res = capsys.readouterr()
    return code, res.out, res.err


ALL_CASES = _model_cases() + [pytest.param(a, id=" ".join(a) or "(nothing)") for a in SPECIFIC]


def test_the_docstring_counts_the_cases():
    tests = sum(1 for name in globals() if name.startswith("test_"))
    assert f"{len(ALL_CASES) + tests - 1} test cases: {len(ALL_CASES)} invocations" in __doc__


def test_there_are_at_least_200_cases_across_every_command():
    from qcar.cli import command_modules

    assert len(ALL_CASES) >= 200
    named = {c.values[0][0].replace("-", "_") for c in ALL_CASES if c.values[0]}
    assert set(command_modules()) <= named


@pytest.mark.parametrize("argv", ALL_CASES)
def test_refused_with_one_sentence_and_nothing_written(argv, workdir, capsys):
    before = _snapshot(workdir)
    start = time.perf_counter()
    code, out, err = _run(argv, capsys)
    elapsed = time.perf_counter() - start
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if not argv or argv in (["stability"], ["melnikov"], ["resonance"], ["continuation"]):
        # no sub-command: the help on stderr and exit 2 (a request, not a sentence)
        assert code == 2 and out == ""
        return
    assert code == 2, (code, err)
    assert out == "", out
    assert len(lines) == 1, err
    assert "Traceback" not in err and "error" in lines[0]
    assert _snapshot(workdir) == before, "something was written"
    assert elapsed < 30, f"took {elapsed:.1f} s to refuse"


def test_hostile_sweep_directories(tmp_path, capsys, monkeypatch):
    """A sweep directory with a receipt that is a list, a tile symlinked to an endless device, and a manifest
    nested 200000 deep: the first two are recomputed (quickly, nothing hangs), the last refused in a sentence."""
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "melnikov", "--x", "tau", "0", "1", "2", "--y", "b1", "0", "1", "2", "--tile", "1",
            "--scheduler", "serial", "--quiet", "--out", "s", "--json"]
    code, out, err = _run(argv, capsys)
    assert code == 0, err
    want = json.loads(out)["values"]
    tiles = sorted((tmp_path / "s" / "tiles").glob("*.json"))
    tiles[0].write_text("[1, 2, 3]")
    npy = tiles[1].with_suffix(".npy")
    npy.unlink()
    os.symlink("/dev/zero", npy)
    start = time.perf_counter()
    code, out, err = _run(argv, capsys)
    assert code == 0 and json.loads(out)["values"] == want, err
    assert time.perf_counter() - start < 30
    (tmp_path / "s" / "manifest.json").write_text("[" * 200_000 + "]" * 200_000)
    code, out, err = _run(argv, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err and out == ""


def test_no_user_file_is_overwritten(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    user = tmp_path / "mine"
    user.mkdir()
    (user / "result.json").write_text("my own result")
    (user / "report.md").write_text("my own report")
    sweep = ["sweep", "melnikov", "--x", "tau", "0", "1", "2", "--y", "b1", "0", "1", "2", "--scheduler", "serial",
             "--quiet"]
    assert _run(sweep + ["--out", "mine"], capsys)[0] == 2
    assert _run(["reproduce", "--only", "fig2", "--out", "mine"], capsys)[0] == 2
    assert _run(["figures", "--only", "fig2", "--out", "mine"], capsys)[0] == 2
    assert (user / "result.json").read_text() == "my own result" and (user / "report.md").read_text() == "my own report"
    # a sweep's directory is never written into by another command's figure or JSON
    assert _run(sweep + ["--out", "s"], capsys)[0] == 0
    manifest = (tmp_path / "s" / "manifest.json").read_text()
    assert _run(["basin", "--grid", "8", "--periods", "1", "--png", "s/manifest.json"], capsys)[0] == 2
    assert _run(sweep + ["--out", "s2", "--png", "s/manifest.json"], capsys)[0] == 2
    assert (tmp_path / "s" / "manifest.json").read_text() == manifest
    # and --force is how a user says yes
    code, _, err = _run(sweep + ["--out", "mine", "--force"], capsys)
    assert code == 0, err


def test_stale_temporaries_of_a_killed_writer_are_removed(tmp_path):
    from qcar.io import TMP_MARK, write_text

    dead = tmp_path / f".out.txt{TMP_MARK}999999999-abc.txt"
    dead.write_text("")
    alive = tmp_path / f".out.txt{TMP_MARK}{os.getpid()}-xyz.txt"
    alive.write_text("")
    write_text(tmp_path / "out.txt", "done")
    assert not dead.exists() and alive.exists() and (tmp_path / "out.txt").read_text() == "done"


def test_a_limit_given_to_one_command_does_not_outlive_it(capsys):
    """--max-minutes is this run's limit: main() called in process again (a test, a notebook) has the default."""
    from qcar import limits

    before = limits.max_minutes(), limits.max_memory_gb()
    assert main(["basin", "--grid", "200", "--max-minutes", "1e-6"]) == 2
    assert "1e-06 minutes" in capsys.readouterr().err
    assert (limits.max_minutes(), limits.max_memory_gb()) == before
