"""Session fixtures: a tiny diagnosis library and pre-flight runs; the EKF tests' runs.

A tiny diagnosis library and a few pre-flight runs, built once per test session.

Small on purpose (CI, STYLE.md 8): 3 faults at 2 severities and 3 noise seeds, 24 healthy
noise seeds (enough for a 5 % false-alarm threshold, which needs 19), all at one condition
(50 degC): 42 pre-flight cases of 0.5 s. One condition keeps these behaviour tests apart from
the surrogate's interpolation over conditions, which needs many conditions (its tests use
synthetic data; the accuracy benchmark measures it on the shipped library). 24 healthy rows
cannot pin a threshold's tail either: the false-alarm rate is measured by the benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

FAULTS = ("bearing_degradation", "distribution_plate_wear", "pressure_sensor_bias")
RATE = 0.05  # false-alarm rate of these tests: 24 healthy rows cannot set 1 %
NOVELTY = 0.1  # 18 faulty rows: a conformal novelty rate needs >= 1/rate - 1 of them


@dataclass
class Tiny:
    lib: Path
    healthy: Any  # Run
    bearing: Any  # Run: bearing_degradation at 0.8
    options: Any


def _run(temp_c: float, seed: int, faults: list[tuple[str, float]]) -> Any:
    import pumpfdi
    from pumpfdi.faults import FaultInstance, apply_faults, apply_sensor_faults, fault_records

    specs = pumpfdi.load_faults()
    inst = [FaultInstance(specs[f], s) for f, s in faults]
    pump = pumpfdi.load_pump("eha-mbd7")
    run = pumpfdi.simulate(
        apply_faults(pump, inst), "preflight", temp_k=273.15 + temp_c, seed=seed,
        faults=fault_records(inst),
    )  # fmt: skip
    return apply_sensor_faults(run, inst)


@pytest.fixture(scope="session")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Tiny:
    from pumpfdi.diagnosis import DiagnosisOptions
    from pumpfdi.diagnosis.features import feature_blocks
    from pumpfdi.signatures.build import build_library
    from pumpfdi.signatures.sweep import SweepDesign

    root = tmp_path_factory.mktemp("diag")
    design = SweepDesign(
        faults=FAULTS,
        severities=(0.5, 1.0),
        seeds=(0, 1, 2),
        nominal_seeds=tuple(range(24)),
        conditions=({"temp_k": 323.15},),
        features=("conditions",),
    )
    lib = root / "lib"
    report = build_library(design, lib, workers=2, progress=False, feature_hooks=feature_blocks())
    assert report.complete
    return Tiny(
        lib=lib,
        healthy=_run(50.0, 77, []),
        bearing=_run(50.0, 78, [("bearing_degradation", 0.8)]),
        options=DiagnosisOptions(false_alarm_rate=RATE, novelty_rate=NOVELTY),
    )


@pytest.fixture(autouse=True)
def _private_cache(
    tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Diagnoser fits are cached on disk: in a temporary folder, never the user's home."""
    monkeypatch.setenv("PUMPFDI_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


# ---------------------------------------------------------------- EKF tests (test_estimate.py)
from pumpfdi.params import ParameterSet  # noqa: E402
from pumpfdi.prototype import SolverSettings  # noqa: E402
from pumpfdi.run import Run  # noqa: E402

#: Converged solver for the EKF tests: at the default rtol 1e-4 the prototype's revolution-mean
#: port flows are 2-7 % off their converged values on the pre-flight profile (measured,
#: docs/validation.md), at 1e-6 within 0.1 %.
CONVERGED = SolverSettings(rtol=1e-6)


@pytest.fixture(scope="session")
def pump() -> ParameterSet:
    """The eha-mbd7 parameter set."""
    import pumpfdi

    return pumpfdi.load_pump("eha-mbd7")


@pytest.fixture(scope="session")
def preflight_run(pump: ParameterSet) -> Run:
    """Nominal 0.5 s pre-flight run with typical sensors (seed 11), converged solver."""
    import pumpfdi

    return pumpfdi.simulate(pump, "preflight", seed=11, solver=CONVERGED)
