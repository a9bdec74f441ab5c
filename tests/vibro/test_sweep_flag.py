"""The signature sweep's vibration flag: cases carry the vibration indicators."""

from __future__ import annotations

import math

import pytest

from pumpfdi.signatures.sweep import Case, SweepDesign, case_key


def test_flag_changes_case_keys_only_when_set() -> None:
    # a library built without the flag keeps its case keys (settings unchanged)
    case = Case((), {}, "c0", 0)
    kw = {"params_hash": "h", "faulted_params_hash": "h", "fault_definitions": [], "profile": {}}
    plain = case_key(case, design=SweepDesign(), **kw)
    assert plain == case_key(case, design=SweepDesign(vibration=False), **kw)
    assert plain != case_key(case, design=SweepDesign(vibration=True), **kw)


@pytest.mark.slow
def test_vibration_case_has_vibration_indicators() -> None:
    from pumpfdi.signatures.execute import simulate_case

    design = SweepDesign(profile="preflight", vibration=True, seeds=(0,)).to_dict()
    case = {"key": "k", "faults": [["bearing_outer_race", 1.0]], "condition": {},
            "condition_id": "c0", "seed": 0}  # fmt: skip
    values, run = simulate_case(design, case)
    assert any(c.startswith("accel_") for c in run.channels)
    assert (
        math.isfinite(values["accel_residual_rms_m_s2"]) and values["accel_residual_rms_m_s2"] > 0
    )
    assert math.isfinite(values["env_bpfo_sig"])
