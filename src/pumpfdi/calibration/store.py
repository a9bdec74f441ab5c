"""Persisted evaluations: a killed calibration restarts from its last evaluated point.

Every simulation result is appended, as soon as it is known, to a JSON-lines file keyed by
:func:`pumpfdi.calibration.evaluate.case_key` (the case, the parameter set's hash -- i.e. the
parameter vector -- the pumpfdi version and a digest of the simulator's sources).
``least_squares`` is deterministic, so a restarted calibration asks for the same parameter
vectors in the same order; every one already evaluated is read back instead of simulated, and
the run continues where it stopped. A line cut by a kill is ignored on reading. Floats are
stored with ``repr`` precision (exact round trip).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from pumpfdi.errors import OutputError, where


class EvaluationStore:
    """Append-only key -> result store in a JSON-lines file (or in memory when ``path=None``).

    Parameters
    ----------
    path : path or None
        The file (created with its folder); ``None`` keeps results in memory only.

    Examples
    --------
    >>> store = EvaluationStore(None)
    >>> store.put("k", {"values": [1.0]})
    >>> store.get("k"), len(store)
    ({'values': [1.0]}, 1)
    """

    def __init__(self, path: str | os.PathLike[str] | None) -> None:
        self.path = None if path is None else Path(path)
        self._data: dict[str, Any] = {}
        self.loaded = 0
        if self.path is not None and self.path.is_file():
            with self.path.open("r", encoding="utf-8") as fh:
                for line in fh:
                    try:
                        rec = json.loads(line)
                        self._data[str(rec["key"])] = rec["result"]
                    except (ValueError, KeyError, TypeError):  # a line cut by a kill
                        continue
            self.loaded = len(self._data)
        self._fh: Any = None

    def __len__(self) -> int:
        return len(self._data)

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def get(self, key: str) -> Any:
        """The stored result of ``key`` (``None`` when absent)."""
        return self._data.get(key)

    def put(self, key: str, result: Any) -> None:
        """Store ``result`` under ``key`` and append it to the file at once."""
        self._data[key] = result
        if self.path is None:
            return
        try:
            if self._fh is None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                cut = self._ends_cut()
                self._fh = self.path.open("a", encoding="utf-8")
                if cut:  # end the line a kill cut, so the next record starts on its own line
                    self._fh.write("\n")
            self._fh.write(json.dumps({"key": key, "result": result}) + "\n")
            self._fh.flush()
        except OSError as exc:
            raise OutputError(f"{where(self.path)}: cannot write ({exc.strerror or exc})") from exc

    def _ends_cut(self) -> bool:
        assert self.path is not None
        if not self.path.is_file() or self.path.stat().st_size == 0:
            return False
        with self.path.open("rb") as fh:
            fh.seek(-1, os.SEEK_END)
            return fh.read(1) != b"\n"

    def close(self) -> None:
        """Close the file (further ``put`` calls reopen it)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None
