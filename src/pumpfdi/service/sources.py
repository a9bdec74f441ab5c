"""Where a service's data come from: a live CAN bus, a folder of MCAP files, a replayed log.

Source specs (``pumpfdi serve --source``):

``can:INTERFACE:CHANNEL``
    A live bus through python-can (``can:virtual:NAME`` for tests and simulations,
    ``can:socketcan:can0`` in the field; any python-can interface name works). A watchdog
    thread receives frames and feeds them to the Monitor; a bus error (the interface going
    down, the adapter unplugged) closes the bus and reconnects with exponential back-off
    (``reconnects`` counts them); a bus silent for ``silence_s`` is reopened too (some
    adapters stall without an error).
``mcap-dir:PATH``
    A folder watched for new ``*.mcap`` files (polled every ``poll_s``). A file is taken once
    its size has been stable for one poll and it ends with the MCAP magic (a recorder still
    writing it has neither); it is replayed through the channel map in bounded memory
    (:func:`pumpfdi.replay.replay_to_parquet`) and fed to the Monitor; each file is one
    recording, so its open window is closed at its end. Taken files are recorded in the store
    (a restart does not take them again); a file that cannot be read is recorded with its
    one-line reason and skipped.
``replay:LOG``
    A log replayed at real time (``speed`` 1, or a factor) or as fast as possible
    (``speed`` ``None``). CAN logs are replayed frame by frame through the live decoder (the
    same path as a bus); other logs (MCAP, MDF, tables) through the replay layer.

Every source reports ``status()``: ``state`` (``starting``, ``up``, ``down``, ``finished``,
``stopped``), the last error line, counters.
"""

from __future__ import annotations

import logging
import math
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from pumpfdi.errors import ConfigError, PumpfdiError, one_line

log = logging.getLogger(__name__)

#: CAN log suffixes replayed frame by frame (the rest go through the replay layer).
CAN_SUFFIXES: Final = (".asc", ".blf", ".log", ".trc", ".mf4", ".csv")
#: MCAP file magic (first and last 8 bytes of a complete file).
MCAP_MAGIC: Final = b"\x89MCAP0\r\n"


@dataclass(frozen=True)
class SourceSpec:
    """A parsed ``--source``."""

    kind: str  # "can", "mcap-dir", "replay" or "none"
    interface: str = ""
    channel: str = ""
    path: str = ""

    def text(self) -> str:
        """The spec as given (``can:virtual:x``)."""
        if self.kind == "can":
            return f"can:{self.interface}:{self.channel}"
        if self.kind == "none":
            return "none"
        return f"{self.kind}:{self.path}"


def parse_source(text: str | None) -> SourceSpec:
    """Parse a ``--source`` spec (module docstring).

    Raises
    ------
    ConfigError
        One line naming ``--source`` and the accepted forms.

    Examples
    --------
    >>> parse_source("can:socketcan:can0")
    SourceSpec(kind='can', interface='socketcan', channel='can0', path='')
    >>> parse_source("mcap-dir:/data/logs").path
    '/data/logs'
    """
    forms = "can:INTERFACE:CHANNEL, mcap-dir:PATH, replay:LOG or none"
    if text is None or text == "none":
        return SourceSpec("none")
    kind, sep, rest = text.partition(":")
    if not sep or not rest:
        raise ConfigError(f"--source: {text!r} is not one of {forms}")
    if kind == "can":
        iface, sep2, chan = rest.partition(":")
        if not sep2 or not iface or not chan:
            raise ConfigError(f"--source: {text!r}: a CAN source is can:INTERFACE:CHANNEL")
        return SourceSpec("can", interface=iface, channel=chan)
    if kind in ("mcap-dir", "replay"):
        return SourceSpec(kind, path=rest)
    raise ConfigError(f"--source: {text!r} is not one of {forms}")


