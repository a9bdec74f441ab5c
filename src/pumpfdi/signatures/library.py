"""The signature library on disk: a hive-partitioned Parquet dataset plus a manifest.

Layout of a library folder ``LIB``::

    LIB/manifest.json                         what made it (see build.build_library)
    LIB/failures.jsonl                        one JSON line per failed case (appended live)
    LIB/data/fault_mode=<mode>/part-*.parquet one row per case (indicators + case columns)
    LIB/runs/fault_mode=<mode>/<key>.parquet  the Runs' time series (only with keep_runs)

While a sweep runs each finished batch is written as its own part file (atomically: a
temporary name, then a rename), so an interrupted sweep keeps every finished case; when the
sweep completes, :func:`compact` rewrites each partition as one file sorted in design order
(small in git, and the same files whether or not the build was resumed). Reading uses
``pyarrow.dataset`` with hive partitioning; rows are unique by ``case_key``.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import pandas as pd

from pumpfdi.errors import InputError

MANIFEST: Final = "manifest.json"
FAILURES: Final = "failures.jsonl"
DATA: Final = "data"
RUNS: Final = "runs"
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
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_bytes(payload)
    os.replace(tmp, path)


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
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    pq.write_table(table, tmp, compression="zstd", write_statistics=False)
    os.replace(tmp, path)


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


def read_table(lib: Path) -> pd.DataFrame:
    """All rows of a library's dataset (empty frame when there are none), unique by key."""
    folder = lib / DATA
    files = sorted(folder.glob("fault_mode=*/*.parquet")) if folder.is_dir() else []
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
        raise InputError(f"{folder}: cannot read the signature dataset ({exc})") from exc
    df["fault_mode"] = df["fault_mode"].astype(str)
    df = df.drop_duplicates("case_key", keep="last")
    out: pd.DataFrame = df.sort_values("case_key", kind="stable").reset_index(drop=True)
    return out


def done_keys(lib: Path) -> set[str]:
    """Case keys already in the dataset (the cases a resumed sweep skips)."""
    return set(read_table(lib)["case_key"])


def append_failures(lib: Path, failures: Iterable[Mapping[str, Any]]) -> None:
    """Append failure records to ``failures.jsonl``."""
    lib.mkdir(parents=True, exist_ok=True)
    with (lib / FAILURES).open("a", encoding="utf-8") as fh:
        for f in failures:
            fh.write(json.dumps(dict(f), sort_keys=True) + "\n")


def read_failures(lib: Path) -> dict[str, dict[str, Any]]:
    """Failure records by case key (the last record of a key wins)."""
    path = lib / FAILURES
    if not path.is_file():
        return {}
    out = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            rec = json.loads(line)
            out[str(rec["case_key"])] = rec
    return out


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
    old = sorted((lib / DATA).glob("fault_mode=*/*.parquet"))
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
        Library folder; ``None`` opens ``signatures/<name>`` (via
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
    if lib is None:
        from pumpfdi.resources import signatures_dir

        lib = Path(str(signatures_dir())) / name
    path = Path(lib)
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
    lines = [
        f"library {library.path}",
        f"  status: {m.get('status', '?')}; {len(t)} of {m.get('n_cases', '?')} cases done, "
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
