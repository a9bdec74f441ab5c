"""A full disk: every output is one error line and the previous file is kept (issue 14 item 3).

Each test fills a small tmpfs (tests/fullfs.py; skipped where it cannot be mounted) after an
"old" output was written, runs the command as a user would, and checks the exit status, the
single error line, that the old file is byte-identical and that no temporary file is left.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from pumpfdi.cli import main

from .fullfs import SmallFs, mount_small_fs


@pytest.fixture
def small_fs(tmp_path: Path) -> Iterator[SmallFs]:
    yield from mount_small_fs(tmp_path)


NO_SPACE = "cannot write (No space left on device)"
OLD = b"old output that must survive\n"


def _one_error_line(err: str, target: Path) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0] == f"pumpfdi: error: {target}: {NO_SPACE}", err


def _old(fs: SmallFs, name: str) -> Path:
    target = fs.path / name
    target.write_bytes(OLD)
    fs.fill()
    return target


SIM = ["simulate", "--duration-s", "0.005", "--sample-rate-hz", "2000", "--quiet"]


@pytest.mark.parametrize("option,name", [("--out", "run.parquet"), ("--out", "run.csv"),
                                         ("--plot", "run.png")])  # fmt: skip
def test_simulate_on_a_full_disk(small_fs: SmallFs, capsys, option: str, name: str) -> None:
    target = _old(small_fs, name)
    assert main([*SIM, option, str(target)]) == 1
    _one_error_line(capsys.readouterr().err, target)
    assert target.read_bytes() == OLD
    assert small_fs.names() == [name]  # no temporary file left beside it


def test_simulate_writes_normally_where_there_is_room(small_fs: SmallFs, capsys) -> None:
    target = small_fs.path / "run.csv"
    target.write_bytes(OLD)
    assert main([*SIM, "--out", str(target)]) == 0  # the same command, disk not full
    assert target.read_text().startswith("# pumpfdi: ")  # replaced by the new Run
    assert small_fs.names() == ["run.csv"]


def test_params_toml_out_on_a_full_disk(small_fs: SmallFs, capsys) -> None:
    target = _old(small_fs, "pump.toml")
    assert main(["params", "show", "eha-mbd7", "--toml", "--out", str(target)]) == 1
    _one_error_line(capsys.readouterr().err, target)
    assert target.read_bytes() == OLD and small_fs.names() == ["pump.toml"]


@pytest.mark.parametrize("option,name", [("--png", "rank.png"), ("--json", "rank.json")])
def test_rank_outputs_on_a_full_disk(small_fs: SmallFs, capsys, option: str, name: str) -> None:
    target = _old(small_fs, name)
    assert main(["signatures", "rank", "eha-mbd7", option, str(target)]) == 1
    _one_error_line(capsys.readouterr().err, target)
    assert target.read_bytes() == OLD and small_fs.names() == [name]


def test_signature_build_into_a_full_disk(small_fs: SmallFs, capsys, tmp_path: Path) -> None:
    from .signatures.test_library import TINY

    profile = tmp_path / "tiny.toml"
    profile.write_text(TINY, encoding="utf-8")
    small_fs.fill()
    lib = small_fs.path / "lib"
    argv = ["signatures", "build", "--profile", str(profile), "--out", str(lib), "--fault-ids",
            "pressure_sensor_bias", "--seeds", "1", "--workers", "1", "--quiet"]  # fmt: skip
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pumpfdi: error: ") and NO_SPACE in err[0], err
    leftovers = [p for p in small_fs.path.rglob("*") if ".tmp" in p.name]
    assert leftovers == []
