"""Persisted evaluations: exact round trip and a line cut by a kill."""

from __future__ import annotations

from pathlib import Path

from pumpfdi.calibration import EvaluationStore


def test_round_trip_and_truncated_line(tmp_path: Path) -> None:
    path = tmp_path / "state" / "ev.jsonl"
    store = EvaluationStore(path)
    values = {"values": [0.1 + 0.2, 1e-300, 123456789.123456789]}
    store.put("a", values)
    store.put("b", {"values": [2.0]})
    store.close()
    with path.open("a", encoding="utf-8") as fh:
        fh.write('{"key": "c", "result": {"val')  # killed mid-write
    again = EvaluationStore(path)
    assert again.loaded == 2 and "c" not in again
    assert again.get("a") == values  # floats round-trip exactly (repr)
    again.put("c", {"values": [3.0]})
    again.close()
    assert EvaluationStore(path).get("c") == {"values": [3.0]}
