"""The signature library on disk: a hive-partitioned Parquet dataset plus a manifest.

Layout of a library folder ``LIB``::

    LIB/manifest.json                         what made it (see build.build_library)
    LIB/failures.jsonl                        one JSON line per failed case (appended live)
    LIB/.build.lock                           only while a build runs: who holds the folder
    LIB/data/fault_mode=<mode>/part-*.parquet one row per case (indicators + case columns)
    LIB/runs/fault_mode=<mode>/<key>.parquet  the Runs' time series (only with keep_runs)

While a sweep runs each finished batch is written as its own part file (atomically: a
temporary name, then a rename), so an interrupted sweep keeps every finished case; when the
sweep completes, :func:`compact` rewrites each partition as one file sorted in design order
(small in git, and the same files whether or not the build was resumed). Reading uses
``pyarrow.dataset`` with hive partitioning; rows are unique by ``case_key``.

Every file is written through :func:`pumpfdi.atomic.atomic_output` (a full disk is one
:class:`~pumpfdi.errors.OutputError` line and the previous file is kept). A build holds
:func:`build_lock` on its folder (``flock``, released by the kernel however the build ends), so a
second build into the same folder stops at once with a message naming the holder; a failure
record cut short by a killed build is skipped with a warning, and the next append starts on a
fresh line.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import re
import socket
import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

import pandas as pd

from pumpfdi.atomic import atomic_output, output_error
from pumpfdi.errors import ConfigError, InputError

log = logging.getLogger(__name__)

MANIFEST: Final = "manifest.json"
FAILURES: Final = "failures.jsonl"
DATA: Final = "data"
RUNS: Final = "runs"
LOCK: Final = ".build.lock"
#: Manifest fields that hold wall-clock information (ignored when libraries are compared).
WALL_CLOCK_FIELDS: Final = ("created_utc", "updated_utc", "stats")
#: Row columns that hold wall-clock information.
WALL_CLOCK_COLUMNS: Final = ("wall_s",)


@dataclass(frozen=True)
class Library:
    """A signature library read from disk.

    Attributes
    ----------
    path : Path
        Library folder.
    manifest : dict
        Parsed ``manifest.json``.
    table : pandas.DataFrame
        One row per case, sorted by ``case_key``; ``fault_mode`` is a string column.
    """

    path: Path
    manifest: dict[str, Any]
    table: pd.DataFrame


def _atomic_bytes(path: Path, payload: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(path) as tmp:
        tmp.write_bytes(payload)


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """Write JSON atomically (sorted keys, indented)."""
    text = json.dumps(data, indent=1, sort_keys=True, allow_nan=True, default=str) + "\n"
    _atomic_bytes(path, text.encode())


def _write_parquet(df: pd.DataFrame, path: Path) -> None:
    """Write a frame atomically, small: zstd, no column statistics, no pandas metadata.

    Column-chunk statistics and the pandas schema blob cost about 14 kB per file of 50
    columns (measured), more than the rows of a partition; readers do not need them.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(None)
    path.parent.mkdir(parents=True, exist_ok=True)
    # not fsynced: a part lost to a power cut is found damaged (or missing) and its cases rerun
    with atomic_output(path, durable=False) as tmp:
        pq.write_table(table, tmp, compression="zstd", write_statistics=False)


def write_part(lib: Path, rows: Sequence[Mapping[str, Any]]) -> list[Path]:
    """Write rows as one part file per fault mode (name: hash of their case keys).

    Parameters
    ----------
    lib : Path
        Library folder.
    rows : sequence of mapping
        Library rows, each with ``fault_mode`` and ``case_key``.

    Returns
    -------
    list of Path
        Files written.
    """
    df = pd.DataFrame(list(rows))
    out = []
    for mode, part in df.groupby("fault_mode", sort=True):
        keys = ",".join(sorted(part["case_key"]))
        name = f"part-{hashlib.sha256(keys.encode()).hexdigest()[:16]}.parquet"
        path = lib / DATA / f"fault_mode={mode}" / name
        _write_parquet(part.drop(columns=["fault_mode"]), path)
        out.append(path)
    return out


def _part_files(lib: Path) -> list[Path]:
    """The dataset's part files (not the hidden temporary files of a write in progress)."""
    folder = lib / DATA
    if not folder.is_dir():
        return []
    return sorted(f for f in folder.glob("fault_mode=*/*.parquet") if not f.name.startswith("."))


