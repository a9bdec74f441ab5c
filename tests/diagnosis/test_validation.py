"""EKF estimates against the prototype's own parameters (issue 8 item 2), a few small cases.

The fuller held-out campaign is ``benchmarks/bench_ekf_validation.py`` (docs/validation.md);
these cases use severities, temperatures and seeds of neither its sets nor the tuning set.
Criteria (issue 8): within 15 % of the equivalent computed from the run's own parameter set, and
covered by the +-2 sigma band.
"""

from __future__ import annotations

import pytest

import pumpfdi
from pumpfdi.diagnosis import health as hp
from pumpfdi.diagnosis.estimate import estimate_health
from pumpfdi.faults import apply_faults, apply_sensor_faults, fault_records, parse_fault_args
from pumpfdi.params import ParameterSet

from .conftest import CONVERGED

CASES = {
    # fault, temperature [degC], seed, parameters checked
    "plate wear": ("distribution_plate_wear=0.6", 52.0, 31,
                   ("drain_a_conductance_m3_s_pa", "drain_b_conductance_m3_s_pa")),
    "sensor bias": ("pressure_sensor_bias=0.6", 44.0, 32, ("p_a_bias_pa",)),
    "check valve leak": ("refeed_check_valve_leak[valve=a]=1.0", 42.0, 33,
                         ("check_a_leak_area_m2",)),
}  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_estimate_converges_to_the_equivalent(pump: ParameterSet, case: str) -> None:
    arg, temp_c, seed, names = CASES[case]
    faults = parse_fault_args([arg])
    faulted = apply_faults(pump, faults)
    run = pumpfdi.simulate(faulted, "preflight", temp_k=temp_c + 273.15, seed=seed,
                           faults=fault_records(faults), solver=CONVERGED)  # fmt: skip
    run = apply_sensor_faults(run, faults)
    est = estimate_health(run, pump)
    assert not est.diverged, est.reason
    truth = hp.equivalent_health(faulted, est.conditions, points=est.points, faults=faults,
                                 load_orifice_area_m2=1.5e-6)  # fmt: skip
    for name in names:
        e, s, t = est.estimates[name], est.sigmas[name], truth[name]
        assert abs(e - t) <= 0.15 * abs(t), (name, e, t)  # issue 8: within 15 %
        assert abs(e - t) <= 2.0 * s, (name, e, t, s)  # and inside the +-2 sigma band
        # and it moved away from the healthy pump's value by more than its own spread
        assert abs(e - est.nominal[name]) > 2.0 * s, (name, e, est.nominal[name], s)
