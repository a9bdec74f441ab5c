"""Signal analysis shared by every layer that makes or reads Runs (DESIGN.md "analysis/").

One implementation each, used by the prototype (sensor models, anti-aliasing), the signature
indicators (order tracking) and the vibroacoustic chain (spectra, envelope), so that simulated
and measured data go through the same code:

* :mod:`.orders`: shaft angle from angle or speed channels, resampling to uniform shaft angle,
  synchronous averaging (``001_5fed4d758220a839.txt`` 3.5), noise-debiased order spectra,
  piston-asymmetry ratio, ripple rate (``002_32ae803d20fa2a0a.txt`` eq. 14);
* :mod:`.sensors`: per-channel sensor models (rate, noise, bias, resolution) and the
  anti-aliasing filter of an acquisition chain.

This package imports only the Run and the base modules.
"""

from __future__ import annotations

from pumpfdi.analysis.orders import (
    OrderSpectrum,
    asymmetry_ratio,
    bridged,
    order_spectrum,
    ripple_rate,
    run_order_spectrum,
    samples_per_rev,
    shaft_angle_rad,
)
from pumpfdi.analysis.sensors import (
    SENSOR_SETS,
    SensorSpec,
    antialias_decimate,
    measure,
    sensor_specs,
)

__all__ = [
    "SENSOR_SETS",
    "OrderSpectrum",
    "SensorSpec",
    "antialias_decimate",
    "asymmetry_ratio",
    "bridged",
    "measure",
    "order_spectrum",
    "ripple_rate",
    "run_order_spectrum",
    "samples_per_rev",
    "sensor_specs",
    "shaft_angle_rad",
]