class Source:
    """Base: a thread feeding a Monitor, with a status."""

    name = "source"

    def __init__(self) -> None:
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()
        self._status: dict[str, Any] = {"state": "starting", "error": None, "since_s": time.time()}

    def _set(self, **kw: Any) -> None:
        with self._lock:
            if "state" in kw and kw["state"] != self._status.get("state"):
                kw.setdefault("since_s", time.time())
            self._status.update(kw)

    def _inc(self, key: str, n: int = 1) -> None:
        with self._lock:
            self._status[key] = int(self._status.get(key, 0)) + n

    def status(self) -> dict[str, Any]:
        """A snapshot of the state and counters."""
        with self._lock:
            return {"source": self.name, **self._status}

    def start(self, monitor: Any) -> None:
        """Start feeding ``monitor`` on a thread of its own."""
        self.monitor = monitor
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._guarded, name=f"pumpfdi-src-{self.name}", daemon=True
        )
        self._thread.start()

    def _guarded(self) -> None:
        try:
            self._run()
        except Exception as exc:  # a source thread reports, never dies silently
            log.exception("source failed", extra={"source": self.name})
            self._set(state="down", error=one_line(exc))

    def _run(self) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def stop(self, timeout_s: float = 10.0) -> None:
        """Stop the thread (and close what it opened)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None
        if self.status()["state"] != "finished":
            self._set(state="stopped")

    def wait_finished(self, timeout_s: float) -> bool:
        """Wait for a finite source (a replay) to finish; whether it did."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            state = str(self.status()["state"])
            if state in ("finished", "down"):
                return state == "finished"
            time.sleep(0.05)
        return False


# ------------------------------------------------------------------------------------ CAN bus


def _open_bus(interface: str, channel: str, **kw: Any) -> Any:
    import can

    if interface == "virtual":
        kw.setdefault("rx_queue_size", 200_000)  # bounded: a stalled reader drops, not swells
    return can.Bus(interface=interface, channel=channel, **kw)


class CanSource(Source):
    """A live CAN bus with a reconnecting watchdog (module docstring).

    Parameters
    ----------
    interface, channel : str
        python-can interface and channel.
    bus_factory : callable or None
        ``() -> can.BusABC``; default ``can.Bus(interface=..., channel=...)``.
    recv_timeout_s : float
        Receive timeout of one ``recv`` call. [s]
    backoff_s : tuple of float
        First and longest wait between reconnection attempts. [s]
    silence_s : float or None
        Reopen the bus after this long without a frame (``None``: never). [s]
    """

    def __init__(
        self,
        interface: str,
        channel: str,
        *,
        bus_factory: Callable[[], Any] | None = None,
        recv_timeout_s: float = 0.2,
        backoff_s: tuple[float, float] = (0.2, 10.0),
        silence_s: float | None = 30.0,
    ) -> None:
        super().__init__()
        self.name = f"can:{interface}:{channel}"
        self.factory = bus_factory or (lambda: _open_bus(interface, channel))
        self.recv_timeout_s = recv_timeout_s
        self.backoff_s = backoff_s
        self.silence_s = silence_s
        self._set(frames=0, reconnects=0, bus_errors=0, connect_errors=0)

    def _run(self) -> None:
        import can

        wait = self.backoff_s[0]
        first = True
        while not self._stop.is_set():
            try:
                bus = self.factory()
            except (can.CanError, OSError, ValueError, ImportError) as exc:
                self._inc("connect_errors")
                self._set(state="down", error=f"cannot open {self.name} ({one_line(exc)})")
                log.warning(
                    "bus not available", extra={"source": self.name, "error": one_line(exc)}
                )
                self._stop.wait(wait)
                wait = min(wait * 2.0, self.backoff_s[1])
                continue
            if not first:
                self._inc("reconnects")
            first = False
            wait = self.backoff_s[0]
            self._set(state="up", error=None)
            log.info("bus up", extra={"source": self.name})
            try:
                self._receive(bus)
            except (can.CanError, OSError, ValueError) as exc:
                self._inc("bus_errors")
                self._set(state="down", error=f"{self.name}: {one_line(exc)}")
                log.warning(
                    "bus error, reconnecting", extra={"source": self.name, "error": one_line(exc)}
                )
                self._stop.wait(wait)
            finally:
                try:
                    bus.shutdown()
                except Exception as exc:  # a broken bus may fail to close: already gone
                    log.debug("bus shutdown failed: %s", one_line(exc))
        self._set(state="stopped")

    def _receive(self, bus: Any) -> None:
        feed = self.monitor.feed_frame
        n = 0
        last_frame = time.monotonic()
        recv = bus.recv
        while not self._stop.is_set():
            msg = recv(self.recv_timeout_s)
            if msg is None:
                if self.silence_s is not None and time.monotonic() - last_frame > self.silence_s:
                    self._set(state="down", error=f"{self.name}: silent for {self.silence_s:g} s")
                    return  # reopened by the caller
                continue
            last_frame = time.monotonic()
            feed(msg)
            n += 1
            if n >= 1024:
                self._inc("frames", n)
                n = 0
        self._inc("frames", n)


