"""``pumpfdi diagnose``: is the pump of a Run or log healthy, which fault, how severe, how sure.

One input prints a one-screen summary (``--json``: the stable JSON document; ``--report DIR``:
an HTML report with plots). Several inputs with ``--jsonl OUT`` are diagnosed in parallel on
the local pool or a Dask cluster (:func:`pumpfdi.parallel.run_tasks`, as the signature
sweeps), one JSON line each; a failing input is recorded as ``{"input", "error"}`` and skipped.

Inputs: a Run (``.parquet`` written by pumpfdi), or any log ``pumpfdi replay`` reads, through
``--map`` (default ``pumpfdi-mcap-run`` for ``.mcap``, ``eha-can-example`` for CAN logs).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from pumpfdi.errors import ConfigError, InputError, PumpfdiError, one_line

_CAN_SUFFIXES = (".asc", ".gz", ".blf", ".log", ".trc", ".mf4", ".csv")


def add_parser(sub: Any) -> None:
    """Register ``diagnose``."""
    p = sub.add_parser(
        "diagnose",
        help="diagnose a Run or log: healthy, faulty (which fault, how severe) or unknown",
        description="Residuals at the run's own operating condition against the pump's "
        "diagnosis library, then detection (set false-alarm rate), isolation with calibrated "
        "probabilities (single faults and pairs), severity with an interval, novelty.",
    )
    p.add_argument("inputs", nargs="+", metavar="RUN_OR_LOG", help="Run .parquet or log file(s)")
    p.add_argument("--map", dest="map", help="channel map of a log (TOML or shipped id)")
    p.add_argument("--dbc", help="CAN database of a CAN log (default: the map's meta.dbc)")
    p.add_argument("--library", help="diagnosis library folder (default: the pump's shipped one)")
    p.add_argument("--pump", help="pump (parameter-set id or .toml) when the run does not say")
    p.add_argument("--json", action="store_true", help="print the diagnosis as one JSON document")
    p.add_argument("--report", type=Path, metavar="DIR", help="write an HTML report with plots")
    p.add_argument("--jsonl", type=Path, metavar="OUT", help="many inputs: one JSON line each")
    p.add_argument("--workers", type=int, help="local worker processes for --jsonl")
    p.add_argument("--scheduler", help="Dask scheduler address for --jsonl")
    p.add_argument(
        "--false-alarm-rate", type=float, default=0.01, help="detection false-alarm rate [-]"
    )
    p.add_argument(
        "--novelty-rate",
        type=float,
        default=0.02,
        help="rate of calling a known fault 'unknown' [-]",
    )
    p.add_argument(
        "--pair-prior",
        type=float,
        default=None,
        help="prior of a fault pair relative to a single fault in the isolation [-] "
        "(default 0.35, docs/diagnosis.md)",
    )
    p.set_defaults(handler=run)


def load_input(path: str, map_: str | None = None, dbc: str | None = None) -> Any:
    """A Run from a pumpfdi Run file or from a log through a channel map."""
    from pumpfdi.run import Run

    p = Path(path)
    if not p.exists():
        raise InputError(f"{path}: no such file")
    suffix = p.suffix.lower()
    if suffix == ".parquet" and map_ is None:
        return Run.read_parquet(p)
    from pumpfdi.replay import read_log

    if map_ is None:
        if suffix == ".mcap":
            map_ = "pumpfdi-mcap-run"
        elif suffix in _CAN_SUFFIXES:
            map_ = "eha-can-example"
        else:
            raise ConfigError(f"{path}: pass --map to read this {suffix or 'file'} as a log")
    return read_log(p, map_, dbc=dbc)


def _options(args: argparse.Namespace) -> Any:
    from pumpfdi.diagnosis.api import DiagnosisOptions

    return DiagnosisOptions(**_option_values(vars(args)))


def _option_values(values: dict[str, Any]) -> dict[str, Any]:
    """The DiagnosisOptions fields given on the command line (or in a --jsonl task)."""
    out = {"false_alarm_rate": values["false_alarm_rate"], "novelty_rate": values["novelty_rate"]}
    if values.get("pair_prior") is not None:
        out["pair_prior"] = values["pair_prior"]
    return out


def diagnose_file(task: dict[str, Any]) -> dict[str, Any]:
    """One ``--jsonl`` task: read an input, diagnose it, return the JSON line's object."""
    from pumpfdi.diagnosis.api import DiagnosisOptions, diagnose

    try:
        run = load_input(task["input"], task.get("map"), task.get("dbc"))
        result = diagnose(
            run,
            task.get("library"),
            pump=task.get("pump"),
            options=DiagnosisOptions(**_option_values(task)),
        )
        return {"input": task["input"], **result.to_dict()}
    except PumpfdiError as exc:  # a failing log is recorded and skipped
        return {"input": task["input"], "error": one_line(exc)}


def run(args: argparse.Namespace) -> int:
    """Execute ``diagnose``."""
    if len(args.inputs) > 1 and args.jsonl is None:
        raise ConfigError("several inputs: pass --jsonl OUT (one JSON line per input)")
    if args.jsonl is not None:
        return _run_many(args)
    from pumpfdi.diagnosis.api import diagnose
    from pumpfdi.diagnosis.result import summary_text

    source = args.inputs[0]
    run_ = load_input(source, args.map, args.dbc)
    if args.report is not None and args.report.exists() and not args.report.is_dir():
        raise ConfigError(f"--report {args.report}: exists and is not a folder")
    result = diagnose(run_, args.library, pump=args.pump, options=_options(args))
    d = result.to_dict()
    if args.json:
        print(json.dumps(d, indent=1))
    else:
        print(summary_text(d, source))
    if args.report is not None:
        from pumpfdi.diagnosis.report import write_report

        path = write_report(result, run_, args.report, library=args.library)
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    return 0


def _run_many(args: argparse.Namespace) -> int:
    from pumpfdi.parallel import TaskFailure, run_tasks

    out: Path = args.jsonl
    if not out.parent.exists():
        raise ConfigError(f"--jsonl {out}: folder {out.parent} does not exist")
    tasks = [
        {
            "input": p,
            "map": args.map,
            "dbc": args.dbc,
            "library": args.library,
            "pump": args.pump,
            "false_alarm_rate": args.false_alarm_rate,
            "novelty_rate": args.novelty_rate,
            "pair_prior": args.pair_prior,
        }
        for p in args.inputs
    ]
    counts = {"healthy": 0, "faulty": 0, "unknown": 0, "error": 0}
    with out.open("w", encoding="utf-8") as fh:
        for i, res in run_tasks(
            diagnose_file, tasks, workers=args.workers, scheduler=args.scheduler
        ):
            if isinstance(res, TaskFailure):
                res = {"input": tasks[i]["input"], "error": res.error}
            counts["error" if "error" in res else str(res["state"])] += 1
            fh.write(json.dumps(res) + "\n")
            fh.flush()
    print(
        f"{out}: {len(tasks)} inputs: {counts['healthy']} healthy, {counts['faulty']} faulty, "
        f"{counts['unknown']} unknown, {counts['error']} failed"
    )
    return 0
