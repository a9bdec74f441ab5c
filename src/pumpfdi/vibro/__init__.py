"""The vibroacoustic chain and vibration-based fault indicators (DESIGN.md "vibro/").

Chamber pressures of a simulated Run become housing vibration and radiated sound, after the
lumped-parameter / finite-element / boundary-element chain of ``000_d20ade2252bb5709.txt``:

* :mod:`.excitation`: forces and moments on the valve plate, swash plate or drive flange and
  the shaft bearings (``000`` eq. 1-2, generalised to the bent axis);
* :mod:`.modal`, :mod:`.housing`: modal data files (TOML + schema) and the shipped sets;
* :mod:`.response`: modal forced response (``000`` eq. 4-6);
* :mod:`.radiation`: equivalent-source radiation to ISO 3745 hemisphere points, SPL per
  harmonic and dB(A);
* :mod:`.bearings`, :mod:`.defects`: the bearing catalogue and localised bearing defects;
* :mod:`.chain`: :func:`add_vibration` (accelerometer and microphone channels through the
  shared sensor models) and :func:`sound_levels`;
* :mod:`.indicators`: vibration indicators for simulated and measured data alike
  (:func:`vibration_indicators`, joined to ``pumpfdi.signatures.indicators``), and
  :func:`read_accel_table` / :func:`with_bearing` for measured files.

This package imports the Run, analysis, physics and params only (tests/test_layering.py).
"""

from __future__ import annotations

from pumpfdi.vibro.bearings import BearingGeometry, bearing, catalogue, custom_bearing
from pumpfdi.vibro.chain import add_vibration, pump_bearing, sound_levels, vibro_response
from pumpfdi.vibro.excitation import Excitation, excitation, harmonics
from pumpfdi.vibro.indicators import (
    DETECTION_SIGNIFICANCE,
    detected_defects,
    vibration_indicators,
)
from pumpfdi.vibro.measured import read_accel_table, with_bearing
from pumpfdi.vibro.modal import ModalSet, load_modal, modal_sets
from pumpfdi.vibro.radiation import SoundLevels, hemisphere_points

__all__ = [
    "DETECTION_SIGNIFICANCE",
    "BearingGeometry",
    "Excitation",
    "ModalSet",
    "SoundLevels",
    "add_vibration",
    "bearing",
    "catalogue",
    "custom_bearing",
    "detected_defects",
    "excitation",
    "harmonics",
    "hemisphere_points",
    "load_modal",
    "modal_sets",
    "pump_bearing",
    "read_accel_table",
    "sound_levels",
    "vibration_indicators",
    "vibro_response",
    "with_bearing",
]
