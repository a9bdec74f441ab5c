"""Faults as data: fault modes loaded from the top-level ``faults/`` folder, and their drifts.

``load_faults()`` reads every ``faults/<id>.toml`` (validated against the parameter schema);
``apply_faults(params, faults)`` drifts a ParameterSet (pump faults);
``apply_sensor_faults(run, faults)`` alters a Run's measured channels (sensor faults);
``parse_fault_args(["piston_bore_wear=0.5", ...])`` reads ``--fault ID=SEVERITY`` options;
``simulate_faulted(pump, profile, faults, ...)`` is the one faulted simulation (drift, simulate,
sensor faults) that the CLI and the signature sweeps call.
"""

from __future__ import annotations

from pumpfdi.faults.apply import (
    FaultInstance,
    apply_fault,
    apply_faults,
    apply_sensor_faults,
    drifted_values,
    fault_records,
    parse_fault_args,
)
from pumpfdi.faults.simulate import resolve_faults, simulate_faulted
from pumpfdi.faults.spec import (
    Drift,
    FaultSpec,
    drift_fraction,
    load_fault,
    load_faults,
    parse_fault,
)

__all__ = [
    "Drift",
    "FaultInstance",
    "FaultSpec",
    "apply_fault",
    "apply_faults",
    "apply_sensor_faults",
    "drift_fraction",
    "drifted_values",
    "fault_records",
    "load_fault",
    "load_faults",
    "parse_fault",
    "parse_fault_args",
    "resolve_faults",
    "simulate_faulted",
]