# ------------------------------------------------------------------------------------ files


def _feed_run_file(
    monitor: Any, parquet: Path, offset_s: float, pace: _Pace | None, stop: threading.Event
) -> int:
    """Feed a Parquet Run written by the replay layer in record batches; samples fed."""
    import pyarrow.parquet as pq

    n = 0
    pf = pq.ParquetFile(parquet)
    for batch in pf.iter_batches(batch_size=4096):
        if stop.is_set():
            break
        cols = {
            name: batch.column(name).to_numpy(zero_copy_only=False).astype(np.float64)
            for name in batch.schema.names
            if not name.startswith("truth:")
        }
        t = cols.pop("time_s") + offset_s
        if pace is not None and t.size:
            pace.wait(float(t[0]), stop)
        monitor.feed_arrays(t, cols)
        n += int(t.size)
    return n


class _Pace:
    """Real-time pacing: wall clock follows log time divided by ``speed``."""

    def __init__(self, speed: float) -> None:
        self.speed = speed
        self.t0_log: float | None = None
        self.t0_wall = 0.0

    def wait(self, t_log: float, stop: threading.Event) -> None:
        if self.t0_log is None:
            self.t0_log, self.t0_wall = t_log, time.monotonic()
            return
        ahead = self.t0_wall + (t_log - self.t0_log) / self.speed - time.monotonic()
        if ahead > 0.002:
            stop.wait(ahead)


def _replay_file(path: Path, channel_map: Any, dbc: Any, out: Path) -> dict[str, Any]:
    """Replay one log to a Parquet Run (bounded memory); its metadata."""
    import json

    import pyarrow.parquet as pq

    from pumpfdi.replay import replay_to_parquet

    replay_to_parquet(path, channel_map, out, dbc=dbc)
    raw = (pq.read_schema(out).metadata or {}).get(b"pumpfdi")
    meta: dict[str, Any] = json.loads(raw) if raw else {}
    return meta


class McapDirSource(Source):
    """A folder of MCAP files taken as they appear (module docstring).

    Parameters
    ----------
    folder : path
        The folder.
    channel_map : ChannelMap, path or str
        Map of the MCAP topics (e.g. ``pumpfdi-mcap-run``).
    store : Store or None
        Records the files taken (per monitor name).
    poll_s : float
        Folder poll interval. [s]
    """

    def __init__(
        self, folder: str | Path, channel_map: Any, *, store: Any = None, poll_s: float = 1.0
    ) -> None:
        super().__init__()
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise ConfigError(f"--source mcap-dir:{folder}: not a folder")
        self.name = f"mcap-dir:{self.folder}"
        self.map = channel_map
        self.store = store
        self.poll_s = poll_s
        self._set(files_done=0, files_failed=0, samples=0, waiting=[])

    def _seen(self) -> dict[str, tuple[int, float, str]]:
        if self.store is None:
            return getattr(self, "_mem_seen", {})
        try:
            out: dict[str, tuple[int, float, str]] = self.store.seen_files(self.monitor.name)
            return out
        except PumpfdiError as exc:
            self._set(error=str(exc))
            return getattr(self, "_mem_seen", {})

    def _mark(self, path: Path, size: int, mtime: float, status: str) -> None:
        mem = getattr(self, "_mem_seen", {})
        mem[str(path)] = (size, mtime, status)
        self._mem_seen = mem
        if self.store is not None:
            try:
                self.store.mark_file(self.monitor.name, str(path), size, mtime, status)
            except PumpfdiError as exc:
                self._set(error=str(exc))

    def _run(self) -> None:
        sizes: dict[str, int] = {}
        self._set(state="up")
        while not self._stop.is_set():
            seen = self._seen()
            waiting = []
            try:
                files = sorted(
                    self.folder.glob("*.mcap"), key=lambda p: (p.stat().st_mtime, p.name)
                )
            except OSError as exc:
                self._set(state="down", error=f"{self.folder}: {exc.strerror or exc}")
                self._stop.wait(self.poll_s)
                continue
            self._set(state="up")
            for p in files:
                if self._stop.is_set():
                    break
                try:
                    st = p.stat()
                except OSError:
                    continue
                prev = seen.get(str(p))
                if prev is not None and prev[0] == st.st_size and prev[1] == st.st_mtime:
                    continue
                if sizes.get(str(p)) != st.st_size or not _complete_mcap(p):
                    sizes[str(p)] = st.st_size
                    waiting.append(p.name)
                    continue
                self._take(p, st.st_size, st.st_mtime)
            self._set(waiting=waiting)
            self._stop.wait(self.poll_s)
        self._set(state="stopped")

    def _take(self, p: Path, size: int, mtime: float) -> None:
        with tempfile.TemporaryDirectory(prefix="pumpfdi-mcap-") as tmp:
            out = Path(tmp) / "run.parquet"
            try:
                meta = _replay_file(p, self.map, None, out)
                offset = float(meta.get("start_time_s") or 0.0)
                n = _feed_run_file(self.monitor, out, offset, None, self._stop)
                self.monitor.flush()
            except PumpfdiError as exc:
                self._mark(p, size, mtime, f"failed: {exc}")
                self._set(error=f"{p.name}: {exc}")
                self._inc("files_failed")
                log.warning("MCAP file not taken", extra={"file": str(p), "error": str(exc)})
                return
        self._mark(p, size, mtime, "done")
        self._inc("samples", n)
        self._inc("files_done")
        log.info("MCAP file taken", extra={"file": str(p), "samples": n})


