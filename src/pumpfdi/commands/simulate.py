"""``pumpfdi simulate``: run the virtual prototype and write a Run (and a plot).

Options take readable edge units (bar, rpm, degC, mm2) and are converted to SI here; every
other decision is :func:`pumpfdi.simulate`'s. ``--set`` overrides any parameter of the set
(per-piston arrays included, e.g. ``leakage.piston_clearance_um[3]=60``); ``--fault ID=SEV``
applies the fault modes of ``faults/`` (pump faults drift the parameters, sensor faults the
measured channels).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from pumpfdi.commands._argtypes import positive as _positive
from pumpfdi.errors import ConfigError


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be finite")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:  # numpy's generators take seeds >= 0 only
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 0")
    return value


def add_parser(sub: Any) -> None:
    """Register ``simulate``."""
    p = sub.add_parser(
        "simulate",
        help="simulate the pump along a test profile and write a Run",
        description="Run the virtual prototype (003 sec. II) and write its Run as Parquet or "
        "CSV. Operating-point options replace the profile's values.",
    )
    p.add_argument("--pump", default="eha-mbd7", help="built-in set id or .toml file")
    p.add_argument("--profile", default="constant", help="profile id or .toml file")
    p.add_argument(
        "--load", choices=("ports", "orifice", "actuator"), help="load (default: profile's)"
    )
    p.add_argument("--drive", choices=("speed", "torque"), help="drive (default: profile's)")
    p.add_argument("--speed-rpm", type=_number, help="shaft speed [rpm]")
    p.add_argument("--torque-nm", type=_number, help="motor torque, --drive torque [N m]")
    p.add_argument("--p-a-bar", type=_number, help="port A pressure, ports load [bar abs]")
    p.add_argument("--p-b-bar", type=_number, help="port B pressure, ports load [bar abs]")
    p.add_argument("--temp-c", type=_number, help="fluid temperature [degC]")
    p.add_argument("--orifice-mm2", type=_number, help="load orifice area, orifice load [mm2]")
    p.add_argument("--charge-bar", type=_positive, help="charge pressure [bar abs]")
    p.add_argument("--force-n", type=_number, help="external rod force, actuator load [N]")
    p.add_argument("--duration-s", type=_positive, help="simulated time [s]")
    p.add_argument("--sample-rate-hz", type=_positive, default=20000.0, help="output rate [Hz]")
    p.add_argument("--seed", type=_seed, default=0, help="sensor-noise seed (integer >= 0)")
    p.add_argument("--sensors", choices=("typical", "ideal"), default="typical")
    p.add_argument(
        "--antialias",
        type=int,
        default=8,
        metavar="K",
        help="compute at K x the sample rate and low-pass before decimating, as a sensor's "
        "anti-aliasing filter does (default 8; 0 = point samples)",
    )
    p.add_argument("--rtol", type=_positive, default=1e-4, help="integrator relative tolerance")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override a parameter, e.g. leakage.plate_film_um=17 (repeatable)",
    )
    p.add_argument(
        "--fault",
        dest="faults",
        action="append",
        default=[],
        metavar="ID=SEVERITY",
        help="apply a fault mode of faults/, e.g. piston_bore_wear=0.5 (repeatable)",
    )
    p.add_argument("--out", type=Path, help="write the Run (.parquet or .csv)")
    p.add_argument("--plot", type=Path, help="write pressures/flows/torque/spectrum (.png)")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(handler=run)

    def one_line_error(message: str) -> None:  # a bad option is one line, no usage block
        print(f"pumpfdi simulate: error: {message} (see pumpfdi simulate --help)", file=sys.stderr)
        raise SystemExit(2)

    p.error = one_line_error


def _si(value: float | None, unit: str) -> float | None:
    from pumpfdi.units import to_si  # numpy: imported when the command runs, not for --help

    return None if value is None else float(to_si(value, unit))


#: option -> (its attribute, SI quantity of the profile schema, edge unit)
_OPTIONS = {
    "--speed-rpm": ("speed_rpm", "speed_rad_s", "rpm"),
    "--torque-nm": ("torque_nm", "torque_n_m", None),
    "--p-a-bar": ("p_a_bar", "p_a_pa", "bar"),
    "--p-b-bar": ("p_b_bar", "p_b_pa", "bar"),
    "--temp-c": ("temp_c", "temp_k", "degC"),
    "--orifice-mm2": ("orifice_mm2", "orifice_area_m2", "mm2"),
    "--charge-bar": ("charge_bar", "charge_pa", "bar"),
    "--force-n": ("force_n", "load_force_n", None),
}


def _check_options(args: argparse.Namespace) -> None:
    """Operating-point options get the checks a profile file gets (the same limits table),
    reported with the option's name and unit."""
    from pumpfdi.prototype.profiles import LIMITS
    from pumpfdi.units import from_si, to_si

    for option, (attr, name, unit) in _OPTIONS.items():
        value = getattr(args, attr)
        if value is None:
            continue
        si = float(to_si(value, unit)) if unit else float(value)
        lo, hi = LIMITS[name]
        if not lo <= si <= hi:
            lo_e = float(from_si(lo, unit)) if unit else lo
            hi_e = float(from_si(hi, unit)) if unit else hi
            raise ConfigError(
                f"{option} {value:g}: outside [{lo_e:.6g}, {hi_e:.6g}]{' ' + unit if unit else ''}"
                f" (the limits of a profile file)"
            )
    if not 1e-12 <= args.rtol <= 1e-2:
        raise ConfigError(f"--rtol {args.rtol:g}: outside [1e-12, 0.01]")


