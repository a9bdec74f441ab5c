"""Plausibility limits of live samples: a value outside them is counted and dropped (NaN).

A live bus carries whatever a failing sensor or a misconfigured node sends. Decoded samples
are checked in SI against the limits below (one per canonical channel family); CAN signals are
first checked against the range their database declares (``[min|max]`` of the DBC). A sample
outside either is *out of range*: counted per channel, replaced by NaN (never clipped: a
clipped value would look like a real one), so the window's resampling leaves a gap there.
NaN and infinite values are counted separately and also become NaN.

Each limit is an assumption with its reason (no standard gives them):

- pressures (absolute, ``*_pa``): 0 to 1e8 Pa (1000 bar): an absolute pressure is never
  negative; 1000 bar is about three times the highest relief setting of the shipped pumps
  (about 375 bar, docs/prototype.md), so no working circuit reaches it;
- shaft speed: |w| <= 5000 rad/s (about 48 000 rpm): over twice the fastest EHA motors
  (about 20 000 rpm);
- shaft angle: any finite value (wrapped or unwrapped);
- flows: |q| <= 1e-2 m3/s (600 L/min): two orders above an EHA pump's delivery;
- shaft torque: |T| <= 1e4 N m: two orders above an EHA motor's;
- fluid temperature: 150 K to 500 K (-123 to +227 degC): outside any hydraulic fluid's
  liquid range;
- rod position: |x| <= 10 m; housing acceleration: |a| <= 1e5 m/s2 (about 10 000 g);
  microphone pressure: |p| <= 1e5 Pa (194 dB SPL).
"""

from __future__ import annotations

import math
import re
from typing import Final

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

#: Channel pattern -> (lowest, highest) plausible SI value (module docstring).
LIMITS: Final[tuple[tuple[re.Pattern[str], float, float], ...]] = tuple(
    (re.compile(p), lo, hi)
    for p, lo, hi in (
        (r"^p_(a|b|acc|case|chamber_\d+)_pa$", 0.0, 1e8),
        (r"^shaft_speed_rad_s$", -5000.0, 5000.0),
        (r"^shaft_angle_rad$", -math.inf, math.inf),
        (r"^q_[a-z0-9_]+_m3_s$", -1e-2, 1e-2),
        (r"^torque_shaft_nm$", -1e4, 1e4),
        (r"^temp_fluid_k$", 150.0, 500.0),
        (r"^jack_pos_m$", -10.0, 10.0),
        (r"^accel_[a-z0-9]+_[xyz]_m_s2$", -1e5, 1e5),
        (r"^mic_[a-z0-9]+_pa$", -1e5, 1e5),
    )
)


def limits(channel: str) -> tuple[float, float]:
    """Plausible SI range of a canonical channel (``(-inf, inf)`` when none is set).

    Examples
    --------
    >>> limits("p_acc_pa"), limits("temp_fluid_k")
    ((0.0, 100000000.0), (150.0, 500.0))
    """
    for rx, lo, hi in LIMITS:
        if rx.match(channel):
            return lo, hi
    return -math.inf, math.inf


def screen(channel: str, values: Array) -> tuple[Array, int, int]:
    """Replace implausible and non-finite values by NaN.

    Parameters
    ----------
    channel : str
        Canonical channel.
    values : ndarray
        SI values. [-]

    Returns
    -------
    tuple
        ``(values with NaN, count out of range, count NaN or inf)``.

    Examples
    --------
    >>> v, bad, nan = screen("p_a_pa", np.array([1e5, -5.0, np.nan, 2e8, np.inf]))
    >>> v.tolist()[:1], bad, nan
    ([100000.0], 2, 2)
    """
    v = np.asarray(values, dtype=np.float64)
    nonfinite = ~np.isfinite(v)
    lo, hi = limits(channel)
    with np.errstate(invalid="ignore"):
        out_range = ~nonfinite & ((v < lo) | (v > hi))
    n_nan, n_bad = int(nonfinite.sum()), int(out_range.sum())
    if n_nan or n_bad:
        v = np.where(nonfinite | out_range, np.nan, v)
    return v, n_bad, n_nan
