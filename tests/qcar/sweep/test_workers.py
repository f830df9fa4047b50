"""Issue 25 point 7 and the cluster check: a local sweep's workers are capped at the cores and costed in memory,
and a cluster that cannot be reached is refused before --out exists (nothing written, so the corrected command
runs without --force)."""

import os

import pytest

from qcar import sweep
from qcar.errors import InputError
from qcar.sweep import schedulers


def _spec():
    return sweep.make_spec("stability", ("b1", 0.0, 0.1, 2), ("b2", 0.0, 0.1, 2), {"tau": 0.4})


def test_more_workers_than_cores_is_refused_before_any_work(tmp_path):
    cores = os.cpu_count() or 1
    for scheduler in ("local", "threads"):
        with pytest.raises(InputError, match=f"more than this machine's {cores} cores"):
            sweep.run_sweep(_spec(), tmp_path / "out", scheduler=scheduler, workers=8 * cores, progress=False)
    assert not (tmp_path / "out").exists()


def test_the_local_workers_memory_is_costed(tmp_path, monkeypatch):
    pytest.importorskip("dask")
    monkeypatch.setattr(schedulers.limits, "WORKER_PROCESS_BYTES", 1e12)     # a machine where each is 1 TB
    with pytest.raises(InputError, match="worker processes needs about"):
        sweep.run_sweep(_spec(), tmp_path / "out", scheduler="local", workers=1, progress=False)
    assert not (tmp_path / "out").exists()


def test_an_unreachable_cluster_leaves_no_output_directory(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(schedulers, "CONNECT_SECONDS", 1)
    with pytest.raises(InputError, match="cannot reach the dask scheduler"):
        sweep.run_sweep(_spec(), tmp_path / "out", scheduler="tcp://127.0.0.1:1", progress=False)
    assert not (tmp_path / "out").exists()
    res = sweep.run_sweep(_spec(), tmp_path / "out", scheduler="serial", progress=False)     # no --force needed
    assert res.computed == 1
