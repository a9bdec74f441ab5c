"""docs/channel-maps.md: every example map in it is a valid map (the documented keys exist)."""

from __future__ import annotations

import re
from pathlib import Path

from pumpfdi.replay.maps import parse_map

DOC = Path(__file__).resolve().parents[2] / "docs" / "channel-maps.md"


def test_every_example_map_validates() -> None:
    blocks = re.findall(r"```toml\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) == 4  # CAN, MCAP, MDF, tables
    sources = set()
    for text in blocks:
        cmap = parse_map(text, DOC)
        sources |= cmap.sources
    assert sources == {"can", "mcap", "mdf", "table"}


def test_documented_keys_are_the_schema() -> None:
    from pumpfdi.replay.maps import MapEntry, MapMeta

    text = DOC.read_text(encoding="utf-8")
    for key in [*MapEntry.model_fields, *MapMeta.model_fields]:
        assert f"`{key}`" in text, key
