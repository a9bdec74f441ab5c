"""The configuration of one service instance (what ``pumpfdi serve`` is given).

:class:`ServiceConfig` is a frozen, validated record; :class:`~.app.DiagnosisService` and
:func:`~.app.create_app` receive it (STYLE.md 6: no globals, as many services per process as
a test likes). Every invalid value raises :class:`~pumpfdi.errors.ConfigError` naming the
``pumpfdi serve`` option.
"""

from __future__ import annotations

import ipaddress
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from pumpfdi.errors import ConfigError

#: Largest upload accepted by ``POST /v1/diagnose`` by default: 64 MiB (a 0.5 s pre-flight
#: check at 20 kHz is about 4 MB as BLF, 14 MB as ASC). [-]
MAX_UPLOAD_BYTES: Final = 64 << 20


@dataclass(frozen=True)
class ServiceConfig:
    """One service instance.

    Attributes
    ----------
    library : str
        Diagnosis library folder or shipped name (``--library``).
    channel_map : str or None
        Channel map (``--map``): TOML file or shipped id.
    dbc : str or None
        CAN database (``--dbc``); default the map's ``meta.dbc``.
    source : str or None
        ``--source`` spec (:func:`pumpfdi.service.sources.parse_source`); ``None``: no live
        data (uploads and history only).
    db : str or None
        ``--db``: a database URL (``sqlite:///...``, ``postgresql+psycopg://...``) or an
        SQLite file path; ``None``: ``pumpfdi.db`` in the working folder is NOT assumed, the
        service then keeps nothing (give a path in production).
    host : str
        Listen address (``--host``); loopback by default.
    port : int
        TCP port (``--port``). [-]
    token : str or None
        Bearer token required on the API (``--token-file`` / ``PUMPFDI_TOKEN``).
    pump : str or None
        Healthy pump (``--pump``); default the library's.
    name : str
        Monitor name in the database (``--name``); one per pump.
    windows : str
        ``profile`` or ``time`` (``--windows``).
    window_s : float or None
        Length of time windows (``--window-s``). [s]
    rate_hz : float or None
        Sample rate of the window Runs (``--rate-hz``); default the library's. [Hz]
    false_alarm_rate : float
        Detection false-alarm rate (``--false-alarm-rate``). [-]
    replay_speed : float or None
        Replay speed factor; ``None`` = as fast as possible (``--replay-speed max``). [-]
    max_upload_bytes : int
        Largest upload (``--max-upload-mb``). [-]
    stale_s : float
        ``/readyz`` fails when no data arrived for this long from a live source. [s]
    thresholds : mapping
        Maintenance threshold per health index (``--threshold INDEX=VALUE``). [-]
    poll_s : float
        Folder poll interval of ``mcap-dir`` (``--poll-s``). [s]
    max_pending : int
        Windows waiting for diagnosis at most (``--max-pending``). [-]
    log_format : str
        ``json`` (structured logs, default) or ``text``.
    """

    library: str
    channel_map: str | None = None
    dbc: str | None = None
    source: str | None = None
    db: str | None = None
    host: str = "127.0.0.1"
    port: int = 8080
    token: str | None = None
    pump: str | None = None
    name: str = "pumpfdi"
    windows: str = "profile"
    window_s: float | None = None
    rate_hz: float | None = None
    false_alarm_rate: float = 0.01
    novelty_rate: float = 0.02
    replay_speed: float | None = 1.0
    max_upload_bytes: int = MAX_UPLOAD_BYTES
    stale_s: float = 10.0
    thresholds: Mapping[str, float] = field(default_factory=dict)
    poll_s: float = 1.0
    max_pending: int = 4
    log_format: str = "json"

    def __post_init__(self) -> None:
        from pumpfdi.service.sources import parse_source

        parse_source(self.source)  # one line naming --source when it is malformed
        if not (isinstance(self.port, int) and 0 <= self.port <= 65535):
            raise ConfigError(f"--port: {self.port!r} is not a TCP port (0-65535)")
        if not self.host:
            raise ConfigError("--host: empty")
        if self.windows not in ("profile", "time"):
            raise ConfigError(f"--windows: {self.windows!r} is not 'profile' or 'time'")
        for opt, v in (
            ("--window-s", self.window_s),
            ("--rate-hz", self.rate_hz),
            ("--replay-speed", self.replay_speed),
        ):
            if v is not None and not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{opt}: {v!r} must be a positive number")
        for opt, v in (("--stale-s", self.stale_s), ("--poll-s", self.poll_s)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{opt}: {v!r} must be a positive number")
        if not 0.0 < self.false_alarm_rate < 1.0:
            raise ConfigError(f"--false-alarm-rate: {self.false_alarm_rate!r} must be in (0, 1)")
        if not 0.0 < self.novelty_rate < 1.0:
            raise ConfigError(f"--novelty-rate: {self.novelty_rate!r} must be in (0, 1)")
        if not (isinstance(self.max_upload_bytes, int) and self.max_upload_bytes > 0):
            raise ConfigError(f"--max-upload-mb: {self.max_upload_bytes!r} must be > 0")
        if not (isinstance(self.max_pending, int) and self.max_pending >= 1):
            raise ConfigError(f"--max-pending: {self.max_pending!r} must be an integer >= 1")
        if self.token is not None and len(self.token) < 16:
            raise ConfigError("--token-file: the token must have at least 16 characters")
        if self.log_format not in ("json", "text"):
            raise ConfigError(f"--log-format: {self.log_format!r} is not 'json' or 'text'")
        for k, v in self.thresholds.items():
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ConfigError(f"--threshold {k}: {v!r} is not a number")
        if (
            self.source
            and self.source.startswith(("can:", "replay:", "mcap-dir:"))
            and not (self.channel_map)
        ):
            raise ConfigError(f"--map: the source {self.source} needs a channel map")

    @property
    def db_url(self) -> str | None:
        """The database URL (a plain path becomes an SQLite URL)."""
        if self.db is None:
            return None
        if "://" in self.db:
            return self.db
        from pumpfdi.service.store import sqlite_url

        return sqlite_url(Path(self.db).expanduser().resolve())

    @property
    def loopback(self) -> bool:
        """Whether the listen address is a loopback address."""
        if self.host == "localhost":
            return True
        try:
            return ipaddress.ip_address(self.host).is_loopback
        except ValueError:
            return False

    def public(self) -> dict[str, Any]:
        """The configuration without the token (for ``/v1/state``)."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "token"}
        out["thresholds"] = dict(self.thresholds)
        out["token"] = "set" if self.token else None
        if self.db_url:
            import sqlalchemy as sa

            out["db"] = sa.engine.make_url(self.db_url).render_as_string(hide_password=True)
        return out
