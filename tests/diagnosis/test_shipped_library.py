"""The shipped diagnosis library is current, covers its design, and can set a 1 % threshold.

Skipped while the library is not built (a fresh clone of a branch that changed the profile or
the prototype before its rebuild): the command is in the skip reason.

No simulation: the case keys of the shipped design (parameter set, fault files, profile, code
and feature-block versions) must all be in the library; regenerate it with the command in
signatures/README.md after changing any of them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "signatures" / "eha-mbd7-diagnosis"
DESIGN = ROOT / "signatures" / "eha-mbd7-diagnosis.toml"


@pytest.fixture(scope="module")
def shipped():  # type: ignore[no-untyped-def]
    from pumpfdi.signatures.library import open_library

    if not LIB.is_dir():  # built by one command (signatures/README.md), then checked here
        pytest.skip(
            "signatures/eha-mbd7-diagnosis is not built: pumpfdi signatures build --design "
            "signatures/eha-mbd7-diagnosis.toml --out signatures/eha-mbd7-diagnosis"
        )
    return open_library(LIB)


def test_shipped_diagnosis_library_matches_its_design_and_the_code(shipped) -> None:
    from pumpfdi.diagnosis.features import feature_blocks
    from pumpfdi.signatures.build import keyed_cases
    from pumpfdi.signatures.sweep import SweepDesign, load_design

    design = load_design(DESIGN)
    assert SweepDesign.from_dict(shipped.manifest["design"]) == design
    keys = {k for k, _, _ in keyed_cases(design, feature_blocks())}
    assert keys == set(shipped.table["case_key"]), "stale: rebuild (signatures/README.md)"


def test_shipped_diagnosis_library_covers_the_preflight_condition_space(shipped) -> None:
    t = shipped.table
    healthy = t[t["fault_mode"] == "nominal"]
    # issue 8: enough healthy runs for a 1 % conformal threshold (needs 1/0.01 - 1 = 99)
    assert len(healthy) >= 99
    # 30-80 degC, 50 +-3 bar (the conditions measured on each run, 0.5 K / 0.2 bar sensor
    # tolerance)
    assert healthy["temp_mean_k"].min() < 303.15 + 0.5 and healthy["temp_mean_k"].max() > 352.65
    assert healthy["cond_charge_pa"].min() < 47.2e5 and healthy["cond_charge_pa"].max() > 52.8e5
    pairs = t[t["fault_2"].fillna("") != ""]["fault_mode"].nunique()
    assert pairs == 28  # every pair of the 8 faults
    assert np.isfinite(t["decay_tau_s"]).mean() > 0.95  # the 2 ms unloading gives a decay
    size = sum(f.stat().st_size for f in LIB.rglob("*") if f.is_file())
    assert size < 10e6  # shipped only while under 10 MB (issue 8)