def _complete_mcap(p: Path) -> bool:
    """Whether a file starts and ends with the MCAP magic (a finished recording)."""
    try:
        with p.open("rb") as fh:
            head = fh.read(8)
            fh.seek(-8, 2)
            tail = fh.read(8)
    except OSError:
        return False
    return head == MCAP_MAGIC and tail == MCAP_MAGIC


class ReplaySource(Source):
    """A log replayed into the Monitor (module docstring).

    Parameters
    ----------
    path : path
        The log.
    channel_map : ChannelMap, path or str
        Its map (CAN logs: the Monitor's decoder uses the same map).
    dbc : path or None
        CAN database of a non-frame replay.
    speed : float or None
        Replay speed factor (1 = real time); ``None``: as fast as possible. [-]
    """

    def __init__(
        self, path: str | Path, channel_map: Any, *, dbc: Any = None, speed: float | None = 1.0
    ) -> None:
        super().__init__()
        self.path = Path(path)
        if not self.path.is_file():
            raise ConfigError(f"--source replay:{path}: no such file")
        if speed is not None and not (math.isfinite(speed) and speed > 0):
            raise ConfigError(f"--replay-speed: {speed!r} must be a positive number or 'max'")
        self.name = f"replay:{self.path.name}"
        self.map = channel_map
        self.dbc = dbc
        self.speed = speed
        self._set(frames=0, samples=0)

    def is_frames(self) -> bool:
        """Whether the log is replayed frame by frame (a CAN log)."""
        name = self.path.name.lower().removesuffix(".gz")
        return bool(any(name.endswith(s) for s in CAN_SUFFIXES))

    def _run(self) -> None:
        self._set(state="up")
        pace = _Pace(self.speed) if self.speed is not None else None
        try:
            if self.is_frames():
                self._frames(pace)
            else:
                with tempfile.TemporaryDirectory(prefix="pumpfdi-replay-") as tmp:
                    out = Path(tmp) / "run.parquet"
                    meta = _replay_file(self.path, self.map, self.dbc, out)
                    n = _feed_run_file(
                        self.monitor, out, float(meta.get("start_time_s") or 0.0), pace, self._stop
                    )
                    self._inc("samples", n)
        except PumpfdiError as exc:
            self._set(state="down", error=str(exc))
            log.error("replay failed", extra={"source": self.name, "error": str(exc)})
            return
        if not self._stop.is_set():
            self.monitor.flush()
            self._set(state="finished")
            log.info("replay finished", extra={"source": self.name})

    def _frames(self, pace: _Pace | None) -> None:
        from pumpfdi.replay.can_io import iter_frames, open_can_log

        feed = self.monitor.feed_frame
        n = 0
        with open_can_log(self.path) as reader:
            frames: Iterator[Any] = iter_frames(reader, self.path)
            for msg in frames:
                if self._stop.is_set():
                    break
                if pace is not None and not n % 64:
                    pace.wait(float(msg.timestamp), self._stop)
                feed(msg)
                n += 1
                if not n % 4096:
                    self._inc("frames", 4096)
        self._inc("frames", n % 4096)


class NoSource(Source):
    """No live data: the service answers uploads and serves its history."""

    name = "none"

    def start(self, monitor: Any) -> None:
        """Nothing to start."""
        self.monitor = monitor
        self._set(state="finished")
