"""Issue 9 defects on the MCAP side (clock choice, inspect listing), on logs that reproduce them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.replay import inspect_log, read_log
from pumpfdi.replay.maps import parse_map


def _rig_mcap(path: Path, n: int = 200) -> Path:
    """A rig's JSON MCAP: log time = arrival (a 40 ms transport delay, jittered), publish time
    = the sender's, header.stamp = the sample instant (1 kHz), t_ms a numeric ms field."""
    from mcap.writer import Writer

    rng = np.random.default_rng(4)
    with path.open("wb") as fh:
        w = Writer(fh)
        w.start(profile="", library="rig")
        schema = json.dumps({"type": "object", "properties": {"p": {"type": "number"}}})
        sid = w.register_schema("rig.Pressure", "jsonschema", schema.encode())
        cid = w.register_channel("/rig/pressure", "json", sid)
        w.add_metadata("rig", {"operator": "test"})
        w.add_attachment(0, 0, "setup.txt", "text/plain", b"bench 3")
        for k in range(n):
            stamp_ns = 1_000_000_000 + k * 1_000_000
            log_ns = stamp_ns + 40_000_000 + int(rng.integers(0, 900_000))
            msg = {
                "header": {"stamp": {"sec": stamp_ns // 10**9, "nanosec": stamp_ns % 10**9}},
                "t_ms": stamp_ns / 1e6,
                "p": 100.0 + k,
            }
            w.add_message(cid, log_ns, json.dumps(msg).encode(), stamp_ns + 5_000_000)
        w.finish()
    return path


def _map(tmp_path: Path, time: str = "", extra_meta: str = "") -> Path:
    path = tmp_path / "m.toml"
    path.write_text(
        f'[meta]\nid = "rig"\nschema_version = 1\n{extra_meta}'
        '[[channel]]\nchannel = "p_a_pa"\nsource = "mcap"\nmessage = "/rig/pressure"\n'
        f'signal = "p"\nunit = "bar"\n{time}'
    )
    return path


@pytest.mark.parametrize(
    ("time", "offset_s"),
    [
        ('time = "header.stamp"\n', 0.0),
        ('time = "t_ms"\ntime_unit = "ms"\n', 0.0),
        ('time = "publish_time"\n', 0.005),
    ],
)
def test_map_chooses_the_clock_per_topic(tmp_path: Path, time: str, offset_s: float) -> None:
    run = read_log(_rig_mcap(tmp_path / "rig.mcap"), _map(tmp_path, time))
    # The samples are exactly 1 ms apart on the sender's clock; p rises 1 bar per sample, so
    # every output sample sits on a source sample: 100 bar + k (exact, no interpolation).
    assert run.meta["start_time_s"] == pytest.approx(1.0 + offset_s, abs=1e-9)
    assert np.allclose(run["p_a_pa"], (100.0 + np.arange(len(run.data))) * 1e5, rtol=1e-12)
    assert len(run.data) == 200


def test_log_time_default_shows_the_transport_jitter(tmp_path: Path) -> None:
    run = read_log(_rig_mcap(tmp_path / "rig.mcap"), _map(tmp_path), rate_hz=1000.0)
    # log time = stamp + 40 ms + up to 0.9 ms jitter: the default clock starts 40 ms late
    assert run.meta["start_time_s"] == pytest.approx(1.040, abs=1e-3)


def test_numeric_time_field_needs_a_unit(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="give time_unit"):
        read_log(_rig_mcap(tmp_path / "rig.mcap"), _map(tmp_path, 'time = "t_ms"\n'))


def test_meta_time_column_in_an_mcap_map_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"meta\.time_column applies to table sources only"):
        read_log(_rig_mcap(tmp_path / "rig.mcap"), _map(tmp_path, "", 'time_column = "t"\n'))
    with pytest.raises(ConfigError, match=r"not permitted"):
        parse_map('[meta]\nid = "x"\nschema_version = 1\nclock = "publish"\n'
                  '[[channel]]\nchannel = "p_a_pa"\nsource = "table"\nsignal = "p"\n'
                  'unit = "bar"\n')  # fmt: skip


def test_inspect_lists_fields_types_units_samples_rate_metadata_attachments(
    tmp_path: Path,
) -> None:
    text = "\n".join(inspect_log(_rig_mcap(tmp_path / "rig.mcap")))
    assert "/rig/pressure" in text and "x200" in text
    assert "Hz" in text  # the topic's rate
    # field paths exactly as a map's signal / time keys write them, with type and a sample
    assert "header.stamp.sec" in text and "header.stamp.nanosec" in text
    assert "p " in text and "e.g. 100.0" in text
    assert "metadata 'rig': operator='test'" in text
    assert "attachment 'setup.txt' (text/plain, 7 B)" in text


def test_inspect_shows_units_a_json_schema_states(tmp_path: Path) -> None:
    from pumpfdi.replay import write_log

    from .conftest import eha_run

    out = tmp_path / "run.mcap"
    write_log(eha_run(n=20), out)
    text = "\n".join(inspect_log(out))
    assert "p_a_pa" in text and "[Pa]" in text  # the writer's schema says "... [Pa]"


def test_topic_typo_lists_the_topics(tmp_path: Path) -> None:
    path = tmp_path / "m.toml"
    path.write_text(
        '[meta]\nid = "rig"\nschema_version = 1\n[[channel]]\nchannel = "p_a_pa"\n'
        'source = "mcap"\nmessage = "/rig/presure"\nsignal = "p"\nunit = "bar"\n'
    )
    with pytest.raises(ConfigError, match=r"topic '/rig/presure' is not in rig\.mcap \(did you "
                       r"mean /rig/pressure\? topics: /rig/pressure\)"):  # fmt: skip
        read_log(_rig_mcap(tmp_path / "rig.mcap"), path)


def test_channel_name_typo_lists_close_canonical_names() -> None:
    with pytest.raises(ConfigError, match=r"'p_a_bar' is not a canonical channel \(did you mean "
                       r"p_a_pa"):  # fmt: skip
        parse_map('[meta]\nid = "x"\nschema_version = 1\n[[channel]]\nchannel = "p_a_bar"\n'
                  'source = "table"\nsignal = "p"\nunit = "bar"\n')  # fmt: skip
