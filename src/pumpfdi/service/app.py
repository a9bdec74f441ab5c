"""The health-monitoring service: :class:`DiagnosisService` and the FastAPI app factory.

``create_app(config)`` builds one app around one :class:`DiagnosisService` (STYLE.md 6: the
service receives its config and keeps no globals, so tests build as many as they like).
Library: FastAPI (routing, validation, OpenAPI at ``/openapi.json``, Swagger UI at ``/docs``,
which loads its script from a CDN), served by uvicorn (``pumpfdi serve``).

Endpoints (JSON unless said):

- ``GET /healthz``: the process answers (liveness);
- ``GET /readyz``: 200 when the library is loaded and its model fitted, the source is up
  (or a replay finished) and live data is fresher than ``stale_s``, the store answers; else
  503 with the failing checks;
- ``GET /v1/state``: the last :class:`~.state.HealthState`, counters, source, store, the
  health trends with their prognoses;
- ``GET /v1/diagnoses``: history, newest first, paged (``limit``, ``before_id``; the answer
  has ``next``), filtered by ``since``/``until`` (ISO 8601 or Unix seconds), ``state``,
  ``kind``;
- ``GET /v1/diagnoses/{id}``: one diagnosis with its report;
- ``POST /v1/diagnose``: upload a log (raw body with ``?filename=run.blf``, or a multipart
  form with a ``file`` field), get its diagnosis (stored as ``kind = upload``); 413 over
  ``max_upload_bytes``, 422 for a file that is not a readable log;
- ``GET /metrics``: Prometheus text format (:mod:`.metrics`);
- ``GET /``: the web page (:mod:`.page`).

With a token configured, every endpoint but ``/healthz`` and ``/readyz`` requires
``Authorization: Bearer <token>`` (the page takes it from its address: ``/#token=...``).
"""

from __future__ import annotations

import hmac
import logging
import math
import tempfile
import threading
import time
from datetime import datetime
from pathlib import Path
from typing import Any, Final

from fastapi import Depends, FastAPI, HTTPException, Query, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response
from starlette.concurrency import run_in_threadpool

from pumpfdi._version import __version__
from pumpfdi.errors import ConfigError, InputError, PumpfdiError, one_line
from pumpfdi.service.config import ServiceConfig
from pumpfdi.service.engine import DiagnosisEngine
from pumpfdi.service.metrics import ServiceMetrics
from pumpfdi.service.monitor import Monitor
from pumpfdi.service.sources import (
    CanSource,
    McapDirSource,
    NoSource,
    ReplaySource,
    Source,
    parse_source,
)
from pumpfdi.service.state import utc_text
from pumpfdi.service.store import DiagnosisRecord, Store, StoreError

log = logging.getLogger(__name__)

#: ``/v1/state`` is rebuilt at most this often under load (a scrape-like cache). [s]
STATE_CACHE_S: Final = 0.25
#: Page size limits of ``/v1/diagnoses``. [-]
MAX_PAGE: Final = 500
#: Longest wait for the upload diagnosis slot before answering 503. [s]
UPLOAD_WAIT_S: Final = 120.0
#: Multipart overhead allowed over ``max_upload_bytes`` (headers, boundaries). [-]
MULTIPART_SLACK: Final = 64 << 10
#: Upload suffixes read as logs (and a Run's .parquet).
UPLOAD_SUFFIXES: Final = (
    ".parquet",
    ".mcap",
    ".asc",
    ".blf",
    ".log",
    ".trc",
    ".csv",
    ".mf4",
    ".mdf",
    ".mf3",
    ".dat",
    ".gz",
)


