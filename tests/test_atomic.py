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


def test_new_output_gets_the_umask_mode_and_a_replaced_one_keeps_its_mode(tmp_path):
    import os
    import stat

    old_mask = os.umask(0o022)
    try:
        with atomic_output(tmp_path / "new.json") as tmp:
            tmp.write_text("{}")
        # like open(): 0666 & ~umask, not mkstemp's owner-only 0600 (a library in a shared
        # folder must stay readable by the service that loads it)
        assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o644
        kept = tmp_path / "kept.csv"
        kept.write_text("old")
        kept.chmod(0o664)
        with atomic_output(kept) as tmp:
            tmp.write_text("new")
        assert stat.S_IMODE(kept.stat().st_mode) == 0o664
    finally:
        os.umask(old_mask)


def test_a_writers_own_error_names_the_target_not_the_temporary_file(tmp_path):
    target = tmp_path / "plot.png"
    with pytest.raises(OutputError) as info, atomic_output(target) as tmp:
        raise OutputError(f"{tmp}: cannot write (Input/output error)")
    assert str(info.value) == f"{target}: cannot write (Input/output error)"
    assert list(tmp_path.iterdir()) == []


def test_pyarrow_style_errno_in_the_text_is_one_clean_line(tmp_path):
    target = tmp_path / "run.parquet"
    # pyarrow raises OSError("... Detail: [errno 28] No space left on device") with errno 28
    # and the whole sentence as strerror; the user reads the plain reason
    with (
        pytest.raises(
            OutputError, match=r"run\.parquet: cannot write \(No space left on device\)$"
        ),
        atomic_output(target),
    ):
        raise OSError("Error writing bytes to file. Detail: [errno 28] No space left on device")
