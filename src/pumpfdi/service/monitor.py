"""``pumpfdi.Monitor``: the embeddable streaming health monitor.

Feed it samples (:meth:`Monitor.feed`, :meth:`Monitor.feed_arrays`, :meth:`Monitor.feed_run`)
or raw CAN frames (:meth:`Monitor.feed_frame`); it windows them (:mod:`.windows`: by detected
test phases such as the pre-flight profile, or by time), runs the diagnosis of its library on
each window (:class:`~.engine.DiagnosisEngine`: indicators, EKF and classifier, the model
fitted once), keeps the health trends (:mod:`.health`, :mod:`.trend`), stores every result
(:mod:`.store`) and emits a :class:`~.state.HealthState` per window to its subscribers.

Threads: the feeding thread(s) only decode, check and buffer (under one input lock, so several
producers may feed concurrently); one worker thread per Monitor diagnoses closed windows,
stores them and notifies subscribers. Windows wait in a bounded queue (``max_pending``):
when the worker cannot keep up the oldest waiting window is dropped and counted
(``windows_dropped``), so memory stays bounded whatever the input rate; nothing blocks the
receiving thread. A result that cannot be stored (full disk, database down) is kept in a
bounded retry queue and written when the store works again (``store_errors``,
``unsaved``). No globals: every Monitor has its own state, counters and threads.

Resuming: with a store, :meth:`Monitor.start` reloads the window sequence, the usage count,
the last state and the health history of its ``name``, so a stopped or killed monitor
continues where its last committed window left it (a window still open at the stop is lost:
its samples were never diagnosed).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError, PumpfdiError, one_line
from pumpfdi.service.engine import DiagnosisEngine
from pumpfdi.service.health import HealthHistory, IndexRule, default_rules, health_indices
from pumpfdi.service.state import HealthState
from pumpfdi.service.store import DiagnosisRecord, Store, StoreError
from pumpfdi.service.validate import screen
from pumpfdi.service.windows import Window, Windower, WindowSpec, window_run

log = logging.getLogger(__name__)
Array = npt.NDArray[np.float64]

#: Frames queued before the feeding thread decodes a batch. [-]
DRAIN_FRAMES: Final = 512
#: The worker's tick: decode what is queued, close idle windows, retry unsaved results. [s]
TICK_S: Final = 0.2
#: Latencies kept for the state's percentiles. [-]
LATENCIES: Final = 1000
#: Results kept for a retry while the store fails. [-]
MAX_UNSAVED: Final = 1000
#: A source time stamp above this is taken as Unix time for the trends' time axis. [s]
ABSOLUTE_CLOCK_S: Final = 1e8
#: Version of the persisted monitor state.
STATE_VERSION: Final = 1


class Monitor:
    """Streaming health monitor of one pump (module docstring).

    Parameters
    ----------
    library : Library, path, str or DiagnosisEngine
        The diagnosis library (folder, shipped name, object) or an engine (any object with
        the :class:`~.engine.DiagnosisEngine` interface).
    channel_map : ChannelMap, path, str or None
        Channel map of raw CAN frames (shipped id such as ``"eha-can-example"``); needed only
        for :meth:`feed_frame`.
    dbc : path or None
        CAN database; default the map's ``meta.dbc``.
    pump : ParameterSet, str or None
        Healthy pump; default the library's.
    windows : {"profile", "time"} or WindowSpec
        ``profile``: windows follow the library's test profile, detected on the shaft speed;
        ``time``: consecutive windows of ``window_s``.
    window_s : float or None
        Window length of ``time`` windows (default the profile's duration). [s]
    rate_hz : float or None
        Sample rate of the window Runs; default the library's. [Hz]
    options : DiagnosisOptions or None
        Diagnosis rates and choices.
    store : Store, str or None
        A store or database URL (``None``: nothing persisted).
    name : str
        Monitor name in the store (one per pump).
    max_pending : int
        Closed windows waiting for the worker at most. [-]
    thresholds : mapping or None
        Maintenance threshold per health index (``{"severity:<fault>": 0.8}``). [-]
    laws : mapping or None
        Drift law per health index, overriding the fault files'.
    coverage : float
        Prognosis interval coverage. [-]
    idle_close_s : float
        Without input for this long, a window that is complete is diagnosed. [s]
    backpressure : bool
        When ``max_pending`` windows wait, block the feeding thread until one is taken
        (a log or file source: nothing is lost) instead of dropping the oldest (a live bus:
        the receiving thread never waits).

    Examples
    --------
    >>> import pumpfdi  # doctest: +SKIP
    >>> with pumpfdi.Monitor("eha-mbd7-diagnosis", "eha-can-example") as mon:  # doctest: +SKIP
    ...     mon.subscribe(lambda s: print(s.state, s.top_fault))
    ...     for msg in bus:
    ...         mon.feed_frame(msg)
    """

    def __init__(
        self,
        library: Any,
        channel_map: Any = None,
        *,
        dbc: Any = None,
        pump: Any = None,
        windows: str | WindowSpec = "profile",
        window_s: float | None = None,
        rate_hz: float | None = None,
        options: Any = None,
        store: Store | str | None = None,
        name: str = "monitor",
        max_pending: int = 4,
        thresholds: Mapping[str, float] | None = None,
        laws: Mapping[str, str] | None = None,
        coverage: float = 0.9,
        idle_close_s: float = 2.0,
        backpressure: bool = False,
    ) -> None:
        if not name or len(name) > 64:
            raise ConfigError(f"--name: {name!r} must be 1 to 64 characters")
        if not (isinstance(max_pending, int) and max_pending >= 1):
            raise ConfigError(f"max_pending: {max_pending!r} must be an integer >= 1")
        self.name = name
        prepared = hasattr(library, "diagnose") and hasattr(library, "prepare")
        self.engine: Any = library if prepared else DiagnosisEngine(library, pump, options)
        self.rate_hz = float(rate_hz) if rate_hz else self.engine.rate_hz
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0):
            raise ConfigError(f"--rate-hz: {rate_hz!r} must be a positive number")
        if isinstance(windows, WindowSpec):
            spec = windows
        elif windows == "profile":
            spec = WindowSpec.from_profile(self.engine.profile)
        elif windows == "time":
            d = window_s or float(self.engine.profile.get("duration_s") or 0.0)
            if not d:
                raise ConfigError("--window-s: time windows need a length")
            spec = WindowSpec.fixed(d)
        else:
            raise ConfigError(f"--windows: {windows!r} is not 'profile' or 'time'")
        self.spec = spec
        self.decoder: Any = None
        if channel_map is not None:
            self.decoder = _frame_decoder(channel_map, dbc)
        self.windower = Windower(spec)
        self.store = Store(store) if isinstance(store, str) else store
        rules = default_rules(self.engine.fault_laws())
        for k, law in (laws or {}).items():
            rules[k] = IndexRule(law, rules.get(k, IndexRule("linear", None)).threshold)
        for k, thr in (thresholds or {}).items():
            rules[k] = IndexRule(rules.get(k, IndexRule("linear", None)).law, float(thr))
        self.history = HealthHistory(rules, coverage)
        self.idle_close_s = float(idle_close_s)
        self.backpressure = bool(backpressure)
        # input side (receiving threads, under _in_lock)
        self._in_lock = threading.Lock()
        self._frames_since_drain = 0
        self._last_input_wall = math.nan
        self._last_frame_wall = math.nan
        self._input_counts: dict[str, int] = {
            "samples_in": 0,
            "out_of_range": 0,
            "nan": 0,
            "unknown_channel": 0,
        }
        self._unknown_channels: dict[str, int] = {}
        # windows waiting for the worker
        self._cv = threading.Condition()
        self._pending: deque[Window] = deque()
        self.max_pending = max_pending
        self._busy = False
        # output side (worker, under _state_lock)
        self._state_lock = threading.Lock()
        self._out: dict[str, int] = {
            "windows_closed": 0,
            "windows_diagnosed": 0,
            "windows_failed": 0,
            "windows_dropped": 0,
            "store_errors": 0,
            "unsaved_dropped": 0,
        }
        self._by_state: dict[str, int] = {}
        self._latencies: deque[float] = deque(maxlen=LATENCIES)
        self._last: HealthState | None = None
        self._last_error: str | None = None
        self._store_error: str | None = None
        self._unsaved: deque[tuple[DiagnosisRecord, dict[str, float], int, float]] = deque()
        self._seq = 0
        self._flight = 0
        self._subscribers: list[Callable[[HealthState], None]] = []
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.started_s: float | None = None

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> Monitor:
        """Fit the model (once), resume from the store, start the worker; returns ``self``."""
        if self._thread is not None:
            return self
        self.engine.prepare()
        self._resume()
        self._stop.clear()
        self._thread = threading.Thread(target=self._work, name=f"pumpfdi-{self.name}", daemon=True)
        self._thread.start()
        self.started_s = time.time()
        return self

    def stop(self, timeout_s: float = 30.0, drain: bool = True) -> None:
        """Stop the worker after it has diagnosed the waiting windows (``drain``).

        Parameters
        ----------
        timeout_s : float
            Longest wait for the worker. [s]
        drain : bool
            Decode queued frames and diagnose waiting windows first.
        """
        if self._thread is None:
            return
        if drain:
            self._drain_input()
            self.wait_idle(timeout_s)
        self._stop.set()
        with self._cv:
            self._cv.notify_all()
        self._thread.join(timeout_s)
        self._thread = None

    def __enter__(self) -> Monitor:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def running(self) -> bool:
        """Whether the worker runs."""
        return self._thread is not None and self._thread.is_alive()

    def _resume(self) -> None:
        if self.store is None:
            return
        try:
            st = self.store.load_state(self.name)
            points = self.store.health_points(self.name, self.history.max_points)
        except StoreError as exc:
            self._store_error = str(exc)
            log.error("cannot resume from the store", extra={"error": str(exc)})
            return
        if st:
            with self._state_lock:
                self._seq = int(st.get("window_seq", 0))
                self._flight = int(st.get("flight", 0))
                last = st.get("last")
                if isinstance(last, dict):
                    try:
                        self._last = HealthState.from_dict(last)
                    except (TypeError, ValueError):
                        self._last = None
                for k, v in (st.get("by_state") or {}).items():
                    self._by_state[str(k)] = int(v)
        if points:
            self.history.extend(points)
        log.info(
            "monitor resumed",
            extra={"monitor": self.name, "window_seq": self._seq, "points": len(points)},
        )

    # ------------------------------------------------------------------ input
    def feed(self, time_s: float, values: Mapping[str, float]) -> None:
        """Feed one sample instant: ``{channel: SI value}`` at ``time_s``.

        Parameters
        ----------
        time_s : float
            Source time stamp. [s]
        values : mapping
            Canonical channel -> SI value (unknown channels are counted and ignored).
        """
        t = np.array([float(time_s)])
        self.feed_arrays(t, {k: np.array([float(v)]) for k, v in values.items()})

    def feed_arrays(self, time_s: npt.ArrayLike, columns: Mapping[str, npt.ArrayLike]) -> None:
        """Feed many samples sharing time stamps: ``{channel: values}`` over ``time_s``.

        Parameters
        ----------
        time_s : array_like
            Source time stamps. [s]
        columns : mapping
            Canonical channel -> SI values, one per time stamp.

        Raises
        ------
        InputError
            A column whose length differs from ``time_s`` (the caller's mistake, one line).
        """
        from pumpfdi.errors import InputError
        from pumpfdi.run import is_channel

        t = np.asarray(time_s, dtype=np.float64).ravel()
        batch: dict[str, tuple[Array, Array]] = {}
        with self._in_lock:
            for ch, vals in columns.items():
                if ch == "time_s":
                    continue
                v = np.asarray(vals, dtype=np.float64).ravel()
                if v.size != t.size:
                    raise InputError(f"feed: {ch}: {v.size} values for {t.size} time stamps")
                if not is_channel(ch):
                    self._input_counts["unknown_channel"] += int(v.size)
                    if ch in self._unknown_channels or len(self._unknown_channels) < 64:
                        self._unknown_channels[ch] = self._unknown_channels.get(ch, 0) + v.size
                    continue
                v, bad, nan = screen(ch, v)
                self._input_counts["out_of_range"] += bad
                self._input_counts["nan"] += nan
                batch[ch] = (t, v)
            self._input_counts["samples_in"] += int(t.size) * len(batch)
            self._last_input_wall = time.time()
            closed = self.windower.add(batch)
        self._enqueue(closed)

    def feed_run(self, run: Any, offset_s: float = 0.0, chunk: int = 2048) -> None:
        """Feed every sample of a Run (its clock shifted by ``offset_s``), in chunks.

        Parameters
        ----------
        run : Run
            The run.
        offset_s : float
            Added to ``time_s``. [s]
        chunk : int
            Samples per batch. [-]
        """
        t = run.time_s + float(offset_s)
        cols = {c: run[c] for c in run.channels}
        for i in range(0, t.size, chunk):
            self.feed_arrays(t[i : i + chunk], {c: v[i : i + chunk] for c, v in cols.items()})

    def feed_frame(self, msg: Any) -> None:
        """Feed one raw CAN frame (a ``can.Message``, or a tuple ``(time_s, id, data)`` /
        ``(time_s, id, data, is_extended)``).

        Raises
        ------
        ConfigError
            The monitor has no channel map (one line).
        """
        dec = self.decoder
        if dec is None:
            raise ConfigError("feed_frame: this Monitor was made without a channel map")
        with self._in_lock:
            if isinstance(msg, tuple):
                ext = bool(msg[3]) if len(msg) > 3 else False
                dec.push(float(msg[0]), int(msg[1]), bytes(msg[2]), extended=ext)
            else:
                dec.push_message(msg)
            now = time.time()
            self._last_input_wall = self._last_frame_wall = now
            self._frames_since_drain += 1
            if self._frames_since_drain < DRAIN_FRAMES:
                return
            closed = self._drain_locked()
        self._enqueue(closed)

    def _drain_locked(self) -> list[Window]:
        self._frames_since_drain = 0
        if self.decoder is None:
            return []
        batch = self.decoder.drain()
        return self.windower.add(batch) if batch else []

    def _drain_input(self) -> None:
        with self._in_lock:
            closed = self._drain_locked()
        self._enqueue(closed)

    def flush(self) -> None:
        """End of input: decode what is queued and close a complete open window."""
        with self._in_lock:
            closed = self._drain_locked()
            closed += self.windower.flush()
        self._enqueue(closed)

    def _enqueue(self, windows: list[Window]) -> None:
        if not windows:
            return
        dropped = 0
        with self._cv:
            for w in windows:
                while (
                    self.backpressure
                    and len(self._pending) >= self.max_pending
                    and self.running
                    and not self._stop.is_set()
                ):
                    self._cv.wait(TICK_S)
                if len(self._pending) >= self.max_pending:
                    self._pending.popleft()
                    dropped += 1
                self._pending.append(w)
            self._cv.notify_all()
        with self._state_lock:
            self._out["windows_closed"] += len(windows)
            self._out["windows_dropped"] += dropped
        if dropped:
            log.warning(
                "diagnosis cannot keep up: windows dropped",
                extra={"monitor": self.name, "dropped": dropped},
            )

    # ------------------------------------------------------------------ worker
    def _work(self) -> None:
        last_retry = time.monotonic()
        while True:
            with self._cv:
                if not self._pending and not self._stop.is_set():
                    self._cv.wait(TICK_S)
                if self._stop.is_set() and not self._pending:
                    return
                w = self._pending.popleft() if self._pending else None
                self._busy = w is not None
                if w is not None:
                    self._cv.notify_all()  # a producer held by backpressure may go on
            try:
                if w is not None:
                    self._process(w)
                else:
                    self._tick()
                if self._unsaved and time.monotonic() - last_retry > 1.0:
                    last_retry = time.monotonic()
                    self._retry_unsaved()
            except Exception as exc:  # the worker must survive anything a window brings
                log.exception("monitor worker error", extra={"error": one_line(exc)})
                with self._state_lock:
                    self._last_error = one_line(exc)
            finally:
                with self._cv:
                    self._busy = False
                    self._cv.notify_all()

    def _tick(self) -> None:
        """Decode queued frames; diagnose a complete window after ``idle_close_s`` of silence."""
        closed: list[Window] = []
        with self._in_lock:
            if self.decoder is not None and self._frames_since_drain:
                closed = self._drain_locked()
            idle = time.time() - self._last_input_wall
            if (
                not closed
                and self.windower.open_window is not None
                and math.isfinite(idle)
                and idle >= self.idle_close_s
            ):
                closed = self.windower.flush()
        self._enqueue(closed)

    def _process(self, w: Window) -> None:
        with self._state_lock:
            self._seq += 1
            seq = self._seq
        meta = {"monitor": self.name, "window": seq, "pump_id": self.engine.pump.id}
        err: str | None = None
        d: dict[str, Any] | None = None
        notes: list[str] = []
        try:
            run, notes = window_run(w, self.rate_hz, meta)
            d = self.engine.diagnose(run).to_dict()
        except PumpfdiError as exc:
            err = str(exc)
        except Exception as exc:  # a bug or a numerical failure: reported, never fatal
            log.exception("window diagnosis failed", extra={"window": seq})
            err = one_line(exc)
        now = time.time()
        latency = now - w.closed_s
        notes = list(w.notes) + list(notes)
        with self._state_lock:
            flight = self._flight + 1 if d is not None else self._flight
            if d is not None:
                self._flight = flight
        kw: dict[str, Any] = {
            "monitor": self.name,
            "window": seq,
            "flight": flight,
            "t_start_s": w.t_start_s,
            "t_end_s": w.t_end_s,
            "created_s": now,
            "latency_s": latency,
        }
        if d is not None:
            state = HealthState.from_diagnosis(d, **kw)
            health = health_indices(d)
            state = _replace(state, health=health, notes=notes + state.notes)
            report: dict[str, Any] = {"diagnosis": d}
        else:
            state = HealthState(state="error", error=err, notes=notes, **kw)
            health = {}
            report = {"error": err}
        report["window"] = {
            "t_start_s": w.t_start_s,
            "t_end_s": w.t_end_s,
            "mode": w.mode,
            "samples": w.samples,
            "notes": notes,
            "channels": sorted(w.channels),
        }
        usage_t = w.t_start_s if abs(w.t_start_s) >= ABSOLUTE_CLOCK_S else now
        if health:
            self.history.add(flight, usage_t, health)
        rec = DiagnosisRecord(
            monitor=self.name,
            kind="window",
            state=state.state,
            report=report,
            created_s=now,
            window=seq,
            t_start_s=w.t_start_s,
            t_end_s=w.t_end_s,
            top_fault=state.top_fault,
            severity=state.severity,
            confidence=state.confidence,
            latency_s=latency,
            source="window",
        )
        did = self._save(rec, health, flight, usage_t, state)
        if did is not None:
            state = _replace(state, diagnosis_id=did)
        with self._state_lock:
            self._last = state
            self._latencies.append(latency)
            self._by_state[state.state] = self._by_state.get(state.state, 0) + 1
            key = "windows_diagnosed" if d is not None else "windows_failed"
            self._out[key] += 1
            if err:
                self._last_error = err
            subs = list(self._subscribers)
        log.info(
            "window diagnosed",
            extra={
                "monitor": self.name,
                "window": seq,
                "state": state.state,
                "top_fault": state.top_fault,
                "latency_s": round(latency, 4),
                "error": err,
            },
        )
        for fn in subs:
            try:
                fn(state)
            except Exception as exc:  # a subscriber's bug must not stop the monitor
                log.warning("subscriber failed", extra={"error": one_line(exc)})

    def _persisted(self, last: HealthState) -> dict[str, Any]:
        return {
            "version": STATE_VERSION,
            "window_seq": self._seq,
            "flight": self._flight,
            "last": last.to_dict(),
            "by_state": dict(self._by_state),
        }

    def _save(
        self,
        rec: DiagnosisRecord,
        health: dict[str, float],
        flight: int,
        usage_t: float,
        state: HealthState,
    ) -> int | None:
        if self.store is None:
            return None
        with self._state_lock:
            persisted = self._persisted(state)
        try:
            did = self.store.add_diagnosis(rec, health, flight, usage_t, persisted)
        except StoreError as exc:
            with self._state_lock:
                self._out["store_errors"] += 1
                self._store_error = str(exc)
                if len(self._unsaved) >= MAX_UNSAVED:
                    self._unsaved.popleft()
                    self._out["unsaved_dropped"] += 1
                self._unsaved.append((rec, health, flight, usage_t))
            log.error(
                "diagnosis not stored (kept for a retry)",
                extra={"monitor": self.name, "error": str(exc)},
            )
            return None
        with self._state_lock:
            self._store_error = None
        return did

    def _retry_unsaved(self) -> None:
        assert self.store is not None
        while True:
            with self._state_lock:
                if not self._unsaved:
                    return
                rec, health, flight, usage_t = self._unsaved[0]
                last = self._last
            try:
                persisted = self._persisted(last) if last is not None else None
                self.store.add_diagnosis(rec, health, flight, usage_t, persisted)
            except StoreError as exc:
                with self._state_lock:
                    self._store_error = str(exc)
                return
            with self._state_lock:
                self._unsaved.popleft()
                if not self._unsaved:
                    self._store_error = None
            log.info("stored a kept diagnosis", extra={"window": rec.window})

    # ------------------------------------------------------------------ output
    def subscribe(self, callback: Callable[[HealthState], None]) -> Callable[[], None]:
        """Call ``callback(state)`` on the worker thread after each window.

        Returns
        -------
        callable
            Unsubscribe.
        """
        with self._state_lock:
            self._subscribers.append(callback)

        def unsubscribe() -> None:
            with self._state_lock:
                if callback in self._subscribers:
                    self._subscribers.remove(callback)

        return unsubscribe

    def wait_idle(self, timeout_s: float = 60.0) -> bool:
        """Wait until no window waits and the worker is idle; whether that happened."""
        end = time.monotonic() + timeout_s
        with self._cv:
            while self._pending or self._busy:
                left = end - time.monotonic()
                if left <= 0 or not self.running:
                    return not (self._pending or self._busy)
                self._cv.wait(min(left, TICK_S))
        return True

    @property
    def last(self) -> HealthState | None:
        """The latest HealthState (restored from the store after a restart)."""
        with self._state_lock:
            return self._last

    def stats(self) -> dict[str, Any]:
        """Counters of input, decoding, windows, diagnoses and the store (a snapshot)."""
        with self._in_lock:
            dec = self.decoder.report() if self.decoder is not None else None
            win = dict(self.windower.counts)
            held = self.windower.held
            open_w = self.windower.open_window
            last_t = self.windower.last_time_s
            inp = dict(self._input_counts)
            unk = dict(self._unknown_channels)
            last_frame = self._last_frame_wall
            last_input = self._last_input_wall
            queued = self.decoder.pending if self.decoder is not None else 0
        with self._cv:
            pending = len(self._pending)
        with self._state_lock:
            out = dict(self._out)
            lat = np.array(self._latencies, dtype=np.float64)
            st = {
                "by_state": dict(self._by_state),
                "last_error": self._last_error,
                "store_error": self._store_error,
                "unsaved": len(self._unsaved),
                "window_seq": self._seq,
                "flight": self._flight,
            }
        now = time.time()
        return {
            "input": inp,
            "unknown_channels": unk,
            "decoder": dec,
            "windows": win,
            "held_samples": held,
            "queued_frames": queued,
            "pending_windows": pending,
            "open_window": list(open_w) if open_w else None,
            "last_sample_time_s": last_t if math.isfinite(last_t) else None,
            "last_frame_age_s": now - last_frame if math.isfinite(last_frame) else None,
            "last_input_age_s": now - last_input if math.isfinite(last_input) else None,
            "latency_s": {
                "count": int(lat.size),
                "p50": float(np.percentile(lat, 50)) if lat.size else None,
                "p99": float(np.percentile(lat, 99)) if lat.size else None,
                "max": float(lat.max()) if lat.size else None,
            },
            **out,
            **st,
        }

    def trends(self) -> dict[str, Any]:
        """Per health index: the last points and the prognoses on both usage axes."""
        out: dict[str, Any] = {}
        for name, by_axis in self.history.prognoses().items():
            pts = self.history.points(name)[-50:]
            rule = self.history.rule(name)
            out[name] = {
                "law": rule.law,
                "threshold": rule.threshold,
                "points": [[p.flight, p.time_s, p.value] for p in pts],
                "prognosis": {axis: p.to_dict() for axis, p in by_axis.items()},
            }
        return out


def _replace(state: HealthState, **kw: Any) -> HealthState:
    from dataclasses import replace

    return replace(state, **kw)


def _frame_decoder(channel_map: Any, dbc: Any) -> Any:
    from pumpfdi.replay import load_map
    from pumpfdi.replay.can_io import load_database
    from pumpfdi.replay.maps import ChannelMap
    from pumpfdi.service.decode import FrameDecoder

    cmap = channel_map if isinstance(channel_map, ChannelMap) else load_map(channel_map)
    db_path = dbc or cmap.dbc_path()
    if db_path is None:
        raise ConfigError(f"{cmap.path}: CAN frames need a database: pass --dbc or set meta.dbc")
    return FrameDecoder(cmap, load_database(db_path))
