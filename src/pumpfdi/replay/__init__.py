"""Log replay: MCAP, CAN (+DBC), ASAM MDF and tables into Runs, and Runs back into logs.

Public API:

- :func:`read_log` (``pumpfdi.read_log``): one or more logs + a channel map -> a
  :class:`~pumpfdi.run.Run` (canonical channels, SI), with the report in ``run.meta["replay"]``;
  :func:`replay` returns the :class:`~pumpfdi.replay.report.ReplayReport` object as well;
- :func:`replay_to_parquet`: the same replay written straight to a Parquet Run file in bounded
  memory (``pumpfdi replay ... --out run.parquet``); both run the one windowed replay loop of
  :mod:`pumpfdi.replay.stream` (``read_log`` collects its windows in memory);
- :func:`inspect_log`: ids / messages / signals / topics / columns with counts and time spans;
- :func:`write_log`: a Run as ``.blf`` / ``.asc`` (through the shipped EHA DBC and map) or
  ``.mcap`` (JSON + JSON Schema);
- channel maps: :func:`~pumpfdi.replay.maps.load_map`, shipped data
  :func:`~pumpfdi.replay.maps.shipped_maps`, :func:`~pumpfdi.replay.maps.shipped_dbc`.

Which reader reads a file follows its suffix (:mod:`pumpfdi.replay.inputs`) and the map: a
``.csv`` is a python-can CAN log when its header says so, else a table; an ``.mf4`` is decoded
as a CAN bus log for ``source = "can"`` entries and as signal channels for ``source = "mdf"``.

Clocks: each file's time stamps are used as stored (``align="absolute"``: Unix time for BLF,
candump, MDF, MCAP; ASC and TRC count from the file's start) or shifted so each file starts at 0
(``align="start"``); ``offsets_s`` are then added per file. The merged clock and resampling are
described in :mod:`pumpfdi.replay.merge`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from os import PathLike
from pathlib import Path
from typing import Any, Literal

from pumpfdi.atomic import atomic_output
from pumpfdi.errors import ConfigError, InputError, OutputError, PumpfdiError, where
from pumpfdi.replay.formats import (
    LogFormat,
    ReadContext,
    all_formats,
    inspect_format,
    readers_for,
    writer_for,
)
from pumpfdi.replay.inputs import DB_SUFFIXES, check_file, quiet_library
from pumpfdi.replay.maps import ChannelMap, load_map, shipped_dbc, shipped_maps
from pumpfdi.replay.merge import LateSample, NonMonotonic
from pumpfdi.replay.report import FileReport, ReplayReport
from pumpfdi.replay.stream import (
    WINDOW_S,
    ParquetSink,
    RunCollector,
    Source,
    Stream,
    StreamSettings,
    run_meta,
)
from pumpfdi.run import Run

__all__ = [
    "ChannelMap",
    "ReplayReport",
    "default_map",
    "inspect_log",
    "load_map",
    "read_log",
    "replay",
    "replay_to_parquet",
    "shipped_dbc",
    "shipped_maps",
    "write_log",
]

Align = Literal["absolute", "start"]
PathArg = str | PathLike[str]


def _plan(
    paths: PathArg | Sequence[PathArg],
    channel_map: ChannelMap | PathArg,
    dbc: PathArg | None,
    rate_hz: float | None,
    offsets_s: Sequence[float] | None,
    align: Align,
    non_monotonic: NonMonotonic,
) -> _Plan:
    files = [Path(paths)] if isinstance(paths, (str, PathLike)) else [Path(x) for x in paths]
    if not files:
        raise InputError("replay: no log file given")
    cmap = channel_map if isinstance(channel_map, ChannelMap) else load_map(channel_map)
    if offsets_s is None:
        offsets = [0.0] * len(files)
    else:
        offsets = [float(x) for x in offsets_s]
        if len(offsets) == 1 and len(files) > 1:
            offsets = offsets * len(files)
        if len(offsets) != len(files):
            raise ConfigError(
                f"--offset-s: {len(offsets)} offset(s) for {len(files)} file(s) (give one per file)"
            )
    if rate_hz is not None and not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ConfigError(f"--rate-hz: must be a positive number, got {rate_hz}")
    if align not in ("absolute", "start"):
        raise ConfigError(f"--align: {align!r} is not 'absolute' or 'start'")
    if non_monotonic not in ("sort", "reject"):
        raise ConfigError(f"--non-monotonic: {non_monotonic!r} is not 'sort' or 'reject'")
    plan = []
    for p in files:
        check_file(p)
        plan.append((p, readers_for(p, cmap.sources, str(cmap.path))))
    database = None
    if any(f.needs_database for _, fmts in plan for f in fmts):
        from pumpfdi.replay.can_io import load_database

        db_path = dbc or cmap.dbc_path()
        if db_path is None:
            raise ConfigError(
                f"{cmap.path}: CAN entries need a database: pass --dbc or set meta.dbc in the map"
            )
        database = load_database(db_path)
        cmap = cmap.with_database_units(database)
    elif any(e.unit is None for e in cmap.entries):
        raise ConfigError(f"{cmap.path}: entries without unit need the CAN database's units")
    meta: dict[str, Any] = {"files": [str(p) for p in files], "offsets_s": offsets, "align": align}
    if database is not None:
        meta["dbc"] = str(database.path)
    return _Plan(cmap, plan, offsets, align, database, rate_hz, non_monotonic, meta)


@dataclass
class _Plan:
    """What to read with what (checked before any file is decoded)."""

    cmap: ChannelMap
    files: list[tuple[Path, list[LogFormat]]]
    offsets: list[float]
    align: Align
    database: Any
    rate_hz: float | None
    non_monotonic: NonMonotonic
    meta: dict[str, Any]

    def sources(self, progress: bool) -> list[Source]:
        out: list[Source] = []
        ctx = ReadContext(self.cmap, self.database, progress)
        for (p, fmts), offset in zip(self.files, self.offsets, strict=True):
            for fmt in fmts:
                frep = FileReport(str(p), fmt.name)
                batches = fmt.batches(p, ctx, frep)
                capture = fmt.capture_warnings
                out.append(Source(len(out), p.name, frep, batches, offset, self.align, capture))
        return out

    def candidates(self) -> list[int]:
        kinds = {f.name for _, fs in self.files for f in fs}
        return [i for i, e in enumerate(self.cmap.entries) if e.source in kinds]


def _stream(plan: _Plan, sink: Any, progress: bool, settings: StreamSettings) -> ReplayReport:
    """Run the stream into ``sink``; in memory again (with a note) when it cannot stream."""
    fallback = ""
    while True:
        sources = plan.sources(progress)
        stream = Stream(
            sources, plan.cmap, plan.candidates(), plan.rate_hz, plan.non_monotonic, settings
        )
        try:
            used = stream.run(sink)
        except LateSample as exc:
            sink.abort()
            _close(sources)
            if math.isinf(settings.window_s):  # cannot happen: nothing is committed early
                raise
            settings = replace(settings, window_s=math.inf)
            fallback = f"replayed in memory, not streamed: {exc}"
            continue
        except BaseException:
            sink.abort()
            _close(sources)
            raise
        break
    report = ReplayReport()
    report.files = [s.report for s in sources]
    try:
        stream.finish(report, used, sources)
        if fallback:
            report.notes.append(fallback)
        report.notes.extend(plan.cmap.notes)
        _check_missing(plan, used, report)
    except BaseException:
        sink.abort()
        raise
    cands = plan.candidates()
    sink.keep = [cands.index(i) for i in used]
    return report


def _close(sources: list[Source]) -> None:
    for s in sources:
        close = getattr(s.batches, "close", None)
        if close is not None:
            close()


def _settings(window_s: float) -> StreamSettings:
    if not window_s > 0:
        raise ConfigError(f"window_s: must be positive, got {window_s}")
    return StreamSettings(window_s=float(window_s))


def replay(
    paths: PathArg | Sequence[PathArg],
    channel_map: ChannelMap | PathArg,
    *,
    dbc: PathArg | None = None,
    rate_hz: float | None = None,
    offsets_s: Sequence[float] | None = None,
    align: Align = "absolute",
    non_monotonic: NonMonotonic = "sort",
    progress: bool = False,
    window_s: float = WINDOW_S,
) -> tuple[Run, ReplayReport]:
    """Like :func:`read_log`, also returning the report object.

    Parameters
    ----------
    paths, channel_map, dbc, rate_hz, offsets_s, align, non_monotonic, progress, window_s
        As for :func:`read_log`.

    Returns
    -------
    tuple
        The Run and its :class:`~pumpfdi.replay.report.ReplayReport`.
    """
    plan = _plan(paths, channel_map, dbc, rate_hz, offsets_s, align, non_monotonic)
    sink = RunCollector()
    report = _stream(plan, sink, progress, _settings(window_s))
    return sink.run(run_meta(plan.cmap, report, plan.meta)), report


def replay_to_parquet(
    paths: PathArg | Sequence[PathArg],
    channel_map: ChannelMap | PathArg,
    out: PathArg,
    *,
    dbc: PathArg | None = None,
    rate_hz: float | None = None,
    offsets_s: Sequence[float] | None = None,
    align: Align = "absolute",
    non_monotonic: NonMonotonic = "sort",
    progress: bool = False,
    window_s: float = WINDOW_S,
) -> ReplayReport:
    """Replay logs straight into a Parquet Run file, in bounded memory.

    The same replay as :func:`read_log` (same channels, values and report), written row group
    by row group while the logs are read (:mod:`pumpfdi.replay.stream`), so memory does not
    grow with the file size; :meth:`pumpfdi.Run.read_parquet` loads the result. A log too far
    out of time order (or too sparse) to stream is replayed in memory instead, with a note in
    the report. CSV/Parquet tables and MDF files are read whole (their readers do not stream).

    Parameters
    ----------
    paths, channel_map, dbc, rate_hz, offsets_s, align, non_monotonic, progress, window_s
        As for :func:`read_log`.
    out : path
        The ``.parquet`` file to write (replaced when complete; never left half-written).

    Returns
    -------
    ReplayReport
        The report (also stored in the file's metadata, ``meta["replay"]``).

    Raises
    ------
    PumpfdiError
        One line naming the file / map entry / option and the reason.

    Examples
    --------
    >>> import tempfile, pathlib, pandas as pd
    >>> from pumpfdi.run import Run
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = pd.DataFrame({"time": [0.0, 0.1, 0.2], "pa": [50.0, 51.0, 52.0]}).to_csv(d / "t.csv")
    >>> _ = (d / "m.toml").write_text('''[meta]
    ... id = "t"
    ... schema_version = 1
    ... [[channel]]
    ... channel = "p_a_pa"
    ... source = "table"
    ... signal = "pa"
    ... unit = "bar"
    ... ''')
    >>> rep = replay_to_parquet(d / "t.csv", d / "m.toml", d / "run.parquet", rate_hz=20.0)
    >>> Run.read_parquet(d / "run.parquet")["p_a_pa"].tolist()[:3]
    [5000000.0, 5050000.0, 5100000.0]
    """
    target = Path(out)
    if target.suffix.lower() != ".parquet":
        raise ConfigError(f"{where(target)}: the streamed replay writes .parquet files")
    if target.is_dir():
        raise PumpfdiError(f"{where(target)}: is a directory")
    if not target.parent.is_dir():
        raise OutputError(f"{where(target)}: cannot write (no folder {target.parent})")
    plan = _plan(paths, channel_map, dbc, rate_hz, offsets_s, align, non_monotonic)
    with atomic_output(target) as tmp:
        sink = ParquetSink(tmp)
        try:
            report = _stream(plan, sink, progress, _settings(window_s))
            sink.close(run_meta(plan.cmap, report, plan.meta))
        except BaseException:
            sink.abort()
            raise
    return report


def _check_missing(plan: _Plan, used: list[int], report: ReplayReport) -> None:
    cmap, database = plan.cmap, plan.database
    got = set(used)
    for i, e in enumerate(cmap.entries):
        if i in got:
            continue
        files = [p.name for p, fmts in plan.files if e.source in {f.name for f in fmts}]
        if not files:
            why = f"no {e.source} file among the inputs"
        elif e.source == "can":
            why = _can_missing(e, database, files, report)
        else:
            why = f"no samples in {', '.join(files)}"
        if e.required:
            raise InputError(f"{cmap.label(i)}: {why}")
        report.missing.append(f"{cmap.label(i)}: {why}")


def _can_missing(e: Any, database: Any, files: list[str], report: ReplayReport) -> str:
    """Why a CAN entry got no sample, naming what the logs hold instead."""
    from pumpfdi.replay.can_io import CanDatabase, id_text

    assert isinstance(database, CanDatabase)
    try:
        m = database.db.get_message_by_name(e.message)
        m.get_signal_by_name(e.signal)
    except KeyError:
        return f"{e.message}.{e.signal} is not in {database.path.name}"
    key = id_text(m.frame_id | ((1 << 31) if m.is_extended_frame else 0))
    seen: dict[str, int] = {}
    errors = []
    for f in report.files:
        if f.kind != "can":
            continue
        for k, c in f.ids_seen.items():
            seen[k] = seen.get(k, 0) + c
        errors += [f"{k} x{c}" for k, c in f.decode_errors.items() if k.startswith(key + " ")]
    where_ = ", ".join(files)
    if errors:
        return f"no decodable frame of {m.name} in {where_}: decode errors {'; '.join(errors)}"
    if e.frame_id is not None:
        want = e.frame_id
        if not seen.get(id_text(want | ((1 << 31) if m.is_extended_frame else 0))):
            near = sorted(seen, key=lambda k: abs(int(k[2:].rstrip("x"), 16) - want))[:5]
            return (
                f"no frame of {m.name} with frame_id 0x{want:X} in {where_} (nearest ids "
                f"present: {', '.join(near) or 'none'})"
            )
    if seen.get(key):
        return (
            f"{seen[key]} frame(s) of {m.name} ({key}) in {where_}, none carrying {e.signal} "
            "(multiplexed away, or on another bus)"
        )
    top = sorted(seen.items(), key=lambda kv: -kv[1])[:8]
    held = ", ".join(f"{k} x{c}" for k, c in top) or "no frames"
    return f"no frame of {m.name} ({key}) in {where_}; the log holds {held}"


def read_log(
    paths: PathArg | Sequence[PathArg],
    channel_map: ChannelMap | PathArg,
    *,
    dbc: PathArg | None = None,
    rate_hz: float | None = None,
    offsets_s: Sequence[float] | None = None,
    align: Align = "absolute",
    non_monotonic: NonMonotonic = "sort",
    progress: bool = False,
    window_s: float = WINDOW_S,
) -> Run:
    """Replay one or more logs into a Run through a channel map.

    Parameters
    ----------
    paths : path or sequence of paths
        CAN logs (``.asc .asc.gz .blf .log .trc .csv .mf4``), MDF files, MCAP files, CSV/Parquet
        tables; several files are merged on one clock (several CAN logs of one recording
        are joined per signal).
    channel_map : ChannelMap or path or str
        The map (object, TOML file or shipped id such as ``"eha-can-example"``).
    dbc : path or None
        CAN database (DBC, KCD, SYM, ARXML); default the map's ``meta.dbc``.
    rate_hz : float or None
        Output sample rate; ``None``: the sources' own time stamps when all channels share
        them, else the fastest channel's median rate. [Hz]
    offsets_s : sequence of float or None
        Per-file clock offsets added to the time stamps (one per file, or one for all). [s]
    align : {"absolute", "start"}
        Use each file's clock as stored, or shift each file to start at 0 first.
    non_monotonic : {"sort", "reject"}
        Backward time steps are sorted (and counted) or rejected with an error.
    progress : bool
        Show progress bars (tqdm) on large files.
    window_s : float
        Log time decoded per step (:mod:`pumpfdi.replay.stream`); the result does not depend
        on it; ``math.inf`` reads the whole log before merging. [s]

    Returns
    -------
    Run
        Canonical channels in SI; ``meta["replay"]`` holds the report, ``meta["start_time_s"]``
        the first output instant on the source clock.

    Raises
    ------
    PumpfdiError
        One line naming the file / map entry and the reason.

    Examples
    --------
    >>> import tempfile, pathlib, pandas as pd
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = pd.DataFrame({"time": [0.0, 0.1, 0.2], "pa": [50.0, 51.0, 52.0]}).to_csv(d / "t.csv")
    >>> _ = (d / "m.toml").write_text('''[meta]
    ... id = "t"
    ... schema_version = 1
    ... [[channel]]
    ... channel = "p_a_pa"
    ... source = "table"
    ... signal = "pa"
    ... unit = "bar"
    ... ''')
    >>> read_log(d / "t.csv", d / "m.toml")["p_a_pa"].tolist()
    [5000000.0, 5100000.0, 5200000.0]
    """
    run, _ = replay(
        paths,
        channel_map,
        dbc=dbc,
        rate_hz=rate_hz,
        offsets_s=offsets_s,
        align=align,
        non_monotonic=non_monotonic,
        progress=progress,
        window_s=window_s,
    )
    return run


def inspect_log(path: PathArg, dbc: PathArg | None = None, progress: bool = False) -> list[str]:
    """Describe a log so a user can write a channel map.

    Parameters
    ----------
    path : path
        Any supported log or table, or a CAN database (lists its messages and signals).
    dbc : path or None
        CAN database: names the ids and lists decoded signals with count and range.
    progress : bool
        Show a progress bar on large files.

    Returns
    -------
    list of str
        Text lines (ids / messages / signals / topics / columns, counts, time spans).
    """
    p = check_file(path)
    if p.suffix.lower() in DB_SUFFIXES:
        from pumpfdi.replay.can_inspect import database_lines
        from pumpfdi.replay.can_io import load_database

        return database_lines(load_database(p))
    database = None
    if dbc is not None:
        from pumpfdi.replay.can_io import load_database

        database = load_database(dbc)
    with quiet_library():
        return inspect_format(p).inspect(p, database, progress)


def default_map(paths: PathArg | Sequence[PathArg]) -> str | None:
    """The shipped map that replays these logs without ``--map`` (``None``: there is none).

    pumpfdi's own MCAP files (``pumpfdi convert``, Header profile ``pumpfdi``) take
    ``pumpfdi-mcap-run``; CAN logs whose ids all belong to the shipped EHA DBC take
    ``eha-can-example``. All files must agree.

    Parameters
    ----------
    paths : path or sequence of paths
        The logs.

    Returns
    -------
    str or None
        A shipped map id.
    """
    files = [Path(paths)] if isinstance(paths, (str, PathLike)) else [Path(x) for x in paths]
    found = set()
    for p in files:
        check_file(p)
        ids = {f.default_map(p) for f in all_formats() if f.claims(p)}
        ids.discard(None)
        if len(ids) != 1:
            return None
        found |= ids
    return found.pop() if len(found) == 1 else None


def write_log(
    run: Run,
    path: PathArg,
    *,
    dbc: PathArg | None = None,
    channel_map: ChannelMap | PathArg | None = None,
) -> list[str]:
    """Export a Run as a log: ``.blf`` / ``.asc`` (CAN via DBC + map) or ``.mcap``.

    Parameters
    ----------
    run : Run
        The run.
    path : path
        Output file; the suffix chooses the format.
    dbc : path or None
        CAN database (default: the map's ``meta.dbc``, else the shipped EHA DBC).
    channel_map : ChannelMap or path or None
        CAN map (default ``"eha-can-example"``).

    Returns
    -------
    list of str
        What was written and left out.
    """
    out = Path(path)
    if out.is_dir():
        raise PumpfdiError(f"{where(out)}: is a directory")
    fmt = writer_for(out)
    with atomic_output(out) as tmp:
        lines = fmt.write(run, tmp, dbc=dbc, channel_map=channel_map)
    return [line.replace(str(tmp), str(out)) for line in lines]
