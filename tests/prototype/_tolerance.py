"""Tolerance-independence check shared by tests/prototype/test_tolerance.py and
benchmarks/bench_tolerance.py (issue 10, item 2).

A case is simulated at the default solver settings and at ``rtol = 1e-6`` (the reference), with
ideal sensors, and reduced by the one indicator function of the project; every indicator and
the run's mean port and drain flows must agree within 2 % of the reference. Indicators whose
reference value is near zero (an order asymmetry of a healthy pump, an offset) are compared
with an absolute floor instead: 2 % of nothing is not a tolerance. The floors are a small
fraction of the value the indicator takes when its fault is present (shipped library:
asymmetry 0.1-0.8, offsets of bar, flows of L/min).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import pumpfdi
from pumpfdi.prototype import SolverSettings

#: Relative agreement asked for by issue 10 item 2. [-]
REL = 0.02
#: Absolute floors by unit (see the module docstring).
FLOORS: Mapping[str, float] = {
    "-": 2e-3,  # ratios: 0.2 % of full scale (a worn piston gives an asymmetry of 0.1-0.8)
    "Pa": 2e3,  # 0.02 bar: below the 0.05 bar resolution of a typical transducer
    "m3/s": 2e-7,  # 0.012 L/min: 0.1 % of the 10 L/min delivered at 4000 rpm
    "N m": 2e-3,  # 0.1 % of the ~2.7 N m at the preflight test point
    "s": 1e-4,  # 0.1 ms on a decay of about 10 ms
}


#: The settings under test (the defaults; a benchmark may swap them).
DEFAULT = SolverSettings()


@dataclass(frozen=True)
class Case:
    """One tolerance case: pump, profile and simulate() keywords."""

    name: str
    pump: str = "eha-mbd7"
    profile: str = "preflight"
    overrides: tuple[tuple[str, Any], ...] = ()
    faults: tuple[tuple[str, float], ...] = ()
    kwargs: tuple[tuple[str, Any], ...] = field(default_factory=tuple)


def run_case(case: Case, rtol: float | None) -> pumpfdi.Run:
    """Simulate a case (ideal sensors; ``rtol=None`` = default solver settings)."""
    from pumpfdi.faults import simulate_faulted

    pump = pumpfdi.load_pump(case.pump)
    if case.overrides:
        pump = pump.with_overrides(dict(case.overrides))
    # the reference keeps the purely absolute pressure tolerance (no chamber-difference or
    # flow-referred term)
    solver = (
        DEFAULT
        if rtol is None
        else SolverSettings(rtol=rtol, chamber_difference_factor=0.0, chamber_flow_factor=0.0)
    )
    return simulate_faulted(
        pump, case.profile, faults=list(case.faults), sensors="ideal", solver=solver,
        **dict(case.kwargs),
    )  # fmt: skip


def compare(run: pumpfdi.Run, ref: pumpfdi.Run) -> list[tuple[str, float, float, float]]:
    """Indicators and mean flows of ``run`` against ``ref``.

    Returns
    -------
    list of tuple
        ``(name, value, reference, error / allowed)`` for every compared quantity; a case
        passes when every ratio is <= 1.
    """
    from pumpfdi.signatures.indicators import indicators
    from pumpfdi.signatures.registry import INDICATORS

    a = indicators(run).iloc[0]
    b = indicators(ref).iloc[0]
    out = []
    for name, spec in INDICATORS.items():
        if name not in b.index:
            continue
        va, vb = float(a[name]), float(b[name])
        floor = FLOORS.get(spec.unit, 0.0)
        if not (math.isfinite(vb) or math.isfinite(va)):
            continue
        if math.isfinite(va) != math.isfinite(vb):
            # NaN = "no periodic content above the noise" (an asymmetry of a healthy pump):
            # consistent with a value within the floor of zero, a failure otherwise
            other = va if math.isfinite(va) else vb
            out.append((name, va, vb, abs(other) / floor if floor > 0 else math.inf))
            continue
        allowed = max(REL * abs(vb), floor)
        out.append((name, va, vb, abs(va - vb) / allowed if allowed > 0 else 0.0))
    assert run.truth is not None and ref.truth is not None
    # flows through zero (speed reversals) have a small net mean: scale by the mean magnitude
    scale = float(np.mean(np.abs(ref.truth["q_a_m3_s"].to_numpy())))
    for ch in ("q_a_m3_s", "q_b_m3_s", "q_drain_m3_s"):
        va, vb = float(run.truth[ch].mean()), float(ref.truth[ch].mean())
        allowed = max(REL * abs(vb), 1e-3 * scale)
        out.append((f"mean {ch}", va, vb, abs(va - vb) / allowed))
    return out


def worst(rows: Sequence[tuple[str, float, float, float]]) -> tuple[str, float, float, float]:
    """The row with the largest error ratio."""
    return max(rows, key=lambda r: r[3])


def mean_flow_l_min(run: pumpfdi.Run, channel: str = "q_a_m3_s") -> float:
    """Mean of a flow channel of the truth. [L/min]"""
    assert run.truth is not None
    return float(np.mean(run.truth[channel].to_numpy()) * 6e4)
