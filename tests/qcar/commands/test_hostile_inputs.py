"""Hostile files, paths and disks (issue 25, points 1-4, 13-15): exit code 2 and one sentence, nothing written.

129 test cases: 96 invocations refused before any work (``test_refused_with_one_sentence_and_nothing_written``),
15 checks of what such a sentence names (``test_the_sentence_names_what_is_wrong``), 15 invocations that do
their work and then meet a full disk (``test_a_full_disk_is_one_sentence_naming_the_path``), and 3 more
(this count; a .npy header just under the bound is still read; a disk that fills half way through an array).
They take about 10 s on one core (pytest -n 0), most of it the full disks' work.

The conventions are ``test_hostile.py``'s: each invocation runs in-process (``qcar.cli.main``) from an empty
working directory holding the hostile files, written here in ``tmp_path``:

* vehicle files nested 3000 deep (arrays, inline tables) and 20 deep, with a 400- and a 5000-digit
  integer, and with values whose dimensionless coefficients overflow (M = k1 = 1e308; Ω0 = 1e300), each
  given to every command of ``VEHICLE_COMMANDS`` (params, stability roots and margin, report, figures,
  continuation, lyapunov);
* a path with a directory name of 300 bytes, for every option that names a file or a directory (the newer
  commands' too: continuation, stability hopf/chart/margin, lyapunov-map, reproduce --out and --publish);
* ``--vehicle ""``; a ``.npy`` with a 200 kB header.

Each is refused with exit code 2, exactly one line on stderr, no traceback, nothing on stdout, and the
working directory left as it was; the integrator's kernel is replaced by one that fails if it runs.

A full disk is the kernel's own ENOSPC: qcar's temporary files are made symlinks to ``/dev/full`` (a
device every write to fails with "No space left on device"), so the numpy, CSV, text and matplotlib
writers meet the error just where they would on a full file system, with no mount needed.  The
command must then exit 2 with one sentence naming the file it could not write, and leave no file (an
``--out`` directory it made may stay, empty).  Six of them (all but simulate and figures) were also run by
hand on a full 64 kB tmpfs, with the same sentences.  A disk that
fills half way through a write is a file-size limit (RLIMIT_FSIZE): numpy's own ``tofile`` reports
that short write as an OSError without errno, so qcar must not hand numpy the file itself.
"""

from __future__ import annotations

import functools
import os
import time
import types
from pathlib import Path

import numpy as np
import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"
HARDENING = str(VEHICLES / "hardening.toml")
LONG_DIR = "d" * 300
"""A directory name longer than the 255 bytes a file system takes (stat() fails with ENAMETOOLONG)."""

BODY = "[vehicle]\nM = {M}\nk1 = 25000.0\nk2 = 5.0e5\nC1 = 1500.0\nC2 = 100.0\n"
VEHICLE_FILES = {
    "deep_array.toml": BODY.format(M="[" * 3000 + "]" * 3000),
    "deep_table.toml": BODY.format(M="{a = " * 3000 + "1" + "}" * 3000),
    "deep20.toml": BODY.format(M="[" * 20 + "1" + "]" * 20),
    "digits400.toml": BODY.format(M="4" + "0" * 399),
    "digits5000.toml": BODY.format(M="4" + "0" * 4999),
    "overflow_body.toml": "[vehicle]\nM = 1e308\nk1 = 1e308\nk2 = 1\nC1 = 1\nC2 = 1\n",
    "overflow_road.toml": BODY.format(M="400.0") + "[road]\nA = 0.01\nOmega0 = 1e300\n",
}
VEHICLE_COMMANDS = {
    "params": ["params"],
    "stability roots": ["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4"],
    "report": ["report", "--out", "o"],
    "figures": ["figures", "--only", "fig2", "--out", "o"],
    "road": ["road"],
    "continuation frequency-response": ["continuation", "frequency-response", "--omega-range", "0.8", "1.2"],
    "stability margin": ["stability", "margin"],
    "lyapunov": ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10"],
}
VEHICLE_PATHS = [*VEHICLE_FILES, "", f"{LONG_DIR}/car.toml"]

SWEEP = ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3"]
LYAPUNOV_MAP = ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3"]
SIMULATE = ["simulate", "--y1", "0.1", "--y2", "0", "--t-end", "1"]
ROOTS = VEHICLE_COMMANDS["stability roots"]

