"""Tests of pumpfdi.vibro (vibroacoustic chain, bearing defects, vibration indicators)."""
