"""MCAP reading, recovery, inspection and Run round trips (pumpfdi.replay.mcap_io).

Expected message counts come from an independent reader: ``mcap.stream_reader.StreamReader``
(the ``mcap`` package's own sequential parser, with CRC validation), and from the Statistics
record the file's writer stored. Expected message order comes from the conformance suite's JSON
files (foxglove/mcap tests/conformance), which list every record of each file.
"""

from __future__ import annotations

import json
import logging
import math
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, IndexType, Writer

from pumpfdi.errors import InputError, PumpfdiError
from pumpfdi.replay.mcap_io import (
    FieldPathError,
    McapReadReport,
    field_getter,
    get_field,
    inspect_mcap,
    iter_mcap_messages,
    read_run_mcap,
    write_run_mcap,
)
from pumpfdi.replay.mcap_scan import McapFile
from pumpfdi.run import CHANNELS, Run

MCAP_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "replay" / "mcap"
SHARED_FILES = sorted(p for p in MCAP_DIR.rglob("*") if p.is_file()) if MCAP_DIR.is_dir() else []
# Folders whose every message must decode (README.txt: JSON, protobuf encodings).
FULLY_DECODABLE = ("json_owa", "protobuf_osi", "protobuf_keelson")


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    """Fail the test instead of hanging: SIGALRM after ``seconds``."""

    def _raise(signum: int, frame: object) -> None:
        raise TimeoutError(f"no result within {seconds} s (reader hangs?)")

    old = signal.signal(signal.SIGALRM, _raise)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _stream_reader_messages(path: Path) -> list[Message]:
    with path.open("rb") as fh:
        return [r for r in StreamReader(fh, validate_crcs=True).records if isinstance(r, Message)]


def _run(n: int = 200, rate_hz: float = 1000.0, **meta: object) -> Run:
    rng = np.random.default_rng(5)  # fixed seed: values only need to be arbitrary doubles
    t = np.arange(n) / rate_hz
    data = {"time_s": t}
    for name in CHANNELS:
        if name != "time_s":
            data[name] = rng.normal(1.0, 0.5, n) * 10.0 ** rng.integers(-6, 7)
    data["accel_housing_x_m_s2"] = rng.normal(0.0, 9.8, n)
    return Run(pd.DataFrame(data), {"source": "test", **meta})


def _assert_one_line_naming(exc: pytest.ExceptionInfo[InputError], path: Path) -> None:
    text = str(exc.value)
    assert "\n" not in text
    assert str(path) in text


# ----------------------------------------------------------------------------- shared files


@pytest.mark.shared_data
@pytest.mark.parametrize(
    "path",
    SHARED_FILES or [None],
    ids=[str(p.relative_to(MCAP_DIR)) for p in SHARED_FILES] or ["absent"],
)
def test_every_shared_file_reads_or_fails_clearly(replay_data: Path, path: Path | None) -> None:
    assert path is not None
    if path.suffix != ".mcap" or path.parent.name == "corrupt":
        # README.txt / conformance .json / rosbag2 metadata.yaml are not MCAP; the corrupt folder
        # holds a CRLF->LF damaged file (README.txt): all must fail with one line.
        with deadline(10), pytest.raises(InputError) as exc:
            iter_mcap_messages(path)
        _assert_one_line_naming(exc, path)
        with pytest.raises(InputError):
            inspect_mcap(path)
        return
    expected = _stream_reader_messages(path)  # independent count (README: all pass StreamReader)
    report = McapReadReport()
    with deadline(30):
        got = list(iter_mcap_messages(path, report=report))
    assert report.finished and not report.lost
    assert report.messages_read == len(expected)
    assert len(got) + report.messages_undecoded == len(expected)
    assert report.messages_yielded == len(got)
    if report.messages_expected is not None:  # the file's own Statistics record
        assert report.messages_expected == len(expected)
    times = [m.log_time_ns for m in got]
    if report.order_guaranteed:
        assert report.out_of_order == 0 and times == sorted(times)
    else:
        assert report.fallback_reason
    topic_of = _topics(path)
    assert sorted(times) == sorted(
        m.log_time
        for m in expected
        if topic_of[m.channel_id] not in report.undecoded  # yielded topics only
    )
    if any(part in path.parts for part in FULLY_DECODABLE):
        assert not report.undecoded and all(isinstance(m.message, dict) for m in got)
    for u in report.undecoded.values():
        assert u.reason and u.count > 0
    summary = inspect_mcap(path)
    assert sum(t.message_count for t in summary) == len(expected)
    undecodable = {t.topic for t in summary if not t.decodable}
    assert set(report.undecoded) <= undecodable


