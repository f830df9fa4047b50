"""qcar sweep: tiling, resuming, refusing bad input, and identical results on every scheduler.

The engine is exercised with test-only kinds whose point function is a known
analytic expression that also echoes its coordinates, so the assembled grid
can be checked point by point against the test's own evaluation at
``numpy.linspace`` (the documented grid).  The real kinds are checked against
direct calls of the evaluators they wrap, once those modules exist.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from qcar import sweep
from qcar.cli import main
from qcar.errors import InputError
from qcar.sweep import Param, SweepKind

HERE = Path(__file__).resolve().parent
MARKER_ENV = "QCAR_SWEEP_TEST_MARKER"
PARENT_ENV = "QCAR_SWEEP_TEST_PARENT"
HANG_ENV = "QCAR_SWEEP_TEST_HANG"


# ----------------------------------------------------------------- test-only kinds (module level: picklable)


def probe_value(p):
    """An analytic surface plus the point's own coordinates (to check the grid order)."""
    return {"f": math.sin(3.0 * p["a"]) * math.exp(-p["b"] ** 2) + p["c"], "xa": p["a"], "yb": p["b"]}


def killer_value(p):
    """probe_value, but the first evaluation at a = 0.5 kills the worker process running it."""
    marker = os.environ.get(MARKER_ENV)
    if (marker and p["a"] == 0.5 and not os.path.exists(marker)
            and str(os.getpid()) != os.environ.get(PARENT_ENV)):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return probe_value(p)


def hang_value(p):
    """probe_value, but hangs for good at a = 1, b = -1/3 in a process that has HANG_ENV set."""
    if os.environ.get(HANG_ENV) and p["a"] == 1.0 and p["b"] == np.linspace(-1, 1, 4)[1]:
        time.sleep(3600)
    return probe_value(p)


def pid_value(p):
    return {"pid": float(os.getpid())}


def bomb_value(p):
    raise AssertionError("the point function must not run")


def bad_point_value(p):
    if p["a"] > 0.5:
        raise InputError("a must be <= 0.5 here")
    return probe_value(p)


def _probe_kind(name, value, outputs=("f", "xa", "yb")):
    return SweepKind(name, f"test kind {name}",
                     (Param("a", 0.0, "a"), Param("b", 0.0, "b"),
                      Param("c", 0.5, "c"), Param("d", 1.0, "d (>= 0)", check=_nonnegative)),
                     ("a", "b", "d"), outputs, value, default_tile=3)


def _nonnegative(name, v):
    from qcar.validation import nonnegative

    return nonnegative(name, v)


@pytest.fixture(autouse=True)
def kinds(monkeypatch):
    made = [_probe_kind("probe", probe_value), _probe_kind("killer", killer_value),
            _probe_kind("hang", hang_value), _probe_kind("pid", pid_value, ("pid",)),
            _probe_kind("bomb", bomb_value), _probe_kind("badpoint", bad_point_value)]
    for k in made:
        sweep.register_kind(k, replace=True)
    # Worker processes are spawned with this process's sys.path; with it they
    # can import this file by its pytest module name (tests.qcar.sweep.test_sweep)
    # and so unpickle the test-only point functions.
    monkeypatch.syspath_prepend(str(HERE.parents[2]))
    yield
    for k in made:
        sweep.unregister_kind(k.name)


@pytest.fixture(autouse=True)
def no_processes_or_ports_left_behind():
    """Every test must end its worker processes and close its listening sockets.

    multiprocessing's resource tracker (started once per session by the first
    spawned pool, and meant to outlive it) is not counted.  Exiting processes
    get a generous grace period, so a loaded machine does not fail the check.
    """
    psutil = pytest.importorskip("psutil")
    kids, ports = _children(), _listening()
    yield
    # a worker the shared cluster's nanny restarted after a kill belongs to the cluster, which
    # checks its own processes when it closes
    shared = {n.pid for c in _SHARED_CLUSTERS for n in c.workers.values()}
    left = {c for c in _children() - kids if c.pid not in shared}
    _assert_gone(psutil, left, ports)


