"""A Run whose channel is noisier than the library's sensor: that channel's indicators are
left out with a note, the rest diagnoses (``pumpfdi.diagnosis.sensing``)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pumpfdi.analysis.sensors import white_noise_std
from pumpfdi.diagnosis.sensing import (
    NOISE_RATIO_MAX,
    indicators_of,
    library_noise_std,
    noisy_channels,
)

# a 0-400 bar transducer on the accumulator: 0.1 % of 400 bar (analysis.sensors)
OLD_ACC = {"p_acc_pa": {"noise_std": 4e4, "resolution": 400e5 / 65536.0}}
TYPICAL = {"design": {"sensors": "typical"}}


def _run(seed: int, overrides: Any = None) -> Any:
    import pumpfdi

    return pumpfdi.simulate("eha-mbd7", "preflight", temp_k=323.15, seed=seed,
                            sensor_overrides=overrides)  # fmt: skip


def test_white_noise_is_read_off_a_slow_signal() -> None:
    # the estimator against known white noise on a slow ramp (the ramp's own differences are
    # 1e-3 of the noise) and on a step (one difference): within 3 % at 20 000 samples
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 20000)
    for sigma in (1e3, 4e4):
        x = 50e5 + 2e5 * t + sigma * rng.standard_normal(t.size)
        x[10000:] += 3e5
        assert white_noise_std(x) == pytest.approx(sigma, rel=0.03)
    assert np.isnan(white_noise_std([1.0, np.nan]))


def test_library_sensor_noise_follows_its_sensor_set() -> None:
    # the typical charge-side sensor: 10 kPa and a 153 Pa step (16 bits over 100 bar)
    assert library_noise_std(TYPICAL, "p_acc_pa") == pytest.approx(
        np.hypot(1e4, 100e5 / 65536.0 / np.sqrt(12.0))
    )
    assert library_noise_std({"design": {"sensors": "ideal"}}, "p_acc_pa") == 0.0
    assert np.isnan(library_noise_std({}, "p_acc_pa"))  # measured runs: no sensor set
    # a library simulated with the fleet's transducer on the channel ([sensors] of its design)
    fleet = {"design": {"sensors": "typical", "sensor_overrides": OLD_ACC}}
    assert library_noise_std(fleet, "p_acc_pa") == pytest.approx(
        np.hypot(4e4, 400e5 / 65536.0 / np.sqrt(12.0))
    )
    assert library_noise_std(fleet, "p_a_pa") == library_noise_std(TYPICAL, "p_a_pa")
    assert set(indicators_of("p_acc_pa")) == {"p_acc_mean_pa", "p_acc_change_pa", "p_acc_rms_pa"}


def test_a_noisier_accumulator_sensor_is_found_and_the_typical_one_is_not() -> None:
    noisy = noisy_channels(_run(5, OLD_ACC), TYPICAL)
    assert set(noisy) == {"p_acc_pa"}
    got, ref = noisy["p_acc_pa"]
    assert got / ref == pytest.approx(4.0, rel=0.1) and got / ref > NOISE_RATIO_MAX
    assert noisy_channels(_run(6), TYPICAL) == {}
    assert noisy_channels(_run(5, OLD_ACC), {"design": {"sensors": "ideal"}}) == {}
    # against a library simulated with that transducer the run is not noisier
    fleet = {"design": {"sensors": "typical", "sensor_overrides": OLD_ACC}}
    assert noisy_channels(_run(5, OLD_ACC), fleet) == {}


def test_diagnose_leaves_the_noisy_channels_indicators_out_and_says_so(tiny: Any) -> None:
    import pumpfdi

    run = _run(7, OLD_ACC)
    d = pumpfdi.diagnose(run, tiny.lib, options=tiny.options)
    note = [n for n in d.notes if n.startswith("p_acc_pa: its white noise")]
    assert len(note) == 1 and "p_acc_rms_pa" in note[0] and "x the library sensor's" in note[0]
    model = pumpfdi.diagnosis.fitted(pumpfdi.open_library(tiny.lib), tiny.options)
    left = {c for c in model.features_ if c in indicators_of("p_acc_pa")}
    assert left and left <= set(d.skipped)  # the tiny library selects all three
    assert all(d.skipped[c] == "its channel is noisier than the library's sensor" for c in left)
    assert d.state in ("healthy", "faulty", "unknown")
    clean = pumpfdi.diagnose(_run(7), tiny.lib, options=tiny.options)
    assert not any(n.startswith("p_acc_pa:") for n in clean.notes)
    assert not any(v == "its channel is noisier than the library's sensor"
                   for v in clean.skipped.values())  # fmt: skip