def _topics(path: Path) -> dict[int, str]:
    with path.open("rb") as fh:
        return {r.id: r.topic for r in StreamReader(fh).records if isinstance(r, Channel)}


@pytest.mark.shared_data
def test_conformance_order_and_fallback(replay_data: Path) -> None:
    # TenMessages log times in file order are 0, 2, 1, 3, 3, 5, ... (TenMessages-*.json): the
    # indexed reader must return them sorted, the fallback in file order and say so.
    folder = replay_data / "mcap" / "foxglove_conformance" / "TenMessages"
    for name, indexed in (
        ("TenMessages-ch-chx-mx-rch-rsh-st-sum", True),
        ("TenMessages-ch-chx", False),
    ):
        path = folder / f"{name}.mcap"
        records = json.loads((folder / f"{name}.json").read_text())["records"]
        file_order = [int(dict(r["fields"])["log_time"]) for r in records if r["type"] == "Message"]
        report = McapReadReport()
        with path.open("rb") as fh:
            mf = McapFile(fh, path.stat().st_size, report, validate_crcs=True)
            summary, reason = mf.read_summary()
            assert (reason is None) is indexed
            raw = mf.iter_indexed(summary, None) if indexed else mf.iter_linear()  # type: ignore[arg-type]
            times = [m[0] for m in raw]
        assert times == (sorted(file_order) if indexed else file_order)
        # through the public API: undecodable dummy encoding 'a' is reported, not dropped
        report = McapReadReport()
        assert list(iter_mcap_messages(path, report=report)) == []
        assert (
            report.undecoded["example"].count == 10 and "'a'" in report.undecoded["example"].reason
        )
        assert report.order_guaranteed is indexed
        assert (report.out_of_order > 0) is not indexed  # file order 0, 2, 1 regresses once+


@pytest.mark.shared_data
def test_chunk_indexed_without_repeated_channels_falls_back(replay_data: Path) -> None:
    # README.txt: these variants make mcap's SeekingReader raise KeyError.
    path = replay_data / "mcap/foxglove_conformance/TenMessages/TenMessages-ch-chx-mx-st-sum.mcap"
    with path.open("rb") as fh, pytest.raises(KeyError):
        list(make_reader(fh).iter_messages())
    report = McapReadReport()
    list(iter_mcap_messages(path, report=report))
    assert report.reader == "linear" and "KeyError" in (report.fallback_reason or "")
    assert report.messages_read == 10 == report.messages_expected


@pytest.mark.shared_data
def test_truncated_real_protobuf_file_partial_recovery(replay_data: Path, tmp_path: Path) -> None:
    src = replay_data / "mcap/protobuf_keelson/test_ais_2172msgs.mcap"  # 2 zstd chunks, 2172 msgs
    full = list(iter_mcap_messages(src))
    with src.open("rb") as fh:
        chunks = make_reader(fh).get_summary().chunk_indexes  # type: ignore[union-attr]
    big = max(chunks, key=lambda c: c.chunk_length)  # ~0.9 MB: several 128 KiB zstd blocks
    cut = big.chunk_start_offset + big.chunk_length // 2  # middle of that chunk
    bad = tmp_path / "cut.mcap"
    bad.write_bytes(src.read_bytes()[:cut])
    report = McapReadReport()
    with deadline(30):
        got = list(iter_mcap_messages(bad, report=report))
    assert report.reader == "linear" and report.truncated and report.chunks_lost == 1
    assert report.lost[0].offset == big.chunk_start_offset
    assert report.lost[0].length == cut - big.chunk_start_offset
    assert report.messages_recovered_partial > 0  # zstd frames decode block by block
    assert 0 < len(got) < len(full)
    # what was recovered is exactly the file-order prefix of the intact file (StreamReader order)
    topic_of = _topics(src)
    file_order = [(topic_of[m.channel_id], m.log_time) for m in _stream_reader_messages(src)]
    assert [(m.topic, m.log_time_ns) for m in got] == file_order[: len(got)]
    assert report.messages_lost is None  # no summary in a cut file: the loss size is unknown
    assert any("file ends inside a Chunk record" in line for line in report.findings())


