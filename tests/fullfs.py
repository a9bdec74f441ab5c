"""A small file system for full-disk tests: a size-limited tmpfs, mounted for one test.

Mounting needs root (as in this project's CI container); elsewhere the tests that use it skip
with that reason. :meth:`SmallFs.fill` writes a filler file until the kernel says
``ENOSPC``, so the next write of any size fails as on a full disk.
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest


@dataclass
class SmallFs:
    """A mounted tmpfs (``path``) that :meth:`fill` makes full."""

    path: Path

    def fill(self) -> None:
        """Write ``.filler`` until no block is left (the disk is then full)."""
        chunk = b"\0" * 4096
        with (self.path / ".filler").open("ab", buffering=0) as fh:
            try:
                while True:
                    fh.write(chunk)
            except OSError as exc:
                assert exc.errno == errno.ENOSPC, exc
        try:  # tmpfs may still take a tail smaller than a block: use it up
            with (self.path / ".filler2").open("ab", buffering=0) as fh:
                while True:
                    fh.write(b"\0")
        except OSError as exc:
            assert exc.errno == errno.ENOSPC, exc

    def names(self) -> list[str]:
        """Files in the root, without the fillers (a temporary file left behind shows)."""
        return sorted(p.name for p in self.path.iterdir() if not p.name.startswith(".filler"))


def mount_small_fs(tmp_path: Path) -> Iterator[SmallFs]:
    """A 2 MiB tmpfs mounted in tmp_path for a fixture (skips where mounting is not allowed)."""
    mount = shutil.which("mount")
    if mount is None or os.geteuid() != 0:
        pytest.skip("a full-disk test mounts a small tmpfs, which needs root and mount(8)")
    where = tmp_path / "small"
    where.mkdir()
    done = subprocess.run(
        [mount, "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(where)],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here ({done.stderr.strip()})")
    try:
        yield SmallFs(where)
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True, check=False)
