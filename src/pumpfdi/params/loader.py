"""Loading parameter sets: built-in ids or user files, one-line errors.

Built-in sets are package data (``pumpfdi/params/data/*.toml``) found through
:func:`builtin_sets` with :mod:`importlib.resources`, never through the working directory.
Files are read with :func:`pumpfdi.tomlio.read_toml` (tomllib, guarded against hostile
nesting and size); edge-unit keys are converted to SI
(:mod:`pumpfdi.params.keys`); the result is validated by
:class:`~pumpfdi.params.schema.ParameterSet` and any pydantic ``ValidationError`` becomes one
:class:`~pumpfdi.errors.ConfigError` line ``file: key: rule broken``.
"""

from __future__ import annotations

import difflib
import re
import tomllib
from functools import lru_cache
from importlib.resources import files
from importlib.resources.abc import Traversable
from os import PathLike, fspath
from pathlib import Path
from typing import Any, Final

from pydantic import BaseModel, ValidationError

from pumpfdi.errors import ConfigError, where
from pumpfdi.params.keys import edge_key, split_edge, to_si_table
from pumpfdi.params.schema import GROUPS, Interval, ParameterSet
from pumpfdi.tomlio import loads_toml, read_toml

_TOP: tuple[str, ...] = ("meta", *GROUPS, "provenance")


def builtin_dir() -> Traversable:
    """Folder of the built-in parameter files (package data)."""
    return files("pumpfdi.params") / "data"


@lru_cache(maxsize=1)
def builtin_sets() -> dict[str, str]:
    """Built-in set ids -> file names, read from each file's ``meta.id``.

    Returns
    -------
    dict
        e.g. ``{"eha-mbd7": "mare_2014_eha_mbd7.toml", ...}``, sorted by id.

    Examples
    --------
    >>> "eha-mbd7" in builtin_sets()
    True
    """
    found: dict[str, str] = {}
    for entry in builtin_dir().iterdir():
        if not entry.name.endswith(".toml"):
            continue
        data = loads_toml(entry.read_text(encoding="utf-8"), entry.name)
        found[str(data["meta"]["id"])] = entry.name
    return dict(sorted(found.items()))


def _groups(model: type[BaseModel]) -> dict[str, type[BaseModel]]:
    out = {}
    for name, info in model.model_fields.items():
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            out[name] = ann
    return out


def normalise(raw: dict[str, Any], source: str, origin: dict[str, str]) -> dict[str, Any]:
    """Turn a TOML document into SI input for :class:`ParameterSet` (keys converted).

    Parameters
    ----------
    raw : dict
        The parsed TOML.
    source : str
        File name for messages.
    origin : dict
        Filled with SI path -> key as written.

    Returns
    -------
    dict
        Input for ``ParameterSet.model_validate``.
    """
    out: dict[str, Any] = {}
    for top, value in raw.items():
        if top not in _TOP:
            near = difflib.get_close_matches(top, _TOP, n=1)
            hint = f"; did you mean [{near[0]}]?" if near else ""
            raise ConfigError(
                f"{where(source, top)}: unknown table{hint} (valid tables: {', '.join(_TOP)})"
            )
        if not isinstance(value, dict):
            raise ConfigError(f"{where(source, top)}: must be a table [{top}]")
        if top == "meta":
            meta = dict(value)
            if isinstance(meta.get("references"), list):
                meta["references"] = tuple(meta["references"])
            out[top] = meta
        elif top == "provenance":
            out[top] = _provenance(value, source, origin)
        else:
            out[top] = to_si_table(value, top, source, origin)
    return out


def _provenance(table: dict[str, Any], source: str, origin: dict[str, str]) -> dict[str, Any]:
    """Flatten ``[provenance]`` (dotted quoted keys or sub-tables per group) to SI paths."""
    flat: dict[str, Any] = {}

    def walk(prefix: str, node: dict[str, Any]) -> None:
        for key, value in node.items():
            path = f"{prefix}.{key}" if prefix else key
            if isinstance(value, dict):
                walk(path, value)
            else:
                flat[path] = value

    walk("", table)
    out: dict[str, Any] = {}
    for path, text in flat.items():
        group, _, key = path.rpartition(".")
        si_path = f"{group}.{split_edge(key)[0]}" if group else path
        origin.setdefault(f"provenance.{si_path}", f"provenance.{path}")
        out[si_path] = text
    return out


def _display(loc: tuple[str | int, ...], origin: dict[str, str]) -> str:
    """Dotted path of a pydantic error location, in the form the user wrote it."""
    if len(loc) > 1 and loc[0] == "provenance":
        key = ".".join(str(p) for p in loc[1:])
        return origin.get(f"provenance.{key}", f"provenance.{key}")
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    head = ".".join(str(p) for p in loc[:2])
    if len(loc) >= 2 and all(isinstance(p, str) for p in loc[:2]) and head in origin:
        text = origin[head] + text[len(head) :]
    return text


