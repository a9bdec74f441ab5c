"""``pumpfdi calibrate``: fit a parameter set to a pump's test data (docs/calibration.md).

Reads the data (pumpfdi Runs as Parquet, or logs through ``--map`` with
:func:`pumpfdi.read_log`), finds the problem's targets in it, runs the calibration on the local
pool or a Dask cluster with a progress bar, and writes the calibrated parameter set (same
schema, provenance "calibrated from ...") and, with ``--report``, a Markdown + PNG report.
Every simulation is persisted beside ``--out`` (``<out>.evaluations.jsonl``), so a killed
calibration started again with the same command resumes from its last evaluated point.
"""

from __future__ import annotations

import argparse
import re
import shlex
import sys
from pathlib import Path
from typing import Any

from pumpfdi.commands._argtypes import integer as _int
from pumpfdi.commands._argtypes import positive as _positive
from pumpfdi.errors import ConfigError, InputError


def add_parser(sub: Any) -> None:
    """Register ``calibrate``."""
    p = sub.add_parser(
        "calibrate",
        help="calibrate a parameter set to a pump's test data (acceptance-test runs or logs)",
        description="Fit the free parameters of a calibration problem (TOML) to measured Runs "
        "or logs: steady map, unloading decay and low-speed reversal; report identifiability "
        "and write the calibrated parameter set. Resumes an interrupted calibration.",
    )
    p.add_argument("--pump", help="built-in set id or .toml file (default: the problem's)")
    p.add_argument(
        "--data",
        nargs="+",
        required=True,
        metavar="RUN_OR_LOG",
        help="pumpfdi Runs (.parquet) or, with --map, logs of any replay format",
    )
    p.add_argument("--map", help="channel map (TOML or shipped id) to read logs with")
    p.add_argument("--dbc", help="CAN database for the logs (default: the map's)")
    p.add_argument("--rate-hz", type=_positive, help="resampling rate of the logs [Hz]")
    p.add_argument(
        "--problem",
        required=True,
        help="calibration problem TOML, or a shipped id (eha-mbd7-acceptance)",
    )
    p.add_argument("--out", type=Path, required=True, help="calibrated parameter set (.toml)")
    p.add_argument("--id", dest="new_id", help="meta.id of the new set (default from --out)")
    p.add_argument("--report", type=Path, help="write report.md and figures into this folder")
    p.add_argument("--workers", type=_int, help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", help="Dask scheduler address (default $DASK_SCHEDULER_ADDRESS)")
    p.add_argument(
        "--fresh", action="store_true", help="ignore the persisted evaluations of an earlier run"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(handler=run)

    def one_line_error(message: str) -> None:  # a bad option is one line, no usage block
        print(
            f"pumpfdi calibrate: error: {message} (see pumpfdi calibrate --help)", file=sys.stderr
        )
        raise SystemExit(2)

    p.error = one_line_error


def _read_data(args: argparse.Namespace) -> list[Any]:
    from pumpfdi.run import Run

    runs = []
    for text in args.data:
        path = Path(text)
        if not path.exists():
            raise InputError(f"--data {text}: no such file")
        if args.map:
            from pumpfdi.replay import read_log

            runs.append(
                read_log(
                    path, args.map, dbc=args.dbc, rate_hz=args.rate_hz, progress=not args.quiet
                )
            )
        elif path.suffix.lower() == ".parquet":
            try:
                runs.append(Run.read_parquet(path))
            except InputError as exc:
                raise InputError(
                    f"{exc} (a log or table that is not a pumpfdi Run needs --map)"
                ) from None
        else:
            raise InputError(
                f"--data {text}: not a pumpfdi Run (.parquet); give --map to read a log"
            )
    return runs


def _default_id(out: Path) -> str:
    stem = re.sub(r"[^a-z0-9.-]+", "-", out.stem.lower()).strip("-.")
    return stem or "calibrated"


def run(args: argparse.Namespace) -> int:
    """Execute ``pumpfdi calibrate``."""
    import os

    from pumpfdi.calibration import (
        EvaluationStore,
        calibrate,
        calibrated_set,
        extract_targets,
        load_problem,
        write_parameter_file,
        write_report,
    )
    from pumpfdi.params import load_pump

    out: Path = args.out
    if out.suffix.lower() != ".toml":
        raise ConfigError(f"--out {out}: use a .toml file (a parameter set)")
    if not out.parent.exists():
        raise ConfigError(f"--out {out}: folder {out.parent} does not exist")
    problem, source = load_problem(args.problem)
    pump_arg = args.pump or problem.problem.pump
    if not pump_arg:
        raise ConfigError("--pump: required (the problem names no pump)")
    pump = load_pump(pump_arg)
    new_id = args.new_id or _default_id(out)
    runs = _read_data(args)
    names = [str(d) for d in args.data]
    targets = extract_targets(
        runs,
        problem,
        displacement_m3_rad=pump.geometry.displacement_m3_rad,
        charge_pa=pump.circuit.charge_pressure_pa,
        sources=[Path(n).name for n in names],
    )
    state = out.with_name(out.name + ".evaluations.jsonl")
    if args.fresh and state.exists():
        state.unlink()
    store = EvaluationStore(state)
    if not args.quiet:
        found = ", ".join(
            f"{sum(1 for t in targets.transients if t.kind == k)} {k}"
            for k in ("decay", "reversal")
        )
        resumed = f"; resuming: {store.loaded} evaluations in {state.name}" if store.loaded else ""
        print(
            f"{len(targets.steady)} steady points, {found} in {len(runs)} run(s){resumed}",
            file=sys.stderr,
        )
    scheduler = args.scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    result = calibrate(
        pump,
        problem,
        targets,
        source=source,
        workers=args.workers,
        scheduler=scheduler,
        store=store,
        progress=not args.quiet,
    )
    pset = calibrated_set(result, new_id=new_id, data=names, problem_id=problem.id)
    write_parameter_file(pset, out)
    command = (
        "pumpfdi calibrate " + " ".join(shlex.quote(a) for a in sys.argv[2:])
        if len(sys.argv) > 2 and sys.argv[1] == "calibrate"
        else None
    )
    if args.report is not None:
        write_report(
            result,
            args.report,
            title=f"Calibration of {pump.id} -> {new_id}",
            data=names,
            problem=source,
            command=command,
        )
    if not args.quiet:
        for e in result.parameters:
            shown = _shown(e)
            print(f"  {e.label:40s} {shown}")
        w = result.whitened()
        print(
            f"residual rms {float((w**2).mean() ** 0.5):.3g} sigma, chi2/dof "
            f"{result.chi2_dof:.3g}; {result.simulations} simulations ({result.reused} reused) "
            f"in {result.wall_s:.1f} s"
        )
        print(f"wrote {out}" + (f" and {args.report / 'report.md'}" if args.report else ""))
    return 0


def _shown(e: Any) -> str:
    from pumpfdi.units import from_si

    def f(v: float) -> str:
        return f"{float(from_si(v, e.unit)) if e.unit else v:.5g}"

    unit = f" {e.unit}" if e.unit else ""
    if not e.identifiable:
        return f"{f(e.estimate)}{unit} (start kept: {e.reason})"
    return f"{f(e.start)} -> {f(e.estimate)}{unit}  [{f(e.ci_low)}, {f(e.ci_high)}]"
