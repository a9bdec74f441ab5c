"""The ``compliance`` feature block: the unloading decay time constant referred to the fluid's
reference viscosity (``pumpfdi.diagnosis.features.decay_tau_ref_s``), on simulated pre-flight
runs of eha-mbd7 (typical sensors, the same noise seed for the runs compared)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest


def _run(temp_c: float, seed: int, faults: list[tuple[str, float]]) -> Any:
    import pumpfdi
    from pumpfdi.faults import FaultInstance, apply_faults, fault_records

    specs = pumpfdi.load_faults()
    inst = [FaultInstance(specs[f], s) for f, s in faults]
    pump = apply_faults(pumpfdi.load_pump("eha-mbd7"), inst)
    return pumpfdi.simulate(pump, "preflight", temp_k=273.15 + temp_c, seed=seed,
                            faults=fault_records(inst))  # fmt: skip


@pytest.fixture(scope="module")
def runs() -> dict[str, Any]:
    return {
        "40": _run(40.0, 5, []),
        "70": _run(70.0, 5, []),
        "air": _run(40.0, 5, [("fluid_aeration", 0.5)]),
    }


def _capacitance_1_pa(temp_k: float, air_fraction: float) -> float:
    """Mean line compliance per unit volume over the unloading's 50-70 bar: the fluid's
    effective bulk modulus (liquid tangent modulus at the temperature, free air isothermal as
    the prototype's ``AIR_N = 1``) plus the line walls' (``ModelOptions.wall_bulk_modulus_pa``).
    [1/Pa]"""
    from pumpfdi.physics.fluid import (
        bulk_modulus_at_temperature_pa,
        effective_bulk_modulus_pa,
        fluid_properties,
        tangent_bulk_modulus_pa,
    )
    from pumpfdi.prototype.model import ModelOptions

    fl = fluid_properties("MIL-PRF-83282")
    kt = bulk_modulus_at_temperature_pa(
        temp_k, fl.bulk_modulus_ref_pa, fl.bulk_modulus_temp_coeff_1_k, fl.temp_ref_k
    )
    p = np.linspace(50e5, 70e5, 201)  # the unloading: from the 3000 rpm hold to the charge
    k = effective_bulk_modulus_pa(
        p, tangent_bulk_modulus_pa(p, kt, fl.bulk_modulus_slope), air_fraction, 101325.0, 1.0
    )
    return float(np.mean(1.0 / k) + 1.0 / ModelOptions().wall_bulk_modulus_pa)


def test_viscosity_removed_capacitance_law_left(runs: dict[str, Any]) -> None:
    """tau = C / G with G ~ 1 / eta (003 eq. 3): referred to one viscosity, what is left of
    the 40 -> 70 degC change is the capacitance's bulk-modulus law."""
    import pumpfdi
    from pumpfdi.diagnosis.features import decay_tau_ref_s
    from pumpfdi.signatures.indicators import unloading_decay

    pump = pumpfdi.load_pump("eha-mbd7")
    raw = unloading_decay(runs["40"])[0] / unloading_decay(runs["70"])[0]
    # the raw decay speeds up about twofold (11.9 ms at 30 degC, 3.9 ms at 80 degC: the
    # profile's comment); the viscosity alone falls by more than that between 40 and 70 degC
    assert raw > 1.5
    ref = decay_tau_ref_s(runs["70"], pump) / decay_tau_ref_s(runs["40"], pump)
    law = _capacitance_1_pa(343.15, 0.002) / _capacitance_1_pa(313.15, 0.002)
    # tolerance 5 %: the gap heights' thermal expansion (not a viscosity effect) stays in the
    # ratio (measured 0.9 % off the capacitance law with seed 5)
    assert math.isclose(ref, law, rel_tol=0.05), (ref, law)


def test_aeration_raises_the_referred_decay_as_the_bulk_modulus_law(
    runs: dict[str, Any],
) -> None:
    """Entrained air (faults/fluid_aeration.toml at 0.5: 1.1 % free air) lowers the effective
    bulk modulus: the referred decay grows by the capacitance change, not by the viscosity."""
    import pumpfdi
    from pumpfdi.diagnosis.features import decay_tau_ref_s

    pump = pumpfdi.load_pump("eha-mbd7")
    got = decay_tau_ref_s(runs["air"], pump) / decay_tau_ref_s(runs["40"], pump) - 1.0
    air = 0.002 + 0.5 * (0.02 - 0.002)  # the fault's linear drift from nominal to 2 %
    want = _capacitance_1_pa(313.15, air) / _capacitance_1_pa(313.15, 0.002) - 1.0
    # +3.5 % predicted; tolerance 25 % of it: the first-order fit weighs the 50-70 bar range
    # unevenly (air matters most at its low end) and the chambers' and case volumes are not in
    # the line law (measured +3.2 %); the healthy seed scatter of the decay is 0.3 %
    assert want * 0.75 < got < want * 1.25, (got, want)