def _interval_text(err: dict[str, Any], written: str) -> str:
    bounds = err.get("ctx", {}).get("bounds")
    value = err.get("input")
    if not isinstance(bounds, Interval):
        return str(err["msg"])
    _, unit = split_edge(written.split("[")[0].rsplit(".", 1)[-1])
    if unit is not None and isinstance(value, int | float):
        from pumpfdi.units import from_si

        shown = f"{float(from_si(value, unit)):.6g} {unit}"
        return f"{shown} is outside {bounds.format(unit)}"
    return f"{value!r} is outside {bounds}"


def _valid_keys(loc: tuple[str | int, ...]) -> list[str]:
    model: type[BaseModel] = ParameterSet
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        sub = _groups(model).get(part)
        if sub is None:
            break
        model = sub
    return list(model.model_fields)


def _in_file_names(text: str, group: str | None, origin: dict[str, str]) -> str:
    """Rewrite SI key names in a message as the file wrote them (``r1_m`` -> ``r1_mm``).

    Dotted names (``circuit.charge_pressure_pa``) are looked up directly; bare names are
    taken as keys of ``group`` (the group whose rule produced the message).
    """

    def dotted(m: re.Match[str]) -> str:
        return origin.get(m[0], m[0])

    def bare(m: re.Match[str]) -> str:
        written = origin.get(f"{group}.{m[0]}")
        return written.rsplit(".", 1)[-1] if written else m[0]

    text = _DOTTED.sub(dotted, text)
    return _BARE.sub(bare, text) if group else text


_DOTTED: Final = re.compile(r"\b[a-z][a-z0-9]*\.[a-z][a-z0-9_]*\b")
_BARE: Final = re.compile(r"(?<![.\w])[a-z][a-z0-9]*(?:_[a-z0-9]+)+\b(?!\.)")


def _edge_style(origin: dict[str, str]) -> bool:
    """The file writes keys in edge units (so suggestions and missing keys are named so)."""
    return any(not k.startswith("provenance.") and k != v for k, v in origin.items())


def _error_line(err: dict[str, Any], source: str, origin: dict[str, str]) -> str:
    """``"source: key: rule broken"`` for one pydantic error, the key as the file wrote it."""
    loc: tuple[str | int, ...] = tuple(err["loc"])
    kind = err["type"]
    group = str(loc[0]) if loc and isinstance(loc[0], str) and loc[0] in GROUPS else None
    if kind == "cross_field":
        key = str(err["ctx"]["key"])
        base = [str(p) for p in loc if isinstance(p, str)]
        idx = key.find("[")
        head, tail = (key[:idx], key[idx:]) if idx >= 0 else (key, "")
        parts = tuple(base + head.split("."))
        path = _display(parts, origin) + tail
        group = str(parts[0]) if parts and parts[0] in GROUPS else group
        message = _in_file_names(str(err["ctx"]["message"]), group, origin)
    else:
        path = _display(loc, origin)
        edge = _edge_style(origin)
        if kind == "extra_forbidden":
            valid = _valid_keys(loc)
            near = difflib.get_close_matches(split_edge(str(loc[-1]))[0], valid, n=1)
            shown = [edge_key(k)[0] if edge else k for k in valid]
            hint = f"; did you mean {shown[valid.index(near[0])]}?" if near else ""
            message = f"unknown key{hint} (valid keys: {', '.join(shown)})"
        elif kind == "missing":
            if edge and len(loc) == 2 and isinstance(loc[1], str):
                path = f"{loc[0]}.{edge_key(loc[1])[0]}"
            message = "missing (required)"
        elif kind == "interval":
            message = _interval_text(err, path)
        else:
            message = _in_file_names(str(err["msg"]), group, origin)
    return f"{where(source, path)}: {message}"


def validation_errors(exc: ValidationError, source: str, origin: dict[str, str]) -> list[str]:
    """Every error of a pydantic ``ValidationError`` as ``"source: key: rule broken"`` lines.

    Keys and the names inside messages are written as in the file (edge units included).

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error.
    source : str
        File name or ``"override"``.
    origin : dict
        SI path -> key as written.

    Returns
    -------
    list of str
        One line per error, in the schema's order.
    """
    return [_error_line(dict(err), source, origin) for err in exc.errors()]


def validation_error(exc: ValidationError, source: str, origin: dict[str, str]) -> ConfigError:
    """Convert the first error of a pydantic ``ValidationError`` to one ConfigError line.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error.
    source : str
        File name or ``"override"``.
    origin : dict
        SI path -> key as written.

    Returns
    -------
    ConfigError
        ``"source: key: rule broken"`` (with ``(+N more errors)`` when there are several;
        ``pumpfdi params check`` lists them all).
    """
    lines = validation_errors(exc, source, origin)
    more = f" (+{len(lines) - 1} more errors)" if len(lines) > 1 else ""
    return ConfigError(f"{lines[0]}{more}")


def validate(data: dict[str, Any], source: str, origin: dict[str, str]) -> ParameterSet:
    """Validate normalised input, converting errors to one ConfigError line."""
    try:
        return ParameterSet.model_validate(data)
    except ValidationError as exc:
        raise validation_error(exc, source, origin) from None


