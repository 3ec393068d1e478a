"""Atomic writes: a file appears whole or not at all, and a failed write leaves nothing behind."""

import os
import stat

import numpy as np
import pytest

from hydro.atomic import atomic_path, atomic_text, atomic_write


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    p = tmp_path / "report.md"
    atomic_text(p, "old\n")

    def boom(fh):
        fh.write("half a new fil")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        atomic_write(p, boom)
    assert p.read_text() == "old\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["report.md"]


def test_writers_that_choose_by_extension_get_it_and_files_are_shared(tmp_path):
    p = tmp_path / "sub" / "arrays.npz"  # the folder is created
    with atomic_path(p) as tmp:
        assert tmp.parent == p.parent and tmp.suffix == ".npz" and tmp != p
        np.savez(tmp, a=np.arange(3))  # numpy would append .npz to a name without it
    assert np.load(p)["a"].tolist() == [0, 1, 2]
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o644
    assert sorted(x.name for x in p.parent.iterdir()) == ["arrays.npz"]


def test_text_keeps_its_line_ends_and_binary_its_bytes(tmp_path):
    atomic_write(tmp_path / "a.csv", lambda fh: fh.write("x,y\r\n1,2\r\n"))
    assert (tmp_path / "a.csv").read_bytes() == b"x,y\r\n1,2\r\n"
    atomic_write(tmp_path / "b.bin", lambda fh: fh.write(bytes(range(5))), binary=True)
    assert (tmp_path / "b.bin").read_bytes() == bytes(range(5))
