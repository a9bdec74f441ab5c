"""Replay test helpers: synthetic EHA runs and candump logs built from the shipped DBC."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import cantools
import numpy as np
import pandas as pd
import pytest

from pumpfdi.replay.maps import load_map, shipped_dbc
from pumpfdi.run import Run


@pytest.fixture(scope="session")
def eha_db() -> cantools.database.can.Database:
    """The shipped EHA pump DBC."""
    return cantools.database.load_file(str(shipped_dbc()))


def eha_run(n: int = 400, rate_hz: float = 1000.0) -> Run:
    """A Run with every channel of the shipped map, values inside the DBC ranges.

    Each channel is a slow sine around a mid-range value of its signal (in the map's unit),
    so nothing clips and the round trip error is only the DBC resolution.
    """
    cmap = load_map("eha-can-example")
    t = np.arange(n) / rate_hz
    mid = {
        "bar": 20.0,
        "rpm": 3000.0,
        "deg": 180.0,
        "N m": 2.0,
        "L/min": 3.0,
        "degC": 40.0,
        "mm": 10.0,
        "g": 0.5,
    }
    data = {"time_s": t}
    for k, e in enumerate(cmap.entries):
        centre = mid[e.unit]
        value = centre + 0.4 * centre * np.sin(2 * np.pi * (3 + k) * t)
        data[e.channel] = e.to_si(value)
    return Run(pd.DataFrame(data), {"source": "test"})


def candump(path: Path, frames: Iterable[tuple[float, int, bool, bytes | str]]) -> Path:
    """Write a candump -l log; ``data`` is bytes, or the text ``"R"`` (remote) / ``"E"`` (error)."""
    lines = []
    for t, arb, ext, data in frames:
        if data == "E":
            lines.append(f"({t:.6f}) can0 {0x20000000 | arb:08X}#0000000000000000")
            continue
        ident = f"{arb:08X}" if ext else f"{arb:03X}"
        body = "R" if data == "R" else bytes(data).hex().upper()  # type: ignore[arg-type]
        lines.append(f"({t:.6f}) can0 {ident}#{body}")
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def small_fs(tmp_path: Path):  # type: ignore[no-untyped-def]
    """A 384 KiB tmpfs mounted in ``tmp_path`` (a full disk to write to); skipped with the
    reason when this machine cannot mount one (not root, no mount(8), a sandbox)."""
    import shutil
    import subprocess

    mnt = tmp_path / "small"
    mnt.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount(8) to make a size-limited file system")
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=384k", "tmpfs", str(mnt)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here ({done.stderr.strip() or done.returncode})")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True, check=False)
