"""``pumpfdi serve``: the health-monitoring service (HTTP API, live source, database).

Thin layer over :mod:`pumpfdi.service`: the options become a
:class:`~pumpfdi.service.config.ServiceConfig`, :func:`~pumpfdi.service.app.create_app`
builds the app and uvicorn serves it until SIGINT/SIGTERM (then the source stops, waiting
windows are diagnosed and stored, and uvicorn re-raises the signal it caught: the exit status
is that of the signal, 143 for SIGTERM, which systemd counts as a clean stop). The listening
socket is bound before anything else, so a port in use is one error line. Operator's guide:
docs/service.md.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import socket
from pathlib import Path
from typing import Any

from pumpfdi.errors import ConfigError


def add_parser(sub: Any) -> None:
    """Register ``serve``."""
    p = sub.add_parser(
        "serve",
        help="run the health-monitoring service: live CAN/MCAP/replay source, HTTP API, database",
        description="Diagnose a pump continuously: windows of a live CAN bus, a folder of MCAP "
        "files or a replayed log are diagnosed against a library; state, history, uploads "
        "and Prometheus metrics over HTTP (docs/service.md).",
    )
    p.add_argument(
        "--source",
        help="can:INTERFACE:CHANNEL, mcap-dir:PATH, replay:LOG or none "
        "(default none: uploads and history only)",
    )
    p.add_argument("--map", dest="map", help="channel map (TOML or shipped id)")
    p.add_argument("--dbc", help="CAN database (default: the map's meta.dbc)")
    p.add_argument(
        "--library", help="diagnosis library folder or shipped name (default: <pump>-diagnosis)"
    )
    p.add_argument("--pump", help="pump parameter set (default: the library's)")
    p.add_argument(
        "--db",
        help="database: SQLite file path or URL (sqlite:///..., "
        "postgresql+psycopg://...); default: nothing is stored",
    )
    p.add_argument("--host", default="127.0.0.1", help="listen address (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8080, help="TCP port (default 8080; 0: any)")
    p.add_argument(
        "--token-file",
        type=Path,
        help="file holding the bearer token the API requires (or $PUMPFDI_TOKEN)",
    )
    p.add_argument("--name", default="pumpfdi", help="monitor name in the database (one per pump)")
    p.add_argument(
        "--windows",
        choices=("profile", "time"),
        default="profile",
        help="windows follow the library's test profile (detected) or fixed time",
    )
    p.add_argument("--window-s", type=float, help="length of time windows [s]")
    p.add_argument("--rate-hz", type=float, help="sample rate of windows (default: library's)")
    p.add_argument("--false-alarm-rate", type=float, default=0.01, help="detection rate [-]")
    p.add_argument(
        "--novelty-rate", type=float, default=0.02, help="rate of calling a known fault unknown [-]"
    )
    p.add_argument("--replay-speed", default="1", help="replay speed factor, or 'max'")
    p.add_argument("--max-upload-mb", type=float, default=64.0, help="largest upload [MiB]")
    p.add_argument(
        "--stale-s",
        type=float,
        default=10.0,
        help="/readyz fails when live data is older than this [s]",
    )
    p.add_argument(
        "--threshold",
        action="append",
        default=[],
        metavar="INDEX=VALUE",
        help="maintenance threshold of a health index, e.g. "
        "severity:distribution_plate_wear=0.8 (repeatable)",
    )
    p.add_argument("--poll-s", type=float, default=1.0, help="mcap-dir poll interval [s]")
    p.add_argument("--max-pending", type=int, default=4, help="windows waiting at most")
    p.add_argument("--log-format", choices=("json", "text"), default="json")
    p.add_argument(
        "--check",
        action="store_true",
        help="load the library, map and database, fit the model, then exit",
    )
    p.set_defaults(handler=run)


def _speed(text: str) -> float | None:
    if text.strip().lower() in ("max", "inf", "fast"):
        return None
    try:
        v = float(text)
    except ValueError:
        raise ConfigError(f"--replay-speed: {text!r} is not a number or 'max'") from None
    if not (math.isfinite(v) and v > 0):
        raise ConfigError(f"--replay-speed: {text!r} must be > 0 or 'max'")
    return v


def _thresholds(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items:
        key, sep, value = item.rpartition("=")
        try:
            out[key] = float(value)
        except ValueError:
            raise ConfigError(f"--threshold {item!r}: not INDEX=NUMBER") from None
        if not sep or not key:
            raise ConfigError(f"--threshold {item!r}: not INDEX=NUMBER")
    return out


def _token(path: Path | None) -> str | None:
    if path is not None:
        try:
            text = path.read_text(encoding="utf-8").strip()
        except OSError as exc:
            raise ConfigError(f"--token-file {path}: cannot read ({exc.strerror or exc})") from None
        if not text:
            raise ConfigError(f"--token-file {path}: empty")
        return text
    env = os.environ.get("PUMPFDI_TOKEN", "").strip()
    return env or None


def config_from_args(args: argparse.Namespace) -> Any:
    """The ServiceConfig of parsed ``serve`` options."""
    from pumpfdi.service.config import ServiceConfig

    library = args.library
    if library is None:
        if not args.pump:
            raise ConfigError("--library: required (or --pump for its shipped <pump>-diagnosis)")
        library = f"{args.pump}-diagnosis"
    if not (math.isfinite(args.max_upload_mb) and args.max_upload_mb > 0):
        raise ConfigError(f"--max-upload-mb: {args.max_upload_mb!r} must be > 0")
    return ServiceConfig(
        library=library,
        channel_map=args.map,
        dbc=args.dbc,
        source=args.source,
        db=args.db,
        host=args.host,
        port=args.port,
        token=_token(args.token_file),
        pump=args.pump,
        name=args.name,
        windows=args.windows,
        window_s=args.window_s,
        rate_hz=args.rate_hz,
        false_alarm_rate=args.false_alarm_rate,
        novelty_rate=args.novelty_rate,
        replay_speed=_speed(args.replay_speed),
        max_upload_bytes=int(args.max_upload_mb * (1 << 20)),
        stale_s=args.stale_s,
        thresholds=_thresholds(args.threshold),
        poll_s=args.poll_s,
        max_pending=args.max_pending,
        log_format=args.log_format,
    )


def _bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise ConfigError(
            f"--host/--port: cannot listen on {host}:{port} ({exc.strerror or exc})"
        ) from None
    sock.set_inheritable(True)
    return sock


def run(args: argparse.Namespace) -> int:
    """Serve until interrupted."""
    import uvicorn

    from pumpfdi.service.app import DiagnosisService, create_app
    from pumpfdi.service.logs import configure

    config = config_from_args(args)
    log_config = configure(logging.DEBUG if args.debug else logging.INFO, config.log_format)
    if args.check:
        svc = DiagnosisService(config)
        svc.engine.prepare()
        print(
            f"pumpfdi serve: configuration ok ({svc.engine.describe()['cases']} library cases, "
            f"source {svc.source.name}, database {config.public().get('db')})"
        )
        if svc.store is not None:
            svc.store.close()
        return 0
    sock = _bind(config.host, config.port)
    try:
        svc = DiagnosisService(config)
    except BaseException:
        sock.close()
        raise
    app = create_app(config, service=svc)
    server = uvicorn.Server(
        uvicorn.Config(
            app, log_config=log_config, access_log=True, timeout_graceful_shutdown=10, lifespan="on"
        )
    )
    logging.getLogger("pumpfdi.serve").info(
        "listening", extra={"host": config.host, "port": sock.getsockname()[1]}
    )
    server.run(sockets=[sock])
    return 0