class DiagnosisService:
    """Monitor, source, store and metrics of one service instance.

    Parameters
    ----------
    config : ServiceConfig
        The configuration.
    bus_factory : callable or None
        ``() -> can.BusABC`` for a ``can:`` source (tests inject failing buses).
    engine : DiagnosisEngine or None
        The diagnosis (default: built from the config's library).

    Raises
    ------
    PumpfdiError
        A bad library, map, database or source (one line): the service does not start.
    """

    def __init__(
        self, config: ServiceConfig, *, bus_factory: Any = None, engine: Any = None
    ) -> None:
        from pumpfdi.diagnosis import DiagnosisOptions

        self.config = config
        self.version = __version__
        self.started_s = time.time()
        self.store = Store(config.db_url) if config.db_url else None
        opts = DiagnosisOptions(
            false_alarm_rate=config.false_alarm_rate, novelty_rate=config.novelty_rate
        )
        self.engine: Any = engine or DiagnosisEngine(config.library, config.pump, opts)
        self.library_name = Path(str(self.engine.library.path)).name
        spec = parse_source(config.source)
        frames = spec.kind == "can" or (
            spec.kind == "replay" and ReplaySource(spec.path, config.channel_map).is_frames()
        )
        self.monitor = Monitor(
            self.engine,
            config.channel_map if frames else None,
            dbc=config.dbc,
            windows=config.windows,
            window_s=config.window_s,
            rate_hz=config.rate_hz,
            store=self.store,
            name=config.name,
            max_pending=config.max_pending,
            thresholds=config.thresholds,
            backpressure=spec.kind in ("replay", "mcap-dir"),
        )
        self.source: Source
        if spec.kind == "can":
            self.source = CanSource(spec.interface, spec.channel, bus_factory=bus_factory)
        elif spec.kind == "mcap-dir":
            self.source = McapDirSource(
                spec.path, config.channel_map, store=self.store, poll_s=config.poll_s
            )
        elif spec.kind == "replay":
            self.source = ReplaySource(
                spec.path, config.channel_map, dbc=config.dbc, speed=config.replay_speed
            )
        else:
            self.source = NoSource()
        self.metrics = ServiceMetrics(self)
        self.monitor.subscribe(self._observe)
        self._upload_slot = threading.Semaphore(1)
        self._starting: threading.Thread | None = None
        self._start_error: str | None = None
        self._state_cache: tuple[float, dict[str, Any]] | None = None
        self._state_bytes: tuple[dict[str, Any], bytes] | None = None
        self._cache_lock = threading.Lock()
        if not config.loopback and not config.token:
            log.warning(
                "listening beyond loopback without a token: the API is open",
                extra={"host": config.host},
            )

    def _observe(self, state: Any) -> None:
        if math.isfinite(state.latency_s):
            self.metrics.latency.observe(state.latency_s)

    # ------------------------------------------------------------------ lifecycle
    def start(self, wait: bool = False) -> None:
        """Fit the model, start the monitor and the source (on a thread unless ``wait``)."""

        def go() -> None:
            try:
                self.monitor.start()
                self.source.start(self.monitor)
                log.info(
                    "service ready",
                    extra={"library": self.library_name, "source": self.source.name},
                )
            except Exception as exc:  # reported on /readyz; the API keeps answering
                self._start_error = one_line(exc) if not isinstance(exc, PumpfdiError) else str(exc)
                log.error("service failed to start", extra={"error": self._start_error})

        if wait:
            go()
            return
        self._starting = threading.Thread(target=go, name="pumpfdi-start", daemon=True)
        self._starting.start()

    def stop(self) -> None:
        """Stop the source, then the monitor (diagnosing what is waiting), close the store."""
        if self._starting is not None:
            self._starting.join(600)
        self.source.stop()
        self.monitor.flush()
        self.monitor.stop()
        if self.store is not None:
            self.store.close()

    def wait_ready(self, timeout_s: float = 600.0) -> bool:
        """Wait for the start (model fit) to finish; whether the service is ready."""
        if self._starting is not None:
            self._starting.join(timeout_s)
        return self.monitor.running and self._start_error is None

    # ------------------------------------------------------------------ views
    def readiness(self) -> tuple[bool, dict[str, Any]]:
        """``(ready, checks)`` of ``/readyz``."""
        src = self.source.status()
        st = self.monitor.stats()
        age = st.get("last_input_age_s")
        live = isinstance(self.source, CanSource)
        checks: dict[str, Any] = {
            "library": {
                "ok": self.engine.ready,
                "path": str(self.engine.library.path),
                "error": self._start_error,
            },
            "monitor": {"ok": self.monitor.running},
            "source": {
                "ok": src.get("state") in ("up", "finished"),
                "state": src.get("state"),
                "error": src.get("error"),
            },
            "data": {
                "ok": (not live) or (age is not None and age <= self.config.stale_s),
                "last_frame_age_s": age,
                "stale_s": self.config.stale_s,
            },
            "store": {
                "ok": self.store is None or (st.get("store_error") is None and self.store.ping()),
                "error": st.get("store_error"),
                "unsaved": st.get("unsaved"),
            },
        }
        return all(c["ok"] for c in checks.values()), checks

    def state(self) -> dict[str, Any]:
        """The ``/v1/state`` document (cached for :data:`STATE_CACHE_S`)."""
        now = time.monotonic()
        with self._cache_lock:
            if self._state_cache is not None and now - self._state_cache[0] < STATE_CACHE_S:
                return self._state_cache[1]
        last = self.monitor.last
        ready, checks = self.readiness()
        doc = {
            "monitor": self.config.name,
            "time_utc": utc_text(time.time()),
            "ready": ready,
            "current": last.to_dict() if last is not None else None,
            "trends": self.monitor.trends(),
            "counters": self.monitor.stats(),
            "source": self.source.status(),
            "checks": checks,
            "library": self.engine.describe(),
            "windows": {
                "mode": self.monitor.spec.mode,
                "duration_s": self.monitor.spec.duration_s,
                "profile": self.monitor.spec.profile_id,
                "rate_hz": self.monitor.rate_hz,
            },
            "version": self.version,
            "uptime_s": time.time() - self.started_s,
        }
        with self._cache_lock:
            self._state_cache = (now, doc)
            self._state_bytes = None
        return doc

    def state_json(self) -> bytes:
        """The ``/v1/state`` document as JSON bytes (cached with the document)."""
        import json

        doc = self.state()
        with self._cache_lock:
            cached = self._state_bytes
            if cached is not None and cached[0] is doc:
                return cached[1]
        data = json.dumps(_jsonable(doc), allow_nan=False, default=str).encode()
        with self._cache_lock:
            self._state_bytes = (doc, data)
        return data

    # ------------------------------------------------------------------ uploads
    def diagnose_file(self, path: Path, name: str, map_: str | None = None) -> dict[str, Any]:
        """Diagnose an uploaded log (read with the replay layer) and store the result.

        Raises
        ------
        PumpfdiError
            Not a readable log, no map for it, a run that cannot be diagnosed (one line).
        TimeoutError
            The upload slot stayed busy for :data:`UPLOAD_WAIT_S`.
        """
        if not self._upload_slot.acquire(timeout=UPLOAD_WAIT_S):
            raise TimeoutError("another upload is being diagnosed; try again later")
        try:
            run = self._read_upload(path, name, map_)
            t0 = time.perf_counter()
            d = self.engine.diagnose(run).to_dict()
            took = time.perf_counter() - t0
        except PumpfdiError as exc:  # name the upload, not the temporary file
            _collect_leaked_files()
            raise type(exc)(str(exc).replace(str(path), name)) from None
        finally:
            self._upload_slot.release()
        now = time.time()
        cands = d.get("candidates") or []
        top = cands[0] if cands else {}
        sev = top.get("severity")
        rec = DiagnosisRecord(
            monitor=self.config.name,
            kind="upload",
            state=str(d.get("state")),
            report={
                "diagnosis": d,
                "upload": {"name": name, "bytes": path.stat().st_size, "diagnosis_s": took},
            },
            created_s=now,
            top_fault=top.get("fault"),
            severity=sev[0] if isinstance(sev, list) else sev,
            confidence=top.get("probability"),
            latency_s=took,
            source=f"upload:{name}",
        )
        did = None
        stored_error = None
        if self.store is not None:
            try:
                did = self.store.add_diagnosis(rec)
            except StoreError as exc:
                stored_error = str(exc)
        return {
            "id": did,
            "stored": did is not None,
            "store_error": stored_error,
            "name": name,
            "diagnosis": d,
        }

    def _read_upload(self, path: Path, name: str, map_: str | None) -> Any:
        from pumpfdi.replay import read_log
        from pumpfdi.run import Run

        low = name.lower()
        if low.endswith(".parquet") and map_ is None:
            return Run.read_parquet(path)
        chosen = map_
        if chosen is None:
            if low.endswith(".mcap"):
                chosen = "pumpfdi-mcap-run"
            elif low.removesuffix(".gz").endswith((".asc", ".blf", ".log", ".trc", ".mf4")):
                chosen = self.config.channel_map or "eha-can-example"
            else:
                raise InputError(f"{name}: pass ?map=MAP to read this file as a log")
        return read_log(path, chosen, dbc=self.config.dbc)