SPECIFIC = {
    # 3: the derived coefficients overflow (beta = C2 sqrt(k1) / M^(3/2); F0 = A M Omega0^2 / k1)
    "params body overflows": ["params", "--M", "1e308", "--k1", "1e308", "--k2", "1", "--C1", "1", "--C2", "1"],
    "params road overflows": ["params", "--A", "0.01", "--Omega0", "1e300"],
    # 4: a directory name over 255 bytes, for every option naming a path
    "--csv": ROOTS + ["--csv", f"{LONG_DIR}/r.csv"],
    "simulate --csv": SIMULATE + ["--csv", f"{LONG_DIR}/y.csv"],
    "simulate --png": SIMULATE + ["--png", f"sub/{LONG_DIR}/y.png"],
    "basin --npy": ["basin", "--grid", "8", "--periods", "1", "--npy", f"{LONG_DIR}/b.npy"],
    "basin-dimension --npy": ["basin-dimension", "--npy", f"{LONG_DIR}/b.npy"],
    "report --out": ["report", "--vehicle", HARDENING, "--out", f"{LONG_DIR}/o"],
    "figures --out": ["figures", "--only", "fig2", "--out", f"{LONG_DIR}/o"],
    "sweep --out": SWEEP + ["--out", f"{LONG_DIR}/s"],
    "sweep --out (the directory itself)": SWEEP + ["--out", LONG_DIR],
    "lyapunov-map --out": LYAPUNOV_MAP + ["--out", f"{LONG_DIR}/m"],
    "verify --errata": ["verify", "--section", "2", "--errata", f"{LONG_DIR}/e.md"],
    "continuation --csv": ["continuation", "force-response", "--omega", "0.9", "--F0-range", "0", "0.2", "--csv",
                           f"{LONG_DIR}/c.csv"],
    "continuation --png": ["continuation", "frequency-response", "--F0", "0.1", "--omega-range", "0.8", "1.2",
                           "--png", f"{LONG_DIR}/c.png"],
    "stability hopf --csv": ["stability", "hopf", "--tau", "0.4", "--csv", f"{LONG_DIR}/h.csv"],
    "stability hopf --png": ["stability", "hopf", "--tau", "0.4", "--png", f"{LONG_DIR}/h.png"],
    "stability chart --png": ["stability", "chart", "--tau", "0.4", "--png", f"{LONG_DIR}/c.png"],
    "stability margin --csv": ["stability", "margin", "--b1", "0.3", "--b2", "0.8", "--csv", f"{LONG_DIR}/m.csv"],
    "stability margin --png": ["stability", "margin", "--b1", "0.3", "--b2", "0.8", "--png", f"{LONG_DIR}/m.png"],
    "lyapunov-map --png": LYAPUNOV_MAP + ["--out", "m", "--png", f"{LONG_DIR}/m.png"],
    "reproduce --out": ["reproduce", "--only", "fig2", "--out", f"{LONG_DIR}/o"],
    "reproduce --publish": ["reproduce", "--only", "fig2", "--out", "o", "--publish", f"{LONG_DIR}/docs"],
    # 14: a header of 200 kB
    "basin-dimension 200 kB header": ["basin-dimension", "--npy", "header200k.npy"],
}
"""Invocations with options given on the command line (the vehicle files' are VEHICLE_FILES x VEHICLE_COMMANDS)."""


def _cases():
    out = []
    for path in VEHICLE_PATHS:
        for name, argv in VEHICLE_COMMANDS.items():
            out.append(pytest.param(argv + ["--vehicle", path], id=f"{name} --vehicle {path[:24] or '(empty)'}"))
    out += [pytest.param(argv, id=name) for name, argv in SPECIFIC.items()]
    return out


CASES = _cases()