#: Temporary files of :func:`pumpfdi.atomic.atomic_output` (and of older pumpfdi versions).
_TEMP: Final = re.compile(r"^\..+\.(?:[0-9a-f]{8}\.tmp.*|tmp\d+)$")


def remove_stale_temporaries(lib: Path) -> int:
    """Delete temporary files left in a library by a build that was killed mid-write.

    Call only with :func:`build_lock` held (no other writer can be using them).

    Returns
    -------
    int
        Files removed. [-]
    """
    removed = 0
    for f in lib.rglob(".*"):
        if f.is_file() and _TEMP.match(f.name):
            f.unlink(missing_ok=True)
            removed += 1
    return removed


def read_table(lib: Path) -> pd.DataFrame:
    """All rows of a library's dataset (empty frame when there are none), unique by key."""
    folder = lib / DATA
    files = _part_files(lib)
    if not files:
        return pd.DataFrame({"case_key": pd.Series(dtype=str), "fault_mode": pd.Series(dtype=str)})
    import pyarrow.dataset as ds

    try:
        dataset = ds.dataset([str(f) for f in files], format="parquet", partitioning="hive",
                             partition_base_dir=str(folder))  # fmt: skip
        # parts may hold different columns (measured rows, feature blocks): read their union,
        # not the first file's schema (which would drop the other parts' extra columns)
        import pyarrow as pa

        schema = pa.unify_schemas([f.physical_schema for f in dataset.get_fragments()])
        schema = pa.unify_schemas([schema, dataset.partitioning.schema])
        dataset = ds.dataset([str(f) for f in files], format="parquet", partitioning="hive",
                             partition_base_dir=str(folder), schema=schema)  # fmt: skip
        df = dataset.to_table().to_pandas()
    except (OSError, ValueError) as exc:  # pyarrow raises ArrowInvalid (a ValueError)
        bad = damaged_parts(lib)
        what = f"{bad[0][0]}: damaged part file ({bad[0][1]})" if bad else f"{folder}: {exc}"
        raise InputError(f"cannot read the signature dataset: {what}") from exc
    df["fault_mode"] = df["fault_mode"].astype(str)
    df = df.drop_duplicates("case_key", keep="last")
    out: pd.DataFrame = df.sort_values("case_key", kind="stable").reset_index(drop=True)
    return out


def damaged_parts(lib: Path) -> list[tuple[Path, str]]:
    """Part files that cannot be read whole, with the reason (a few kB each: cheap)."""
    import pyarrow.parquet as pq

    out = []
    for f in _part_files(lib):
        try:
            pq.read_table(f)
        except (OSError, ValueError) as exc:
            out.append((f, str(exc).splitlines()[0] if str(exc) else type(exc).__name__))
    return out


def set_aside_damaged(lib: Path) -> list[Path]:
    """Rename damaged part files to ``*.damaged`` (their cases then count as not done).

    Call only with :func:`build_lock` held. The files are kept for inspection, outside the
    dataset; a resumed build runs their cases again.

    Returns
    -------
    list of Path
        The new names.
    """
    moved = []
    for f, reason in damaged_parts(lib):
        target = f.with_name(f.name + ".damaged")
        os.replace(f, target)
        log.warning("%s: unreadable (%s); set aside as %s, its cases run again", f, reason,
                    target.name)  # fmt: skip
        moved.append(target)
    return moved


def done_keys(lib: Path) -> set[str]:
    """Case keys already in the dataset (the cases a resumed sweep skips)."""
    return set(read_table(lib)["case_key"])


def append_failures(lib: Path, failures: Iterable[Mapping[str, Any]]) -> None:
    """Append failure records to ``failures.jsonl`` (one ``write`` per call, then fsync).

    A last line cut short by a killed build is ended first, so the new records are whole lines.

    Raises
    ------
    OutputError
        The file cannot be written (full disk, no permission).
    """
    lib.mkdir(parents=True, exist_ok=True)
    path = lib / FAILURES
    text = "".join(json.dumps(dict(f), sort_keys=True) + "\n" for f in failures)
    try:
        with path.open("a+b") as fh:
            if fh.tell() > 0:
                fh.seek(-1, os.SEEK_END)
                if fh.read(1) != b"\n":
                    text = "\n" + text
            fh.write(text.encode("utf-8"))
            fh.flush()
            os.fsync(fh.fileno())
    except OSError as exc:
        raise output_error(path, exc) from exc


