"""Channel maps: the shipped map loads; bad maps fail with one line naming file, entry, reason."""

from __future__ import annotations

from pathlib import Path

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.replay.can_io import load_database
from pumpfdi.replay.maps import load_map, parse_map, shipped_dbc, shipped_maps
from pumpfdi.run import is_channel

HEAD = '[meta]\nid = "t"\nschema_version = 1\n'


def entry(**kw: object) -> str:
    fields = {"channel": "p_a_pa", "source": "table", "signal": "pa", "unit": "bar", **kw}
    body = "".join(
        f"{k} = {v!r}\n".replace("'", '"') if isinstance(v, str) else f"{k} = {v}\n"
        for k, v in fields.items()
    )
    return "[[channel]]\n" + body


@pytest.mark.parametrize("name,path", sorted(shipped_maps().items()))
def test_every_shipped_map_loads_and_matches_the_dbc(name: str, path: Path) -> None:
    cmap = load_map(name)
    assert cmap.path == path and all(is_channel(e.channel) for e in cmap.entries)
    if "can" in cmap.sources:
        db = load_database(cmap.dbc_path() or shipped_dbc()).db
        for e in cmap.by_source("can"):
            msg = db.get_message_by_name(e[1].message)
            assert e[1].signal in [s.name for s in msg.signals]
            # the map's unit is the DBC signal's unit (the DBC documents the traffic)
            assert msg.get_signal_by_name(e[1].signal).unit == e[1].unit


@pytest.mark.parametrize(
    "text,pattern",
    [
        (
            entry(channel="flow_lpm"),
            r"channel\[0\]\.channel \(flow_lpm\): 'flow_lpm' is not a canonical",
        ),
        (
            entry(unit="rpm"),
            r"channel\[0\] \(p_a_pa\): unit 'rpm' converts to rad/s, not Pa \(units of Pa: Pa, kPa",
        ),
        (entry(unit="florp"), r"unknown unit 'florp'"),
        (entry(colour="red"), r"channel\[0\]\.colour.*(Extra inputs|extra)"),
        (entry(source="can"), r"source 'can' needs message"),
        (entry(source="mcap", message="/t", signal="a..b"), r"not a field path"),
        (entry(scale=0.0), r"scale must not be 0"),
        (entry() + entry(signal="pa2"), r"channel p_a_pa is mapped twice"),
    ],
)
def test_bad_map_one_line(tmp_path: Path, text: str, pattern: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(HEAD + text)
    with pytest.raises(ConfigError, match=pattern) as err:
        load_map(p)
    assert str(err.value).startswith(str(p)) and "\n" not in str(err.value)


def test_map_file_problems(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such map file or shipped map"):
        load_map(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_map(tmp_path)
    (tmp_path / "x.toml").write_text("[meta\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_map(tmp_path / "x.toml")


@pytest.mark.parametrize(
    "unit,raw,scale,offset,expected",
    [
        ("bar", 2.0, 1.0, 0.0, 2e5),  # 1 bar = 1e5 Pa (SI definition)
        ("psi", 1.0, 1.0, 0.0, 6894.757293168361),  # NIST SP 811 B.8
        ("bar", 100.0, 0.1, -5.0, 5e5),  # (100 * 0.1 - 5) bar
    ],
)
def test_to_si_applies_scale_offset_then_unit(
    unit: str, raw: float, scale: float, offset: float, expected: float
) -> None:
    cmap = parse_map(HEAD + entry(unit=unit, scale=scale, offset=offset))
    e = cmap.entries[0]
    assert float(e.to_si(raw)) == pytest.approx(expected, rel=1e-12)
    assert float(e.from_si(expected)) == pytest.approx(raw, rel=1e-12)


def test_temperature_offset_unit() -> None:
    cmap = parse_map(HEAD + entry(channel="temp_fluid_k", unit="degC"))
    assert float(cmap.entries[0].to_si(40.0)) == pytest.approx(313.15)  # 40 degC + 273.15