FULL_DISK = {
    "stability roots --csv": (ROOTS + ["--csv", "r.csv"], "r.csv"),
    "melnikov integrals --csv": (["melnikov", "integrals", "--tau", "1", "--csv", "m.csv"], "m.csv"),
    "simulate --csv": (SIMULATE + ["--csv", "y.csv"], "y.csv"),
    "simulate --png": (SIMULATE + ["--png", "y.png"], "y.png"),
    "basin --npy": (["basin", "--grid", "16", "--periods", "1", "--npy", "b.npy"], "b.npy"),
    "basin --png": (["basin", "--grid", "16", "--periods", "1", "--png", "b.png"], "b.png"),
    "report": (["report", "--vehicle", HARDENING, "--out", "o"], "o/"),
    "figures": (["figures", "--only", "fig2", "--out", "o"], "o/"),
    "sweep": (SWEEP + ["--scheduler", "serial", "--quiet", "--out", "s"], "s/manifest.json"),
    "road --csv": (["road", "--vehicle", HARDENING, "--speed", "10", "10", "1", "--realisations", "2", "--duration",
                    "1", "--csv", "r.csv"], "r.csv"),
    "road --png": (["road", "--vehicle", HARDENING, "--speed", "10", "10", "1", "--realisations", "2", "--duration",
                    "1", "--png", "r.png"], "r.png"),
    "continuation --csv": (["continuation", "force-response", "--omega", "0.9", "--F0-range", "0", "0.1", "--density",
                            "8", "--seeds", "0", "--simulate", "0", "--csv", "c.csv"], "c.csv"),
    "stability chart --csv": (["stability", "chart", "--tau", "0.4", "--grid", "11", "--spectral-grid", "0",
                               "--csv", "c.csv", "--json"], "c.csv"),
    "stability margin --png": (["stability", "margin", "--b1", "0.3", "--b2", "0.8", "--tau-max", "3", "--png",
                                "m.png"], "m.png"),
    "lyapunov-map": (LYAPUNOV_MAP[:4] + ["0.1", "2"] + LYAPUNOV_MAP[6:9] + ["0.1", "2", "--t-end", "5",
                     "--scheduler", "serial", "--quiet", "--out", "m"], "m/manifest.json"),
}
"""Invocations that write, and the path (or directory) the refusal must name."""

PROGRESS_FIRST = {"continuation --csv": 1, "stability chart --csv": 1}
"""Invocations whose stderr has progress notes (lines) before the refusal: what they are about to do, or did."""


def _npy_with_header(path: Path, header_bytes: int) -> None:
    """A well-formed version-2.0 .npy of a 16 x 16 float array whose header is padded to ``header_bytes``."""
    text = "{'descr': '<f8', 'fortran_order': False, 'shape': (16, 16), }"
    text = text + " " * (header_bytes - len(text) - 1) + "\n"
    with open(path, "wb") as fh:
        fh.write(b"\x93NUMPY\x02\x00" + len(text).to_bytes(4, "little") + text.encode("latin1"))
        fh.write(np.zeros((16, 16)).tobytes())


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """An empty working directory with the hostile files; the kernel fails the test if it ever runs."""
    import qcar.dde

    def no_work(*args, **kwargs):
        raise AssertionError("the integrator ran: the request was not refused before any work")

    monkeypatch.setattr(qcar.dde, "_advance", no_work)
    import qcar._road_kernels

    monkeypatch.setattr(qcar._road_kernels, "road_run", no_work)
    monkeypatch.chdir(tmp_path)
    for name, text in VEHICLE_FILES.items():
        (tmp_path / name).write_text(text)
    _npy_with_header(tmp_path / "header200k.npy", 200_000)
    return tmp_path


@pytest.fixture
def full_disk(tmp_path, monkeypatch):
    """Every temporary file qcar.io makes is a symlink to /dev/full: each write to it fails with ENOSPC."""
    import tempfile

    import tqdm

    import qcar.io

    real = tempfile.mkstemp

    def mkstemp(suffix=None, prefix=None, dir=None, text=False):
        fd, path = real(suffix=suffix, prefix=prefix, dir=dir)
        os.close(fd)
        os.unlink(path)
        os.symlink("/dev/full", path)
        return os.open(path, os.O_WRONLY), path

    # only qcar.io's view of tempfile: matplotlib, numba and pytest keep the real one
    monkeypatch.setattr(qcar.io, "tempfile", types.SimpleNamespace(mkstemp=mkstemp))
    # these runs do their work first: its progress bars (stderr's other content) are silenced, so that
    # stderr is the refusal alone
    monkeypatch.setattr(tqdm, "tqdm", functools.partial(tqdm.tqdm, disable=True))
    monkeypatch.chdir(tmp_path)
    mode = os.stat("/dev/full").st_mode
    yield tmp_path
    # a write that wrongly succeeded would have chmod'ed the device through the symlink: undo it
    if os.stat("/dev/full").st_mode != mode:
        os.chmod("/dev/full", mode & 0o7777)
        pytest.fail("a write to /dev/full succeeded and changed its mode")


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(root.rglob("*"))}


def _run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:       # argparse's usage errors
        code = exc.code
    res = capsys.readouterr()
    return code, res.out, res.err


