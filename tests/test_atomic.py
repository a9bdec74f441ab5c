"""``pumpfdi.atomic.atomic_output``: the old file survives any failure, no temp file is left."""

from __future__ import annotations

import errno

import pytest

from pumpfdi.atomic import atomic_output
from pumpfdi.errors import OutputError


def test_success_replaces_target(tmp_path):
    target = tmp_path / "run.parquet"
    target.write_text("old")
    with atomic_output(target) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".parquet"  # writers pick the format
        tmp.write_text("new")
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["run.parquet"]


def test_writer_error_keeps_old_file(tmp_path):
    target = tmp_path / "run.csv"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_output(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("writer failed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]


def test_full_disk_is_one_line_and_keeps_old_file(tmp_path):
    target = tmp_path / "run.mcap"
    target.write_text("old")
    full = r"run\.mcap: cannot write \(No space left on device\)"
    with pytest.raises(OutputError, match=full), atomic_output(target) as tmp:
        tmp.write_text("half")
        raise OSError(errno.ENOSPC, "No space left on device")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["run.mcap"]


def test_missing_folder_is_named(tmp_path):
    with pytest.raises(OutputError, match="does not exist"), atomic_output(tmp_path / "no" / "x"):
        pass
