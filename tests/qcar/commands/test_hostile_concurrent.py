"""Concurrent runs of the commands that write a directory (issue 25, second pass): figures and reproduce.

Two identical runs started at once into one new directory must both succeed (neither takes the other's
half-made directory for a user's) and leave the files a lone run writes, byte for byte.  The sweeps' and the
report's concurrent runs are test_hostile_outputs.py's, a model file derived by two processes at once
test_hostile_declared.py's.  Each case is two fresh processes (their imports and numba's cache), about 6 s, so
slow: 2 test cases.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow


def _start(argv, cwd):
    return subprocess.Popen([sys.executable, "-m", "qcar", *argv], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ))


@pytest.mark.parametrize("argv, made", [
    (["figures", "--only", "fig2", "--out", "o"], ["fig2.png"]),
    (["reproduce", "--only", "fig2", "--out", "o"], ["fig2.png"]),
], ids=["figures", "reproduce"])
def test_two_identical_runs_at_once_into_one_new_directory_both_finish(argv, made, tmp_path):
    alone = tmp_path / "alone"
    together = tmp_path / "together"
    alone.mkdir()
    together.mkdir()
    lone = _start(argv, alone)
    assert lone.wait(timeout=300) == 0, lone.stderr.read()
    procs = [_start(argv, together) for _ in range(2)]
    for p in procs:
        assert p.wait(timeout=300) == 0, p.stderr.read()
    for name in made:
        assert (together / "o" / name).read_bytes() == (alone / "o" / name).read_bytes()
    assert sorted(p.name for p in (together / "o").iterdir()) == sorted(p.name for p in (alone / "o").iterdir())
