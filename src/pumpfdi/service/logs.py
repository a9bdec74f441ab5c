"""Structured JSON logs of the service: one JSON object per line.

Each record gives ``time`` (UTC, ISO 8601), ``level``, ``logger``, ``message`` and every
``extra={...}`` field the code passed (window, state, latency_s, error, ...), plus
``exception`` with the traceback text when there is one. ``pumpfdi serve`` installs it on the
root logger and on uvicorn's loggers (access log lines become JSON too).
"""

from __future__ import annotations

import json
import logging
import sys
from typing import Any, Final

from pumpfdi.service.state import utc_text

#: Attributes every LogRecord has (everything else came from ``extra``).
_STANDARD: Final = frozenset(
    vars(logging.LogRecord("x", logging.INFO, "x", 0, "x", None, None))
) | {"message", "asctime", "color_message"}


class JsonFormatter(logging.Formatter):
    """Format a record as one JSON line (module docstring).

    Examples
    --------
    >>> rec = logging.LogRecord("pumpfdi", logging.INFO, "f", 1, "window %d", (3,), None)
    >>> rec.created, rec.state = 0.0, "faulty"
    >>> import json
    >>> line = json.loads(JsonFormatter().format(rec))
    >>> line["time"], line["message"], line["state"]
    ('1970-01-01T00:00:00.000Z', 'window 3', 'faulty')
    """

    def format(self, record: logging.LogRecord) -> str:
        out: dict[str, Any] = {
            "time": utc_text(record.created),
            "level": record.levelname,
            "logger": record.name,
            "message": record.getMessage(),
        }
        for k, v in vars(record).items():
            if k not in _STANDARD and not k.startswith("_"):
                out[k] = v
        if record.exc_info:
            out["exception"] = self.formatException(record.exc_info)
        return json.dumps(out, default=str)


class _Stderr(logging.StreamHandler):  # type: ignore[type-arg]
    """A stream handler writing to whatever ``sys.stderr`` is at the time of the record."""

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    @property
    def stream(self) -> Any:
        return sys.stderr

    @stream.setter
    def stream(self, value: Any) -> None:
        pass


def configure(level: int = logging.INFO, fmt: str = "json") -> dict[str, Any]:
    """Install the formatter on the root logger; the uvicorn ``log_config`` to match.

    Parameters
    ----------
    level : int
        Root level.
    fmt : {"json", "text"}
        JSON lines or plain text.

    Returns
    -------
    dict
        A ``logging.config.dictConfig`` for uvicorn (its loggers propagate to the root).
    """
    handler = _Stderr()
    if fmt == "json":
        handler.setFormatter(JsonFormatter())
    else:
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    for h in list(root.handlers):
        root.removeHandler(h)
    root.addHandler(handler)
    root.setLevel(level)
    return {
        "version": 1,
        "disable_existing_loggers": False,
        "loggers": {
            "uvicorn": {"level": "INFO", "propagate": True, "handlers": []},
            "uvicorn.error": {"level": "INFO", "propagate": True, "handlers": []},
            "uvicorn.access": {"level": "INFO", "propagate": True, "handlers": []},
        },
    }
