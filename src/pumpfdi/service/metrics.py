"""Prometheus metrics of a service: one registry per service (no process-global state).

Library: prometheus-client. Counters that change per frame are not prometheus objects (an
increment per frame would cost more than the decoding): a collector reads the Monitor's and
the source's own counters when ``/metrics`` is scraped. The diagnosis latency is a real
histogram, observed once per window.

Exposed (all prefixed ``pumpfdi_``): ``frames_total``, ``samples_total``,
``decode_errors_total{kind}``, ``last_frame_age_seconds``, ``windows_total{result}``,
``diagnoses_total{state}``, ``diagnosis_latency_seconds`` (histogram),
``health_index{index}``, ``prognosis_remaining{index,axis,bound}``, ``source_up``,
``source_reconnects_total``, ``store_errors_total``, ``unsaved_diagnoses``,
``pending_windows``, ``held_samples``, ``uploads_total{result}``, ``info``.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator
from typing import Any, Final

#: Latency histogram buckets: 10 ms to 2 min (a window's diagnosis takes 0.3-2 s here). [s]
LATENCY_BUCKETS: Final = (0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 60.0, 120.0)
#: Decode/input error kinds exported under ``decode_errors_total``.
ERROR_KINDS: Final = (
    "malformed",
    "unknown_id",
    "unmapped",
    "out_of_range",
    "nan",
    "error_frames",
    "remote_frames",
    "duplicates",
)


class ServiceMetrics:
    """The registry of one service (module docstring).

    Parameters
    ----------
    service : DiagnosisService
        Read at scrape time (``monitor``, ``source``).
    """

    def __init__(self, service: Any) -> None:
        from prometheus_client import CollectorRegistry, Histogram

        self.service = service
        self.registry = CollectorRegistry(auto_describe=False)
        self.latency = Histogram(
            "pumpfdi_diagnosis_latency_seconds",
            "From a window's end (its close) to its diagnosis stored.",
            buckets=LATENCY_BUCKETS,
            registry=self.registry,
        )
        self._uploads: dict[str, int] = {}
        self._lock = threading.Lock()
        self.registry.register(_Collector(self))

    def upload(self, result: str) -> None:
        """Count one ``POST /v1/diagnose`` by result (``ok``, ``rejected``, ``too_large``...)."""
        with self._lock:
            self._uploads[result] = self._uploads.get(result, 0) + 1

    def uploads(self) -> dict[str, int]:
        """Upload counts by result."""
        with self._lock:
            return dict(self._uploads)

    def render(self) -> bytes:
        """The text exposition format."""
        from prometheus_client import generate_latest

        out: bytes = generate_latest(self.registry)
        return out


class _Collector:
    def __init__(self, metrics: ServiceMetrics) -> None:
        self.m = metrics

    def describe(self) -> list[Any]:
        return []

    def collect(self) -> Iterator[Any]:
        from prometheus_client.core import CounterMetricFamily, GaugeMetricFamily

        svc = self.m.service
        mon = svc.monitor
        st = mon.stats() if mon is not None else {}
        dec = (st.get("decoder") or {}).get("counts", {})
        inp = st.get("input") or {}
        win = st.get("windows") or {}
        frames = CounterMetricFamily("pumpfdi_frames", "CAN frames received.")
        frames.add_metric([], float(dec.get("frames", 0)))
        yield frames
        samples = CounterMetricFamily("pumpfdi_samples", "Samples accepted into windows.")
        samples.add_metric([], float(win.get("samples", 0)))
        yield samples
        errs = CounterMetricFamily("pumpfdi_decode_errors", "Bad input, by kind.", labels=["kind"])
        for kind in ERROR_KINDS:
            v = dec.get(kind, 0) + (inp.get(kind, 0) if kind in ("out_of_range", "nan") else 0)
            errs.add_metric([kind], float(v))
        errs.add_metric(["backward_time"], float(win.get("backward", 0)))
        errs.add_metric(["clock_reset"], float(win.get("resets", 0)))
        errs.add_metric(["overflow"], float(win.get("overflow", 0)))
        errs.add_metric(["unknown_channel"], float(inp.get("unknown_channel", 0)))
        yield errs
        age = GaugeMetricFamily(
            "pumpfdi_last_frame_age_seconds",
            "Seconds since the last frame or sample arrived (NaN: none yet).",
        )
        a = st.get("last_input_age_s")
        age.add_metric([], float(a) if a is not None else math.nan)
        yield age
        wins = CounterMetricFamily("pumpfdi_windows", "Windows, by result.", labels=["result"])
        for res, key in (
            ("diagnosed", "windows_diagnosed"),
            ("failed", "windows_failed"),
            ("dropped", "windows_dropped"),
            ("incomplete", None),
        ):
            v = st.get(key, 0) if key else win.get("incomplete", 0)
            wins.add_metric([res], float(v or 0))
        wins.add_metric(["abandoned"], float(win.get("abandoned", 0)))
        yield wins
        by_state = CounterMetricFamily(
            "pumpfdi_diagnoses", "Window diagnoses, by state.", labels=["state"]
        )
        for state in ("healthy", "faulty", "unknown", "error"):
            by_state.add_metric([state], float((st.get("by_state") or {}).get(state, 0)))
        yield by_state
        hi = GaugeMetricFamily(
            "pumpfdi_health_index", "Last value of each health index.", labels=["index"]
        )
        last = mon.last if mon is not None else None
        for k, v in sorted((last.health if last is not None else {}).items()):
            hi.add_metric([k], float(v))
        yield hi
        prog = GaugeMetricFamily(
            "pumpfdi_prognosis_remaining",
            "Usage left to the maintenance threshold (flights or seconds; NaN: none).",
            labels=["index", "axis", "bound"],
        )
        if mon is not None:
            for name, by_axis in mon.history.prognoses().items():
                for axis, p in by_axis.items():
                    lo, hi_ = p.interval if p.interval is not None else (math.nan, math.nan)
                    rem = p.remaining if p.remaining is not None else math.nan
                    for bound, v in (("estimate", rem), ("low", lo), ("high", hi_)):
                        prog.add_metric([name, axis, bound], float(v))
        yield prog
        src = svc.source.status() if svc.source is not None else {}
        up = GaugeMetricFamily("pumpfdi_source_up", "1 when the source delivers data.")
        up.add_metric([], 1.0 if src.get("state") in ("up", "finished") else 0.0)
        yield up
        rec = CounterMetricFamily("pumpfdi_source_reconnects", "Bus reconnections.")
        rec.add_metric([], float(src.get("reconnects", 0)))
        yield rec
        se = CounterMetricFamily("pumpfdi_store_errors", "Failed database writes.")
        se.add_metric([], float(st.get("store_errors", 0)))
        yield se
        for name, help_, key in (
            ("pumpfdi_unsaved_diagnoses", "Diagnoses waiting for the database.", "unsaved"),
            ("pumpfdi_pending_windows", "Windows waiting for diagnosis.", "pending_windows"),
            ("pumpfdi_held_samples", "Samples held in memory.", "held_samples"),
        ):
            g = GaugeMetricFamily(name, help_)
            g.add_metric([], float(st.get(key, 0) or 0))
            yield g
        up_c = CounterMetricFamily(
            "pumpfdi_uploads", "POST /v1/diagnose, by result.", labels=["result"]
        )
        for res, v in sorted(self.m.uploads().items()):
            up_c.add_metric([res], float(v))
        yield up_c
        info = GaugeMetricFamily(
            "pumpfdi_info",
            "Version, library and monitor.",
            labels=["version", "library", "monitor"],
        )
        info.add_metric([svc.version, svc.library_name, svc.config.name], 1.0)
        yield info