def _assert_gone(psutil, procs, ports):
    """The processes ``procs`` exit and no listening socket beyond ``ports`` stays open (with grace)."""
    _, alive = psutil.wait_procs(list(procs), timeout=60)
    assert not alive, f"worker processes left behind: {[p.pid for p in alive]}"
    deadline = time.monotonic() + 30
    while _listening() - ports and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _listening() - ports, f"listening sockets left open: {_listening() - ports}"


def _listening():
    """Addresses this process listens on (TCP/UDP)."""
    import psutil

    return {c.laddr for c in psutil.Process().net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}


def expected_probe(xs, ys, c):
    """The test's own evaluation of the probe surface: rows y[i], columns x[j]."""
    return np.array([[probe_value({"a": float(x), "b": float(y), "c": c})["f"] for x in xs] for y in ys])


def _spec(kind="probe", nx=7, ny=5, tile=3, c=0.25):
    return sweep.make_spec(kind, ("a", 0.0, 1.0, nx), ("b", -1.0, 1.0, ny), {"c": c}, tile=tile)


def _tile_files(out):
    return sorted(p.name for p in (Path(out) / "tiles").glob("tile-*.npy"))


# ----------------------------------------------------------------- grid, order, tiles


def test_grid_order_and_tiling_serial(tmp_path):
    # 7 x 5 points in 3 x 3 tiles: tiles do not divide the grid, so edge tiles are ragged.
    spec = _spec()
    res = sweep.run_sweep(spec, tmp_path / "s", scheduler="serial", progress=False)
    xs, ys = np.linspace(0, 1, 7), np.linspace(-1, 1, 5)
    assert np.array_equal(res.x, xs) and np.array_equal(res.y, ys)
    assert np.array_equal(res.arrays["xa"], np.broadcast_to(xs, (5, 7)))
    assert np.array_equal(res.arrays["yb"], np.broadcast_to(ys[:, None], (5, 7)))
    assert np.array_equal(res.values, expected_probe(xs, ys, 0.25))
    assert len(_tile_files(tmp_path / "s")) == math.ceil(7 / 3) * math.ceil(5 / 3) == res.computed
    saved = json.loads((tmp_path / "s" / "result.json").read_text())
    assert saved["values"] == res.values.tolist()
    assert np.array_equal(np.load(tmp_path / "s" / "result-f.npy"), res.values)


def test_single_point_axis_and_one_point_tiles(tmp_path):
    spec = sweep.make_spec("probe", ("a", 0.3, 0.3, 1), ("b", 0.0, 2.0, 3), tile=1)
    res = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    assert res.values.shape == (3, 1)
    assert np.array_equal(res.values, expected_probe([0.3], np.linspace(0, 2, 3), 0.5))
    assert len(_tile_files(tmp_path)) == 3


# ----------------------------------------------------------------- schedulers agree bit for bit


_SHARED_CLUSTERS = []


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """One two-worker LocalCluster (worker processes) for the fast tests that need one.

    ``allowed_failures=0``: the scheduler gives up on a tile at the first worker
    that dies running it, so a killed worker interrupts the sweep (with the
    default it retries the tile elsewhere; see the slow test).  Its processes and
    ports are checked to be gone once it is closed.  Workers inherit sys.path and
    the environment when they start, so both are set here: ``c.kill_marker`` is
    the marker file of killer_value on this cluster.
    """
    pytest.importorskip("dask")
    psutil = pytest.importorskip("psutil")
    before, ports = _children(), _listening()
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(HERE.parents[2]))  # as in kinds()
        marker = tmp_path_factory.mktemp("cluster") / "killed"
        mp.setenv(MARKER_ENV, str(marker))
        mp.setenv(PARENT_ENV, str(os.getpid()))
        with _local_cluster(scheduler_kwargs={"allowed_failures": 0}) as c:
            c.kill_marker = marker
            _SHARED_CLUSTERS.append(c)
            try:
                yield c
            finally:
                _SHARED_CLUSTERS.remove(c)
            mine = _children() - before
    _assert_gone(psutil, mine, ports)


def _cluster_address(cluster):
    """The scheduler address, once both workers are up (a killed one is restarted by its nanny)."""
    from distributed import Client

    with Client(cluster.scheduler_address, set_as_default=False) as client:
        client.wait_for_workers(2, timeout=300)
    return cluster.scheduler_address