@pytest.mark.shared_data
def test_corrupt_file_clear_error_no_hang(replay_data: Path) -> None:
    path = replay_data / "mcap/corrupt/keelson_klog_2024-05-15_crlf_damaged.mcap"
    with deadline(10), pytest.raises(InputError, match="CR LF was rewritten to LF") as exc:
        iter_mcap_messages(path)
    _assert_one_line_naming(exc, path)


# ----------------------------------------------------------------------------- bad input


def test_empty_file_directory_missing_and_not_mcap(tmp_path: Path) -> None:
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    text = tmp_path / "log.mcap"
    text.write_text("time,p_a_bar\n0,1\n")
    magic_only = tmp_path / "magic.mcap"
    magic_only.write_bytes(b"\x89MCAP0\r\n")
    cases = [
        (empty, "empty file"),
        (tmp_path, "is a directory"),
        (tmp_path / "missing.mcap", "no such file"),
        (text, "not an MCAP file"),
        (magic_only, "truncated before the Header"),
    ]
    for path, reason in cases:
        for func in (iter_mcap_messages, inspect_mcap, read_run_mcap):
            with deadline(5), pytest.raises(InputError, match=reason) as exc:
                func(path)  # type: ignore[operator]
            _assert_one_line_naming(exc, path)


def test_truncated_written_run_every_cut_recovers_a_prefix(tmp_path: Path) -> None:
    run = _run(3000)
    src = write_run_mcap(run, tmp_path / "run.mcap", chunk_size=64 * 1024)
    data = src.read_bytes()
    full = list(iter_mcap_messages(src))
    assert len(full) == 3000
    rng = np.random.default_rng(1)  # arbitrary cut points; 40 keep the test fast
    cuts = sorted({int(c) for c in rng.integers(40, len(data) - 1, 40)})
    bad = tmp_path / "cut.mcap"
    for cut in cuts:
        bad.write_bytes(data[:cut])
        report = McapReadReport()
        with deadline(10):
            got = list(iter_mcap_messages(bad, report=report))
        assert report.lost and report.order_guaranteed is False, cut
        assert [m.message for m in got] == [m.message for m in full[: len(got)]], cut
        if cut < len(data) - 1000:  # summary/index are < 1000 B here: a cut before loses data
            assert len(got) < len(full)
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match=r"cut\.mcap"):
        read_run_mcap(bad)


def test_damaged_chunk_is_skipped_and_counted(tmp_path: Path) -> None:
    src = write_run_mcap(_run(3000), tmp_path / "run.mcap", chunk_size=64 * 1024)
    with src.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    chunk = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)[1]
    raw = bytearray(src.read_bytes())
    raw[chunk.chunk_start_offset + chunk.chunk_length - 10] ^= 0xFF  # flip bits inside its data
    bad = tmp_path / "flip.mcap"
    bad.write_bytes(bytes(raw))
    n_in_chunk = sum(
        1
        for m in iter_mcap_messages(src)
        if chunk.message_start_time <= m.log_time_ns and m.log_time_ns <= chunk.message_end_time
    )
    report = McapReadReport()
    got = list(iter_mcap_messages(bad, report=report))
    assert report.reader == "indexed" and report.chunks_lost == 1
    assert report.lost[0].offset == chunk.chunk_start_offset
    assert report.lost[0].messages == n_in_chunk  # counted from the chunk's MessageIndex records
    assert len(got) == 3000 - n_in_chunk and report.messages_lost == n_in_chunk


def test_broken_chunk_index_falls_back_and_recovers_everything(tmp_path: Path) -> None:
    import struct

    src = write_run_mcap(_run(3000), tmp_path / "run.mcap", chunk_size=64 * 1024)
    raw = bytearray(src.read_bytes())
    (summary_start,) = struct.unpack_from("<Q", raw, len(raw) - 8 - 20)  # Footer (MCAP spec)
    pos, patched = summary_start, 0
    while pos < len(raw) - 8 - 29:
        op, length = struct.unpack_from("<BQ", raw, pos)
        if op == 0x08:  # ChunkIndex: start time, end time, then chunk_start_offset
            struct.pack_into("<Q", raw, pos + 9 + 16, 9)  # point into the Header record
            patched += 1
        pos += 9 + length
    assert patched > 1
    bad = tmp_path / "badindex.mcap"
    bad.write_bytes(bytes(raw))
    report = McapReadReport()
    got = list(iter_mcap_messages(bad, report=report))
    assert report.reader == "linear" and "broken chunk index" in (report.fallback_reason or "")
    assert len(got) == 3000 and not report.lost and report.out_of_order == 0
    assert report.messages_lost == 0  # the Statistics record (intact) says 3000


