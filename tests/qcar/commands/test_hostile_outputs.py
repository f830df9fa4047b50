"""Hostile output paths and directories (issue 25, points 8-12): refused before anything is written, or handled.

A refusal (exit 2) prints exactly one line on stderr, no traceback, nothing on stdout, and leaves the working
directory as it was; the corrected command then succeeds without ``--force``.  Covered:

* ``basin --grid 8`` (the smallest grid its help allows) runs to the end;
* a sweep refused for a point its kind cannot evaluate (a Lyapunov run shorter than its transient or
  its blocks, a basin without an escape radius) writes nothing, so the corrected command is not taken
  for a different sweep;
* ``report`` refused by its basin (a huge grid, a tiny road frequency) or by any later stage creates no
  ``--out``; a road amplitude of 0 is reported, not refused; ``figures`` refused by its first figure
  leaves no directory;
* two identical sweeps at once into one new directory both finish with the same result; a sweep
  directory left by a manifest write that hit a full disk, or by a writer killed while writing it,
  is taken over without ``--force``;
* two output options of one command naming the same path, or an output naming the vehicle file read, are
  refused before any work.

25 cases, about 10 s on one core once numba's cache is warm (most of it the report and the basin that run to
the end).
"""

from __future__ import annotations

import contextlib
import errno
import json
import threading
import time
from pathlib import Path

import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"
HARDENING = VEHICLES / "hardening.toml"
MAP = ["lyapunov-map", "--x", "F0", "0", "0.2", "2", "--y", "b1", "0", "0.1", "2", "--t-end", "20", "--tile", "1",
       "--scheduler", "serial", "--quiet"]
SWEEP = ["sweep", "lyapunov", "--x", "F0", "0", "0.2", "2", "--y", "b1", "0", "0.1", "2", "--t-end", "20",
         "--scheduler", "serial", "--quiet"]


