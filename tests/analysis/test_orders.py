"""Order tracking and the piston-asymmetry ratio on synthetic flows of known order content."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pumpfdi.analysis.orders import samples_per_rev
from pumpfdi.signatures import asymmetry_ratio, indicators, order_spectrum
from tests.signatures.synth import NOISE_FS, Q_FS_M3_S, constant, speed_run

Q0 = 1e-4  # mean flow 6 L/min (assumed test value)
A7, A14 = 2e-6, 1e-6  # piston-order ripple amplitudes (assumed test values)
SIGMA_Q = NOISE_FS * Q_FS_M3_S  # 0.3 % FS flow noise, 000 Table 3 class

SPEEDS = {
    "500 rad/s": constant(500.0),
    "1000 rad/s": constant(1000.0),
    "ramp 400->1100 rad/s": lambda t: 400.0 + 1400.0 * t,  # slow ramp over the 0.5 s run
}


def symmetric(theta: np.ndarray) -> np.ndarray:
    """Flow of a symmetric 7-piston pump: only orders 0, 7, 14."""
    return Q0 + A7 * np.sin(7 * theta + 0.2) + A14 * np.sin(14 * theta)


def asym_ratio(run) -> float:
    return float(indicators(run).iloc[0]["q_a_order_asym"])


@pytest.mark.parametrize("speed", SPEEDS.values(), ids=SPEEDS.keys())
def test_only_k_multiples_gives_zero_ratio(speed) -> None:
    run = speed_run(speed, {"q_a_m3_s": symmetric})
    # noise-free: only spline interpolation error can leak into other orders (< 1e-6 measured
    # 1e-12; 1e-6 leaves margin for other sample-phase alignments)
    assert asym_ratio(run) < 1e-6


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("speed", SPEEDS.values(), ids=SPEEDS.keys())
def test_only_k_multiples_under_sensor_noise(speed, seed) -> None:
    run = speed_run(speed, {"q_a_m3_s": symmetric}, noise={"q_a_m3_s": SIGMA_Q}, seed=seed)
    # Undebiased, white noise of 0.3 % FS would put about 14/63 * sigma^2 / M into the 14
    # non-k orders of 1..21: with M = 40 revolutions that is ~1.6e-15 against an AC power of
    # 2.5e-12, a ratio of ~6e-4. The debiasing removes it on average; 0.01 bounds the
    # remaining scatter (a 1st-order amplitude of ~10 % of A7 would give 0.01).
    assert asym_ratio(run) < 0.01


@pytest.mark.parametrize("speed", SPEEDS.values(), ids=SPEEDS.keys())
def test_first_order_component_gives_hand_computed_ratio(speed) -> None:
    a1 = 1e-6
    run = speed_run(speed, {"q_a_m3_s": lambda th: symmetric(th) + a1 * np.sin(th + 1.0)})
    expected = a1**2 / (a1**2 + A7**2 + A14**2)  # = 1/6: mean-square powers A^2/2 cancel
    assert asym_ratio(run) == pytest.approx(expected, rel=1e-3)  # spline error ~1e-5 measured


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("speed", SPEEDS.values(), ids=SPEEDS.keys())
def test_ratio_speed_invariant_under_noise(speed, seed) -> None:
    a1 = 1e-6
    run = speed_run(
        speed,
        {"q_a_m3_s": lambda th: symmetric(th) + a1 * np.sin(th + 1.0)},
        noise={"q_a_m3_s": SIGMA_Q},
        seed=seed,
    )
    # noise in one order bin after M >= 40 revolutions: std of the power estimate ~
    # 2 sigma A1 / sqrt(M N/2) relative ~ 3 %; 5 % relative bounds it
    assert asym_ratio(run) == pytest.approx(1 / 6, rel=0.05)


def test_second_order_counts_and_multiple_of_k_does_not() -> None:
    run = speed_run(
        constant(800.0),
        {
            "q_a_m3_s": lambda th: (
                Q0 + A7 * np.sin(7 * th) + A7 * np.sin(2 * th) + A7 * np.sin(21 * th)
            )
        },
    )
    # orders 2 (non-k), 7 and 21 (k multiples) of equal amplitude: 1/3
    assert asym_ratio(run) == pytest.approx(1 / 3, rel=1e-3)


def test_negative_speed_and_wrapped_angle_channel() -> None:
    a1 = 1e-6
    chans = {"q_a_m3_s": lambda th: symmetric(th) + a1 * np.sin(th + 1.0)}
    rev = speed_run(constant(-900.0), chans)
    wrapped = speed_run(constant(900.0), chans, angle_channel=True, wrap=True)
    assert "shaft_speed_rad_s" not in wrapped.channels  # speed derived from the angle
    for run in (rev, wrapped):
        assert asym_ratio(run) == pytest.approx(1 / 6, rel=1e-3)  # as above


def test_pistons_from_meta() -> None:
    # a 9-piston pump (000's pump): order 7 is then a non-k order, 9 a k order
    run = speed_run(
        constant(800.0),
        {"q_a_m3_s": lambda th: Q0 + A7 * np.sin(9 * th) + A7 * np.sin(7 * th)},
        meta={"n_pistons": 9},
    )
    assert asym_ratio(run) == pytest.approx(0.5, rel=1e-3)  # equal amplitudes


def test_too_slow_sampling_gives_nan() -> None:
    # 20 kHz at 10000 rad/s is 12.6 samples per revolution: orders >= 6 are not resolved, so
    # the order-7 energy cannot be measured and the ratio is undefined (NaN, not a number
    # made of aliases)
    run = speed_run(constant(10_000.0), {"q_a_m3_s": symmetric})
    assert math.isnan(asym_ratio(run))


def test_order_amplitudes_and_sa_noise_reduction() -> None:
    th = np.linspace(0.0, 2 * np.pi * 64, 64 * 200 + 1)
    rng = np.random.default_rng(1)
    sp = order_spectrum(th, 2.0 + 0.1 * np.sin(3 * th) + 0.05 * rng.standard_normal(th.size))
    assert sp is not None and sp.n_revolutions == 63  # 64 turns, one for the detrending
    assert sp.amplitude[0] == pytest.approx(2.0, abs=1e-3)  # mean; noise/sqrt(12800) ~ 4e-4
    assert sp.amplitude[3] == pytest.approx(0.1, rel=0.05)  # noise amp per bin ~ 6e-4 -> <1 %
    # residual noise power estimate: white noise 0.05^2 spread over N/2 bins, averaged M times
    per_bin = 2 * 0.05**2 / (sp.samples_per_rev * 63)
    assert np.median(sp.noise_power[5:]) == pytest.approx(per_bin, rel=0.5)  # chi2 scatter


def test_grid_is_multiple_of_k_and_covers_time_samples() -> None:
    for n_t, k in ((126.0, 7), (289.4, 7), (40.0, 9), (5000.0, 7)):
        n = samples_per_rev(n_t, k)
        assert n % k == 0 and n >= n_t and n >= 8 * k


@given(
    a1=st.floats(0.0, 2.0),
    a2=st.floats(0.0, 2.0),
    a7=st.floats(0.05, 2.0),
    phase=st.floats(0.0, 2 * np.pi),
    revs=st.integers(6, 30),
)
def test_ratio_is_power_share_of_non_k_orders(a1, a2, a7, phase, revs) -> None:
    # any amplitudes and phases: ratio = (a1^2 + a2^2) / (a1^2 + a2^2 + a7^2) (Parseval)
    th = np.linspace(0.0, 2 * np.pi * revs, revs * 150 + 1)
    x = 5.0 + a1 * np.sin(th + phase) + a2 * np.cos(2 * th) + a7 * np.sin(7 * th - phase)
    sp = order_spectrum(th, x, max_order=21)
    expected = (a1**2 + a2**2) / (a1**2 + a2**2 + a7**2)
    # cubic-spline error at 150 samples/rev, mostly at the record ends: 5e-6 seen; 1e-4 bound
    assert asymmetry_ratio(sp, 7, 21) == pytest.approx(expected, abs=1e-4)


def test_registry_targets_are_shipped_faults() -> None:
    from pumpfdi.faults import load_faults
    from pumpfdi.signatures import INDICATORS

    shipped = set(load_faults())
    for ind in INDICATORS.values():
        assert set(ind.targets) <= shipped, ind.name
    targeted = {f for ind in INDICATORS.values() for f in ind.targets}
    assert targeted == shipped  # every fault has at least one indicator aimed at it


def test_constant_noisy_signal_has_no_ratio() -> None:
    # an imposed (constant) pressure with 0.3 % FS noise: the AC power is all noise, the ratio
    # of two debiased near-zero powers would be arbitrary -> NaN
    run = speed_run(
        constant(1000.0),
        {"p_a_pa": lambda th: np.full_like(th, 153e5)},
        noise={"p_a_pa": NOISE_FS * 400e5},
        seed=2,
    )
    assert math.isnan(float(indicators(run).iloc[0]["p_a_order_asym"]))


@pytest.mark.parametrize(
    "trend",
    [lambda t: 5e-5 * t / 0.5, lambda t: 3e-5 * (1 - np.exp(-t / 0.1))],
    ids=["linear build-up", "first-order build-up"],
)
def test_trend_does_not_fake_asymmetry(trend) -> None:
    # a flow level that changes during the window (pressure building up): without the
    # one-revolution detrending, each SA block would carry a ramp, i.e. a sawtooth with power
    # at every order (measured 0.4 on a simulated 003 Fig. 6 cycle)
    t = np.arange(0.0, 0.5, 1 / 20_000.0)
    base = speed_run(constant(900.0), {"q_a_m3_s": symmetric})
    data = base.data.copy()
    data["q_a_m3_s"] = data["q_a_m3_s"] + trend(t)
    from pumpfdi.run import Run

    # 1e-3: the exponential's curvature within one revolution is not removed by the
    # (linear-exact) moving mean; measured below 1e-4
    assert asym_ratio(Run(data)) < 1e-3
