"""``pumpfdi signatures build|show|rank``: signature libraries from parallel fault sweeps.

``build`` runs a sweep (fault modes x severities x operating conditions x noise seeds under a
test profile; a ``--design`` TOML and/or options) into a library folder, on a local process
pool or the Dask cluster named by ``--scheduler`` (it says which before it starts), and resumes
an interrupted build (Ctrl-C or ``SIGTERM``: exit 130/143, run the same command again).
``show`` says what a library holds; ``rank`` prints the fault-to-indicator
sensitivity, the isolability matrix and the rankings of indicators and sensor subsets, and
writes a heat map with ``--png``. Options take edge units (degC, mm2, bar) converted here.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pumpfdi.commands._argtypes import integer as _int
from pumpfdi.errors import ConfigError, PumpfdiError


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a comma-separated list of numbers"
        ) from None


def _names(text: str) -> list[str]:
    return [x.strip() for x in text.split(",") if x.strip()]


def _one_line_errors(p: argparse.ArgumentParser, name: str) -> None:
    def error(message: str) -> None:  # a bad option is one line, no usage block
        print(f"pumpfdi {name}: error: {message} (see pumpfdi {name} --help)", file=sys.stderr)
        raise SystemExit(2)

    p.error = error  # type: ignore[method-assign,assignment]  # one line instead of usage


def add_parser(sub: Any) -> None:
    """Register ``signatures`` and its verbs ``build``, ``show``, ``rank``."""
    p = sub.add_parser(
        "signatures",
        help="build, show and rank fault-signature libraries",
        description="Fault-signature libraries (003 sec. 1.2): build by parallel sweeps, show "
        "what a library holds, rank indicators and sensor sets by isolability.",
    )
    _one_line_errors(p, "signatures")
    verbs = p.add_subparsers(dest="verb", metavar="VERB", required=True)
    b = verbs.add_parser(
        "build",
        help="run a fault sweep into a library folder (resumes an interrupted build)",
        description="Simulate fault modes x severities x conditions x seeds and store their "
        "indicators. Options override the --design file; a case already in --out is skipped.",
    )
    b.add_argument(
        "--design", type=Path, help="sweep design TOML ([sweep], [conditions], [scopes], [sensors])"
    )
    b.add_argument("--pump", help="built-in set id or .toml file (default eha-mbd7)")
    b.add_argument("--faults", dest="faults_dir", help="fault-definition folder (default faults/)")
    b.add_argument("--fault-ids", type=_names, help="comma-separated fault ids (default: all)")
    b.add_argument("--profile", help="profile id or .toml file (default preflight)")
    b.add_argument("--out", type=Path, required=True, help="library folder")
    b.add_argument("--workers", type=_int, help="local worker processes (default: all cores)")
    b.add_argument(
        "--scheduler",
        help="Dask scheduler address, e.g. tcp://host:8786 (default: the local pool; "
        '$DASK_SCHEDULER_ADDRESS is used only when named: --scheduler "$DASK_SCHEDULER_ADDRESS")',
    )
    b.add_argument("--severities", type=_floats, help="e.g. 0,0.5,1 (0 = nominal case)")
    b.add_argument("--seeds", type=_int, help="number of noise seeds (0..N-1)")
    b.add_argument("--pairs", action="store_true", default=None, help="also every fault pair")
    b.add_argument("--pair-severities", type=_floats, help="severities of pairs (default 1)")
    b.add_argument("--speed-scales", type=_floats, help="profile speed multipliers [-]")
    b.add_argument("--temps-c", type=_floats, help="fluid temperatures [degC]")
    b.add_argument("--orifice-mm2", type=_floats, help="load orifice areas [mm2]")
    b.add_argument("--p-a-bar", type=_floats, help="port A pressures, ports load [bar abs]")
    b.add_argument("--sample-rate-hz", type=float, help="output rate [Hz] (default 20000)")
    b.add_argument("--sensors", choices=("typical", "ideal"), help="sensor set")
    b.add_argument("--rtol", type=float, help="integrator relative tolerance")
    b.add_argument(
        "--vibration",
        action="store_true",
        default=None,
        help="add housing vibration (pumpfdi vibro) to every case: vibration indicators and "
        "bearing defects enter the library",
    )
    b.add_argument("--batch-size", type=_int, help="cases per task (default 1 local, 4 Dask)")
    b.add_argument("--max-cases", type=_int, help="run at most N pending cases, then stop")
    b.add_argument("--keep-runs", action="store_true", help="also store the Runs' time series")
    b.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    b.add_argument(
        "--from-runs",
        type=Path,
        metavar="DIR",
        help="add labelled measured runs/logs of DIR to --out (an existing library, e.g. a "
        "copy of a simulated one, or a new one) instead of simulating",
    )
    b.add_argument("--labels", type=Path, help="labels CSV of --from-runs (file,fault_1,...)")
    b.add_argument("--map", dest="map", help="channel map of the --from-runs logs")
    b.add_argument("--dbc", help="CAN database of the --from-runs CAN logs")
    b.set_defaults(handler=run_build)
    _one_line_errors(b, "signatures build")
    s = verbs.add_parser("show", help="what a library holds", description="Summarise a library.")
    s.add_argument("lib", metavar="LIB", help="library folder or shipped library name")
    s.set_defaults(handler=run_show)
    _one_line_errors(s, "signatures show")
    r = verbs.add_parser(
        "rank",
        help="sensitivity, isolability, indicator and sensor-subset ranking",
        description="Fault-to-indicator sensitivity (change per unit severity over the "
        "nominal scatter across seeds), isolability matrix, rankings; --png writes a heat map.",
    )
    r.add_argument("lib", metavar="LIB", help="library folder or shipped library name")
    r.add_argument("--png", type=Path, help="write the heat map (.png)")
    r.add_argument("--json", type=Path, help="write the matrices and rankings (.json)")
    r.add_argument("--threshold", type=float, default=3.0, help="|S| that counts as moving")
    r.add_argument("--top", type=_int, default=15, help="indicators to list")
    r.set_defaults(handler=run_rank)
    _one_line_errors(r, "signatures rank")


def _design(args: argparse.Namespace) -> Any:
    from pumpfdi.signatures.sweep import SweepDesign, load_design, parse_conditions, seed_list

    over: dict[str, Any] = {
        "pump": args.pump,
        "profile": args.profile,
        "faults_dir": args.faults_dir,
        "faults": tuple(args.fault_ids) if args.fault_ids else None,
        "severities": tuple(args.severities) if args.severities is not None else None,
        "pair_severities": tuple(args.pair_severities) if args.pair_severities else None,
        "pairs": args.pairs,
        "seeds": seed_list(args.seeds, "--seeds") if args.seeds is not None else None,
        "sample_rate_hz": args.sample_rate_hz,
        "sensors": args.sensors,
        "rtol": args.rtol,
        "vibration": args.vibration,
    }
    grid = {
        key: values
        for key, values in (
            ("speed_scale", args.speed_scales),
            ("temp_degc", args.temps_c),
            ("orifice_area_mm2", args.orifice_mm2),
            ("p_a_bar", args.p_a_bar),
        )
        if values
    }
    if grid:
        over["conditions"] = parse_conditions(grid, "options")
    if args.design is not None:
        return load_design(args.design, **over)
    return SweepDesign(**{k: v for k, v in over.items() if v is not None})


def _library_path(text: str) -> Path:
    path = Path(text)
    if path.exists():
        return path
    from pumpfdi.resources import signatures_dir

    try:
        shipped = Path(str(signatures_dir())) / text
    except ConfigError:
        return path
    return shipped if shipped.is_dir() else path


def run_build(args: argparse.Namespace) -> int:
    """Execute ``pumpfdi signatures build``."""
    from pumpfdi.diagnosis.features import feature_blocks
    from pumpfdi.signatures.build import build_library

    design = _design(args)
    blocks = feature_blocks()
    if args.from_runs is not None:
        return _build_from_runs(args, design, blocks)
    if args.labels is not None:
        raise ConfigError("--labels: only with --from-runs DIR")

    def announce(line: str) -> None:
        print(f"pumpfdi signatures build: {line}", file=sys.stderr)

    try:
        report = build_library(
            design,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler or None,
            batch_size=args.batch_size,
            keep_runs=args.keep_runs,
            max_cases=args.max_cases,
            progress=not args.quiet,
            on_start=None if args.quiet else announce,
            feature_hooks={name: blocks[name] for name in design.features if name in blocks},
        )
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM: finished cases are kept
        print(
            f"pumpfdi signatures build: {args.out}: stopped; the finished cases are kept, run "
            "the same command again to resume",
            file=sys.stderr,
        )
        raise
    if not args.quiet:
        state = "complete" if report.complete else "incomplete (run again to resume)"
        print(
            f"{report.path}: {report.n_cases} cases, {report.skipped} already done, "
            f"{report.ran} run ({report.failed} failed) in {report.wall_s:.1f} s; {state}"
        )
    if report.failed:  # recorded, not silent: an unattended caller sees it in the exit status
        raise BuildFailures(
            f"{report.path}: {report.failed} case(s) failed (pumpfdi signatures show "
            f"{report.path} lists them; run the build again to retry them)"
        )
    return 0


class BuildFailures(PumpfdiError):
    """Some cases of a build failed (they are recorded in the library; exit status 1)."""


def _build_from_runs(args: argparse.Namespace, design: Any, blocks: dict[str, Any]) -> int:
    from pumpfdi.commands.diagnose import load_input
    from pumpfdi.signatures.measured import add_measured_runs

    if args.labels is None:
        raise ConfigError("--from-runs: needs --labels CSV (file,fault_1,severity_1,...)")

    def load(path: Path) -> Any:
        return load_input(str(path), args.map, args.dbc)

    if not design.features:  # a new library gets every feature block of the diagnosis layer
        from dataclasses import replace

        design = replace(design, features=tuple(blocks))
    res = add_measured_runs(
        args.from_runs,
        args.labels,
        args.out,
        load,
        design=design,
        feature_hooks={name: blocks[name] for name in design.features if name in blocks},
    )
    if not args.quiet:
        print(f"{args.out}: {res['added']} measured runs added, {res['skipped']} already there, "
              f"{len(res['failed'])} failed")  # fmt: skip
        for f in res["failed"]:
            print(f"  failed {f['file']}: {f['error']}")
    return 0


def run_show(args: argparse.Namespace) -> int:
    """Execute ``pumpfdi signatures show``."""
    from pumpfdi.signatures.library import open_library, summary

    print(summary(open_library(_library_path(args.lib))))
    return 0


def run_rank(args: argparse.Namespace) -> int:
    """Execute ``pumpfdi signatures rank``."""
    from pumpfdi.signatures.library import open_library
    from pumpfdi.signatures.rank import format_ranking, heatmap_png, rank, ranking_json

    for path, ext, what in ((args.png, ".png", "--png"), (args.json, ".json", "--json")):
        if path is None:
            continue
        if path.suffix.lower() != ext:
            raise ConfigError(f"{what} {path}: use a {ext} file")
        if not path.parent.exists():
            raise ConfigError(f"{what} {path}: folder {path.parent} does not exist")
    result = rank(open_library(_library_path(args.lib)).table, threshold=args.threshold)
    print(format_ranking(result, top=args.top))
    from pumpfdi.atomic import atomic_output

    if args.png is not None:
        with atomic_output(args.png) as tmp:  # a full disk keeps the previous file
            heatmap_png(result, tmp)
        print(f"wrote {args.png}")
    if args.json is not None:
        with atomic_output(args.json) as tmp:
            ranking_json(result, tmp)
        print(f"wrote {args.json}")
    return 0