def test_random_byte_damage_never_tracebacks_or_hangs(tmp_path: Path) -> None:
    data = write_run_mcap(_run(400), tmp_path / "run.mcap", chunk_size=8 * 1024).read_bytes()
    rng = np.random.default_rng(7)  # arbitrary damage patterns
    bad = tmp_path / "bad.mcap"
    for _ in range(60):
        raw = bytearray(data)
        for pos in rng.integers(0, len(raw), rng.integers(1, 6)):
            raw[pos] = int(rng.integers(0, 256))
        bad.write_bytes(bytes(raw))
        with deadline(10):
            try:
                report = McapReadReport()
                list(iter_mcap_messages(bad, report=report))
                inspect_mcap(bad)
            except PumpfdiError as exc:
                assert "\n" not in str(exc) and "bad.mcap" in str(exc)


def test_no_report_logs_findings(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    path = tmp_path / "enc.mcap"
    with path.open("wb") as fh:
        w = Writer(fh)
        w.start("", "test")
        sid = w.register_schema("X", "flatbuffer", b"\x00")
        cid = w.register_channel("/fb", "flatbuffer", sid)
        jid = w.register_channel("/js", "json", 0)
        w.add_message(cid, 1, b"\x01\x02", 1)
        w.add_message(jid, 2, b'{"a": [1, 2]}', 2)
        w.finish()
    with caplog.at_level(logging.WARNING, logger="pumpfdi.replay.mcap_io"):
        got = list(iter_mcap_messages(path))
    assert [m.message for m in got] == [{"a": [1, 2]}]
    assert "topic '/fb': 1 messages not decoded" in caplog.text and "flatbuffer" in caplog.text


# ----------------------------------------------------------------------------- ordering


def test_overlapping_chunks_merge_in_log_time_order(tmp_path: Path) -> None:
    # Two topics written in file order with interleaved, locally shuffled times and tiny chunks,
    # so chunk time ranges overlap: the indexed reader must still yield sorted times.
    rng = np.random.default_rng(3)  # arbitrary shuffle
    times = np.arange(2000) * 1000 + rng.integers(0, 50_000, 2000)
    path = tmp_path / "shuffled.mcap"
    with path.open("wb") as fh:
        w = Writer(fh, chunk_size=2048, compression=CompressionType.LZ4)
        w.start("", "test")
        ids = [w.register_channel(f"/t{i}", "json", 0) for i in range(2)]
        for k, t in enumerate(times.tolist()):
            w.add_message(ids[k % 2], t, json.dumps({"k": k}).encode(), t)
        w.finish()
    report = McapReadReport()
    got = list(iter_mcap_messages(path, report=report))
    assert report.reader == "indexed" and report.chunks_read > 10
    assert [m.log_time_ns for m in got] == sorted(times.tolist())
    assert sorted(m.message["k"] for m in got) == list(range(2000))
    only = list(iter_mcap_messages(path, topics="/t1"))
    assert [m.message["k"] for m in only] == sorted(
        (k for k in range(1, 2000, 2)), key=lambda k: (int(times[k]), k)
    )
    # the same messages without any index: file order, flagged
    plain = tmp_path / "plain.mcap"
    with plain.open("wb") as fh:
        w = Writer(fh, index_types=IndexType.NONE, use_chunking=False, use_summary_offsets=False)
        w.start("", "test")
        cid = w.register_channel("/t", "json", 0)
        for t in times.tolist():
            w.add_message(cid, t, b"{}", t)
        w.finish()
    report = McapReadReport()
    got = list(iter_mcap_messages(plain, report=report))
    assert report.reader == "linear" and not report.order_guaranteed and not report.lost
    assert [m.log_time_ns for m in got] == times.tolist()
    assert report.out_of_order == int(np.sum(np.diff(times) < 0))


# ----------------------------------------------------------------------------- round trip


def test_round_trip_exact_with_truth_nan_inf_and_meta(tmp_path: Path) -> None:
    run = _run(500, start_time_ns=1_700_000_000_123_456_789, faults=["wear"], seed=3)
    data = run.data.copy()
    data.loc[3, "p_a_pa"] = math.nan
    data.loc[4, "p_b_pa"] = math.inf
    data.loc[5, "p_b_pa"] = -math.inf
    run = Run(data, run.meta, truth=run.data.copy())
    path = write_run_mcap(run, tmp_path / "run.mcap")
    back = read_run_mcap(path)
    pd.testing.assert_frame_equal(back.data, run.data, check_exact=True)
    assert back.truth is not None
    pd.testing.assert_frame_equal(back.truth, run.truth, check_exact=True)
    assert back.meta == run.meta


def test_written_file_is_plain_foxglove_json(tmp_path: Path) -> None:
    run = _run(50, start_time_ns=10**18)
    path = write_run_mcap(run, tmp_path / "run.mcap")
    with path.open("rb") as fh:  # read back with the mcap package alone
        reader = make_reader(fh)
        header, summary = reader.get_header(), reader.get_summary()
        metadata = list(reader.iter_metadata())
        messages = list(reader.iter_messages())
    assert header.profile == "pumpfdi"
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == 50 and summary.chunk_indexes
    assert {c.compression for c in summary.chunk_indexes} <= {"zstd", "lz4"}
    (schema,) = summary.schemas.values()
    assert schema.encoding == "jsonschema" and summary.channels[1].message_encoding == "json"
    props = json.loads(schema.data)["properties"]
    assert list(props) == list(run.data.columns)
    assert props["p_a_pa"]["description"].endswith("[Pa]")
    assert json.loads(metadata[0].metadata["meta"]) == run.meta
    for (_, _, msg), t in zip(messages, run.time_s, strict=True):
        assert msg.log_time == 10**18 + round(t * 1e9)  # documented log time rule
        assert set(json.loads(msg.data)) == set(props)


def test_inspect_written_file(tmp_path: Path) -> None:
    run = _run(300, start_time_ns=5_000)
    both = Run(run.data, run.meta, truth=run.data)
    path = write_run_mcap(both, tmp_path / "r.mcap", chunk_size=16 * 1024)
    topics = inspect_mcap(path)
    assert [t.topic for t in topics] == ["/pumpfdi/run", "/pumpfdi/run/truth"]
    for t in topics:
        assert (t.message_encoding, t.schema_encoding) == ("json", "jsonschema")
        assert t.message_count == 300 and t.decodable
        assert t.first_log_time_ns == 5_000
        assert t.last_log_time_ns == 5_000 + round(run.time_s[-1] * 1e9)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    scanned = inspect_mcap(cut)  # no summary: counted by scanning what is readable
    assert [t.topic for t in scanned] == [t.topic for t in topics]
    assert 0 < scanned[0].message_count < 300


def test_write_rejects_negative_log_times(tmp_path: Path) -> None:
    run = Run(pd.DataFrame({"time_s": [-1.0, 0.0], "p_a_pa": [1.0, 2.0]}), {})
    with pytest.raises(
        PumpfdiError, match=r"do not fit MCAP.s unsigned 64-bit nanosecond log times"
    ):
        write_run_mcap(run, tmp_path / "neg.mcap")
    ok = Run(run.data, {"start_time_ns": 2_000_000_000})
    assert read_run_mcap(write_run_mcap(ok, tmp_path / "ok.mcap")).data.equals(run.data)


def test_shipped_map_covers_written_fields(tmp_path: Path) -> None:
    import tomllib
    from importlib import resources

    from pumpfdi.units import to_si

    text = resources.files("pumpfdi.replay").joinpath("data/mcap_run.toml").read_text()
    spec = tomllib.loads(text)
    assert spec["meta"]["id"] == "pumpfdi-mcap-run"
    entries = spec["channel"]
    assert {e["channel"] for e in entries} == set(CHANNELS) - {"time_s"}
    run = _run(3)
    (first, *_) = iter_mcap_messages(write_run_mcap(run, tmp_path / "m.mcap"))
    for e in entries:
        assert e["source"] == "mcap" and e["message"] == first.topic
        value = to_si(get_field(first.message, e["signal"]), e["unit"])
        assert value == run[e["channel"]][0]  # SI in the file, unit SI in the map: identity


# ----------------------------------------------------------------------------- field paths


def test_get_field_paths_and_errors() -> None:
    msg = {"pose": {"position": {"x": 1.5}}, "data": [10, 11, 12, 13], "header": {"stamp": {}}}
    assert get_field(msg, "pose.position.x") == 1.5
    assert get_field(msg, "data[3]") == 13 and get_field(msg, "data[-1]") == 13
    assert field_getter("data[0]")(msg) == 10
    nested = {"a": [{"b": [0, {"c": 7}]}]}
    assert get_field(nested, "a[0].b[1].c") == 7
    with pytest.raises(FieldPathError, match=r"no field 'sec' under header\.stamp"):
        get_field(msg, "header.stamp.sec")
    with pytest.raises(FieldPathError, match=r"no field 'z' under pose\.position \(has: x\)"):
        field_getter("pose.position.z")(msg)
    with pytest.raises(FieldPathError, match=r"index \[7\] out of range under data \(length 4\)"):
        get_field(msg, "data[7]")
    with pytest.raises(FieldPathError, match="is a float"):
        get_field(msg, "pose.position.x.y")
    for bad in ("", "a..b", "a[x]", ".a"):
        with pytest.raises(FieldPathError, match="not of the form"):
            get_field(msg, bad)


# ----------------------------------------------------------------------------- decoders


@pytest.mark.shared_data
def test_ros2_service_events_decode(replay_data: Path) -> None:
    # rosbag2 stores the bare .srv text as the schema of <pkg>/srv/<Name>_Event channels; the
    # rebuilt definition must decode them: AddTwoInts responses are the sum of their requests.
    path = (
        replay_data / "mcap/rosbag2/rosbag2_cpp__test__rosbag2_cpp__bags/topics_and_services.mcap"
    )
    report = McapReadReport()
    events = [m.message for m in iter_mcap_messages(path, "/add_two_ints/_service_event", report)]
    assert not report.undecoded and len(events) == 6  # 6: Statistics record of the file
    requests = {e["info"]["sequence_number"]: e["request"][0] for e in events if e["request"]}
    responses = {e["info"]["sequence_number"]: e["response"][0] for e in events if e["response"]}
    assert requests and set(requests) == set(responses)
    for seq, req in requests.items():
        assert responses[seq]["sum"] == req["a"] + req["b"]
    assert get_field(events[0], "info.stamp.sec") > 1.6e9  # recorded in 2023 (Unix s)


def test_proto_to_dict_keeps_numbers_lists_maps() -> None:
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    from pumpfdi.replay.mcap_decode import proto_to_dict

    fd = descriptor_pb2.FileDescriptorProto(name="t.proto", package="t", syntax="proto3")
    inner = fd.message_type.add(name="Inner")
    inner.field.add(name="x", number=1, type=1, label=1)  # double
    enum = fd.enum_type.add(name="Mode")
    enum.value.add(name="OFF", number=0)
    enum.value.add(name="ON", number=1)
    outer = fd.message_type.add(name="Outer")
    outer.field.add(name="big", number=1, type=3, label=1)  # int64
    outer.field.add(name="mode", number=2, type=14, label=1, type_name=".t.Mode")
    outer.field.add(name="items", number=3, type=11, label=3, type_name=".t.Inner")
    outer.field.add(name="unset", number=4, type=11, label=1, type_name=".t.Inner")
    outer.field.add(name="raw", number=5, type=12, label=1)  # bytes
    entry = outer.nested_type.add(name="GainsEntry")
    entry.options.map_entry = True
    entry.field.add(name="key", number=1, type=9, label=1)
    entry.field.add(name="value", number=2, type=2, label=1)  # float
    outer.field.add(name="gains", number=6, type=11, label=3, type_name=".t.Outer.GainsEntry")
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fd)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName("t.Outer"))
    msg = cls(big=2**62 + 1, mode=1, raw=b"\x00\x01")
    msg.items.add(x=1.5)
    msg.gains["kp"] = 0.5
    out = proto_to_dict(msg)
    assert out == {
        "big": 2**62 + 1,  # int64 stays an exact int (json_format would give a string)
        "mode": 1,
        "items": [{"x": 1.5}],
        "raw": b"\x00\x01",
        "gains": {"kp": 0.5},
    }  # "unset" sub-message absent, so a map naming it fails with the missing part
