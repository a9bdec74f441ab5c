"""What a pre-flight check can see of an accumulator pre-charge loss (docs/diagnosis.md,
"Observability"): the accumulator is seen only through the fluid the lines exchange with it, so
its pressure swing scales with the gas spring's stiffness, and the charge-side sensor's noise
decides how small a loss stands out of the healthy seed scatter."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

SEVERITY = 0.25


def _run(seed: int, severity: float, sensors: str = "typical") -> Any:
    import pumpfdi
    from pumpfdi.faults import FaultInstance, apply_faults, fault_records

    inst = [FaultInstance(pumpfdi.load_faults()["accumulator_precharge_loss"], severity)]
    inst = inst if severity > 0.0 else []
    pump = apply_faults(pumpfdi.load_pump("eha-mbd7"), inst)
    return pumpfdi.simulate(pump, "preflight", seed=seed, sensors=sensors,
                            faults=fault_records(inst))  # fmt: skip


def _p_acc_rms_pa(run: Any) -> float:
    from pumpfdi.signatures.indicators import indicators

    return float(indicators(run)["p_acc_rms_pa"].iloc[0])


def test_swing_grows_with_the_gas_spring_stiffness() -> None:
    """Noise-free: the accumulator's compliance at the charge pressure is V0 (p0/p)^(1/n) / (n p)
    (polytropic gas, Merritt 1967 sec. 5.9; physics.components.accumulator_capacitance_m3_pa),
    so a pre-charge scaled by k swings the accumulator pressure k^(-1/n) times as much for the
    same exchanged volume. The charge side's other compliances (fluid, case) sit in parallel
    and take a little of it: the ratio lies between 90 % of that rise and the rise itself."""
    import pumpfdi

    healthy, faulty = _run(1, 0.0, "ideal"), _run(1, SEVERITY, "ideal")
    circuit = pumpfdi.load_pump("eha-mbd7").circuit
    k = 1.0 - 0.5 * SEVERITY  # faults/accumulator_precharge_loss.toml: scale 1 -> 0.5, linear
    rise = k ** (-1.0 / circuit.polytropic_index)  # 1.100 at 0.25
    ratio = float(np.std(faulty.truth["p_acc_pa"])) / float(np.std(healthy.truth["p_acc_pa"]))
    assert 1.0 + 0.9 * (rise - 1.0) < ratio <= rise * (1.0 + 1e-3)


def test_a_quarter_loss_stands_out_of_the_healthy_scatter_on_the_charge_sensor() -> None:
    """With the typical charge-side sensor (0-100 bar, 10 kPa white noise at 20 kHz) a 0.25
    pre-charge loss moves ``p_acc_rms_pa`` by many healthy seed sigmas (about 15 measured with
    12 seeds; 3 on a 0-400 bar sensor); and the healthy scatter is that of the noise alone,
    near the Cramer-Rao bound sigma / sqrt(N) of an amplitude in white noise."""
    healthy = [_run(100 + s, 0.0) for s in range(6)]
    faulty = [_run(200 + s, SEVERITY) for s in range(3)]
    h = np.array([_p_acc_rms_pa(r) for r in healthy])
    f = np.array([_p_acc_rms_pa(r) for r in faulty])
    sigma_seed = float(np.std(h, ddof=1))
    assert (f.mean() - h.mean()) / sigma_seed > 6.0
    run = healthy[0]
    noise_pa = float(run.meta["sensors"]["specs"]["p_acc_pa"]["noise_std"])
    assert noise_pa == pytest.approx(1e4)  # 0.1 % of 100 bar (analysis.sensors)
    bound = noise_pa / math.sqrt(len(run.data))
    assert 0.3 * bound < sigma_seed < 3.0 * bound