def _read(path: str | PathLike[str] | Traversable, name: str) -> dict[str, Any]:
    """The parsed TOML of a parameter file (a path, or package data), one-line errors."""
    try:
        if isinstance(path, Traversable) and not isinstance(path, Path):
            try:
                text = path.read_text(encoding="utf-8")
            except FileNotFoundError:
                raise ConfigError(f"{name}: file not found") from None
            except (OSError, UnicodeDecodeError) as exc:
                raise ConfigError(f"{name}: cannot read: {exc}") from None
            return loads_toml(text, name)
        return read_toml(Path(fspath(path)), name)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{name}: TOML syntax: {exc}") from None


def load_file(path: str | PathLike[str] | Traversable, source: str | None = None) -> ParameterSet:
    """Load and validate one parameter file.

    Parameters
    ----------
    path : path or Traversable
        TOML file.
    source : str or None
        Name used in messages (default: the path as given).

    Returns
    -------
    ParameterSet
        The validated set.
    """
    name = source if source is not None else str(path)
    raw = _read(path, name)
    origin: dict[str, str] = {}
    pset = validate(normalise(raw, name, origin), name, origin)
    pset._source = name
    return pset


def _normalise_all(
    raw: dict[str, Any], source: str, origin: dict[str, str]
) -> tuple[dict[str, Any], list[str], set[str]]:
    """:func:`normalise` that goes on past errors: (input, error lines, SI paths in error)."""
    out: dict[str, Any] = {}
    errors: list[str] = []
    bad: set[str] = set()
    for top, value in raw.items():
        if top not in GROUPS or not isinstance(value, dict):
            try:
                out.update(normalise({top: value}, source, origin))
            except ConfigError as exc:
                errors.append(str(exc))
                bad.add(top)
            continue
        table: dict[str, Any] = {}
        for key, item in value.items():
            si_key = split_edge(key)[0]
            if si_key in table:
                errors.append(
                    f"{where(source, f'{top}.{key}')}: given twice "
                    f"({origin[f'{top}.{si_key}']} and {top}.{key})"
                )
                continue
            try:
                table.update(to_si_table({key: item}, top, source, origin))
            except ConfigError as exc:
                errors.append(str(exc))
                bad.add(f"{top}.{si_key}")
        out[top] = table
    return out, errors, bad


def check_file(path: str | PathLike[str]) -> tuple[ParameterSet | None, list[str]]:
    """Validate a parameter file and report every error, not just the first.

    Parameters
    ----------
    path : path
        TOML file.

    Returns
    -------
    tuple of (ParameterSet or None, list of str)
        The set (``None`` when invalid) and one ``"file: key: rule broken"`` line per error,
        keys as the file wrote them. Cross-field rules of a group are checked once its own
        fields are valid, so fixing errors may reveal more.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> bad = pathlib.Path(tempfile.mkdtemp()) / "p.toml"
    >>> text = (builtin_dir() / "mare_2014_eha_mbd7.toml").read_text(encoding="utf-8")
    >>> _ = bad.write_text(text.replace("r1_mm = 12.45", "r1_mm = 18.0")
    ...                    .replace("n_bearings = 2", "n_bearings = 0"))
    >>> for line in check_file(bad)[1]:
    ...     print(line.split(": ", 1)[1])
    geometry.r2_mm: must be > r1_mm (13.65 mm <= 18 mm)
    bearings.n_bearings: 0 is outside [1, 4]
    """
    name = str(path)
    try:
        raw = _read(path, name)
    except ConfigError as exc:
        return None, [str(exc)]
    origin: dict[str, str] = {}
    data, errors, bad = _normalise_all(raw, name, origin)
    try:
        pset = ParameterSet.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            loc = ".".join(str(p) for p in tuple(err["loc"])[:2])
            if err["type"] == "missing" and (loc in bad or loc.split(".")[0] in bad):
                continue  # already reported as written (e.g. a bad unit)
            errors.append(_error_line(dict(err), name, origin))
        return None, errors
    if errors:
        return None, errors
    pset._source = name
    return pset, []


def load_pump(name_or_path: str | PathLike[str] | ParameterSet) -> ParameterSet:
    """Load a parameter set by built-in id or from a TOML file.

    Parameters
    ----------
    name_or_path : str, path or ParameterSet
        A built-in id (``pumpfdi params list``), a path to a ``.toml`` file, or a set (returned
        unchanged).

    Returns
    -------
    ParameterSet
        The validated set.

    Raises
    ------
    ConfigError
        Unknown id, unreadable file, or a value breaking the schema (one line naming the file,
        the key and the rule).

    Examples
    --------
    >>> pump = load_pump("eha-mbd7")
    >>> pump.geometry.kinematics
    'bent-axis'
    """
    if isinstance(name_or_path, ParameterSet):
        return name_or_path
    text = fspath(name_or_path)
    known = builtin_sets()
    if text in known:
        return load_file(builtin_dir() / known[text], source=known[text])
    path = Path(text)
    if path.suffix == ".toml" or path.exists() or isinstance(name_or_path, PathLike):
        return load_file(path, source=text)
    raise ConfigError(
        f"unknown parameter set {text!r} (built-in: {', '.join(known)}; or give a .toml file)"
    )
