"""Envelope analysis finds bearing defects (synthetic 0 dB SNR, simulated) and nothing on a
healthy machine."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pumpfdi.vibro import bearing, detected_defects
from pumpfdi.vibro.indicators import DETECTION_SIGNIFICANCE, channel_indicators

FS, T, FR = 20000.0, 2.0, 25.0  # 1500 r/min, 2 s: 50 revolutions
t = np.arange(int(T * FS)) / FS
theta = 2 * math.pi * FR * t
ORDERS = bearing("6205").orders._asdict()  # CWRU drive-end bearing (measured geometry)


def _impacts(rng: np.random.Generator, order: float, mod) -> np.ndarray:
    # impacts at the defect order with 1 % slip, each ringing a 3 kHz resonance (5 % damping)
    period = 1 / (order * FR)
    tk = np.arange(0.0, T, period) + 0.01 * period * rng.standard_normal(math.ceil(T / period))
    idx = np.clip(np.round(tk * FS).astype(int), 0, t.size - 1)
    imp = np.zeros_like(t)
    np.add.at(imp, idx, mod(idx))
    tt = t[:400]
    ring = np.exp(-2 * math.pi * 0.05 * 3000 * tt) * np.sin(2 * math.pi * 3000 * tt)
    return np.convolve(imp, ring)[: t.size]


def _pump() -> np.ndarray:
    return 2.0 * np.sin(9 * theta) + 0.5 * np.sin(18 * theta + 1)  # piston-passing lines


CASES = {
    "bpfo": (ORDERS["bpfo"], lambda i: 1 + 0.5 * np.cos(theta[i])),  # modulated at shaft rate
    "bpfi": (ORDERS["bpfi"], lambda i: np.clip(np.cos(theta[i]), 0, None) ** 1.5),
    "bsf": (2 * ORDERS["bsf"], lambda i: np.clip(np.cos(ORDERS["ftf"] * theta[i]), 0, None) ** 1.5),
}


@pytest.mark.parametrize("defect", sorted(CASES))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_defect_found_at_0_db_snr(defect: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    order, mod = CASES[defect]
    x = _impacts(rng, order, mod)
    noise = rng.normal(0.0, float(np.std(x)), t.size)  # 0 dB: noise power = impact power
    v, es = channel_indicators(t, theta, x + _pump() + noise, n_pistons=9,
                               bearing_orders=ORDERS)  # fmt: skip
    found = detected_defects(v)
    sig = {d: v[f"env_{d}_sig"] for d in found}
    # the defect is found and is the most significant; an outer or inner race defect alone.
    # A ball defect (2 BSF, cage sidebands) also lights BPFI lines that its family does not
    # explain (measured: BSF 226-300 vs BPFI 116-142): docs/vibro.md, limitations
    assert defect in found and max(sig, key=lambda d: sig[d]) == defect
    if defect != "bsf":
        assert found == [defect]
    # the spectral-kurtosis band holds the 3 kHz resonance
    assert es is not None and es.band_hz[0] < 3000.0 < es.band_hz[1]


@pytest.mark.parametrize("seed", range(8))
def test_nothing_on_a_healthy_machine(seed: int) -> None:
    # false alarms: 8 seeds x 4 defects, each at p < 1e-4 (DETECTION_SIGNIFICANCE): all quiet
    rng = np.random.default_rng(100 + seed)
    v, _ = channel_indicators(t, theta, _pump() + rng.normal(0.0, 1.0, t.size), n_pistons=9,
                              bearing_orders=ORDERS)  # fmt: skip
    assert detected_defects(v) == []
    assert max(v[f"env_{d}_sig"] for d in ("bpfo", "bpfi", "bsf", "ftf")) < DETECTION_SIGNIFICANCE


@pytest.mark.slow
def test_simulated_bearing_defects_are_found() -> None:
    import pumpfdi
    from pumpfdi.faults import apply_fault, load_faults
    from pumpfdi.vibro import add_vibration, vibration_indicators

    pump = pumpfdi.load_pump("eha-mbd7")
    run = pumpfdi.simulate(pump, load="ports", p_a_pa=153e5, p_b_pa=50e5,
                           speed_rad_s=10366 * math.pi / 30, duration_s=0.2,
                           sample_rate_hz=50000.0)  # fmt: skip
    faults = load_faults()
    healthy = vibration_indicators(add_vibration(run, pump, seed=1))
    assert detected_defects(healthy) == []
    # outer race: found alone at every size; inner race and ball: the right defect is the most
    # significant (a ball defect also lights weak BPFI lines: docs/vibro.md, limitations)
    for fid, defect in (("bearing_outer_race", "bpfo"), ("bearing_inner_race", "bpfi"),
                        ("bearing_ball", "bsf")):  # fmt: skip
        for severity in (0.25, 1.0):
            pset = apply_fault(pump, faults[fid], severity)
            v = vibration_indicators(add_vibration(run, pset, seed=1))
            found = detected_defects(v)
            sig = {d: v[f"env_{d}_sig"] for d in found}
            assert found and max(sig, key=lambda d: sig[d]) == defect, (fid, severity, sig)
            if defect == "bpfo":
                assert found == ["bpfo"]
            # the non-synchronous vibration grows with the defect
            assert v["accel_residual_rms_m_s2"] > 10 * healthy["accel_residual_rms_m_s2"]