def _one_sentence(code, out, err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, (code, err)
    assert out == "", out
    assert len(lines) == 1, err
    assert "Traceback" not in err and "error" in lines[0]
    return lines[0]


def test_the_docstring_counts_the_cases():
    named = len(test_the_sentence_names_what_is_wrong.pytestmark[0].args[1])
    total = len(CASES) + named + len(FULL_DISK) + 3
    assert __doc__.split("\n\n")[1].split()[:5] == [str(total), "test", "cases:", str(len(CASES)), "invocations"]
    assert f"{named} checks" in __doc__ and f"{len(FULL_DISK)} invocations that do" in __doc__


@pytest.mark.parametrize("argv", CASES)
def test_refused_with_one_sentence_and_nothing_written(argv, workdir, capsys):
    before = _snapshot(workdir)
    start = time.perf_counter()
    line = _one_sentence(*_run(argv, capsys))
    assert _snapshot(workdir) == before, "something was written"
    assert time.perf_counter() - start < 30
    assert len(line) < 400, line


@pytest.mark.parametrize("argv, says", [
    (["params", "--vehicle", "deep_array.toml"], "too deeply"),
    (["params", "--vehicle", "deep_table.toml"], "too deeply"),
    (["params", "--vehicle", "deep20.toml"], "22 levels deep"),   # the document, [vehicle], 20 arrays
    (["params", "--vehicle", "digits400.toml"], "integer of 400 digits"),
    (["params", "--vehicle", "digits5000.toml"], "a run of 5,000 digits"),
    # M^(3/2) overflows, leaving beta finite (0) but wrong: the overflow itself is refused
    (["params", "--vehicle", "overflow_body.toml"], "M = 1e+308, k1 = 1e+308, k2 = 1, C1 = 1, C2 = 1 overflow"),
    (SPECIFIC["params body overflows"], "M = 1e+308, k1 = 1e+308, k2 = 1, C1 = 1, C2 = 1 overflow"),
    (["params", "--vehicle", "overflow_road.toml"], "A = 0.01, Omega0 = 1e+300 give a non-finite F0"),
    (SPECIFIC["params road overflows"], "A = 0.01, Omega0 = 1e+300 give a non-finite F0"),
    (["params", "--vehicle", ""], "--vehicle must name a file, got an empty string"),
    (SPECIFIC["--csv"], "--csv: the directory name dddd"),
    (SPECIFIC["sweep --out"], "--out: the directory name dddd"),
    (SPECIFIC["sweep --out (the directory itself)"], "--out: the name dddd"),
    (["params", "--vehicle", f"{LONG_DIR}/car.toml"], "--vehicle: the directory name dddd"),
    (SPECIFIC["basin-dimension 200 kB header"], "200,000-byte header"),
])
def test_the_sentence_names_what_is_wrong(argv, says, workdir, capsys):
    assert says in _one_sentence(*_run(argv, capsys))


@pytest.mark.parametrize("argv, target", FULL_DISK.values(), ids=list(FULL_DISK))
def test_a_full_disk_is_one_sentence_naming_the_path(argv, target, full_disk, capsys):
    code, out, err = _run(argv, capsys)
    notes = PROGRESS_FIRST.get(next(k for k, v in FULL_DISK.items() if v[0] == argv), 0)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == notes + 1 and not any("error" in ln for ln in lines[:notes]), err
    line = _one_sentence(code, out, "\n".join(lines[notes:]))
    assert f"cannot write '{target}" in line and "no space left on device" in line, line
    left = [str(p.relative_to(full_disk)) for p in full_disk.rglob("*") if not p.is_dir()]
    assert left == [], f"left behind: {left}"


def test_a_header_under_the_bound_is_still_read(tmp_path):
    from qcar.io import MAX_NPY_HEADER, npy_header

    _npy_with_header(tmp_path / "a.npy", MAX_NPY_HEADER - 64)
    assert npy_header(tmp_path / "a.npy")[:2] == ((16, 16), np.dtype("<f8"))


def test_a_disk_that_fills_half_way_through_an_array(tmp_path):
    """A write that stops after 1 MB of a 4 MB array (RLIMIT_FSIZE; EFBIG, as a quota or a full disk stop it)."""
    import resource
    import signal

    from qcar.errors import InputError
    from qcar.io import save_npy

    limit = resource.getrlimit(resource.RLIMIT_FSIZE)
    handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)   # the error, not the signal that kills
    resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, limit[1]))
    try:
        with pytest.raises(InputError, match="cannot write .*a.npy': file too large") as exc:
            save_npy(tmp_path / "a.npy", np.zeros(1 << 19))
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, limit)
        signal.signal(signal.SIGXFSZ, handler)
    assert "\n" not in str(exc.value) and list(tmp_path.iterdir()) == []
