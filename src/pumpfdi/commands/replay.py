"""``pumpfdi replay``: logs + channel map -> a Run (Parquet/CSV), or ``--inspect`` a log."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from pumpfdi.errors import ConfigError


def add_parser(sub: Any) -> None:
    """Register ``replay``."""
    p = sub.add_parser(
        "replay",
        help="replay logs (CAN+DBC, MDF, MCAP, CSV/Parquet) into a Run through a channel map",
        description=(
            "Read LOG files through a channel map into one Run (canonical channels, SI units) "
            "and write it with --out; or list what a log holds with --inspect. The map format "
            "(keys, units, gauge pressures, clocks, examples) is docs/channel-maps.md."
        ),
        epilog=(
            "Without --map, pumpfdi's own logs replay with a shipped map: MCAP written by "
            "'pumpfdi convert' (pumpfdi-mcap-run) and CAN logs of the shipped EHA DBC "
            "(eha-can-example)."
        ),
    )
    p.add_argument("logs", nargs="+", metavar="LOG", help="log or table file(s)")
    p.add_argument(
        "--inspect", action="store_true", help="list ids/messages/signals/topics/columns"
    )
    p.add_argument(
        "--map",
        dest="map",
        help="channel map TOML (docs/channel-maps.md), or a shipped map id: eha-can-example, "
        "pumpfdi-mcap-run (default: chosen for pumpfdi's own logs)",
    )
    p.add_argument("--dbc", help="CAN database (DBC/KCD/SYM/ARXML); default the map's meta.dbc")
    p.add_argument(
        "--rate-hz",
        type=float,
        default=None,
        help="output sample rate [Hz]; default: chosen from the log's first 10 s (the channels' "
        "own time stamps if they share them, else the fastest channel's median rate)",
    )
    p.add_argument(
        "--offset-s",
        type=float,
        nargs="+",
        default=None,
        help="clock offset per LOG (or one for all) added to its time stamps [s]",
    )
    p.add_argument(
        "--align",
        choices=("absolute", "start"),
        default="absolute",
        help="use the files' clocks as stored, or start each file at 0 (default absolute)",
    )
    p.add_argument(
        "--non-monotonic",
        choices=("sort", "reject"),
        default="sort",
        help="backward time steps: sort them (reported) or fail (default sort)",
    )
    p.add_argument(
        "--out",
        help="output Run: .parquet (streamed in bounded memory) or .csv (built in memory)",
    )
    p.add_argument(
        "--quiet", action="store_true", help="print nothing but errors (no report, no summary)"
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bars on long replays (default: on when stderr is a terminal)",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Execute ``replay``."""
    from pumpfdi.replay import inspect_log, replay

    progress = sys.stderr.isatty() if args.progress is None else bool(args.progress)
    if args.inspect:
        for log in args.logs:
            print("\n".join(inspect_log(log, args.dbc, progress)))
        return 0
    if not args.map:
        from pumpfdi.replay import default_map

        args.map = default_map(args.logs)
        if args.map is None:
            raise ConfigError(
                "--map: required (a channel map file or a shipped map id; see "
                "docs/channel-maps.md and 'pumpfdi replay --inspect LOG')"
            )
        if not args.quiet:
            print(f"no --map: using the shipped map {args.map} (pumpfdi's own log format)")
    if not args.out:
        raise ConfigError("--out: required (the Run to write, .parquet or .csv)")
    if str(args.out).lower().endswith(".parquet"):
        return _stream(args, progress)
    result, report = replay(
        args.logs,
        args.map,
        dbc=args.dbc,
        rate_hz=args.rate_hz,
        offsets_s=args.offset_s,
        align=args.align,
        non_monotonic=args.non_monotonic,
        progress=progress,
    )
    path = result.save(args.out)
    if not args.quiet:
        print("\n".join(report.lines()))
        print(
            f"wrote {path}: {len(result.data)} samples x {len(result.channels)} channels, "
            f"{result.duration_s:.6g} s"
        )
    return 0


def _stream(args: argparse.Namespace, progress: bool) -> int:
    """``--out x.parquet``: streamed replay (bounded memory, row groups as it goes)."""
    import pyarrow.parquet as pq

    from pumpfdi.replay import replay_to_parquet

    report = replay_to_parquet(
        args.logs,
        args.map,
        args.out,
        dbc=args.dbc,
        rate_hz=args.rate_hz,
        offsets_s=args.offset_s,
        align=args.align,
        non_monotonic=args.non_monotonic,
        progress=progress,
    )
    if args.quiet:
        return 0
    print("\n".join(report.lines()))
    info = pq.ParquetFile(args.out).metadata
    rows = info.num_rows
    duration = (rows - 1) / report.rate_hz if report.rate_hz and rows > 1 else 0.0
    print(f"wrote {args.out}: {rows} samples x {info.num_columns - 1} channels, {duration:.6g} s")
    return 0
