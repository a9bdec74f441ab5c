"""The diagnosis a service runs: one library, its fitted model, the healthy pump.

:class:`DiagnosisEngine` opens the library once, checks it against the pump
(:func:`pumpfdi.diagnosis.api.check_library`), fits the diagnosis model once
(:func:`pumpfdi.diagnosis.fitted`, cached in memory and on disk by the diagnosis layer) and
then diagnoses every window with :func:`pumpfdi.diagnosis.diagnose` itself, so a window of a
live bus goes through exactly the code path of ``pumpfdi diagnose`` (indicators, feature
blocks, the EKF once the diagnosis layer has it, the classifier) with the already-fitted
model: the fit is looked up, never redone, per window.

It also reads what the service needs from the library: the test profile the windows follow
(``manifest["profile"]``), the sample rate its runs were measured at, and each fault's drift
law (``manifest["fault_definitions"]``, the fault files the library was built from) for the
health trends.
"""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path
from typing import Any

from pumpfdi.errors import ConfigError, InputError

log = logging.getLogger(__name__)


class DiagnosisEngine:
    """One library's diagnosis, prepared once (module docstring).

    Parameters
    ----------
    library : Library, path or str
        A library object, a library folder, or the name of a shipped library
        (``signatures/<name>``).
    pump : ParameterSet, str or None
        The healthy pump; default the library's ``pump_id``.
    options : DiagnosisOptions or None
        False-alarm rate, novelty rate, coverage (enter the fit's cache key).

    Raises
    ------
    ConfigError
        No such library.
    InputError
        A library for another pump or other indicator versions.
    """

    def __init__(self, library: Any, pump: Any = None, options: Any = None) -> None:
        from pumpfdi.diagnosis import DiagnosisOptions
        from pumpfdi.diagnosis.api import check_library
        from pumpfdi.params import load_pump
        from pumpfdi.signatures.library import Library, open_library

        lib = library if isinstance(library, Library) else open_library(_library_path(library))
        self.library = lib
        pump_id = lib.manifest.get("pump_id")
        if isinstance(pump, str):
            pump = load_pump(pump)
        elif pump is None:
            if not pump_id:
                raise InputError(f"{lib.path}: the library names no pump; pass --pump")
            pump = load_pump(str(pump_id))
        self.pump = pump
        self.options = options or DiagnosisOptions()
        self.notes = check_library(lib, pump.id)
        self._model: Any = None
        self._lock = threading.Lock()
        self.fit_s: float | None = None

    # ------------------------------------------------------------------ facts
    @property
    def profile(self) -> dict[str, Any]:
        """The test profile of the library's runs (manifest ``profile``)."""
        return dict(self.library.manifest.get("profile") or {})

    @property
    def rate_hz(self) -> float:
        """Sample rate the library's runs were measured at. [Hz]"""
        design = self.library.manifest.get("design") or {}
        return float(design.get("sample_rate_hz") or 20000.0)

    def fault_laws(self) -> dict[str, str]:
        """Fault id -> drift law of its fault file, for the faults in the library."""
        out: dict[str, str] = {}
        defs = self.library.manifest.get("fault_definitions") or {}
        items = defs.items() if isinstance(defs, dict) else ((d.get("id"), d) for d in defs)
        for fid, d in items:
            drifts = (d or {}).get("drifts") or []
            if fid and drifts:
                law = str(drifts[0].get("law", "linear"))
                out[str(fid)] = "linear" if law == "ramp" else law
        if not out:
            from pumpfdi.faults import load_faults

            table = self.library.table
            col = table.get("fault_1")
            faults = set() if col is None else set(col.dropna().astype(str)) - {""}
            for fid, spec in load_faults().items():
                if fid in faults and spec.drifts:
                    law = spec.drifts[0].law
                    out[fid] = "linear" if law == "ramp" else law
        return out

    @property
    def ready(self) -> bool:
        """Whether the model is fitted."""
        return self._model is not None

    def describe(self) -> dict[str, Any]:
        """Library path, pump, cases, rate, profile id, fit time, notes."""
        return {
            "library": str(self.library.path),
            "pump_id": self.pump.id,
            "cases": len(self.library.table),
            "rate_hz": self.rate_hz,
            "profile": self.profile.get("id"),
            "fitted": self.ready,
            "fit_s": self.fit_s,
            "notes": list(self.notes),
        }

    # ------------------------------------------------------------------ work
    def prepare(self) -> None:
        """Fit (or load the cached fit of) the diagnosis model; idempotent."""
        from pumpfdi.diagnosis import fitted

        with self._lock:
            if self._model is not None:
                return
            t = time.perf_counter()
            self._model = fitted(self.library, self.options)
            self.fit_s = time.perf_counter() - t
            log.info("diagnosis model ready", extra={"fit_s": round(self.fit_s, 3)})

    def diagnose(self, run: Any) -> Any:
        """Diagnose a Run with the prepared model (:func:`pumpfdi.diagnosis.diagnose`).

        Raises
        ------
        PumpfdiError
            The run cannot be diagnosed (e.g. it lacks the channels of its operating
            condition): one line.
        """
        from pumpfdi.diagnosis import diagnose

        self.prepare()
        return diagnose(run, self.library, pump=self.pump, options=self.options)


def _library_path(spec: Any) -> Path:
    """A library folder from a path or a shipped library's name."""
    p = Path(str(spec)).expanduser()
    if p.is_dir():
        return p
    if p.parent == Path(".") or str(spec) == p.name:
        from pumpfdi.resources import signatures_dir

        root = Path(str(signatures_dir()))
        cand = root / str(spec)
        if cand.is_dir():
            return cand
        have = sorted(x.name for x in root.iterdir() if (x / "manifest.json").is_file())
        raise ConfigError(
            f"--library: {spec!r} is neither a folder nor a shipped library "
            f"(shipped: {', '.join(have) or 'none'})"
        )
    raise ConfigError(f"--library: {p}: no such folder")
