"""Simulating the targets for one parameter vector: one task per operating point or transient.

Each target becomes a *case*, a small JSON-able dict: a steady point is simulated with the
``ports`` load (the measured port pressures imposed, the case draining to the measured charge
pressure, measured speed and temperature) for ``settle_revs`` revolutions, then averaged over
``average_revs`` whole revolutions; a transient is simulated along its measured speed history
(decay: ``orifice`` load with the declared orifice; reversal: ``ports`` load with the measured
pressures) and reduced to the same block means as the data. :func:`simulate_case` is the
picklable task that :func:`pumpfdi.parallel.run_tasks` maps over ``(ParameterSet, case)``
items on the local pool or a Dask cluster.

Numerical note (measured with the prototype after issue 10, docs/calibration.md): the mean
delivered flow of a steady point at ``rtol = 1e-5`` is within 0.03 % of ``rtol = 1e-7``
(1000-11000 rpm, 150-300 bar, 40 and 70 degC; 0.25 % at the default 1e-4), drain flow and
torque within 1e-5; the finite-difference sensitivities are smooth in the parameters at
``rtol = 1e-5`` for steps of 0.5 % and more (a weak parameter, the air fraction: the same
derivative at steps of 0.5 %, 5 % and 50 %). ``solver.steady_rtol`` and
``solver.transient_rtol`` (both 1e-5 by default) set the tolerances.
"""

from __future__ import annotations

import hashlib
import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Any, Final

import numpy as np

from pumpfdi._version import __version__
from pumpfdi.calibration.targets import SteadyPoint, Targets, Transient
from pumpfdi.params import ParameterSet

_SAMPLES_PER_REV: Final = 1000  # output samples per revolution of a steady point (assumed)
_MIN_RATE_HZ: Final = 20000.0
_TRANSIENT_SAMPLES_PER_BLOCK: Final = 20


def build_cases(
    targets: Targets,
    *,
    settle_revs: float,
    average_revs: int,
    steady_rtol: float,
    transient_rtol: float,
) -> list[dict[str, Any]]:
    """One JSON-able case per steady point and transient, in the residual order.

    Parameters
    ----------
    targets : Targets
        Measured targets.
    settle_revs : float
        Revolutions simulated before a steady point is averaged. [-]
    average_revs : int
        Whole revolutions averaged. [-]
    steady_rtol, transient_rtol : float
        Integrator tolerances of steady points and transients. [-]

    Returns
    -------
    list of dict
        Steady points first, then transients.
    """
    cases: list[dict[str, Any]] = []
    for p in targets.steady:
        cases.append(_steady_case(p, settle_revs, average_revs, steady_rtol))
    for tr in targets.transients:
        cases.append(_transient_case(tr, transient_rtol))
    return cases


def _steady_case(
    p: SteadyPoint, settle_revs: float, average_revs: int, rtol: float
) -> dict[str, Any]:
    return {
        "kind": "steady",
        "speed_rad_s": p.speed_rad_s,
        "p_a_pa": p.p_a_pa,
        "p_b_pa": p.p_b_pa,
        "temp_k": p.temp_k,
        "charge_pa": p.charge_pa,
        "settle_revs": float(settle_revs),
        "average_revs": int(average_revs),
        "rtol": float(rtol),
    }


def _transient_case(tr: Transient, rtol: float) -> dict[str, Any]:
    block = float(np.min(tr.block_t1_s - tr.block_t0_s))
    return {
        "kind": tr.kind,
        "load": tr.load,
        "duration_s": tr.duration_s,
        "knots": tr.knots,
        "temp_k": tr.temp_k,
        "charge_pa": tr.charge_pa,
        "orifice_area_m2": tr.orifice_area_m2,
        "channels": tr.channel,
        "blocks": [[float(a), float(b)] for a, b in zip(tr.block_t0_s, tr.block_t1_s, strict=True)],
        "sample_rate_hz": max(5000.0, _TRANSIENT_SAMPLES_PER_BLOCK / block),
        "rtol": float(rtol),
    }


@lru_cache(maxsize=1)
def simulator_digest() -> str:
    """SHA-256 of the simulator's sources (prototype, physics, analysis sensors, this module).

    Part of every evaluation key: a persisted result is reused only by the same simulator code
    (a changed kernel without a version bump must not resume from stale results).
    """
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for folder in ("prototype", "physics", "analysis"):
        for path in sorted((root / folder).glob("*.py")):
            h.update(path.read_bytes())
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()