def read_failures(lib: Path) -> dict[str, dict[str, Any]]:
    """Failure records by case key (the last record of a key wins).

    A line that is not a whole JSON record (cut short when a build was killed mid-write, or
    edited by hand) is skipped with a warning naming the file and line: its case has no row,
    so a resumed build simply runs it again.
    """
    path = lib / FAILURES
    if not path.is_file():
        return {}
    out = {}
    try:
        text = path.read_bytes().decode("utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            key = str(rec["case_key"])
        except (ValueError, KeyError, TypeError):
            log.warning("%s: line %d is not a whole failure record; skipped", path, number)
            continue
        out[key] = rec
    return out


def _holder_text(lock: Path) -> str:
    try:
        info = json.loads(lock.read_text(encoding="utf-8"))
        return f"pid {info['pid']} on {info['host']} since {info['started_utc']}: {info['command']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "holder unknown"


def _try_lock(fd: int, kind: int, tries: int = 20) -> bool | None:
    """``flock`` without waiting for a build, but past a reader's brief shared lock (~1 s).

    ``None`` when the file system does not support locks (some network or FUSE mounts).
    """
    import errno
    import fcntl
    import time

    for attempt in range(tries):
        try:
            fcntl.flock(fd, kind | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            if attempt + 1 < tries:
                time.sleep(0.05)
        except OSError as exc:
            if exc.errno in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                return None
            raise
    return False


@contextlib.contextmanager
def build_lock(lib: Path) -> Iterator[None]:
    """Hold the exclusive build lock of a library folder for the block.

    The lock is ``flock`` on ``LIB/.build.lock``, which records who holds it (pid, host, start
    time, command); the kernel releases it when the holder exits, however it exits (also on
    ``kill -9``), and the file is removed on a normal release.

    Raises
    ------
    ConfigError
        Another build holds the folder (the message names it).
    OutputError
        The lock file cannot be created (read-only folder, full disk).
    """
    import fcntl

    path = lib / LOCK
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise output_error(path, exc) from exc
        locked = _try_lock(fd, fcntl.LOCK_EX)
        if locked is None:
            os.close(fd)
            log.warning(
                "%s: this file system does not support locks; a second build into the same "
                "folder would not be detected",
                lib,
            )
            yield
            return
        if not locked:
            os.close(fd)
            raise ConfigError(
                f"{lib}: another build is running into this folder ({_holder_text(path)}); "
                "wait for it to finish or stop it"
            ) from None
        try:  # the holder before us may have removed the file after we opened it: retry
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "started_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "command": " ".join(["pumpfdi", *sys.argv[1:]]) if sys.argv else "python",
        }
        try:
            os.ftruncate(fd, 0)
            os.write(fd, (json.dumps(info) + "\n").encode())
        except OSError as exc:
            raise output_error(path, exc) from exc
        yield
    finally:
        with contextlib.suppress(OSError):
            path.unlink()  # while still locked: a waiting opener retries on the new file
        with contextlib.suppress(OSError):
            fcntl.flock(fd, fcntl.LOCK_UN)  # also for copies of the fd in forked children
        os.close(fd)


def lock_holder(lib: Path) -> str | None:
    """Who holds the build lock of a folder (``None`` when no build is running into it)."""
    import fcntl

    path = Path(lib) / LOCK
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return None
    try:
        if _try_lock(fd, fcntl.LOCK_SH, tries=1) is False:
            return _holder_text(path)
    finally:
        os.close(fd)
    return None


def compact(lib: Path, keys_in_order: Sequence[str], keep_measured: bool = False) -> int:
    """Rewrite the dataset as one file per fault mode, rows in design order.

    Rows whose key is not in ``keys_in_order`` (left by an earlier design) are dropped, except
    with ``keep_measured`` the rows of labelled measured runs (``source == "measured"``,
    :mod:`pumpfdi.signatures.measured`), which follow the simulated ones.

    Parameters
    ----------
    lib : Path
        Library folder.
    keys_in_order : sequence of str
        The design's case keys, in case order.
    keep_measured : bool
        Keep the measured rows (they belong to no design).

    Returns
    -------
    int
        Number of stale rows dropped. [-]
    """
    df = read_table(lib)
    order = {k: i for i, k in enumerate(keys_in_order)}
    if keep_measured and "source" in df:
        measured = df.loc[df["source"] == "measured", "case_key"]
        order.update({k: len(order) + i for i, k in enumerate(sorted(measured))})
    keep = df["case_key"].isin(order)
    stale = int((~keep).sum())
    df = df[keep].copy()
    df["_order"] = df["case_key"].map(order)
    df = df.sort_values("_order").drop(columns="_order")
    old = _part_files(lib)
    written = set()
    for mode, part in df.groupby("fault_mode", sort=True):
        path = lib / DATA / f"fault_mode={mode}" / "part-0.parquet"
        _write_parquet(part.drop(columns=["fault_mode"]), path)
        written.add(path)
    for f in old:
        if f not in written:
            f.unlink()
    for d in (lib / DATA).glob("fault_mode=*"):
        if d.is_dir() and not any(d.iterdir()):
            d.rmdir()
    return stale


def read_manifest(lib: str | os.PathLike[str]) -> dict[str, Any]:
    """The parsed manifest of a library folder.

    Raises
    ------
    InputError
        The folder or its manifest is missing or unreadable.
    """
    path = Path(lib) / MANIFEST
    if not Path(lib).is_dir():
        raise InputError(f"{lib}: no such signature library (folder not found)")
    if not path.is_file():
        raise InputError(f"{lib}: not a signature library (no {MANIFEST})")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: cannot read the manifest ({exc})") from exc
    if not isinstance(data, dict) or "design" not in data:
        raise InputError(f"{path}: not a signature-library manifest (no 'design')")
    return data


def open_library(lib: str | os.PathLike[str] | None = None, name: str = "eha-mbd7") -> Library:
    """Open a library folder, or a shipped one by name.

    Parameters
    ----------
    lib : path or None
        Library folder; a bare name that is no folder in the working directory is a shipped
        library's name; ``None`` opens ``signatures/<name>`` (via
        :func:`pumpfdi.resources.signatures_dir`).
    name : str
        Shipped library name when ``lib`` is ``None``.

    Returns
    -------
    Library
        Manifest and rows.

    Raises
    ------
    InputError
        Missing folder, manifest or unreadable dataset.
    """
    from pumpfdi.resources import signatures_dir

    if lib is None:
        lib = Path(str(signatures_dir())) / name
    path = Path(lib)
    if not path.is_dir() and len(path.parts) == 1:
        # a bare name that is no folder here: a shipped library (`--library eha-mbd7-diagnosis`)
        shipped = Path(str(signatures_dir())) / path
        if shipped.is_dir():
            path = shipped
    manifest = read_manifest(path)
    return Library(path, manifest, read_table(path))


def comparable(library: Library) -> tuple[dict[str, Any], pd.DataFrame]:
    """Manifest and rows without wall-clock fields (for comparing two builds)."""
    man = {k: v for k, v in library.manifest.items() if k not in WALL_CLOCK_FIELDS}
    table = library.table.drop(columns=[c for c in WALL_CLOCK_COLUMNS if c in library.table])
    return man, table.reset_index(drop=True)


def summary(library: Library) -> str:
    """What is in a library (``pumpfdi signatures show``), as text lines."""
    m = library.manifest
    t = library.table
    d = m["design"]
    status = str(m.get("status", "?"))
    if status == "running":
        holder = lock_holder(library.path)
        status = (
            f"running ({holder})"
            if holder is not None
            else "interrupted (the build that was running stopped without closing the "
            "library; run it again to resume)"
        )
    lines = [
        f"library {library.path}",
        f"  status: {status}; {len(t)} of {m.get('n_cases', '?')} cases done, "
        f"{len(m.get('failures', []))} failed",
        f"  pump: {m.get('pump_id')} (params hash {str(m.get('params_hash', ''))[:12]})",
        f"  profile: {m.get('profile', {}).get('id')} ({m.get('profile', {}).get('duration_s')} s)",
        f"  pumpfdi {m.get('pumpfdi_version')}, indicators "
        f"{m.get('indicator_definitions', {}).get('version')}",
        f"  seeds: {d.get('seeds')}; severities: {d.get('severities')}; pairs: {d.get('pairs')}",
        f"  conditions: {len(d.get('conditions', []))}: {d.get('conditions')}",
    ]
    from pumpfdi.signatures.sweep import sources_digest

    built, now = m.get("sources_sha256"), sources_digest()
    if built is not None and built != now:
        lines.append(f"  note: made by other model/indicator sources ({built}; running code {now})")
    if len(t):
        counts = t.groupby("fault_mode").size()
        lines.append("  cases per fault mode:")
        lines.extend(f"    {mode:<45} {int(n):>4}" for mode, n in counts.items())
    for f in m.get("failures", [])[:10]:
        lines.append(f"  failed {f.get('case_key')} ({f.get('fault_mode')}): {f.get('error')}")
    return "\n".join(lines)