def _overlap(a: str, b: str) -> bool:
    """Two drift targets touch the same value (``x[*]`` covers every ``x[i]``)."""
    base_a, _, idx_a = a.partition("[")
    base_b, _, idx_b = b.partition("[")
    return base_a == base_b and (idx_a == idx_b or "*" in (idx_a[:1], idx_b[:1]))


def _no_repeated_fault(texts: list[str], faults: list[Any]) -> None:
    """Refuse one fault mode given twice for the same targets (it would be last-wins)."""
    for j, later in enumerate(faults):
        for i in range(j):
            first = faults[i]
            same = first.spec.id == later.spec.id
            if same and any(
                _overlap(a, b) for a in first.spec.targets() for b in later.spec.targets()
            ):
                raise ConfigError(
                    f"--fault {texts[j]}: {later.spec.id} is already given (--fault {texts[i]}) "
                    "for the same parameters; give each fault once (a different scope, e.g. "
                    "[piston=N], is a separate fault)"
                )


def run(args: argparse.Namespace) -> int:
    """Execute ``pumpfdi simulate``."""
    from pumpfdi.prototype._numba_start import load_cython_blas

    load_cython_blas()  # before numba's first dispatch: 0.15-0.4 s less start-up
    from pumpfdi.params import load_file, load_pump, parse_assignment
    from pumpfdi.prototype import SolverSettings

    for path, what in ((args.out, "--out"), (args.plot, "--plot")):
        if path is None:
            continue
        ok = {"--out": (".parquet", ".csv"), "--plot": (".png",)}[what]
        if path.suffix.lower() not in ok:
            raise ConfigError(f"{what} {path}: use a {' or '.join(ok)} file")
        if not path.parent.exists():
            raise ConfigError(f"{what} {path}: folder {path.parent} does not exist")
    pump_arg = str(args.pump)
    pump = load_file(pump_arg) if pump_arg.endswith(".toml") else load_pump(pump_arg)
    if args.overrides:
        pump = pump.with_overrides(dict(parse_assignment(text) for text in args.overrides))
    from pumpfdi.faults.apply import parse_fault_args
    from pumpfdi.faults.simulate import simulate_faulted

    _check_options(args)
    faults = parse_fault_args(args.faults) if args.faults else []
    _no_repeated_fault(args.faults, faults)
    result = simulate_faulted(
        pump,
        args.profile,
        faults,
        load=args.load,
        duration_s=args.duration_s,
        speed_rad_s=_si(args.speed_rpm, "rpm"),
        motor_torque_n_m=args.torque_nm,
        p_a_pa=_si(args.p_a_bar, "bar"),
        p_b_pa=_si(args.p_b_bar, "bar"),
        temp_k=_si(args.temp_c, "degC"),
        orifice_area_m2=_si(args.orifice_mm2, "mm2"),
        charge_pa=_si(args.charge_bar, "bar"),
        load_force_n=args.force_n,
        drive=args.drive,
        sample_rate_hz=args.sample_rate_hz,
        seed=args.seed,
        sensors=args.sensors,
        solver=SolverSettings(rtol=args.rtol),
        progress=not args.quiet,
        antialias=args.antialias,
    )
    if args.out is not None:
        result.save(args.out)  # atomic: a failed write keeps the previous file
    if args.plot is not None:
        from pumpfdi.atomic import atomic_output
        from pumpfdi.prototype.plots import plot_run

        with atomic_output(args.plot) as tmp:
            plot_run(result, tmp)
    if not args.quiet:
        st = result.meta["solver_stats"]
        d = result.truth_channel if result.has_truth else result.__getitem__  # no pandas
        meta = result.meta
        print(
            f"simulated {meta['duration_s']:g} s of {pump.id} ({meta['profile']['id']}, "
            f"{meta['load']} load) in {st['wall_s']:.2f} s "
            f"(real-time factor {st['real_time_factor']:.2f}); "
            f"mean p_a {d('p_a_pa').mean() / 1e5:.1f} bar, p_b {d('p_b_pa').mean() / 1e5:.1f} "
            f"bar, q_a {d('q_a_m3_s').mean() * 6e4:.2f} L/min, "
            f"torque {d('torque_shaft_nm').mean():.2f} N m",
            file=sys.stdout,
        )
        for path in (args.out, args.plot):
            if path is not None:
                print(f"wrote {path}")
    return 0
