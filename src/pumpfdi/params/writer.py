"""Write a parameter set back to TOML, in the edge units of the built-in files.

``pumpfdi params show NAME --toml`` prints this, so a user starts a file for their own pump from a
built-in set (optionally with ``--set`` overrides applied) and validates it with
``pumpfdi params check``. Values are written with 12 significant digits in the display unit of
each field (:func:`pumpfdi.params.schema.display_unit`); loading the text gives back the same
values to that precision. :func:`write_toml` writes the file atomically
(:func:`pumpfdi.atomic.atomic_output`: a full disk keeps the previous file).
"""

from __future__ import annotations

import json
from os import PathLike
from pathlib import Path
from typing import Any

from pumpfdi.atomic import atomic_output
from pumpfdi.params.keys import edge_key
from pumpfdi.params.schema import GROUPS, ParameterSet
from pumpfdi.units import from_si


def _literal(value: Any, unit: str | None) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_literal(v, unit) for v in value) + "]"
    if isinstance(value, int):
        return str(value)
    number = float(from_si(value, unit)) if unit else float(value)
    text = f"{number:.12g}"
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


def to_toml(pset: ParameterSet) -> str:
    """The set as a TOML document with edge-unit keys and its ``[provenance]``.

    Parameters
    ----------
    pset : ParameterSet
        The set to write.

    Returns
    -------
    str
        TOML text that :func:`pumpfdi.load_pump` reads back.

    Examples
    --------
    >>> import pumpfdi
    >>> text = to_toml(pumpfdi.load_pump("eha-mbd7"))
    >>> "piston_clearance_um = [12.0, 12.0, 12.0, 12.0, 12.0, 12.0, 12.0]" in text
    True
    """
    meta = pset.meta
    out = [
        f"# parameter set {meta.id} written by pumpfdi (params_hash {pset.params_hash})",
        "# edge-unit keys (_mm, _um, _bar, _deg, _cm3, _mm2, _rpm, _degc) are converted to SI.",
        "",
        "[meta]",
        f"id = {_literal(meta.id, None)}",
        f"schema_version = {meta.schema_version}",
        f"description = {_literal(meta.description, None)}",
    ]
    for ref in meta.references:
        out += ["", "[[meta.references]]"]
        for key, value in ref.model_dump().items():
            if value is not None:
                out.append(f"{key} = {_literal(value, None)}")
    for group in GROUPS:
        out += ["", f"[{group}]"]
        for key, value in getattr(pset, group).model_dump().items():
            if value is None:
                continue
            file_key, unit = edge_key(key)
            out.append(f"{file_key} = {_literal(value, unit)}")
    for group in GROUPS:
        entries = {
            path.split(".", 1)[1]: text
            for path, text in pset.provenance.items()
            if path.split(".", 1)[0] == group
        }
        if not entries:
            continue
        out += ["", f"[provenance.{group}]"]
        for key, text in entries.items():
            out.append(f"{edge_key(key)[0]} = {_literal(text, None)}")
    return "\n".join(out) + "\n"


def write_toml(pset: ParameterSet, path: str | PathLike[str]) -> Path:
    """Write :func:`to_toml` of a set to a file, atomically.

    Parameters
    ----------
    pset : ParameterSet
        The set to write.
    path : str or path
        Target ``.toml`` (its folder must exist).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OutputError
        The file cannot be written (missing folder, full disk); a previous file is kept.
    """
    target = Path(path)
    with atomic_output(target) as tmp:
        tmp.write_text(to_toml(pset), encoding="utf-8")
    return target
