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


# ---------------------------------------------------------------- where the shaft stops
# On the speed-driven pre-flight profile the standstill angle is the speed scale times the
# profile's total turn (measured: 45.00 deg of the 51.43 deg piston pitch at speed scale 1,
# 48.85 deg at 1.0015, where one piston stands over the valve-plate land between the kidneys).
OPEN_SCALE, TRAPPED_SCALE = 1.0, 1.0015


def _ideal(speed_scale: float, temp_k: float = 327.0) -> Any:
    import pumpfdi
    from pumpfdi.prototype import load_profile
    from pumpfdi.signatures.sweep import scaled_profile

    prof = scaled_profile(load_profile("preflight"), speed_scale)
    return pumpfdi.simulate("eha-mbd7", prof, temp_k=temp_k, sensors="ideal", seed=1)


@pytest.fixture(scope="module")
def stops() -> dict[str, Any]:
    return {"open": _ideal(OPEN_SCALE), "trapped": _ideal(TRAPPED_SCALE)}


def test_chamber_referral_is_one_when_open_and_periodic_with_the_pitch() -> None:
    """Every chamber on a kidney slot: no referral; the valve plate repeats every 2 pi / 7."""
    import pumpfdi
    from pumpfdi.diagnosis.features import chamber_referral

    pump = pumpfdi.load_pump("eha-mbd7")
    pitch = 2.0 * math.pi / 7.0
    assert chamber_referral(pump, 327.0, math.radians(45.0)) == 1.0
    k = chamber_referral(pump, 327.0, math.radians(48.85))
    assert math.isclose(chamber_referral(pump, 327.0, math.radians(48.85) + pitch), k,
                        rel_tol=1e-9)  # fmt: skip
    # one chamber's piston gap + mean land is 3.3 % of the lines' conductance, its volume 0.4-
    # 1.3 % of theirs (eha-mbd7, 54 degC): a trapped chamber slows the decay by 2-3.1 %
    assert 1.0 / 1.031 < k < 1.0 / 1.02, k
    assert math.isnan(chamber_referral(pump, 327.0, math.nan))


def test_standstill_angle_is_the_shaft_angle_at_rest(stops: dict[str, Any]) -> None:
    from pumpfdi.diagnosis.features import standstill_angle_rad

    for run in stops.values():
        want = float(run.truth["shaft_angle_rad"].to_numpy()[-1]) % (2.0 * math.pi)
        got = standstill_angle_rad(run)
        # within two encoder counts (4096 per revolution, analysis.sensors TYPICAL)
        assert abs(math.remainder(got - want, 2.0 * math.pi)) < 2 * 2.0 * math.pi / 4096


def test_trapped_chamber_decay_is_referred_to_the_open_one(stops: dict[str, Any]) -> None:
    """A piston stopped over the land (issue 8: the 5.9-10.3 sigma healthy tail of the
    feature): the raw decay is 2.5 % slower, the referred one within 0.5 % of the open stop.
    The old feature (viscosity referral only) keeps the 2.5 % and fails the 0.5 % bound."""
    import pumpfdi
    from pumpfdi.diagnosis.features import decay_tau_ref_s, viscosity_ratio
    from pumpfdi.signatures.indicators import unloading_decay

    pump = pumpfdi.load_pump("eha-mbd7")
    raw = unloading_decay(stops["trapped"])[0] / unloading_decay(stops["open"])[0]
    assert raw > 1.015, raw  # measured 1.025 (ideal sensors, 54 degC)
    old = (unloading_decay(stops["trapped"])[0] * viscosity_ratio(stops["trapped"], pump)) / (
        unloading_decay(stops["open"])[0] * viscosity_ratio(stops["open"], pump)
    )
    assert old > 1.015, old
    ref = decay_tau_ref_s(stops["trapped"], pump) / decay_tau_ref_s(stops["open"], pump)
    # 0.5 %: about one healthy seed-sigma of the feature (0.3-0.6 % at 30-80 degC); the
    # quasi-static two-node reduction was measured 0.23 % off the simulated decay here
    assert abs(ref - 1.0) < 0.005, ref


def test_open_stop_decay_is_the_lines_c_over_g(stops: dict[str, Any]) -> None:
    """Ideal-sensor decay (the library's rtol 1e-4) against the analytic R C of
    :func:`lines_volume_per_conductance_pa_s` times the fluid-and-wall compliance (003 Fig. 6)."""
    import pumpfdi
    from pumpfdi.diagnosis.features import lines_volume_per_conductance_pa_s, standstill_angle_rad
    from pumpfdi.signatures.indicators import unloading_decay

    pump = pumpfdi.load_pump("eha-mbd7")
    run = stops["open"]
    want = lines_volume_per_conductance_pa_s(
        pump, 327.0, standstill_angle_rad(run)
    ) * _capacitance_1_pa(327.0, 0.002)
    got = unloading_decay(run)[0]
    # 3 %: the compliance is averaged over 50-70 bar with equal weights while the fit weighs
    # the decay's start; the case and chamber walls are not in the line law (measured 0.6 %)
    assert math.isclose(got, want, rel_tol=0.03), (got, want)


def test_no_shaft_angle_no_referred_decay(stops: dict[str, Any]) -> None:
    """Without the angle channel the stop cannot be referred: NaN, not the unreferred value
    (which could be 3 % off, module docstring of features)."""
    import pumpfdi
    from pumpfdi.diagnosis.features import decay_tau_ref_s
    from pumpfdi.run import Run

    run = stops["open"]
    blind = Run(run.data.drop(columns=["shaft_angle_rad"]), run.meta)
    assert math.isnan(decay_tau_ref_s(blind, pumpfdi.load_pump("eha-mbd7")))