def case_key(case: dict[str, Any], pump: ParameterSet) -> str:
    """Key of one simulation: the case, the parameter values (hash), the simulator's code."""
    doc = {
        "case": case,
        "params_hash": pump.params_hash,
        "version": __version__,
        "simulator": simulator_digest(),
    }
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def simulate_case(item: tuple[ParameterSet, dict[str, Any]]) -> dict[str, list[float]]:
    """Simulate one case for one parameter set (the task of :func:`pumpfdi.parallel.run_tasks`).

    Parameters
    ----------
    item : tuple of (ParameterSet, dict)
        The parameter set and a case of :func:`build_cases`.

    Returns
    -------
    dict
        Steady: ``delivered_flow``, ``drain_flow``, ``shaft_torque`` (one value each, SI).
        Transient: ``values``, the block means in the order of ``case["blocks"]``.
    """
    pump, case = item
    if case["kind"] == "steady":
        return _simulate_steady(pump, case)
    return _simulate_transient(pump, case)


def _simulate_steady(pump: ParameterSet, case: dict[str, Any]) -> dict[str, list[float]]:
    from pumpfdi.prototype import SolverSettings, simulate

    w = float(case["speed_rad_s"])
    rev_s = 2.0 * math.pi / abs(w)
    total = float(case["settle_revs"]) + int(case["average_revs"])
    run = simulate(
        pump,
        "constant",
        "ports",
        duration_s=total * rev_s,
        speed_rad_s=w,
        p_a_pa=float(case["p_a_pa"]),
        p_b_pa=float(case["p_b_pa"]),
        temp_k=float(case["temp_k"]),
        charge_pa=float(case["charge_pa"]),
        sample_rate_hz=max(_MIN_RATE_HZ, _SAMPLES_PER_REV / rev_s),
        sensors="ideal",
        antialias=0,
        solver=SolverSettings(rtol=float(case["rtol"])),
    )
    d = run.data
    theta = np.unwrap(d["shaft_angle_rad"].to_numpy())
    rel = np.abs(theta - theta[0]) / (2.0 * math.pi)
    settle = float(case["settle_revs"])
    # whole revolutions, half open: [settle, settle + average) (the sample closing the last
    # revolution repeats its first phase and would bias a rippling mean)
    sel = (rel >= settle - 1e-9) & (rel < settle + int(case["average_revs"]) - 1e-9)
    q = d["q_a_m3_s"].to_numpy()[sel] if w >= 0.0 else -d["q_b_m3_s"].to_numpy()[sel]
    return {
        "delivered_flow": [float(np.mean(q))],
        "drain_flow": [float(np.mean(d["q_drain_m3_s"].to_numpy()[sel]))],
        "shaft_torque": [float(np.mean(d["torque_shaft_nm"].to_numpy()[sel]))],
    }


def _simulate_transient(pump: ParameterSet, case: dict[str, Any]) -> dict[str, list[float]]:
    from pumpfdi.prototype import Profile, SolverSettings, simulate

    knots = {k: np.asarray(v, dtype=np.float64) for k, v in case["knots"].items()}
    op = {
        "temp_k": float(case["temp_k"]),
        "charge_pa": float(case["charge_pa"]),
        "orifice_area_m2": float(case["orifice_area_m2"]),
    }
    profile = Profile(
        id=f"calibration-{case['kind']}",
        description="measured transient replayed by pumpfdi calibrate",
        load=str(case["load"]),
        drive="speed",
        duration_s=float(case["duration_s"]),
        operating_point=op,
        knots=knots,
        source="<calibration>",
    )
    run = simulate(
        pump,
        profile,
        sample_rate_hz=float(case["sample_rate_hz"]),
        sensors="ideal",
        antialias=0,
        solver=SolverSettings(rtol=float(case["rtol"])),
    )
    t = run.time_s
    out: list[float] = []
    for channel, (b0, b1) in zip(case["channels"], case["blocks"], strict=True):
        sel = (t >= b0 - 1e-12) & (t < b1 - 1e-12)
        x = run[channel][sel]
        out.append(float(np.mean(x)) if x.size else math.nan)
    return {"values": out}


def warm() -> None:
    """Load the compiled simulator in this process (before a pool forks)."""
    from pumpfdi.prototype import simulate

    simulate("eha-mbd7", "constant", duration_s=0.001, sample_rate_hz=5000.0, sensors="ideal")
