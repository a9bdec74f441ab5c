"""CSV and Parquet tables with a time column, read in chunks into mapped series.

Libraries: pandas ``read_csv(chunksize=...)`` for CSV (``#`` lines are comments, so a Run's own
CSV export reads back) and pyarrow ``ParquetFile.iter_batches`` for Parquet, reading only the
time column and the mapped columns. The time column is the map's ``meta.time_column`` or the
first of :data:`~pumpfdi.replay.maps.TIME_COLUMNS` present, in ``meta.time_unit`` (numbers) or
date-times (ISO text or Parquet timestamps, converted to Unix seconds). Text that is not a
number reads as NaN and is counted in the report.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt
import pandas as pd

from pumpfdi.errors import ConfigError, InputError, where
from pumpfdi.replay.inputs import check_file, collect_warnings, one_line, suffix
from pumpfdi.replay.maps import TIME_COLUMNS, ChannelMap
from pumpfdi.replay.report import Damage, FileReport
from pumpfdi.replay.series import Buffer
from pumpfdi.units import to_si

_ROWS: Final = 262_144


def _columns(p: Path) -> list[str]:
    if suffix(p) == ".csv":
        try:
            head = pd.read_csv(p, nrows=0, comment="#")
        except Exception as exc:  # pandas raises several parser errors
            raise InputError(f"{where(p)}: not a readable CSV table ({one_line(exc)})") from exc
        return [str(c) for c in head.columns]
    import pyarrow.parquet as pq

    try:
        return [str(c) for c in pq.ParquetFile(p).schema_arrow.names]
    except Exception as exc:
        raise InputError(f"{where(p)}: not a readable Parquet file ({one_line(exc)})") from exc


def _chunks(p: Path, cols: list[str]) -> Iterator[pd.DataFrame]:
    if suffix(p) == ".csv":
        try:
            yield from pd.read_csv(p, usecols=cols, chunksize=_ROWS, comment="#", low_memory=True)
        except Exception as exc:
            raise InputError(f"{where(p)}: not a readable CSV table ({one_line(exc)})") from exc
        return
    import pyarrow.parquet as pq

    try:
        for batch in pq.ParquetFile(p).iter_batches(batch_size=_ROWS, columns=cols):
            yield batch.to_pandas(ignore_metadata=True)
    except Exception as exc:
        raise InputError(f"{where(p)}: not a readable Parquet file ({one_line(exc)})") from exc


def time_column(columns: list[str], channel_map: ChannelMap | None, p: Path) -> str:
    """The time column of a table (map ``meta.time_column`` or a known name).

    Parameters
    ----------
    columns : list of str
        The table's columns.
    channel_map : ChannelMap or None
        The map.
    p : Path
        The table (for messages).

    Returns
    -------
    str
        The column name.
    """
    want = channel_map.meta.time_column if channel_map is not None else None
    if want is not None:
        if want not in columns:
            raise ConfigError(
                f"{channel_map.path if channel_map else ''}: meta.time_column {want!r} is not a "
                f"column of {p} (has: {', '.join(columns[:20])})"
            )
        return want
    for c in TIME_COLUMNS:
        if c in columns:
            return c
    raise InputError(
        f"{where(p)}: no time column (tried {', '.join(TIME_COLUMNS)}; set meta.time_column "
        "in the map)"
    )


def _time_s(col: pd.Series, unit: str, p: Path, name: str) -> npt.NDArray[np.float64]:
    if pd.api.types.is_datetime64_any_dtype(col):
        ts = pd.to_datetime(col, utc=True)
        return (ts.astype("int64").to_numpy() / 1e9).astype(np.float64)
    if pd.api.types.is_numeric_dtype(col):
        return np.asarray(to_si(col.to_numpy(dtype=np.float64), unit), dtype=np.float64)
    try:
        ts = pd.to_datetime(col, utc=True, format="ISO8601")
    except (ValueError, TypeError) as exc:
        raise InputError(
            f"{where(p)}: time column {name!r} is neither numbers nor date-times ({one_line(exc)})"
        ) from exc
    return (ts.astype("int64").to_numpy() / 1e9).astype(np.float64)


@dataclass
class TableRead:
    """Buffers per map entry and the file report."""

    buffers: dict[int, Buffer]
    report: FileReport


def read_table(
    path: str | PathLike[str], channel_map: ChannelMap, offset_s: float = 0.0
) -> TableRead:
    """Read the ``source = "table"`` entries of a map from a CSV or Parquet table (in memory).

    Parameters
    ----------
    path : str or path
        ``.csv`` or ``.parquet`` table.
    channel_map : ChannelMap
        The map.
    offset_s : float
        Added to the time column. [s]

    Returns
    -------
    TableRead
        One buffer per table entry (source values, source clock + offset) and the report.
    """
    report = FileReport(str(path), "table")
    buffers: dict[int, Buffer] = {}
    for _, batch in iter_table(path, channel_map, report):
        for i, (t, v) in batch.items():
            buffers.setdefault(i, Buffer()).extend(t + offset_s, v)
    return TableRead(buffers, report)


def _parquet_chunks(p: Path, cols: list[str], report: FileReport) -> Iterator[pd.DataFrame]:
    """Row groups of a Parquet file; a damaged row group is skipped and recorded."""
    import pyarrow.parquet as pq

    try:
        pf = pq.ParquetFile(p)
    except Exception as exc:
        raise InputError(f"{where(p)}: not a readable Parquet file ({one_line(exc)})") from exc
    meta = pf.metadata
    for g in range(pf.num_row_groups):
        try:
            for batch in pf.iter_batches(batch_size=_ROWS, columns=cols, row_groups=[g]):
                yield batch.to_pandas(ignore_metadata=True)
        except Exception as exc:  # pyarrow raises several types for damaged pages
            rg = meta.row_group(g)
            col = rg.column(0)
            offset = col.dictionary_page_offset or col.data_page_offset
            report.damage.append(
                Damage(
                    f"Parquet row group {g} unreadable ({one_line(exc)})",
                    int(offset),
                    int(rg.total_byte_size),
                    None,
                    int(rg.num_rows),
                    report.t_last_s,
                )
            )


def iter_table(
    path: str | PathLike[str], channel_map: ChannelMap, report: FileReport
) -> Iterator[tuple[float, dict[int, tuple[Any, Any]]]]:
    """Stream the ``source = "table"`` entries of a map from a CSV or Parquet table.

    Reads only the time column and the mapped columns, :data:`_ROWS` rows at a time (CSV
    chunks, Parquet record batches), so memory does not grow with the table. Damaged parts are
    skipped and recorded in ``report.damage``: CSV lines with the wrong number of fields (line
    number), Parquet row groups that fail to decode (byte offset, rows lost); text in a number
    column reads as NaN (counted).

    Parameters
    ----------
    path : str or path
        ``.csv`` or ``.parquet`` table.
    channel_map : ChannelMap
        The map.
    report : FileReport
        Filled as the table is read.

    Yields
    ------
    tuple
        The last time read and, per entry, ``(time, value)`` arrays (source values). [s]

    Raises
    ------
    ConfigError
        If a required column is missing (naming the map entry and the table).
    """
    p = check_file(path, "table")
    columns = _columns(p)
    tcol = time_column(columns, channel_map, p)
    entries = channel_map.by_source("table")
    want: dict[int, str] = {}
    for i, e in entries:
        if e.signal not in columns:
            if e.required:
                import difflib

                close = difflib.get_close_matches(e.signal, columns, n=3, cutoff=0.5)
                hint = f"did you mean {', '.join(close)}? " if close else ""
                raise ConfigError(
                    f"{channel_map.label(i)}: column {e.signal!r} is not in {p} ({hint}"
                    f"has: {', '.join(columns[:20])}{', ...' if len(columns) > 20 else ''})"
                )
            continue
        want[i] = e.signal
    wanted = sorted(set(want.values()))
    mapped = set(wanted) | {tcol}
    report.unmapped_signals = [c for c in columns if c not in mapped]
    nonnum: dict[str, int] = {}
    warned: list[str] = []
    chunks = (
        _csv_chunks(p, [tcol, *wanted], report)
        if suffix(p) == ".csv"
        else _parquet_chunks(p, [tcol, *wanted], report)
    )
    while True:
        with collect_warnings(warned):
            chunk = next(chunks, None)
        if chunk is None:
            break
        t = _time_s(chunk[tcol], channel_map.meta.time_unit, p, tcol)
        if t.size:
            if report.t_first_s is None:
                report.t_first_s = float(t[0])
            report.t_last_s = float(t[-1])
            for d in report.damage:
                if d.t_after_s is None and d.frames_lost is not None:
                    d.t_after_s = float(t[0])
        report.records += len(chunk)
        values: dict[str, Any] = {}
        for c in wanted:
            col = chunk[c]
            if not pd.api.types.is_numeric_dtype(col):
                num = pd.to_numeric(col, errors="coerce")
                lost = int((num.isna() & col.notna()).sum())
                if lost:
                    nonnum[c] = nonnum.get(c, 0) + lost
                col = num
            values[c] = col.to_numpy(dtype=np.float64, na_value=np.nan)
        bad_t = ~np.isfinite(t)
        if bad_t.any():  # an unreadable time cell: the row has no instant
            report.damage.append(
                Damage(
                    f"{int(bad_t.sum())} row(s) without a readable time",
                    None,
                    None,
                    None,
                    int(bad_t.sum()),
                    report.t_first_s,
                )
            )
            t = t[~bad_t]
            values = {c: v[~bad_t] for c, v in values.items()}
        yield (report.t_last_s or -np.inf), {i: (t, values[c]) for i, c in want.items()}
    report.notes.extend(warned)
    report.notes.extend(
        f"column {c!r}: {k} non-numeric value(s) read as NaN" for c, k in nonnum.items()
    )


_BAD_LINE = re.compile(r"Skipping line (\d+): (.*)")


def _csv_chunks(p: Path, cols: list[str], report: FileReport) -> Iterator[pd.DataFrame]:
    """CSV chunks (pandas C parser); lines with the wrong number of fields are skipped and
    recorded with their line numbers (pandas' ``on_bad_lines="warn"`` messages)."""
    import warnings

    try:
        # all columns are parsed (usecols would let a line with extra fields through)
        reader = pd.read_csv(
            p, chunksize=_ROWS, comment="#", on_bad_lines="warn", encoding_errors="replace",
            low_memory=True,
        )  # fmt: skip
        while True:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                chunk = next(reader, None)
            for w in caught:
                for m in _BAD_LINE.finditer(str(w.message)):
                    report.damage.append(
                        Damage(
                            f"CSV line skipped: {m.group(2).strip()}",
                            None,
                            None,
                            int(m.group(1)),
                            1,
                            report.t_last_s,
                        )
                    )
            if chunk is None:
                return
            yield chunk[cols]
    except Exception as exc:  # pandas raises several parser errors
        raise InputError(f"{where(p)}: not a readable CSV table ({one_line(exc)})") from exc


def inspect_table(path: str | PathLike[str]) -> list[str]:
    """Columns of a table with counts, NaN counts, ranges and the time span.

    Parameters
    ----------
    path : str or path
        ``.csv`` or ``.parquet`` table.

    Returns
    -------
    list of str
        Text lines for ``pumpfdi replay --inspect``.
    """
    p = check_file(path, "table")
    columns = _columns(p)
    try:
        tcol: str | None = time_column(columns, None, p)
    except InputError:
        tcol = None
    stats: dict[str, list[float]] = {c: [0, 0, np.inf, -np.inf] for c in columns}
    span = [np.inf, -np.inf]
    rows = 0
    for chunk in _chunks(p, columns):
        rows += len(chunk)
        for c in columns:
            num = pd.to_numeric(chunk[c], errors="coerce") if c != tcol else None
            if c == tcol:
                t = _time_s(chunk[c], "s", p, c)
                if t.size:
                    span = [min(span[0], float(np.nanmin(t))), max(span[1], float(np.nanmax(t)))]
                continue
            assert num is not None
            arr = num.to_numpy(dtype=np.float64, na_value=np.nan)
            st = stats[c]
            st[0] += int(np.isfinite(arr).sum())
            st[1] += int((~np.isfinite(arr)).sum())
            if np.isfinite(arr).any():
                st[2] = min(st[2], float(np.nanmin(arr[np.isfinite(arr)])))
                st[3] = max(st[3], float(np.nanmax(arr[np.isfinite(arr)])))
    head = f"{p}: table, {rows} rows, time column {tcol!r}"
    if tcol is not None and np.isfinite(span[0]):
        head += f", {span[0]:.6f}..{span[1]:.6f} (in the column's unit; s assumed)"
    out = [head]
    for c in columns:
        if c == tcol:
            continue
        n, bad, lo, hi = stats[c]
        rng = f"{lo:.6g} .. {hi:.6g}" if n else "no numbers"
        out.append(f"  {c:24s} x{int(n)}  {rng}{f'  ({int(bad)} NaN/empty/text)' if bad else ''}")
    return out