# ---------------------------------------------------------------------------------- the app


def _parse_time(value: str | None, name: str) -> float | None:
    if value is None or value == "":
        return None
    try:
        return float(value)
    except ValueError:
        pass
    try:
        text = value.replace("Z", "+00:00")
        dt = datetime.fromisoformat(text)
    except ValueError:
        raise InputError(
            f"{name}: {value!r} is neither Unix seconds nor an ISO 8601 time"
        ) from None
    if dt.tzinfo is None:
        from datetime import UTC

        dt = dt.replace(tzinfo=UTC)
    return dt.timestamp()


def _safe_name(raw: str | None) -> str:
    """The base name of an uploaded file (no folders; the suffixes decide the reader)."""
    if not raw:
        raise InputError("upload: no file name (pass ?filename=run.blf or a multipart file)")
    name = Path(raw.replace("\\", "/")).name
    if not name or name in (".", ".."):
        raise InputError(f"upload: {raw!r} is not a file name")
    low = name.lower()
    if not low.endswith(UPLOAD_SUFFIXES):
        raise InputError(
            f"upload: {name}: not a log file suffix (accepted: {', '.join(UPLOAD_SUFFIXES)})"
        )
    return name[-120:]


class _TooLarge(Exception):
    pass


def create_app(
    config: ServiceConfig, *, service: DiagnosisService | None = None, start: bool = True
) -> Any:
    """The FastAPI app of one service (module docstring).

    Parameters
    ----------
    config : ServiceConfig
        The configuration.
    service : DiagnosisService or None
        A service to serve (default: one built from ``config``).
    start : bool
        Start the service with the app (its lifespan) and stop it at shutdown.

    Returns
    -------
    fastapi.FastAPI
        The app; ``app.state.service`` is the service.
    """
    from contextlib import asynccontextmanager

    from pumpfdi.service.page import PAGE

    svc = service or DiagnosisService(config)

    @asynccontextmanager
    async def lifespan(app: Any) -> Any:
        if start:
            svc.start()
        try:
            yield
        finally:
            if start:
                await run_in_threadpool(svc.stop)

    app = FastAPI(
        title="pumpfdi health monitor",
        version=__version__,
        description="Model-based fault detection and identification of an EHA pump: live "
        "state, diagnosis history, log upload, Prometheus metrics.",
        lifespan=lifespan,
    )
    app.state.service = svc
    token = config.token

    def auth(request: Request) -> None:
        if token is None:
            return
        got = request.headers.get("authorization", "")
        scheme, _, value = got.partition(" ")
        if scheme.lower() != "bearer" or not hmac.compare_digest(value.strip(), token):
            raise HTTPException(
                401, "missing or wrong bearer token", headers={"WWW-Authenticate": "Bearer"}
            )

    protected = [Depends(auth)]

    @app.exception_handler(PumpfdiError)
    async def _pumpfdi_error(request: Request, exc: PumpfdiError) -> JSONResponse:
        status = 503 if isinstance(exc, StoreError) else 422
        return JSONResponse({"error": str(exc)}, status_code=status)

    @app.exception_handler(HTTPException)
    async def _http_error(request: Request, exc: HTTPException) -> JSONResponse:
        return JSONResponse(
            {"error": str(exc.detail)},
            status_code=exc.status_code,
            headers=getattr(exc, "headers", None),
        )

    @app.exception_handler(Exception)
    async def _internal(request: Request, exc: Exception) -> JSONResponse:
        log.exception("request failed", extra={"path": request.url.path})
        return JSONResponse({"error": f"internal error ({one_line(exc)})"}, status_code=500)

    @app.get("/healthz", tags=["operations"], summary="Liveness")
    async def healthz() -> dict[str, Any]:
        return {"status": "ok", "uptime_s": time.time() - svc.started_s, "version": __version__}

    @app.get("/readyz", tags=["operations"], summary="Readiness: library, source, data, store")
    def readyz() -> JSONResponse:
        ok, checks = svc.readiness()
        return JSONResponse({"ready": ok, "checks": checks}, status_code=200 if ok else 503)

    @app.get(
        "/v1/state",
        tags=["health"],
        dependencies=protected,
        summary="Current health state, counters and trends",
    )
    async def state() -> Response:
        # the document is rebuilt at most every STATE_CACHE_S (a few ms, under the monitor's
        # short locks): served from the event loop without a thread hop
        return Response(svc.state_json(), media_type="application/json")

    @app.get(
        "/v1/diagnoses",
        tags=["health"],
        dependencies=protected,
        summary="Diagnosis history, newest first (paged)",
    )
    def diagnoses(
        request: Request,
        limit: int = Query(50, ge=1, le=MAX_PAGE),
        before_id: int | None = Query(None, ge=1, description="next page: rows older than this id"),
        since: str | None = Query(None, description="ISO 8601 or Unix seconds (wall clock)"),
        until: str | None = Query(None, description="ISO 8601 or Unix seconds (wall clock)"),
        state: str | None = Query(None, pattern="^(healthy|faulty|unknown|error)$"),
        kind: str | None = Query(None, pattern="^(window|upload)$"),
    ) -> JSONResponse:
        if svc.store is None:
            return JSONResponse(
                {"items": [], "next": None, "total": 0, "note": "no database configured (--db)"}
            )
        since_s, until_s = _parse_time(since, "since"), _parse_time(until, "until")
        filters: dict[str, Any] = {
            "since_s": since_s,
            "until_s": until_s,
            "state": state,
            "kind": kind,
        }
        rows = svc.store.list_diagnoses(limit=limit, before_id=before_id, **filters)
        for r in rows:
            r["time_utc"] = utc_text(r["created_s"])
            r["href"] = f"/v1/diagnoses/{r['id']}"
        nxt = None
        if len(rows) == limit:
            q = dict(request.query_params)
            q["before_id"] = str(rows[-1]["id"])
            from urllib.parse import urlencode

            nxt = f"/v1/diagnoses?{urlencode(q)}"
        total = svc.store.count_diagnoses(**filters)
        return JSONResponse(_jsonable({"items": rows, "next": nxt, "total": total}))

    @app.get(
        "/v1/diagnoses/{diagnosis_id}",
        tags=["health"],
        dependencies=protected,
        summary="One diagnosis with its report",
    )
    def diagnosis(diagnosis_id: int) -> JSONResponse:
        if svc.store is None:
            raise HTTPException(404, "no database configured (--db)")
        row = svc.store.get_diagnosis(diagnosis_id)
        if row is None:
            raise HTTPException(404, f"no diagnosis {diagnosis_id}")
        row["time_utc"] = utc_text(row["created_s"])
        return JSONResponse(_jsonable(row))

    @app.post(
        "/v1/diagnose",
        tags=["health"],
        dependencies=protected,
        summary="Upload a log (raw body + ?filename=, or multipart 'file'); get its diagnosis",
    )
    async def diagnose(
        request: Request,
        filename: str | None = Query(None, description="name of a raw-body upload: run.blf"),
        map: str | None = Query(None, description="channel map (default by file type)"),
    ) -> JSONResponse:
        limit = config.max_upload_bytes
        ctype = request.headers.get("content-type", "")
        multipart = ctype.startswith("multipart/form-data")
        cap = limit + (MULTIPART_SLACK if multipart else 0)
        cl = request.headers.get("content-length")
        if cl is not None and cl.isdigit() and int(cl) > cap:
            svc.metrics.upload("too_large")
            return _too_large(limit)
        with tempfile.TemporaryDirectory(prefix="pumpfdi-upload-") as tmp:
            body = Path(tmp) / "body"
            try:
                total = await _receive(request, body, cap)
            except _TooLarge:
                svc.metrics.upload("too_large")
                return _too_large(limit)
            if total == 0:
                svc.metrics.upload("rejected")
                raise HTTPException(400, "upload: empty body")
            try:
                if multipart:
                    name, path = _multipart_file(body, ctype, Path(tmp))
                else:
                    name = _safe_name(filename)
                    path = body.rename(Path(tmp) / name)
                if path.stat().st_size > limit:
                    svc.metrics.upload("too_large")
                    return _too_large(limit)
                result = await run_in_threadpool(svc.diagnose_file, path, name, map)
            except PumpfdiError as exc:
                svc.metrics.upload("rejected")
                return JSONResponse({"error": str(exc)}, status_code=422)
            except TimeoutError as exc:
                svc.metrics.upload("busy")
                return JSONResponse({"error": str(exc)}, status_code=503)
        svc.metrics.upload("ok")
        return JSONResponse(_jsonable(result))

    @app.get("/metrics", tags=["operations"], dependencies=protected, summary="Prometheus metrics")
    def metrics() -> Response:
        from prometheus_client import CONTENT_TYPE_LATEST

        return Response(svc.metrics.render(), media_type=CONTENT_TYPE_LATEST)

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def page() -> HTMLResponse:
        return HTMLResponse(PAGE)

    return app