def _snapshot(root: Path) -> dict:
    """Every file with its size and time, every directory by name (testing one for writability touches its
    time, writing nothing in it)."""
    return {str(p.relative_to(root)): None if p.is_dir() else (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*"))}


def _run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:       # argparse's usage errors
        code = exc.code
    res = capsys.readouterr()
    return code, res.out, res.err


def _refused(argv, root, capsys):
    """Run ``argv``; assert it is one sentence, exit 2, nothing written; return the sentence."""
    before = _snapshot(root)
    code, out, err = _run(argv, capsys)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, (code, err)
    assert out == "" and len(lines) == 1 and "Traceback" not in err, err
    assert _snapshot(root) == before, "something was written"
    return lines[0]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


# --------------------------------------------------------------------------- point 8


def test_basin_runs_at_the_smallest_grid_its_help_allows(workdir, capsys):
    code, out, err = _run(["basin", "--grid", "8", "--periods", "1", "--json"], capsys)
    assert code == 0, err
    res = json.loads(out)
    assert res["grid"] == 8 and res["basin_entropy"]["box_pixels"] == 4   # two boxes a side
    code, out, _ = _run(["basin", "--help"], capsys)
    assert code == 0 and "(>= 8)" in out


# --------------------------------------------------------------------------- point 9


BASIN_SWEEP = ["sweep", "basin", "--x", "tau", "0", "0.1", "2", "--y", "F0", "0", "0.1", "1", "--grid", "8",
               "--periods", "1", "--scheduler", "serial", "--quiet"]


@pytest.mark.parametrize("command, bad, words", [
    (MAP, ["--transient", "1e9"], "transient"), (SWEEP, ["--transient", "1e9"], "transient"),
    (MAP, ["--blocks", "1e6"], "blocks"), (SWEEP, ["--blocks", "1e6"], "blocks"),
    (SWEEP, ["--t-end", "0.05", "--blocks", "10", "--transient", "0"], "blocks"),
    (BASIN_SWEEP, ["--lam", "0.5"], "escape radius"),
], ids=["map transient", "sweep transient", "map blocks", "sweep blocks", "sweep too short",
        "basin sweep without saddles"])
def test_a_refused_sweep_writes_nothing_and_the_corrected_one_runs(command, bad, words, workdir, capsys):
    """Refused at the grid's corners, not in the first tile after the manifest (the corrected command was
    then taken for a different sweep)."""
    sentence = _refused(command + bad + ["--out", "lm"], workdir, capsys)
    assert words in sentence
    code, _, err = _run(command + ["--out", "lm"], capsys)
    assert code == 0, err
    assert (workdir / "lm" / "result.json").is_file()


# --------------------------------------------------------------------------- point 10


@pytest.mark.parametrize("extra, words", [
    (["--grid", "100000"], "memory"),
    (["--periods", "1e9"], "1e+09 periods"),
], ids=["huge grid", "endless basin"])
def test_a_refused_report_creates_no_directory(extra, words, workdir, capsys):
    start = time.perf_counter()
    sentence = _refused(["report", "--vehicle", str(HARDENING), "--out", "new"] + extra, workdir, capsys)
    assert words in sentence and not (workdir / "new").exists()
    assert time.perf_counter() - start < 20, "refused only after other work"


def test_a_report_on_a_tiny_road_frequency_is_refused_before_any_work(workdir, capsys):
    car = workdir / "slow-road.toml"
    car.write_text(HARDENING.read_text().replace("f0 = 1.5 ", "f0 = 1e-7 "))
    start = time.perf_counter()
    _refused(["report", "--vehicle", str(car), "--out", "new"], workdir, capsys)
    assert time.perf_counter() - start < 20, "refused only after other work"


def test_a_report_refused_late_by_a_solver_leaves_nothing(workdir, capsys, monkeypatch):
    """Any refusal inside the study (here: the root finder giving up, as it does at a 40 s delay) comes
    before --out is made."""
    from qcar.errors import InputError
    from qcar.studies import vehicle as study_module

    def gives_up(*args, **kwargs):
        raise InputError("the characteristic roots did not converge with up to 384 Chebyshev nodes")

    monkeypatch.setattr(study_module, "study", gives_up)
    _refused(["report", "--vehicle", str(HARDENING), "--out", "new"], workdir, capsys)
    # and a directory qcar wrote before is not touched either
    (workdir / "old").mkdir()
    (workdir / "old" / ".qcar-out").write_text("")
    _refused(["report", "--vehicle", str(HARDENING), "--out", "old", "--grid", "8"], workdir, capsys)


def test_a_report_with_a_road_amplitude_of_zero_is_written(workdir, capsys):
    car = workdir / "flat-road.toml"
    car.write_text(HARDENING.read_text().replace("A = 0.02 ", "A = 0.0 "))
    code, out, err = _run(["report", "--vehicle", str(car), "--out", "r", "--grid", "8", "--periods", "1",
                           "--json"], capsys)
    assert code == 0, err[-2000:]
    res = json.loads(out)
    assert res["basin"]["escape_m"] > 0 and (workdir / "r" / "report.md").is_file()


def test_figures_refused_by_its_first_figure_leaves_no_directory(workdir, capsys):
    """Each figure checks its own model as it starts (Fig. 7 needs saddles): the directory made for it
    is taken back, parents included, and one qcar wrote before keeps only its mark."""
    _refused(["figures", "--only", "fig7", "--out", "new/figs", "--lam", "0.5"], workdir, capsys)
    (workdir / "old").mkdir()
    (workdir / "old" / ".qcar-out").write_text("")
    _refused(["figures", "--only", "fig7", "--out", "old", "--lam", "0.5"], workdir, capsys)


# --------------------------------------------------------------------------- point 11


def _slow_manifest(monkeypatch, seconds=0.3):
    """Hold every manifest write open (its temporary file in place) for ``seconds``: the window in which a
    second run used to find a directory with tiles/ and no manifest."""
    import qcar.io

    real = qcar.io.atomic_path

    @contextlib.contextmanager
    def slow(path, suffix=None):
        with real(path, suffix) as tmp:
            yield tmp
            if Path(path).name == "manifest.json":
                time.sleep(seconds)

    monkeypatch.setattr(qcar.io, "atomic_path", slow)


def test_two_identical_sweeps_at_once_into_one_new_directory_both_finish(workdir, capsys, monkeypatch):
    _slow_manifest(monkeypatch)
    codes = {}

    def run(name):
        codes[name] = main(MAP + ["--out", "lm"])

    threads = [threading.Thread(target=run, args=(k,)) for k in ("first", "second")]
    threads[0].start()
    time.sleep(0.1)                 # the second starts while the first writes its manifest
    threads[1].start()
    for t in threads:
        t.join(120)
    err = capsys.readouterr().err
    assert codes == {"first": 0, "second": 0}, err
    from qcar import sweep

    spec = sweep.make_spec("lyapunov", ("F0", 0, 0.2, 2), ("b1", 0, 0.1, 2), {"t_end": 20.0}, tile=1)
    want = sweep.assemble(workdir / "lm", spec).to_json()["values"]
    assert json.loads((workdir / "lm" / "result.json").read_text())["values"] == want
    assert len(list((workdir / "lm" / "tiles").glob("*.json"))) == 4


def test_a_manifest_write_that_hit_a_full_disk_leaves_a_directory_the_rerun_takes(workdir, capsys, monkeypatch):
    import qcar.io
    import qcar.sweep.store

    def full_disk(path, text):
        with qcar.io.atomic_path(path) as tmp:
            tmp.write_text(text[: len(text) // 2])
            raise OSError(errno.ENOSPC, "No space left on device")

    with monkeypatch.context() as m:
        m.setattr(qcar.sweep.store, "write_text", full_disk)
        try:
            code = main(MAP + ["--out", "lm"])
        except OSError:             # the full disk as an exception, or as a sentence (exit 2)
            code = 2
    assert code == 2
    assert sorted(p.name for p in (workdir / "lm").iterdir()) == []
    code, _, err = _run(MAP + ["--out", "lm"], capsys)
    assert code == 0, err


def test_a_directory_left_by_a_writer_killed_before_its_manifest_is_taken_over(workdir, capsys):
    from qcar.io import TMP_MARK

    lm = workdir / "lm"
    (lm / "tiles").mkdir(parents=True)          # what qcar before issue 25 left: tiles/ first
    (lm / f".manifest.json{TMP_MARK}999999999-abc.json").write_text('{"format": "qcar-sweep/1", "dig')
    (lm / ".qcar-probe-999999999-xyz").write_text("")
    code, _, err = _run(MAP + ["--out", "lm"], capsys)
    assert code == 0, err
    assert not (lm / f".manifest.json{TMP_MARK}999999999-abc.json").exists()
    # a user's file is still a user's file
    (workdir / "mine").mkdir()
    (workdir / "mine" / "notes.txt").write_text("mine")
    assert "no sweep manifest" in _refused(MAP + ["--out", "mine"], workdir, capsys)


def test_a_report_directory_being_made_by_another_run_is_not_foreign(workdir, capsys):
    from qcar.io import TMP_MARK, checked_dir, writable_dir

    d = workdir / "r"
    d.mkdir()
    (d / ".qcar-probe-12345-abc").write_text("")
    (d / f".qcar-out{TMP_MARK}12345-def").write_text("")
    checked_dir(d, "--out", owned=True)
    writable_dir(d, "--out", owned=True)
    assert (d / ".qcar-out").is_file()


# --------------------------------------------------------------------------- point 12


@pytest.mark.parametrize("argv", [
    ["basin", "--grid", "8", "--periods", "1", "--npy", "same.out", "--png", "same.out"],
    ["basin", "--grid", "8", "--periods", "1", "--npy", "same.out", "--png", "./sub/../same.out"],
    ["simulate", "--y1", "0.1", "--y2", "0", "--t-end", "1", "--csv", "a", "--png", "a"],
    MAP + ["--out", "m", "--csv", "x", "--png", "x"],
    MAP + ["--out", "m", "--png", "m"],
    ["sweep", "melnikov", "--x", "tau", "0", "1", "2", "--y", "b1", "0", "1", "2", "--out", "s", "--csv", "s"],
], ids=["basin npy png", "basin by another name", "simulate csv png", "map csv png", "map out png",
        "sweep out csv"])
def test_two_outputs_of_one_command_naming_one_path_are_refused(argv, workdir, capsys, monkeypatch):
    import qcar.dde

    def no_work(*args, **kwargs):
        raise AssertionError("the integrator ran: the request was not refused before any work")

    monkeypatch.setattr(qcar.dde, "_advance", no_work)
    (workdir / "sub").mkdir()
    sentence = _refused(argv, workdir, capsys)
    assert "both name" in sentence


def test_an_output_naming_the_vehicle_file_read_is_refused(workdir, capsys):
    car = workdir / "car.toml"
    car.write_text(HARDENING.read_text())
    sentence = _refused(["basin", "--vehicle", "car.toml", "--grid", "8", "--escape", "0.1", "--png", "./car.toml"],
                        workdir, capsys)
    assert "--vehicle" in sentence and car.read_text() == HARDENING.read_text()


def test_a_symlink_to_the_other_output_is_the_same_path(workdir, capsys):
    (workdir / "real.png").write_bytes(b"")
    (workdir / "link.png").symlink_to(workdir / "real.png")
    assert "both name" in _refused(["basin", "--grid", "8", "--npy", "link.png", "--png", "real.png"], workdir,
                                   capsys)