def _children():
    """This process's descendants, without multiprocessing's resource tracker."""
    import psutil

    out = set()
    for c in psutil.Process().children(recursive=True):
        try:
            if "resource_tracker" not in " ".join(c.cmdline()):
                out.add(c)
        except psutil.Error:  # it has just exited
            pass
    return out


def _count_tile_writes(monkeypatch):
    """Wrap the tile writer so a test can see every tile written, in order, across runs."""
    written = []
    from qcar.sweep import schedulers

    real = schedulers._write_tile

    def counting(out, tile, *rest):
        real(out, tile, *rest)
        written.append(tile.id)

    monkeypatch.setattr(schedulers, "_write_tile", counting)
    return written


def _local_cluster(**kw):
    distributed = pytest.importorskip("distributed")
    return distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                    **kw)


@pytest.mark.slow
def test_local_scheduler_runs_in_other_processes(tmp_path):
    # (the fast kill-and-resume test below shows this too: its kill happens in another process)
    pytest.importorskip("dask")
    res = sweep.run_sweep(_spec("pid", tile=2), tmp_path, scheduler="local", workers=2, progress=False)
    assert set(np.unique(res.values)) - {float(os.getpid())}, "the local scheduler ran every tile in-process"


def test_identical_results_serial_threads_local_and_cluster(tmp_path, cluster):
    spec = _spec()
    serial = sweep.run_sweep(spec, tmp_path / "serial", scheduler="serial", progress=False)
    # the serial run is right point by point, so the others are compared with it byte for byte
    assert np.array_equal(serial.values, expected_probe(np.linspace(0, 1, 7), np.linspace(-1, 1, 5), 0.25))
    runs = {s: sweep.run_sweep(spec, tmp_path / s, scheduler=s, workers=2, progress=False)
            for s in ("threads", "local")}
    runs["cluster"] = sweep.run_sweep(spec, tmp_path / "cluster", scheduler=_cluster_address(cluster),
                                      progress=False)
    for name, res in runs.items():
        for out in ("f", "xa", "yb"):
            assert res.arrays[out].tobytes() == serial.arrays[out].tobytes(), (name, out)
        assert (tmp_path / name / "result-f.npy").read_bytes() == (tmp_path / "serial" / "result-f.npy").read_bytes()


def test_cluster_worker_killed_mid_run_then_rerun_gives_the_same_result_with_every_tile_once(
        tmp_path, monkeypatch, capsys, cluster):
    marker = cluster.kill_marker
    assert not marker.exists()
    written = _count_tile_writes(monkeypatch)
    out = tmp_path / "out"
    # a = 0.5 is x[2]; 3 x 2 tiles of 2 x 2 points
    argv = ["sweep", "killer", "--x", "a", "0", "1", "5", "--y", "b", "-1", "1", "4", "--c", "0.25",
            "--tile", "2", "--quiet", "--out", str(out)]
    # the cluster's scheduler gives up on the tile at the first death, so the sweep is interrupted
    code, stdout, err = _cli(argv + ["--scheduler", _cluster_address(cluster)], capsys)
    assert marker.exists(), "no worker was killed, so the test proved nothing"
    assert int(marker.read_text()) != os.getpid()
    assert code == 2 and stdout == "", err
    assert len(err.strip().splitlines()) == 1 and "run the same command again" in err, err
    first = list(written)
    assert len(first) < 6 and len(_tile_files(out)) == len(first)
    # re-run at once: the surviving worker starts while the nanny restarts the killed one
    code, stdout, err = _cli(argv + ["--scheduler", cluster.scheduler_address, "--json"], capsys)
    assert code == 0, err
    got = json.loads(stdout)
    assert (got["skipped"], got["computed"]) == (len(first), 6 - len(first))
    manifest = json.loads((out / "manifest.json").read_text())
    assert sorted(written) == sorted(t["id"] for t in manifest["tiles"]), "a tile was lost or written twice"
    assert _tile_files(out) == sorted(t["id"] + ".npy" for t in manifest["tiles"])
    serial = sweep.run_sweep(sweep.make_spec("killer", ("a", 0, 1, 5), ("b", -1, 1, 4), {"c": 0.25}, tile=2),
                             tmp_path / "serial", scheduler="serial", progress=False)
    assert (out / "result-f.npy").read_bytes() == (tmp_path / "serial" / "result-f.npy").read_bytes()
    assert np.array_equal(serial.values, expected_probe(np.linspace(0, 1, 5), np.linspace(-1, 1, 4), 0.25))
    _cluster_address(cluster)  # the killed worker is back before the next test


