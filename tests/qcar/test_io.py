"""qcar.io: outputs written all or nothing, targets checked before any work."""

import os

import numpy as np
import pytest

from qcar import io
from qcar.errors import InputError


def test_atomic_write_leaves_the_old_file_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with io.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed half way")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_written_file_has_the_mode_a_plain_open_gives(tmp_path):
    path = io.write_text(tmp_path / "a.txt", "x")
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


def test_npy_round_trip(tmp_path):
    arr = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(np.load(io.save_npy(tmp_path / "a.npy", arr)), arr)


def test_unwritable_targets_are_refused(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        io.writable_file(tmp_path / "missing" / "x.csv")
    with pytest.raises(InputError, match="is a directory"):
        io.writable_file(tmp_path)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(InputError, match="cannot be created"):
        io.writable_dir(blocker / "sub")
