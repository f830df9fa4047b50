"""derive.cache: a cache may make a run faster, never change what it says."""

import json
import shutil

import pytest

from derive import cache


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("QCAR_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("QCAR_NO_CACHE", raising=False)
    return tmp_path / "cache"


def test_cold_and_warm_verdicts_are_the_same_bytes(cache_dir):
    from qcar.reports.errata import run_verify

    cold = json.dumps(run_verify("2", workers=2), sort_keys=True)
    assert list(cache_dir.glob("verdicts-2-*.pickle")), "nothing was cached"
    warm = json.dumps(run_verify("2"), sort_keys=True)
    assert cold == warm
    # and a run with the cache off agrees as well
    import os

    os.environ["QCAR_NO_CACHE"] = "1"
    try:
        assert json.dumps(run_verify("2", workers=1), sort_keys=True) == cold
    finally:
        del os.environ["QCAR_NO_CACHE"]


def test_parallel_and_serial_judging_agree():
    from derive.printed import all_entries
    from derive.rederived import all_rederived
    from derive.verify import verify_all

    red = all_rederived("3")
    one = [v.as_dict() for v in verify_all("3", all_entries(), red, workers=1)]
    two = [v.as_dict() for v in verify_all("3", all_entries(), red, workers=2)]
    assert one == two


def test_an_unreadable_entry_is_ignored_with_a_note(cache_dir, capsys):
    cache.store("probe", {"a": 1})
    (path,) = cache_dir.glob("probe-*.pickle")
    path.write_bytes(b"not a pickle")
    assert cache.load("probe") is None
    assert "ignoring the unreadable cache entry" in capsys.readouterr().err
    assert cache.cached("probe", lambda: {"a": 2}) == {"a": 2}
    assert cache.load("probe") == {"a": 2}


def test_the_key_covers_every_file_of_derive(tmp_path, monkeypatch):
    copy = tmp_path / "derive"
    shutil.copytree(cache.DERIVE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "DERIVE_DIR", copy)
    cache.source_key.cache_clear()
    try:
        before = cache.source_key()
        p = copy / "printed" / "section3.py"
        p.write_text(p.read_text() + "\n# one more line\n")
        cache.source_key.cache_clear()
        assert cache.source_key() != before
    finally:
        cache.source_key.cache_clear()


def test_the_cache_can_be_turned_off(monkeypatch, tmp_path):
    monkeypatch.setenv("QCAR_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("QCAR_NO_CACHE", "1")
    assert cache.cache_dir() is None
    cache.store("x", 1)
    assert cache.load("x") is None and not any(tmp_path.iterdir())