@pytest.mark.slow
def test_cluster_worker_killed_mid_run_is_retried_without_lost_or_duplicated_tiles(tmp_path, monkeypatch):
    pytest.importorskip("dask")
    marker = tmp_path / "killed"
    monkeypatch.setenv(MARKER_ENV, str(marker))
    monkeypatch.setenv(PARENT_ENV, str(os.getpid()))
    written = _count_tile_writes(monkeypatch)
    spec = _spec("killer", nx=5, ny=4, tile=2)  # a = 0.5 is x[2], inside tiles of column 1
    with _local_cluster() as cluster:
        res = sweep.run_sweep(spec, tmp_path / "out", scheduler=cluster.scheduler_address, progress=False)
    assert marker.exists(), "no worker was killed, so the test proved nothing"
    assert int(marker.read_text()) != os.getpid()
    xs, ys = np.linspace(0, 1, 5), np.linspace(-1, 1, 4)
    assert np.array_equal(res.values, expected_probe(xs, ys, 0.25))
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert sorted(written) == sorted(t["id"] for t in manifest["tiles"]), "a tile was lost or written twice"
    assert res.computed == len(manifest["tiles"]) == 6


def test_dead_local_worker_process_is_one_sentence_and_the_rerun_completes(tmp_path, monkeypatch, capsys):
    pytest.importorskip("dask")
    marker = tmp_path / "killed"
    monkeypatch.setenv(MARKER_ENV, str(marker))
    monkeypatch.setenv(PARENT_ENV, str(os.getpid()))
    written = _count_tile_writes(monkeypatch)
    argv = ["sweep", "killer", "--x", "a", "0", "1", "3", "--y", "b", "-1", "1", "3", "--c", "0.25", "--tile", "1",
            "--workers", "1", "--quiet", "--out", str(tmp_path / "out")]
    code, out, err = _cli(argv, capsys)  # the default scheduler: local
    assert marker.exists(), "no worker was killed, so the test proved nothing"
    assert int(marker.read_text()) != os.getpid(), "the local scheduler ran a tile in the test process"
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "run the same command again" in err, err
    first = list(written)
    assert len(first) < 9
    code, out, err = _cli(argv + ["--json"], capsys)
    assert code == 0, err
    got = json.loads(out)
    assert (got["skipped"], got["computed"]) == (len(first), 9 - len(first))
    assert sorted(written) == sorted(f"tile-y{i:04d}-x{j:04d}" for i in range(3) for j in range(3))
    assert np.array_equal(np.array(got["values"]), expected_probe(np.linspace(0, 1, 3), np.linspace(-1, 1, 3), 0.25))


def test_melnikov_kind_on_the_local_scheduler_matches_serial(tmp_path):
    pytest.importorskip("dask")
    spec = sweep.make_spec("melnikov", ("tau", 0.0, 1.0, 4), ("b2", -0.5, 0.5, 3), {"b1": 0.3}, tile=2)
    a = sweep.run_sweep(spec, tmp_path / "serial", scheduler="serial", progress=False)
    b = sweep.run_sweep(spec, tmp_path / "local", scheduler="local", workers=2, progress=False)
    assert a.values.tobytes() == b.values.tobytes() and np.all(np.isfinite(a.values))


