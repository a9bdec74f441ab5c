"""Unit parsing (pumpfdi.units): the exact table, pint for other spellings, gauge pressures."""

from __future__ import annotations

import math

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.units import P_ATM_PA, conversion, from_si, si_unit, to_si

# Exact definitions (NIST SP 811 appendix B): 1 lbf = 4.4482216152605 N, 1 in = 0.0254 m,
# 1 psi = 6894.757293168 Pa, 1 US gal = 3.785411784e-3 m3; degF = K * 9/5 - 459.67.
_LBF_IN = 4.4482216152605 * 0.0254
_CASES = [
    ("psi", "Pa", 6894.757293168, 0.0),
    ("kPa", "Pa", 1e3, 0.0),
    ("MPa", "Pa", 1e6, 0.0),
    ("lbf in", "N m", _LBF_IN, 0.0),
    ("lbf*in", "N m", _LBF_IN, 0.0),
    ("in*lbf", "N m", _LBF_IN, 0.0),
    ("gpm", "m3/s", 3.785411784e-3 / 60.0, 0.0),
    ("rev/min", "rad/s", 2 * math.pi / 60.0, 0.0),
    ("rpm", "rad/s", 2 * math.pi / 60.0, 0.0),
    ("deg", "rad", math.pi / 180.0, 0.0),
    ("l/min", "m3/s", 1e-3 / 60.0, 0.0),
    ("degF", "K", 5.0 / 9.0, 459.67 * 5.0 / 9.0),
    ("F", "K", 5.0 / 9.0, 459.67 * 5.0 / 9.0),  # DBC spelling of degF
    ("in/s", "m/s", 0.0254, 0.0),
]


@pytest.mark.parametrize(("unit", "si", "scale", "offset"), _CASES)
def test_spellings_of_other_peoples_logs(unit: str, si: str, scale: float, offset: float) -> None:
    c = conversion(unit, si)
    assert c.si == si
    # rel 1e-12: pint's and NIST's definitions are the same exact numbers; only the last
    # floating-point digit of the derived products may differ
    assert c.scale == pytest.approx(scale, rel=1e-12)
    assert c.offset == pytest.approx(offset, rel=1e-12, abs=1e-12)


def test_gauge_pressure_adds_the_ambient() -> None:
    c = conversion("psig", "Pa")
    assert c.gauge
    # 0 psig is ambient: the standard atmosphere (ISO 2533) unless the rig's is given
    assert float(c.to_si(0.0)) == P_ATM_PA
    assert float(c.to_si(14.5, ambient_pa=98_000.0)) == pytest.approx(14.5 * 6894.757293168 + 98e3)
    assert conversion("barg", "Pa").gauge and conversion("bar(g)", "Pa").gauge
    assert not conversion("bar", "Pa").gauge


def test_table_units_keep_their_exact_factors() -> None:
    assert to_si(50.0, "bar") == 5e6
    assert from_si(to_si(40.0, "degC"), "degC") == pytest.approx(40.0, abs=1e-12)
    assert si_unit("kPa") == "Pa"


@pytest.mark.parametrize(
    ("unit", "want", "match"),
    [
        ("barr", "Pa", r"unknown unit 'barr' \(close: bar"),
        ("lbfin", "N m", r"close: lbf\*in"),
        ("degF", "Pa", "converts to K, not Pa"),
        ("Hz", "rad/s", "not rad/s"),  # a frequency is no shaft speed without an angle
        ("1/s", "rad/s", "names no angle"),
        ("ft", "Pa", "does not convert to Pa"),  # parsed by pint, wrong dimension
    ],
)
def test_wrong_units_fail_with_close_matches(unit: str, want: str, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        conversion(unit, want)
