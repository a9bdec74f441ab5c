"""The Run's sensors against the library's: a channel noisier than the library's sensor.

Every threshold of the diagnosis is set by the library's healthy scatter, which is that of
the library's sensor set (``design.sensors``, :data:`pumpfdi.analysis.sensors.TYPICAL`, with
the design's per-channel ``[sensors]`` table over it). A Run logged through a noisier
transducer scatters wider in the indicators of that channel and would be called faulty for
it: a 0-400 bar sensor on the accumulator (40 kPa) against the typical 0-100 bar one (10 kPa)
gave 19 false alarms in 60 healthy pre-flight runs (benchmarks/RESULTS.md, "Charge-side
sensors sized to their range"). The white noise of a slow channel can be read off the Run
itself, so the diagnosis leaves such a channel's indicators out, says so, and diagnoses with
the rest (the brief's "diagnose with what is there").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Final

from pumpfdi.analysis.sensors import sensor_specs, white_noise_std
from pumpfdi.run import Run

#: Channels whose sample-to-sample change is the sensor's noise: slow signals against a
#: 20 kHz log (the accumulator pressure moves by a few kPa per revolution). The port
#: pressures, flows and torque carry the piston ripple, which the first difference does not
#: separate from the noise. [-]
CHECKED_CHANNELS: Final = ("p_acc_pa",)
#: A channel whose white noise exceeds the library sensor's by this factor is left out
#: (assumed: twice the noise is four times the variance, and the indicators' healthy
#: scatter then no longer matches the library's; 1.0-1.3x is the estimator's own spread at
#: a few thousand samples). [-]
NOISE_RATIO_MAX: Final = 2.0


def library_noise_std(manifest: Mapping[str, Any], channel: str) -> float:
    """Noise standard deviation of a channel's sensor in the library's sensor set.

    Parameters
    ----------
    manifest : mapping
        The library's manifest (its ``design.sensors``: ``typical`` or ``ideal``, and the
        design's per-channel ``sensor_overrides``).
    channel : str
        Canonical channel name.

    Returns
    -------
    float
        ``sqrt(noise_std^2 + resolution^2 / 12)`` of the library's sensor on that channel (0
        for a perfect one); NaN when the manifest names no sensor set (a library of measured
        runs). [SI]
    """
    design = manifest.get("design") or {}
    sensors = design.get("sensors")
    if sensors not in ("typical", "ideal"):
        return math.nan
    overrides = {k: v for k, v in (design.get("sensor_overrides") or {}).items() if k == channel}
    spec = sensor_specs([channel], str(sensors), overrides)[channel]
    return math.sqrt(spec.noise_std**2 + spec.resolution**2 / 12.0)


def noisy_channels(run: Run, manifest: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    """The checked channels of a Run noisier than the library's sensors.

    Parameters
    ----------
    run : Run
        The Run to diagnose.
    manifest : mapping
        The library's manifest.

    Returns
    -------
    dict
        ``channel -> (run noise, library noise)`` for each channel of
        :data:`CHECKED_CHANNELS` whose white noise exceeds :data:`NOISE_RATIO_MAX` times the
        library sensor's (a library with ideal or unknown sensors is not checked). [SI]
    """
    out = {}
    for ch in CHECKED_CHANNELS:
        ref = library_noise_std(manifest, ch)
        if ch not in run.data.columns or not (math.isfinite(ref) and ref > 0.0):
            continue
        got = white_noise_std(run[ch])
        if math.isfinite(got) and got > NOISE_RATIO_MAX * ref:
            out[ch] = (got, ref)
    return out


def indicators_of(channel: str) -> list[str]:
    """Indicators whose value is computed from a channel (the registry's channel lists)."""
    from pumpfdi.signatures.registry import INDICATORS

    return [
        name
        for name, ind in INDICATORS.items()
        if any(channel in spec.split("|") for spec in ind.channels)
    ]