def test_a_killed_sweep_process_resumes_to_the_same_result(tmp_path, capsys):
    # The submitting process itself is killed (SIGKILL, no clean-up) while it hangs inside the
    # eighth of 16 one-point tiles (serial order is row by row), and the command is run again.
    out = tmp_path / "out"
    script = (f"import sys; sys.path.insert(0, {str(HERE)!r}); import test_sweep as t; from qcar import sweep; "
              "sweep.register_kind(t._probe_kind('hang', t.hang_value)); "
              "spec = sweep.make_spec('hang', ('a', 0, 1, 4), ('b', -1, 1, 4), {'c': 0.25}, tile=1); "
              f"sweep.run_sweep(spec, {str(out)!r}, scheduler='serial', progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env={**os.environ, HANG_ENV: "1"})
    try:
        deadline = time.monotonic() + 300
        while len(list((out / "tiles").glob("tile-*.json"))) < 7:
            if proc.poll() is not None:
                pytest.fail(f"the sweep ended before it could be interrupted: {proc.stderr.read()}")
            assert time.monotonic() < deadline, "no tiles appeared"
            time.sleep(0.05)
    finally:
        proc.kill()
        proc.wait()
        proc.stderr.close()
    assert len(_tile_files(out)) == 7
    for npy in (out / "tiles").glob("tile-*.npy"):  # every tile left behind is whole
        assert np.load(npy).shape == (3, 1, 1)

    argv = ["sweep", "hang", "--x", "a", "0", "1", "4", "--y", "b", "-1", "1", "4", "--c", "0.25",
            "--tile", "1", "--scheduler", "serial", "--quiet", "--out", str(out), "--json"]
    code, stdout, err = _cli(argv, capsys)
    assert code == 0, err
    got = json.loads(stdout)
    assert (got["skipped"], got["computed"]) == (7, 9)
    assert np.array_equal(np.array(got["values"]), expected_probe(np.linspace(0, 1, 4), np.linspace(-1, 1, 4), 0.25))
    assert len(_tile_files(out)) == 16
    # a fresh uninterrupted run into another directory gives the same bytes
    sweep.run_sweep(sweep.make_spec("hang", ("a", 0, 1, 4), ("b", -1, 1, 4), {"c": 0.25}, tile=1),
                    tmp_path / "fresh", scheduler="serial", progress=False)
    assert (out / "result-f.npy").read_bytes() == (tmp_path / "fresh" / "result-f.npy").read_bytes()


def test_rerun_reuses_every_tile_and_recomputes_a_damaged_one(tmp_path):
    spec = _spec()
    first = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    again = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    assert (again.computed, again.skipped) == (0, first.computed)
    victim = tmp_path / "tiles" / "tile-y0001-x0001.npy"
    victim.write_bytes(victim.read_bytes()[:40])  # a truncated tile must not be trusted
    third = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    assert third.computed == 1
    assert np.array_equal(third.values, first.values)


def test_stale_tiles_of_another_sweep_are_never_used(tmp_path):
    sweep.run_sweep(_spec(c=0.25), tmp_path, scheduler="serial", progress=False)
    (tmp_path / "manifest.json").unlink()  # someone removed the manifest but left the tiles
    with pytest.raises(InputError, match="--force"):   # a directory of unknown files is not taken over unasked
        sweep.run_sweep(_spec(c=2.0), tmp_path, scheduler="serial", progress=False)
    res = sweep.run_sweep(_spec(c=2.0), tmp_path, scheduler="serial", progress=False, force=True)
    assert res.skipped == 0
    assert np.array_equal(res.values, expected_probe(np.linspace(0, 1, 7), np.linspace(-1, 1, 5), 2.0))


# ----------------------------------------------------------------- refusals (exit 2, one line, no work)


def _cli(argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _probe_argv(out, *extra, kind="probe"):
    return ["sweep", kind, "--x", "a", "0", "1", "3", "--y", "b", "0", "1", "2", "--scheduler", "serial",
            "--quiet", "--out", str(out), *extra]


def test_unwritable_out_is_refused_before_any_work(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    code, out, err = _cli(_probe_argv(blocker / "sub", kind="bomb"), capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "--out" in err


def test_unwritable_png_is_refused_before_any_work(tmp_path, capsys):
    code, out, err = _cli(_probe_argv(tmp_path / "o", "--png", str(tmp_path / "nodir" / "m.png"), kind="bomb"),
                          capsys)
    assert code == 2 and out == "" and "--png" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_different_parameters_into_the_same_directory_are_refused(tmp_path, capsys):
    assert _cli(_probe_argv(tmp_path, "--c", "0.25"), capsys)[0] == 0
    before = {p.name: p.read_bytes() for p in (tmp_path / "tiles").iterdir()}
    for extra in (["--c", "0.3"], ["--tile", "2"]):
        code, out, err = _cli(_probe_argv(tmp_path, *extra), capsys)
        assert code == 2 and out == "", extra
        assert "different sweep" in err and len(err.strip().splitlines()) == 1, err
    code, out, err = _cli(["sweep", "probe", "--x", "a", "0", "2", "3", "--y", "b", "0", "1", "2", "--c", "0.25",
                           "--scheduler", "serial", "--out", str(tmp_path)], capsys)
    assert code == 2 and "x.hi" in err
    assert {p.name: p.read_bytes() for p in (tmp_path / "tiles").iterdir()} == before
    # the same parameters again are accepted (and reuse everything)
    assert _cli(_probe_argv(tmp_path, "--c", "0.25"), capsys)[0] == 0


@pytest.mark.parametrize("x, y, extra, words", [
    (["zeta", "0", "1", "3"], ["b", "0", "1", "2"], [], "cannot be swept"),
    (["c", "0", "1", "3"], ["b", "0", "1", "2"], [], "cannot be swept"),
    (["a", "0", "1", "0"], ["b", "0", "1", "2"], [], ">= 1"),
    (["a", "0", "1", "2.5"], ["b", "0", "1", "2"], [], "integer"),
    (["a", "1", "1", "3"], ["b", "0", "1", "2"], [], "LO < HI"),
    (["a", "2", "1", "3"], ["b", "0", "1", "2"], [], "LO < HI"),
    (["a", "nan", "1", "3"], ["b", "0", "1", "2"], [], "finite"),
    (["a", "0", "inf", "3"], ["b", "0", "1", "2"], [], "finite"),
    (["a", "0", "1", "3"], ["a", "0", "1", "2"], [], "two different"),
    (["a", "0", "1", "3"], ["d", "-1", "1", "2"], [], ">= 0"),
    (["a", "0", "1", "3"], ["b", "0", "1", "2"], ["--b", "1"], "swept"),
    (["a", "0", "1", "3"], ["b", "0", "1", "2"], ["--tile", "0"], "tile"),
    (["a", "0", "1", "3"], ["b", "0", "1", "2"], ["--scheduler", "nonsense"], "scheduler"),
])
def test_bad_axes_and_options_are_refused(tmp_path, capsys, x, y, extra, words):
    argv = ["sweep", "bomb", "--x", *x, "--y", *y, "--out", str(tmp_path / "o"), "--scheduler", "serial", *extra]
    code, out, err = _cli(argv, capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and words in err, err
    assert not (tmp_path / "o" / "manifest.json").exists()


def test_a_failing_point_is_named_and_finished_tiles_are_kept(tmp_path, capsys):
    code, out, err = _cli(_probe_argv(tmp_path, "--tile", "1", kind="badpoint"), capsys)
    assert code == 2 and "a = 1" in err and len(err.strip().splitlines()) == 1
    assert 0 < len(_tile_files(tmp_path)) < 6


def test_one_point_axis_ignores_hi(tmp_path):
    # N = 1 uses LO; HI is not an interval bound then, so LO >= HI is allowed.
    spec = sweep.make_spec("probe", ("a", 0.7, 0.1, 1), ("b", 0, 1, 2))
    assert spec.x.values().tolist() == [0.7]


# ----------------------------------------------------------------- output


def test_json_is_one_clean_object_on_stdout_and_progress_on_stderr(tmp_path, capsys):
    code, out, err = _cli(["sweep", "probe", "--x", "a", "0", "1", "3", "--y", "b", "-1", "1", "2",
                           "--scheduler", "serial", "--out", str(tmp_path), "--json"], capsys)
    assert code == 0
    got = json.loads(out)  # the whole of stdout is one JSON document
    assert got["x"] == [0.0, 0.5, 1.0] and got["y"] == [-1.0, 1.0]
    assert got["values"] == expected_probe(got["x"], got["y"], 0.5).tolist()
    assert got["xa"][1] == got["x"] and got["yb"][1] == [1.0, 1.0, 1.0]
    assert "sweep probe" in err


def test_png_heat_map(tmp_path, capsys):
    png = tmp_path / "map.png"
    assert _cli(_probe_argv(tmp_path / "o", "--png", str(png)), capsys)[0] == 0
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_without_dask_the_local_scheduler_says_how_to_install_it_and_serial_still_works(
        tmp_path, monkeypatch, capsys):
    # None in sys.modules makes "import dask" raise ImportError, as if it were not installed
    # (monkeypatch puts the real modules back afterwards)
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "distributed", None)
    base = ["sweep", "probe", "--x", "a", "0", "1", "3", "--y", "b", "0", "1", "2", "--quiet"]
    for sched in (["--scheduler", "local"], ["--scheduler", "threads"], ["--scheduler", "tcp://127.0.0.1:1"]):
        code, out, err = _cli(base + sched + ["--out", str(tmp_path / "o")], capsys)
        assert code == 2 and out == "", sched
        assert len(err.strip().splitlines()) == 1 and "pip install 'dask[distributed]'" in err, err
        assert not any(tmp_path.iterdir()), "nothing may be written before Dask is found missing"
    code, out, err = _cli(base + ["--scheduler", "serial", "--out", str(tmp_path / "o"), "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["values"] == expected_probe([0, 0.5, 1], [0, 1], 0.5).tolist()
    # without --scheduler the default falls back to serial and says so once (not under --quiet)
    code, out, err = _cli(base[:-1] + ["--out", str(tmp_path / "o2")], capsys)
    assert code == 0 and err.count("Dask is not installed") == 1 and "pip install 'dask[distributed]'" in err


def test_qcar_sweep_imports_dask_only_when_a_parallel_sweep_runs(tmp_path):
    # (the test above runs the whole CLI with Dask missing; this one checks it is not even imported)
    script = ("import sys, argparse; import qcar.sweep as s, qcar.commands.sweep as c; "
              "c.register(argparse.ArgumentParser().add_subparsers()); "
              "spec = s.make_spec('stability', ('b1', -0.5, 0.5, 2), ('b2', 0, 0.5, 2), {'tau': 0.4}); "
              f"s.run_sweep(spec, {str(tmp_path)!r}, scheduler='serial', progress=False); "
              "print('dask' in sys.modules, 'distributed' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.split() == ["False", "False"], r.stderr
    assert (tmp_path / "result.json").exists()


# ----------------------------------------------------------------- the real kinds


def test_melnikov_sweep_is_critical_forcing_point_by_point(tmp_path):
    from qcar import melnikov
    from qcar.model import Model

    spec = sweep.make_spec("melnikov", ("tau", 0.0, 1.0, 3), ("Omega", 0.6, 1.0, 2), {"b1": 0.3, "b2": 0.2})
    res = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    f = spec.fixed
    want = [[melnikov.critical_forcing(Model(tau=t, b1=0.3, b2=0.2, Omega=w, lam=f["lam"], alpha=f["alpha"],
                                             beta=f["beta"], feedback_sign=1)) for t in res.x] for w in res.y]
    assert np.array_equal(res.values, np.array(want, dtype=float))


def test_stability_sweep_is_the_rightmost_root_point_by_point(tmp_path):
    from qcar import stability
    from qcar.model import Model

    spec = sweep.make_spec("stability", ("b1", -0.5, 0.5, 2), ("b2", -0.5, 0.5, 2), {"tau": 0.4})
    res = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    want = [[complex(stability.rightmost_roots(Model(b1=b1, b2=b2, tau=0.4, alpha=spec.fixed["alpha"]),
                                               count=1).roots[0]).real for b1 in res.x] for b2 in res.y]
    assert np.array_equal(res.values, np.array(want))


def test_basin_sweep_is_safe_basin_point_by_point(tmp_path):
    from qcar import basins
    from qcar.model import Model

    fixed = {"grid": 17, "periods": 2, "b1": 0.3, "b2": 0.8}
    spec = sweep.make_spec("basin", ("tau", 0.1, 0.4, 2), ("F0", 0.2624, 0.2624, 1), fixed)
    res = sweep.run_sweep(spec, tmp_path, scheduler="serial", progress=False)
    f = spec.fixed
    for j, tau in enumerate(res.x):
        model = Model(lam=f["lam"], alpha=f["alpha"], beta=f["beta"], b1=0.3, b2=0.8, tau=float(tau),
                                F0=0.2624, Omega=f["Omega"], feedback_sign=1)
        window = None if f["window"] is None else tuple(f["window"])
        b = basins.safe_basin(model, grid=17, window=window, periods=2, escape=f["escape"], progress=False,
                              step=f["step"])
        m = basins.basin_measures(b.safe, window=getattr(b, "window", window))
        assert res.values[0, j] == float(m["safe_fraction"])
