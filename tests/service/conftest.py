"""Fixtures of the service tests.

Two kinds of diagnosis stand behind the Monitor here:

- :class:`FakeEngine` (fast, most tests): a stand-in with the DiagnosisEngine interface whose
  answer is known by construction: the window's mean ``p_a_pa`` divided by 1e7 is the
  severity of fault ``plate`` (of ``bearing``, ``q_drain_m3_s`` / 1e-3, when that channel is
  there; ``faulty`` above 0.1). It tests windows, threads, storage,
  API and faults of the service, not the diagnosis;
- the real diagnosis on a tiny library (``tiny`` fixture, built once per session: 3 faults at
  2 severities, 2 temperatures, 12 healthy seeds per temperature, 36 pre-flight cases, as
  tests/diagnosis builds its own), for the end-to-end and same-path tests.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

#: The fake library's test profile: rest, a 20 ms ramp to 400 rad/s, a hold, back to rest.
PROFILE: dict[str, Any] = {
    "id": "test-check",
    "duration_s": 0.5,
    "knots": {"time_s": [0.0, 0.02, 0.3, 0.32, 0.5], "speed_rad_s": [0.0, 400.0, 400.0, 0.0, 0.0]},
}
RATE_HZ = 1000.0  # the fake library's sample rate (the real one is 20 kHz)


class FakeEngine:
    """DiagnosisEngine stand-in (module docstring)."""

    def __init__(
        self,
        delay_s: float = 0.0,
        profile: dict[str, Any] | None = None,
        gate: threading.Event | None = None,
    ) -> None:
        self.delay_s = delay_s
        self.gate = gate  # when given, each diagnosis waits until it is set (at most 30 s)
        self.pump = SimpleNamespace(id="eha-mbd7")
        self.library = SimpleNamespace(path=Path("fake-library"), manifest={"profile": PROFILE})
        self._profile = profile or PROFILE
        self.calls = 0
        self.ready = False
        self.threads: set[str] = set()

    @property
    def profile(self) -> dict[str, Any]:
        return dict(self._profile)

    rate_hz = RATE_HZ

    def fault_laws(self) -> dict[str, str]:
        return {"plate": "linear", "bearing": "exponential"}

    def prepare(self) -> None:
        self.ready = True

    def describe(self) -> dict[str, Any]:
        return {"library": "fake-library", "cases": 0, "fitted": self.ready}

    def diagnose(self, run: Any) -> Any:
        from pumpfdi.diagnosis.result import Candidate, Diagnosis
        from pumpfdi.errors import InputError

        self.threads.add(threading.current_thread().name)
        self.calls += 1
        if self.gate is not None and not self.gate.wait(30.0):
            raise RuntimeError("FakeEngine: the test never opened the gate")
        if self.delay_s:
            time.sleep(self.delay_s)
        if "p_a_pa" not in run.data.columns:
            raise InputError("the run gives no operating condition (needs p_a_pa)")
        if "q_drain_m3_s" in run.data.columns:
            fault, sev = "bearing", float(np.nanmean(run["q_drain_m3_s"])) / 1e-3
        else:
            fault, sev = "plate", float(np.nanmean(run["p_a_pa"])) / 1e7
        faulty = sev > 0.1
        cands = (Candidate(fault, 0.9, sev, (max(sev - 0.1, 0.0), min(sev + 0.1, 1.0))),)
        return Diagnosis(
            state="faulty" if faulty else "healthy",
            candidates=cands if faulty else (),
            detection={"statistic": (sev / 0.1) ** 2, "threshold": 1.0, "p_value": 0.5},
            provenance={"library": "fake"},
        )


def check_samples(
    t0: float, severity: float, rate_hz: float = RATE_HZ, rest_s: float = 0.2
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Samples of one test check of PROFILE starting at ``t0`` (after ``rest_s`` of rest)."""
    t = np.arange(round((rest_s + 0.5 + 0.1) * rate_hz)) / rate_hz + (t0 - rest_s)
    k = PROFILE["knots"]
    speed = np.interp(t - t0, k["time_s"], k["speed_rad_s"], left=0.0, right=0.0)
    return t, {
        "shaft_speed_rad_s": speed,
        "p_a_pa": np.full(t.size, severity * 1e7),
        "temp_fluid_k": np.full(t.size, 320.0),
    }


