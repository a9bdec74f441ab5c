"""The one exception family of pumpfdi.

Every predictable mistake (a bad parameter file, an unknown option, an unreadable log) raises a
:class:`PumpfdiError` whose message is one line naming the file, field or option and the reason.
The CLI prints that line and exits non-zero; ``--debug`` shows the traceback.
"""

from __future__ import annotations

from os import PathLike


class PumpfdiError(Exception):
    """Base class of every error pumpfdi raises on purpose."""


class ConfigError(PumpfdiError):
    """A data file (parameter set, fault, profile, channel map) or option is invalid."""


class InputError(PumpfdiError):
    """An input log or table cannot be read or decoded."""


class SimulationError(PumpfdiError):
    """The simulator could not produce a valid run."""


class OutputError(PumpfdiError):
    """An output file cannot be written (full disk, no permission, read-only file system)."""


def where(source: str | PathLike[str] | None, field: str | None = None) -> str:
    """Format the location prefix of an error message.

    Parameters
    ----------
    source : str or path or None
        File name, option name or other origin.
    field : str or None
        Key or field inside the source, dotted for nested keys.

    Returns
    -------
    str
        ``"source: field"``, ``"source"`` or ``"field"``.

    Examples
    --------
    >>> where("pump.toml", "geometry.n_pistons")
    'pump.toml: geometry.n_pistons'
    """
    parts = [str(p) for p in (source, field) if p not in (None, "")]
    return ": ".join(parts)


def one_line(exc: BaseException) -> str:
    """``"Type: first line of the message"``, at most 300 characters (for failure records).

    Examples
    --------
    >>> one_line(ValueError("bad\\nvalue"))
    'ValueError: bad'
    """
    text = str(exc).strip().splitlines()
    line = f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")
    return line[:300]
