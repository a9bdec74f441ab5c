"""Persistence of diagnoses, health history and monitor state: one interface, a database URL.

Library: SQLAlchemy Core (2.x) with its connection pool; any database it speaks works through
the URL, two are tested:

- SQLite (default, ``sqlite:///path/pumpfdi.db``): the file is opened in WAL mode with
  ``synchronous=FULL`` (SQLite "Write-Ahead Logging", https://sqlite.org/wal.html: a
  committed transaction survives a crash of the process - kill -9 - and, with FULL, a power
  loss), a busy timeout so several threads and processes share it;
- PostgreSQL (``postgresql+psycopg://user@host/db``, the psycopg 3 driver): several service
  instances of a fleet point at one server; each instance writes under its own monitor name.

Every window's diagnosis, its health-index points and the monitor's resume state are written
in ONE transaction (:meth:`Store.add_diagnosis`), so a restart sees all of a window or none
of it. A failure to write (full disk, server gone, read-only file) raises :class:`StoreError`
with one line naming the database and the reason; the caller keeps the record and retries.

Tables: ``diagnoses`` (one row per diagnosed window or upload, the report as JSON),
``health_points`` (one row per index and window), ``monitor_state`` (resume state per
monitor, JSON), ``source_files`` (files of a watched folder already taken, per monitor).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from pumpfdi.errors import ConfigError, OutputError

#: Longest text kept in the indexed string columns (a fault pair, a file path). [-]
_NAME_LEN: Final = 255


class StoreError(OutputError):
    """The database cannot be written or read (one line: database and reason)."""


def sqlite_url(path: str | Path) -> str:
    """The SQLAlchemy URL of an SQLite file.

    Examples
    --------
    >>> sqlite_url("/var/lib/pumpfdi/pumpfdi.db")
    'sqlite:////var/lib/pumpfdi/pumpfdi.db'
    """
    return f"sqlite:///{Path(path)}"


def _json(value: Any) -> str:
    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {str(k): clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v

    return json.dumps(clean(value), sort_keys=True, default=str, allow_nan=False)


@dataclass(frozen=True)
class DiagnosisRecord:
    """One diagnosis to store.

    Attributes
    ----------
    monitor : str
        Monitor (service instance) name.
    kind : str
        ``window`` (from the source) or ``upload`` (POST /v1/diagnose).
    state : str
        ``healthy``, ``faulty``, ``unknown`` or ``error`` (not diagnosable: the reason is in
        the report).
    report : dict
        The JSON report (``Diagnosis.to_dict()`` plus the window's facts).
    created_s : float
        Wall-clock time of the diagnosis, Unix. [s]
    window : int or None
        Window sequence number of the monitor. [-]
    t_start_s, t_end_s : float
        Window span on the source clock. [s]
    top_fault : str or None
        Most probable fault (``id`` or ``id1+id2``).
    severity : float or None
        Its severity (the first of a pair). [-]
    confidence : float or None
        Confidence of the reported state (:class:`pumpfdi.service.state.HealthState`). [-]
    latency_s : float or None
        Window end to diagnosis stored. [s]
    source : str
        Where the data came from (source spec, file name).
    """

    monitor: str
    kind: str
    state: str
    report: dict[str, Any]
    created_s: float
    window: int | None = None
    t_start_s: float | None = None
    t_end_s: float | None = None
    top_fault: str | None = None
    severity: float | None = None
    confidence: float | None = None
    latency_s: float | None = None
    source: str = ""


def _finite(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


class Store:
    """The one persistence interface (module docstring).

    Parameters
    ----------
    url : str
        SQLAlchemy database URL (``sqlite:///file.db``, ``postgresql+psycopg://...``).

    Raises
    ------
    ConfigError
        An unparsable URL or a driver that is not installed.
    StoreError
        The database cannot be opened or its tables created.
    """

    def __init__(self, url: str) -> None:
        import sqlalchemy as sa
        from sqlalchemy.exc import ArgumentError, NoSuchModuleError

        self.url = url
        try:
            parsed = sa.engine.make_url(url)
        except ArgumentError as exc:
            raise ConfigError(f"--db: {url!r} is not a database URL ({exc})") from None
        self.dialect = parsed.get_backend_name()
        self.label = parsed.render_as_string(hide_password=True)
        kw: dict[str, Any] = {"future": True, "pool_pre_ping": True}
        if self.dialect == "sqlite":
            db = parsed.database or ""
            if db and db != ":memory:":
                folder = Path(db).expanduser().resolve().parent
                if not folder.is_dir():
                    raise ConfigError(f"--db: {db}: no folder {folder}")
            kw["connect_args"] = {"check_same_thread": False, "timeout": 30.0}
        try:
            self.engine = sa.create_engine(url, **kw)
        except (NoSuchModuleError, ImportError, ModuleNotFoundError) as exc:
            raise ConfigError(f"--db: no driver for {self.label} ({exc})") from None
        if self.dialect == "sqlite":
            sa.event.listen(self.engine, "connect", _sqlite_pragmas)
        self._tables(sa)
        self._guard(lambda: self.meta.create_all(self.engine), "create the tables")

    # ------------------------------------------------------------------ schema
    def _tables(self, sa: Any) -> None:
        m = sa.MetaData()
        name = sa.String(_NAME_LEN)
        self.diagnoses = sa.Table(
            "diagnoses",
            m,
            sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
            sa.Column("monitor", sa.String(64), nullable=False),
            sa.Column("kind", sa.String(16), nullable=False),
            sa.Column("window", sa.Integer),
            sa.Column("t_start_s", sa.Float),
            sa.Column("t_end_s", sa.Float),
            sa.Column("created_s", sa.Float, nullable=False),
            sa.Column("state", sa.String(16), nullable=False),
            sa.Column("top_fault", name),
            sa.Column("severity", sa.Float),
            sa.Column("confidence", sa.Float),
            sa.Column("latency_s", sa.Float),
            sa.Column("source", sa.Text),
            sa.Column("report", sa.Text, nullable=False),
            sa.Index("ix_diagnoses_monitor_created", "monitor", "created_s"),
        )
        self.points = sa.Table(
            "health_points",
            m,
            sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
            sa.Column("monitor", sa.String(64), nullable=False),
            sa.Column("name", name, nullable=False),
            sa.Column("flight", sa.Integer, nullable=False),
            sa.Column("time_s", sa.Float, nullable=False),
            sa.Column("value", sa.Float, nullable=False),
            sa.Column("diagnosis_id", sa.Integer, sa.ForeignKey("diagnoses.id")),
            sa.Index("ix_points_monitor_name", "monitor", "name", "id"),
        )
        self.states = sa.Table(
            "monitor_state",
            m,
            sa.Column("monitor", sa.String(64), primary_key=True),
            sa.Column("updated_s", sa.Float, nullable=False),
            sa.Column("state", sa.Text, nullable=False),
        )
        self.files = sa.Table(
            "source_files",
            m,
            sa.Column("monitor", sa.String(64), primary_key=True),
            sa.Column("path", sa.String(1000), primary_key=True),
            sa.Column("size", sa.BigInteger, nullable=False),
            sa.Column("mtime_s", sa.Float, nullable=False),
            sa.Column("status", sa.String(255), nullable=False),
        )
        self.meta = m

    def _guard(self, fn: Any, what: str) -> Any:
        from sqlalchemy.exc import SQLAlchemyError

        try:
            return fn()
        except SQLAlchemyError as exc:
            orig = getattr(exc, "orig", None) or exc
            reason = str(orig).strip().splitlines()[0] if str(orig).strip() else type(orig).__name__
            raise StoreError(f"{self.label}: cannot {what} ({reason})") from exc
        except OSError as exc:
            raise StoreError(f"{self.label}: cannot {what} ({exc.strerror or exc})") from exc

    # ------------------------------------------------------------------ writes
    def add_diagnosis(
        self,
        rec: DiagnosisRecord,
        health: Mapping[str, float] | None = None,
        flight: int | None = None,
        usage_time_s: float | None = None,
        monitor_state: Mapping[str, Any] | None = None,
    ) -> int:
        """Store one diagnosis, its health points and the monitor state in one transaction.

        Parameters
        ----------
        rec : DiagnosisRecord
            The diagnosis.
        health : mapping or None
            Health index -> value of this window. [-]
        flight : int or None
            Usage (flight number) of the points. [-]
        usage_time_s : float or None
            Usage time of the points. [s]
        monitor_state : mapping or None
            The monitor's resume state after this window.

        Returns
        -------
        int
            The diagnosis id. [-]

        Raises
        ------
        StoreError
            The transaction did not commit (nothing of it is stored).
        """
        row = {
            "monitor": rec.monitor,
            "kind": rec.kind,
            "window": rec.window,
            "t_start_s": _finite(rec.t_start_s),
            "t_end_s": _finite(rec.t_end_s),
            "created_s": rec.created_s,
            "state": rec.state,
            "top_fault": (rec.top_fault or None) and rec.top_fault[:_NAME_LEN],
            "severity": _finite(rec.severity),
            "confidence": _finite(rec.confidence),
            "latency_s": _finite(rec.latency_s),
            "source": rec.source,
            "report": _json(rec.report),
        }

        def tx() -> int:
            with self.engine.begin() as conn:
                res = conn.execute(self.diagnoses.insert().values(**row))
                key = res.inserted_primary_key
                assert key is not None
                did = int(key[0])
                if health:
                    pts = [
                        {
                            "monitor": rec.monitor,
                            "name": k[:_NAME_LEN],
                            "flight": int(flight or 0),
                            "time_s": float(usage_time_s or 0.0),
                            "value": float(v),
                            "diagnosis_id": did,
                        }
                        for k, v in health.items()
                        if math.isfinite(v)
                    ]
                    if pts:
                        conn.execute(self.points.insert(), pts)
                if monitor_state is not None:
                    state = dict(monitor_state)
                    if isinstance(state.get("last"), dict):  # the last state gets its row id
                        state["last"] = {**state["last"], "diagnosis_id": did}
                    self._put_state(conn, rec.monitor, state)
                return did

        out: int = self._guard(tx, "store a diagnosis")
        return out

    def _put_state(self, conn: Any, monitor: str, state: Mapping[str, Any]) -> None:
        values = {"updated_s": time.time(), "state": _json(dict(state))}
        res = conn.execute(
            self.states.update().where(self.states.c.monitor == monitor).values(**values)
        )
        if res.rowcount == 0:
            conn.execute(self.states.insert().values(monitor=monitor, **values))

    def save_state(self, monitor: str, state: Mapping[str, Any]) -> None:
        """Replace the resume state of a monitor.

        Raises
        ------
        StoreError
            Not written.
        """

        def tx() -> None:
            with self.engine.begin() as conn:
                self._put_state(conn, monitor, state)

        self._guard(tx, "store the monitor state")

    def mark_file(self, monitor: str, path: str, size: int, mtime_s: float, status: str) -> None:
        """Record a watched-folder file as taken (``status``: ``done`` or the error line)."""
        import sqlalchemy as sa

        def tx() -> None:
            with self.engine.begin() as conn:
                f = self.files.c
                conn.execute(sa.delete(self.files).where((f.monitor == monitor) & (f.path == path)))
                conn.execute(
                    self.files.insert().values(
                        monitor=monitor,
                        path=path,
                        size=int(size),
                        mtime_s=float(mtime_s),
                        status=status[:_NAME_LEN],
                    )
                )

        self._guard(tx, "record a source file")

    # ------------------------------------------------------------------ reads
    def load_state(self, monitor: str) -> dict[str, Any] | None:
        """The stored resume state of a monitor, or ``None``."""
        import sqlalchemy as sa

        def q() -> dict[str, Any] | None:
            with self.engine.connect() as conn:
                row = conn.execute(
                    sa.select(self.states.c.state).where(self.states.c.monitor == monitor)
                ).first()
            return None if row is None else dict(json.loads(row[0]))

        out: dict[str, Any] | None = self._guard(q, "read the monitor state")
        return out

    def seen_files(self, monitor: str) -> dict[str, tuple[int, float, str]]:
        """Path -> (size, mtime, status) of the files a monitor has taken."""
        import sqlalchemy as sa

        def q() -> dict[str, tuple[int, float, str]]:
            f = self.files.c
            with self.engine.connect() as conn:
                rows = conn.execute(
                    sa.select(f.path, f.size, f.mtime_s, f.status).where(f.monitor == monitor)
                ).all()
            return {r[0]: (int(r[1]), float(r[2]), str(r[3])) for r in rows}

        out: dict[str, tuple[int, float, str]] = self._guard(q, "read the source files")
        return out

    def health_points(
        self, monitor: str, per_index: int = 2000
    ) -> list[tuple[str, int, float, float]]:
        """The last ``per_index`` points of every index, oldest first.

        Returns
        -------
        list of tuple
            ``(index, flight, time_s, value)``.
        """
        import sqlalchemy as sa

        def q() -> list[tuple[str, int, float, float]]:
            p = self.points.c
            with self.engine.connect() as conn:
                names = [
                    r[0]
                    for r in conn.execute(sa.select(p.name).where(p.monitor == monitor).distinct())
                ]
                out: list[tuple[str, int, float, float]] = []
                for name in sorted(names):
                    rows = conn.execute(
                        sa.select(p.flight, p.time_s, p.value)
                        .where((p.monitor == monitor) & (p.name == name))
                        .order_by(p.id.desc())
                        .limit(per_index)
                    ).all()
                    out.extend((name, int(r[0]), float(r[1]), float(r[2])) for r in reversed(rows))
            return out

        res: list[tuple[str, int, float, float]] = self._guard(q, "read the health history")
        return res

    def _filters(
        self,
        monitor: str | None,
        since_s: float | None,
        until_s: float | None,
        state: str | None,
        kind: str | None,
    ) -> list[Any]:
        c = self.diagnoses.c
        conds: list[Any] = []
        if monitor is not None:
            conds.append(c.monitor == monitor)
        if since_s is not None:
            conds.append(c.created_s >= since_s)
        if until_s is not None:
            conds.append(c.created_s < until_s)
        if state is not None:
            conds.append(c.state == state)
        if kind is not None:
            conds.append(c.kind == kind)
        return conds

    def list_diagnoses(
        self,
        *,
        monitor: str | None = None,
        since_s: float | None = None,
        until_s: float | None = None,
        state: str | None = None,
        kind: str | None = None,
        limit: int = 50,
        before_id: int | None = None,
    ) -> list[dict[str, Any]]:
        """Diagnosis summaries, newest first (keyset paging on the id).

        Parameters
        ----------
        monitor, state, kind : str or None
            Filters.
        since_s, until_s : float or None
            Wall-clock span ``[since_s, until_s)``, Unix. [s]
        limit : int
            Rows. [-]
        before_id : int or None
            Only rows older than this id (the next page). [-]

        Returns
        -------
        list of dict
            Rows without the report.
        """
        import sqlalchemy as sa

        c = self.diagnoses.c
        conds = self._filters(monitor, since_s, until_s, state, kind)
        if before_id is not None:
            conds.append(c.id < before_id)
        cols = [
            c.id,
            c.monitor,
            c.kind,
            c.window,
            c.t_start_s,
            c.t_end_s,
            c.created_s,
            c.state,
            c.top_fault,
            c.severity,
            c.confidence,
            c.latency_s,
            c.source,
        ]

        def q() -> list[dict[str, Any]]:
            stmt = sa.select(*cols).where(*conds).order_by(c.id.desc()).limit(limit)
            with self.engine.connect() as conn:
                return [dict(r._mapping) for r in conn.execute(stmt)]

        out: list[dict[str, Any]] = self._guard(q, "read diagnoses")
        return out

    def count_diagnoses(self, **filters: Any) -> int:
        """Rows matching the filters of :meth:`list_diagnoses` (no paging). [-]"""
        import sqlalchemy as sa

        conds = self._filters(
            filters.get("monitor"),
            filters.get("since_s"),
            filters.get("until_s"),
            filters.get("state"),
            filters.get("kind"),
        )

        def q() -> int:
            stmt = sa.select(sa.func.count()).select_from(self.diagnoses).where(*conds)
            with self.engine.connect() as conn:
                return int(conn.execute(stmt).scalar_one())

        out: int = self._guard(q, "count diagnoses")
        return out

    def get_diagnosis(self, diagnosis_id: int) -> dict[str, Any] | None:
        """One diagnosis with its report, or ``None``."""
        import sqlalchemy as sa

        def q() -> dict[str, Any] | None:
            with self.engine.connect() as conn:
                row = conn.execute(
                    sa.select(self.diagnoses).where(self.diagnoses.c.id == int(diagnosis_id))
                ).first()
            if row is None:
                return None
            out = dict(row._mapping)
            out["report"] = json.loads(out["report"])
            return out

        res: dict[str, Any] | None = self._guard(q, "read a diagnosis")
        return res

    def last_diagnoses(self, monitor: str, n: int) -> Iterable[dict[str, Any]]:
        """The ``n`` newest window diagnoses of a monitor, with reports, newest first."""
        rows = self.list_diagnoses(monitor=monitor, kind="window", limit=n)
        return [d for r in rows if (d := self.get_diagnosis(int(r["id"]))) is not None]

    def ping(self) -> bool:
        """Whether the database answers a trivial query."""
        import sqlalchemy as sa

        try:
            with self.engine.connect() as conn:
                conn.execute(sa.text("SELECT 1"))
            return True
        except Exception:  # any driver failure means "not reachable now"
            return False

    def close(self) -> None:
        """Close the pool's connections."""
        self.engine.dispose()


def _sqlite_pragmas(dbapi_conn: Any, _record: Any) -> None:
    """WAL journal, FULL sync, busy timeout: set on every new SQLite connection."""
    cur = dbapi_conn.cursor()
    try:
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=FULL")
        cur.execute("PRAGMA busy_timeout=30000")
        cur.execute("PRAGMA foreign_keys=ON")
    finally:
        cur.close()