@pytest.fixture
def fake() -> FakeEngine:
    return FakeEngine()


@pytest.fixture(autouse=True)
def _private_cache(
    tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Diagnoser fits are cached on disk: in a temporary folder, never the user's home."""
    monkeypatch.setenv("PUMPFDI_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


# ------------------------------------------------------------------------ the real diagnosis

TINY_FAULTS = ("bearing_degradation", "distribution_plate_wear", "pressure_sensor_bias")


@dataclass
class Tiny:
    lib: Path
    options: Any
    plate: Any  # Run: distribution_plate_wear at 0.8, 50 degC
    healthy: Any  # Run: healthy, 50 degC


def simulate_check(temp_c: float, seed: int, faults: list[tuple[str, float]]) -> Any:
    """One pre-flight Run of eha-mbd7 with faults (the library's sensors and rate)."""
    import pumpfdi
    from pumpfdi.faults import FaultInstance, apply_faults, apply_sensor_faults, fault_records

    specs = pumpfdi.load_faults()
    inst = [FaultInstance(specs[f], s) for f, s in faults]
    pump = pumpfdi.load_pump("eha-mbd7")
    run = pumpfdi.simulate(
        apply_faults(pump, inst),
        "preflight",
        temp_k=273.15 + temp_c,
        seed=seed,
        faults=fault_records(inst),
    )
    return apply_sensor_faults(run, inst)


@pytest.fixture(scope="session")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Tiny:
    from pumpfdi.diagnosis import DiagnosisOptions
    from pumpfdi.diagnosis.features import feature_blocks
    from pumpfdi.signatures.build import build_library
    from pumpfdi.signatures.sweep import SweepDesign

    root = tmp_path_factory.mktemp("service-lib")
    design = SweepDesign(
        faults=TINY_FAULTS,
        severities=(0.5, 1.0),
        seeds=(0,),
        nominal_seeds=tuple(range(12)),
        conditions=({"temp_k": 308.15}, {"temp_k": 338.15}),
        features=("conditions",),
    )
    lib = root / "lib"
    report = build_library(design, lib, workers=2, progress=False, feature_hooks=feature_blocks())
    assert report.complete
    # 24 healthy rows cannot set 1 %: a 5 % false-alarm rate needs 19; 12 faulty rows allow 10 %
    options = DiagnosisOptions(false_alarm_rate=0.05, novelty_rate=0.1)
    return Tiny(
        lib=lib,
        options=options,
        plate=simulate_check(50.0, 78, [("distribution_plate_wear", 0.8)]),
        healthy=simulate_check(50.0, 77, []),
    )


# ------------------------------------------------------------------------ helpers


def wait_for(predicate: Any, timeout_s: float = 30.0, every_s: float = 0.05) -> Any:
    """Poll until ``predicate()`` is truthy; its value (fails the test on timeout)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(every_s)
    raise AssertionError(f"not true within {timeout_s} s: {predicate}")


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def small_fs(tmp_path: Path) -> Any:
    """A 2 MiB tmpfs (tests/fullfs.py, shared with the other full-disk tests)."""
    from tests.fullfs import mount_small_fs

    yield from mount_small_fs(tmp_path)


def fill(fs: Any) -> Any:
    """Fill a small tmpfs; returns what frees it again (call it)."""
    fs.fill()

    def free() -> None:
        for name in (".filler", ".filler2"):
            (fs.path / name).unlink(missing_ok=True)

    return free


def finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)
