"""Input-file checks and format dispatch shared by the readers.

Every reader first calls :func:`check_file`, so a missing path, a directory, an unreadable or a
0-byte file fails with one line naming the file; :func:`log_kind` picks the reader from the
suffix (``.asc .asc.gz .blf .log .trc .csv`` -> CAN via python-can, ``.mf4 .mdf`` -> MDF,
``.mcap``, ``.parquet``); :func:`one_line` turns a library exception into a one-line reason.
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from os import PathLike
from pathlib import Path
from typing import Any, Final, Literal

from pumpfdi.errors import InputError, where

LogKind = Literal["can", "mdf", "mcap", "table"]

#: python-can log suffixes (each also gzip-compressed, ``.asc.gz``).
CAN_SUFFIXES: Final = (".asc", ".blf", ".log", ".trc", ".csv")
MDF_SUFFIXES: Final = (".mf4", ".mdf", ".mf3", ".dat")
TABLE_SUFFIXES: Final = (".parquet", ".pq")
DB_SUFFIXES: Final = (".dbc", ".kcd", ".sym", ".arxml", ".xml")


def check_file(path: str | PathLike[str], what: str = "log") -> Path:
    """Raise :class:`InputError` unless ``path`` is a readable, non-empty regular file.

    Parameters
    ----------
    path : str or path
        The file.
    what : str
        What the file should be, for the message (``"log"``, ``"CAN database"``).

    Returns
    -------
    Path
        The path.

    Examples
    --------
    >>> check_file("/")
    Traceback (most recent call last):
    ...
    pumpfdi.errors.InputError: /: is a directory, not a log file
    """
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{where(p)}: is a directory, not a {what} file")
    if not p.exists():
        raise InputError(f"{where(p)}: no such file")
    if not p.is_file():
        raise InputError(f"{where(p)}: not a regular file")
    if not os.access(p, os.R_OK):
        raise InputError(f"{where(p)}: not readable (permission denied)")
    if p.stat().st_size == 0:
        raise InputError(f"{where(p)}: empty file (0 bytes)")
    return p


def suffix(path: Path) -> str:
    """Lower-case format suffix, looking through ``.gz`` (``x.asc.gz`` -> ``.asc``)."""
    suffixes = [s.lower() for s in path.suffixes]
    if suffixes and suffixes[-1] == ".gz" and len(suffixes) > 1:
        return suffixes[-2]
    return suffixes[-1] if suffixes else ""


def log_kind(path: Path) -> LogKind:
    """Which reader handles ``path``, by its suffix.

    Parameters
    ----------
    path : Path
        Log or table file.

    Returns
    -------
    str
        ``"can"``, ``"mdf"``, ``"mcap"`` or ``"table"`` (``.csv`` is ``"can"`` only when it is a
        python-can CSV log; the caller decides with the map, see ``pumpfdi.replay.read_log``).

    Raises
    ------
    InputError
        For an unsupported suffix.

    Examples
    --------
    >>> log_kind(Path("run.asc.gz")), log_kind(Path("bus.MF4"))
    ('can', 'mdf')

    The formats and their suffixes are :mod:`pumpfdi.replay.formats`.
    """
    from pumpfdi.replay.formats import inspect_format

    return inspect_format(path).name  # type: ignore[return-value]


def one_line(exc: BaseException) -> str:
    """An exception as one line: its type when the text is empty, whitespace squashed.

    Examples
    --------
    >>> one_line(ValueError("bad\\n  thing"))
    'bad thing'
    """
    text = " ".join(str(exc).split())
    if not text:
        return type(exc).__name__
    if len(text) > 300:
        text = text[:297] + "..."
    return text


#: Library loggers whose warnings (e.g. python-can's "Failed to parse message") become notes.
LIBRARY_LOGGERS: Final = ("can", "cantools", "asammdf")


class _Counter(logging.Handler):
    def __init__(self, counts: dict[str, int], limit: int) -> None:
        super().__init__(logging.WARNING)
        self.counts, self.limit = counts, limit

    def emit(self, record: logging.LogRecord) -> None:
        text = f"{record.name}: {one_line(Exception(record.getMessage()))}"
        if text in self.counts or len(self.counts) < self.limit:
            self.counts[text] = self.counts.get(text, 0) + 1


@contextmanager
def collect_warnings(
    notes: list[str], limit: int = 10, counts: dict[str, int] | None = None
) -> Iterator[None]:
    """Turn library warnings and warning log records inside the block into report notes.

    Python warnings and WARNING+ records of :data:`LIBRARY_LOGGERS` (python-can logs skipped,
    unparsable lines this way) are counted per distinct text (at most ``limit`` texts) and
    appended to ``notes`` after the block, so the replay report shows them.

    Parameters
    ----------
    notes : list of str
        Receives ``"warning: <text> (xN)"`` lines after the block.
    limit : int
        Distinct warning texts kept. [-]
    counts : dict or None
        Accumulate the counts here across several blocks instead (the caller writes the
        notes with :func:`warning_notes`; a streamed reader is resumed in many blocks).
    """
    keep = counts is not None
    if counts is None:
        counts = {}

    def _show(message: Warning | str, category: type[Warning], *args: object, **kw: object) -> None:
        text = one_line(message if isinstance(message, Warning) else Warning(message))
        if text in counts or len(counts) < limit:
            counts[text] = counts.get(text, 0) + 1

    handler = _Counter(counts, limit)
    loggers = [logging.getLogger(name) for name in LIBRARY_LOGGERS]
    saved = [lg.propagate for lg in loggers]
    for lg in loggers:
        lg.addHandler(handler)
        lg.propagate = False
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _show
        try:
            yield
        finally:
            for lg, prop in zip(loggers, saved, strict=True):
                lg.removeHandler(handler)
                lg.propagate = prop
            if not keep:
                notes.extend(warning_notes(counts))


@contextmanager
def quiet_library() -> Iterator[None]:
    """Keep third-party noise off the user's screen inside the block.

    asammdf prints destructor tracebacks (``Exception ignored in ... __del__``) for objects of
    a file it failed to open, through :data:`sys.unraisablehook`, and some libraries print to
    stderr; inside the block such unraisable exceptions from third-party objects are dropped
    (pumpfdi reports the failure itself, in one line) and garbage is collected before leaving.
    """
    import gc
    import sys

    previous = sys.unraisablehook

    def hook(unraisable: Any) -> None:
        obj = getattr(unraisable, "object", None)
        module = getattr(obj, "__module__", "") or getattr(type(obj), "__module__", "")
        if str(module).split(".")[0] in ("asammdf", "can", "cantools", "mcap"):
            return
        previous(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        gc.collect()
        sys.unraisablehook = previous


def warning_notes(counts: dict[str, int]) -> list[str]:
    """Report notes for the warning counts of :func:`collect_warnings`.

    Examples
    --------
    >>> warning_notes({"can: bad line": 2})
    ['warning: can: bad line (x2)']
    """
    return [f"warning: {t} (x{n})" for t, n in counts.items()]