def _too_large(limit: int) -> JSONResponse:
    return JSONResponse(
        {"error": f"upload larger than {limit} bytes (--max-upload-mb)"}, status_code=413
    )


async def _receive(request: Any, path: Path, cap: int) -> int:
    """Stream the request body to ``path``; :class:`_TooLarge` past ``cap`` bytes."""
    total = 0
    with path.open("wb") as fh:
        async for chunk in request.stream():
            total += len(chunk)
            if total > cap:
                raise _TooLarge
            fh.write(chunk)
    return total


def _multipart_file(body: Path, content_type: str, folder: Path) -> tuple[str, Path]:
    """The ``file`` part of a multipart body, written beside it under its own name."""
    from python_multipart import FormParser
    from python_multipart.multipart import parse_options_header

    _, params = parse_options_header(content_type)
    boundary = params.get(b"boundary")
    if not boundary:
        raise InputError("upload: multipart body without a boundary")
    files: list[Any] = []
    parser = FormParser(
        "multipart/form-data",
        lambda f: None,
        files.append,
        boundary=boundary,
        config={"MAX_MEMORY_FILE_SIZE": 1 << 20, "UPLOAD_DIR": str(folder)},
    )
    try:
        with body.open("rb") as fh:
            while chunk := fh.read(1 << 16):
                parser.write(chunk)
        parser.finalize()
    except Exception as exc:  # python-multipart raises its own parse errors
        raise InputError(f"upload: not a valid multipart body ({one_line(exc)})") from None
    picked = [f for f in files if (f.field_name or b"") in (b"file", b"log")] or files
    if not picked:
        raise InputError("upload: the multipart body has no file part (field 'file')")
    f = picked[0]
    name = _safe_name((f.file_name or b"").decode("utf-8", "replace"))
    out = folder / name
    fo = f.file_object
    fo.seek(0)
    with out.open("wb") as dst:
        while chunk := fo.read(1 << 16):
            dst.write(chunk)
    f.close()
    return name, out


def _collect_leaked_files() -> None:
    """Close files a failed log reader left open, now and quietly.

    python-can's readers open the file in their constructor and do not close it when the
    header is bad; left to the garbage collector, each such upload would later print a
    ResourceWarning from an unrelated place.
    """
    import gc
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        gc.collect()


def _jsonable(value: Any) -> Any:
    """NaN/inf as ``None``; numpy scalars as Python numbers (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    item = getattr(value, "item", None)
    if callable(item) and type(value).__module__ == "numpy":
        return _jsonable(item())
    return value


def check_config(config: ServiceConfig) -> None:
    """Fail early (one line) on a configuration the service cannot run with."""
    if config.source and config.source.startswith("mcap-dir:"):
        p = Path(config.source.partition(":")[2])
        if not p.is_dir():
            raise ConfigError(f"--source {config.source}: not a folder")
